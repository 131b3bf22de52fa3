//! The distribution error of eq. 20: ε_i = (ℓ_{i+1} + ℓ_{i−1})/2 − ℓ_i.

/// ε for each robot, from the cut-polyline lengths in ring order.
pub fn distribution_errors(lengths: &[f64]) -> Vec<f64> {
    let n = lengths.len();
    (0..n).map(|i| 0.5 * (lengths[(i + 1) % n] + lengths[(i + n - 1) % n]) - lengths[i]).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_when_even_and_sums_to_zero() {
        assert_eq!(distribution_errors(&[5.0, 5.0, 5.0]), vec![0.0, 0.0, 0.0]);
        let e = distribution_errors(&[1.0, 2.0, 6.0]);
        assert_eq!(e, vec![3.0, 1.5, -4.5]);
        assert!(e.iter().sum::<f64>().abs() < 1e-12);
    }
}
