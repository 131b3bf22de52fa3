//! Estimator throughput: RLS updates, a batch fit, curve evaluation, the learned
//! motion's forecast, δ (by the star-shaped sum and by the clipper).

use std::f64::consts::TAU;

use boundary_fleet::estimation::dynamics::{CoefficientDynamics, curve_distance_sq};
use boundary_fleet::estimation::rls::Rls;
use boundary_fleet::estimation::{Basis, Sample, TimeScaling, batch};
use boundary_fleet::geometry::DVec2;
use boundary_fleet::metrics::delta;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn samples(n: usize) -> Vec<Sample> {
    (0..n)
        .map(|k| {
            let t = k as f64 * 0.5;
            let s = (k as f64 * 0.618_034) % 1.0;
            let r = 50.0 + 0.01 * t + 5.0 * (3.0 * TAU * s).cos();
            Sample { t, s, p: DVec2::new(r * (TAU * s).cos(), r * (TAU * s).sin()) }
        })
        .collect()
}

fn circle(n: usize, r: f64, c: f64) -> Vec<DVec2> {
    (0..n)
        .map(|k| DVec2::new(c + r * (TAU * k as f64 / n as f64).cos(), r * (TAU * k as f64 / n as f64).sin()))
        .collect()
}

fn bench(c: &mut Criterion) {
    let data = samples(20_000);
    let basis = Basis::new(10, 2, TimeScaling::covering(data.iter().map(|s| s.t)));

    let mut g = c.benchmark_group("rls");
    g.throughput(Throughput::Elements(1));
    g.bench_function("update M=10 N=2 (D=63)", |b| {
        let mut rls = Rls::new(basis, 1.0);
        for s in &data[..200] {
            rls.update(s);
        }
        let mut k = 200;
        b.iter(|| {
            rls.update(black_box(&data[k % data.len()]));
            k += 1;
        })
    });
    g.finish();

    let mut g = c.benchmark_group("batch");
    g.throughput(Throughput::Elements(1200));
    g.bench_function("fit 1200 samples M=10 N=2", |b| {
        b.iter(|| batch::fit(&basis, black_box(&data[..1200]), None).unwrap())
    });
    g.finish();

    let fit = batch::fit(&basis, &data[..1200], None).unwrap();
    let mut g = c.benchmark_group("curve");
    g.throughput(Throughput::Elements(400));
    g.bench_function("evaluate 400 points", |b| b.iter(|| fit.curve(black_box(300.0), 400)));
    g.bench_function("evaluate 400 points with sigma", |b| {
        b.iter(|| fit.curve_with_sigma(black_box(300.0), 400))
    });
    g.finish();

    // The learned motion as paper-analytic runs it: M = 10 (21 terms), a 60-tick
    // horizon, so a history of 360 fits, and a breathing ellipse to learn.
    let coefficients = |tick: usize| -> Vec<[f64; 2]> {
        let mut b = vec![[0.0; 2]; 21];
        let t = tick as f64 * 0.5;
        b[11][0] = 50.0 * (2.0 + 0.5 * (0.03 * t).sin());
        b[1][1] = 50.0;
        b[3][0] = 2.0 * (0.01 * t).cos();
        b
    };
    let score = |f: &[[f64; 2]], b: &[[f64; 2]]| curve_distance_sq(f, b);
    let mut dynamics = CoefficientDynamics::new(60);
    let mut tick = 0;
    while tick < 400 {
        dynamics.observe(tick, Some(&coefficients(tick)), score);
        tick += 1;
    }
    let mut g = c.benchmark_group("motion");
    g.throughput(Throughput::Elements(1));
    g.bench_function("observe and forecast, 360-fit history, M=10", |b| {
        b.iter(|| {
            tick += 1;
            dynamics.observe(tick, Some(black_box(&coefficients(tick))), score)
        })
    });
    g.finish();

    let a = circle(400, 50.0, 0.0);
    let e = circle(400, 48.0, 3.0);
    let mut g = c.benchmark_group("delta");
    g.throughput(Throughput::Elements(1));
    g.bench_function("two 400-vertex polygons", |b| b.iter(|| delta(black_box(&a), black_box(&e))));
    // Two vertices swapped: a zig-zag no ray from the centre crosses once. Against
    // a star-shaped truth δ is swept (`metrics::sweep`); a zig-zagging truth goes
    // to the clipper.
    let mut zigzag = e.clone();
    zigzag.swap(100, 101);
    g.bench_function("two 400-vertex polygons, the estimate zig-zagging (swept)", |b| {
        b.iter(|| delta(black_box(&a), black_box(&zigzag)))
    });
    g.bench_function("two 400-vertex polygons, the truth zig-zagging (clipper)", |b| {
        b.iter(|| delta(black_box(&zigzag), black_box(&a)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
