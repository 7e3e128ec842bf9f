//! "Certified" must never be wrong (issue 36): the commands that gave false proofs at extreme
//! scales, run through the CLI, against an independent reference
//! (`tests/reference/make_extreme_reference.py`: the argument principle in `s` on the block
//! equations at 30 digits in mpmath, whose exponent range holds 1e-300 products).
//!
//! The loop: IADRC, `mu = 0.8`, `K = 1`, `omega_o = 1`, plant `k/(T s^1.05)` with `k/b = 10` at
//! two scales, `(k, b) = (1, 0.1)` and `(1e-300, 1e-301)`: unstable (2 roots) for
//! `T < 0.021865`. Every claim is checked for soundness only: a proof must hold at every
//! reference sample of its box, a counterexample must be unstable, a certified point verdict
//! must agree; `undecided` (with its reason) is always allowed where the numbers leave double
//! precision, never at the ordinary scale.

use serde_json::Value;
use std::process::Command;

/// Below this `T` the reference finds the loop unstable (its samples: 0.02186 unstable, 0.0219
/// stable; the boundary is at 0.021865).
const LAST_UNSTABLE_SAMPLE: f64 = 0.02186;

fn foadrc(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args(args)
        .args(["--format", "json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn text(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args(args)
        .output()
        .unwrap();
    assert!(out.status.success());
    String::from_utf8(out.stdout).unwrap()
}

fn reference() -> Vec<Value> {
    let r: Value = serde_json::from_str(include_str!("reference/extreme_reference.json")).unwrap();
    r["samples"].as_array().unwrap().clone()
}

fn loop_args(k: &str, b: &str, t: &str) -> Vec<String> {
    [
        "--controller",
        "iadrc",
        "--mu",
        "0.8",
        "--k",
        "1",
        "--omega-o",
        "1",
        "--plant",
        "k/(T*s^1.05)",
        "--b",
        b,
        "--set",
        &format!("k={k}"),
        "--set",
        &format!("T={t}"),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(|s| s.as_str()).collect()
}

/// A box's robust claim is sound against every reference sample inside it.
fn check_box(label: &str, doc: &Value, lo: f64, hi: f64, scale: &str) {
    let verdict = doc["verdict"].as_str().unwrap();
    let any_unstable = reference()
        .iter()
        .filter(|s| s["scale"] == scale)
        .filter(|s| (lo..=hi).contains(&s["T"].as_f64().unwrap()))
        .any(|s| s["unstable_count"].as_u64() != Some(0));
    match verdict {
        "robustly stable" => assert!(!any_unstable, "{label}: a false proof"),
        "not robustly stable" => {
            let t = doc["counterexample"]["point"]["T"].as_f64().unwrap();
            assert!(
                t <= LAST_UNSTABLE_SAMPLE,
                "{label}: counterexample T = {t} is stable by the reference"
            );
        }
        "undecided" => assert!(!doc["notes"].as_array().unwrap().is_empty(), "{label}"),
        other => panic!("{label}: {other}"),
    }
}

#[test]
fn robust_never_proves_a_box_with_an_unstable_plant_at_any_scale() {
    // Issue 36, commands 1-3: boxes from subnormal to ordinary T, at both scales.
    for (scale, k, b, nominal, lo, hi) in [
        ("ordinary", "1", "0.1", "1", "1.5e-323", "1"),
        ("tiny", "1e-300", "1e-301", "1", "1e-30", "1"),
        ("tiny", "1e-300", "1e-301", "1.5e-30", "1e-30", "2e-30"),
        ("ordinary", "1", "0.1", "1.5e-30", "1e-30", "2e-30"),
        ("ordinary", "1", "0.1", "0.05", "0.03", "0.1"),
    ] {
        let mut args = loop_args(k, b, nominal);
        args.insert(0, "robust".into());
        args.extend(["--uncertain".into(), format!("T={lo}:{hi}")]);
        let label = format!("{scale} T in [{lo}, {hi}]");
        let doc = foadrc(&strs(&args));
        check_box(
            &label,
            &doc,
            lo.parse().unwrap(),
            hi.parse().unwrap(),
            scale,
        );
        if scale == "ordinary" && lo == "0.03" {
            // A box wholly on the stable side at an ordinary scale is proven, not left open.
            assert_eq!(doc["verdict"], "robustly stable", "{label}");
        }
    }
    // Command 2 with margin limits: nothing "proven" over a box holding unstable plants.
    let mut args = loop_args("1e-300", "1e-301", "1");
    args.insert(0, "robust".into());
    args.extend(
        [
            "--uncertain",
            "T=1e-30:1",
            "--min-phase-margin",
            "5",
            "--min-delay-margin",
            "0.01",
        ]
        .map(String::from),
    );
    let out = text(&strs(&args));
    assert!(!out.contains("robustly stable: proven"), "{out}");
    assert!(!out.contains("proven at every point"), "{out}");
}

#[test]
fn a_certified_point_verdict_agrees_with_the_reference_at_every_scale() {
    for s in reference() {
        let (k, b, t) = (
            s["k"].as_f64().unwrap(),
            s["b"].as_f64().unwrap(),
            s["T"].as_f64().unwrap(),
        );
        let mut args = loop_args(&k.to_string(), &b.to_string(), &t.to_string());
        args.insert(0, "stability".into());
        let doc = foadrc(&strs(&args));
        let truth = s["unstable_count"].as_u64().unwrap();
        let label = format!("{} T = {t}", s["scale"]);
        let certified = doc["certified"].as_bool().unwrap_or(false);
        match doc["verdict"].as_str().unwrap() {
            "stable" => assert!(truth == 0 && certified, "{label}: false stable"),
            "unstable" => assert!(truth > 0, "{label}: false unstable"),
            "marginal" => {
                assert!(!certified, "{label}");
                // Undecided only where a product leaves double precision: never at the ordinary
                // scale with T >= 1e-20.
                assert!(s["scale"] == "tiny" || t < 1e-20, "{label}: {doc}");
                let notes = doc["notes"].to_string();
                assert!(
                    notes.contains("underflows") || notes.contains("overflows"),
                    "{label}"
                );
            }
            other => panic!("{label}: {other}"),
        }
    }
}

#[test]
fn a_sweep_over_the_box_never_calls_it_robustly_stable() {
    // Issue 36, command 4.
    let mut args = loop_args("1", "0.1", "1");
    args.insert(0, "sweep".into());
    args.extend(["--uncertain", "T=1e-30:1", "--axis", "K=lin:0.5:1.5:3"].map(String::from));
    let out = Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args(strs(&args))
        .output()
        .unwrap();
    assert!(out.status.success());
    let table = String::from_utf8(out.stdout).unwrap();
    let rows: Vec<&str> = table.lines().skip(1).collect();
    assert_eq!(rows.len(), 3);
    for row in rows {
        assert!(!row.ends_with(",robustly stable"), "{row}");
    }
}

#[test]
fn a_proof_at_a_rounded_mu_says_which_mu_in_every_format() {
    // Issue 36, command 5: the typed mu 0.772027775 is proven as 44/57.
    let args = [
        "robust",
        "--controller",
        "ifadrc",
        "--mu",
        "0.772027775",
        "--k",
        "2",
        "--omega-o",
        "5",
        "--b",
        "1",
        "--b0",
        "4.5",
        "--plant",
        "b0/(s^2 + 0.05*s + 25)",
        "--uncertain",
        "b0=4.499:4.501",
    ];
    let out = text(&args);
    let first = out.lines().next().unwrap();
    assert!(first.contains("mu = 44/57 (typed 0.772027775"), "{first}");
    let doc = foadrc(&args);
    assert!(
        doc["notes"].to_string().contains("not the typed mu"),
        "{doc}"
    );
    assert_eq!(
        (doc["params"]["p"].as_u64(), doc["params"]["q"].as_u64()),
        (Some(44), Some(57))
    );
}

#[test]
fn subnormal_and_infinite_values_print() {
    let mut args = loop_args("1", "0.1", "1");
    args.insert(0, "robust".into());
    args.extend(["--uncertain".into(), "T=1.5e-323:1".into()]);
    let out = text(&strs(&args));
    assert!(
        !out.contains("= ,") && !out.contains("=  ") && !out.contains("<=  "),
        "{out}"
    );
    assert!(
        out.contains("1.5e-323") || out.contains("1.48e-323"),
        "{out}"
    );
    let mut args = loop_args("1e-300", "1e-301", "1.5e-30");
    args.insert(0, "stability".into());
    let header = text(&strs(&args));
    assert!(header.contains("b = 1e-301,"), "{header}");
}

#[test]
fn the_sampled_verdict_at_a_scale_beyond_doubles_claims_nothing() {
    // k/(T s^1.05 + 1) (no pole at s = 0, as the sampled verdict needs) at both scales.
    let run = |k: &str, b: &str| {
        let mut args = loop_args(k, b, "1");
        args[9] = "k/(T*s^1.05 + 1)".into();
        args.insert(0, "stability".into());
        args.extend(["--fs", "100"].map(String::from));
        foadrc(&strs(&args))
    };
    let ordinary = run("1", "0.1");
    assert_eq!(ordinary["verdict"], "stable");
    assert!(ordinary["certified"].as_bool().unwrap() && ordinary["ms"].as_f64().unwrap() > 1.0);
    let tiny = run("1e-300", "1e-301");
    assert!(!tiny["certified"].as_bool().unwrap(), "{tiny}");
    assert_ne!(tiny["verdict"], "stable");
    assert!(
        tiny["ms"].is_null(),
        "Ms of an unknown loop gain: {}",
        tiny["ms"]
    );
    assert!(tiny["notes"].to_string().contains("not a number"));
}

/// A conditionally stable loop (stable only for `b0` between ~0.51 and ~19): boxes inside,
/// across either boundary and across both. A proof must hold at every reference sample of its
/// box, a counterexample must lie outside the stable window, and the box inside is proven.
#[test]
fn conditionally_stable_boxes_are_proven_only_inside_their_window() {
    let r: Value = serde_json::from_str(include_str!("reference/extreme_reference.json")).unwrap();
    let samples: Vec<(f64, u64)> = r["conditionally_stable"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            (
                s["b0"].as_f64().unwrap(),
                s["unstable_count"].as_u64().unwrap(),
            )
        })
        .collect();
    // The window the samples show: stable from 0.52 to 18, unstable at 0.5 and at 20.
    let stable_at = |b0: f64| samples.iter().find(|s| s.0 == b0).unwrap().1 == 0;
    assert!(stable_at(0.52) && stable_at(18.0) && !stable_at(0.5) && !stable_at(20.0));
    for (lo, hi, nominal) in [
        (0.6, 10.0, 1.0),
        (0.45, 1.0, 0.8),
        (10.0, 30.0, 12.0),
        (0.3, 30.0, 3.0),
        (0.52, 18.0, 3.0),
    ] {
        let args = [
            "robust".to_string(),
            "--controller".into(),
            "iadrc".into(),
            "--mu".into(),
            "0.8".into(),
            "--k".into(),
            "150".into(),
            "--omega-o".into(),
            "400".into(),
            "--b".into(),
            "0.2".into(),
            "--plant".into(),
            "b0/(s^1.5 + 3*s^0.5 + 4)".into(),
            "--b0".into(),
            nominal.to_string(),
            "--uncertain".into(),
            format!("b0={lo}:{hi}"),
        ];
        let doc = foadrc(&strs(&args));
        let label = format!("b0 in [{lo}, {hi}]");
        let unstable_inside = samples
            .iter()
            .any(|&(b0, n)| (lo..=hi).contains(&b0) && n > 0);
        match doc["verdict"].as_str().unwrap() {
            "robustly stable" => assert!(!unstable_inside, "{label}: a false proof"),
            "not robustly stable" => {
                let b0 = doc["counterexample"]["point"]["b0"].as_f64().unwrap();
                assert!(
                    !(0.52..=18.0).contains(&b0),
                    "{label}: counterexample {b0} is stable"
                );
            }
            other => assert_eq!(other, "undecided", "{label}"),
        }
        if (lo, hi) == (0.6, 10.0) {
            assert_eq!(doc["verdict"], "robustly stable", "{label}");
        }
        if unstable_inside {
            assert_ne!(doc["verdict"], "robustly stable", "{label}");
        }
    }
}
