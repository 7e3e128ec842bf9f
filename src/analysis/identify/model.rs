//! The model a fit moves: a plant expression's named parameters (coefficients and exponents),
//! an optional input delay and, for time data, the output's initial level; which of them are
//! free, their bounds, and the model's output on the data.

use super::data::{FrequencyData, TimeData};
use super::response::{Fraction, StepResponse, Term};
use crate::error::{Error, Result};
use crate::model::plant::{PlantTemplate, PlantValues, Power, TemplatePower};
use num_complex::Complex64 as C;

/// Templates by name.
pub const TEMPLATES: &[(&str, &str, &str)] = &[
    (
        "ffopdt",
        "k/(T*s^alpha + 1)",
        "fractional first order plus dead time, k e^(-delay s)/(T s^alpha + 1) (the delay chosen by the data unless --delay says otherwise)",
    ),
    (
        "two-term",
        "k/(a1*s^alpha + a2*s^beta + 1)",
        "two fractional terms, k/(a1 s^alpha + a2 s^beta + 1) (b is the controller's gain estimate, so the coefficients are a1, a2)",
    ),
];

/// The name of the delay parameter.
pub const DELAY: &str = "delay";
/// The name of the output-offset parameter (time data).
pub const OFFSET: &str = "offset";

/// How the model's input delay is treated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DelayMode {
    /// No delay.
    None,
    /// A known delay (s).
    Fixed(f64),
    /// A delay to estimate (the parameter [`DELAY`]).
    Free,
}

/// What a parameter is: it sets its default bounds and how it enters the model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Kind {
    /// A coefficient factor.
    Coefficient,
    /// An exponent of `s`.
    Exponent,
    /// The input delay.
    Delay,
    /// The output's level before the experiment (time data with an offset).
    Offset,
}

/// One parameter of the model.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Parameter {
    /// Its name (`k`, `alpha`, `delay`, `offset`).
    pub name: String,
    /// What it is.
    pub kind: Kind,
    /// The value it is held at, when fixed.
    pub fixed: Option<f64>,
    /// Bounds `[lo, hi]` (infinite for none).
    pub bounds: (f64, f64),
}

/// A parametrised model: a plant template with a delay and (time data) an offset.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// The plant expression.
    pub template: PlantTemplate,
    /// Every parameter: the template's named ones in order, then the delay and the offset.
    pub parameters: Vec<Parameter>,
    delay: Option<usize>,
    fixed_delay: f64,
    offset: Option<usize>,
    /// A joint log's experiments: each one's level parameter (`None`: zero state); empty for
    /// one log.
    levels: Vec<Option<usize>>,
}

/// The initial levels a model has: one log's (an offset or none) or a joint log's.
enum Levels<'a> {
    One(bool),
    Each(&'a [bool]),
}

/// `offset`, or a joint log's `offset_N`.
fn is_level_name(name: &str) -> bool {
    name == OFFSET
        || name
            .strip_prefix("offset_")
            .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
}

/// Default bounds of exponents: `s^0.05` to `s^2.5`.
pub const EXPONENT_BOUNDS: (f64, f64) = (0.05, 2.5);

impl Model {
    /// The model of `expression` (a plant expression or a template name): `offset` adds the
    /// output level (time data at rest but not at zero), `fix` holds parameters, `bounds`
    /// overrides the defaults (exponents in [`EXPONENT_BOUNDS`], a delay in `[0, max_delay]`,
    /// coefficients and the offset unbounded).
    pub fn new(
        expression: &str,
        delay: DelayMode,
        offset: bool,
        fix: &PlantValues,
        bounds: &[(String, f64, f64)],
        max_delay: f64,
    ) -> Result<Model> {
        Model::build(
            expression,
            delay,
            Levels::One(offset),
            fix,
            bounds,
            max_delay,
        )
    }

    /// The model of a joint log ([`TimeData::joint`]): one plant and one delay for every
    /// experiment, and for each experiment at rest (`at_rest[i]`) an output level of its own,
    /// the parameter `offset_N` (`N = i + 1`).
    pub fn joint(
        expression: &str,
        delay: DelayMode,
        at_rest: &[bool],
        fix: &PlantValues,
        bounds: &[(String, f64, f64)],
        max_delay: f64,
    ) -> Result<Model> {
        Model::build(
            expression,
            delay,
            Levels::Each(at_rest),
            fix,
            bounds,
            max_delay,
        )
    }

    fn build(
        expression: &str,
        delay: DelayMode,
        levels: Levels,
        fix: &PlantValues,
        bounds: &[(String, f64, f64)],
        max_delay: f64,
    ) -> Result<Model> {
        let text = TEMPLATES
            .iter()
            .find(|t| t.0 == expression.trim())
            .map(|t| t.1)
            .unwrap_or(expression);
        let template = PlantTemplate::parse(text)?;
        for term in template.terms() {
            if let Some(p) = term.parameter {
                return Err(Error::Parse {
                    name: "model",
                    input: template.text.clone(),
                    reason: format!("a plant to fit has named parameters for its unknowns; {} is the paper's parameter: write a name of your own (e.g. a for a0)", p.name()),
                });
            }
            if term.power == TemplatePower::Fixed(Power::Mu) {
                return Err(Error::invalid(
                    "model",
                    template.text.clone(),
                    "exponents that are numbers or named parameters (mu is the observer's order; write s^alpha to fit an order)",
                ));
            }
        }
        let mut parameters: Vec<Parameter> = template
            .names()
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let kind = if template.is_exponent(i) {
                    Kind::Exponent
                } else {
                    Kind::Coefficient
                };
                Parameter {
                    name: name.to_string(),
                    kind,
                    fixed: None,
                    bounds: match kind {
                        Kind::Exponent => EXPONENT_BOUNDS,
                        _ => (f64::NEG_INFINITY, f64::INFINITY),
                    },
                }
            })
            .collect();
        if parameters.iter().any(|p| is_level_name(&p.name)) {
            return Err(Error::invalid(
                "model",
                template.text.clone(),
                "parameter names other than offset and offset_N (the output's initial level is the offset; offset_N that of a joint fit's N-th log)",
            ));
        }
        let mut fixed_delay = 0.0;
        let delay_index = match delay {
            DelayMode::None => None,
            DelayMode::Fixed(tau) => {
                if !(tau.is_finite() && tau >= 0.0) {
                    return Err(Error::invalid(
                        "delay",
                        tau,
                        "fixed:SECONDS with SECONDS >= 0",
                    ));
                }
                fixed_delay = tau;
                None
            }
            DelayMode::Free => {
                parameters.push(Parameter {
                    name: DELAY.into(),
                    kind: Kind::Delay,
                    fixed: None,
                    bounds: (0.0, max_delay),
                });
                Some(parameters.len() - 1)
            }
        };
        let mut level = |name: String| {
            parameters.push(Parameter {
                name,
                kind: Kind::Offset,
                fixed: None,
                bounds: (f64::NEG_INFINITY, f64::INFINITY),
            });
            parameters.len() - 1
        };
        let (offset_index, levels) = match levels {
            Levels::One(offset) => (offset.then(|| level(OFFSET.into())), vec![]),
            Levels::Each(at_rest) => (
                None,
                at_rest
                    .iter()
                    .enumerate()
                    .map(|(i, &rest)| rest.then(|| level(format!("{OFFSET}_{}", i + 1))))
                    .collect(),
            ),
        };
        let mut model = Model {
            template,
            parameters,
            delay: delay_index,
            fixed_delay,
            offset: offset_index,
            levels,
        };
        model.restrict(fix, bounds)?;
        Ok(model)
    }

    fn index_of(&self, name: &str, flag: &'static str) -> Result<usize> {
        self.parameters
            .iter()
            .position(|p| p.name == name)
            .ok_or_else(|| Error::Parse {
                name: flag,
                input: name.to_string(),
                reason: format!(
                    "the model has no parameter {name:?}; its parameters are {}",
                    self.parameters
                        .iter()
                        .map(|p| p.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })
    }

    fn restrict(&mut self, fix: &PlantValues, bounds: &[(String, f64, f64)]) -> Result<()> {
        for (name, lo, hi) in bounds {
            let i = self.index_of(name, "bounds")?;
            if lo.is_nan() || hi.is_nan() || lo >= hi {
                return Err(Error::invalid(
                    "bounds",
                    format!("{name}={lo}:{hi}"),
                    "NAME=LO:HI with LO < HI",
                ));
            }
            if self.parameters[i].kind == Kind::Exponent && *lo < 0.0 {
                return Err(Error::invalid(
                    "bounds",
                    format!("{name}={lo}:{hi}"),
                    "exponent bounds >= 0",
                ));
            }
            if self.parameters[i].kind == Kind::Delay && *lo < 0.0 {
                return Err(Error::invalid(
                    "bounds",
                    format!("{name}={lo}:{hi}"),
                    "delay bounds >= 0",
                ));
            }
            self.parameters[i].bounds = (*lo, *hi);
        }
        for (name, &value) in fix {
            let i = self.index_of(name, "fix")?;
            let p = &mut self.parameters[i];
            if !(value.is_finite() && value >= p.bounds.0 && value <= p.bounds.1) {
                return Err(Error::invalid(
                    "fix",
                    format!("{name}={value} (bounds {}:{})", p.bounds.0, p.bounds.1),
                    "a finite value inside the parameter's bounds",
                ));
            }
            p.fixed = Some(value);
        }
        let plant_free = self
            .parameters
            .iter()
            .any(|p| p.fixed.is_none() && p.kind != Kind::Offset);
        if !plant_free {
            return Err(Error::invalid(
                "fix",
                self.parameters
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
                "at least one free plant parameter (a named coefficient or exponent, or a free delay): with every one fixed or none named there is nothing to fit",
            ));
        }
        Ok(())
    }

    /// Indices of the free parameters.
    pub fn free(&self) -> Vec<usize> {
        (0..self.parameters.len())
            .filter(|&i| self.parameters[i].fixed.is_none())
            .collect()
    }

    /// All parameter values from the free ones.
    pub fn expand(&self, free: &[f64]) -> Vec<f64> {
        let mut it = free.iter();
        self.parameters
            .iter()
            .map(|p| p.fixed.unwrap_or_else(|| *it.next().unwrap_or(&f64::NAN)))
            .collect()
    }

    /// The transfer function at these (all) values, with equal exponents merged.
    pub fn fraction(&self, values: &[f64]) -> Result<Fraction> {
        let side = |terms: &[crate::model::plant::TemplateTerm]| -> Result<Vec<Term>> {
            let mut out: Vec<Term> = vec![];
            for t in terms {
                let coefficient = t.factors.iter().fold(t.coefficient, |c, &f| c * values[f]);
                let exponent = match t.power {
                    TemplatePower::Fixed(p) => p.value(f64::NAN),
                    TemplatePower::Named(i) => values[i],
                };
                if !(exponent >= 0.0 && coefficient.is_finite()) {
                    return Err(Error::Numerical(format!(
                        "the model at {} has a negative exponent or an infinite coefficient",
                        self.describe(values)
                    )));
                }
                match out.iter_mut().find(|o| o.exponent == exponent) {
                    Some(o) => o.coefficient += coefficient,
                    None => out.push(Term {
                        coefficient,
                        exponent,
                    }),
                }
            }
            out.retain(|t| t.coefficient != 0.0);
            Ok(out)
        };
        Ok(Fraction {
            numerator: side(&self.template.numerator)?,
            denominator: side(&self.template.denominator)?,
        })
    }

    /// The delay at these values.
    pub fn delay(&self, values: &[f64]) -> f64 {
        self.delay.map(|i| values[i]).unwrap_or(self.fixed_delay)
    }

    /// Whether the delay is a parameter.
    pub fn delay_is_parameter(&self) -> bool {
        self.delay.is_some()
    }

    /// The offset at these values (0 without one).
    pub fn offset(&self, values: &[f64]) -> f64 {
        self.offset.map(|i| values[i]).unwrap_or(0.0)
    }

    /// Whether the model has an offset (the loop at rest at `t_0` with input `u_0`; one log).
    pub fn has_offset(&self) -> bool {
        self.offset.is_some()
    }

    /// Whether the model is a joint log's ([`Model::joint`]).
    pub fn is_joint(&self) -> bool {
        !self.levels.is_empty()
    }

    /// The index of one log's offset parameter, if it has one.
    pub fn offset_index(&self) -> Option<usize> {
        self.offset
    }

    /// The index of a joint log's experiment `part`'s level parameter, if it has one.
    pub fn level_index(&self, part: usize) -> Option<usize> {
        self.levels.get(part).copied().flatten()
    }

    /// A joint log's experiment `part` is at rest at its `t_0` (it has a level of its own).
    pub fn at_rest(&self, part: usize) -> bool {
        self.levels.get(part).is_some_and(Option::is_some)
    }

    /// `name=value, ...` for messages.
    pub fn describe(&self, values: &[f64]) -> String {
        self.parameters
            .iter()
            .zip(values)
            .map(|(p, v)| format!("{}={}", p.name, crate::format::number(*v)))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The model's output at the data's sample times under the measured input (held), exactly
    /// at the samples: `y_i = offset + sum_j (u_j - u_(j-1)) S(t_i - t_j - delay)`.
    pub fn time_output(
        &self,
        values: &[f64],
        data: &TimeData,
        plan: &TimePlan,
    ) -> Result<Vec<f64>> {
        let step = StepResponse::new(&self.fraction(values)?)?;
        let delay = self.delay(values);
        let y = if plan.parts.is_empty() {
            output_of(&step, delay, self.offset(values), data, plan)
        } else {
            let mut y = Vec::with_capacity(data.t.len());
            for (i, (part, part_plan)) in plan.parts.iter().enumerate() {
                let level = self.levels[i].map_or(0.0, |at| values[at]);
                y.extend(output_of(&step, delay, level, part, part_plan));
            }
            y
        };
        if y.iter().any(|v| !v.is_finite()) {
            return Err(Error::Numerical(format!(
                "the model's output is not finite at {}",
                self.describe(values)
            )));
        }
        Ok(y)
    }

    /// `G(j omega) e^{-j omega delay}` at the data's frequencies.
    pub fn frequency_output(&self, values: &[f64], data: &FrequencyData) -> Result<Vec<C>> {
        let g = self.fraction(values)?;
        if g.numerator.is_empty() || g.denominator.is_empty() {
            return Err(Error::Numerical(format!(
                "the model at {} has a vanishing side",
                self.describe(values)
            )));
        }
        let delay = self.delay(values);
        let mut out = g.at_log_frequencies(data.ln_omega());
        if delay != 0.0 {
            for (v, &w) in out.iter_mut().zip(&data.omega) {
                *v *= C::from_polar(1.0, -w * delay);
            }
        }
        Ok(out)
    }
}

/// One log's output: `offset + sum_j (u_j - u_(j-1)) S(t_i - t_j - delay)`.
fn output_of(
    step: &StepResponse,
    delay: f64,
    offset: f64,
    data: &TimeData,
    plan: &TimePlan,
) -> Vec<f64> {
    let n = data.t.len();
    let mut y = vec![offset; n];
    match plan.uniform {
        Some(dt) => {
            let times: Vec<f64> = (0..n).map(|m| m as f64 * dt - delay).collect();
            let s = step.at_times(&times);
            if let Some(convolution) = &plan.convolution {
                for (yi, c) in y.iter_mut().zip(convolution.apply(&s)) {
                    *yi += c;
                }
            } else {
                for &(j, d) in &plan.changes {
                    for (yi, sv) in y[j..].iter_mut().zip(&s) {
                        *yi += d * sv;
                    }
                }
            }
        }
        None => {
            for &(j, d) in &plan.changes {
                let times: Vec<f64> = data.t[j..]
                    .iter()
                    .map(|ti| ti - data.t[j] - delay)
                    .collect();
                for (yi, sv) in y[j..].iter_mut().zip(step.at_times(&times)) {
                    *yi += d * sv;
                }
            }
        }
    }
    y
}

/// How the model output is formed on time data: the input's changes, the uniform step, and on
/// a uniform grid with many changes the convolution with them, planned once per log.
#[derive(Debug, Clone, PartialEq)]
pub struct TimePlan {
    /// `(row, change of u)`.
    pub changes: Vec<(usize, f64)>,
    /// The sample interval, when uniform.
    pub uniform: Option<f64>,
    /// The convolution with the input's changes (uniform grid, more than [`DIRECT_CHANGES`]).
    pub convolution: Option<Convolution>,
    /// A joint log's experiments, each a log with its own plan (the fields above then empty).
    pub parts: Vec<(TimeData, TimePlan)>,
}

impl TimePlan {
    /// The plan of `data` for `model` (its offset decides the input before the log).
    pub fn new(model: &Model, data: &TimeData) -> Result<TimePlan> {
        if data.is_joint() {
            let parts = (0..data.parts().len())
                .map(|i| {
                    let part = data.part(i);
                    let before = if model.at_rest(i) { part.u[0] } else { 0.0 };
                    let plan = TimePlan::of(&part, before).map_err(|e| in_part(e, i))?;
                    Ok((part, plan))
                })
                .collect::<Result<_>>()?;
            return Ok(TimePlan {
                changes: vec![],
                uniform: None,
                convolution: None,
                parts,
            });
        }
        let before = if model.has_offset() { data.u[0] } else { 0.0 };
        TimePlan::of(data, before)
    }

    /// One log's plan, the input before it `before`.
    fn of(data: &TimeData, before: f64) -> Result<TimePlan> {
        let changes = data.input_changes(before)?;
        let uniform = data.uniform_step();
        let convolution = (uniform.is_some() && changes.len() > DIRECT_CHANGES).then(|| {
            let mut du = vec![0.0; data.t.len()];
            for &(j, d) in &changes {
                du[j] = d;
            }
            Convolution::new(&du)
        });
        Ok(TimePlan {
            changes,
            uniform,
            convolution,
            parts: vec![],
        })
    }
}

/// A refusal of a joint log's experiment `i`, saying which.
fn in_part(e: Error, i: usize) -> Error {
    match e {
        Error::InvalidParameter {
            name,
            value,
            expected,
        } => Error::InvalidParameter {
            name,
            value: format!("log {} of the joint fit: {value}", i + 1),
            expected,
        },
        other => other,
    }
}

/// Up to this many input changes the output is summed directly; beyond, by FFT.
pub const DIRECT_CHANGES: usize = 48;

/// The first `a.len()` values of the linear convolution `a * b` for a fixed `a` and any `b`
/// (FFT, zero-padded to a power of two at least `2 len(a)`): the plans and the spectrum of `a`
/// are made once.
#[derive(Clone)]
pub struct Convolution {
    len: usize,
    spectrum: Vec<C>,
    forward: std::sync::Arc<dyn rustfft::Fft<f64>>,
    inverse: std::sync::Arc<dyn rustfft::Fft<f64>>,
}

impl Convolution {
    /// Ready to convolve with `a`.
    pub fn new(a: &[f64]) -> Convolution {
        let size = (2 * a.len()).next_power_of_two();
        let mut planner = rustfft::FftPlanner::<f64>::new();
        let forward = planner.plan_fft_forward(size);
        let inverse = planner.plan_fft_inverse(size);
        let mut spectrum: Vec<C> = a.iter().map(|&x| C::new(x, 0.0)).collect();
        spectrum.resize(size, C::new(0.0, 0.0));
        forward.process(&mut spectrum);
        Convolution {
            len: a.len(),
            spectrum,
            forward,
            inverse,
        }
    }

    /// The first `len(a)` values of `a * b`.
    pub fn apply(&self, b: &[f64]) -> Vec<f64> {
        let (size, n) = (self.spectrum.len(), self.len);
        let mut fb: Vec<C> = b.iter().take(n).map(|&x| C::new(x, 0.0)).collect();
        fb.resize(size, C::new(0.0, 0.0));
        self.forward.process(&mut fb);
        let mut fa = self.spectrum.clone();
        for (x, y) in fa.iter_mut().zip(&fb) {
            *x *= y;
        }
        self.inverse.process(&mut fa);
        fa.iter().take(n).map(|z| z.re / size as f64).collect()
    }
}

impl std::fmt::Debug for Convolution {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Convolution({} points)", self.spectrum.len())
    }
}

impl PartialEq for Convolution {
    fn eq(&self, other: &Convolution) -> bool {
        self.spectrum == other.spectrum
    }
}

/// The first `a.len()` values of the linear convolution `a * b`.
#[cfg(test)]
fn convolve(a: &[f64], b: &[f64]) -> Vec<f64> {
    Convolution::new(a).apply(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fft_and_direct_sums_agree() {
        let a: Vec<f64> = (0..300).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
        let b: Vec<f64> = (0..300).map(|i| (i as f64 * 0.05).sin()).collect();
        let fast = convolve(&a, &b);
        for i in [0, 1, 57, 299] {
            let direct: f64 = (0..=i).map(|j| a[j] * b[i - j]).sum();
            assert!((fast[i] - direct).abs() < 1e-10, "{i}");
        }
    }

    #[test]
    fn template_names_and_kinds() {
        let m = Model::new(
            "ffopdt",
            DelayMode::Free,
            true,
            &PlantValues::new(),
            &[],
            5.0,
        )
        .unwrap();
        let names: Vec<&str> = m.parameters.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["k", "T", "alpha", "delay", "offset"]);
        assert_eq!(m.parameters[2].kind, Kind::Exponent);
        assert_eq!(m.parameters[3].bounds, (0.0, 5.0));
        let fix = PlantValues::from([("alpha".to_string(), 3.0)]);
        let e = Model::new("ffopdt", DelayMode::None, false, &fix, &[], 1.0).unwrap_err();
        assert!(e.to_string().contains("alpha=3"), "{e}");
        let all = PlantValues::from([("k".to_string(), 1.0)]);
        let e = Model::new("k/(s+1)", DelayMode::None, false, &all, &[], 1.0).unwrap_err();
        assert!(e.to_string().contains("nothing to fit"), "{e}");
        let e = Model::new(
            "b0/(s^mu+a0)",
            DelayMode::None,
            false,
            &PlantValues::new(),
            &[],
            1.0,
        )
        .unwrap_err();
        assert!(e.to_string().contains("named parameters"), "{e}");
    }
}
