//! The fit of a user's own samples (e.g. GPS logs from real boats), as
//! `boundary-fleet fit` and Python's `fit` make it: one centralised batch fit with
//! its time scaling covering the samples. Errors name the command's options
//! (`--fourier`, ...), so the command and Python report the same lines.

use std::path::Path;

use super::{Basis, CurveFit, Information, Sample, TimeScaling, batch};
use crate::error::{InputError, InputResult, check_count};
use crate::geometry::DVec2;

/// The largest Fourier order M and time degree N a fit takes.
pub const MAX_FOURIER: i64 = 64;
pub const MAX_POLY: i64 = 6;
/// The most points one curve may be asked for.
pub const MAX_POINTS: i64 = 100_000;
/// Up to this many samples the fit is the batch SVD of the design matrix; above it,
/// the information pair summed one sample at a time, in O(D²) memory: a million
/// samples at D = 63 would need about 1.5 GB for the SVD.
pub const BATCH_SAMPLES: usize = 20_000;

/// Fit M = `fourier` harmonics and time degree N = `poly` to `samples`. `source` (the
/// samples' file, if any) prefixes the message when the samples cannot carry the model.
pub fn fit(samples: &[Sample], fourier: i64, poly: i64, source: Option<&Path>) -> InputResult<CurveFit> {
    let (fourier, poly) = check_orders(fourier, poly)?;
    let basis = Basis::new(fourier, poly, TimeScaling::covering(samples.iter().map(|s| s.t)));
    let fit = if samples.len() > BATCH_SAMPLES {
        let mut info = Information::zeros(basis.dim());
        let mut scratch = Vec::new();
        for s in samples {
            info.add_sample(&basis, s, 1.0, &mut scratch);
        }
        info.solve_well_posed(&basis)
    } else {
        batch::fit(&basis, samples, None)
    };
    fit.map_err(|e| InputError::new(source, None, e.to_string()))
}

/// Check the model's orders (M, N) before any samples are read.
pub fn check_orders(fourier: i64, poly: i64) -> InputResult<(usize, usize)> {
    Ok((check_count("--fourier", fourier, 0, MAX_FOURIER)?, check_count("--poly", poly, 0, MAX_POLY)?))
}

/// Check a request for the curve at time `at` with `points` points; the count as usize.
pub fn check_curve(at: f64, points: i64) -> InputResult<usize> {
    let points = check_count("--points", points, 1, MAX_POINTS)?;
    if !at.is_finite() {
        return Err(InputError::arg("--at", "must be a finite time"));
    }
    Ok(points)
}

/// Samples from four columns of equal length (Python's arrays), each value finite, as
/// a samples file requires of its cells.
pub fn samples_from_columns(t: &[f64], s: &[f64], x: &[f64], y: &[f64]) -> InputResult<Vec<Sample>> {
    let columns = [("t", t), ("s", s), ("x", x), ("y", y)];
    if columns.iter().any(|(_, c)| c.len() != t.len()) {
        let lens: Vec<String> = columns.iter().map(|(_, c)| c.len().to_string()).collect();
        return Err(InputError::arg(
            "t, s, x, y",
            format!("must have the same length (got {})", lens.join(", ")),
        ));
    }
    for (name, c) in columns {
        if let Some(i) = c.iter().position(|v| !v.is_finite()) {
            return Err(InputError::arg(
                &format!("{name}[{i}]"),
                format!("must be a finite number (got {})", c[i]),
            ));
        }
    }
    Ok((0..t.len()).map(|i| Sample { t: t[i], s: s[i], p: DVec2::new(x[i], y[i]) }).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_must_agree_and_be_finite() {
        let e = samples_from_columns(&[0.0, 1.0], &[0.0, 0.5], &[1.0], &[2.0, 3.0]).unwrap_err();
        assert_eq!(e.to_string(), "t, s, x, y: must have the same length (got 2, 2, 1, 2)");
        let e = samples_from_columns(&[0.0, 1.0], &[0.0, 0.5], &[1.0, f64::NAN], &[2.0, 3.0]).unwrap_err();
        assert_eq!(e.to_string(), "x[1]: must be a finite number (got NaN)");
        let s = samples_from_columns(&[0.0, 1.0], &[0.0, 0.5], &[1.0, 4.0], &[2.0, 3.0]).unwrap();
        assert_eq!(s[1], Sample { t: 1.0, s: 0.5, p: DVec2::new(4.0, 3.0) });
    }

    #[test]
    fn many_samples_are_fitted_from_the_information_pair_as_the_batch_fits_them() {
        let curve = |t: f64, s: f64| {
            let a = std::f64::consts::TAU * s;
            DVec2::new(
                (20.0 + 0.01 * t) * a.cos() + 2.0 * (3.0 * a).sin(),
                (10.0 + 0.002 * t * t / 100.0) * a.sin(),
            )
        };
        let samples: Vec<Sample> = (0..BATCH_SAMPLES + 5000)
            .map(|k| {
                let (t, s) = (k as f64 * 0.01, (k as f64 * 0.618_034) % 1.0);
                Sample { t, s, p: curve(t, s) }
            })
            .collect();
        let streamed = fit(&samples, 4, 2, None).unwrap();
        let basis = Basis::new(4, 2, TimeScaling::covering(samples.iter().map(|s| s.t)));
        let batch = batch::fit(&basis, &samples, None).unwrap();
        let diff = (streamed.coefficients() - batch.coefficients()).norm() / batch.coefficients().norm();
        assert!(diff < 1e-9, "{diff}");
        let p = streamed.curve(100.0, 8);
        for (j, q) in p.iter().enumerate() {
            assert!(q.distance(curve(100.0, j as f64 / 8.0)) < 1e-6);
        }
    }

    #[test]
    fn orders_and_requests_are_checked_as_the_command_names_them() {
        let e = fit(&[], 65, 2, None).unwrap_err();
        assert_eq!(e.to_string(), "--fourier: must be an integer between 0 and 64 (got 65)");
        let e = fit(&[], 3, -1, None).unwrap_err();
        assert_eq!(e.to_string(), "--poly: must be an integer between 0 and 6 (got -1)");
        let e = fit(&[], 3, 1, Some(Path::new("a.csv"))).unwrap_err().to_string();
        assert!(e.starts_with("a.csv: too few samples"), "{e}");
        assert_eq!(
            check_curve(1.0, 0).unwrap_err().to_string(),
            "--points: must be an integer between 1 and 100000 (got 0)"
        );
        assert_eq!(check_curve(f64::INFINITY, 5).unwrap_err().to_string(), "--at: must be a finite time");
        assert_eq!(check_curve(1.0, 400).unwrap(), 400);
    }
}
