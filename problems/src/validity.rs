//! OMPL's two seams for what a planner may ask of a problem: whether a configuration is valid
//! ([`StateValidity`], OMPL's `StateValidityChecker`) and whether a motion is
//! ([`MotionValidator`], OMPL's `MotionValidator`). [`crate::Problem`] is a state validity
//! checker; the straight-line [`crate::local_planner::LocalPlanner`] is a motion validator over
//! any of them. Both return what they spent instead of counting it inside, so one problem is
//! shared by every thread that plans on it.

use crate::cspace::CSpace;
use parry3d_f64::math::Pose;

/// Result of checking one motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    /// Every checked intermediate configuration was valid.
    pub success: bool,
    /// Collision checks spent.
    pub checks: u64,
    /// Length of the motion in the C-space metric.
    pub length: f64,
}

/// Whether configurations of a C-space are valid.
pub trait StateValidity {
    /// The C-space the configurations belong to.
    fn cspace(&self) -> &CSpace;

    /// Whether the robot at `q`, taken as within bounds, is collision-free: one check.
    fn collision_free(&self, q: &[f64]) -> bool;

    /// Whether `q` is within bounds and collision-free (one check when within bounds).
    fn is_valid(&self, q: &[f64]) -> bool {
        self.cspace().in_bounds(q) && self.collision_free(q)
    }

    /// Whether the robot is one rigid body, so that a motion may place it straight from a
    /// pose ([`StateValidity::rigid_free`]) instead of through configurations. No, by default.
    fn is_rigid(&self) -> bool {
        false
    }

    /// Whether the rigid robot placed at `pose` is collision-free: one check. Asked only when
    /// [`StateValidity::is_rigid`] says so; an implementation that keeps that default never
    /// sees it (the default answers "in collision").
    fn rigid_free(&self, pose: &Pose) -> bool {
        let _ = pose;
        false
    }
}

/// Whether motions between valid configurations are valid.
pub trait MotionValidator {
    /// Checks the motion from `a` to `b` on `states`, giving up (`Err`, with what was spent) as
    /// soon as `stop` says so; the endpoints are taken as already checked.
    fn check_motion_until<V: StateValidity + ?Sized>(
        &self,
        states: &V,
        a: &[f64],
        b: &[f64],
        stop: impl FnMut() -> bool,
    ) -> Result<Motion, Motion>;

    /// Checks the motion from `a` to `b` on `states`.
    fn check_motion<V: StateValidity + ?Sized>(&self, states: &V, a: &[f64], b: &[f64]) -> Motion {
        self.check_motion_until(states, a, b, || false)
            .unwrap_or_else(|partial| partial)
    }
}
