//! `foadrc boundary`: every change of verdict along one parameter.

use super::args::{parse_controller, to_json, OutputFormat, PointArgs, TEXT_JSON};
use foadrc::format::number;
use foadrc::output::contract;
use foadrc::output::plot::round_significant;
use foadrc::sweep::{self, Base, Boundary, Param};
use foadrc::{Controller, Result};
use serde_json::json;

/// Flags of `boundary`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Controller: iadrc, fadrc or ifadrc.
    #[arg(long, value_parser = parse_controller, default_value = "ifadrc")]
    controller: Controller,
    /// The parameter to vary: mu a0 b0 b K omega_o.
    #[arg(long)]
    vary: String,
    /// Lower end of the search interval.
    #[arg(long, allow_negative_numbers = true)]
    from: f64,
    /// Upper end of the search interval.
    #[arg(long, allow_negative_numbers = true)]
    to: f64,
    /// Initial samples of the interval (crossings closer than a sample step can be missed).
    #[arg(long, default_value_t = 400)]
    samples: usize,
    #[command(flatten)]
    point: PointArgs,
    /// Output format: text or json.
    #[arg(long, value_enum, default_value_t = OutputFormat::Text)]
    format: OutputFormat,
}

/// Run `boundary`.
pub fn run(a: Args) -> Result<String> {
    let format = a.format.require(TEXT_JSON)?;
    let param: Param = a.vary.parse()?;
    let base = a.point.apply(Base::default())?;
    let b = sweep::boundary(a.controller, &base, param, a.from, a.to, a.samples)?;
    if format == OutputFormat::Json {
        let first = b.crossings.first();
        let echo = contract::base_params(
            a.controller,
            &base,
            &[
                ("vary", json!(param.name())),
                ("from", json!(a.from)),
                ("to", json!(a.to)),
                ("samples", json!(a.samples)),
            ],
        )?;
        let payload = json!({
            "parameter": param.name(),
            "verdict_at_from": b.verdict_at_from,
            "verdict_at_to": b.verdict_at_to,
            "critical": first.map(|c| c.critical),
            "lower": first.map(|c| c.lower),
            "upper": first.map(|c| c.upper),
            "verdict_below": first.map(|c| c.verdict_below),
            "verdict_above": first.map(|c| c.verdict_above),
            "crossings": b.crossings,
        });
        return to_json(&contract::document(echo, &["omega_o"], payload));
    }
    Ok(text(&b))
}

fn text(b: &Boundary) -> String {
    let ends = format!(
        "{} at {} = {}, {} at {} = {}",
        b.verdict_at_from, b.parameter, b.from, b.verdict_at_to, b.parameter, b.to
    );
    if b.crossings.is_empty() {
        return format!(
            "no change of stability for {} in [{}, {}] ({} samples): {ends}\n",
            b.parameter, b.from, b.to, b.samples
        );
    }
    let mut out = String::new();
    for c in &b.crossings {
        // As many digits as the bracket resolves, one more for its ends.
        let d = c.digits() as i32;
        let at = |x: f64, extra: i32| number(round_significant(x, d + extra));
        let orders = match (&c.lower_order, &c.upper_order) {
            (Some(lo), Some(hi)) => format!(" (orders {lo} and {hi}; q_max bounds the resolution)"),
            _ => String::new(),
        };
        out.push_str(&format!(
            "{} = {} in [{}, {}]{orders}: {} below, {} above\n",
            c.parameter,
            at(c.critical, 0),
            at(c.lower, 1),
            at(c.upper, 1),
            c.verdict_below,
            c.verdict_above
        ));
    }
    out.push_str(&format!("ends: {ends}\n"));
    out
}
