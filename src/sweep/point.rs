//! One point of a sweep: the sweepable parameters ([`Param`]) and the fixed values ([`Base`]).

use crate::error::{Error, Result};
use crate::math::order::{Order, DEFAULT_Q_MAX};
use crate::model::{validate_omega_o, Params, Plant, PAPER};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A sweepable parameter. Names are the same everywhere: `mu a0 b0 b K omega_o`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Param {
    /// Fractional order (rationally approximated per point).
    #[serde(rename = "mu")]
    Mu,
    /// Plant pole parameter.
    #[serde(rename = "a0")]
    A0,
    /// Plant gain.
    #[serde(rename = "b0")]
    B0,
    /// Controller gain estimate.
    #[serde(rename = "b")]
    B,
    /// Proportional gain.
    #[serde(rename = "K")]
    K,
    /// Observer bandwidth.
    #[serde(rename = "omega_o")]
    OmegaO,
    /// Input delay of the plant (s).
    #[serde(rename = "delay")]
    Delay,
}

pub(super) const PARAM_NAMES: &str = "one of mu, a0, b0, b, K, omega_o, delay";

impl Param {
    /// The canonical name.
    pub fn name(self) -> &'static str {
        match self {
            Param::Mu => "mu",
            Param::A0 => "a0",
            Param::B0 => "b0",
            Param::B => "b",
            Param::K => "K",
            Param::OmegaO => "omega_o",
            Param::Delay => "delay",
        }
    }
}

impl std::str::FromStr for Param {
    type Err = Error;
    fn from_str(s: &str) -> Result<Param> {
        Ok(match s {
            "mu" => Param::Mu,
            "a0" => Param::A0,
            "b0" => Param::B0,
            "b" => Param::B,
            "K" | "k" => Param::K,
            "omega_o" | "omega-o" => Param::OmegaO,
            "delay" => Param::Delay,
            _ => return Err(Error::invalid("parameter", s, PARAM_NAMES)),
        })
    }
}

/// The fixed values of a sweep (defaults: Section V of the paper; `b = b0` unless set).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Base {
    /// Order.
    pub mu: f64,
    /// `a0`.
    pub a0: f64,
    /// `b0`.
    pub b0: f64,
    /// `b` (`None`: the base `b0`; it stays fixed when `b0` is swept or uncertain, since `b` is
    /// the controller's estimate chosen at design time).
    pub b: Option<f64>,
    /// `K`.
    #[serde(rename = "K")]
    pub k: f64,
    /// `omega_o`.
    pub omega_o: f64,
    /// Bound on `q` for the rational approximation of `mu`.
    pub q_max: u32,
    /// The true plant's expression (`None`: the paper's `b0/(s^mu + a0)`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plant: Option<String>,
    /// The plant's input delay in seconds.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub delay: f64,
    /// Values of the plant's named parameters (`--set`, a spec's `[plant.params]`).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub plant_params: BTreeMap<String, f64>,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl Default for Base {
    fn default() -> Base {
        Base {
            mu: PAPER.mu_value,
            a0: PAPER.a0,
            b0: PAPER.b0,
            b: None,
            k: PAPER.k,
            omega_o: PAPER.omega_o,
            q_max: DEFAULT_Q_MAX,
            plant: None,
            delay: 0.0,
            plant_params: BTreeMap::new(),
        }
    }
}

impl Base {
    /// `b` fixed at its value (the base `b0` if unset), so later changes of `b0` leave it alone.
    pub fn with_b_fixed(&self) -> Base {
        let mut b = self.clone();
        b.b = Some(self.b.unwrap_or(self.b0));
        b
    }

    /// Set one parameter (`b` becomes fixed when set).
    pub fn set(&mut self, p: Param, v: f64) {
        match p {
            Param::Mu => self.mu = v,
            Param::A0 => self.a0 = v,
            Param::B0 => self.b0 = v,
            Param::B => self.b = Some(v),
            Param::K => self.k = v,
            Param::OmegaO => self.omega_o = v,
            Param::Delay => self.delay = v,
        }
    }

    /// The plant of this point, parsed and with its delay (validated).
    pub fn plant(&self) -> Result<Plant> {
        Plant::from_flags(self.plant.as_deref(), &self.plant_params)?.with_delay(self.delay)
    }

    /// The order and validated parameters of this point.
    pub fn resolve(&self) -> Result<(Order, Params)> {
        Ok((Order::from_f64(self.mu, self.q_max)?, self.params()?))
    }

    /// The validated loop parameters (everything but the order).
    pub fn params(&self) -> Result<Params> {
        let omega_o = validate_omega_o(self.omega_o)?;
        let params =
            Params::with_omega_o(self.a0, self.b0, self.b.unwrap_or(self.b0), self.k, omega_o);
        params.validate()?;
        Ok(params)
    }

    /// Check one value of a parameter on its own (for axes, before any work starts).
    pub(super) fn check(&self, p: Param, v: f64) -> Result<()> {
        let mut b = self.clone();
        b.set(p, v);
        b.resolve()?;
        if p == Param::Delay {
            b.plant()?;
        }
        Ok(())
    }

    /// Check everything: order, parameters, plant and delay, and that the plant's exponents fit
    /// `q_max` with this order.
    pub fn validate(&self) -> Result<()> {
        let (order, _) = self.resolve()?;
        let plant = self.plant()?;
        crate::model::CharPoly::with_plant(
            crate::model::Controller::Iadrc,
            order,
            &plant,
            self.q_max,
        )
        .map(|_| ())
    }
}
