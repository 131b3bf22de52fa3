//! A maneuver's figures: steady speeds, yaw rate, drift angle and turning radius
//! (means over the last 30 s), rise times, and for a zig-zag its own figures.

use serde::Serialize;

use super::config::STEADY_WINDOW;
use super::zigzag::ZigzagFigures;

/// Below this |r| (rad/s) the boat goes straight: no turning radius.
const STRAIGHT: f64 = 1e-6;

/// The boat's body-frame velocity at one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    pub t: f64,
    pub u: f64,
    pub v: f64,
    pub r: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ManeuverSummary {
    pub name: String,
    pub kind: String,
    pub steady_surge_mps: f64,
    /// Mean of √(u² + v²).
    pub steady_speed_mps: f64,
    /// Counter-clockwise positive.
    pub steady_yaw_rate_deg_s: f64,
    /// Mean of atan2(v, u).
    pub drift_angle_deg: f64,
    /// Steady speed / |steady yaw rate|; none when the boat goes straight.
    pub turning_radius_m: Option<f64>,
    /// First times the surge speed reaches 63 % and 90 % of its steady value.
    pub t63_s: Option<f64>,
    pub t90_s: Option<f64>,
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub zigzag: Option<ZigzagFigures>,
}

impl ManeuverSummary {
    /// From the motion at every step (t = 0 included), over a run of `duration` s.
    pub fn new(
        name: &str,
        kind: &str,
        motion: &[Motion],
        duration: f64,
        zigzag: Option<ZigzagFigures>,
    ) -> Self {
        let steady: Vec<&Motion> = motion.iter().filter(|m| m.t >= duration - STEADY_WINDOW - 1e-9).collect();
        let mean =
            |f: &dyn Fn(&Motion) -> f64| steady.iter().map(|m| f(m)).sum::<f64>() / steady.len() as f64;
        let u = mean(&|m| m.u);
        let speed = mean(&|m| m.u.hypot(m.v));
        let r = mean(&|m| m.r);
        let rise = |frac: f64| {
            if u > 0.0 { motion.iter().find(|m| m.u >= frac * u).map(|m| m.t) } else { None }
        };
        Self {
            name: name.to_string(),
            kind: kind.to_string(),
            steady_surge_mps: u,
            steady_speed_mps: speed,
            steady_yaw_rate_deg_s: r.to_degrees(),
            drift_angle_deg: mean(&|m| m.v.atan2(m.u)).to_degrees(),
            turning_radius_m: (r.abs() > STRAIGHT).then(|| speed / r.abs()),
            t63_s: rise(0.63),
            t90_s: rise(0.9),
            zigzag,
        }
    }

    /// For the terminal.
    pub fn to_text(&self) -> String {
        let opt = |x: Option<f64>, unit: &str| x.map_or("-".to_string(), |v| format!("{v:.3} {unit}"));
        let mut s = format!("{} ({}):\n", self.name, self.kind);
        s += &format!(
            "  steady surge     {:.4} m/s   speed {:.4} m/s\n",
            self.steady_surge_mps, self.steady_speed_mps
        );
        s += &format!(
            "  steady yaw rate  {:.3} deg/s   drift angle {:.3} deg\n",
            self.steady_yaw_rate_deg_s, self.drift_angle_deg
        );
        s += &format!("  turning radius   {}\n", opt(self.turning_radius_m, "m"));
        s += &format!("  t63 / t90        {} / {}\n", opt(self.t63_s, "s"), opt(self.t90_s, "s"));
        if let Some(z) = &self.zigzag {
            s += &format!("  time to angle    {}\n", opt(z.time_to_angle_s, "s"));
            let list: Vec<String> = z.zigzag_overshoots_deg.iter().map(|o| format!("{o:.2}")).collect();
            s += &format!("  overshoots       [{}] deg\n", list.join(", "));
            s += &format!("  period           {}\n", opt(z.zigzag_period_s, "s"));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_circle_gives_radius_speed_and_drift() {
        // 60 s of motion at u = 2, v = 0.2, r = −0.1 after 1 s of standing still.
        let motion: Vec<Motion> = (0..=600)
            .map(|k| {
                let t = k as f64 * 0.1;
                if t < 1.0 {
                    Motion { t, u: 0.0, v: 0.0, r: 0.0 }
                } else {
                    Motion { t, u: 2.0, v: 0.2, r: -0.1 }
                }
            })
            .collect();
        let s = ManeuverSummary::new("c", "turning", &motion, 60.0, None);
        let speed = (4.04f64).sqrt();
        assert!((s.steady_surge_mps - 2.0).abs() < 1e-12);
        assert!((s.steady_speed_mps - speed).abs() < 1e-12);
        assert!((s.steady_yaw_rate_deg_s + 0.1f64.to_degrees()).abs() < 1e-9);
        assert!((s.turning_radius_m.unwrap() - speed / 0.1).abs() < 1e-9);
        assert!((s.drift_angle_deg - 0.1f64.atan().to_degrees()).abs() < 1e-9);
        assert_eq!(s.t63_s, Some(1.0));
        let json = serde_json::to_value(&s).unwrap();
        assert!(json.get("zigzag_period_s").is_none() && json.get("t90_s").is_some());
    }

    #[test]
    fn straight_run_has_no_radius() {
        let motion: Vec<Motion> =
            (0..=400).map(|k| Motion { t: k as f64 * 0.1, u: 1.0, v: 0.0, r: 0.0 }).collect();
        let s = ManeuverSummary::new("s", "speed-step", &motion, 40.0, None);
        assert_eq!(s.turning_radius_m, None);
        assert_eq!(serde_json::to_value(&s).unwrap()["turning_radius_m"], serde_json::Value::Null);
    }
}
