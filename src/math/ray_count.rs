//! The argument principle along the boundary rays of a sector `|arg w| < phi`, with certified
//! steps, for `f(w) = a(w) + e^{-tau w^q} b(w)` (real coefficients; `tau > 0` only on the
//! imaginary `s` axis, `phi = pi/(2q)`, where `|e^{-tau s}| = 1`).
//!
//! **Count.** `f` has real coefficients, so the count is `N = (n phi - Delta_up) / pi` with
//! `Delta_up` the change of `arg f` along the upper ray `w = t e^{i phi}` and `n = deg a`: on a
//! large arc in the sector `|e^{-tau s}| <= 1` and `a`'s leading term dominates when
//! `deg b < deg a`. A step from `t_1` to `t_2` is accepted only when
//! `sum |a_k| (t_2^k - t_1^k) + sum |b_k| (t_2^k - t_1^k) + tau (t_2^q - t_1^q) sum |b_k| t_2^k`
//! plus the rounding of both evaluations is below `|f(t_1)|`: then `f` stays in a disc that
//! excludes 0 on the whole step (`|e^{ia} - e^{ib}| <= |a - b|`), so the principal argument of
//! `f(t_2)/f(t_1)` is the true change. Both ends are closed analytically where one term
//! dominates, found to a factor `1 + 1/(4q)` in `t` ([`crate::math::grid::threshold`]).

use crate::math::grid::{threshold, Toward};
use crate::math::wpoly::SparsePoly;
use num_complex::Complex64;
use std::f64::consts::PI;

type C = Complex64;

/// Largest number of steps along the ray before the count is given up as undecided.
const MAX_STEPS: usize = 5_000_000;

/// `sum |c_k| t^k` over the terms of `p`, skipping exponent `skip`.
pub(crate) fn abs_sum(p: &SparsePoly, t: f64, skip: Option<u32>) -> f64 {
    p.terms()
        .filter(|(e, _)| Some(*e) != skip)
        .map(|(e, c)| c.abs() * t.powi(e as i32))
        .sum()
}

/// `sum |c_k| t^(k - n)` over the terms of `p` below `t^n` (no overflow where `t^n` would).
fn abs_sum_below(p: &SparsePoly, t: f64, n: u32) -> f64 {
    p.terms()
        .filter(|(e, _)| *e < n)
        .map(|(e, c)| c.abs() * t.powi(e as i32 - n as i32))
        .sum()
}

/// `sum |c_k| (t2^k - t1^k)`.
fn abs_increment(p: &SparsePoly, t1: f64, t2: f64) -> f64 {
    p.terms()
        .map(|(e, c)| c.abs() * (t2.powi(e as i32) - t1.powi(e as i32)))
        .sum()
}

/// The number of roots of the scaled quasi-polynomial `a(w) + e^{-tau w^q} b(w)` with
/// `|arg w| < phi`, and the steps taken, or why it could not be decided. `phi` is the sector of
/// the imaginary `s` axis, `pi/(2q)`, unless `tau = 0` (then any sector `0 < phi < pi`: the
/// route in `s` measures its margin by other sectors, [`super::s_route`]).
pub(crate) fn count_on_ray(
    a: &SparsePoly,
    b: &SparsePoly,
    q: u32,
    tau: f64,
    phi: f64,
) -> std::result::Result<(u32, usize), (String, usize)> {
    count_on_ray_probed(a, b, q, tau, phi, &mut |_, _| {})
}

/// [`count_on_ray`], calling `probe(t, |f(t)| / rounding bound)` at every accepted point: where
/// that ratio is smallest the ray passes nearest a root.
pub(crate) fn count_on_ray_probed(
    a: &SparsePoly,
    b: &SparsePoly,
    q: u32,
    tau: f64,
    phi: f64,
    probe: &mut dyn FnMut(f64, f64),
) -> std::result::Result<(u32, usize), (String, usize)> {
    debug_assert!(tau == 0.0 || phi == PI / (2.0 * q as f64));
    debug_assert!(phi > 0.0 && phi < PI);
    let dir = C::from_polar(1.0, phi);
    let n = a.degree();
    let (ka, kb) = (a.rounding_factor(), b.rounding_factor());
    // f(t) on the ray and a bound on its rounding error.
    let f = |t: f64| -> (C, f64) {
        let v = dir * t;
        let ea = a.evaluate(v);
        let eb = b.evaluate(v);
        let rot = C::from_polar(1.0, -tau * t.powi(q as i32));
        let err = ka * ea.abs_sum + (kb + 4.0 * f64::EPSILON) * eb.abs_sum;
        (ea.value + rot * eb.value, err)
    };
    let f0 = a.coefficient(0) + b.coefficient(0);
    // Near 0: |f(t) - f(0)| <= sum_{k>=1} (|a_k| + |b_k|) t^k + |b_0| tau t^q <= |f(0)| / 2.
    let near_zero = |t: f64| {
        abs_sum(a, t, Some(0))
            + abs_sum(b, t, Some(0))
            + b.coefficient(0).abs() * tau * t.powi(q as i32)
    };
    // Both ends to a factor 1 + 1/(4q) in t (e^{1/4} in omega): the conditions are monotone in
    // t, and a factor 2 in t would be 2^q in omega, where the delay's rotation costs steps.
    let rel = 0.25 / q as f64;
    let t_lo = threshold(1.0, Toward::Zero, 1e-300, rel, |t| {
        f0.abs() > 2.0 * near_zero(t)
    })
    .ok_or_else(|| ("the count could not start near s = 0".to_string(), 0))?;
    // Far out: |a_n| t^n > 2 (rest of a + all of b): f within half of a's leading term. Divided
    // by t^n both sides are monotone (every other power is lower).
    let lead = a.coefficient(n);
    let t_hi = threshold(t_lo.max(1.0), Toward::Infinity, 1e300, rel, |t| {
        lead.abs() > 2.0 * (abs_sum_below(a, t, n) + abs_sum_below(b, t, n))
    })
    .ok_or_else(|| ("the leading term never dominates".to_string(), 0))?;
    let (mut ft, mut et) = f(t_lo);
    let mut total = (ft / f0).arg();
    let mut t = t_lo;
    let mut h: f64 = 0.05;
    let mut steps = 0usize;
    while t < t_hi {
        steps += 1;
        if steps > MAX_STEPS {
            return Err((
                format!("undecided after {MAX_STEPS} steps along the imaginary axis (a very long delay for this loop's bandwidth)"),
                steps,
            ));
        }
        if ft.norm() <= et {
            return Err((
                format!(
                    "a root on the imaginary axis within rounding (near omega = {:.6e} in the scaled variable)",
                    t.powi(q as i32)
                ),
                steps,
            ));
        }
        let t2 = (t * (1.0 + h)).min(t_hi);
        let (f2, e2) = f(t2);
        let drift = abs_increment(a, t, t2)
            + abs_increment(b, t, t2)
            + tau * (t2.powi(q as i32) - t.powi(q as i32)) * abs_sum(b, t2, None);
        if drift + et + e2 < ft.norm() {
            total += (f2 / ft).arg();
            t = t2;
            ft = f2;
            et = e2;
            probe(t, ft.norm() / et);
            h = (h * 2.0).min(1.0);
        } else {
            h *= 0.5;
            if h < 1e-15 {
                return Err((
                    "a root on the imaginary axis within rounding (step size underflow)".into(),
                    steps,
                ));
            }
        }
    }
    let end = C::from_polar(1.0, n as f64 * phi) * lead;
    total += (end / ft).arg();
    let count = (n as f64 * phi - total) / PI;
    let rounded = count.round();
    if (count - rounded).abs() > 1e-6 || rounded < 0.0 {
        return Err((format!("non-integer winding count {count} (a bug)"), steps));
    }
    Ok((rounded as u32, steps))
}
