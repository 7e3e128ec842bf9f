//! `--model auto`: the structure chosen by the data. One- and two-term fractional denominators,
//! each with and without a fractional numerator term, are fitted (each with its delay, unless
//! given, free or none by BIC: a structure that misfits can buy a spurious delay, so the
//! simplest does not decide for the others), each richer one starting from the fit of one it
//! contains, and ranked by BIC (`n ln(SSR/n) + k ln n`: the residual variance with a price per
//! parameter). The structure kept is the simplest among the identifiable fits within 2 of the
//! best BIC (closer than that, the data do not tell them apart, and the output says so); when
//! an unidentifiable structure fits better than every identifiable one, a warning says so. A
//! validation log's fit % is shown beside each.
//!
//! The candidates are summarised with linear intervals (no likelihood profile, most of a
//! summary's cost); the one kept is summarised in full, and should that change its verdict
//! (a profile interval wider than the box allows), the choice is made again with it.

use super::{aic, bic, fit_hypotheses, validation, Data, Hypotheses, Identification, Options};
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

/// Every candidate's fit summarised with linear intervals (in [`CANDIDATES`]' order), and its
/// fitted hypotheses, kept for the full summary should the candidate be kept.
type Fits<'a> = (
    Vec<(usize, Result<Identification>)>,
    Vec<Option<Hypotheses<'a>>>,
);

/// Fit every candidate structure, each richer one from the fit of one it contains (its
/// estimates, the names mapped; the rest guessed), so that it never ends worse than that one
/// in a valley of its own.
fn fit_candidates<'a>(data: &'a Data, options: &Options) -> Fits<'a> {
    let with = |i: usize| Options {
        model: CANDIDATES[i].1.to_string(),
        ..options.clone()
    };
    let fit = |o: &Options| -> (Result<Identification>, Option<Hypotheses<'a>>) {
        match fit_hypotheses(data, o) {
            Ok(h) => (h.summarise(false), Some(h)),
            Err(e) => (Err(e), None),
        }
    };
    let fit_nested = |o: &Options| match fit(o) {
        // (A start from the contained fit that cannot be used: the usual guesses instead.)
        (Err(Error::Numerical(_)), _) if o.init != options.init => {
            let plain = Options {
                init: options.init.clone(),
                ..o.clone()
            };
            fit(&plain)
        }
        other => other,
    };
    let nested = |i: usize, from: &Result<Identification>| -> Options {
        let mut o = with(i);
        if let Ok(f) = from {
            for (name, value) in nested_start(i, f) {
                if !options.init.contains_key(&name) && !options.fix.contains_key(&name) {
                    o.init.insert(name, value);
                }
            }
        }
        o
    };
    let (first, first_held) = fit(&with(0));
    let mut held = vec![first_held];
    let mut fits: Vec<(usize, Result<Identification>)> = vec![(0, first)];
    let middle: Vec<(Result<Identification>, Option<Hypotheses>)> = [1, 2]
        .into_par_iter()
        .map(|i| fit_nested(&nested(i, &fits[0].1)))
        .collect();
    for (i, (fit, h)) in middle.into_iter().enumerate() {
        fits.push((i + 1, fit));
        held.push(h);
    }
    let richest = {
        let from = [&fits[1].1, &fits[2].1]
            .into_iter()
            .min_by(|a, b| ssr_of(a).total_cmp(&ssr_of(b)))
            .expect("two fits");
        nested(3, from)
    };
    let (fit, h) = fit_nested(&richest);
    fits.push((3, fit));
    held.push(h);
    (fits, held)
}

/// Fit every candidate structure to `data` (with `options` but for the model) and keep the one
/// the module documentation describes; `validate` adds each candidate's validation fit %.
pub fn choose(data: &Data, options: &Options, validate: Option<&Data>) -> Result<Identification> {
    let (fits, held) = fit_candidates(data, options);
    let first_error = fits[0].1.as_ref().err().cloned();
    let (mut candidates, mut kept) = table(fits, options, validate)?;
    if kept.is_empty() {
        // Bad input fails every candidate alike: it is the user's to hear as it is.
        if let Some(e @ (Error::InvalidParameter { .. } | Error::Parse { .. })) = &first_error {
            return Err(e.clone());
        }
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
        let summary = held[index]
            .as_ref()
            .expect("a fitted candidate")
            .summarise(true)?;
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
    let best_bic = candidates
        .iter()
        .map(|c| c.bic)
        .fold(f64::INFINITY, f64::min);
    if let Some(better) = candidates
        .iter()
        .find(|c| !c.identifiable && c.bic < bic(&fit) - INDISTINGUISHABLE_BIC && c.bic == best_bic)
    {
        fit.warnings.push(format!(
            "{} fits these data better (BIC {:.1} lower) but is not identifiable from them: {} is kept; a longer log or a richer input may identify the richer structure",
            better.name,
            bic(&fit) - better.bic,
            chosen
        ));
    }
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

/// The residual sum of squares of a fit (infinite for one that failed).
fn ssr_of(fit: &Result<Identification>) -> f64 {
    fit.as_ref().map_or(f64::INFINITY, |f| {
        f.rms_residual * f.rms_residual * f.samples as f64
    })
}

/// The start candidate `i` takes from a fit of a structure it contains: the estimates of the
/// names both have (`T` of a one-term denominator is `a1` of a two-term one).
fn nested_start(i: usize, from: &Identification) -> Vec<(String, f64)> {
    let names = match i {
        1 => &["k", "T", "alpha"][..],
        2 => &["k", "a1", "alpha"][..],
        _ => &["k", "c", "gamma", "a1", "alpha", "a2", "beta"][..],
    };
    let mut start: Vec<(String, f64)> = names
        .iter()
        .filter_map(|&name| {
            let e = from
                .estimate(name)
                .or_else(|| (name == "a1").then(|| from.estimate("T")).flatten())?;
            e.value.is_finite().then(|| (name.to_string(), e.value))
        })
        .collect();
    // A numerator term the contained fit lacks starts below every denominator exponent (the
    // model proper), with its coefficient guessed.
    if i != 2 && from.estimate("gamma").is_none() {
        let lowest = ["alpha", "beta"]
            .iter()
            .filter_map(|n| from.estimate(n).map(|e| e.value))
            .fold(f64::INFINITY, f64::min);
        if lowest.is_finite() {
            start.push(("gamma".into(), 0.5 * lowest));
        }
    }
    start
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::identify::{identify, TimeData};

    /// The rule of the module documentation on fits whose BIC is set by hand (one real fit,
    /// its residual rms scaled): the simplest identifiable fit within 2 of the best is kept and
    /// the others within 2 are named as indistinguishable; an unidentifiable better one is not
    /// kept; beyond 2 the best is kept alone.
    #[test]
    fn the_simplest_of_the_indistinguishable_is_kept_and_the_others_named() {
        let t: Vec<f64> = (0..100).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = t.iter().map(|t| 2.0 * (1.0 - (-t / 3.0).exp())).collect();
        let data = Data::Time(TimeData::new(t, vec![1.0; 100], y).unwrap());
        let options = Options {
            model: "k/(T*s + 1)".into(),
            delay: Some(crate::analysis::identify::DelayMode::None),
            offset: false,
            ..Options::default()
        };
        let base = identify(&data, &options).unwrap();
        // BIC = n ln(rms^2) + k ln n: a fit with `parameters` free and the given BIC.
        let fit = |parameters: usize, target: f64, identifiable: bool| {
            let mut f = base.clone();
            f.free = (0..parameters).map(|i| format!("p{i}")).collect();
            let n = f.samples as f64;
            let ln_rms2 = (target - parameters as f64 * n.ln()) / n;
            f.rms_residual = (0.5 * ln_rms2).exp();
            f.identifiable = identifiable;
            assert!((bic(&f) - target).abs() < 1e-6);
            f
        };
        let kept = vec![
            (0, fit(3, -100.0, true)),
            (1, fit(5, -101.5, true)),
            (2, fit(5, -99.0, false)),
            (3, fit(7, -140.0, false)),
        ];
        let (index, reason) = pick(&kept);
        assert_eq!(index, 0);
        assert_eq!(
            reason,
            "indistinguishable by these data from ffopdt-zero (BIC +0.0) (within 2 in BIC): the simplest is kept"
        );
        let bad = Options {
            model: "auto".into(),
            init: [("foo".to_string(), 1.0)].into_iter().collect(),
            ..options.clone()
        };
        let e = crate::analysis::identify::identify(&data, &bad).unwrap_err();
        assert!(matches!(e, Error::Parse { name: "init", .. }), "{e}");
        let apart = vec![(0, fit(3, -100.0, true)), (1, fit(5, -103.0, true))];
        let (index, reason) = pick(&apart);
        assert_eq!(index, 1);
        assert!(reason.starts_with("the smallest BIC"), "{reason}");
    }
}
