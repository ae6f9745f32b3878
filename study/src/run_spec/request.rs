//! A run as a user writes it (`record`'s flags, a sweep manifest's run): names and strings,
//! turned into a checked [`RunSpec`] by [`RunRequest::spec`], with the defaults both apply.
//! Errors name `record`'s flags, the spelling users see first; a manifest's values are checked
//! with its own names when it is parsed.

use super::{phases, split_sets, RunOutcome, RunSpec, STOP_AT_NODE_CAP};
use crate::error::{Error, Result};
use planscope_analyzer::config::Config;
use planscope_recorder::planners::{self, params::parse_assignment, PlannerInfo, RunConfig};
use planscope_recorder::record::Compression;
use planscope_recorder::Problem;
use planscope_schemas::{Clock, Stage, StopReason};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, OnceLock};
use std::time::Duration;

/// Nodes a run stops at when it is given no stop rule (and no stage to stop at).
pub const DEFAULT_NODES: u64 = 500;

/// When a run stops (any rule that is met stops it).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stop {
    /// Nodes in the roadmap.
    pub nodes: Option<u64>,
    /// Planner iterations.
    pub iterations: Option<u64>,
    /// Seconds of planning.
    pub time: Option<f64>,
    /// Every witness query solved.
    #[serde(default)]
    pub until_solved: bool,
}

impl Stop {
    /// No rule given.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_none()
            && self.iterations.is_none()
            && self.time.is_none()
            && !self.until_solved
    }
}

/// One run, unchecked.
#[derive(Debug, Clone)]
pub struct RunRequest {
    /// The first (or only) planner.
    pub planner: String,
    /// The planners that follow it at `switch_at`, in order.
    pub then: Vec<String>,
    /// Seed of the run's ChaCha8 RNG.
    pub seed: u64,
    /// Stop rules; none given: [`DEFAULT_NODES`] nodes, or [`STOP_AT_NODE_CAP`] with `stop_at`.
    pub stop: Stop,
    /// `key=value` assignments: dotted keys configure the live analysis, the others the
    /// planners ([`split_sets`]).
    pub sets: Vec<String>,
    /// Stop when this stage's crossing fires.
    pub stop_at: Option<String>,
    /// Switch to the next of `then` when this stage's crossing fires.
    pub switch_at: Option<String>,
    /// Analyze live even when nothing reads the analysis.
    pub live: bool,
    /// The live analysis' configuration file (`analyze --config`).
    pub config: Option<PathBuf>,
    /// How `log_time` is stamped.
    pub clock: Clock,
    /// Witness queries are tried every this many new nodes.
    pub query_every: u64,
    /// How the log's chunks are compressed.
    pub compression: Compression,
}

impl RunRequest {
    /// A run of `planner` with seed 1 and every other setting at `record`'s default.
    pub fn new(planner: impl Into<String>) -> RunRequest {
        RunRequest {
            planner: planner.into(),
            then: Vec::new(),
            seed: 1,
            stop: Stop::default(),
            sets: Vec::new(),
            stop_at: None,
            switch_at: None,
            live: false,
            config: None,
            clock: Clock::Wall,
            query_every: 20,
            compression: Compression::Lz4,
        }
    }

    fn stage(flag: &str, name: &Option<String>) -> Result<Option<Stage>> {
        name.as_deref()
            .map(|s| {
                Stage::from_name(s).ok_or_else(|| {
                    Error::Usage(format!(
                        "{flag} {s}: not a learning stage crossing ({})",
                        Stage::names_with_aliases()
                    ))
                })
            })
            .transpose()
    }

    fn infos(&self) -> Result<Vec<&'static PlannerInfo>> {
        let mut infos = vec![planners::planner(&self.planner)?];
        for name in &self.then {
            infos.push(
                planners::planner(name.trim()).map_err(|e| Error::Usage(format!("--then: {e}")))?,
            );
        }
        Ok(infos)
    }

    /// Checks everything that does not need the problem (stages, planners, the time limit,
    /// the analysis configuration) and returns the analysis configuration: call it before
    /// loading a problem, so a bad flag is said first.
    pub fn check(&self) -> Result<Config> {
        if let Some(t) = self.stop.time {
            planners::check_time_limit(t).map_err(|e| Error::Usage(format!("--time {e}")))?;
        }
        let stop_at = Self::stage("--stop-at", &self.stop_at)?;
        let switch_at = Self::stage("--switch-at", &self.switch_at)?;
        let infos = self.infos()?;
        let (analysis_sets, _) = split_sets(&self.sets);
        let live = self.live
            || stop_at.is_some()
            || switch_at.is_some()
            || infos.iter().any(|i| i.uses_live);
        if !live && (self.config.is_some() || !analysis_sets.is_empty()) {
            return Err(Error::Usage(
                "--config and dotted --set keys configure the live analysis: add --live, --stop-at or --switch-at"
                    .into(),
            ));
        }
        Ok(Config::load(self.config.as_deref(), &analysis_sets)?)
    }

    /// The run on `problem`, checked ([`RunSpec::check`]); `interrupt` stops planning when set.
    pub fn spec<'p>(
        &self,
        problem: &'p Problem,
        interrupt: Option<Arc<AtomicBool>>,
    ) -> Result<RunSpec<'p>> {
        let analysis = self.check()?;
        let stop_at = Self::stage("--stop-at", &self.stop_at)?;
        let (_, planner_sets) = split_sets(&self.sets);
        let overrides = planner_sets
            .iter()
            .map(|s| parse_assignment(s))
            .collect::<std::result::Result<Vec<_>, _>>()?;
        let s = &self.stop;
        let max_nodes = match (s.is_empty(), stop_at) {
            (true, Some(_)) => Some(STOP_AT_NODE_CAP),
            (true, None) => Some(DEFAULT_NODES),
            (false, _) => s.nodes,
        };
        let spec = RunSpec {
            problem,
            phases: phases(problem, &self.infos()?, &overrides)?,
            switch_at: Self::stage("--switch-at", &self.switch_at)?,
            stop_at,
            live: self.live,
            analysis,
            cfg: RunConfig {
                seed: self.seed,
                max_nodes,
                max_iterations: s.iterations,
                max_time: s.time.map(Duration::from_secs_f64),
                stop_when_solved: s.until_solved,
                query_every: self.query_every.max(1),
                interrupt,
                timing: self.clock == Clock::Wall,
                progress: None,
                first_solution: Some(Arc::new(OnceLock::new())),
            },
            clock: self.clock,
            compression: self.compression,
        };
        spec.check()?;
        Ok(spec)
    }
}

/// Refuses `out` when writing it would replace an input: the problem given as `problem_arg`
/// (a bundled name names no file) or one of its mesh files, a folder or a device.
pub fn check_output(problem_arg: &str, problem: &Problem, out: &Path) -> Result<()> {
    let main = Path::new(problem_arg);
    let dir = main.parent().unwrap_or(Path::new("."));
    let inputs: Vec<PathBuf> = std::iter::once(main.to_path_buf())
        .chain(problem.files.files.keys().map(|n| dir.join(n)))
        .collect();
    let inputs: Vec<&Path> = inputs.iter().map(PathBuf::as_path).collect();
    planscope_recorder::problems::files::check_output(out, &inputs)
        .map_err(|e| Error::Usage(format!("-o {}: {e}", out.display())))
}

impl RunOutcome {
    /// What `record` says when the run of `spec` ended (`elapsed`: its wall time, used when
    /// the log has no clock), a line each: the counts and stop reason, then what the switch and
    /// stop stages did.
    pub fn describe(&self, spec: &RunSpec<'_>, elapsed: Duration) -> Vec<String> {
        let (end, c) = (&self.end, &self.end.counts);
        let seconds = end
            .time
            .total_ns
            .map_or(elapsed.as_secs_f64(), |ns| ns as f64 * 1e-9);
        let first = spec.cfg.first_solution.as_ref().and_then(|f| f.get());
        let solved = match first {
            Some(f) => format!(
                "solved (first solution at {:.3} s, {} nodes, {} checks)",
                f.elapsed.as_secs_f64(),
                f.nodes,
                f.checks
            ),
            None if spec.problem.queries.is_empty() => "no queries".into(),
            None => "not solved".into(),
        };
        let name = spec
            .phases
            .iter()
            .map(|p| p.info.name)
            .collect::<Vec<_>>()
            .join(">");
        let reason = word(&end.stop_reason);
        let mut lines = vec![format!(
            "{name} on {}: {solved}; {seconds:.3} s, {} nodes, {} edges ({} tried), {} samples, {} checks; \
             stopped on {reason}",
            spec.problem.name, c.nodes, c.edges_added, c.edges, c.samples, c.checks,
        )];
        let started = self.phases_started;
        if let Some(stage) = spec.switch_at {
            if started < spec.phases.len() {
                lines.push(format!(
                    "switch-at {stage}: not reached in phase {} ({}); {} of {} phases ran",
                    started - 1,
                    spec.phases[started - 1].info.name,
                    started,
                    spec.phases.len()
                ));
            }
        }
        if let Some(stage) = spec.stop_at {
            lines.push(match &self.decision {
                Some(d) => format!(
                    "stop-at {stage}: started at bin {} ({} nodes; t = {}), decided at {} nodes",
                    d.bin, d.nodes, d.threshold, d.nodes_at_decision
                ),
                None => format!(
                    "stop-at {stage}: not reached; the run ended on its other stop rule ({reason})"
                ),
            });
        }
        lines
    }

    /// Whether the run was interrupted (its log is finished, with that stop reason).
    pub fn interrupted(&self) -> bool {
        self.end.stop_reason == StopReason::Interrupted
    }
}

/// A serde enum's name as written in the log (`nodes`, `until-solved`, ...).
pub fn word<T: Serialize + std::fmt::Debug>(x: &T) -> String {
    serde_json::to_value(x)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_else(|| format!("{x:?}").to_lowercase())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_records_and_bad_requests_say_their_flag() {
        let p = Problem::open("planar-box").unwrap();
        let spec = RunRequest::new("basic-prm").spec(&p, None).unwrap();
        assert_eq!(spec.cfg.max_nodes, Some(DEFAULT_NODES));
        let at = RunRequest {
            stop_at: Some("t_lw".into()),
            ..RunRequest::new("basic-prm")
        };
        assert_eq!(
            at.spec(&p, None).unwrap().cfg.max_nodes,
            Some(STOP_AT_NODE_CAP)
        );
        let given = RunRequest {
            stop_at: Some("t_lw".into()),
            stop: Stop {
                iterations: Some(7),
                ..Stop::default()
            },
            ..RunRequest::new("basic-prm")
        };
        let cfg = given.spec(&p, None).unwrap().cfg;
        assert_eq!((cfg.max_nodes, cfg.max_iterations), (None, Some(7)));
        for (r, says) in [
            (
                RunRequest {
                    sets: vec!["stages.window=3".into()],
                    ..RunRequest::new("basic-prm")
                },
                "add --live",
            ),
            (
                RunRequest {
                    stop_at: Some("soon".into()),
                    ..RunRequest::new("basic-prm")
                },
                "--stop-at soon",
            ),
            (
                RunRequest {
                    then: vec!["nope".into()],
                    switch_at: Some("t_hg".into()),
                    ..RunRequest::new("basic-prm")
                },
                "--then",
            ),
            (
                RunRequest {
                    then: vec!["obprm".into()],
                    ..RunRequest::new("basic-prm")
                },
                "--switch-at",
            ),
        ] {
            let e = r.spec(&p, None).unwrap_err().to_string();
            assert!(e.contains(says), "{e}");
        }
    }
}
