//! Numbers as every output writes them (the output contract, `docs/output.md`), shared by all
//! layers like [`crate::error`]: the shortest text that reads back to the same `f64`, in
//! exponent form where that is shorter (`4e306`, `7.183768845816849e-22`, `150`, `0.25`);
//! non-finite values are empty in CSV and text and `null` in JSON. The units of the named
//! quantities are stated once, in [`UNITS`].

use serde_json::{json, Map, Value};

/// The shortest round-trip text of `x`, with an exponent where it is shorter; `""` when `x`
/// is not finite.
///
/// ```
/// use foadrc::format::number;
/// assert_eq!(number(150.0), "150");
/// assert_eq!(number(4e306), "4e306");
/// assert_eq!(number(7.183768845816849e-22), "7.183768845816849e-22");
/// assert_eq!(number(0.25), "0.25");
/// assert_eq!(number(1e6), "1e6");
/// assert_eq!(number(f64::NAN), "");
/// ```
pub fn number(x: f64) -> String {
    if !x.is_finite() {
        return String::new();
    }
    let plain = format!("{x}");
    let exp = format!("{x:e}");
    if exp.len() < plain.len() {
        exp
    } else {
        plain
    }
}

/// A sampling rate (or any magnitude) for text: plain digits in the usual range (`8000`), the
/// short form of [`number`] outside it (`1e300`, not 301 digits).
pub fn rate(x: f64) -> String {
    if (1e-3..1e12).contains(&x) {
        format!("{x}")
    } else {
        number(x)
    }
}

/// [`number`] appended to `out` (for hot CSV writers).
pub fn push_number(out: &mut String, x: f64) {
    out.push_str(&number(x));
}

/// Units of the quantities the outputs hold (the names are the contract's).
pub const UNITS: [(&str, &str); 30] = [
    ("omega", "rad/s"),
    ("omega_o", "rad/s"),
    ("magnitude_db", "dB"),
    ("phase_deg", "deg"),
    ("margin", "rad"),
    ("margin_s", "rad"),
    ("threshold", "rad"),
    ("abs_arg", "rad"),
    ("t", "s"),
    ("t_end", "s"),
    ("fs", "Hz"),
    ("rise_time", "s"),
    ("settling_time", "s"),
    ("diverged_at", "s"),
    ("overshoot_percent", "%"),
    ("iae", "s (times the unit of y)"),
    ("itae", "s^2 (times the unit of y)"),
    ("delay", "s"),
    ("critical_delay", "s"),
    ("critical_omega", "rad/s"),
    ("phase_margin_deg", "deg"),
    ("gain_margin_db", "dB"),
    ("delay_margin", "s"),
    ("delay_margin_samples", "samples"),
    ("wpc", "rad/s"),
    ("wgc", "rad/s"),
    ("omega_ms", "rad/s"),
    ("omega_mt", "rad/s"),
    ("bandwidth", "rad/s"),
    ("omega_max", "rad/s"),
];

/// The `units` object for the given quantity names (each must be in [`UNITS`]).
pub fn units(names: &[&str]) -> Value {
    let map: Map<String, Value> = names
        .iter()
        .filter_map(|n| {
            UNITS
                .iter()
                .find(|(k, _)| k == n)
                .map(|(k, u)| (k.to_string(), json!(u)))
        })
        .collect();
    Value::Object(map)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_exactly() {
        let mut x = 1.234_567_890_123_456_7e-300;
        while x < 1e300 {
            for v in [x, -x, x * 3.0] {
                let t = number(v);
                assert_eq!(t.parse::<f64>().unwrap(), v, "{t}");
                assert!(t.len() <= format!("{v}").len() && t.len() <= format!("{v:e}").len());
            }
            x *= 7.77;
        }
        assert_eq!(number(0.0), "0");
        assert_eq!(number(-0.0), "-0");
        assert_eq!(number(f64::INFINITY), "");
    }
}
