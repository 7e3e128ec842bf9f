//! The output contract of every JSON output (`docs/output.md`): a `params` object echoing every
//! input that produced it, a `units` object for the quantities it holds, then the payload. The
//! same quantity has the same name in every command and format.

pub use crate::format::{units, UNITS};
use crate::math::order::Order;
use crate::model::{Controller, Params, Plant};
use crate::sweep::Base;
use serde_json::{json, Map, Value};

/// `omega_o` when the gains are the bandwidth parametrisation `beta1 = 2 omega_o`,
/// `beta2 = omega_o^2` (`None` when they were set apart).
pub fn omega_o_of(params: &Params) -> Option<f64> {
    let w = params.beta1 / 2.0;
    (w * w == params.beta2).then_some(w)
}

/// The `params` echo of one loop: controller, the order as given and as analysed, every
/// parameter; `extra` adds the command's own inputs (method, fs, grid ...).
pub fn loop_params(
    controller: Controller,
    order: &Order,
    q_max: u32,
    params: &Params,
    extra: &[(&str, Value)],
) -> Value {
    let mut m = Map::new();
    m.insert("controller".into(), json!(controller));
    m.extend(order_fields(order, q_max));
    for (k, v) in [
        ("a0", params.a0),
        ("b0", params.b0),
        ("b", params.b),
        ("K", params.k),
    ] {
        m.insert(k.into(), json!(v));
    }
    m.insert("omega_o".into(), json!(omega_o_of(params)));
    m.insert("beta1".into(), json!(params.beta1));
    m.insert("beta2".into(), json!(params.beta2));
    for (k, v) in extra {
        m.insert(k.to_string(), v.clone());
    }
    Value::Object(m)
}

/// The plant inputs to echo: `plant` and `delay` when the plant is not the paper's (so every
/// output of the paper's loop stays as it was).
pub fn plant_fields(plant: &Plant) -> Vec<(&'static str, Value)> {
    if plant.is_paper() {
        return vec![];
    }
    let mut out = vec![("plant", json!(plant.text)), ("delay", json!(plant.delay))];
    if !plant.params.is_empty() {
        out.push(("plant_params", json!(plant.params)));
    }
    out
}

/// [`plant_fields`] plus `w_denominator`, the `q` of `w = s^(1/q)` the analysis used (the least
/// common denominator of `mu` and the plant's exponents; `params.q` stays `mu`'s own).
pub fn plant_fields_with_q(plant: &Plant, q: u32) -> Vec<(&'static str, Value)> {
    let mut out = plant_fields(plant);
    if !out.is_empty() {
        out.push(("w_denominator", json!(q)));
    }
    out
}

/// Drop `a0` and `b0` from an echo whose plant does not contain them (a user plant with its
/// own named parameters: its `a0 = 10`, `b0 = 1` would be the paper's values, unused).
pub fn drop_unused_plant_values(echo: &mut Value, plant: &Plant) {
    use crate::model::plant::PlantParameter;
    if let Value::Object(m) = echo {
        for (key, p) in [("a0", PlantParameter::A0), ("b0", PlantParameter::B0)] {
            if !plant.is_paper() && !plant.uses(p) {
                m.remove(key);
            }
        }
    }
}

/// The `params` echo of a sweep's base point (sweeps, boundaries, tuning).
pub fn base_params(
    controller: Controller,
    base: &Base,
    extra: &[(&str, Value)],
) -> crate::error::Result<Value> {
    let (order, params) = base.resolve()?;
    let mut extra = extra.to_vec();
    let plant = base.plant()?;
    extra.extend(plant_fields(&plant));
    let mut echo = loop_params(controller, &order, base.q_max, &params, &extra);
    drop_unused_plant_values(&mut echo, &plant);
    Ok(echo)
}

/// `mu` as given, `p`, `q`, `|mu - p/q|` and the bound `q_max`.
pub fn order_fields(order: &Order, q_max: u32) -> Map<String, Value> {
    let mut m = Map::new();
    m.insert("mu".into(), json!(order.mu));
    m.insert("p".into(), json!(order.p));
    m.insert("q".into(), json!(order.q));
    m.insert("mu_error".into(), json!(order.error));
    m.insert("q_max".into(), json!(q_max));
    m
}

/// `{"params": .., "units": .., <payload fields>}`; a payload that is not an object goes under
/// `"result"`.
pub fn document(params: Value, unit_names: &[&str], payload: Value) -> Value {
    let mut m = Map::new();
    m.insert("params".into(), params);
    m.insert("units".into(), units(unit_names));
    match payload {
        Value::Object(fields) => m.extend(fields),
        other => {
            m.insert("result".into(), other);
        }
    }
    Value::Object(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_echo_holds_every_input() {
        let order = Order::parse("0.8").unwrap();
        let v = loop_params(
            Controller::Ifadrc,
            &order,
            100,
            &Params::paper(),
            &[("fs", json!(8000.0))],
        );
        for key in [
            "controller",
            "mu",
            "p",
            "q",
            "mu_error",
            "q_max",
            "a0",
            "b0",
            "b",
            "K",
            "omega_o",
            "beta1",
            "beta2",
            "fs",
        ] {
            assert!(v.get(key).is_some(), "{key}");
        }
        assert_eq!(v["omega_o"], json!(400.0));
        let mut p = Params::paper();
        p.beta1 = 5.0;
        assert!(omega_o_of(&p).is_none());
        let d = document(v, &["margin", "nope"], json!({"margin": 0.3}));
        assert_eq!(d["units"], json!({"margin": "rad"}));
        assert_eq!(d["margin"], json!(0.3));
    }
}
