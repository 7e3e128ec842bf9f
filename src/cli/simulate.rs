//! `foadrc simulate`: the sampled loop's step response, or the continuous loop's.

use super::args::{
    parse_controller, range_arg, to_json, ActuatorArgs, OutputFormat, PictureArgs, PointArgs, ANY,
};
use clap::ValueEnum;
use foadrc::analysis::simulate::{self, Disturbance, Metrics, Noise, SimConfig};
use foadrc::format::number;
use foadrc::math::fractional::FracMethod;
use foadrc::model::ObserverInput;
use foadrc::output::contract;
use foadrc::output::plot::{csv_string, round_significant, Figure, Panel, Series};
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

impl MethodArg {
    /// The method with its order and (Oustaloup) band.
    pub fn resolve(self, order: usize, band: &str) -> Result<FracMethod> {
        Ok(match self {
            MethodArg::Gl => FracMethod::Gl,
            MethodArg::Oustaloup => {
                let (lo, hi) = range_arg("band", band)?;
                FracMethod::Oustaloup { order, lo, hi }
            }
            MethodArg::Cfe => FracMethod::Cfe { order },
        })
    }
}

/// Which u the observer is fed, on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ObserverInputArg {
    /// The applied, limited u (anti-windup).
    Applied,
    /// The computed u, before the limits (no anti-windup).
    Computed,
}

/// Flags of `simulate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Controller: iadrc, fadrc or ifadrc.
    #[arg(long, value_parser = parse_controller, default_value = "ifadrc")]
    controller: Controller,
    #[command(flatten)]
    point: PointArgs,
    /// Horizon (s) [default: the paper's 0.1 for its plant; for --plant, 10 time constants of
    /// the closed loop's slowest pole, doubled until the step is seen settled (stated in the
    /// notes)].
    #[arg(long, allow_negative_numbers = true)]
    t_end: Option<f64>,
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
    #[command(flatten)]
    actuator: ActuatorArgs,
    /// Which u the observer is fed: applied (the limited u: ADRC's anti-windup) or computed
    /// (before the limits: the observer winds up while a limit is active; for comparison).
    #[arg(long, value_enum, default_value_t = ObserverInputArg::Applied)]
    observer_input: ObserverInputArg,
    /// Load disturbance at the plant input, added to the applied u: none, step:T0:AMP,
    /// sine:AMP:OMEGA or file:PATH (the metrics of its rejection are reported).
    #[arg(long, default_value = "none", allow_hyphen_values = true)]
    load: String,
    /// White measurement noise at the sensor: SD or SD:SEED (normal, seeded, reproducible);
    /// the RMS of u it causes is reported beside the sampled loop's prediction.
    #[arg(long, allow_hyphen_values = true)]
    noise: Option<String>,
    /// Output format: text (a summary), json (the params echo, metrics and an object of arrays:
    /// t, y, u, z1, z2, q_hat, f_true) or csv (the same series as columns). Default: text on a
    /// terminal, json otherwise.
    #[arg(long, value_enum)]
    format: Option<OutputFormat>,
    #[command(flatten)]
    pictures: PictureArgs,
}

/// Run `simulate`.
pub fn run(a: Args) -> Result<super::Outcome> {
    use std::io::IsTerminal;
    let default = if std::io::stdout().is_terminal() {
        OutputFormat::Text
    } else {
        OutputFormat::Json
    };
    let format = a.format.unwrap_or(default).require(ANY)?;
    a.pictures.check()?;
    let (order, params) = a.point.resolve()?;
    let method = a.method.resolve(a.order, &a.band)?;
    let cfg = SimConfig {
        controller: a.controller,
        mu: order.mu,
        params,
        fs: a.fs,
        t_end: a.t_end.unwrap_or(0.1),
        method,
        reference: a.reference,
        disturbance: Disturbance::parse(&a.disturbance)?,
        plant: a.point.plant()?,
        actuator: a.actuator.actuator()?,
        observer_input: match a.observer_input {
            ObserverInputArg::Applied => ObserverInput::Applied,
            ObserverInputArg::Computed => ObserverInput::Computed,
        },
        load: Disturbance::parse(&a.load)?,
        noise: a.noise.as_deref().map(Noise::parse).transpose()?,
    };
    if a.continuous && !cfg.actuator.is_none() {
        return Err(Error::Usage(
            "--continuous is the linear loop: it takes no --u-max/--u-min/--rate-max (simulate the sampled loop for the limits)".into(),
        ));
    }
    if cfg.observer_input == ObserverInput::Computed && cfg.actuator.is_none() {
        return Err(Error::Usage(
            "--observer-input computed differs from applied only with an actuator limit (--u-max, --u-min or --rate-max)".into(),
        ));
    }
    let mut cfg = cfg;
    // The horizon from the loop when the plant is the user's and none is given.
    let derived = match a.t_end {
        None if !cfg.plant.is_paper() => {
            let h = simulate::default_horizon(&cfg)?;
            cfg.t_end = h.t_end;
            Some(format!(
                "t_end defaulted to {}: {}",
                foadrc::format::duration(h.t_end),
                h.reason
            ))
        }
        _ => None,
    };
    let mut extra = vec![
        ("fs", json!(cfg.fs)),
        ("t_end", json!(cfg.t_end)),
        ("method", json!(cfg.method)),
        ("reference", json!(cfg.reference)),
        ("disturbance", json!(a.disturbance)),
        ("continuous", json!(a.continuous)),
    ];
    extra.extend(a.actuator.echo());
    if cfg.observer_input == ObserverInput::Computed {
        extra.push(("observer_input", json!("computed")));
    }
    extra.extend(contract::plant_fields(&cfg.plant));
    let echo = a.point.echo(a.controller, &order, &params, &extra)?;
    let mut run = if a.continuous {
        continuous(&cfg)?
    } else {
        sampled(&cfg)?
    };
    run.notes.extend(derived);
    let picture = figure(&cfg, &run, a.continuous);
    let text = match format {
        OutputFormat::Json => to_json(&contract::document(
            echo,
            &[
                "t",
                "fs",
                "t_end",
                "rise_time",
                "settling_time",
                "diverged_at",
                "overshoot_percent",
                "iae",
                "itae",
            ],
            run.json(),
        ))?,
        OutputFormat::Csv => csv_string(
            &["t", "y", "u", "z1", "z2", "q_hat", "f_true"],
            &[
                &run.t,
                &run.y,
                &run.u,
                &run.z1,
                &run.z2,
                &run.q_hat,
                &run.f_true,
            ],
        )
        .ok_or_else(|| Error::Numerical("CSV".into()))?,
        OutputFormat::Text => run.summary(&cfg, a.continuous),
    };
    Ok(super::Outcome::with_figure(text, a.pictures, picture))
}

/// A run's series (sampled or continuous) with what is said about it.
struct Run {
    t: Vec<f64>,
    y: Vec<f64>,
    u: Vec<f64>,
    z1: Vec<f64>,
    z2: Vec<f64>,
    /// NaN where the loop has no `q_hat` (empty in CSV, null in JSON).
    q_hat: Vec<f64>,
    has_q_hat: bool,
    f_true: Vec<f64>,
    /// The computed u before the actuator's limits (with a limit only).
    u_computed: Option<Vec<f64>>,
    limits: Option<foadrc::model::LimitActivity>,
    rejection: Option<simulate::Rejection>,
    /// With noise: `(sd, measured RMS of u from the noise, the sampled loop's prediction)`.
    noise: Option<(f64, f64, Option<f64>)>,
    metrics: Metrics,
    withheld: Option<String>,
    diverged_at: Option<f64>,
    notes: Vec<String>,
}

impl Run {
    fn json(&self) -> serde_json::Value {
        let q = self.has_q_hat.then_some(&self.q_hat);
        let mut doc = json!({
            "diverged": self.diverged_at.is_some(),
            "diverged_at": self.diverged_at,
            "metrics": if self.withheld.is_some() { serde_json::Value::Null } else { json!(self.metrics) },
            "metrics_withheld": self.withheld,
            "notes": self.notes,
            "t": self.t, "y": self.y, "u": self.u, "z1": self.z1, "z2": self.z2,
            "q_hat": q, "f_true": self.f_true,
        });
        if let Some(map) = doc.as_object_mut() {
            if let Some(uc) = &self.u_computed {
                map.insert("u_computed".into(), json!(uc));
                map.insert("limits".into(), json!(self.limits));
            }
            if let Some(r) = &self.rejection {
                map.insert("rejection".into(), json!(r));
            }
            if let Some((sd, measured, predicted)) = self.noise {
                map.insert(
                    "noise".into(),
                    json!({"sd": sd, "u_rms": measured, "u_rms_predicted": predicted}),
                );
            }
        }
        doc
    }

    fn summary(&self, cfg: &SimConfig, continuous: bool) -> String {
        let mut s = format!(
            "{} {} step response, {} samples to {} s ({})\n",
            cfg.controller.name().to_uppercase(),
            if continuous { "continuous" } else { "sampled" },
            self.t.len(),
            cfg.t_end,
            if continuous {
                "inverse Laplace transform".to_string()
            } else {
                format!("{} Hz, {:?}", cfg.fs, cfg.method)
            }
        );
        match &self.withheld {
            Some(why) => s.push_str(&format!("metrics withheld: {why}\n")),
            None => {
                let m = &self.metrics;
                let short = |x: f64| number(round_significant(x, 6));
                let opt = |v: Option<f64>| {
                    v.map(|x| format!("{} s", short(x)))
                        .unwrap_or_else(|| "not reached".into())
                };
                s.push_str(&format!(
                    "rise time (10-90 %) {}, settling time (2 %) {}, overshoot {} %, steady-state error {}, IAE {}, ITAE {}\n",
                    opt(m.rise_time), opt(m.settling_time), short(m.overshoot_percent),
                    short(m.steady_state_error), short(m.iae), short(m.itae)
                ));
            }
        }
        if let Some(r) = &self.rejection {
            let short = |x: f64| number(round_significant(x, 4));
            s.push_str(&format!(
                "rejection (from t = {} on): IAE {}, peak deviation {} at {} after, recovery to 2 % of the peak {}\n",
                foadrc::format::duration(r.onset),
                short(r.iae),
                short(r.peak_deviation),
                foadrc::format::duration(r.peak_after),
                r.recovery_time.map_or("not within the horizon".into(), foadrc::format::duration)
            ));
        }
        if let Some((sd, measured, predicted)) = self.noise {
            let short = |x: f64| number(round_significant(x, 4));
            s.push_str(&format!(
                "noise SD {}: RMS of u from the noise {} (the sampled loop predicts {}; linear, limits inactive)\n",
                short(sd),
                short(measured),
                predicted.map_or("none: the loop is not stable".into(), short)
            ));
        }
        for n in &self.notes {
            s.push_str(&format!("note: {n}\n"));
        }
        s.push_str("(--format json or csv for the series)\n");
        s
    }
}

fn sampled(cfg: &SimConfig) -> Result<Run> {
    let r = simulate::simulate(cfg)?;
    let has_q_hat = r.q_hat.is_some();
    Ok(Run {
        withheld: r.metrics_withheld(),
        q_hat: r.q_hat.clone().unwrap_or_else(|| vec![f64::NAN; r.t.len()]),
        has_q_hat,
        diverged_at: r.diverged_at,
        t: r.t,
        y: r.y,
        u: r.u,
        z1: r.z1,
        z2: r.z2,
        f_true: r.f_true,
        u_computed: r.u_computed,
        limits: r.limits,
        rejection: r.rejection,
        noise: match (cfg.noise, r.noise_u_rms) {
            (Some(n), Some(rms)) => Some((n.sd, rms, predicted_noise_rms(cfg).map(|g| g * n.sd))),
            _ => None,
        },
        metrics: r.metrics,
        notes: r.notes,
    })
}

/// The sampled loop's RMS of `u` per unit sensor-noise SD (`None` where it is not stable or
/// cannot be analysed: no stationary RMS).
fn predicted_noise_rms(cfg: &SimConfig) -> Option<f64> {
    use foadrc::analysis::sampled::{Implementation, SampledLoop};
    let l = SampledLoop::new(cfg, Implementation::Simulated).ok()?;
    (l.verdict_only() == foadrc::analysis::stability::Verdict::Stable).then(|| l.noise_rms_gain())
}

fn continuous(cfg: &SimConfig) -> Result<Run> {
    let t = cfg.time_grid()?;
    let r = simulate::continuous_response_on(
        cfg.controller,
        cfg.mu,
        &cfg.params,
        &cfg.plant,
        cfg.reference,
        &t,
    )?;
    let metrics = simulate::metrics(&t, &r.y, cfg.reference);
    let unstable = r.verdict == foadrc::analysis::stability::Verdict::Unstable;
    let mut notes = vec!["continuous closed loop: every series by inverse Laplace transform of its transfer function from v; no disturbance".to_string()];
    if !matches!(cfg.disturbance, Disturbance::None) {
        notes.push("--disturbance is ignored by --continuous".into());
    }
    let has_q_hat = r.q_hat.is_some();
    Ok(Run {
        withheld: unstable.then(|| "the continuous loop is unstable".to_string()),
        q_hat: r.q_hat.unwrap_or_else(|| vec![f64::NAN; t.len()]),
        has_q_hat,
        diverged_at: None,
        y: r.y,
        u: r.u,
        z1: r.z1,
        z2: r.z2,
        f_true: r.f_true,
        u_computed: None,
        limits: None,
        rejection: None,
        noise: None,
        t,
        metrics,
        notes,
    })
}

fn figure(cfg: &SimConfig, r: &Run, continuous: bool) -> Figure {
    let clamped = |v: &[f64], limit: f64| v.iter().map(|x| x.clamp(-limit, limit)).collect();
    let ypanel = Panel {
        title: if continuous {
            format!(
                "{} continuous closed loop",
                cfg.controller.name().to_uppercase()
            )
        } else {
            format!(
                "{} step response, {} Hz, {:?}",
                cfg.controller.name().to_uppercase(),
                cfg.fs,
                cfg.method
            )
        },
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
