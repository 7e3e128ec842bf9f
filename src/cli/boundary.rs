//! `foadrc boundary`: every change of verdict along one parameter.

use super::args::{parse_controller, to_json, OutputFormat, PointArgs, TEXT_JSON};
use foadrc::sweep::{self, Base, Param};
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
    let crossings = sweep::boundaries(a.controller, &base, param, a.from, a.to, a.samples)?;
    if format == OutputFormat::Json {
        let first = crossings.first();
        return to_json(&json!({
            "parameter": param.name(),
            "critical": first.map(|c| c.critical),
            "lower": first.map(|c| c.lower),
            "upper": first.map(|c| c.upper),
            "verdict_below": first.map(|c| c.verdict_below),
            "verdict_above": first.map(|c| c.verdict_above),
            "crossings": crossings,
        }));
    }
    if crossings.is_empty() {
        return Ok(format!(
            "no change of stability for {} in [{}, {}] ({} samples)\n",
            param.name(),
            a.from,
            a.to,
            a.samples
        ));
    }
    Ok(crossings
        .iter()
        .map(|c| {
            format!(
                "{} = {:.12e} (bracket [{:.12e}, {:.12e}]): {} below, {} above\n",
                c.parameter, c.critical, c.lower, c.upper, c.verdict_below, c.verdict_above
            )
        })
        .collect())
}
