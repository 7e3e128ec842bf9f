//! Exact multivariate polynomials with integer coefficients in the Laplace operators `s`,
//! `r = s^mu` and the loop parameters `a0 b0 b K beta1 beta2`.
//!
//! This is the algebra the block-equation engine ([`crate::model`]) works in: every entry of an
//! interconnection matrix is a [`SymPoly`], determinants are exact, and the result can be printed
//! (for people and for a CAS: only names, integers, `+ - * ( ) ^`), parsed back, compared term by
//! term, and evaluated numerically.

use crate::error::{Error, Result};
use num_complex::Complex64;
use std::collections::BTreeMap;
use std::fmt;
use std::ops::{Add, Mul, Neg, Sub};

/// The variables a [`SymPoly`] can contain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Var {
    /// The Laplace variable `s`.
    S,
    /// The fractional operator `r = s^mu` (principal branch).
    R,
    /// Plant pole parameter `a0` in `b0 / (s^mu + a0)`.
    A0,
    /// Plant gain `b0`.
    B0,
    /// Controller's model of the plant gain, `b`.
    B,
    /// Proportional gain `K` in `u0 = K (v - z1)`.
    K,
    /// Observer gain `beta1` (= `2 omega_o` in the paper).
    Beta1,
    /// Observer gain `beta2` (= `omega_o^2` in the paper).
    Beta2,
    /// A user plant's denominator `D(s)`, a formal symbol (the model layer's `Plant`).
    PlantDen,
    /// A user plant's numerator `N(s)` (with its delay factor), a formal symbol.
    PlantNum,
}

/// Number of variables in a monomial.
pub const NVARS: usize = 10;

/// Index range of the six loop parameters in a [`Monomial`].
pub const PARAMS: std::ops::Range<usize> = 2..8;

impl Var {
    /// All variables in monomial order.
    pub const ALL: [Var; NVARS] = [
        Var::S,
        Var::R,
        Var::A0,
        Var::B0,
        Var::B,
        Var::K,
        Var::Beta1,
        Var::Beta2,
        Var::PlantDen,
        Var::PlantNum,
    ];

    /// The printed name.
    pub fn name(self) -> &'static str {
        match self {
            Var::S => "s",
            Var::R => "r",
            Var::A0 => "a0",
            Var::B0 => "b0",
            Var::B => "b",
            Var::K => "K",
            Var::Beta1 => "beta1",
            Var::Beta2 => "beta2",
            Var::PlantDen => "D",
            Var::PlantNum => "N",
        }
    }

    fn from_name(name: &str) -> Option<Var> {
        Var::ALL.into_iter().find(|v| v.name() == name)
    }
}

/// Exponents of the variables, indexed like [`Var::ALL`].
pub type Monomial = [u8; NVARS];

/// A polynomial with `i128` coefficients in the variables [`Var`].
#[derive(Debug, Clone, PartialEq, Eq, Default, Hash)]
pub struct SymPoly {
    terms: BTreeMap<Monomial, i128>,
}

/// Numeric values of the six loop parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamValues {
    /// `a0`
    pub a0: f64,
    /// `b0`
    pub b0: f64,
    /// `b`
    pub b: f64,
    /// `K`
    pub k: f64,
    /// `beta1`
    pub beta1: f64,
    /// `beta2`
    pub beta2: f64,
}

impl ParamValues {
    fn by_index(&self, i: usize) -> f64 {
        match i {
            2 => self.a0,
            3 => self.b0,
            4 => self.b,
            5 => self.k,
            6 => self.beta1,
            7 => self.beta2,
            _ => f64::NAN, // s, r and the formal plant are not parameters
        }
    }
}

impl SymPoly {
    /// The zero polynomial.
    pub fn zero() -> Self {
        Self::default()
    }

    /// An integer constant.
    pub fn constant(c: i128) -> Self {
        let mut p = Self::zero();
        if c != 0 {
            p.terms.insert([0; NVARS], c);
        }
        p
    }

    /// The single variable `v`.
    pub fn var(v: Var) -> Self {
        let mut m = [0u8; NVARS];
        m[v as usize] = 1;
        let mut p = Self::zero();
        p.terms.insert(m, 1);
        p
    }

    /// Is this the zero polynomial?
    pub fn is_zero(&self) -> bool {
        self.terms.is_empty()
    }

    /// Iterate over `(monomial, coefficient)` in ascending monomial order.
    pub fn terms(&self) -> impl Iterator<Item = (&Monomial, &i128)> {
        self.terms.iter()
    }

    /// Number of monomials.
    pub fn len(&self) -> usize {
        self.terms.len()
    }

    /// True when there are no monomials.
    pub fn is_empty(&self) -> bool {
        self.terms.is_empty()
    }

    fn add_term(&mut self, m: Monomial, c: i128) {
        if c == 0 {
            return;
        }
        let entry = self.terms.entry(m).or_insert(0);
        *entry += c;
        if *entry == 0 {
            self.terms.remove(&m);
        }
    }

    /// `self^n` for a small integer power.
    pub fn pow(&self, n: u32) -> Self {
        let mut out = Self::constant(1);
        for _ in 0..n {
            out = &out * self;
        }
        out
    }

    /// Does the polynomial contain variable `v`?
    pub fn contains(&self, v: Var) -> bool {
        self.terms.keys().any(|m| m[v as usize] > 0)
    }

    /// Group by powers of `w` after substituting `s = w^q`, `r = w^p`.
    ///
    /// Returns `(power, coefficient)` pairs in ascending power, each coefficient free of `s`, `r`.
    pub fn substitute_w(&self, p: u32, q: u32) -> Vec<(u32, SymPoly)> {
        let mut groups: BTreeMap<u32, SymPoly> = BTreeMap::new();
        for (m, &c) in &self.terms {
            let power = m[Var::S as usize] as u32 * q + m[Var::R as usize] as u32 * p;
            let mut rest = *m;
            rest[Var::S as usize] = 0;
            rest[Var::R as usize] = 0;
            groups.entry(power).or_default().add_term(rest, c);
        }
        groups.into_iter().filter(|(_, c)| !c.is_zero()).collect()
    }

    /// Group by monomials in `(s, r, D, N)` (the operators and the formal plant):
    /// `(exp_s, exp_r, exp_D, exp_N) -> coefficient in the parameters`.
    pub fn by_operator_and_plant(&self) -> BTreeMap<[u8; 4], SymPoly> {
        let mut groups: BTreeMap<[u8; 4], SymPoly> = BTreeMap::new();
        for (m, &c) in &self.terms {
            let (d, n) = (Var::PlantDen as usize, Var::PlantNum as usize);
            let key = [m[Var::S as usize], m[Var::R as usize], m[d], m[n]];
            let mut rest = *m;
            for i in [Var::S as usize, Var::R as usize, d, n] {
                rest[i] = 0;
            }
            groups.entry(key).or_default().add_term(rest, c);
        }
        groups
    }

    /// Evaluate a parameter-only polynomial (no `s`, `r`).
    pub fn eval_params(&self, v: &ParamValues) -> f64 {
        self.terms
            .iter()
            .map(|(m, &c)| {
                debug_assert!(
                    m[0] == 0 && m[1] == 0,
                    "eval_params on a polynomial with s or r"
                );
                let mut t = c as f64;
                for i in PARAMS {
                    if m[i] > 0 {
                        t *= v.by_index(i).powi(m[i] as i32);
                    }
                }
                t
            })
            .sum()
    }

    /// Evaluate at complex `s` and `r` (the caller chooses the branch of `r = s^mu`).
    ///
    /// A formal plant symbol (`D`, `N`) evaluates to NaN: use [`Self::eval_with_plant`].
    pub fn eval(&self, s: Complex64, r: Complex64, v: &ParamValues) -> Complex64 {
        let nan = Complex64::new(f64::NAN, f64::NAN);
        self.eval_with_plant(s, r, (nan, nan), v)
    }

    /// Evaluate at complex `s`, `r` and the values `(D, N)` of the formal plant symbols.
    pub fn eval_with_plant(
        &self,
        s: Complex64,
        r: Complex64,
        (den, num): (Complex64, Complex64),
        v: &ParamValues,
    ) -> Complex64 {
        self.terms
            .iter()
            .map(|(m, &c)| {
                let mut t = c as f64;
                for i in PARAMS {
                    if m[i] > 0 {
                        t *= v.by_index(i).powi(m[i] as i32);
                    }
                }
                let mut z = Complex64::new(t, 0.0) * s.powi(m[0] as i32) * r.powi(m[1] as i32);
                if m[Var::PlantDen as usize] > 0 {
                    z *= den.powi(m[Var::PlantDen as usize] as i32);
                }
                if m[Var::PlantNum as usize] > 0 {
                    z *= num.powi(m[Var::PlantNum as usize] as i32);
                }
                z
            })
            .sum()
    }

    /// The gcd of the integer coefficients, with the sign of the last (highest) monomial.
    pub fn content(&self) -> i128 {
        let mut g: i128 = 0;
        for &c in self.terms.values() {
            g = gcd_i128(g, c);
        }
        match self.terms.values().next_back() {
            Some(&c) if c < 0 => -g,
            _ => g,
        }
    }

    /// Divide every coefficient by an integer that divides all of them exactly.
    pub fn div_exact(&self, d: i128) -> SymPoly {
        let mut out = SymPoly::zero();
        for (m, &c) in &self.terms {
            debug_assert!(c % d == 0);
            out.add_term(*m, c / d);
        }
        out
    }

    /// Parse an expression in `s r a0 b0 b K beta1 beta2`, integers, `+ - * ( ) ^`.
    ///
    /// ```
    /// use foadrc::math::symbolic::SymPoly;
    /// let p = SymPoly::parse("(a0 + b)^2 - 2*a0*b").unwrap();
    /// assert_eq!(p, SymPoly::parse("a0^2 + b^2").unwrap());
    /// ```
    pub fn parse(text: &str) -> Result<SymPoly> {
        let tokens = tokenize(text)?;
        let mut parser = Parser {
            tokens: &tokens,
            pos: 0,
            text,
        };
        let p = parser.expr()?;
        if parser.pos != tokens.len() {
            return Err(parser.error("unexpected trailing input"));
        }
        Ok(p)
    }
}

fn gcd_i128(a: i128, b: i128) -> i128 {
    let (mut a, mut b) = (a.abs(), b.abs());
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

impl Add for &SymPoly {
    type Output = SymPoly;
    fn add(self, rhs: &SymPoly) -> SymPoly {
        let mut out = self.clone();
        for (m, &c) in &rhs.terms {
            out.add_term(*m, c);
        }
        out
    }
}

impl Sub for &SymPoly {
    type Output = SymPoly;
    fn sub(self, rhs: &SymPoly) -> SymPoly {
        let mut out = self.clone();
        for (m, &c) in &rhs.terms {
            out.add_term(*m, -c);
        }
        out
    }
}

impl Mul for &SymPoly {
    type Output = SymPoly;
    fn mul(self, rhs: &SymPoly) -> SymPoly {
        let mut out = SymPoly::zero();
        for (ma, &ca) in &self.terms {
            for (mb, &cb) in &rhs.terms {
                let mut m = [0u8; NVARS];
                for i in 0..NVARS {
                    m[i] = ma[i] + mb[i];
                }
                out.add_term(m, ca * cb);
            }
        }
        out
    }
}

impl Neg for &SymPoly {
    type Output = SymPoly;
    fn neg(self) -> SymPoly {
        let mut out = SymPoly::zero();
        for (m, &c) in &self.terms {
            out.add_term(*m, -c);
        }
        out
    }
}

macro_rules! owned_ops {
    ($($tr:ident $f:ident),*) => {$(
        impl $tr for SymPoly {
            type Output = SymPoly;
            fn $f(self, rhs: SymPoly) -> SymPoly { (&self).$f(&rhs) }
        }
        impl $tr<&SymPoly> for SymPoly {
            type Output = SymPoly;
            fn $f(self, rhs: &SymPoly) -> SymPoly { (&self).$f(rhs) }
        }
        impl $tr<SymPoly> for &SymPoly {
            type Output = SymPoly;
            fn $f(self, rhs: SymPoly) -> SymPoly { self.$f(&rhs) }
        }
    )*};
}
owned_ops!(Add add, Sub sub, Mul mul);

impl Neg for SymPoly {
    type Output = SymPoly;
    fn neg(self) -> SymPoly {
        -(&self)
    }
}

impl From<i128> for SymPoly {
    fn from(c: i128) -> Self {
        SymPoly::constant(c)
    }
}

fn fmt_monomial(m: &Monomial) -> String {
    let mut parts = Vec::new();
    for (i, &e) in m.iter().enumerate() {
        match e {
            0 => {}
            1 => parts.push(Var::ALL[i].name().to_string()),
            _ => parts.push(format!("{}^{}", Var::ALL[i].name(), e)),
        }
    }
    parts.join("*")
}

impl fmt::Display for SymPoly {
    /// Highest monomials first; `0` for the zero polynomial. Only names, integers, `+ - * ^`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.terms.is_empty() {
            return write!(f, "0");
        }
        let mut first = true;
        for (m, &c) in self.terms.iter().rev() {
            let mono = fmt_monomial(m);
            let mag = c.unsigned_abs();
            let body = match (mono.is_empty(), mag) {
                (true, _) => mag.to_string(),
                (false, 1) => mono,
                (false, _) => format!("{mag}*{mono}"),
            };
            match (first, c < 0) {
                (true, false) => write!(f, "{body}")?,
                (true, true) => write!(f, "-{body}")?,
                (false, false) => write!(f, " + {body}")?,
                (false, true) => write!(f, " - {body}")?,
            }
            first = false;
        }
        Ok(())
    }
}

/// Shorthands for building expressions: `s() * z1`, `beta1() + k()`...
pub mod vars {
    use super::{SymPoly, Var};
    /// `s`
    pub fn s() -> SymPoly {
        SymPoly::var(Var::S)
    }
    /// `r = s^mu`
    pub fn r() -> SymPoly {
        SymPoly::var(Var::R)
    }
    /// `a0`
    pub fn a0() -> SymPoly {
        SymPoly::var(Var::A0)
    }
    /// `b0`
    pub fn b0() -> SymPoly {
        SymPoly::var(Var::B0)
    }
    /// `b`
    pub fn b() -> SymPoly {
        SymPoly::var(Var::B)
    }
    /// `K`
    pub fn k() -> SymPoly {
        SymPoly::var(Var::K)
    }
    /// `beta1`
    pub fn beta1() -> SymPoly {
        SymPoly::var(Var::Beta1)
    }
    /// `beta2`
    pub fn beta2() -> SymPoly {
        SymPoly::var(Var::Beta2)
    }
    /// The constant `c`.
    pub fn c(c: i128) -> SymPoly {
        SymPoly::constant(c)
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Token {
    Num(i128),
    Name(String),
    Op(char),
}

fn tokenize(text: &str) -> Result<Vec<Token>> {
    let mut out = Vec::new();
    let chars: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit() {
            let start = i;
            while i < chars.len() && chars[i].is_ascii_digit() {
                i += 1;
            }
            let s: String = chars[start..i].iter().collect();
            let n = s.parse().map_err(|_| Error::Parse {
                name: "expression",
                input: text.to_string(),
                reason: format!("integer {s} too large"),
            })?;
            out.push(Token::Num(n));
        } else if c.is_ascii_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            out.push(Token::Name(chars[start..i].iter().collect()));
        } else if "+-*^()".contains(c) {
            out.push(Token::Op(c));
            i += 1;
        } else {
            return Err(Error::Parse {
                name: "expression",
                input: text.to_string(),
                reason: format!("unexpected character {c:?}"),
            });
        }
    }
    Ok(out)
}

struct Parser<'a> {
    tokens: &'a [Token],
    pos: usize,
    text: &'a str,
}

impl Parser<'_> {
    fn error(&self, reason: &str) -> Error {
        Error::Parse {
            name: "expression",
            input: self.text.to_string(),
            reason: format!("{reason} at token {}", self.pos + 1),
        }
    }
    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.pos)
    }
    fn eat(&mut self, op: char) -> bool {
        if self.peek() == Some(&Token::Op(op)) {
            self.pos += 1;
            true
        } else {
            false
        }
    }
    fn expr(&mut self) -> Result<SymPoly> {
        let mut acc = self.term()?;
        loop {
            if self.eat('+') {
                acc = acc + self.term()?;
            } else if self.eat('-') {
                acc = acc - self.term()?;
            } else {
                return Ok(acc);
            }
        }
    }
    fn term(&mut self) -> Result<SymPoly> {
        let mut acc = self.unary()?;
        while self.eat('*') {
            acc = acc * self.unary()?;
        }
        Ok(acc)
    }
    fn unary(&mut self) -> Result<SymPoly> {
        if self.eat('-') {
            return Ok(-self.unary()?);
        }
        if self.eat('+') {
            return self.unary();
        }
        self.power()
    }
    fn power(&mut self) -> Result<SymPoly> {
        let base = self.atom()?;
        if self.eat('^') {
            match self.peek().cloned() {
                Some(Token::Num(n)) if (0..=64).contains(&n) => {
                    self.pos += 1;
                    Ok(base.pow(n as u32))
                }
                _ => Err(self.error("expected a small non-negative integer exponent")),
            }
        } else {
            Ok(base)
        }
    }
    fn atom(&mut self) -> Result<SymPoly> {
        match self.peek().cloned() {
            Some(Token::Num(n)) => {
                self.pos += 1;
                Ok(SymPoly::constant(n))
            }
            Some(Token::Name(name)) => {
                self.pos += 1;
                Var::from_name(&name)
                    .map(SymPoly::var)
                    .ok_or_else(|| self.error(&format!("unknown name {name:?}")))
            }
            Some(Token::Op('(')) => {
                self.pos += 1;
                let e = self.expr()?;
                if !self.eat(')') {
                    return Err(self.error("expected ')'"));
                }
                Ok(e)
            }
            _ => Err(self.error("expected a number, a name or '('")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::vars::*;
    use super::*;

    #[test]
    fn arithmetic_and_display_roundtrip() {
        let p = (a0() + b()) * (a0() - b()) + c(3) * beta1().pow(2) - k();
        let text = p.to_string();
        assert_eq!(SymPoly::parse(&text).unwrap(), p);
        assert_eq!(SymPoly::parse("a0^2 - b^2 + 3*beta1^2 - K").unwrap(), p);
        assert!((&p - &p).is_zero());
        assert_eq!(SymPoly::zero().to_string(), "0");
    }

    #[test]
    fn parse_errors_are_reported() {
        for bad in ["a0 +", "x1", "(a0", "a0 ^ b", "a0 $ b", "a0 b"] {
            assert!(SymPoly::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn substitution_groups_powers_of_w() {
        // s^2 r + s r -> w^(2q+p) + w^(q+p)
        let p = s().pow(2) * r() * b() + s() * r() * k() + c(7);
        let g = p.substitute_w(4, 5);
        let powers: Vec<u32> = g.iter().map(|(e, _)| *e).collect();
        assert_eq!(powers, vec![0, 9, 14]);
        assert_eq!(g[2].1, b());
    }

    #[test]
    fn evaluation_matches_hand_value() {
        let p = s() * r() * b() + a0() * c(2);
        let v = ParamValues {
            a0: 3.0,
            b0: 1.0,
            b: 0.5,
            k: 1.0,
            beta1: 1.0,
            beta2: 1.0,
        };
        let z = p.eval(Complex64::new(1.0, 1.0), Complex64::new(0.0, 2.0), &v);
        // (1+i)(2i)(0.5) + 6 = (i - 1) + 6
        assert!((z - Complex64::new(5.0, 1.0)).norm() < 1e-15);
    }
}
