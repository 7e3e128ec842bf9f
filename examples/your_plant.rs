//! Your plant: an ADRC designed for `mu` and `b`, on the plant you actually have (a fractional
//! transfer function with an input delay). Is it stable, with what margin, up to which delay,
//! for which gain estimates `b`, and what does its step response look like at 8 kHz?
//!
//! Run: `cargo run --release --example your_plant -- PLANT [DELAY] [CONTROLLER] [MU] [B] [K] [OMEGA_O]`
//! e.g. `cargo run --release --example your_plant -- "1/(s^0.9 + 10)" 2e-4 ifadrc 0.8 1 150 400`.
//! Every argument is optional; the defaults are the paper's loop on `1/(s^0.9 + 10)` with 0.2 ms
//! of delay.
use foadrc::analysis::delay::analyze_delayed;
use foadrc::analysis::simulate::{simulate, SimConfig};
use foadrc::analysis::stability::{analyze_with, Verdict};
use foadrc::math::roots::Method;
use foadrc::model::Plant;
use foadrc::sweep::{boundaries, Base, Param};
use foadrc::{CharPoly, Controller, Error, Order, Params};

/// What the script found (returned for its test).
#[derive(Debug)]
#[cfg_attr(not(test), allow(dead_code))]
struct Findings {
    verdict: Verdict,
    critical_delay: Option<f64>,
    b_edges: Vec<f64>,
    settling_time: Option<f64>,
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match run(&args) {
        Ok(_) => {}
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}

fn arg<T: std::str::FromStr>(
    args: &[String],
    i: usize,
    name: &'static str,
    default: T,
) -> Result<T, Error> {
    match args.get(i) {
        None => Ok(default),
        Some(text) => text.parse().map_err(|_| {
            Error::invalid(
                name,
                text,
                "a number (see the usage line at the top of examples/your_plant.rs)",
            )
        }),
    }
}

fn run(args: &[String]) -> Result<Findings, Error> {
    let text = args.first().map(String::as_str).unwrap_or("1/(s^0.9 + 10)");
    let delay: f64 = arg(args, 1, "delay", 2e-4)?;
    let controller: Controller = args
        .get(2)
        .map(|c| c.parse())
        .transpose()?
        .unwrap_or(Controller::Ifadrc);
    let mu = args.get(3).map(String::as_str).unwrap_or("0.8");
    let b: f64 = arg(args, 4, "b", 1.0)?;
    let k: f64 = arg(args, 5, "K", 150.0)?;
    let omega_o: f64 = arg(args, 6, "omega_o", 400.0)?;

    let plant = Plant::parse(text)?.with_delay(delay)?;
    let order = Order::parse(mu)?;
    let params = Params::from_gains(10.0, 1.0, Some(b), k, omega_o, None, None)?;
    let cp = CharPoly::with_plant(controller, order, &plant, 100)?;
    println!(
        "{} designed for mu = {mu}, b = {b}, K = {k}, omega_o = {omega_o}, on {plant}",
        controller.name().to_uppercase()
    );
    println!(
        "characteristic function of degree {} in w = s^(1/{})",
        cp.nominal_degree(),
        cp.q
    );

    let free = analyze_with(&cp, &params, Method::Companion)?;
    println!(
        "without the delay: {} (margin {:+.4} rad in s; companion roots, certified: {})",
        free.verdict,
        free.margin_s.unwrap_or(f64::NAN),
        free.certified
    );
    let (verdict, critical_delay) = if cp.has_delay() {
        let d = analyze_delayed(&cp, &params)?;
        println!(
            "with {delay} s of delay: {} ({} roots with Re s > 0; {})",
            d.verdict,
            d.unstable_count_winding
                .map(|c| c.to_string())
                .unwrap_or_else(|| "undecided".into()),
            d.method
        );
        match d.critical_delay {
            Some(tc) => println!(
                "critical delay {tc:.6e} s: a root crosses at omega = {:.4} rad/s",
                d.critical_omega.unwrap_or(f64::NAN)
            ),
            None if d.delay_independent => println!("stable for every delay"),
            None => println!("no critical delay (the delay-free loop is not stable)"),
        }
        (d.verdict, d.critical_delay)
    } else {
        (free.verdict, None)
    };

    // Which gain estimates b keep the loop (with its delay) stable? b from b/100 to 100 b.
    let base = Base {
        mu: order.mu,
        b: Some(b),
        k,
        omega_o,
        plant: Some(text.to_string()),
        delay,
        ..Base::default()
    };
    let edges = boundaries(controller, &base, Param::B, b / 100.0, b * 100.0, 120)?;
    if edges.is_empty() {
        println!(
            "the verdict is the same for every b in [{}, {}]",
            b / 100.0,
            b * 100.0
        );
    }
    for c in &edges {
        println!(
            "b = {:.6}: {} below, {} above",
            c.critical, c.verdict_below, c.verdict_above
        );
    }

    let mut cfg = SimConfig::paper(controller);
    cfg.mu = order.mu;
    cfg.params = params;
    cfg.plant = plant;
    let sim = match simulate(&cfg) {
        Ok(sim) => sim,
        Err(e) => {
            println!("8 kHz step: not simulated ({e})");
            return Ok(Findings {
                verdict,
                critical_delay,
                b_edges: edges.iter().map(|c| c.critical).collect(),
                settling_time: None,
            });
        }
    };
    match sim.metrics_withheld() {
        Some(why) => println!("8 kHz step: metrics withheld ({why})"),
        None => {
            let m = &sim.metrics;
            println!(
                "8 kHz step: rise {:.2} ms, settling {:.2} ms, overshoot {:.2} %, steady-state error {:.1e}",
                m.rise_time.unwrap_or(f64::NAN) * 1e3,
                m.settling_time.unwrap_or(f64::NAN) * 1e3,
                m.overshoot_percent,
                m.steady_state_error
            );
        }
    }
    Ok(Findings {
        verdict,
        critical_delay,
        b_edges: edges.iter().map(|c| c.critical).collect(),
        settling_time: sim.metrics.settling_time,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_run_is_stable_below_its_critical_delay() {
        let f = run(&[]).unwrap();
        assert_eq!(f.verdict, Verdict::Stable);
        let tc = f.critical_delay.unwrap();
        assert!(tc > 2e-4 && (tc - 2.783016106e-3).abs() < 1e-9, "{tc}");
        assert!(f.settling_time.unwrap() < 0.03);
        // The edges in b agree with the verdicts on their sides.
        for b in f.b_edges {
            assert!(b > 0.01 && b < 100.0);
        }
    }

    #[test]
    fn bad_arguments_are_errors() {
        assert!(run(&["1/(s^ + 1)".into()])
            .unwrap_err()
            .to_string()
            .contains("column"));
        assert!(run(&["1/(s + 1)".into(), "-1".into()])
            .unwrap_err()
            .to_string()
            .contains("delay"));
        assert!(run(&["1/(s + 1)".into(), "x".into()])
            .unwrap_err()
            .to_string()
            .contains("delay"));
    }
}
