//! Shapes the metrics' tests share.

use crate::geometry::DVec2;

/// The axis-aligned square of half-side `h` about (cx, cy), counter-clockwise.
pub fn square(cx: f64, cy: f64, h: f64) -> Vec<DVec2> {
    vec![
        DVec2::new(cx - h, cy - h),
        DVec2::new(cx + h, cy - h),
        DVec2::new(cx + h, cy + h),
        DVec2::new(cx - h, cy + h),
    ]
}
