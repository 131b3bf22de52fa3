//! Why a run cannot go on.

use crate::error::InputError;

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{0}")]
    Input(#[from] InputError),
    #[error("{0}")]
    Recording(String),
    #[error("boat {robot} was lost at t = {t:.1} s: {distance:.1} m from the boundary")]
    BoatLost { robot: usize, t: f64, distance: f64 },
}
