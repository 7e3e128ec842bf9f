//! `foadrc robust`: stability (and `Ms`) proven over a box of plant parameters, or refuted with
//! a certified-unstable point ([`foadrc::analysis::robust`]).

use super::args::{parse_controller, to_json, OutputFormat, PointArgs, TEXT_JSON};
use foadrc::analysis::robust::{
    BoxPoint, DelayMarginProof, Growth, PhaseMarginProof, Range, RobustLoop, RobustOptions,
    RobustReport, RobustVerdict, DEFAULT_MAX_CELLS,
};
use foadrc::format::number;
use foadrc::model::plant::PlantTemplate;
use foadrc::output::contract;
use foadrc::{Controller, Error, Result};
use serde_json::json;
use std::fmt::Write;

/// Flags of `robust`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Controller: iadrc, fadrc or ifadrc.
    #[arg(long, value_parser = parse_controller, default_value = "ifadrc")]
    controller: Controller,
    #[command(flatten)]
    point: PointArgs,
    /// An uncertain range NAME=LO:HI (repeat): a0, b0, delay, a named plant parameter
    /// (coefficient or exponent), or the controller's b (a gain-estimate mismatch).
    #[arg(long, required = true, allow_hyphen_values = true)]
    uncertain: Vec<String>,
    /// Also prove |S(j omega)| <= MS on the whole box (and bound Ms over it).
    #[arg(long, allow_negative_numbers = true)]
    max_ms: Option<f64>,
    /// Also prove phase margin >= DEG degrees at every point of the box, or give a point below.
    #[arg(long, allow_negative_numbers = true)]
    min_phase_margin: Option<f64>,
    /// Also prove delay margin >= T seconds at every point of the box (the box's delay widened
    /// by T), or give a plant of the box whose margin is at most T.
    #[arg(long, allow_negative_numbers = true)]
    min_delay_margin: Option<f64>,
    /// Budget of cells before the verdict is `undecided`.
    #[arg(long, default_value_t = DEFAULT_MAX_CELLS)]
    max_cells: usize,
    /// The largest scaling r of the box about its nominal point that is still proven.
    #[arg(long)]
    grow: bool,
    /// Output format: text or json.
    #[arg(long, value_enum, default_value_t = OutputFormat::Text)]
    format: OutputFormat,
}

/// The loop of the flags.
pub fn robust_loop(
    controller: Controller,
    point: &PointArgs,
    uncertain: &[String],
) -> Result<RobustLoop> {
    let (order, params) = point.resolve()?;
    let text = point
        .plant
        .clone()
        .unwrap_or_else(|| foadrc::model::DEFAULT_PLANT.to_string());
    let plant = PlantTemplate::parse(&text)?;
    let values = point.plant_values()?;
    for name in values.keys() {
        if plant.index(name).is_none() {
            // The same message as every other command's.
            plant.instantiate(&values)?;
        }
    }
    let delay = point.delay.unwrap_or(0.0);
    if !(delay.is_finite() && delay >= 0.0) {
        return Err(Error::invalid(
            "delay",
            delay,
            "a finite delay >= 0 (seconds)",
        ));
    }
    Ok(RobustLoop {
        controller,
        order,
        params,
        plant,
        values,
        delay,
        ranges: uncertain
            .iter()
            .map(|u| Range::parse(u))
            .collect::<Result<_>>()?,
        q_max: point.q_max(),
    })
}

/// Run `robust`.
pub fn run(a: Args) -> Result<String> {
    // For a user plant, the text says which values were defaulted and from what.
    let notes = a.point.notes_for(a.format)?;
    Ok(run_document(a)? + &notes)
}

fn run_document(a: Args) -> Result<String> {
    let format = a.format.require(TEXT_JSON)?;
    let lp = robust_loop(a.controller, &a.point, &a.uncertain)?;
    let opts = RobustOptions {
        max_cells: a.max_cells,
        max_ms: a.max_ms,
        ..RobustOptions::default()
    };
    let report = lp.prove(&opts)?;
    let growth = if a.grow { Some(lp.grow(&opts)?) } else { None };
    let phase_margin = match a.min_phase_margin {
        Some(deg) => Some(lp.prove_phase_margin(deg, &opts)?),
        None => None,
    };
    let delay_margin = match a.min_delay_margin {
        Some(t) => Some(lp.prove_delay_margin(t, &opts)?),
        None => None,
    };
    if format == OutputFormat::Json {
        let mut extra = vec![
            (
                "plant",
                json!(a
                    .point
                    .plant
                    .clone()
                    .unwrap_or_else(|| foadrc::model::DEFAULT_PLANT.into())),
            ),
            ("delay", json!(lp.delay)),
            ("plant_params", json!(lp.values)),
            ("uncertain", json!(lp.ranges)),
            ("max_ms", json!(a.max_ms)),
            ("min_phase_margin", json!(a.min_phase_margin)),
            ("min_delay_margin", json!(a.min_delay_margin)),
            ("max_cells", json!(a.max_cells)),
        ];
        extra.push(("grow", json!(a.grow)));
        let echo = a.point.echo(a.controller, &lp.order, &lp.params, &extra)?;
        let mut payload = serde_json::to_value(&report)
            .map_err(|e| Error::Numerical(format!("JSON output: {e}")))?;
        if let (Some(g), serde_json::Value::Object(m)) = (&growth, &mut payload) {
            m.insert(
                "growth".into(),
                serde_json::to_value(g)
                    .map_err(|e| Error::Numerical(format!("JSON output: {e}")))?,
            );
        }
        if let (Some(p), serde_json::Value::Object(m)) = (&phase_margin, &mut payload) {
            m.insert(
                "phase_margin".into(),
                serde_json::to_value(p)
                    .map_err(|e| Error::Numerical(format!("JSON output: {e}")))?,
            );
        }
        if let (Some(d), serde_json::Value::Object(m)) = (&delay_margin, &mut payload) {
            m.insert(
                "delay_margin".into(),
                serde_json::to_value(d)
                    .map_err(|e| Error::Numerical(format!("JSON output: {e}")))?,
            );
        }
        return to_json(&contract::document(echo, &["omega", "omega_max"], payload));
    }
    let mut out = text(&lp, &report, growth.as_ref());
    if let Some(p) = &phase_margin {
        out.push_str(&phase_margin_text(p));
    }
    if let Some(d) = &delay_margin {
        out.push_str(&delay_margin_text(d));
    }
    Ok(out)
}

fn phase_margin_text(p: &PhaseMarginProof) -> String {
    let limit = number(p.limit);
    match p.verdict {
        RobustVerdict::RobustlyStable => format!(
            "phase margin >= {limit} deg: proven at every point of the box ({} cells)\n",
            p.cells
        ),
        RobustVerdict::NotRobustlyStable => format!(
            "phase margin >= {limit} deg: violated at {} ({})\n",
            p.counterexample
                .as_ref()
                .map(point_text)
                .unwrap_or_default(),
            p.phase_margin_deg
                .map(|pm| format!("phase margin {} deg there", short(pm)))
                .unwrap_or_else(|| "the loop is unstable there".into())
        ),
        RobustVerdict::Undecided => format!(
            "phase margin >= {limit} deg: undecided after {} cells ({})\n",
            p.cells,
            p.notes.join("; ")
        ),
    }
}

fn delay_margin_text(d: &DelayMarginProof) -> String {
    let limit = number(d.limit);
    let range = format!(
        "total delays {} to {} s",
        short(d.delay_range.0),
        short(d.delay_range.1)
    );
    match d.verdict {
        RobustVerdict::RobustlyStable => format!(
            "delay margin >= {limit} s: proven at every point of the box (stable for all {range}, {} cells)\n",
            d.cells
        ),
        RobustVerdict::NotRobustlyStable => format!(
            "delay margin >= {limit} s: violated; certified unstable at {} (so a plant of the box has delay margin <= {} s)\n",
            d.counterexample
                .as_ref()
                .map(|c| point_text(&c.point))
                .unwrap_or_default(),
            short(d.margin_at_most.unwrap_or(d.limit))
        ),
        RobustVerdict::Undecided => format!(
            "delay margin >= {limit} s: undecided after {} cells over {range}{}\n",
            d.cells,
            if d.notes.is_empty() {
                String::new()
            } else {
                format!(" ({})", d.notes.join("; "))
            }
        ),
    }
}

fn point_text(p: &BoxPoint) -> String {
    p.values
        .iter()
        .map(|(n, v)| format!("{n} = {}", short(*v)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Six significant digits; `inf` (an unbounded figure) and `NaN` spelled out, never empty.
fn short(x: f64) -> String {
    if x.is_finite() {
        number(foadrc::output::plot::round_significant(x, 6))
    } else {
        format!("{x}")
    }
}

fn ranges_text(lp: &RobustLoop) -> String {
    lp.ranges
        .iter()
        .map(|r| format!("{} in [{}, {}]", r.param.name(), number(r.lo), number(r.hi)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The first line: the loop, the `mu = p/q` every verdict is for (when the typed one was
/// rounded), the plant and the box.
fn header(lp: &RobustLoop) -> String {
    let rounded = if lp.order.error > 0.0 {
        format!(
            " with mu = {}/{} (typed {}, |mu - p/q| = {:.2e})",
            lp.order.p, lp.order.q, lp.order.mu, lp.order.error
        )
    } else {
        String::new()
    };
    let delay = if lp.delay > 0.0 {
        format!(" with delay {} s", number(lp.delay))
    } else {
        String::new()
    };
    format!(
        "{}{rounded} on {}{delay}, K = {}, omega_o = {} rad/s, over {}:",
        lp.controller.name().to_uppercase(),
        lp.plant.text,
        number(lp.params.k),
        number(0.5 * lp.params.beta1),
        ranges_text(lp)
    )
}

fn text(lp: &RobustLoop, r: &RobustReport, growth: Option<&Growth>) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "{}", header(lp));
    match r.verdict {
        RobustVerdict::RobustlyStable => {
            let _ = writeln!(
                out,
                "robustly stable: proven for every point of the box (f(j omega) != 0 on 0 <= omega <= {} rad/s by interval branch and bound, {} cells; the leading terms dominate beyond)",
                number(r.omega_max.unwrap_or(f64::NAN)),
                r.cells
            );
        }
        RobustVerdict::NotRobustlyStable => {
            let c = r.counterexample.as_ref();
            let _ = writeln!(
                out,
                "not robustly stable: certified unstable at {} ({} root(s) in the unstable region)",
                c.map(|c| point_text(&c.point)).unwrap_or_default(),
                c.map(|c| c.verdict.unstable_count).unwrap_or(0)
            );
        }
        RobustVerdict::Undecided => {
            let _ = writeln!(out, "undecided after {} cells:", r.cells);
            for c in &r.open_cells {
                let ranges: Vec<String> = c
                    .ranges
                    .iter()
                    .map(|(n, lo, hi)| format!("{n} in [{}, {}]", short(*lo), short(*hi)))
                    .collect();
                let _ = writeln!(
                    out,
                    "  omega in [{}, {}] rad/s, {}: {}",
                    short(c.omega.0),
                    short(c.omega.1),
                    ranges.join(", "),
                    c.why
                );
            }
        }
    }
    let _ = writeln!(
        out,
        "nominal point {}: {}{}",
        point_text(&r.nominal),
        r.nominal_verdict.verdict,
        if r.nominal_verdict.certified {
            " (certified)"
        } else {
            " (not certified)"
        }
    );
    if let Some(ms) = &r.ms {
        let limit = match (ms.limit, ms.proven) {
            (Some(l), Some(true)) => format!("; limit {}: proven over the box", number(l)),
            (Some(l), _) if ms.attained > l => {
                format!("; limit {}: violated at that point", number(l))
            }
            (Some(l), _) => format!("; limit {}: not proven (gap)", number(l)),
            _ => String::new(),
        };
        let _ = writeln!(
            out,
            "Ms over the box <= {} (certified); {} attained at omega = {} rad/s, {}{limit}",
            short(ms.upper),
            short(ms.attained),
            short(ms.at_omega),
            point_text(&ms.at)
        );
    }
    if let Some(g) = growth {
        match g.r {
            Some(rr) if g.capped => {
                let _ = writeln!(
                    out,
                    "grow: proven up to r = {} (the search's cap)",
                    number(rr)
                );
            }
            Some(rr) => {
                let beyond = g
                    .beyond
                    .as_ref()
                    .map(|b| match &b.counterexample {
                        Some(c) => format!(
                            "; just beyond, certified unstable at {}",
                            point_text(&c.point)
                        ),
                        None => format!("; just beyond: {}", b.verdict),
                    })
                    .unwrap_or_default();
                let _ = writeln!(
                    out,
                    "grow: stable for all plants within r = {} of the stated ranges about the nominal point ({} proofs){beyond}",
                    short(rr),
                    g.proofs
                );
            }
            None => {
                let _ = writeln!(out, "grow: not even the nominal point is proven stable");
            }
        }
    }
    for n in &r.notes {
        let _ = writeln!(out, "note: {n}");
    }
    out
}
