//! Hull, thruster and damping parameters, with two presets.
//!
//! Drag is Fossen-style 3-DOF damping in the body frame, on the velocity
//! relative to the water: X = −(X_u + X_|u|u |u|) u, likewise for sway (v) and
//! yaw (r).
//!
//! **Added mass.** Rapier gives a body one isotropic translational mass, so the
//! body gets m + X_u̇ (the surge added mass) and yaw inertia I_z + N_ṙ. The extra
//! sway added mass (Y_v̇ − X_u̇) is not modelled; for a boat that mostly moves
//! forward, with strong sway damping, this is a small error.

use serde::Serialize;

use crate::error::{InputError, InputResult, check_positive, check_range};
use crate::scenario::BoatConfig;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoatParams {
    pub preset: String,
    /// Dry mass, kg.
    pub mass: f64,
    /// Hull length and width, m.
    pub length: f64,
    pub width: f64,
    /// Yaw inertia of the dry hull, kg m².
    pub yaw_inertia: f64,
    /// Added mass X_u̇, Y_v̇ (kg) and N_ṙ (kg m²).
    pub added_mass: [f64; 3],
    /// Thrusters sit at (−thruster_x, ±thruster_y) in the body frame, m.
    pub thruster_x: f64,
    pub thruster_y: f64,
    /// Maximum forward and reverse thrust per thruster, N (both positive).
    pub thrust_forward: f64,
    pub thrust_reverse: f64,
    /// First-order thruster time constant, s.
    pub thruster_tau: f64,
    /// Linear damping in surge, sway, yaw.
    pub damping_linear: [f64; 3],
    /// Quadratic damping in surge, sway, yaw.
    pub damping_quadratic: [f64; 3],
    /// Bang-bang turn rate, rad/s.
    pub turn_rate: f64,
    /// Largest heading change inside the region after a crossing, rad.
    pub max_turn: f64,
    /// Speed loop gain, N per m/s.
    pub speed_gain: f64,
    /// Yaw-rate loop gain, N m per rad/s.
    pub yaw_gain: f64,
}

impl BoatParams {
    /// A Clearpath-Heron-like field boat. Mass, size, thruster geometry, thrust
    /// range, damping and time constant are the published Heron simulation figures
    /// quoted in the project's requirements (issue 5); the yaw inertia is that of a
    /// uniform 1.35 × 1.0 m plate, and the added masses (5 %, 20 % of the mass and
    /// 10 % of the inertia) are typical small-catamaran fractions.
    pub fn heron() -> Self {
        let mass = 28.0;
        let yaw_inertia = mass * (1.35f64.powi(2) + 1.0f64.powi(2)) / 12.0;
        Self {
            preset: "heron".into(),
            mass,
            length: 1.35,
            width: 1.0,
            yaw_inertia,
            added_mass: [0.05 * mass, 0.2 * mass, 0.1 * yaw_inertia],
            thruster_x: 0.53,
            thruster_y: 0.378,
            thrust_forward: 33.6,
            thrust_reverse: 19.9,
            thruster_tau: 0.05,
            damping_linear: [16.45, 15.80, 6.0],
            damping_quadratic: [2.94, 2.76, 5.0],
            turn_rate: 0.35,
            max_turn: 2.5,
            speed_gain: 60.0,
            yaw_gain: 25.0,
        }
    }

    /// A small tank-scale boat like the mCoSTe ASVs (paper Fig. 7): about 30 cm
    /// long, two stern propellers, top speed about 0.3 m/s.
    pub fn tank() -> Self {
        let mass = 1.2;
        let yaw_inertia = mass * (0.30f64.powi(2) + 0.12f64.powi(2)) / 12.0;
        Self {
            preset: "tank".into(),
            mass,
            length: 0.30,
            width: 0.12,
            yaw_inertia,
            added_mass: [0.05 * mass, 0.2 * mass, 0.1 * yaw_inertia],
            thruster_x: 0.13,
            thruster_y: 0.045,
            thrust_forward: 0.25,
            thrust_reverse: 0.15,
            thruster_tau: 0.1,
            damping_linear: [1.2, 4.0, 0.02],
            damping_quadratic: [1.0, 3.0, 0.01],
            turn_rate: 1.2,
            max_turn: 2.5,
            speed_gain: 3.0,
            yaw_gain: 0.05,
        }
    }

    /// The preset named in `[boat]`, with any explicit keys applied on top, checked
    /// for a sound hull (field names relative to `[boat]`).
    pub fn from_config(cfg: &BoatConfig) -> InputResult<Self> {
        let mut p = match cfg.preset.as_deref() {
            Some("heron") | None => Self::heron(),
            Some("tank") => Self::tank(),
            Some(other) => {
                return Err(InputError::arg(
                    "preset",
                    format!("unknown boat preset `{other}`; allowed: \"heron\", \"tank\""),
                ));
            }
        };
        macro_rules! set {
            ($($f:ident),*) => { $( if let Some(v) = cfg.$f { p.$f = v; } )* };
        }
        set!(
            mass,
            length,
            width,
            yaw_inertia,
            added_mass,
            thruster_x,
            thruster_y,
            thrust_forward,
            thrust_reverse,
            thruster_tau,
            damping_linear,
            damping_quadratic,
            turn_rate,
            max_turn,
            speed_gain,
            yaw_gain
        );
        p.validate()?;
        Ok(p)
    }

    pub fn validate(&self) -> InputResult<()> {
        check_positive("mass", self.mass)?;
        check_positive("length", self.length)?;
        check_positive("width", self.width)?;
        check_positive("yaw_inertia", self.yaw_inertia)?;
        for (i, a) in self.added_mass.iter().enumerate() {
            check_range(&format!("added_mass[{i}]"), *a, 0.0, 1e6)?;
        }
        check_positive("thruster_x", self.thruster_x)?;
        check_positive("thruster_y", self.thruster_y)?;
        check_positive("thrust_forward", self.thrust_forward)?;
        check_range("thrust_reverse", self.thrust_reverse, 0.0, 1e6)?;
        check_positive("thruster_tau", self.thruster_tau)?;
        for i in 0..3 {
            check_range(&format!("damping_linear[{i}]"), self.damping_linear[i], 0.0, 1e6)?;
            check_range(&format!("damping_quadratic[{i}]"), self.damping_quadratic[i], 0.0, 1e6)?;
        }
        if self.damping_linear[0] + self.damping_quadratic[0] <= 0.0 {
            return Err(InputError::arg(
                "damping_linear",
                "surge damping must be positive, or top speed is unbounded",
            ));
        }
        check_positive("turn_rate", self.turn_rate)?;
        check_range("max_turn", self.max_turn, 0.05, std::f64::consts::PI)?;
        check_positive("speed_gain", self.speed_gain)?;
        check_positive("yaw_gain", self.yaw_gain)?;
        Ok(())
    }

    /// Mass Rapier integrates with (dry mass + surge added mass).
    pub fn rigid_mass(&self) -> f64 {
        self.mass + self.added_mass[0]
    }

    pub fn rigid_yaw_inertia(&self) -> f64 {
        self.yaw_inertia + self.added_mass[2]
    }

    /// Steady surge speed with both thrusters at full forward thrust in still water:
    /// the positive root of X_|u|u u² + X_u u = 2 T_max.
    pub fn top_speed(&self) -> f64 {
        let a = self.damping_quadratic[0];
        let b = self.damping_linear[0];
        let c = -2.0 * self.thrust_forward;
        if a <= 0.0 { -c / b } else { (-b + (b * b - 4.0 * a * c).sqrt()) / (2.0 * a) }
    }

    /// Damping force/moment (surge, sway, yaw) for body-frame relative velocities.
    pub fn damping(&self, u: f64, v: f64, r: f64) -> [f64; 3] {
        let d = |i: usize, x: f64| -(self.damping_linear[i] + self.damping_quadratic[i] * x.abs()) * x;
        [d(0, u), d(1, v), d(2, r)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heron_top_speed_balances_drag() {
        let p = BoatParams::heron();
        let u = p.top_speed();
        let [x, _, _] = p.damping(u, 0.0, 0.0);
        assert!((x + 2.0 * p.thrust_forward).abs() < 1e-9);
        assert!((2.0..3.0).contains(&u), "{u}");
    }

    #[test]
    fn unknown_preset_is_rejected() {
        let cfg = BoatConfig { preset: Some("yacht".into()), ..Default::default() };
        let e = BoatParams::from_config(&cfg).unwrap_err().to_string();
        assert!(e.contains("unknown boat preset `yacht`"), "{e}");
    }
}
