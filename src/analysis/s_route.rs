//! The route in `s`: a verdict whose cost does not grow with `q`.
//!
//! The w-route ([`super::stability`]) computes every root of the polynomial in `w = s^(1/q)`:
//! exact and fast for small `q`, but a companion matrix of order `~3q` (seconds at `q = 200`,
//! refused beyond [`MAX_DEGREE`](crate::model::charpoly::MAX_DEGREE)). Identified exponents come at hundredths (`q = 100-1000`).
//! This route computes no roots. It counts them, by the argument principle along the boundary
//! rays of a sector `|arg w| < phi`, with certified steps ([`super::delay`]'s count: a step is
//! accepted only when a bound on the polynomial's change plus both evaluations' rounding is below
//! its modulus, so the polynomial never crosses 0 on the step). At `phi = pi/(2q)` the rays are
//! the imaginary `s` axis on the principal sheet, `s = +-i t^q`: the count is the number of
//! right-half-plane poles, and the loop is stable when it is 0 (Matignon's test on every root at
//! once). The number of steps depends on the ratio of degree to `q` and on how close the roots
//! come to the rays, not on `q`: the ray in `w` covers `omega in [omega_lo, omega_hi]` with
//! `ln(omega_hi / omega_lo) / q` in `ln t`, and the accepted relative step is `~ 1 / degree`.
//!
//! **Margin.** The w-route's margin is `min |arg w| - pi/(2q)` over the nonzero roots. The count
//! `N(phi)` of roots with `|arg w| < phi` is a non-decreasing step function whose first jump
//! beyond (for a stable loop) or below (unstable) `pi/(2q)` is exactly that smallest angle, so
//! bisection on certified counts locates the margin to [`MARGIN_TOLERANCE`] radians in `s`
//! (`margin_s = q margin`), without roots. A count that cannot be decided at some `phi` (a root
//! on that ray within rounding) puts a root at that angle: the bracket is closed there.
//!
//! **Honesty.** A root at `s = 0` (`w = 0`), an end coefficient zero within rounding (a degree
//! drop), or a count undecided on the imaginary axis (a root on it within rounding) make the
//! verdict `marginal` with the reason, as on the w-route. Poles are not computed on this route:
//! `poles_s` and the dominant pole are empty (the notes say so).
//!
//! **Choice.** [`chosen`] takes this route when the loop's roots in `w` are refused
//! ([`CharPoly::w_route_refused`]: `q > q_max` or degree beyond [`MAX_DEGREE`](crate::model::charpoly::MAX_DEGREE)) or the nominal
//! degree exceeds [`AUTO_DEGREE`], and when [`Method::ArgumentPrinciple`] is asked for.

use super::verdict::Verdict;
use crate::error::{Error, Result};
use crate::math::ray_count::count_on_ray_probed;
use crate::math::roots::scale_polynomial;
use crate::math::roots::{apply_scaling, ldexp, scaling_of, Method};
use crate::math::wpoly::SparsePoly;
use crate::model::CharPoly;
use num_complex::Complex64;
use std::f64::consts::PI;

type C = Complex64;

/// Above this nominal degree in `w` the route in `s` is taken by default. Measured in
/// `benches/route.rs` (2-core machine, verdict with margin and poles): the route in `s` costs
/// 114-150 us at every q from 10 to 1000; the sparse root finder 22 us at degree 27 (q = 10),
/// 116 us at degree 137 (q = 50), 292 us at degree 273 (q = 100); the companion matrix 0.33 ms,
/// 19 ms, 111 ms. The two fast ones cross near degree 130.
pub const AUTO_DEGREE: u32 = 120;

/// The margin is located to this many radians in `s` (`margin_s`), i.e. `MARGIN_TOLERANCE / q`
/// in `w`.
pub const MARGIN_TOLERANCE: f64 = 1e-6;

/// The name of this route, as printed.
pub const S_ROUTE: &str =
    "route in s: certified argument-principle counts along the imaginary axis (no roots computed)";

/// Does `method` on `cp` take the route in `s`? Always for [`Method::ArgumentPrinciple`], and
/// for any method when the roots in `w` are refused or the degree exceeds [`AUTO_DEGREE`].
pub fn chosen(cp: &CharPoly, method: Method) -> bool {
    method == Method::ArgumentPrinciple
        || cp.w_route_refused.is_some()
        || cp.nominal_degree() > AUTO_DEGREE
}

/// The method the automatic rule picks for `cp` when the user names none: the route in `s`
/// ([`Method::ArgumentPrinciple`]) where [`chosen`], otherwise `preferred`.
pub fn auto_method(cp: &CharPoly, preferred: Method) -> Method {
    if chosen(cp, preferred) {
        Method::ArgumentPrinciple
    } else {
        preferred
    }
}

/// What the route in `s` finds for one polynomial.
#[derive(Debug, Clone, PartialEq)]
pub struct SectorAnalysis {
    /// The verdict.
    pub verdict: Verdict,
    /// Right-half-plane poles on the principal sheet (`None` when undecided).
    pub count: Option<u32>,
    /// `min |arg w| - pi/(2q)` over the nonzero roots, to `MARGIN_TOLERANCE / q` (radians).
    pub margin: Option<f64>,
    /// Roots at `w = 0`.
    pub zero_roots: u32,
    /// Every pole on the principal sheet (`s = w^q`, `|arg w| < pi/q`) with `Im s >= 0`, when
    /// Newton found as many as the count on the sheet's edge proves there are (empty
    /// otherwise, and when the sheet holds none).
    pub poles: Vec<Complex64>,
    /// Steps along the rays, all counts together.
    pub steps: usize,
    /// Why the verdict is what it is, when not plainly stable.
    pub notes: Vec<String>,
}

impl SectorAnalysis {
    /// The rightmost pole on the principal sheet (`None` when the poles were not all found).
    pub fn dominant_pole(&self) -> Option<Complex64> {
        self.poles
            .iter()
            .copied()
            .max_by(|a, b| a.re.total_cmp(&b.re))
    }
}

/// Count and margin of the polynomial `poly` in `w = s^(1/q)`, see the module documentation.
///
/// ```
/// use foadrc::analysis::s_route::sector_analysis;
/// use foadrc::analysis::stability::Verdict;
/// use foadrc::SparsePoly;
/// // w^2 - 2 w cos(0.1) + 1, q = 10: roots at angle +-0.1 inside the sector pi/20.
/// let p = SparsePoly::new([(0, 1.0), (1, -2.0 * 0.1f64.cos()), (2, 1.0)]);
/// let a = sector_analysis(&p, 10).unwrap();
/// assert_eq!((a.verdict, a.count), (Verdict::Unstable, Some(2)));
/// assert!((a.margin.unwrap() - (0.1 - std::f64::consts::PI / 20.0)).abs() < 1e-7);
/// ```
pub fn sector_analysis(poly: &SparsePoly, q: u32) -> Result<SectorAnalysis> {
    if q == 0 {
        return Err(Error::invalid("q", q, "a positive integer"));
    }
    if poly.is_empty() {
        return Err(Error::Numerical(
            "the characteristic polynomial vanishes identically at these parameters".into(),
        ));
    }
    if poly.coefficients().iter().any(|c| !c.is_finite()) {
        return Err(Error::Numerical(
            "a coefficient of the characteristic polynomial is not finite (parameters too large?)"
                .into(),
        ));
    }
    let zero_roots = poly.low_degree();
    let mut notes = Vec::new();
    let reduced = SparsePoly::with_magnitudes(
        poly.terms()
            .zip(poly.magnitudes())
            .map(|((e, c), &m)| (e - zero_roots, c, m)),
    );
    if reduced.degree() == 0 {
        return Ok(SectorAnalysis {
            verdict: if zero_roots > 0 {
                Verdict::Marginal
            } else {
                Verdict::Stable
            },
            count: Some(0),
            margin: None,
            zero_roots,
            poles: vec![],
            steps: 0,
            notes,
        });
    }
    let (log2c, norm) = scaling_of(&reduced);
    let mut scaled = SparsePoly::default();
    apply_scaling(&reduced, log2c, norm, &mut scaled);
    let mut sector = Sector {
        poly: &scaled,
        none: SparsePoly::default(),
        q,
        steps: 0,
    };
    let theta = PI / (2.0 * q as f64);
    let (axis, mut starts) = sector.count_probed(theta);
    let (mut verdict, mut count_axis, mut margin, mut poles) =
        (Verdict::Marginal, None, None, vec![]);
    match axis {
        Ok(n) => {
            let sheet = (PI / q as f64).min(PI * (1.0 - 1e-9));
            let (on_sheet, more) = sector.count_probed(sheet);
            starts.extend(more);
            let found = on_sheet
                .clone()
                .ok()
                .filter(|&m| m > 0)
                .and_then(|m| sheet_poles(&scaled, q, &starts, m));
            notes.push(match (&found, on_sheet) {
                (Some(_), Ok(m)) => format!("the {m} poles on the principal sheet by Newton in s, all of them (as many as the certified count on the sheet's edge); the margin from them"),
                (None, Ok(0)) => format!("no pole on the principal sheet; the margin by bisection on sector counts to {MARGIN_TOLERANCE:e} rad in s"),
                _ => format!("poles not all found; the margin by bisection on sector counts to {MARGIN_TOLERANCE:e} rad in s"),
            });
            margin = match &found {
                Some(roots) => roots
                    .iter()
                    .map(|r| r.abs_arg)
                    .min_by(f64::total_cmp)
                    .map(|a| a - theta),
                None => bisect_margin(&mut sector, theta, n, sheet),
            };
            let c_q = ldexp(1.0, log2c).powi(q as i32);
            poles = found
                .unwrap_or_default()
                .iter()
                .map(|r| r.s * c_q)
                .filter(|s| s.is_finite())
                .collect();
            if n > 0 {
                notes.push(format!(
                    "{n} roots in the right half-plane (principal sheet), by the argument principle"
                ));
            }
            verdict = if n > 0 {
                Verdict::Unstable
            } else {
                Verdict::Stable
            };
            count_axis = Some(n);
        }
        Err(reason) => notes.push(format!("undecided on the imaginary axis: {reason}")),
    }
    let steps = sector.steps;
    if zero_roots > 0 {
        notes.push(format!(
            "{zero_roots} roots at w = 0 (a pole at s = 0): not BIBO stable"
        ));
        if verdict == Verdict::Stable {
            verdict = Verdict::Marginal;
        }
    }
    if end_coefficients_doubtful(poly) && verdict == Verdict::Stable {
        verdict = Verdict::Marginal;
        notes.push(
            "an end coefficient is zero within rounding (a degree drop or a root at s = 0 is not excluded)"
                .into(),
        );
    }
    Ok(SectorAnalysis {
        verdict,
        count: count_axis,
        margin,
        zero_roots,
        poles,
        steps,
        notes,
    })
}

/// Counts in sectors of one scaled polynomial (nonzero constant term), with the steps summed.
struct Sector<'a> {
    poly: &'a SparsePoly,
    none: SparsePoly,
    q: u32,
    steps: usize,
}

impl Sector<'_> {
    /// The count, and the points `t` where the ray `t e^{i phi}` passes nearest a root: the local
    /// minima of `|f| / rounding bound` over the accepted steps, best first (at most
    /// [`NEWTON_STARTS`]).
    fn count_probed(&mut self, phi: f64) -> (std::result::Result<u32, String>, Vec<f64>) {
        // (t, ratio) of the last two points, and the local minima found.
        let mut last: [(f64, f64); 2] = [(0.0, f64::INFINITY); 2];
        let mut minima: Vec<(f64, f64)> = Vec::new();
        let out = count_on_ray_probed(self.poly, &self.none, self.q, 0.0, phi, &mut |t, r| {
            if last[1].1 < last[0].1 && last[1].1 <= r {
                minima.push(last[1]);
            }
            last = [last[1], (t, r)];
        });
        if last[1].1 < last[0].1 {
            minima.push(last[1]);
        }
        minima.sort_by(|a, b| a.1.total_cmp(&b.1));
        let nearest = minima.iter().take(NEWTON_STARTS).map(|m| m.0).collect();
        let out = match out {
            Ok((n, s)) => {
                self.steps += s;
                Ok(n)
            }
            Err((reason, s)) => {
                self.steps += s;
                Err(reason)
            }
        };
        (out, nearest)
    }

    /// Is there a root with `|arg w| < phi`? (an undecided count puts one on the ray: yes).
    fn any_below(&mut self, phi: f64) -> bool {
        !matches!(self.count_probed(phi).0, Ok(0))
    }
}

/// The smallest `|arg w|` of a root, minus `theta`, by bisection on the counts to
/// [`MARGIN_TOLERANCE`]: beyond `theta` when none is inside (`inside = 0`; within the sheet
/// `|arg w| < sheet` if it holds a root, else beyond it), below it otherwise. An undecided
/// count puts a root on its ray, so it closes the bracket there. `None` when no root lies in
/// `|arg w| < pi`.
fn bisect_margin(sector: &mut Sector, theta: f64, inside: u32, sheet: f64) -> Option<f64> {
    let tolerance = MARGIN_TOLERANCE / sector.q as f64;
    let top = PI * (1.0 - 1e-9);
    let (mut lo, mut hi) = if inside > 0 {
        (0.0, theta)
    } else if sector.any_below(sheet) {
        (theta, sheet)
    } else if sector.any_below(top) {
        (sheet, top)
    } else {
        return None;
    };
    while hi - lo > tolerance {
        let mid = 0.5 * (lo + hi);
        if sector.any_below(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(0.5 * (lo + hi) - theta)
}

/// A pole on the principal sheet found by Newton, in the scaled variable.
#[derive(Debug, Clone, Copy)]
struct SheetPole {
    /// `s = v^q` (scaled), `Im s >= 0`.
    s: C,
    /// `|arg v|`.
    abs_arg: f64,
    /// The root `v` and the radius of the disc proven to hold it.
    v: C,
    radius: f64,
}

/// Every pole on the principal sheet, when Newton from the starts (`t` of the nearest passes
/// of the counted rays, at several angles in `s`) finds disjoint inclusion discs whose number,
/// conjugates included, is the certified count `on_sheet`: then each disc holds exactly one
/// root and there are no others. `None` otherwise.
fn sheet_poles(p: &SparsePoly, q: u32, starts: &[f64], on_sheet: u32) -> Option<Vec<SheetPole>> {
    let sheet = PI / q as f64;
    let mut found: Vec<SheetPole> = Vec::new();
    // The nearest passes first, then a grid of moduli: the scaling puts the roots' geometric
    // mean modulus near 1, so |s| in 1e-3 ... 1e3 (scaled) holds the poles of a loop whose
    // time scales span six decades.
    let grid = (-6..=6).map(|k| 10f64.powf(0.5 * k as f64 / q as f64));
    for t in starts.iter().copied().chain(grid) {
        for k in 0..=START_ANGLES {
            let angle = k as f64 * PI / START_ANGLES as f64;
            let Some(pole) = newton_root(p, t, q, angle.min(PI * (1.0 - 1e-6))) else {
                continue;
            };
            if pole.abs_arg + (pole.radius / pole.v.norm()).asin() >= sheet {
                continue;
            }
            if found
                .iter()
                .all(|f| (f.v - pole.v).norm() > f.radius + pole.radius)
            {
                found.push(pole);
            }
        }
        let weight: u32 = found
            .iter()
            .map(|f| if f.v.im.abs() <= f.radius { 1 } else { 2 })
            .sum();
        if weight == on_sheet {
            return Some(found);
        }
    }
    None
}

/// Nearest passes kept per counted ray.
const NEWTON_STARTS: usize = 4;

/// Newton starts per nearest pass: angles `k pi / START_ANGLES` in `s`.
const START_ANGLES: u32 = 6;

/// Newton on `p` in `u = ln s = q ln w` from `s = t^q e^{i angle}`: in `s` the roots lie apart
/// (the exponents of `s` are a few), where in `w` a degree `~3q` packs them `~2 pi / 3q` apart
/// and Newton would jump between them. The root comes with the radius of a disc proven to hold
/// a root of `p` (`n (|p(v)| + rounding) / |p'(v)|`); `None` when Newton does not settle on the
/// principal sheet's upper half.
fn newton_root(p: &SparsePoly, t: f64, q: u32, angle: f64) -> Option<SheetPole> {
    let qf = q as f64;
    let mut u = C::new(qf * t.ln(), angle);
    for _ in 0..60 {
        let v = (u / qf).exp();
        let ev = p.evaluate(v);
        let slope = v * ev.derivative;
        if slope.norm() == 0.0 || !ev.value.is_finite() {
            return None;
        }
        let step = qf * ev.value / slope;
        u -= step;
        if !u.is_finite() || u.im.abs() >= PI {
            return None;
        }
        if step.norm() <= 1e-13 * u.norm().max(1.0) {
            let u = C::new(u.re, u.im.abs());
            let v = (u / qf).exp();
            let ev = p.evaluate(v);
            let n = p.degree() as f64;
            let radius =
                n * (ev.value.norm() + p.rounding_factor() * ev.abs_sum) / ev.derivative.norm();
            return (radius.is_finite() && radius < 0.5 * v.norm()).then(|| SheetPole {
                s: u.exp(),
                abs_arg: v.arg().abs(),
                v,
                radius,
            });
        }
    }
    None
}

/// Refuse the w-route on `cp` when its roots are not computed, naming why.
pub fn require_w_route(cp: &CharPoly) -> Result<()> {
    match &cp.w_route_refused {
        Some(reason) => Err(Error::Usage(format!(
            "--method companion/sparse: {reason}; this loop takes --method argument (or no --method)"
        ))),
        None => Ok(()),
    }
}

/// Is an end coefficient (constant or leading) zero within its rounding error?
pub(crate) fn end_coefficients_doubtful(p: &SparsePoly) -> bool {
    let coefs = p.coefficients();
    let mags = p.magnitudes();
    if coefs.is_empty() {
        return true;
    }
    let tol = 8.0 * f64::EPSILON * (p.len() as f64 + 4.0);
    let last = coefs.len() - 1;
    coefs[0].abs() <= tol * mags[0] || coefs[last].abs() <= tol * mags[last]
}

/// Count the roots of `p` (nonzero constant term) with `|arg x| < phi` by the argument principle.
///
/// Along the ray `x = t e^{i phi}` the step from `t1` to `t2` is accepted only when
/// `sum |a_k| (t2^k - t1^k)` plus rounding is below `|P(t1)|`, which keeps `P` in a disc that
/// excludes 0 (so the argument change is the principal one). Ends are closed analytically where
/// one term dominates all others. Returns `None` when a root lies on the ray within rounding,
/// or the count is not an integer (which would be a bug) or the step budget runs out.
pub(crate) fn winding_count(p: &SparsePoly, phi: f64) -> Option<u32> {
    if p.low_degree() != 0 || !(phi > 0.0 && phi < PI) {
        return None;
    }
    let (_, sp) = scale_polynomial(p);
    let n = sp.degree();
    if n == 0 {
        return Some(0);
    }
    let coefs = sp.coefficients().to_vec();
    let exps = sp.exponents().to_vec();
    let kappa = sp.rounding_factor();
    let dir = C::from_polar(1.0, phi);
    let eval = |t: f64| -> (C, f64) {
        let ev = sp.evaluate(dir * t);
        (ev.value, kappa * ev.abs_sum)
    };
    // |sum_{k} a_k t^k| bounds for the ends.
    let sum_abs = |t: f64, skip: usize| -> f64 {
        exps.iter()
            .zip(&coefs)
            .enumerate()
            .filter(|(i, _)| *i != skip)
            .map(|(_, (&e, c))| c.abs() * t.powi(e as i32))
            .sum()
    };
    let last = exps.len() - 1;
    let mut t_lo: f64 = 1.0;
    while coefs[0].abs() <= 2.0 * sum_abs(t_lo, 0) {
        t_lo *= 0.5;
        if t_lo < 1e-300 {
            return None;
        }
    }
    let mut t_hi: f64 = 1.0;
    while coefs[last].abs() * t_hi.powi(n as i32) <= 2.0 * sum_abs(t_hi, last) {
        t_hi *= 2.0;
        if t_hi > 1e300 {
            return None;
        }
    }
    let (p_lo, _) = eval(t_lo);
    // From 0 to t_lo: P stays within |a_0|/2 of a_0.
    let mut total = (p_lo / coefs[0]).arg();
    let lipschitz = |t1: f64, t2: f64| -> f64 {
        exps.iter()
            .zip(&coefs)
            .map(|(&e, c)| c.abs() * (t2.powi(e as i32) - t1.powi(e as i32)))
            .sum()
    };
    let mut t = t_lo;
    let (mut pt, mut et) = (p_lo, 0.0);
    let mut h: f64 = 0.05;
    let mut steps = 0usize;
    while t < t_hi {
        steps += 1;
        if steps > 2_000_000 {
            return None;
        }
        if pt.norm() <= et {
            return None; // a root on the ray, within rounding
        }
        let t2 = (t * (1.0 + h)).min(t_hi);
        let (p2, e2) = eval(t2);
        if lipschitz(t, t2) + et + e2 < pt.norm() {
            total += (p2 / pt).arg();
            t = t2;
            pt = p2;
            et = e2;
            h = (h * 2.0).min(1.0);
        } else {
            h *= 0.5;
            if h < 1e-14 {
                return None;
            }
        }
    }
    // From t_hi to infinity: P stays within half of its leading term, whose argument is fixed.
    let lead = C::from_polar(1.0, n as f64 * phi) * coefs[last];
    total += (lead / pt).arg();
    let count = (n as f64 * phi - total) / PI;
    let rounded = count.round();
    if (count - rounded).abs() > 1e-6 || rounded < 0.0 {
        return None;
    }
    Some(rounded as u32)
}
