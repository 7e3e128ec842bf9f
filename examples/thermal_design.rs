//! A thermal process from its data sheet to a controller for the target, every figure checked.
//!
//! Plant: `2.5/(120 s^1.2 + 15 s^0.6 + 1)` with 0.8 s of input delay (minutes of time constant),
//! the gain known within +-30 % (`b0 in [2, 3]`), the controller's gain estimate `b` within +-30 %
//! of the high-frequency gain `2.5/120`, sampled at 20 Hz, an actuator that gives at most 10.
//!
//! 1. `certified_design` (what `foadrc tune` runs): the fastest worst-case settling over the
//!    box, with the sampled loop's Ms <= 1.6, phase margin >= 45 deg, delay margin >= one sample
//!    and peak |u| <= 10 at every box point (the horizon: 5 times the plant's time scale plus the
//!    delay, as `tune` derives it).
//! 2. An independent check at every box point: the certified sampled verdict and the step.
//!
//! Run: `cargo run --release --example thermal_design`
use foadrc::analysis::sampled::{Implementation, SampledLoop};
use foadrc::analysis::simulate::{plant_time_scale, simulate, Disturbance, SimConfig};
use foadrc::math::fractional::FracMethod;
use foadrc::model::Plant;
use foadrc::sweep::design::{DesignSpec, Limits, Objective, Sampling};
use foadrc::sweep::{certified_design, Base, UncertaintyBox};
use foadrc::{Controller, Params};

const PLANT: &str = "b0/(120*s^1.2 + 15*s^0.6 + 1)";
const FS: f64 = 20.0;
const DELAY: f64 = 0.8;

fn main() {
    if let Err(e) = run() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

/// The design and the worst figures of step 2: `(K, omega_o, Ms, effort)`.
fn run() -> foadrc::Result<(f64, f64, f64, f64)> {
    let b = 2.5 / 120.0; // the high-frequency gain
    let plant = Plant::parse(PLANT)?.with_delay(DELAY)?;
    let tau = plant_time_scale(&plant, 1.2, 10.0, 2.5).expect("a two-term denominator");
    let t_end = ((5.0 * tau + DELAY) / 10.0).round() * 10.0; // 270 s, as tune rounds it
    println!("plant time scale {tau:.2} s: horizon {t_end} s at {FS} Hz");
    let base = Base {
        mu: 1.2,
        b0: 2.5,
        b: Some(b),
        delay: DELAY,
        plant: Some(PLANT.into()),
        ..Base::default()
    };
    let ranges = ["b0=2:3".to_string(), format!("b={}:{}", 0.7 * b, 1.3 * b)];
    let uncertainty = UncertaintyBox::parse(&ranges, 3)?;
    let spec = DesignSpec {
        objective: Objective::Settling,
        limits: Limits {
            max_effort: Some(10.0),
            ..Limits::engineering(Some(FS))
        },
        sampling: Some(Sampling {
            fs: FS,
            t_end,
            sampled_margin: 2.0,
            actuator: foadrc::model::Actuator::NONE,
        }),
        k_range: (0.001, 1.0),
        omega_o_range: (0.01, 100.0),
        grid: 16,
    };
    let d = certified_design(Controller::Ifadrc, &base, &uncertainty, &spec)?;
    println!(
        "step 1: K = {:.6}, omega_o = {:.6} rad/s, worst settling {:.1} s; active: {}",
        d.k,
        d.omega_o,
        d.objective_value,
        d.active.join(", ")
    );
    println!("step 2: b0   b          Ms      PM (deg)  GM (dB)  DM (s)   peak |u|  settling (s)");
    let (mut worst_ms, mut worst_effort) = (0.0f64, 0.0f64);
    for b0 in [2.0, 2.5, 3.0] {
        for bb in [0.7 * b, b, 1.3 * b] {
            let cfg = SimConfig {
                controller: Controller::Ifadrc,
                mu: 1.2,
                params: Params::with_omega_o(10.0, b0, bb, d.k, d.omega_o),
                fs: FS,
                t_end,
                method: FracMethod::Gl,
                reference: 1.0,
                disturbance: Disturbance::None,
                plant: plant.clone(),
                actuator: Default::default(),
                observer_input: Default::default(),
                load: Disturbance::None,
                noise: None,
            };
            let v = SampledLoop::new(&cfg, Implementation::Simulated)?.verdict();
            let run = simulate(&cfg)?;
            let effort = run.u.iter().fold(0.0f64, |m, u| m.max(u.abs()));
            println!(
                "        {b0:<4} {bb:<10.6} {:.4}  {:>8.2}  {:>7.2}  {:>6.3}  {:>8.3}  {:>10.1}",
                v.ms,
                v.phase_margin_deg.unwrap_or(f64::INFINITY),
                v.gain_margin_db.unwrap_or(f64::INFINITY),
                v.delay_margin.unwrap_or(f64::INFINITY),
                effort,
                run.metrics.settling_time.unwrap_or(f64::INFINITY)
            );
            worst_ms = worst_ms.max(v.ms);
            worst_effort = worst_effort.max(effort);
        }
    }
    println!(
        "then: foadrc export --plant \"{PLANT}\" --b0 2.5 --mu 1.2 --delay {DELAY} --b {b:.7} --k {:.6} --omega-o {:.6} --fs {FS} --u-max 10 --out thermal",
        d.k, d.omega_o
    );
    Ok((d.k, d.omega_o, worst_ms, worst_effort))
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_design_holds_at_every_box_point() {
        let (k, omega_o, ms, effort) = super::run().unwrap();
        assert!(k > 0.0 && omega_o > 0.0);
        assert!(ms <= 1.6, "{ms}");
        assert!(effort <= 10.0, "{effort}");
    }
}
