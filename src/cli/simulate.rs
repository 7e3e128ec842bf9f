//! `foadrc simulate`: the sampled loop's step response, or the continuous loop's.

use super::args::{
    parse_controller, range_arg, to_json, OutputFormat, PictureArgs, PointArgs, JSON_CSV,
};
use clap::ValueEnum;
use foadrc::analysis::simulate::{self, Disturbance, SimConfig, SimResult};
use foadrc::math::fractional::FracMethod;
use foadrc::output::plot::{csv_string, Figure, Panel, Series};
use foadrc::{Controller, Error, Result};
use serde_json::json;

/// Fractional-operator approximation on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Grünwald–Letnikov, full memory.
    Gl,
    /// Oustaloup (order N, band).
    Oustaloup,
    /// CFE of the Tustin operator (order n).
    Cfe,
}

/// Flags of `simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Controller: iadrc, fadrc or ifadrc.
    #[arg(long, value_parser = parse_controller, default_value = "ifadrc")]
    controller: Controller,
    #[command(flatten)]
    point: PointArgs,
    /// Horizon (s).
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    t_end: f64,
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
    /// Disturbance: none, step:T0:AMP, sine:AMP:OMEGA or file:PATH.
    #[arg(long, default_value = "none")]
    disturbance: String,
    /// Reference step amplitude.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    reference: f64,
    /// The continuous-time closed loop alone (numerical inverse Laplace transform of Y/V), on the same grid.
    #[arg(long)]
    continuous: bool,
    /// Output format: json (an object of arrays) or csv.
    #[arg(long, value_enum, default_value_t = OutputFormat::Json)]
    format: OutputFormat,
    #[command(flatten)]
    pictures: PictureArgs,
}

/// Run `simulate`.
pub fn run(a: Args) -> Result<String> {
    let format = a.format.require(JSON_CSV)?;
    let (order, params) = a.point.resolve()?;
    let method = match a.method {
        MethodArg::Gl => FracMethod::Gl,
        MethodArg::Oustaloup => {
            let (lo, hi) = range_arg("band", &a.band)?;
            FracMethod::Oustaloup {
                order: a.order,
                lo,
                hi,
            }
        }
        MethodArg::Cfe => FracMethod::Cfe { order: a.order },
    };
    let cfg = SimConfig {
        controller: a.controller,
        mu: order.mu,
        params,
        fs: a.fs,
        t_end: a.t_end,
        method,
        reference: a.reference,
        disturbance: Disturbance::parse(&a.disturbance)?,
    };
    if a.continuous {
        return continuous(&cfg, format, &a.pictures);
    }
    let r = simulate::simulate(&cfg)?;
    for note in &r.notes {
        eprintln!("note: {note}");
    }
    a.pictures.draw(&sampled_figure(&cfg, &r))?;
    match format {
        OutputFormat::Json => to_json(&json!({
            "t": r.t, "y": r.y, "u": r.u, "z1": r.z1, "z2": r.z2, "q_hat": r.q_hat,
            "f_true": r.f_true, "metrics": r.metrics, "notes": r.notes,
        })),
        _ => {
            let q = r.q_hat.clone().unwrap_or_else(|| vec![f64::NAN; r.t.len()]);
            csv_string(
                &["t", "y", "u", "z1", "z2", "q_hat", "f_true"],
                &[&r.t, &r.y, &r.u, &r.z1, &r.z2, &q, &r.f_true],
            )
            .ok_or_else(|| Error::Numerical("CSV".into()))
        }
    }
}

fn continuous(cfg: &SimConfig, format: OutputFormat, pictures: &PictureArgs) -> Result<String> {
    let t = cfg.time_grid()?;
    let y = simulate::continuous_step(cfg.controller, cfg.mu, &cfg.params, cfg.reference, &t)?;
    let m = simulate::metrics(&t, &y, cfg.reference);
    let panel = Panel {
        title: format!(
            "{} continuous closed loop",
            cfg.controller.name().to_uppercase()
        ),
        x_label: "t (s)".into(),
        y_label: "y".into(),
        series: vec![Series::new("y", t.clone(), y.clone())],
        ..Panel::default()
    };
    pictures.draw(&Figure {
        panels: vec![panel],
        width: 1000,
        height: 520,
    })?;
    match format {
        OutputFormat::Json => to_json(&json!({"t": t, "y": y, "metrics": m})),
        _ => csv_string(&["t", "y"], &[&t, &y]).ok_or_else(|| Error::Numerical("CSV".into())),
    }
}

fn sampled_figure(cfg: &SimConfig, r: &SimResult) -> Figure {
    let clamped = |v: &[f64], limit: f64| v.iter().map(|x| x.clamp(-limit, limit)).collect();
    let ypanel = Panel {
        title: format!(
            "{} step response, {} Hz, {:?}",
            cfg.controller.name().to_uppercase(),
            cfg.fs,
            cfg.method
        ),
        x_label: "t (s)".into(),
        y_label: "y".into(),
        series: vec![Series::new("y", r.t.clone(), clamped(&r.y, 1e3))],
        ..Panel::default()
    };
    let upanel = Panel {
        x_label: "t (s)".into(),
        y_label: "u".into(),
        series: vec![Series::new("u", r.t.clone(), clamped(&r.u, 1e6))],
        ..Panel::default()
    };
    Figure {
        panels: vec![ypanel, upanel],
        width: 1000,
        height: 900,
    }
}
