//! Competing hypotheses about one log (a free delay or none; zero state before `t_0` or at
//! rest at `u_0`), fitted side by side, compared by their residuals, and summarised (intervals,
//! profiles, correlations, warnings) only for the one kept.
//!
//! A race keeps a hypothesis that cannot win from costing a full multi-start: every hypothesis
//! first runs its first [`FIRST_RUNS`] local fits with a short budget ([`FIRST_PATIENCE`]). One
//! whose best residual sum of squares is then more than [`RACE_FACTOR`] times the best of all
//! is fitted no further: it would lose every comparison (AIC or BIC change by `n ln 4 > 1.38 n`,
//! more than any difference in parameter count can pay back for `n > 10` samples) unless the
//! rest of its fit improved it by more than that factor; the output says which hypotheses were
//! stopped and where. The others go on exactly as one multi-start ([`fit::starts`]): the
//! remaining starts with the full budget, the first runs that ran out of budget resumed from
//! where they stopped with the rest of it. A run that converged within the short budget is the
//! run a full budget gives, to the bit.

use super::fit::{self, Local, Map};
use super::model::{Model, TimePlan};
use super::{init, model_for, summary, units, Data, Identification, Options};
use crate::error::{Error, Result};
use rayon::prelude::*;

/// Local fits every hypothesis runs before the race is judged.
pub const FIRST_RUNS: usize = 2;
/// Their budget (of [`fit::PATIENCE`]).
pub const FIRST_PATIENCE: usize = 20;
/// A hypothesis this many times worse (residual sum of squares) than the best after the first
/// runs is stopped.
pub const RACE_FACTOR: f64 = 4.0;

/// The problem a fit solves: residuals of the free parameters (in the data's units).
pub(super) struct Objective<'a> {
    pub model: &'a Model,
    pub data: &'a Data,
    pub plan: Option<&'a TimePlan>,
}

impl Objective<'_> {
    pub fn residuals(&self, free: &[f64]) -> Option<Vec<f64>> {
        let values = self.model.expand(free);
        match self.data {
            Data::Time(d) => {
                let y = self.model.time_output(&values, d, self.plan?).ok()?;
                let mut r: Vec<f64> = y.iter().zip(&d.y).map(|(m, y)| m - y).collect();
                d.weigh(&mut r, false);
                Some(r)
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

    /// The residuals' derivatives in the free parameters (time data: analytic, see
    /// [`Model::time_jacobian`]; frequency data: `None`, forward differences).
    pub fn jacobian(&self, free: &[f64]) -> Option<Vec<Vec<f64>>> {
        match self.data {
            Data::Time(d) => {
                let values = self.model.expand(free);
                let mut columns = self.model.time_jacobian(&values, d, self.plan?).ok()?;
                for column in &mut columns {
                    d.weigh(column, false);
                }
                Some(columns)
            }
            Data::Frequency(_) => None,
        }
    }

    fn count(&self) -> usize {
        match self.data {
            Data::Time(d) => d.t.len(),
            Data::Frequency(d) => 2 * d.omega.len(),
        }
    }
}

/// One hypothesis ready to fit: its model, the first guess, the starts' spread and bounds, in
/// the units the fit runs in ([`units::UnitFree`] where the template allows it: the same path
/// in every unit the log is written in).
pub(super) struct Setup<'a> {
    data: &'a Data,
    /// The hypothesis (its delay mode and initial state as fitted).
    pub options: Options,
    pub model: Model,
    plan: Option<TimePlan>,
    /// Bounds of the free parameters in the data's units (the statistics are taken there).
    maps: Vec<Map>,
    unit: Option<units::UnitFree>,
    fit_maps: Vec<Map>,
    fit_guess: Vec<f64>,
    fit_spread: Vec<fit::Spread>,
    method: String,
    m: usize,
}

impl<'a> Setup<'a> {
    /// The model of `options` on `data` with its first guess, checked (every refusal names the
    /// flag).
    pub fn new(data: &'a Data, options: &Options) -> Result<Setup<'a>> {
        let model = model_for(data, options)?;
        let free = model.free();
        let plan = match data {
            Data::Time(d) => Some(TimePlan::new(&model, d)?),
            Data::Frequency(_) => None,
        };
        let objective = Objective {
            model: &model,
            data,
            plan: plan.as_ref(),
        };
        let m = objective.count();
        if m <= free.len() + 1 {
            return Err(Error::InvalidParameter {
                name: "data",
                value: format!("{m} residuals for {} free parameters", free.len()),
                expected: "more data points than free parameters + 1",
            });
        }
        check_init(&model, options)?;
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
        if objective.residuals(&start).is_none() {
            // Say why: the model's own error at the first guess (improper, a multiple pole, ...).
            let why = match (data, &plan) {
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
        let unit = units::UnitFree::new(&model, units::time_scale(data))
            .and_then(|u| Some((u.in_fit_units(&model, &start)?, u)));
        let (unit, fit_maps, fit_guess, fit_spread) = match unit {
            None => (None, maps.clone(), start, spread),
            Some((start_u, unit)) => {
                let maps_u = free
                    .iter()
                    .enumerate()
                    .map(|(at, &i)| {
                        let (lo, hi) = model.parameters[i].bounds;
                        Map::new((unit.bound(at, lo), unit.bound(at, hi)))
                    })
                    .collect();
                let spread_u = spread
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
                (Some(unit), maps_u, start_u, spread_u)
            }
        };
        Ok(Setup {
            data,
            options: options.clone(),
            model,
            plan,
            maps,
            unit,
            fit_maps,
            fit_guess,
            fit_spread,
            method: guess.method,
            m,
        })
    }

    fn objective(&self) -> Objective<'_> {
        Objective {
            model: &self.model,
            data: self.data,
            plan: self.plan.as_ref(),
        }
    }

    /// Residuals in the units the fit runs in.
    fn fit_residuals(&self, q: &[f64]) -> Option<Vec<f64>> {
        match &self.unit {
            Some(unit) => self.objective().residuals(&unit.to_data(&self.model, q)?),
            None => self.objective().residuals(q),
        }
    }

    /// The seeded starts of the multi-start (in the fit's units).
    fn starts(&self) -> Vec<Vec<f64>> {
        let how = fit::Starts {
            draws: self.options.draws,
            runs: self.options.runs.max(1),
            seed: self.options.seed,
        };
        let f = |q: &[f64]| self.fit_residuals(q);
        fit::starts(&f, &self.fit_maps, &self.fit_guess, &self.fit_spread, how)
    }

    /// The residuals' derivatives in the units the fit runs in: the model's (in the data's
    /// units) times the derivatives of the map from the fit's units (central differences of
    /// that map, which is arithmetic: no model evaluation).
    fn fit_jacobian(&self, q: &[f64]) -> Option<Vec<Vec<f64>>> {
        let Some(unit) = &self.unit else {
            return self.objective().jacobian(q);
        };
        let p = unit.to_data(&self.model, q)?;
        let columns = self.objective().jacobian(&p)?;
        let mut out = vec![vec![0.0; self.m]; q.len()];
        for (c, column) in out.iter_mut().enumerate() {
            let h = 1e-6 * q[c].abs().max(1e-3);
            let (mut up, mut down) = (q.to_vec(), q.to_vec());
            up[c] += h;
            down[c] -= h;
            let (up, down) = (
                unit.to_data(&self.model, &up)?,
                unit.to_data(&self.model, &down)?,
            );
            for (k, data_column) in columns.iter().enumerate() {
                let slope = (up[k] - down[k]) / (2.0 * h);
                if slope != 0.0 {
                    for (v, d) in column.iter_mut().zip(data_column) {
                        *v += slope * d;
                    }
                }
            }
        }
        Some(out)
    }

    fn run(&self, start: &[f64], patience: usize) -> Option<Local> {
        let f = |q: &[f64]| self.fit_residuals(q);
        let j = |q: &[f64]| self.fit_jacobian(q);
        let derivatives: Option<&fit::Jacobian> = match self.data {
            Data::Time(_) => Some(&j),
            Data::Frequency(_) => None,
        };
        fit::local_with(&f, derivatives, &self.fit_maps, start, self.m, patience)
    }

    /// Go on from a run that ran out of its first budget, with the rest of the full one.
    fn resume(&self, run: Local) -> Local {
        if !run.stopped {
            return run;
        }
        match self.run(&run.values, fit::PATIENCE - FIRST_PATIENCE) {
            Some(more) if more.ssr <= run.ssr => Local {
                evaluations: run.evaluations + more.evaluations,
                ..more
            },
            _ => run,
        }
    }
}

/// `--init` names a parameter of the model, and not one `--fix` holds too.
fn check_init(model: &Model, options: &Options) -> Result<()> {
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
    Ok(())
}

/// One hypothesis fitted, not yet summarised.
pub(super) struct Fitted<'a> {
    pub setup: Setup<'a>,
    /// Every local run (in the data's units), the best first.
    runs: Vec<Local>,
    /// Stopped by the race: `(model evaluations spent, best SSR over the race's best)`.
    pub stopped: Option<(usize, f64)>,
}

impl Fitted<'_> {
    /// The residual sum of squares of the best run.
    pub fn ssr(&self) -> f64 {
        self.runs[0].ssr
    }

    /// The free parameters' count.
    pub fn parameters(&self) -> usize {
        self.setup.model.free().len()
    }

    /// Samples (time points or frequencies) and the residuals' count.
    fn counts(&self) -> (f64, f64) {
        let samples = match self.setup.data {
            Data::Time(d) => d.t.len(),
            Data::Frequency(d) => d.omega.len(),
        };
        (samples as f64, self.setup.m as f64)
    }

    /// Akaike's criterion, as [`super::aic`] forms it from the summary.
    pub fn aic(&self) -> f64 {
        let (n, m) = self.counts();
        let rms = (self.ssr() / m).sqrt();
        super::information(n, rms, self.parameters()).0
    }

    /// Schwarz's criterion, as [`super::bic`] forms it from the summary.
    pub fn bic(&self) -> f64 {
        let (n, m) = self.counts();
        let rms = (self.ssr() / m).sqrt();
        super::information(n, rms, self.parameters()).1
    }

    /// Fit % and the initial state's description, as the summary gives them.
    pub fn fit_and_state(&self) -> (f64, String) {
        let f = |p: &[f64]| self.setup.objective().residuals(p);
        match f(&self.runs[0].values) {
            Some(r) => summary::fit_and_state(&self.setup.model, self.setup.data, &r),
            None => (f64::NAN, String::new()),
        }
    }

    /// A stopped hypothesis in words.
    pub fn stopped_note(&self) -> String {
        match self.stopped {
            None => String::new(),
            Some((evaluations, ratio)) => format!(
                "; that fit was stopped by the race after {evaluations} model evaluations, its residual sum of squares {} times the best hypothesis's",
                crate::format::significant(ratio, 3)
            ),
        }
    }

    /// The summary of the best run that can be summarised (one that ended where the model
    /// cannot be evaluated next to it gives way to the next, and the result says so); with
    /// `profile`, exponents' and the delay's intervals checked against the likelihood profile.
    pub fn summarise(&self, profile: bool) -> Result<Identification> {
        let setup = &self.setup;
        let model = &setup.model;
        let objective = setup.objective();
        let residuals = |p: &[f64]| objective.residuals(p);
        let runs = &self.runs;
        let mut skipped: Vec<(f64, String)> = Vec::new();
        for best in runs {
            match summary::summarise(
                model,
                setup.data,
                &residuals,
                best,
                runs,
                &setup.maps,
                summary::How {
                    first_guess: setup.method.clone(),
                    profile,
                },
            ) {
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
}

/// Fit every hypothesis, racing them as the module documentation describes; a hypothesis that
/// could not be set up or fitted keeps its error.
pub(super) fn race<'a>(setups: Vec<Result<Setup<'a>>>) -> Vec<Result<Fitted<'a>>> {
    struct Entry<'a> {
        setup: Setup<'a>,
        starts: Vec<Vec<f64>>,
        first: Vec<Option<Local>>,
    }
    let entries: Vec<Result<Entry>> = setups
        .into_par_iter()
        .map(|setup| {
            let setup = setup?;
            let starts = setup.starts();
            let first = starts
                .par_iter()
                .take(FIRST_RUNS)
                .map(|s| setup.run(s, FIRST_PATIENCE))
                .collect();
            Ok(Entry {
                setup,
                starts,
                first,
            })
        })
        .collect();
    let best_of = |first: &[Option<Local>]| {
        first
            .iter()
            .flatten()
            .map(|r| r.ssr)
            .fold(f64::INFINITY, f64::min)
    };
    let best = entries
        .iter()
        .flatten()
        .map(|e| best_of(&e.first))
        .fold(f64::INFINITY, f64::min);
    entries
        .into_par_iter()
        .map(|entry| {
            let Entry {
                setup,
                starts,
                first,
            } = entry?;
            let own = best_of(&first);
            let stopped = own.is_finite() && own > RACE_FACTOR * best;
            let mut runs: Vec<Local> = if stopped {
                first.into_iter().flatten().collect()
            } else {
                // The first runs resumed and the other starts run, in the starts' order.
                let rest: Vec<Option<Local>> = starts
                    .par_iter()
                    .skip(FIRST_RUNS)
                    .map(|s| setup.run(s, fit::PATIENCE))
                    .collect();
                let first: Vec<Option<Local>> = first
                    .into_par_iter()
                    .map(|r| r.map(|r| setup.resume(r)))
                    .collect();
                first.into_iter().chain(rest).flatten().collect()
            };
            if let Some(unit) = &setup.unit {
                runs = runs
                    .into_iter()
                    .filter_map(|mut r| {
                        r.values = unit.to_data(&setup.model, &r.values)?;
                        Some(r)
                    })
                    .collect();
            }
            runs.sort_by(|a, b| a.ssr.total_cmp(&b.ssr));
            if runs.is_empty() {
                return Err(Error::Numerical(
                    "no local fit converged (give --init values)".into(),
                ));
            }
            let evaluations = runs.iter().map(|r| r.evaluations).sum();
            Ok(Fitted {
                stopped: stopped.then(|| (evaluations, own / best)),
                setup,
                runs,
            })
        })
        .collect()
}
