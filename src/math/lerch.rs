//! The Lerch sum `Phi(f, s, a) = sum_(n >= 0) e^{-j 2 pi f n} (n + a)^-s` for `0 < f < 1`,
//! `s > 0`, `a > 0`, with a proven error bound: the aliasing tail of a held plant whose delay
//! is not a whole number of samples ([`crate::analysis::sampled`]).
//!
//! Method: summation by parts `m` times. With `z = e^{-j 2 pi f}`, `g_n = (n + a)^-s` and the
//! backward difference `(nabla g)_n = g_n - g_(n-1)`,
//!
//! `sum_(n >= L) z^n g_n = z^L g_L/(1 - z) + sum_(n >= L+1) z^n (nabla g)_n/(1 - z)`,
//!
//! so `Phi = sum_(i < m) z^i (nabla^i g)_i/(1 - z)^(i+1) + R_m`. `g` is completely monotone in
//! `n` (`x -> (x + a)^-s`, `x > -a`), so `nabla^m g` keeps one sign and decreases in modulus,
//! `sum_(n >= m) |nabla^m g_n| = |nabla^(m-1) g_(m-1)|` (telescoping), and
//! `|R_m| <= |nabla^(m-1) g_(m-1)| / |1 - z|^m`. The differences come from a table of
//! `g_0 .. g_M` whose rounding is carried entry by entry (it doubles per level: the bound, not
//! a guess, decides how many orders pay); `m` is the order with the smallest total bound.
//! Each order gains about `(s + i)/(a |1 - z|)`: the caller picks `a |1 - z|` large.

use num_complex::Complex64;
use std::f64::consts::{FRAC_PI_2, PI};

type C = Complex64;

/// Most orders of summation by parts.
const MAX_ORDERS: usize = 40;

/// `Phi(f, s, a)` and a bound on its absolute error, for `0 < f < 1`, `s > 0`, `a > 0`
/// (finite); `None` outside that range or if a term is not finite.
///
/// ```
/// use foadrc::math::lerch::lerch_phi;
/// use foadrc::math::zeta::hurwitz_zeta;
/// // f = 1/2: the alternating sum, 2^-s [zeta(s, a/2) - zeta(s, (a+1)/2)].
/// let (s, a) = (2.5, 20.25);
/// let (phi, err) = lerch_phi(0.5, s, a).unwrap();
/// let (z0, e0) = hurwitz_zeta(s, a / 2.0).unwrap();
/// let (z1, e1) = hurwitz_zeta(s, (a + 1.0) / 2.0).unwrap();
/// let exact = 2f64.powf(-s) * (z0 - z1);
/// assert!((phi.re - exact).abs() <= err + e0 + e1 && phi.im.abs() <= err);
/// assert!(err < 1e-13 * a.powf(-s)); // the first term alone would give a^-s / 2
/// ```
pub fn lerch_phi(f: f64, s: f64, a: f64) -> Option<(C, f64)> {
    let finite = f.is_finite() && s.is_finite() && a.is_finite();
    if !(finite && f > 0.0 && f < 1.0 && s > 0.0 && a > 0.0) {
        return None;
    }
    let eps = f64::EPSILON;
    // |1 - z| = 2 sin(pi f) (3 roundings), and the orders worth computing: past
    // i ~ a |1 - z| - s the terms grow.
    let zeta = 2.0 * (PI * f).sin();
    let orders = ((a * zeta - s).max(1.0) as usize).clamp(1, MAX_ORDERS);
    // g_n with its rounding: n + a (half an ulp, times s in the power) and the power (one ulp).
    let mut level: Vec<f64> = (0..orders).map(|n| (n as f64 + a).powf(-s)).collect();
    let mut err: Vec<f64> = level.iter().map(|g| (s + 2.0) * eps * g).collect();
    if level.iter().any(|g| !g.is_finite()) {
        return None;
    }
    let (mut sum, mut magnitude, mut rounding) = (C::new(0.0, 0.0), 0.0, 0.0);
    let mut scale = 1.0; // 1/|1 - z|^i
    let mut best: Option<(C, f64)> = None;
    for i in 0..orders {
        // level[j] = (nabla^i g)_(i + j); its first entry is the i-th difference at i.
        let (d, e) = (level[0], err[0]);
        scale /= zeta;
        // z^i/(1 - z)^(i+1) = e^{-j ((i+1) pi/2 + pi f (i - 1))} / |1 - z|^(i+1), the phase to
        // a few ulps per order and the power of |1 - z| to one rounding per order each (and
        // the 3 of |1 - z| itself).
        let phase = (i as f64 + 1.0) * FRAC_PI_2 + PI * f * (i as f64 - 1.0);
        let term = C::from_polar(d * scale, -phase);
        if !(term.re.is_finite() && term.im.is_finite() && scale.is_finite()) {
            break;
        }
        sum += term;
        magnitude += d.abs() * scale;
        rounding += (e + 8.0 * (i as f64 + 2.0) * eps * d.abs()) * scale;
        // Remainder after these i + 1 orders: |nabla^i g_i| / |1 - z|^(i+1), with the
        // difference's own rounding; and the summation's (i + 1) ulps of the moduli.
        let remainder = (d.abs() + e) * scale;
        let bound = remainder + rounding + (i as f64 + 2.0) * eps * magnitude;
        if best.is_none_or(|(_, b)| bound < b) {
            best = Some((sum, bound));
        }
        // Next level: differences, their rounding the sum of both entries' plus half an ulp.
        for j in 0..level.len() - 1 {
            let diff = level[j + 1] - level[j];
            err[j] = err[j + 1] + err[j] + 0.5 * eps * diff.abs();
            level[j] = diff;
        }
        level.pop();
        err.pop();
        if level.is_empty() {
            break;
        }
    }
    best.filter(|(v, b)| v.re.is_finite() && v.im.is_finite() && b.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::zeta::hurwitz_zeta;
    use std::f64::consts::TAU;

    /// At `f = r/p` the sum splits into `p` residue classes, each a Hurwitz zeta value:
    /// `Phi = p^-s sum_(t < p) e^{-j 2 pi r t/p} zeta(s, (t + a)/p)`, with the bounds summed.
    fn by_residues(r: u32, p: u32, s: f64, a: f64) -> (C, f64) {
        let (mut sum, mut err) = (C::new(0.0, 0.0), 0.0);
        let scale = (p as f64).powf(-s);
        for t in 0..p {
            let (z, e) = hurwitz_zeta(s, (t as f64 + a) / p as f64).unwrap();
            sum += C::from_polar(scale * z, -TAU * (r * t % p) as f64 / p as f64);
            err += scale * e + 4.0 * f64::EPSILON * scale * z.abs();
        }
        (sum, err)
    }

    #[test]
    fn matches_the_residue_classes_to_its_bound() {
        for (r, p) in [(1, 2), (1, 3), (2, 5), (1, 10), (7, 8), (3, 100), (97, 100)] {
            let f = r as f64 / p as f64;
            let zeta = 2.0 * (PI * f).sin();
            for s in [1.2, 2.21, 3.7] {
                // a |1 - z| of at least 80, as the held plant chooses it, and some more.
                for factor in [1.0, 3.0] {
                    let a = 80.0 * factor / zeta + 0.37;
                    let (phi, err) = lerch_phi(f, s, a).unwrap();
                    let (exact, exact_err) = by_residues(r, p, s, a);
                    assert!(
                        (phi - exact).norm() <= err + exact_err,
                        "f {f} s {s} a {a}: {phi} vs {exact} (bound {err:e})"
                    );
                    // Useful: one order (the plain Abel bound) gives the first term over
                    // |1 - z|. The rounding of the differences grows like (2/|1 - z|)^i, so the
                    // gain is 1e13 where |1 - z| >= 1 and at least 1e7 at f = 0.03 (measured:
                    // 2e-14 and 6e-8 of it).
                    let abel = a.powf(-s) / zeta;
                    let gain = if zeta >= 1.0 { 1e-13 } else { 1e-7 };
                    assert!(err < gain * abel, "f {f} s {s} a {a}: {err:e} vs {abel:e}");
                }
            }
        }
    }

    #[test]
    fn one_order_is_the_abel_bound() {
        // a |1 - z| < s + 1: one order only, the bound g_0/|1 - z| (plus rounding).
        let (f, s, a) = (0.01, 2.0, 5.0);
        let (phi, err) = lerch_phi(f, s, a).unwrap();
        let zeta = 2.0 * (PI * f).sin();
        assert!((err - a.powf(-s) / zeta).abs() < 1e-12 * err);
        let (exact, e) = by_residues(1, 100, s, a);
        assert!((phi - exact).norm() <= err + e);
    }

    #[test]
    fn out_of_range_is_refused() {
        for (f, s, a) in [
            (0.0, 2.0, 1.0),
            (1.0, 2.0, 1.0),
            (0.5, 0.0, 1.0),
            (0.5, 2.0, 0.0),
            (0.5, 2.0, f64::NAN),
            (f64::INFINITY, 2.0, 1.0),
        ] {
            assert!(lerch_phi(f, s, a).is_none(), "{f} {s} {a}");
        }
    }
}
