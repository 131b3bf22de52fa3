//! Events: what happened in a run, for the log and the recording.

/// Something that happened in a run: enclosure, a dropout, a fault, lost messages.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    pub t: f64,
    pub text: String,
    /// A fault or a loss, rather than progress.
    pub warning: bool,
}

impl Event {
    pub fn info(t: f64, text: String) -> Self {
        Self { t, text, warning: false }
    }

    pub fn warning(t: f64, text: String) -> Self {
        Self { t, text, warning: true }
    }
}
