//! The 3-DOF maneuvering model of a surface craft (Fossen, *Handbook of Marine Craft
//! Hydrodynamics and Motion Control*, 2nd ed., 2021, ch. 6):
//!
//! ```text
//! M ν̇ + C(ν) ν + D(ν) ν = τ,    ν = (u, v, r) relative to the water
//!
//! M    = M_RB + M_A
//! M_RB = [ m  0      0    ]     M_A = [ X  0    0   ]
//!        [ 0  m      m x_g]           [ 0  Y    Y_r ]
//!        [ 0  m x_g  I_z  ]           [ 0  Y_r  N   ]
//! C_RB = [ 0            0     −m (x_g r + v)]
//!        [ 0            0      m u          ]
//!        [ m (x_g r + v) −m u  0            ]
//! C_A  = [ 0           0     −(Y v + Y_r r)]
//!        [ 0           0      X u          ]
//!        [ Y v + Y_r r −X u   0            ]
//! D(ν)ν = D_l ν + D_q |ν| ν + cross-flow drag
//! ```
//!
//! about the body origin, the hull's centre: x forward, y to port, z up. The equations
//! have the same form as in Fossen's x-forward, y-starboard, z-down frame (both are
//! right-handed and the hull is port–starboard symmetric, y_g = 0). I_z = I_g + m x_g² is
//! the yaw inertia about the origin; X, Y, N, Y_r are the added masses −X_u̇, −Y_v̇, −N_ṙ,
//! −Y_ṙ (= −N_v̇), all written positive. The yaw row of C_A holds the Munk moment
//! (Y − X) u v, which with the m x_g coupling sets how tightly a boat turns. Both C
//! matrices are skew-symmetric, so they do no work: νᵀ C(ν) ν = 0.
//!
//! Currents: ν is the velocity relative to the water, with the current irrotational
//! and uniform over the hull and constant in time. Then the rigid-body terms may be
//! written in the relative velocity too (Fossen 2021, ch. 10, irrotational constant
//! current), which is what this model does.

use nalgebra::{Matrix3, Vector3};

use super::hull::BoatParams;
#[cfg(test)]
use super::hull::cross_flow_drag;
use crate::error::InputResult;

#[derive(Debug, Clone)]
pub struct ManeuveringModel {
    params: BoatParams,
    mass: Matrix3<f64>,
    mass_inv: Matrix3<f64>,
}

impl ManeuveringModel {
    /// The model of a hull, once the hull is sound (its mass matrix symmetric
    /// positive definite among the checks of [`BoatParams::validate`]).
    pub fn new(params: &BoatParams) -> InputResult<Self> {
        params.validate()?;
        let mass = params.mass_matrix();
        let chol = mass.cholesky().expect("validate checked that M is positive definite");
        Ok(Self { params: params.clone(), mass, mass_inv: chol.inverse() })
    }

    pub fn mass_matrix(&self) -> Matrix3<f64> {
        self.mass
    }

    /// C_RB(ν) + C_A(ν).
    pub fn coriolis_matrix(&self, nu: Vector3<f64>) -> Matrix3<f64> {
        self.coriolis_rigid(nu) + self.coriolis_added(nu)
    }

    pub fn coriolis_rigid(&self, nu: Vector3<f64>) -> Matrix3<f64> {
        let p = &self.params;
        let (u, v, r) = (nu.x, nu.y, nu.z);
        let a = p.mass * (p.cg_x * r + v);
        let b = p.mass * u;
        Matrix3::new(0.0, 0.0, -a, 0.0, 0.0, b, a, -b, 0.0)
    }

    pub fn coriolis_added(&self, nu: Vector3<f64>) -> Matrix3<f64> {
        let p = &self.params;
        let [x, y, _] = p.added_mass;
        let (u, v, r) = (nu.x, nu.y, nu.z);
        let a = y * v + p.added_mass_sway_yaw * r;
        let b = x * u;
        Matrix3::new(0.0, 0.0, -a, 0.0, 0.0, b, a, -b, 0.0)
    }

    /// ν̇ = M⁻¹ (τ − C(ν) ν − D(ν) ν) for the relative velocity ν and the thrust τ.
    pub fn acceleration(&self, nu: Vector3<f64>, tau: Vector3<f64>) -> Vector3<f64> {
        let damping = Vector3::from(self.params.damping(nu.x, nu.y, nu.z));
        self.mass_inv * (tau - self.coriolis_matrix(nu) * nu + damping)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn otter() -> ManeuveringModel {
        ManeuveringModel::new(&BoatParams::otter()).unwrap()
    }

    #[test]
    fn coriolis_times_nu_matches_hand_computation() {
        // Otter: m = 80, x_g = 0.153125, X = 5.5, Y = 82.5; u = 2, v = −0.3, r = 0.25.
        let (u, v, r) = (2.0, -0.3, 0.25);
        let c = otter().coriolis_matrix(Vector3::new(u, v, r)) * Vector3::new(u, v, r);
        let (m, xg, x, y) = (80.0, 0.153125, 5.5, 82.5);
        // Surge: −m (x_g r + v) r − Y v r; sway: m u r + X u r;
        // yaw: m (x_g r + v) u − m u v + Y v u − X u v = m x_g r u + (Y − X) u v.
        let want =
            [-m * (xg * r + v) * r - y * v * r, m * u * r + x * u * r, m * xg * r * u + (y - x) * u * v];
        // Written out: surge 5.234375 + 6.1875, sway 40 + 2.75, yaw 6.125 − 46.2.
        let by_hand = [11.421875, 42.75, -40.075];
        for i in 0..3 {
            assert!((c[i] - want[i]).abs() < 1e-12, "{i}: {} vs {}", c[i], want[i]);
            assert!((c[i] - by_hand[i]).abs() < 1e-12, "{i}: {} vs {}", c[i], by_hand[i]);
        }
    }

    #[test]
    fn coriolis_does_no_work_and_is_skew_symmetric() {
        let model =
            ManeuveringModel::new(&BoatParams { added_mass_sway_yaw: 3.0, ..BoatParams::otter() }).unwrap();
        for &(u, v, r) in &[(1.0, 0.2, -0.4), (-0.5, 1.5, 0.9), (3.0, -0.1, 0.05)] {
            let nu = Vector3::new(u, v, r);
            for c in [model.coriolis_rigid(nu), model.coriolis_added(nu)] {
                assert!((c + c.transpose()).norm() < 1e-12, "{c}");
                assert!(nu.dot(&(c * nu)).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn kinetic_energy_decays_at_the_damping_power_without_thrust() {
        // d/dt ½ νᵀMν = νᵀ(τ − Cν − Dν) = νᵀ(−Dν) when τ = 0, since C does no work.
        let model = otter();
        let nu = Vector3::new(1.2, -0.4, 0.3);
        let nu_dot = model.acceleration(nu, Vector3::zeros());
        let power = nu.dot(&(model.mass_matrix() * nu_dot));
        let p = BoatParams::otter();
        let damping = Vector3::from(p.damping(nu.x, nu.y, nu.z));
        assert!((power - nu.dot(&damping)).abs() < 1e-9, "{power} vs {}", nu.dot(&damping));
        assert!(power < 0.0);
    }

    #[test]
    fn mass_matrix_couples_sway_and_yaw_through_the_centre_of_gravity() {
        let m = otter().mass_matrix();
        assert_eq!(m, m.transpose());
        assert!((m[(0, 0)] - 85.5).abs() < 1e-12);
        assert!((m[(1, 1)] - 162.5).abs() < 1e-12);
        assert!((m[(1, 2)] - 12.25).abs() < 1e-12);
        // I_g + m x_g² + N_ṙ = 15.1021 + 1.8758 + 25.6736 (otter.py's M[5, 5]).
        assert!((m[(2, 2)] - 42.6514502).abs() < 1e-6, "{}", m[(2, 2)]);
    }

    #[test]
    fn cross_flow_sum_matches_the_closed_form_for_pure_sway_and_pure_yaw() {
        let (k, l) = (100.0, 2.0);
        // Pure sway: 21 stations of L/20 see v: Y = −k |v| v · 21 L/20, N = 0.
        let (y, n) = cross_flow_drag(k, l, 0.5, 0.0);
        assert!((y + k * 0.25 * 21.0 * l / 20.0).abs() < 1e-12 && n.abs() < 1e-12);
        // Pure yaw: Y = 0 by symmetry; N = −k Σ x_i |x_i r| x_i r dx = −k r² dx Σ |x_i|³.
        let r = 0.4;
        let (y, n) = cross_flow_drag(k, l, 0.0, r);
        let sum: f64 = (0..=20).map(|i| (-1.0f64 + 0.1 * i as f64).abs().powi(3)).sum();
        assert!(y.abs() < 1e-12);
        assert!((n + k * r * r * 0.1 * sum).abs() < 1e-12, "{n}");
        assert_eq!(cross_flow_drag(0.0, l, 0.5, 0.4), (0.0, 0.0));
    }

    #[test]
    fn a_coupling_that_makes_the_mass_matrix_indefinite_is_rejected() {
        let p = BoatParams { added_mass_sway_yaw: 500.0, ..BoatParams::otter() };
        let e = ManeuveringModel::new(&p).unwrap_err().to_string();
        assert!(e.contains("added_mass_sway_yaw") && e.contains("positive definite"), "{e}");
    }
}
