//! Sweep manifests: many runs (problems x planners with parameter sets x seeds) described in one
//! TOML file, expanded into a fixed, ordered list of runs, each with a seed derived from the
//! manifest and the run's coordinates alone, so that any run can be repeated by itself.
//!
//! ```toml
//! name = "windows"
//! seeds = 4                 # runs per (problem, planner, parameters)
//! seed = 1                  # base the run seeds are derived from
//! query_every = 20          # witness queries every this many nodes
//! logical_clock = false     # true: byte-identical reruns, no modeling times
//! [stop]
//! nodes = 1000
//! [[group]]
//! problems = ["rigid-windows"]
//! planners = ["basic-prm", { name = "obprm", label = "d2", set = { d = 2.0 } }]
//! # seeds, stop and query_every may be set per group too
//! [[group]]
//! problems = ["rigid-walls"]
//! stop_at = "learning-decay"      # record --stop-at (a 20,000-node cap without [stop])
//! switch_at = "learning-decay"    # record --switch-at: each planner entry's `then` follows it
//! planners = [{ name = "basic-prm", then = ["obprm"] }]
//! ```

mod execute;
pub mod slurm;
pub use execute::{execute, stale, RunDone};

use crate::error::{Error, Result};
use planscope_recorder::planners::{self, PlannerInfo};
use planscope_recorder::Problem;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Seeds a manifest group may ask for: each is a run, and a sweep lists its runs before any
/// starts (even with `--dry-run`).
pub const MAX_SEEDS: u32 = 10_000;

pub use crate::run_spec::Stop;

/// A planner entry of a group: a bare name, or a name with a label and parameter overrides.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
enum PlannerEntry {
    Name(String),
    Full(PlannerSpec),
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlannerSpec {
    name: String,
    label: Option<String>,
    #[serde(default)]
    set: BTreeMap<String, toml::Value>,
    /// The planners that follow it at the group's `switch_at` (record's `--then`).
    #[serde(default)]
    then: Vec<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct GroupSpec {
    problems: Vec<String>,
    planners: Vec<PlannerEntry>,
    seeds: Option<u32>,
    stop: Option<Stop>,
    query_every: Option<u64>,
    /// Stop each run when this stage starts (record's `--stop-at`).
    stop_at: Option<String>,
    /// Switch planners when this stage starts (record's `--switch-at`).
    switch_at: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ManifestSpec {
    name: String,
    #[serde(default = "one")]
    seeds: u32,
    #[serde(default = "one_u64")]
    seed: u64,
    query_every: Option<u64>,
    stop: Option<Stop>,
    #[serde(default)]
    logical_clock: bool,
    group: Vec<GroupSpec>,
}

fn one() -> u32 {
    1
}

fn one_u64() -> u64 {
    1
}

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepRun {
    /// Position in the sweep (shards split on it).
    pub index: usize,
    /// Name built from the run's coordinates; the log is `<id>.mcap`.
    pub id: String,
    /// Problem as the manifest names it (bundled name or path).
    pub problem: String,
    /// Planner name (the first phase's, in a switching run).
    pub planner: String,
    /// The planners that follow it at `switch_at`, in order.
    pub then: Vec<String>,
    /// Switch planners when this stage starts.
    pub switch_at: Option<String>,
    /// Stop when this stage starts.
    pub stop_at: Option<String>,
    /// Label of the parameter set, if the manifest gave one.
    pub label: Option<String>,
    /// Parameter overrides, `key=value`, sorted by key.
    pub set: Vec<String>,
    /// Which of the group's seeds (0-based).
    pub seed_index: u32,
    /// The derived seed.
    pub seed: u64,
    /// Stop rules.
    pub stop: Stop,
    /// Witness queries are tried every this many nodes.
    pub query_every: u64,
    /// Log with the logical clock (byte-identical reruns).
    pub logical_clock: bool,
}

impl SweepRun {
    /// The log's file name.
    pub fn log_name(&self) -> String {
        format!("{}.mcap", self.id)
    }

    /// The `planscope record` command line that repeats this run alone.
    pub fn command(&self, problem_path: &str, out: &Path) -> String {
        let mut c = format!(
            "planscope record --problem {} --planner {} --seed {} --query-every {}",
            problem_path, self.planner, self.seed, self.query_every
        );
        if let Some(n) = self.stop.nodes {
            c += &format!(" --nodes {n}");
        }
        if let Some(n) = self.stop.iterations {
            c += &format!(" --iterations {n}");
        }
        if let Some(t) = self.stop.time {
            c += &format!(" --time {t}");
        }
        if self.stop.until_solved {
            c += " --until-solved";
        }
        if self.logical_clock {
            c += " --clock logical";
        }
        if let Some(s) = &self.switch_at {
            c += &format!(" --switch-at {s} --then {}", self.then.join(","));
        }
        if let Some(s) = &self.stop_at {
            c += &format!(" --stop-at {s}");
        }
        for s in &self.set {
            c += &format!(" --set {s}");
        }
        c += &format!(" -o {}", out.join(self.log_name()).display());
        c
    }
}

/// A parsed, checked manifest.
#[derive(Debug)]
pub struct Manifest {
    /// The sweep's name.
    pub name: String,
    /// The manifest file.
    pub path: PathBuf,
    /// SHA-256 of the manifest file.
    pub sha256: String,
    /// Every run, in order.
    pub runs: Vec<SweepRun>,
    /// Each problem the runs name, loaded once, keyed as the runs name it, with the path a
    /// command line would use.
    pub problems: BTreeMap<String, (String, Problem)>,
}

impl Manifest {
    /// Reads `path` and checks every problem, planner and parameter before any run starts;
    /// all errors found are reported together.
    pub fn load(path: &Path) -> Result<Manifest> {
        let text = planscope_recorder::problems::files::read_toml_text(path)
            .map_err(|e| Error::io(path, e))?;
        let bytes = text.as_bytes().to_vec();
        let spec: ManifestSpec = toml::from_str(&text)
            .map_err(|e| Error::Manifest(path.into(), vec![e.to_string().trim().to_string()]))?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let mut errors = Vec::new();
        let mut problems = BTreeMap::new();
        if spec.group.is_empty() {
            errors.push("no [[group]]: nothing to run".to_string());
        }
        if spec.name.is_empty() || !spec.name.chars().all(safe_char) {
            errors.push(format!(
                "name '{}': use letters, digits, '-', '_' and '.' only",
                spec.name
            ));
        }
        let mut runs = Vec::new();
        let mut ids = BTreeMap::new();
        for (gi, g) in spec.group.iter().enumerate() {
            let at = format!("group {}", gi + 1);
            let seeds = g.seeds.unwrap_or(spec.seeds);
            if seeds == 0 {
                errors.push(format!("{at}: seeds = 0: no runs"));
            }
            if seeds > MAX_SEEDS {
                errors.push(format!(
                    "{at}: seeds = {seeds}: at most {MAX_SEEDS} a group"
                ));
                continue;
            }
            let mut stop = g
                .stop
                .clone()
                .or_else(|| spec.stop.clone())
                .unwrap_or_default();
            for (key, name) in [("stop_at", &g.stop_at), ("switch_at", &g.switch_at)] {
                if let Some(n) = name {
                    if planscope_schemas::Stage::from_name(n).is_none() {
                        errors.push(format!(
                            "{at}: {key} = \"{n}\": not a learning stage ({})",
                            planscope_schemas::Stage::names_with_aliases()
                        ));
                    }
                }
            }
            if stop.is_empty() && g.stop_at.is_some() {
                // As `record --stop-at` with no other rule.
                stop.nodes = Some(crate::run_spec::STOP_AT_NODE_CAP);
            }
            if stop.is_empty() {
                errors.push(format!(
                    "{at}: no stop rule (give [stop] nodes, iterations, time or until_solved)"
                ));
            }
            if let Some(t) = stop.time {
                if let Err(e) = planners::check_time_limit(t) {
                    errors.push(format!("{at}: stop.time = {e}"));
                }
            }
            if g.problems.is_empty() || g.planners.is_empty() {
                errors.push(format!("{at}: needs at least one problem and one planner"));
            }
            for pname in &g.problems {
                if !problems.contains_key(pname) {
                    let shown = if planscope_recorder::problems::problem::bundled_names()
                        .contains(&pname.as_str())
                    {
                        pname.clone()
                    } else {
                        dir.join(pname).display().to_string()
                    };
                    match Problem::open(&shown) {
                        Ok(p) => {
                            problems.insert(pname.clone(), (shown, p));
                        }
                        Err(e) => {
                            errors.push(format!("{at}: problem '{pname}': {e}"));
                            continue;
                        }
                    }
                }
                let Some((_, problem)) = problems.get(pname) else {
                    continue;
                };
                for entry in &g.planners {
                    let (name, label, set, then) = match entry {
                        PlannerEntry::Name(n) => (n.clone(), None, BTreeMap::new(), Vec::new()),
                        PlannerEntry::Full(s) => (
                            s.name.clone(),
                            s.label.clone(),
                            s.set.clone(),
                            s.then.clone(),
                        ),
                    };
                    let set: Vec<(String, String)> = set
                        .iter()
                        .map(|(k, v)| (k.clone(), value_text(v)))
                        .collect();
                    if let Err(e) = check_planner(&name, &then, g, problem, &set) {
                        errors.push(format!("{at}: problem '{pname}': {e}"));
                        continue;
                    }
                    if let Some(l) = &label {
                        if l.is_empty() || !l.chars().all(safe_char) {
                            errors.push(format!(
                                "{at}: label '{l}': use letters, digits, '-', '_' and '.' only"
                            ));
                            continue;
                        }
                    }
                    for s in 0..seeds {
                        let base = format!(
                            "{}__{}{}{}",
                            problem_key(pname),
                            name,
                            then.iter()
                                .map(|t| format!("_then_{t}"))
                                .collect::<String>(),
                            label.as_ref().map(|l| format!("-{l}")).unwrap_or_default()
                        );
                        let id = format!("{base}__s{s:02}");
                        if let Some(prev) = ids.insert(id.clone(), at.clone()) {
                            errors.push(format!(
                                "{at}: run {id} also comes from {prev}: give the planner a label"
                            ));
                            continue;
                        }
                        runs.push(SweepRun {
                            index: runs.len(),
                            seed: derive_seed(spec.seed, &base, s),
                            id,
                            problem: pname.clone(),
                            planner: name.clone(),
                            then: then.clone(),
                            switch_at: g.switch_at.clone(),
                            stop_at: g.stop_at.clone(),
                            label: label.clone(),
                            set: set.iter().map(|(k, v)| format!("{k}={v}")).collect(),
                            seed_index: s,
                            stop: stop.clone(),
                            query_every: g.query_every.or(spec.query_every).unwrap_or(20).max(1),
                            logical_clock: spec.logical_clock,
                        });
                    }
                }
            }
        }
        if !errors.is_empty() {
            return Err(Error::Manifest(path.into(), errors));
        }
        Ok(Manifest {
            name: spec.name,
            path: path.into(),
            sha256: hex(&Sha256::digest(&bytes)),
            runs,
            problems,
        })
    }

    /// The runs of shard `i` of `n` (0-based): every `n`-th run from `i`.
    pub fn shard(&self, i: usize, n: usize) -> impl Iterator<Item = &SweepRun> {
        self.runs.iter().filter(move |r| n == 0 || r.index % n == i)
    }

    /// The problem of `run`, and its path as a command line names it.
    pub fn problem(&self, run: &SweepRun) -> Option<(&str, &Problem)> {
        self.problems
            .get(&run.problem)
            .map(|(s, p)| (s.as_str(), p))
    }

    /// `manifest.json`: every run with its seed and the command that repeats it. It holds
    /// nothing that differs between invocations, so shards writing it at once agree.
    pub fn to_json(&self, out: &Path) -> String {
        let runs: Vec<_> = self
            .runs
            .iter()
            .map(|r| {
                let cmd = self
                    .problem(r)
                    .map(|(p, _)| r.command(p, out))
                    .unwrap_or_default();
                let mut j = serde_json::json!({
                    "index": r.index,
                    "id": r.id,
                    "log": r.log_name(),
                    "problem": r.problem,
                    "planner": r.planner,
                    "label": r.label,
                    "set": r.set,
                    "seed_index": r.seed_index,
                    "seed": r.seed,
                    "stop": r.stop,
                    "query_every": r.query_every,
                    "command": cmd,
                });
                // Only a switching or stopping run has these, so other manifests' files stay
                // as they were.
                if let Some(o) = j.as_object_mut() {
                    if let Some(at) = &r.switch_at {
                        o.insert("switch_at".into(), at.as_str().into());
                        o.insert("then".into(), r.then.clone().into());
                    }
                    if let Some(at) = &r.stop_at {
                        o.insert("stop_at".into(), at.as_str().into());
                    }
                }
                j
            })
            .collect();
        let doc = serde_json::json!({
            "name": self.name,
            "manifest": self.path.display().to_string(),
            "manifest_sha256": self.sha256,
            "runs": runs,
        });
        let mut s = serde_json::to_string_pretty(&doc).unwrap_or_default();
        s.push('\n');
        s
    }
}

/// Checks a planner entry (with the planners that follow it) on a problem as `record` would:
/// names, parameters, phases that can follow each other, a switch stage for `then`.
fn check_planner(
    name: &str,
    then: &[String],
    g: &GroupSpec,
    problem: &Problem,
    set: &[(String, String)],
) -> Result<()> {
    let infos = std::iter::once(name)
        .chain(then.iter().map(String::as_str))
        .map(|n| Ok(planners::planner(n)?))
        .collect::<Result<Vec<&'static PlannerInfo>>>()?;
    if then.is_empty() != g.switch_at.is_none() {
        return Err(Error::Usage(format!(
            "planner {name}: switch_at needs planners to switch to (then = [...]) and then needs switch_at"
        )));
    }
    let phases = crate::run_spec::phases(problem, &infos, set)?;
    if g.switch_at.is_some() {
        planners::check_phases(&phases, problem)?;
    } else {
        planners::check_applicable(infos[0], problem)?;
    }
    Ok(())
}

fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

fn safe_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.')
}

/// A file-name-safe key for a problem: the bundled name, or the file stem of a path.
fn problem_key(name: &str) -> String {
    let stem = Path::new(name)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| name.to_string());
    stem.chars()
        .map(|c| if safe_char(c) { c } else { '_' })
        .collect()
}

/// The seed of run `index` of the runs named `base`: a hash of the manifest's base seed and the
/// run's coordinates, so adding or removing other runs never changes it.
fn derive_seed(base_seed: u64, base: &str, index: u32) -> u64 {
    let mut h = Sha256::new();
    h.update(b"planscope-sweep\0");
    h.update(base_seed.to_le_bytes());
    h.update(base.as_bytes());
    h.update(index.to_le_bytes());
    let d = h.finalize();
    let mut b = [0u8; 8];
    b.copy_from_slice(&d[..8]);
    u64::from_le_bytes(b)
}

fn hex(b: &[u8]) -> String {
    b.iter().map(|x| format!("{x:02x}")).collect()
}

/// Parses `I/N` (0 <= I < N).
pub fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let bad = || Error::Usage(format!("--shard '{s}': expected I/N with 0 <= I < N"));
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let i: usize = i.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(text: &str) -> (tempfile::TempDir, PathBuf) {
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("sweep.toml");
        std::fs::write(&p, text).unwrap();
        (d, p)
    }

    #[test]
    fn expands_groups_and_derives_stable_seeds() {
        let (_d, p) = write(
            "name = \"t\"\nseeds = 2\n[stop]\nnodes = 50\n[[group]]\nproblems = [\"planar-point\"]\n\
             planners = [\"basic-prm\", { name = \"basic-prm\", label = \"k3\", set = { k = 3 } }]\n",
        );
        let m = Manifest::load(&p).unwrap();
        let ids: Vec<_> = m.runs.iter().map(|r| r.id.as_str()).collect();
        assert_eq!(
            ids,
            [
                "planar-point__basic-prm__s00",
                "planar-point__basic-prm__s01",
                "planar-point__basic-prm-k3__s00",
                "planar-point__basic-prm-k3__s01"
            ]
        );
        assert_eq!(m.runs[2].set, ["k=3"]);
        let seeds: std::collections::BTreeSet<_> = m.runs.iter().map(|r| r.seed).collect();
        assert_eq!(seeds.len(), 4, "every run has its own seed");
        // Adding a group before it does not change a run's seed.
        let (_d2, p2) = write(
            "name = \"t\"\nseeds = 2\n[stop]\nnodes = 50\n[[group]]\nproblems = [\"planar-box\"]\n\
             planners = [\"rrt-expand\"]\n[[group]]\nproblems = [\"planar-point\"]\n\
             planners = [\"basic-prm\"]\n",
        );
        let m2 = Manifest::load(&p2).unwrap();
        let again = m2.runs.iter().find(|r| r.id == m.runs[1].id).unwrap();
        assert_eq!(again.seed, m.runs[1].seed);
        assert_eq!(m2.shard(1, 2).map(|r| r.index).collect::<Vec<_>>(), [1, 3]);
    }

    #[test]
    fn lists_every_error_before_running() {
        let (_d, p) = write(
            "name = \"t\"\n[stop]\nnodes = 5\n[[group]]\nproblems = [\"planar-point\", \"nowhere\"]\n\
             planners = [\"basic-prm\", \"no-such\", { name = \"rrt-expand\", set = { zz = 1 } }]\n",
        );
        let e = Manifest::load(&p).unwrap_err().to_string();
        assert!(e.contains("nowhere"), "{e}");
        assert!(e.contains("unknown planner 'no-such'"), "{e}");
        assert!(e.contains("no parameter 'zz'"), "{e}");
    }

    #[test]
    fn rejects_missing_stop_unknown_keys_and_bad_shards() {
        let (_d, p) =
            write("name = \"t\"\n[[group]]\nproblems = [\"planar-point\"]\nplanners = [\"est\"]\n");
        assert!(Manifest::load(&p)
            .unwrap_err()
            .to_string()
            .contains("no stop rule"));
        let (_d, p) = write("name = \"t\"\nsede = 3\n[[group]]\nproblems = []\nplanners = []\n");
        assert!(Manifest::load(&p).unwrap_err().to_string().contains("sede"));
        assert_eq!(parse_shard("1/4").unwrap(), (1, 4));
        assert!(parse_shard("4/4").is_err());
        assert!(parse_shard("x").is_err());
    }
}
