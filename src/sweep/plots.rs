//! The sweep's SVG plots (plotters), each with axis labels and a legend:
//!
//! - `delta_over_time.svg`: δ over time for each robot count (paper Fig. 5);
//! - `forecast_vs_horizon.svg`: mean δ of the forecast and of persistence against
//!   horizons of 0–60 s, from the first run's scenario;
//! - `forecast_by_poly.svg`: δ of fits with N = 0, 1, 2 to one fixed dataset (the
//!   first run's final windows), over time, the last sample time marked (Fig. 6);
//! - `delta_vs_samples.svg`: mean δ against the number of samples k in the fused
//!   windows (Fig. 12);
//! - `estimator_vs_baseline.svg`: mean δ of the estimate and of the polygon
//!   baseline against the robot count.

use std::collections::BTreeMap;
use std::path::Path;

use plotters::prelude::*;

use super::plan::Plan;
use super::{read_history_delta, read_results};
use crate::estimation::{Basis, TimeScaling, batch};
use crate::field;
use crate::metrics::delta;
use crate::runner::{self, RunOptions};

pub const FORECAST_FILE: &str = "forecast.csv";
pub const HORIZON_FILE: &str = "forecast_vs_horizon.csv";

const SIZE: (u32, u32) = (900, 560);

fn color(i: usize) -> RGBColor {
    const C: [RGBColor; 8] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
    ];
    C[i % C.len()]
}

type Series = (String, Vec<(f64, f64)>);

/// A line chart of several series; `marker` draws a dashed vertical line at that x.
fn line_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    marker: Option<(f64, &str)>,
) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let pts = series.iter().flat_map(|s| s.1.iter());
    let (mut x0, mut x1, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
    for &(x, y) in pts {
        if x.is_finite() && y.is_finite() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y1 = y1.max(y);
        }
    }
    if !x0.is_finite() {
        x0 = 0.0;
        x1 = 1.0;
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    let y1 = if y1 > 0.0 { y1 * 1.08 } else { 1.0 };
    let root = SVGBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(x0..x1, 0.0..y1)
        .map_err(|e| err(&e))?;
    chart.configure_mesh().x_desc(x_label).y_desc(y_label).draw().map_err(|e| err(&e))?;
    for (i, (name, data)) in series.iter().enumerate() {
        let c = color(i);
        chart
            .draw_series(LineSeries::new(data.iter().copied().filter(|p| p.1.is_finite()), c.stroke_width(2)))
            .map_err(|e| err(&e))?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
    }
    if let Some((x, label)) = marker {
        for k in (0..40).step_by(2) {
            let (a, b) = (y1 * k as f64 / 40.0, y1 * (k + 1) as f64 / 40.0);
            chart
                .draw_series(LineSeries::new(vec![(x, a), (x, b)], BLACK.stroke_width(1)))
                .map_err(|e| err(&e))?;
        }
        chart
            .draw_series(std::iter::once(Text::new(label.to_string(), (x, y1 * 0.95), ("sans-serif", 14))))
            .map_err(|e| err(&e))?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))
}

/// Run the first run's scenario, then fit N = 0, 1, 2 to its final windows and
/// measure δ over [T − span, T + 2·horizon] (paper Fig. 6). Writes `forecast.csv`.
pub fn forecast_experiment(plan: &Plan, out: &Path) -> Result<(), String> {
    let spec = &plan.all_specs()[0];
    let s = plan.scenario_for(spec).map_err(|e| e.to_string())?;
    let run = runner::run(&s, &RunOptions::default()).map_err(|e| e.to_string())?;
    let data = run.final_samples;
    let t_last = data.iter().map(|x| x.t).fold(f64::NEG_INFINITY, f64::max);
    let t_first = data.iter().map(|x| x.t).fold(f64::INFINITY, f64::min);
    if !t_last.is_finite() {
        return Err(format!(
            "{}: the first run ended with no samples, so there is no dataset to forecast from",
            plan.scenario.display()
        ));
    }
    let time = TimeScaling::covering(data.iter().map(|x| x.t));
    let fits: Vec<_> = (0..=2)
        .map(|n| batch::fit(&Basis::new(s.estimator.fourier as usize, n, time), &data, None))
        .collect();
    let mut field = field::from_scenario(&s).map_err(|e| e.to_string())?;
    let horizon = s.estimator.forecast.max(10.0);
    let (a, b) = (t_first, t_last + 2.0 * horizon);
    let steps = 200;
    let mut text = String::from("t,delta_n0,delta_n1,delta_n2,last_sample_t\n");
    for k in 0..=steps {
        let t = a + (b - a) * k as f64 / steps as f64;
        field.advance_to(t);
        let truth = field.polygon(t);
        let cells: Vec<String> = fits
            .iter()
            .map(|f| match f {
                Ok(fit) => format!("{}", delta(&truth, &fit.curve(t, s.estimator.points as usize))),
                Err(_) => String::new(),
            })
            .collect();
        text.push_str(&format!("{t},{},{t_last}\n", cells.join(",")));
    }
    let path = out.join(FORECAST_FILE);
    std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// Horizons of `forecast_vs_horizon.csv`, s.
pub const HORIZONS: [f64; 7] = [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0];

/// The first run's scenario again at each of [`HORIZONS`] (in parallel): mean δ of
/// its forecast and of persistence at each. Writes `forecast_vs_horizon.csv`.
pub fn horizon_experiment(plan: &Plan, out: &Path) -> Result<(), String> {
    use rayon::prelude::*;
    let base = plan.scenario_for(&plan.all_specs()[0]).map_err(|e| e.to_string())?;
    let rows: Vec<Result<String, String>> = HORIZONS
        .par_iter()
        .map(|&h| {
            let mut s = base.clone();
            s.estimator.forecast = h;
            let summary = runner::run(&s, &RunOptions::default()).map_err(|e| e.to_string())?.summary;
            let cell = |x: Option<f64>| x.map_or(String::new(), |v| v.to_string());
            Ok(format!(
                "{},{},{},{}",
                summary.forecast_horizon_s,
                cell(summary.forecast_delta.mean),
                cell(summary.persistence_delta.mean),
                cell(summary.delta.mean)
            ))
        })
        .collect();
    let mut text = String::from("horizon_s,forecast_delta_mean,persistence_delta_mean,delta_mean\n");
    for r in rows {
        text.push_str(&r?);
        text.push('\n');
    }
    let path = out.join(HORIZON_FILE);
    std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))
}

fn column(header: &[String], name: &str) -> Option<usize> {
    header.iter().position(|h| h == name)
}

/// Forecast and persistence against the horizon, from `forecast_vs_horizon.csv` when
/// this directory has it.
fn draw_horizon_plot(out: &Path) -> Result<(), String> {
    let hpath = out.join(HORIZON_FILE);
    if !hpath.exists() {
        return Ok(());
    }
    let (hh, hrows) = read_results(&hpath)?;
    let series_of = |name: &str, label: &str| -> Result<(String, Vec<(f64, f64)>), String> {
        let c = column(&hh, name).ok_or_else(|| format!("{HORIZON_FILE}: no column {name}"))?;
        let pts = hrows.iter().filter_map(|r| Some((r[0].parse().ok()?, r[c].parse().ok()?))).collect();
        Ok((label.to_string(), pts))
    };
    line_chart(
        &out.join("forecast_vs_horizon.svg"),
        "Forecast against persistence",
        "horizon (s)",
        "mean δ at the forecast time",
        &[
            series_of("forecast_delta_mean", "forecast")?,
            series_of("persistence_delta_mean", "persistence (estimate held)")?,
        ],
        None,
    )
}

/// Draw every plot from the files in `out`.
pub fn draw_all(out: &Path, plan: &Plan) -> Result<(), String> {
    let (header, rows) = read_results(&out.join("results.csv"))?;
    let idx = |n: &str| column(&header, n).ok_or_else(|| format!("results.csv: no column {n}"));
    let (run_i, robots_i, status_i) = (idx("run")?, idx("robots")?, idx("status")?);
    let (delta_i, base_i, samples_i) =
        (idx("delta_mean")?, idx("baseline_delta_mean")?, column(&header, "estimator.window"));
    let ok: Vec<&Vec<String>> = rows.iter().filter(|r| r[status_i] == "ok").collect();
    let num = |r: &Vec<String>, i: usize| r[i].parse::<f64>().ok();

    // Fig. 5: the first run of each robot count.
    let mut first: BTreeMap<i64, u64> = BTreeMap::new();
    for r in &ok {
        let (n, id): (i64, u64) = (r[robots_i].parse().unwrap_or(0), r[run_i].parse().unwrap_or(0));
        first.entry(n).and_modify(|v| *v = (*v).min(id)).or_insert(id);
    }
    let mut series = Vec::new();
    for (n, id) in &first {
        let h = read_history_delta(&out.join("runs").join(format!("{id:04}.csv")))?;
        series.push((format!("n = {n}"), h));
    }
    line_chart(
        &out.join("delta_over_time.svg"),
        "Estimation error δ over time",
        "t (s)",
        "δ (eq. 19)",
        &series,
        None,
    )?;

    // Fig. 6, from forecast.csv when this directory has it.
    let fpath = out.join(FORECAST_FILE);
    if fpath.exists() {
        let (fh, frows) = read_results(&fpath)?;
        let mut series = Vec::new();
        for n in 0..=2 {
            let c = column(&fh, &format!("delta_n{n}")).ok_or("forecast.csv: bad header")?;
            let pts: Vec<(f64, f64)> =
                frows.iter().filter_map(|r| Some((r[0].parse().ok()?, r[c].parse().ok()?))).collect();
            series.push((format!("N = {n}"), pts));
        }
        let last: f64 = frows.first().and_then(|r| r[4].parse().ok()).unwrap_or(0.0);
        line_chart(
            &out.join("forecast_by_poly.svg"),
            "Prediction error for one fixed dataset",
            "t (s)",
            "δ (eq. 19)",
            &series,
            Some((last, " last sample")),
        )?;
    }

    draw_horizon_plot(out)?;

    // Fig. 12: mean δ against the samples in the fused windows (`window`, all robots).
    let base_window =
        plan.scenario_for(&plan.all_specs()[0]).map(|s| s.estimator.window as f64).unwrap_or(f64::NAN);
    let mut by_k: BTreeMap<i64, Vec<f64>> = BTreeMap::new();
    for r in &ok {
        let w = samples_i.and_then(|i| num(r, i)).unwrap_or(base_window);
        if let Some(d) = num(r, delta_i) {
            by_k.entry(w as i64).or_default().push(d);
        }
    }
    let pts: Vec<(f64, f64)> =
        by_k.iter().map(|(k, v)| (*k as f64, v.iter().sum::<f64>() / v.len() as f64)).collect();
    line_chart(
        &out.join("delta_vs_samples.svg"),
        "Mean δ against samples k",
        "k (samples in the fused windows)",
        "mean δ",
        &[("estimate".into(), pts)],
        None,
    )?;

    // Estimator against the polygon baseline, by robot count.
    let mut est: BTreeMap<i64, Vec<f64>> = BTreeMap::new();
    let mut base: BTreeMap<i64, Vec<f64>> = BTreeMap::new();
    for r in &ok {
        let n: i64 = r[robots_i].parse().unwrap_or(0);
        if let Some(d) = num(r, delta_i) {
            est.entry(n).or_default().push(d);
        }
        if let Some(d) = num(r, base_i) {
            base.entry(n).or_default().push(d);
        }
    }
    let mean = |m: &BTreeMap<i64, Vec<f64>>| -> Vec<(f64, f64)> {
        m.iter().map(|(n, v)| (*n as f64, v.iter().sum::<f64>() / v.len() as f64)).collect()
    };
    line_chart(
        &out.join("estimator_vs_baseline.svg"),
        "Estimator against the polygon baseline",
        "robots",
        "mean δ",
        &[("estimate (Fourier x polynomial)".into(), mean(&est)), ("polygon baseline".into(), mean(&base))],
        None,
    )
}
