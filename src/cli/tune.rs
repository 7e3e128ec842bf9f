//! `foadrc tune`: the `(K, omega_o)` that optimises a step-response or bandwidth objective under
//! robustness limits over an uncertainty box ([`sweep::design`]), or, with `--objective margin`,
//! the one with the largest worst-case sector margin ([`sweep::tune`]).

use super::args::{
    parse_controller, range_arg, to_json, ActuatorArgs, OutputFormat, PointArgs, TEXT_JSON,
};
use super::progress::Progress;
use foadrc::output::contract;
use foadrc::sweep::design::space::{Space, SpaceSearch};
use foadrc::sweep::{
    self, Base, Design, DesignSpec, Limits, Objective, Sampling, TuneResult, UncertaintyBox,
};
use foadrc::{Controller, Result};
use serde_json::json;

/// Flags of `tune`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Controller: iadrc, fadrc, ifadrc, or auto (each of the three designed, the best worst-case
    /// objective kept, the best design per controller shown).
    #[arg(long, value_parser = controller_choice, default_value = "ifadrc")]
    controller: ControllerChoice,
    /// Search the controller's gain estimate b too: LO:HI, or auto (a decade either side of
    /// the default b); the design keeps the best b found (default: b fixed, as --b gives it).
    #[arg(long, allow_hyphen_values = true)]
    b_range: Option<String>,
    /// Search the fractional observers' order mu too: LO:HI inside (0, 2), or auto (0.1:1.9),
    /// for a --plant that does not contain mu (default: mu fixed, as --mu gives it).
    #[arg(long)]
    mu_range: Option<String>,
    /// An uncertain parameter: NAME=LO:HI (NAME: mu a0 b0 b delay, or a named parameter of --plant), e.g. b0=0.5:2 (repeatable).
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
    /// What to optimise, worst case over the box: settling (2 % settling time of the sampled
    /// step), bandwidth (closed-loop V -> Y), itae, rejection (IAE of y after a unit load step at
    /// the plant input, sampled loop), or margin (the largest sector margin alone, no limits).
    #[arg(long, default_value = "settling")]
    objective: String,
    /// Largest peak |u| of the sampled unit step at every box point (the way to respect the
    /// actuator; "none", the default: not constrained).
    #[arg(long, default_value = "none", value_parser = limit_arg, allow_negative_numbers = true)]
    max_effort: Limit,
    /// Largest overshoot (percent) of the sampled unit step at every box point.
    #[arg(long, default_value = "none", value_parser = limit_arg, allow_negative_numbers = true)]
    max_overshoot: Limit,
    /// Largest undershoot (percent, the initial wrong-way excursion) at every box point.
    #[arg(long, default_value = "none", value_parser = limit_arg, allow_negative_numbers = true)]
    max_undershoot: Limit,
    /// The actuator's limits in every simulated run: the design is made with them in the loop
    /// (the observer fed the applied u); the margins and verdicts stay linear, limits inactive.
    #[command(flatten)]
    actuator: ActuatorArgs,
    /// Largest peak sensitivity Ms at every box point ("none": not constrained).
    #[arg(long, default_value = "1.6", value_parser = limit_arg, allow_negative_numbers = true)]
    max_ms: Limit,
    /// Smallest phase margin (degrees) at every box point ("none": not constrained).
    #[arg(long, default_value = "45", value_parser = limit_arg, allow_negative_numbers = true)]
    min_phase_margin: Limit,
    /// Smallest gain margin (dB) at every box point ("none", the default: reported only, for a
    /// sampled design).
    #[arg(long, default_value = "none", value_parser = limit_arg, allow_negative_numbers = true)]
    min_gain_margin: Limit,
    /// Smallest delay margin (s) at every box point: the extra delay the sampled loop tolerates
    /// (the hold is in it; default 1/fs: one sample of computation latency; "none": not
    /// constrained).
    #[arg(long, value_parser = limit_arg, allow_negative_numbers = true)]
    min_delay_margin: Option<Limit>,
    /// Largest feedback noise gain |U/Y| at the Nyquist frequency (as omega -> infinity with
    /// --continuous) at every box point ("none", the default: reported only).
    #[arg(long, default_value = "none", value_parser = limit_arg, allow_negative_numbers = true)]
    max_noise_gain: Limit,
    /// Sampling rate (Hz) of the sampled loop every box point must run on.
    #[arg(long, default_value_t = 8000.0, allow_negative_numbers = true)]
    fs: f64,
    /// Horizon of the sampled step responses (s) [default: the paper's 0.1 for its plant; for
    /// --plant, 5 times the plant's time scale plus its delay, doubled (at most 3 times) while
    /// the worst-case step does not settle in half of it; stated in the notes].
    #[arg(long, allow_negative_numbers = true)]
    t_end: Option<f64>,
    /// The sampled loop must still behave with omega_o multiplied by this factor.
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    sampled_margin: f64,
    /// No sampled loop: continuous figures only (objective bandwidth), noise gain as omega -> inf.
    #[arg(long)]
    continuous: bool,
    /// Grid points per design axis (log spaced) before the local refinement (default 24 with
    /// --objective margin, 16 otherwise).
    #[arg(long)]
    grid: Option<usize>,
    /// omega_o at which to report the stable K range (default: the best omega_o).
    #[arg(long = "at-omega-o")]
    at_omega_o: Option<f64>,
    #[command(flatten)]
    point: PointArgs,
    /// Output format: text or json.
    #[arg(long, value_enum, default_value_t = OutputFormat::Text)]
    format: OutputFormat,
    /// No progress display on stderr (shown only on a terminal).
    #[arg(long)]
    quiet: bool,
}

/// `--controller`: one controller, or `auto` (all three).
#[derive(Debug, Clone, Copy, PartialEq)]
enum ControllerChoice {
    One(Controller),
    Auto,
}

fn controller_choice(s: &str) -> std::result::Result<ControllerChoice, String> {
    if s == "auto" {
        return Ok(ControllerChoice::Auto);
    }
    parse_controller(s)
        .map(ControllerChoice::One)
        .map_err(|e| format!("{e} (or auto: all three, the best kept)"))
}

/// A search range flag: `LO:HI` or `auto` (`None`: not searched).
fn space_range(
    name: &'static str,
    text: Option<&str>,
    auto: (f64, f64),
) -> Result<Option<(f64, f64)>> {
    match text {
        None => Ok(None),
        Some("auto") => Ok(Some(auto)),
        Some(t) => range_arg(name, t).map(Some),
    }
}

/// A limit flag: a number or `none`.
#[derive(Debug, Clone, Copy)]
struct Limit(Option<f64>);

fn limit_arg(s: &str) -> std::result::Result<Limit, String> {
    if s == "none" {
        return Ok(Limit(None));
    }
    s.parse::<f64>()
        .map(|v| Limit(Some(v)))
        .map_err(|_| format!("'{s}': a number or none"))
}

/// Run `tune`.
pub fn run(a: Args) -> Result<String> {
    let format = a.format.require(TEXT_JSON)?;
    let base = a.point.apply(Base::default())?;
    let uncertainty = UncertaintyBox::parse(&a.uncertain, a.box_points)?;
    if a.objective != "margin" {
        return run_design(a, format, base, uncertainty);
    }
    let step_flags = [
        ("--max-effort", a.max_effort.0.is_some()),
        ("--max-overshoot", a.max_overshoot.0.is_some()),
        ("--max-undershoot", a.max_undershoot.0.is_some()),
        ("--u-max/--u-min/--rate-max", !a.actuator.echo().is_empty()),
    ];
    if let Some((flag, _)) = step_flags.iter().find(|(_, given)| *given) {
        return Err(foadrc::Error::Usage(format!(
            "{flag} applies to the step-response objectives (settling, itae, rejection, bandwidth): --objective margin searches the sector margin alone"
        )));
    }
    let ControllerChoice::One(controller) = a.controller else {
        return Err(foadrc::Error::Usage(
            "--controller auto applies to the step-response objectives (settling, itae, rejection, bandwidth): --objective margin searches one controller's sector margin".into(),
        ));
    };
    if a.b_range.is_some() || a.mu_range.is_some() {
        return Err(foadrc::Error::Usage(
            "--b-range/--mu-range apply to the step-response objectives: --objective margin searches (K, omega_o) alone".into(),
        ));
    }
    let grid = a.grid.unwrap_or(24);
    let t = sweep::tune(
        controller,
        &base,
        &uncertainty,
        range_arg("k_range", &a.k_range)?,
        range_arg("omega_o_range", &a.omega_o_range)?,
        grid,
        a.at_omega_o,
    )?;
    match format {
        OutputFormat::Json => {
            let echo = contract::base_params(
                controller,
                &base,
                &search_echo(
                    &a,
                    &uncertainty,
                    grid,
                    [("at_omega_o", json!(a.at_omega_o))],
                ),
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
        "{}: best K = {:.6}, omega_o = {:.6} rad/s, worst-case margin {:+.6e} rad in s (q x margin; {:+.6e} rad in w) ({} at {})\n",
        t.controller.name().to_uppercase(),
        t.best.k,
        t.best.omega_o,
        t.best.worst_margin_s,
        t.best.worst_margin,
        t.best.worst_verdict,
        point(w)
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

fn run_design(
    a: Args,
    format: OutputFormat,
    base: Base,
    uncertainty: UncertaintyBox,
) -> Result<String> {
    let objective: Objective = a.objective.parse()?;
    if a.at_omega_o.is_some() {
        return Err(foadrc::Error::invalid(
            "at_omega_o",
            a.at_omega_o.unwrap_or_default(),
            "only with --objective margin (the stable K range)",
        ));
    }
    let (t_end, derived) = tune_horizon(&a, &base)?;
    let sampling = (!a.continuous).then_some(Sampling {
        fs: a.fs,
        t_end,
        sampled_margin: a.sampled_margin,
        actuator: a.actuator.actuator()?,
    });
    if a.continuous && !a.actuator.echo().is_empty() {
        return Err(foadrc::Error::Usage(
            "--continuous designs the linear loop: --u-max/--u-min/--rate-max need the sampled loop".into(),
        ));
    }
    let fs = sampling.map(|s| s.fs);
    let defaults = Limits::engineering(fs.filter(|f| f.is_finite() && *f > 0.0));
    let limits = Limits {
        max_ms: a.max_ms.0,
        min_phase_margin: a.min_phase_margin.0,
        min_gain_margin: a.min_gain_margin.0,
        min_delay_margin: a
            .min_delay_margin
            .map_or(defaults.min_delay_margin, |l| l.0),
        max_noise_gain: a.max_noise_gain.0,
        max_effort: a.max_effort.0,
        max_overshoot: a.max_overshoot.0,
        max_undershoot: a.max_undershoot.0,
    };
    let spec = DesignSpec {
        objective,
        limits,
        sampling,
        k_range: range_arg("k_range", &a.k_range)?,
        omega_o_range: range_arg("omega_o_range", &a.omega_o_range)?,
        grid: a.grid.unwrap_or(16),
    };
    let mut spec = spec;
    let recorder = Recorder {
        objective,
        fs: sampling.map(|s| s.fs),
        actuator: &a.actuator,
    };
    recorder.start();
    let (controller, base, searched) =
        search_space(&a, base, &uncertainty, &spec, derived.as_deref(), &recorder)?;
    let mut d = settled_design(
        &a,
        (controller, &recorder),
        &base,
        &uncertainty,
        &mut spec,
        derived,
    )?;
    bound_note(searched.as_ref(), &mut d);
    let sampling = spec.sampling;
    match format {
        OutputFormat::Json => {
            let mut own = vec![
                ("objective", json!(objective)),
                ("limits", json!(limits)),
                ("sampling", json!(sampling)),
            ];
            if let Some(found) = &searched {
                own.push(("controller_search", json!(found.search)));
                own.push(("b_range", json!(a.b_range)));
                own.push(("mu_range", json!(a.mu_range)));
            }
            let echo = contract::base_params(
                controller,
                &base,
                &search_echo(&a, &uncertainty, spec.grid, own),
            )?;
            design_document(echo, &d, searched.as_ref())
        }
        _ => {
            let mut text = searched.as_ref().map(space_text).unwrap_or_default();
            text.push_str(&design_text(&d));
            text.push_str(&design_flags(
                &d,
                &base,
                sampling.map(|s| s.fs),
                &a.actuator,
            ));
            Ok(text)
        }
    }
}

/// The JSON document of a design: `echo` as its `params`, the design, and the search over
/// [`Space`] (`space`) when there was one.
fn design_document(
    echo: serde_json::Value,
    d: &Design,
    searched: Option<&SpaceSearch>,
) -> Result<String> {
    let json_error = |e: serde_json::Error| foadrc::Error::Numerical(format!("JSON output: {e}"));
    let mut payload = serde_json::to_value(d).map_err(json_error)?;
    if let (Some(found), Some(map)) = (searched, payload.as_object_mut()) {
        map.insert(
            "space".into(),
            serde_json::to_value(found).map_err(json_error)?,
        );
    }
    to_json(&contract::document(
        echo,
        &[
            "omega_o",
            "fs",
            "t_end",
            "settling_time",
            "bandwidth",
            "delay_margin",
            "phase_margin_deg",
        ],
        payload,
    ))
}

/// The best design so far of the running search: its cost (smaller is better) and what an
/// interrupted `tune` prints ([`interrupted`]).
static BEST_SO_FAR: std::sync::Mutex<Option<(f64, String)>> = std::sync::Mutex::new(None);

fn best_so_far() -> std::sync::MutexGuard<'static, Option<(f64, String)>> {
    BEST_SO_FAR.lock().unwrap_or_else(|e| e.into_inner())
}

/// What an interrupted `tune` prints: the best design its search had found (feasible at the
/// box points it was evaluated at, not refined to the end nor certified), or that it had none.
/// `None` when no search ran.
pub fn interrupted() -> Option<String> {
    best_so_far().as_ref().map(|(_, text)| text.clone())
}

/// Where a search's best designs are recorded for [`interrupted`].
struct Recorder<'a> {
    objective: Objective,
    fs: Option<f64>,
    actuator: &'a ActuatorArgs,
}

impl Recorder<'_> {
    fn start(&self) {
        *best_so_far() = Some((
            f64::INFINITY,
            "interrupted: no design meeting every limit found yet".into(),
        ));
    }

    fn record(&self, stage: sweep::Stage, controller: Controller, base: &Base) {
        let sweep::Stage::Best {
            k,
            omega_o,
            objective_value,
        } = stage
        else {
            return;
        };
        let cost = self.objective.cost(objective_value);
        let mut best = best_so_far();
        if best.as_ref().is_some_and(|(c, _)| *c <= cost) {
            return;
        }
        *best = Some((
            cost,
            format!(
                "interrupted: the best design found so far ({}, worst-case {} {} {} at the box points; the search not finished, the design not certified):\n{}",
                controller.name(),
                self.objective.name(),
                foadrc::format::significant(objective_value, 6),
                self.objective.unit(),
                flags_line(controller, base, k, omega_o, self.fs, self.actuator).trim_end()
            ),
        ));
    }
}

/// The line that carries the whole design to `simulate`, `margins`, `stability` and `export`:
/// controller, `mu`, `b`, `K`, `omega_o` (full precision: the printed six decimals would be
/// another design), the rate and the actuator's limits; `mu` and `b` the nominal ones (an
/// uncertain `b` is the estimate's spread, the design keeps its nominal value). The plant flags
/// are the user's own.
fn design_flags(d: &Design, base: &Base, fs: Option<f64>, actuator: &ActuatorArgs) -> String {
    flags_line(d.controller, base, d.k, d.omega_o, fs, actuator)
}

/// [`design_flags`] of a controller, base, `K` and `omega_o`.
fn flags_line(
    controller: Controller,
    base: &Base,
    k: f64,
    omega_o: f64,
    fs: Option<f64>,
    actuator: &ActuatorArgs,
) -> String {
    let mut s = format!(
        "design: --controller {} --mu {} --b {} --k {} --omega-o {}",
        controller.name(),
        base.mu,
        base.b_value(),
        k,
        omega_o
    );
    if let Some(fs) = fs {
        s.push_str(&format!(" --fs {fs}"));
    }
    for (flag, value) in [
        ("--u-max", actuator.u_max),
        ("--u-min", actuator.u_min),
        ("--rate-max", actuator.rate_max),
    ] {
        if let Some(v) = value {
            s.push_str(&format!(" {flag} {v}"));
        }
    }
    s.push('\n');
    s
}

/// The horizon of the sampled runs: `--t-end`, the paper's 0.1 s for its plant, or (a user
/// plant) 5 times the plant's time scale plus its delay, with the sentence that says so.
fn tune_horizon(a: &Args, base: &Base) -> Result<(f64, Option<String>)> {
    if let Some(t) = a.t_end {
        return Ok((t, None));
    }
    let plant = base.plant()?;
    if plant.is_paper() {
        return Ok((0.1, None));
    }
    let params = base.params()?;
    let tau = foadrc::analysis::simulate::plant_time_scale(&plant, base.mu, params.a0, params.b0);
    Ok(match tau {
        Some(tau) => {
            let t = foadrc::format::significant(5.0 * tau + plant.delay, 2)
                .parse::<f64>()
                .unwrap_or(5.0 * tau + plant.delay);
            (
                t,
                Some(format!(
                    "5 times the plant's time scale {}{}",
                    foadrc::format::duration(tau),
                    if plant.delay > 0.0 {
                        " plus its delay"
                    } else {
                        ""
                    }
                )),
            )
        }
        None => (
            0.1,
            Some("the paper's 0.1 s (the plant has no time scale)".into()),
        ),
    })
}

/// The certified design; with a derived horizon, the horizon doubled (at most 3 times) while the
/// worst-case step does not settle within half of it. A design no step of which settles within
/// the horizon is refused, with the reason.
fn settled_design(
    a: &Args,
    (controller, recorder): (Controller, &Recorder),
    base: &Base,
    uncertainty: &UncertaintyBox,
    spec: &mut DesignSpec,
    derived: Option<String>,
) -> Result<Design> {
    let bar = progress_bar(!a.quiet);
    let d = settled(spec, derived.as_deref(), &|spec| {
        sweep::certified_design_with(controller, base, uncertainty, spec, &|stage| {
            recorder.record(stage, controller, base);
            show(&bar, stage)
        })
    });
    bar.finish();
    d
}

/// `design` on `spec`, the horizon doubled as [`settled_design`] says (`derived`: why it was
/// derived; `None`: given, never doubled).
fn settled(
    spec: &mut DesignSpec,
    derived: Option<&str>,
    design: &dyn Fn(&DesignSpec) -> Result<Design>,
) -> Result<Design> {
    let mut doublings = 0;
    loop {
        let d = design(spec);
        let Some(sampling) = spec.sampling.as_mut() else {
            return d;
        };
        let mut d = d?;
        let t_end = sampling.t_end;
        let settled = d.objective != Objective::Settling || d.objective_value <= 0.5 * t_end;
        if settled || derived.is_none() || doublings == 3 {
            if let Some(why) = derived {
                let extended = if doublings > 0 {
                    format!(", doubled {doublings} time(s) for the worst-case step to settle in half of it")
                } else {
                    String::new()
                };
                d.notes.push(format!(
                    "t_end defaulted to {}: {why}{extended}",
                    foadrc::format::duration(t_end)
                ));
            }
            if d.objective == Objective::Settling && !d.objective_value.is_finite() {
                return Err(foadrc::Error::invalid(
                    "t_end",
                    t_end,
                    "a horizon within which the worst-case step of some design settles (none of the designs found settles within it: a longer t_end, a finer grid, or wider k_range and omega_o_range)",
                ));
            }
            if !settled {
                d.notes.push(format!(
                    "the worst-case step settles at {} of a {} horizon: a longer --t-end would show whether it stays settled",
                    foadrc::format::duration(d.objective_value),
                    foadrc::format::duration(t_end)
                ));
            }
            return Ok(d);
        }
        sampling.t_end = 2.0 * t_end;
        doublings += 1;
    }
}

/// The progress of `tune` on stderr (a bar on a terminal, lines every few seconds off one).
fn progress_bar(show: bool) -> Progress {
    Progress::new("tune", show, "tune {bar:30} {pos}/{len} {msg}, {elapsed}")
}

fn show(bar: &Progress, stage: sweep::Stage) {
    match stage {
        sweep::Stage::Grid { done, total } => {
            bar.set_length(total);
            bar.set_position(done);
            bar.set_message("grid designs");
        }
        sweep::Stage::Refine { evaluations } => {
            bar.set_message(format!("grid done; compass search, {evaluations} designs"))
        }
        sweep::Stage::Neighbours => bar.set_message("the design over the box and its neighbours"),
        sweep::Stage::Proof { round } => {
            bar.set_message(format!("proof over the box (round {})", round + 1))
        }
        sweep::Stage::Best { .. } => {}
    }
}

/// The search's part of the `params` echo (box and ranges), then the mode's own entries.
fn search_echo<'a>(
    a: &Args,
    uncertainty: &UncertaintyBox,
    grid: usize,
    own: impl IntoIterator<Item = (&'a str, serde_json::Value)>,
) -> Vec<(&'a str, serde_json::Value)> {
    let mut v = vec![
        ("uncertain", json!(uncertainty.ranges)),
        ("box_points", json!(a.box_points)),
        ("k_range", json!(a.k_range)),
        ("omega_o_range", json!(a.omega_o_range)),
        ("grid", json!(grid)),
    ];
    v.extend(own);
    v
}

/// The controller, `b` and `mu` to design with: as given, or the best of the search over
/// [`Space`] that `--controller auto`, `--b-range`, `--mu-range` ask for (with it).
fn search_space(
    a: &Args,
    base: Base,
    uncertainty: &UncertaintyBox,
    spec: &DesignSpec,
    derived: Option<&str>,
    recorder: &Recorder,
) -> Result<(Controller, Base, Option<SpaceSearch>)> {
    let b = space_range("b_range", a.b_range.as_deref(), Space::b_auto(&base))?;
    let mu = space_range("mu_range", a.mu_range.as_deref(), Space::MU_AUTO)?;
    let controllers = match a.controller {
        ControllerChoice::One(c) if b.is_none() && mu.is_none() => return Ok((c, base, None)),
        ControllerChoice::One(c) => vec![c],
        ControllerChoice::Auto => vec![Controller::Iadrc, Controller::Fadrc, Controller::Ifadrc],
    };
    let space = Space { controllers, b, mu };
    let bar = progress_bar(!a.quiet);
    // Each point designed as the design kept will be (its horizon doubled alike), uncertified.
    let design_at = |controller: Controller, at: &Base| {
        let mut spec = spec.clone();
        settled(&mut spec, derived, &|spec| {
            sweep::design_with(controller, at, uncertainty, spec, &|stage| {
                recorder.record(stage, controller, at)
            })
        })
    };
    let found =
        sweep::design::space::search_space_with(&base, uncertainty, &space, &design_at, &|stage| {
            bar.set_message(format!(
                "{}: point {} of the (b, mu) search",
                stage.controller.name(),
                stage.done
            ))
        });
    bar.finish();
    let found = found?;
    let chosen = found.rows[found.chosen].controller;
    Ok((chosen, found.chosen_base(&base), Some(found)))
}

/// The design kept, with the note that it sits on a bound of the `(b, mu)` search.
fn bound_note(found: Option<&SpaceSearch>, d: &mut Design) {
    let Some(row) = found.map(|f| &f.rows[f.chosen]) else {
        return;
    };
    for bound in &row.at_bound {
        d.notes.push(format!(
            "the design's {} sits on the search's bound {bound}: a wider --{}-range may do better",
            if bound.starts_with("b_") { "b" } else { "mu" },
            if bound.starts_with("b_") { "b" } else { "mu" },
        ));
        d.active.push(bound.clone());
    }
}

/// The table of the search over [`Space`]: every controller's best design, the one kept.
fn space_text(found: &SpaceSearch) -> String {
    let mut s = String::from(
        "controller  b             mu     K             omega_o        worst-case objective  points\n",
    );
    for (i, r) in found.rows.iter().enumerate() {
        let mu = r.mu.map_or("-".to_string(), |m| format!("{m}"));
        let (k, w, value) = match &r.design {
            Some(d) => (
                num(d.k),
                num(d.omega_o),
                format!("{} {}", num(d.objective_value), d.objective.unit()),
            ),
            None => (
                "-".into(),
                "-".into(),
                format!("none: {}", r.error.as_deref().unwrap_or("")),
            ),
        };
        s.push_str(&format!(
            "{:<11} {:<13} {:<6} {:<13} {:<14} {:<21} {}{}{}\n",
            r.controller.name(),
            num(r.b),
            mu,
            k,
            w,
            value,
            r.points,
            if r.at_bound.is_empty() {
                String::new()
            } else {
                format!("  (on {})", r.at_bound.join(", "))
            },
            if i == found.chosen { "  (kept)" } else { "" }
        ));
    }
    s.push_str(&format!("controller search: {}\n", found.search));
    s.push_str("the design kept, certified over the box:\n");
    s
}

fn design_text(d: &Design) -> String {
    // The load's IAE is small (a fast loop: ~1e-5); the others keep their six decimals.
    let value = match d.objective {
        Objective::Rejection => foadrc::format::significant(d.objective_value, 4),
        _ => format!("{:.6}", d.objective_value),
    };
    let mut s = format!(
        "{}: K = {:.6}, omega_o = {:.6} rad/s; worst-case {} {value} {} (at {})\n",
        d.controller.name().to_uppercase(),
        d.k,
        d.omega_o,
        d.objective.name(),
        d.objective.unit(),
        point(&d.objective_at),
    );
    s.push_str(
        "constraint          limit        worst at box points  slack     proof                    where\n",
    );
    for c in &d.constraints {
        let limit = c
            .limit
            .map_or("-".to_string(), |l| format!("{} {}", c.sense, num(l)));
        let worst = c.worst.map_or("inf".to_string(), |w| {
            if c.name == "load_peak" && w.abs() < 1e-3 {
                foadrc::format::significant(w, 4)
            } else {
                num(w)
            }
        });
        let slack = c
            .slack
            .map_or("-".to_string(), |x| format!("{:+.1}%", 100.0 * x));
        s.push_str(&format!(
            "{:<19} {:<12} {:<20} {:<9} {:<24} {}{}\n",
            c.name,
            limit,
            worst,
            slack,
            c.proof,
            point(&c.at),
            if c.active { "  (active)" } else { "" }
        ));
    }
    s.push_str(&format!(
        "active: {}\n",
        if d.active.is_empty() {
            "none".to_string()
        } else {
            d.active.join(", ")
        }
    ));
    for n in &d.notes {
        s.push_str(&format!("note: {n}\n"));
    }
    s.push_str(&format!("search: {}\n", d.search));
    s.push_str(&format!("({} designs evaluated)\n", d.evaluations));
    s
}

fn num(x: f64) -> String {
    format!("{x:.6}")
        .trim_end_matches('0')
        .trim_end_matches('.')
        .to_string()
}

fn point(b: &Base) -> String {
    b.describe()
}
