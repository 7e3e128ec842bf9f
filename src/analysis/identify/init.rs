//! First guesses: where the local fits start and how the seeded starts are spread.
//!
//! Time data: the static gain `g` (least squares of `y - y_0` on `u - u_before` over the second
//! half), the 63 % rise time `tau` and a dead time from the first 10 % rise; each coefficient is
//! sized so its term balances the denominator's lowest one at `s = 1/tau`, then the gain is
//! matched at `s = 0.1 j / tau`. Frequency data: a Levy-type linear least squares (the equation
//! error `w_k (G_k D(j omega_k) - N(j omega_k))`, linear in coefficients that enter one term
//! each) on a grid of exponents and delays, keeping the grid point whose *nonlinear* residual is
//! smallest.

use super::data::{FrequencyData, TimeData};
use super::fit::Spread;
use super::model::{Kind, Model};
use crate::model::plant::{PlantValues, TemplatePower};
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64 as C;

/// A first guess of every parameter, the spread of the seeded starts around it, and how it was
/// found.
#[derive(Debug, Clone, PartialEq)]
pub struct Guess {
    /// All parameters (fixed ones at their values).
    pub values: Vec<f64>,
    /// Per parameter.
    pub spread: Vec<Spread>,
    /// In words.
    pub method: String,
}

fn exponent_guess(bounds: (f64, f64)) -> f64 {
    if bounds.0 <= 1.0 && 1.0 <= bounds.1 {
        1.0
    } else {
        0.5 * (bounds.0 + bounds.1.min(2.5).max(bounds.0))
    }
}

/// Coefficients sized by `tau` and matched to the gain `g`, exponents at 1 (or mid-bounds).
fn scaled_values(model: &Model, gain: f64, tau: f64, values: &mut [f64], given: &[bool]) {
    let n_template = model.template.names().len();
    for i in 0..n_template {
        if model.parameters[i].kind == Kind::Exponent && !given[i] {
            values[i] = exponent_guess(model.parameters[i].bounds);
        }
    }
    let exponent = |p: TemplatePower, values: &[f64]| match p {
        TemplatePower::Fixed(p) => p.value(f64::NAN),
        TemplatePower::Named(i) => values[i],
    };
    let lowest = |terms: &[crate::model::plant::TemplateTerm], values: &[f64]| {
        terms
            .iter()
            .map(|t| exponent(t.power, values))
            .fold(f64::INFINITY, f64::min)
    };
    let (e_num, e_den) = (
        lowest(&model.template.numerator, values),
        lowest(&model.template.denominator, values),
    );
    for i in 0..n_template {
        if model.parameters[i].kind != Kind::Coefficient || given[i] {
            continue;
        }
        let (side_low, term) = match model
            .template
            .numerator
            .iter()
            .find(|t| t.factors.contains(&i))
        {
            Some(t) => (e_num, t),
            None => match model
                .template
                .denominator
                .iter()
                .find(|t| t.factors.contains(&i))
            {
                Some(t) => (e_den, t),
                None => continue,
            },
        };
        let e = exponent(term.power, values);
        values[i] = tau.powf(e - side_low) / term.coefficient.abs().max(f64::MIN_POSITIVE);
    }
    // Match the gain at a low frequency with the first free numerator coefficient (or, if the
    // numerator is all numbers, every free denominator coefficient).
    let Ok(g) = model.fraction(values) else {
        return;
    };
    let low = g.at_frequency(0.1 / tau);
    if !(low.norm() > 0.0 && low.is_finite() && gain != 0.0 && gain.is_finite()) {
        return;
    }
    let ratio = gain.abs() / low.norm();
    let sign = if gain * low.re < 0.0 { -1.0 } else { 1.0 };
    let first_numerator = (0..n_template).find(|&i| {
        !given[i]
            && model.parameters[i].kind == Kind::Coefficient
            && model
                .template
                .numerator
                .iter()
                .any(|t| t.factors.contains(&i))
    });
    match first_numerator {
        Some(i) => values[i] *= ratio * sign,
        None => {
            for i in 0..n_template {
                if !given[i]
                    && model.parameters[i].kind == Kind::Coefficient
                    && model
                        .template
                        .denominator
                        .iter()
                        .any(|t| t.factors.contains(&i))
                {
                    values[i] /= ratio;
                }
            }
        }
    }
}

fn spreads(model: &Model, values: &[f64], delay_reach: f64, offset_reach: f64) -> Vec<Spread> {
    model
        .parameters
        .iter()
        .zip(values)
        .map(|(p, &v)| match p.kind {
            Kind::Coefficient => Spread::Decades(v, 1.0),
            Kind::Exponent => Spread::Uniform(p.bounds.0, p.bounds.1.min(2.5).max(p.bounds.0)),
            Kind::Delay => Spread::Uniform(p.bounds.0, p.bounds.1.min(delay_reach).max(p.bounds.0)),
            Kind::Offset => Spread::Uniform(v - offset_reach, v + offset_reach),
        })
        .collect()
}

fn start(model: &Model, init: &PlantValues) -> (Vec<f64>, Vec<bool>) {
    let mut values = vec![0.0; model.parameters.len()];
    let mut given = vec![false; values.len()];
    for (i, p) in model.parameters.iter().enumerate() {
        if let Some(v) = p.fixed.or_else(|| init.get(&p.name).copied()) {
            values[i] = v;
            given[i] = true;
        }
    }
    (values, given)
}

/// The first guess on time data (`init` values kept as given).
///
/// A joint log: the plant's guess from its first experiment, each experiment's level from its
/// own rows before its first input change.
pub fn time_guess(model: &Model, data: &TimeData, init: &PlantValues) -> Guess {
    if !data.is_joint() {
        return guess_on(model, data, model.has_offset(), init);
    }
    let mut guess = guess_on(model, &data.part(0), model.at_rest(0), init);
    let (_, given) = start(model, init);
    for i in 0..data.parts().len() {
        if let Some(at) = model.level_index(i).filter(|&at| !given[at]) {
            let part = data.part(i);
            guess.values[at] = level_before(&part, part.u[0]).1;
        }
    }
    guess
}

/// The first input change's row and the output's mean before it (at rest at `u_0 = before`).
fn level_before(data: &TimeData, before: f64) -> (usize, f64) {
    let first = data.u.iter().position(|&u| u != before).unwrap_or(0);
    let y0 = data.y[..first.max(1)].iter().sum::<f64>() / first.max(1) as f64;
    (first, y0)
}

/// The first guess on one log, at rest at `t_0` (with a level) or from zero state.
fn guess_on(model: &Model, data: &TimeData, at_rest: bool, init: &PlantValues) -> Guess {
    let (mut values, given) = start(model, init);
    let n = data.t.len();
    let before = if at_rest { data.u[0] } else { 0.0 };
    let (first, y0) = level_before(data, before);
    let y0 = if at_rest { y0 } else { 0.0 };
    let tail = &data.y[n - (n / 10).max(1)..];
    let y_end = tail.iter().sum::<f64>() / tail.len() as f64;
    let (mut num, mut den) = (0.0, 0.0);
    for i in n / 2..n {
        num += (data.y[i] - y0) * (data.u[i] - before);
        den += (data.u[i] - before).powi(2);
    }
    let range = |v: &[f64]| {
        v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - v.iter().cloned().fold(f64::INFINITY, f64::min)
    };
    let gain = if den > 0.0 {
        num / den
    } else {
        range(&data.y) / range(&data.u).max(f64::MIN_POSITIVE)
    };
    let rise = |fraction: f64| {
        (first..n)
            .find(|&i| (data.y[i] - y0).abs() >= fraction * (y_end - y0).abs())
            .map(|i| data.t[i] - data.t[first])
    };
    let span = data.span();
    let dead = 0.5 * rise(0.1).unwrap_or(0.0);
    let tau = (rise(0.63).unwrap_or(span / 5.0) - dead).max(span / 200.0);
    scaled_values(model, gain, tau, &mut values, &given);
    for (i, p) in model.parameters.iter().enumerate() {
        if given[i] {
            continue;
        }
        match p.kind {
            Kind::Delay => values[i] = dead.clamp(p.bounds.0, p.bounds.1),
            Kind::Offset => values[i] = y0,
            _ => {}
        }
    }
    let spread = spreads(
        model,
        &values,
        3.0 * dead + 0.05 * span,
        0.05 * range(&data.y),
    );
    Guess {
        values,
        spread,
        method: format!(
            "time-data heuristics: gain {}, 63 % rise {} s, dead time {} s",
            crate::format::significant(gain, 4),
            crate::format::significant(tau, 4),
            crate::format::significant(dead, 4)
        ),
    }
}

/// The free coefficients Levy's linear step solves for, with their single term each, when the
/// model allows it: every free coefficient parameter is the only named factor of exactly one
/// term and of no exponent, and the denominator keeps a term without one (the normalisation).
fn levy_unknowns(model: &Model, given: &[bool]) -> Option<Vec<usize>> {
    let n_template = model.template.names().len();
    let unknowns: Vec<usize> = (0..n_template)
        .filter(|&i| model.parameters[i].kind == Kind::Coefficient && !given[i])
        .collect();
    for &i in &unknowns {
        let uses = model
            .template
            .terms()
            .filter(|t| t.factors.contains(&i))
            .count();
        let sole = model
            .template
            .terms()
            .filter(|t| t.factors.contains(&i))
            .all(|t| t.factors == [i]);
        if uses != 1 || !sole {
            return None;
        }
    }
    let normalised = model
        .template
        .denominator
        .iter()
        .any(|t| t.factors.iter().all(|f| !unknowns.contains(f)));
    (normalised && !unknowns.is_empty()).then_some(unknowns)
}

/// Levy's step at fixed exponents and delay: the unknown coefficients (others as in `values`).
/// Each term is `(is denominator, phasor c e^{j e pi/2} [times known factors], exponent,
/// unknown column)`; a row costs one real exponential per term.
fn levy_solve(
    model: &Model,
    data: &FrequencyData,
    values: &[f64],
    unknowns: &[usize],
) -> Option<Vec<f64>> {
    let m = data.omega.len();
    let delay = model.delay(values);
    let mut terms = vec![];
    for (side, denominator) in [
        (&model.template.denominator, true),
        (&model.template.numerator, false),
    ] {
        for t in side.iter() {
            let e = match t.power {
                TemplatePower::Fixed(p) => p.value(f64::NAN),
                TemplatePower::Named(i) => values[i],
            };
            let column = unknowns.iter().position(|u| t.factors.contains(u));
            let known: f64 = match column {
                Some(_) => 1.0,
                None => t.factors.iter().map(|&f| values[f]).product(),
            };
            let phasor = C::from_polar(t.coefficient * known, e * std::f64::consts::FRAC_PI_2);
            terms.push((denominator, phasor, e, column));
        }
    }
    let mut a = DMatrix::zeros(2 * m, unknowns.len());
    let mut b = DVector::zeros(2 * m);
    let mut row = vec![C::new(0.0, 0.0); unknowns.len()];
    for (k, ((&w, &g), &l)) in data
        .omega
        .iter()
        .zip(&data.response)
        .zip(data.ln_omega())
        .enumerate()
    {
        // Remove the delay from the data: G_k e^{j w L} is the rational part.
        let g = if delay != 0.0 {
            g * C::from_polar(1.0, w * delay)
        } else {
            g
        };
        let weight = 1.0 / g.norm();
        let mut known = C::new(0.0, 0.0);
        row.iter_mut().for_each(|v| *v = C::new(0.0, 0.0));
        for &(denominator, phasor, e, column) in &terms {
            let jw = if e == 0.0 {
                phasor
            } else {
                phasor * (e * l).exp()
            };
            let factor = (if denominator { g * jw } else { -jw }) * weight;
            match column {
                Some(c) => row[c] += factor,
                None => known += factor,
            }
        }
        for (c, v) in row.iter().enumerate() {
            a[(2 * k, c)] = v.re;
            a[(2 * k + 1, c)] = v.im;
        }
        b[2 * k] = -known.re;
        b[2 * k + 1] = -known.im;
    }
    let x = a.svd(true, true).solve(&b, 1e-12).ok()?;
    x.iter()
        .all(|v| v.is_finite())
        .then(|| x.iter().copied().collect())
}

/// The weighted complex residual norm of the model at `values`.
pub fn frequency_cost(model: &Model, data: &FrequencyData, values: &[f64]) -> Option<f64> {
    let out = model.frequency_output(values, data).ok()?;
    let s: f64 = out
        .iter()
        .zip(&data.response)
        .map(|(m, g)| ((m - g) / g.norm()).norm_sqr())
        .sum();
    s.is_finite().then_some(s)
}

/// A dead time from the data's phase: minus the slope of the unwrapped phase against `omega`
/// over the upper half of the frequencies (a rational part's phase flattens there, a delay's
/// keeps falling linearly); 0 when the phase does not fall.
fn phase_slope_delay(data: &FrequencyData) -> f64 {
    let mut order: Vec<usize> = (0..data.omega.len()).collect();
    order.sort_by(|&a, &b| data.omega[a].total_cmp(&data.omega[b]));
    let mut phase = Vec::with_capacity(order.len());
    let mut previous: Option<f64> = None;
    for &i in &order {
        let mut p = data.response[i].arg();
        if let Some(q) = previous {
            p += (2.0 * std::f64::consts::PI) * ((q - p) / (2.0 * std::f64::consts::PI)).round();
        }
        phase.push(p);
        previous = Some(p);
    }
    let half = order.len() / 2;
    let w: Vec<f64> = order[half..].iter().map(|&i| data.omega[i]).collect();
    let p = &phase[half..];
    let n = w.len() as f64;
    let (mw, mp) = (w.iter().sum::<f64>() / n, p.iter().sum::<f64>() / n);
    let sxx: f64 = w.iter().map(|x| (x - mw).powi(2)).sum();
    let sxy: f64 = w.iter().zip(p).map(|(x, y)| (x - mw) * (y - mp)).sum();
    if sxx > 0.0 {
        (-sxy / sxx).max(0.0)
    } else {
        0.0
    }
}

/// The first guess on frequency data.
pub fn frequency_guess(model: &Model, data: &FrequencyData, init: &PlantValues) -> Guess {
    let (mut values, given) = start(model, init);
    let w_min = data.omega.iter().cloned().fold(f64::INFINITY, f64::min);
    let w_max = data.omega.iter().cloned().fold(0.0, f64::max);
    let low = data.response[data.omega.iter().position(|&w| w == w_min).unwrap_or(0)];
    let corner = data
        .omega
        .iter()
        .zip(&data.response)
        .filter(|(_, g)| g.norm() < low.norm() / 2f64.sqrt())
        .map(|(w, _)| *w)
        .fold(f64::INFINITY, f64::min);
    let tau = if corner.is_finite() {
        1.0 / corner
    } else {
        1.0 / (w_min * w_max).sqrt()
    };
    let gain = low.norm() * low.re.signum();
    scaled_values(model, gain, tau, &mut values, &given);
    let delay_index = model
        .parameters
        .iter()
        .position(|p| p.kind == Kind::Delay && p.fixed.is_none());
    let mut method =
        "frequency-data heuristics (no Levy step: a coefficient enters more than one term)"
            .to_string();
    if let Some(unknowns) = levy_unknowns(model, &given) {
        let exponents: Vec<usize> = (0..model.parameters.len())
            .filter(|&i| model.parameters[i].kind == Kind::Exponent && !given[i])
            .collect();
        let per = if exponents.is_empty() {
            1
        } else {
            (400f64.powf(1.0 / exponents.len() as f64))
                .floor()
                .clamp(2.0, 24.0) as usize
        };
        let mut delays = vec![0.0];
        if let Some(d) = delay_index {
            let (lo, hi) = model.parameters[d].bounds;
            let centre = phase_slope_delay(data);
            delays = (0..=10)
                .map(|k| centre * (0.5 + 0.1 * k as f64))
                .chain([0.0])
                .filter(|v| *v >= lo && *v <= hi)
                .collect();
        }
        let mut best: Option<(f64, Vec<f64>)> = None;
        let combos = per.pow(exponents.len() as u32);
        for combo in 0..combos {
            let mut trial = values.clone();
            let mut rest = combo;
            for &e in &exponents {
                let (lo, hi) = model.parameters[e].bounds;
                let hi = hi.min(2.5).max(lo);
                trial[e] = lo + (hi - lo) * ((rest % per) as f64 + 0.5) / per as f64;
                rest /= per;
            }
            for &d in &delays {
                if let Some(i) = delay_index {
                    trial[i] = d;
                }
                let Some(x) = levy_solve(model, data, &trial, &unknowns) else {
                    continue;
                };
                for (&u, v) in unknowns.iter().zip(x) {
                    trial[u] = v;
                }
                if let Some(cost) = frequency_cost(model, data, &trial) {
                    if best.as_ref().is_none_or(|b| cost < b.0) {
                        best = Some((cost, trial.clone()));
                    }
                }
            }
        }
        if let Some((_, v)) = best {
            values = v;
            method = format!(
                "Levy linear least squares on a grid of {} exponent value(s) x {} delay(s)",
                combos,
                delays.len()
            );
        }
    }
    let delay_reach = 2.0 * phase_slope_delay(data);
    let spread = spreads(model, &values, delay_reach, 0.0);
    Guess {
        values,
        spread,
        method,
    }
}
