//! The crate's error type: every rejected input names the parameter and the accepted range.

use thiserror::Error;

/// Errors returned by foadrc. Bad input never panics: it becomes one of these.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    /// A parameter is outside its accepted range (or is NaN / infinite).
    #[error("invalid {name} = {value}: expected {expected}")]
    InvalidParameter {
        /// Parameter name as the user spells it (`mu`, `omega_o`, `q_max` ...).
        name: &'static str,
        /// The offending value, as given.
        value: String,
        /// The accepted range, in words.
        expected: &'static str,
    },
    /// A value could not be parsed.
    #[error("cannot parse {name} from {input:?}: {reason}")]
    Parse {
        /// What was being parsed.
        name: &'static str,
        /// The text given.
        input: String,
        /// Why it failed.
        reason: String,
    },
    /// A block-equation system is not well formed (wrong number of equations, singular ...).
    #[error("block system: {0}")]
    System(String),
    /// Reading or writing a file failed.
    #[error("{path}: {reason}")]
    Io {
        /// The file.
        path: String,
        /// What went wrong.
        reason: String,
    },
    /// A numerical procedure could not deliver a trustworthy answer.
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// A search found nothing that meets the requirements (not a numerical failure: the
    /// problem as posed has no solution in the range searched); says which requirement stops it.
    #[error("infeasible: {0}")]
    Infeasible(String),
    /// Command-line words that do not form a command (clap's message, as the CLI prints it).
    #[error("{0}")]
    Usage(String),
}

/// Result alias used throughout the crate.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Shorthand for [`Error::Io`]: what failed on which path.
    pub fn io(path: &std::path::Path, reason: impl std::fmt::Display) -> Self {
        Error::Io {
            path: path.display().to_string(),
            reason: reason.to_string(),
        }
    }

    /// Shorthand for [`Error::InvalidParameter`]. A number is shown in the shorter of its plain
    /// and exponent forms (`1e300`, not 301 digits).
    pub fn invalid(name: &'static str, value: impl ToString, expected: &'static str) -> Self {
        let mut value = value.to_string();
        if let Ok(x) = value.parse::<f64>() {
            let short = crate::format::number(x);
            if x.is_finite() && short.len() < value.len() {
                value = short;
            }
        }
        Error::InvalidParameter {
            name,
            value,
            expected,
        }
    }
}

/// Check that `value` is finite, naming the parameter otherwise.
pub fn require_finite(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::invalid(name, value, "a finite number"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn invalid_values_are_shown_short_and_unchanged_otherwise() {
        let show = |e: Error| e.to_string();
        assert!(show(Error::invalid("omega_o", 1e300, "x")).contains("omega_o = 1e300:"));
        assert!(show(Error::invalid("fs", -1.0, "x")).contains("fs = -1:"));
        assert!(show(Error::invalid("memory", 800usize, "x")).contains("memory = 800:"));
        assert!(show(Error::invalid("fs", f64::NAN, "x")).contains("fs = NaN:"));
        assert!(show(Error::invalid("band", "10:1", "x")).contains("band = 10:1:"));
        assert!(
            show(Error::invalid("k", 18_446_744_073_709_551_615u64, "x"))
                .contains("k = 18446744073709551615:")
        );
    }
}
