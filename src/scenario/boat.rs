//! `[boat]`: a hull preset and any keys that override it.
//!
//! Only the file's shape lives here. The presets, and whether the resolved hull
//! is physically sound, belong to `boats::hull`, which reads this section.

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct BoatConfig {
    /// `"heron"`, `"tank"` or `"otter"`; other keys override the preset.
    #[serde(default)]
    pub preset: Option<String>,
    pub mass: Option<f64>,
    pub length: Option<f64>,
    pub width: Option<f64>,
    /// About the centre of gravity, kg m².
    pub yaw_inertia: Option<f64>,
    /// Centre of gravity ahead of the hull centre, m.
    pub cg_x: Option<f64>,
    /// Added mass in surge, sway, yaw (kg, kg, kg m²).
    pub added_mass: Option<[f64; 3]>,
    /// Sway–yaw added mass Y_ṙ = N_v̇, kg m.
    pub added_mass_sway_yaw: Option<f64>,
    pub thruster_x: Option<f64>,
    pub thruster_y: Option<f64>,
    pub thrust_forward: Option<f64>,
    pub thrust_reverse: Option<f64>,
    pub thruster_tau: Option<f64>,
    pub damping_linear: Option<[f64; 3]>,
    pub damping_quadratic: Option<[f64; 3]>,
    /// Cross-flow drag coefficient ½ ρ T C_D, kg/m² (0: none).
    pub cross_flow_drag: Option<f64>,
    /// Bang-bang turn rate, rad/s.
    pub turn_rate: Option<f64>,
    /// Largest heading change inside the region after a crossing, rad.
    pub max_turn: Option<f64>,
    /// Speed-loop proportional gain, N per m/s.
    pub speed_gain: Option<f64>,
    /// Yaw-rate-loop proportional gain, N m per rad/s.
    pub yaw_gain: Option<f64>,
    /// Give way to a boat ahead that would pass closer than this, centre to
    /// centre, m; 0 turns it off.
    pub avoid_distance: Option<f64>,
    /// Home on the last crossing point after half a turn outside (default true).
    pub homing: Option<bool>,
}
