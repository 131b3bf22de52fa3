//! The polygon baseline of Sec. 6.2: the most recent lap of samples joined in
//! order of s, with no time model. Its error cannot go to zero on a moving
//! boundary, because old vertices stay where the boundary used to be.

use super::Sample;
use crate::geometry::{DVec2, wrap_loop};

/// Bins over one lap of s; each keeps its most recent sample.
pub const LAP_BINS: usize = 128;

/// Polygon through the newest sample in each of [`LAP_BINS`] bins of s mod 1, ordered by s.
pub fn last_lap_polygon<'a>(samples: impl IntoIterator<Item = &'a Sample>) -> Vec<DVec2> {
    let mut bins: Vec<Option<Sample>> = vec![None; LAP_BINS];
    for s in samples {
        let frac = wrap_loop(s.s);
        let b = ((frac * LAP_BINS as f64) as usize).min(LAP_BINS - 1);
        if bins[b].is_none_or(|old| s.t > old.t) {
            bins[b] = Some(*s);
        }
    }
    let mut kept: Vec<Sample> = bins.into_iter().flatten().collect();
    kept.sort_by(|a, b| wrap_loop(a.s).total_cmp(&wrap_loop(b.s)));
    kept.into_iter().map(|s| s.p).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_newest_per_bin_in_s_order() {
        let mk = |t: f64, s: f64, x: f64| Sample { t, s, p: DVec2::new(x, 0.0) };
        let samples = [mk(0.0, 0.5, 1.0), mk(1.0, 1.5, 2.0), mk(2.0, 0.25, 3.0), mk(0.5, 2.75, 4.0)];
        let poly = last_lap_polygon(&samples);
        assert_eq!(poly, vec![DVec2::new(3.0, 0.0), DVec2::new(2.0, 0.0), DVec2::new(4.0, 0.0)]);
    }
}
