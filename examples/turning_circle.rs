//! Writes `assets/otter-turning.svg`: the `otter` preset's turning circle
//! (`maneuvers/otter-turning.toml`) beside the reference track of Fossen's Otter
//! model reduced to surge, sway and yaw (`assets/otter-turning-reference.csv`, made by
//! `assets/otter-reference/run.py`), and the same boat with an isotropic mass and no
//! centre-of-gravity offset (so no Munk moment or m x_g coupling), as the boats were
//! modelled before issue 13.
//!
//! `cargo run --release --example turning_circle`

use std::path::Path;

use boundary_fleet::maneuver::{self, Maneuver};
use plotters::prelude::*;

type Track = Vec<(f64, f64)>;

fn reference(path: &Path) -> Result<Track, String> {
    let mut rdr = csv::Reader::from_path(path).map_err(|e| format!("{}: {e}", path.display()))?;
    rdr.records()
        .map(|r| {
            let r = r.map_err(|e| format!("{}: {e}", path.display()))?;
            let num = |i: usize| r[i].parse::<f64>().map_err(|e| format!("{}: {e}", path.display()));
            Ok((num(1)?, num(2)?))
        })
        .collect()
}

fn track(m: &Maneuver) -> Result<Track, String> {
    Ok(maneuver::run(m)?.rows.iter().map(|r| (r.x, r.y)).collect())
}

fn main() -> Result<(), String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let m = Maneuver::load(&root.join("maneuvers/otter-turning.toml")).map_err(|e| e.to_string())?;
    let otter = track(&m)?;
    let mut iso = m.clone();
    // Same rigid-body yaw inertia about the hull centre, sway added mass = surge's.
    iso.boat.yaw_inertia = m.boat.rigid_yaw_inertia();
    iso.boat.cg_x = 0.0;
    iso.boat.added_mass[1] = m.boat.added_mass[0];
    let isotropic = track(&iso)?;
    let fossen = reference(&root.join("assets/otter-turning-reference.csv"))?;

    let series: [(&str, &Track, RGBColor, u32); 3] = [
        ("Fossen's Otter, reduced to 3 DOF (otter.py c717e07)", &fossen, RGBColor(120, 120, 120), 6),
        ("boundary-fleet `otter` preset", &otter, RGBColor(31, 119, 180), 2),
        ("same boat, isotropic mass, x_g = 0 (no Munk moment)", &isotropic, RGBColor(230, 150, 20), 2),
    ];
    let all = series.iter().flat_map(|s| s.1.iter());
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(x, y) in all {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    // Equal scales on both axes, so that circles look round.
    let side = (x1 - x0).max(y1 - y0) * 1.1;
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let out = root.join("assets/otter-turning.svg");
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", out.display());
    let area = SVGBackend::new(&out, (720, 760)).into_drawing_area();
    area.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&area)
        .caption(
            "Otter turning circle: full port, half starboard thrust, 120 s from rest",
            ("sans-serif", 18),
        )
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(54)
        .build_cartesian_2d(cx - 0.5 * side..cx + 0.5 * side, cy - 0.5 * side..cy + 0.5 * side)
        .map_err(|e| err(&e))?;
    chart.configure_mesh().x_desc("x (m)").y_desc("y (m)").draw().map_err(|e| err(&e))?;
    for (name, data, color, width) in series {
        chart
            .draw_series(LineSeries::new(data.iter().copied(), color.stroke_width(width)))
            .map_err(|e| err(&e))?
            .label(name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(width)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&e))?;
    area.present().map_err(|e| err(&e))?;
    println!("wrote {}", out.display());
    Ok(())
}
