//! System identification: a fractional-order plant *with its uncertainty* from a logged
//! experiment (`t, u, y`) or a measured frequency response, ready for `robust` and `tune`.
//!
//! - [`data`]: the measurements, checked (every refusal names the column and row);
//! - [`model`]: a plant expression's named parameters, the delay and the output offset, and the
//!   model's output: exactly at the samples under the measured, held input (time data), or
//!   `G(j omega) e^{-j omega delay}` (frequency data);
//! - [`response`]: step and frequency responses at real exponents (Talbot inversion with the
//!   principal-sheet poles removed);
//! - `init`, `fit`: first guesses (heuristics; Levy's linear step for frequency data), bounded
//!   Levenberg–Marquardt, seeded multi-start;
//! - [`sensitivity`]: the step response's derivatives in the model's parameters (the fit's
//!   Jacobian on time data, [`Model::time_jacobian`]);
//! - `stats`: covariance, intervals, correlations, rank, fit %, residual whiteness.
//!
//! ```
//! use foadrc::analysis::identify::{identify, Data, Options, TimeData};
//! // A logged unit step of 2/(3 s^0.8 + 1), without noise.
//! let t: Vec<f64> = (0..200).map(|i| i as f64 * 0.1).collect();
//! let truth = foadrc::analysis::identify::StepResponse::new(&foadrc::analysis::identify::Fraction {
//!     numerator: vec![foadrc::analysis::identify::Term { coefficient: 2.0, exponent: 0.0 }],
//!     denominator: vec![
//!         foadrc::analysis::identify::Term { coefficient: 3.0, exponent: 0.8 },
//!         foadrc::analysis::identify::Term { coefficient: 1.0, exponent: 0.0 },
//!     ],
//! }).unwrap();
//! let y: Vec<f64> = t.iter().map(|&t| truth.at(t)).collect();
//! let data = Data::Time(TimeData::new(t, vec![1.0; 200], y).unwrap());
//! let options = Options { model: "k/(T*s^alpha + 1)".into(), offset: false, ..Options::default() };
//! let fit = identify(&data, &options).unwrap();
//! let alpha = fit.estimate("alpha").unwrap();
//! assert!((alpha.value - 0.8).abs() < 1e-6, "{}", alpha.value);
//! assert!(fit.fit_percent > 99.99);
//! ```

pub mod data;
mod fit;
mod hypothesis;
mod init;
mod joint;
pub mod model;
mod profile;
pub mod response;
pub mod sensitivity;
mod stats;
pub mod structure;
mod summary;
mod units;

pub use data::{Data, FrequencyData, Part, TimeData};
pub use joint::{identify_joint, Consistency, LogFit, OwnFit, CONSISTENCY_P};
pub use model::{DelayMode, Kind, Model, Parameter, TimePlan, TEMPLATES};
pub use response::{Fraction, StepResponse, Term};
pub use stats::Whiteness;
pub use summary::PlantFlags;

use crate::error::{Error, Result};
use crate::model::plant::PlantValues;

/// What to fit and how.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// A plant expression with named parameters, a template name ([`TEMPLATES`]), or `auto`:
    /// the structure chosen by the data ([`structure`]).
    pub model: String,
    /// The delay: `None` lets the data choose for every model (fitted free and without a
    /// delay, the smaller BIC kept; see [`Identification::delay_choice`]).
    pub delay: Option<DelayMode>,
    /// Time data: fit the output's initial level (the loop at rest at `t_0` with the input
    /// `u_0`). Without it the plant starts from zero state with zero input before `t_0`.
    pub offset: bool,
    /// Time data whose first input is not 0: fit the other initial state too (zero state, or
    /// at rest at `u_0`) and keep the better by AIC, saying so ([`identify`]); `offset` is then
    /// only the first hypothesis.
    pub initial_state_from_data: bool,
    /// Starting values (others are guessed).
    pub init: PlantValues,
    /// Parameters held at values.
    pub fix: PlantValues,
    /// Bounds `(name, lo, hi)`.
    pub bounds: Vec<(String, f64, f64)>,
    /// Local fits run (the first guess and the best screened draws).
    pub runs: usize,
    /// Seeded starts screened by one evaluation each.
    pub draws: usize,
    /// The seed of the draws.
    pub seed: u64,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            model: "ffopdt".into(),
            delay: None,
            offset: true,
            initial_state_from_data: true,
            init: PlantValues::new(),
            fix: PlantValues::new(),
            bounds: vec![],
            runs: 4,
            draws: 32,
            seed: 1,
        }
    }
}

/// One parameter's estimate.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Estimate {
    /// The parameter's name.
    pub name: String,
    /// What it is.
    pub kind: Kind,
    /// The estimate (or the fixed value).
    pub value: f64,
    /// Held at its value (`--fix`).
    pub fixed: bool,
    /// Standard error (`None` when fixed, infinite when the data do not determine it).
    pub standard_error: Option<f64>,
    /// The 95 % confidence interval.
    pub interval: (f64, f64),
    /// `linear` (Jacobian and Student's t), `profile` (profile likelihood), or `fixed`.
    pub interval_method: &'static str,
    /// The estimate sits on a bound.
    pub at_bound: bool,
}

/// The result of [`identify`].
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Identification {
    /// The plant expression fitted.
    pub model: String,
    /// `time` or `frequency`.
    pub data_kind: &'static str,
    /// Samples (time) or frequencies.
    pub samples: usize,
    /// How the initial state was treated (time data).
    pub initial_state: String,
    /// How the delay was chosen when no delay mode was given: fitted free and without, the
    /// smaller BIC kept (`None` when the mode was given).
    pub delay_choice: Option<String>,
    /// Every parameter, in the model's order.
    pub estimates: Vec<Estimate>,
    /// The free parameters, the order of [`Identification::correlation`].
    pub free: Vec<String>,
    /// With `--model auto`: the structures fitted, ranked, and why this one was kept.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub structure: Option<structure::StructureChoice>,
    /// Correlations of the free parameters (`NaN` where undetermined).
    pub correlation: Vec<Vec<f64>>,
    /// The time unit (in the data's) the correlations and the conditioning are taken in: the
    /// one that separates the parameters best, so that identifiability does not depend on the
    /// unit the log is written in (`None` when no correlation depends on the unit; see
    /// `units`).
    pub correlation_time_unit: Option<f64>,
    /// Smallest over largest singular value of the column-scaled Jacobian (in that unit).
    pub conditioning: f64,
    /// Identifiability and fit warnings (each names the parameters).
    pub warnings: Vec<String>,
    /// No correlation above 0.99, a full-rank Jacobian and no equally good distinct minimum.
    pub identifiable: bool,
    /// Fit % (FOMCON): `100 (1 - |y - y_model| / |y - mean(y)|)` (complex for frequency data).
    pub fit_percent: f64,
    /// RMS of the residuals (relative ones for frequency data).
    pub rms_residual: f64,
    /// Residual degrees of freedom.
    pub dof: usize,
    /// Whiteness of the residuals (time data).
    pub whiteness: Option<Whiteness>,
    /// Fit % on the validation data, when given.
    pub validation_fit_percent: Option<f64>,
    /// The validation data's own initial state (chosen by that data, see [`validation`]).
    pub validation_initial_state: Option<String>,
    /// A joint fit of several logs ([`identify_joint`]): each log, in order, and how the joint
    /// model and its own fit do on it (empty for one log).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub logs: Vec<LogFit>,
    /// A joint fit: whether one plant explains every log.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub consistency: Option<Consistency>,
    /// The first guess and how it was found.
    pub first_guess: String,
    /// Local fits run, and how many reached the best cost (within 1e-6 relative).
    pub runs: usize,
    /// See [`Identification::runs`].
    pub agreeing_runs: usize,
    /// Model evaluations in all (an analytic Jacobian, one pass over the data, counts as one).
    pub evaluations: usize,
    /// How the Jacobians were formed.
    pub jacobian: &'static str,
    /// The identified plant as flags for `robust` and `tune`.
    pub plant: PlantFlags,
    /// The model's output at the data (time data), for figures.
    #[serde(skip)]
    pub model_output: Vec<f64>,
    /// The model's response at the data's frequencies (frequency data), for figures.
    #[serde(skip)]
    pub model_response: Vec<num_complex::Complex64>,
}

impl Identification {
    /// The estimate of a named parameter.
    pub fn estimate(&self, name: &str) -> Option<&Estimate> {
        self.estimates.iter().find(|e| e.name == name)
    }
}

/// Build the model of `options` for `data`.
pub fn model_for(data: &Data, options: &Options) -> Result<Model> {
    // (No delay mode given: `identify` fits both; a model built for other uses has the delay
    // as a parameter, which a fit without one leaves at 0.)
    let delay = options.delay.unwrap_or(DelayMode::Free);
    if let (Some(DelayMode::Fixed(tau)), Data::Time(d)) = (options.delay, data) {
        if tau >= d.span() {
            return Err(Error::InvalidParameter {
                name: "delay",
                value: format!(
                    "{} s (the log spans {} s)",
                    crate::format::number(tau),
                    crate::format::number(d.span())
                ),
                expected: "a fixed delay shorter than the log (the output must see the input)",
            });
        }
    }
    let (offset, max_delay) = match data {
        Data::Time(d) => (options.offset, 0.5 * d.span()),
        Data::Frequency(d) => {
            let w_min = d.omega.iter().cloned().fold(f64::INFINITY, f64::min);
            (false, std::f64::consts::PI / w_min)
        }
    };
    match data {
        Data::Time(d) if d.is_joint() => {
            let at_rest: Vec<bool> = d.parts().iter().map(|p| p.at_rest).collect();
            Model::joint(
                &options.model,
                delay,
                &at_rest,
                &options.fix,
                &options.bounds,
                max_delay,
            )
        }
        _ => Model::new(
            &options.model,
            delay,
            offset,
            &options.fix,
            &options.bounds,
            max_delay,
        ),
    }
}

/// Fit `options.model` to `data`: estimates, standard errors, 95 % intervals, correlations,
/// identifiability warnings, fit %, residual whiteness, and the plant as `robust`/`tune` flags.
///
/// The initial state of time data is the data's: when the first input is not 0 (a log that
/// starts with the input applied, or at an operating point) and
/// [`Options::initial_state_from_data`] is set, both hypotheses are fitted — zero state and
/// zero input before `t_0`, and at rest at `t_0` with the input `u_0` and an output level
/// (`offset`) — and the one with the smaller AIC (`n ln(SSR/n) + 2 k`) is kept; its
/// `initial_state` says which and by how much. (With `u_0 = 0` the two coincide but for the
/// level, which the at-rest hypothesis fits.) Without a delay mode the delay is chosen the
/// same way (free or none, by BIC). The hypotheses race (module `hypothesis`): one far behind after
/// its first local fits is not fitted further, and only the one kept is summarised.
pub fn identify(data: &Data, options: &Options) -> Result<Identification> {
    identify_with(data, options, true)
}

/// [`identify`]; without `profile` every interval is linear (no likelihood profile: the
/// summary of a candidate structure that may not be kept).
fn identify_with(data: &Data, options: &Options, profile: bool) -> Result<Identification> {
    if options.model.trim() == "auto" {
        return structure::choose(data, options, None);
    }
    fit_hypotheses(data, options)?.summarise(profile)
}

/// Every hypothesis of one model fitted (the race run), ready to be summarised, as often as
/// asked (a candidate structure first with linear intervals, again in full once kept).
struct Hypotheses<'a> {
    data: &'a Data,
    fitted: Vec<Result<hypothesis::Fitted<'a>>>,
    /// The hypotheses' count per delay mode, in `fitted`'s order.
    shape: Vec<usize>,
}

/// The hypotheses of `options` (delay modes, and per mode its initial states: the one asked for
/// first), fitted.
fn fit_hypotheses<'a>(data: &'a Data, options: &Options) -> Result<Hypotheses<'a>> {
    let names_delay = options.fix.contains_key(model::DELAY)
        || options.init.contains_key(model::DELAY)
        || options.bounds.iter().any(|b| b.0 == model::DELAY);
    let modes = if options.delay.is_some() || names_delay {
        vec![options.delay.unwrap_or(DelayMode::Free)]
    } else {
        vec![DelayMode::Free, DelayMode::None]
    };
    let hypotheses: Vec<Vec<Options>> = modes
        .iter()
        .map(|&delay| {
            let first = Options {
                delay: Some(delay),
                ..options.clone()
            };
            let mut states = vec![first.clone()];
            if matches!(data, Data::Time(d) if options.initial_state_from_data && !d.is_joint() && d.u[0] != 0.0) {
                states.push(Options {
                    offset: !options.offset,
                    initial_state_from_data: false,
                    ..first
                });
            }
            states
        })
        .collect();
    let setups = hypotheses
        .iter()
        .flatten()
        .map(|o| hypothesis::Setup::new(data, o))
        .collect();
    Ok(Hypotheses {
        data,
        fitted: hypothesis::race(setups),
        shape: hypotheses.iter().map(Vec::len).collect(),
    })
}

impl Hypotheses<'_> {
    /// The kept hypothesis summarised (with `profile`, intervals checked against the likelihood
    /// profile); one whose summary fails gives way to the next best.
    fn summarise(&self, profile: bool) -> Result<Identification> {
        let mut fitted: Vec<Result<&hypothesis::Fitted>> = self
            .fitted
            .iter()
            .map(|f| f.as_ref().map_err(Clone::clone))
            .collect();
        loop {
            let choice = choose(self.data, &fitted, &self.shape, self.shape.len() > 1)?;
            let kept = fitted[choice.index]
                .as_ref()
                .expect("chosen from the fitted");
            match kept.summarise(profile) {
                Ok(mut fit) => {
                    fit.initial_state.push_str(&choice.state_note);
                    fit.delay_choice = choice.delay_note;
                    return Ok(fit);
                }
                Err(e) => fitted[choice.index] = Err(e),
            }
        }
    }
}

/// The hypothesis kept, and what the output says of the choice.
struct Choice {
    index: usize,
    state_note: String,
    delay_note: Option<String>,
}

/// The initial state per delay mode by AIC, then the delay by BIC (when the data choose it);
/// `shape` is the hypotheses' count per delay mode, in `fitted`'s order.
fn choose(
    data: &Data,
    fitted: &[Result<&hypothesis::Fitted>],
    shape: &[usize],
    delay_by_data: bool,
) -> Result<Choice> {
    let mut per_mode: Vec<Result<(usize, String)>> = vec![];
    let mut at = 0;
    for &count in shape {
        let kept = match count {
            1 => fitted[at]
                .as_ref()
                .map(|_| (at, String::new()))
                .map_err(Clone::clone),
            _ => better(&fitted[at..at + count], |f| (f.stopped.is_some(), f.aic())).map(|(i, other)| {
                let kept = fitted[at + i].as_ref().expect("kept");
                let note = match other {
                    Ok(d) => {
                        let ((kept_fit, _), (other_fit, other_state)) =
                            (kept.fit_and_state(), d.fit_and_state());
                        format!(
                            "; chosen by the data (the first input is {}, not 0): AIC {:.1} against {:.1} for {} (fit {:.2} % against {:.2} %{})",
                            crate::format::number(first_input(data)),
                            kept.aic(),
                            d.aic(),
                            other_state,
                            kept_fit,
                            other_fit,
                            d.stopped_note()
                        )
                    }
                    Err(e) => format!("; the other initial state could not be fitted ({e})"),
                };
                (at + i, note)
            }),
        };
        per_mode.push(kept);
        at += count;
    }
    if !delay_by_data {
        let (index, state_note) = per_mode.swap_remove(0)?;
        return Ok(Choice {
            index,
            state_note,
            delay_note: None,
        });
    }
    // Bad input is the user's to hear, not a hypothesis that failed to fit (the free
    // hypothesis's words first: it names every parameter, the delay too).
    for result in &per_mode {
        if let Err(e @ (Error::InvalidParameter { .. } | Error::Parse { .. })) = result {
            return Err(e.clone());
        }
    }
    let pick = |r: &Result<(usize, String)>| match r {
        Ok((i, _)) => fitted[*i].as_ref().map_err(Clone::clone),
        Err(e) => Err(e.clone()),
    };
    let pair = [pick(&per_mode[0]), pick(&per_mode[1])];
    let (i, other) = better(&pair, |f| (f.stopped.is_some(), f.bic()))?;
    let (index, state_note) = per_mode[i].clone()?;
    let kept = fitted[index].as_ref().expect("kept");
    let has_delay = kept
        .setup
        .model
        .free()
        .iter()
        .any(|&p| kept.setup.model.parameters[p].kind == Kind::Delay);
    let delay_note =
        match other {
            Ok(d) => format!(
            "{}, chosen by the data: BIC {:.1} against {:.1} {} (fit {:.2} % against {:.2} %{})",
            if has_delay { "free" } else { "none" },
            kept.bic(),
            d.bic(),
            if has_delay { "without a delay" } else { "with a free delay" },
            kept.fit_and_state().0,
            d.fit_and_state().0,
            d.stopped_note()
        ),
            Err(e) => format!(
                "{} (the other hypothesis could not be fitted: {e})",
                if has_delay { "free" } else { "none" }
            ),
        };
    Ok(Choice {
        index,
        state_note,
        delay_note: Some(delay_note),
    })
}

/// Akaike's and Schwarz's criteria of a least-squares fit from its sample count, residual rms
/// and free parameters: `n ln(SSR/n) + 2 k` and `n ln(SSR/n) + k ln n`. For nested models (a
/// delay or none) BIC keeps the smaller one unless the data need the larger (AIC keeps a
/// spurious delay about one time in six).
fn information(samples: f64, rms_residual: f64, parameters: usize) -> (f64, f64) {
    let aic = samples * (rms_residual * rms_residual).max(f64::MIN_POSITIVE).ln()
        + 2.0 * parameters as f64;
    (aic, aic + parameters as f64 * (samples.ln() - 2.0))
}

/// Akaike's information criterion of a summarised fit (see [`information`]).
fn aic(f: &Identification) -> f64 {
    information(f.samples as f64, f.rms_residual, f.free.len()).0
}

/// Schwarz's Bayesian criterion of a summarised fit (see [`information`]).
fn bic(f: &Identification) -> f64 {
    information(f.samples as f64, f.rms_residual, f.free.len()).1
}

/// The better of two fitted hypotheses (the index into `pair`) by `key`: (stopped by the race,
/// criterion), the smaller wins (the first on a tie: one run to the end always beats one the
/// race stopped); and the other (or why it failed).
fn better<T>(pair: &[Result<T>], key: impl Fn(&T) -> (bool, f64)) -> Result<(usize, Result<&T>)> {
    Ok(match (&pair[0], &pair[1]) {
        (Ok(a), Ok(b)) => {
            let (ka, kb) = (key(a), key(b));
            if (!kb.0 && ka.0) || (kb.0 == ka.0 && kb.1 < ka.1) {
                (1, Ok(a))
            } else {
                (0, Ok(b))
            }
        }
        (Ok(_), Err(e)) => (0, Err(e.clone())),
        (Err(e), Ok(_)) => (1, Err(e.clone())),
        (Err(e), Err(_)) => return Err(e.clone()),
    })
}

fn first_input(data: &Data) -> f64 {
    match data {
        Data::Time(d) => d.u[0],
        Data::Frequency(_) => 0.0,
    }
}

/// Fit % of an identification's model on other time data (`validate` in the CLI): see
/// [`validation`].
pub fn validation_fit(fit: &Identification, options: &Options, data: &Data) -> Result<f64> {
    validation(fit, options, data).map(|(fit, _)| fit)
}

/// Fit % of an identification's model on other data, and the initial state it was taken with.
/// The initial state is the validation log's own, not the fit's: at rest at its `t_0` with its
/// `u_0` and its own least-squares output level, or (when its first input is not 0) zero state
/// and zero input before `t_0`, whichever fits that log better (the plant's parameters are
/// the estimates in both).
pub fn validation(fit: &Identification, options: &Options, data: &Data) -> Result<(f64, String)> {
    let d = match data {
        Data::Time(d) => d,
        Data::Frequency(f) => {
            let options = Options {
                init: PlantValues::new(),
                bounds: vec![],
                ..options.clone()
            };
            let model = model_for(data, &options)?;
            let g = model.frequency_output(&estimates_for(fit, &model), f)?;
            let percent = summary::complex_fit_percent(&f.response, &g);
            return Ok((percent, "not applicable (frequency data)".into()));
        }
    };
    let mut hypotheses = vec![true];
    if d.u[0] != 0.0 {
        hypotheses.push(false);
    }
    let mut best: Option<(f64, String)> = None;
    for at_rest in hypotheses {
        let options = Options {
            init: PlantValues::new(),
            bounds: vec![],
            offset: at_rest,
            ..options.clone()
        };
        let model = model_for(data, &options)?;
        let mut values = estimates_for(fit, &model);
        let plan = TimePlan::new(&model, d)?;
        if let Some(i) = model.parameters.iter().position(|p| p.kind == Kind::Offset) {
            values[i] = 0.0;
            let y = model.time_output(&values, d, &plan)?;
            values[i] = d.y.iter().zip(&y).map(|(a, b)| a - b).sum::<f64>() / y.len() as f64;
        }
        let y = model.time_output(&values, d, &plan)?;
        let percent = stats::fit_percent(&d.y, &y);
        let state = if at_rest {
            format!(
                "at rest at t = {} with u = {}, its own output level {}",
                crate::format::number(d.t[0]),
                crate::format::number(d.u[0]),
                crate::format::significant(
                    model
                        .parameters
                        .iter()
                        .position(|p| p.kind == Kind::Offset)
                        .map_or(0.0, |i| values[i]),
                    6
                )
            )
        } else {
            format!(
                "zero state and zero input before t = {}",
                crate::format::number(d.t[0])
            )
        };
        if best.as_ref().is_none_or(|(b, _)| percent > *b) {
            best = Some((percent, state));
        }
    }
    best.ok_or_else(|| Error::Numerical("no initial state to validate with".into()))
}

/// The estimates of `fit` in `model`'s parameter order (0 for a parameter it does not have).
fn estimates_for(fit: &Identification, model: &Model) -> Vec<f64> {
    model
        .parameters
        .iter()
        .map(|p| fit.estimate(&p.name).map(|e| e.value).unwrap_or(0.0))
        .collect()
}
