//! `foadrc figures`: the paper's figures as CSV, PNG and SVG, with their tables.

use clap::ValueEnum;
use foadrc::output::figures::{self, FigureFiles};
use foadrc::paper::verification;
use foadrc::Result;
use std::fmt::Write;
use std::path::PathBuf;

/// Figure sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FigureSet {
    /// Fig. 4-14.
    All,
    /// Fig. 4-9.
    Frequency,
    /// Fig. 10: the roots at the paper's parameters and the root locus over K.
    Roots,
    /// Fig. 11-14.
    Time,
}

/// Flags of `figures`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output directory.
    #[arg(long, default_value = "reports/figures")]
    out: PathBuf,
    /// Which figures.
    #[arg(long, value_enum, default_value_t = FigureSet::All)]
    only: FigureSet,
}

/// Run `figures`.
pub fn run(a: Args) -> Result<String> {
    let mut files: Vec<FigureFiles> = Vec::new();
    let mut text = String::new();
    let wants = |set: FigureSet| a.only == FigureSet::All || a.only == set;
    if wants(FigureSet::Frequency) {
        files.extend(figures::frequency_figures(&a.out)?);
    }
    if wants(FigureSet::Roots) {
        files.extend(figures::root_figures(&a.out)?);
    }
    if wants(FigureSet::Time) {
        let (f, metrics) = figures::time_figures(&a.out)?;
        files.extend(f);
        metrics_table(&mut text, &metrics);
        verification_tables(&mut text)?;
    }
    let list: String = files
        .iter()
        .map(|f| {
            format!(
                "{}: {}/{{{}, {}, {}}}\n",
                f.id,
                a.out.display(),
                f.csv,
                f.png,
                f.svg
            )
        })
        .collect();
    Ok(list + &text)
}

fn metrics_table(text: &mut String, metrics: &[figures::CurveMetrics]) {
    let _ = writeln!(
        text,
        "{:<12} {:<58} {:>10} {:>10} {:>11} {:>10}",
        "figure", "curve", "rise (s)", "settle (s)", "overshoot %", "ss error"
    );
    let opt = |v: Option<f64>| v.map(|x| format!("{x:.5}")).unwrap_or_else(|| "-".into());
    for m in metrics {
        let overshoot = if m.metrics.peak_abs > 10.0 {
            "diverges".to_string()
        } else {
            format!("{:.3}", m.metrics.overshoot_percent)
        };
        let _ = writeln!(
            text,
            "{:<12} {:<58} {:>10} {:>10} {:>11} {:>10.2e}",
            m.figure,
            m.label,
            opt(m.metrics.rise_time),
            opt(m.metrics.settling_time),
            overshoot,
            m.metrics.steady_state_error
        );
    }
}

fn verification_tables(text: &mut String) -> Result<()> {
    text.push_str("\nsampled (GL) vs continuous closed loop, max |y - y_c| over 40 ms:\n");
    for r in verification::convergence_table()? {
        let gaps: Vec<String> =
            r.fs.iter()
                .zip(&r.gap)
                .map(|(f, g)| format!("{:.0} kHz {g:.2e}", f / 1000.0))
                .collect();
        let orders: Vec<String> = r.order.iter().map(|o| format!("{o:.2}")).collect();
        let _ = writeln!(
            text,
            "  {:<7} {}  observed order {}",
            r.controller.name(),
            gaps.join(", "),
            orders.join(", ")
        );
    }
    text.push_str("\nstability verdict vs simulated behaviour (4 s; |y - v| over 50-60 % -> 90-100 % of the horizon):\n");
    for r in verification::behaviour_table()? {
        let _ = writeln!(
            text,
            "  {:<7} {:<58} {:<9} margin {:+.3e}  32 kHz {:.2e} -> {:.2e}  8 kHz {:.2e} -> {:.2e}  {}{}",
            r.controller.name(), r.case, r.verdict.to_string(), r.margin.unwrap_or(f64::NAN),
            r.envelope_32k.0, r.envelope_32k.1, r.envelope_8k.0, r.envelope_8k.1,
            if r.agrees { "agrees" } else { "DISAGREES" },
            if r.sampling_finding { "; finding: the 8 kHz loop behaves differently" } else { "" }
        );
    }
    Ok(())
}
