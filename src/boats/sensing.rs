//! What a boat reports: inside/outside at its sensor, a GPS-like fix and its heading.
//!
//! The position fix is truth + a slowly drifting bias (first-order Gauss–Markov
//! with stationary deviation `gps_bias` and correlation time `gps_bias_tau`) +
//! white noise. During a scheduled outage there is no fix. With `current_noise`
//! set, a current meter reads the water's velocity at the hull, plus white noise
//! (from its own random stream, so that adding a meter leaves every other reading
//! as it was). Controllers and the estimator see only these readings; ground
//! truth stays with the metrics.

use rand::SeedableRng;
use rand::rngs::StdRng;
use rand_distr::{Distribution, StandardNormal};

use super::BoatState;
use crate::field::BoundaryField;
use crate::geometry::DVec2;
use crate::scenario::SensingConfig;

/// Mixed into a boat's seed for its current meter's noise.
const METER_SEED: u64 = 0x6375_7272_656e_7400;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    pub t: f64,
    /// The binary dye sensor.
    pub inside: bool,
    /// Position fix; `None` during a GPS outage.
    pub fix: Option<DVec2>,
    pub heading: f64,
    /// The current meter's reading, m/s; `None` without a meter.
    pub current: Option<DVec2>,
}

pub struct Sensor {
    cfg: SensingConfig,
    rng: StdRng,
    /// The current meter's noise.
    meter_rng: StdRng,
    bias: DVec2,
    last_t: Option<f64>,
    /// Outage windows `[from, to)`.
    outages: Vec<(f64, f64)>,
}

impl Sensor {
    /// One sensor per boat; `seed` should differ per boat and derive from the scenario seed.
    pub fn new(cfg: SensingConfig, seed: u64, outages: Vec<(f64, f64)>) -> Self {
        let mut rng = StdRng::seed_from_u64(seed);
        let meter_rng = StdRng::seed_from_u64(seed ^ METER_SEED);
        let bias = DVec2::new(gauss(&mut rng), gauss(&mut rng)) * cfg.gps_bias;
        Self { cfg, rng, meter_rng, bias, last_t: None, outages }
    }

    /// The receiver's current bias: ground truth, for diagnostics only.
    pub fn bias(&self) -> DVec2 {
        self.bias
    }

    pub fn in_outage(&self, t: f64) -> bool {
        self.outages.iter().any(|&(a, b)| t >= a && t < b)
    }

    /// Where the dye sensor sits: `bow_offset` ahead of the hull centre.
    pub fn sensor_point(&self, truth: &BoatState) -> DVec2 {
        bow_point(truth.position, truth.heading, self.cfg.bow_offset)
    }

    pub fn read(&mut self, truth: &BoatState, field: &dyn BoundaryField, t: f64) -> Reading {
        let dt = self.last_t.map_or(0.0, |lt| (t - lt).max(0.0));
        self.last_t = Some(t);
        if self.cfg.gps_bias > 0.0 && dt > 0.0 {
            let a = (-dt / self.cfg.gps_bias_tau).exp();
            let kick = self.cfg.gps_bias * (1.0 - a * a).sqrt();
            self.bias = self.bias * a + DVec2::new(gauss(&mut self.rng), gauss(&mut self.rng)) * kick;
        }
        let noise = if self.cfg.gps_noise > 0.0 {
            DVec2::new(gauss(&mut self.rng), gauss(&mut self.rng)) * self.cfg.gps_noise
        } else {
            DVec2::ZERO
        };
        let heading_noise =
            if self.cfg.heading_noise > 0.0 { gauss(&mut self.rng) * self.cfg.heading_noise } else { 0.0 };
        let fix = (!self.in_outage(t)).then(|| truth.position + self.bias + noise);
        let current = self.cfg.current_noise.map(|sd| {
            field.current(truth.position, t)
                + DVec2::new(gauss(&mut self.meter_rng), gauss(&mut self.meter_rng)) * sd
        });
        Reading {
            t,
            inside: field.inside(self.sensor_point(truth), t),
            fix,
            heading: crate::geometry::wrap_angle(truth.heading + heading_noise),
            current,
        }
    }
}

/// The point `offset` ahead of `position` along `heading`: where a bow sensor sits.
pub fn bow_point(position: DVec2, heading: f64, offset: f64) -> DVec2 {
    position + DVec2::new(heading.cos(), heading.sin()) * offset
}

fn gauss(rng: &mut StdRng) -> f64 {
    StandardNormal.sample(rng)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::AnalyticPaperField;

    #[test]
    fn noise_statistics_and_outage() {
        let cfg = SensingConfig { gps_noise: 0.5, ..Default::default() };
        let mut s = Sensor::new(cfg, 7, vec![(10.0, 12.0)]);
        let field = AnalyticPaperField::default();
        let truth =
            BoatState { position: DVec2::new(1.0, 2.0), heading: 0.0, velocity: DVec2::ZERO, yaw_rate: 0.0 };
        let mut sum = DVec2::ZERO;
        let mut sq = 0.0;
        let n = 20_000;
        for k in 0..n {
            let r = s.read(&truth, &field, k as f64 * 4e-4);
            let e = r.fix.unwrap() - truth.position;
            sum += e;
            sq += e.length_squared();
            assert!(r.inside);
        }
        assert!((sum / n as f64).length() < 0.02);
        let sd = (sq / (2.0 * n as f64)).sqrt();
        assert!((sd - 0.5).abs() < 0.02, "{sd}");
        assert!(s.read(&truth, &field, 11.0).fix.is_none());
        assert!(s.read(&truth, &field, 12.0).fix.is_some());
    }

    #[test]
    fn same_seed_same_readings() {
        let cfg = SensingConfig { gps_noise: 0.5, gps_bias: 1.0, ..Default::default() };
        let field = AnalyticPaperField::default();
        let truth = BoatState { position: DVec2::ZERO, heading: 0.0, velocity: DVec2::ZERO, yaw_rate: 0.0 };
        let mut a = Sensor::new(cfg.clone(), 3, vec![]);
        let mut b = Sensor::new(cfg, 3, vec![]);
        for k in 0..100 {
            assert_eq!(a.read(&truth, &field, k as f64), b.read(&truth, &field, k as f64));
        }
    }
}
