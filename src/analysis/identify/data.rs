//! The measurements a fit takes, checked once: a logged experiment `t, u, y` or a measured
//! frequency response `omega, G(j omega)`. Every refusal names the column (and the row).

use crate::error::{Error, Result};
use num_complex::Complex64 as C;

/// Fewest samples (time data) or frequencies accepted.
pub const MIN_SAMPLES: usize = 10;

/// A logged experiment: input `u` held from each sample time to the next (zero-order hold),
/// output `y` measured at the sample times.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeData {
    /// Sample times (s), strictly increasing.
    pub t: Vec<f64>,
    /// The input, held over `[t_i, t_(i+1))`.
    pub u: Vec<f64>,
    /// The measured output at `t_i`.
    pub y: Vec<f64>,
    /// The experiments of a joint log ([`TimeData::joint`]), in order; empty for one log.
    parts: Vec<Part>,
}

/// One experiment of a joint log ([`TimeData::joint`]): its rows and its own initial state.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// Its rows in the joint columns.
    pub rows: std::ops::Range<usize>,
    /// At rest at its `t_0` with its input `u_0` and an output level of its own (the
    /// parameter `offset_N`, `N` its place from 1), or zero state and zero input before `t_0`.
    pub at_rest: bool,
    /// Its residuals' weight in the fit (1 unless [`TimeData::weighted`]).
    pub weight: f64,
}

/// A measured frequency response.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyData {
    /// Frequencies (rad/s), positive.
    pub omega: Vec<f64>,
    /// `G(j omega)`.
    pub response: Vec<C>,
    /// `ln omega` (kept: every model evaluation needs `omega^e = e^(e ln omega)`).
    ln_omega: Vec<f64>,
}

/// The data of one fit.
#[derive(Debug, Clone, PartialEq)]
pub enum Data {
    /// Time-domain samples.
    Time(TimeData),
    /// Frequency-response points.
    Frequency(FrequencyData),
}

fn mismatched(columns: &[(&str, usize)]) -> Result<()> {
    let n = columns[0].1;
    if columns.iter().all(|c| c.1 == n) {
        return Ok(());
    }
    Err(Error::InvalidParameter {
        name: "data",
        value: columns
            .iter()
            .map(|(c, n)| format!("column {c} has {n} values"))
            .collect::<Vec<_>>()
            .join(", "),
        expected: "columns of equal length",
    })
}

fn finite(column: &str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(Error::InvalidParameter {
            name: "data",
            value: format!("column {column}, row {}: {}", i + 1, values[i]),
            expected: "finite numbers in every row (no NaN, no infinity, no gaps)",
        }),
    }
}

fn enough(n: usize) -> Result<()> {
    if n < MIN_SAMPLES {
        return Err(Error::InvalidParameter {
            name: "data",
            value: format!("{n} rows"),
            expected: "at least 10 rows (and more than the free parameters)",
        });
    }
    Ok(())
}

impl TimeData {
    /// Check and keep the columns: equal lengths, at least [`MIN_SAMPLES`] rows, finite values,
    /// strictly increasing `t`, an output that is not constant.
    ///
    /// ```
    /// use foadrc::analysis::identify::TimeData;
    /// let t: Vec<f64> = (0..20).map(|i| i as f64).collect();
    /// let err = TimeData::new(t.clone(), vec![1.0; 20], vec![0.0; 19]).unwrap_err();
    /// assert!(err.to_string().contains("column y has 19 values"), "{err}");
    /// let mut late = t.clone();
    /// late[5] = 3.5;
    /// let err = TimeData::new(late, vec![1.0; 20], t.clone()).unwrap_err();
    /// assert!(err.to_string().contains("column t, row 6"), "{err}");
    /// ```
    pub fn new(t: Vec<f64>, u: Vec<f64>, y: Vec<f64>) -> Result<TimeData> {
        mismatched(&[("t", t.len()), ("u", u.len()), ("y", y.len())])?;
        enough(t.len())?;
        for (name, column) in [("t", &t), ("u", &u), ("y", &y)] {
            finite(name, column)?;
        }
        if let Some(i) = (1..t.len()).find(|&i| t[i] <= t[i - 1]) {
            return Err(Error::InvalidParameter {
                name: "data",
                value: format!("column t, row {}: {} after {}", i + 1, t[i], t[i - 1]),
                expected: "strictly increasing times",
            });
        }
        if y.iter().all(|&v| v == y[0]) {
            return Err(Error::InvalidParameter {
                name: "data",
                value: format!("column y is constant ({})", y[0]),
                expected: "an output that moves (there is nothing to fit)",
            });
        }
        Ok(TimeData {
            t,
            u,
            y,
            parts: vec![],
        })
    }

    /// Several experiments on one plant as one data set: their columns one after the other,
    /// each log keeping its own time base and its own initial state (`at_rest`, see [`Part`]).
    /// A model fitted to it has one plant and one delay for every log, and a level of its own
    /// for every log at rest; its residuals are every log's.
    ///
    /// ```
    /// use foadrc::analysis::identify::TimeData;
    /// let t: Vec<f64> = (0..20).map(|i| i as f64).collect();
    /// let y: Vec<f64> = t.iter().map(|t| 1.0 - (-t).exp()).collect();
    /// let one = TimeData::new(t.clone(), vec![1.0; 20], y.clone()).unwrap();
    /// let joint = TimeData::joint(vec![(one.clone(), false), (one, true)]).unwrap();
    /// assert_eq!(joint.t.len(), 40);
    /// assert_eq!(joint.parts().len(), 2);
    /// assert_eq!(joint.part(1).t, t);
    /// ```
    pub fn joint(logs: Vec<(TimeData, bool)>) -> Result<TimeData> {
        if logs.len() < 2 || logs.iter().any(|(l, _)| l.is_joint()) {
            return Err(Error::invalid(
                "data",
                format!("{} logs", logs.len()),
                "two or more single logs to fit jointly",
            ));
        }
        let mut joint = TimeData {
            t: vec![],
            u: vec![],
            y: vec![],
            parts: vec![],
        };
        for (log, at_rest) in logs {
            let start = joint.t.len();
            joint.t.extend(log.t);
            joint.u.extend(log.u);
            joint.y.extend(log.y);
            joint.parts.push(Part {
                rows: start..joint.t.len(),
                at_rest,
                weight: 1.0,
            });
        }
        Ok(joint)
    }

    /// A joint log whose experiments' residuals are weighted (`weights[i]` for experiment `i`:
    /// the inverse of its noise's standard deviation, up to a common factor, makes the fit
    /// the maximum-likelihood one for logs of unequal noise).
    pub fn weighted(mut self, weights: &[f64]) -> Result<TimeData> {
        if weights.len() != self.parts.len() || weights.iter().any(|w| !(w.is_finite() && *w > 0.0))
        {
            return Err(Error::invalid(
                "weights",
                format!("{weights:?}"),
                "one positive finite weight per log of the joint fit",
            ));
        }
        for (p, &w) in self.parts.iter_mut().zip(weights) {
            p.weight = w;
        }
        Ok(self)
    }

    /// Residuals in the rows' order scaled by their experiment's weight (unchanged for one
    /// log), or, `inverse`, scaled back.
    pub fn weigh(&self, residuals: &mut [f64], inverse: bool) {
        for p in &self.parts {
            let w = if inverse { 1.0 / p.weight } else { p.weight };
            if w != 1.0 {
                residuals[p.rows.clone()].iter_mut().for_each(|r| *r *= w);
            }
        }
    }

    /// Whether this is a joint log of several experiments.
    pub fn is_joint(&self) -> bool {
        !self.parts.is_empty()
    }

    /// The experiments of a joint log (empty for one log).
    pub fn parts(&self) -> &[Part] {
        &self.parts
    }

    /// Experiment `i` of a joint log as a log of its own (the log itself for one log).
    pub fn part(&self, i: usize) -> TimeData {
        match self.parts.get(i) {
            None => self.clone(),
            Some(p) => TimeData {
                t: self.t[p.rows.clone()].to_vec(),
                u: self.u[p.rows.clone()].to_vec(),
                y: self.y[p.rows.clone()].to_vec(),
                parts: vec![],
            },
        }
    }

    /// The common sample interval when the times are uniform (every `t_i` within `1e-6` of a
    /// step of `t_0 + i T`; a joint log: every experiment, at one step), else `None`.
    pub fn uniform_step(&self) -> Option<f64> {
        if self.is_joint() {
            // Every experiment uniform, at the first one's step.
            let steps: Option<Vec<f64>> = (0..self.parts.len())
                .map(|i| self.part(i).uniform_step())
                .collect();
            let steps = steps?;
            return steps
                .iter()
                .all(|s| (s - steps[0]).abs() <= 1e-6 * steps[0])
                .then_some(steps[0]);
        }
        let n = self.t.len();
        let dt = (self.t[n - 1] - self.t[0]) / (n - 1) as f64;
        let uniform = self
            .t
            .iter()
            .enumerate()
            .all(|(i, &t)| (t - self.t[0] - i as f64 * dt).abs() <= 1e-6 * dt);
        uniform.then_some(dt)
    }

    /// The input's changes `(row, u_i - u_(i-1))`, with `u_(-1)` the input before the log: `u_0`
    /// for a loop at rest at `t_0` (an offset fit), 0 for a zero initial state. An input that
    /// never changes is refused: it excites nothing.
    pub fn input_changes(&self, before: f64) -> Result<Vec<(usize, f64)>> {
        let mut previous = before;
        let mut out = vec![];
        for (i, &u) in self.u.iter().enumerate() {
            if u != previous {
                out.push((i, u - previous));
            }
            previous = u;
        }
        if out.is_empty() {
            return Err(Error::InvalidParameter {
                name: "data",
                value: format!("column u is constant ({})", self.u[0]),
                expected: "an input that changes during the log (a step, a PRBS, any excitation); a constant input excites nothing",
            });
        }
        Ok(out)
    }

    /// The experiment's length `t_last - t_0` (a joint log: its longest experiment's).
    pub fn span(&self) -> f64 {
        if self.is_joint() {
            return (0..self.parts.len())
                .map(|i| self.part(i).span())
                .fold(0.0, f64::max);
        }
        self.t[self.t.len() - 1] - self.t[0]
    }

    /// The mean sample interval (a joint log: its finest experiment's).
    pub fn mean_step(&self) -> f64 {
        if self.is_joint() {
            return (0..self.parts.len())
                .map(|i| self.part(i).mean_step())
                .fold(f64::INFINITY, f64::min);
        }
        self.span() / (self.t.len() - 1).max(1) as f64
    }
}

impl FrequencyData {
    /// From magnitude (dB) and phase (degrees) columns.
    pub fn from_bode(omega: Vec<f64>, magnitude_db: Vec<f64>, phase_deg: Vec<f64>) -> Result<Self> {
        mismatched(&[
            ("omega", omega.len()),
            ("magnitude_db", magnitude_db.len()),
            ("phase_deg", phase_deg.len()),
        ])?;
        finite("magnitude_db", &magnitude_db)?;
        finite("phase_deg", &phase_deg)?;
        let response = magnitude_db
            .iter()
            .zip(&phase_deg)
            .map(|(m, p)| C::from_polar(10f64.powf(m / 20.0), p.to_radians()))
            .collect();
        FrequencyData::new(omega, response)
    }

    /// From real and imaginary parts.
    pub fn from_parts(omega: Vec<f64>, re: Vec<f64>, im: Vec<f64>) -> Result<Self> {
        mismatched(&[("omega", omega.len()), ("re", re.len()), ("im", im.len())])?;
        finite("re", &re)?;
        finite("im", &im)?;
        let response = re.iter().zip(&im).map(|(a, b)| C::new(*a, *b)).collect();
        FrequencyData::new(omega, response)
    }

    /// Check: at least [`MIN_SAMPLES`] points, positive finite frequencies, nonzero responses.
    pub fn new(omega: Vec<f64>, response: Vec<C>) -> Result<Self> {
        mismatched(&[("omega", omega.len()), ("response", response.len())])?;
        enough(omega.len())?;
        finite("omega", &omega)?;
        if let Some(i) = omega.iter().position(|&w| w <= 0.0) {
            return Err(Error::InvalidParameter {
                name: "data",
                value: format!("column omega, row {}: {}", i + 1, omega[i]),
                expected: "frequencies > 0 (rad/s)",
            });
        }
        if let Some(i) = response
            .iter()
            .position(|g| !(g.norm() > 0.0 && g.is_finite()))
        {
            return Err(Error::InvalidParameter {
                name: "data",
                value: format!("row {}: G = {}", i + 1, response[i]),
                expected: "a finite, nonzero response at every frequency",
            });
        }
        let ln_omega = omega.iter().map(|w| w.ln()).collect();
        Ok(FrequencyData {
            omega,
            response,
            ln_omega,
        })
    }
}

impl FrequencyData {
    /// `ln omega` at each frequency.
    pub fn ln_omega(&self) -> &[f64] {
        &self.ln_omega
    }
}

impl Data {
    /// From named columns (a CSV header or Parquet schema): `t, u, y`, or `omega` with
    /// `magnitude_db, phase_deg` or `re, im`.
    pub fn from_columns(columns: Vec<(String, Vec<f64>)>) -> Result<Data> {
        let mut columns = columns;
        let mut take = |name: &str| -> Option<Vec<f64>> {
            let i = columns.iter().position(|(n, _)| n.trim() == name)?;
            Some(columns.remove(i).1)
        };
        let time = (take("t"), take("u"), take("y"));
        let bode = (take("omega"), take("magnitude_db"), take("phase_deg"));
        let parts = (take("re"), take("im"));
        match (time, bode, parts) {
            ((Some(t), Some(u), Some(y)), _, _) => Ok(Data::Time(TimeData::new(t, u, y)?)),
            (_, (Some(w), Some(m), Some(p)), _) => {
                Ok(Data::Frequency(FrequencyData::from_bode(w, m, p)?))
            }
            (_, (Some(w), None, None), (Some(re), Some(im))) => {
                Ok(Data::Frequency(FrequencyData::from_parts(w, re, im)?))
            }
            ((t, u, y), (w, m, p), (re, im)) => {
                let present: Vec<&str> = [
                    ("t", t.is_some()),
                    ("u", u.is_some()),
                    ("y", y.is_some()),
                    ("omega", w.is_some()),
                    ("magnitude_db", m.is_some()),
                    ("phase_deg", p.is_some()),
                    ("re", re.is_some()),
                    ("im", im.is_some()),
                ]
                .iter()
                .filter(|c| c.1)
                .map(|c| c.0)
                .collect();
                Err(Error::InvalidParameter {
                    name: "data",
                    value: format!(
                        "columns {}",
                        if present.is_empty() {
                            "(none of the known ones)".to_string()
                        } else {
                            present.join(", ")
                        }
                    ),
                    expected: "columns t, u, y (time data), or omega, magnitude_db, phase_deg, or omega, re, im (frequency data)",
                })
            }
        }
    }
}
