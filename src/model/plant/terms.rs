//! The terms of a plant expression with named parameters, shared by the parser and the
//! template: the reserved names, a term's exponent and factors, and merging terms of one kind.

use super::{PlantParameter, PlantTerm, Power, MAX_PLANT_TERMS};
use crate::error::{Error, Result};

/// Names a plant parameter may not take: the Laplace variable, the observer's order, the
/// built-in plant parameters (set them with `--a0`, `--b0`), the controller's parameters and
/// the delay.
pub const RESERVED: &[&str] = &[
    "s", "mu", "a0", "b0", "b", "K", "beta1", "beta2", "omega_o", "delay",
];

/// An exponent of `s` in a template: fixed, or a named parameter's value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TemplatePower {
    /// A number or `mu`.
    Fixed(Power),
    /// The value of the named parameter with this index.
    Named(usize),
}

/// One term `coefficient * [a0|b0] * product of named parameters * s^power`.
#[derive(Debug, Clone, PartialEq)]
pub struct TemplateTerm {
    /// The numeric factor.
    pub coefficient: f64,
    /// `a0` or `b0`, if a factor.
    pub parameter: Option<PlantParameter>,
    /// Indices of the named parameters multiplying the term, sorted, repeated for powers.
    pub factors: Vec<usize>,
    /// The exponent of `s`.
    pub power: TemplatePower,
}

impl Mergeable for TemplateTerm {
    fn same_kind(&self, o: &Self) -> bool {
        self.power == o.power && self.parameter == o.parameter && self.factors == o.factors
    }
    fn coefficient(&self) -> f64 {
        self.coefficient
    }
    fn coefficient_mut(&mut self) -> &mut f64 {
        &mut self.coefficient
    }
}

impl Mergeable for PlantTerm {
    fn same_kind(&self, o: &Self) -> bool {
        self.power == o.power && self.parameter == o.parameter
    }
    fn coefficient(&self) -> f64 {
        self.coefficient
    }
    fn coefficient_mut(&mut self) -> &mut f64 {
        &mut self.coefficient
    }
}

/// Add a term, merging it into an equal power, parameter and named factors (`s + 2*s` is
/// `3*s`); drops terms that cancel; bounded by [`MAX_PLANT_TERMS`].
pub(super) fn push_term<T: Mergeable>(
    terms: &mut Vec<T>,
    t: T,
    too_many: impl Fn() -> Error,
) -> Result<()> {
    if let Some(old) = terms.iter_mut().find(|o| o.same_kind(&t)) {
        *old.coefficient_mut() += t.coefficient();
        if old.coefficient() == 0.0 {
            terms.retain(|o| o.coefficient() != 0.0);
        }
        return Ok(());
    }
    if t.coefficient() == 0.0 {
        return Ok(());
    }
    if terms.len() >= MAX_PLANT_TERMS {
        return Err(too_many());
    }
    terms.push(t);
    Ok(())
}

/// A term that merges with terms of the same kind by adding coefficients.
pub(super) trait Mergeable {
    fn same_kind(&self, other: &Self) -> bool;
    fn coefficient(&self) -> f64;
    fn coefficient_mut(&mut self) -> &mut f64;
}
