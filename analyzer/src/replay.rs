//! Roadmap replay and the traditional per-bin metrics, as one fold over the event stream.
//!
//! The roadmap is rebuilt from `/nodes` and the added `/edges` in sequence order; a bin closes
//! every `bin_size` new nodes and once more at the end of the log, so the last row always
//! describes the whole log.

use crate::error::{Error, Result};
use crate::reader::{Item, LogReader};
use planscope_schemas::{Event, RunEnd};
use serde::Serialize;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::Path;

/// Settings of an analysis.
#[derive(Debug, Clone, Serialize)]
pub struct Config {
    /// New nodes per bin.
    pub bin_size: u64,
}

impl Default for Config {
    fn default() -> Self {
        Config { bin_size: 20 }
    }
}

/// One row of `bins.csv`.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Bin {
    /// Bin index from 0.
    pub bin: u64,
    /// Nodes at the end of the bin.
    pub nodes: u64,
    /// Samples so far.
    pub samples: u64,
    /// Valid samples so far.
    pub valid_samples: u64,
    /// Collision checks so far (samples and motions).
    pub checks: u64,
    /// Local-planner calls so far.
    pub edges_tried: u64,
    /// Edges in the graph.
    pub edges_added: u64,
    /// Connected components.
    pub components: u64,
    /// Nodes of the largest component.
    pub largest_component: u64,
    /// Witness queries solved at least once so far.
    pub queries_solved: u64,
    /// Log time at the end of the bin (ns under the wall clock, sequence under the logical one).
    pub log_time: u64,
}

/// What an analysis found.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    /// The log file.
    pub log: String,
    /// SHA-256 of the log file.
    pub log_sha256: String,
    /// The configuration used.
    pub config: Config,
    /// Planner name.
    pub planner: String,
    /// Problem name.
    pub problem: String,
    /// Seed.
    pub seed: u64,
    /// The log ended before its footer or without `/run/end`.
    pub truncated: bool,
    /// Rows, one per bin.
    pub bins: Vec<Bin>,
    /// Node count at which each witness query was first solved (null: never).
    pub queries_first_solved: BTreeMap<String, Option<u64>>,
    /// The run's `/run/end`, if present.
    pub run_end: Option<RunEnd>,
}

struct Dsu {
    parent: Vec<u64>,
    size: Vec<u64>,
    components: u64,
    largest: u64,
}

impl Dsu {
    fn add(&mut self) {
        self.parent.push(self.parent.len() as u64);
        self.size.push(1);
        self.components += 1;
        self.largest = self.largest.max(1);
    }
    fn find(&mut self, mut x: u64) -> u64 {
        while self.parent[x as usize] != x {
            let p = self.parent[x as usize];
            self.parent[x as usize] = self.parent[p as usize];
            x = p;
        }
        x
    }
    fn union(&mut self, a: u64, b: u64) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra == rb {
            return;
        }
        let (big, small) = if self.size[ra as usize] >= self.size[rb as usize] {
            (ra, rb)
        } else {
            (rb, ra)
        };
        self.parent[small as usize] = big;
        self.size[big as usize] += self.size[small as usize];
        self.largest = self.largest.max(self.size[big as usize]);
        self.components -= 1;
    }
}

fn close(
    cur: &mut Bin,
    dsu: &mut Dsu,
    solved: &BTreeMap<String, Option<u64>>,
    bins: &mut Vec<Bin>,
) {
    cur.components = dsu.components;
    cur.largest_component = dsu.largest;
    cur.queries_solved = solved.values().filter(|v| v.is_some()).count() as u64;
    bins.push(cur.clone());
    cur.bin += 1;
}

/// SHA-256 of a file, hex.
pub fn file_sha256(path: &Path) -> Result<String> {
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

/// Replays the log at `path`.
pub fn analyze(path: &Path, config: &Config) -> Result<Report> {
    if config.bin_size == 0 {
        return Err(Error::Log {
            path: path.into(),
            message: "bin_size must be at least 1".into(),
        });
    }
    let mut r = LogReader::open(path)?;
    let mut dsu = Dsu {
        parent: vec![],
        size: vec![],
        components: 0,
        largest: 0,
    };
    let mut cur = Bin::default();
    let mut bins = Vec::new();
    let mut first_solved: BTreeMap<String, Option<u64>> = BTreeMap::new();
    let mut run_end = None;
    let mut since_bin = 0;
    let node_err = |n: u64| Error::Log {
        path: path.into(),
        message: format!("edge names node {n}, which the log never added"),
    };
    while let Some(item) = r.next_item()? {
        match item {
            Item::End(e) => run_end = Some(e),
            Item::Event {
                event, log_time, ..
            } => {
                cur.log_time = log_time;
                match event {
                    Event::Sample(s) => {
                        cur.samples += 1;
                        cur.valid_samples += s.valid as u64;
                        cur.checks += s.checks;
                    }
                    Event::Node(n) => {
                        // A bin closes when the node after its last arrives, so each node's
                        // connection attempts fall in the node's own bin.
                        if since_bin == config.bin_size {
                            since_bin = 0;
                            close(&mut cur, &mut dsu, &first_solved, &mut bins);
                        }
                        if n.node != dsu.parent.len() as u64 {
                            return Err(Error::Log {
                                path: path.into(),
                                message: format!("node ids out of order at node {}", n.node),
                            });
                        }
                        dsu.add();
                        if let Some(p) = n.parent {
                            if p >= n.node {
                                return Err(node_err(p));
                            }
                        }
                        cur.nodes += 1;
                        since_bin += 1;
                    }
                    Event::Edge(e) => {
                        cur.edges_tried += 1;
                        cur.checks += e.checks;
                        if e.added {
                            let to = e.to.ok_or_else(|| Error::Log {
                                path: path.into(),
                                message: "added edge without a 'to' node".into(),
                            })?;
                            let n = dsu.parent.len() as u64;
                            if e.from >= n {
                                return Err(node_err(e.from));
                            }
                            if to >= n {
                                return Err(node_err(to));
                            }
                            dsu.union(e.from, to);
                            cur.edges_added += 1;
                        }
                    }
                    Event::Growth(_) => {}
                    Event::Query(q) => {
                        let e = first_solved.entry(q.name.clone()).or_insert(None);
                        if q.solved && e.is_none() {
                            *e = Some(q.nodes);
                        }
                    }
                }
            }
        }
    }
    // The last, possibly partial, bin describes the whole log.
    close(&mut cur, &mut dsu, &first_solved, &mut bins);
    if r.truncated {
        eprintln!("warning: {}: log is truncated (no footer or no /run/end); analysed up to its last complete chunk", path.display());
    }
    Ok(Report {
        log: path.display().to_string(),
        log_sha256: file_sha256(path)?,
        config: config.clone(),
        planner: r.start.planner.name.clone(),
        problem: r.start.problem.name.clone(),
        seed: r.start.seed,
        truncated: r.truncated,
        bins,
        queries_first_solved: first_solved,
        run_end,
    })
}

impl Report {
    /// Writes `bins.csv` and `summary.json` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let werr = |p: &Path, e: &dyn std::fmt::Display| Error::Report {
            path: p.into(),
            message: e.to_string(),
        };
        std::fs::create_dir_all(dir).map_err(|e| werr(dir, &e))?;
        let mut csv = String::from("bin,nodes,samples,valid_samples,valid_ratio,checks,edges_tried,edges_added,components,largest_component,queries_solved,log_time\n");
        for b in &self.bins {
            let ratio = if b.samples > 0 {
                b.valid_samples as f64 / b.samples as f64
            } else {
                0.0
            };
            csv.push_str(&format!(
                "{},{},{},{},{:.6},{},{},{},{},{},{},{}\n",
                b.bin,
                b.nodes,
                b.samples,
                b.valid_samples,
                ratio,
                b.checks,
                b.edges_tried,
                b.edges_added,
                b.components,
                b.largest_component,
                b.queries_solved,
                b.log_time
            ));
        }
        let p = dir.join("bins.csv");
        std::fs::write(&p, csv).map_err(|e| werr(&p, &e))?;
        let p = dir.join("summary.json");
        let mut json = serde_json::to_string_pretty(self).map_err(|e| werr(&p, &e))?;
        json.push('\n');
        std::fs::write(&p, json).map_err(|e| werr(&p, &e))?;
        Ok(())
    }

    /// The readable summary printed on stdout.
    pub fn summary_text(&self) -> String {
        let last = self.bins.last().cloned().unwrap_or_default();
        let mut s = format!(
            "{}: {} on {} (seed {}){}\n  nodes {}  edges {} of {} tried  components {} (largest {})\n  samples {} ({} valid)  collision checks {}\n",
            self.log, self.planner, self.problem, self.seed,
            if self.truncated { "  [TRUNCATED]" } else { "" },
            last.nodes, last.edges_added, last.edges_tried, last.components, last.largest_component,
            last.samples, last.valid_samples, last.checks
        );
        for (q, n) in &self.queries_first_solved {
            match n {
                Some(n) => s.push_str(&format!("  query {q}: first solved at {n} nodes\n")),
                None => s.push_str(&format!("  query {q}: not solved\n")),
            }
        }
        s
    }
}
