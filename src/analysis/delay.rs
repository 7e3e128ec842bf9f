//! Loops with an input delay: the quasi-polynomial `f(w) = P_0(w) + e^{-tau s} P_1(w)`,
//! `s = w^q`, has infinitely many roots and no companion matrix. Its right-half-plane roots on the
//! principal sheet (`|arg w| < pi/(2q)`) are counted by the argument principle, and the smallest
//! delay at which a delay-free-stable loop turns unstable comes from the crossing frequencies.
//!
//! **Count.** The sector's boundary rays `w = t e^{+-i phi}`, `phi = pi/(2q)`, are the imaginary
//! `s` axis (`s = +-i t^q`); `f` has real coefficients, so the count is
//! `N = (n phi - Delta_up) / pi` with `Delta_up` the change of `arg f` along the upper ray and
//! `n = deg P_0`: on a large arc in the sector `|e^{-tau s}| <= 1` and `P_0`'s leading term
//! dominates when `deg P_1 < deg P_0` (a retarded quasi-polynomial, as for every strictly proper
//! plant). A step from `t_1` to `t_2` is accepted only when
//! `sum |a_k| (t_2^k - t_1^k) + sum |b_k| (t_2^k - t_1^k) + tau (t_2^q - t_1^q) sum |b_k| t_2^k`
//! plus the rounding of both evaluations is below `|f(t_1)|`: then `f` stays in a disc that
//! excludes 0 on the whole step (`|e^{ia} - e^{ib}| <= |a - b|`), so the principal argument of
//! `f(t_2)/f(t_1)` is the true change. Both ends are closed analytically where one term dominates.
//!
//! **Critical delay.** A root reaches the imaginary axis at `s = i omega` for some delay exactly
//! when `|P_1| = |P_0|` there; on the ray, `|P_0(w)|^2 - |P_1(w)|^2` is a real polynomial in `t`
//! whose positive roots are all the crossing frequencies (`omega = t^q`). At each, the smallest
//! delay that puts a root there solves `e^{-i omega tau} = -P_0/P_1`. For a loop stable without
//! delay, the smallest of them is the critical delay (roots move continuously with `tau` and can
//! only enter the right half-plane through the axis).

use super::stability::{analyze_with, QuickVerdict, Verdict, VerdictSolver};
use crate::error::{Error, Result};
use crate::math::branch::quarter_turn_polar;
use crate::math::grid::{sign_change, Midpoint};
use crate::math::positive_roots::positive_roots;
use crate::math::ray_count::count_on_ray;
use crate::math::roots::{apply_scaling, ldexp, scaling_of, Method, RootFinder};
use crate::math::wpoly::SparsePoly;
use crate::model::{CharPoly, Controller, Params};
use num_complex::Complex64;
use serde::Serialize;
use std::f64::consts::PI;

type C = Complex64;

/// The method that gave a delayed loop's verdict, as printed.
pub const DELAY_METHOD: &str = "argument principle on the imaginary axis (certified steps)";

/// A frequency where `|L(j omega)| = 1` and the smallest delay that puts a root there.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DelayCrossing {
    /// Crossing frequency (rad/s).
    pub omega: f64,
    /// The smallest `tau > 0` with a root at `s = i omega` (seconds).
    pub delay: f64,
}

/// The verdict of a loop with input delay.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DelayVerdict {
    /// Stable, unstable, or marginal (a root on the axis within rounding, or undecided).
    pub verdict: Verdict,
    /// Roots with `Re s > 0` on the principal sheet (`None` when undecided).
    pub unstable_count_winding: Option<u32>,
    /// How the verdict was obtained.
    pub method: &'static str,
    /// Steps taken along the imaginary axis.
    pub steps: usize,
    /// Why the verdict is what it is, when not plainly stable.
    pub notes: Vec<String>,
}

impl DelayVerdict {
    /// Withdraw the count when `reason` says the numbers cannot decide it (a coefficient out
    /// of double precision: [`CharPoly::precision_loss`]).
    pub fn withdraw_if(&mut self, reason: Option<String>) {
        if let Some(reason) = reason {
            self.verdict = Verdict::Marginal;
            self.unstable_count_winding = None;
            self.notes.push(reason);
        }
    }
}

/// Count the roots of `P_0(w) + e^{-tau w^q} P_1(w)` with `|arg w| < pi/(2q)`.
///
/// ```
/// use foadrc::analysis::delay::delay_verdict;
/// use foadrc::analysis::stability::Verdict;
/// use foadrc::SparsePoly;
/// // s + e^{-tau s} (q = 1): stable for tau < pi/2.
/// let (p0, p1) = (SparsePoly::new([(1, 1.0)]), SparsePoly::new([(0, 1.0)]));
/// assert_eq!(delay_verdict(&p0, &p1, 1, 1.5).unwrap().verdict, Verdict::Stable);
/// assert_eq!(delay_verdict(&p0, &p1, 1, 1.6).unwrap().unstable_count_winding, Some(2));
/// ```
pub fn delay_verdict(p0: &SparsePoly, p1: &SparsePoly, q: u32, tau: f64) -> Result<DelayVerdict> {
    if q == 0 {
        return Err(Error::invalid("q", q, "a positive integer"));
    }
    if !(tau.is_finite() && tau >= 0.0) {
        return Err(Error::invalid(
            "delay",
            tau,
            "a finite delay >= 0 (seconds)",
        ));
    }
    if p0.is_empty()
        || p0
            .coefficients()
            .iter()
            .chain(p1.coefficients())
            .any(|c| !c.is_finite())
    {
        return Err(Error::Numerical(
            "the characteristic function has a non-finite or vanishing delay-free part".into(),
        ));
    }
    if !p1.is_empty() && p1.degree() >= p0.degree() {
        return Err(Error::Numerical(format!(
            "the delayed part has degree {} >= the delay-free part's {} in w (a neutral \
             quasi-polynomial: the plant is not strictly proper); the argument-principle count \
             needs a strictly proper plant",
            p1.degree(),
            p0.degree()
        )));
    }
    let marginal = |reason: String, steps| DelayVerdict {
        verdict: Verdict::Marginal,
        unstable_count_winding: None,
        method: DELAY_METHOD,
        steps,
        notes: vec![reason],
    };
    let (f0, f0_mag) = (
        p0.coefficient(0) + p1.coefficient(0),
        magnitude_at(p0, 0) + magnitude_at(p1, 0),
    );
    if f0.abs() <= 16.0 * f64::EPSILON * f0_mag {
        return Ok(marginal(
            "f(0) = 0 within rounding: a pole at s = 0, not BIBO stable".into(),
            0,
        ));
    }
    let (log2c, norm) = scaling_of(p0);
    let (mut a, mut b) = (SparsePoly::default(), SparsePoly::default());
    apply_scaling(p0, log2c, norm, &mut a);
    apply_scaling(p1, log2c, norm, &mut b);
    // s = w^q = c^q v^q: the delay in the scaled variable.
    let tau_v = ldexp(tau, log2c.saturating_mul(q as i32));
    match count_on_ray(&a, &b, q, tau_v, PI / (2.0 * q as f64)) {
        Ok((count, steps)) => Ok(DelayVerdict {
            verdict: if count == 0 {
                Verdict::Stable
            } else {
                Verdict::Unstable
            },
            unstable_count_winding: Some(count),
            method: DELAY_METHOD,
            steps,
            notes: if count > 0 {
                vec![format!(
                    "{count} roots in the right half-plane (principal sheet), by the argument principle"
                )]
            } else {
                vec![]
            },
        }),
        Err((reason, steps)) => Ok(marginal(reason, steps)),
    }
}

fn magnitude_at(p: &SparsePoly, e: u32) -> f64 {
    p.exponents()
        .iter()
        .position(|&x| x == e)
        .map(|i| p.magnitudes()[i])
        .unwrap_or(0.0)
}

/// `|P_0|^2 - |P_1|^2` on the ray `w = t e^{i pi/(2q)}`, a real polynomial in `t`:
/// `|P(t e^{i phi})|^2 = sum_jk c_j c_k cos((j - k) phi) t^(j+k)`.
fn crossing_polynomial(p0: &SparsePoly, p1: &SparsePoly, q: u32) -> Result<SparsePoly> {
    let mut h: std::collections::BTreeMap<u32, (f64, f64)> = Default::default();
    for (sign, p) in [(1.0, p0), (-1.0, p1)] {
        for ((j, cj), mj) in p.terms().zip(p.magnitudes()) {
            for ((k, ck), mk) in p.terms().zip(p.magnitudes()) {
                let e = h.entry(j + k).or_insert((0.0, 0.0));
                e.0 += sign * cj * ck * quarter_turn_polar(j as i64 - k as i64, q).re;
                e.1 += mj * mk;
            }
        }
    }
    let poly = SparsePoly::with_magnitudes(
        h.into_iter()
            .filter(|(_, (c, _))| *c != 0.0)
            .map(|(e, (c, m))| (e, c, m)),
    );
    if poly.is_empty() {
        return Err(Error::Numerical(
            "|P_0| = |P_1| identically on the imaginary axis".into(),
        ));
    }
    Ok(poly)
}

/// `log|P_1| - log|P_0|` on the ray: the accurate function whose sign changes are the crossings.
fn crossing_gap<'a>(p0: &'a SparsePoly, p1: &'a SparsePoly, q: u32) -> impl Fn(f64) -> f64 + 'a {
    let dir = C::from_polar(1.0, PI / (2.0 * q as f64));
    move |t: f64| -> f64 {
        let v = dir * t;
        p1.eval(v).norm().ln() - p0.eval(v).norm().ln()
    }
}

/// Every crossing frequency of `|P_1(i omega)| = |P_0(i omega)|` and its smallest delay, by
/// frequency. `P_0`, `P_1` as in [`delay_verdict`].
pub fn delay_crossings(p0: &SparsePoly, p1: &SparsePoly, q: u32) -> Result<Vec<DelayCrossing>> {
    if p1.is_empty() {
        return Ok(vec![]);
    }
    let phi = PI / (2.0 * q as f64);
    let poly = crossing_polynomial(p0, p1, q)?;
    let gap = crossing_gap(p0, p1, q);
    let dir = C::from_polar(1.0, phi);
    let ts = real_positive_roots(&poly, gap);
    let mut out: Vec<DelayCrossing> = ts
        .into_iter()
        .map(|t| {
            let v = dir * t;
            let omega = t.powi(q as i32);
            let theta = (-p0.eval(v) / p1.eval(v)).arg();
            let mut phase = (-theta).rem_euclid(2.0 * PI);
            if phase == 0.0 {
                phase = 2.0 * PI;
            }
            DelayCrossing {
                omega,
                delay: phase / omega,
            }
        })
        .collect();
    out.sort_by(|a, b| a.omega.total_cmp(&b.omega));
    Ok(out)
}

/// Above this degree (of the exponent-reduced polynomial) the positive roots come from the
/// proven scan of [`positive_roots`] (cost by terms, not degree), with the companion route as
/// its fallback; at or below it from the companion matrix (the paper's loops: unchanged).
pub const SCAN_DEGREE: u32 = 120;

/// The positive real roots of `poly` in `t` (certified companion roots whose discs meet the real
/// axis, `t = 0` removed, or above [`SCAN_DEGREE`] the proven scan), each refined by
/// [`refine_crossing`] on `value` (an accurate evaluation of the same function; tangencies, with
/// no sign change, are dropped), without repeats.
pub(crate) fn real_positive_roots(poly: &SparsePoly, value: impl Fn(f64) -> f64) -> Vec<f64> {
    let scan = poly.reduce().2.degree() > SCAN_DEGREE;
    positive_roots_by(poly, value, scan)
}

/// [`real_positive_roots`] with the route chosen: the proven scan first (`scan`, the companion
/// route its fallback) or the companion matrix alone.
fn positive_roots_by(poly: &SparsePoly, value: impl Fn(f64) -> f64, scan: bool) -> Vec<f64> {
    let (_, g, reduced) = poly.reduce();
    if reduced.degree() == 0 {
        return vec![];
    }
    if scan {
        if let Some(ts) = scanned_roots(poly, &value) {
            return ts;
        }
    }
    let mut finder = RootFinder::new();
    let set = finder.roots(&reduced, Method::Sparse);
    let mut ts: Vec<f64> = Vec::new();
    for (x, &r) in set.roots.iter().zip(&set.radii) {
        if x.re <= 0.0 || x.im.abs() > r.max(1e-9 * x.norm()) {
            continue;
        }
        let t = x.re.powf(1.0 / g as f64);
        if let Some(t) = refine_crossing(&value, t) {
            if ts.iter().all(|&u| (u - t).abs() > 1e-9 * t) {
                ts.push(t);
            }
        }
    }
    ts
}

/// The positive roots of `poly` by the proven scan in `t` (the power of `t` dividing every term
/// removed; no exponent reduction: `x = t^g` changes nothing in the proof), `None` where the
/// scan cannot decide.
fn scanned_roots(poly: &SparsePoly, value: &impl Fn(f64) -> f64) -> Option<Vec<f64>> {
    let low = poly.low_degree();
    let shifted = SparsePoly::with_magnitudes(
        poly.terms()
            .zip(poly.magnitudes())
            .map(|((e, c), &m)| (e - low, c, m)),
    );
    positive_roots(&shifted, value)
}

/// Bisection on the sign of `gap` in a bracket grown around `t`; `None` for a tangency (no sign
/// change nearby: the root of `|P_0|^2 - |P_1|^2` is double and no root crosses there).
pub(crate) fn refine_crossing(gap: &impl Fn(f64) -> f64, t: f64) -> Option<f64> {
    let mut width = 1e-10;
    let (mut lo, mut hi) = (t, t);
    while width < 1e-2 {
        lo = t * (1.0 - width);
        hi = t * (1.0 + width);
        if gap(lo).signum() != gap(hi).signum() {
            break;
        }
        width *= 10.0;
    }
    let (g_lo, g_hi) = (gap(lo), gap(hi));
    if !(g_lo.is_finite() && g_hi.is_finite()) || g_lo.signum() == g_hi.signum() {
        return None;
    }
    Some(sign_change(gap, lo, hi, Midpoint::Arithmetic))
}

/// The smallest delay at which a delay-free-stable loop has a root on the imaginary axis:
/// `None` when `|L(i omega)| < 1` at every frequency (stable for every delay).
pub fn critical_delay(crossings: &[DelayCrossing]) -> Option<DelayCrossing> {
    crossings
        .iter()
        .copied()
        .min_by(|a, b| a.delay.total_cmp(&b.delay))
}

/// The loop without its delay, as the companion roots see it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DelayFree {
    /// Verdict at `tau = 0`.
    pub verdict: Verdict,
    /// Sector margin at `tau = 0` (radians in `w`).
    pub margin: Option<f64>,
    /// The same in the `s` plane, `q * margin`.
    pub margin_s: Option<f64>,
    /// Roots inside the sector at `tau = 0` (eigenvalues, or the count on the route in `s`).
    pub unstable_count_eig: u32,
    /// How the delay-free loop was decided: the root finder, or [`Method::ArgumentPrinciple`]
    /// for the route in `s` (only that one is written in JSON: the others are the default).
    #[serde(skip_serializing_if = "is_root_finder")]
    pub method: Method,
}

fn is_root_finder(m: &Method) -> bool {
    *m != Method::ArgumentPrinciple
}

/// Everything `foadrc stability` reports for a loop with an input delay.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DelayReport {
    /// Controller name.
    pub controller: Controller,
    /// The observer's order as given.
    pub mu: f64,
    /// `s^mu = w^p`.
    pub p: u32,
    /// `w = s^(1/q)`.
    pub q: u32,
    /// `|mu - p/q|` of the observer's order.
    pub mu_error: f64,
    /// The plant expression.
    pub plant: String,
    /// The input delay (s).
    pub delay: f64,
    /// The parameters used.
    pub params: Params,
    /// The verdict at this delay.
    pub verdict: Verdict,
    /// Right-half-plane roots on the principal sheet (`None` when undecided).
    pub unstable_count_winding: Option<u32>,
    /// How the verdict was obtained.
    pub method: &'static str,
    /// Steps of the certified walk along the imaginary axis.
    pub steps: usize,
    /// The delay-free loop.
    pub delay_free: DelayFree,
    /// Every crossing frequency `|L(j omega)| = 1` with the smallest delay that puts a root there.
    pub crossings: Vec<DelayCrossing>,
    /// The smallest delay at which the delay-free-stable loop turns unstable (s); `None` when the
    /// delay-free loop is not stable or no delay destabilises it.
    pub critical_delay: Option<f64>,
    /// The frequency of the root that crosses at the critical delay (rad/s).
    pub critical_omega: Option<f64>,
    /// True when the delay-free loop is stable and `|L(j omega)| < 1` everywhere: stable for
    /// every delay.
    pub delay_independent: bool,
    /// Remarks (counts, disagreements, why a verdict is marginal).
    pub notes: Vec<String>,
}

/// The full delayed-loop analysis of `cp` (a plant with delay) at `params`.
///
/// ```
/// use foadrc::analysis::{delay::analyze_delayed, stability::Verdict};
/// use foadrc::model::Plant;
/// use foadrc::{CharPoly, Controller, Order, Params};
/// let plant = Plant::paper().with_delay(1e-4).unwrap();
/// let cp = CharPoly::with_plant(Controller::Ifadrc, Order::parse("0.8").unwrap(), &plant, 100).unwrap();
/// let rep = analyze_delayed(&cp, &Params::paper()).unwrap();
/// assert_eq!(rep.delay_free.verdict, Verdict::Stable);
/// let tc = rep.critical_delay.unwrap();
/// assert_eq!(rep.verdict == Verdict::Stable, 1e-4 < tc);
/// ```
pub fn analyze_delayed(cp: &CharPoly, params: &Params) -> Result<DelayReport> {
    params.validate()?;
    let (p0, p1) = cp.numeric_parts(params).ok_or_else(|| {
        Error::System("analyze_delayed needs a characteristic function with a delay part".into())
    })?;
    let free = analyze_with(
        cp,
        params,
        super::s_route::auto_method(cp, Method::Companion),
    )?;
    let mut v = delay_verdict(&p0, &p1, cp.q, cp.plant.delay)?;
    v.withdraw_if(cp.precision_loss(params));
    let crossings = delay_crossings(&p0, &p1, cp.q)?;
    let stable_free = free.verdict == Verdict::Stable;
    let critical = critical_delay(&crossings).filter(|_| stable_free);
    let mut notes = v.notes.clone();
    if let Some(c) = critical {
        let expect_stable = cp.plant.delay < c.delay;
        let close = (cp.plant.delay - c.delay).abs() <= 1e-9 * c.delay;
        if !close
            && v.verdict != Verdict::Marginal
            && (v.verdict == Verdict::Stable) != expect_stable
        {
            notes.push(format!(
                "DISAGREEMENT: the critical delay {} s predicts {}, the argument principle says {}",
                c.delay,
                if expect_stable { "stable" } else { "unstable" },
                v.verdict
            ));
        }
    }
    if !stable_free {
        notes.push(format!(
            "the delay-free loop is {}: no critical delay",
            free.verdict
        ));
    }
    let order = cp.order;
    Ok(DelayReport {
        controller: cp.controller,
        mu: order.mu,
        p: cp.mu_power,
        q: cp.q,
        mu_error: order.error,
        plant: cp.plant.text.clone(),
        delay: cp.plant.delay,
        params: *params,
        verdict: v.verdict,
        unstable_count_winding: v.unstable_count_winding,
        method: v.method,
        steps: v.steps,
        delay_free: DelayFree {
            verdict: free.verdict,
            margin: free.margin,
            margin_s: free.margin_s,
            unstable_count_eig: free.unstable_count_eig,
            method: free.method,
        },
        delay_independent: stable_free && crossings.is_empty(),
        critical_delay: critical.map(|c| c.delay),
        critical_omega: critical.map(|c| c.omega),
        crossings,
        notes,
    })
}

/// The delayed verdict lives with the delay analysis (the stability module does not use it).
impl VerdictSolver {
    /// The verdict with input delay `tau` (seconds) by the argument principle; the polynomial
    /// must have been derived for a plant with delay (any value: only the structure counts).
    pub fn verdict_delayed(&mut self, params: &Params, tau: f64) -> Result<QuickVerdict> {
        params.validate()?;
        let cp = &self.charpoly;
        let (p0, p1) = cp.numeric_parts(params).ok_or_else(|| {
            crate::Error::System("the polynomial was derived without a delay part".into())
        })?;
        let mut v = delay_verdict(&p0, &p1, cp.q, tau)?;
        v.withdraw_if(cp.precision_loss(params));
        Ok(QuickVerdict {
            verdict: v.verdict,
            margin: None,
            margin_s: None,
            unstable_count: v.unstable_count_winding.unwrap_or(0),
            zero_roots: 0,
            certified: v.unstable_count_winding.is_some(),
            method: Method::ArgumentPrinciple,
            dominant_pole: None,
            damping: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scan and the companion route find the same crossing frequencies on loops both can
    /// do (q = 10 ... 100, delayed and not, three controllers): same count, same roots to 1e-12.
    #[test]
    fn the_scan_and_the_companion_agree_on_the_crossings() {
        use crate::model::Plant;
        let mut compared = 0;
        for (text, mu) in [
            ("2/(5*s^0.7 + 1)", "0.9"),
            ("2/(5*s^0.72 + 1)", "0.9"),
            ("2/(5*s^0.73 + 1)", "0.8"),
            ("1/(s^1.5 + 3*s^0.5 + 4)", "0.75"),
            ("1/(0.01*s^1.8 + s^0.8 + 10)", "0.85"),
        ] {
            let plant = Plant::parse(text).unwrap().with_delay(0.1).unwrap();
            for c in Controller::ALL {
                let order = crate::math::order::Order::parse(mu).unwrap();
                let cp = CharPoly::with_plant_split(c, order, &plant, u32::MAX).unwrap();
                for (k, omega_o) in [(1.0, 0.5), (20.0, 40.0), (150.0, 400.0)] {
                    let p = Params::with_omega_o(10.0, 1.0, 0.4, k, omega_o);
                    let (p0, p1) = cp.numeric_parts(&p).unwrap();
                    let poly = crossing_polynomial(&p0, &p1, cp.q).unwrap();
                    let gap = crossing_gap(&p0, &p1, cp.q);
                    let companion = positive_roots_by(&poly, &gap, false);
                    let scanned = scanned_roots(&poly, &gap).expect("the scan decides");
                    assert_eq!(companion.len(), scanned.len(), "{c} {text} K = {k}");
                    for (a, b) in companion.iter().zip(&scanned) {
                        assert!((a - b).abs() <= 1e-12 * a, "{c} {text} K = {k}: {a} vs {b}");
                    }
                    compared += companion.len();
                }
            }
        }
        assert!(compared >= 40, "{compared}");
    }

    #[test]
    fn first_order_loop_with_delay() {
        // s + k e^{-tau s}: crossing at omega = k, critical delay pi / (2k).
        let k = 3.0;
        let (p0, p1) = (SparsePoly::new([(1, 1.0)]), SparsePoly::new([(0, k)]));
        let c = delay_crossings(&p0, &p1, 1).unwrap();
        assert_eq!(c.len(), 1);
        assert!((c[0].omega - k).abs() < 1e-12 * k);
        assert!((c[0].delay - PI / (2.0 * k)).abs() < 1e-12);
        let tc = c[0].delay;
        assert_eq!(
            delay_verdict(&p0, &p1, 1, 0.99 * tc).unwrap().verdict,
            Verdict::Stable
        );
        assert_eq!(
            delay_verdict(&p0, &p1, 1, 1.01 * tc).unwrap().verdict,
            Verdict::Unstable
        );
        assert_eq!(
            delay_verdict(&p0, &p1, 1, 0.0)
                .unwrap()
                .unstable_count_winding,
            Some(0)
        );
    }

    #[test]
    fn fractional_loop_in_w() {
        // s^0.5 + 2 e^{-tau s}, q = 2: P0 = w, P1 = 2. |i omega|^0.5 = 2 at omega = 4;
        // arg(-P0/P1) = pi + pi/4 -> tau = (2 pi - 5 pi / 4) / 4 = 3 pi / 16.
        let (p0, p1) = (SparsePoly::new([(1, 1.0)]), SparsePoly::new([(0, 2.0)]));
        let c = delay_crossings(&p0, &p1, 2).unwrap();
        assert!((c[0].omega - 4.0).abs() < 1e-12, "{c:?}");
        assert!((c[0].delay - 3.0 * PI / 16.0).abs() < 1e-12, "{c:?}");
        let tc = c[0].delay;
        assert_eq!(
            delay_verdict(&p0, &p1, 2, 0.99 * tc).unwrap().verdict,
            Verdict::Stable
        );
        assert_eq!(
            delay_verdict(&p0, &p1, 2, 1.01 * tc).unwrap().verdict,
            Verdict::Unstable
        );
    }

    #[test]
    fn neutral_and_bad_input_are_errors() {
        let (p0, p1) = (SparsePoly::new([(1, 1.0)]), SparsePoly::new([(1, 0.5)]));
        assert!(delay_verdict(&p0, &p1, 1, 0.1)
            .unwrap_err()
            .to_string()
            .contains("neutral"));
        let p1 = SparsePoly::new([(0, 1.0)]);
        assert!(delay_verdict(&p0, &p1, 1, -1.0)
            .unwrap_err()
            .to_string()
            .contains("delay"));
        // Root at s = 0.
        let (p0, p1) = (
            SparsePoly::new([(0, 1.0), (1, 1.0)]),
            SparsePoly::new([(0, -1.0)]),
        );
        assert_eq!(
            delay_verdict(&p0, &p1, 1, 0.1).unwrap().verdict,
            Verdict::Marginal
        );
    }
}
