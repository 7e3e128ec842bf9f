//! `foadrc derive`: the characteristic polynomial in `w` with symbolic coefficients.

use super::args::{parse_controller, to_json, OutputFormat, TEXT_JSON};
use foadrc::math::order::DEFAULT_Q_MAX;
use foadrc::model::PAPER;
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
    /// Output format: text or json.
    #[arg(long, value_enum, default_value_t = OutputFormat::Text)]
    format: OutputFormat,
}

/// Run `derive`.
pub fn run(a: Args) -> Result<String> {
    let format = a.format.require(TEXT_JSON)?;
    let order = Order::parse_with_bound(&a.mu, a.q_max)?;
    let cp = CharPoly::derive(a.controller, order);
    if format == OutputFormat::Json {
        let terms: Vec<_> = cp
            .terms
            .iter()
            .rev()
            .map(|t| json!({"power": t.power, "coefficient": t.coefficient.to_string()}))
            .collect();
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
