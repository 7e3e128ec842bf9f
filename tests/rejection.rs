//! Disturbance rejection and sensor noise in the sampled loop: the load enters at the plant
//! input (checked against the exact plant response to `u + d`), the rejection metrics describe
//! the run, and the RMS of `u` that white sensor noise causes agrees with the sampled loop's
//! Parseval prediction at three noise levels.

use foadrc::analysis::sampled::{Implementation, SampledLoop};
use foadrc::analysis::simulate::{plant_samples, simulate, Disturbance, Noise, SimConfig};
use foadrc::model::Plant;
use foadrc::Controller;

const CONTROLLERS: [Controller; 3] = [Controller::Iadrc, Controller::Fadrc, Controller::Ifadrc];

#[test]
fn a_load_enters_at_the_plant_input() {
    // A user plant with a delay: the run's y is the exact held response of the plant to the
    // applied u plus the load (plant_samples, an independent call), to rounding.
    let plant = Plant::parse("2/(s^1.2 + 3*s^0.4 + 10)")
        .unwrap()
        .with_delay(2.5e-4)
        .unwrap();
    for c in CONTROLLERS {
        let mut cfg = SimConfig::paper(c);
        cfg.plant = plant.clone();
        cfg.params.b = 2.0;
        cfg.t_end = 0.06;
        cfg.load = Disturbance::Step {
            t0: 0.03,
            amplitude: -3.0,
        };
        let r = simulate(&cfg).unwrap();
        let inputs: Vec<f64> =
            r.t.iter()
                .zip(&r.u)
                .map(|(t, u)| u + if *t >= 0.03 { -3.0 } else { 0.0 })
                .collect();
        let y = plant_samples(&cfg.plant, cfg.mu, &cfg.params, cfg.fs, &inputs).unwrap();
        let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (k, (a, b)) in r.y.iter().zip(&y).enumerate() {
            assert!((a - b).abs() <= 1e-11 * scale, "{c} step {k}: {a} vs {b}");
        }
        let rej = r.rejection.unwrap();
        assert!((rej.onset - 0.03).abs() < 1e-12, "{rej:?}");
        assert!(rej.peak_deviation > 1e-3 && rej.iae > 0.0, "{c}: {rej:?}");
    }
}

#[test]
fn on_the_paper_plant_a_load_is_the_disturbance_b0_d() {
    // eq. 2: y^(mu) + a0 y = b0 u + w, so a load d at the input is w = b0 d (b0 = 2 here).
    for c in CONTROLLERS {
        let mut cfg = SimConfig::paper(c);
        cfg.params.b0 = 2.0;
        cfg.t_end = 0.2;
        cfg.reference = 0.0; // the rejection alone (FADRC's tracking error decays slowly)
        cfg.load = Disturbance::Step {
            t0: 0.1,
            amplitude: 1.5,
        };
        let load = simulate(&cfg).unwrap();
        cfg.load = Disturbance::None;
        cfg.disturbance = Disturbance::Step {
            t0: 0.1,
            amplitude: 3.0,
        };
        let w = simulate(&cfg).unwrap();
        for (k, (a, b)) in load.y.iter().zip(&w.y).enumerate() {
            assert!((a - b).abs() <= 1e-12, "{c} step {k}: {a} vs {b}");
        }
        let (a, b) = (load.rejection.unwrap(), w.rejection.unwrap());
        assert!((a.iae - b.iae).abs() <= 1e-12 && a.recovery_time == b.recovery_time);
        // The ESO rejects the step: recovered within the horizon, the deviation small.
        assert!(a.recovery_time.is_some_and(|t| t < 0.09), "{c}: {a:?}");
    }
}

#[test]
fn the_noise_rms_of_u_agrees_with_the_sampled_loops_prediction() {
    // 1 s at 8 kHz with the reference at 0: u is the noise's alone. Three levels, three seeds:
    // the measured RMS within 10 % of sd x the Parseval gain (the statistics of 8000 correlated
    // samples: a few %).
    for c in CONTROLLERS {
        let mut cfg = SimConfig::paper(c);
        cfg.t_end = 1.0;
        cfg.reference = 0.0;
        let gain = SampledLoop::new(&cfg, Implementation::Simulated)
            .unwrap()
            .noise_rms_gain();
        for (sd, seed) in [(1e-4, 1), (1e-3, 2), (1e-2, 3)] {
            cfg.noise = Some(Noise { sd, seed });
            let r = simulate(&cfg).unwrap();
            let measured = r.noise_u_rms.unwrap();
            let direct = (r.u.iter().map(|u| u * u).sum::<f64>() / r.u.len() as f64).sqrt();
            assert!(
                (measured - direct).abs() <= 1e-9 * direct,
                "{c}: v = 0, u is noise"
            );
            let predicted = gain * sd;
            assert!(
                (measured / predicted - 1.0).abs() < 0.1,
                "{c} sd {sd}: measured {measured}, predicted {predicted}"
            );
        }
    }
}

#[test]
fn noise_is_reproducible_and_checked() {
    let n = Noise { sd: 0.5, seed: 42 };
    assert_eq!(n.samples(100), n.samples(100));
    assert_ne!(n.samples(10), Noise { sd: 0.5, seed: 43 }.samples(10));
    let mean: f64 = n.samples(100_000).iter().sum::<f64>() / 1e5;
    assert!(mean.abs() < 0.01, "{mean}");
    for bad in ["-1", "nan", "x", "0.1:-3"] {
        assert!(Noise::parse(bad).is_err(), "{bad}");
    }
}
