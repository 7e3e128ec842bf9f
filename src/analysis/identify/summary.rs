//! From the best local fit to the [`Identification`]: intervals (linear, or profile where the
//! linearisation is poor), warnings that name parameters, fit figures, and the plant as flags.

use super::fit::{Local, Map, Residuals};
use super::model::{Kind, Model};
use super::{profile, stats, Data, Estimate, Identification};
use crate::error::{Error, Result};
use num_complex::Complex64 as C;

/// The identified plant as flags for `robust` and `tune`: `--plant`, one `--set` per named
/// parameter, `--delay`, and the 95 % intervals (rounded outwards) as `--uncertain` ranges.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PlantFlags {
    /// The plant expression.
    pub plant: String,
    /// `NAME=VALUE`: coefficients rounded to the second significant digit of their standard
    /// error; exponents the simplest decimal inside their 95 % interval (see the text).
    pub set: Vec<String>,
    /// The delay (s), when the model has one.
    pub delay: Option<String>,
    /// `NAME=LO:HI`: the 95 % intervals of the free plant parameters, rounded outwards (empty
    /// when the box is withheld).
    pub uncertain: Vec<String>,
    /// Why the 95 % box is not passed on (too wide to design on), when it is not.
    pub box_withheld: Option<String>,
    /// The command-line words.
    pub args: Vec<String>,
}

/// Complex fit %: `100 (1 - |G - G_model| / |G - mean(G)|)`.
pub fn complex_fit_percent(data: &[C], model: &[C]) -> f64 {
    let mean: C = data.iter().sum::<C>() / data.len() as f64;
    let err: f64 = data
        .iter()
        .zip(model)
        .map(|(a, b)| (a - b).norm_sqr())
        .sum::<f64>()
        .sqrt();
    let spread: f64 = data
        .iter()
        .map(|a| (a - mean).norm_sqr())
        .sum::<f64>()
        .sqrt();
    100.0 * (1.0 - err / spread)
}

/// The decimal step a value is printed to: the second significant digit of its standard error,
/// but never coarser than the value's own second digit (a standard error above the value would
/// round it to 0); six significant digits of the value when the error is unknown.
fn step(value: f64, se: Option<f64>) -> f64 {
    let own = (value.abs().max(1e-300)).log10().floor();
    let exponent = match se {
        Some(s) if s.is_finite() && s > 0.0 => (s.log10().floor() - 1.0).min(own - 1.0),
        _ => own - 5.0,
    };
    10f64.powf(exponent.max(-9.0))
}

fn decimals(step: f64) -> usize {
    (-step.log10().round()).max(0.0) as usize
}

fn rounded(v: f64, step: f64, how: fn(f64) -> f64) -> String {
    let d = decimals(step);
    let x = how(v / step) * step;
    let text = format!("{x:.d$}");
    if text.starts_with('-') && text.trim_start_matches(['-', '0', '.']).is_empty() {
        text[1..].to_string()
    } else {
        text
    }
}

/// The decimal with the fewest digits inside `interval` (nearest the estimate among those): an
/// exponent the commensurate analyses can use (`1.2` is `w = s^(1/5)`; the estimate `1.19802`
/// would need `s^(1/500)`), and statistically as good as the estimate.
fn simplest_inside(value: f64, interval: (f64, f64)) -> Option<String> {
    for d in 0..=4i32 {
        let scale = 10f64.powi(d);
        let (lo, hi) = ((interval.0 * scale).ceil(), (interval.1 * scale).floor());
        if lo <= hi {
            let k = (value * scale).round().clamp(lo, hi);
            return Some(format!("{:.*}", d as usize, k / scale));
        }
    }
    None
}

fn flags(model: &Model, estimates: &[Estimate]) -> PlantFlags {
    let mut set = vec![];
    let mut uncertain = vec![];
    let mut delay = None;
    for e in estimates {
        if e.kind == Kind::Offset {
            continue;
        }
        let s = step(e.value, e.standard_error);
        let value = match e.kind {
            Kind::Exponent if !e.fixed => simplest_inside(e.value, e.interval)
                .unwrap_or_else(|| rounded(e.value, s, f64::round)),
            _ => rounded(e.value, s, f64::round),
        };
        match e.kind {
            Kind::Delay => delay = Some(value),
            _ => set.push(format!("{}={value}", e.name)),
        }
        if !e.fixed && e.interval.0.is_finite() && e.interval.1.is_finite() {
            // Exponent ranges outwards to 0.01: every corner of the box is then a hundredth,
            // commensurate within the default q_max = 100 (tune simulates the corners).
            let s = if e.kind == Kind::Exponent {
                s.max(0.01)
            } else {
                s
            };
            uncertain.push(format!(
                "{}={}:{}",
                e.name,
                rounded(e.interval.0, s, f64::floor),
                rounded(e.interval.1, s, f64::ceil)
            ));
        }
    }
    if delay.is_none() && model.delay(&model.expand(&[])) > 0.0 {
        delay = Some(crate::format::number(model.delay(&model.expand(&[]))));
    }
    let box_withheld = too_wide(estimates);
    if box_withheld.is_some() {
        uncertain.clear();
    }
    let mut args = vec!["--plant".to_string(), model.template.text.clone()];
    for s in &set {
        args.extend(["--set".to_string(), s.clone()]);
    }
    if let Some(d) = &delay {
        args.extend(["--delay".to_string(), d.clone()]);
    }
    for u in &uncertain {
        args.extend(["--uncertain".to_string(), u.clone()]);
    }
    PlantFlags {
        plant: model.template.text.clone(),
        set,
        delay,
        uncertain,
        box_withheld,
        args,
    }
}

/// A coefficient's 95 % interval spanning more than this factor makes the box too wide to
/// design on.
pub const WIDEST_COEFFICIENT_FACTOR: f64 = 10.0;
/// An exponent's 95 % interval wider than this makes the box too wide to design on.
pub const WIDEST_EXPONENT_RANGE: f64 = 0.5;

/// Why the 95 % box is too wide to design on (a coefficient known only within more than a
/// decade, an exponent within more than 0.5, or an interval without an end), if it is.
fn too_wide(estimates: &[Estimate]) -> Option<String> {
    let mut wide = vec![];
    for e in estimates.iter().filter(|e| !e.fixed) {
        let (lo, hi) = e.interval;
        let text = |what: String| format!("{} {what}", e.name);
        match e.kind {
            Kind::Coefficient => {
                let factor = hi / lo;
                if !(lo.is_finite() && hi.is_finite() && lo * hi > 0.0) {
                    wide.push(text("is not bounded by the data".into()));
                } else if factor.abs() > WIDEST_COEFFICIENT_FACTOR
                    || factor < 1.0 / WIDEST_COEFFICIENT_FACTOR
                {
                    let factor = factor.abs().max(1.0 / factor.abs());
                    wide.push(text(format!(
                        "is known only within a factor of {} ([{}, {}])",
                        crate::format::significant(factor, 3),
                        crate::format::significant(lo, 4),
                        crate::format::significant(hi, 4)
                    )));
                }
            }
            Kind::Exponent if (hi - lo).is_nan() || hi - lo > WIDEST_EXPONENT_RANGE => {
                wide.push(text(format!(
                    "is known only within [{}, {}] (wider than {WIDEST_EXPONENT_RANGE})",
                    crate::format::significant(lo, 4),
                    crate::format::significant(hi, 4)
                )))
            }
            _ => {}
        }
    }
    (!wide.is_empty()).then(|| {
        format!(
            "the 95 % box is too wide to design on: {}; it is not passed on as --uncertain ranges (a design over it would be for no plant in particular): a longer log, a richer input (a PRBS over the plant's bandwidth) or --fix of what is known narrows it",
            wide.join(", ")
        )
    })
}

/// A plant's terms sorted by exponent, `(exponent, coefficient)` per side, and its delay.
type Shape = (Vec<(f64, f64)>, Vec<(f64, f64)>, f64);

/// Residual scale of each free parameter for the central differences.
fn scales(model: &Model, data: &Data, free: &[usize], values: &[f64]) -> Vec<f64> {
    free.iter()
        .zip(values)
        .map(|(&i, v)| match model.parameters[i].kind {
            Kind::Exponent => v.abs().max(0.01),
            Kind::Delay => match data {
                Data::Time(d) => v.abs().max(1e-3 * d.span()),
                Data::Frequency(_) => v.abs().max(1e-9),
            },
            Kind::Offset => match data {
                Data::Time(d) => {
                    let hi = d.y.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                    let lo = d.y.iter().cloned().fold(f64::INFINITY, f64::min);
                    v.abs().max(hi - lo)
                }
                Data::Frequency(_) => 1.0,
            },
            Kind::Coefficient => v.abs().max(1e-12),
        })
        .collect()
}

/// Warnings: unresolved directions, correlations above the limit, distinct equally good
/// minima, estimates on bounds.
fn warnings(
    names: &[String],
    exponents: &[Option<(f64, f64)>],
    u: &stats::Uncertainty,
    best: &Local,
    runs: &[Local],
    at_bound: &[bool],
    same_plant: &dyn Fn(&[f64], &[f64]) -> bool,
) -> (Vec<String>, bool) {
    let mut out = vec![];
    let mut identifiable = true;
    for group in &u.unresolved {
        identifiable = false;
        let who: Vec<&str> = group.iter().map(|&c| names[c].as_str()).collect();
        out.push(format!(
            "not identifiable: the Jacobian is rank-deficient (conditioning {:.1e}); the data fix only a combination of {}: fix {} (--fix {}=VALUE) or change the model",
            u.conditioning,
            who.join(", "),
            if who.len() > 1 { format!("all but one of them, e.g. {}", who[who.len() - 1]) } else { who[0].to_string() },
            who[who.len() - 1]
        ));
    }
    let n = names.len();
    for a in 0..n {
        for b in a + 1..n {
            let r = u.correlation[(a, b)];
            if r.abs() > stats::CORRELATION_LIMIT {
                identifiable = false;
                out.push(format!(
                    "not identifiable: {} and {} are correlated at {:.4} (above 0.99): the data do not separate them; fix one (--fix {}=VALUE) or excite the plant more (a richer input, a longer log)",
                    names[a], names[b], r, names[b]
                ));
            }
        }
    }
    // Another run as good (within 1 %) but elsewhere (by more than 3 standard errors).
    for other in runs.iter().skip(1) {
        if other.ssr > best.ssr * 1.01 {
            continue;
        }
        let apart: Vec<&str> = (0..n)
            .filter(|&c| {
                let se = u.standard_errors[c];
                let d = (other.values[c] - best.values[c]).abs();
                if se.is_finite() {
                    d > 3.0 * se
                } else {
                    d > 0.1 * best.values[c].abs()
                }
            })
            .map(|c| names[c].as_str())
            .collect();
        if !apart.is_empty() && same_plant(&best.values, &other.values) {
            out.push(format!(
                "the same plant is reached with its terms relabelled ({} swap roles): bound the exponents apart{} to make the labels unique",
                apart.join(", "),
                exponents_apart(names, exponents, &best.values)
            ));
            break;
        }
        if !apart.is_empty() {
            identifiable = false;
            out.push(format!(
                "not identifiable: another start reached the same cost (within 1 %) at different {} ({}): the minimum is not unique",
                apart.join(", "),
                (0..n).map(|c| format!("{}={}", names[c], crate::format::significant(other.values[c], 5))).collect::<Vec<_>>().join(", ")
            ));
            break;
        }
    }
    for (c, &hit) in at_bound.iter().enumerate() {
        if hit {
            out.push(format!(
                "{} is at its bound: its interval is cut there; widen --bounds {}=LO:HI or fix it",
                names[c], names[c]
            ));
        }
    }
    (out, identifiable)
}

/// The `--bounds` that keep the two lowest free exponents in their estimated order, split
/// halfway between the estimates (` (--bounds alpha=0.05:1.2 --bounds beta=1.2:2.5)`).
fn exponents_apart(names: &[String], exponents: &[Option<(f64, f64)>], best: &[f64]) -> String {
    let mut found: Vec<(f64, &str, (f64, f64))> = exponents
        .iter()
        .enumerate()
        .filter_map(|(c, b)| b.map(|b| (best[c], names[c].as_str(), b)))
        .collect();
    found.sort_by(|a, b| a.0.total_cmp(&b.0));
    let [low, high, ..] = found.as_slice() else {
        return String::new();
    };
    let mid = crate::format::significant(0.5 * (low.0 + high.0), 2);
    let n = crate::format::number;
    format!(
        " (--bounds {}={}:{mid} --bounds {}={mid}:{})",
        low.1,
        n(low.2 .0),
        high.1,
        n(high.2 .1)
    )
}

/// Do two parameter vectors give the same plant (terms equal up to order, to 1e-3)?
fn same_plant(model: &Model, a: &[f64], b: &[f64]) -> bool {
    let sorted = |v: &[f64]| -> Option<Shape> {
        let all = model.expand(v);
        let g = model.fraction(&all).ok()?;
        let key = |terms: &[super::Term]| {
            let mut t: Vec<(f64, f64)> =
                terms.iter().map(|t| (t.exponent, t.coefficient)).collect();
            t.sort_by(|x, y| x.0.total_cmp(&y.0));
            t
        };
        Some((key(&g.numerator), key(&g.denominator), model.delay(&all)))
    };
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-3 * x.abs().max(y.abs()).max(1e-12);
    let same = |x: &[(f64, f64)], y: &[(f64, f64)]| {
        x.len() == y.len()
            && x.iter()
                .zip(y)
                .all(|(p, q)| close(p.0, q.0) && close(p.1, q.1))
    };
    match (sorted(a), sorted(b)) {
        (Some(x), Some(y)) => same(&x.0, &y.0) && same(&x.1, &y.1) && close(x.2, y.2),
        _ => false,
    }
}

/// Every parameter's estimate: the fixed ones at their values, the free ones with their
/// standard errors and intervals (in the free order).
fn estimates(
    model: &Model,
    best: &[f64],
    u: &stats::Uncertainty,
    intervals: &[Interval],
) -> Vec<Estimate> {
    let all = model.expand(best);
    let mut k = 0;
    model
        .parameters
        .iter()
        .enumerate()
        .map(|(i, p)| match p.fixed {
            Some(v) => Estimate {
                name: p.name.clone(),
                kind: p.kind,
                value: v,
                fixed: true,
                standard_error: None,
                interval: (v, v),
                interval_method: "fixed",
                at_bound: false,
            },
            None => {
                let e = Estimate {
                    name: p.name.clone(),
                    kind: p.kind,
                    value: all[i],
                    fixed: false,
                    standard_error: Some(u.standard_errors[k]),
                    interval: intervals[k].range,
                    interval_method: intervals[k].method,
                    at_bound: intervals[k].at_bound,
                };
                k += 1;
                e
            }
        })
        .collect()
}

/// The data's own sum of squares (the residuals' scale; relative residuals for frequency data).
fn data_scale(data: &Data) -> f64 {
    match data {
        Data::Time(d) => d.y.iter().map(|v| v * v).sum(),
        Data::Frequency(d) => d.omega.len() as f64,
    }
}

/// One free parameter's interval, how it was found, and whether the estimate is on a bound.
struct Interval {
    range: (f64, f64),
    method: &'static str,
    at_bound: bool,
}

/// The intervals of the free parameters (linear; profile for exponents and the delay where the
/// linear one is poor).
fn intervals(
    model: &Model,
    data: &Data,
    best: &[f64],
    profiler: Option<&profile::Profile>,
    u: &stats::Uncertainty,
    bounds: &[(f64, f64)],
) -> Vec<Interval> {
    let free = model.free();
    let t = stats::t_quantile(u.dof);
    let scale2 = data_scale(data);
    let mut out = vec![];
    for c in 0..free.len() {
        let (v, se) = (best[c], u.standard_errors[c]);
        let (lo, hi) = bounds[c];
        let tol = 1e-6 * (hi - lo).min(v.abs().max(1.0));
        let at_bound = (v - lo).abs() <= tol || (hi - v).abs() <= tol;
        let coefficient = model.parameters[free[c]].kind == Kind::Coefficient;
        let (mut range, mut method) = if coefficient && v != 0.0 {
            // A coefficient keeps its sign (a zero gain or leading coefficient is not a
            // plant): the interval is linear in ln |theta| (the delta method's se / |theta|),
            // so it never reaches zero; the linear one to first order in se / |theta|.
            let spread = (t * se / v.abs()).exp();
            let (a, b) = (v / spread, v * spread);
            ((a.min(b).max(lo), a.max(b).min(hi)), "log")
        } else {
            (((v - t * se).max(lo), (v + t * se).min(hi)), "linear")
        };
        // Exponents and the delay enter the model most nonlinearly: their linear intervals are
        // checked against the profile.
        let nonlinear = matches!(model.parameters[free[c]].kind, Kind::Exponent | Kind::Delay);
        // (An exact fit has nothing to profile: its SSR is rounding.)
        let profiler = profiler.filter(|p| p.ssr_min > 1e-20 * scale2);
        if let (true, Some(profiler)) = (nonlinear && se.is_finite() && se > 0.0, profiler) {
            let ends = (v - t * se, v + t * se);
            let inside = (ends.0.max(lo + tol), ends.1.min(hi - tol));
            if let Some((left, right)) = profiler.linearity(c, inside) {
                // A side counts only where the linear end is inside the bounds (a clipped end
                // has a smaller excess by construction).
                let poor_left = ends.0 > lo + tol && (left - 1.0).abs() > 0.2;
                let poor_right = ends.1 < hi - tol && (right - 1.0).abs() > 0.2;
                if poor_left || poor_right {
                    let a = profiler.end(c, v, inside.0, lo).unwrap_or(lo);
                    let b = profiler.end(c, v, inside.1, hi).unwrap_or(hi);
                    range = (a, b);
                    method = "profile";
                }
            }
        }
        out.push(Interval {
            range,
            method,
            at_bound,
        });
    }
    out
}

/// What the fit's residuals say about the data: fit %, whiteness (time data), the model's
/// output or response, the number of samples, the data's kind and its initial state.
type Figures = (
    f64,
    Option<stats::Whiteness>,
    Vec<f64>,
    Vec<C>,
    usize,
    &'static str,
    String,
);

/// Fit % of the model whose `residuals` these are, and the initial state it was fitted with.
pub fn fit_and_state(model: &Model, data: &Data, residuals: &[f64]) -> (f64, String) {
    let (fit, _, _, _, _, _, state) = fit_figures(model, data, residuals);
    (fit, state)
}

fn fit_figures(model: &Model, data: &Data, residuals: &[f64]) -> Figures {
    match data {
        Data::Time(d) => {
            let mut unweighted = residuals.to_vec();
            d.weigh(&mut unweighted, true);
            let y: Vec<f64> = unweighted.iter().zip(&d.y).map(|(r, y)| r + y).collect();
            let state = if d.is_joint() {
                joint_state(model, d)
            } else if model.has_offset() {
                format!("at rest at t = {} with u = {}: the output's level there is the parameter offset", crate::format::number(d.t[0]), crate::format::number(d.u[0]))
            } else {
                format!(
                    "zero state and zero input before t = {}",
                    crate::format::number(d.t[0])
                )
            };
            (
                stats::fit_percent(&d.y, &y),
                Some(stats::whiteness(residuals)),
                y,
                vec![],
                d.t.len(),
                "time",
                state,
            )
        }
        Data::Frequency(d) => {
            let g: Vec<C> = residuals
                .chunks(2)
                .zip(&d.response)
                .map(|(r, g)| C::new(r[0], r[1]) * g.norm() + g)
                .collect();
            (
                complex_fit_percent(&d.response, &g),
                None,
                vec![],
                g.clone(),
                d.omega.len(),
                "frequency",
                "not applicable (frequency data)".to_string(),
            )
        }
    }
}

/// A joint log's initial states, log by log.
fn joint_state(model: &Model, d: &super::TimeData) -> String {
    let each: Vec<String> = (0..d.parts().len())
        .map(|i| {
            let part = d.part(i);
            let t0 = crate::format::number(part.t[0]);
            match model.level_index(i) {
                Some(at) => format!(
                    "log {}: at rest at t = {t0} with u = {} (its level is {})",
                    i + 1,
                    crate::format::number(part.u[0]),
                    model.parameters[at].name
                ),
                None => format!("log {}: zero state and zero input before t = {t0}", i + 1),
            }
        })
        .collect();
    format!("each log its own ({})", each.join("; "))
}

/// How a fit is summarised.
#[derive(Debug, Clone, PartialEq)]
pub struct How {
    /// How the first guess was made (reported).
    pub first_guess: String,
    /// Check the intervals of exponents and the delay against the likelihood profile (a fit
    /// per profile point: most of a summary's cost); without, every interval is linear.
    pub profile: bool,
}

/// Summarise the best fit.
pub fn summarise(
    model: &Model,
    data: &Data,
    f: &Residuals,
    best: &Local,
    runs: &[Local],
    maps: &[Map],
    how: How,
) -> Result<Identification> {
    let How {
        first_guess,
        profile,
    } = how;
    let free = model.free();
    let names: Vec<String> = free
        .iter()
        .map(|&i| model.parameters[i].name.clone())
        .collect();
    let bounds: Vec<(f64, f64)> = free.iter().map(|&i| model.parameters[i].bounds).collect();
    let scales = scales(model, data, &free, &best.values);
    let j = stats::jacobian(f, &best.values, &scales, &bounds).ok_or_else(|| {
        Error::Numerical("the model cannot be evaluated next to the optimum".into())
    })?;
    let m = j.nrows();
    let mut u = stats::uncertainty(&j, best.ssr);
    let all = model.expand(&best.values);
    let correlation_time_unit = super::units::unit_free(&mut u, &j, best.ssr, model, &all, data);
    let t = stats::t_quantile(u.dof);
    let excess = best.ssr * t * t / u.dof as f64;
    let profiler = profile::Profile::new(f, maps, &best.values, (best.ssr, excess), m);
    let intervals = intervals(
        model,
        data,
        &best.values,
        profile.then_some(&profiler),
        &u,
        &bounds,
    );
    let profile_evaluations = profiler.evaluations();
    let evaluations: usize = runs.iter().map(|r| r.evaluations).sum::<usize>()
        + 2 * free.len()
        + 1
        + profile_evaluations;
    let at_bound: Vec<bool> = intervals.iter().map(|i| i.at_bound).collect();
    let same_plant = |a: &[f64], b: &[f64]| same_plant(model, a, b);
    let exponents: Vec<Option<(f64, f64)>> = free
        .iter()
        .map(|&i| {
            let p = &model.parameters[i];
            (p.kind == Kind::Exponent).then_some(p.bounds)
        })
        .collect();
    let (warnings, identifiable) =
        warnings(&names, &exponents, &u, best, runs, &at_bound, &same_plant);
    let estimates = estimates(model, &best.values, &u, &intervals);
    let plant = flags(model, &estimates);
    let (mut warnings, mut identifiable) = (warnings, identifiable);
    if let Some(why) = &plant.box_withheld {
        identifiable = false;
        warnings.push(format!("not identifiable: {why}"));
    }
    let residuals = f(&best.values)
        .ok_or_else(|| Error::Numerical("the optimum cannot be evaluated".into()))?;
    let rms_residual = (best.ssr / residuals.len() as f64).sqrt();
    let (fit_percent, whiteness, model_output, model_response, samples, kind, initial_state) =
        fit_figures(model, data, &residuals);
    let agreeing_runs = runs
        .iter()
        // (Plus rounding's share of the data's scale: an exact fit's SSR is noise.)
        .filter(|r| r.ssr <= best.ssr * (1.0 + 1e-6) + 1e-20 * data_scale(data))
        .count();
    let correlation = (0..free.len())
        .map(|a| (0..free.len()).map(|b| u.correlation[(a, b)]).collect())
        .collect();
    Ok(Identification {
        model: model.template.text.clone(),
        data_kind: kind,
        samples,
        initial_state,
        delay_choice: None,
        plant,
        estimates,
        free: names,
        correlation,
        correlation_time_unit,
        structure: None,
        conditioning: u.conditioning,
        warnings,
        identifiable,
        fit_percent,
        rms_residual,
        dof: u.dof,
        whiteness,
        validation_fit_percent: None,
        validation_initial_state: None,
        logs: vec![],
        consistency: None,
        first_guess,
        runs: runs.len(),
        agreeing_runs,
        evaluations,
        jacobian: match data {
            Data::Time(_) => "analytic for the fit (the step response's derivatives by its own Talbot sum, through the bound transformations); central differences (step 1e-5 relative) at the optimum for the statistics",
            Data::Frequency(_) => "forward differences in the internal (bound-transformed) parameters for the fit; central differences (step 1e-5 relative) at the optimum for the statistics",
        },
        model_output,
        model_response,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The relabelling hint bounds the two exponents apart, never a coefficient.
    #[test]
    fn the_relabelling_hint_names_exponents() {
        let names: Vec<String> = ["k", "a1", "alpha", "a2", "beta"].map(String::from).into();
        let e = Some(super::super::model::EXPONENT_BOUNDS);
        let exponents = [None, None, e, None, e];
        let hint = exponents_apart(&names, &exponents, &[3.2, 0.9, 0.71, 0.038, 1.65]);
        assert_eq!(hint, " (--bounds alpha=0.05:1.2 --bounds beta=1.2:2.5)");
        assert_eq!(exponents_apart(&names[..2], &[None, e], &[1.0, 0.5]), "");
    }
}
