//! `foadrc tune`: the `(K, omega_o)` with the largest worst-case margin over an uncertainty box.

use super::args::{parse_controller, range_arg, to_json, OutputFormat, PointArgs, TEXT_JSON};
use foadrc::output::contract;
use foadrc::sweep::{self, Base, TuneResult, UncertaintyBox};
use foadrc::{Controller, Result};
use serde_json::json;

/// Flags of `tune`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Controller: iadrc, fadrc or ifadrc.
    #[arg(long, value_parser = parse_controller, default_value = "ifadrc")]
    controller: Controller,
    /// An uncertain parameter: NAME=LO:HI (NAME: mu a0 b0 b), e.g. b0=0.5:2 (repeatable).
    #[arg(long = "uncertain", allow_hyphen_values = true)]
    uncertain: Vec<String>,
    /// Points per uncertain range (corners always included).
    #[arg(long, default_value_t = 3)]
    box_points: usize,
    /// Search range of K, LO:HI.
    #[arg(long, default_value = "1:1000")]
    k_range: String,
    /// Search range of omega_o, LO:HI.
    #[arg(long, default_value = "1:10000")]
    omega_o_range: String,
    /// Grid points per design axis (log spaced) before the local refinement.
    #[arg(long, default_value_t = 24)]
    grid: usize,
    /// omega_o at which to report the stable K range (default: the best omega_o).
    #[arg(long = "at-omega-o")]
    at_omega_o: Option<f64>,
    #[command(flatten)]
    point: PointArgs,
    /// Output format: text or json.
    #[arg(long, value_enum, default_value_t = OutputFormat::Text)]
    format: OutputFormat,
}

/// Run `tune`.
pub fn run(a: Args) -> Result<String> {
    let format = a.format.require(TEXT_JSON)?;
    let base = a.point.apply(Base::default())?;
    let uncertainty = UncertaintyBox::parse(&a.uncertain, a.box_points)?;
    let t = sweep::tune(
        a.controller,
        &base,
        &uncertainty,
        range_arg("k_range", &a.k_range)?,
        range_arg("omega_o_range", &a.omega_o_range)?,
        a.grid,
        a.at_omega_o,
    )?;
    match format {
        OutputFormat::Json => {
            let echo = contract::base_params(
                a.controller,
                &base,
                &[
                    ("uncertain", json!(uncertainty.ranges)),
                    ("box_points", json!(a.box_points)),
                    ("k_range", json!(a.k_range)),
                    ("omega_o_range", json!(a.omega_o_range)),
                    ("grid", json!(a.grid)),
                    ("at_omega_o", json!(a.at_omega_o)),
                ],
            )?;
            let payload = serde_json::to_value(&t)
                .map_err(|e| foadrc::Error::Numerical(format!("JSON output: {e}")))?;
            to_json(&contract::document(
                echo,
                &["omega_o", "margin", "margin_s"],
                payload,
            ))
        }
        _ => Ok(text(&t)),
    }
}

fn text(t: &TuneResult) -> String {
    let w = &t.best.worst_point;
    let mut s = format!(
        "{}: best K = {:.6}, omega_o = {:.6} rad/s, worst-case margin {:+.6e} rad in s (q x margin; {:+.6e} rad in w) ({} at mu = {}, a0 = {}, b0 = {}, b = {})\n",
        t.controller.name().to_uppercase(),
        t.best.k,
        t.best.omega_o,
        t.best.worst_margin_s,
        t.best.worst_margin,
        t.best.worst_verdict,
        w.mu,
        w.a0,
        w.b0,
        w.b.unwrap_or(w.b0)
    );
    s.push_str(&format!(
        "stable K over the whole box at omega_o = {}:",
        t.omega_o_for_k_range
    ));
    if t.stable_k_ranges.is_empty() {
        s.push_str(" none in the search range");
    }
    for (lo, hi) in &t.stable_k_ranges {
        s.push_str(&format!(" [{lo:.6}, {hi:.6}]"));
    }
    s.push_str(&format!("\n({} verdicts)\n", t.evaluations));
    s
}
