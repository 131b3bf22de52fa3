//! Speed and yaw-rate loops, and the mix into port and starboard thrust.
//!
//! Surge force = drag feed-forward at the commanded speed + `speed_gain` × speed
//! error; yaw moment = damping feed-forward + `yaw_gain` × yaw-rate error. Speed
//! and yaw rate come from the boat's own readings (`motion`), never from ground
//! truth. Without a fix the speed is not measured, and the feed-forward alone
//! holds it: the last estimate held, one filtered sample, is off by its noise, and
//! the gain turned that into a boat 40 % too fast or 60 % too slow for the whole
//! outage, which its neighbours then lapped.
//!
//! Mixing: T_port = F/2 − M/(2 y_t), T_stbd = F/2 + M/(2 y_t). When a thruster
//! would saturate, turning wins: M is kept and F is reduced, because losing the
//! turn loses the boundary while losing speed only delays the boat.

use super::motion::MotionEstimate;
use crate::boats::Thrust;
use crate::boats::hull::BoatParams;

/// Thrust for a commanded surge speed and yaw rate.
pub fn mix(p: &BoatParams, est: &MotionEstimate, speed_cmd: f64, yaw_rate_cmd: f64) -> Thrust {
    let [drag_u, _, drag_r] = p.damping(speed_cmd, 0.0, yaw_rate_cmd);
    let speed_error = if est.fix_lost { 0.0 } else { speed_cmd - est.surge };
    let force = -drag_u + p.speed_gain * speed_error;
    let moment = -drag_r + p.yaw_gain * (yaw_rate_cmd - est.yaw_rate);
    allocate(p, force, moment)
}

/// Split (F, M) between the thrusters, keeping M when saturating.
pub fn allocate(p: &BoatParams, force: f64, moment: f64) -> Thrust {
    let (hi, lo) = (p.thrust_forward, -p.thrust_reverse);
    let yt = p.thruster_y;
    let m = moment.clamp(yt * (lo - hi), yt * (hi - lo));
    // Both thrusters within [lo, hi] bounds F to this interval for the kept M.
    let f_max = 2.0 * hi - m.abs() / yt;
    let f_min = (2.0 * lo + m.abs() / yt).min(f_max);
    let f = force.clamp(f_min, f_max);
    Thrust { port: 0.5 * f - 0.5 * m / yt, starboard: 0.5 * f + 0.5 * m / yt }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn allocation_respects_limits_and_keeps_moment() {
        let p = BoatParams::heron();
        for &(f, m) in &[(10.0, 0.0), (100.0, 5.0), (-50.0, -3.0), (60.0, 40.0), (0.0, 100.0)] {
            let t = allocate(&p, f, m);
            for x in [t.port, t.starboard] {
                assert!(x <= p.thrust_forward + 1e-9 && x >= -p.thrust_reverse - 1e-9, "{f} {m} {t:?}");
            }
            let m_out = p.thruster_y * (t.starboard - t.port);
            let m_max = p.thruster_y * (p.thrust_forward + p.thrust_reverse);
            assert!((m_out - m.clamp(-m_max, m_max)).abs() < 1e-9, "{f} {m} {t:?}");
        }
        let t = allocate(&p, 10.0, 0.0);
        assert!((t.port - 5.0).abs() < 1e-12 && (t.starboard - 5.0).abs() < 1e-12);
    }

    /// Without a fix the held surge estimate is ignored: the thrust is what an exact
    /// estimate at the commanded speed would give, the feed-forward alone.
    #[test]
    fn without_a_fix_the_speed_loop_holds_the_feed_forward() {
        let p = BoatParams::heron();
        let mut est = MotionEstimate::new(0.3);
        est.yaw_rate = 0.1;
        est.surge = 1.2;
        let (speed, yaw) = (1.0, 0.2);
        let measured = mix(&p, &est, speed, yaw);
        est.fix_lost = true;
        let held = mix(&p, &est, speed, yaw);
        est.fix_lost = false;
        est.surge = speed;
        let exact = mix(&p, &est, speed, yaw);
        assert_eq!(held, exact);
        assert!(measured.port + measured.starboard < exact.port + exact.starboard, "{measured:?} {exact:?}");
    }
}
