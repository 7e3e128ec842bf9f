//! The thermal process of the issue "A design session without traps", each trap on it
//! reproduced as described and shown gone: `2.5/(120 s^1.2 + 15 s^0.6 + 1)` with 0.8 s of input
//! delay, sampled at 20 Hz, gain known within +-30 % (the other traps: `tests/traps.rs`).

use foadrc::analysis::sampled::{Implementation, SampledLoop};
use foadrc::analysis::simulate::{simulate, Disturbance, SimConfig};
use foadrc::analysis::stability::Verdict;
use foadrc::math::fractional::FracMethod;
use foadrc::model::Plant;
use foadrc::{Controller, Params};
use serde_json::Value;
mod common;
use common::{foadrc, json};

const THERMAL: &str = "b0/(120*s^1.2 + 15*s^0.6 + 1)";

/// `command` on the thermal loop at 20 Hz (plant, `b0`, observer order, delay, rate), then `rest`.
fn on_thermal<'a>(command: &'a str, rest: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        command, "--plant", THERMAL, "--b0", "2.5", "--mu", "1.2", "--delay", "0.8", "--fs", "20",
    ];
    args.extend(rest);
    args
}

fn notes(v: &Value) -> Vec<String> {
    v["notes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap().to_string())
        .collect()
}

/// The thermal loop at 20 Hz with `b0`, `b`, `K`, `omega_o`.
fn thermal(b0: f64, b: f64, k: f64, omega_o: f64, t_end: f64) -> SimConfig {
    SimConfig {
        controller: Controller::Ifadrc,
        mu: 1.2,
        params: Params::with_omega_o(10.0, b0, b, k, omega_o),
        fs: 20.0,
        t_end,
        method: FracMethod::Gl,
        reference: 1.0,
        disturbance: Disturbance::None,
        plant: Plant::parse(THERMAL).unwrap().with_delay(0.8).unwrap(),
        actuator: Default::default(),
        observer_input: Default::default(),
        load: Disturbance::None,
        noise: None,
    }
}

/// `simulate` on the thermal plant without `--t-end` used the paper's 0.1 s (3 samples): the
/// horizon now comes from the loop's slowest pole, is stated, and shows the step settled.
#[test]
fn the_horizon_comes_from_the_loop_not_from_the_paper() {
    let common = on_thermal(
        "simulate",
        &["--k", "0.04", "--omega-o", "0.126", "--format", "json"],
    );
    let r = json(&common);
    let t_end = r["params"]["t_end"].as_f64().unwrap();
    let settling = r["metrics"]["settling_time"].as_f64().unwrap();
    assert!(
        t_end > 100.0 && settling <= 0.5 * t_end,
        "{t_end} {settling}"
    );
    assert!(
        notes(&r)
            .iter()
            .any(|n| n.starts_with("t_end defaulted to") && n.contains("slowest pole")),
        "{:?}",
        notes(&r)
    );
    // The paper's plant keeps the paper's horizon, unchanged.
    let paper = json(&["simulate", "--format", "json"]);
    assert_eq!(paper["params"]["t_end"].as_f64().unwrap(), 0.1);
    assert!(notes(&paper).iter().all(|n| !n.contains("t_end defaulted")));
    // A horizon given is a horizon kept.
    let mut given = common.to_vec();
    given.extend(["--t-end", "30"]);
    assert_eq!(json(&given)["params"]["t_end"].as_f64().unwrap(), 30.0);
}

/// `tune --t-end 100` returned `K = 0.001, omega_o = 0.01` with "worst-case settling inf s":
/// now a design that settles is returned with a note that the horizon is short, a horizon no
/// design settles in is refused naming `t_end`, and without `--t-end` the horizon comes from the
/// plant's time scale.
#[test]
fn tune_never_returns_a_design_that_does_not_settle() {
    let tune = |extra: &[&str]| {
        let mut args = on_thermal(
            "tune",
            &[
                "--b",
                "0.0208333",
                "--k-range",
                "0.001:1",
                "--omega-o-range",
                "0.01:100",
                "--grid",
                "8",
                "--format",
                "json",
            ],
        );
        args.extend(extra);
        foadrc(&args)
    };
    let out = tune(&["--t-end", "100"]);
    assert!(out.status.success());
    let d: Value = serde_json::from_slice(&out.stdout).unwrap();
    let settling = d["objective_value"].as_f64().unwrap();
    assert!(settling.is_finite() && settling < 100.0, "{d}");
    assert!(d["K"].as_f64().unwrap() > 0.001, "{d}");
    // Within 10 s nothing this slow settles: refused, with the reason.
    let out = tune(&["--t-end", "10"]);
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("t_end") && e.contains("settles"), "{e}");
    // No --t-end: 5 times the plant's time scale 120^(1/1.2) = 54.0 s plus the delay, stated.
    let d: Value = serde_json::from_slice(&tune(&[]).stdout).unwrap();
    let t_end = d["params"]["sampling"]["t_end"].as_f64().unwrap();
    assert_eq!(t_end, 270.0, "{d}");
    assert!(
        notes(&d)
            .iter()
            .any(|n| n.contains("t_end defaulted to 270 s")),
        "{:?}",
        notes(&d)
    );
    assert!(d["objective_value"].as_f64().unwrap() <= 0.5 * t_end);
}

/// The acceptance design: `tune` on the thermal plant over `b0 in [2, 3]`, `b` +-30 %, 20 Hz,
/// 0.8 s delay, `--max-effort 10`. Every constrained figure holds by the certified sampled
/// verdict, recomputed here at every box point, and the effort by a simulation.
#[test]
fn the_thermal_design_holds_by_the_certified_sampled_verdict_at_every_box_point() {
    let b = 2.5 / 120.0;
    let (b_lo, b_hi) = (0.7 * b, 1.3 * b);
    let box_b = format!("b={b_lo}:{b_hi}");
    let d = json(&on_thermal(
        "tune",
        &[
            "--uncertain",
            "b0=2:3",
            "--uncertain",
            &box_b,
            "--k-range",
            "0.001:1",
            "--omega-o-range",
            "0.01:100",
            "--max-effort",
            "10",
            "--format",
            "json",
        ],
    ));
    let (k, omega_o) = (d["K"].as_f64().unwrap(), d["omega_o"].as_f64().unwrap());
    let t_end = d["params"]["sampling"]["t_end"].as_f64().unwrap();
    let mut worst_ms: f64 = 0.0;
    for b0 in [2.0, 2.5, 3.0] {
        for b in [b_lo, 0.5 * (b_lo + b_hi), b_hi] {
            let cfg = thermal(b0, b, k, omega_o, t_end);
            let v = SampledLoop::new(&cfg, Implementation::Simulated)
                .unwrap()
                .verdict();
            assert_eq!(v.verdict, Verdict::Stable, "b0 {b0} b {b}");
            assert!(v.certified);
            assert!(v.ms <= 1.6, "b0 {b0} b {b}: Ms {}", v.ms);
            assert!(v.phase_margin_deg.unwrap() >= 45.0, "b0 {b0} b {b}");
            assert!(v.delay_margin.unwrap() >= 1.0 / 20.0, "b0 {b0} b {b}");
            worst_ms = worst_ms.max(v.ms);
            let run = simulate(&cfg).unwrap();
            let effort = run.u.iter().fold(0.0f64, |m, u| m.max(u.abs()));
            assert!(effort <= 10.0, "b0 {b0} b {b}: effort {effort}");
        }
    }
    // The reported worst Ms is the worst of the nine verdicts (the box grid is these points).
    let ms_row = d["constraints"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "ms")
        .unwrap();
    assert!((ms_row["worst"].as_f64().unwrap() - worst_ms).abs() <= 1e-12 * worst_ms);
}

/// `stability --fs` on the delayed thermal plant printed `a0 = 10`, a parameter the plant does
/// not have (its display text with the delay was not read as the plant's terms).
#[test]
fn only_the_parameters_that_enter_the_loop_are_printed() {
    let out = foadrc(&on_thermal(
        "stability",
        &["--k", "0.04", "--omega-o", "0.126", "--format", "text"],
    ));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success());
    assert!(!text.contains("a0 = "), "{text}");
    assert!(text.contains("b0 = 2.5"), "{text}");
}
