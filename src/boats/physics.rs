//! Differential-thrust boats as Rapier rigid bodies.
//!
//! Each step, for every boat: thrusters lag their commands (first order) and
//! saturate; drag acts on the velocity relative to the water current; Rapier
//! integrates with zero gravity and resolves hull contacts, so boats bump
//! instead of passing through each other. Rapier keeps user forces until they
//! are reset, so they are reset every step before the new ones are added.

use rapier2d::prelude::*;

use super::hull::BoatParams;
use super::{BoatState, Thrust};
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
    /// Boats at the given poses `(position, heading)`, at rest.
    pub fn new(params: BoatParams, poses: &[(DVec2, f64)], dt: f64) -> Self {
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
        Self { world, params, boats, dt }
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
            let [fx, fy, mz] = p.damping(rel.dot(fwd), rel.dot(left), rb.angvel() as f64);
            let thrust = boat.thrust.port + boat.thrust.starboard;
            // Starboard at −y_t, port at +y_t: torque = y_t (T_stbd − T_port).
            let thrust_torque = p.thruster_y * (boat.thrust.starboard - boat.thrust.port);
            let force = fwd * (fx + thrust) + left * fy;
            rb.reset_forces(true);
            rb.reset_torques(true);
            rb.add_force(v2(force), true);
            rb.add_torque((mz + thrust_torque) as f32, true);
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

    #[test]
    fn full_thrust_reaches_drag_model_top_speed() {
        let params = BoatParams::heron();
        let mut w = BoatWorld::new(params.clone(), &[(DVec2::ZERO, 0.0)], 0.02);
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
        let mut w = BoatWorld::new(params, &[(DVec2::ZERO, 0.7)], 0.02);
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
        );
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
