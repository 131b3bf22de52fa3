//! Hull, thruster and damping parameters, with three presets.
//!
//! The parameters feed the 3-DOF maneuvering model of `maneuvering`: rigid-body mass
//! and yaw inertia with the centre of gravity `cg_x` ahead of the hull centre, added
//! mass in surge, sway and yaw (and an optional sway–yaw coupling), linear and
//! quadratic damping per axis, and optional cross-flow drag. All act on the velocity
//! relative to the water.
//!
//! `otter` is Fossen's Otter USV with the published parameters; `heron` and `tank`
//! are estimates (see each preset for what is measured and what is assumed).

use serde::Serialize;

use crate::error::{InputError, InputResult, check_positive, check_range};
use crate::scenario::BoatConfig;
use nalgebra::Matrix3;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoatParams {
    pub preset: String,
    /// Dry mass, kg.
    pub mass: f64,
    /// Hull length and width, m.
    pub length: f64,
    pub width: f64,
    /// Yaw inertia about the centre of gravity, kg m².
    pub yaw_inertia: f64,
    /// Centre of gravity ahead of the hull centre (the body origin), m.
    pub cg_x: f64,
    /// Added mass X_u̇, Y_v̇ (kg) and N_ṙ (kg m²), as positive magnitudes.
    pub added_mass: [f64; 3],
    /// Sway–yaw added mass Y_ṙ = N_v̇, kg m (positive magnitude, like `added_mass`).
    pub added_mass_sway_yaw: f64,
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
    /// Cross-flow drag coefficient ½ ρ T C_D (draft T, 2-D drag coefficient C_D),
    /// kg/m², applied along `length` by strip theory; 0 turns it off.
    pub cross_flow_drag: f64,
    /// Bang-bang turn rate, rad/s.
    pub turn_rate: f64,
    /// Largest heading change inside the region after a crossing, rad.
    pub max_turn: f64,
    /// Speed loop gain, N per m/s.
    pub speed_gain: f64,
    /// Yaw-rate loop gain, N m per rad/s.
    pub yaw_gain: f64,
    /// Give way to a boat ahead that would pass closer than this, centre to centre,
    /// m; 0: never (`control::avoidance`).
    pub avoid_distance: f64,
    /// Home on the last crossing point after half a turn outside
    /// (`control::tracker`); false: circle until the search spiral, as before it.
    pub homing: bool,
}

/// The margin the field boats keep, in hull lengths, centre to centre (a fifth of a
/// hull length of water between two hulls end to end). 1.0 and 1.1 let two Herons
/// meeting head-on on `advected-dye`'s folded patch jam; 1.5 had the tank's boats,
/// which never come within 1.8 hull lengths, give way on passes that were clear.
const AVOID_HULL_LENGTHS: f64 = 1.2;

impl BoatParams {
    /// A Clearpath-Heron-like field boat. Mass, size, thruster geometry, thrust
    /// range, damping and time constant are the published Heron simulation figures
    /// quoted in the project's requirements (issue 5); the yaw inertia is that of a
    /// uniform 1.35 × 1.0 m plate, and the added masses (5 %, 20 % of the mass and
    /// 10 % of the inertia) are typical small-catamaran fractions. Assumed: the centre
    /// of gravity at the hull centre (x_g = 0), no sway–yaw added mass, and no
    /// cross-flow drag (the quadratic sway and yaw damping stand in for it).
    pub fn heron() -> Self {
        let (mass, length) = (28.0, 1.35);
        let yaw_inertia = mass * (length * length + 1.0f64.powi(2)) / 12.0;
        Self {
            preset: "heron".into(),
            mass,
            length,
            width: 1.0,
            yaw_inertia,
            cg_x: 0.0,
            added_mass: [0.05 * mass, 0.2 * mass, 0.1 * yaw_inertia],
            added_mass_sway_yaw: 0.0,
            thruster_x: 0.53,
            thruster_y: 0.378,
            thrust_forward: 33.6,
            thrust_reverse: 19.9,
            thruster_tau: 0.05,
            damping_linear: [16.45, 15.80, 6.0],
            damping_quadratic: [2.94, 2.76, 5.0],
            cross_flow_drag: 0.0,
            turn_rate: 0.35,
            max_turn: 2.5,
            speed_gain: 60.0,
            yaw_gain: 25.0,
            avoid_distance: AVOID_HULL_LENGTHS * length,
            homing: true,
        }
    }

    /// A small tank-scale boat like the mCoSTe ASVs (paper Fig. 7): about 30 cm
    /// long, two stern propellers, top speed about 0.3 m/s. Estimates throughout; the
    /// same added-mass fractions and assumptions as `heron` (x_g = 0, no sway–yaw
    /// added mass, no cross-flow drag).
    pub fn tank() -> Self {
        let mass = 1.2;
        let yaw_inertia = mass * (0.30f64.powi(2) + 0.12f64.powi(2)) / 12.0;
        Self {
            preset: "tank".into(),
            mass,
            length: 0.30,
            width: 0.12,
            yaw_inertia,
            cg_x: 0.0,
            added_mass: [0.05 * mass, 0.2 * mass, 0.1 * yaw_inertia],
            added_mass_sway_yaw: 0.0,
            thruster_x: 0.13,
            thruster_y: 0.045,
            thrust_forward: 0.25,
            thrust_reverse: 0.15,
            thruster_tau: 0.1,
            damping_linear: [1.2, 4.0, 0.02],
            damping_quadratic: [1.0, 3.0, 0.01],
            cross_flow_drag: 0.0,
            turn_rate: 1.2,
            max_turn: 2.5,
            speed_gain: 3.0,
            yaw_gain: 0.05,
            // Off: lab boats in a tank bump. On a patch as small as their spacing,
            // turning away from each other loses the patch (the recorded dye at half
            // its size lost a boat at 35 s with 1.2 hull lengths).
            avoid_distance: 0.0,
            homing: true,
        }
    }

    /// Fossen's Otter USV (Maritime Robotics, 2.0 m, 55 kg), with the parameters of
    /// his model `src/python_vehicle_simulator/vehicles/otter.py` in
    /// github.com/cybergalactic/PythonVehicleSimulator, commit c717e073d7a8 (2025-05-13),
    /// reduced to surge, sway and yaw. Names in backticks are that file's.
    ///
    /// - Mass: the 55 kg hull (`m`) and the 25 kg payload (`mp`) together; centre of
    ///   gravity at x = 0.2 m for the hull and 0.05 m for the payload (`rg`, `rp`),
    ///   combined by mass.
    /// - Yaw inertia as otter.py builds `Ig[2,2]`: the hull's radius of gyration
    ///   `R66` = 0.25 L, plus the parallel-axis terms of the hull (at the combined centre
    ///   of gravity) and of the payload (at its own x).
    /// - Added mass (`Xudot`, `Yvdot`, `Nrdot`): 0.1 and 1.5 times the hull mass, 1.7
    ///   times the yaw inertia; no sway–yaw added mass.
    /// - Damping: X_u from the 24.4 kgf bollard pull at the 6 kn top speed (`Umax`);
    ///   Y_v = M₂₂ / `T_sway` and N_r = M₃₃ / `T_yaw`, both time constants 1 s; the
    ///   quadratic yaw damping is 10 N_r; no quadratic surge or sway damping.
    /// - Cross-flow drag (`crossFlowDrag`): ½ ρ T C_D with ρ = 1026 kg/m³, the draft
    ///   T = ∇ / (2 `Cb_pont` `B_pont` L) of the displaced volume ∇ = 80 kg / 1025 kg/m³,
    ///   and Hoerner's 2-D coefficient (`Hoerner`) at `B_pont` / 2T = 0.64, between its
    ///   table points (0.5585, 1.0836) and (0.6464, 0.9986).
    /// - Thrusters at y = ±0.395 m (`y_pont`), each up to half the 24.4 kgf forward and
    ///   13.6 kgf reverse bollard pull (`n_max`, `n_min`), with g = 9.81 m/s²; time
    ///   constant 0.1 s (`T_n`, which otter.py puts on the propeller speed; here it is on
    ///   the thrust).
    /// - Length 2.0 m and beam 1.08 m (`L`, `B`).
    ///
    /// Not from otter.py: `thruster_x` (the stern, for drawing only) and the tracker's
    /// turn rate and gains, chosen for this project's controller.
    pub fn otter() -> Self {
        let g = 9.81;
        let (hull, payload) = (55.0f64, 25.0f64);
        let mass = hull + payload;
        let length = 2.0f64;
        let cg_x = (hull * 0.2 + payload * 0.05) / mass;
        let yaw_inertia = hull * (0.25 * length).powi(2) + hull * cg_x * cg_x + payload * 0.05f64.powi(2);
        let added_mass = [0.1 * hull, 1.5 * hull, 1.7 * yaw_inertia];
        let sway_mass = mass + added_mass[1];
        let yaw_mass = yaw_inertia + mass * cg_x * cg_x + added_mass[2];
        let top_speed = 6.0 * 0.5144;
        let draft = (mass / 1025.0) / (2.0 * 0.4 * 0.25 * length);
        let (b0, c0, b1, c1) = (0.5585, 1.0836, 0.6464, 0.9986);
        let drag_coefficient = c0 + (0.25 / (2.0 * draft) - b0) / (b1 - b0) * (c1 - c0);
        Self {
            preset: "otter".into(),
            mass,
            length,
            width: 1.08,
            yaw_inertia,
            cg_x,
            added_mass,
            added_mass_sway_yaw: 0.0,
            thruster_x: 0.5 * length,
            thruster_y: 0.395,
            thrust_forward: 0.5 * 24.4 * g,
            thrust_reverse: 0.5 * 13.6 * g,
            thruster_tau: 0.1,
            damping_linear: [24.4 * g / top_speed, sway_mass / 1.0, yaw_mass / 1.0],
            damping_quadratic: [0.0, 0.0, 10.0 * yaw_mass],
            cross_flow_drag: 0.5 * 1026.0 * draft * drag_coefficient,
            turn_rate: 0.3,
            max_turn: 2.5,
            speed_gain: 170.0,
            yaw_gain: 130.0,
            avoid_distance: AVOID_HULL_LENGTHS * length,
            homing: true,
        }
    }

    /// The preset named in `[boat]`, with any explicit keys applied on top, checked
    /// for a sound hull (field names relative to `[boat]`).
    pub fn from_config(cfg: &BoatConfig) -> InputResult<Self> {
        let mut p = match cfg.preset.as_deref() {
            Some("heron") | None => Self::heron(),
            Some("tank") => Self::tank(),
            Some("otter") => Self::otter(),
            Some(other) => {
                return Err(InputError::arg(
                    "preset",
                    format!("unknown boat preset `{other}`; allowed: \"heron\", \"tank\", \"otter\""),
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
            cg_x,
            added_mass,
            added_mass_sway_yaw,
            thruster_x,
            thruster_y,
            thrust_forward,
            thrust_reverse,
            thruster_tau,
            damping_linear,
            damping_quadratic,
            cross_flow_drag,
            turn_rate,
            max_turn,
            speed_gain,
            yaw_gain,
            avoid_distance,
            homing
        );
        p.validate()?;
        Ok(p)
    }

    pub fn validate(&self) -> InputResult<()> {
        check_positive("mass", self.mass)?;
        check_positive("length", self.length)?;
        check_positive("width", self.width)?;
        check_positive("yaw_inertia", self.yaw_inertia)?;
        check_range("cg_x", self.cg_x, -0.5 * self.length, 0.5 * self.length)
            .map_err(|e| InputError { message: format!("{} (within the hull length)", e.message), ..e })?;
        for (i, a) in self.added_mass.iter().enumerate() {
            check_range(&format!("added_mass[{i}]"), *a, 0.0, 1e6)?;
        }
        check_range("added_mass_sway_yaw", self.added_mass_sway_yaw, -1e6, 1e6)?;
        check_positive("thruster_x", self.thruster_x)?;
        check_positive("thruster_y", self.thruster_y)?;
        check_positive("thrust_forward", self.thrust_forward)?;
        check_range("thrust_reverse", self.thrust_reverse, 0.0, 1e6)?;
        check_positive("thruster_tau", self.thruster_tau)?;
        for i in 0..3 {
            check_range(&format!("damping_linear[{i}]"), self.damping_linear[i], 0.0, 1e6)?;
            check_range(&format!("damping_quadratic[{i}]"), self.damping_quadratic[i], 0.0, 1e6)?;
        }
        check_range("cross_flow_drag", self.cross_flow_drag, 0.0, 1e6)?;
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
        check_range("avoid_distance", self.avoid_distance, 0.0, 1e3)?;
        // Cholesky succeeds exactly when the (symmetric) mass matrix is positive definite.
        if self.mass_matrix().cholesky().is_none() {
            return Err(InputError::arg(
                "added_mass_sway_yaw",
                format!(
                    "the mass matrix M = M_RB + M_A must be positive definite; with cg_x = {} and \
                     added_mass_sway_yaw = {} it is not (reduce them, or raise the sway mass or yaw inertia)",
                    self.cg_x, self.added_mass_sway_yaw
                ),
            ));
        }
        Ok(())
    }

    /// Mass of Rapier's body: the rigid-body mass, which contacts act with.
    pub fn rigid_mass(&self) -> f64 {
        self.mass
    }

    /// Yaw inertia of Rapier's body, about the hull centre: I_g + m x_g².
    pub fn rigid_yaw_inertia(&self) -> f64 {
        self.yaw_inertia + self.mass * self.cg_x * self.cg_x
    }

    /// Steady surge speed with both thrusters at full forward thrust in still water:
    /// the positive root of X_|u|u u² + X_u u = 2 T_max.
    pub fn top_speed(&self) -> f64 {
        let a = self.damping_quadratic[0];
        let b = self.damping_linear[0];
        let c = -2.0 * self.thrust_forward;
        if a <= 0.0 { -c / b } else { (-b + (b * b - 4.0 * a * c).sqrt()) / (2.0 * a) }
    }

    /// −D(ν) ν: the damping force and moment (surge, sway, yaw) at the body-frame
    /// velocity ν relative to the water, cross-flow drag included.
    pub fn damping(&self, u: f64, v: f64, r: f64) -> [f64; 3] {
        let d = |i: usize, x: f64| -(self.damping_linear[i] + self.damping_quadratic[i] * x.abs()) * x;
        let (y_cf, n_cf) = cross_flow_drag(self.cross_flow_drag, self.length, v, r);
        [d(0, u), d(1, v) + y_cf, d(2, r) + n_cf]
    }

    /// M = M_RB + M_A (symmetric), about the hull centre (see `maneuvering`).
    pub fn mass_matrix(&self) -> Matrix3<f64> {
        let [x, y, n] = self.added_mass;
        let mxg = self.mass * self.cg_x;
        let iz = self.yaw_inertia + self.mass * self.cg_x * self.cg_x;
        let yr = self.added_mass_sway_yaw;
        Matrix3::new(self.mass + x, 0.0, 0.0, 0.0, self.mass + y, mxg + yr, 0.0, mxg + yr, iz + n)
    }
}

/// Cross-flow drag stations: 21 stations L/20 apart, each weighted L/20, as in the
/// reference model (Fossen's strip-theory sum over −L/2 ..= L/2).
const CROSS_FLOW_INTERVALS: usize = 20;

/// Cross-flow drag (sway force, yaw moment) by strip theory: each station at x along
/// the hull sees the transverse flow v + x r and is dragged by −k |v + x r| (v + x r) dx,
/// where k = ½ ρ T C_D (draft T, 2-D drag coefficient C_D). k = 0 turns it off.
pub fn cross_flow_drag(k: f64, length: f64, v: f64, r: f64) -> (f64, f64) {
    if k == 0.0 {
        return (0.0, 0.0);
    }
    let dx = length / CROSS_FLOW_INTERVALS as f64;
    (0..=CROSS_FLOW_INTERVALS).fold((0.0, 0.0), |(y, n), i| {
        let x = -0.5 * length + i as f64 * dx;
        let w = v + x * r;
        let f = -k * w.abs() * w * dx;
        (y + f, n + x * f)
    })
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
    fn otter_matches_the_reference_models_numbers() {
        // otter.py (c717e07): M[0,0], M[1,1], M[5,5], D diagonal, draft T, bollard thrust.
        let p = BoatParams::otter();
        assert!((p.cg_x - 0.153125).abs() < 1e-12);
        assert!((p.mass + p.added_mass[0] - 85.5).abs() < 1e-12);
        assert!((p.damping_linear[0] - 77.554432).abs() < 1e-6);
        assert!((p.damping_linear[1] - 162.5).abs() < 1e-12);
        assert!((p.damping_linear[2] - 42.65145).abs() < 1e-5);
        assert!((p.thrust_forward - 119.682).abs() < 1e-9);
        assert!((p.thrust_reverse - 66.708).abs() < 1e-9);
        // ½ · 1026 · 0.195122 · 1.004184.
        assert!((p.cross_flow_drag - 100.516416).abs() < 1e-5, "{}", p.cross_flow_drag);
        // Top speed is the 6 kn the surge damping was set from.
        assert!((p.top_speed() - 6.0 * 0.5144).abs() < 1e-9);
        p.validate().unwrap();
    }

    #[test]
    fn a_centre_of_gravity_off_the_hull_is_rejected() {
        let cfg = BoatConfig { preset: Some("otter".into()), cg_x: Some(1.5), ..Default::default() };
        let e = BoatParams::from_config(&cfg).unwrap_err().to_string();
        assert!(e.contains("cg_x") && e.contains("within the hull length"), "{e}");
    }

    #[test]
    fn unknown_preset_is_rejected() {
        let cfg = BoatConfig { preset: Some("yacht".into()), ..Default::default() };
        let e = BoatParams::from_config(&cfg).unwrap_err().to_string();
        assert!(e.contains("unknown boat preset `yacht`"), "{e}");
    }
}
