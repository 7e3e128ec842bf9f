//! Choose K and omega_o for a plant whose gain b0 is known only within +-50 %.
//!
//! Plant: the unstable fractional plant `b0 / (s^0.8 - 10)` with `b0` anywhere in `[0.5, 1.5]`;
//! the controller is built for the nominal `b = 1` and runs at 8 kHz. The procedure:
//!
//! 1. `design` (what `foadrc tune` runs): the fastest worst-case 2 % settling time of the sampled
//!    step over the b0 range, with `Ms <= 1.6`, phase margin `>= 45` degrees and a delay margin of
//!    one sample beyond the hold at every b0, and the sampled loop still behaving at twice the
//!    observer bandwidth.
//! 2. An independent check of the design at every b0: the certified sampled verdict (the
//!    figures `design` constrains at a sampling rate: Ms and the margins of the sampled loop) and
//!    the 8 kHz step response.
//! 3. The stable K interval at the chosen omega_o for every b0 (critical values by bisection), and
//!    the sector-margin optimum for comparison: it maximises the margin alone and so picks a slow
//!    loop.
//!
//! Run: `cargo run --release --example choose_gains [ifadrc|iadrc|fadrc]`
use foadrc::analysis::sampled::{Implementation, SampledLoop};
use foadrc::analysis::simulate::{simulate, SimConfig};
use foadrc::sweep::design::{design, DesignSpec, Limits, Objective, Sampling};
use foadrc::sweep::{boundaries, tune, Base, Param, UncertaintyBox};
use foadrc::{Controller, Params};

const FS: f64 = 8000.0;
const B0_RANGE: [f64; 3] = [0.5, 1.0, 1.5];

fn main() {
    // Errors as a user reads them (the parameter and its accepted range), not as a Debug dump.
    if let Err(e) = run(std::env::args().nth(1)) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

/// The checked design: `(K, omega_o, worst Ms, worst settling time)` over the b0 range.
fn run(controller: Option<String>) -> Result<(f64, f64, f64, f64), foadrc::Error> {
    let controller: Controller = controller.unwrap_or_else(|| "ifadrc".into()).parse()?;
    println!("{controller}, plant b0/(s^0.8 - 10), b0 in [0.5, 1.5], b = 1, {FS} Hz");
    let base = Base {
        mu: 0.8,
        a0: -10.0,
        b: Some(1.0),
        ..Base::default()
    };
    let uncertainty = UncertaintyBox {
        ranges: vec![(Param::B0, 0.5, 1.5)],
        points: 3,
        extra_points: vec![],
    };
    let spec = DesignSpec {
        objective: Objective::Settling,
        limits: Limits::engineering(Some(FS)),
        sampling: Some(Sampling {
            fs: FS,
            t_end: 0.1,
            sampled_margin: 2.0,
            actuator: foadrc::model::Actuator::NONE,
        }),
        k_range: (1.0, 1000.0),
        omega_o_range: (1.0, 10000.0),
        grid: 16,
    };
    let d = design(controller, &base, &uncertainty, &spec)?;
    println!(
        "step 1: K = {:.2}, omega_o = {:.1} rad/s (omega_o T = {:.3}), worst settling {:.2} ms at b0 = {}",
        d.k,
        d.omega_o,
        d.omega_o / FS,
        d.objective_value * 1e3,
        d.objective_at.b0
    );
    for c in &d.constraints {
        println!(
            "        {:<17} worst {:>12} at b0 = {:<4} limit {}{}",
            c.name,
            c.worst.map_or("inf".into(), |w| format!("{w:.6}")),
            c.at.b0,
            c.limit.map_or("-".into(), |l| format!("{} {l}", c.sense)),
            if c.active { " (active)" } else { "" }
        );
    }
    println!("        active: {}", d.active.join(", "));
    // Step 2: every figure again, from the analysis layer, at every b0.
    println!("step 2: b0    Ms      phase margin  delay margin  settling (ms)  overshoot (%)");
    let (mut worst_ms, mut worst_settling) = (0.0f64, 0.0f64);
    for b0 in B0_RANGE {
        let params = Params::with_omega_o(-10.0, b0, 1.0, d.k, d.omega_o);
        let mut cfg = SimConfig::paper(controller);
        cfg.params = params;
        let m = SampledLoop::new(&cfg, Implementation::Simulated)?.verdict();
        let step = simulate(&cfg)?.metrics;
        let settling = step.settling_time.unwrap_or(f64::INFINITY);
        println!(
            "        {b0:<5} {:.4}  {:>8.2} deg  {:>9.4} ms  {:>12.2}  {:>12.2}",
            m.ms,
            m.phase_margin_deg.unwrap_or(f64::INFINITY),
            m.delay_margin.unwrap_or(f64::INFINITY) * 1e3,
            settling * 1e3,
            step.overshoot_percent
        );
        worst_ms = worst_ms.max(m.ms);
        worst_settling = worst_settling.max(settling);
    }
    println!(
        "step 3: stable K at omega_o = {:.1} (continuous loop):",
        d.omega_o
    );
    for b0 in B0_RANGE {
        let point = Base {
            b0,
            omega_o: d.omega_o,
            ..base.clone()
        };
        let crossings = boundaries(controller, &point, Param::K, 1e-2, 1e6, 300)?;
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
    let sector = tune(
        controller,
        &base,
        &uncertainty,
        (1.0, 2000.0),
        (1.0, 0.25 * FS),
        16,
        Some(d.omega_o),
    )?;
    println!(
        "for comparison, the sector-margin optimum (tune --objective margin): K = {:.2}, omega_o = {:.1}, worst margin {:+.4} rad",
        sector.best.k, sector.best.omega_o, sector.best.worst_margin
    );
    Ok((d.k, d.omega_o, worst_ms, worst_settling))
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_design_meets_its_limits_at_every_b0_and_bad_input_is_an_error() {
        let (k, omega_o, ms, settling) = super::run(None).unwrap();
        assert!(k > 0.0 && omega_o > 0.0);
        // Checked independently of the search in `run`: the sampled verdict and simulate at
        // every b0.
        assert!(ms <= 1.6, "{ms}");
        // The sampled step settles within the horizon at every b0 (metrics' sample-index
        // settling time, at most one sample after the interpolated one the design minimised).
        assert!(settling < 0.1, "{settling}");
        let e = super::run(Some("pid".into())).unwrap_err().to_string();
        assert!(e.contains("controller"), "{e}");
    }
}
