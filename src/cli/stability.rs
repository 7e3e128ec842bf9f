//! `foadrc stability`: certified roots, Matignon verdict and margin, poles in `s`.

use super::args::{parse_controller, to_json, OutputFormat, PointArgs, TEXT_JSON};
use clap::ValueEnum;
use foadrc::analysis::delay::analyze_delayed;
use foadrc::analysis::stability::{self, StabilityReport};
use foadrc::format::number;
use foadrc::math::roots::Method;
use foadrc::model::Plant;
use foadrc::output::contract;
use foadrc::{CharPoly, Controller, Params, Result};
use serde_json::json;
use std::fmt::Write;

/// Root finder choice on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RootMethod {
    /// Companion-matrix eigenvalues with faer.
    Companion,
    /// Newton-polygon + Newton/Aberth on the sparse polynomial.
    Sparse,
}

/// Flags of `stability`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Controller: iadrc, fadrc or ifadrc.
    #[arg(long, value_parser = parse_controller, default_value = "ifadrc")]
    controller: Controller,
    #[command(flatten)]
    point: PointArgs,
    /// Root finder: companion (faer eigenvalues, the reference) or sparse (fast path).
    #[arg(long, value_enum, default_value_t = RootMethod::Companion)]
    method: RootMethod,
    /// Output format: text or json.
    #[arg(long, value_enum, default_value_t = OutputFormat::Text)]
    format: OutputFormat,
}

/// Run `stability`.
pub fn run(a: Args) -> Result<String> {
    let format = a.format.require(TEXT_JSON)?;
    let (order, params) = a.point.resolve()?;
    let method = match a.method {
        RootMethod::Companion => Method::Companion,
        RootMethod::Sparse => Method::Sparse,
    };
    let cp = a.point.charpoly(a.controller, order)?;
    if cp.has_delay() {
        return delayed(&a, &cp, &params, format);
    }
    let report = stability::analyze_with(&cp, &params, method)?;
    match format {
        OutputFormat::Json => {
            let mut extra = vec![("method", json!(report.method))];
            extra.extend(contract::plant_fields_with_q(&cp.plant, cp.q));
            let echo =
                contract::loop_params(a.controller, &order, a.point.q_max(), &params, &extra);
            let payload = serde_json::to_value(&report.analysis)
                .map_err(|e| foadrc::Error::Numerical(format!("JSON output: {e}")))?;
            to_json(&contract::document(
                echo,
                &["margin", "margin_s", "threshold", "abs_arg"],
                payload,
            ))
        }
        _ => Ok(text(&report, &cp.plant)),
    }
}

/// A loop with input delay: the argument-principle verdict and the critical delay.
fn delayed(a: &Args, cp: &CharPoly, params: &Params, format: OutputFormat) -> Result<String> {
    let report = analyze_delayed(cp, params)?;
    if format == OutputFormat::Json {
        let mut extra = vec![("method", json!(report.method))];
        extra.extend(contract::plant_fields_with_q(&cp.plant, cp.q));
        let echo = contract::loop_params(a.controller, &cp.order, a.point.q_max(), params, &extra);
        let mut payload = serde_json::to_value(&report)
            .map_err(|e| foadrc::Error::Numerical(format!("JSON output: {e}")))?;
        if let serde_json::Value::Object(m) = &mut payload {
            for echoed in [
                "controller",
                "mu",
                "p",
                "q",
                "mu_error",
                "plant",
                "delay",
                "params",
                "method",
            ] {
                m.shift_remove(echoed);
            }
        }
        return to_json(&contract::document(
            echo,
            &[
                "delay",
                "critical_delay",
                "critical_omega",
                "omega",
                "margin",
                "margin_s",
            ],
            payload,
        ));
    }
    let r = &report;
    let p = &r.params;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} designed for mu = {} (s^mu = w^{}, w = s^(1/{})), b = {}, K = {}, beta1 = {}, beta2 = {}",
        r.controller.name().to_uppercase(),
        r.mu, r.p, r.q, p.b, p.k, p.beta1, p.beta2
    );
    let _ = writeln!(
        out,
        "plant: {} (a0 = {}, b0 = {}) with input delay {} s",
        r.plant,
        p.a0,
        p.b0,
        number(r.delay)
    );
    let count = r
        .unstable_count_winding
        .map(|c| c.to_string())
        .unwrap_or_else(|| "undecided".into());
    let _ = writeln!(
        out,
        "verdict: {} ({count} roots with Re s > 0 on the principal sheet; method: {}, {} steps)",
        r.verdict.to_string().to_uppercase(),
        r.method,
        r.steps
    );
    let free_margin = r
        .delay_free
        .margin_s
        .map(|m| format!("{m:+.6e} rad in s"))
        .unwrap_or_else(|| "n/a".into());
    let _ = writeln!(
        out,
        "without the delay: {} (margin {free_margin}; companion roots)",
        r.delay_free.verdict
    );
    match (r.critical_delay, r.critical_omega) {
        (Some(tc), Some(wc)) => {
            let _ = writeln!(
                out,
                "critical delay: {} s (a root crosses the imaginary axis at omega = {} rad/s)",
                number(tc),
                number(wc)
            );
        }
        _ if r.delay_independent => {
            let _ = writeln!(out, "critical delay: none (|L(j omega)| < 1 at every frequency: stable for every delay)");
        }
        _ => {
            let _ = writeln!(out, "critical delay: n/a");
        }
    }
    if !r.crossings.is_empty() {
        let _ = writeln!(out, "\n{:>16} {:>16}", "omega (rad/s)", "delay (s)");
        for c in &r.crossings {
            let _ = writeln!(out, "{:>16} {:>16}", number(c.omega), number(c.delay));
        }
    }
    for n in &r.notes {
        let _ = writeln!(out, "note: {n}");
    }
    Ok(out)
}

fn text(r: &StabilityReport, plant: &Plant) -> String {
    let mut out = String::new();
    let p = &r.params;
    if !plant.is_paper() {
        let _ = writeln!(
            out,
            "plant: {plant}; the observer assumes mu below, s^mu = w^{}, w = s^(1/{}) (common denominator of mu and the plant's exponents)",
            r.p, r.q
        );
    }
    let _ = writeln!(
        out,
        "{} with mu = {} ~ {}/{} (|mu - p/q| = {:.2e}), a0 = {}, b0 = {}, b = {}, K = {}, beta1 = {}, beta2 = {}",
        r.controller.name().to_uppercase(),
        r.mu, r.p, r.q, r.mu_error, p.a0, p.b0, p.b, p.k, p.beta1, p.beta2
    );
    let poly: Vec<String> = r
        .polynomial
        .iter()
        .map(|t| format!("{:+.6e} w^{}", t.coefficient, t.power))
        .collect();
    let _ = writeln!(out, "P(w) = {}", poly.join(" "));
    let _ = writeln!(
        out,
        "degree {} (nominal {}), exponent gcd {}, roots at w = 0: {}",
        r.degree, r.nominal_degree, r.exponent_gcd, r.zero_roots
    );
    let margin = r
        .margin
        .map(|m| format!("{m:+.6e} rad"))
        .unwrap_or_else(|| "n/a".into());
    let certified = if r.certified {
        "roots certified"
    } else {
        "roots NOT certified"
    };
    let margin_s = r
        .margin_s
        .map(|m| format!("{m:+.6e} rad"))
        .unwrap_or_else(|| "n/a".into());
    let _ = writeln!(
        out,
        "verdict: {} (margin {margin} in w, {margin_s} in s = q x margin; sector |arg w| < pi/(2q) = {:.6} rad; {certified})",
        r.verdict.to_string().to_uppercase(),
        r.threshold,
    );
    let winding = r
        .unstable_count_winding
        .map(|c| c.to_string())
        .unwrap_or_else(|| "undecided".into());
    let _ = writeln!(
        out,
        "roots inside the sector: {} (eigenvalues), {} (argument principle)",
        r.unstable_count_eig, winding
    );
    for n in &r.notes {
        let _ = writeln!(out, "note: {n}");
    }
    let _ = writeln!(
        out,
        "\n{:>4} {:>22} {:>22} {:>12} {:>10} {:>9}",
        "#", "re w", "im w", "|arg w|", "bound", "sector"
    );
    for (i, root) in r.roots.iter().enumerate() {
        let side = if root.abs_arg > r.threshold {
            "outside"
        } else {
            "INSIDE"
        };
        let _ = writeln!(
            out,
            "{:>4} {:>22.15e} {:>22.15e} {:>12.8} {:>10.2e} {:>9}",
            i + 1,
            root.re,
            root.im,
            root.abs_arg,
            root.error_bound,
            side
        );
    }
    let _ = writeln!(
        out,
        "\npoles on the principal sheet (|arg w| < pi/q), s = w^q:"
    );
    if r.poles_s.is_empty() {
        let _ = writeln!(out, "  none");
    }
    for pole in &r.poles_s {
        let _ = writeln!(out, "  s = {:+.10e} {:+.10e} j", pole.re, pole.im);
    }
    out
}
