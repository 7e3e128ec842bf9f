//! Choose K and omega_o for a plant whose gain b0 is known only within +-50 %.
//!
//! Plant: the unstable fractional plant `b0 / (s^0.8 - 10)` with `b0` anywhere in `[0.5, 1.5]`;
//! the controller is built for the nominal `b = 1` and runs at 8 kHz. The procedure:
//!
//! 1. K from the speed requirement: with the disturbance compensated the loop is `K / (s + K)`,
//!    whose 2 % settling time is `3.9 / K`; a 30 ms target gives `K = 130`.
//! 2. omega_o from robustness: on a grid `omega_o = 2K .. 40K`, the worst-case stability margin
//!    over the b0 range (continuous loop, certified roots) and the worst sampled step response at
//!    8 kHz (the continuous margin does not see the sampling: large omega_o T diverges).
//! 3. The chosen design's stable K interval at every b0 (critical values by bisection), and the
//!    library's own optimiser (`tune`) for comparison: it maximises the margin alone and so picks a
//!    slow loop, which is why step 2 also looks at the step response.
//!
//! Run: `cargo run --release --example choose_gains [ifadrc|iadrc|fadrc]`
use foadrc::analysis::simulate::{simulate, SimConfig};
use foadrc::analysis::stability::{analyze, Verdict};
use foadrc::sweep::{boundaries, tune, Base, Param, UncertaintyBox};
use foadrc::{Controller, Order, Params};

const FS: f64 = 8000.0;
const B0_RANGE: [f64; 3] = [0.5, 1.0, 1.5];

/// Worst case over the b0 range: (margin, settling time, overshoot), infinite when not settling.
fn worst_case(
    controller: Controller,
    k: f64,
    omega_o: f64,
) -> Result<(f64, f64, f64), foadrc::Error> {
    let order = Order::parse("0.8")?;
    let mut worst = (f64::INFINITY, 0.0f64, 0.0f64);
    for b0 in B0_RANGE {
        let params = Params::with_omega_o(-10.0, b0, 1.0, k, omega_o);
        let report = analyze(controller, order, &params)?;
        let margin = match report.verdict {
            Verdict::Stable => report.margin.unwrap_or(f64::NEG_INFINITY),
            _ => report.margin.unwrap_or(f64::NEG_INFINITY).min(0.0),
        };
        let mut cfg = SimConfig::paper(controller);
        cfg.params = params;
        cfg.fs = FS;
        cfg.t_end = 0.3;
        let m = simulate(&cfg)?.metrics;
        let settle = match m.settling_time {
            Some(t) if m.peak_abs < 10.0 => t,
            _ => f64::INFINITY,
        };
        worst = (
            worst.0.min(margin),
            worst.1.max(settle),
            worst.2.max(m.overshoot_percent.min(1e6)),
        );
    }
    Ok(worst)
}

fn main() {
    // Errors as a user reads them (the parameter and its accepted range), not as a Debug dump.
    if let Err(e) = run(std::env::args().nth(1)) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

/// Returns the chosen `(omega_o, worst-case margin)` for `K`, or `None` when no grid point works.
fn run(controller: Option<String>) -> Result<Option<(f64, f64)>, foadrc::Error> {
    let controller: Controller = controller.unwrap_or_else(|| "ifadrc".into()).parse()?;
    let settling_target: f64 = 0.030;
    let k = (3.9 / settling_target).round();
    println!("{controller}, plant b0/(s^0.8 - 10), b0 in [0.5, 1.5], b = 1, {FS} Hz");
    println!("step 1: K = 3.9 / {settling_target} s = {k}");
    println!("step 2: omega_o     worst margin (rad)  worst settling (ms)  worst overshoot (%)");
    let mut best: Option<(f64, (f64, f64, f64))> = None;
    for i in 0..=12 {
        let omega_o = 2.0 * k * 20f64.powf(i as f64 / 12.0);
        let w = worst_case(controller, k, omega_o)?;
        let (settle, overshoot) = if w.1.is_finite() {
            (format!("{:.2}", w.1 * 1e3), format!("{:.2}", w.2))
        } else {
            ("never / diverges".into(), "-".into())
        };
        println!(
            "        {omega_o:>8.1}   {:+.4}              {settle:>16}     {overshoot:>10}",
            w.0
        );
        // Acceptable: stable over the box with a margin of at least 0.05 rad; best: fastest
        // worst-case settling, then the larger margin.
        let better = match &best {
            None => true,
            Some((_, b)) => w.1 < b.1 || (w.1 == b.1 && w.0 > b.0),
        };
        if w.0 >= 0.05 && w.1.is_finite() && better {
            best = Some((omega_o, w));
        }
    }
    let Some((omega_o, (margin, settle, overshoot))) = best else {
        println!(
            "no omega_o in the grid keeps the loop stable and settling over the whole b0 range"
        );
        return Ok(None);
    };
    println!(
        "chosen: K = {k}, omega_o = {omega_o:.1} (omega_o T = {:.3}): worst margin {margin:+.4} rad, worst settling {:.2} ms, worst overshoot {overshoot:.2} %",
        omega_o / FS,
        settle * 1e3
    );
    println!("step 3: stable K at omega_o = {omega_o:.1} (continuous loop):");
    for b0 in B0_RANGE {
        let base = Base {
            mu: 0.8,
            a0: -10.0,
            b0,
            b: Some(1.0),
            omega_o,
            ..Base::default()
        };
        let crossings = boundaries(controller, &base, Param::K, 1e-2, 1e6, 300)?;
        let text: Vec<String> = crossings
            .iter()
            .map(|c| {
                format!(
                    "K = {:.4} ({} -> {})",
                    c.critical, c.verdict_below, c.verdict_above
                )
            })
            .collect();
        println!(
            "  b0 = {b0}: {}",
            if text.is_empty() {
                "one verdict over 1e-2..1e6".to_string()
            } else {
                text.join(", ")
            }
        );
    }
    let tuned = tune(
        controller,
        &Base {
            mu: 0.8,
            a0: -10.0,
            b: Some(1.0),
            ..Base::default()
        },
        &UncertaintyBox {
            ranges: vec![(Param::B0, 0.5, 1.5)],
            points: 3,
        },
        (1.0, 2000.0),
        (1.0, 0.25 * FS),
        16,
        Some(omega_o),
    )?;
    println!(
        "for comparison, the margin-only optimum: K = {:.2}, omega_o = {:.1}, worst margin {:+.4} rad",
        tuned.best.k, tuned.best.omega_o, tuned.best.worst_margin
    );
    Ok(Some((omega_o, margin)))
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_robust_design_is_found_and_bad_input_is_an_error() {
        let (omega_o, margin) = super::run(None).unwrap().expect("a design");
        assert!(margin >= 0.05 && omega_o > 0.0);
        let e = super::run(Some("pid".into())).unwrap_err().to_string();
        assert!(e.contains("controller"), "{e}");
    }
}
