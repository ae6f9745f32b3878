//! The region family as a fold: the replay's events and node classes move nodes and samples
//! between regions; each closing bin re-measures the changed regions and writes their rows.

use super::Regions;
use crate::fold::{Findings, Fold, Model, Step, StepKind};
use crate::rows::{share, Bin, RegionsSummary};

impl Regions {
    /// Re-places a node among the feature groups after its V_g or E(v) changed.
    fn regroup_in(&mut self, id: u32, m: &Model) {
        self.regroup(id, &m.visibility, &m.expansion_of, &m.configs, &m.class_of);
    }
}

impl Fold for Regions {
    fn needs_configs(&self) -> bool {
        true
    }

    fn steps(&self) -> &'static [StepKind] {
        &[
            StepKind::Sample,
            StepKind::Node,
            StepKind::Attempt,
            StepKind::EdgeAdded,
            StepKind::Classified,
            StepKind::EdgeChecked,
            StepKind::NodeRemoved,
        ]
    }

    fn step(&mut self, m: &mut Model, step: Step<'_>) {
        match step {
            Step::Sample(s) => self.sample(&s.config, s.valid),
            Step::Node { id, .. } => self.node(id, &m.configs),
            Step::Attempt { node, first } => {
                if first {
                    self.growth_site(node, &m.configs, &m.class_of);
                }
                // V_g moves a node between feature groups; the other families' statistics do
                // not depend on it.
                self.regroup_in(node, m);
            }
            Step::EdgeAdded { from, to } => {
                self.touch(from);
                self.touch(to);
            }
            Step::Classified(c) => {
                self.classify(c.node, c.class);
                self.regroup_in(c.node, m);
            }
            // A removal changes the restricted roadmaps of the regions its ends are in.
            Step::EdgeChecked { from, to, event } if !event.valid => {
                self.touch(from);
                self.touch(to);
            }
            Step::NodeRemoved { id, former, .. } => {
                self.touch(id);
                for &u in former {
                    self.touch(u);
                }
            }
            Step::Edge { .. } | Step::Query(_) | Step::Phase(_) | Step::EdgeChecked { .. } => {}
        }
    }

    fn close_bin(&mut self, m: &mut Model, bin: &mut Bin, last: bool) {
        let sites = m.visibility.sites();
        self.close_bin(bin.bin, &m.roadmap, &m.class_of, &m.configs, sites, last);
        if self.coverage.is_some() {
            bin.coverage = self.coverage_per_bin.last().copied();
        }
    }

    fn finish(&mut self, _: &mut Model, out: &mut Findings) {
        if self.with_rows {
            for row in &mut out.nodes {
                let (f, c, gap, gain) = self.membership(row.node as u32);
                row.regions = [f, c, gap, gain];
            }
        }
        let last = out.bins.last().cloned().unwrap_or_default();
        let (regions, sites) = last.coverage.unwrap_or((0, 0));
        let rows = std::mem::take(&mut self.rows);
        out.regions_summary = Some(RegionsSummary {
            coverage_radius: self.coverage_radius(),
            coverage_regions: regions,
            coverage_rate: share(regions, sites),
            boxes: self.boxes().into_iter().collect(),
            last_bin: rows.iter().filter(|x| x.bin == last.bin).cloned().collect(),
        });
        out.regions = rows;
    }
}
