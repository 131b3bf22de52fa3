//! The zig-zag test's thrust logic and its figures.
//!
//! Headings are counter-clockwise (the project's frame), so a turn to starboard
//! lowers the heading: the first switch comes when the heading change reaches
//! −angle, the next at +angle, and so on.

use crate::boats::Thrust;

/// Which way the boat is being turned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Toward {
    Starboard,
    Port,
}

#[derive(Debug, Clone)]
pub struct Zigzag {
    approach: Thrust,
    approach_time: f64,
    /// Port-high thrust, which turns to starboard.
    to_starboard: Thrust,
    angle: f64,
    /// Time of the first turn command and the heading then.
    start: Option<(f64, f64)>,
    toward: Toward,
    /// Times of the switches, with the sign of the angle reached (−1: starboard side).
    switches: Vec<(f64, f64)>,
}

/// A zig-zag's figures, from the first turn command on.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ZigzagFigures {
    /// From the first turn command to the first switch, s.
    pub time_to_angle_s: Option<f64>,
    /// How far the heading went past ±angle after each switch (measured up to the
    /// next switch), degrees.
    pub zigzag_overshoots_deg: Vec<f64>,
    /// Mean time between switches to the same side, s.
    pub zigzag_period_s: Option<f64>,
}

impl Zigzag {
    /// `turn` is [high, low]; `angle` in degrees.
    pub fn new(approach: [f64; 2], approach_time: f64, turn: [f64; 2], angle: f64) -> Self {
        Self {
            approach: Thrust { port: approach[0], starboard: approach[1] },
            approach_time,
            to_starboard: Thrust { port: turn[0], starboard: turn[1] },
            angle: angle.to_radians(),
            start: None,
            toward: Toward::Starboard,
            switches: Vec::new(),
        }
    }

    /// The command for the step that starts at `t` with the (unwrapped) heading `psi`.
    pub fn command(&mut self, t: f64, psi: f64) -> Thrust {
        // A small tolerance, so that an approach time on the step grid starts on time.
        if self.start.is_none() && t >= self.approach_time - 1e-9 {
            self.start = Some((t, psi));
        }
        let Some((_, psi0)) = self.start else { return self.approach };
        let change = psi - psi0;
        match self.toward {
            Toward::Starboard if change <= -self.angle => {
                self.switches.push((t, -1.0));
                self.toward = Toward::Port;
            }
            Toward::Port if change >= self.angle => {
                self.switches.push((t, 1.0));
                self.toward = Toward::Starboard;
            }
            _ => {}
        }
        match self.toward {
            Toward::Starboard => self.to_starboard,
            Toward::Port => Thrust { port: self.to_starboard.starboard, starboard: self.to_starboard.port },
        }
    }

    /// The figures from the heading at every step, `(t, psi)` with psi unwrapped.
    pub fn figures(&self, headings: &[(f64, f64)]) -> ZigzagFigures {
        let Some((t_start, psi0)) = self.start else {
            return ZigzagFigures {
                time_to_angle_s: None,
                zigzag_overshoots_deg: vec![],
                zigzag_period_s: None,
            };
        };
        let overshoots = self
            .switches
            .windows(2)
            .map(|w| {
                let ((ta, side), (tb, _)) = (w[0], w[1]);
                let peak = headings
                    .iter()
                    .filter(|(t, _)| *t >= ta && *t <= tb)
                    .map(|(_, psi)| side * (psi - psi0))
                    .fold(f64::NEG_INFINITY, f64::max);
                (peak - self.angle).to_degrees()
            })
            .collect();
        let periods: Vec<f64> = self.switches.windows(3).map(|w| w[2].0 - w[0].0).collect();
        ZigzagFigures {
            time_to_angle_s: self.switches.first().map(|s| s.0 - t_start),
            zigzag_overshoots_deg: overshoots,
            zigzag_period_s: (!periods.is_empty())
                .then(|| periods.iter().sum::<f64>() / periods.len() as f64),
        }
    }

    pub fn switch_times(&self) -> impl Iterator<Item = f64> + '_ {
        self.switches.iter().map(|s| s.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn switches_sides_at_plus_minus_angle_and_measures_overshoot_and_period() {
        let mut z = Zigzag::new([10.0, 10.0], 1.0, [8.0, 2.0], 20.0);
        assert_eq!(z.command(0.0, 0.3), Thrust { port: 10.0, starboard: 10.0 });
        // A made-up heading: a triangle wave of ±30° about the approach heading 0.3 rad,
        // period 8 s, going to starboard first from t = 1 s.
        let tri = |t: f64| {
            let x = ((t - 1.0) / 8.0).rem_euclid(1.0);
            let deg = if x < 0.25 {
                -120.0 * x
            } else if x < 0.75 {
                -30.0 + 120.0 * (x - 0.25)
            } else {
                30.0 - 120.0 * (x - 0.75)
            };
            0.3 + deg.to_radians()
        };
        let mut headings = Vec::new();
        let mut cmds = Vec::new();
        for k in 100..=3000 {
            let t = k as f64 * 0.01;
            headings.push((t, tri(t)));
            cmds.push((t, z.command(t, tri(t))));
        }
        let at = |t: f64| cmds.iter().find(|c| (c.0 - t).abs() < 1e-9).unwrap().1;
        assert_eq!(at(1.5), Thrust { port: 8.0, starboard: 2.0 }, "to starboard first");
        assert_eq!(at(4.0), Thrust { port: 2.0, starboard: 8.0 }, "to port after −20°");
        let f = z.figures(&headings);
        // −20° is reached 20/120 of a period after the start: 8/6 s.
        assert!((f.time_to_angle_s.unwrap() - 8.0 / 6.0).abs() < 0.011, "{f:?}");
        assert!(f.zigzag_overshoots_deg.iter().all(|o| (o - 10.0).abs() < 0.02), "{f:?}");
        assert!((f.zigzag_period_s.unwrap() - 8.0).abs() < 0.011, "{f:?}");
        assert!(f.zigzag_overshoots_deg.len() >= 5);
    }

    #[test]
    fn no_switch_no_figures() {
        let mut z = Zigzag::new([10.0, 10.0], 0.0, [8.0, 2.0], 20.0);
        z.command(0.0, 0.0);
        let f = z.figures(&[(0.0, 0.0)]);
        assert_eq!(f.time_to_angle_s, None);
        assert!(f.zigzag_overshoots_deg.is_empty() && f.zigzag_period_s.is_none());
    }
}
