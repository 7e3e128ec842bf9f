//! `foadrc bode` and `foadrc mse`: frequency responses and the mismatch against `1/s`.

use super::args::{parse_controller, to_json, GridArgs, OutputFormat, PictureArgs, PointArgs, ANY};
use clap::ValueEnum;
use foadrc::analysis::frequency::{self, Object, Target};
use foadrc::model::Plant;
use foadrc::output::contract;
use foadrc::output::plot::{csv_string, Figure, Panel, Series};
use foadrc::{Controller, Error, Result};
use serde_json::json;

/// Flags of `bode`.
#[derive(Debug, clap::Args)]
pub struct BodeArgs {
    /// Controller: iadrc, fadrc or ifadrc.
    #[arg(long, value_parser = parse_controller, default_value = "ifadrc")]
    controller: Controller,
    /// plant (Y/U, with the plant's delay: -omega tau in the phase), compensated (Y/U0),
    /// closed-loop (Y/V), disturbance (Y/W), controller (the feedback law U/Y at v = 0, which is
    /// -H of the loop L = G H that `margins` breaks at the plant input: its phase is arg H + 180)
    /// or observer-<z1|z2|qhat>-<y|u>. The phase is unwrapped from its principal value at the
    /// lowest frequency.
    #[arg(long, default_value = "compensated")]
    object: String,
    #[command(flatten)]
    point: PointArgs,
    #[command(flatten)]
    grid: GridArgs,
    /// The sampled loop at this rate (Hz), as `simulate` runs it (zero-order hold, the
    /// controller's GL recursion): `--object loop` is L(e^{j omega T}) broken at the plant
    /// input (the loop the certified sampled margins of `stability --fs` read), `--object
    /// plant` the held plant P(e^{j omega T}); frequencies up to the Nyquist pi fs.
    #[arg(long, allow_negative_numbers = true)]
    fs: Option<f64>,
    /// Output format: text, json (an object of arrays) or csv.
    #[arg(long, value_enum, default_value_t = OutputFormat::Text)]
    format: OutputFormat,
    #[command(flatten)]
    pictures: PictureArgs,
}

/// Mismatch target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TargetArg {
    /// 1/s.
    Integrator,
    /// 1/s^mu.
    Fractional,
}

/// Flags of `mse`.
#[derive(Debug, clap::Args)]
pub struct MseArgs {
    /// Controller: iadrc, fadrc or ifadrc.
    #[arg(long, value_parser = parse_controller, default_value = "ifadrc")]
    controller: Controller,
    /// Target: integrator (1/s, eq. 20) or fractional (1/s^mu, FADRC's own target).
    #[arg(long, value_enum, default_value_t = TargetArg::Integrator)]
    target: TargetArg,
    #[command(flatten)]
    point: PointArgs,
    #[command(flatten)]
    grid: GridArgs,
    /// Output format: text, json (an object of arrays) or csv.
    #[arg(long, value_enum, default_value_t = OutputFormat::Text)]
    format: OutputFormat,
    #[command(flatten)]
    pictures: PictureArgs,
}

/// Run `bode`.
pub fn run_bode(a: BodeArgs) -> Result<super::Outcome> {
    a.pictures.check()?;
    let (order, params) = a.point.resolve()?;
    let omega = a.grid.points(&params, order.mu)?;
    let plant = a.point.plant()?;
    if let Some(fs) = a.fs {
        let mut omega = omega;
        if a.grid.omega.is_none() {
            // The default grid up to the Nyquist frequency, which closes it.
            let nyquist = std::f64::consts::PI * fs;
            omega.retain(|w| *w < nyquist);
            omega.push(nyquist);
        }
        return sampled_bode(&a, fs, order, params, plant, omega);
    }
    let object: Object = a.object.parse()?;
    let r = frequency::response_on(a.controller, object, order.mu, &params, &plant, &omega)?;
    let title = format!(
        "{} {}, mu = {}{}",
        a.controller.name().to_uppercase(),
        object.description(),
        order.mu,
        on_plant(&plant)
    );
    let figure = bode_figure(title, &omega, &r.magnitude_db, &r.phase_deg);
    let echo = a.point.echo(
        a.controller,
        &order,
        &params,
        &with_plant(vec![("object", json!(a.object))], &plant),
    )?;
    let text = columns(
        a.format,
        echo,
        &["omega", "magnitude_db", "phase_deg"],
        &[&r.omega, &r.magnitude_db, &r.phase_deg],
    )?;
    Ok(super::Outcome::with_figure(text, a.pictures, figure))
}

/// `bode --fs`: the sampled loop gain or the held plant on the unit circle.
fn sampled_bode(
    a: &BodeArgs,
    fs: f64,
    order: foadrc::Order,
    params: foadrc::Params,
    plant: Plant,
    omega: Vec<f64>,
) -> Result<super::Outcome> {
    use foadrc::analysis::sampled::{Implementation, SampledLoop};
    use foadrc::analysis::simulate::SimConfig;
    if !(fs.is_finite() && fs > 0.0) {
        return Err(Error::invalid("fs", fs, "a sampling rate > 0 (Hz)"));
    }
    let loop_gain = match a.object.as_str() {
        "loop" => true,
        "plant" => false,
        _ => return Err(Error::invalid(
            "object",
            &a.object,
            "loop or plant with --fs (the sampled loop gain at the plant input, or the held plant)",
        )),
    };
    let nyquist = std::f64::consts::PI * fs;
    if let Some(w) = omega.iter().find(|w| !(**w > 0.0 && **w <= nyquist)) {
        return Err(Error::invalid(
            "omega",
            w,
            "frequencies in (0, pi fs] with --fs (the sampled response repeats beyond the Nyquist frequency); give --omega",
        ));
    }
    let cfg = SimConfig {
        mu: order.mu,
        params,
        fs,
        t_end: 1.0,
        method: foadrc::math::fractional::FracMethod::Gl,
        plant: plant.clone(),
        ..SimConfig::paper(a.controller)
    };
    let sampled = SampledLoop::new(&cfg, Implementation::Simulated)?;
    let values: Vec<num_complex::Complex64> = omega
        .iter()
        .map(|w| {
            let theta = w / fs;
            if loop_gain {
                sampled.loop_gain(theta)
            } else {
                sampled.plant().response(theta).value
            }
        })
        .collect();
    let magnitude_db: Vec<f64> = values.iter().map(|v| 20.0 * v.norm().log10()).collect();
    let phase_deg = frequency::unwrap_degrees(values.iter().map(|v| v.arg().to_degrees()));
    let what = if loop_gain {
        "sampled loop gain L(e^{j omega T}) at the plant input"
    } else {
        "held plant P(e^{j omega T})"
    };
    let title = format!(
        "{} {what}, mu = {}, fs = {} Hz{}",
        a.controller.name().to_uppercase(),
        order.mu,
        foadrc::format::rate(fs),
        on_plant(&plant)
    );
    let figure = bode_figure(title, &omega, &magnitude_db, &phase_deg);
    let echo = a.point.echo(
        a.controller,
        &order,
        &params,
        &with_plant(
            vec![
                ("object", json!(a.object)),
                ("fs", json!(fs)),
                ("implementation", json!(Implementation::Simulated)),
            ],
            &plant,
        ),
    )?;
    let real: Vec<f64> = values.iter().map(|v| v.re).collect();
    let imag: Vec<f64> = values.iter().map(|v| v.im).collect();
    let text = columns(
        a.format,
        echo,
        &["omega", "magnitude_db", "phase_deg", "re", "im"],
        &[&omega, &magnitude_db, &phase_deg, &real, &imag],
    )?;
    Ok(super::Outcome::with_figure(
        text,
        a.pictures.clone(),
        figure,
    ))
}

/// The two panels of a Bode plot: magnitude (dB) and phase (deg) over a log frequency axis.
fn bode_figure(title: String, omega: &[f64], magnitude_db: &[f64], phase_deg: &[f64]) -> Figure {
    let panel = |title: String, y_label: &str, y: &[f64]| Panel {
        title,
        x_label: "omega (rad/s)".into(),
        y_label: y_label.into(),
        log_x: true,
        series: vec![Series::new("", omega.to_vec(), y.to_vec())],
        ..Panel::default()
    };
    Figure {
        panels: vec![
            panel(title, "magnitude (dB)", magnitude_db),
            panel(String::new(), "phase (deg)", phase_deg),
        ],
        width: 1000,
        height: 900,
    }
}

/// `", plant ..."` for a user plant, nothing for the paper's.
fn on_plant(plant: &Plant) -> String {
    if plant.is_paper() {
        String::new()
    } else {
        format!(", plant {plant}")
    }
}

/// The command's own echo fields plus the plant's.
fn with_plant(
    mut extra: Vec<(&'static str, serde_json::Value)>,
    plant: &Plant,
) -> Vec<(&'static str, serde_json::Value)> {
    extra.extend(contract::plant_fields(plant));
    extra
}

/// Run `mse`.
pub fn run_mse(a: MseArgs) -> Result<super::Outcome> {
    a.pictures.check()?;
    let (order, params) = a.point.resolve()?;
    let omega = a.grid.points(&params, order.mu)?;
    let target = match a.target {
        TargetArg::Integrator => Target::Integrator,
        TargetArg::Fractional => Target::FractionalIntegrator,
    };
    let plant = a.point.plant()?;
    let m = frequency::mismatch_on(a.controller, order.mu, &params, &plant, &omega, target)?;
    let panel = Panel {
        title: format!(
            "{} MSE |Delta|^2, mu = {}{}",
            a.controller.name().to_uppercase(),
            order.mu,
            on_plant(&plant)
        ),
        x_label: "omega (rad/s)".into(),
        y_label: "e = |Delta|^2".into(),
        log_x: true,
        log_y: true,
        series: vec![Series::new("", omega.clone(), m.mse.clone())],
    };
    let figure = Figure {
        panels: vec![panel],
        width: 1000,
        height: 650,
    };
    let target = match a.target {
        TargetArg::Integrator => "integrator",
        TargetArg::Fractional => "fractional",
    };
    let echo = a.point.echo(
        a.controller,
        &order,
        &params,
        &with_plant(vec![("target", json!(target))], &plant),
    )?;
    let text = columns(
        a.format,
        echo,
        &["omega", "delta_re", "delta_im", "mse"],
        &[&m.omega, &m.delta_re, &m.delta_im, &m.mse],
    )?;
    Ok(super::Outcome::with_figure(text, a.pictures, figure))
}

/// Equal-length columns as aligned text, a JSON object of arrays, or CSV.
fn columns(
    format: OutputFormat,
    echo: serde_json::Value,
    names: &[&str],
    cols: &[&[f64]],
) -> Result<String> {
    match format.require(ANY)? {
        OutputFormat::Json => {
            let map: serde_json::Map<String, serde_json::Value> = names
                .iter()
                .zip(cols)
                .map(|(n, c)| (n.to_string(), json!(c)))
                .collect();
            to_json(&contract::document(
                echo,
                names,
                serde_json::Value::Object(map),
            ))
        }
        OutputFormat::Csv => csv_string(names, cols)
            .ok_or_else(|| Error::Numerical("CSV columns of unequal length".into())),
        OutputFormat::Text => {
            let row = |cells: Vec<String>| cells.join(" ") + "\n";
            let mut out = row(names.iter().map(|n| format!("{n:>18}")).collect());
            for i in 0..cols.first().map(|c| c.len()).unwrap_or(0) {
                out.push_str(&row(cols
                    .iter()
                    .map(|c| format!("{:>18.10e}", c[i]))
                    .collect()));
            }
            Ok(out)
        }
    }
}
