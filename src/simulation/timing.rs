//! Where a run's wall time goes: the time spent in each stage, summed over the
//! run. Reading the clock costs tens of nanoseconds, against microseconds for the
//! cheapest stage, so it is always on.

use std::time::{Duration, Instant};

/// The stages, in the order data flows through a step, then the observers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    Control,
    Physics,
    Faults,
    Sensing,
    Sampling,
    SampleTruth,
    Estimation,
    Metrics,
    /// Everything the observers do: the recording, the history, the progress bar.
    Observers,
}

impl Stage {
    pub const ALL: [Stage; 9] = [
        Stage::Control,
        Stage::Physics,
        Stage::Faults,
        Stage::Sensing,
        Stage::Sampling,
        Stage::SampleTruth,
        Stage::Estimation,
        Stage::Metrics,
        Stage::Observers,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Stage::Control => "control",
            Stage::Physics => "physics",
            Stage::Faults => "faults",
            Stage::Sensing => "sensing",
            Stage::Sampling => "sampling",
            Stage::SampleTruth => "sample truth",
            Stage::Estimation => "estimation",
            Stage::Metrics => "metrics",
            Stage::Observers => "observers",
        }
    }
}

/// Wall time per [`Stage`], summed over the steps run so far.
#[derive(Debug, Clone, Default)]
pub struct StageTimes {
    spent: [Duration; Stage::ALL.len()],
}

impl StageTimes {
    /// Charge the time since `since` to `stage`, and return now (the next stage's start).
    pub fn charge(&mut self, stage: Stage, since: Instant) -> Instant {
        let now = Instant::now();
        self.spent[stage as usize] += now - since;
        now
    }

    pub fn get(&self, stage: Stage) -> Duration {
        self.spent[stage as usize]
    }

    pub fn total(&self) -> Duration {
        self.spent.iter().sum()
    }

    /// (stage, seconds), in data-flow order.
    pub fn seconds(&self) -> impl Iterator<Item = (Stage, f64)> + '_ {
        Stage::ALL.iter().map(|&s| (s, self.get(s).as_secs_f64()))
    }
}
