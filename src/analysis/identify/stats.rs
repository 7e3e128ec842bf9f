//! What a fit's optimum says about the parameters: the covariance from the Jacobian and the
//! residual variance, correlations, rank, fit % (FOMCON's definition) and a whiteness test of
//! the residuals.

use super::fit::Residuals;
use nalgebra::DMatrix;
use statrs::distribution::{ChiSquared, ContinuousCDF, StudentsT};

/// Singular values of the column-scaled Jacobian below this fraction of the largest count as
/// zero: the central-difference Jacobian is good to ~1e-10, so a direction 1e-8 weaker than the
/// strongest carries no information the data can resolve.
pub const RANK_TOLERANCE: f64 = 1e-8;
/// Correlations above this (in magnitude) flag a pair as not separately identifiable.
pub const CORRELATION_LIMIT: f64 = 0.99;

/// The Jacobian `d r_i / d p_j` at `p` by central differences, step `1e-5 max(|p_j|, scale_j)`
/// (truncation ~1e-10, rounding ~1e-11 relative).
pub fn jacobian(
    f: &Residuals,
    p: &[f64],
    scales: &[f64],
    bounds: &[(f64, f64)],
) -> Option<DMatrix<f64>> {
    let r0 = f(p)?;
    let mut j = DMatrix::zeros(r0.len(), p.len());
    for c in 0..p.len() {
        let h = 1e-5 * p[c].abs().max(scales[c]);
        // Stay inside the bounds: one-sided at a bound.
        let (lo, hi) = bounds[c];
        let (a, b) = ((p[c] - h).max(lo), (p[c] + h).min(hi));
        let at = |x: f64| {
            let mut q = p.to_vec();
            q[c] = x;
            f(&q)
        };
        let (ra, rb) = (at(a)?, at(b)?);
        for i in 0..r0.len() {
            j[(i, c)] = (rb[i] - ra[i]) / (b - a);
        }
    }
    Some(j)
}

/// The linearised uncertainty of a least-squares optimum.
#[derive(Debug, Clone, PartialEq)]
pub struct Uncertainty {
    /// `sigma^2 (J^T J)^-1` (a pseudo-inverse on the resolvable directions when rank-deficient).
    pub covariance: DMatrix<f64>,
    /// Standard errors (infinite for a parameter in an unresolved direction).
    pub standard_errors: Vec<f64>,
    /// Correlation matrix.
    pub correlation: DMatrix<f64>,
    /// Residual variance `SSR / (n - p)`.
    pub sigma2: f64,
    /// Degrees of freedom `n - p`.
    pub dof: usize,
    /// Smallest over largest singular value of the column-scaled Jacobian.
    pub conditioning: f64,
    /// Parameters (indices) taking part in each unresolved direction.
    pub unresolved: Vec<Vec<usize>>,
}

/// The uncertainty from the Jacobian `j` (rows = residuals) and the residual sum of squares.
pub fn uncertainty(j: &DMatrix<f64>, ssr: f64) -> Uncertainty {
    let (m, n) = j.shape();
    let dof = m.saturating_sub(n).max(1);
    let sigma2 = ssr / dof as f64;
    let norms: Vec<f64> = (0..n)
        .map(|c| j.column(c).norm().max(f64::MIN_POSITIVE))
        .collect();
    let mut scaled = j.clone();
    for (c, s) in norms.iter().enumerate() {
        scaled.column_mut(c).scale_mut(1.0 / s);
    }
    let svd = scaled.svd(false, true);
    let v_t = svd.v_t.expect("requested");
    let top = svd.singular_values.max();
    let mut inverse = DMatrix::zeros(n, n);
    let mut unresolved = vec![];
    let mut smallest = f64::INFINITY;
    for (k, &sv) in svd.singular_values.iter().enumerate() {
        smallest = smallest.min(sv);
        let row = v_t.row(k);
        if sv.is_nan() || sv <= RANK_TOLERANCE * top {
            // Every parameter with a visible share of the direction (scaled, so a share is a
            // share of the data's sensitivity, not of the units).
            let peak = row.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let involved: Vec<usize> = (0..n).filter(|&c| row[c].abs() > 0.01 * peak).collect();
            unresolved.push(involved);
            continue;
        }
        inverse += row.transpose() * row / (sv * sv);
    }
    let mut covariance = DMatrix::zeros(n, n);
    for a in 0..n {
        for b in 0..n {
            covariance[(a, b)] = sigma2 * inverse[(a, b)] / (norms[a] * norms[b]);
        }
    }
    let mut standard_errors: Vec<f64> =
        (0..n).map(|c| covariance[(c, c)].max(0.0).sqrt()).collect();
    for group in &unresolved {
        for &c in group {
            standard_errors[c] = f64::INFINITY;
        }
    }
    let correlation = DMatrix::from_fn(n, n, |a, b| {
        if a == b {
            1.0
        } else if standard_errors[a].is_finite() && standard_errors[b].is_finite() {
            covariance[(a, b)] / (standard_errors[a] * standard_errors[b])
        } else {
            f64::NAN
        }
    });
    Uncertainty {
        covariance,
        standard_errors,
        correlation,
        sigma2,
        dof,
        conditioning: smallest / top,
        unresolved,
    }
}

/// The two-sided 95 % quantile of Student's t with `dof` degrees of freedom.
pub fn t_quantile(dof: usize) -> f64 {
    StudentsT::new(0.0, 1.0, dof.max(1) as f64)
        .map(|t| t.inverse_cdf(0.975))
        .unwrap_or(1.959963984540054)
}

/// Fit % as FOMCON (and MATLAB's `compare`) define it: `100 (1 - |y - y_model| / |y - mean(y)|)`.
pub fn fit_percent(y: &[f64], model: &[f64]) -> f64 {
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let err: f64 = y
        .iter()
        .zip(model)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt();
    let spread: f64 = y.iter().map(|a| (a - mean).powi(2)).sum::<f64>().sqrt();
    100.0 * (1.0 - err / spread)
}

/// Is the residual sequence white? Autocorrelations at lags `1..=lags` against MATLAB
/// `resid`'s 99 % band `2.576 / sqrt(n)`, and the Ljung–Box portmanteau test.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Whiteness {
    /// Lags tested.
    pub lags: usize,
    /// Largest `|r_k|` over the lags.
    pub max_autocorrelation: f64,
    /// The lag where it is reached.
    pub at_lag: usize,
    /// The 99 % band for white noise, `2.576 / sqrt(n)`.
    pub band: f64,
    /// Lags outside the band.
    pub outside: usize,
    /// Ljung–Box `Q = n (n + 2) sum r_k^2 / (n - k)`.
    pub ljung_box_q: f64,
    /// Its p-value (chi-square with `lags` degrees of freedom).
    pub p_value: f64,
    /// `p_value >= 0.01`.
    pub white: bool,
}

/// The whiteness test of `residuals` (time order) at `min(25, n/4)` lags.
pub fn whiteness(residuals: &[f64]) -> Whiteness {
    let n = residuals.len();
    let mean = residuals.iter().sum::<f64>() / n as f64;
    let e: Vec<f64> = residuals.iter().map(|r| r - mean).collect();
    let c0: f64 = e.iter().map(|v| v * v).sum::<f64>().max(f64::MIN_POSITIVE);
    let lags = (n / 4).clamp(1, 25);
    let band = 2.576 / (n as f64).sqrt();
    let (mut q, mut max, mut at, mut outside) = (0.0, 0.0, 1, 0);
    for k in 1..=lags {
        let r: f64 = (k..n).map(|i| e[i] * e[i - k]).sum::<f64>() / c0;
        q += r * r / (n - k) as f64;
        if r.abs() > max {
            max = r.abs();
            at = k;
        }
        if r.abs() > band {
            outside += 1;
        }
    }
    let q = q * (n * (n + 2)) as f64;
    let p_value = ChiSquared::new(lags as f64)
        .map(|c| 1.0 - c.cdf(q))
        .unwrap_or(f64::NAN);
    Whiteness {
        lags,
        max_autocorrelation: max,
        at_lag: at,
        band,
        outside,
        ljung_box_q: q,
        p_value,
        white: p_value >= 0.01,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Straight-line regression: the textbook covariance `sigma^2 (X^T X)^-1` in closed form.
    #[test]
    fn line_fit_covariance_is_the_textbook_one() {
        let x: Vec<f64> = (0..20).map(|i| i as f64).collect();
        let n = x.len() as f64;
        let j = DMatrix::from_fn(20, 2, |i, c| if c == 0 { 1.0 } else { x[i] });
        let u = uncertainty(&j, 3.6);
        let sxx: f64 = x.iter().map(|v| v * v).sum::<f64>() - x.iter().sum::<f64>().powi(2) / n;
        let sigma2 = 3.6 / 18.0;
        assert!((u.sigma2 - sigma2).abs() < 1e-15);
        let se_slope = (sigma2 / sxx).sqrt();
        assert!((u.standard_errors[1] - se_slope).abs() < 1e-12 * se_slope);
        let mean = x.iter().sum::<f64>() / n;
        let se_intercept = (sigma2 * (1.0 / n + mean * mean / sxx)).sqrt();
        assert!((u.standard_errors[0] - se_intercept).abs() < 1e-12 * se_intercept);
        assert!(u.unresolved.is_empty());
    }

    #[test]
    fn duplicated_columns_are_unresolved() {
        let j = DMatrix::from_fn(10, 3, |i, c| if c == 2 { 1.0 } else { (i + c) as f64 });
        // Columns 0 and 1 span 2: i, i+1 and 1 are dependent.
        let u = uncertainty(&j, 1.0);
        assert_eq!(u.unresolved.len(), 1);
        assert_eq!(u.unresolved[0], vec![0, 1, 2]);
    }

    #[test]
    fn quantiles_and_fit() {
        assert!((t_quantile(10) - 2.228138851986274).abs() < 1e-9);
        assert!((t_quantile(100000) - 1.96).abs() < 1e-3);
        assert_eq!(fit_percent(&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0]), 100.0);
        assert!((fit_percent(&[1.0, 2.0, 3.0], &[2.0, 2.0, 2.0])).abs() < 1e-12);
    }

    #[test]
    fn white_noise_passes_and_a_sine_does_not() {
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let normal = Normal::new(0.0, 1.0).unwrap();
        let noise: Vec<f64> = (0..2000).map(|_| normal.sample(&mut rng)).collect();
        assert!(whiteness(&noise).white);
        let sine: Vec<f64> = (0..2000).map(|i| (i as f64 * 0.05).sin()).collect();
        let w = whiteness(&sine);
        assert!(!w.white && w.outside == w.lags);
    }
}
