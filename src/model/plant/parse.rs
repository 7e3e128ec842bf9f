//! The plant expression's parser: text to the terms of a [`PlantTemplate`], named parameters
//! kept as symbols (the grammar is in the [module doc](super)).

use super::terms::{push_term, TemplatePower, TemplateTerm, RESERVED};
use super::{gcd, PlantParameter, Power, MAX_EXPONENT, MAX_EXPONENT_DIGITS, MAX_PLANT_LEN};
use crate::error::{Error, Result};

pub(super) struct Parser<'a> {
    text: &'a str,
    bytes: &'a [u8],
    pos: usize,
    /// Named parameters in order of first appearance, with that byte position.
    names: Vec<(String, usize)>,
}

/// Numerator, denominator and named parameters (name, kind) of a parsed expression.
pub(super) type ParsedTemplate = (Vec<TemplateTerm>, Vec<TemplateTerm>, Vec<(String, usize)>);

const EXPECTED_PLANT: &str =
    "N/D with N, D sums of coefficient*s^exponent, e.g. \"1/(s^1.5 + 3*s^0.5 + 4)\"";

impl<'a> Parser<'a> {
    /// The whole expression as a template's parts: numerator, denominator and the named
    /// parameters with their kinds.
    pub(super) fn template(text: &'a str) -> Result<ParsedTemplate> {
        let mut parser = Parser::new(text)?;
        let (numerator, denominator) = parser.plant()?;
        Ok((numerator, denominator, parser.names))
    }

    /// The exact exponent a parameter's value stands for (`1.2` is 6/5: the shortest decimal
    /// that rounds to the double), or why it cannot be one.
    pub(super) fn exponent_value(value: f64) -> std::result::Result<Power, String> {
        if !(value.is_finite() && value >= 0.0) {
            return Err("an exponent must be a finite number >= 0".into());
        }
        let text = format!("{}", value + 0.0);
        let mut p = Parser::new(&text).map_err(|e| e.to_string())?;
        let power = p.exponent().map_err(|e| match e {
            Error::Parse { reason, .. } => reason
                .split_once(": ")
                .map(|(_, r)| r.split("; expected").next().unwrap_or(r).to_string())
                .unwrap_or(reason),
            other => other.to_string(),
        })?;
        match (power, p.peek()) {
            (TemplatePower::Fixed(power), None) => Ok(power),
            _ => Err(format!("{text} is not an exact decimal exponent")),
        }
    }

    /// The index of a named parameter, added at its first appearance.
    fn intern(&mut self, name: &str, at: usize) -> usize {
        match self.names.iter().position(|(n, _)| n == name) {
            Some(i) => i,
            None => {
                self.names.push((name.to_string(), at));
                self.names.len() - 1
            }
        }
    }

    fn new(text: &'a str) -> Result<Parser<'a>> {
        let parser = Parser {
            text,
            bytes: text.as_bytes(),
            pos: 0,
            names: Vec::new(),
        };
        if text.chars().count() > MAX_PLANT_LEN {
            return Err(parser.error_at(
                MAX_PLANT_LEN,
                &format!("longer than {MAX_PLANT_LEN} characters"),
            ));
        }
        if let Some((i, c)) = text.char_indices().find(|(_, c)| !c.is_ascii()) {
            let column = text[..i].chars().count();
            return Err(parser.error_at(column, &format!("unexpected character {c:?}")));
        }
        Ok(parser)
    }

    fn error_at(&self, byte: usize, reason: &str) -> Error {
        Error::Parse {
            name: "plant",
            input: self.text.to_string(),
            reason: format!("column {}: {reason}; expected {EXPECTED_PLANT}", byte + 1),
        }
    }

    fn error(&self, reason: &str) -> Error {
        self.error_at(self.pos, reason)
    }

    fn skip_spaces(&mut self) {
        while self.pos < self.bytes.len() && self.bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.skip_spaces();
        self.bytes.get(self.pos).copied()
    }

    fn eat(&mut self, c: u8) -> bool {
        if self.peek() == Some(c) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    /// The name just before `pos` (letters, digits, `_`), if the text there ends one.
    fn name_before(&self) -> Option<&'a str> {
        let end = self.text[..self.pos].trim_end().len();
        let start = self.text[..end]
            .rfind(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .map_or(0, |i| i + 1);
        let name = &self.text[start..end];
        (!name.is_empty() && name.as_bytes()[0].is_ascii_alphabetic()).then_some(name)
    }

    /// The error for a `^` that does not follow `s`: the name it follows cannot take a power.
    fn power_of_a_name(&mut self) -> Option<Error> {
        if self.peek() != Some(b'^') {
            return None;
        }
        let name = self.name_before().filter(|n| *n != "s")?;
        let rest = &self.text[self.pos + 1..];
        let exponent: String = rest
            .chars()
            .take_while(|c| c.is_ascii_digit() || *c == '.' || *c == '/')
            .collect();
        let exponent = if exponent.is_empty() {
            "e".into()
        } else {
            exponent
        };
        let what = format!(
            "'^' after {name:?}: only s takes an exponent ({name:?} is not s; did you mean {name}*s^{exponent}?)"
        );
        Some(self.error(&what))
    }

    fn found(&mut self) -> String {
        match self.peek() {
            None => "end of input".into(),
            Some(c) => format!("{:?}", c as char),
        }
    }

    fn plant(&mut self) -> Result<(Vec<TemplateTerm>, Vec<TemplateTerm>)> {
        if self.peek().is_none() {
            return Err(self.error("empty plant"));
        }
        let numerator = self.product()?;
        let denominator = if self.eat(b'/') {
            self.group()?
        } else {
            vec![TemplateTerm {
                coefficient: 1.0,
                parameter: None,
                factors: Vec::new(),
                power: TemplatePower::Fixed(Power::Rational { num: 0, den: 1 }),
            }]
        };
        if self.peek().is_some() {
            if let Some(e) = self.power_of_a_name() {
                return Err(e);
            }
            let hint = match self.peek() {
                Some(b'*' | b'/' | b'(') => {
                    " (after '/' the whole denominator goes in parentheses: 1/((s + 1)*(s + 2)))"
                }
                _ => "",
            };
            let what = format!("unexpected {} after the plant{hint}", self.found());
            return Err(self.error(&what));
        }
        if numerator.is_empty() {
            return Err(self.error_at(0, "the numerator is zero"));
        }
        if denominator.is_empty() {
            return Err(self.error_at(0, "the denominator is zero"));
        }
        Ok((numerator, denominator))
    }

    /// `'(' sum ')' ['^' digits] | term`: a parenthesised sum (to a whole power) or one term.
    fn group(&mut self) -> Result<Vec<TemplateTerm>> {
        self.skip_spaces();
        let start = self.pos;
        if !self.eat(b'(') {
            let t = self.term(1.0)?;
            let mut terms = Vec::new();
            push_term(&mut terms, t, || self.error_at(start, "too many terms"))?;
            return Ok(terms);
        }
        let terms = self.sum()?;
        if !self.eat(b')') {
            if let Some(e) = self.power_of_a_name() {
                return Err(e);
            }
            let what = format!("expected ')' or a sign, found {}", self.found());
            return Err(self.error(&what));
        }
        if !self.eat(b'^') {
            return Ok(terms);
        }
        let at = {
            self.skip_spaces();
            self.pos
        };
        let (num, den) = self.exact_decimal(at)?;
        if den != 1 || num == 0 || num > MAX_GROUP_POWER as u64 {
            let what = format!(
                "a parenthesised sum takes a whole power from 1 to {MAX_GROUP_POWER} ((s + 1)^2); a fractional power of a sum is not a sum of powers of s"
            );
            return Err(self.error_at(at, &what));
        }
        let mut out = terms.clone();
        for _ in 1..num {
            out = self.multiply(&out, &terms, start)?;
        }
        Ok(out)
    }

    /// `group { ['*'] group }`, expanded: a product of factors is multiplied out exactly
    /// (exponents add as rationals, named factors collect).
    fn product(&mut self) -> Result<Vec<TemplateTerm>> {
        self.skip_spaces();
        let start = self.pos;
        let mut terms = self.group()?;
        loop {
            let mark = self.pos;
            let starred = self.eat(b'*');
            match self.peek() {
                Some(c) if c == b'(' || c == b'.' || c == b'_' || c.is_ascii_alphanumeric() => {
                    let next = self.group()?;
                    terms = self.multiply(&terms, &next, start)?;
                }
                _ if starred => {
                    let what = format!(
                        "expected a number, a0, b0, a named parameter, s or '(', found {}",
                        self.found()
                    );
                    return Err(self.error(&what));
                }
                _ => {
                    self.pos = mark;
                    return Ok(terms);
                }
            }
        }
    }

    /// The expanded product of two sums of terms.
    fn multiply(
        &self,
        a: &[TemplateTerm],
        b: &[TemplateTerm],
        start: usize,
    ) -> Result<Vec<TemplateTerm>> {
        let mut out = Vec::new();
        for x in a {
            for y in b {
                let coefficient = x.coefficient * y.coefficient;
                if !coefficient.is_finite() {
                    return Err(self.error_at(
                        start,
                        "a coefficient of the expanded product overflows a double",
                    ));
                }
                let parameter = match (x.parameter, y.parameter) {
                    (Some(_), Some(_)) => return Err(self.error_at(
                        start,
                        "the expanded product has a term with two of a0, b0 (at most one per term)",
                    )),
                    (p, None) | (None, p) => p,
                };
                let mut factors: Vec<usize> = x.factors.iter().chain(&y.factors).copied().collect();
                if factors.len() > MAX_NAMED_FACTORS {
                    return Err(self.error_at(
                        start,
                        "too many named factors in one term of the expanded product",
                    ));
                }
                factors.sort_unstable();
                let power =
                    add_powers(x.power, y.power).map_err(|why| self.error_at(start, &why))?;
                let t = TemplateTerm {
                    coefficient,
                    parameter,
                    factors,
                    power,
                };
                push_term(&mut out, t, || {
                    self.error_at(start, "too many terms in the expanded product")
                })?;
            }
        }
        Ok(out)
    }

    fn sum(&mut self) -> Result<Vec<TemplateTerm>> {
        let mut terms: Vec<TemplateTerm> = Vec::new();
        let mut sign = if self.eat(b'-') {
            -1.0
        } else {
            self.eat(b'+');
            1.0
        };
        loop {
            let start = self.pos;
            for mut t in self.product()? {
                t.coefficient *= sign;
                push_term(&mut terms, t, || self.error_at(start, "too many terms"))?;
            }
            sign = if self.eat(b'+') {
                1.0
            } else if self.eat(b'-') {
                -1.0
            } else {
                break;
            };
        }
        Ok(terms)
    }

    /// `factor { ['*'] factor }`: at most one `s` factor and one of `a0`, `b0`; named
    /// parameters multiply.
    fn term(&mut self, sign: f64) -> Result<TemplateTerm> {
        let mut coefficient = sign;
        let mut parameter = None;
        let mut factors = Vec::new();
        let mut power = None;
        let mut count = 0;
        loop {
            if count > 0 && self.parenthesis_follows() {
                break;
            }
            let starred = count > 0 && self.eat(b'*');
            let start = {
                self.skip_spaces();
                self.pos
            };
            match self.peek() {
                Some(c) if c.is_ascii_digit() || c == b'.' => {
                    coefficient *= self.number()?;
                    if !coefficient.is_finite() {
                        return Err(self.error_at(start, "the coefficient overflows a double"));
                    }
                }
                Some(b's') if !self.name_follows("s") => {
                    self.pos += 1;
                    if power.is_some() {
                        return Err(self.error_at(start, "s appears twice in one term"));
                    }
                    power = Some(if self.eat(b'^') {
                        self.exponent()?
                    } else {
                        TemplatePower::Fixed(Power::Rational { num: 1, den: 1 })
                    });
                }
                Some(c) if c.is_ascii_alphabetic() || c == b'_' => {
                    let name = self.name();
                    let p = match name {
                        "a0" => PlantParameter::A0,
                        "b0" => PlantParameter::B0,
                        "mu" => {
                            return Err(self.error_at(start, "mu may only be an exponent (s^mu)"))
                        }
                        _ if RESERVED.contains(&name) => {
                            let what = format!(
                                "{name} is a controller parameter; a plant coefficient may use a0, b0 and named parameters (--set NAME=VALUE)"
                            );
                            return Err(self.error_at(start, &what));
                        }
                        _ => {
                            if factors.len() >= MAX_NAMED_FACTORS {
                                return Err(
                                    self.error_at(start, "too many named factors in one term")
                                );
                            }
                            let i = self.intern(name, start);
                            factors.push(i);
                            count += 1;
                            continue;
                        }
                    };
                    if parameter.is_some() {
                        return Err(
                            self.error_at(start, "at most one parameter (a0 or b0) per term")
                        );
                    }
                    parameter = Some(p);
                }
                _ => {
                    if count == 0 || starred {
                        let what = format!(
                            "expected a number, a0, b0, a named parameter or s, found {}",
                            self.found()
                        );
                        return Err(self.error(&what));
                    }
                    break;
                }
            }
            count += 1;
        }
        factors.sort_unstable();
        Ok(TemplateTerm {
            coefficient,
            parameter,
            factors,
            power: power.unwrap_or(TemplatePower::Fixed(Power::Rational { num: 0, den: 1 })),
        })
    }

    /// Does `(` or `* (` follow (a factor the product takes, not the term)?
    fn parenthesis_follows(&mut self) -> bool {
        let mark = self.pos;
        self.eat(b'*');
        let found = self.peek() == Some(b'(');
        self.pos = mark;
        found
    }

    /// Is the identifier at the cursor longer than `name` (so `s` is not the Laplace variable)?
    fn name_follows(&self, name: &str) -> bool {
        self.bytes
            .get(self.pos + name.len())
            .is_some_and(|c| c.is_ascii_alphanumeric() || *c == b'_')
    }

    fn name(&mut self) -> &'a str {
        let start = self.pos;
        while self
            .bytes
            .get(self.pos)
            .is_some_and(|c| c.is_ascii_alphanumeric() || *c == b'_')
        {
            self.pos += 1;
        }
        &self.text[start..self.pos]
    }

    /// A decimal number with optional exponent (`1.5e-3`), as a double.
    fn number(&mut self) -> Result<f64> {
        let start = self.pos;
        let digits = |p: &mut Self| {
            let s = p.pos;
            while p.bytes.get(p.pos).is_some_and(u8::is_ascii_digit) {
                p.pos += 1;
            }
            p.pos - s
        };
        let mut n = digits(self);
        if self.bytes.get(self.pos) == Some(&b'.') {
            self.pos += 1;
            n += digits(self);
        }
        if n == 0 {
            return Err(self.error_at(start, "a number needs a digit"));
        }
        if matches!(self.bytes.get(self.pos), Some(b'e' | b'E')) {
            let mark = self.pos;
            self.pos += 1;
            if matches!(self.bytes.get(self.pos), Some(b'+' | b'-')) {
                self.pos += 1;
            }
            if digits(self) == 0 {
                self.pos = mark;
                return Err(self.error_at(mark, "an exponent of ten needs digits (1e-3)"));
            }
        }
        self.text[start..self.pos]
            .parse::<f64>()
            .map_err(|_| self.error_at(start, "not a number"))
    }

    /// `digits ['.' digits] ['/' digits] | '(' exponent ')' | mu | name`, exact.
    fn exponent(&mut self) -> Result<TemplatePower> {
        let start = {
            self.skip_spaces();
            self.pos
        };
        if self.eat(b'(') {
            let p = self.exponent()?;
            if !self.eat(b')') {
                let what = format!("expected ')' after the exponent, found {}", self.found());
                return Err(self.error(&what));
            }
            return Ok(p);
        }
        if self
            .bytes
            .get(self.pos)
            .is_some_and(u8::is_ascii_alphabetic)
        {
            let name = self.name();
            if name == "mu" {
                return Ok(TemplatePower::Fixed(Power::Mu));
            }
            if RESERVED.contains(&name) || name == "a0" || name == "b0" {
                let what = format!(
                    "an exponent is a number >= 0, p/q, mu or a named parameter, not {name:?}"
                );
                return Err(self.error_at(start, &what));
            }
            let i = self.intern(name, start);
            return Ok(TemplatePower::Named(i));
        }
        if self.bytes.get(self.pos) == Some(&b'-') {
            return Err(self.error_at(start, "exponents must be >= 0"));
        }
        let (mut num, mut den) = self.exact_decimal(start)?;
        // `p/q` when the slash is followed by a digit (`s^3/2`); `s^1/(...)` is a division.
        let slash = self.pos;
        self.skip_spaces();
        if self.bytes.get(self.pos) == Some(&b'/')
            && self.bytes.get(self.pos + 1).is_some_and(u8::is_ascii_digit)
        {
            self.pos += 1;
            let (dn, dd) = self.exact_decimal(self.pos)?;
            if dn == 0 {
                return Err(self.error_at(slash, "division by zero in the exponent"));
            }
            num *= dd;
            den *= dn;
        } else {
            self.pos = slash;
        }
        let g = gcd(num, den);
        let (num, den) = (num / g, den / g);
        if num > MAX_EXPONENT as u64 * den {
            let what = format!("exponent above the largest accepted, {MAX_EXPONENT}");
            return Err(self.error_at(start, &what));
        }
        let den =
            u32::try_from(den).map_err(|_| self.error_at(start, "exponent too finely resolved"))?;
        Ok(TemplatePower::Fixed(Power::Rational {
            num: num as u32,
            den,
        }))
    }

    /// Digits with an optional decimal point as an exact `(num, den)`.
    fn exact_decimal(&mut self, start: usize) -> Result<(u64, u64)> {
        let (mut num, mut den, mut digits) = (0u64, 1u64, 0usize);
        let mut seen_point = false;
        while let Some(&c) = self.bytes.get(self.pos) {
            if c.is_ascii_digit() {
                digits += 1;
                if digits > MAX_EXPONENT_DIGITS {
                    let what = format!("an exponent has at most {MAX_EXPONENT_DIGITS} digits");
                    return Err(self.error_at(start, &what));
                }
                num = num * 10 + (c - b'0') as u64;
                if seen_point {
                    den *= 10;
                }
            } else if c == b'.' && !seen_point {
                seen_point = true;
            } else {
                break;
            }
            self.pos += 1;
        }
        if digits == 0 {
            let what = format!("expected an exponent, found {}", self.found());
            return Err(self.error_at(start, &what));
        }
        Ok((num, den))
    }
}

/// Most named factors in one term (`k*T*T`).
const MAX_NAMED_FACTORS: usize = 8;
/// Largest whole power of a parenthesised sum (`(s + 1)^4`).
const MAX_GROUP_POWER: u32 = 8;

/// The exponent of a product of two terms: exact rationals add; `mu` or a named exponent
/// times `s^0`; anything else (`s^alpha * s`) has no single exponent to stand for it.
fn add_powers(a: TemplatePower, b: TemplatePower) -> std::result::Result<TemplatePower, String> {
    let zero = TemplatePower::Fixed(Power::Rational { num: 0, den: 1 });
    match (a, b) {
        (x, y) if y == zero => Ok(x),
        (x, y) if x == zero => Ok(y),
        (
            TemplatePower::Fixed(Power::Rational { num: n1, den: d1 }),
            TemplatePower::Fixed(Power::Rational { num: n2, den: d2 }),
        ) => {
            let (num, den) = (
                n1 as u64 * d2 as u64 + n2 as u64 * d1 as u64,
                d1 as u64 * d2 as u64,
            );
            let g = gcd(num, den);
            let (num, den) = (num / g, den / g);
            if num > MAX_EXPONENT as u64 * den {
                return Err(format!(
                    "an exponent of the expanded product is above the largest accepted, {MAX_EXPONENT}"
                ));
            }
            let den = u32::try_from(den)
                .map_err(|_| "an exponent of the expanded product is too finely resolved".to_string())?;
            Ok(TemplatePower::Fixed(Power::Rational {
                num: num as u32,
                den,
            }))
        }
        _ => Err("the expanded product multiplies s^mu or a named exponent (s^alpha) by another power of s, which no single exponent stands for: write that product expanded, or with the powers as numbers".into()),
    }
}
