//! The phase and delay margins proven over a box (`robust --min-phase-margin`,
//! `--min-delay-margin`, `tune`'s proof column) against the point margins of `margins`
//! (crossover search, a different method) on a dense sample of the box.

use foadrc::analysis::margins::margins;
use foadrc::analysis::robust::{Range, RobustLoop, RobustOptions, RobustVerdict};
use foadrc::model::plant::{PlantTemplate, PlantValues};
use foadrc::model::Plant;
use foadrc::{Controller, Order, Params};

fn box_loop(c: Controller) -> RobustLoop {
    RobustLoop {
        controller: c,
        order: Order::parse("0.8").unwrap(),
        params: Params::paper(),
        plant: PlantTemplate::parse("b0/(s^mu + a0)").unwrap(),
        values: PlantValues::new(),
        delay: 0.0,
        ranges: vec![Range::parse("b0=0.5:2").unwrap()],
        q_max: 100,
    }
}

/// The smallest point delay margin over 41 values of `b0` in `[0.5, 2]`.
fn sampled_min_margin(c: Controller) -> f64 {
    let order = Order::parse("0.8").unwrap();
    (0..=40)
        .map(|i| {
            let b0 = 0.5 + 1.5 * i as f64 / 40.0;
            let params = Params::with_omega_o(10.0, b0, 1.0, 150.0, 400.0);
            margins(c, order, &params, &Plant::paper(), None)
                .unwrap()
                .delay_margin
                .unwrap()
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn the_proven_delay_margin_brackets_the_sampled_one() {
    for c in Controller::ALL {
        let lp = box_loop(c);
        let dm = sampled_min_margin(c);
        let opts = RobustOptions::default();
        // 10 % below the sampled minimum: proven (the margin varies smoothly with b0).
        let below = lp.prove_delay_margin(0.9 * dm, &opts).unwrap();
        assert_eq!(
            below.verdict,
            RobustVerdict::RobustlyStable,
            "{c:?}: {below:?}"
        );
        // 10 % above: a sample has a smaller margin, so it can never be proven, and the
        // counterexample is a plant of the box with margin at most the limit.
        let above = lp.prove_delay_margin(1.1 * dm, &opts).unwrap();
        assert_eq!(
            above.verdict,
            RobustVerdict::NotRobustlyStable,
            "{c:?}: {above:?}"
        );
        let at_most = above.margin_at_most.unwrap();
        assert!(at_most <= 1.1 * dm, "{c:?}: {at_most} > {}", 1.1 * dm);
        let b0 = above.counterexample.as_ref().unwrap().point.values[0].1;
        let params = Params::with_omega_o(10.0, b0, 1.0, 150.0, 400.0);
        let there = margins(
            c,
            Order::parse("0.8").unwrap(),
            &params,
            &Plant::paper(),
            None,
        )
        .unwrap()
        .delay_margin
        .unwrap();
        // The plant it names has, by the crossover search, a margin below the limit too.
        assert!(
            there <= 1.1 * dm * (1.0 + 1e-6),
            "{c:?}: b0 = {b0}, DM {there}"
        );
    }
}

#[test]
fn robust_and_tune_report_the_delay_margin_proof() {
    let bin = env!("CARGO_BIN_EXE_foadrc");
    let run = |args: &[&str]| {
        let out = std::process::Command::new(bin).args(args).output().unwrap();
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let dm = sampled_min_margin(Controller::Ifadrc);
    let limit = format!("{}", 0.9 * dm);
    let text = run(&[
        "robust",
        "--uncertain",
        "b0=0.5:2",
        "--min-delay-margin",
        &limit,
    ]);
    assert!(text.contains("proven at every point of the box"), "{text}");
    let json: serde_json::Value = serde_json::from_str(&run(&[
        "robust",
        "--uncertain",
        "b0=0.5:2",
        "--min-delay-margin",
        &format!("{}", 1.1 * dm),
        "--format",
        "json",
    ]))
    .unwrap();
    assert_eq!(json["delay_margin"]["verdict"], "not robustly stable");
    assert!(json["delay_margin"]["margin_at_most"].as_f64().unwrap() <= 1.1 * dm);
    // tune on the continuous loop: the delay-margin limit is proven over the box, not only
    // checked at its points.
    let tuned: serde_json::Value = serde_json::from_str(&run(&[
        "tune",
        "--uncertain",
        "b0=0.5:2",
        "--min-delay-margin",
        "1e-4",
        "--continuous",
        "--objective",
        "bandwidth",
        "--format",
        "json",
    ]))
    .unwrap();
    let constraints = tuned["constraints"].as_array().unwrap();
    let dm_row = constraints
        .iter()
        .find(|c| c["name"] == "delay_margin")
        .unwrap();
    assert_eq!(dm_row["proof"], "proven over the box", "{dm_row}");
    let pm_row = constraints
        .iter()
        .find(|c| c["name"] == "phase_margin_deg")
        .unwrap();
    assert_eq!(pm_row["proof"], "proven over the box", "{pm_row}");
    // With a sampling rate the margins constrained are the sampled loop's, certified at the box
    // points: not claimed over the box (only the stability of the loop with the hold's T/2 is).
    let sampled: serde_json::Value = serde_json::from_str(&run(&[
        "tune",
        "--uncertain",
        "b0=0.5:2",
        "--min-delay-margin",
        "1e-4",
        "--format",
        "json",
    ]))
    .unwrap();
    for c in sampled["constraints"].as_array().unwrap() {
        let expected = if c["name"] == "stable" {
            "proven over the box"
        } else {
            "checked at points only"
        };
        assert_eq!(c["proof"], expected, "{c}");
    }
    assert!(
        sampled["notes"].as_array().unwrap().iter().any(|n| n
            .as_str()
            .unwrap()
            .contains("certified sampled verdict's at every box point")),
        "{sampled}"
    );
    let text = run(&[
        "robust",
        "--controller",
        "iadrc",
        "--uncertain",
        "b0=0.5:2",
        "--min-phase-margin",
        "80",
    ]);
    assert!(
        text.contains("phase margin >= 80 deg: violated at b0 = "),
        "{text}"
    );
}

/// The smallest point phase margin over a 21 x 21 grid of `b0 in [0.5, 2] x a0 in [-20, 20]`.
fn sampled_min_phase_margin(c: Controller) -> f64 {
    let order = Order::parse("0.8").unwrap();
    let mut min = f64::INFINITY;
    for i in 0..=20 {
        for j in 0..=20 {
            let b0 = 0.5 + 1.5 * i as f64 / 20.0;
            let a0 = -20.0 + 40.0 * j as f64 / 20.0;
            let params = Params::with_omega_o(a0, b0, 1.0, 150.0, 400.0);
            let m = margins(c, order, &params, &Plant::paper(), None).unwrap();
            min = min.min(m.phase_margin_deg.unwrap());
        }
    }
    min
}

#[test]
fn the_proven_phase_margin_brackets_the_sampled_one() {
    for c in Controller::ALL {
        let mut lp = box_loop(c);
        lp.ranges.push(Range::parse("a0=-20:20").unwrap());
        let pm = sampled_min_phase_margin(c);
        let opts = RobustOptions::default();
        let below = lp.prove_phase_margin(pm - 1.0, &opts).unwrap();
        assert_eq!(
            below.verdict,
            RobustVerdict::RobustlyStable,
            "{c:?} {pm}: {below:?}"
        );
        let above = lp.prove_phase_margin(pm + 1.0, &opts).unwrap();
        assert_eq!(
            above.verdict,
            RobustVerdict::NotRobustlyStable,
            "{c:?} {pm}: {above:?}"
        );
        // The point it names is below the limit by the crossover search.
        assert!(above.phase_margin_deg.unwrap() < pm + 1.0, "{above:?}");
    }
}
