//! What an analysis found, and its files: `bins.csv`, `nodes.csv` and `summary.json` (columns
//! documented in `docs/analysis.md`). Everything is written from ordered data, so the same log
//! and config give byte-identical files.

use crate::columns::{self, Cell as _};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::fixed::Six;
use crate::fold::Findings;
/// The rows and totals live in [`crate::rows`], below the folds; re-exported here, where a
/// report's reader looks for them.
pub use crate::rows::{
    share, Bin, ClassTotal, Crossing, ExtraColumn, FirstSolution, GoalReached, GoalRegionSummary,
    NodeRow, RegionRow, RegionsSummary, Summary, VisibilityOfNodes, VisibilityTotal, STAGE_NAMES,
};
use crate::FastMap;
use planscope_schemas::RunStart;
use std::path::Path;

/// A region's `region_dofs.csv` rows after their first three cells, and the spreads (bit for
/// bit) and order they were written from.
#[derive(Debug, Default)]
struct DofBlock {
    std_bits: Vec<u64>,
    constrained: Option<crate::rows::Coordinates>,
    text: Vec<u8>,
    /// Where each row of `text` ends.
    ends: Vec<usize>,
}

impl DofBlock {
    /// The block is `r`'s rows.
    fn holds(&self, r: &RegionRow) -> bool {
        self.constrained.as_ref() == Some(&r.constrained)
            && self.std_bits.len() == r.dof_std.len()
            && self
                .std_bits
                .iter()
                .zip(&r.dof_std)
                .all(|(b, x)| *b == x.to_bits())
    }

    /// Writes `r`'s rows.
    fn fill(&mut self, r: &RegionRow) {
        self.std_bits.clear();
        self.std_bits.extend(r.dof_std.iter().map(|x| x.to_bits()));
        self.constrained = Some(r.constrained.clone());
        self.text.clear();
        self.ends.clear();
        let s = &mut self.text;
        for (rank, &i) in r.constrained.order().iter().enumerate() {
            let name = r.constrained.get(rank).unwrap_or("");
            let std = r.dof_std.get(i).copied().unwrap_or(f64::NAN);
            columns::field(name).put(s);
            s.push(b',');
            i.put(s);
            s.push(b',');
            Six(std).put(s);
            s.push(b',');
            rank.put(s);
            s.push(b'\n');
            self.ends.push(s.len());
        }
    }
}

/// The full result of analyzing one log.
#[derive(Debug, Clone)]
pub struct Report {
    /// The summary.
    pub summary: Summary,
    /// One row per bin.
    pub bins: Vec<Bin>,
    /// One row per node.
    pub nodes: Vec<NodeRow>,
    /// One row per region per bin.
    pub regions: Vec<RegionRow>,
    /// The columns users' folds added to `bins.csv` ([`Bin::extra`] holds their cells).
    pub extra_columns: Vec<ExtraColumn>,
    /// What folds left besides rows: a [`crate::trace::Trace`] when the replay kept one
    /// ([`crate::replay::analyze_traced`]), a user fold's own values.
    pub artefacts: crate::artefacts::Artefacts,
}

impl Report {
    /// The report of the log at `path` (whose `/run/start` is `start` and whose SHA-256 is
    /// `log_sha256`) from what the folds found under `config`.
    pub fn new(
        path: &Path,
        start: &RunStart,
        log_sha256: String,
        config: Config,
        findings: Findings,
    ) -> Report {
        let Findings {
            bins,
            nodes,
            regions,
            regions_summary,
            crossings,
            crossings_first_fall,
            crossings_stay_below,
            queries_first_solved,
            first_solution,
            solution_length,
            offline_tests,
            diameter_work: (diameter_computations, diameter_lower_bounds),
            diameter_traversals,
            goal_region,
            run_end,
            truncated,
            phases,
            extra_columns,
            artefacts,
        } = findings;
        let last = bins.last().cloned().unwrap_or_default();
        let n = last.nodes;
        let classes = last
            .classified
            .iter()
            .map(|(c, &k)| {
                (
                    c.name(),
                    ClassTotal {
                        count: k,
                        proportion: share(k, n),
                    },
                )
            })
            .collect();
        let sites = last.growth_sites;
        let visibility = VisibilityTotal {
            of_nodes: VisibilityOfNodes {
                low: share(last.visibility[0], n),
                mid: share(last.visibility[1], n),
                high: share(last.visibility[2], n),
                not_sites: share(n.saturating_sub(sites), n),
            },
            growth_sites: sites,
            growth_site_fraction: share(sites, n),
            low: share(last.visibility[0], sites),
            mid: share(last.visibility[1], sites),
            high: share(last.visibility[2], sites),
        };
        let listed = |crossings: [Option<usize>; 3]| -> Vec<Crossing> {
            crossings
                .iter()
                .zip(config.stages.thresholds)
                .map(|(c, t)| Crossing {
                    threshold: t,
                    bin: c.map(|b| b as u64),
                    nodes: c.map(|b| bins.get(b).map_or(0, |x| x.nodes)),
                })
                .collect()
        };
        let stages = listed(crossings);
        let stages_first_fall = listed(crossings_first_fall);
        let stages_stay_below = listed(crossings_stay_below);
        let summary = Summary {
            log: path.display().to_string(),
            log_sha256,
            config,
            analyzer_version: env!("CARGO_PKG_VERSION").into(),
            planner: start.planner.name.clone(),
            params: start.planner.params.clone(),
            problem: start.problem.name.clone(),
            seed: start.seed,
            started_at: start.started_at.clone(),
            problem_sha256: start.problem.sha256.clone(),
            clock: start.clock,
            truncated,
            nodes: n,
            edges: last.edges_added,
            components: last.components,
            largest_component: last.largest_component,
            max_diameter: last.max_diameter,
            sum_diameter: last.sum_diameter,
            classes,
            visibility,
            stages,
            stages_first_fall,
            stages_stay_below,
            goal_region,
            queries_first_solved,
            first_solution,
            solution_length,
            offline_tests,
            diameter_computations,
            diameter_lower_bounds,
            diameter_traversals: diameter_traversals.0,
            diameter_recentred: diameter_traversals.1,
            regions: regions_summary,
            stop_at: None,
            phases,
            run_end,
        };
        Report {
            summary,
            bins,
            nodes,
            regions,
            extra_columns,
            artefacts,
        }
    }

    /// `bins.csv`.
    pub fn bins_csv(&self) -> String {
        let mut out = Vec::new();
        // Writing into memory cannot fail.
        let _ = columns::write_bins(&self.extra_columns, &self.bins, &mut out);
        String::from_utf8_lossy(&out).into_owned()
    }

    /// `phases.csv`.
    pub fn phases_csv(&self) -> String {
        columns::csv(columns::PHASES, &self.summary.phases)
    }

    /// `nodes.csv`.
    pub fn nodes_csv(&self) -> String {
        columns::csv(columns::NODES, &self.nodes)
    }

    /// `regions.csv`.
    pub fn regions_csv(&self) -> String {
        columns::csv(columns::REGIONS, &self.regions)
    }

    /// `memberships.csv`: the final region memberships of `nodes.csv` as a long table, one row
    /// per (node, family, region), so no cell holds a list.
    pub fn memberships_csv(&self) -> String {
        let mut v = Vec::new();
        let _ = self.write_memberships(&mut v);
        String::from_utf8(v).unwrap_or_default()
    }

    fn write_memberships(&self, out: &mut dyn std::io::Write) -> std::io::Result<()> {
        let mut s = b"node,family,region\n".to_vec();
        for n in &self.nodes {
            for (family, names) in ["feature", "coverage", "gap", "gain"]
                .iter()
                .zip(&n.regions)
            {
                for r in names.split(';').filter(|r| !r.is_empty()) {
                    n.node.put(&mut s);
                    s.push(b',');
                    s.extend_from_slice(family.as_bytes());
                    s.push(b',');
                    columns::field(r).put(&mut s);
                    s.push(b'\n');
                }
            }
            if s.len() >= columns::SPILL {
                out.write_all(&s)?;
                s.clear();
            }
        }
        out.write_all(&s)
    }

    /// `region_dofs.csv`: `regions.csv`'s per-coordinate lists as a long table, one row per
    /// (bin, family, region, coordinate): its standard deviation and its rank from the most
    /// constrained (0) on.
    pub fn region_dofs_csv(&self) -> String {
        let mut v = Vec::new();
        let _ = self.write_region_dofs(&mut v);
        String::from_utf8(v).unwrap_or_default()
    }

    fn write_region_dofs(&self, out: &mut dyn std::io::Write) -> std::io::Result<()> {
        let mut s = b"bin,family,region,coordinate,dof,std,constrained_rank\n".to_vec();
        // A row's first three cells are its region row's: written once, copied to each dof.
        let mut prefix = Vec::new();
        // Each region's last block of rows after those three cells: most region rows repeat
        // their region's previous spreads and order exactly, and then the same text.
        let mut last: FastMap<(&str, &str), DofBlock> = FastMap::default();
        for r in &self.regions {
            prefix.clear();
            r.bin.put(&mut prefix);
            prefix.push(b',');
            prefix.extend_from_slice(r.family.as_bytes());
            prefix.push(b',');
            columns::field(&r.region).put(&mut prefix);
            prefix.push(b',');
            let block = last.entry((r.family, &r.region)).or_default();
            if !block.holds(r) {
                block.fill(r);
            }
            let mut from = 0;
            for &end in &block.ends {
                s.extend_from_slice(&prefix);
                s.extend_from_slice(&block.text[from..end]);
                from = end;
            }
            if s.len() >= columns::SPILL {
                out.write_all(&s)?;
                s.clear();
            }
        }
        out.write_all(&s)
    }

    /// `summary.json`.
    pub fn summary_json(&self) -> String {
        let mut j = serde_json::to_string_pretty(&self.summary)
            .unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"));
        j.push('\n');
        j
    }

    /// Writes `bins.csv`, `nodes.csv` and `summary.json` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let werr = |p: &Path, e: std::io::Error| Error::Report {
            path: p.into(),
            source: e,
        };
        std::fs::create_dir_all(dir).map_err(|e| werr(dir, e))?;
        type Fill<'r> = Box<dyn Fn(&mut dyn std::io::Write) -> std::io::Result<()> + 'r>;
        // Streamed: the region tables run to tens of megabytes, which as whole strings cost
        // their memory and its page faults twice over.
        let files: [(&str, Fill); 7] = [
            (
                "bins.csv",
                Box::new(|w| columns::write_bins(&self.extra_columns, &self.bins, w)),
            ),
            (
                "nodes.csv",
                Box::new(|w| columns::write_csv(columns::NODES, &self.nodes, w)),
            ),
            (
                "phases.csv",
                Box::new(|w| columns::write_csv(columns::PHASES, &self.summary.phases, w)),
            ),
            (
                "regions.csv",
                Box::new(|w| columns::write_csv(columns::REGIONS, &self.regions, w)),
            ),
            ("memberships.csv", Box::new(|w| self.write_memberships(w))),
            ("region_dofs.csv", Box::new(|w| self.write_region_dofs(w))),
            (
                "summary.json",
                Box::new(|w| w.write_all(self.summary_json().as_bytes())),
            ),
        ];
        for (name, fill) in files {
            let p = dir.join(name);
            planscope_problems::files::write_atomic_with(&p, |w| fill(w))
                .map_err(|e| werr(&p, e))?;
        }
        Ok(())
    }
}

/// SHA-256 of a file, hex.
pub fn file_sha256(path: &Path) -> Result<String> {
    use sha2::{Digest, Sha256};
    let mut f = std::fs::File::open(path).map_err(|e| Error::Io {
        path: path.into(),
        source: e,
    })?;
    let mut h = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = std::io::Read::read(&mut f, &mut buf).map_err(|e| Error::Io {
            path: path.into(),
            source: e,
        })?;
        if n == 0 {
            break;
        }
        h.update(&buf[..n]);
    }
    Ok(h.finalize().iter().map(|b| format!("{b:02x}")).collect())
}
