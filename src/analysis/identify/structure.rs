//! `--model auto`: the structure chosen by the data. One- and two-term fractional denominators,
//! each with and without a fractional numerator term, are fitted (the delay, unless given,
//! chosen on the simplest, free or none by BIC, and used for the others, which contain it) and
//! ranked by BIC (`n ln(SSR/n) + k ln n`: the
//! residual variance with a price per parameter). The structure kept is the simplest among the
//! identifiable fits within 2 of the best BIC (closer than that, the data do not tell them
//! apart, and the output says so); a validation log's fit % is shown beside each.
//!
//! The candidates are summarised with linear intervals (no likelihood profile, most of a
//! summary's cost); the one kept is summarised in full, and should that change its verdict
//! (a profile interval wider than the box allows), the choice is made again with it.

use super::{aic, bic, identify_with, validation, Data, DelayMode, Identification, Options};
use crate::error::{Error, Result};
use rayon::prelude::*;

/// The candidate structures, simplest first: `(name, expression)`.
pub const CANDIDATES: &[(&str, &str)] = &[
    ("ffopdt", "k/(T*s^alpha + 1)"),
    ("ffopdt-zero", "k*(c*s^gamma + 1)/(T*s^alpha + 1)"),
    ("two-term", "k/(a1*s^alpha + a2*s^beta + 1)"),
    (
        "two-term-zero",
        "k*(c*s^gamma + 1)/(a1*s^alpha + a2*s^beta + 1)",
    ),
];

/// Two structures closer than this in BIC are not told apart by the data.
pub const INDISTINGUISHABLE_BIC: f64 = 2.0;

/// One candidate's fit in the table of `--model auto`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Candidate {
    /// The structure's name.
    pub name: &'static str,
    /// Its expression.
    pub model: String,
    /// Fitted with a free delay (the delay chosen by BIC).
    pub delay: bool,
    /// Free parameters.
    pub parameters: usize,
    /// Fit %.
    pub fit_percent: f64,
    /// BIC.
    pub bic: f64,
    /// BIC above the best candidate's.
    pub delta_bic: f64,
    /// AIC (for comparison).
    pub aic: f64,
    /// The fit's identifiability verdict.
    pub identifiable: bool,
    /// Fit % on the validation log, when one is given.
    pub validation_fit_percent: Option<f64>,
    /// Why the candidate could not be fitted, if it could not.
    pub error: Option<String>,
    /// Summarised in full (intervals of exponents and the delay checked against the likelihood
    /// profile): the structure kept; the others with linear intervals.
    pub profiled: bool,
}

/// The structures tried, ranked, and why the one kept was kept.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StructureChoice {
    /// Every candidate, best BIC first (those that failed last).
    pub candidates: Vec<Candidate>,
    /// The structure kept.
    pub chosen: &'static str,
    /// Why, in words (the structures it could not be told from, when there are).
    pub reason: String,
}

/// Every fit as a row of the table (the failed ones with their error), and the fits.
type Table = (Vec<Candidate>, Vec<(usize, Identification)>);

fn table(
    fits: Vec<(usize, Result<Identification>)>,
    options: &Options,
    validate: Option<&Data>,
) -> Result<Table> {
    let best_bic = fits
        .iter()
        .filter_map(|(_, f)| f.as_ref().ok().map(bic))
        .fold(f64::INFINITY, f64::min);
    let mut candidates: Vec<Candidate> = Vec::new();
    let mut kept: Vec<(usize, Identification)> = Vec::new();
    for (i, fit) in fits {
        let (name, expression) = CANDIDATES[i];
        match fit {
            Ok(f) => {
                let o = Options {
                    model: expression.to_string(),
                    ..options.clone()
                };
                let validation_fit_percent = match validate {
                    Some(v) => Some(validation(&f, &o, v)?.0),
                    None => None,
                };
                candidates.push(Candidate {
                    name,
                    model: expression.into(),
                    delay: f.free.iter().any(|n| n == super::model::DELAY),
                    parameters: f.free.len(),
                    fit_percent: f.fit_percent,
                    bic: bic(&f),
                    delta_bic: bic(&f) - best_bic,
                    aic: aic(&f),
                    identifiable: f.identifiable,
                    validation_fit_percent,
                    error: None,
                    profiled: false,
                });
                kept.push((i, f));
            }
            Err(e) => candidates.push(Candidate {
                name,
                model: expression.into(),
                delay: false,
                parameters: 0,
                fit_percent: f64::NAN,
                bic: f64::INFINITY,
                delta_bic: f64::INFINITY,
                aic: f64::INFINITY,
                identifiable: false,
                validation_fit_percent: None,
                error: Some(e.to_string()),
                profiled: false,
            }),
        }
    }
    Ok((candidates, kept))
}

/// Fit every candidate structure to `data` (with `options` but for the model) and keep the one
/// the module documentation describes; `validate` adds each candidate's validation fit %.
pub fn choose(data: &Data, options: &Options, validate: Option<&Data>) -> Result<Identification> {
    // The simplest structure decides the delay (free or none, by BIC, unless given); the
    // richer ones, which contain it, are fitted with that decision (a delay the simplest
    // model needs, they need too).
    let with = |i: usize, delay| Options {
        model: CANDIDATES[i].1.to_string(),
        delay,
        ..options.clone()
    };
    let first = identify_with(data, &with(0, options.delay), false);
    let delay = match (&first, options.delay) {
        (_, Some(d)) => Some(d),
        (Ok(f), None) => Some(if f.free.iter().any(|n| n == super::model::DELAY) {
            DelayMode::Free
        } else {
            DelayMode::None
        }),
        (Err(_), None) => None,
    };
    let options_of = |i: usize| match i {
        0 => with(0, options.delay),
        _ => with(i, delay),
    };
    let mut fits: Vec<(usize, Result<Identification>)> = vec![(0, first)];
    fits.extend(
        (1..CANDIDATES.len())
            .into_par_iter()
            .map(|i| (i, identify_with(data, &options_of(i), false)))
            .collect::<Vec<_>>(),
    );
    let (mut candidates, mut kept) = table(fits, options, validate)?;
    if kept.is_empty() {
        return Err(Error::Numerical(format!(
            "no candidate structure could be fitted: {}",
            candidates
                .iter()
                .map(|c| format!("{}: {}", c.name, c.error.as_deref().unwrap_or("")))
                .collect::<Vec<_>>()
                .join("; ")
        )));
    }
    // The kept structure in full; again while that changes its verdict (at most once each).
    let mut full = vec![false; CANDIDATES.len()];
    let (index, reason) = loop {
        let (index, reason) = pick(&kept);
        if full[index] {
            break (index, reason);
        }
        full[index] = true;
        let at = kept.iter().position(|(i, _)| *i == index).expect("picked");
        let summary = identify_with(data, &options_of(index), true)?;
        let changed = summary.identifiable != kept[at].1.identifiable;
        if let Some(row) = candidates
            .iter_mut()
            .find(|c| c.name == CANDIDATES[index].0)
        {
            row.identifiable = summary.identifiable;
            row.profiled = true;
        }
        kept[at].1 = summary;
        if !changed {
            break (index, reason);
        }
    };
    candidates.sort_by(|a, b| a.bic.total_cmp(&b.bic));
    let chosen = CANDIDATES[index].0;
    let mut fit = kept
        .into_iter()
        .find(|(i, _)| *i == index)
        .map(|(_, f)| f)
        .expect("chosen from the fits");
    if !fit.identifiable {
        fit.warnings.push(
            "no candidate structure is identifiable from these data: the best BIC is kept, with its warnings".into(),
        );
    }
    fit.structure = Some(StructureChoice {
        candidates,
        chosen,
        reason,
    });
    Ok(fit)
}

/// The structure kept among the fits (the module documentation's rule), and why.
fn pick(kept: &[(usize, Identification)]) -> (usize, String) {
    // The identifiable fits (all of them when none is), the best BIC among them, and the
    // simplest within INDISTINGUISHABLE_BIC of it.
    let pool: Vec<&(usize, Identification)> = if kept.iter().any(|(_, f)| f.identifiable) {
        kept.iter().filter(|(_, f)| f.identifiable).collect()
    } else {
        kept.iter().collect()
    };
    let top = pool
        .iter()
        .map(|(_, f)| bic(f))
        .fold(f64::INFINITY, f64::min);
    let close: Vec<&&(usize, Identification)> = pool
        .iter()
        .filter(|(_, f)| bic(f) <= top + INDISTINGUISHABLE_BIC)
        .collect();
    let &&&(index, _) = close
        .iter()
        .min_by(|a, b| {
            a.1.free
                .len()
                .cmp(&b.1.free.len())
                .then(bic(&a.1).total_cmp(&bic(&b.1)))
        })
        .expect("the pool is not empty");
    let others: Vec<String> = close
        .iter()
        .filter(|(i, _)| *i != index)
        .map(|(i, f)| format!("{} (BIC {:+.1})", CANDIDATES[*i].0, bic(f) - top))
        .collect();
    let reason = match others.is_empty() {
        true => "the smallest BIC among the identifiable fits, by more than 2".to_string(),
        false => format!(
            "indistinguishable by these data from {} (within {INDISTINGUISHABLE_BIC} in BIC): the simplest is kept",
            others.join(", ")
        ),
    };
    (index, reason)
}
