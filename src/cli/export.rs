//! `foadrc export`: the discrete controller as C99 and coefficients for a target.

use super::args::{parse_controller, to_json, ActuatorArgs, OutputFormat, PointArgs, TEXT_JSON};
use super::simulate::MethodArg;
use clap::ValueEnum;
use foadrc::analysis::sampled::{Implementation, SampledLoop};
use foadrc::analysis::simulate::{Disturbance, SimConfig};
use foadrc::math::fractional::FracMethod;
use foadrc::output::contract;
use foadrc::output::export::{method_name, quantisation, Coefficients, Precision};
use foadrc::{Controller, Result};
use serde_json::json;
use std::path::PathBuf;

/// Arithmetic on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PrecisionArg {
    /// double.
    F64,
    /// float (coefficients rounded to single precision).
    F32,
}

/// Flags of `export`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Controller: iadrc, fadrc or ifadrc.
    #[arg(long, value_parser = parse_controller, default_value = "ifadrc")]
    controller: Controller,
    #[command(flatten)]
    point: PointArgs,
    /// Sampling rate (Hz).
    #[arg(long, default_value_t = 8000.0, allow_negative_numbers = true)]
    fs: f64,
    /// Approximation of s^mu in the controller.
    #[arg(long, value_enum, default_value_t = MethodArg::Gl)]
    method: MethodArg,
    /// Order: Oustaloup N (2N+1 sections) or CFE n.
    #[arg(long, default_value_t = 5)]
    order: usize,
    /// Oustaloup band lo:hi in rad/s.
    #[arg(long, default_value = "1e-2:1e5")]
    band: String,
    /// Grünwald–Letnikov memory length in samples (short-memory principle).
    #[arg(long)]
    memory: Option<usize>,
    /// Arithmetic of the exported code.
    #[arg(long, value_enum, default_value_t = PrecisionArg::F64)]
    precision: PrecisionArg,
    /// Horizon (s) of the step response re-run with the exported controller in the loop
    /// [default: the paper's 0.1 for its plant; for --plant, derived from the loop as simulate
    /// derives it].
    #[arg(long, allow_negative_numbers = true)]
    t_end: Option<f64>,
    /// Directory for controller.h, controller.c, controller.rs and coefficients.json.
    #[arg(long)]
    out: PathBuf,
    /// The actuator's limits, clamped in the exported step as the simulator clamps (the
    /// observer is fed the applied u).
    #[command(flatten)]
    actuator: ActuatorArgs,
    /// Output format: text or json.
    #[arg(long, value_enum, default_value_t = OutputFormat::Text)]
    format: OutputFormat,
}

/// `--memory` means the Grünwald–Letnikov memory: refused where there is none (the IADRC, the
/// filter methods), rather than ignored.
pub fn check_memory(
    memory: Option<usize>,
    controller: Controller,
    method: FracMethod,
) -> Result<()> {
    match memory {
        Some(l) if controller == Controller::Iadrc || method != FracMethod::Gl => {
            Err(foadrc::Error::Usage(format!(
                "--memory {l}: the {} with {} keeps no Grünwald–Letnikov memory (--memory applies to FADRC and IFADRC with --method gl)",
                controller.name().to_uppercase(),
                method_name(method)
            )))
        }
        _ => Ok(()),
    }
}

/// Run `export`.
pub fn run(a: Args) -> Result<String> {
    let format = a.format.require(TEXT_JSON)?;
    let (order, params) = a.point.resolve()?;
    let cfg = SimConfig {
        controller: a.controller,
        mu: order.mu,
        params,
        fs: a.fs,
        t_end: a.t_end.unwrap_or(0.1),
        method: a.method.resolve(a.order, &a.band)?,
        reference: 1.0,
        disturbance: Disturbance::None,
        plant: a.point.plant()?,
        actuator: a.actuator.actuator()?,
        observer_input: Default::default(),
        load: Disturbance::None,
        noise: None,
    };
    let mut cfg = cfg;
    if a.t_end.is_none() && !cfg.plant.is_paper() {
        cfg.t_end = foadrc::analysis::simulate::default_horizon(&cfg)?.t_end;
    }
    let precision = match a.precision {
        PrecisionArg::F64 => Precision::F64,
        PrecisionArg::F32 => Precision::F32,
    };
    check_memory(a.memory, a.controller, cfg.method)?;
    let coefs = Coefficients::new(&cfg, a.memory, precision)?;
    let files = coefs.write(&a.out)?;
    let q = quantisation(&cfg, &coefs)?;
    // The certified verdict of exactly this controller (its coefficients, precision, memory).
    let imp = Implementation::Exported {
        memory: a.memory,
        precision,
    };
    let sampled = SampledLoop::new(&cfg, imp)?.verdict();
    let names: Vec<String> = files.iter().map(|p| p.display().to_string()).collect();
    if format == OutputFormat::Json {
        let extra = vec![
            ("fs", json!(a.fs)),
            ("method", json!(cfg.method)),
            ("precision", json!(precision)),
            ("memory", json!(coefs.memory)),
            ("t_end", json!(cfg.t_end)),
        ];
        let mut extra = extra;
        extra.extend(a.actuator.echo());
        let echo = a.point.echo(a.controller, &order, &params, &extra)?;
        let payload = json!({
            "files": names,
            "state_scalars": coefs.state_scalars,
            "truncation_bound": coefs.truncation_bound,
            "step_vs_simulate": q,
            "sampled_verdict": {
                "verdict": sampled.verdict,
                "unstable_count": sampled.unstable_count,
                "certified": sampled.certified,
                "phase_margin_deg": sampled.phase_margin_deg,
                "gain_margin_db": sampled.gain_margin_db,
                "delay_margin": sampled.delay_margin,
                "delay_margin_samples": sampled.delay_margin_samples,
                "ms": sampled.ms,
            },
        });
        let units = [
            "fs",
            "t_end",
            "phase_margin_deg",
            "gain_margin_db",
            "delay_margin",
        ];
        return to_json(&contract::document(echo, &units, payload));
    }
    let mut text = format!(
        "{} at {} Hz, {}, {:?}: state of {} scalars",
        a.controller.name().to_uppercase(),
        foadrc::format::rate(a.fs),
        method_name(cfg.method),
        precision,
        coefs.state_scalars
    );
    if let (Some(l), Some(t)) = (coefs.memory, coefs.truncation_bound) {
        text += &format!(
            "; GL memory {l} samples ({:.4} s), neglected weights sum_(i>L) |g_i| = {t:.3e}",
            l as f64 / a.fs
        );
    }
    text += &format!(
        "\nstep response with this controller in the loop (0..{} s) against simulate (f64, full memory): max |dy| = {:.3e} (max |y| {:.4e}), max |du| = {:.3e}{}\n",
        q.t_end,
        q.max_abs_dy,
        q.max_abs_y,
        q.max_abs_du,
        q.diverged_at.map_or(String::new(), |t| format!("; diverged at t = {t:.6} s"))
    );
    text += &format!(
        "certified sampled verdict of this controller at {} Hz (foadrc stability --fs): {}{}, PM {}, GM {}, Ms {:.4}\n",
        foadrc::format::rate(a.fs),
        sampled.verdict.to_string().to_uppercase(),
        sampled.unstable_count.map_or(" (not certified)".to_string(), |n| format!(" ({n} poles in |z| >= 1)")),
        sampled.phase_margin_deg.map_or("none".to_string(), |p| format!("{p:.2} deg")),
        sampled.gain_margin_db.map_or("none".to_string(), |g| format!("{g:.2} dB")),
        sampled.ms
    );
    if !cfg.actuator.is_none() {
        text += &format!(
            "actuator: {} clamped in the step as simulate clamps (the observer is fed the applied u); the sampled verdict and margins are linear, limits inactive\n",
            actuator_words(&cfg.actuator)
        );
    }
    for n in names {
        text += &format!("wrote {n}\n");
    }
    Ok(text)
}

/// The limits in words: `u in [-10, 10], |du/dt| <= 100 /s`.
pub fn actuator_words(a: &foadrc::model::Actuator) -> String {
    let n = foadrc::format::number;
    let mut parts = Vec::new();
    if a.u_min.is_finite() || a.u_max.is_finite() {
        let end = |x: f64| {
            if x.is_finite() {
                n(x)
            } else if x > 0.0 {
                "inf".into()
            } else {
                "-inf".into()
            }
        };
        parts.push(format!("u in [{}, {}]", end(a.u_min), end(a.u_max)));
    }
    if a.rate_max.is_finite() {
        parts.push(format!("|du/dt| <= {} /s", n(a.rate_max)));
    }
    parts.join(", ")
}
