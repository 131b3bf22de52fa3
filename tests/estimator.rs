//! The estimator against independent references: batch least squares by SVD, an
//! exactly representable curve, and the order-independence of ring fusion.

mod common;

use boundary_fleet::comms::{LinkModel, RingNetwork};
use boundary_fleet::estimation::fusion::fuse;
use boundary_fleet::estimation::rls::Rls;
use boundary_fleet::estimation::window::RobotWindow;
use boundary_fleet::estimation::{Basis, FitError, Information, Sample, TimeScaling, batch};
use boundary_fleet::geometry::DVec2;
use boundary_fleet::metrics::delta;
use boundary_fleet::scenario::WireFormat;
use nalgebra::{Cholesky, DMatrix, DVector};
use proptest::prelude::*;
use std::f64::consts::TAU;

/// A non-trivial moving boundary: an off-centre, wobbling, growing loop.
fn wobbly(t: f64, s: f64) -> DVec2 {
    let a = TAU * s;
    let r = 20.0 + 0.05 * t + 3.0 * (2.0 * a).cos() + 1.5 * (5.0 * a + 0.01 * t).sin();
    DVec2::new(r * a.cos() + 0.02 * t, 0.8 * r * a.sin())
}

fn samples(n: usize, t0: f64) -> Vec<Sample> {
    (0..n)
        .map(|k| {
            let t = t0 + k as f64 * 0.7;
            let s = (k as f64 * 0.618_034) % 1.0 + (k / 50) as f64;
            Sample { t, s, p: wobbly(t, s) }
        })
        .collect()
}

fn rel_diff(a: &nalgebra::DMatrix<f64>, b: &nalgebra::DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

#[test]
fn batch_rls_and_ring_fusion_agree_to_1e_9() {
    // t in the thousands of seconds: the internal time scaling must keep N = 2 conditioned.
    let data = samples(900, 4000.0);
    let time = TimeScaling::covering(data.iter().map(|s| s.t));
    let basis = Basis::new(10, 2, time);
    let reference = batch::fit(&basis, &data, None).unwrap();

    let mut rls = Rls::new(basis, 1.0);
    for s in &data {
        rls.update(s);
    }
    assert!(rel_diff(rls.coefficients().unwrap(), reference.coefficients()) < 1e-9);

    // Three robots each hold a third; their windows are large enough to keep everything.
    let mut windows: Vec<RobotWindow> = (0..3).map(|_| RobotWindow::new(1000, 1.0, basis)).collect();
    for (k, s) in data.iter().enumerate() {
        windows[k % 3].push(*s);
    }
    let mut ring = RingNetwork::new(3, LinkModel::ideal(0.0), 1);
    let fused = fuse(1, &mut ring, |r| windows[r].information(), basis.dim(), 0.0, WireFormat::F64)
        .0
        .solve(&basis)
        .unwrap();
    assert!(rel_diff(fused.coefficients(), reference.coefficients()) < 1e-9);
    // Three hops, each a fixed-size message.
    assert_eq!(ring.traffic().messages, 3);
    assert_eq!(ring.traffic().bytes as usize, 3 * Information::message_bytes(basis.dim(), WireFormat::F64));
}

#[test]
fn message_size_does_not_depend_on_window_or_fleet() {
    let b = Basis::new(10, 2, TimeScaling::IDENTITY);
    // D = 63: upper triangle (2016) + q (126) + Σ|y|² + count = 2144 doubles.
    assert_eq!(Information::message_bytes(b.dim(), WireFormat::F64), 2144 * 8);
    for n in [2, 5, 9] {
        let info = Information::zeros(b.dim());
        let mut ring = RingNetwork::new(n, LinkModel::ideal(0.0), 1);
        fuse(0, &mut ring, |_| &info, b.dim(), 0.0, WireFormat::F64);
        assert_eq!(ring.traffic().bytes as usize, n * Information::message_bytes(b.dim(), WireFormat::F64));
    }
}

#[test]
fn sliding_window_with_forgetting_matches_weighted_batch() {
    let data = samples(500, 100.0);
    let basis = Basis::new(4, 2, TimeScaling::covering(data.iter().map(|s| s.t)));
    let lambda = 0.995;
    let mut w = RobotWindow::new(200, lambda, basis);
    for s in &data {
        w.push(*s);
    }
    let kept: Vec<Sample> = w.samples().copied().collect();
    assert_eq!(kept.len(), 200);
    assert_eq!(kept[0], data[300]);
    let weights = w.weights();
    let reference = batch::fit(&basis, &kept, Some(&weights)).unwrap();
    let fit = w.information().solve(&basis).unwrap();
    assert!(rel_diff(fit.coefficients(), reference.coefficients()) < 1e-9);
    // A rebuilt window gives the same pair as the up/down-dated one.
    let mut rebuilt = RobotWindow::new(200, lambda, basis);
    for s in &kept {
        rebuilt.push(*s);
    }
    assert!(rel_diff(&rebuilt.information().p, &w.information().p) < 1e-9);
}

#[test]
fn recursive_fit_with_forgetting_matches_weighted_batch() {
    let data = samples(400, 0.0);
    let basis = Basis::new(3, 1, TimeScaling::covering(data.iter().map(|s| s.t)));
    let lambda = 0.99;
    let mut rls = Rls::new(basis, lambda);
    for s in &data {
        rls.update(s);
    }
    let n = data.len();
    let weights: Vec<f64> = (0..n).map(|i| lambda.powi((n - 1 - i) as i32)).collect();
    let reference = batch::fit(&basis, &data, Some(&weights)).unwrap();
    assert!(rel_diff(rls.coefficients().unwrap(), reference.coefficients()) < 1e-9);
}

#[test]
fn growing_circle_is_recovered_exactly() {
    // r(t) = 10 + 0.5 t: exactly γ = [(10 + 0.5t) cos 2πs, (10 + 0.5t) sin 2πs], N = 1, M = 1.
    let circle =
        |t: f64, s: f64| DVec2::new((10.0 + 0.5 * t) * (TAU * s).cos(), (10.0 + 0.5 * t) * (TAU * s).sin());
    let data: Vec<Sample> = (0..300)
        .map(|k| {
            let t = 1000.0 + k as f64 * 0.3;
            let s = k as f64 * 0.123;
            Sample { t, s, p: circle(t, s) }
        })
        .collect();
    for (m, n) in [(1, 1), (10, 2)] {
        let basis = Basis::new(m, n, TimeScaling::covering(data.iter().map(|s| s.t)));
        let fit = batch::fit(&basis, &data, None).unwrap();
        for &t in &[1000.0, 1050.0, 1089.7, 1200.0] {
            for j in 0..20 {
                let s = j as f64 / 20.0;
                let err = (fit.point(t, s) - circle(t, s)).length();
                assert!(err < 1e-9 * (10.0 + 0.5 * t), "M={m} N={n} t={t} s={s}: {err}");
            }
        }
        // Residuals at rounding level, relative to the radius (about 550 m here).
        assert!(fit.sigma() < 1e-9 * 550.0, "M={m} N={n}: sigma {}", fit.sigma());
    }
}

#[test]
fn static_circle_fit_has_tiny_delta() {
    let data: Vec<Sample> = (0..600)
        .map(|k| {
            let s = k as f64 / 600.0;
            Sample { t: k as f64, s, p: DVec2::new(30.0 * (TAU * s).cos(), 30.0 * (TAU * s).sin()) }
        })
        .collect();
    let basis = Basis::new(10, 0, TimeScaling::covering(data.iter().map(|s| s.t)));
    let fit = batch::fit(&basis, &data, None).unwrap();
    let truth: Vec<DVec2> = (0..2000)
        .map(|k| 30.0 * DVec2::new((TAU * k as f64 / 2000.0).cos(), (TAU * k as f64 / 2000.0).sin()))
        .collect();
    let d = delta(&truth, &fit.curve(0.0, 400));
    assert!(d < 1e-3, "{d}");
}

#[test]
fn too_few_samples_is_a_typed_error_not_nan() {
    let data = samples(10, 0.0);
    let basis = Basis::new(10, 2, TimeScaling::IDENTITY);
    assert!(matches!(
        batch::fit(&basis, &data, None),
        Err(boundary_fleet::estimation::FitError::TooFewSamples { .. })
    ));
    let mut w = RobotWindow::new(100, 1.0, basis);
    for s in &data {
        w.push(*s);
    }
    assert!(w.information().solve(&basis).is_err());
    // All samples at one s: rank-deficient.
    let same: Vec<Sample> =
        (0..100).map(|k| Sample { t: k as f64, s: 0.25, p: DVec2::new(1.0, 2.0) }).collect();
    assert!(batch::fit(&basis, &same, None).is_err());
}

/// `samples(n, 0.0)` moved by a deterministic jitter of a few centimetres.
fn jittered_samples(n: usize) -> Vec<Sample> {
    let mut data = samples(n, 0.0);
    for (k, s) in data.iter_mut().enumerate() {
        s.p += DVec2::new(((k * 7919) % 13) as f64 * 0.01 - 0.06, ((k * 104729) % 11) as f64 * 0.01 - 0.05);
    }
    data
}

#[test]
fn predictive_sigma_grows_away_from_the_data() {
    let data = jittered_samples(600);
    let basis = Basis::new(4, 2, TimeScaling::covering(data.iter().map(|s| s.t)));
    let fit = batch::fit(&basis, &data, None).unwrap();
    let inside = fit.predictive_sigma(200.0, 0.3);
    let future = fit.predictive_sigma(800.0, 0.3);
    assert!(inside > 0.0 && inside.is_finite());
    assert!(future > 5.0 * inside, "{inside} {future}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// Ring fusion gives the same result whatever the order of samples and robots.
    #[test]
    fn fusion_is_order_independent(seed in 0u64..1000, robots in 2usize..7, requester in 0usize..7) {
        let data = samples(400, 10.0);
        let basis = Basis::new(4, 2, TimeScaling::covering(data.iter().map(|s| s.t)));
        let reference = batch::fit(&basis, &data, None).unwrap();
        // Deterministic shuffle from the seed, then deal to robots.
        let mut order: Vec<usize> = (0..data.len()).collect();
        let mut x = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        for i in (1..order.len()).rev() {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            order.swap(i, (x >> 33) as usize % (i + 1));
        }
        let mut windows: Vec<RobotWindow> = (0..robots).map(|_| RobotWindow::new(1000, 1.0, basis)).collect();
        for (k, &i) in order.iter().enumerate() {
            windows[(k + seed as usize) % robots].push(data[i]);
        }
        let mut ring = RingNetwork::new(robots, LinkModel::ideal(0.0), seed);
        let fused = fuse(requester % robots, &mut ring, |r| windows[r].information(), basis.dim(), 0.0, WireFormat::F64).0.solve(&basis).unwrap();
        prop_assert!(rel_diff(fused.coefficients(), reference.coefficients()) < 1e-9);
    }
}

#[test]
fn the_curve_does_not_depend_on_the_internal_time_scaling() {
    let data = samples(800, 2500.0);
    let a = Basis::new(10, 2, TimeScaling::covering(data.iter().map(|s| s.t)));
    let b = Basis::new(10, 2, TimeScaling { t_ref: 2000.0, t_scale: 900.0 });
    let fa = batch::fit(&a, &data, None).unwrap();
    let fb = batch::fit(&b, &data, None).unwrap();
    // Different coefficients, the same least-squares curve, at past and future times.
    assert!(rel_diff(fa.coefficients(), fb.coefficients()) > 1e-3);
    for &t in &[2500.0, 2780.0, 2900.0] {
        for (pa, pb) in fa.curve(t, 100).iter().zip(fb.curve(t, 100)) {
            assert!((*pa - pb).length() < 1e-9 * pa.length(), "t={t}");
        }
    }
}

/// The design matrix, one row h(t,s)ᵀ per sample.
fn design(basis: &Basis, data: &[Sample]) -> DMatrix<f64> {
    let mut x = DMatrix::zeros(data.len(), basis.dim());
    for (i, s) in data.iter().enumerate() {
        x.row_mut(i).copy_from_slice(&basis.eval_vec(s.t, s.s));
    }
    x
}

/// ‖R⁻ᵀh‖ = √(hᵀ(XᵀX)⁻¹h) from a Householder QR of X: a route to the predictive σ
/// that shares nothing with the SVD, and never forms XᵀX.
fn qr_spread(x: &DMatrix<f64>, h: &DVector<f64>) -> f64 {
    x.clone().qr().r().tr_solve_upper_triangular(h).expect("R has a non-zero diagonal").norm()
}

#[test]
fn an_ill_conditioned_fit_is_refused_not_reported_certain() {
    // Issue 17: σ_min/σ_max just above the old tolerance of 1e-11. The Cholesky of XᵀX
    // failed there, and σ fell back to 0 beside x of ±1e8 m.
    let data = common::three_robots_on_the_paper_boundary(0.016);
    let basis = Basis::new(10, 2, TimeScaling::covering(data.iter().map(|s| s.t)));
    let x = design(&basis, &data);
    assert!(Cholesky::new(x.tr_mul(&x)).is_none());
    match batch::fit(&basis, &data, None) {
        Err(e @ FitError::BelowRankTolerance { ratio, tolerance, dim }) => {
            assert!(ratio > 1e-11 && ratio < 1e-10, "{ratio}");
            assert_eq!((tolerance, dim), (batch::RANK_TOLERANCE, 63));
            let text = e.to_string();
            assert!(
                text.contains(&format!("{ratio:.1e} of its largest, under the rank tolerance 1e-8")),
                "{text}"
            );
        }
        other => panic!("expected a rank error, got {other:?}"),
    }
}

#[test]
fn predictive_sigma_comes_from_the_fits_own_svd() {
    // Conditioned just well enough to be fitted (σ_min/σ_max = 3.2e-8): the SVD's σ must
    // match the QR reference, where a separate Cholesky of XᵀX is already off by 0.5 %.
    let data = common::three_robots_on_the_paper_boundary(0.022);
    let basis = Basis::new(10, 2, TimeScaling::covering(data.iter().map(|s| s.t)));
    let fit = batch::fit(&basis, &data, None).unwrap();
    let x = design(&basis, &data);
    let normal = Cholesky::new(x.tr_mul(&x)).unwrap();
    let (mut worst_svd, mut worst_normal, mut widest) = (0.0f64, 0.0f64, 0.0f64);
    // Point by point, and along the whole curve at once (as the band is drawn).
    let along = fit.curve_with_sigma(20.0, 400);
    for (j, &(_, along_sigma)) in along.iter().enumerate() {
        let s = j as f64 / 400.0;
        let h = DVector::from_vec(basis.eval_vec(20.0, s));
        let reference = fit.sigma() * qr_spread(&x, &h);
        let sigma = fit.predictive_sigma(20.0, s);
        assert!(sigma > 0.0, "s={s}");
        worst_svd = worst_svd.max((sigma / reference - 1.0).abs()).max((along_sigma / reference - 1.0).abs());
        let from_normal = fit.sigma() * normal.l().solve_lower_triangular(&h).unwrap().norm();
        worst_normal = worst_normal.max((from_normal / reference - 1.0).abs());
        widest = widest.max(sigma);
    }
    assert!(worst_svd < 1e-7, "SVD σ vs QR: {worst_svd:e}");
    assert!(worst_normal > 1e-3, "the normal equations would pass too: {worst_normal:e}");
    // Where the samples leave the curve open, σ says so: far beyond the residual scatter.
    assert!(widest > 1e4 * fit.sigma(), "{widest} vs {}", fit.sigma());
}

#[test]
fn the_online_sigma_band_widens_where_the_ridge_fills_in() {
    // The samples, fused around the ring of three robots: P is singular to working
    // precision, so the online fit takes the ridge, and σ comes from that ridged factor.
    let data = common::three_robots_on_the_paper_boundary(0.016);
    let basis = Basis::new(10, 2, TimeScaling::covering(data.iter().map(|s| s.t)));
    let mut windows: Vec<RobotWindow> = (0..3).map(|_| RobotWindow::new(50, 1.0, basis)).collect();
    for (k, s) in data.iter().enumerate() {
        windows[k % 3].push(*s);
    }
    let mut ring = RingNetwork::new(3, LinkModel::ideal(0.0), 1);
    let sum = fuse(0, &mut ring, |r| windows[r].information(), basis.dim(), 0.0, WireFormat::F64).0;
    let (_, ridge) = sum.factor().unwrap();
    assert!(ridge > 0.0);
    let fit = sum.solve(&basis).unwrap();
    // Reference: ridge regression as least squares on X stacked over √ρ I, by QR.
    let x = design(&basis, &data);
    let d = basis.dim();
    let mut stacked = x.clone().resize_vertically(data.len() + d, 0.0);
    for i in 0..d {
        stacked[(data.len() + i, i)] = ridge.sqrt();
    }
    let (mut worst, mut lo, mut hi) = (0.0f64, f64::INFINITY, 0.0f64);
    for (j, (p, sigma)) in fit.curve_with_sigma(20.0, 400).into_iter().enumerate() {
        let h = DVector::from_vec(basis.eval_vec(20.0, j as f64 / 400.0));
        let reference = fit.sigma() * qr_spread(&stacked, &h);
        worst = worst.max((sigma / reference - 1.0).abs());
        assert!(p.is_finite());
        lo = lo.min(sigma);
        hi = hi.max(sigma);
    }
    assert!(worst < 1e-4, "online σ vs ridge reference: {worst:e}");
    assert!(lo > 0.0);
    assert!(hi > 1e4 * fit.sigma(), "{hi} vs {}", fit.sigma());
}

/// A fit keeps the band's X = L⁻¹F for the first time it is asked at, so the
/// band at that time comes from it again, and a band at any other time must not:
/// each against the point-by-point σ √(hᵀP⁻¹h) and against a fit that kept nothing.
#[test]
fn the_band_kept_for_one_time_is_not_used_at_another() {
    let data = jittered_samples(600);
    let basis = Basis::new(4, 2, TimeScaling::covering(data.iter().map(|s| s.t)));
    // Solved as the fleet solves it, from the information pair's Cholesky factor.
    let mut window = RobotWindow::new(600, 1.0, basis);
    data.iter().for_each(|s| window.push(*s));
    let fit = window.information().solve(&basis).unwrap();
    let fresh = fit.clone();
    let k = 64;
    let per_point = |t: f64| (0..k).map(|j| fit.predictive_sigma(t, j as f64 / k as f64)).collect::<Vec<_>>();
    let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(a, b)| (a - b).abs() <= 1e-9 * b.abs());
    let (first, other) = (200.0, 450.0);
    let kept = fit.predictive_sigmas(first, k);
    for t in [other, first, other] {
        let band = fit.predictive_sigmas(t, k);
        assert!(close(&band, &per_point(t)), "at {t}: {band:?} vs {:?}", per_point(t));
        assert_eq!(band, fresh.clone().predictive_sigmas(t, k), "at {t}");
    }
    assert_eq!(kept, fit.predictive_sigmas(first, k));
    assert!(!close(&kept, &fit.predictive_sigmas(other, k)), "the two times' bands differ");
}

/// A window keeps each sample's Fourier terms, and the scatter from them is the
/// scatter computed afresh, to the bit, on a window that has slid past its first
/// samples (labels over several laps, times over its span).
#[test]
fn the_windows_terms_give_the_same_scatter() {
    let basis = Basis::new(6, 1, TimeScaling::IDENTITY);
    let mut window = RobotWindow::new(150, 0.99, basis);
    let mut samples = Vec::new();
    for k in 0..400 {
        let (t, s) = (k as f64 * 0.005, k as f64 * 0.013 - 0.2);
        let r = 20.0 + 2.0 * (3.0 * TAU * s).sin() + 0.5 * t;
        let smp =
            Sample { t, s, p: DVec2::new(r * (TAU * s).cos(), r * (TAU * s).sin() + 0.05 * (k % 7) as f64) };
        window.push(smp);
        samples.push(smp);
    }
    let kept = &samples[samples.len() - 150..];
    for ((smp, g), want) in window.samples_with_terms().zip(kept) {
        let mut fresh = vec![0.0; basis.fourier_len()];
        basis.fourier_terms(want.s, &mut fresh);
        assert_eq!((smp, g), (want, &fresh[..]));
    }
    let fit = batch::fit(&basis, kept, None).unwrap();
    let (cached, fresh) =
        (fit.normal_scatter_with_terms(window.samples_with_terms()), fit.normal_scatter(kept));
    assert!(fresh > 0.01, "a scatter to compare: {fresh}");
    assert_eq!(cached.to_bits(), fresh.to_bits(), "{cached} vs {fresh}");
}

/// The band's scatter counts only how far samples lie across the curve: samples
/// pushed ±d along the true normal of a circle give d, samples slid along it none.
#[test]
fn normal_scatter_measures_distance_across_the_curve_only() {
    let basis = Basis::new(4, 0, TimeScaling::IDENTITY);
    let (r, d) = (30.0, 0.4);
    let on_circle = |s: f64, radius: f64| DVec2::new(radius * (TAU * s).cos(), radius * (TAU * s).sin());
    let across: Vec<Sample> = (0..400)
        .map(|k| {
            let s = k as f64 / 400.0;
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            Sample { t: 0.0, s, p: on_circle(s, r + sign * d) }
        })
        .collect();
    let fit = batch::fit(&basis, &across, None).unwrap();
    let scatter = fit.normal_scatter(&across);
    assert!((scatter - d).abs() < 0.02 * d, "scatter {scatter}, want {d}");
    // Labels off by a fiftieth of a lap: the points are on the curve, just mislabelled.
    let along: Vec<Sample> = (0..400)
        .map(|k| {
            let s = k as f64 / 400.0;
            let slip = if k % 2 == 0 { 0.02 } else { -0.02 };
            Sample { t: 0.0, s, p: on_circle(s + slip, r) }
        })
        .collect();
    let fit = batch::fit(&basis, &along, None).unwrap();
    let residual = fit.sigma();
    let scatter = fit.normal_scatter(&along);
    assert!(residual > 1.0, "the plain residual sees the slips: {residual}");
    assert!(scatter < 0.02 * residual, "across the curve: {scatter}");
}
