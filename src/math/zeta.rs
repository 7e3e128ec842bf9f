//! The Hurwitz zeta function `zeta(s, a) = sum_(n >= 0) (n + a)^-s` for real `s > 1`, `a > 0`,
//! with a proven error bound: the sums of pure powers that the zero-order-hold aliasing tail
//! reduces to ([`crate::analysis::sampled`]).
//!
//! Method: the first terms directly until `a + n >= 10`, then Euler–Maclaurin with the
//! Bernoulli terms up to `B_14`:
//! `sum_(n >= 0) (n + a)^-s = a^(1-s)/(s-1) + a^-s/2 + sum_(j=1..7) B_2j/(2j)! (s)_(2j-1) a^(-s-2j+1) + R`.
//! For real `s > 0` and `a > 0` the summand's derivatives alternate in sign, so `|R|` is at most
//! the first omitted term (`j = 8`), which is returned as the bound (plus the rounding of the
//! sum, a few ulps of the value).

/// `B_2 .. B_16`.
const BERNOULLI: [f64; 8] = [
    1.0 / 6.0,
    -1.0 / 30.0,
    1.0 / 42.0,
    -1.0 / 30.0,
    5.0 / 66.0,
    -691.0 / 2730.0,
    7.0 / 6.0,
    -3617.0 / 510.0,
];

/// Where Euler–Maclaurin takes over from the direct sum.
const SHIFT: f64 = 10.0;

/// `zeta(s, a)` and a bound on its absolute error, for `s > 1`, `a > 0` (finite); `None`
/// outside that range.
///
/// ```
/// use foadrc::math::zeta::hurwitz_zeta;
/// // zeta(2, 1) = pi^2 / 6.
/// let (z, err) = hurwitz_zeta(2.0, 1.0).unwrap();
/// assert!((z - std::f64::consts::PI.powi(2) / 6.0).abs() <= err.max(1e-15));
/// assert!(hurwitz_zeta(1.0, 1.0).is_none());
/// ```
pub fn hurwitz_zeta(s: f64, a: f64) -> Option<(f64, f64)> {
    if !(s.is_finite() && a.is_finite() && s > 1.0 && a > 0.0) {
        return None;
    }
    let mut direct = 0.0;
    let mut x = a;
    while x < SHIFT {
        direct += x.powf(-s);
        x += 1.0;
    }
    let ln_x = x.ln();
    let power = (-s * ln_x).exp(); // x^-s
    let mut sum = power * x / (s - 1.0) + 0.5 * power;
    // (s)_(2j-1) x^(-s-2j+1) / (2j)!, updated by (s+2j-1)(s+2j) / ((2j+1)(2j+2) x^2).
    let mut factor = s * power / x / 2.0;
    let mut omitted = 0.0;
    for (j, b) in BERNOULLI.iter().enumerate() {
        let term = b * factor;
        if j + 1 == BERNOULLI.len() {
            omitted = term.abs();
            break;
        }
        sum += term;
        let m = 2.0 * (j as f64 + 1.0);
        factor *= (s + m - 1.0) * (s + m) / ((m + 1.0) * (m + 2.0) * x * x);
    }
    let value = direct + sum;
    Some((value, omitted + 4.0 * f64::EPSILON * value.abs()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::excessive_precision)] // the reference digits as mpmath printed them
    fn matches_mpmath_to_its_bound() {
        // mpmath.zeta(s, a) at 30 digits.
        let reference = [
            (1.8, 4.5, 0.410_828_643_221_234_466_43),
            (1.8, 4.0001, 0.456_630_165_697_794_873_06),
            (2.6, 10.25, 0.016_318_642_324_911_279_997),
            (1.2, 0.3, 9.403_251_586_787_693_365_5),
            (5.4, 1.0, 1.027_185_538_920_353_818_2),
            (1.800_000_1, 100.0, 0.031_524_533_049_340_320_373),
            (3.0, 0.5, 8.414_398_322_117_159_997_8),
        ];
        for (s, a, exact) in reference {
            let (z, err) = hurwitz_zeta(s, a).unwrap();
            // The bound is honest (the error is within it) and useful (below 1e-13 relative).
            assert!((z - exact).abs() <= err, "zeta({s}, {a}) = {z} vs {exact}");
            assert!(err < 1e-13 * exact, "zeta({s}, {a}): bound {err}");
        }
    }

    #[test]
    fn out_of_range_is_refused() {
        for (s, a) in [
            (1.0, 1.0),
            (0.5, 1.0),
            (2.0, 0.0),
            (2.0, -1.0),
            (f64::NAN, 1.0),
        ] {
            assert!(hurwitz_zeta(s, a).is_none(), "{s} {a}");
        }
    }
}
