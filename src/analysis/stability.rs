//! Matignon stability of the closed loop from the roots of its characteristic polynomial in `w`.
//!
//! With `mu = p/q` and `w = s^(1/q)`, the loop is BIBO stable iff every root satisfies
//! `|arg w| > pi / (2q)`. The polynomial is first reduced: `P(w) = w^m R(w^g)` (`m` roots at
//! `w = 0`, `g` the exponent gcd), and `R` is solved in `x = w^g`. A root `x` maps to `g` roots
//! `w`; the one closest to the sector is the principal branch, `|arg w| = |arg x| / g`, so the
//! test on `x` is `|arg x| > g pi / (2q)`.
//!
//! **Verdict.** `unstable` if some root's inclusion disc lies inside the sector (each disc holds a
//! root, certified or not); `stable` if the whole root set is certified (disjoint discs), every
//! disc lies outside the sector, `m = 0` and no end coefficient is zero within rounding;
//! `marginal` otherwise, with the reason in `notes`. The margin is `min |arg w| - pi/(2q)` in
//! radians over the nonzero roots.
//!
//! **Cross-check.** The number of roots inside the sector is also counted by the argument
//! principle on its boundary (`winding_count`); the rays `arg w = +-pi/(2q)` are the imaginary
//! `s` axis. Disagreement is reported in `notes`, not hidden.

use super::s_route::{end_coefficients_doubtful, winding_count};
use crate::error::Result;
use crate::math::order::Order;
use crate::math::roots::{Method, RootFinder, RootSet};
use crate::math::wpoly::SparsePoly;
use crate::model::Controller;
use crate::model::{CharPoly, Params};
use num_complex::Complex64;
use serde::Serialize;
use std::f64::consts::{FRAC_PI_2, PI};

type C = Complex64;

pub use super::verdict::Verdict;

/// One root in `w`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RootInfo {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
    /// `|arg w|` in radians.
    pub abs_arg: f64,
    /// Radius of a disc around `(re, im)` proven to contain this root (infinite if unproven).
    pub error_bound: f64,
}

/// A pole in the `s` plane (a root on the principal sheet, `|arg w| < pi/q`, mapped by `s = w^q`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Pole {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

/// One numeric term of the polynomial.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Term {
    /// Power of `w`.
    pub power: u32,
    /// Coefficient.
    pub coefficient: f64,
}

/// Classification of a root set against the sector.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Classification {
    /// The verdict.
    pub verdict: Verdict,
    /// `min |arg w| - pi/(2q)` over nonzero roots (radians); `None` without nonzero roots.
    pub margin: Option<f64>,
    /// Roots `w` inside the sector, counted from the eigenvalues (by their centres).
    pub unstable_count: u32,
    /// Multiplicity of the root `w = 0`.
    pub zero_roots: u32,
    /// True when the root set is certified (disjoint inclusion discs).
    pub certified: bool,
    /// Why a verdict is what it is, when it is not plainly `stable`.
    pub notes: Vec<String>,
}

/// The root analysis of one numeric polynomial in `w` (what does not depend on the loop).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RootAnalysis {
    /// Numeric characteristic polynomial, highest power first.
    pub polynomial: Vec<Term>,
    /// Degree for generic parameters.
    pub nominal_degree: u32,
    /// Degree at these parameters.
    pub degree: u32,
    /// `nominal_degree - degree` (roots gone to infinity).
    pub degree_drop: u32,
    /// Exponent gcd `g` used in the reduction `w^m R(w^g)`.
    pub exponent_gcd: u32,
    /// All roots in `w`, sorted by `|arg w|` (a root whose disc meets the real axis is shown real).
    pub roots: Vec<RootInfo>,
    /// Sector half-angle `lambda pi / 2 = pi/(2q)`.
    pub threshold: f64,
    /// Stability margin `min |arg w| - pi/(2q)` in radians (`None` without nonzero roots).
    pub margin: Option<f64>,
    /// The same margin in the `s` plane, `q * margin` (radians): how far the dominant root's
    /// image `s = w^q` lies beyond the imaginary axis. Comparable across orders (it does not
    /// shrink with `q`); `> 0` for a stable loop.
    pub margin_s: Option<f64>,
    /// The verdict.
    pub verdict: Verdict,
    /// True when all roots are certified by disjoint inclusion discs.
    pub certified: bool,
    /// Multiplicity of the root `w = 0`.
    pub zero_roots: u32,
    /// Roots inside the sector, from the eigenvalues.
    pub unstable_count_eig: u32,
    /// Roots inside the sector, from the argument principle (`None` if it could not decide).
    pub unstable_count_winding: Option<u32>,
    /// Poles on the principal sheet in the `s` plane, `s = w^q` for `|arg w| < pi/q`.
    pub poles_s: Vec<Pole>,
    /// Root finder used.
    pub method: Method,
    /// Remarks: degree drops, roots at zero, boundary roots, count disagreements.
    pub notes: Vec<String>,
}

impl RootAnalysis {
    /// Withdraw the verdict: `reason` says why the numbers cannot decide it (the roots stay,
    /// uncertified, for inspection).
    pub fn undecided(&mut self, reason: String) {
        self.verdict = Verdict::Marginal;
        self.certified = false;
        self.notes.push(reason);
    }
}

/// Everything `foadrc stability` reports: the loop, its order and parameters, and the analysis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StabilityReport {
    /// Controller name.
    pub controller: Controller,
    /// The order as given.
    pub mu: f64,
    /// Numerator of `mu ~ p/q` (`s^mu = w^p`; not in lowest terms when a user plant's exponents
    /// make `q` larger than `mu`'s own denominator).
    pub p: u32,
    /// `w = s^(1/q)`: the denominator of `mu ~ p/q`, or the least common denominator of `mu` and
    /// a user plant's exponents.
    pub q: u32,
    /// `|mu - p/q|`.
    pub mu_error: f64,
    /// The parameters used.
    pub params: Params,
    /// Roots, verdict, margin, cross-check.
    #[serde(flatten)]
    pub analysis: RootAnalysis,
}

impl std::ops::Deref for StabilityReport {
    type Target = RootAnalysis;
    fn deref(&self) -> &RootAnalysis {
        &self.analysis
    }
}

/// Classify a reduced root set (`x = w^g`) with `zero_roots` roots at `w = 0`.
pub(crate) fn classify(
    set: &RootSet,
    g: u32,
    q: u32,
    zero_roots: u32,
    end_coefficient_doubtful: bool,
) -> Classification {
    let theta = PI / (2.0 * q as f64);
    let threshold_x = g as f64 * theta;
    let mut notes = Vec::new();
    let mut margin = f64::INFINITY;
    let mut unstable_count = 0;
    let mut any_certified_inside = false;
    let mut all_certified_outside = set.certified;
    for (z, &radius) in set.roots.iter().zip(&set.radii) {
        let arg = z.arg();
        let phi = arg.abs();
        margin = margin.min(phi / g as f64 - theta);
        unstable_count += branches_inside(arg, g, theta);
        let delta = angular_radius(radius, crate::math::roots::modulus(*z));
        if phi + delta < threshold_x {
            any_certified_inside = true;
        }
        if phi - delta <= threshold_x {
            all_certified_outside = false;
        }
    }
    if !set.certified {
        notes.push(
            "root inclusion discs overlap (clustered or multiple roots): root set not certified"
                .into(),
        );
    }
    for (c, r, k) in &set.clusters {
        notes.push(format!(
            "{k} roots in a cluster at {:.6e}{:+.6e}i (radius {r:.1e}), counted by the argument principle",
            c.re, c.im
        ));
    }

    if zero_roots > 0 {
        notes.push(format!(
            "root w = 0 of multiplicity {zero_roots}: a pole at s = 0, not BIBO stable"
        ));
    }
    if end_coefficient_doubtful {
        notes.push(
            "an end coefficient is zero within rounding: a root may sit at w = 0 or infinity"
                .into(),
        );
    }
    let verdict = if any_certified_inside {
        Verdict::Unstable
    } else if zero_roots == 0 && all_certified_outside && !end_coefficient_doubtful {
        Verdict::Stable
    } else {
        if set.certified && zero_roots == 0 && !end_coefficient_doubtful {
            notes.push(
                "a root cannot be separated from the sector boundary by its error bound".into(),
            );
        }
        Verdict::Marginal
    };
    Classification {
        verdict,
        margin: margin.is_finite().then_some(margin),
        unstable_count,
        zero_roots,
        certified: set.certified,
        notes,
    }
}

/// An upper bound on the half-angle under which a disc of `radius` around a point at distance
/// `modulus` from 0 is seen: `asin(radius / modulus)`, or `pi` if the disc contains 0.
/// For ratios below 1/2 the chord bound `asin(x) <= x asin(1/2) / (1/2)` (convexity) avoids `asin`.
fn angular_radius(radius: f64, modulus: f64) -> f64 {
    let x = radius / modulus;
    if x < 0.5 {
        x * (std::f64::consts::FRAC_PI_6 * 2.0) * (1.0 + 4.0 * f64::EPSILON)
    } else if x < 1.0 {
        x.asin()
    } else {
        PI
    }
}

/// Number of the `g` roots `w` of `w^g = x` (with `arg x = phi`) inside `|arg w| < theta`.
fn branches_inside(phi: f64, g: u32, theta: f64) -> u32 {
    if g as f64 * theta <= PI {
        // Branches are 2 pi / g >= 2 theta apart: only the principal one can be inside.
        return ((phi.abs() / g as f64) < theta) as u32;
    }
    (0..g)
        .filter(|&k| {
            let a = wrap((phi + 2.0 * PI * k as f64) / g as f64);
            a.abs() < theta
        })
        .count() as u32
}

fn wrap(a: f64) -> f64 {
    let mut a = a % (2.0 * PI);
    if a > PI {
        a -= 2.0 * PI;
    } else if a <= -PI {
        a += 2.0 * PI;
    }
    a
}

/// The pole `s = w^q` of the root `w = modulus e^{i a}` if it lies on the principal sheet
/// (`|arg w| < pi/q`).
fn sheet_pole(modulus: f64, a: f64, q: u32) -> Option<C> {
    (a.abs() < PI / q as f64).then(|| C::from_polar(modulus.powi(q as i32), a * q as f64))
}

/// The rightmost pole on the principal sheet, from reduced roots `x = w^g`.
fn dominant_pole(set: &RootSet, g: u32, q: u32) -> Option<C> {
    let gf = g as f64;
    let sheet = PI / q as f64;
    // Branches are 2 pi / g apart; when g pi / q <= pi only the principal one can be on the sheet.
    let branches = if gf * sheet <= PI { 1 } else { g };
    let mut best: Option<C> = None;
    // |arg x| < g pi / q without an atan2 when that angle is below pi/2 (the usual case).
    let limit = gf * sheet;
    let slope = (branches == 1 && limit < FRAC_PI_2).then(|| limit.tan());
    for x in &set.roots {
        if let Some(t) = slope {
            if !(x.re > 0.0 && x.im.abs() < t * x.re) {
                continue;
            }
        }
        let phi = x.arg();
        for k in 0..branches {
            let a = wrap((phi + 2.0 * PI * k as f64) / gf);
            if a.abs() >= sheet {
                continue; // cheap rejection before the powers
            }
            if let Some(s) = sheet_pole(x.norm().powf(1.0 / gf), a, q) {
                if best.is_none_or(|b| s.re > b.re || (s.re == b.re && s.im > b.im)) {
                    best = Some(s);
                }
            }
        }
    }
    best
}

/// Is the root in the disc `D(x, radius)` of a certified set real?
///
/// When `|Im x| <= radius`, the disc `D' = D(Re x, 2 radius)` is symmetric about the real axis
/// and contains `D`. If `D'` is disjoint from every other disc of the certified set, it holds
/// exactly one root (the `n` discs each hold at least one), so that root equals its conjugate.
fn proven_real(set: &RootSet, x: &C, radius: f64) -> bool {
    if !set.certified || x.im.abs() > radius || x.im == 0.0 {
        return x.im == 0.0 && set.certified;
    }
    let centre = C::new(x.re, 0.0);
    set.roots
        .iter()
        .zip(&set.radii)
        .filter(|(z, _)| *z != x)
        .all(|(z, &r)| (z - centre).norm() > 2.0 * radius + r)
}

/// Roots `w` and principal-sheet poles `s` from the reduced roots `x = w^g`.
fn expand_roots(set: &RootSet, g: u32, q: u32) -> (Vec<RootInfo>, Vec<Pole>) {
    let mut roots = Vec::with_capacity(set.roots.len() * g as usize);
    let mut poles = Vec::new();
    let gf = g as f64;
    for (x, &radius) in set.roots.iter().zip(&set.radii) {
        let modulus = x.norm().powf(1.0 / gf);
        let rel = radius / x.norm();
        let bound = if g == 1 {
            radius
        } else if rel < 1.0 {
            modulus * (1.0 - (1.0 - rel).powf(1.0 / gf))
                + modulus * (1.0 + rel).powf(1.0 / gf) * rel.asin() / gf
        } else {
            f64::INFINITY
        };
        let x_arg = if proven_real(set, x, radius) {
            if x.re < 0.0 {
                PI
            } else {
                0.0
            }
        } else {
            x.arg()
        };
        for k in 0..g {
            let a = wrap((x_arg + 2.0 * PI * k as f64) / gf);
            let w = if a == 0.0 || a == PI {
                C::new(modulus * a.cos().signum(), 0.0)
            } else {
                C::from_polar(modulus, a)
            };
            roots.push(RootInfo {
                re: w.re,
                im: w.im,
                abs_arg: a.abs(),
                error_bound: bound,
            });
            if let Some(s) = sheet_pole(modulus, a, q) {
                poles.push(Pole { re: s.re, im: s.im });
            }
        }
    }
    // Conjugates may differ in the last bits of |arg|: compare angles to 1e-12 rad first.
    let key = |r: &RootInfo| (r.abs_arg * 1e12).round();
    roots.sort_by(|a, b| {
        key(a)
            .total_cmp(&key(b))
            .then(b.im.total_cmp(&a.im))
            .then((a.re * a.re + a.im * a.im).total_cmp(&(b.re * b.re + b.im * b.im)))
    });
    poles.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    (roots, poles)
}

/// Full stability analysis of a controller at `params` (companion-matrix roots with faer).
///
/// ```
/// use foadrc::analysis::stability;
/// use foadrc::{Controller, Order, Params};
/// let rep = stability::analyze(Controller::Ifadrc, Order::parse("0.8").unwrap(), &Params::paper()).unwrap();
/// assert_eq!(rep.verdict, stability::Verdict::Stable);
/// assert_eq!(rep.roots.len(), 14);
/// assert_eq!(rep.unstable_count_winding, Some(0));
/// ```
pub fn analyze(controller: Controller, order: Order, params: &Params) -> Result<StabilityReport> {
    analyze_with(
        &CharPoly::derive(controller, order),
        params,
        Method::Companion,
    )
}

/// Like [`analyze`] for an already derived polynomial and a chosen root finder;
/// [`Method::ArgumentPrinciple`] takes the route in `s` ([`super::s_route`]: no roots, a
/// certified count and the margin), the others need the roots in `w` to be allowed
/// ([`CharPoly::w_route_refused`]). [`super::s_route::auto_method`] picks one.
pub fn analyze_with(cp: &CharPoly, params: &Params, method: Method) -> Result<StabilityReport> {
    params.validate()?;
    let order = cp.order;
    let mut analysis = if method == Method::ArgumentPrinciple {
        root_analysis_in_s(&cp.numeric(params), cp.nominal_degree(), cp.q)?
    } else {
        super::s_route::require_w_route(cp)?;
        analyze_polynomial(&cp.numeric(params), cp.nominal_degree(), cp.q, method)?
    };
    if let Some(reason) = cp.precision_loss(params) {
        analysis.undecided(reason);
    }
    Ok(StabilityReport {
        controller: cp.controller,
        mu: order.mu,
        p: cp.mu_power,
        q: cp.q,
        mu_error: order.error,
        params: *params,
        analysis,
    })
}

/// The route in `s` as a [`RootAnalysis`] (no roots in `w`; the poles on the principal sheet
/// when Newton found them all; the count twice, as the eigenvalue and winding fields).
fn root_analysis_in_s(poly: &SparsePoly, nominal_degree: u32, q: u32) -> Result<RootAnalysis> {
    let a = super::s_route::sector_analysis(poly, q)?;
    let degree = poly.degree();
    let degree_drop = nominal_degree.saturating_sub(degree);
    let mut notes = Vec::new();
    if degree_drop > 0 {
        notes.push(format!(
            "degree drop: the coefficient of w^{nominal_degree} vanishes, degree {degree} instead of \
             {nominal_degree} ({degree_drop} roots at infinity)"
        ));
    }
    notes.extend(a.notes);
    notes.push(format!("{}; {} steps", super::s_route::S_ROUTE, a.steps));
    let theta = PI / (2.0 * q as f64);
    Ok(RootAnalysis {
        polynomial: poly
            .terms()
            .rev()
            .map(|(power, coefficient)| Term { power, coefficient })
            .collect(),
        nominal_degree,
        degree,
        degree_drop,
        exponent_gcd: poly.exponent_gcd(),
        roots: vec![],
        threshold: theta,
        margin: a.margin,
        margin_s: a.margin.map(|m| m * q as f64),
        verdict: a.verdict,
        certified: a.count.is_some(),
        zero_roots: a.zero_roots,
        unstable_count_eig: a.count.unwrap_or(0),
        unstable_count_winding: a.count,
        poles_s: a
            .poles
            .iter()
            .flat_map(|s| {
                let conj = (s.im != 0.0).then(|| Pole {
                    re: s.re,
                    im: -s.im,
                });
                std::iter::once(Pole { re: s.re, im: s.im }).chain(conj)
            })
            .collect(),
        method: Method::ArgumentPrinciple,
        notes,
    })
}

/// Matignon analysis of any real polynomial in `w = s^(1/q)`.
///
/// `nominal_degree` is the degree for generic parameters (to report a degree drop).
///
/// ```
/// use foadrc::analysis::stability::{analyze_polynomial, Verdict};
/// use foadrc::math::roots::Method;
/// use foadrc::SparsePoly;
/// // w^2 - 2 w cos(0.1) + 1: roots at angle +-0.1, inside the sector pi/(2q) = 0.157 for q = 10.
/// let p = SparsePoly::new([(0, 1.0), (1, -2.0 * 0.1f64.cos()), (2, 1.0)]);
/// let a = analyze_polynomial(&p, 2, 10, Method::Companion).unwrap();
/// assert_eq!(a.verdict, Verdict::Unstable);
/// assert!((a.margin.unwrap() - (0.1 - std::f64::consts::PI / 20.0)).abs() < 1e-12);
/// ```
pub fn analyze_polynomial(
    poly: &SparsePoly,
    nominal_degree: u32,
    q: u32,
    method: Method,
) -> Result<RootAnalysis> {
    let mut notes = Vec::new();
    if poly.is_empty() {
        return Err(crate::Error::Numerical(
            "the characteristic polynomial vanishes identically at these parameters".into(),
        ));
    }
    if q == 0 {
        return Err(crate::Error::invalid("q", q, "a positive integer"));
    }
    if poly.coefficients().iter().any(|c| !c.is_finite()) {
        return Err(crate::Error::Numerical(
            "a coefficient of the characteristic polynomial is not finite (parameters too large?)"
                .into(),
        ));
    }
    let degree = poly.degree();
    let degree_drop = nominal_degree.saturating_sub(degree);
    if degree_drop > 0 {
        notes.push(format!(
            "degree drop: the coefficient of w^{nominal_degree} vanishes, degree {degree} instead of \
             {nominal_degree} ({degree_drop} roots at infinity)"
        ));
    }
    let (zero_roots, g, reduced) = poly.reduce();
    let mut finder = RootFinder::new();
    let set = finder.roots(&reduced, method);
    let mut class = classify(set, g, q, zero_roots, end_coefficients_doubtful(poly));
    notes.append(&mut class.notes);
    let theta = PI / (2.0 * q as f64);
    let phi = g as f64 * theta;
    let winding = if phi < PI {
        winding_count(&reduced, phi)
    } else {
        None
    };
    match winding {
        Some(wc) if wc != class.unstable_count => notes.push(format!(
            "DISAGREEMENT: argument principle counts {wc} roots inside the sector, eigenvalues {}",
            class.unstable_count
        )),
        None => notes.push(
            "argument-principle count undecided (a root on or within rounding of the sector boundary)"
                .into(),
        ),
        _ => {}
    }
    let (roots, poles_s) = expand_roots(set, g, q);
    Ok(RootAnalysis {
        polynomial: poly
            .terms()
            .rev()
            .map(|(power, coefficient)| Term { power, coefficient })
            .collect(),
        nominal_degree,
        degree,
        degree_drop,
        exponent_gcd: g,
        roots,
        threshold: theta,
        margin: class.margin,
        margin_s: class.margin.map(|m| m * q as f64),
        verdict: class.verdict,
        certified: class.certified,
        zero_roots,
        unstable_count_eig: class.unstable_count,
        unstable_count_winding: winding,
        poles_s,
        method: set.method,
        notes,
    })
}

/// A verdict without the report, for sweeps.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QuickVerdict {
    /// The verdict.
    pub verdict: Verdict,
    /// Margin in radians (`None` without nonzero roots).
    pub margin: Option<f64>,
    /// The margin in the `s` plane, `q * margin` (see [`RootAnalysis::margin_s`]).
    pub margin_s: Option<f64>,
    /// Roots inside the sector.
    pub unstable_count: u32,
    /// Roots at `w = 0`.
    pub zero_roots: u32,
    /// Whether the root set was certified.
    pub certified: bool,
    /// Which root finder produced the roots.
    pub method: Method,
    /// The rightmost pole on the principal sheet (`s = w^q`, `|arg w| < pi/q`), if any.
    pub dominant_pole: Option<Pole>,
    /// Its damping ratio `-Re s / |s|` (1 for a real stable pole, negative when unstable).
    pub damping: Option<f64>,
}

/// Verdict-only analysis that reuses its polynomial and buffers across calls.
///
/// ```
/// use foadrc::analysis::stability::{Verdict, VerdictSolver};
/// use foadrc::{Controller, Order, Params};
/// let mut solver = VerdictSolver::new(Controller::Ifadrc, Order::parse("0.8").unwrap());
/// let v = solver.verdict(&Params::paper()).unwrap();
/// assert_eq!(v.verdict, Verdict::Stable);
/// ```
#[derive(Debug, Clone)]
pub struct VerdictSolver {
    /// The polynomial (read by the delayed verdict in [`super::delay`]).
    pub(super) charpoly: std::sync::Arc<CharPoly>,
    finder: RootFinder,
    method: Method,
    poly: SparsePoly,
    reduced: SparsePoly,
}

impl VerdictSolver {
    /// Derive the polynomial once; roots by the fast sparse path (falls back to faer).
    pub fn new(controller: Controller, order: Order) -> VerdictSolver {
        Self::with_method(CharPoly::derive(controller, order), Method::Sparse)
    }

    /// With an explicit root finder.
    pub fn with_method(charpoly: CharPoly, method: Method) -> VerdictSolver {
        Self::shared(std::sync::Arc::new(charpoly), method)
    }

    /// With exactly `method`, not the automatic rule (for benchmarks and cross-checks; the
    /// roots in `w` must be allowed, [`CharPoly::w_route_refused`]).
    pub fn forced(charpoly: CharPoly, method: Method) -> VerdictSolver {
        let mut solver = Self::with_method(charpoly, method);
        solver.method = method;
        solver
    }

    /// From a polynomial shared between threads (no re-derivation per worker). A loop whose
    /// roots in `w` are refused or of high degree takes the route in `s`
    /// ([`super::s_route::auto_method`]) whatever `method` says.
    pub fn shared(charpoly: std::sync::Arc<CharPoly>, method: Method) -> VerdictSolver {
        let method = super::s_route::auto_method(&charpoly, method);
        VerdictSolver {
            charpoly,
            finder: RootFinder::new(),
            method,
            poly: SparsePoly::default(),
            reduced: SparsePoly::default(),
        }
    }

    /// Verdict, margin and unstable count at `params`. For a plant with delay: the
    /// argument-principle verdict and count (no roots, so no margin or pole).
    pub fn verdict(&mut self, params: &Params) -> Result<QuickVerdict> {
        params.validate()?;
        if self.charpoly.has_delay() {
            return self.verdict_delayed(params, self.charpoly.plant.delay);
        }
        self.charpoly.numeric_into(params, &mut self.poly);
        if self.poly.is_empty() {
            return Err(crate::Error::Numerical(
                "the characteristic polynomial vanishes identically at these parameters".into(),
            ));
        }
        if self.method == Method::ArgumentPrinciple {
            return self.verdict_in_s(params);
        }
        let (zero_roots, g) = self.poly.reduce_into(&mut self.reduced);
        let doubtful = end_coefficients_doubtful(&self.poly);
        let set = self.finder.roots(&self.reduced, self.method);
        let mut class = classify(set, g, self.charpoly.q, zero_roots, doubtful);
        if self.charpoly.precision_loss(params).is_some() {
            class.verdict = Verdict::Marginal;
            class.certified = false;
        }
        let pole = dominant_pole(set, g, self.charpoly.q);
        Ok(QuickVerdict {
            dominant_pole: pole.map(|s| Pole { re: s.re, im: s.im }),
            damping: pole.map(|s| -s.re / s.norm()),
            verdict: class.verdict,
            margin: class.margin,
            margin_s: class.margin.map(|m| m * self.charpoly.q as f64),
            unstable_count: class.unstable_count,
            zero_roots,
            certified: class.certified,
            method: set.method,
        })
    }

    /// The route in `s` on the polynomial in `self.poly` (no poles).
    fn verdict_in_s(&self, params: &Params) -> Result<QuickVerdict> {
        let a = super::s_route::sector_analysis(&self.poly, self.charpoly.q)?;
        let undecided = self.charpoly.precision_loss(params).is_some();
        Ok(QuickVerdict {
            verdict: if undecided {
                Verdict::Marginal
            } else {
                a.verdict
            },
            margin: a.margin,
            margin_s: a.margin.map(|m| m * self.charpoly.q as f64),
            unstable_count: a.count.unwrap_or(0),
            zero_roots: a.zero_roots,
            certified: a.count.is_some() && !undecided,
            method: Method::ArgumentPrinciple,
            dominant_pole: a.dominant_pole().map(|s| Pole { re: s.re, im: s.im }),
            damping: a.dominant_pole().map(|s| -s.re / s.norm()),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn winding_counts_simple_cases() {
        // x - 1: root at angle 0, inside any sector.
        assert_eq!(
            winding_count(&SparsePoly::new([(0, -1.0), (1, 1.0)]), 0.3),
            Some(1)
        );
        assert_eq!(
            winding_count(&SparsePoly::new([(0, 1.0), (1, 1.0)]), 0.3),
            Some(0)
        );
        // x^2 + 1: roots at +-pi/2; inside for phi > pi/2.
        let p = SparsePoly::new([(0, 1.0), (2, 1.0)]);
        assert_eq!(winding_count(&p, 1.0), Some(0));
        assert_eq!(winding_count(&p, 2.0), Some(2));
    }

    #[test]
    fn branch_counting() {
        assert_eq!(branches_inside(0.1, 1, 0.2), 1);
        assert_eq!(branches_inside(0.5, 4, 0.2), 1);
        assert_eq!(branches_inside(1.0, 4, 0.2), 0);
    }
}
