//! From a logged step to the plant and its uncertainty box, through the library: the log in
//! `examples/data/thermal_step.csv` (made by [`thermal_log`]: the thermal process
//! `2.5 e^{-0.8 s}/(120 s^1.2 + 1)` from rest at 20 degrees, a unit step at t = 10 s, sampled
//! at 5 Hz for 300 s, 1 % noise), fitted with the `ffopdt` template, and the fit's box checked
//! to hold the truth. `cargo run --release --example identify_from_data -- --write` rewrites
//! the log.

use foadrc::analysis::identify::{identify, Data, Options, TimeData};
use foadrc::analysis::simulate::plant_samples;
use foadrc::model::Plant;
use foadrc::Params;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

/// The log's path (relative to the crate).
const LOG: &str = "examples/data/thermal_step.csv";

/// The thermal log: `(t, u, y)`, deterministic (seeded noise).
fn thermal_log() -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let fs = 5.0;
    let n = 1500;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
    let u: Vec<f64> = t
        .iter()
        .map(|&t| if t >= 10.0 { 1.0 } else { 0.0 })
        .collect();
    let plant = Plant::parse("2.5/(120*s^1.2 + 1)")
        .unwrap()
        .with_delay(0.8)
        .unwrap();
    let clean = plant_samples(&plant, 0.8, &Params::paper(), fs, &u).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2026);
    let noise = Normal::new(0.0, 0.025).unwrap();
    let y = clean
        .iter()
        .map(|v| 20.0 + v + noise.sample(&mut rng))
        .collect();
    (t, u, y)
}

fn csv(t: &[f64], u: &[f64], y: &[f64]) -> String {
    let mut out = String::from("# the thermal process 2.5 e^(-0.8 s)/(120 s^1.2 + 1) at rest at 20, a unit step at t = 10 s, 5 Hz, noise sd 0.025 (examples/identify_from_data.rs)\nt,u,y\n");
    for i in 0..t.len() {
        out.push_str(&format!("{},{},{:.6}\n", t[i], u[i], y[i]));
    }
    out
}

fn main() {
    let (t, u, y) = thermal_log();
    if std::env::args().any(|a| a == "--write") {
        std::fs::write(LOG, csv(&t, &u, &y)).unwrap();
        println!("wrote {LOG}");
    }
    let data = Data::Time(TimeData::new(t, u, y).unwrap());
    let fit = identify(&data, &Options::default()).unwrap();
    for e in &fit.estimates {
        println!(
            "{:<8} {:>12.6} [{:.6}, {:.6}]",
            e.name, e.value, e.interval.0, e.interval.1
        );
    }
    println!("fit {:.2} %; {}", fit.fit_percent, fit.plant.args.join(" "));
}

#[test]
fn the_committed_log_is_the_generator_s_and_its_box_holds_the_truth() {
    let (t, u, y) = thermal_log();
    let committed = std::fs::read_to_string(LOG).unwrap();
    let columns = foadrc::io::table::parse_csv(&committed).unwrap();
    assert_eq!(columns[2].1.len(), y.len());
    for (a, b) in columns[2].1.iter().zip(&y) {
        // Written with 6 decimals; the generator's libm may differ in the last ulp elsewhere.
        assert!((a - b).abs() <= 6e-7, "{a} {b}");
    }
    let data = Data::Time(TimeData::new(t, u, y).unwrap());
    let fit = identify(&data, &Options::default()).unwrap();
    for (name, truth) in [
        ("k", 2.5),
        ("T", 120.0),
        ("alpha", 1.2),
        ("delay", 0.8),
        ("offset", 20.0),
    ] {
        let e = fit.estimate(name).unwrap();
        assert!(
            e.interval.0 <= truth && truth <= e.interval.1,
            "{name}: {e:?}"
        );
    }
    assert!(fit.identifiable, "{:?}", fit.warnings);
}
