//! Differential-thrust boats as Rapier rigid bodies, driven by the maneuvering model.
//!
//! Each step, for every boat: thrusters lag their commands (first order) and
//! saturate; the 3-DOF model (`maneuvering`) gives the body-frame acceleration ν̇
//! for the velocity relative to the water current and the thrust; and the boat's
//! Rapier body gets exactly the force and torque that produce that acceleration
//! with its own mass and inertia. Rapier integrates (symplectic Euler, zero
//! gravity) and resolves hull contacts, so boats bump instead of passing through
//! each other. Rapier keeps user forces until they are reset, so they are reset
//! every step before the new ones are added.
//!
//! Why forces rather than Rapier's mass: a Rapier body has one isotropic mass and
//! no added mass, Coriolis or Munk terms, so it cannot carry the model's M and C.
//! Limits of this choice:
//! - contacts act with the rigid-body mass and inertia (no added mass), with the
//!   centre of mass at the hull centre rather than at x_g, and their impulse is
//!   not fed through M⁻¹ (the model only sees the velocity they leave);
//! - the acceleration is that of the state at the start of the step
//!   (first-order in dt, like Rapier itself);
//! - the current is taken as uniform over the hull and steady: its gradient along
//!   the boat's path (dV_c/dt) is not added. With a uniform constant current this
//!   is exact.

use rapier2d::prelude::*;

use nalgebra::Vector3;

use super::hull::BoatParams;
use super::maneuvering::ManeuveringModel;
use super::{BoatState, Thrust};
use crate::error::InputResult;
use crate::geometry::DVec2;

struct Boat {
    body: RigidBodyHandle,
    /// Actual (lagged) thrust.
    thrust: Thrust,
    /// Commanded thrust.
    command: Thrust,
    port_stuck: bool,
    starboard_stuck: bool,
    active: bool,
}

pub struct BoatWorld {
    world: PhysicsWorld,
    params: BoatParams,
    model: ManeuveringModel,
    boats: Vec<Boat>,
    dt: f64,
}

fn v2(v: DVec2) -> Vector {
    Vector::new(v.x as f32, v.y as f32)
}
fn d2(v: Vector) -> DVec2 {
    DVec2::new(v.x as f64, v.y as f64)
}

impl BoatWorld {
    /// Boats at the given poses `(position, heading)`, at rest. `params` must have
    /// passed [`BoatParams::validate`].
    pub fn new(params: BoatParams, poses: &[(DVec2, f64)], dt: f64) -> InputResult<Self> {
        let model = ManeuveringModel::new(&params)?;
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        world.integration_parameters.dt = dt as f32;
        let mass =
            MassProperties::new(Vector::ZERO, params.rigid_mass() as f32, params.rigid_yaw_inertia() as f32);
        let boats = poses
            .iter()
            .map(|&(p, heading)| {
                let body = RigidBodyBuilder::dynamic()
                    .translation(v2(p))
                    .rotation(heading as f32)
                    .additional_mass_properties(mass)
                    .can_sleep(false)
                    .build();
                let hull = ColliderBuilder::cuboid(0.5 * params.length as f32, 0.5 * params.width as f32)
                    .density(0.0)
                    .friction(0.1)
                    .restitution(0.2)
                    .build();
                let (body, _) = world.insert(body, hull);
                Boat {
                    body,
                    thrust: Thrust::default(),
                    command: Thrust::default(),
                    port_stuck: false,
                    starboard_stuck: false,
                    active: true,
                }
            })
            .collect();
        Ok(Self { world, params, model, boats, dt })
    }

    pub fn params(&self) -> &BoatParams {
        &self.params
    }

    pub fn len(&self) -> usize {
        self.boats.len()
    }

    pub fn is_empty(&self) -> bool {
        self.boats.is_empty()
    }

    pub fn set_command(&mut self, i: usize, command: Thrust) {
        self.boats[i].command = command;
    }

    /// Hold a thruster at zero thrust (a fault) or release it.
    pub fn set_stuck(&mut self, i: usize, port: bool, starboard: bool) {
        self.boats[i].port_stuck = port;
        self.boats[i].starboard_stuck = starboard;
    }

    /// Take a boat out of the water (a dropout); it no longer moves or collides.
    pub fn remove(&mut self, i: usize) {
        if self.boats[i].active {
            let h = self.boats[i].body;
            self.world.remove_body_with_colliders(h, true);
            self.boats[i].active = false;
        }
    }

    pub fn thrust(&self, i: usize) -> Thrust {
        self.boats[i].thrust
    }

    pub fn state(&self, i: usize) -> BoatState {
        let b = &self.world.bodies[self.boats[i].body];
        BoatState {
            position: d2(b.translation()),
            heading: b.rotation().angle() as f64,
            velocity: d2(b.linvel()),
            yaw_rate: b.angvel() as f64,
        }
    }

    /// Advance one step; `current(p)` is the water velocity at `p`.
    pub fn step(&mut self, current: impl Fn(DVec2) -> DVec2) {
        let p = &self.params;
        let lag = 1.0 - (-self.dt / p.thruster_tau).exp();
        let clamp = |x: f64| x.clamp(-p.thrust_reverse, p.thrust_forward);
        for boat in self.boats.iter_mut().filter(|b| b.active) {
            let target = Thrust {
                port: if boat.port_stuck { 0.0 } else { clamp(boat.command.port) },
                starboard: if boat.starboard_stuck { 0.0 } else { clamp(boat.command.starboard) },
            };
            boat.thrust.port += (target.port - boat.thrust.port) * lag;
            boat.thrust.starboard += (target.starboard - boat.thrust.starboard) * lag;
            if boat.port_stuck {
                boat.thrust.port = 0.0;
            }
            if boat.starboard_stuck {
                boat.thrust.starboard = 0.0;
            }

            let rb = &mut self.world.bodies[boat.body];
            let pos = d2(rb.translation());
            let heading = rb.rotation().angle() as f64;
            let (s, c) = heading.sin_cos();
            let fwd = DVec2::new(c, s);
            let left = DVec2::new(-s, c);
            let rel = d2(rb.linvel()) - current(pos);
            let r = rb.angvel() as f64;
            let nu = Vector3::new(rel.dot(fwd), rel.dot(left), r);
            // Starboard at −y_t, port at +y_t: torque = y_t (T_stbd − T_port).
            let tau = Vector3::new(
                boat.thrust.port + boat.thrust.starboard,
                0.0,
                p.thruster_y * (boat.thrust.starboard - boat.thrust.port),
            );
            let nu_dot = self.model.acceleration(nu, tau);
            // The body frame turns at r: the world acceleration of the hull centre is
            // R(ψ) (u̇ − r v, v̇ + r u) (the current's own rate of change is neglected).
            let acc = fwd * (nu_dot.x - r * nu.y) + left * (nu_dot.y + r * nu.x);
            rb.reset_forces(true);
            rb.reset_torques(true);
            rb.add_force(v2(acc * p.rigid_mass()), true);
            rb.add_torque((nu_dot.z * p.rigid_yaw_inertia()) as f32, true);
        }
        self.world.step();
    }

    /// World positions of the two thrusters, for drawing: (port, starboard).
    pub fn thruster_points(&self, i: usize) -> (DVec2, DVec2) {
        let st = self.state(i);
        let (s, c) = st.heading.sin_cos();
        let rot = |x: f64, y: f64| st.position + DVec2::new(c * x - s * y, s * x + c * y);
        let p = &self.params;
        (rot(-p.thruster_x, p.thruster_y), rot(-p.thruster_x, -p.thruster_y))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (x, y, ψ, u, v, r, T_port, T_stbd) in still water, integrated with classical RK4.
    fn rk4_turn(p: &BoatParams, cmd: Thrust, duration: f64, h: f64) -> [f64; 8] {
        let model = ManeuveringModel::new(p).unwrap();
        let f = |s: &[f64; 8]| -> [f64; 8] {
            let (psi, u, v, r) = (s[2], s[3], s[4], s[5]);
            let tau = Vector3::new(s[6] + s[7], 0.0, p.thruster_y * (s[7] - s[6]));
            let a = model.acceleration(Vector3::new(u, v, r), tau);
            let (sn, c) = psi.sin_cos();
            [
                u * c - v * sn,
                u * sn + v * c,
                r,
                a.x,
                a.y,
                a.z,
                (cmd.port - s[6]) / p.thruster_tau,
                (cmd.starboard - s[7]) / p.thruster_tau,
            ]
        };
        let add = |s: &[f64; 8], k: &[f64; 8], w: f64| std::array::from_fn::<f64, 8, _>(|i| s[i] + w * k[i]);
        let mut s = [0.0; 8];
        for _ in 0..(duration / h).round() as usize {
            let k1 = f(&s);
            let k2 = f(&add(&s, &k1, 0.5 * h));
            let k3 = f(&add(&s, &k2, 0.5 * h));
            let k4 = f(&add(&s, &k3, h));
            s = std::array::from_fn(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        }
        s
    }

    fn body_velocity(st: &BoatState) -> (f64, f64) {
        let (s, c) = st.heading.sin_cos();
        (st.velocity.dot(DVec2::new(c, s)), st.velocity.dot(DVec2::new(-s, c)))
    }

    #[test]
    fn rapier_boat_follows_an_rk4_integration_of_the_maneuvering_equations() {
        // The Otter's turning maneuver: full port, half starboard thrust, for 40 s.
        let p = BoatParams::otter();
        let cmd = Thrust { port: p.thrust_forward, starboard: 0.5 * p.thrust_forward };
        let want = rk4_turn(&p, cmd, 40.0, 0.001);
        let dt = 0.005;
        let mut w = BoatWorld::new(p.clone(), &[(DVec2::ZERO, 0.0)], dt).unwrap();
        w.set_command(0, cmd);
        for _ in 0..(40.0 / dt).round() as usize {
            w.step(|_| DVec2::ZERO);
        }
        let st = w.state(0);
        let (u, v) = body_velocity(&st);
        // Rapier's symplectic Euler is first order: at 5 ms the velocities agree to
        // about 2e-4 and 4e-4 (v) relative, the positions to 4 cm after 100 m of track.
        assert!((u - want[3]).abs() < 5e-4 * want[3].abs(), "u {u} vs {}", want[3]);
        assert!((v - want[4]).abs() < 1e-3 * want[4].abs(), "v {v} vs {}", want[4]);
        assert!((st.yaw_rate - want[5]).abs() < 5e-4 * want[5].abs(), "r {} vs {}", st.yaw_rate, want[5]);
        let dist = (st.position - DVec2::new(want[0], want[1])).length();
        assert!(dist < 0.06, "{:?} vs ({}, {}): {dist} m apart", st.position, want[0], want[1]);
        // It really turns: 40 s at ~15.8°/s to starboard.
        assert!(want[5] < -0.25, "{}", want[5]);
    }

    #[test]
    fn a_turn_in_a_uniform_current_is_the_still_water_turn_carried_by_the_current() {
        let p = BoatParams::otter();
        let cmd = Thrust { port: p.thrust_forward, starboard: 0.5 * p.thrust_forward };
        let cur = DVec2::new(0.4, -0.3);
        let dt = 0.01;
        let mut calm = BoatWorld::new(p.clone(), &[(DVec2::ZERO, 0.0)], dt).unwrap();
        // The carried boat starts with the water's velocity, i.e. at rest relative to it.
        let mut carried = BoatWorld::new(p, &[(DVec2::ZERO, 0.0)], dt).unwrap();
        let h = carried.boats[0].body;
        carried.world.bodies[h].set_linvel(v2(cur), true);
        calm.set_command(0, cmd);
        carried.set_command(0, cmd);
        let steps = 3000;
        for _ in 0..steps {
            calm.step(|_| DVec2::ZERO);
            carried.step(|_| cur);
        }
        let t = steps as f64 * dt;
        let (a, b) = (calm.state(0), carried.state(0));
        let offset = b.position - cur * t - a.position;
        // Rapier's bodies are f32: agreement to about 1e-5 over 30 s and 60 m of track.
        assert!(offset.length() < 1e-4, "{offset:?}");
        assert!((b.velocity - cur - a.velocity).length() < 1e-4);
        assert!((b.heading - a.heading).abs() < 1e-4 && (b.yaw_rate - a.yaw_rate).abs() < 1e-5);
    }

    #[test]
    fn full_thrust_reaches_drag_model_top_speed() {
        let params = BoatParams::heron();
        let mut w = BoatWorld::new(params.clone(), &[(DVec2::ZERO, 0.0)], 0.02).unwrap();
        w.set_command(0, Thrust { port: 100.0, starboard: 100.0 });
        for _ in 0..3000 {
            w.step(|_| DVec2::ZERO);
        }
        let v = w.state(0).velocity;
        let top = params.top_speed();
        assert!((v.x - top).abs() < 0.01 * top, "v={v:?} top={top}");
        assert!(v.y.abs() < 1e-3);
    }

    #[test]
    fn drifts_with_uniform_current_without_thrust() {
        let params = BoatParams::heron();
        let mut w = BoatWorld::new(params, &[(DVec2::ZERO, 0.7)], 0.02).unwrap();
        let cur = DVec2::new(0.4, -0.2);
        for _ in 0..3000 {
            w.step(|_| cur);
        }
        let v = w.state(0).velocity;
        assert!((v - cur).length() < 0.005 * cur.length(), "v={v:?}");
    }

    #[test]
    fn boats_pushed_together_do_not_overlap() {
        let params = BoatParams::heron();
        let mut w = BoatWorld::new(
            params.clone(),
            &[(DVec2::new(-3.0, 0.0), 0.0), (DVec2::new(3.0, 0.0), std::f64::consts::PI)],
            0.02,
        )
        .unwrap();
        w.set_command(0, Thrust { port: 40.0, starboard: 40.0 });
        w.set_command(1, Thrust { port: 40.0, starboard: 40.0 });
        let mut min_gap = f64::INFINITY;
        for _ in 0..1500 {
            w.step(|_| DVec2::ZERO);
            let gap = w.state(1).position.x - w.state(0).position.x;
            min_gap = min_gap.min(gap);
        }
        // Hulls are 1.35 m long: centres may not come closer than that (small contact slop allowed).
        assert!(min_gap > params.length - 0.05, "min gap {min_gap}");
    }
}
