//! Runs that switch planners at a learning stage (`record --switch-at STAGE --then ...`, the
//! seed's Incremental Map Generation change of strategy, VIII.B.2): each phase is a roadmap
//! planner that plans on the roadmap the phases before it built, until the live analysis says
//! the stage has started over the phase's own bins; the last plans until the run's stop rules.

use super::{dispatch, Ctx, Params, Planner, PlannerInfo, RunConfig, WithPlanner};
use crate::error::{Error, Result};
use crate::record::Recorder;
use crate::Problem;
use planscope_schemas::{RunEnd, RunStart, StopReason};

/// One phase: a registered planner and its resolved parameters.
#[derive(Debug, Clone)]
pub struct PhasePlan {
    /// The planner.
    pub info: &'static PlannerInfo,
    /// Its parameters.
    pub params: Params,
}

/// Checks that `phases` can follow each other on `problem`: each applies to it, and each is a
/// roadmap planner (the roadmap is kept from phase to phase; a tree planner grows its own trees
/// from the start and goal, so it cannot take over a roadmap).
pub fn check_phases(phases: &[PhasePlan], problem: &Problem) -> Result<()> {
    if phases.len() < 2 {
        return Err(Error::Planner(
            "--switch-at needs at least one planner in --then".into(),
        ));
    }
    for (i, p) in phases.iter().enumerate() {
        super::check_applicable(p.info, problem)?;
        if p.info.grows_trees {
            let flag = if i == 0 { "--planner" } else { "--then" };
            return Err(Error::Planner(format!(
                "{flag} {}: a tree planner; a switching run keeps one roadmap from phase to \
                 phase, so every phase must be a roadmap planner (basic-prm, obprm, gauss-prm, \
                 bridge-test, maprm, visibility-prm)",
                p.info.name
            )));
        }
    }
    Ok(())
}

/// Runs `phases` in order with one [`Ctx`] (one RNG, one roadmap), recording into `rec`: a
/// `/run/phase` event opens each phase, and a phase that ends with [`StopReason::Stage`] hands
/// over to the next. `rec` must be a live-analysing recorder that asks for the stop at the
/// switch stage (the study crate's `Live`); with another, the first phase runs to the end.
pub fn run_phases<R: Recorder>(
    phases: &[PhasePlan],
    problem: &Problem,
    cfg: &RunConfig,
    start: &RunStart,
    mut rec: R,
) -> Result<RunEnd> {
    check_phases(phases, problem)?;
    rec.begin(start);
    let mut ctx = Ctx::new(problem, cfg, rec);
    let mut reason = StopReason::Nodes;
    for (i, p) in phases.iter().enumerate() {
        ctx.begin_phase(i as u32, p.info.name);
        reason = dispatch(
            p.info.name,
            InPhase {
                ctx: &mut ctx,
                params: &p.params,
            },
        )?;
        if reason != StopReason::Stage || i + 1 == phases.len() {
            break;
        }
    }
    Ok(ctx.finish(reason))
}

/// One phase's planner, planning in the run's [`Ctx`].
struct InPhase<'c, 'a, R: Recorder> {
    ctx: &'c mut Ctx<'a, R>,
    params: &'c Params,
}

impl<R: Recorder> WithPlanner for InPhase<'_, '_, R> {
    type Output = StopReason;
    fn with<P: Planner>(self) -> Result<StopReason> {
        let mut planner = P::from_params(self.params)?;
        Ok(planner.plan(self.ctx))
    }
}
