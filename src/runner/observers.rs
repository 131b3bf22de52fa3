//! Two observers of a run: the per-tick history and the progress bar.

use crate::simulation::{MetricRow, Observer, RunError, RunOutput, Simulation};

/// Keeps every tick's [`MetricRow`]; the rows go to [`RunOutput::history`].
#[derive(Default)]
pub struct HistoryObserver {
    rows: Vec<MetricRow>,
}

impl Observer for HistoryObserver {
    fn on_tick(&mut self, sim: &Simulation) -> Result<(), RunError> {
        self.rows.extend(sim.last_row().cloned());
        Ok(())
    }

    fn on_finish(&mut self, _sim: &Simulation, output: &mut RunOutput) -> Result<(), RunError> {
        output.history = std::mem::take(&mut self.rows);
        Ok(())
    }
}

/// A progress bar on stderr, in physics steps.
pub struct ProgressObserver {
    bar: indicatif::ProgressBar,
}

impl ProgressObserver {
    pub fn new(sim: &Simulation) -> Self {
        let bar = indicatif::ProgressBar::new(sim.clock().total_steps as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} {msg} [{bar:40}] {percent}% sim {pos}/{len} steps, eta {eta}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar.set_message(sim.scenario().name.clone());
        Self { bar }
    }
}

impl Observer for ProgressObserver {
    fn on_step(&mut self, sim: &Simulation) -> Result<(), RunError> {
        if sim.step_index() % 256 == 0 {
            self.bar.set_position(sim.step_index() as u64);
        }
        Ok(())
    }

    fn on_finish(&mut self, _sim: &Simulation, _output: &mut RunOutput) -> Result<(), RunError> {
        self.bar.finish_and_clear();
        Ok(())
    }
}
