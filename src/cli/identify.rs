//! `foadrc identify`: a fractional-order plant and its 95 % intervals from a logged experiment
//! or a measured frequency response ([`foadrc::analysis::identify`]), printed as estimates and
//! as the `--plant/--set/--delay/--uncertain` flags `robust` and `tune` take.

use super::args::{to_json, OutputFormat, PictureArgs, TEXT_JSON};
use super::Outcome;
use foadrc::analysis::identify::{
    identify, identify_joint, structure, validation, Data, DelayMode, Identification, Options,
    TimeData, TEMPLATES,
};
use foadrc::format::number;
use foadrc::io::table::read_columns;
use foadrc::model::plant::PlantValues;
use foadrc::output::plot::{round_significant, Figure, Panel, Series};
use foadrc::{Error, Result};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// Flags of `identify`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The data: CSV or Parquet with columns t, u, y (a logged experiment: u held between
    /// samples), or omega, magnitude_db, phase_deg, or omega, re, im (a frequency response).
    /// Repeated (time logs): one model fitted to every log jointly, each log with its own
    /// initial state.
    #[arg(long, required = true)]
    data: Vec<PathBuf>,
    /// The model: a plant expression with named parameters ("k/(T*s^alpha + 1)"), a
    /// template: ffopdt = k e^(-delay s)/(T s^alpha + 1), two-term = k/(a1 s^alpha + a2 s^beta + 1),
    /// or auto: one- and two-term denominators with and without a numerator term, each fitted
    /// (its delay chosen too), ranked by BIC, the simplest of the indistinguishable best kept.
    #[arg(long, default_value = "ffopdt")]
    model: String,
    /// The input delay: auto (fitted free and without, the smaller BIC kept; the output says
    /// which and by how much), free (estimated, the parameter `delay`), fixed:SECONDS, or none
    /// [default: auto, for every model].
    #[arg(long)]
    delay: Option<String>,
    /// Time data: auto (chosen by the data: when the first input is not 0 both of the others
    /// are fitted and the better by AIC kept, the output says which), free (the loop at rest
    /// at t_0 with input u_0, its output level the parameter `offset`) or zero (zero state and
    /// zero input before t_0).
    #[arg(long, default_value = "auto")]
    offset: String,
    /// Starting values NAME=VALUE (comma-separated or repeated; others are guessed).
    #[arg(long, allow_hyphen_values = true)]
    init: Vec<String>,
    /// Parameters held at values, NAME=VALUE (comma-separated or repeated).
    #[arg(long, allow_hyphen_values = true)]
    fix: Vec<String>,
    /// Bounds NAME=LO:HI (comma-separated or repeated) [default: exponents 0.05:2.5, delay
    /// 0 to half the log (time data) or pi/omega_min, coefficients unbounded].
    #[arg(long, allow_hyphen_values = true)]
    bounds: Vec<String>,
    /// A second data file to validate on (fit % of the model at the estimates).
    #[arg(long)]
    validate: Option<PathBuf>,
    /// Local fits run: the first guess and the best of the seeded draws.
    #[arg(long, default_value_t = 4)]
    starts: usize,
    /// The seed of the seeded starts (the same seed gives the same fit).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Then run `robust` or `tune` on the identified plant and box: the command and its own
    /// flags, e.g. --then "tune --fs 20 --max-effort 10".
    #[arg(long)]
    then: Option<String>,
    /// Output format: text or json.
    #[arg(long, value_enum, default_value_t = OutputFormat::Text)]
    format: OutputFormat,
    #[command(flatten)]
    pictures: PictureArgs,
}

fn split(items: &[String]) -> Vec<String> {
    items
        .iter()
        .flat_map(|s| s.split(','))
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect()
}

fn values(flag: &'static str, items: &[String]) -> Result<PlantValues> {
    let mut out = PlantValues::new();
    for item in split(items) {
        let parsed = item
            .split_once('=')
            .and_then(|(n, v)| Some((n.trim().to_string(), v.trim().parse::<f64>().ok()?)))
            .filter(|(n, v)| !n.is_empty() && v.is_finite());
        let Some((name, v)) = parsed else {
            return Err(Error::invalid(
                flag,
                item,
                "NAME=VALUE with a finite number, e.g. alpha=1.2",
            ));
        };
        if out.insert(name, v).is_some() {
            return Err(Error::invalid(flag, item, "each name once"));
        }
    }
    Ok(out)
}

fn bounds(items: &[String]) -> Result<Vec<(String, f64, f64)>> {
    split(items)
        .into_iter()
        .map(|item| {
            let parsed = item.split_once('=').and_then(|(n, r)| {
                let (lo, hi) = r.split_once(':')?;
                Some((
                    n.trim().to_string(),
                    lo.trim().parse().ok()?,
                    hi.trim().parse().ok()?,
                ))
            });
            parsed.ok_or_else(|| Error::invalid("bounds", item, "NAME=LO:HI, e.g. alpha=0.1:1.9"))
        })
        .collect()
}

fn delay_mode(text: Option<&str>) -> Result<Option<DelayMode>> {
    let Some(t) = text.map(str::trim) else {
        return Ok(None);
    };
    let fixed = |s: &str| {
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && *v >= 0.0)
            .map(|v| Some(DelayMode::Fixed(v)))
    };
    match t {
        "auto" => Ok(None),
        "free" => Ok(Some(DelayMode::Free)),
        "none" => Ok(Some(DelayMode::None)),
        _ => t
            .strip_prefix("fixed:")
            .and_then(fixed)
            .or_else(|| fixed(t))
            .ok_or_else(|| {
                Error::invalid(
                    "delay",
                    t,
                    "auto, free, none, or fixed:SECONDS with SECONDS >= 0",
                )
            }),
    }
}

/// Read a data file into [`Data`], the file named in any refusal.
pub fn read_data(path: &Path) -> Result<Data> {
    let columns = read_columns(path)?;
    Data::from_columns(columns).map_err(in_file(Some(path)))
}

fn options(a: &Args) -> Result<Options> {
    let (offset, initial_state_from_data) = match a.offset.trim() {
        "auto" => (true, true),
        "free" => (true, false),
        "zero" => (false, false),
        other => return Err(Error::invalid("offset", other, "auto, free or zero")),
    };
    if a.starts == 0 {
        return Err(Error::invalid("starts", 0, "at least 1 local fit"));
    }
    Ok(Options {
        model: a.model.clone(),
        delay: delay_mode(a.delay.as_deref())?,
        offset,
        initial_state_from_data,
        init: values("init", &a.init)?,
        fix: values("fix", &a.fix)?,
        bounds: bounds(&a.bounds)?,
        runs: a.starts,
        draws: 8 * a.starts,
        seed: a.seed,
    })
}

/// Run `identify`.
pub fn run(a: Args) -> Result<Outcome> {
    a.pictures.check()?;
    let data = a
        .data
        .iter()
        .map(|path| read_data(path))
        .collect::<Result<Vec<_>>>()?;
    let validate = a.validate.as_deref().map(read_data).transpose()?;
    run_with(a, data, validate)
}

/// Run `identify` on data already read (`--data` and `--validate` then only name them): one
/// data set, or several time logs fitted jointly.
pub fn run_with(a: Args, data: Vec<Data>, validate: Option<Data>) -> Result<Outcome> {
    let format = a.format.require(TEXT_JSON)?;
    if let Some(then) = &a.then {
        then_words(then, &[])?;
    }
    let options = options(&a)?;
    if data.iter().any(|d| matches!(d, Data::Frequency(_))) && a.offset.trim() != "auto" {
        return Err(Error::invalid(
            "offset",
            a.offset.trim(),
            "auto (the default) for frequency data: a frequency response has no initial state",
        ));
    }
    let (mut fit, data) = fit_data(&a, &options, data, validate.as_ref())?;
    if let Some(other) = &validate {
        let chosen = Options {
            model: fit.model.clone(),
            ..options.clone()
        };
        let (percent, state) =
            validation(&fit, &chosen, other).map_err(in_file(a.validate.as_deref()))?;
        fit.validation_fit_percent = Some(percent);
        fit.validation_initial_state = Some(state);
    }
    let mut out = match format {
        OutputFormat::Json => to_json(&fit)?,
        _ => text(&fit, &a, &data),
    };
    if let Some(then) = &a.then {
        if let Some(why) = &fit.plant.box_withheld {
            return Err(Error::Infeasible(format!(
                "--then {then:?} is not run: {why}"
            )));
        }
        let words = then_words(then, &fit.plant.args)?;
        if format == OutputFormat::Text {
            let _ = writeln!(out, "\n$ foadrc {}", shell_words(&words));
        }
        out.push_str(&super::document(words)?);
    }
    let figure = figure(&fit, &data);
    Ok(Outcome::with_figure(out, a.pictures, figure))
}

/// The fit of one data set, or the joint fit of several time logs (with the joint data, for
/// the text and the figure).
fn fit_data(
    a: &Args,
    options: &Options,
    mut data: Vec<Data>,
    validate: Option<&Data>,
) -> Result<(Identification, Data)> {
    if data.len() == 1 {
        let data = data.swap_remove(0);
        let fit = if options.model.trim() == "auto" {
            structure::choose(&data, options, validate)
        } else {
            identify(&data, options)
        }
        .map_err(in_file(a.data.first().map(PathBuf::as_path)))?;
        return Ok((fit, data));
    }
    let mut logs = vec![];
    for (d, path) in data.into_iter().zip(&a.data) {
        match d {
            Data::Time(d) => logs.push(d),
            Data::Frequency(_) => return Err(Error::invalid(
                "data",
                format!("{} (a frequency response)", path.display()),
                "time logs (t, u, y) when --data is repeated: a joint fit is of logged experiments",
            )),
        }
    }
    let name_logs = |e: Error| match e {
        Error::InvalidParameter {
            name,
            mut value,
            expected,
        } => {
            for (i, path) in a.data.iter().enumerate() {
                let log = format!("log {} of the joint fit", i + 1);
                value = value.replace(&log, &format!("{log} ({})", path.display()));
            }
            Error::InvalidParameter {
                name,
                value,
                expected,
            }
        }
        other => other,
    };
    let fit = identify_joint(&logs, options, validate).map_err(name_logs)?;
    let parts = logs
        .into_iter()
        .zip(fit.logs.iter().map(|l| l.at_rest))
        .collect();
    Ok((fit, Data::Time(TimeData::joint(parts)?)))
}

/// A refusal of the data that names the file it came from (a constant input is found only
/// when the fit plans its model evaluations).
fn in_file(path: Option<&Path>) -> impl Fn(Error) -> Error + '_ {
    move |e: Error| match (e, path) {
        (
            Error::InvalidParameter {
                name: "data",
                value,
                expected,
            },
            Some(path),
        ) if !value.contains(&path.display().to_string()) => Error::InvalidParameter {
            name: "data",
            value: format!("{value} in {}", path.display()),
            expected,
        },
        (e, _) => e,
    }
}

/// The words of `--then`: `robust` or `tune`, its flags, then the identified plant's.
fn then_words(then: &str, plant: &[String]) -> Result<Vec<String>> {
    let mut words: Vec<String> = then.split_whitespace().map(str::to_string).collect();
    match words.first().map(String::as_str) {
        Some("robust") | Some("tune") => {}
        _ => {
            return Err(Error::invalid(
                "then",
                then,
                "robust or tune, with its own flags (e.g. --then \"tune --fs 20\")",
            ))
        }
    }
    words.extend(plant.iter().cloned());
    Ok(words)
}

fn shell_words(words: &[String]) -> String {
    words
        .iter()
        .map(|w| {
            if w.chars().any(|c| " *()^\"'".contains(c)) {
                format!("\"{w}\"")
            } else {
                w.clone()
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn short(v: f64) -> String {
    if v.is_infinite() {
        return if v > 0.0 { "inf" } else { "-inf" }.into();
    }
    number(round_significant(v, 6))
}

fn text(fit: &Identification, a: &Args, data: &Data) -> String {
    let mut out = String::new();
    let template = TEMPLATES.iter().find(|t| t.0 == a.model.trim());
    let _ = writeln!(
        out,
        "identify {}{}: {} {} ({})",
        fit.model,
        template
            .map(|t| format!(" (template {})", t.0))
            .unwrap_or_default(),
        fit.samples,
        if fit.data_kind == "time" {
            "samples"
        } else {
            "frequencies"
        },
        match data {
            Data::Time(d) => match d.uniform_step() {
                Some(dt) => format!("t, u, y, uniform, T = {} s", short(dt)),
                None => "t, u, y, non-uniform times".into(),
            },
            Data::Frequency(_) => "omega, G(j omega)".into(),
        }
    );
    if let Some(choice) = &fit.structure {
        out.push_str(&structure_table(choice));
    }
    if fit.data_kind == "time" {
        let _ = writeln!(out, "initial state: {}", fit.initial_state);
    }
    if let Some(choice) = &fit.delay_choice {
        let _ = writeln!(out, "delay: {choice}");
    }
    let _ = writeln!(
        out,
        "fit: {} local Levenberg-Marquardt fits from the first guess and the best seeded starts (seed {}), {} reached the best cost; {} model evaluations",
        fit.runs, a.seed, fit.agreeing_runs, fit.evaluations
    );
    let _ = writeln!(out, "first guess: {}", fit.first_guess);
    let _ = writeln!(out, "jacobians: {}", fit.jacobian);
    let _ = writeln!(
        out,
        "\n{:<10} {:>14} {:>12} {:>30}  interval",
        "parameter", "estimate", "std error", "95 % confidence interval"
    );
    for e in &fit.estimates {
        let se = match e.standard_error {
            None => "fixed".to_string(),
            Some(s) if s.is_finite() => short(s),
            Some(_) => "undetermined".to_string(),
        };
        let interval = if e.fixed {
            "-".to_string()
        } else {
            format!("[{}, {}]", short(e.interval.0), short(e.interval.1))
        };
        let _ = writeln!(
            out,
            "{:<10} {:>14} {:>12} {:>30}  {}{}",
            e.name,
            short(e.value),
            se,
            interval,
            e.interval_method,
            if e.at_bound { " (at a bound)" } else { "" }
        );
    }
    let _ = writeln!(
        out,
        "\nfit {} % (FOMCON: 100 (1 - |y - y_model| / |y - mean(y)|)); rms residual {}{}; {} residual degrees of freedom",
        number(round_significant(fit.fit_percent, 5)),
        short(fit.rms_residual),
        if fit.data_kind == "frequency" {
            " (relative)"
        } else if !fit.logs.is_empty() {
            " (weighted; each log's below)"
        } else {
            ""
        },
        fit.dof
    );
    if let Some(w) = &fit.whiteness {
        let _ = writeln!(
            out,
            "residuals {}: Ljung-Box Q = {} over {} lags, p = {}; max |r_k| = {} at lag {} ({} of {} lags outside the 99 % band {})",
            if w.white { "white" } else { "NOT white (the intervals are optimistic: correlated noise or missing dynamics)" },
            short(w.ljung_box_q),
            w.lags,
            number(round_significant(w.p_value, 3)),
            number(round_significant(w.max_autocorrelation, 3)),
            w.at_lag,
            w.outside,
            w.lags,
            number(round_significant(w.band, 3))
        );
    }
    out.push_str(&logs_table(fit, a));
    if let Some(v) = fit.validation_fit_percent {
        let _ = writeln!(
            out,
            "validation: fit {} % on {} ({})",
            number(round_significant(v, 5)),
            a.validate
                .as_ref()
                .map(|p| p.display().to_string())
                .unwrap_or_default(),
            fit.validation_initial_state.as_deref().unwrap_or("")
        );
    }
    out.push_str(&verdicts(fit));
    out
}

/// A joint fit's logs: the joint model's fit on each, its own fit, its initial state, and
/// whether one plant explains them all.
fn logs_table(fit: &Identification, a: &Args) -> String {
    let mut out = String::new();
    if fit.logs.is_empty() {
        return out;
    }
    let _ = writeln!(
        out,
        "\nlogs (one plant and one delay for every log, each log its own initial state; each log's residuals weighted by the inverse of its own noise's rms):"
    );
    for (i, log) in fit.logs.iter().enumerate() {
        let path = a
            .data
            .get(i)
            .map(|p| p.display().to_string())
            .unwrap_or_default();
        let own = match (&log.own, &log.own_error) {
            (Some(own), _) => format!(
                "; fitted on its own {} % (rms {}{})",
                number(round_significant(own.fit_percent, 5)),
                short(own.rms_residual),
                if own.identifiable {
                    ""
                } else {
                    ", not identifiable alone"
                }
            ),
            (None, Some(e)) => format!("; it cannot be fitted on its own: {e}"),
            (None, None) => String::new(),
        };
        let _ = writeln!(
            out,
            "  log {} ({path}, {} samples, weight {}): fit {} % (rms {}){own}\n    initial state: {}",
            i + 1,
            log.samples,
            number(round_significant(log.weight, 4)),
            number(round_significant(log.fit_percent, 5)),
            short(log.rms_residual),
            log.initial_state
        );
    }
    if let Some(c) = &fit.consistency {
        let _ = writeln!(
            out,
            "one plant for every log: {} (likelihood ratio {} on {} degrees of freedom against each log fitted on its own, p = {})",
            if c.consistent { "consistent" } else { "REJECTED" },
            short(c.likelihood_ratio),
            c.degrees_of_freedom,
            number(round_significant(c.p_value, 3))
        );
    }
    out
}

/// The structures of `--model auto`, ranked, and the one kept.
fn structure_table(choice: &structure::StructureChoice) -> String {
    let mut out = String::from(
        "structures (--model auto), best BIC first:\n  structure        delay  parameters      fit %        BIC    dBIC  identifiable  validation %\n",
    );
    for c in &choice.candidates {
        if let Some(e) = &c.error {
            let _ = writeln!(out, "  {:<16} not fitted: {e}", c.name);
            continue;
        }
        let _ = writeln!(
            out,
            "  {:<16} {:<6} {:>10} {:>10.3} {:>10.1} {:>7.1}  {:<12}  {}",
            c.name,
            if c.delay { "free" } else { "none" },
            c.parameters,
            c.fit_percent,
            c.bic,
            c.delta_bic,
            match (c.identifiable, c.profiled) {
                (true, true) => "yes",
                (false, true) => "NO",
                (true, false) => "yes*",
                (false, false) => "NO*",
            },
            c.validation_fit_percent
                .map(|v| format!("{v:.3}"))
                .unwrap_or_else(|| "-".into())
        );
    }
    if choice
        .candidates
        .iter()
        .any(|c| !c.profiled && c.error.is_none())
    {
        out.push_str("  (* from linear intervals: the structure kept is summarised in full, its exponents' and delay's intervals checked against the likelihood profile)\n");
    }
    let _ = writeln!(out, "kept: {} ({})", choice.chosen, choice.reason);
    out
}

/// The correlation matrix, the identifiability verdict with its warnings, and the flags.
fn verdicts(fit: &Identification) -> String {
    let mut out = String::new();
    if fit.free.len() > 1 {
        match fit.correlation_time_unit {
            Some(tau) => {
                let _ = writeln!(
                    out,
                    "\ncorrelation of the free parameters (time in units of {} s, the unit that separates them best: the verdict is the same in every unit the log is written in)",
                    number(round_significant(tau, 3))
                );
            }
            None => {
                let _ = writeln!(out, "\ncorrelation of the free parameters");
            }
        }
        let _ = write!(out, "{:<10}", "");
        for n in &fit.free {
            let _ = write!(out, " {n:>9}");
        }
        out.push('\n');
        for (n, row) in fit.free.iter().zip(&fit.correlation) {
            let _ = write!(out, "{n:<10}");
            for r in row {
                let _ = write!(
                    out,
                    " {:>9}",
                    if r.is_finite() {
                        format!("{r:.4}")
                    } else {
                        "-".into()
                    }
                );
            }
            out.push('\n');
        }
    }
    if fit.warnings.is_empty() {
        let _ = writeln!(out, "\nidentifiable: yes (no correlation above 0.99, full-rank Jacobian, one minimum among the starts)");
    } else {
        let _ = writeln!(
            out,
            "\nidentifiable: {}",
            if fit.identifiable {
                "yes, with notes"
            } else {
                "NO"
            }
        );
        for w in &fit.warnings {
            let _ = writeln!(out, "warning: {w}");
        }
    }
    let the_box = if fit.plant.box_withheld.is_some() {
        "no box: it is too wide to design on (see the warning)"
    } else {
        "the 95 % box rounded outwards, exponents to 0.01"
    };
    let _ = writeln!(
        out,
        "\nthe plant for robust and tune (coefficients to the second digit of their standard error, exponents the simplest decimal in their interval; {the_box}):\n  {}",
        shell_words(&fit.plant.args)
    );
    out
}

fn figure(fit: &Identification, data: &Data) -> Figure {
    match data {
        Data::Time(d) if d.is_joint() => joint_figure(fit, d),
        Data::Time(d) => {
            let residuals: Vec<f64> =
                d.y.iter()
                    .zip(&fit.model_output)
                    .map(|(y, m)| y - m)
                    .collect();
            Figure {
                panels: vec![
                    Panel {
                        title: format!("identify {}: fit {:.2} %", fit.model, fit.fit_percent),
                        x_label: "t (s)".into(),
                        y_label: "y".into(),
                        series: vec![
                            Series::markers("data", d.t.clone(), d.y.clone()),
                            Series::new("model", d.t.clone(), fit.model_output.clone()),
                        ],
                        ..Panel::default()
                    },
                    Panel {
                        title: "residuals y - y_model".into(),
                        x_label: "t (s)".into(),
                        y_label: "residual".into(),
                        series: vec![Series::new("residual", d.t.clone(), residuals)],
                        ..Panel::default()
                    },
                ],
                width: 1000,
                height: 800,
            }
        }
        Data::Frequency(d) => {
            let db = |g: &[num_complex::Complex64]| {
                g.iter()
                    .map(|g| 20.0 * g.norm().log10())
                    .collect::<Vec<f64>>()
            };
            let deg = |g: &[num_complex::Complex64]| {
                g.iter().map(|g| g.arg().to_degrees()).collect::<Vec<f64>>()
            };
            let panel = |title: &str, y: &str, a: Vec<f64>, b: Vec<f64>| Panel {
                title: title.into(),
                x_label: "omega (rad/s)".into(),
                y_label: y.into(),
                log_x: true,
                series: vec![
                    Series::markers("data", d.omega.clone(), a),
                    Series::new("model", d.omega.clone(), b),
                ],
                ..Panel::default()
            };
            Figure {
                panels: vec![
                    panel(
                        &format!("identify {}: fit {:.2} %", fit.model, fit.fit_percent),
                        "magnitude (dB)",
                        db(&d.response),
                        db(&fit.model_response),
                    ),
                    panel(
                        "phase (wrapped)",
                        "phase (deg)",
                        deg(&d.response),
                        deg(&fit.model_response),
                    ),
                ],
                width: 1000,
                height: 800,
            }
        }
    }
}

/// A joint fit's figure: each log's data and model, then every log's residuals.
fn joint_figure(fit: &Identification, d: &TimeData) -> Figure {
    let mut panels = vec![];
    let mut residuals = vec![];
    for (i, part) in d.parts().iter().enumerate() {
        let log = d.part(i);
        let model = fit.model_output[part.rows.clone()].to_vec();
        let r: Vec<f64> = log.y.iter().zip(&model).map(|(y, m)| y - m).collect();
        residuals.push(Series::new(format!("log {}", i + 1), log.t.clone(), r));
        panels.push(Panel {
            title: format!(
                "identify {} (joint), log {}: fit {:.2} %",
                fit.model,
                i + 1,
                fit.logs.get(i).map_or(f64::NAN, |l| l.fit_percent)
            ),
            x_label: "t (s)".into(),
            y_label: "y".into(),
            series: vec![
                Series::markers("data", log.t.clone(), log.y),
                Series::new("model", log.t, model),
            ],
            ..Panel::default()
        });
    }
    panels.push(Panel {
        title: "residuals y - y_model".into(),
        x_label: "t (s)".into(),
        y_label: "residual".into(),
        series: residuals,
        ..Panel::default()
    });
    let height = 300 * panels.len() as u32;
    Figure {
        panels,
        width: 1000,
        height,
    }
}
