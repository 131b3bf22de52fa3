//! A boat's own estimate of its surge speed and yaw rate, from its readings.
//!
//! Differencing 20-Hz fixes multiplies their noise by √2 / dt (with 0.3 m of GPS
//! noise, 8.5 m/s per reading), and a low-pass filter short enough for the speed
//! loop leaves about half a metre a second of it: the loop then chases noise.
//! So the velocity over ground comes from a constant-velocity Kalman filter on
//! the fixes (per axis: position and velocity, white-noise acceleration of
//! spectral density [`ACCEL_PSD`], measurement noise the receiver's stated
//! accuracy), and the surge is its component along the compass heading. The yaw
//! rate is differenced headings, low-pass filtered.

use crate::boats::sensing::Reading;
use crate::geometry::{DVec2, wrap_angle};

/// Time constant of the yaw-rate filter, s.
const YAW_RATE_TAU: f64 = 0.5;
/// Spectral density of the acceleration the velocity filter allows, m²/s³: a
/// Heron turning at 0.5 rad/s and 1 m/s accelerates at 0.5 m/s².
pub const ACCEL_PSD: f64 = 0.5;
/// Floor on the fixes' noise, m, so that exact fixes keep the filter well posed.
const MIN_FIX_NOISE: f64 = 0.01;
/// Velocity uncertainty before the first fixes, m/s.
const INITIAL_SPEED_SIGMA: f64 = 2.0;

/// One axis of the constant-velocity filter: position, velocity and their covariance.
#[derive(Debug, Clone, Copy)]
struct Axis {
    x: f64,
    v: f64,
    /// [P_xx, P_xv, P_vv].
    p: [f64; 3],
}

impl Axis {
    fn start(x: f64, r: f64) -> Self {
        Self { x, v: 0.0, p: [r, 0.0, INITIAL_SPEED_SIGMA * INITIAL_SPEED_SIGMA] }
    }

    fn predict(&mut self, dt: f64, q: f64) {
        let [pxx, pxv, pvv] = self.p;
        self.x += self.v * dt;
        self.p = [
            pxx + 2.0 * dt * pxv + dt * dt * pvv + q * dt.powi(3) / 3.0,
            pxv + dt * pvv + q * dt * dt / 2.0,
            pvv + q * dt,
        ];
    }

    fn update(&mut self, z: f64, r: f64) {
        let [pxx, pxv, pvv] = self.p;
        let s = pxx + r;
        let (kx, kv) = (pxx / s, pxv / s);
        let innovation = z - self.x;
        self.x += kx * innovation;
        self.v += kv * innovation;
        self.p = [(1.0 - kx) * pxx, (1.0 - kx) * pxv, pvv - kv * pxv];
    }
}

#[derive(Debug, Clone)]
pub struct MotionEstimate {
    /// Variance of a fix, m².
    fix_variance: f64,
    filter: Option<(f64, [Axis; 2])>,
    last_heading: Option<(f64, f64)>,
    pub surge: f64,
    pub yaw_rate: f64,
    /// The last reading had no fix: `surge` is the last one measured, not the boat's now.
    pub fix_lost: bool,
}

impl MotionEstimate {
    /// `fix_noise`: the receiver's stated standard deviation of a fix, m.
    pub fn new(fix_noise: f64) -> Self {
        let sigma = fix_noise.max(MIN_FIX_NOISE);
        Self {
            fix_variance: sigma * sigma,
            filter: None,
            last_heading: None,
            surge: 0.0,
            yaw_rate: 0.0,
            fix_lost: false,
        }
    }

    /// Velocity over ground from the fixes, m/s (what AIS would broadcast as the
    /// course and speed over ground); `None` before the first fix.
    pub fn velocity(&self) -> Option<DVec2> {
        self.filter.as_ref().map(|(_, axes)| DVec2::new(axes[0].v, axes[1].v))
    }

    /// Update from one reading.
    pub fn update(&mut self, r: &Reading) {
        if let Some((t0, h0)) = self.last_heading {
            let dt = r.t - t0;
            if dt > 0.0 {
                let a = 1.0 - (-dt / YAW_RATE_TAU).exp();
                self.yaw_rate += (wrap_angle(r.heading - h0) / dt - self.yaw_rate) * a;
            }
        }
        self.last_heading = Some((r.t, r.heading));
        self.fix_lost = r.fix.is_none();
        let Some(fix) = r.fix else { return };
        let var = self.fix_variance;
        let (t0, axes) =
            self.filter.get_or_insert_with(|| (r.t, [Axis::start(fix.x, var), Axis::start(fix.y, var)]));
        let dt = r.t - *t0;
        if dt > 0.0 {
            for (axis, z) in axes.iter_mut().zip([fix.x, fix.y]) {
                axis.predict(dt, ACCEL_PSD);
                axis.update(z, var);
            }
            *t0 = r.t;
        }
        let v = DVec2::new(axes[0].v, axes[1].v);
        self.surge = v.dot(DVec2::new(r.heading.cos(), r.heading.sin()));
    }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;
    use rand::rngs::StdRng;
    use rand_distr::{Distribution, Normal};

    use super::*;

    const DT: f64 = 0.05;

    fn reading(t: f64, p: DVec2, heading: f64) -> Reading {
        Reading { t, inside: false, fix: Some(p), heading, current: None }
    }

    #[test]
    fn straight_run_speed_noise_is_what_the_filter_design_gives() {
        // 1 m/s along a fixed heading, 0.3 m of white noise on 20-Hz fixes. The error
        // of the steady-state filter follows e' = (I - KH) F e - K n; its velocity
        // deviation, from that Lyapunov equation solved separately (numpy), is
        // 0.2331 m/s. Differencing the fixes through the old 0.5-s low-pass gave 0.584.
        let noise = Normal::new(0.0, 0.3).unwrap();
        let mut rng = StdRng::seed_from_u64(3);
        let heading: f64 = 0.3;
        let dir = DVec2::new(heading.cos(), heading.sin());
        let mut m = MotionEstimate::new(0.3);
        let (mut sum_sq, mut n) = (0.0, 0);
        for k in 0..40_000 {
            let t = k as f64 * DT;
            let e = DVec2::new(noise.sample(&mut rng), noise.sample(&mut rng));
            m.update(&reading(t, dir * t + e, heading));
            if t > 10.0 {
                sum_sq += (m.surge - 1.0).powi(2);
                n += 1;
            }
        }
        let rms = (sum_sq / n as f64).sqrt();
        assert!((rms - 0.2331).abs() < 0.1 * 0.2331, "{rms}");
    }

    #[test]
    fn a_turning_boat_keeps_its_surge() {
        // A circle at 1 m/s and 0.5 rad/s, exact fixes: the constant-velocity model
        // lags the turning velocity a little, so the surge settles at 0.9783 m/s
        // (the same filter run in numpy); the yaw rate is exact.
        let (speed, rate) = (1.0, 0.5);
        let mut m = MotionEstimate::new(0.3);
        for k in 0..1200 {
            let t = k as f64 * DT;
            let p = DVec2::new((rate * t).sin(), 1.0 - (rate * t).cos()) * (speed / rate);
            m.update(&reading(t, p, wrap_angle(rate * t)));
        }
        assert!((m.surge - 0.9783).abs() < 0.002, "{}", m.surge);
        assert!((m.yaw_rate - rate).abs() < 1e-9, "{}", m.yaw_rate);
    }

    #[test]
    fn an_outage_holds_the_speed_and_the_fixes_take_up_again() {
        let mut m = MotionEstimate::new(0.05);
        let dir = DVec2::X;
        for k in 0..400 {
            let t = k as f64 * DT;
            m.update(&reading(t, dir * (2.0 * t), 0.0));
        }
        assert!((m.surge - 2.0).abs() < 1e-6, "{}", m.surge);
        for k in 400..500 {
            let t = k as f64 * DT;
            m.update(&Reading { t, inside: false, fix: None, heading: 0.0, current: None });
        }
        assert!((m.surge - 2.0).abs() < 1e-6, "no fix, no change: {}", m.surge);
        assert!(m.fix_lost, "and it says so");
        // After 5 s without fixes the boat has slowed to 1 m/s; the filter follows.
        let resumed_at = 500.0 * DT;
        let x0 = 2.0 * resumed_at;
        for k in 500..700 {
            let t = k as f64 * DT;
            m.update(&reading(t, dir * (x0 + (t - resumed_at)), 0.0));
        }
        assert!((m.surge - 1.0).abs() < 0.02, "{}", m.surge);
        assert!(!m.fix_lost);
    }
}
