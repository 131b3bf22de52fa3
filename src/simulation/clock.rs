//! The run's clocks. Everything happens on multiples of the physics step `dt`:
//! sensors read at `[sensing] rate`, samples are taken every `sample_period`, and
//! estimates, metrics and recording frames happen at `[recording] rate`.

use crate::scenario::Scenario;

#[derive(Debug, Clone)]
pub struct Clock {
    pub dt: f64,
    /// Index of the last step; the run observes steps 0..=total_steps.
    pub total_steps: usize,
    sensor_every: usize,
    sample_every: usize,
    record_every: usize,
}

/// Whole physics steps in `period`, at least one.
fn steps_of(period: f64, dt: f64) -> usize {
    ((period / dt).round() as usize).max(1)
}

impl Clock {
    pub fn new(s: &Scenario) -> Self {
        let dt = s.dt;
        Self {
            dt,
            total_steps: (s.duration / dt).round() as usize,
            sensor_every: s.sensing.rate.map_or(1, |r| steps_of(1.0 / r, dt)),
            sample_every: steps_of(s.sample_period, dt),
            record_every: steps_of(1.0 / s.recording.rate, dt),
        }
    }

    pub fn time_of(&self, step: usize) -> f64 {
        step as f64 * self.dt
    }

    pub fn is_sensor_step(&self, step: usize) -> bool {
        step % self.sensor_every == 0
    }

    pub fn is_sample_step(&self, step: usize) -> bool {
        step % self.sample_every == 0
    }

    /// Estimates, metrics and recording frames.
    pub fn is_tick(&self, step: usize) -> bool {
        step % self.record_every == 0
    }

    /// Seconds between two ticks.
    pub fn tick_period(&self) -> f64 {
        self.record_every as f64 * self.dt
    }
}
