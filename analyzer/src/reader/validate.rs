//! What a `/run/start` must say before any event is read: a C-space the events can be checked
//! against (DOF, names, bounds and weights that agree, finite numbers), and an embedded problem
//! that is the one it names.

use planscope_schemas::RunStart;
use sha2::{Digest, Sha256};

/// More coordinates than any planning problem has: a DOF above this is a damaged log.
pub const MAX_DOF: u32 = 4096;

/// Checks `start`; the error says what is wrong, naming the field.
pub fn run_start(start: &RunStart) -> Result<(), String> {
    let p = &start.problem;
    if p.dof == 0 || p.dof > MAX_DOF {
        return Err(format!(
            "/run/start: problem.dof = {} (must be 1..={MAX_DOF})",
            p.dof
        ));
    }
    // Configurations have one value per coordinate: a rotation in SO(3) is one DOF of three
    // but four quaternion coordinates.
    let coords = p.dof_names.len();
    if coords < p.dof as usize {
        return Err(format!(
            "/run/start: problem.dof_names has {coords} coordinates for dof {}",
            p.dof
        ));
    }
    for (what, len) in [("bounds", p.bounds.len()), ("weights", p.weights.len())] {
        if len != coords {
            return Err(format!(
                "/run/start: problem.{what} has {len} entries for {coords} coordinates (problem.dof_names)"
            ));
        }
    }
    for (i, [lo, hi]) in p.bounds.iter().enumerate() {
        if !((hi - lo).is_finite() && lo <= hi) {
            return Err(format!(
                "/run/start: problem.bounds[{i}] = [{lo}, {hi}] (must be finite, low <= high, with a finite width)"
            ));
        }
    }
    let diagonal: f64 = p.bounds.iter().map(|[lo, hi]| (hi - lo) * (hi - lo)).sum();
    if !diagonal.is_finite() {
        return Err("/run/start: problem.bounds' diagonal is not finite".into());
    }
    let finite_nonneg = |what: &str, x: f64| {
        if x.is_finite() && x >= 0.0 {
            Ok(())
        } else {
            Err(format!(
                "/run/start: {what} = {x} (must be finite and >= 0)"
            ))
        }
    };
    for (i, &w) in p.weights.iter().enumerate() {
        finite_nonneg(&format!("problem.weights[{i}]"), w)?;
    }
    finite_nonneg(
        "distance.translation_weight",
        start.distance.translation_weight,
    )?;
    finite_nonneg("distance.rotation_weight", start.distance.rotation_weight)?;
    let r = start.local_planner.resolution;
    if !(r.is_finite() && r > 0.0) {
        return Err(format!(
            "/run/start: local_planner.resolution = {r} (must be finite and > 0)"
        ));
    }
    if let Some(s) = start.planner.expansion_step {
        finite_nonneg("planner.expansion_step", s)?;
    }
    if let Some(g) = &start.goal_region {
        finite_nonneg("goal_region.radius", g.radius)?;
        if g.center.iter().any(|x| !x.is_finite()) {
            return Err("/run/start: goal_region.center has a non-finite value".into());
        }
    }
    Ok(())
}

/// Checks that the embedded problem file `data` is the one `/run/start` names by its sha256.
pub fn problem_attachment(start: &RunStart, data: &[u8]) -> Result<(), String> {
    let got: String = Sha256::digest(data)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    if got == start.problem.sha256 {
        Ok(())
    } else {
        Err(format!(
            "the embedded problem '{}' has sha256 {got}, but /run/start names sha256 {}: the log holds another problem than the one it was recorded on",
            start.problem.attachment, start.problem.sha256
        ))
    }
}
