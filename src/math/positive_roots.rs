//! The positive real roots of a sparse real polynomial `p(t) = sum c_k t^(e_k)` by a scan in
//! `t` whose every step is proven: a cost that grows with the number of terms and the decades
//! covered, not with the degree (a companion matrix of degree `n` costs `O(n^3)`; the crossing
//! polynomials of loops at `q = 200` have degree ~1100 and ten-odd terms).
//!
//! **Why it cannot skip a root.** Every exponent is `>= 0`, so on `[t_1, t_2]` each term moves
//! monotonically and `|p(t) - p(t_1)| <= sum |c_k| (t_2^(e_k) - t_1^(e_k))`. A step is
//! root-free when that bound plus the rounding of both evaluations (`kappa sum mag_k t^(e_k)`)
//! is below `|p(t_1)|`. A step whose ends have opposite signs (beyond rounding) holds exactly one
//! root when the same bound on `p'` keeps `p'` away from 0 on it; it is bisected on an accurate
//! evaluation. Any other step is halved. Below `t_lo` the lowest term outweighs the rest (twice
//! over), above `t_hi` the leading term does, so there are no roots outside the scan.
//!
//! **When it gives up** (`None`: the caller keeps its companion route): a step that shrinks to
//! rounding without being decided (a double root, a tangency, two roots closer than rounding),
//! an end coefficient that is zero within rounding, or the step budget.

use super::grid::{sign_change, threshold, Midpoint, Toward};
use super::wpoly::SparsePoly;

/// Steps before the scan gives up.
const MAX_STEPS: usize = 200_000;

/// The positive roots of `p`, in ascending order, each bisected on the sign of `value` (an
/// accurate evaluation of the same function, or of one with the same sign changes), or `None`
/// when the scan cannot prove its steps (see the module documentation).
///
/// ```
/// use foadrc::math::positive_roots::positive_roots;
/// use foadrc::SparsePoly;
/// // (t - 1)(t - 2)(t^300 + 1): roots 1 and 2 only, degree 302.
/// let p = SparsePoly::new([(302, 1.0), (301, -3.0), (300, 2.0), (2, 1.0), (1, -3.0), (0, 2.0)]);
/// let roots = positive_roots(&p, |t| p.eval(t.into()).re).unwrap();
/// assert_eq!(roots.len(), 2);
/// assert!((roots[0] - 1.0).abs() < 1e-12 && (roots[1] - 2.0).abs() < 1e-12);
/// ```
pub fn positive_roots(p: &SparsePoly, value: impl Fn(f64) -> f64) -> Option<Vec<f64>> {
    let exps = p.exponents();
    let coefs = p.coefficients();
    let mags = p.magnitudes();
    let n = exps.len();
    if n < 2 {
        // A single term (or none) has no positive root.
        return Some(vec![]);
    }
    let kappa = p.rounding_factor();
    let doubtful = |i: usize| coefs[i].abs() <= 4.0 * kappa * mags[i];
    if doubtful(0) || doubtful(n - 1) {
        return None;
    }
    // |c_end| > 2 sum_(k != end) |c_k| t^(e_k - e_end): the end term outweighs the rest twice
    // over. Divided by the end term's power (no overflow: the other powers are below it beyond
    // t = 1, above it below), each side is monotone in t.
    let dominates = |end: usize, t: f64| -> bool {
        let rest: f64 = (0..n)
            .filter(|&i| i != end)
            .map(|i| coefs[i].abs() * t.powi(exps[i] as i32 - exps[end] as i32))
            .sum();
        coefs[end].abs() > 2.0 * rest
    };
    let degree = exps[n - 1].max(1) as f64;
    let rel = 0.25 / degree;
    let t_lo = threshold(1.0, Toward::Zero, 1e-300, rel, |t| dominates(0, t))?;
    let t_hi = threshold(t_lo.max(1.0), Toward::Infinity, 1e300, rel, |t| {
        dominates(n - 1, t)
    })?;
    // p(t), its rounding bound, p'(t) and its rounding bound.
    let eval = |t: f64| -> (f64, f64, f64, f64) {
        let (mut v, mut m, mut d, mut dm) = (0.0, 0.0, 0.0, 0.0);
        for i in 0..n {
            let e = exps[i] as i32;
            let pw = t.powi(e);
            v += coefs[i] * pw;
            m += mags[i] * pw;
            if e > 0 {
                let dp = e as f64 * t.powi(e - 1);
                d += coefs[i] * dp;
                dm += mags[i] * dp;
            }
        }
        (v, kappa * m, d, kappa * dm)
    };
    // Second-order bounds on [t1, t2] (no differences of powers, which cancel for short
    // steps): |p(t) - p(t1) - p'(t1)(t - t1)| <= sum |c_k| e(e - 1) t2^(e - 2) dt^2 / 2 and
    // |p'(t) - p'(t1)| <= sum |c_k| e(e - 1) t2^(e - 2) dt (Taylor and the mean value theorem:
    // t^e is convex with an increasing second derivative for e >= 2, linear for e <= 1).
    let curvature = |t2: f64| -> f64 {
        (0..n)
            .filter(|&i| exps[i] >= 2)
            .map(|i| {
                let e = exps[i] as f64;
                coefs[i].abs() * e * (e - 1.0) * t2.powi(exps[i] as i32 - 2)
            })
            .sum::<f64>()
            * (1.0 + 1e-12)
    };
    let mut roots = Vec::new();
    let mut t = t_lo;
    let (mut v, mut err, mut d, mut derr) = eval(t);
    let mut h: f64 = 1.0 / degree;
    let mut steps = 0usize;
    while t < t_hi {
        steps += 1;
        if steps > MAX_STEPS || v.abs() <= err {
            return None;
        }
        let t2 = (t * (1.0 + h)).min(t_hi);
        let dt = t2 - t;
        let (v2, err2, d2, derr2) = eval(t2);
        let bend = curvature(t2) * dt;
        // p stays within [linear part +- remainder]; the linear part is monotone on the step.
        let end = v + d * dt;
        let slack = 0.5 * bend * dt + err + derr * dt + err2;
        let free = end.signum() == v.signum() && v.abs().min(end.abs()) > slack;
        let one = v2.abs() > err2 && v2.signum() != v.signum() && bend + derr < d.abs();
        if free || one {
            if one {
                roots.push(bracketed(&value, t, t2));
            }
            (t, v, err, d, derr) = (t2, v2, err2, d2, derr2);
            h = (h * 2.0).min(1.0);
        } else {
            h *= 0.5;
            if h < 1e-15 {
                return None;
            }
        }
    }
    Some(roots)
}

/// The root of `value` in `[lo, hi]` (one root of the polynomial is proven there): bisected when
/// `value` changes sign on the bracket, else (its sign disagrees with the polynomial's within
/// rounding) the bracket's geometric centre.
fn bracketed(value: &impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let (a, b) = (value(lo), value(hi));
    if a.is_finite() && b.is_finite() && a.signum() != b.signum() {
        sign_change(value, lo, hi, Midpoint::Geometric)
    } else {
        (lo * hi).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A product of `(t - r_i)` times `(t^m + 1)`, expanded.
    fn with_roots(roots: &[f64], m: u32) -> SparsePoly {
        let mut c = vec![1.0];
        for &r in roots {
            let mut next = vec![0.0; c.len() + 1];
            for (k, &a) in c.iter().enumerate() {
                next[k + 1] += a;
                next[k] -= r * a;
            }
            c = next;
        }
        let low = c.iter().enumerate().map(|(k, &a)| (k as u32, a));
        let high = c.iter().enumerate().map(|(k, &a)| (k as u32 + m, a));
        SparsePoly::new(low.chain(high))
    }

    #[test]
    fn every_positive_root_and_no_other_at_any_degree() {
        // At high degree the scan's end (where the leading term dominates) must stay below
        // the overflow of t^n: roots below 1 (the loops' polynomials are scaled to t ~ 1).
        for (m, wanted, negative) in [
            (10, [0.3, 0.9, 1.1, 7.0], -2.0),
            (100, [0.3, 0.9, 1.1, 3.0], -2.0),
            (1000, [0.01, 0.02, 0.03, 0.05], -0.04),
            (3000, [0.01, 0.02, 0.03, 0.05], -0.04),
        ] {
            let p = with_roots(&[wanted[0], wanted[1], wanted[2], wanted[3], negative], m);
            let roots = positive_roots(&p, |t| p.eval(t.into()).re)
                .unwrap_or_else(|| panic!("m = {m}: gave up"));
            assert_eq!(roots.len(), 4, "m = {m}: {roots:?}");
            for (r, want) in roots.iter().zip(wanted) {
                assert!((r - want).abs() < 1e-12 * want, "m = {m}: {r} vs {want}");
            }
        }
        // Past the range of doubles the scan gives up rather than guess.
        let p = with_roots(&[0.5, 7.0], 3000);
        assert_eq!(positive_roots(&p, |t| p.eval(t.into()).re), None);
    }

    #[test]
    fn no_positive_root_gives_none_found_and_a_double_root_gives_up() {
        let p = SparsePoly::new([(0, 1.0), (50, 2.0), (400, 1.0)]);
        assert_eq!(positive_roots(&p, |t| p.eval(t.into()).re), Some(vec![]));
        let double = with_roots(&[2.0, 2.0], 0);
        assert_eq!(positive_roots(&double, |t| double.eval(t.into()).re), None);
    }
}
