//! Compare the three observers (IESO, FESO, IFESO) on your own plant `b0 / (s^mu + a0)`.
//!
//! For each controller: the stability verdict and margin, the dominant pole, how well the
//! compensated object matches `1/s` (the MSE `e = |1 - j omega G_o|^2`), the sampled step response
//! and its rejection of a step disturbance, and the range of gain estimates `b` that keep it stable.
//!
//! Run: `cargo run --release --example compare_observers -- [mu a0 b0 K omega_o fs]`
//! (defaults: `0.6 2 3 60 300 32000`, i.e. `3 / (s^0.6 + 2)` with `K = 60`, `omega_o = 300`, 32 kHz).
//!
//! The continuous verdict does not cover the sampled controller: the script also gives, for each
//! controller, the certified verdict of the sampled loop at this fs and the largest omega_o at
//! which it stays stable (`certified_limit`, bisection on the discrete Nyquist verdict), so a
//! diverging step response comes with its explanation.
use foadrc::analysis::frequency::{mismatch, Target};
use foadrc::analysis::sampled::{certified_limit, Implementation, LimitParameter, SampledLoop};
use foadrc::analysis::simulate::{simulate, Disturbance, SimConfig};
use foadrc::analysis::stability::analyze;
use foadrc::sweep::{boundaries, Base, Param};
use foadrc::{Controller, Error, Order, Params};

fn arg(args: &[String], i: usize, name: &'static str, default: f64) -> Result<f64, Error> {
    match args.get(i) {
        None => Ok(default),
        Some(text) => text.parse().map_err(|_| Error::Parse {
            name,
            input: text.clone(),
            reason: "a number".into(),
        }),
    }
}

fn main() {
    // Errors as a user reads them (the parameter and its accepted range), not as a Debug dump.
    if let Err(e) = run(&std::env::args().skip(1).collect::<Vec<_>>()) {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

/// Returns the three verdicts (IADRC, FADRC, IFADRC).
fn run(args: &[String]) -> Result<Vec<foadrc::analysis::stability::Verdict>, Error> {
    let mu = arg(args, 0, "mu", 0.6)?;
    let a0 = arg(args, 1, "a0", 2.0)?;
    let b0 = arg(args, 2, "b0", 3.0)?;
    let k = arg(args, 3, "K", 60.0)?;
    let omega_o = arg(args, 4, "omega_o", 300.0)?;
    let fs = arg(args, 5, "fs", 32000.0)?;
    if !(b0.is_finite() && b0 != 0.0) {
        // The controller is built with b = b0, and the law divides by b.
        return Err(Error::invalid(
            "b0",
            b0,
            "a finite nonzero plant gain (the controller uses b = b0)",
        ));
    }
    let order = Order::from_f64(mu, 100)?;
    let params = Params::with_omega_o(a0, b0, b0, k, omega_o);
    params.validate()?;
    println!(
        "plant {b0} / (s^{mu} + {a0}), mu ~ {order}, K = {k}, omega_o = {omega_o}, b = b0, {fs} Hz\n"
    );
    let omegas = [1.0, 10.0, 100.0, 1000.0, 1e4];
    println!(
        "{:<8} {:<9} {:>12} {:>24}   e = |1 - j w G_o|^2 at w = {:?} rad/s",
        "", "verdict", "margin (rad)", "dominant pole s", omegas
    );
    let mut verdicts = Vec::new();
    for c in Controller::ALL {
        let report = analyze(c, order, &params)?;
        verdicts.push(report.verdict);
        let pole = report
            .poles_s
            .iter()
            .max_by(|x, y| x.re.total_cmp(&y.re))
            .map(|p| format!("{:.2} {:+.2}j", p.re, p.im))
            .unwrap_or_else(|| "none (branch cut only)".into());
        let e = mismatch(c, mu, &params, &omegas, Target::Integrator)?;
        let e: Vec<String> = e.mse.iter().map(|x| format!("{x:.2e}")).collect();
        println!(
            "{:<8} {:<9} {:>+12.4} {:>24}   {}",
            c.name().to_uppercase(),
            report.verdict.to_string(),
            report.margin.unwrap_or(f64::NAN),
            pole,
            e.join(" ")
        );
    }
    println!(
        "\n{:<8} {:>10} {:>14} {:>14} {:>12} {:>20} {:>16}   stable for b in",
        "",
        "rise (ms)",
        "settling (ms)",
        "overshoot (%)",
        "ss error",
        "disturbance peak",
        "recovery (ms)"
    );
    let t_end = 0.4;
    let t_dist = 0.2;
    for c in Controller::ALL {
        let mut cfg = SimConfig::paper(c);
        cfg.mu = mu;
        cfg.params = params;
        cfg.fs = fs;
        cfg.t_end = t_end;
        // A unit step disturbance at t = 0.2 s, once the reference step has settled.
        cfg.disturbance = Disturbance::Step {
            t0: t_dist,
            amplitude: 1.0,
        };
        let r = simulate(&cfg)?;
        let before: Vec<f64> =
            r.y.iter()
                .zip(&r.t)
                .filter(|(_, t)| **t < t_dist)
                .map(|(y, _)| *y)
                .collect();
        let m = foadrc::analysis::simulate::metrics(&r.t[..before.len()], &before, 1.0);
        let after = r.t.iter().position(|t| *t >= t_dist).unwrap_or(r.t.len());
        let peak = r.y[after..]
            .iter()
            .fold(0.0f64, |p, y| p.max((y - 1.0).abs()));
        // Recovery: last time |y - 1| exceeds 2 % after the disturbance.
        let recovery = r.y[after..]
            .iter()
            .rposition(|y| (y - 1.0).abs() > 0.02)
            .map(|i| r.t[after + i] - t_dist);
        let ms = |t: Option<f64>| {
            t.map(|t| format!("{:.2}", t * 1e3))
                .unwrap_or_else(|| "-".into())
        };
        let base = Base {
            mu,
            a0,
            b0,
            k,
            omega_o,
            ..Base::default()
        };
        let crossings = boundaries(c, &base, Param::B, 0.01 * b0, 100.0 * b0, 300)?;
        let b_range = if crossings.is_empty() {
            format!("all of [{:.3}, {:.1}] tested", 0.01 * b0, 100.0 * b0)
        } else {
            crossings
                .iter()
                .map(|x| {
                    format!(
                        "{} -> {} at b = {:.4}",
                        x.verdict_below, x.verdict_above, x.critical
                    )
                })
                .collect::<Vec<_>>()
                .join(", ")
        };
        let diverged = !r.metrics.peak_abs.is_finite() || r.metrics.peak_abs > 1e3;
        if diverged {
            println!(
                "{:<8} {:>10} {:>14} {:>14} {:>12} {:>20} {:>16}   {b_range}",
                c.name().to_uppercase(),
                "-",
                "-",
                "-",
                "-",
                "diverges",
                "-"
            );
            continue;
        }
        println!(
            "{:<8} {:>10} {:>14} {:>14} {:>12} {:>20} {:>16}   {b_range}",
            c.name().to_uppercase(),
            ms(m.rise_time),
            ms(m.settling_time),
            format!("{:.2}", m.overshoot_percent),
            format!("{:.1e}", m.steady_state_error),
            format!("{peak:.3e}"),
            recovery
                .map(|t| format!("{:.2}", t * 1e3))
                .unwrap_or_else(|| "within 2 %".into()),
        );
    }
    println!("\nsampled-loop limit at {fs} Hz (certified sampled verdict, omega_o scanned 10..1e5 and bisected to 1e-6):");
    for c in Controller::ALL {
        let mut cfg = SimConfig::paper(c);
        cfg.mu = mu;
        cfg.params = params;
        cfg.fs = fs;
        let imp = Implementation::Simulated;
        let at_design = SampledLoop::new(&cfg, imp)?.verdict();
        let limit = certified_limit(&cfg, imp, LimitParameter::OmegaO, (10.0, 1e5), 17, 1e-6)?;
        let design = format!(
            "at the design: {} (PM {}, Ms {:.3})",
            at_design.verdict,
            at_design
                .phase_margin_deg
                .map(|p| format!("{p:.1} deg"))
                .unwrap_or_else(|| "none".into()),
            at_design.ms
        );
        match (limit.last_stable, limit.first_unstable) {
            (_, None) => println!(
                "  {:<8} {design}; stable up to omega_o = 1e5",
                c.name().to_uppercase()
            ),
            (good, Some(bad)) => println!(
                "  {:<8} {design}; stable up to omega_o = {} (omega_o T = {:.4}), {} beyond",
                c.name().to_uppercase(),
                good.map(|g| format!("{g:.2}"))
                    .unwrap_or_else(|| "-".into()),
                bad / fs,
                limit
                    .verdict_beyond
                    .map(|v| v.to_string())
                    .unwrap_or_default()
            ),
        }
    }
    Ok(verdicts)
}

#[cfg(test)]
mod tests {
    use foadrc::analysis::stability::Verdict;

    #[test]
    fn the_default_plant_is_compared_and_bad_input_is_an_error() {
        assert_eq!(super::run(&[]).unwrap(), vec![Verdict::Stable; 3]);
        for (args, name) in [
            (vec!["0.6", "2", "0"], "b0"),
            (vec!["0.6", "2", "3", "100", "500", "x"], "fs"),
        ] {
            let args: Vec<String> = args.into_iter().map(String::from).collect();
            let e = super::run(&args).unwrap_err().to_string();
            assert!(e.contains(name), "{e}");
        }
    }
}
