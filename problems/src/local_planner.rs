//! The straight-line local planner, checked by binary subdivision.

use crate::cspace::Interpolator;
use crate::rigid_motion::RigidSteps;
pub use crate::validity::Motion;
use crate::validity::{MotionValidator, StateValidity};

/// Collision checks between two questions of [`LocalPlanner::check_until`]'s `stop`: a
/// heavy mesh's check takes tens of microseconds, so a stop is seen within milliseconds, and
/// the question (an atomic load, a clock read) costs nothing beside the checks.
pub const STOP_POLL_CHECKS: u64 = 256;

/// How the configurations along a motion are produced.
enum Walk<'a> {
    /// A rigid robot between in-bounds endpoints: placed straight from the step index.
    Rigid(RigidSteps),
    /// Anything else: configurations interpolated, then placed by the checker.
    Path(Interpolator<'a>),
}

/// Straight line in C-space, intermediate configurations checked midpoint first
/// (binary subdivision), so a blocked motion is usually found after few checks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalPlanner {
    /// Largest workspace displacement (bound from [`crate::cspace::CSpace::motion_extent`])
    /// between two consecutive checked configurations.
    pub resolution: f64,
}

impl LocalPlanner {
    /// Name written to logs.
    pub const NAME: &'static str = "straight-line";

    /// Number of segments the motion from `a` to `b` is cut into.
    pub fn segments<V: StateValidity + ?Sized>(&self, problem: &V, a: &[f64], b: &[f64]) -> usize {
        let ext = problem.cspace().motion_extent(a, b);
        ((ext / self.resolution).ceil() as usize).max(1)
    }

    /// Checks the motion from `a` to `b`; the endpoints are taken as already checked.
    pub fn check<V: StateValidity + ?Sized>(&self, problem: &V, a: &[f64], b: &[f64]) -> Motion {
        self.check_motion(problem, a, b)
    }

    /// [`LocalPlanner::check`], asking `stop` every [`STOP_POLL_CHECKS`] collision checks
    /// whether to give up: a motion can take up to a million steps of a heavy mesh, and an
    /// interrupt or a time limit must not wait for it. `Err` holds the abandoned motion's
    /// figures so far (`success` false: it was not shown free).
    pub fn check_until<V: StateValidity + ?Sized>(
        &self,
        problem: &V,
        a: &[f64],
        b: &[f64],
        mut stop: impl FnMut() -> bool,
    ) -> Result<Motion, Motion> {
        let cs = problem.cspace();
        let length = cs.distance(a, b);
        let n = self.segments(problem, a, b);
        let mut checks = 0;
        // Breadth-first over index intervals: midpoints of the coarsest intervals first.
        let mut queue = std::collections::VecDeque::new();
        queue.push_back((0usize, n));
        let mut q = Vec::with_capacity(a.len());
        // Between in-bounds endpoints every point is in bounds too (boxes are convex, slerp
        // stays unit), so only collisions need checking.
        let inside = cs.in_bounds(a) && cs.in_bounds(b);
        // A rigid robot between in-bounds endpoints is placed straight from the step index.
        let mut walk = if inside && problem.is_rigid() {
            Walk::Rigid(RigidSteps::new(cs, a, b, n))
        } else {
            Walk::Path(cs.interpolator(a, b))
        };
        let failed = |checks| Motion {
            success: false,
            checks,
            length,
        };
        while let Some((lo, hi)) = queue.pop_front() {
            if hi - lo < 2 {
                continue;
            }
            if checks % STOP_POLL_CHECKS == STOP_POLL_CHECKS - 1 && stop() {
                return Err(failed(checks));
            }
            let mid = (lo + hi) / 2;
            checks += 1;
            let ok = match &mut walk {
                Walk::Rigid(st) => problem.rigid_free(&st.pose(mid)),
                Walk::Path(path) => {
                    path.at(mid as f64 / n as f64, &mut q);
                    if inside {
                        problem.collision_free(&q)
                    } else {
                        problem.is_valid(&q)
                    }
                }
            };
            if !ok {
                return Ok(failed(checks));
            }
            queue.push_back((lo, mid));
            queue.push_back((mid, hi));
        }
        Ok(Motion {
            success: true,
            checks,
            length,
        })
    }
}

/// The straight-line local planner on any state validity checker.
impl MotionValidator for LocalPlanner {
    fn check_motion_until<V: StateValidity + ?Sized>(
        &self,
        states: &V,
        a: &[f64],
        b: &[f64],
        stop: impl FnMut() -> bool,
    ) -> Result<Motion, Motion> {
        self.check_until(states, a, b, stop)
    }
}
