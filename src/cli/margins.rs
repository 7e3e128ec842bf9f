//! `foadrc margins`: gain, phase and delay margins at every crossing, Ms, Mt, bandwidth and the
//! feedback's noise gain, for the loop broken at the plant input.

use super::args::{parse_controller, to_json, OutputFormat, PointArgs, TEXT_JSON};
use foadrc::analysis::margins::{margins, Margins};
use foadrc::format::number;
use foadrc::output::contract;
use foadrc::{Controller, Result};
use serde_json::json;
use std::fmt::Write;

/// Flags of `margins`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Controller: iadrc, fadrc or ifadrc.
    #[arg(long, value_parser = parse_controller, default_value = "ifadrc")]
    controller: Controller,
    #[command(flatten)]
    point: PointArgs,
    /// Sampling rate (Hz) for the noise gain at the Nyquist frequency pi fs. The margins stay
    /// those of the continuous loop unless --hold is given.
    #[arg(long, allow_negative_numbers = true)]
    fs: Option<f64>,
    /// With --fs: add the zero-order hold's equivalent delay T/2 = 1/(2 fs) to the plant's delay
    /// (the reading `tune` constrains); the certified sampled margins are `stability --fs`'s.
    #[arg(long, requires = "fs")]
    hold: bool,
    /// Output format: text or json.
    #[arg(long, value_enum, default_value_t = OutputFormat::Text)]
    format: OutputFormat,
}

/// Run `margins`.
pub fn run(a: Args) -> Result<String> {
    // For a user plant, the text says which values were defaulted and from what.
    let notes = a.point.notes_for(a.format)?;
    Ok(run_document(a)? + &notes)
}

fn run_document(a: Args) -> Result<String> {
    let format = a.format.require(TEXT_JSON)?;
    let (order, params) = a.point.resolve()?;
    let mut plant = a.point.plant()?;
    let hold = match a.fs {
        Some(fs) if a.hold => {
            let half = 0.5 / fs;
            let tau = plant.delay;
            plant = plant.with_delay(tau + half)?;
            Some(half)
        }
        _ => None,
    };
    let m = margins(a.controller, order, &params, &plant, a.fs)?;
    // The total delay at which the loop is lost: the plant's own plus the margin.
    let critical_delay = m.delay_margin.map(|dm| plant.delay + dm);
    if format == OutputFormat::Json {
        let mut extra = vec![("fs", json!(a.fs)), ("hold", json!(hold))];
        extra.extend(contract::plant_fields(&plant));
        let echo = a.point.echo(a.controller, &order, &params, &extra)?;
        let mut payload = serde_json::to_value(&m)
            .map_err(|e| foadrc::Error::Numerical(format!("JSON output: {e}")))?;
        if let serde_json::Value::Object(o) = &mut payload {
            o.insert("critical_delay".into(), json!(critical_delay));
        }
        return to_json(&contract::document(
            echo,
            &[
                "omega",
                "phase_margin_deg",
                "gain_margin_db",
                "delay_margin",
                "critical_delay",
                "wpc",
                "wgc",
                "omega_ms",
                "omega_mt",
                "bandwidth",
            ],
            payload,
        ));
    }
    let mut out = text(a.controller, &m, plant.delay);
    if let Some(half) = hold {
        out.push_str(&format!(
            "note: with the zero-order hold's T/2 = {} s in the plant's delay (--hold); the certified sampled margins: stability --fs\n",
            number(half)
        ));
    }
    Ok(out)
}

fn text(controller: Controller, m: &Margins, tau: f64) -> String {
    let opt = |v: Option<f64>, unit: &str| {
        v.map(|x| {
            format!(
                "{}{unit}",
                number(foadrc::output::plot::round_significant(x, 6))
            )
        })
        .unwrap_or_else(|| "none".into())
    };
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} loop broken at the plant input (L = G H), closed loop {}",
        controller.name().to_uppercase(),
        m.verdict
    );
    let _ = writeln!(
        out,
        "phase margin {} at {}, gain margin {} at {}, delay margin {}{}",
        opt(m.phase_margin_deg, " deg"),
        opt(m.wgc, " rad/s"),
        match m.gain_margin_withheld {
            Some(_) => "withheld (see the note)".into(),
            None => opt(m.gain_margin_db, " dB"),
        },
        opt(m.wpc, " rad/s"),
        m.delay_margin
            .map(foadrc::format::duration)
            .unwrap_or_else(|| "none".into()),
        match m.delay_margin {
            Some(dm) if tau > 0.0 => format!(
                " beyond the plant's {} (critical delay {} in total)",
                foadrc::format::duration(tau),
                foadrc::format::duration(tau + dm)
            ),
            _ => String::new(),
        }
    );
    let _ = writeln!(
        out,
        "Ms {}{} at {} (sm = 1/Ms = {}), Mt {} at {}, bandwidth (V -> Y, -3 dB) {}",
        opt(Some(m.ms), ""),
        if m.verdict == foadrc::analysis::stability::Verdict::Stable {
            ""
        } else {
            " (not a robustness figure: the loop is unstable)"
        },
        opt(m.omega_ms, " rad/s").replace("none", "a limit"),
        opt(Some(m.sm), ""),
        opt(Some(m.mt), ""),
        opt(m.omega_mt, " rad/s").replace("none", "a limit"),
        opt(m.bandwidth, " rad/s")
    );
    let _ = writeln!(
        out,
        "noise gain |U/Y|: {} as omega -> infinity{}",
        opt(Some(m.noise_gain_hf), ""),
        m.noise_gain_nyquist
            .map(|g| format!(", {} at the Nyquist frequency", opt(Some(g), "")))
            .unwrap_or_default()
    );
    let _ = writeln!(out, "\ngain crossovers (|L| = 1):");
    if m.gain_crossovers.is_empty() {
        let _ = writeln!(out, "  none");
    }
    for c in &m.gain_crossovers {
        let _ = writeln!(
            out,
            "  omega {} rad/s: phase margin {} deg{}",
            number(c.omega),
            number(c.phase_margin_deg),
            c.delay_margin
                .map(|d| format!(", delay margin {} s", number(d)))
                .unwrap_or_default()
        );
    }
    let _ = writeln!(out, "phase crossovers (L real < 0, gain margin <= 60 dB):");
    if m.phase_crossovers.is_empty() {
        let _ = writeln!(out, "  none");
    }
    for c in &m.phase_crossovers {
        let _ = writeln!(
            out,
            "  omega {} rad/s: gain margin {} dB",
            number(c.omega),
            number(c.gain_margin_db)
        );
    }
    for n in &m.notes {
        let _ = writeln!(out, "note: {n}");
    }
    out
}
