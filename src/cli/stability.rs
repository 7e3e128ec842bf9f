//! `foadrc stability`: certified roots, Matignon verdict and margin, poles in `s`.

use super::args::{parse_controller, to_json, OutputFormat, PointArgs, TEXT_JSON};
use super::simulate::MethodArg;
use clap::ValueEnum;
use foadrc::analysis::delay::analyze_delayed;
use foadrc::analysis::sampled::{Implementation, SampledLoop};
use foadrc::analysis::simulate::SimConfig;
use foadrc::analysis::stability::{self, StabilityReport};
use foadrc::format::{number, rate};
use foadrc::math::roots::Method;
use foadrc::model::Plant;
use foadrc::output::contract;
use foadrc::output::export::{method_name, Precision, DEFAULT_MEMORY};
use foadrc::{CharPoly, Controller, Params, Result};
use serde_json::json;
use std::fmt::Write;

/// `--method`: the root finder of the continuous verdict, or (with `--fs`) the controller's
/// approximation of `s^mu`, as in `export`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RootMethod {
    /// Companion-matrix eigenvalues with faer (continuous verdict).
    Companion,
    /// Newton-polygon + Newton/Aberth on the sparse polynomial (continuous verdict).
    Sparse,
    /// The route in s: certified argument-principle counts, no roots (continuous verdict; the
    /// default above degree 120 in w or beyond --q-max).
    Argument,
    /// Grünwald–Letnikov (with --fs).
    Gl,
    /// Oustaloup, order N, band (with --fs).
    Oustaloup,
    /// CFE of the Tustin operator, order n (with --fs).
    Cfe,
}

/// Flags of `stability`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Controller: iadrc, fadrc or ifadrc.
    #[arg(long, value_parser = parse_controller, default_value = "ifadrc")]
    controller: Controller,
    #[command(flatten)]
    point: PointArgs,
    /// Continuous verdict: the root finder, companion (faer eigenvalues, the reference, default
    /// up to degree 120 in w), sparse (fast path), or argument (the route in s: no roots, cost
    /// independent of q; the default beyond). With --fs: the controller's approximation of s^mu, gl (default),
    /// oustaloup or cfe, as in `export`.
    #[arg(long, value_enum)]
    method: Option<RootMethod>,
    /// The sampled loop at this rate (Hz): the exported controller against the held plant, by
    /// the discrete Nyquist criterion, with its margins.
    #[arg(long, allow_negative_numbers = true)]
    fs: Option<f64>,
    #[command(flatten)]
    sampled: SampledArgs,
    /// Output format: text or json.
    #[arg(long, value_enum, default_value_t = OutputFormat::Text)]
    format: OutputFormat,
}

/// The flags of the exported controller (with `--fs`), as in `export`.
#[derive(Debug, clap::Args)]
pub struct SampledArgs {
    /// With --fs: order, Oustaloup N (2N+1 sections) or CFE n.
    #[arg(long)]
    order: Option<usize>,
    /// With --fs: Oustaloup band lo:hi in rad/s.
    #[arg(long)]
    band: Option<String>,
    /// With --fs: Grünwald–Letnikov memory length in samples (default 800, as `export`).
    #[arg(long)]
    memory: Option<usize>,
    /// With --fs: precision of the controller's coefficients, f64 or f32.
    #[arg(long, value_enum)]
    precision: Option<super::export::PrecisionArg>,
    /// With --fs: analyse the controller `simulate` runs (double precision, full GL memory)
    /// instead of the exported one.
    #[arg(long)]
    as_simulated: bool,
}

impl SampledArgs {
    /// The first flag given that only means something with `--fs`.
    fn given(&self) -> Option<&'static str> {
        [
            (self.order.is_some(), "--order"),
            (self.band.is_some(), "--band"),
            (self.memory.is_some(), "--memory"),
            (self.precision.is_some(), "--precision"),
            (self.as_simulated, "--as-simulated"),
        ]
        .into_iter()
        .find_map(|(on, name)| on.then_some(name))
    }
}

/// Run `stability`.
pub fn run(a: Args) -> Result<String> {
    // For a user plant, the text says which values were defaulted and from what.
    let notes = a.point.notes_for(a.format)?;
    Ok(run_document(a)? + &notes)
}

fn run_document(a: Args) -> Result<String> {
    let format = a.format.require(TEXT_JSON)?;
    let (order, params) = a.point.resolve()?;
    if let Some(fs) = a.fs {
        return sampled(&a, fs, format);
    }
    if let Some(flag) = a.sampled.given() {
        return Err(foadrc::Error::Usage(format!(
            "{flag} describes the sampled controller: give --fs HZ with it"
        )));
    }
    let cp = a.point.charpoly(a.controller, order)?;
    let method = match a.method {
        None => foadrc::analysis::s_route::auto_method(&cp, Method::Companion),
        Some(RootMethod::Companion) => Method::Companion,
        Some(RootMethod::Sparse) => Method::Sparse,
        Some(RootMethod::Argument) => Method::ArgumentPrinciple,
        Some(m) => {
            return Err(foadrc::Error::Usage(format!(
                "--method {} is a discretisation of s^mu: give --fs HZ with it (the continuous verdict takes companion, sparse or argument)",
                format!("{m:?}").to_lowercase()
            )))
        }
    };
    if cp.has_delay() {
        return delayed(&a, &cp, &params, format);
    }
    let report = stability::analyze_with(&cp, &params, method)?;
    match format {
        OutputFormat::Json => {
            let mut extra = vec![("method", json!(report.method))];
            extra.extend(contract::plant_fields_with_q(&cp.plant, cp.q));
            let echo = a.point.echo(a.controller, &order, &params, &extra)?;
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

/// `--fs`: the sampled loop's certified verdict and margins.
fn sampled(a: &Args, fs: f64, format: OutputFormat) -> Result<String> {
    let (order, params) = a.point.resolve()?;
    let method = match a.method.unwrap_or(RootMethod::Gl) {
        RootMethod::Gl => MethodArg::Gl,
        RootMethod::Oustaloup => MethodArg::Oustaloup,
        RootMethod::Cfe => MethodArg::Cfe,
        m => {
            return Err(foadrc::Error::Usage(format!(
                "--method {} is a root finder: with --fs the method is the controller's approximation of s^mu (gl, oustaloup or cfe)",
                format!("{m:?}").to_lowercase()
            )))
        }
    };
    let s = &a.sampled;
    let cfg = SimConfig {
        mu: order.mu,
        params,
        fs,
        t_end: 1.0,
        method: method.resolve(
            s.order.unwrap_or(5),
            s.band.as_deref().unwrap_or("1e-2:1e5"),
        )?,
        plant: a.point.plant()?,
        ..SimConfig::paper(a.controller)
    };
    super::export::check_memory(s.memory, a.controller, cfg.method)?;
    let precision = match s.precision {
        Some(super::export::PrecisionArg::F32) => Precision::F32,
        _ => Precision::F64,
    };
    let imp = if s.as_simulated {
        if s.memory.is_some() || s.precision.is_some() {
            return Err(foadrc::Error::Usage(
                "--as-simulated analyses simulate's controller (full memory, f64): drop --memory and --precision".into(),
            ));
        }
        Implementation::Simulated
    } else {
        Implementation::Exported {
            memory: s.memory,
            precision,
        }
    };
    let v = SampledLoop::new(&cfg, imp)?.verdict();
    if format == OutputFormat::Json {
        let mut extra = vec![
            ("fs", json!(fs)),
            ("method", json!(cfg.method)),
            ("implementation", json!(imp)),
        ];
        extra.extend(contract::plant_fields(&cfg.plant));
        let echo = a.point.echo(a.controller, &order, &params, &extra)?;
        let mut payload = serde_json::to_value(&v)
            .map_err(|e| foadrc::Error::Numerical(format!("JSON output: {e}")))?;
        if let serde_json::Value::Object(m) = &mut payload {
            for echoed in ["fs", "implementation"] {
                m.shift_remove(echoed);
            }
        }
        let units = [
            "fs",
            "omega",
            "phase_margin_deg",
            "gain_margin_db",
            "delay_margin",
            "delay_margin_samples",
            "omega_ms",
        ];
        return to_json(&contract::document(echo, &units, payload));
    }
    Ok(sampled_text(a, fs, &cfg, imp, &v))
}

/// The text of a sampled verdict.
fn sampled_text(
    a: &Args,
    fs: f64,
    cfg: &SimConfig,
    imp: Implementation,
    v: &foadrc::analysis::sampled::SampledVerdict,
) -> String {
    let params = cfg.params;
    let mut out = String::new();
    let what = match imp {
        Implementation::Simulated => "as simulated (f64, full GL memory)".to_string(),
        Implementation::Exported { memory, precision } => {
            let memory = if cfg.method == foadrc::math::fractional::FracMethod::Gl
                && a.controller != Controller::Iadrc
            {
                let l = memory.unwrap_or(DEFAULT_MEMORY);
                format!(", GL memory {l} samples = {} s", number(l as f64 / fs))
            } else {
                String::new()
            };
            format!("as exported ({precision:?}{memory})")
        }
    };
    let _ = writeln!(
        out,
        "{} at {} Hz, {}, {what}; plant {}{}, K = {}, beta1 = {}, beta2 = {}",
        a.controller.name().to_uppercase(),
        foadrc::format::rate(fs),
        method_name(cfg.method),
        cfg.plant,
        in_parentheses(&super::args::plant_quantities(
            &cfg.plant.to_string(),
            &params
        )),
        params.k,
        params.beta1,
        params.beta2
    );
    let count = v
        .unstable_count
        .map(|c| c.to_string())
        .unwrap_or_else(|| "undecided".into());
    let _ = writeln!(
        out,
        "sampled verdict: {} ({count} closed-loop poles in |z| >= 1; winding {}, plant poles outside {}, controller filter poles outside {}; {})",
        v.verdict.to_string().to_uppercase(),
        v.winding,
        v.plant_unstable_poles,
        v.controller_unstable_poles,
        if v.certified { "certified" } else { "NOT certified" }
    );
    let _ = writeln!(
        out,
        "certificate: min |f| / bound = {:.3e} over {} samples; held plant's response within {:.1e} relative",
        v.certificate_ratio, v.evaluations, v.plant_relative_bound
    );
    let fixed = |x: Option<f64>, digits: usize, unit: &str| {
        x.map(|x| format!("{x:.digits$} {unit}"))
            .unwrap_or_else(|| "none".into())
    };
    let stable = v.verdict == stability::Verdict::Stable;
    let delay_margin = |dm: Option<f64>, samples: Option<f64>| match (dm, samples) {
        (Some(d), Some(n)) => format!("{} ({n:.3} samples)", foadrc::format::duration(d)),
        _ if !stable => format!("none (the loop is {})", v.verdict),
        _ => "none".to_string(),
    };
    let _ = writeln!(
        out,
        "margins: PM {}, GM {}, delay margin {}, Ms {}{}{}",
        fixed(v.phase_margin_deg, 2, "deg"),
        fixed(v.gain_margin_db, 2, "dB"),
        delay_margin(v.delay_margin, v.delay_margin_samples),
        if v.ms.is_nan() {
            "unknown".to_string()
        } else {
            foadrc::format::significant(v.ms, 5)
        },
        if v.omega_ms.is_nan() {
            String::new()
        } else {
            format!(" at {} rad/s", foadrc::format::significant(v.omega_ms, 5))
        },
        if stable {
            String::new()
        } else {
            format!(" (not a robustness figure: the loop is {})", v.verdict)
        }
    );
    for g in &v.gain_crossovers {
        let _ = writeln!(
            out,
            "  |L| = 1 at {} rad/s: PM {:.2} deg{}",
            foadrc::format::significant(g.omega, 5),
            g.phase_margin_deg,
            match (g.delay_margin, g.delay_margin_samples) {
                (Some(d), Some(n)) => format!(
                    ", delay margin {} ({n:.3} samples)",
                    foadrc::format::duration(d)
                ),
                _ => String::new(),
            }
        );
    }
    for p in &v.phase_crossovers {
        let _ = writeln!(
            out,
            "  L < 0 at {} rad/s: GM {:.2} dB",
            foadrc::format::significant(p.omega, 5),
            p.gain_margin_db
        );
    }
    for n in &v.notes {
        let _ = writeln!(out, "note: {n}");
    }
    out
}

/// A loop with input delay: the argument-principle verdict and the critical delay.
fn delayed(a: &Args, cp: &CharPoly, params: &Params, format: OutputFormat) -> Result<String> {
    let report = analyze_delayed(cp, params)?;
    if format == OutputFormat::Json {
        let mut extra = vec![("method", json!(report.method))];
        extra.extend(contract::plant_fields_with_q(&cp.plant, cp.q));
        let echo = a.point.echo(a.controller, &cp.order, params, &extra)?;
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
            // The extra delay tolerated, beside the total at which the loop is lost.
            let margin = report
                .critical_delay
                .filter(|_| report.verdict == stability::Verdict::Stable)
                .map(|tc| tc - report.delay);
            m.insert("delay_margin".into(), json!(margin));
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
        r.mu,
        r.p,
        r.q,
        rate(p.b),
        rate(p.k),
        rate(p.beta1),
        rate(p.beta2)
    );
    let _ = writeln!(
        out,
        "plant: {}{} with input delay {} s",
        r.plant,
        in_parentheses(&super::args::plant_quantities(&r.plant.to_string(), p)),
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
        "without the delay: {} (margin {free_margin}; {})",
        r.delay_free.verdict,
        if r.delay_free.method == Method::ArgumentPrinciple {
            "route in s"
        } else {
            "companion roots"
        }
    );
    match (r.critical_delay, r.critical_omega) {
        (Some(tc), Some(wc)) => {
            let margin = if r.verdict == stability::Verdict::Stable {
                format!(
                    "; delay margin {} beyond the plant's {}",
                    foadrc::format::duration(tc - r.delay),
                    foadrc::format::duration(r.delay)
                )
            } else {
                String::new()
            };
            let _ = writeln!(
                out,
                "critical delay: {} s (a root crosses the imaginary axis at omega = {} rad/s){margin}",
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
        "{} with mu = {} ~ {}/{} (|mu - p/q| = {:.2e}), {}b = {}, K = {}, beta1 = {}, beta2 = {}",
        r.controller.name().to_uppercase(),
        r.mu,
        r.p,
        r.q,
        r.mu_error,
        match super::args::plant_quantities(&plant.to_string(), p) {
            q if q.is_empty() => q,
            q => format!("{q}, "),
        },
        rate(p.b),
        rate(p.k),
        rate(p.beta1),
        rate(p.beta2)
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

/// `" (text)"`, or nothing for an empty text.
fn in_parentheses(text: &str) -> String {
    if text.is_empty() {
        String::new()
    } else {
        format!(" ({text})")
    }
}
