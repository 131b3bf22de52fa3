//! Building a run: checks that need the boundary, where the boats start, and
//! advice about the scenario.

use super::error::RunError;
use crate::boats::hull::BoatParams;
use crate::error::InputError;
use crate::field::contour::Contour;
use crate::geometry::{DVec2, perimeter, resample_closed};
use crate::scenario::{BoatConfig, Mode, Scenario, StartConfig};

/// The cut of eq. 5 needs several samples between neighbours: reject a fleet too
/// dense for its sampling rate on this boundary.
pub fn check_density(s: &Scenario, boundary: &[DVec2]) -> Result<(), RunError> {
    let n = s.robots();
    let gap = perimeter(boundary) / n as f64;
    let step = s.fleet.speed * s.sample_period;
    if n > 1 && step > 0.5 * gap {
        return Err(RunError::Input(InputError::in_file(
            &s.source,
            "fleet.speed",
            format!(
                "robots move {step:.2} m between samples but are only {gap:.2} m apart on this boundary; \
                 need speed × sample_period ≤ {:.2} m (lower speed or sample_period, or use fewer robots)",
                0.5 * gap
            ),
        )));
    }
    Ok(())
}

/// A physics boat cannot cruise faster than full thrust carries it against its drag;
/// the spacing law would be capped there without a word, and on a long boundary the
/// fleet might never enclose it.
pub fn check_cruise_speed(s: &Scenario, hull: &BoatParams) -> Result<(), RunError> {
    let top = hull.top_speed();
    if s.fleet.speed > top {
        return Err(RunError::Input(InputError::in_file(
            &s.source,
            "fleet.speed",
            format!(
                "{} m/s is faster than the {} hull's top speed of {top:.2} m/s (full thrust against its \
                 drag); allowed with physics boats: at most {top:.2} m/s (lower fleet.speed, or give \
                 [boat] more thrust or another preset)",
                s.fleet.speed, hull.preset
            ),
        )));
    }
    Ok(())
}

/// Advice that does not stop the run, e.g. a window too short for its time polynomial.
pub fn warnings(s: &Scenario, boundary: &[DVec2]) -> Vec<String> {
    let mut warnings = Vec::new();
    if s.fleet.mode == Mode::Kinematic && s.boat != BoatConfig::default() {
        warnings.push(format!(
            "{}: boat: kinematic robots have no hull, so [boat] is ignored (it applies with \
             fleet.mode = \"physics\")",
            s.source.display()
        ));
    }
    // A time polynomial of degree N needs each part of the boundary seen N + 1 times or
    // more within the window; below that the fit extrapolates.
    let passes = s.estimator.window as f64 * s.sample_period * s.fleet.speed / perimeter(boundary);
    if s.estimator.poly > 0 && passes < (s.estimator.poly + 1) as f64 {
        warnings.push(format!(
            "{}: estimator.window: the fleet passes each part of the boundary only {passes:.1} times per window; \
             a degree-{} time fit needs at least {} (raise window, speed or robots)",
            s.source.display(),
            s.estimator.poly,
            s.estimator.poly + 1
        ));
    }
    warnings
}

/// Starting poses (position, heading): evenly along the initial boundary
/// (optionally outside it), or explicit, heading along the boundary.
pub fn start_poses(s: &Scenario, boundary: &[DVec2]) -> Vec<(DVec2, f64)> {
    let n = s.robots();
    match &s.fleet.start {
        StartConfig::Positions(p) => {
            let contour = Contour::new(boundary.to_vec());
            p.iter()
                .map(|&[x, y]| {
                    let p = DVec2::new(x, y);
                    let (_, c) = contour.signed_distance(p);
                    let nrm = contour.outward_normal(c);
                    let tangent = DVec2::new(-nrm.y, nrm.x);
                    (p, tangent.y.atan2(tangent.x))
                })
                .collect()
        }
        StartConfig::Named(_) => {
            let dense = resample_closed(boundary, 4096);
            (0..n)
                .map(|i| {
                    let frac = s.fleet.spread_fraction * i as f64 / n as f64;
                    let k = ((frac * dense.len() as f64) as usize).min(dense.len() - 1);
                    let p = dense[k];
                    let tangent = (dense[(k + 1) % dense.len()] - dense[(k + dense.len() - 1) % dense.len()])
                        .normalize_or_zero();
                    let outward = DVec2::new(tangent.y, -tangent.x);
                    (p + outward * s.fleet.start_outside, tangent.y.atan2(tangent.x))
                })
                .collect()
        }
    }
}
