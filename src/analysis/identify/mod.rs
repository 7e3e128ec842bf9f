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
mod init;
pub mod model;
mod profile;
pub mod response;
mod stats;
pub mod structure;
mod summary;
mod units;

pub use data::{Data, FrequencyData, TimeData};
pub use model::{DelayMode, Kind, Model, Parameter, TimePlan, TEMPLATES};
pub use response::{Fraction, StepResponse, Term};
pub use stats::Whiteness;
pub use summary::PlantFlags;

use crate::error::{Error, Result};
use crate::model::plant::PlantValues;
use fit::{Local, Map};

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
    /// The first guess and how it was found.
    pub first_guess: String,
    /// Local fits run, and how many reached the best cost (within 1e-6 relative).
    pub runs: usize,
    /// See [`Identification::runs`].
    pub agreeing_runs: usize,
    /// Model evaluations in all.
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

/// The problem a fit solves: residuals of the free parameters.
struct Objective<'a> {
    model: &'a Model,
    data: &'a Data,
    plan: Option<TimePlan>,
}

impl Objective<'_> {
    fn residuals(&self, free: &[f64]) -> Option<Vec<f64>> {
        let values = self.model.expand(free);
        match self.data {
            Data::Time(d) => {
                let y = self
                    .model
                    .time_output(&values, d, self.plan.as_ref()?)
                    .ok()?;
                Some(y.iter().zip(&d.y).map(|(m, y)| m - y).collect())
            }
            Data::Frequency(d) => {
                let g = self.model.frequency_output(&values, d).ok()?;
                let mut r = Vec::with_capacity(2 * g.len());
                for (m, g) in g.iter().zip(&d.response) {
                    let e = (m - g) / g.norm();
                    r.push(e.re);
                    r.push(e.im);
                }
                Some(r)
            }
        }
    }

    fn count(&self) -> usize {
        match self.data {
            Data::Time(d) => d.t.len(),
            Data::Frequency(d) => 2 * d.omega.len(),
        }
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
    Model::new(
        &options.model,
        delay,
        offset,
        &options.fix,
        &options.bounds,
        max_delay,
    )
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
/// level, which the at-rest hypothesis fits.)
pub fn identify(data: &Data, options: &Options) -> Result<Identification> {
    if options.model.trim() == "auto" {
        return structure::choose(data, options, None);
    }
    let names_delay = options.fix.contains_key(model::DELAY)
        || options.init.contains_key(model::DELAY)
        || options.bounds.iter().any(|b| b.0 == model::DELAY);
    if options.delay.is_some() || names_delay {
        let free = Options {
            delay: options.delay.or(Some(DelayMode::Free)),
            ..options.clone()
        };
        return identify_state(data, &free);
    }
    let with = |delay| Options {
        delay: Some(delay),
        ..options.clone()
    };
    let free = identify_state(data, &with(DelayMode::Free));
    let none = identify_state(data, &with(DelayMode::None));
    // Bad input is the user's to hear, not a hypothesis that failed to fit (the free
    // hypothesis's words first: it names every parameter, the delay too).
    for result in [&free, &none] {
        if let Err(e @ (Error::InvalidParameter { .. } | Error::Parse { .. })) = result {
            return Err(e.clone());
        }
    }
    let (mut kept, dropped) = better(free, none, bic)?;
    let has_delay = kept.free.iter().any(|n| n == model::DELAY);
    kept.delay_choice =
        Some(match dropped {
            Ok(d) => {
                format!(
            "{}, chosen by the data: BIC {:.1} against {:.1} {} (fit {:.2} % against {:.2} %)",
            if has_delay { "free" } else { "none" },
            bic(&kept),
            bic(&d),
            if has_delay { "without a delay" } else { "with a free delay" },
            kept.fit_percent,
            d.fit_percent
        )
            }
            Err(e) => format!(
                "{} (the other hypothesis could not be fitted: {e})",
                if has_delay { "free" } else { "none" }
            ),
        });
    Ok(kept)
}

/// Akaike's information criterion of a least-squares fit, `n ln(SSR/n) + 2 k`.
fn aic(f: &Identification) -> f64 {
    let n = f.samples as f64;
    n * (f.rms_residual * f.rms_residual)
        .max(f64::MIN_POSITIVE)
        .ln()
        + 2.0 * f.free.len() as f64
}

/// Schwarz's Bayesian criterion, `n ln(SSR/n) + k ln n`: for nested models (a delay or none)
/// it keeps the smaller one unless the data need the larger (AIC keeps a spurious delay about
/// one time in six).
fn bic(f: &Identification) -> f64 {
    let n = f.samples as f64;
    aic(f) + f.free.len() as f64 * (n.ln() - 2.0)
}

/// The better of two fits by `criterion` (the first on a tie), and the other (or why it failed).
fn better(
    first: Result<Identification>,
    second: Result<Identification>,
    criterion: fn(&Identification) -> f64,
) -> Result<(Identification, Result<Identification>)> {
    Ok(match (first, second) {
        (Ok(a), Ok(b)) => {
            if criterion(&b) < criterion(&a) {
                (b, Ok(a))
            } else {
                (a, Ok(b))
            }
        }
        (Ok(a), Err(e)) | (Err(e), Ok(a)) => (a, Err(e)),
        (Err(e), Err(_)) => return Err(e),
    })
}

/// [`identify`] with the delay mode given: the initial state chosen by the data (see there).
fn identify_state(data: &Data, options: &Options) -> Result<Identification> {
    let other = match data {
        Data::Time(d) if options.initial_state_from_data && d.u[0] != 0.0 => Some(Options {
            offset: !options.offset,
            initial_state_from_data: false,
            ..options.clone()
        }),
        _ => None,
    };
    let first = identify_one(data, options);
    let Some(other) = other else {
        return first;
    };
    let second = identify_one(data, &other);
    let (mut kept, dropped) = better(first, second, aic)?;
    match dropped {
        Ok(d) => kept.initial_state.push_str(&format!(
            "; chosen by the data (the first input is {}, not 0): AIC {:.1} against {:.1} for {} (fit {:.2} % against {:.2} %)",
            crate::format::number(kept_first_input(data)),
            aic(&kept),
            aic(&d),
            d.initial_state,
            kept.fit_percent,
            d.fit_percent
        )),
        Err(e) => kept.initial_state.push_str(&format!(
            "; the other initial state could not be fitted ({e})"
        )),
    }
    Ok(kept)
}

fn kept_first_input(data: &Data) -> f64 {
    match data {
        Data::Time(d) => d.u[0],
        Data::Frequency(_) => 0.0,
    }
}

/// [`identify`] with the initial state of `options` as given.
fn identify_one(data: &Data, options: &Options) -> Result<Identification> {
    let model = model_for(data, options)?;
    let free = model.free();
    let plan = match data {
        Data::Time(d) => Some(TimePlan::new(&model, d)?),
        Data::Frequency(_) => None,
    };
    let objective = Objective {
        model: &model,
        data,
        plan,
    };
    let m = objective.count();
    if m <= free.len() + 1 {
        return Err(Error::InvalidParameter {
            name: "data",
            value: format!("{m} residuals for {} free parameters", free.len()),
            expected: "more data points than free parameters + 1",
        });
    }
    for name in options.init.keys() {
        if options.fix.contains_key(name) {
            return Err(Error::invalid(
                "init",
                name,
                "a parameter given by --init or --fix, not both",
            ));
        }
        if !model.parameters.iter().any(|p| &p.name == name) {
            return Err(Error::Parse {
                name: "init",
                input: name.clone(),
                reason: format!(
                    "the model has no parameter {name:?}; its parameters are {}",
                    model
                        .parameters
                        .iter()
                        .map(|p| p.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            });
        }
    }
    let guess = match data {
        Data::Time(d) => init::time_guess(&model, d, &options.init),
        Data::Frequency(d) => init::frequency_guess(&model, d, &options.init),
    };
    for &i in &free {
        let p = &model.parameters[i];
        let v = guess.values[i];
        if !(v >= p.bounds.0 && v <= p.bounds.1) {
            return Err(Error::invalid(
                if options.init.contains_key(&p.name) { "init" } else { "bounds" },
                format!("{}={} (bounds {}:{})", p.name, crate::format::number(v), p.bounds.0, p.bounds.1),
                "bounds that contain the start (give --init NAME=VALUE inside them, or widen --bounds)",
            ));
        }
    }
    let maps: Vec<Map> = free
        .iter()
        .map(|&i| Map::new(model.parameters[i].bounds))
        .collect();
    let start: Vec<f64> = free.iter().map(|&i| guess.values[i]).collect();
    let spread: Vec<fit::Spread> = free.iter().map(|&i| guess.spread[i]).collect();
    let residuals = |p: &[f64]| objective.residuals(p);
    if residuals(&start).is_none() {
        // Say why: the model's own error at the first guess (improper, a multiple pole, ...).
        let why = match (data, &objective.plan) {
            (Data::Time(d), Some(plan)) => model.time_output(&guess.values, d, plan).err(),
            (Data::Frequency(d), _) => model.frequency_output(&guess.values, d).err(),
            _ => None,
        };
        return Err(Error::Numerical(format!(
            "the model cannot be evaluated at the first guess {}{} (give --init values)",
            model.describe(&guess.values),
            why.map(|e| format!(": {e}")).unwrap_or_default()
        )));
    }
    let starts = fit::Starts {
        draws: options.draws,
        runs: options.runs.max(1),
        seed: options.seed,
    };
    let runs = local_fits(
        &model,
        data,
        &objective,
        (&maps, &start, &spread),
        starts,
        m,
    );
    if runs.is_empty() {
        return Err(Error::Numerical(
            "no local fit converged (give --init values)".into(),
        ));
    }
    summarise_best(&model, data, &residuals, &runs, &maps, &guess.method)
}

/// The seeded multi-start, run with time in units of the data's own time scale where the model
/// allows it ([`units::UnitFree`]: the same path in every unit the log is written in); the
/// results in the data's parameters, the best first.
fn local_fits(
    model: &Model,
    data: &Data,
    objective: &Objective,
    (maps, start, spread): (&[Map], &[f64], &[fit::Spread]),
    starts: fit::Starts,
    m: usize,
) -> Vec<Local> {
    let residuals = |p: &[f64]| objective.residuals(p);
    let Some(unit) = units::UnitFree::new(model, units::time_scale(data)) else {
        return fit::multi_start(&residuals, maps, start, spread, starts, m);
    };
    let Some(start_u) = unit.in_fit_units(model, start) else {
        return fit::multi_start(&residuals, maps, start, spread, starts, m);
    };
    let free = model.free();
    let maps_u: Vec<Map> = free
        .iter()
        .enumerate()
        .map(|(at, &i)| {
            let (lo, hi) = model.parameters[i].bounds;
            Map::new((unit.bound(at, lo), unit.bound(at, hi)))
        })
        .collect();
    let spread_u: Vec<fit::Spread> = spread
        .iter()
        .enumerate()
        .map(|(at, s)| match *s {
            fit::Spread::Decades(c, d) if start[at] != 0.0 => {
                fit::Spread::Decades(c * start_u[at] / start[at], d)
            }
            fit::Spread::Uniform(lo, hi) => {
                fit::Spread::Uniform(unit.bound(at, lo), unit.bound(at, hi))
            }
            other => other,
        })
        .collect();
    let in_unit = |q: &[f64]| objective.residuals(&unit.to_data(model, q)?);
    let mut runs: Vec<Local> = fit::multi_start(&in_unit, &maps_u, &start_u, &spread_u, starts, m)
        .into_iter()
        .filter_map(|mut r| {
            r.values = unit.to_data(model, &r.values)?;
            Some(r)
        })
        .collect();
    runs.sort_by(|a, b| a.ssr.total_cmp(&b.ssr));
    runs
}

/// The best local fit whose statistics can be formed: one that ended where the model cannot be
/// evaluated next to it (a degenerate point, e.g. two equal exponents) gives way to the next,
/// and the result says so.
fn summarise_best(
    model: &Model,
    data: &Data,
    residuals: &fit::Residuals,
    runs: &[Local],
    maps: &[Map],
    method: &str,
) -> Result<Identification> {
    let mut skipped: Vec<(f64, String)> = Vec::new();
    for best in runs {
        match summary::summarise(model, data, residuals, best, runs, maps, method.to_string()) {
            Ok(mut fit) => {
                if let Some((ssr, why)) = skipped.first() {
                    fit.warnings.push(format!(
                        "{} better local fit(s) (the best at {}: residual sum of squares {} against {}) could not be summarised ({why}): the best that could is reported; --init or --bounds away from that point may do better",
                        skipped.len(),
                        model.describe(&model.expand(&runs[0].values)),
                        crate::format::significant(*ssr, 6),
                        crate::format::significant(best.ssr, 6),
                    ));
                }
                return Ok(fit);
            }
            Err(e) => skipped.push((best.ssr, e.to_string())),
        }
    }
    let (_, why) = skipped.swap_remove(0);
    Err(Error::Numerical(format!(
        "no local fit of the {} runs could be summarised: {why} (give --init or --bounds)",
        runs.len()
    )))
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
