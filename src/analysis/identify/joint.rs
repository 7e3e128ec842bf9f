//! One model fitted to several experiments on the same plant (`identify --data a --data b`).
//!
//! Each log keeps its own time base and its own initial state: the state is chosen by that
//! log alone (its own fit, as [`identify`] chooses it; with `--model auto`, a fit of the
//! `ffopdt` template), and a log at rest has an output level of its own (`offset_N`). The
//! joint fit then has one plant and one delay for every log and its residuals are every log's,
//! each log's weighted by the inverse of its noise's standard deviation (the rms of its own
//! fit: two-stage weighted least squares, the maximum-likelihood fit for logs of unequal
//! Gaussian noise; equal weights would let the noisiest log blur the others' information). It
//! starts from the best single log's estimates (and the seeded draws around them).
//!
//! Each log is fitted on its own with the joint model's structure and delay, and the logs are
//! tested for one plant: the likelihood ratio `n ln(SSR_joint / sum SSR_own)` against
//! chi-square with the parameters the separate fits add; below `p = 0.01` a warning says that
//! one plant does not explain every log (an operating point that moved, a different load).

use super::data::TimeData;
use super::model::Kind;
use super::{identify, stats, structure, Data, Estimate, Identification, Options};
use crate::error::{Error, Result};
use crate::model::plant::PlantValues;
use rayon::prelude::*;
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// Below this p-value the logs are said to disagree.
pub const CONSISTENCY_P: f64 = 0.01;

/// One log of a joint fit, and how the joint model and its own fit do on it.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LogFit {
    /// Its samples.
    pub samples: usize,
    /// Its initial state, as its own fit chose it.
    pub initial_state: String,
    /// At rest at its `t_0` (with its level `offset_N`), or from zero state.
    pub at_rest: bool,
    /// Its residuals' weight in the joint fit (see [`identify_joint`]).
    pub weight: f64,
    /// Fit % of the joint model on this log.
    pub fit_percent: f64,
    /// RMS of the joint model's residuals on this log.
    pub rms_residual: f64,
    /// The log fitted on its own with the joint model's structure, delay and initial state.
    pub own: Option<OwnFit>,
    /// Why it could not be fitted on its own, if it could not.
    pub own_error: Option<String>,
}

/// A log's own fit.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct OwnFit {
    /// Fit %.
    pub fit_percent: f64,
    /// RMS of the residuals.
    pub rms_residual: f64,
    /// Its identifiability verdict.
    pub identifiable: bool,
    /// Its estimates and 95 % intervals.
    pub estimates: Vec<Estimate>,
}

/// Whether one plant explains every log: the likelihood ratio of the joint fit against the
/// logs fitted one by one.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Consistency {
    /// `n ln(SSR_joint / sum SSR_own)` (0 when the separate fits do no better).
    pub likelihood_ratio: f64,
    /// The parameters the separate fits add.
    pub degrees_of_freedom: usize,
    /// Its p-value (chi-square).
    pub p_value: f64,
    /// `p_value >= 0.01`.
    pub consistent: bool,
}

/// Fit one model to every log of `logs` (two or more time logs), as the module documentation
/// describes; `validate` is handed to the structure search of `--model auto`.
///
/// ```no_run
/// use foadrc::analysis::identify::{identify_joint, Options, TimeData};
/// # fn logs() -> Vec<TimeData> { unimplemented!() }
/// let fit = identify_joint(&logs(), &Options::default(), None).unwrap();
/// for (i, log) in fit.logs.iter().enumerate() {
///     println!("log {}: fit {:.2} %", i + 1, log.fit_percent);
/// }
/// ```
pub fn identify_joint(
    logs: &[TimeData],
    options: &Options,
    validate: Option<&Data>,
) -> Result<Identification> {
    if logs.len() < 2 {
        return Err(Error::invalid(
            "data",
            format!("{} log", logs.len()),
            "two or more logs for a joint fit",
        ));
    }
    let auto = options.model.trim() == "auto";
    let first = Options {
        model: if auto {
            "ffopdt".into()
        } else {
            options.model.clone()
        },
        ..options.clone()
    };
    let single: Vec<Result<Identification>> = logs
        .par_iter()
        .enumerate()
        .map(|(i, log)| identify(&Data::Time(log.clone()), &for_log(&first, i)))
        .collect();
    // Bad flags are the user's to hear at once (every log would say the same).
    for fit in &single {
        if let Err(e @ (Error::InvalidParameter { .. } | Error::Parse { .. })) = fit {
            if !matches!(e, Error::InvalidParameter { name: "data", .. }) {
                return Err(e.clone());
            }
        }
    }
    let at_rest: Vec<bool> = single
        .iter()
        .map(|f| match f {
            Ok(f) => f.estimate(super::model::OFFSET).is_some(),
            Err(_) => options.offset,
        })
        .collect();
    let weights = weights(logs, &single);
    let joint = TimeData::joint(logs.iter().cloned().zip(at_rest.iter().copied()).collect())?
        .weighted(&weights)?;
    let data = Data::Time(joint);
    let options_joint = Options {
        initial_state_from_data: false,
        init: if auto {
            options.init.clone()
        } else {
            joint_init(&single, options)
        },
        ..options.clone()
    };
    let mut fit = if auto {
        structure::choose(&data, &options_joint, validate)?
    } else {
        identify(&data, &options_joint)?
    };
    let own = own_fits(logs, &single, &at_rest, &fit, options);
    fit.logs = logs
        .iter()
        .enumerate()
        .map(|(i, log)| log_fit(i, log, &data, &fit, &single, &own, weights[i]))
        .collect();
    fit.consistency = consistency(&fit, &own, &weights);
    if let Some(c) = fit.consistency.as_ref().filter(|c| !c.consistent) {
        fit.warnings.push(format!(
            "the logs disagree: one plant does not explain them all (likelihood ratio {} on {} degrees of freedom, p = {}, against each log fitted on its own, each log weighted by its own noise): compare the logs' own estimates, and fit them apart if the plant moved between them",
            crate::format::significant(c.likelihood_ratio, 4),
            c.degrees_of_freedom,
            crate::format::significant(c.p_value, 3)
        ));
    }
    Ok(fit)
}

/// Each log's weight: the inverse of its noise's standard deviation (the rms of its own first
/// fit; the geometric mean of the others' for a log that could not be fitted alone), scaled so
/// that the weights' samples-weighted mean square is 1 (the weighted residuals then have the
/// pooled noise's scale, in the data's units).
fn weights(logs: &[TimeData], single: &[Result<Identification>]) -> Vec<f64> {
    let sigma: Vec<Option<f64>> = logs
        .iter()
        .zip(single)
        .map(|(log, fit)| {
            let range = log.y.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                - log.y.iter().cloned().fold(f64::INFINITY, f64::min);
            // (A floor at rounding's share of the log's range: an exact log is not infinitely
            // better than one in floating point.)
            let floor = 1e-12 * range.max(f64::MIN_POSITIVE);
            fit.as_ref()
                .ok()
                .map(|f| f.rms_residual)
                .filter(|s| s.is_finite())
                .map(|s| s.max(floor))
        })
        .collect();
    let known: Vec<f64> = sigma.iter().flatten().copied().collect();
    let typical = if known.is_empty() {
        1.0
    } else {
        (known.iter().map(|s| s.ln()).sum::<f64>() / known.len() as f64).exp()
    };
    let sigma: Vec<f64> = sigma.iter().map(|s| s.unwrap_or(typical)).collect();
    if sigma.iter().all(|&s| s == sigma[0]) {
        return vec![1.0; sigma.len()];
    }
    let n: f64 = logs.iter().map(|l| l.t.len() as f64).sum();
    let mean_square = logs
        .iter()
        .zip(&sigma)
        .map(|(l, s)| l.t.len() as f64 / (s * s))
        .sum::<f64>()
        / n;
    sigma
        .iter()
        .map(|s| 1.0 / (s * mean_square.sqrt()))
        .collect()
}

/// `options` for log `i` fitted alone: the joint model's level of that log (`offset_N`,
/// `N = i + 1`) is the log's `offset`; the other logs' levels are not its parameters.
fn for_log(options: &Options, i: usize) -> Options {
    let own = format!("{}_{}", super::model::OFFSET, i + 1);
    let rename = |name: &str| -> Option<String> {
        if name == own {
            Some(super::model::OFFSET.to_string())
        } else if name.starts_with("offset_") {
            None
        } else {
            Some(name.to_string())
        }
    };
    let values = |v: &PlantValues| -> PlantValues {
        v.iter()
            .filter_map(|(n, &x)| rename(n).map(|n| (n, x)))
            .collect()
    };
    Options {
        init: values(&options.init),
        fix: values(&options.fix),
        bounds: options
            .bounds
            .iter()
            .filter_map(|(n, lo, hi)| rename(n).map(|n| (n, *lo, *hi)))
            .collect(),
        ..options.clone()
    }
}

/// The joint fit's start: the plant (and delay, when its mode is given) of the log fitted best
/// on its own, every log's own level, the user's `--init` over them.
fn joint_init(single: &[Result<Identification>], options: &Options) -> PlantValues {
    let mut init = PlantValues::new();
    let best = single
        .iter()
        .flatten()
        .max_by(|a, b| a.fit_percent.total_cmp(&b.fit_percent));
    if let Some(best) = best {
        for e in best.estimates.iter().filter(|e| !e.fixed) {
            let delay_mode_given = options.delay.is_some();
            match e.kind {
                Kind::Coefficient | Kind::Exponent => {
                    init.insert(e.name.clone(), e.value);
                }
                Kind::Delay if delay_mode_given => {
                    init.insert(e.name.clone(), e.value);
                }
                _ => {}
            }
        }
    }
    for (i, fit) in single.iter().enumerate() {
        if let Some(level) = fit
            .as_ref()
            .ok()
            .and_then(|f| f.estimate(super::model::OFFSET))
        {
            if !level.fixed {
                init.insert(format!("{}_{}", super::model::OFFSET, i + 1), level.value);
            }
        }
    }
    for (name, &value) in &options.init {
        init.insert(name.clone(), value);
    }
    init.retain(|name, _| !options.fix.contains_key(name));
    init
}

/// Each log fitted on its own with the joint model's structure, delay mode and the log's
/// initial state (the first fits reused where they are that fit), started at the joint
/// estimates.
fn own_fits(
    logs: &[TimeData],
    single: &[Result<Identification>],
    at_rest: &[bool],
    joint: &Identification,
    options: &Options,
) -> Vec<Result<Identification>> {
    let joint_delay = joint
        .estimate(super::model::DELAY)
        .filter(|e| !e.fixed)
        .is_some();
    logs.par_iter()
        .enumerate()
        .map(|(i, log)| {
            if let Ok(f) = &single[i] {
                let delay = f
                    .estimate(super::model::DELAY)
                    .filter(|e| !e.fixed)
                    .is_some();
                if f.model == joint.model && delay == joint_delay {
                    return Ok(f.clone());
                }
            }
            let delay = match options.delay {
                Some(mode) => mode,
                None if joint_delay => super::DelayMode::Free,
                None => super::DelayMode::None,
            };
            let mut init: PlantValues = joint
                .estimates
                .iter()
                .filter(|e| {
                    !e.fixed && matches!(e.kind, Kind::Coefficient | Kind::Exponent | Kind::Delay)
                })
                .map(|e| (e.name.clone(), e.value))
                .collect();
            if delay != super::DelayMode::Free {
                init.remove(super::model::DELAY);
            }
            let own = Options {
                model: joint.model.clone(),
                delay: Some(delay),
                offset: at_rest[i],
                initial_state_from_data: false,
                ..for_log(options, i)
            };
            let own = Options {
                init: own.init.into_iter().chain(init).collect(),
                ..own
            };
            identify(&Data::Time(log.clone()), &own)
        })
        .collect()
}

fn log_fit(
    i: usize,
    log: &TimeData,
    data: &Data,
    fit: &Identification,
    single: &[Result<Identification>],
    own: &[Result<Identification>],
    weight: f64,
) -> LogFit {
    let Data::Time(joint) = data else {
        unreachable!("a joint fit is of time data")
    };
    let rows = joint.parts()[i].rows.clone();
    let model = &fit.model_output[rows];
    let ssr: f64 = model.iter().zip(&log.y).map(|(m, y)| (m - y).powi(2)).sum();
    let (own, own_error) = match &own[i] {
        Ok(f) => (
            Some(OwnFit {
                fit_percent: f.fit_percent,
                rms_residual: f.rms_residual,
                identifiable: f.identifiable,
                estimates: f.estimates.clone(),
            }),
            None,
        ),
        Err(e) => (None, Some(e.to_string())),
    };
    LogFit {
        samples: log.t.len(),
        initial_state: match &single[i] {
            Ok(f) => f.initial_state.clone(),
            Err(e) => format!("as --offset says (its own fit failed: {e})"),
        },
        at_rest: joint.parts()[i].at_rest,
        weight,
        fit_percent: stats::fit_percent(&log.y, model),
        rms_residual: (ssr / log.t.len() as f64).sqrt(),
        own,
        own_error,
    }
}

/// The likelihood-ratio test of one plant for every log (`None` when a log could not be fitted
/// on its own or the separate fits add no parameter).
fn consistency(
    fit: &Identification,
    own: &[Result<Identification>],
    weights: &[f64],
) -> Option<Consistency> {
    let own: Vec<&Identification> = own.iter().map(|f| f.as_ref().ok()).collect::<Option<_>>()?;
    let own_parameters: usize = own.iter().map(|f| f.free.len()).sum();
    let degrees_of_freedom = own_parameters
        .checked_sub(fit.free.len())
        .filter(|&d| d > 0)?;
    // Each own fit's residual sum of squares weighted as the joint fit weighs that log's.
    let own_ssr: f64 = own
        .iter()
        .zip(weights)
        .map(|(f, w)| (w * f.rms_residual).powi(2) * f.samples as f64)
        .sum();
    let joint_ssr = fit.rms_residual.powi(2) * fit.samples as f64;
    if !(own_ssr > 0.0 && joint_ssr.is_finite()) {
        return None;
    }
    let likelihood_ratio = (fit.samples as f64 * (joint_ssr / own_ssr).ln()).max(0.0);
    let p_value = ChiSquared::new(degrees_of_freedom as f64)
        .map(|c| 1.0 - c.cdf(likelihood_ratio))
        .ok()
        .filter(|p| p.is_finite())?;
    Some(Consistency {
        likelihood_ratio,
        degrees_of_freedom,
        p_value,
        consistent: p_value >= CONSISTENCY_P,
    })
}
