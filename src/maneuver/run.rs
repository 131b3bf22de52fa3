//! Running a maneuver: one boat, at rest at the origin heading +x, in calm water,
//! driven only by the commanded thrust, on the same Rapier world as scenarios.

use super::config::{Maneuver, ManeuverKind};
use super::summary::{ManeuverSummary, Motion};
use super::zigzag::Zigzag;
use crate::boats::physics::BoatWorld;
use crate::boats::{BoatState, Thrust};
use crate::geometry::{DVec2, wrap_angle};

/// One CSV row: time, position, unwrapped heading (rad, counter-clockwise), and the
/// body-frame velocity (surge u and sway v to port in m/s, yaw rate r in rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    pub t: f64,
    pub x: f64,
    pub y: f64,
    pub psi: f64,
    pub u: f64,
    pub v: f64,
    pub r: f64,
}

#[derive(Debug, Clone)]
pub struct ManeuverRun {
    /// 10 Hz rows, t = 0 included.
    pub rows: Vec<Row>,
    pub summary: ManeuverSummary,
    /// Zig-zag switch times, s.
    pub switches: Vec<f64>,
}

enum Driver {
    Constant(Thrust),
    Zigzag(Zigzag),
}

fn row(t: f64, st: &BoatState, psi: f64) -> Row {
    let (s, c) = st.heading.sin_cos();
    let u = st.velocity.dot(DVec2::new(c, s));
    let v = st.velocity.dot(DVec2::new(-s, c));
    Row { t, x: st.position.x, y: st.position.y, psi, u, v, r: st.yaw_rate }
}

/// Step the maneuver to its end.
pub fn run(m: &Maneuver) -> Result<ManeuverRun, String> {
    let mut world = BoatWorld::new(m.boat.clone(), &[(DVec2::ZERO, 0.0)], m.dt)
        .map_err(|e| e.within("boat").with_file(&m.source).to_string())?;
    let mut driver = match &m.kind {
        ManeuverKind::SpeedStep { thrust } | ManeuverKind::Turning { thrust } => {
            Driver::Constant(Thrust { port: thrust[0], starboard: thrust[1] })
        }
        ManeuverKind::Zigzag { approach, approach_time, turn, angle } => {
            Driver::Zigzag(Zigzag::new(*approach, *approach_time, *turn, *angle))
        }
    };
    let (steps, per_row) = (m.steps(), m.steps_per_row());
    let mut rows = Vec::with_capacity(steps / per_row + 1);
    let mut motion = Vec::with_capacity(steps + 1);
    let mut headings = Vec::with_capacity(steps + 1);
    let mut state = world.state(0);
    let mut last_angle = state.heading;
    let mut psi = state.heading;
    for k in 0..=steps {
        // Row times as multiples of 0.1 s, so that they print as such.
        let t =
            if k % per_row == 0 { (k / per_row) as f64 * super::config::CSV_PERIOD } else { k as f64 * m.dt };
        let now = row(t, &state, psi);
        if k % per_row == 0 {
            rows.push(now);
        }
        motion.push(Motion { t, u: now.u, v: now.v, r: now.r });
        headings.push((t, psi));
        if k == steps {
            break;
        }
        let command = match &mut driver {
            Driver::Constant(thrust) => *thrust,
            Driver::Zigzag(z) => z.command(t, psi),
        };
        world.set_command(0, command);
        world.step(|_| DVec2::ZERO);
        state = world.state(0);
        if !(state.position.is_finite() && state.velocity.is_finite() && state.heading.is_finite()) {
            return Err(format!("{}: the boat's motion diverged at t = {t:.2} s", m.source.display()));
        }
        // Rapier's angle wraps at ±π; the heading is kept continuous.
        psi += wrap_angle(state.heading - last_angle);
        last_angle = state.heading;
    }
    let (zigzag, switches) = match &driver {
        Driver::Zigzag(z) => (Some(z.figures(&headings)), z.switch_times().collect()),
        Driver::Constant(_) => (None, Vec::new()),
    };
    let summary = ManeuverSummary::new(&m.name, m.kind.name(), &motion, m.duration, zigzag);
    Ok(ManeuverRun { rows, summary, switches })
}

/// The rows as CSV: `t,x,y,psi,u,v,r`.
pub fn csv(rows: &[Row]) -> String {
    let mut out = String::from("t,x,y,psi,u,v,r\n");
    for r in rows {
        out.push_str(&format!("{},{},{},{},{},{},{}\n", r.t, r.x, r.y, r.psi, r.u, r.v, r.r));
    }
    out
}
