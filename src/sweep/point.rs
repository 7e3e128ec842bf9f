//! One point of a sweep: the sweepable parameters ([`Param`]) and the fixed values ([`Base`]).

use crate::analysis::robust::{Range, RobustLoop};
use crate::error::{Error, Result};
use crate::math::order::{Order, DEFAULT_Q_MAX};
use crate::model::plant::PlantTemplate;
use crate::model::{validate_omega_o, Controller, Params, Plant, DEFAULT_PLANT, PAPER};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A sweepable parameter. Names are the same everywhere: `mu a0 b0 b K omega_o delay`, and
/// the named parameters of a plant expression (`k`, `T`, `alpha` in `k/(T*s^alpha + 1)`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Param {
    /// Fractional order (rationally approximated per point).
    Mu,
    /// Plant pole parameter.
    A0,
    /// Plant gain.
    B0,
    /// Controller gain estimate.
    B,
    /// Proportional gain.
    K,
    /// Observer bandwidth.
    OmegaO,
    /// Input delay of the plant (s).
    Delay,
    /// A named parameter of the plant expression (a coefficient or an exponent). The name is
    /// interned (one allocation per distinct name for the life of the process), so that
    /// `Param` stays `Copy`; whether the plant has it is checked with the plant
    /// ([`Base::validate`]).
    Named(&'static str),
}

pub(super) const PARAM_NAMES: &str =
    "one of mu, a0, b0, b, K, omega_o, delay or a named parameter of the plant";

/// The one `&'static str` of each parameter name (names are few: those a user typed).
fn intern(name: &str) -> &'static str {
    static NAMES: std::sync::Mutex<Vec<&'static str>> = std::sync::Mutex::new(Vec::new());
    let mut names = NAMES.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(n) = names.iter().find(|n| **n == name) {
        return n;
    }
    let leaked: &'static str = Box::leak(name.to_string().into_boxed_str());
    names.push(leaked);
    leaked
}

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
            Param::Named(n) => n,
        }
    }

    /// A named parameter of the plant: `name` checked as `--set` checks it (an identifier,
    /// not a reserved name).
    pub fn named(name: &str) -> Result<Param> {
        crate::model::plant::check_name(name)?;
        Ok(Param::Named(intern(name)))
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
            "K" => Param::K,
            "omega_o" | "omega-o" => Param::OmegaO,
            "delay" => Param::Delay,
            other => match crate::model::plant::check_name(other) {
                Ok(()) => Param::Named(intern(other)),
                Err(_) => return Err(Error::invalid("parameter", s, PARAM_NAMES)),
            },
        })
    }
}

impl Serialize for Param {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for Param {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Param, D::Error> {
        let name = String::deserialize(d)?;
        name.parse().map_err(serde::de::Error::custom)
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
    /// `b` (`None`: the base `b0` on the paper's plant, a user plant's high-frequency gain
    /// ([`Base::b_value`]); it stays fixed when `b0` is swept or uncertain, since `b` is the
    /// controller's estimate chosen at design time).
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
    /// The controller's `b`: as set, else the paper plant's `b0`, else a user plant's
    /// high-frequency gain (the ratio of the leading coefficients of `N` and `D`, as the
    /// commands default it).
    pub fn b_value(&self) -> f64 {
        if let Some(b) = self.b {
            return b;
        }
        if self.plant.is_none() {
            return self.b0;
        }
        match self.plant() {
            Ok(p) => p.high_frequency_gain(self.mu, self.a0, self.b0).0,
            Err(_) => self.b0,
        }
    }

    /// `b` fixed at its value (the base `b0` if unset), so later changes of `b0` leave it alone.
    pub fn with_b_fixed(&self) -> Base {
        let mut b = self.clone();
        b.b = Some(self.b_value());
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
            Param::Named(n) => {
                self.plant_params.insert(n.to_string(), v);
            }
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
        let params = Params::with_omega_o(self.a0, self.b0, self.b_value(), self.k, omega_o);
        params.validate()?;
        Ok(params)
    }

    /// The point as text, with only the quantities that enter the loop: `mu` (the observer's
    /// order) and `b` always, `a0` and `b0` where the plant uses them, its named parameters,
    /// and the delay when there is one (`mu = 0.8, b = 0.02, k = 2.5, T = 120`).
    pub fn describe(&self) -> String {
        use crate::format::number;
        use crate::model::PlantParameter;
        let text = self.plant.as_deref().unwrap_or(crate::model::DEFAULT_PLANT);
        let template = crate::model::plant::PlantTemplate::parse(text).ok();
        let uses = |p: PlantParameter| {
            template
                .as_ref()
                .is_none_or(|t| t.terms().any(|term| term.parameter == Some(p)))
        };
        let mut parts = vec![format!("mu = {}", self.mu)];
        if uses(PlantParameter::A0) {
            parts.push(format!("a0 = {}", self.a0));
        }
        if uses(PlantParameter::B0) {
            parts.push(format!("b0 = {}", self.b0));
        }
        parts.push(format!("b = {}", self.b_value()));
        for (name, v) in &self.plant_params {
            parts.push(format!("{name} = {}", number(*v)));
        }
        if self.delay > 0.0 {
            parts.push(format!("delay = {}", self.delay));
        }
        parts.join(", ")
    }

    /// A named parameter must be one of the plant's (the others always are).
    pub(super) fn check_name(&self, p: Param) -> Result<()> {
        if let Param::Named(name) = p {
            let text = self.plant.as_deref().unwrap_or(crate::model::DEFAULT_PLANT);
            let template = crate::model::plant::PlantTemplate::parse(text)?;
            if template.index(name).is_none() {
                let known = match template.names() {
                    n if n.is_empty() => "this plant has no named parameters".to_string(),
                    n => format!("its named parameters are {}", n.join(", ")),
                };
                return Err(Error::Parse {
                    name: "parameter",
                    input: name.to_string(),
                    reason: format!(
                        "expected {PARAM_NAMES}: the plant {text} has no parameter {name:?}; {known}"
                    ),
                });
            }
        }
        Ok(())
    }

    /// Check one value of a parameter on its own (for axes, before any work starts).
    pub(super) fn check(&self, p: Param, v: f64) -> Result<()> {
        let mut b = self.clone();
        b.set(p, v);
        b.resolve()?;
        match p {
            Param::Delay => {
                b.plant()?;
            }
            // A named exponent changes the polynomial's structure: check that it fits q_max.
            Param::Named(_) => b.validate()?,
            _ => {}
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
/// The robust loop of `controller` at the point `point` (its gains, its plant and delay as the
/// nominal values) over the box `ranges`.
pub fn robust_loop_at(
    controller: Controller,
    point: &Base,
    ranges: &[Range],
) -> Result<RobustLoop> {
    let (order, params): (Order, _) = point.resolve()?;
    let text = point
        .plant
        .clone()
        .unwrap_or_else(|| DEFAULT_PLANT.to_string());
    Ok(RobustLoop {
        controller,
        order,
        params,
        plant: PlantTemplate::parse(&text)?,
        values: point.plant_params.clone(),
        delay: point.delay,
        ranges: ranges.to_vec(),
        q_max: point.q_max,
    })
}
