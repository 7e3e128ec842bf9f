//! The true plant as data: a commensurate fractional-order transfer function `N(s)/D(s)`, with an
//! optional input delay `e^{-s tau}`, written by the user as an expression.
//!
//! `N` and `D` are sums of terms `coefficient * s^exponent`. A coefficient is a number, one of the
//! plant parameters `a0`, `b0`, named parameters (`k`, `T`: any identifier not taken, given a
//! value with `--set k=2.5`; see [`template`]), or a product of them (`2*a0`, `k*T`); an
//! exponent is a non-negative rational read *exactly* from a decimal (`1.31` is 131/100) or a
//! fraction (`3/2`), the name `mu`, the order the observer assumes, or a named parameter
//! (`s^alpha`). The default plant `b0/(s^mu + a0)` is the paper's.
//!
//! Grammar (spaces are ignored, `*` may be omitted between factors):
//!
//! ```text
//! plant    := product [ '/' group ]
//! product  := group { ['*'] group }
//! group    := '(' sum ')' [ '^' digits ] | term
//! sum      := [sign] product { sign product }
//! term     := factor { ['*'] factor }
//! factor   := number | 'a0' | 'b0' | name | 's' [ '^' exponent ]
//! exponent := digits ['.' digits] [ '/' digits ] | '(' exponent ')' | 'mu' | name
//! ```
//!
//! A product of factors (`k*(a*s^0.5 + 1)/((T1*s^0.7 + 1)*(T2*s + 1))`, `1/(s + 1)^3`) is
//! multiplied out exactly: exponents add as rationals and named factors collect (`T1*T2`); the
//! text is kept as written. A product that would add `mu` or a named exponent to another
//! power of `s` is refused (no single exponent stands for `s^(alpha + 1)`). After `/` the whole
//! denominator is one group: `1/((s + 1)*(s + 2))`, never `1/(s + 1)*(s + 2)`.
//!
//! The parser is total: any input gives a plant or an [`Error::Parse`] naming the column and what
//! was expected; input length, term count and exponent size are bounded, so no input can make it
//! loop or allocate without bound.

mod parse;
pub mod template;
mod terms;

pub use template::{
    check_name, exponent_value, parse_values, PlantTemplate, PlantValues, TemplatePower,
    TemplateTerm,
};

use super::blocks::{Equation, Signal};
use crate::error::{Error, Result};
use crate::format::number;
use crate::math::branch::principal_pow;
use crate::math::symbolic::vars::{a0, b0, r, s};
use crate::math::symbolic::{SymPoly, Var};
use crate::math::wpoly::SparsePoly;
use num_complex::Complex64;
use std::fmt;

/// The default plant, the paper's eq. 2: `b0 / (s^mu + a0)`.
pub const DEFAULT_PLANT: &str = "b0/(s^mu + a0)";

/// The label of the plant equation in messages.
const PLANT_LABEL: &str = "plant (eq. 2)";

/// Longest plant expression accepted (characters).
pub const MAX_PLANT_LEN: usize = 2000;
/// Most terms on either side of the fraction.
pub const MAX_PLANT_TERMS: usize = 40;
/// Largest exponent accepted (`s^20`).
pub const MAX_EXPONENT: u32 = 20;
/// Most digits of an exponent (numerator or denominator, decimals included).
pub(crate) const MAX_EXPONENT_DIGITS: usize = 9;

/// A plant parameter that may appear as a coefficient.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
pub enum PlantParameter {
    /// `a0`
    A0,
    /// `b0`
    B0,
}

impl PlantParameter {
    /// The printed name.
    pub fn name(self) -> &'static str {
        match self {
            PlantParameter::A0 => "a0",
            PlantParameter::B0 => "b0",
        }
    }
}

/// An exponent of `s`: an exact non-negative rational, or the observer's order `mu`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Power {
    /// `num / den` in lowest terms (`den >= 1`).
    Rational {
        /// Numerator.
        num: u32,
        /// Denominator.
        den: u32,
    },
    /// The order `mu` the observer assumes (the plant shares it).
    Mu,
}

impl Power {
    /// The exponent as a double, with `mu` for [`Power::Mu`].
    pub fn value(self, mu: f64) -> f64 {
        match self {
            Power::Rational { num, den } => num as f64 / den as f64,
            Power::Mu => mu,
        }
    }

    /// The exponent in units of `1/q` (`s^e = w^(e q)`), given `s^mu = w^mu_power`; `None` when
    /// `q` is not a multiple of the denominator.
    pub fn in_w(self, q: u32, mu_power: u32) -> Option<u32> {
        match self {
            Power::Rational { num, den } => (q % den == 0).then(|| num * (q / den)),
            Power::Mu => Some(mu_power),
        }
    }
}

impl fmt::Display for Power {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Power::Rational { num, den: 1 } => write!(f, "{num}"),
            Power::Rational { num, den } => write!(f, "({num}/{den})"),
            Power::Mu => f.write_str("mu"),
        }
    }
}

/// One term `coefficient * parameter * s^power`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct PlantTerm {
    /// The numeric factor (finite, nonzero).
    pub coefficient: f64,
    /// A plant parameter factor, if any.
    pub parameter: Option<PlantParameter>,
    /// The exponent of `s`.
    pub power: Power,
}

impl PlantTerm {
    /// The term's numeric coefficient at these plant parameters.
    pub fn value(&self, a0: f64, b0: f64) -> f64 {
        match self.parameter {
            None => self.coefficient,
            Some(PlantParameter::A0) => self.coefficient * a0,
            Some(PlantParameter::B0) => self.coefficient * b0,
        }
    }
}

/// A plant `N(s) e^{-s delay} / D(s)`.
///
/// ```
/// use foadrc::model::Plant;
/// let g = Plant::parse("1/(14994*s^1.31 + 6009.5*s^0.97 + 1.69)").unwrap();
/// assert_eq!(g.denominator.len(), 3);
/// assert_eq!(g.common_denominator(), 100); // 1.31 = 131/100, 0.97 = 97/100
/// assert!(Plant::parse("1/(s^ + 1)").unwrap_err().to_string().contains("column 7"));
/// ```
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Plant {
    /// The expression as given (trimmed).
    pub text: String,
    /// Terms of `N(s)`.
    pub numerator: Vec<PlantTerm>,
    /// Terms of `D(s)`.
    pub denominator: Vec<PlantTerm>,
    /// Input delay `tau` in seconds (`e^{-s tau}` on the plant input), `>= 0`.
    pub delay: f64,
    /// The values its named parameters were given (empty for a plant written with numbers).
    #[serde(skip_serializing_if = "PlantValues::is_empty")]
    pub params: PlantValues,
}

impl Default for Plant {
    fn default() -> Plant {
        Plant::paper()
    }
}

impl Plant {
    /// The paper's plant `b0 / (s^mu + a0)`, no delay.
    pub fn paper() -> Plant {
        static PAPER_PLANT: std::sync::OnceLock<Plant> = std::sync::OnceLock::new();
        PAPER_PLANT
            .get_or_init(|| Plant::parse(DEFAULT_PLANT).expect("the default plant parses"))
            .clone()
    }

    /// The high-frequency gain: the ratio of the leading coefficients (the terms of largest
    /// exponent) of `N` and `D` at `mu`, `a0`, `b0`, with the relative order `e_D - e_N` (so
    /// `G ~ gain / s^order` as `s -> infinity`). `b0/(s^mu + a0)` gives `(b0, mu)`,
    /// `2.5/(120 s^1.2 + 15 s^0.6 + 1)` gives `(2.5/120, 1.2)`.
    ///
    /// ```
    /// use foadrc::model::Plant;
    /// let g = Plant::parse("2.5/(120*s^1.2 + 15*s^0.6 + 1)").unwrap();
    /// let (gain, order) = g.high_frequency_gain(0.8, 10.0, 1.0);
    /// assert_eq!((gain, order), (2.5 / 120.0, 1.2));
    /// assert_eq!(Plant::paper().high_frequency_gain(0.8, 10.0, 2.0), (2.0, 0.8));
    /// ```
    pub fn high_frequency_gain(&self, mu: f64, a0: f64, b0: f64) -> (f64, f64) {
        let lead = |terms: &[PlantTerm]| -> (f64, f64) {
            terms
                .iter()
                .map(|t| (t.power.value(mu), t.value(a0, b0)))
                .fold((f64::NEG_INFINITY, 0.0), |best, (e, c)| {
                    if e > best.0 {
                        (e, c)
                    } else {
                        best
                    }
                })
        };
        let (en, cn) = lead(&self.numerator);
        let (ed, cd) = lead(&self.denominator);
        (cn / cd, ed - en)
    }

    /// Parse a plant expression (no delay; see [`Plant::with_delay`]); a named parameter is an
    /// error naming it (give values with [`Plant::parse_with`]).
    pub fn parse(text: &str) -> Result<Plant> {
        Plant::parse_with(text, &PlantValues::new())
    }

    /// Parse a plant expression with values for its named parameters (`--set`): every name
    /// needs a value and every value a name of the plant.
    ///
    /// ```
    /// use foadrc::model::{plant::PlantValues, Plant};
    /// let values = PlantValues::from([("k".to_string(), 2.5), ("alpha".to_string(), 1.2)]);
    /// let g = Plant::parse_with("k/(s^alpha + 1)", &values).unwrap();
    /// assert_eq!(g.common_denominator(), 5); // 1.2 = 6/5
    /// ```
    pub fn parse_with(text: &str, values: &PlantValues) -> Result<Plant> {
        PlantTemplate::parse(text)?.instantiate(values)
    }

    /// The plant a command's flags name: `text` with `values` for its named parameters, or the
    /// paper's plant without `--plant` (the default expression when values are given, so that a
    /// stray `--set` is refused by name). No delay.
    pub fn from_flags(text: Option<&str>, values: &PlantValues) -> Result<Plant> {
        match text {
            Some(t) => Plant::parse_with(t, values),
            None if values.is_empty() => Ok(Plant::paper()),
            None => Plant::parse_with(DEFAULT_PLANT, values),
        }
    }

    /// From coefficient / exponent lists, `N = sum c_k s^(e_k)`. Each exponent is read as the
    /// shortest decimal that rounds to it (`0.97` stays 97/100), so lists typed in a script mean
    /// what they say.
    ///
    /// ```
    /// use foadrc::model::Plant;
    /// let g = Plant::from_terms(&[(1.0, 0.0)], &[(1.0, 1.5), (3.0, 0.5), (4.0, 0.0)]).unwrap();
    /// let h = Plant::parse("1/(s^1.5 + 3*s^0.5 + 4)").unwrap();
    /// assert_eq!((&g.numerator, &g.denominator), (&h.numerator, &h.denominator));
    /// ```
    pub fn from_terms(numerator: &[(f64, f64)], denominator: &[(f64, f64)]) -> Result<Plant> {
        let side = |terms: &[(f64, f64)]| -> Result<String> {
            if terms.is_empty() {
                return Err(Error::invalid(
                    "plant",
                    "an empty term list",
                    "at least one (coefficient, exponent) pair on each side",
                ));
            }
            let mut text = String::new();
            for &(c, e) in terms {
                if !c.is_finite() {
                    return Err(Error::invalid("plant coefficient", c, "a finite number"));
                }
                if !(e.is_finite() && e >= 0.0) {
                    return Err(Error::invalid("plant exponent", e, "a finite number >= 0"));
                }
                let e = e + 0.0; // -0.0 prints as "-0"
                let magnitude = number(c.abs());
                let body = if e == 0.0 {
                    magnitude
                } else {
                    format!("{magnitude}*s^{e}")
                };
                match (text.is_empty(), c < 0.0) {
                    (true, false) => text.push_str(&body),
                    (true, true) => text.push_str(&format!("-{body}")),
                    (false, false) => text.push_str(&format!(" + {body}")),
                    (false, true) => text.push_str(&format!(" - {body}")),
                }
            }
            Ok(text)
        };
        let text = format!("({})/({})", side(numerator)?, side(denominator)?);
        Plant::parse(&text)
    }

    /// The same plant with an input delay `tau` (seconds, finite, `>= 0`).
    pub fn with_delay(mut self, tau: f64) -> Result<Plant> {
        if !(tau.is_finite() && tau >= 0.0) {
            return Err(Error::invalid(
                "delay",
                tau,
                "a finite delay >= 0 (seconds)",
            ));
        }
        self.delay = tau;
        Ok(self)
    }

    /// Is this the paper's plant `b0/(s^mu + a0)` without delay?
    pub fn is_paper(&self) -> bool {
        let paper = Plant::paper();
        self.delay == 0.0
            && self.numerator == paper.numerator
            && self.denominator == paper.denominator
    }

    /// Does the plant contain `mu` as an exponent?
    pub fn uses_mu(&self) -> bool {
        self.terms().any(|t| t.power == Power::Mu)
    }

    /// Does the plant contain the parameter `a0` or `b0` (`p`)?
    pub fn uses(&self, p: PlantParameter) -> bool {
        self.terms().any(|t| t.parameter == Some(p))
    }

    fn terms(&self) -> impl Iterator<Item = &PlantTerm> {
        self.numerator.iter().chain(&self.denominator)
    }

    /// The least common denominator of the rational exponents (1 if all are integers or `mu`).
    pub fn common_denominator(&self) -> u64 {
        self.terms().fold(1u64, |l, t| match t.power {
            Power::Rational { den, .. } => lcm(l, den as u64),
            Power::Mu => l,
        })
    }

    /// The first exponent at which the common denominator with `q0` exceeds `q_max`, and that
    /// common denominator; `None` when it never does.
    pub fn exponent_beyond(&self, q0: u64, q_max: u64) -> Option<(Power, u64)> {
        let mut l = q0;
        for t in self.terms() {
            if let Power::Rational { den, .. } = t.power {
                l = lcm(l, den as u64);
                if l > q_max {
                    return Some((t.power, l));
                }
            }
        }
        None
    }

    /// `D(w)` as a numeric polynomial in `w = s^(1/q)` at `a0`, `b0`, with `q` the least common
    /// denominator of the plant's exponents (and of `mu ~ mu_p/mu_q` when the plant uses `mu`).
    pub fn denominator_in_w(&self, mu_p: u32, mu_q: u32, a0: f64, b0: f64) -> (u32, SparsePoly) {
        let (q, _, den) = self.in_w(mu_p, mu_q, a0, b0);
        (q, den)
    }

    /// `(q, N(w), D(w))`: both sides as numeric polynomials in `w = s^(1/q)` at `a0`, `b0` (the
    /// delay is not part of them), `q` as in [`Self::denominator_in_w`].
    pub fn in_w(&self, mu_p: u32, mu_q: u32, a0: f64, b0: f64) -> (u32, SparsePoly, SparsePoly) {
        let mut q = self.common_denominator();
        if self.uses_mu() {
            q = lcm(q, mu_q as u64);
        }
        let q = q as u32;
        let mu_power = mu_p * (q / mu_q.max(1));
        let side = |side: &[PlantTerm]| {
            let mut terms: Vec<(u32, f64)> = Vec::new();
            for t in side {
                let e = t
                    .power
                    .in_w(q, mu_power)
                    .expect("q is a multiple of every denominator");
                match terms.iter_mut().find(|(f, _)| *f == e) {
                    Some((_, c)) => *c += t.value(a0, b0),
                    None => terms.push((e, t.value(a0, b0))),
                }
            }
            terms.retain(|(_, c)| *c != 0.0);
            SparsePoly::new(terms)
        };
        (q, side(&self.numerator), side(&self.denominator))
    }

    /// The plant equation `D y = N u + d` exactly in the symbolic engine, when every coefficient
    /// is an integer (times `a0` or `b0`) and every exponent an integer or `mu`; `None` otherwise.
    /// The delay is not part of it.
    pub fn symbolic(&self) -> Option<Equation> {
        let side = |terms: &[PlantTerm]| -> Option<SymPoly> {
            let mut sum = SymPoly::zero();
            for t in terms {
                let c = t.coefficient;
                if c.fract() != 0.0 || c.abs() > 9.007_199_254_740_992e15 {
                    return None;
                }
                let mut term = SymPoly::constant(c as i128);
                term = match t.parameter {
                    Some(PlantParameter::A0) => term * a0(),
                    Some(PlantParameter::B0) => term * b0(),
                    None => term,
                };
                term = match t.power {
                    Power::Mu => term * r(),
                    Power::Rational { num, den: 1 } => term * s().pow(num),
                    Power::Rational { .. } => return None,
                };
                sum = sum + term;
            }
            Some(sum)
        };
        let (den, num) = (side(&self.denominator)?, side(&self.numerator)?);
        Some(Equation::new(
            PLANT_LABEL,
            den * Signal::Y,
            num * Signal::U + Signal::D,
        ))
    }

    /// The plant row every loop of this plant is built with: the paper's eq. 2 for the paper's
    /// plant, the exact [`Self::symbolic`] equation when there is one and no delay, otherwise the
    /// formal [`Self::formal_equation`] (evaluate with the plant's `N`, `D`).
    pub fn equation(&self) -> Equation {
        if self.is_paper() {
            return super::loops::plant_equation();
        }
        self.symbolic()
            .filter(|_| self.delay == 0.0)
            .unwrap_or_else(Plant::formal_equation)
    }

    /// The plant equation with formal symbols, `D y = N u + d`, for any plant.
    pub fn formal_equation() -> Equation {
        Equation::new(
            PLANT_LABEL,
            SymPoly::var(Var::PlantDen) * Signal::Y,
            SymPoly::var(Var::PlantNum) * Signal::U + Signal::D,
        )
    }

    /// `N(s) e^{-s tau}` and `D(s)` at complex `s` (principal branch of every power).
    pub fn eval(&self, s: Complex64, mu: f64, a0: f64, b0: f64) -> (Complex64, Complex64) {
        let side = |terms: &[PlantTerm]| -> Complex64 {
            terms
                .iter()
                .map(|t| {
                    let c = t.value(a0, b0);
                    match t.power {
                        Power::Rational { num: 0, .. } => Complex64::new(c, 0.0),
                        p => c * principal_pow(s, p.value(mu)),
                    }
                })
                .sum()
        };
        let delay = if self.delay > 0.0 {
            (-s * self.delay).exp()
        } else {
            Complex64::new(1.0, 0.0)
        };
        (side(&self.numerator) * delay, side(&self.denominator))
    }

    /// `N(s)` and `D(s)` without the delay as sums of `(c, beta)`, the terms `c s^beta` at
    /// these parameters (`beta = 0` for a constant), as [`Self::eval`] evaluates them.
    pub fn power_terms(&self, mu: f64, a0: f64, b0: f64) -> [Vec<(f64, f64)>; 2] {
        let side = |terms: &[PlantTerm]| {
            terms
                .iter()
                .map(|t| match t.power {
                    Power::Rational { num: 0, .. } => (t.value(a0, b0), 0.0),
                    p => (t.value(a0, b0), p.value(mu)),
                })
                .collect()
        };
        [side(&self.numerator), side(&self.denominator)]
    }

    /// The frequency response `G(s) = N(s) e^{-s tau} / D(s)`.
    pub fn response(&self, s: Complex64, mu: f64, a0: f64, b0: f64) -> Complex64 {
        let (n, d) = self.eval(s, mu, a0, b0);
        n / d
    }
}

impl fmt::Display for Plant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)?;
        if self.delay > 0.0 {
            write!(f, " with input delay {} s", number(self.delay))?;
        }
        Ok(())
    }
}

impl std::str::FromStr for Plant {
    type Err = Error;
    fn from_str(s: &str) -> Result<Plant> {
        Plant::parse(s)
    }
}

fn gcd(mut a: u64, mut b: u64) -> u64 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

/// Least common multiple, saturating at `u64::MAX`.
pub(crate) fn lcm(a: u64, b: u64) -> u64 {
    if a == 0 || b == 0 {
        return 0;
    }
    (a / gcd(a, b)).saturating_mul(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_power_of_a_name_says_only_s_takes_one() {
        for (text, hint) in [("1/(x^1.6 + 1)", "x*s^1.6"), ("k/T^2", "T*s^2")] {
            let e = Plant::parse(text).unwrap_err().to_string();
            assert!(
                e.contains("only s takes an exponent") && e.contains(hint),
                "{e}"
            );
        }
    }

    fn r(num: u32, den: u32) -> Power {
        Power::Rational { num, den }
    }

    #[test]
    fn the_default_plant() {
        let g = Plant::paper();
        assert_eq!(g.numerator.len(), 1);
        assert_eq!(g.numerator[0].parameter, Some(PlantParameter::B0));
        assert_eq!(g.numerator[0].power, r(0, 1));
        assert_eq!(g.denominator[0].power, Power::Mu);
        assert_eq!(g.denominator[1].parameter, Some(PlantParameter::A0));
        assert!(g.is_paper());
        assert!(!g.clone().with_delay(0.1).unwrap().is_paper());
    }

    #[test]
    fn exponents_are_exact() {
        let g = Plant::parse("1/(14994*s^1.31 + 6009.5*s^0.97 + 1.69)").unwrap();
        assert_eq!(g.denominator[0].power, r(131, 100));
        assert_eq!(g.denominator[1].power, r(97, 100));
        assert_eq!(g.denominator[1].coefficient, 6009.5);
        let h = Plant::parse("(2s^(1/2) + 1)/(s^3/2 + 3 s^0.5 + 4)").unwrap();
        assert_eq!(h.numerator[0].power, r(1, 2));
        assert_eq!(h.denominator[0].power, r(3, 2));
        assert_eq!(h.denominator[1].power, r(1, 2));
        assert_eq!(h.common_denominator(), 2);
        let k = Plant::parse("1/s^1/(s + 1)");
        assert!(k.is_err(), "two divisions");
        let m = Plant::parse("2.5/(s - 10)").unwrap();
        assert_eq!(m.denominator[1].coefficient, -10.0);
    }

    #[test]
    fn like_terms_merge() {
        let g = Plant::parse("1/(s + 2*s + 1 - 1 + a0)").unwrap();
        assert_eq!(g.denominator.len(), 2);
        assert_eq!(g.denominator[0].coefficient, 3.0);
    }

    #[test]
    fn rejections_name_the_column() {
        for (text, column, what) in [
            ("", 1, "empty"),
            ("1/(s^ + 1)", 7, "expected an exponent"),
            ("1/(s^0.8 + K)", 12, "controller parameter"),
            ("1/(s^-1 + 1)", 6, ">= 0"),
            ("1/(s^0.8 + 1", 13, "expected ')'"),
            ("1/(x + 1)", 4, "unknown name"),
            ("1/(s^21 + 1)", 6, "largest"),
            ("1/(s^0.1234567891 + 1)", 6, "digits"),
            ("1/(s s + 1)", 6, "twice"),
            ("1/(1 - 1)", 1, "denominator is zero"),
            ("1/(s^0.8 + 1) x", 15, "unexpected"),
            ("1/(s^0.5 + 1é)", 13, "unexpected character"),
            ("1/(2e+ s)", 5, "exponent of ten"),
            ("1/(s^(1/0))", 8, "division by zero"),
            ("1/(s*)", 6, "expected a number"),
            ("1/(1e400*s + 1)", 4, "overflows"),
        ] {
            let e = Plant::parse(text).unwrap_err().to_string();
            assert!(
                e.contains(&format!("column {column}:")) && e.contains(what),
                "{text:?}: {e}"
            );
        }
    }

    #[test]
    fn evaluation_on_the_principal_branch() {
        let g = Plant::parse("(2*s^0.5 + 1)/(s^1.5 + 3*s^0.5 + 4)")
            .unwrap()
            .with_delay(0.25)
            .unwrap();
        let s = Complex64::new(0.0, 2.0);
        let r = principal_pow(s, 0.5);
        let expected =
            (2.0 * r + 1.0) * (-s * 0.25).exp() / (principal_pow(s, 1.5) + 3.0 * r + 4.0);
        assert!((g.response(s, 0.8, 10.0, 1.0) - expected).norm() < 1e-15);
        assert!(Plant::paper().with_delay(-1.0).is_err());
        assert!(Plant::paper().with_delay(f64::NAN).is_err());
    }

    #[test]
    fn from_lists_reads_the_shortest_decimal() {
        let g = Plant::from_terms(
            &[(1.0, 0.0)],
            &[(14994.0, 1.31), (6009.5, 0.97), (1.69, 0.0)],
        )
        .unwrap();
        assert_eq!(g.denominator[0].power, r(131, 100));
        assert!(Plant::from_terms(&[], &[(1.0, 1.0)]).is_err());
        assert!(Plant::from_terms(&[(f64::NAN, 0.0)], &[(1.0, 1.0)]).is_err());
        assert!(Plant::from_terms(&[(1.0, -0.5)], &[(1.0, 1.0)]).is_err());
    }
}
