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
        Ok(TimeData { t, u, y })
    }

    /// The common sample interval when the times are uniform (every `t_i` within `1e-6` of a
    /// step of `t_0 + i T`), else `None`.
    pub fn uniform_step(&self) -> Option<f64> {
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

    /// The experiment's length `t_last - t_0`.
    pub fn span(&self) -> f64 {
        self.t[self.t.len() - 1] - self.t[0]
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
