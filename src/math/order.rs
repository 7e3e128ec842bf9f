//! Exact fractional orders: `mu = p/q` as integers, from a decimal or a fraction.
//!
//! A decimal string is read *exactly* (`"0.8"` is 8/10, not the nearest binary double), then the
//! best rational approximation with `q <= q_max` is taken by continued fractions (convergents and
//! semiconvergents, compared in exact integer arithmetic). The result carries `|mu - p/q|`.

use crate::error::{Error, Result};
use serde::Serialize;
use std::fmt;

/// Default bound on the denominator `q`.
pub const DEFAULT_Q_MAX: u32 = 100;

/// Accepted range of the order, stated once for error messages.
const MU_RANGE: &str = "a number in the open interval (0, 2), as a decimal (0.8) or fraction (4/5)";

/// A rational order `mu ~ p/q` with `gcd(p, q) = 1`, and the approximation error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Order {
    /// The order as given (nearest double of the exact input).
    pub mu: f64,
    /// Numerator of the approximation.
    pub p: u32,
    /// Denominator of the approximation; `w = s^(1/q)`.
    pub q: u32,
    /// `|mu - p/q|`, computed from the exact input.
    pub error: f64,
}

/// An exact non-negative rational `num/den` read from the user's text.
#[derive(Debug, Clone, Copy)]
struct Ratio {
    num: u128,
    den: u128,
}

fn gcd_u128(mut a: u128, mut b: u128) -> u128 {
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

fn parse_error(input: &str, reason: impl Into<String>) -> Error {
    Error::Parse {
        name: "mu",
        input: input.to_string(),
        reason: reason.into(),
    }
}

/// Parse `"0.8"`, `".75"`, `"8e-1"` or `"4/5"` exactly.
fn parse_ratio(text: &str) -> Result<Ratio> {
    let t = text.trim();
    if t.is_empty() {
        return Err(parse_error(text, "empty"));
    }
    if let Some((n, d)) = t.split_once('/') {
        let num = parse_decimal(n.trim(), text)?;
        let den = parse_decimal(d.trim(), text)?;
        if den.num == 0 {
            return Err(parse_error(text, "zero denominator"));
        }
        // (a/b) / (c/d) = (a d) / (b c)
        let num2 = num.num.checked_mul(den.den);
        let den2 = num.den.checked_mul(den.num);
        return match (num2, den2) {
            (Some(n), Some(d)) => Ok(reduce(n, d)),
            _ => Err(parse_error(text, "too many digits")),
        };
    }
    parse_decimal(t, text)
}

fn reduce(num: u128, den: u128) -> Ratio {
    let g = gcd_u128(num, den).max(1);
    Ratio {
        num: num / g,
        den: den / g,
    }
}

fn parse_decimal(t: &str, whole: &str) -> Result<Ratio> {
    let (mantissa, exponent) = match t.find(['e', 'E']) {
        Some(i) => {
            let e: i32 = t[i + 1..]
                .parse()
                .map_err(|_| parse_error(whole, "malformed exponent"))?;
            (&t[..i], e)
        }
        None => (t, 0),
    };
    let mantissa = mantissa.strip_prefix('+').unwrap_or(mantissa);
    if mantissa.starts_with('-') {
        return Err(Error::invalid("mu", whole, MU_RANGE));
    }
    let (int_part, frac_part) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    if int_part.is_empty() && frac_part.is_empty() {
        return Err(parse_error(whole, "no digits"));
    }
    if !int_part
        .chars()
        .chain(frac_part.chars())
        .all(|c| c.is_ascii_digit())
    {
        return Err(parse_error(
            whole,
            "expected a decimal number or a fraction p/q",
        ));
    }
    let digits: String = format!("{int_part}{frac_part}");
    let digits = digits.trim_start_matches('0');
    if digits.len() > 30 {
        return Err(parse_error(whole, "more than 30 significant digits"));
    }
    let num: u128 = if digits.is_empty() {
        0
    } else {
        digits.parse().unwrap_or(0)
    };
    let scale = exponent - frac_part.len() as i32;
    if scale.abs() > 30 {
        return Err(parse_error(whole, "exponent out of range"));
    }
    let pow = 10u128.pow(scale.unsigned_abs());
    let (n, d) = if scale >= 0 {
        (num.checked_mul(pow), Some(1))
    } else {
        (Some(num), Some(pow))
    };
    match (n, d) {
        (Some(n), Some(d)) => Ok(reduce(n, d)),
        _ => Err(parse_error(whole, "too many digits")),
    }
}

/// Best rational approximation of `x = num/den` with denominator at most `q_max`.
fn best_approximation(x: Ratio, q_max: u128) -> (u128, u128) {
    // Convergents h/k of the continued fraction of num/den.
    let (mut h_prev, mut h) = (0u128, 1u128); // h_{-2}, h_{-1}
    let (mut k_prev, mut k) = (1u128, 0u128);
    let (mut n, mut d) = (x.num, x.den);
    while d != 0 {
        let a = n / d;
        let (h_next, k_next) = (a * h + h_prev, a * k + k_prev);
        if k_next > q_max {
            // Semiconvergent with the largest t such that the denominator fits.
            let t = (q_max - k_prev) / k;
            let (hs, ks) = (t * h + h_prev, t * k + k_prev);
            // Keep whichever of h/k and hs/ks is closer to x (exact comparison).
            if t > 0 && dist_less(x, hs, ks, h, k) {
                return (hs, ks);
            }
            return (h, k);
        }
        (h_prev, h, k_prev, k) = (h, h_next, k, k_next);
        (n, d) = (d, n - a * d);
    }
    (h, k)
}

/// Is |x - a/b| < |x - c/e| ? Exact in u128 for the sizes allowed here.
fn dist_less(x: Ratio, a: u128, b: u128, c: u128, e: u128) -> bool {
    let diff = |p: u128, q: u128| -> (u128, u128) {
        // |num/den - p/q| = |num q - p den| / (den q)
        let l = x.num * q;
        let r = p * x.den;
        (l.abs_diff(r), x.den * q)
    };
    let (n1, d1) = diff(a, b);
    let (n2, d2) = diff(c, e);
    // n1/d1 < n2/d2  <=>  n1 d2 < n2 d1 (compare in f64 if the product would overflow)
    match (n1.checked_mul(d2), n2.checked_mul(d1)) {
        (Some(l), Some(r)) => l < r,
        _ => (n1 as f64 / d1 as f64) < (n2 as f64 / d2 as f64),
    }
}

impl Order {
    /// Parse and approximate an order with the default bound `q <= 100`.
    ///
    /// ```
    /// let o = foadrc::Order::parse("0.8").unwrap();
    /// assert_eq!((o.p, o.q, o.error), (4, 5, 0.0));
    /// ```
    pub fn parse(text: &str) -> Result<Order> {
        Self::parse_with_bound(text, DEFAULT_Q_MAX)
    }

    /// Parse an order (`"0.73"`, `"4/5"`, `"8e-1"`) and approximate it with `q <= q_max`.
    pub fn parse_with_bound(text: &str, q_max: u32) -> Result<Order> {
        check_q_max(q_max)?;
        let ratio = parse_ratio(text)?;
        Self::from_ratio(ratio, q_max, text)
    }

    /// Approximate a floating-point order (its exact binary value) with `q <= q_max`.
    pub fn from_f64(mu: f64, q_max: u32) -> Result<Order> {
        check_q_max(q_max)?;
        if !mu.is_finite() || mu <= 0.0 || mu >= 2.0 {
            return Err(Error::invalid("mu", mu, MU_RANGE));
        }
        // mu in (0, 2) is m * 2^-e exactly with m < 2^53; keep 2^-e within u128 by trimming
        // bits far below what any q <= u32::MAX can resolve.
        let mut den: u128 = 1 << 100;
        let num = (mu * (1u128 << 100) as f64) as u128;
        let mut num = num;
        while num % 2 == 0 && den > 1 {
            num /= 2;
            den /= 2;
        }
        Self::from_ratio(Ratio { num, den }, q_max, &mu.to_string())
    }

    /// The exact fraction `p/q` (must already be in lowest terms after reduction).
    pub fn from_fraction(p: u32, q: u32) -> Result<Order> {
        if q == 0 {
            return Err(Error::invalid("q", q, "a positive integer"));
        }
        Self::from_ratio(reduce(p as u128, q as u128), u32::MAX, &format!("{p}/{q}"))
    }

    fn from_ratio(ratio: Ratio, q_max: u32, text: &str) -> Result<Order> {
        // 0 < num/den < 2
        if ratio.num == 0 || ratio.num >= 2 * ratio.den {
            return Err(Error::invalid("mu", text.trim(), MU_RANGE));
        }
        let (p, q) = best_approximation(ratio, q_max as u128);
        let mu = ratio.num as f64 / ratio.den as f64;
        if p == 0 || p >= 2 * q {
            return Err(Error::invalid(
                "q_max",
                q_max,
                "large enough that the best approximation p/q of mu lies in (0, 2)",
            ));
        }
        // |num/den - p/q| exactly as a ratio, then to f64.
        let err_num = (ratio.num * q).abs_diff(p * ratio.den);
        let error = err_num as f64 / (ratio.den as f64 * q as f64);
        Ok(Order {
            mu,
            p: p as u32,
            q: q as u32,
            error,
        })
    }

    /// The rational value `p/q` as a double.
    pub fn value(&self) -> f64 {
        self.p as f64 / self.q as f64
    }

    /// `lambda = 1/q`, the sector parameter of Matignon's test in `w`.
    pub fn lambda(&self) -> f64 {
        1.0 / self.q as f64
    }

    /// The half-angle of the unstable sector in the `w` plane, `lambda * pi / 2`.
    pub fn sector_threshold(&self) -> f64 {
        std::f64::consts::FRAC_PI_2 / self.q as f64
    }
}

fn check_q_max(q_max: u32) -> Result<()> {
    if !(1..=100_000).contains(&q_max) {
        return Err(Error::invalid("q_max", q_max, "an integer in [1, 100000]"));
    }
    Ok(())
}

impl fmt::Display for Order {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.p, self.q)
    }
}

impl std::str::FromStr for Order {
    type Err = Error;
    fn from_str(s: &str) -> Result<Order> {
        Order::parse(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimals_are_exact() {
        let o = Order::parse("0.8").unwrap();
        assert_eq!((o.p, o.q, o.error), (4, 5, 0.0));
        let o = Order::parse("0.6").unwrap();
        assert_eq!((o.p, o.q), (3, 5));
        let o = Order::parse("4/5").unwrap();
        assert_eq!((o.p, o.q), (4, 5));
        let o = Order::parse("0.73").unwrap();
        assert_eq!((o.p, o.q), (73, 100));
        let o = Order::parse("8e-1").unwrap();
        assert_eq!((o.p, o.q), (4, 5));
        let o = Order::parse("1.5").unwrap();
        assert_eq!((o.p, o.q), (3, 2));
    }

    #[test]
    fn bounded_approximation_is_best() {
        // pi - 3 with q <= 100: convergents 1/7, 15/106 -> semiconvergent check gives 1/7 or
        // 14/99 (=(15-1)/(106-7)); 14/99 is closer.
        let o = Order::parse_with_bound("0.14159265358979", 100).unwrap();
        assert_eq!((o.p, o.q), (14, 99));
        // Brute force against every fraction with q <= 60 for a set of inputs.
        for text in [
            "0.7071067811865",
            "0.123456789",
            "1.41421356",
            "0.333334",
            "0.999",
        ] {
            let o = Order::parse_with_bound(text, 60).unwrap();
            let x: f64 = text.parse().unwrap();
            let mut best = f64::INFINITY;
            for q in 1..=60u32 {
                for p in 1..2 * q {
                    best = best.min((x - p as f64 / q as f64).abs());
                }
            }
            assert!(
                (o.error - best).abs() < 1e-12,
                "{text}: {} vs {best}",
                o.error
            );
            assert!(o.q <= 60);
        }
    }

    #[test]
    fn bad_orders_are_errors() {
        for bad in [
            "0", "2", "2.5", "-0.5", "abc", "", "1/0", "0.8.1", "nan", "inf",
        ] {
            let e = Order::parse(bad).unwrap_err();
            assert!(e.to_string().contains("mu"), "{bad}: {e}");
        }
        assert!(Order::parse_with_bound("0.8", 0).is_err());
        assert!(Order::from_f64(f64::NAN, 100).is_err());
        assert!(Order::from_f64(0.0, 100).is_err());
        // 0.001 rounds to 0/1 with q <= 100: an error naming q_max, not a silent 0.
        let e = Order::parse("0.001").unwrap_err();
        assert!(e.to_string().contains("q_max"), "{e}");
    }

    #[test]
    fn from_f64_matches_decimal() {
        let o = Order::from_f64(0.8, 100).unwrap();
        assert_eq!((o.p, o.q), (4, 5));
        assert!(o.error < 1e-16);
        let o = Order::from_f64(0.73, 100).unwrap();
        assert_eq!((o.p, o.q), (73, 100));
    }
}
