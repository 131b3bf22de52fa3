//! The default viewer layout: the map of `world/` beside the metric plots.

use rerun::blueprint::{
    Blueprint, ContainerLike, Horizontal, Spatial2DView, TextLogView, TimeSeriesView, Vertical,
};

pub fn default_layout() -> Blueprint {
    let map = Spatial2DView::new("map").with_origin("/world");
    let plots = Vertical::new([
        ContainerLike::from(
            TimeSeriesView::new("δ: estimate, forecast, persistence, baseline").with_contents([
                "/metrics/delta",
                "/metrics/early_delta",
                "/metrics/forecast_delta",
                "/metrics/persistence_delta",
                "/metrics/baseline_delta",
            ]),
        ),
        ContainerLike::from(
            TimeSeriesView::new("band coverage (share within 2σ)")
                .with_contents(["/metrics/band_coverage", "/metrics/forecast_band_coverage"]),
        ),
        ContainerLike::from(TimeSeriesView::new("tracking error (m)").with_origin("/metrics/tracking_error")),
        ContainerLike::from(
            TimeSeriesView::new("distribution error ε (m), total variation")
                .with_contents(["/metrics/distribution_error/**", "/metrics/total_variation"]),
        ),
        ContainerLike::from(
            TimeSeriesView::new("samples against the truth: offset, label error (m)")
                .with_contents(["/metrics/sample_offset", "/metrics/label_error"]),
        ),
        ContainerLike::from(
            TimeSeriesView::new("ring: estimate age (s), busiest link (bytes/s)")
                .with_contents(["/metrics/estimate_age", "/metrics/ring_bytes_per_s"]),
        ),
        ContainerLike::from(TextLogView::new("events").with_origin("/events")),
    ]);
    Blueprint::new(
        Horizontal::new([ContainerLike::from(map), ContainerLike::from(plots)])
            .with_column_shares([0.6, 0.4]),
    )
    .with_auto_views(false)
}
