//! `foadrc boundary`: every change of verdict along one parameter, or, with `--on ms=1.6`, every
//! place where a robustness figure crosses its limit.

use super::args::{parse_controller, to_json, OutputFormat, PointArgs, TEXT_JSON};
use foadrc::format::number;
use foadrc::output::contract;
use foadrc::output::plot::round_significant;
use foadrc::sweep::{self, Base, Boundary, Figure, FigureBoundary, Param};
use foadrc::{Controller, Result};
use serde_json::json;

/// Flags of `boundary`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Controller: iadrc, fadrc or ifadrc.
    #[arg(long, value_parser = parse_controller, default_value = "ifadrc")]
    controller: Controller,
    /// The parameter to vary: mu a0 b0 b K omega_o delay, or a named coefficient of --plant.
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
    /// A figure's limit instead of the stability boundary: FIGURE=LIMIT with FIGURE one of ms mt
    /// phase_margin_deg gain_margin_db delay_margin noise_gain bandwidth (e.g. ms=1.6).
    #[arg(long)]
    on: Option<String>,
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
    if let Some(on) = &a.on {
        let limit = Figure::parse_limit(on)?;
        let b =
            sweep::figure_boundary(a.controller, &base, param, (a.from, a.to), a.samples, limit)?;
        if format == OutputFormat::Json {
            let echo = echo(&a, &base, param, Some(on))?;
            let payload = serde_json::to_value(&b)
                .map_err(|e| foadrc::Error::Numerical(format!("JSON output: {e}")))?;
            return to_json(&contract::document(
                echo,
                &["omega_o", "delay_margin", "phase_margin_deg", "bandwidth"],
                payload,
            ));
        }
        return Ok(figure_text(&b));
    }
    let b = sweep::boundary(a.controller, &base, param, a.from, a.to, a.samples)?;
    if format == OutputFormat::Json {
        let first = b.crossings.first();
        let echo = echo(&a, &base, param, None)?;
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

/// The `params` echo: the loop, the search and, with `--on`, the limit.
fn echo(a: &Args, base: &Base, param: Param, on: Option<&String>) -> Result<serde_json::Value> {
    let mut extra = vec![
        ("vary", json!(param.name())),
        ("from", json!(a.from)),
        ("to", json!(a.to)),
        ("samples", json!(a.samples)),
    ];
    if let Some(on) = on {
        extra.push(("on", json!(on)));
    }
    contract::base_params(a.controller, base, &extra)
}

fn figure_text(b: &FigureBoundary) -> String {
    let meets = |m: bool| if m { "meets" } else { "fails" };
    let value = |v: Option<f64>| v.map_or("inf".to_string(), |v| format!("{v:.6}"));
    let rule = format!("{} {} {}", b.figure.name(), b.sense, b.limit);
    let ends = format!(
        "{} at {} = {}, {} at {} = {}",
        meets(b.meets_at_from),
        b.parameter,
        b.from,
        meets(b.meets_at_to),
        b.parameter,
        b.to
    );
    if b.crossings.is_empty() {
        return format!(
            "meeting {rule} (stable and within the limit) does not change for {} in [{}, {}] ({} samples): {ends}\n",
            b.parameter, b.from, b.to, b.samples
        );
    }
    let mut out = String::new();
    for c in &b.crossings {
        let d = (((c.critical.abs() / (c.upper - c.lower).abs().max(f64::MIN_POSITIVE))
            .log10()
            .floor() as i32)
            + 1)
        .clamp(3, 15);
        let at = |x: f64, extra: i32| number(round_significant(x, d + extra));
        out.push_str(&format!(
            "{} = {} in [{}, {}]: {} {rule} below ({} = {}), {} above ({})\n",
            b.parameter,
            at(c.critical, 0),
            at(c.lower, 1),
            at(c.upper, 1),
            meets(c.meets_below),
            b.figure.name(),
            value(c.value_below),
            meets(c.meets_above),
            value(c.value_above),
        ));
    }
    out.push_str(&format!("ends ({rule} and stable): {ends}\n"));
    out
}
