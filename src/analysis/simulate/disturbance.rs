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

    /// No disturbance (for serde's `skip_serializing_if`).
    pub fn is_none(&self) -> bool {
        *self == Disturbance::None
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

    /// The first sample `k` (of `n` at step `dt`) where the disturbance is not zero (`n`: never).
    pub fn onset(&self, n: usize, dt: f64) -> usize {
        (0..n)
            .find(|&k| self.at(k, k as f64 * dt) != 0.0)
            .unwrap_or(n)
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

/// White measurement noise at the sensor: the controller reads `y + n_k`, `n_k` independent,
/// normal with standard deviation `sd`, from a ChaCha8 generator seeded with `seed`
/// (reproducible on every platform).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Noise {
    /// Standard deviation.
    pub sd: f64,
    /// Seed.
    pub seed: u64,
}

impl Noise {
    /// Parse `SD` or `SD:SEED` (seed 1 by default).
    ///
    /// ```
    /// use foadrc::analysis::simulate::Noise;
    /// assert_eq!(Noise::parse("0.01:7").unwrap(), Noise { sd: 0.01, seed: 7 });
    /// assert!(Noise::parse("-1").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<Noise> {
        let bad = |why: String| Error::Parse {
            name: "noise",
            input: text.to_string(),
            reason: format!("{why}; expected SD or SD:SEED (a standard deviation >= 0, a seed)"),
        };
        let (sd, seed) = match text.split_once(':') {
            Some((a, b)) => (a, Some(b)),
            None => (text, None),
        };
        let sd: f64 = sd
            .trim()
            .parse()
            .map_err(|_| bad(format!("{sd:?} is not a number")))?;
        let seed = match seed {
            Some(s) => s
                .trim()
                .parse()
                .map_err(|_| bad(format!("{s:?} is not a seed (an integer >= 0)")))?,
            None => 1,
        };
        let n = Noise { sd, seed };
        n.validate()?;
        Ok(n)
    }

    /// `sd` finite and `>= 0`.
    pub fn validate(&self) -> Result<()> {
        if !(self.sd.is_finite() && self.sd >= 0.0) {
            return Err(Error::invalid(
                "noise",
                self.sd,
                "a standard deviation >= 0",
            ));
        }
        Ok(())
    }

    /// The `n` samples of the noise.
    pub fn samples(&self, n: usize) -> Vec<f64> {
        use rand::SeedableRng;
        use rand_distr::Distribution;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(self.seed);
        let normal = rand_distr::Normal::new(0.0, self.sd).expect("sd validated");
        (0..n).map(|_| normal.sample(&mut rng)).collect()
    }
}
