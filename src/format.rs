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

/// `x` rounded to `digits` significant digits, as [`number`] writes it (for text outputs).
///
/// ```
/// use foadrc::format::significant;
/// assert_eq!(significant(0.17912, 4), "0.1791");
/// assert_eq!(significant(25132.74, 5), "25133");
/// assert_eq!(significant(-3.0, 4), "-3");
/// ```
pub fn significant(x: f64, digits: i32) -> String {
    if x == 0.0 || !x.is_finite() {
        return number(x);
    }
    let exponent = digits - 1 - x.abs().log10().floor() as i32;
    // Divide by the power of ten (an exact double up to 1e22) so that the result is the double
    // nearest the decimal, whose shortest text is that decimal.
    let rounded = if (0..=22).contains(&exponent) {
        let scale = 10f64.powi(exponent);
        (x * scale).round() / scale
    } else if (-22..0).contains(&exponent) {
        let scale = 10f64.powi(-exponent);
        (x / scale).round() * scale
    } else {
        format!("{x:.*e}", (digits - 1).max(0) as usize)
            .parse()
            .unwrap_or(x)
    };
    number(rounded)
}

/// A duration in the unit that reads best, to 4 significant digits: seconds from 1 s up,
/// milliseconds from 0.1 ms, else microseconds (`11.97 s`, `0.5612 ms`, `62.5 us`).
///
/// ```
/// use foadrc::format::duration;
/// assert_eq!(duration(11.9696404), "11.97 s");
/// assert_eq!(duration(0.0007), "0.7 ms");
/// assert_eq!(duration(0.0123456), "12.35 ms");
/// assert_eq!(duration(6.25e-5), "62.5 us");
/// assert_eq!(duration(0.0), "0 s");
/// ```
pub fn duration(seconds: f64) -> String {
    let a = seconds.abs();
    if !seconds.is_finite() || a == 0.0 || a >= 1.0 {
        return format!("{} s", significant(seconds, 4));
    }
    if a >= 1e-4 {
        // 0.1 ms up: milliseconds (0.5612 ms, 12.35 ms, 999.9 ms).
        return format!("{} ms", significant(seconds * 1e3, 4));
    }
    format!("{} us", significant(seconds * 1e6, 4))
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
