//! `foadrc derive`: the characteristic polynomial in `w` with symbolic coefficients.

use super::args::{parse_controller, to_json, OutputFormat, TEXT_JSON};
use foadrc::math::order::DEFAULT_Q_MAX;
use foadrc::model::{Plant, SymTerm, PAPER};
use foadrc::output::contract;
use foadrc::{CharPoly, Controller, Order, Result};
use serde_json::json;

/// Flags of `derive`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Controller: iadrc, fadrc or ifadrc.
    #[arg(long, value_parser = parse_controller)]
    controller: Controller,
    /// Fractional order of the plant, decimal (0.8) or fraction (4/5).
    #[arg(long, default_value = PAPER.mu)]
    mu: String,
    /// Bound on the denominator q of the rational approximation of mu.
    #[arg(long, default_value_t = DEFAULT_Q_MAX)]
    q_max: u32,
    /// The true plant N/D (see `stability --help`) [default: "b0/(s^mu + a0)"].
    #[arg(long)]
    plant: Option<String>,
    /// Input delay of the plant in seconds: the characteristic function becomes
    /// P0(w) + e^(-tau s) P1(w), printed as its two parts.
    #[arg(long, allow_negative_numbers = true)]
    delay: Option<f64>,
    /// A named parameter of --plant, NAME=VALUE (repeat).
    #[arg(long = "set", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    set: Vec<String>,
    /// Output format: text or json.
    #[arg(long, value_enum, default_value_t = OutputFormat::Text)]
    format: OutputFormat,
}

/// Run `derive`.
pub fn run(a: Args) -> Result<String> {
    let format = a.format.require(TEXT_JSON)?;
    let order = Order::parse_with_bound(&a.mu, a.q_max)?;
    let values = foadrc::model::plant::parse_values(&a.set)?;
    let plant =
        Plant::from_flags(a.plant.as_deref(), &values)?.with_delay(a.delay.unwrap_or(0.0))?;
    let cp = CharPoly::with_plant(a.controller, order, &plant, a.q_max)?;
    if !plant.is_paper() {
        return user_plant(&a, &cp, format);
    }
    if format == OutputFormat::Json {
        let terms = terms_json(&cp.terms);
        let mut params = contract::order_fields(&order, a.q_max);
        params.insert("controller".into(), json!(a.controller));
        return to_json(&contract::document(
            serde_json::Value::Object(params),
            &[],
            json!({"characteristic_in_s": cp.in_s.to_string(), "terms": terms}),
        ));
    }
    Ok(format!(
        "{} closed-loop characteristic polynomial\n\
         mu = {} ~ {}/{} (|mu - p/q| = {:.3e}), w = s^(1/{}), s = w^{}, s^mu = w^{}\n\
         in s and r = s^mu: {}\n\n{}",
        a.controller.name().to_uppercase(),
        order.mu,
        order.p,
        order.q,
        order.error,
        order.q,
        order.q,
        order.p,
        cp.in_s,
        cp.to_text()
    ))
}

/// A user plant (or a delay): the plant row is `[D, -N, ...]`, expanded into powers of `w`.
fn user_plant(a: &Args, cp: &CharPoly, format: OutputFormat) -> Result<String> {
    let order = cp.order;
    let terms = terms_json(&cp.terms);
    if format == OutputFormat::Json {
        let mut params = contract::order_fields(&order, a.q_max);
        params.insert("controller".into(), json!(a.controller));
        for (k, v) in contract::plant_fields(&cp.plant) {
            params.insert(k.into(), v);
        }
        params.insert("w_denominator".into(), json!(cp.q));
        return to_json(&contract::document(
            serde_json::Value::Object(params),
            &["delay"],
            json!({"characteristic_in_s": cp.in_s.to_string(), "terms": terms, "delayed_terms": delayed_terms(cp)}),
        ));
    }
    let mut out = format!(
        "{} closed-loop characteristic function on the plant {}\n\
         observer order mu = {} ~ {}/{}; w = s^(1/{}) (least common denominator of mu and the plant's exponents), s = w^{}, s^mu = w^{}\n\
         det M with the plant row [D, -N, ...]: {}\n\n{}",
        a.controller.name().to_uppercase(),
        cp.plant,
        order.mu,
        order.p,
        order.q,
        cp.q,
        cp.q,
        cp.mu_power,
        cp.in_s,
        cp.to_text()
    );
    if cp.has_delay() {
        out.push_str(&format!(
            "\nwith the delay: P0(w) + exp(-{} s) P1(w), P1 = the terms of N:\n",
            foadrc::format::number(cp.plant.delay)
        ));
        for t in delayed_terms(cp) {
            out.push_str(&format!(
                "  ({}) * w^{}\n",
                t["coefficient"].as_str().unwrap_or(""),
                t["power"]
            ));
        }
    }
    Ok(out)
}

/// The terms of `P1` (those carrying `N`, hence the delay), highest power first.
fn delayed_terms(cp: &CharPoly) -> Vec<serde_json::Value> {
    terms_json(cp.delayed_terms())
}

/// `{power, coefficient}` objects, highest power first.
fn terms_json(terms: &[SymTerm]) -> Vec<serde_json::Value> {
    terms
        .iter()
        .rev()
        .map(|t| json!({"power": t.power, "coefficient": t.coefficient.to_string()}))
        .collect()
}
