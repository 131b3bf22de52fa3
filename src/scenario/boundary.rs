//! `[boundary]`: which dye boundary the boats track.

use serde::{Deserialize, Serialize};

use super::{check_finite2, default_period, one};
use crate::error::{InputError, InputResult, check_count, check_positive, check_range};

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum BoundaryConfig {
    /// The paper's Sec. 6.1 boundary.
    AnalyticPaper {
        #[serde(default = "one")]
        scale: f64,
        #[serde(default)]
        offset: [f64; 2],
        #[serde(default = "one")]
        time_scale: f64,
        /// A uniform water current, m/s.
        #[serde(default)]
        current: [f64; 2],
    },
    /// Contour frames from a CSV file (`t,x,y`).
    Recorded {
        file: std::path::PathBuf,
        #[serde(default = "one")]
        scale: f64,
        #[serde(default)]
        offset: [f64; 2],
        #[serde(default = "one")]
        time_scale: f64,
        /// Recorded time (after `time_scale`) that simulation t = 0 maps to.
        #[serde(default)]
        start: f64,
        #[serde(default)]
        current: [f64; 2],
    },
    /// A dye patch carried by a cellular flow.
    Advected {
        /// Circle patch centre (used with `radius`).
        #[serde(default)]
        center: Option<[f64; 2]>,
        #[serde(default)]
        radius: Option<f64>,
        /// Or an explicit polygon patch.
        #[serde(default)]
        polygon: Option<Vec<[f64; 2]>>,
        /// Side of one flow cell, m.
        cell_size: f64,
        /// Peak flow speed, m/s.
        strength: f64,
        /// Lateral oscillation of the cells, as a fraction of `cell_size`.
        #[serde(default)]
        modulation: f64,
        /// Period of the oscillation, s.
        #[serde(default = "default_period")]
        period: f64,
        /// Lower-left corner of the cell lattice.
        #[serde(default)]
        origin: [f64; 2],
        /// Longest contour segment before a point is inserted, m.
        #[serde(default)]
        max_segment: Option<f64>,
        /// Most contour vertices; past it the spacing grows with the contour's length.
        #[serde(default = "default_max_vertices")]
        max_vertices: i64,
        /// Fraction of the flow that acts on the boats as water current (0..=1).
        #[serde(default = "one")]
        current_factor: f64,
    },
}

/// Contour vertices of an advected patch before it is coarsened: far above what a
/// shipped run reaches (about 470 at 420 s, 500 at 600 s on `advected-dye`).
fn default_max_vertices() -> i64 {
    4000
}

impl BoundaryConfig {
    /// Range checks; field names are relative to `[boundary]`.
    pub(super) fn validate(&self) -> InputResult<()> {
        match self {
            BoundaryConfig::AnalyticPaper { scale, offset, time_scale, current } => {
                check_positive("scale", *scale)?;
                check_finite2("offset", offset)?;
                check_positive("time_scale", *time_scale)?;
                check_finite2("current", current)?;
            }
            BoundaryConfig::Recorded { file, scale, offset, time_scale, start, current } => {
                if file.as_os_str().is_empty() {
                    return Err(InputError::arg("file", "must name a CSV file of contour frames"));
                }
                check_positive("scale", *scale)?;
                check_finite2("offset", offset)?;
                check_positive("time_scale", *time_scale)?;
                check_range("start", *start, -1e9, 1e9)?;
                check_finite2("current", current)?;
            }
            BoundaryConfig::Advected {
                center,
                radius,
                polygon,
                cell_size,
                strength,
                modulation,
                period,
                origin,
                max_segment,
                max_vertices,
                current_factor,
            } => {
                validate_patch(center, radius, polygon)?;
                check_positive("cell_size", *cell_size)?;
                check_range("strength", *strength, 0.0, 100.0)?;
                check_range("modulation", *modulation, 0.0, 1.0)?;
                check_positive("period", *period)?;
                check_finite2("origin", origin)?;
                if let Some(m) = max_segment {
                    check_positive("max_segment", *m)?;
                }
                check_count("max_vertices", *max_vertices, 16, 1_000_000)?;
                check_range("current_factor", *current_factor, 0.0, 1.0)?;
            }
        }
        Ok(())
    }
}

/// An advected patch is a circle (`center` + `radius`) or a `polygon`, never both.
fn validate_patch(
    center: &Option<[f64; 2]>,
    radius: &Option<f64>,
    polygon: &Option<Vec<[f64; 2]>>,
) -> InputResult<()> {
    match (center, radius, polygon) {
        (Some(c), Some(r), None) => {
            check_finite2("center", c)?;
            check_positive("radius", *r)
        }
        (None, None, Some(p)) => {
            if p.len() < 3 {
                return Err(InputError::arg("polygon", "needs at least 3 vertices"));
            }
            p.iter().try_for_each(|v| check_finite2("polygon", v))
        }
        _ => Err(InputError::arg(
            "center",
            "give either `center` and `radius` (a circle patch) or `polygon`, not both",
        )),
    }
}
