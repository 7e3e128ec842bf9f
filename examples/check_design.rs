//! Check one design the way an engineer would: is the paper's IFADRC loop stable, with what
//! margin, where does it stop being stable when the controller's gain estimate b is off, and what
//! does its step response look like at 8 kHz?
//!
//! Run: `cargo run --release --example check_design`
use foadrc::analysis::simulate::{simulate, SimConfig};
use foadrc::analysis::stability::analyze;
use foadrc::sweep::{boundaries, Base, Param};
use foadrc::{Controller, Order, Params};

fn main() {
    // Errors as a user reads them (the parameter and its accepted range), not as a Debug dump.
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<foadrc::analysis::stability::Verdict, foadrc::Error> {
    let controller = Controller::Ifadrc;
    let order = Order::parse("0.8")?;
    let params = Params::with_omega_o(10.0, 1.0, 1.0, 150.0, 400.0);
    let report = analyze(controller, order, &params)?;
    println!(
        "{controller} at mu = {}: {} (margin {:.4} rad over the sector pi/(2q) = {:.4} rad, roots certified: {})",
        order, report.verdict, report.margin.unwrap_or(f64::NAN), report.threshold, report.certified
    );
    for pole in &report.poles_s {
        println!("  pole s = {:.3} {:+.3}j", pole.re, pole.im);
    }
    // How far may b be off before stability is lost? (b from b0/100 to 100 b0.)
    let base = Base {
        mu: 0.8,
        ..Base::default()
    };
    let crossings = boundaries(controller, &base, Param::B, 0.01, 100.0, 200)?;
    if crossings.is_empty() {
        println!("stable for every b in [0.01, 100] (b0 = 1)");
    }
    for c in crossings {
        println!(
            "b = {:.6}: {} below, {} above",
            c.critical, c.verdict_below, c.verdict_above
        );
    }
    let sim = simulate(&SimConfig::paper(controller))?;
    let m = &sim.metrics;
    println!(
        "8 kHz step: rise {:.2} ms, settling {:.2} ms, overshoot {:.2} %, steady-state error {:.1e}",
        m.rise_time.unwrap_or(f64::NAN) * 1e3,
        m.settling_time.unwrap_or(f64::NAN) * 1e3,
        m.overshoot_percent,
        m.steady_state_error
    );
    Ok(report.verdict)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_paper_design_checks_out() {
        assert_eq!(
            super::run().unwrap(),
            foadrc::analysis::stability::Verdict::Stable
        );
    }
}
