//! OMPL's seams: the straight-line local planner checks motions on any state validity checker,
//! not only on a `Problem`.

use planscope_problems::cspace::CSpace;
use planscope_problems::validity::{MotionValidator, StateValidity};
use planscope_problems::Problem;
use rand::SeedableRng;

/// A problem's C-space with a wall of its own across x (from `.1` to `.2`).
struct Wall<'a>(&'a CSpace, f64, f64);

impl StateValidity for Wall<'_> {
    fn cspace(&self) -> &CSpace {
        self.0
    }

    fn collision_free(&self, q: &[f64]) -> bool {
        !(self.1..=self.2).contains(&q[0])
    }
}

/// Delegates to a problem by the trait's defaults only (no rigid placement): motions must come
/// out the same as the problem's own, which does place a rigid robot straight from its poses.
struct ByConfig<'a>(&'a Problem);

impl StateValidity for ByConfig<'_> {
    fn cspace(&self) -> &CSpace {
        &self.0.cspace
    }

    fn collision_free(&self, q: &[f64]) -> bool {
        self.0.collision_free(q)
    }
}

#[test]
fn a_validity_checker_of_ones_own_is_checked_by_the_local_planner() {
    let p = Problem::open("planar-point").unwrap();
    let lp = p.local_planner;
    let (lo, hi) = (p.cspace.translation[0][0], p.cspace.translation[0][1]);
    let mid = (lo + hi) / 2.0;
    let wall = Wall(&p.cspace, mid - 0.05 * (hi - lo), mid + 0.05 * (hi - lo));
    let mut a = vec![0.0; 2];
    let mut b = vec![0.0; 2];
    a[0] = lo + 0.1 * (hi - lo);
    b[0] = hi - 0.1 * (hi - lo);
    let across = lp.check_motion(&wall, &a, &b);
    assert!(!across.success, "a motion through the wall is free");
    assert!(across.checks >= 1);
    let mut near = a.clone();
    near[0] = a[0] + 0.05 * (hi - lo);
    let beside = lp.check_motion(&wall, &a, &near);
    assert!(beside.success, "a motion beside the wall is blocked");
    assert_eq!(beside.checks as usize, lp.segments(&wall, &a, &near) - 1);
}

#[test]
fn the_trait_path_checks_motions_as_the_problem_does() {
    for name in ["rigid-windows", "planar-box", "serial-hook-5"] {
        let p = Problem::open(name).unwrap();
        let by_config = ByConfig(&p);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut same = 0;
        for _ in 0..200 {
            let (a, b) = (p.sample(&mut rng), p.sample(&mut rng));
            if !p.is_valid(&a) || !p.is_valid(&b) {
                continue;
            }
            let own = p.motion(&a, &b);
            let ours = p.local_planner.check_motion(&by_config, &a, &b);
            assert_eq!(own.success, ours.success, "{name}: {a:?} -> {b:?}");
            assert_eq!(own.checks, ours.checks, "{name}: {a:?} -> {b:?}");
            same += 1;
        }
        assert!(same >= 10, "{name}: only {same} valid pairs");
    }
}
