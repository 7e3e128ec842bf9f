//! The joint fit of several logs (`identify --data a --data b`, issue 40 item 11) against known
//! plants: logs made by the simulator's exact sampled plant (`common::logs`, a route
//! independent of the fit's Talbot evaluation), each with its own initial state.

use common::logs::{log, other_label, prbs};
use foadrc::analysis::identify::{
    identify, identify_joint, Data, Identification, Options, TimeData,
};

mod common;

/// Issue 40's viscoelastic actuator, `3.2 e^{-0.015 s}/(0.05 s^1.6 + 0.9 s^0.7 + 1)`.
const PLANT: &str = "k/(a1*s^alpha + a2*s^beta + 1)";
const TRUTH: [(&str, f64); 5] = [
    ("k", 3.2),
    ("a1", 0.05),
    ("alpha", 1.6),
    ("a2", 0.9),
    ("beta", 0.7),
];
const DELAY: f64 = 0.015;
const FS: f64 = 500.0;

/// A step log from rest with the input applied in its first row (zero state), 1 % noise.
fn step_log(truth: &[(&str, f64)], seed: u64) -> (TimeData, f64) {
    log(PLANT, truth, DELAY, &[1.0; 1000], FS, 0.01, seed)
}

/// A PRBS log at an operating point: at rest at `u = 0.5` with the output at 3.0 for its
/// first 0.2 s, then the PRBS between 0.5 and 1.0.
fn operating_point_log(truth: &[(&str, f64)], seed: u64) -> (TimeData, f64) {
    let mut deviation = vec![0.0; 100];
    deviation.extend(prbs(1400, 25, seed).iter().map(|v| 0.5 * v));
    let (d, ideal) = log(PLANT, truth, DELAY, &deviation, FS, 0.01, seed);
    let u = deviation.iter().map(|v| v + 0.5).collect();
    let y = d.y.iter().map(|v| v + 3.0).collect();
    (TimeData::new(d.t, u, y).unwrap(), ideal)
}

fn options() -> Options {
    Options {
        model: "two-term".into(),
        ..Options::default()
    }
}

/// Every truth inside its interval in one of the template's two labellings.
fn truth_inside(fit: &Identification, truth: &[(&str, f64)]) {
    let inside = |relabel: bool| {
        truth.iter().all(|(name, v)| {
            let name = if relabel { other_label(name) } else { name };
            let e = fit.estimate(name).unwrap();
            e.interval.0 <= *v && *v <= e.interval.1
        })
    };
    assert!(inside(false) || inside(true), "{:#?}", fit.estimates);
}

#[test]
fn two_logs_with_their_own_initial_states_give_one_plant() {
    let (step, step_ideal) = step_log(&TRUTH, 3);
    let (prbs, prbs_ideal) = operating_point_log(&TRUTH, 4);
    let fit = identify_joint(&[step.clone(), prbs.clone()], &options(), None).unwrap();
    assert_eq!(fit.samples, 2500);
    // Each log's state is its own: the step from zero state, the PRBS at rest with its level.
    assert!(
        !fit.logs[0].at_rest && fit.logs[1].at_rest,
        "{:?}",
        fit.logs
    );
    assert!(
        fit.logs[0].initial_state.starts_with("zero state"),
        "{}",
        fit.logs[0].initial_state
    );
    let level = fit.estimate("offset_2").unwrap();
    assert!(
        level.interval.0 <= 3.0 && 3.0 <= level.interval.1,
        "{level:?}"
    );
    assert!(fit.estimate("offset_1").is_none() && fit.estimate("offset").is_none());
    // One plant and its delay, the truth inside every interval.
    truth_inside(&fit, &TRUTH);
    let delay = fit.estimate("delay").expect("the delay is chosen free");
    assert!(
        delay.interval.0 <= DELAY && DELAY <= delay.interval.1,
        "{delay:?}"
    );
    // The joint model on each log within 0.5 % of the true plant's own fit there.
    for (log, ideal) in fit.logs.iter().zip([step_ideal, prbs_ideal]) {
        assert!(
            log.fit_percent > ideal - 0.5,
            "{} vs {ideal}",
            log.fit_percent
        );
    }
    // Information adds up: no plant parameter is known worse jointly than from either log
    // alone (5 % for the linearisation at three different optima).
    for own in fit.logs.iter().map(|l| l.own.as_ref().unwrap()) {
        let value = |name: &str| own.estimates.iter().find(|e| e.name == name).unwrap();
        // The own fit's labelling against the joint one's: its alpha nearer the joint beta.
        let joint_alpha = fit.estimate("alpha").unwrap().value;
        let relabel =
            (value("beta").value - joint_alpha).abs() < (value("alpha").value - joint_alpha).abs();
        for (name, _) in TRUTH {
            let joint = fit.estimate(name).unwrap().standard_error.unwrap();
            let name = if relabel { other_label(name) } else { name };
            let alone = value(name).standard_error.unwrap();
            assert!(joint <= 1.05 * alone, "{name}: joint {joint} alone {alone}");
        }
    }
    let c = fit.consistency.as_ref().unwrap();
    assert!(c.consistent && c.degrees_of_freedom == 6, "{c:?}");
    assert!(fit.identifiable, "{:?}", fit.warnings);
    // Each log weighted by the inverse of its own noise: the noise is 1 % of each log's range
    // (the step's range is twice the PRBS's), and the weights' ratio is the ratio of the
    // logs' own rms residuals.
    let ratio = fit.logs[1].weight / fit.logs[0].weight;
    let own_ratio = fit.logs[0].own.as_ref().unwrap().rms_residual
        / fit.logs[1].own.as_ref().unwrap().rms_residual;
    assert!(
        (ratio / own_ratio - 1.0).abs() < 1e-12,
        "{ratio} {own_ratio}"
    );
    // The joint fit is the fit of the joint data: the same numbers by the plain entry point.
    let weights: Vec<f64> = fit.logs.iter().map(|l| l.weight).collect();
    let data = TimeData::joint(vec![(step, false), (prbs, true)])
        .and_then(|d| d.weighted(&weights))
        .unwrap();
    let direct = Options {
        initial_state_from_data: false,
        init: fit
            .estimates
            .iter()
            .filter(|e| e.name != "delay")
            .map(|e| (e.name.clone(), e.value))
            .collect(),
        ..options()
    };
    let again = identify(&Data::Time(data), &direct).unwrap();
    assert!(
        (again.rms_residual / fit.rms_residual - 1.0).abs() < 1e-6,
        "{} vs {}",
        again.rms_residual,
        fit.rms_residual
    );
}

#[test]
fn logs_of_two_plants_are_said_to_disagree() {
    let (step, _) = step_log(&TRUTH, 5);
    let mut heavier = TRUTH;
    heavier[0].1 = 2.6;
    let (prbs, _) = operating_point_log(&heavier, 6);
    let fit = identify_joint(&[step, prbs], &options(), None).unwrap();
    let c = fit.consistency.as_ref().unwrap();
    assert!(!c.consistent && c.p_value < 1e-6, "{c:?}");
    assert!(
        fit.warnings
            .iter()
            .any(|w| w.starts_with("the logs disagree")),
        "{:?}",
        fit.warnings
    );
    // Each log's own gain is its plant's.
    for (log, k) in fit.logs.iter().zip([3.2, 2.6]) {
        let own = log.own.as_ref().unwrap();
        let e = own.estimates.iter().find(|e| e.name == "k").unwrap();
        assert!(e.interval.0 <= k && k <= e.interval.1, "{e:?}");
    }
}

#[test]
fn a_joint_fit_needs_two_time_logs_and_names_the_bad_one() {
    let (step, _) = step_log(&TRUTH, 7);
    let e = identify_joint(std::slice::from_ref(&step), &options(), None).unwrap_err();
    assert!(e.to_string().contains("two or more logs"), "{e}");
    let flat = TimeData::new(step.t.clone(), vec![0.0; 1000], step.y.clone()).unwrap();
    let e = identify_joint(&[step, flat], &options(), None).unwrap_err();
    assert!(e.to_string().contains("log 2 of the joint fit"), "{e}");
}

fn write_csv(name: &str, d: &TimeData) -> String {
    let dir = std::env::temp_dir().join(format!("foadrc-joint-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    let mut text = String::from("t,u,y\n");
    for i in 0..d.t.len() {
        text.push_str(&format!("{:?},{:?},{:?}\n", d.t[i], d.u[i], d.y[i]));
    }
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

/// The command line: `--data` twice, the logs in text and JSON, the plant flags for `robust`
/// and `tune`, a figure per log; a frequency response among the logs is refused by name.
#[test]
fn the_command_line_fits_every_log_given() {
    let truth = [("k", 2.0), ("T", 3.0), ("alpha", 0.8)];
    let plant = "k/(T*s^alpha + 1)";
    let (a, _) = log(plant, &truth, 0.5, &[1.0; 400], 20.0, 0.01, 8);
    let mut u = vec![0.0; 50];
    u.extend(prbs(550, 20, 9).iter().map(|v| 2.0 * v));
    let (b, _) = log(plant, &truth, 0.5, &u, 20.0, 0.01, 10);
    let (a, b) = (write_csv("a.csv", &a), write_csv("b.csv", &b));
    let png = std::env::temp_dir().join(format!("foadrc-joint-{}.png", std::process::id()));
    let out = common::foadrc(&[
        "identify",
        "--data",
        &a,
        "--data",
        &b,
        "--png",
        png.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "1000 samples",
        "initial state: each log its own (log 1: zero state",
        "log 2: at rest at t = 0 with u = 0 (its level is offset_2)",
        &format!("log 1 ({a}, 400 samples, weight "),
        &format!("log 2 ({b}, 600 samples, weight "),
        "one plant for every log: consistent",
        "(weighted; each log's below)",
        "--plant \"k/(T*s^alpha + 1)\" --set k=",
    ] {
        assert!(text.contains(needle), "{needle}\n{text}");
    }
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
    let doc = common::json(&["identify", "--data", &a, "--data", &b, "--format", "json"]);
    assert_eq!(doc["logs"].as_array().unwrap().len(), 2);
    assert_eq!(doc["consistency"]["consistent"], true);
    let k = doc["estimates"][0]["interval"].as_array().unwrap();
    assert!(
        k[0].as_f64().unwrap() <= 2.0 && 2.0 <= k[1].as_f64().unwrap(),
        "{k:?}"
    );
    // A joint model's own names (offset_2: the second log's level) in --fix and --init, and
    // one it does not have refused with the names it has.
    let fixed = common::json(&[
        "identify",
        "--data",
        &a,
        "--data",
        &b,
        "--fix",
        "offset_2=0",
        "--format",
        "json",
    ]);
    let level = fixed["estimates"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["name"] == "offset_2")
        .unwrap()
        .clone();
    assert_eq!(
        (level["value"].as_f64(), level["fixed"].as_bool()),
        (Some(0.0), Some(true))
    );
    let out = common::foadrc(&[
        "identify",
        "--data",
        &a,
        "--data",
        &b,
        "--init",
        "offset_9=1",
    ]);
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        !out.status.success() && err.contains("offset_9") && err.contains("offset_2"),
        "{err}"
    );
    let freq = std::env::temp_dir().join(format!("foadrc-joint-{}-f.csv", std::process::id()));
    std::fs::write(&freq, "omega,re,im\n0.1,1,0\n0.2,0.9,-0.1\n0.3,0.8,-0.2\n0.4,0.7,-0.3\n0.5,0.6,-0.3\n0.6,0.5,-0.3\n0.7,0.4,-0.3\n0.8,0.35,-0.3\n0.9,0.3,-0.3\n1.0,0.25,-0.3\n").unwrap();
    let out = common::foadrc(&["identify", "--data", &a, "--data", freq.to_str().unwrap()]);
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        !out.status.success() && err.contains("a frequency response") && err.contains("-f.csv"),
        "{err}"
    );
}
