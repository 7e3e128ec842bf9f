//! The external disturbance `w(t)` of eq. 2, held over each sample.

use crate::error::{Error, Result};
use serde::Serialize;

/// The external disturbance `w(t)` (held over each sample).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Disturbance {
    /// No disturbance.
    None,
    /// `amplitude` from `t0` on.
    Step {
        /// Start time (s).
        t0: f64,
        /// Amplitude.
        amplitude: f64,
    },
    /// `amplitude sin(omega t)`.
    Sine {
        /// Amplitude.
        amplitude: f64,
        /// Frequency (rad/s).
        omega: f64,
    },
    /// One value per sample (held; the last value continues).
    Series(Vec<f64>),
}

impl Disturbance {
    /// Parse `none`, `step:T0:AMP`, `sine:AMP:OMEGA` or `file:PATH` (one number per line, or
    /// `t,w` per line with the `w` column taken).
    pub fn parse(text: &str) -> Result<Disturbance> {
        let bad = |why: &str| Error::Parse {
            name: "disturbance",
            input: text.to_string(),
            reason: format!("{why}; expected none, step:T0:AMP, sine:AMP:OMEGA or file:PATH"),
        };
        let num = |t: &str| {
            t.trim()
                .parse::<f64>()
                .map_err(|_| bad(&format!("{t:?} is not a number")))
        };
        let parts: Vec<&str> = text.splitn(2, ':').collect();
        let d = match parts.as_slice() {
            ["none"] => Disturbance::None,
            ["step", rest] => {
                let f: Vec<&str> = rest.split(':').collect();
                if f.len() != 2 {
                    return Err(bad("step takes T0:AMP"));
                }
                Disturbance::Step {
                    t0: num(f[0])?,
                    amplitude: num(f[1])?,
                }
            }
            ["sine", rest] => {
                let f: Vec<&str> = rest.split(':').collect();
                if f.len() != 2 {
                    return Err(bad("sine takes AMP:OMEGA"));
                }
                Disturbance::Sine {
                    amplitude: num(f[0])?,
                    omega: num(f[1])?,
                }
            }
            ["file", path] => {
                let body = std::fs::read_to_string(path).map_err(|e| Error::Io {
                    path: path.to_string(),
                    reason: e.to_string(),
                })?;
                let mut v = Vec::new();
                for (i, line) in body.lines().enumerate() {
                    let line = line.trim();
                    if line.is_empty()
                        || line.starts_with('#')
                        || (i == 0 && line.chars().any(|c| c.is_ascii_alphabetic()))
                    {
                        continue;
                    }
                    let last = line.rsplit(',').next().unwrap_or(line);
                    v.push(last.trim().parse::<f64>().map_err(|_| Error::Parse {
                        name: "disturbance",
                        input: format!("{path}:{}", i + 1),
                        reason: format!("{last:?} is not a number"),
                    })?);
                }
                if v.is_empty() {
                    return Err(bad("the file holds no values"));
                }
                Disturbance::Series(v)
            }
            _ => return Err(bad("unknown kind")),
        };
        d.validate()?;
        Ok(d)
    }

    pub(super) fn validate(&self) -> Result<()> {
        let ok = match self {
            Disturbance::None => true,
            Disturbance::Step { t0, amplitude } => t0.is_finite() && amplitude.is_finite(),
            Disturbance::Sine { amplitude, omega } => amplitude.is_finite() && omega.is_finite(),
            Disturbance::Series(v) => v.iter().all(|x| x.is_finite()),
        };
        if ok {
            Ok(())
        } else {
            Err(Error::invalid(
                "disturbance",
                "non-finite value",
                "finite numbers",
            ))
        }
    }

    /// The largest `|w|` the disturbance reaches.
    pub fn max_abs(&self) -> f64 {
        match self {
            Disturbance::None => 0.0,
            Disturbance::Step { amplitude, .. } | Disturbance::Sine { amplitude, .. } => {
                amplitude.abs()
            }
            Disturbance::Series(v) => v.iter().fold(0.0, |m, x| m.max(x.abs())),
        }
    }

    pub(super) fn at(&self, n: usize, t: f64) -> f64 {
        match self {
            Disturbance::None => 0.0,
            Disturbance::Step { t0, amplitude } => {
                if t >= *t0 {
                    *amplitude
                } else {
                    0.0
                }
            }
            Disturbance::Sine { amplitude, omega } => amplitude * (omega * t).sin(),
            Disturbance::Series(v) => v[n.min(v.len() - 1)],
        }
    }
}
