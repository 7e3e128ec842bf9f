//! A fractional-order model's responses at *real* exponents, fast enough to sit inside a
//! least-squares fit: the frequency response `G(j omega)` and the step response `S(t)`.
//!
//! The simulator's kernels need commensurate exponents (roots in `w = s^(1/q)`); a fit moves an
//! exponent continuously (`alpha = 0.8734...`), so here `S` is the Laplace inversion of
//! `G(s)/s` on the fixed parabolic Talbot contour of [`crate::math::laplace`] (Weideman &
//! Trefethen 2007, 48 nodes), written in the contour's own variable `z = s t`:
//!
//! `S(t) = sum_p Re R_p e^{p t} + 2 Re sum_k W_k [G(z_k / t) / z_k - sum_p R_p / (z_k - p t)]`
//!
//! with `W_k = (h / (2 pi i)) e^{z_k} z'_k` the same for every `t` and every model. A term
//! `c s^e` at `s = z_k / t` is `c z_k^e t^-e`: the node powers `z_k^e` are computed once per
//! parameter vector, so one sample costs one real power per exponent and 24 complex divisions
//! (the nodes come in conjugate pairs). The principal-sheet poles `p` of `G(s)/s` (the zeros of
//! `D(s) = sum c_i s^(e_i)` with `|arg s| < pi`, found exactly for two-term denominators and by
//! a rational approximation of the exponents polished by Newton in `ln s` otherwise) are removed
//! with their residues `R_p = N(p) / (p D'(p))` and added back exactly, so lightly damped modes
//! (`alpha` near 2) cost nothing extra. Poles on the negative real axis stay inside the
//! contour, as in the simulator.

use crate::error::{Error, Result};
use crate::math::branch::principal_pow;
use crate::math::roots::{Method, RootFinder};
use crate::math::wpoly::SparsePoly;
use num_complex::Complex64 as C;
use std::f64::consts::PI;

/// One term `coefficient * s^exponent` (a real exponent `>= 0`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Term {
    /// The term's coefficient.
    pub coefficient: f64,
    /// The exponent of `s`.
    pub exponent: f64,
}

/// A transfer function `N(s) / D(s)` with real exponents (no delay).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Fraction {
    /// Terms of `N`.
    pub numerator: Vec<Term>,
    /// Terms of `D`.
    pub denominator: Vec<Term>,
}

fn sum(terms: &[Term], s: C) -> C {
    terms
        .iter()
        .map(|t| t.coefficient * principal_pow(s, t.exponent))
        .sum()
}

impl Fraction {
    /// `G(s)` on the principal branch.
    pub fn at(&self, s: C) -> C {
        sum(&self.numerator, s) / sum(&self.denominator, s)
    }

    /// `G(j omega)` for `omega > 0`.
    pub fn at_frequency(&self, omega: f64) -> C {
        let jw = |terms: &[Term]| -> C {
            terms
                .iter()
                .map(|t| {
                    C::from_polar(
                        t.coefficient * omega.powf(t.exponent),
                        t.exponent * PI / 2.0,
                    )
                })
                .sum()
        };
        jw(&self.numerator) / jw(&self.denominator)
    }

    /// `G(j omega)` at many frequencies given as `ln omega`: each term is its constant phasor
    /// `c e^{j e pi/2}` times `e^(e ln omega)`, one real exponential per term and frequency.
    pub fn at_log_frequencies(&self, ln_omega: &[f64]) -> Vec<C> {
        let phasors = |terms: &[Term]| -> Vec<(C, f64)> {
            terms
                .iter()
                .map(|t| {
                    (
                        C::from_polar(t.coefficient, t.exponent * PI / 2.0),
                        t.exponent,
                    )
                })
                .collect()
        };
        let (num, den) = (phasors(&self.numerator), phasors(&self.denominator));
        let side = |terms: &[(C, f64)], l: f64| -> C {
            terms
                .iter()
                .map(|&(p, e)| if e == 0.0 { p } else { p * (e * l).exp() })
                .sum()
        };
        ln_omega
            .iter()
            .map(|&l| side(&num, l) / side(&den, l))
            .collect()
    }

    /// Highest exponent of a side (`-inf` for an empty one).
    fn top(terms: &[Term]) -> f64 {
        terms
            .iter()
            .map(|t| t.exponent)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Is `G` proper (`deg N <= deg D`)? A step response exists only then.
    pub fn is_proper(&self) -> bool {
        Self::top(&self.numerator) <= Self::top(&self.denominator)
    }
}

/// Talbot nodes per inversion (both halves of the conjugate-symmetric contour).
const NODES: usize = 48;
/// The contour's parameters (as [`crate::math::laplace`]).
const A: f64 = 0.1309;
const B: f64 = 0.1194;
const D: f64 = 0.25;

/// The upper half of the contour: nodes `z_k`, `ln z_k` and weights `W_k` (doubled for the
/// conjugate node), shared by every model.
pub(super) struct Contour {
    pub z: Vec<C>,
    pub ln_z: Vec<C>,
    pub weight: Vec<C>,
}

pub(super) fn contour() -> &'static Contour {
    static CONTOUR: std::sync::OnceLock<Contour> = std::sync::OnceLock::new();
    CONTOUR.get_or_init(|| {
        let n = NODES as f64;
        let h = 2.0 * PI / n;
        let (mut z, mut ln_z, mut weight) = (vec![], vec![], vec![]);
        for k in NODES / 2..NODES {
            let theta = -PI + (k as f64 + 0.5) * h;
            let zk = C::new(n * (A - B * theta * theta), n * D * theta);
            let dz = C::new(-2.0 * B * n * theta, n * D);
            z.push(zk);
            ln_z.push(zk.ln());
            weight.push(zk.exp() * dz * h / C::new(0.0, PI));
        }
        Contour { z, ln_z, weight }
    })
}

/// The distinct exponents of a model's terms, each term pointing at its own.
#[derive(Default)]
pub(super) struct Exponents {
    pub values: Vec<f64>,
}

impl Exponents {
    /// The index of exponent `e` (added when new).
    pub fn index(&mut self, e: f64) -> usize {
        match self.values.iter().position(|&x| x == e) {
            Some(i) => i,
            None => {
                self.values.push(e);
                self.values.len() - 1
            }
        }
    }

    /// `(coefficient, exponent index)` of a side's terms.
    pub fn side(&mut self, terms: &[Term]) -> Vec<(f64, usize)> {
        terms
            .iter()
            .map(|t| (t.coefficient, self.index(t.exponent)))
            .collect()
    }

    /// `z_k^e` for node `k`, exponent `e`: `[k * values.len() + e]`.
    pub fn node_powers(&self) -> Vec<C> {
        let c = contour();
        let mut out = Vec::with_capacity(c.z.len() * self.values.len());
        for ln_z in &c.ln_z {
            for &e in &self.values {
                out.push(if e == 0.0 {
                    C::new(1.0, 0.0)
                } else {
                    (ln_z * e).exp()
                });
            }
        }
        out
    }
}

/// Samples per block of [`StepResponse::at_times`].
pub(super) const BLOCK: usize = 32;

/// Poles closer than this (relative) to the negative real axis stay inside the contour.
const CUT_TOLERANCE: f64 = 1e-9;
/// Largest common denominator tried for the rational approximation of the exponents.
const APPROXIMATION_Q: u32 = 24;

/// The step response `S(t)` of one [`Fraction`], ready to evaluate at many times.
///
/// ```
/// use foadrc::analysis::identify::{Fraction, StepResponse, Term};
/// // 2/(3 s + 1): S(t) = 2 (1 - e^{-t/3}).
/// let g = Fraction {
///     numerator: vec![Term { coefficient: 2.0, exponent: 0.0 }],
///     denominator: vec![
///         Term { coefficient: 3.0, exponent: 1.0 },
///         Term { coefficient: 1.0, exponent: 0.0 },
///     ],
/// };
/// let step = StepResponse::new(&g).unwrap();
/// assert!((step.at(4.0) - 2.0 * (1.0 - (-4.0f64 / 3.0).exp())).abs() < 1e-12);
/// ```
pub struct StepResponse {
    /// Distinct exponents.
    exponents: Vec<f64>,
    /// `(coefficient, exponent index)` of `N` and `D`.
    numerator: Vec<(f64, usize)>,
    denominator: Vec<(f64, usize)>,
    /// `z_k^e` for node `k`, exponent `e`: `[k * exponents.len() + e]`.
    node_powers: Vec<C>,
    /// Removed poles and their residues in `G(s)/s`.
    poles: Vec<(C, C)>,
}

impl StepResponse {
    /// The step response of `g` (proper, with a nonzero denominator).
    pub fn new(g: &Fraction) -> Result<StepResponse> {
        if g.denominator.is_empty() || g.numerator.is_empty() {
            return Err(Error::invalid(
                "model",
                "an empty side",
                "a numerator and a denominator with terms",
            ));
        }
        if !g.is_proper() {
            return Err(Error::invalid(
                "model",
                format!(
                    "numerator degree {} > denominator degree {}",
                    Fraction::top(&g.numerator),
                    Fraction::top(&g.denominator)
                ),
                "a proper model (its step response has no impulses)",
            ));
        }
        let mut exponents = Exponents::default();
        let numerator = exponents.side(&g.numerator);
        let denominator = exponents.side(&g.denominator);
        let node_powers = exponents.node_powers();
        let exponents = exponents.values;
        let poles = principal_pole_set(&g.denominator)?
            .into_iter()
            .map(|p| {
                let derivative: C = g
                    .denominator
                    .iter()
                    .filter(|t| t.exponent != 0.0)
                    .map(|t| t.coefficient * t.exponent * principal_pow(p, t.exponent - 1.0))
                    .sum();
                (p, sum(&g.numerator, p) / (p * derivative))
            })
            .collect::<Vec<_>>();
        if poles.iter().any(|(p, r)| !(p.is_finite() && r.is_finite())) {
            return Err(Error::Numerical(
                "the model's denominator has a multiple pole on the principal sheet".into(),
            ));
        }
        Ok(StepResponse {
            exponents,
            numerator,
            denominator,
            node_powers,
            poles,
        })
    }

    /// The removed principal-sheet poles of the model (its oscillatory or growing modes).
    pub fn poles(&self) -> impl Iterator<Item = C> + '_ {
        self.poles.iter().map(|(p, _)| *p)
    }

    /// `S(t)` at every time of `times` (0 where `t <= 0`): the same arithmetic as [`Self::at`],
    /// to the bit, in blocks of samples that the compiler can vectorise (5-6x faster per
    /// sample on a fit's grid).
    pub fn at_times(&self, times: &[f64]) -> Vec<f64> {
        let mut out = Vec::with_capacity(times.len());
        let mut scale = vec![[0.0f64; BLOCK]; self.exponents.len()];
        for chunk in times.chunks(BLOCK) {
            self.block(chunk, &mut scale, &mut out);
        }
        out
    }

    /// One block of [`Self::at_times`] (`scale` is the workspace of `t^-e`). Every complex
    /// operation is written out as `num_complex` forms it (products, quotients, sums folded
    /// from zero in the same order), lane by lane; the padding lanes of a short block compute
    /// at `t = 1` and are dropped.
    fn block(&self, times: &[f64], scale: &mut [[f64; BLOCK]], out: &mut Vec<f64>) {
        let mut t = [1.0f64; BLOCK];
        for (tm, &v) in t.iter_mut().zip(times) {
            // (`at`'s test, NaN included: a time that is not `<= 0` is evaluated.)
            if v.partial_cmp(&0.0) != Some(std::cmp::Ordering::Less)
                && v.partial_cmp(&0.0) != Some(std::cmp::Ordering::Equal)
            {
                *tm = v;
            }
        }
        let mut ln_t = [0.0f64; BLOCK];
        for (l, &tm) in ln_t.iter_mut().zip(&t) {
            *l = tm.ln();
        }
        for (row, &e) in scale.iter_mut().zip(&self.exponents) {
            for (sm, &l) in row.iter_mut().zip(&ln_t) {
                *sm = if e == 0.0 { 1.0 } else { (-e * l).exp() };
            }
        }
        let total = self.contour_sums(&t, scale);
        for (m, &v) in times.iter().enumerate() {
            out.push(if v <= 0.0 {
                0.0
            } else {
                let modes: f64 = self
                    .poles
                    .iter()
                    .map(|(p, r)| (r * (p * t[m]).exp()).re)
                    .sum();
                total[m] + modes
            });
        }
    }

    /// The contour's sum for a block of times (`scale` holds `t^-e`): on x86-64 compiled a
    /// second time for AVX and chosen at run time (the same operations on wider registers,
    /// no fused multiply-add: the same bits).
    fn contour_sums(&self, t: &[f64; BLOCK], scale: &[[f64; BLOCK]]) -> [f64; BLOCK] {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx") {
            // SAFETY: the processor has AVX (detected just above).
            return unsafe { self.contour_sums_avx(t, scale) };
        }
        self.contour_sums_portable(t, scale)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    unsafe fn contour_sums_avx(&self, t: &[f64; BLOCK], scale: &[[f64; BLOCK]]) -> [f64; BLOCK] {
        self.contour_sums_portable(t, scale)
    }

    #[inline(always)]
    fn contour_sums_portable(&self, t: &[f64; BLOCK], scale: &[[f64; BLOCK]]) -> [f64; BLOCK] {
        let c = contour();
        let ne = self.exponents.len();
        let mut total = [0.0f64; BLOCK];
        for (k, (&z, &w)) in c.z.iter().zip(&c.weight).enumerate() {
            let powers = &self.node_powers[k * ne..(k + 1) * ne];
            let (nr, ni) = side(&self.numerator, powers, scale);
            let (dr, di) = side(&self.denominator, powers, scale);
            let (mut vr, mut vi) = ([0.0f64; BLOCK], [0.0f64; BLOCK]);
            for m in 0..BLOCK {
                let (a, b) = (dr[m] * z.re - di[m] * z.im, dr[m] * z.im + di[m] * z.re);
                let norm = a * a + b * b;
                vr[m] = (nr[m] * a + ni[m] * b) / norm;
                vi[m] = (ni[m] * a - nr[m] * b) / norm;
            }
            for &(p, r) in &self.poles {
                for m in 0..BLOCK {
                    let (a, b) = (z.re - p.re * t[m], z.im - p.im * t[m]);
                    let norm = a * a + b * b;
                    vr[m] -= (r.re * a + r.im * b) / norm;
                    vi[m] -= (r.im * a - r.re * b) / norm;
                }
            }
            for m in 0..BLOCK {
                total[m] += w.re * vr[m] - w.im * vi[m];
            }
        }
        total
    }

    /// `S(t)` (0 for `t <= 0`).
    pub fn at(&self, t: f64) -> f64 {
        if t <= 0.0 {
            return 0.0;
        }
        let c = contour();
        let ln_t = t.ln();
        let scale: Vec<f64> = self
            .exponents
            .iter()
            .map(|&e| if e == 0.0 { 1.0 } else { (-e * ln_t).exp() })
            .collect();
        let ne = self.exponents.len();
        let mut total = C::new(0.0, 0.0);
        for (k, (&z, &w)) in c.z.iter().zip(&c.weight).enumerate() {
            let powers = &self.node_powers[k * ne..(k + 1) * ne];
            let side = |terms: &[(f64, usize)]| -> C {
                terms.iter().map(|&(a, e)| powers[e] * (a * scale[e])).sum()
            };
            let mut value = side(&self.numerator) / (side(&self.denominator) * z);
            for &(p, r) in &self.poles {
                value -= r / (z - p * t);
            }
            total += w * value;
        }
        let modes: f64 = self.poles.iter().map(|(p, r)| (r * (p * t).exp()).re).sum();
        total.re + modes
    }
}

/// One side (`N` or `D`) of the model at a node for a block of times: `sum a s^e` with
/// `s^e = z^e t^-e`, as `num_complex` folds it (from zero, in the terms' order).
#[inline(always)]
fn side(
    terms: &[(f64, usize)],
    powers: &[C],
    scale: &[[f64; BLOCK]],
) -> ([f64; BLOCK], [f64; BLOCK]) {
    let (mut re, mut im) = ([0.0f64; BLOCK], [0.0f64; BLOCK]);
    for &(a, e) in terms {
        let (p, row) = (powers[e], &scale[e]);
        for m in 0..BLOCK {
            let f = a * row[m];
            re[m] += p.re * f;
            im[m] += p.im * f;
        }
    }
    (re, im)
}

/// The poles of `G(s)/s` the step response removes from the contour's sum: the principal-sheet
/// zeros of the denominator off the origin and off the negative real axis.
pub(super) fn principal_pole_set(denominator: &[Term]) -> Result<Vec<C>> {
    Ok(remembered_poles(denominator)?
        .into_iter()
        .filter(|p| p.norm() > 0.0 && !(p.re < 0.0 && p.im.abs() <= CUT_TOLERANCE * p.norm()))
        .collect())
}

/// Denominators (as the bits of their terms) and their poles, the last few per thread.
type PoleMemory = Vec<(Vec<(u64, u64)>, Vec<C>)>;

/// How many denominators [`remembered_poles`] keeps per thread.
const REMEMBERED: usize = 4;

/// [`principal_poles`], remembered for the last [`REMEMBERED`] denominators of this thread: a
/// finite-difference Jacobian moves one parameter at a time, and every parameter outside the
/// denominator (gain, numerator, delay, offset) leaves it bit for bit as it was, so its poles
/// (a companion eigenproblem and Newton polishing for three or more terms) are not found
/// again. The same function of the same bits: the result does not depend on the memory.
fn remembered_poles(denominator: &[Term]) -> Result<Vec<C>> {
    thread_local! {
        static MEMORY: std::cell::RefCell<PoleMemory> = const { std::cell::RefCell::new(Vec::new()) };
    }
    if denominator.len() < 3 {
        return principal_poles(denominator);
    }
    let key: Vec<(u64, u64)> = denominator
        .iter()
        .map(|t| (t.coefficient.to_bits(), t.exponent.to_bits()))
        .collect();
    if let Some(poles) = MEMORY.with(|m| {
        m.borrow()
            .iter()
            .find(|(k, _)| *k == key)
            .map(|(_, p)| p.clone())
    }) {
        return Ok(poles);
    }
    let poles = principal_poles(denominator)?;
    MEMORY.with(|m| {
        let mut m = m.borrow_mut();
        if m.len() == REMEMBERED {
            m.remove(0);
        }
        m.push((key, poles.clone()));
    });
    Ok(poles)
}

/// The zeros of `D(s) = sum c_i s^(e_i)` with `|arg s| < pi` (the principal sheet).
pub fn principal_poles(denominator: &[Term]) -> Result<Vec<C>> {
    let low = denominator
        .iter()
        .map(|t| t.exponent)
        .fold(f64::INFINITY, f64::min);
    // D = s^low * sum c_i s^(e_i - low): zeros at s = 0 are not poles to remove.
    let terms: Vec<Term> = denominator
        .iter()
        .map(|t| Term {
            coefficient: t.coefficient,
            exponent: t.exponent - low,
        })
        .filter(|t| t.coefficient != 0.0)
        .collect();
    match terms.len() {
        0 | 1 => Ok(vec![]),
        2 => Ok(two_term_poles(&terms)),
        _ => polished_poles(&terms),
    }
}

/// `c1 s^e1 + c0 s^e0 = 0` (`e1 > e0 = 0` after dividing out `s^e0`): `s^e1 = -c0/c1`, so
/// `ln s = (ln|c0/c1| + i (arg(-c0/c1) + 2 pi m)) / e1` for every `m` with `|Im ln s| < pi`.
fn two_term_poles(terms: &[Term]) -> Vec<C> {
    let (hi, lo) = if terms[0].exponent > terms[1].exponent {
        (terms[0], terms[1])
    } else {
        (terms[1], terms[0])
    };
    let e = hi.exponent;
    let ratio = -lo.coefficient / hi.coefficient;
    let base = if ratio > 0.0 { 0.0 } else { PI };
    let modulus = ratio.abs().ln() / e;
    let mut out = vec![];
    let reach = (e / 2.0).ceil() as i64 + 1;
    for m in -reach..=reach {
        let angle = (base + 2.0 * PI * m as f64) / e;
        if angle.abs() < PI {
            out.push(C::from_polar(modulus.exp(), angle));
        }
    }
    out
}

/// Three or more terms: the exponents rounded to a common denominator `q` give a polynomial in
/// `w = s^(1/q)` (companion eigenvalues), whose roots near the principal sheet start Newton's
/// method on `f(x) = sum c_i e^(e_i x)`, `x = ln s`, with the true exponents.
fn polished_poles(terms: &[Term]) -> Result<Vec<C>> {
    let (q, error) = (1..=APPROXIMATION_Q)
        .map(|q| {
            let worst = terms
                .iter()
                .map(|t| (t.exponent * q as f64 - (t.exponent * q as f64).round()).abs())
                .fold(0.0, f64::max);
            (q, worst)
        })
        .fold((1, f64::INFINITY), |best, c| {
            if c.1 < best.1 - 1e-12 {
                c
            } else {
                best
            }
        });
    let poly = SparsePoly::new(
        terms
            .iter()
            .map(|t| ((t.exponent * q as f64).round() as u32, t.coefficient)),
    );
    if poly.degree() == 0 || poly.low_degree() != 0 {
        return Ok(vec![]);
    }
    let mut finder = RootFinder::new();
    let starts: Vec<C> = finder.roots(&poly, Method::Companion).roots.clone();
    // Roots whose sheet is in doubt (an approximate exponent moves them by ~error/q in arg w).
    let slack = PI / q as f64 + 2.0 * PI * error / q as f64 + 1e-9;
    let f = |x: C| -> (C, C) {
        let mut v = C::new(0.0, 0.0);
        let mut d = C::new(0.0, 0.0);
        for t in terms {
            let term = t.coefficient * (x * t.exponent).exp();
            v += term;
            d += term * t.exponent;
        }
        (v, d)
    };
    let scale: f64 = terms
        .iter()
        .map(|t| t.coefficient.abs())
        .fold(0.0, f64::max);
    let mut poles: Vec<C> = vec![];
    for w in starts
        .into_iter()
        .filter(|w| w.arg().abs() < slack && w.norm() > 0.0)
    {
        let mut x = w.ln() * q as f64;
        let mut converged = false;
        for _ in 0..60 {
            let (v, d) = f(x);
            if d.norm() == 0.0 {
                break;
            }
            let step = v / d;
            x -= step;
            if step.norm() <= 1e-14 * x.norm().max(1.0) {
                converged = true;
                break;
            }
        }
        let magnitude: f64 = terms
            .iter()
            .map(|t| (t.coefficient * (x * t.exponent).exp()).norm())
            .sum();
        if !converged && f(x).0.norm() > 1e-10 * magnitude.max(scale) {
            return Err(Error::Numerical(format!(
                "the model's denominator: Newton's method from {w} (w = s^(1/{q})) did not converge to a pole"
            )));
        }
        if x.im.abs() < PI && !poles.iter().any(|p| (p.ln() - x).norm() < 1e-8) {
            poles.push(x.exp());
        }
    }
    Ok(poles)
}

#[cfg(test)]
mod tests {
    use super::*;
    use mittagleffler::MittagLeffler;

    fn term(coefficient: f64, exponent: f64) -> Term {
        Term {
            coefficient,
            exponent,
        }
    }

    /// `k/(T s^alpha + 1)`: `S(t) = k (1 - E_alpha(-t^alpha / T))` (Mittag-Leffler, an
    /// independent series/integral implementation), for exponents either side of 1 (poles on
    /// the principal sheet for `alpha > 1`, lightly damped near 2).
    #[test]
    fn single_term_steps_equal_mittag_leffler() {
        for &(k, tc, alpha) in &[
            (2.0, 3.0, 0.5),
            (1.5, 10.0, 0.8734),
            (0.7, 2.0, 1.0),
            (1.0, 1.0, 1.3),
            (3.0, 0.5, 1.9),
        ] {
            let g = Fraction {
                numerator: vec![term(k, 0.0)],
                denominator: vec![term(tc, alpha), term(1.0, 0.0)],
            };
            let step = StepResponse::new(&g).unwrap();
            for t in [0.01f64, 0.3, 1.0, 4.0, 20.0, 60.0] {
                let x = -t.powf(alpha) / tc;
                let e = x.mittag_leffler(alpha, 1.0).unwrap().re;
                let exact = k * (1.0 - e);
                let got = step.at(t);
                assert!(
                    (got - exact).abs() < 1e-9 * k,
                    "{alpha} t={t}: {got} vs {exact}"
                );
            }
        }
    }

    /// Three terms against the simulator's exact sampled plant (its own route: companion roots
    /// in `w = s^(1/10)` for the exact exponents 17/10 and 9/10, and its kernel inversion).
    #[test]
    fn three_terms_equal_the_simulators_sampled_plant() {
        let g = Fraction {
            numerator: vec![term(1.0, 0.0)],
            denominator: vec![term(1.0, 1.7), term(0.6, 0.9), term(2.0, 0.0)],
        };
        let poles = principal_poles(&g.denominator).unwrap();
        assert_eq!(poles.len(), 2, "{poles:?}");
        for p in &poles {
            assert!(sum(&g.denominator, *p).norm() < 1e-12);
        }
        let step = StepResponse::new(&g).unwrap();
        let plant = crate::model::Plant::parse("1/(s^1.7 + 0.6*s^0.9 + 2)").unwrap();
        let fs = 20.0;
        let y = crate::analysis::simulate::plant_samples(
            &plant,
            0.8,
            &crate::Params::paper(),
            fs,
            &[1.0; 601],
        )
        .unwrap();
        for n in [1, 10, 40, 180, 600] {
            let t = n as f64 / fs;
            assert!(
                (step.at(t) - y[n]).abs() < 1e-10,
                "t={t}: {} vs {}",
                step.at(t),
                y[n]
            );
        }
        // The final value is G(0) = 1/2, approached like -(0.6/4) t^-0.9 / Gamma(0.1) (~7e-6 at
        // t = 5000).
        let tail = -0.15 * 5e3f64.powf(-0.9) / 9.513507698668732;
        assert!(
            (step.at(5e3) - 0.5 - tail).abs() < 1e-7,
            "{}",
            step.at(5e3) - 0.5
        );
    }

    /// The block evaluation is the pointwise one to the bit (both sides of the principal-sheet
    /// pole removal, numerators, `t <= 0`, a short last block).
    #[test]
    fn blocks_equal_pointwise_evaluation_to_the_bit() {
        let models = [
            Fraction {
                numerator: vec![term(2.0, 0.0)],
                denominator: vec![term(3.0, 0.8), term(1.0, 0.0)],
            },
            Fraction {
                numerator: vec![term(0.2, 0.4), term(3.2, 0.0)],
                denominator: vec![term(0.05, 1.6), term(0.9, 0.7), term(1.0, 0.0)],
            },
            Fraction {
                numerator: vec![term(1.0, 0.0)],
                denominator: vec![term(1.0, 1.9), term(0.5, 0.0)],
            },
        ];
        let times: Vec<f64> = (0..53).map(|m| m as f64 * 0.37 - 1.1).collect();
        for g in &models {
            let step = StepResponse::new(g).unwrap();
            let many = step.at_times(&times);
            assert_eq!(many.len(), times.len());
            for (&t, &v) in times.iter().zip(&many) {
                assert_eq!(v.to_bits(), step.at(t).to_bits(), "t = {t}");
            }
        }
    }

    #[test]
    fn improper_models_are_refused() {
        let g = Fraction {
            numerator: vec![term(1.0, 1.5)],
            denominator: vec![term(1.0, 1.0), term(1.0, 0.0)],
        };
        let e = StepResponse::new(&g).err().unwrap().to_string();
        assert!(e.contains("proper"), "{e}");
    }
}
