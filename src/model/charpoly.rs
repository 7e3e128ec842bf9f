//! Characteristic polynomials in `w = s^(1/q)`, derived from the block equations.
//!
//! The characteristic function is `det M` of the closed loop's interconnection matrix. For the
//! paper's plant (and any plant whose coefficients are integers or `a0`, `b0` and whose exponents
//! are integers or `mu`) the plant row is exact in the symbolic engine and so is the whole
//! polynomial. For any other plant `N/D` the plant row is `[D, -N, 0, ...]` with `D`, `N` formal
//! symbols: `det M = D A - N B` exactly (the determinant is linear in that row), and `D`, `N` are
//! then expanded term by term into powers of `w`, with `q` the least common denominator of `mu`
//! and of every plant exponent. An input delay multiplies `N`: the characteristic function is the
//! quasi-polynomial `P_0(w) + e^{-tau s} P_1(w)`, both parts kept apart here.

use super::loops::{closed_loop_with, Controller};
use super::params::Params;
use super::plant::{lcm, Plant, PlantParameter, PlantTerm};
use crate::error::{Error, Result};
use crate::format::number;
use crate::math::order::Order;
use crate::math::symbolic::{SymPoly, Var, PARAMS};
use crate::math::wpoly::SparsePoly;
use std::collections::BTreeMap;
use std::fmt;

/// Largest degree in `w` on which roots of the polynomial are computed (companion matrices
/// beyond this cost seconds per verdict); larger polynomials are decided by the route in `s`
/// ([`crate::analysis::s_route`]).
pub const MAX_DEGREE: u32 = 1200;

/// Largest `q` of any loop: `w = s^(1/q)` is evaluated in double precision, where `t^k` with
/// `k ~ 3q` carries a relative rounding error `~ k u` (below `1e-9` up to here).
pub const MAX_Q: u64 = 1_000_000;

/// Exponents of `a0 b0 b K beta1 beta2` in a coefficient monomial.
pub type ParamMonomial = [u8; 6];

/// A polynomial in the six loop parameters with real coefficients (a user plant's numbers).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RealPoly {
    terms: BTreeMap<ParamMonomial, f64>,
}

impl RealPoly {
    fn add(&mut self, m: ParamMonomial, c: f64) {
        *self.terms.entry(m).or_insert(0.0) += c;
    }

    /// Iterate over `(monomial, coefficient)` in ascending monomial order (zeros dropped).
    pub fn terms(&self) -> impl Iterator<Item = (&ParamMonomial, &f64)> {
        self.terms.iter().filter(|(_, c)| **c != 0.0)
    }
}

impl fmt::Display for RealPoly {
    /// Highest monomials first, numbers in shortest round-trip form.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut first = true;
        for (m, &c) in self.terms.iter().rev().filter(|(_, c)| **c != 0.0) {
            let names: Vec<String> = m
                .iter()
                .zip(&Var::ALL[PARAMS])
                .filter(|(e, _)| **e > 0)
                .map(|(&e, v)| match e {
                    1 => v.name().to_string(),
                    _ => format!("{}^{e}", v.name()),
                })
                .collect();
            let mag = number(c.abs());
            let body = match (names.is_empty(), mag.as_str()) {
                (true, _) => mag,
                (false, "1") => names.join("*"),
                (false, _) => format!("{mag}*{}", names.join("*")),
            };
            let sign = match (first, c < 0.0) {
                (true, false) => "",
                (true, true) => "-",
                (false, false) => " + ",
                (false, true) => " - ",
            };
            write!(f, "{sign}{body}")?;
            first = false;
        }
        if first {
            f.write_str("0")?;
        }
        Ok(())
    }
}

/// The coefficient of one power of `w`: exact integers for symbolic plants, reals otherwise.
#[derive(Debug, Clone, PartialEq)]
pub enum Coefficient {
    /// Exact, in the parameters (the paper's plant).
    Exact(SymPoly),
    /// With the real coefficients of a user plant.
    Real(RealPoly),
}

impl Coefficient {
    /// The exact polynomial, when there is one.
    pub fn exact(&self) -> Option<&SymPoly> {
        match self {
            Coefficient::Exact(p) => Some(p),
            Coefficient::Real(_) => None,
        }
    }

    fn monomials(&self) -> Vec<(f64, ParamMonomial)> {
        match self {
            Coefficient::Exact(p) => p
                .terms()
                .map(|(m, &c)| {
                    let mut e = [0u8; 6];
                    e.copy_from_slice(&m[PARAMS]);
                    (c as f64, e)
                })
                .collect(),
            Coefficient::Real(p) => p.terms().map(|(m, &c)| (c, *m)).collect(),
        }
    }
}

impl fmt::Display for Coefficient {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Coefficient::Exact(p) => p.fmt(f),
            Coefficient::Real(p) => p.fmt(f),
        }
    }
}

/// One term `coefficient * w^power`.
#[derive(Debug, Clone, PartialEq)]
pub struct SymTerm {
    /// Power of `w`.
    pub power: u32,
    /// Coefficient, a polynomial in `a0 b0 b K beta1 beta2`.
    pub coefficient: Coefficient,
}

/// A coefficient compiled for fast numeric evaluation: monomials as (number, exponents).
#[derive(Debug, Clone, PartialEq)]
struct CompiledCoefficient {
    power: u32,
    monomials: Vec<(f64, ParamMonomial)>,
}

fn compile(terms: &[SymTerm]) -> Vec<CompiledCoefficient> {
    terms
        .iter()
        .map(|t| CompiledCoefficient {
            power: t.power,
            monomials: t.coefficient.monomials(),
        })
        .collect()
}

/// The loop parameters in the order of a [`ParamMonomial`]'s exponents.
fn monomial_values(params: &Params) -> [f64; 6] {
    [
        params.a0,
        params.b0,
        params.b,
        params.k,
        params.beta1,
        params.beta2,
    ]
}

fn evaluate_into(compiled: &[CompiledCoefficient], params: &Params, out: &mut SparsePoly) {
    let v = monomial_values(params);
    out.clear();
    for cc in compiled {
        let mut sum = 0.0;
        let mut mag = 0.0;
        for (c, e) in &cc.monomials {
            let mut t = *c;
            for (x, &k) in v.iter().zip(e) {
                // Exponents are small (<= 3 for the built-in loops): multiply, don't powi.
                for _ in 0..k {
                    t *= x;
                }
            }
            sum += t;
            mag += t.abs();
        }
        out.push_term(cc.power, sum, mag);
    }
}

/// Where evaluating `compiled` at `params` leaves the range of doubles: a product of nonzero
/// factors that underflows below the smallest normal double (its relative precision is lost) or
/// overflows, or the top coefficient cancelling to zero within its rounding. `None` when every
/// coefficient is a faithful double.
fn range_loss(compiled: &[CompiledCoefficient], params: &Params) -> Option<String> {
    let v = monomial_values(params);
    for cc in compiled {
        for (c, e) in &cc.monomials {
            let mut t = *c;
            let mut exact_zero = *c == 0.0;
            for (x, &k) in v.iter().zip(e) {
                for _ in 0..k {
                    t *= x;
                    exact_zero |= *x == 0.0;
                    if !exact_zero && (t.abs() < f64::MIN_POSITIVE || !t.is_finite()) {
                        let what = if t.is_finite() {
                            "underflows (a product of the parameters below 2.2e-308 loses its digits)"
                        } else {
                            "overflows (a product of the parameters beyond 1.8e308)"
                        };
                        return Some(format!(
                            "the coefficient of w^{} {what}: the polynomial in double precision is not the loop's, so no verdict is certified; rescale the problem (another time or gain unit)",
                            cc.power
                        ));
                    }
                }
            }
        }
    }
    let top = compiled.last()?;
    let mut out = SparsePoly::default();
    evaluate_into(std::slice::from_ref(top), params, &mut out);
    let mag: f64 = {
        let mut m = 0.0;
        for (c, e) in &top.monomials {
            let mut t = c.abs();
            for (x, &k) in v.iter().zip(e) {
                for _ in 0..k {
                    t *= x.abs();
                }
            }
            m += t;
        }
        m
    };
    let tol = 8.0 * f64::EPSILON * (top.monomials.len() as f64 + 4.0);
    let cancelled = out.coefficient(top.power).abs() <= tol * mag && mag > 0.0;
    cancelled.then(|| {
        format!(
            "the coefficient of w^{} (the nominal degree) cancels to zero within its rounding: whether the degree drops is not decided in double precision",
            top.power
        )
    })
}

/// The closed-loop characteristic polynomial of a controller on a plant, in `w = s^(1/q)`.
#[derive(Debug, Clone, PartialEq)]
pub struct CharPoly {
    /// Which controller.
    pub controller: Controller,
    /// The rational order the observer assumes.
    pub order: Order,
    /// The true plant (with its delay).
    pub plant: Plant,
    /// `w = s^(1/q)`: the least common denominator of `mu ~ p/q` and the plant's exponents.
    pub q: u32,
    /// `s^mu = w^mu_power` (`p q / q_mu`).
    pub mu_power: u32,
    /// The characteristic function `det M` in `s`, `r = s^mu` (and the formal plant `D`, `N`
    /// for a user plant) before substitution.
    pub in_s: SymPoly,
    /// Terms in ascending power of `w` (the delay-free polynomial: `P_0 + P_1`).
    pub terms: Vec<SymTerm>,
    compiled: Vec<CompiledCoefficient>,
    /// `P_0` (terms of `D`) and `P_1` (terms of `N`, multiplied by `e^{-tau s}`), for a delay.
    split: Option<[Vec<CompiledCoefficient>; 2]>,
    /// The terms of `P_1` (empty for a plant handled exactly).
    delayed: Vec<SymTerm>,
    /// Why the roots in `w` are not computed for this loop (`q > q_max`, or a degree beyond
    /// [`MAX_DEGREE`]); `None` when they can be. Such a loop is decided by the route in `s`.
    pub w_route_refused: Option<String>,
}

impl CharPoly {
    /// Derive for the paper's plant from the closed-loop block equations.
    ///
    /// ```
    /// use foadrc::{CharPoly, Controller, Order};
    /// let cp = CharPoly::derive(Controller::Ifadrc, Order::parse("0.8").unwrap());
    /// assert_eq!(cp.nominal_degree(), 14); // 2q + p
    /// ```
    pub fn derive(controller: Controller, order: Order) -> CharPoly {
        CharPoly::with_plant(controller, order, &Plant::paper(), u32::MAX)
            .expect("the paper's plant always derives")
    }

    /// Derive for a plant. `q` (the common denominator of `mu` and the plant's exponents, used
    /// exactly as typed) must not exceed [`MAX_Q`]; beyond `q_max` or a degree of [`MAX_DEGREE`]
    /// the roots in `w` are not computed ([`Self::w_route_refused`] says why) and the loop is
    /// decided by the route in `s`.
    ///
    /// ```
    /// use foadrc::model::Plant;
    /// use foadrc::{CharPoly, Controller, Order};
    /// let plant = Plant::parse("1/(s^1.5 + 3*s^0.5 + 4)").unwrap();
    /// let cp = CharPoly::with_plant(Controller::Ifadrc, Order::parse("0.8").unwrap(), &plant, 100).unwrap();
    /// assert_eq!(cp.q, 10); // lcm(5, 2)
    /// let beyond = CharPoly::with_plant(Controller::Ifadrc, Order::parse("0.8").unwrap(), &plant, 5).unwrap();
    /// assert!(beyond.w_route_refused.unwrap().contains("q_max = 5"));
    /// ```
    pub fn with_plant(
        controller: Controller,
        order: Order,
        plant: &Plant,
        q_max: u32,
    ) -> Result<CharPoly> {
        Self::build(controller, order, plant, q_max, false)
    }

    /// Like [`Self::with_plant`], but always through the formal plant row, so that the two parts
    /// `P_0` (terms of `D`) and `P_1` (terms of `N`) are available ([`Self::numeric_parts`]) even
    /// for the paper's plant: the loop broken at the plant input is `L = e^{-tau s} P_1 / P_0`.
    pub fn with_plant_split(
        controller: Controller,
        order: Order,
        plant: &Plant,
        q_max: u32,
    ) -> Result<CharPoly> {
        Self::build(controller, order, plant, q_max, true)
    }

    fn build(
        controller: Controller,
        order: Order,
        plant: &Plant,
        q_max: u32,
        formal: bool,
    ) -> Result<CharPoly> {
        let q64 = lcm(order.q as u64, plant.common_denominator());
        if let Some((power, needed)) = plant.exponent_beyond(order.q as u64, MAX_Q) {
            return Err(Error::InvalidParameter {
                name: "plant",
                value: format!(
                    "{} (exponent s^{power} with mu ~ {}/{} needs w = s^(1/{needed}))",
                    plant.text, order.p, order.q
                ),
                expected: "exponents whose denominators and mu's have a least common multiple q <= 1000000 (round the exponent to fewer decimals)",
            });
        }
        let mut w_route_refused = plant
            .exponent_beyond(order.q as u64, q_max as u64)
            .map(|(power, needed)| {
                format!(
                    "the roots in w are computed for q <= q_max = {q_max}; the exponent s^{power} with mu ~ {}/{} needs w = s^(1/{needed}) (raise --q-max, or use the route in s)",
                    order.p, order.q
                )
            });
        let q = q64 as u32;
        let mu_power = order.p * (q / order.q);
        let exact = plant.symbolic().filter(|_| plant.delay == 0.0 && !formal);
        let (in_s, terms, split, delayed) = match exact {
            Some(equation) => {
                let in_s = closed_loop_with(controller, equation).characteristic();
                let terms: Vec<SymTerm> = in_s
                    .substitute_w(mu_power, q)
                    .into_iter()
                    .map(|(power, c)| SymTerm {
                        power,
                        coefficient: Coefficient::Exact(c),
                    })
                    .collect();
                (in_s, terms, None, vec![])
            }
            None => {
                let in_s = closed_loop_with(controller, Plant::formal_equation()).characteristic();
                let [free, delayed] = expand_formal(&in_s, plant, q, mu_power)?;
                let mut merged: BTreeMap<u32, RealPoly> = BTreeMap::new();
                for (power, poly) in free.iter().chain(&delayed) {
                    let slot = merged.entry(*power).or_default();
                    for (m, c) in poly.terms() {
                        slot.add(*m, *c);
                    }
                }
                let as_terms = |map: BTreeMap<u32, RealPoly>| -> Vec<SymTerm> {
                    map.into_iter()
                        .filter(|(_, c)| c.terms().next().is_some())
                        .map(|(power, c)| SymTerm {
                            power,
                            coefficient: Coefficient::Real(c),
                        })
                        .collect()
                };
                let delayed = as_terms(delayed);
                let split = [compile(&as_terms(free)), compile(&delayed)];
                (in_s, as_terms(merged), Some(split), delayed)
            }
        };
        let degree = terms.last().map(|t| t.power).unwrap_or(0);
        if degree > MAX_DEGREE && w_route_refused.is_none() {
            w_route_refused = Some(format!(
                "the roots in w are computed for degree <= {MAX_DEGREE}; this loop has degree {degree} in w = s^(1/{q}) (use the route in s)"
            ));
        }
        let compiled = compile(&terms);
        Ok(CharPoly {
            controller,
            order,
            plant: plant.clone(),
            q,
            mu_power,
            in_s,
            terms,
            compiled,
            split,
            delayed,
            w_route_refused,
        })
    }

    /// The terms of `P_1` in `P_0(w) + e^{-tau s} P_1(w)` (those of the plant's numerator), in
    /// ascending power; empty for a plant handled exactly in the symbolic engine.
    pub fn delayed_terms(&self) -> &[SymTerm] {
        &self.delayed
    }

    /// The highest power of `w` for generic parameters.
    pub fn nominal_degree(&self) -> u32 {
        self.terms.last().map(|t| t.power).unwrap_or(0)
    }

    /// Does the characteristic function have a delay factor (a quasi-polynomial)?
    pub fn has_delay(&self) -> bool {
        self.plant.delay > 0.0
    }

    /// The numeric polynomial at `params`, with coefficient magnitude bounds for rounding
    /// (for a delayed plant: the delay-free loop, `tau = 0`).
    pub fn numeric(&self, params: &Params) -> SparsePoly {
        let mut out = SparsePoly::default();
        self.numeric_into(params, &mut out);
        out
    }

    /// Like [`Self::numeric`], reusing the buffers of `out`.
    pub fn numeric_into(&self, params: &Params, out: &mut SparsePoly) {
        evaluate_into(&self.compiled, params, out);
    }

    /// Why the numeric polynomial at `params` cannot be trusted to decide a verdict (a
    /// coefficient that under- or overflows double precision, or a nominal leading coefficient
    /// that cancels within rounding), or `None`. A degree drop or a verdict from such numbers is
    /// not a property of the loop.
    ///
    /// ```
    /// use foadrc::{CharPoly, Controller, Order, Params};
    /// let cp = CharPoly::derive(Controller::Iadrc, Order::parse("0.8").unwrap());
    /// assert!(cp.precision_loss(&Params::paper()).is_none());
    /// // b0 = 1e-310 is subnormal: b0 K beta2 has lost most of its digits.
    /// let tiny = Params::with_omega_o(10.0, 1e-310, 1.0, 150.0, 400.0);
    /// assert!(cp.precision_loss(&tiny).unwrap().contains("underflows"));
    /// ```
    pub fn precision_loss(&self, params: &Params) -> Option<String> {
        range_loss(&self.compiled, params).or_else(|| {
            let [free, delayed] = self.split.as_ref()?;
            range_loss(free, params).or_else(|| range_loss(delayed, params))
        })
    }

    /// The two parts `(P_0, P_1)` of `P_0(w) + e^{-tau s} P_1(w)` at `params`; `None` for a
    /// plant handled exactly in the symbolic engine (no delay).
    pub fn numeric_parts(&self, params: &Params) -> Option<(SparsePoly, SparsePoly)> {
        let [free, delayed] = self.split.as_ref()?;
        let (mut p0, mut p1) = (SparsePoly::default(), SparsePoly::default());
        evaluate_into(free, params, &mut p0);
        evaluate_into(delayed, params, &mut p1);
        Some((p0, p1))
    }

    /// Human-readable form, grouped by power of `w` (highest first).
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        for (i, t) in self.terms.iter().rev().enumerate() {
            let sep = if i == 0 { "  " } else { "+ " };
            out.push_str(&format!("{sep}({}) * w^{}\n", t.coefficient, t.power));
        }
        out
    }
}

/// Expand `det M = D A + N B` (formal `D`, `N`) into powers of `w`: `[terms of D, terms of N]`.
fn expand_formal(
    in_s: &SymPoly,
    plant: &Plant,
    q: u32,
    mu_power: u32,
) -> Result<[BTreeMap<u32, RealPoly>; 2]> {
    let mut parts: [BTreeMap<u32, RealPoly>; 2] = Default::default();
    for (m, &c) in in_s.terms() {
        let (kd, kn) = (m[Var::PlantDen as usize], m[Var::PlantNum as usize]);
        let (side, part): (&[PlantTerm], usize) = match (kd, kn) {
            (1, 0) => (&plant.denominator, 0),
            (0, 1) => (&plant.numerator, 1),
            _ => {
                return Err(Error::System(format!(
                    "the characteristic function is not linear in the plant row (D^{kd} N^{kn})"
                )))
            }
        };
        let base = m[Var::S as usize] as u32 * q + m[Var::R as usize] as u32 * mu_power;
        let mut params: ParamMonomial = [0; 6];
        params.copy_from_slice(&m[PARAMS]);
        for t in side {
            let power = base
                + t.power
                    .in_w(q, mu_power)
                    .expect("q is a multiple of every exponent's denominator");
            let mut mono = params;
            match t.parameter {
                Some(PlantParameter::A0) => mono[0] += 1,
                Some(PlantParameter::B0) => mono[1] += 1,
                None => {}
            }
            parts[part]
                .entry(power)
                .or_default()
                .add(mono, c as f64 * t.coefficient);
        }
    }
    Ok(parts)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn order() -> Order {
        Order::parse("0.8").unwrap()
    }

    #[test]
    fn the_formal_path_agrees_with_the_exact_one() {
        // The paper's plant forced through the formal path (a zero delay is still "delayed").
        let params = Params::paper();
        let formal = Plant::paper().with_delay(1e-300).unwrap();
        for c in Controller::ALL {
            let exact = CharPoly::derive(c, order()).numeric(&params);
            let cp = CharPoly::with_plant(c, order(), &formal, 100).unwrap();
            let general = cp.numeric(&params);
            assert_eq!(exact.exponents(), general.exponents(), "{c}");
            for (a, b) in exact.coefficients().iter().zip(general.coefficients()) {
                assert!((a - b).abs() <= 1e-15 * a.abs(), "{c}: {a} vs {b}");
            }
            let (p0, p1) = cp.numeric_parts(&params).unwrap();
            for (e, c) in general.terms() {
                assert_eq!(p0.coefficient(e) + p1.coefficient(e), c);
            }
        }
    }

    #[test]
    fn a_user_plant_sets_q_and_the_degree() {
        let plant = Plant::parse("1/(14994*s^1.31 + 6009.5*s^0.97 + 1.69)").unwrap();
        let cp = CharPoly::with_plant(Controller::Ifadrc, order(), &plant, 100).unwrap();
        assert_eq!(cp.q, 100);
        assert_eq!(cp.mu_power, 80);
        // D (degree 131) times the IFESO's cofactor s^2 (200): 331.
        assert_eq!(cp.nominal_degree(), 331);
        assert!(cp.terms.iter().all(|t| t.coefficient.exact().is_none()));
        assert!(cp.w_route_refused.is_none());
        let cp = CharPoly::with_plant(Controller::Ifadrc, order(), &plant, 50).unwrap();
        let reason = cp.w_route_refused.unwrap();
        assert!(reason.contains("(131/100)"), "{reason}");
        let beyond = Plant::parse("1/(s^0.1234567 + 1)").unwrap();
        let e = CharPoly::with_plant(Controller::Ifadrc, order(), &beyond, 100).unwrap_err();
        assert!(e.to_string().contains("1000000"), "{e}");
    }

    #[test]
    fn integer_plants_stay_exact() {
        let plant = Plant::parse("2/(s^2 + 3*s + a0)").unwrap();
        let cp = CharPoly::with_plant(Controller::Iadrc, order(), &plant, 100).unwrap();
        assert!(cp.terms.iter().all(|t| t.coefficient.exact().is_some()));
        assert!(cp.numeric_parts(&Params::paper()).is_none());
    }
}
