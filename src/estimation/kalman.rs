//! A Kalman filter over the curve's Fourier coefficients, for the forecast.
//!
//! Each coefficient b(u) of the fused fit (u: time in horizons) is tracked as a
//! polynomial motion driven by white noise: constant velocity (state [b, b′], white
//! acceleration: the integrated random walk) or constant acceleration (state
//! [b, b′, b″], white jerk). Every tick's fit is one measurement of b with noise r.
//! The forecast is the state carried one horizon ahead, and its variance grows with
//! the horizon (as u³ or u⁵ from the process noise) instead of blowing up like the
//! fit's own time polynomial outside its window.
//!
//! How much the filter trusts its motion over the newest fit is the one ratio q / r,
//! and it is given here as a memory: the time scale T (in horizons) on which the
//! process noise and the measurement noise weigh alike, T = (r Δ / q)^(1 / (2d − 1))
//! for d states and a tick of Δ horizons. Given T, the filter is the same at any
//! tick rate. All coefficients share the model and T, so they share one covariance
//! in units of their own r: the filter keeps one small matrix, and a vector of
//! states. Each coefficient's r is learned from its innovations (ν² ≈ P₀₀ + r), so
//! that the forecast variance is in m²; the fits of consecutive ticks share most of
//! their samples, so those innovations are not white, and the simulation does not
//! draw its band from this variance but from the forecasts' scored errors
//! (`estimation::dynamics`).

// The filter's small matrices read best indexed, as they are written on paper.
#![allow(clippy::needless_range_loop)]

/// Most states per coefficient (constant acceleration).
const MAX_STATES: usize = 3;
/// Prior variance of the unseen rates, in units of r: wide, yet finite so that
/// the first forecasts stay finite.
const DIFFUSE: f64 = 1e6;
/// Weight of the newest squared innovation in the running estimate of r.
const NOISE_WEIGHT: f64 = 0.02;
/// A gap of more than this many horizons without a fit restarts the filter.
const MAX_GAP_HORIZONS: f64 = 1.0;

/// The motion each coefficient follows between measurements.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Motion {
    /// Constant velocity, white acceleration (the integrated random walk).
    ConstantVelocity,
    /// Constant acceleration, white jerk.
    ConstantAcceleration,
}

impl Motion {
    fn states(self) -> usize {
        match self {
            Motion::ConstantVelocity => 2,
            Motion::ConstantAcceleration => 3,
        }
    }
}

type Matrix = [[f64; MAX_STATES]; MAX_STATES];

/// The filter of all coefficients of one curve.
#[derive(Debug, Clone)]
pub struct CoefficientFilter {
    motion: Motion,
    /// Ticks per horizon.
    horizon_ticks: f64,
    /// Process noise intensity, in units of r per horizon^(2d − 1).
    q: f64,
    /// Shared covariance, in units of each coefficient's r.
    p: Matrix,
    /// State per component (term, coordinate), flattened: [b, b′, b″] in horizons.
    x: Vec<[f64; MAX_STATES]>,
    /// Running measurement noise r per component, m².
    r: Vec<Option<f64>>,
    last_tick: Option<usize>,
}

impl CoefficientFilter {
    /// A filter with memory `memory_horizons` (T above), forecasting in horizons of
    /// `horizon_ticks` ticks.
    pub fn new(motion: Motion, memory_horizons: f64, horizon_ticks: usize) -> Self {
        let d = motion.states() as i32;
        let horizon_ticks = horizon_ticks.max(1) as f64;
        // T^(2d − 1) = r Δ / q with Δ = 1 / horizon_ticks.
        let q = 1.0 / (horizon_ticks * memory_horizons.powi(2 * d - 1));
        Self {
            motion,
            horizon_ticks,
            q,
            p: [[0.0; MAX_STATES]; MAX_STATES],
            x: Vec::new(),
            r: Vec::new(),
            last_tick: None,
        }
    }

    /// Restart from nothing (the next measurement is the first).
    pub fn reset(&mut self) {
        self.x.clear();
        self.r.clear();
        self.last_tick = None;
    }

    /// Take tick `tick`'s coefficients as a measurement.
    pub fn observe(&mut self, tick: usize, b: &[[f64; 2]]) {
        let gap = self.last_tick.map(|t| tick.saturating_sub(t) as f64 / self.horizon_ticks);
        let restart = match gap {
            None => true,
            Some(g) => g > MAX_GAP_HORIZONS || self.x.len() != 2 * b.len(),
        };
        if restart {
            self.start(b);
        } else {
            let dt = gap.expect("not a restart");
            let f = transition(self.motion, dt);
            self.p = add(&congruent(&f, &self.p), &self.process_noise(dt));
            for x in &mut self.x {
                *x = apply(&f, x);
            }
            self.update(b);
        }
        self.last_tick = Some(tick);
    }

    fn start(&mut self, b: &[[f64; 2]]) {
        let n = self.motion.states();
        self.p = [[0.0; MAX_STATES]; MAX_STATES];
        self.p[0][0] = 1.0;
        for i in 1..n {
            self.p[i][i] = DIFFUSE;
        }
        self.x = b.iter().flat_map(|c| [[c[0], 0.0, 0.0], [c[1], 0.0, 0.0]]).collect();
        self.r = vec![None; self.x.len()];
    }

    /// The measurement update, with unit measurement variance in units of r.
    fn update(&mut self, b: &[[f64; 2]]) {
        let n = self.motion.states();
        let s = self.p[0][0] + 1.0;
        let mut k = [0.0; MAX_STATES];
        for i in 0..n {
            k[i] = self.p[i][0] / s;
        }
        for (j, z) in b.iter().flat_map(|c| [c[0], c[1]]).enumerate() {
            let nu = z - self.x[j][0];
            for i in 0..n {
                self.x[j][i] += k[i] * nu;
            }
            let r = nu * nu / s;
            self.r[j] = Some(match self.r[j] {
                None => r,
                Some(m) => m + NOISE_WEIGHT * (r - m),
            });
        }
        let row0 = self.p[0];
        for i in 0..n {
            for c in 0..n {
                self.p[i][c] -= k[i] * row0[c];
            }
        }
    }

    /// Process noise over `dt` horizons, in units of r: the integral of the white
    /// highest derivative's effect on the state.
    fn process_noise(&self, dt: f64) -> Matrix {
        let mut m = [[0.0; MAX_STATES]; MAX_STATES];
        let n = self.motion.states();
        // Q_ij = q dt^(2n−1−i−j) / ((n−1−i)! (n−1−j)! (2n−1−i−j)).
        let fact = |k: usize| (1..=k).product::<usize>() as f64;
        for i in 0..n {
            for j in 0..n {
                let (a, b) = (n - 1 - i, n - 1 - j);
                let p = a + b + 1;
                m[i][j] = self.q * dt.powi(p as i32) / (fact(a) * fact(b) * p as f64);
            }
        }
        m
    }

    /// The coefficients `ahead` horizons after the last measurement, or `None`
    /// before any.
    pub fn forecast(&self, ahead: f64) -> Option<Vec<[f64; 2]>> {
        self.last_tick?;
        let f = transition(self.motion, ahead);
        let v: Vec<f64> = self.x.iter().map(|x| apply(&f, x)[0]).collect();
        Some(v.chunks(2).map(|c| [c[0], c[1]]).collect())
    }

    /// The forecast's variance `ahead` horizons on, in units of r: the state's
    /// uncertainty carried forward plus the process noise on the way.
    pub fn forecast_variance_in_r(&self, ahead: f64) -> Option<f64> {
        self.last_tick?;
        let f = transition(self.motion, ahead);
        Some(add(&congruent(&f, &self.p), &self.process_noise(ahead))[0][0])
    }

    /// Each component's forecast variance in m², from its learned r.
    pub fn forecast_variance(&self, ahead: f64) -> Option<Vec<f64>> {
        let v = self.forecast_variance_in_r(ahead)?;
        Some(self.r.iter().map(|r| v * r.unwrap_or(0.0)).collect())
    }
}

/// The state transition over `dt`: Taylor's series, b + b′dt + b″dt²/2.
fn transition(motion: Motion, dt: f64) -> Matrix {
    let n = motion.states();
    let mut f = [[0.0; MAX_STATES]; MAX_STATES];
    for i in 0..n {
        f[i][i] = 1.0;
        if i + 1 < n {
            f[i][i + 1] = dt;
        }
        if i + 2 < n {
            f[i][i + 2] = 0.5 * dt * dt;
        }
    }
    f
}

fn apply(f: &Matrix, x: &[f64; MAX_STATES]) -> [f64; MAX_STATES] {
    let mut y = [0.0; MAX_STATES];
    for i in 0..MAX_STATES {
        y[i] = (0..MAX_STATES).map(|j| f[i][j] * x[j]).sum();
    }
    y
}

/// F P Fᵀ.
fn congruent(f: &Matrix, p: &Matrix) -> Matrix {
    let mut fp = [[0.0; MAX_STATES]; MAX_STATES];
    for i in 0..MAX_STATES {
        for j in 0..MAX_STATES {
            fp[i][j] = (0..MAX_STATES).map(|k| f[i][k] * p[k][j]).sum();
        }
    }
    let mut out = [[0.0; MAX_STATES]; MAX_STATES];
    for i in 0..MAX_STATES {
        for j in 0..MAX_STATES {
            out[i][j] = (0..MAX_STATES).map(|k| fp[i][k] * f[j][k]).sum();
        }
    }
    out
}

fn add(a: &Matrix, b: &Matrix) -> Matrix {
    let mut out = *a;
    for i in 0..MAX_STATES {
        for j in 0..MAX_STATES {
            out[i][j] += b[i][j];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(
        motion: Motion,
        memory: f64,
        horizon: usize,
        ticks: usize,
        b: impl Fn(f64) -> f64,
    ) -> CoefficientFilter {
        let mut f = CoefficientFilter::new(motion, memory, horizon);
        for k in 0..ticks {
            f.observe(k, &[[b(k as f64), 0.0]]);
        }
        f
    }

    #[test]
    fn a_linear_motion_is_forecast_exactly_by_either_model() {
        // b = 1 + 0.3 t: both models hold a constant velocity exactly once the
        // diffuse start has been forgotten (its weight, 1e6 r, decays fast).
        let b = |t: f64| 1.0 + 0.3 * t;
        for motion in [Motion::ConstantVelocity, Motion::ConstantAcceleration] {
            let f = run(motion, 1.0, 30, 300, b);
            let got = f.forecast(1.0).unwrap()[0][0];
            assert!((got - b(329.0)).abs() < 1e-6, "{motion:?}: {got} vs {}", b(329.0));
        }
    }

    #[test]
    fn a_quadratic_motion_is_forecast_exactly_by_constant_acceleration() {
        let b = |t: f64| 1.0 + 0.3 * t + 0.01 * t * t;
        let f = run(Motion::ConstantAcceleration, 1.0, 30, 300, b);
        let got = f.forecast(1.0).unwrap()[0][0];
        assert!((got - b(329.0)).abs() < 1e-6, "{got} vs {}", b(329.0));
        // Constant velocity lags a quadratic: at least the b″h²/2 = 9 it cannot carry.
        let cv = run(Motion::ConstantVelocity, 1.0, 30, 300, b).forecast(1.0).unwrap()[0][0];
        assert!(b(329.0) - cv > 9.0, "{cv} vs {}", b(329.0));
    }

    #[test]
    fn a_slow_sinusoid_is_forecast_within_the_cubic_remainder() {
        // b = 10 sin(ω t), ω = 0.3 per horizon of 30 ticks. A short memory carries
        // b, b′ and b″, so the error is the Taylor remainder A (ω h)³ / 6 = 0.045 plus
        // the lag of b″ behind the jerk A ω³ over a memory of 0.2 horizons, carried
        // h² / 2 (measured 0.152 at worst: the two together within 4 remainders).
        // Persistence errs by up to 2 A sin(ω h / 2) = 3.0.
        let w = 0.3 / 30.0;
        let b = |t: f64| 10.0 * (w * t).sin();
        let mut f = CoefficientFilter::new(Motion::ConstantAcceleration, 0.2, 30);
        let mut worst: f64 = 0.0;
        for k in 0..1000 {
            f.observe(k, &[[b(k as f64), 0.0]]);
            if k >= 100 {
                let got = f.forecast(1.0).unwrap()[0][0];
                worst = worst.max((got - b(k as f64 + 30.0)).abs());
            }
        }
        assert!(worst < 4.0 * 10.0 * 0.3f64.powi(3) / 6.0, "worst error {worst}");
    }

    #[test]
    fn the_forecast_variance_grows_with_the_horizon() {
        // Noisy measurements of a still value: r is learned, and the variance grows
        // with every further horizon, from below r (the filter averages) upward.
        let mut rng = 7u64;
        let mut f = CoefficientFilter::new(Motion::ConstantVelocity, 0.5, 20);
        for k in 0..2000 {
            rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let u = (rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            f.observe(k, &[[5.0 + u, -2.0]]);
        }
        // Uniform noise of width 1: r = 1/12.
        let r = f.r[0].unwrap();
        assert!((r - 1.0 / 12.0).abs() < 0.02, "learned r {r}");
        let v: Vec<f64> =
            [0.0, 0.5, 1.0, 2.0, 4.0].iter().map(|&h| f.forecast_variance(h).unwrap()[0]).collect();
        assert!(v[0] < r, "{v:?}");
        assert!(v.windows(2).all(|w| w[1] > w[0]), "{v:?}");
        // The noiseless coordinate has no variance.
        assert_eq!(f.forecast_variance(1.0).unwrap()[1], 0.0);
    }

    #[test]
    fn the_rate_of_ticks_does_not_change_the_filter() {
        // The same memory in horizons at 30 or 60 ticks per horizon: the same forecast.
        let b = |t: f64| 3.0 + (0.05 * t).sin();
        let coarse = run(Motion::ConstantAcceleration, 0.5, 30, 600, b);
        let fine = run(Motion::ConstantAcceleration, 0.5, 60, 1199, |k| b(0.5 * k));
        let (c, f) = (coarse.forecast(1.0).unwrap()[0][0], fine.forecast(1.0).unwrap()[0][0]);
        assert!((c - f).abs() < 0.05 * (b(599.0 + 30.0) - b(599.0)).abs(), "{c} vs {f}");
    }

    #[test]
    fn a_long_gap_restarts_the_filter() {
        let mut f = CoefficientFilter::new(Motion::ConstantVelocity, 0.5, 10);
        for k in 0..50 {
            f.observe(k, &[[k as f64, 0.0]]);
        }
        f.observe(100, &[[7.0, 0.0]]);
        assert_eq!(f.forecast(1.0).unwrap()[0][0], 7.0, "no velocity carried over the gap");
    }
}
