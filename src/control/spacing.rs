//! Equal spacing along the curve, eq. 6: u_i = Y + K(ℓ_{i+1} − ℓ_i).
//!
//! ℓ_i is the length of the robot's own cut polyline P'_i (the arc behind it, back
//! to its predecessor) and ℓ_{i+1} its successor's (the arc ahead of it). A robot
//! with more room ahead than behind speeds up. The result is clamped to the
//! boat's speed limits.

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpacingLaw {
    /// Cruise speed Y, m/s.
    pub cruise: f64,
    /// Gain K, 1/s.
    pub gain: f64,
    pub min_speed: f64,
    pub max_speed: f64,
}

impl SpacingLaw {
    pub fn speed(&self, own_length: f64, successor_length: f64) -> f64 {
        (self.cruise + self.gain * (successor_length - own_length)).clamp(self.min_speed, self.max_speed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq6_and_limits() {
        let law = SpacingLaw { cruise: 2.0, gain: 0.1, min_speed: 0.5, max_speed: 3.0 };
        assert_eq!(law.speed(10.0, 10.0), 2.0);
        assert!((law.speed(10.0, 15.0) - 2.5).abs() < 1e-12);
        assert_eq!(law.speed(10.0, 100.0), 3.0);
        assert_eq!(law.speed(100.0, 0.0), 0.5);
    }

    /// The consensus dynamics of Prop. 1 on a circle: spacing errors decay to zero.
    #[test]
    fn robots_on_a_circle_converge_to_equal_spacing() {
        let law = SpacingLaw { cruise: 1.0, gain: 0.05, min_speed: 0.0, max_speed: 10.0 };
        let length = 100.0;
        let mut r: [f64; 4] = [0.0, 5.0, 20.0, 60.0];
        let n = r.len();
        let dt = 0.1;
        for _ in 0..20_000 {
            let gaps: Vec<f64> = (0..n).map(|i| (r[i] - r[(i + n - 1) % n]).rem_euclid(length)).collect();
            let u: Vec<f64> = (0..n).map(|i| law.speed(gaps[i], gaps[(i + 1) % n])).collect();
            for i in 0..n {
                r[i] += u[i] * dt;
            }
        }
        for i in 0..n {
            let gap = (r[i] - r[(i + n - 1) % n]).rem_euclid(length);
            assert!((gap - length / n as f64).abs() < 1e-6, "gap {gap}");
        }
    }
}
