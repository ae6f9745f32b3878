//! One recorded run: the `/run/start` description, the embedded problem, the planner run and
//! the log's finish.

use crate::error::Result;
use crate::planners::{self, Params, Planner, PlannerInfo, RunConfig, WithPlanner};
use crate::record::{Attachment, McapOptions, NullRecorder, RecordSummary, Recorder};
use crate::Problem;
use planscope_schemas as s;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::Path;

/// SHA-256 of bytes, hex.
pub fn sha256_hex(data: &[u8]) -> String {
    Sha256::digest(data)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The `/run/start` message of a run.
pub fn run_start(
    problem: &Problem,
    info: &PlannerInfo,
    params: &Params,
    seed: u64,
    clock: s::Clock,
) -> Result<s::RunStart> {
    let main = &problem.files.main;
    let text = problem
        .files
        .files
        .get(main)
        .map(Vec::as_slice)
        .unwrap_or_default();
    let cs = &problem.cspace;
    let diag = cs.translation_diagonal();
    let expansion_step = match info.step_param {
        Some(p) => Some(params.get(p)? * diag),
        None => None,
    };
    Ok(s::RunStart {
        schema_version: s::SCHEMA_VERSION.into(),
        planner: s::PlannerInfo {
            name: info.name.into(),
            params: params
                .0
                .iter()
                .map(|(k, v)| (k.clone(), serde_json::json!(v)))
                .collect(),
            expansion_step,
        },
        problem: s::ProblemInfo {
            name: problem.name.clone(),
            sha256: sha256_hex(text),
            attachment: format!("{}{main}", s::PROBLEM_ATTACHMENT_PREFIX),
            dof: cs.dof() as u32,
            dof_names: cs.coord_names(),
            bounds: cs.coord_bounds(),
            weights: cs.coord_weights(),
        },
        seed,
        local_planner: s::LocalPlannerInfo {
            name: planscope_problems::local_planner::LocalPlanner::NAME.into(),
            resolution: problem.local_planner.resolution,
        },
        distance: s::DistanceInfo {
            metric: cs.metric.name().into(),
            translation_weight: cs.metric.translation_weight,
            rotation_weight: cs.metric.rotation_weight,
        },
        software: s::Software {
            name: "planscope".into(),
            version: env!("CARGO_PKG_VERSION").into(),
        },
        clock,
        started_at: (clock == s::Clock::Wall).then(now_rfc3339),
        goal_region: problem.goal_region.as_ref().map(|g| s::GoalRegion {
            center: g.center.clone(),
            radius: g.radius,
        }),
        switch: None,
    })
}

/// The `/run/start` of a run that switches planners at stage `at` (`record --switch-at`):
/// `planner` names every phase's (`basic-prm>obprm`), its parameters are each phase's under
/// the phase planner's name (`obprm.k`) and `switch_at`, and `switch` lists the phases.
pub fn run_start_phases(
    problem: &Problem,
    phases: &[planners::PhasePlan],
    at: &str,
    seed: u64,
    clock: s::Clock,
) -> Result<s::RunStart> {
    let mut infos = Vec::with_capacity(phases.len());
    for p in phases {
        infos.push(run_start(problem, p.info, &p.params, seed, clock)?.planner);
    }
    let first = phases
        .first()
        .ok_or_else(|| crate::Error::Planner("a switching run needs at least one phase".into()))?;
    let mut start = run_start(problem, first.info, &first.params, seed, clock)?;
    start.planner = s::PlannerInfo {
        name: infos
            .iter()
            .map(|p| p.name.as_str())
            .collect::<Vec<_>>()
            .join(">"),
        params: infos
            .iter()
            .flat_map(|p| {
                p.params
                    .iter()
                    .map(move |(k, v)| (format!("{}.{k}", p.name), v.clone()))
            })
            .chain([("switch_at".to_string(), serde_json::json!(at))])
            .collect(),
        expansion_step: None,
    };
    start.switch = Some(s::Switch {
        at: at.into(),
        phases: infos,
    });
    Ok(start)
}

/// The problem's files as attachments.
pub fn attachments(problem: &Problem) -> Vec<Attachment> {
    problem
        .files
        .files
        .iter()
        .map(|(name, data)| Attachment {
            name: format!("{}{name}", s::PROBLEM_ATTACHMENT_PREFIX),
            media_type: match name.rsplit('.').next() {
                Some("toml") => "application/toml",
                Some("dae") => "model/vnd.collada+xml",
                Some("stl") => "model/stl",
                Some("obj") => "model/obj",
                _ => "text/plain",
            }
            .into(),
            data: data.clone(),
        })
        .collect()
}

/// Runs the registered planner `info` and writes its log to `out` (or runs it with the null
/// recorder when `out` is `None`).
pub fn record(
    problem: &Problem,
    info: &PlannerInfo,
    params: &Params,
    cfg: &RunConfig,
    clock: s::Clock,
    out: Option<&Path>,
) -> Result<(s::RunEnd, Option<RecordSummary>)> {
    record_with(
        problem,
        info,
        params,
        cfg,
        McapOptions::new().clock(clock),
        out,
    )
}

/// [`record`] with the log's settings given: `options` (its clock is the run's).
pub fn record_with(
    problem: &Problem,
    info: &PlannerInfo,
    params: &Params,
    cfg: &RunConfig,
    options: McapOptions,
    out: Option<&Path>,
) -> Result<(s::RunEnd, Option<RecordSummary>)> {
    struct Record<'a> {
        problem: &'a Problem,
        params: &'a Params,
        cfg: &'a RunConfig,
        options: McapOptions,
        out: Option<&'a Path>,
    }
    impl WithPlanner for Record<'_> {
        type Output = (s::RunEnd, Option<RecordSummary>);
        fn with<P: Planner>(self) -> Result<Self::Output> {
            let mut planner = P::from_params(self.params)?;
            record_planner_with(
                self.problem,
                &mut planner,
                self.params,
                self.cfg,
                self.options,
                self.out,
            )
        }
    }
    planners::dispatch(
        info.name,
        Record {
            problem,
            params,
            cfg,
            options,
            out,
        },
    )
}

/// Runs `planner` (registered or not: any [`Planner`]) with its `params` and writes its log to
/// `out`, or runs it with the null recorder when `out` is `None`. `params` are recorded in
/// `/run/start` as the planner's parameters.
pub fn record_planner<P: Planner>(
    problem: &Problem,
    planner: &mut P,
    params: &Params,
    cfg: &RunConfig,
    clock: s::Clock,
    out: Option<&Path>,
) -> Result<(s::RunEnd, Option<RecordSummary>)> {
    record_planner_with(
        problem,
        planner,
        params,
        cfg,
        McapOptions::new().clock(clock),
        out,
    )
}

/// [`record_planner`] with the log's settings given: `options` (its clock is the run's).
pub fn record_planner_with<P: Planner>(
    problem: &Problem,
    planner: &mut P,
    params: &Params,
    cfg: &RunConfig,
    options: McapOptions,
    out: Option<&Path>,
) -> Result<(s::RunEnd, Option<RecordSummary>)> {
    let info = &P::INFO;
    let clock = options.clock_of();
    let Some(out) = out else {
        let end = run_planner(planner, params, problem, cfg, clock, NullRecorder)?;
        return Ok((end, None));
    };
    planners::check_applicable(info, problem)?;
    let start = run_start(problem, info, params, cfg.seed, clock)?;
    let meta = log_metadata(problem, cfg, clock, &start);
    let mut rec = options.create(out, &start, &attachments(problem), meta)?;
    let end = planners::run_started(planner, problem, cfg, &start, &mut rec)?;
    let summary = rec.finish(end.clone())?;
    Ok((end, Some(summary)))
}

/// The `planscope` metadata record of a run's log: schema version, planner, problem, seed,
/// clock, software, stop rule and start time.
pub fn log_metadata(
    problem: &Problem,
    cfg: &RunConfig,
    clock: s::Clock,
    start: &s::RunStart,
) -> BTreeMap<String, String> {
    let mut meta = BTreeMap::new();
    meta.insert("schema_version".into(), s::SCHEMA_VERSION.into());
    meta.insert("planner".into(), start.planner.name.clone());
    meta.insert("problem".into(), problem.name.clone());
    meta.insert("seed".into(), cfg.seed.to_string());
    meta.insert(
        "clock".into(),
        serde_json::to_value(clock)
            .ok()
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_default(),
    );
    meta.insert(
        "software".into(),
        format!("planscope {}", env!("CARGO_PKG_VERSION")),
    );
    meta.insert(STOP_METADATA.into(), stop_rule(cfg));
    if let Some(t) = &start.started_at {
        meta.insert("started_at".into(), t.clone());
    }
    meta
}

/// The key of the `planscope` metadata record that holds the run's stop rule.
pub const STOP_METADATA: &str = "stop";

/// The stop rule of `cfg` as the log's metadata records it (JSON), so a sweep can tell a log
/// recorded under another rule from one of its own runs.
pub fn stop_rule(cfg: &RunConfig) -> String {
    serde_json::json!({
        "nodes": cfg.max_nodes,
        "iterations": cfg.max_iterations,
        "time_s": cfg.max_time.map(|t| t.as_secs_f64()),
        "until_solved": cfg.stop_when_solved,
        "query_every": cfg.query_every,
    })
    .to_string()
}

fn now_rfc3339() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let (days, rem) = ((secs / 86400) as i64, secs % 86400);
    // Civil-from-days (H. Hinnant), so no date crate is needed for one timestamp.
    let z = days + 719468;
    let era = z.div_euclid(146097);
    let doe = z - era * 146097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + (m <= 2) as i64;
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    )
}

/// Runs `planner` (with its resolved `params`) on `problem`, recording into `rec`; the run's
/// totals. `rec` sees [`Recorder::begin`] with the run's `/run/start` first and
/// [`Recorder::end`] last.
pub fn run_planner<P: Planner, R: Recorder>(
    planner: &mut P,
    params: &Params,
    problem: &Problem,
    cfg: &RunConfig,
    clock: s::Clock,
    rec: R,
) -> Result<s::RunEnd> {
    let start = run_start(problem, &P::INFO, params, cfg.seed, clock)?;
    planners::run_started(planner, problem, cfg, &start, rec)
}

/// Runs the registered planner `info` with `params` on `problem`, recording into `rec`.
pub fn run<R: Recorder>(
    info: &PlannerInfo,
    params: &Params,
    problem: &Problem,
    cfg: &RunConfig,
    rec: R,
) -> Result<s::RunEnd> {
    struct Run<'a, R> {
        params: &'a Params,
        problem: &'a Problem,
        cfg: &'a RunConfig,
        rec: R,
    }
    impl<R: Recorder> WithPlanner for Run<'_, R> {
        type Output = s::RunEnd;
        fn with<P: Planner>(self) -> Result<s::RunEnd> {
            let mut planner = P::from_params(self.params)?;
            let clock = s::Clock::Logical;
            run_planner(
                &mut planner,
                self.params,
                self.problem,
                self.cfg,
                clock,
                self.rec,
            )
        }
    }
    planners::dispatch(
        info.name,
        Run {
            params,
            problem,
            cfg,
            rec,
        },
    )
}
