//! One recorded run as `record` and sweep manifests describe it (ripgrep's flags -> HiArgs ->
//! run): the problem, the planners of its phases with their parameters, the stages it switches
//! or stops at, the live analysis, the stop rules and the clock. Built and checked before any
//! log is opened; [`RunSpec::run`] decides whether the analysis runs live.

use crate::error::{Error, Result};
use planscope_analyzer::config::Config;
use planscope_analyzer::live::{Decision, LiveAnalysis, LiveOptions};
use planscope_analyzer::metrics::offline::Offline;
use planscope_analyzer::replay::STOP_AT_METADATA;
use planscope_recorder::planners::{
    self, Params, PhasePlan, Planner, PlannerInfo, RunConfig, WithPlanner,
};
use planscope_recorder::record::{Compression, McapOptions, McapRecorder, RecordSummary, Tee};
use planscope_recorder::{session, Problem};
use planscope_schemas::{Clock, RunEnd, RunStart, Stage};
use std::path::Path;

mod request;
pub use request::{check_output, word, RunRequest, Stop, DEFAULT_NODES};

/// Nodes a run that stops at a stage is capped at when it has no other stop rule.
pub const STOP_AT_NODE_CAP: u64 = 20_000;

/// Everything one run needs.
#[derive(Debug, Clone)]
pub struct RunSpec<'p> {
    /// The problem.
    pub problem: &'p Problem,
    /// The planners in order with their parameters: one, or one per phase of a switching run.
    pub phases: Vec<PhasePlan>,
    /// A switching run: the next phase starts when this stage's crossing fires.
    pub switch_at: Option<Stage>,
    /// Stop when this stage's crossing fires (`--stop-at`).
    pub stop_at: Option<Stage>,
    /// Analyze live even when nothing reads the analysis while planning (`record --live`).
    pub live: bool,
    /// The live analysis' configuration (`analyze`'s keys).
    pub analysis: Config,
    /// Seed, stop rules, witness queries.
    pub cfg: RunConfig,
    /// How `log_time` is stamped.
    pub clock: Clock,
    /// How the log's chunks are compressed (`record --compression`).
    pub compression: Compression,
}

/// What a run gave.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    /// The run's end, as `/run/end` has it.
    pub end: RunEnd,
    /// The log's summary (`None`: nothing was written).
    pub summary: Option<RecordSummary>,
    /// What `--stop-at` decided, if it did.
    pub decision: Option<Decision>,
    /// Phases that started (1 for a run of one planner).
    pub phases_started: usize,
}

/// Splits `key=value` assignments: dotted keys (`stages.thresholds`) configure the analysis,
/// the others the planners (planner parameters never have a dot).
pub fn split_sets(sets: &[String]) -> (Vec<String>, Vec<String>) {
    sets.iter()
        .cloned()
        .partition(|s| s.split_once('=').is_some_and(|(k, _)| k.contains('.')))
}

/// The phases of a run of `infos` in order (one planner, or a switching run's), each with its
/// parameters resolved on `problem` from `sets`: with phases, a key applies to every phase
/// whose planner has it, and must belong to at least one of them.
pub fn phases(
    problem: &Problem,
    infos: &[&'static PlannerInfo],
    sets: &[(String, String)],
) -> Result<Vec<PhasePlan>> {
    if infos.len() > 1 {
        if let Some((k, _)) = sets.iter().find(|(k, _)| {
            !infos
                .iter()
                .any(|i| i.params.iter().any(|p| p.name == k.as_str()))
        }) {
            return Err(Error::Usage(format!(
                "--set {k}: none of the phases' planners has that parameter"
            )));
        }
    }
    infos
        .iter()
        .map(|i| {
            let mine: Vec<_> = sets
                .iter()
                .filter(|(k, _)| infos.len() == 1 || i.params.iter().any(|p| p.name == k.as_str()))
                .cloned()
                .collect();
            Ok(PhasePlan {
                info: i,
                params: Params::resolve(i.name, i.params, problem, &mine)?,
            })
        })
        .collect()
}

impl RunSpec<'_> {
    /// Whether the analysis runs while planning: asked for, needed to switch or stop at a
    /// stage, or read by a planner (`uses_live`).
    pub fn is_live(&self) -> bool {
        self.live
            || self.stop_at.is_some()
            || self.switch_at.is_some()
            || self.phases.iter().any(|p| p.info.uses_live)
    }

    /// Refuses what cannot run, before anything is recorded: no planner, phases without a
    /// switch stage (or the reverse), phases that cannot follow each other, a planner that
    /// does not apply to the problem, a live configuration the stop rule cannot use.
    pub fn check(&self) -> Result<()> {
        let first = self
            .phases
            .first()
            .ok_or_else(|| Error::Usage("a run needs a planner".into()))?;
        match (self.switch_at, self.phases.len()) {
            (Some(_), _) => planners::check_phases(&self.phases, self.problem)?,
            (None, 1) => planners::check_applicable(first.info, self.problem)?,
            (None, _) => {
                return Err(Error::Usage(
                    "planners to switch to (--then) need a stage to switch at (--switch-at)".into(),
                ))
            }
        }
        Ok(LiveAnalysis::check(
            &self.analysis,
            self.stop_at.map(Stage::index),
        )?)
    }

    /// The `/run/start` this run records.
    pub fn run_start(&self) -> Result<RunStart> {
        let first = self
            .phases
            .first()
            .ok_or_else(|| Error::Usage("a run needs a planner".into()))?;
        Ok(match self.switch_at {
            Some(at) => session::run_start_phases(
                self.problem,
                &self.phases,
                at.name(),
                self.cfg.seed,
                self.clock,
            )?,
            None => session::run_start(
                self.problem,
                first.info,
                &first.params,
                self.cfg.seed,
                self.clock,
            )?,
        })
    }

    /// The log's settings: the run's clock and compression.
    fn log(&self) -> McapOptions {
        McapOptions::new()
            .clock(self.clock)
            .compression(self.compression)
    }

    /// Records the run to `out` (`None`: nothing is written, the planner still runs).
    pub fn run(&self, out: Option<&Path>) -> Result<RunOutcome> {
        self.check()?;
        let first = &self.phases[0];
        let options = LiveOptions {
            config: self.analysis.clone(),
            stop_at: self.stop_at.map(Stage::index),
        };
        let (end, summary, decision, phases_started) = match (self.is_live(), self.switch_at) {
            (false, _) => {
                let (end, summary) = session::record_with(
                    self.problem,
                    first.info,
                    &first.params,
                    &self.cfg,
                    self.log(),
                    out,
                )?;
                (end, summary, None, 1)
            }
            (true, Some(at)) => record_phases(
                self.problem,
                &self.phases,
                at.index(),
                &self.cfg,
                self.log(),
                out,
                &options,
            )?,
            (true, None) => {
                let (end, summary, decision) = record(
                    self.problem,
                    first.info,
                    &first.params,
                    &self.cfg,
                    self.log(),
                    out,
                    &options,
                )?;
                (end, summary, decision, 1)
            }
        };
        Ok(RunOutcome {
            end,
            summary,
            decision,
            phases_started,
        })
    }
}

/// Records the registered planner `info` to `out` (`None`: nothing written) with the analysis
/// running live under
/// `analysis` (`stop_at`: stop when that [`Stage::ALL`] index starts). Returns the run's end, the
/// log's summary and the decision, if one was taken.
pub fn record(
    problem: &Problem,
    info: &PlannerInfo,
    params: &Params,
    cfg: &RunConfig,
    log: McapOptions,
    out: Option<&Path>,
    live: &LiveOptions,
) -> Result<(RunEnd, Option<RecordSummary>, Option<Decision>)> {
    struct Go<'a> {
        problem: &'a Problem,
        params: &'a Params,
        cfg: &'a RunConfig,
        log: McapOptions,
        out: Option<&'a Path>,
        live: &'a LiveOptions,
    }
    impl WithPlanner for Go<'_> {
        type Output = (RunEnd, Option<RecordSummary>, Option<Decision>);
        fn with<P: Planner>(self) -> planscope_recorder::Result<Self::Output> {
            let mut planner = P::from_params(self.params)?;
            record_planner_with(
                self.problem,
                &mut planner,
                self.params,
                self.cfg,
                self.log,
                self.out,
                self.live,
            )
            .map_err(|e| planscope_recorder::Error::Planner(e.to_string()))
        }
    }
    Ok(planners::dispatch(
        info.name,
        Go {
            problem,
            params,
            cfg,
            log,
            out,
            live,
        },
    )?)
}

/// [`record`] for any planner, registered or not.
pub fn record_planner<P: Planner>(
    problem: &Problem,
    planner: &mut P,
    params: &Params,
    cfg: &RunConfig,
    clock: Clock,
    out: Option<&Path>,
    options: &LiveOptions,
) -> Result<(RunEnd, Option<RecordSummary>, Option<Decision>)> {
    let log = McapOptions::new().clock(clock);
    record_planner_with(problem, planner, params, cfg, log, out, options)
}

/// [`record_planner`] with the log's settings given (its clock is the run's).
pub fn record_planner_with<P: Planner>(
    problem: &Problem,
    planner: &mut P,
    params: &Params,
    cfg: &RunConfig,
    log: McapOptions,
    out: Option<&Path>,
    options: &LiveOptions,
) -> Result<(RunEnd, Option<RecordSummary>, Option<Decision>)> {
    planners::check_applicable(&P::INFO, problem)?;
    let start = session::run_start(problem, &P::INFO, params, cfg.seed, log.clock_of())?;
    let reads = P::INFO.uses_live;
    let (end, summary, decision, _) =
        record_with(problem, &start, cfg, log, out, options, reads, |live| {
            Ok(planners::run_started(planner, problem, cfg, &start, live)?)
        })?;
    Ok((end, summary, decision))
}

/// Records a run that switches planners (`record --switch-at STAGE --then ...`): `phases` in
/// order, each until stage `at` (a [`Stage::ALL`] index) starts over its own bins, the last until
/// the run's stop rules (or `options.stop_at`). Also returns how many phases started.
pub fn record_phases(
    problem: &Problem,
    phases: &[PhasePlan],
    at: usize,
    cfg: &RunConfig,
    log: McapOptions,
    out: Option<&Path>,
    options: &LiveOptions,
) -> Result<(RunEnd, Option<RecordSummary>, Option<Decision>, usize)> {
    planners::check_phases(phases, problem)?;
    let clock = log.clock_of();
    let start = session::run_start_phases(problem, phases, Stage::ALL[at].name(), cfg.seed, clock)?;
    let reads = phases.iter().any(|p| p.info.uses_live);
    record_with(problem, &start, cfg, log, out, options, reads, |live| {
        Ok(planners::run_phases(phases, problem, cfg, &start, live)?)
    })
}

/// Runs `run` with the live analysis over a recorder that writes `out` (`None`: nothing
/// written, the folds still see every event, for overhead measurements), then finishes the log
/// with the decision's metadata. Everything that can refuse the run is checked before `out` is
/// opened, so a refused run leaves an existing file as it was.
#[allow(clippy::too_many_arguments)]
fn record_with(
    problem: &Problem,
    start: &RunStart,
    cfg: &RunConfig,
    log: McapOptions,
    out: Option<&Path>,
    options: &LiveOptions,
    read_live: bool,
    run: impl FnOnce(&mut Tee<Option<McapRecorder>, LiveAnalysis>) -> Result<RunEnd>,
) -> Result<(RunEnd, Option<RecordSummary>, Option<Decision>, usize)> {
    let config = options.config.for_run(start);
    LiveAnalysis::check(&config, options.stop_at)?;
    let rec = match out {
        Some(out) => Some(log.clone().create(
            out,
            start,
            &session::attachments(problem),
            session::log_metadata(problem, cfg, log.clock_of(), start),
        )?),
        None => None,
    };
    let offline = Offline::for_run(problem.clone(), start, &config);
    let live = LiveAnalysis::new(start, offline, &config, options.stop_at, read_live)?;
    let mut tee = Tee(rec, live);
    let end = run(&mut tee)?;
    let Tee(rec, live) = tee;
    let phases = live.phases();
    let config = live.config().clone();
    let (decision, broken) = live.finish();
    if let Some(b) = &broken {
        eprintln!("warning: the live analysis stopped: {b}");
    }
    let Some(rec) = rec else {
        return Ok((end, None, decision, phases));
    };
    let extra = decision
        .iter()
        .map(|d| (STOP_AT_METADATA.to_string(), d.metadata(&config)))
        .collect();
    let summary = rec.finish_with(end.clone(), extra)?;
    Ok((end, Some(summary), decision, phases))
}
