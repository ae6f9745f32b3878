//! Region-level metrics (dissertation chapter VII), updated every bin:
//!
//! - simple-feature regions: nodes grouped by a feature (V_g by default) cut into low / medium /
//!   high, plus a group for nodes without the feature (never a growth site; unclassified);
//! - coverage regions: centred at each growth site no existing region contains, holding every
//!   node within the radius r of the centre (a node may be in several);
//! - axis-aligned regions ([`axis`]): boxes from recursive splits by largest gap (`gap`) and by
//!   information gain (`gain`).
//!
//! Each region reports its population, node classes, valid/invalid entropy of its samples
//! (spatial families), per-coordinate spread, and the components and diameters of the roadmap
//! restricted to it; plus "recent" counts for the bin just ended.

pub mod axis;
pub mod family;
mod fold;
mod grid;
pub mod stats;

use crate::config::{Every, Feature, Radius, RegionsConfig};
use crate::growth::Visibility;
use crate::roadmap::Roadmap;
use family::Family;
use fixedbitset::FixedBitSet;
use grid::RangeIndex;
use planscope_problems::cspace::CSpace;
use planscope_schemas::NodeClass;
use planscope_schemas::PerClass;
use stats::{entropy, Scratch};

/// Nodes per walk interval under `subgraph_every = "auto"`.
const AUTO_NODES: u64 = 100;

/// Under `rows_every = "auto"`, every bin has rows while the roadmap has at most this many nodes.
const AUTO_ROWS_UP_TO: usize = 5000;

/// Names of the simple-feature groups.
pub const GROUPS: [&str; 4] = ["low", "medium", "high", "none"];

pub use crate::rows::{Coordinates, RegionRow};
use std::sync::Arc;

/// The region folds.
pub struct Regions {
    cfg: RegionsConfig,
    /// Coordinate names, shared by every row (`q<i>` past the run's own names).
    names: Arc<[String]>,
    widths: Vec<f64>,
    feature: Family,
    group_of: Vec<u8>,
    coverage: Option<Coverage>,
    axes: [(axis::Split, Family, Option<axis::Tree>); 2],
    /// Every sample so far (configurations and validity), shared by the box and coverage
    /// families.
    sample_configs: Vec<Vec<f64>>,
    sample_valid: Vec<bool>,
    /// The samples' order along each coordinate, extended at each box rebuild.
    order: axis::Order,
    built_at: usize,
    scratch: Scratch,
    /// Bin of the last subgraph walk.
    walked_at: Option<u64>,
    /// Bin of the last rows.
    rows_at: Option<u64>,
    /// Rows, bin by bin.
    pub rows: Vec<RegionRow>,
    /// Coverage regions and growth sites at each bin's end.
    pub coverage_per_bin: Vec<(u64, u64)>,
    /// Per-region statistics and rows are computed (false: only the coverage counts, for
    /// comparisons that report nothing else of the regions).
    pub with_rows: bool,
    /// Nodes an edge touched since the last walk ([`Regions::touch`]), each once.
    touched: Vec<u32>,
    /// Per node: in `touched` (a mark, not a sort and dedup of a list with an entry per edge
    /// end). A bit, not a byte: edge ends land on random nodes, and a million nodes' bits fit
    /// in a core's own cache where their bytes did not.
    is_touched: FixedBitSet,
}

struct Coverage {
    cs: CSpace,
    radius: f64,
    family: Family,
    centres: Vec<u32>,
    centre_configs: Vec<Vec<f64>>,
    centre_index: RangeIndex,
    node_index: RangeIndex,
    /// Samples, for the counts of a region when it opens.
    sample_index: RangeIndex,
}

impl Regions {
    /// Region folds for a run: `cs` is the C-space of the embedded problem (none: no coverage
    /// regions), `step` the planner's expansion step, `names`/`bounds` the coordinates.
    pub fn new(
        cfg: &RegionsConfig,
        cs: Option<CSpace>,
        step: Option<f64>,
        names: Vec<String>,
        bounds: &[[f64; 2]],
    ) -> Self {
        let mut feature = Family::new(match cfg.feature {
            Feature::Visibility => "visibility",
            Feature::Expansion => "expansion",
        });
        for g in GROUPS {
            feature.add_region(g.to_string());
        }
        let coverage = cs.map(|cs| {
            let diag = cs.translation_diagonal();
            let radius = match cfg.coverage_radius {
                Radius::Fixed(r) => r,
                Radius::Auto(_) => 1.15 * step.unwrap_or(0.05 * diag),
            };
            Coverage {
                sample_index: RangeIndex::new(&cs, radius),
                centre_index: RangeIndex::new(&cs, radius),
                node_index: RangeIndex::new(&cs, radius),
                cs,
                radius,
                family: Family::new("coverage"),
                centres: Vec::new(),
                centre_configs: Vec::new(),
            }
        });
        Regions {
            cfg: cfg.clone(),
            widths: bounds.iter().map(|[lo, hi]| hi - lo).collect(),
            names: names.into(),
            feature,
            group_of: Vec::new(),
            coverage,
            axes: [
                (axis::Split::Gap, Family::new("gap"), None),
                (axis::Split::Gain, Family::new("gain"), None),
            ],
            sample_configs: Vec::new(),
            sample_valid: Vec::new(),
            order: axis::Order::default(),
            built_at: 0,
            scratch: Scratch::default(),
            walked_at: None,
            rows_at: None,
            rows: Vec::new(),
            coverage_per_bin: Vec::new(),
            with_rows: true,
            touched: Vec::new(),
            is_touched: FixedBitSet::new(),
        }
    }

    /// The coverage radius used, if coverage regions are computed.
    pub fn coverage_radius(&self) -> Option<f64> {
        self.coverage.as_ref().map(|c| c.radius)
    }

    /// A sample was drawn.
    pub fn sample(&mut self, config: &[f64], valid: bool) {
        for (_, fam, tree) in &mut self.axes {
            if let Some(t) = tree {
                fam.sample(t.locate(config), valid);
            }
        }
        let id = self.sample_configs.len();
        self.sample_configs.push(config.to_vec());
        self.sample_valid.push(valid);
        if let Some(c) = &mut self.coverage {
            c.sample_index.insert(&c.cs, &self.sample_configs, id);
            for r in c
                .centre_index
                .within(&c.cs, &c.centre_configs, config, c.radius)
            {
                c.family.sample(r as u32, valid);
            }
        }
    }

    /// Node `id` was added at `configs[id]`.
    pub fn node(&mut self, id: u32, configs: &[Vec<f64>]) {
        let q = &configs[id as usize];
        self.group_of.push(3);
        self.feature.join(id, 3, q, None);
        for (_, fam, tree) in &mut self.axes {
            if let Some(t) = tree {
                fam.join(id, t.locate(q), q, None);
            }
        }
        if let Some(c) = &mut self.coverage {
            c.node_index.insert(&c.cs, configs, id as usize);
            for r in c.centre_index.within(&c.cs, &c.centre_configs, q, c.radius) {
                c.family.join(id, r as u32, q, None);
            }
        }
    }

    /// Node `id` was used as a growth site for the first time.
    pub fn growth_site(&mut self, id: u32, configs: &[Vec<f64>], classes: &[Option<NodeClass>]) {
        let Some(c) = &mut self.coverage else { return };
        let q = &configs[id as usize];
        if !c
            .centre_index
            .within(&c.cs, &c.centre_configs, q, c.radius)
            .is_empty()
        {
            return;
        }
        let r = c.family.add_region(format!("c{id}"));
        c.centres.push(id);
        c.centre_configs.push(q.clone());
        c.centre_index.insert(&c.cs, &c.centre_configs, r as usize);
        for m in c.node_index.within(&c.cs, configs, q, c.radius) {
            c.family.join(m as u32, r, &configs[m], classes[m]);
        }
        // Samples drawn before the region existed are counted too, but not as recent.
        let (samples, valid) = c.sample_index.count_within(
            &c.cs,
            &self.sample_configs,
            &self.sample_valid,
            q,
            c.radius,
        );
        let reg = &mut c.family.regions[r as usize];
        reg.samples += samples;
        reg.valid += valid;
    }

    /// Node `id` was classified.
    pub fn classify(&mut self, id: u32, class: NodeClass) {
        self.feature.classify(id, class);
        for (_, fam, _) in &mut self.axes {
            fam.classify(id, class);
        }
        if let Some(c) = &mut self.coverage {
            c.family.classify(id, class);
        }
    }

    /// An edge at node `id` was added (or taken out): the restricted roadmaps of its regions
    /// changed. Noted here and applied to the families at the next walk, each node once: an
    /// edge touches both its ends' regions in every family, and walks are bins apart.
    pub fn touch(&mut self, id: u32) {
        if self.with_rows {
            let i = id as usize;
            if self.is_touched.len() <= i {
                self.is_touched.grow(i + 1);
            }
            if !self.is_touched.put(i) {
                self.touched.push(id);
            }
        }
    }

    /// Marks the regions of every node touched since the last walk.
    fn apply_touches(&mut self) {
        for &id in &self.touched {
            self.is_touched.set(id as usize, false);
            self.feature.touch(id);
            for (_, fam, _) in &mut self.axes {
                fam.touch(id);
            }
            if let Some(c) = &mut self.coverage {
                c.family.touch(id);
            }
        }
        self.touched.clear();
    }

    fn group(&self, id: u32, vis: &Visibility, expansion: &[Option<f64>]) -> u8 {
        let value = match self.cfg.feature {
            Feature::Visibility => vis.of(id).2,
            Feature::Expansion => expansion.get(id as usize).copied().flatten(),
        };
        let [c1, c2] = self.cfg.cuts;
        match value {
            None => 3,
            Some(v) if v < c1 => 0,
            Some(v) if v < c2 => 1,
            Some(_) => 2,
        }
    }

    /// Re-places node `id` among the feature groups (after its feature changed).
    pub fn regroup(
        &mut self,
        id: u32,
        vis: &Visibility,
        expansion: &[Option<f64>],
        configs: &[Vec<f64>],
        classes: &[Option<NodeClass>],
    ) {
        let g = self.group(id, vis, expansion);
        let old = self.group_of[id as usize];
        if g != old {
            let (q, c) = (&configs[id as usize], classes[id as usize]);
            self.feature.leave(id, old as u32, q, c);
            self.feature.join(id, g as u32, q, c);
            self.group_of[id as usize] = g;
        }
    }

    fn rebuild_axes(&mut self, configs: &[Vec<f64>], classes: &[Option<NodeClass>]) {
        let samples = axis::Samples {
            configs: &self.sample_configs,
            valid: &self.sample_valid,
        };
        self.order.extend(samples);
        for (split, fam, tree) in &mut self.axes {
            let t = axis::build(
                samples,
                &self.order,
                axis::Rule {
                    split: *split,
                    names: &self.names,
                    widths: &self.widths,
                    depth: self.cfg.axis_depth,
                    min_samples: self.cfg.axis_min_samples,
                },
            );
            fam.clear();
            for name in &t.leaves {
                fam.add_region(name.clone());
            }
            for (q, valid) in self.sample_configs.iter().zip(&self.sample_valid) {
                let l = t.locate(q);
                let r = &mut fam.regions[l as usize];
                r.samples += 1;
                r.valid += *valid as u64;
            }
            let mut boxes: Vec<Vec<u32>> = vec![Vec::new(); t.leaves.len()];
            for (id, q) in configs.iter().enumerate() {
                boxes[t.locate(q) as usize].push(id as u32);
            }
            for (r, ids) in boxes.into_iter().enumerate() {
                fam.fill(r as u32, ids, configs, classes);
            }
            // A rebuild is not news: the bin's recent counts start from it.
            fam.new_bin();
            *tree = Some(t);
        }
        self.built_at = self.sample_configs.len();
    }

    /// Closes bin `bin`: rebuilds the boxes if due, re-measures changed regions, writes rows.
    pub fn close_bin(
        &mut self,
        bin: u64,
        g: &Roadmap,
        classes: &[Option<NodeClass>],
        configs: &[Vec<f64>],
        sites: u64,
        last: bool,
    ) {
        if !self.with_rows {
            // Families keep their incremental state; nothing is measured or written.
            self.feature.new_bin();
            if let Some(c) = &mut self.coverage {
                c.family.new_bin();
                self.coverage_per_bin
                    .push((c.family.regions.len() as u64, sites));
            }
            return;
        }
        let n = self.sample_configs.len();
        let grown = n != self.built_at && (last || 2 * n >= 3 * self.built_at);
        if n > 0 && (self.axes[0].2.is_none() || grown) {
            self.rebuild_axes(configs, classes);
        }
        let every = self.cfg.subgraph_every.at(g.len() as u64, AUTO_NODES);
        // Spaced from the last walk: `bin % every` with an `every` that grows with the roadmap
        // hits every few bins (bin ~ 5 x every at 20-node bins), which made the walks quadratic.
        let walk = last || self.walked_at.is_none_or(|w| bin >= w + every);
        if walk {
            self.walked_at = Some(bin);
            self.apply_touches();
            self.scratch.pack(g);
        }
        let rows_now = last
            || match self.cfg.rows_every {
                Every::Auto(_) => g.len() <= AUTO_ROWS_UP_TO || walk,
                Every::Fixed(k) => self.rows_at.is_none_or(|r| bin >= r + k.max(1)),
            };
        if rows_now {
            self.rows_at = Some(bin);
        }
        let total = g.len() as u64;
        let names = &mut self.names;
        let widths = &self.widths;
        let scratch = &mut self.scratch;
        let rows = &mut self.rows;
        let mut emit = |fam: &mut Family, spatial: bool| {
            if walk {
                fam.measure(scratch, bin);
            }
            for region in fam.regions.iter().filter(|_| rows_now) {
                let dof_std = region.dof_std();
                let mut recent_classes = PerClass::default();
                for &m in &region.recent_nodes {
                    if let Some(c) = classes.get(m as usize).copied().flatten() {
                        recent_classes[c] += 1;
                    }
                }
                let mut order: Vec<usize> = (0..dof_std.len()).collect();
                // Each coordinate's spread relative to its bounds, computed once for the sort.
                let rel: Vec<f64> = (0..dof_std.len())
                    .map(|i| {
                        dof_std[i] / widths.get(i).copied().filter(|w| *w > 0.0).unwrap_or(1.0)
                    })
                    .collect();
                order.sort_by(|&a, &b| rel[a].total_cmp(&rel[b]).then(a.cmp(&b)));
                if dof_std.len() > names.len() {
                    *names = (0..dof_std.len())
                        .map(|i| names.get(i).cloned().unwrap_or_else(|| format!("q{i}")))
                        .collect();
                }
                rows.push(RegionRow {
                    bin,
                    family: fam.name,
                    region: region.name.clone(),
                    nodes: region.members.len() as u64,
                    share: if total > 0 {
                        region.members.len() as f64 / total as f64
                    } else {
                        0.0
                    },
                    classes: region.classes,
                    samples: if spatial { region.samples } else { 0 },
                    entropy: if spatial {
                        entropy(region.valid, region.samples)
                    } else {
                        0.0
                    },
                    components: region.subgraph.0,
                    max_diameter: region.subgraph.1,
                    sum_diameter: region.subgraph.2,
                    subgraph_bin: region.subgraph_bin,
                    constrained: Coordinates::new(names.clone(), order),
                    dof_std,
                    recent_nodes: region.recent_nodes.len() as u64,
                    recent_classes,
                    recent_samples: if spatial { region.recent_samples.0 } else { 0 },
                    recent_entropy: if spatial {
                        entropy(region.recent_samples.1, region.recent_samples.0)
                    } else {
                        0.0
                    },
                });
            }
            fam.new_bin();
        };
        emit(&mut self.feature, false);
        if let Some(c) = &mut self.coverage {
            emit(&mut c.family, true);
            self.coverage_per_bin
                .push((c.family.regions.len() as u64, sites));
        }
        for (_, fam, _) in &mut self.axes {
            emit(fam, true);
        }
    }

    /// Final memberships of a node: feature group, coverage regions, gap box, gain box.
    pub fn membership(&self, id: u32) -> (String, String, String, String) {
        let names = |f: &Family| -> String {
            f.of_node
                .get(id as usize)
                .map(|rs| {
                    let mut v: Vec<&str> = rs
                        .iter()
                        .map(|&r| f.regions[r as usize].name.as_str())
                        .collect();
                    v.sort_unstable();
                    v.join(";")
                })
                .unwrap_or_default()
        };
        (
            names(&self.feature),
            self.coverage
                .as_ref()
                .map(|c| names(&c.family))
                .unwrap_or_default(),
            names(&self.axes[0].1),
            names(&self.axes[1].1),
        )
    }

    /// The final axis boxes of each split family (name, leaf names).
    pub fn boxes(&self) -> Vec<(&'static str, Vec<String>)> {
        self.axes
            .iter()
            .map(|(_, f, t)| {
                (
                    f.name,
                    t.as_ref().map(|t| t.leaves.clone()).unwrap_or_default(),
                )
            })
            .collect()
    }
}
