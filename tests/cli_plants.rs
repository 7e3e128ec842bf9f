//! The command line on user plants, delays, margins, designs and the sampled loop's figures:
//! outputs, echoes and messages (the paper's loop and the output contract: `tests/cli.rs`).

use serde_json::Value;

mod common;
use common::{foadrc, json};

#[test]
fn the_s_plane_margin_is_comparable_across_orders() {
    // Both loops sit at ~97 % of their sector: the w-margins differ 20-fold, the s-margins not.
    let m = |mu: &str| {
        let v = json(&[
            "stability",
            "--mu",
            mu,
            "--k",
            "100",
            "--omega-o",
            "500",
            "--method",
            "sparse",
            "--format",
            "json",
        ]);
        (
            v["margin"].as_f64().unwrap(),
            v["margin_s"].as_f64().unwrap(),
        )
    };
    let ((w8, s8), (w71, s71)) = (m("0.8"), m("0.71"));
    assert!(w8 / w71 > 10.0, "{w8} {w71}");
    assert!((s8 / s71 - 1.0).abs() < 0.2, "{s8} {s71}");
}

#[test]
fn every_command_takes_a_user_plant_and_a_delay() {
    let plant = "1/(s^0.9 + 10)";
    // stability without delay: companion roots in w = s^(1/10), echo of the plant.
    let v = json(&["stability", "--plant", plant, "--format", "json"]);
    assert_eq!(v["params"]["plant"], plant);
    assert_eq!(v["params"]["w_denominator"], 10);
    assert_eq!(v["params"]["q"], 5, "params.q stays mu's own");
    assert_eq!(v["verdict"], "stable");
    assert_eq!(v["method"], "companion");
    // with a delay: the argument principle, and the critical delay on both sides of it.
    let v = json(&[
        "stability",
        "--plant",
        plant,
        "--delay",
        "2e-4",
        "--format",
        "json",
    ]);
    assert_eq!(v["verdict"], "stable");
    assert!(v["params"]["method"]
        .as_str()
        .unwrap()
        .contains("argument principle"));
    let tc = v["critical_delay"].as_f64().unwrap();
    assert!((tc - 2.783016106316e-3).abs() < 1e-12, "{tc}");
    for (factor, want) in [(0.99, "stable"), (1.01, "unstable")] {
        let d = format!("{}", factor * tc);
        let w = json(&[
            "stability",
            "--plant",
            plant,
            "--delay",
            &d,
            "--format",
            "json",
        ]);
        assert_eq!(w["verdict"], want, "{factor}");
    }
    let text =
        String::from_utf8(foadrc(&["stability", "--plant", plant, "--delay", "2e-4"]).stdout)
            .unwrap();
    assert!(
        text.contains("method: argument principle") && text.contains("critical delay"),
        "{text}"
    );
    // derive prints the plant row and the delayed part.
    let out = foadrc(&[
        "derive",
        "--controller",
        "iadrc",
        "--plant",
        plant,
        "--delay",
        "1e-3",
    ]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("[D, -N, ...]") && text.contains("exp(-1e-3 s) P1(w)"),
        "{text}"
    );
    // bode of the plant includes the delay's phase; mse says how far from 1/s.
    let v = json(&[
        "bode", "--object", "plant", "--plant", plant, "--delay", "1e-3", "--omega", "100",
        "--format", "json",
    ]);
    let g = num_complex::Complex64::new(0.0, 100.0);
    let expected = ((-g * 1e-3).exp() / (g.powf(0.9) + 10.0))
        .arg()
        .to_degrees();
    assert!(
        (v["phase_deg"][0].as_f64().unwrap() - expected).abs() < 1e-9,
        "{v}"
    );
    let v = json(&[
        "mse", "--plant", plant, "--omega", "1000", "--format", "json",
    ]);
    assert!(
        v["mse"][0].as_f64().unwrap() > 1e-3,
        "a mismatched plant is not 1/s: {v}"
    );
    // simulate the sampled loop and its continuous reference, both with the delay.
    for extra in [&[][..], &["--continuous"][..]] {
        let mut args = vec![
            "simulate", "--plant", plant, "--delay", "2e-4", "--t-end", "0.03", "--format", "json",
        ];
        args.extend_from_slice(extra);
        let v = json(&args);
        assert_eq!(v["params"]["delay"], 2e-4);
        assert!(
            v["metrics"]["settling_time"].as_f64().unwrap() < 0.03,
            "{extra:?}"
        );
    }
    // sweep over the delay; boundary on it finds the critical delay.
    let out = foadrc(&[
        "sweep",
        "--controller",
        "ifadrc",
        "--plant",
        plant,
        "--axis",
        "delay=0,0.002,0.003",
        "--format",
        "csv",
    ]);
    let csv = String::from_utf8(out.stdout).unwrap();
    let verdicts: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(5).unwrap())
        .collect();
    assert_eq!(verdicts, ["stable", "stable", "unstable"], "{csv}");
    let v = json(&[
        "boundary",
        "--controller",
        "ifadrc",
        "--plant",
        plant,
        "--vary",
        "delay",
        "--from",
        "1e-4",
        "--to",
        "1e-2",
        "--format",
        "json",
    ]);
    let critical = v["crossings"][0]["critical"].as_f64().unwrap();
    assert!((critical - tc).abs() < 1e-8 * tc, "{critical} vs {tc}");
}

#[test]
fn exponents_beyond_q_max_take_the_route_in_s_and_the_roots_in_w_are_refused_by_name() {
    // q = 1000 > q_max = 100: decided without roots in w (the exponent as typed, not rounded).
    let v = json(&[
        "stability",
        "--plant",
        "1/(s^0.123 + 1)",
        "--format",
        "json",
    ]);
    assert_eq!(v["params"]["w_denominator"], 1000, "{v}");
    assert_eq!(v["method"], "argument-principle", "{v}");
    assert!(v["verdict"].is_string());
    assert_eq!(v["unstable_count_winding"], v["unstable_count_eig"]);
    let out = foadrc(&[
        "stability",
        "--plant",
        "1/(s^0.123 + 1)",
        "--method",
        "companion",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("q_max = 100") && err.contains("--method argument"),
        "{err}"
    );
}

#[test]
fn bad_plants_are_refused_with_the_column() {
    for (plant, what) in [
        ("1/(s^ + 1)", "column 7"),
        ("1/(s^0.8 + K)", "controller parameter"),
        ("1/(s^0.1234567 + 1)", "1000000"),
    ] {
        let out = foadrc(&["stability", "--plant", plant]);
        assert!(!out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(what), "{plant}: {err}");
    }
    let out = foadrc(&["stability", "--delay", "-1"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("delay"));
    let out = foadrc(&["stability", "--plant", "(s + 1)/(s + 2)", "--delay", "0.1"]);
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("strictly proper"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn spec_files_take_a_plant_and_a_delay() {
    let dir = std::env::temp_dir().join(format!("foadrc-plant-spec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("spec.toml");
    std::fs::write(
        &spec,
        "controllers = [\"iadrc\"]\n[base]\nplant = \"b0/(s^0.9 + a0)\"\ndelay = 5e-4\n[[axis]]\nparam = \"b0\"\nvalues = [0.5, 1.0, 2.0]\n",
    )
    .unwrap();
    let out = foadrc(&["sweep", spec.to_str().unwrap(), "--format", "json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["params"]["base"]["plant"], "b0/(s^0.9 + a0)");
    assert_eq!(v["params"]["base"]["delay"], 5e-4);
    assert_eq!(v["rows"].as_array().unwrap().len(), 3);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn margins_of_the_paper_loops_and_of_a_conditionally_stable_one() {
    let v = json(&[
        "margins",
        "--controller",
        "ifadrc",
        "--fs",
        "8000",
        "--format",
        "json",
    ]);
    assert_eq!(v["verdict"], "stable");
    assert!((v["delay_margin"].as_f64().unwrap() - 6.997026804820851e-4).abs() < 1e-12);
    assert_eq!(v["noise_gain_hf"], 800.0);
    assert!((v["noise_gain_nyquist"].as_f64().unwrap() - 699.5).abs() < 0.1);
    assert_eq!(v["units"]["delay_margin"], "s");
    // IADRC on 1/(s^1.5 + 3 s^0.5 + 4) with b = 0.2: lower and upper gain margins.
    let v = json(&[
        "margins",
        "--controller",
        "iadrc",
        "--plant",
        "1/(s^1.5 + 3*s^0.5 + 4)",
        "--b",
        "0.2",
        "--format",
        "json",
    ]);
    let pc = v["phase_crossovers"].as_array().unwrap();
    assert_eq!(pc.len(), 3);
    let lower = pc
        .iter()
        .filter(|c| c["gain_margin_db"].as_f64().unwrap() < 0.0)
        .count();
    assert_eq!(lower, 2, "{pc:?}");
    // The summary is the one nearest to instability: the -6 dB lower margin.
    assert!(
        (v["gain_margin_db"].as_f64().unwrap() + 5.9595526).abs() < 1e-6,
        "{v}"
    );
    let text = String::from_utf8(foadrc(&["margins"]).stdout).unwrap();
    assert!(
        text.contains("phase margin 122.434 deg") && text.contains("delay margin 0.6997 ms"),
        "{text}"
    );
}

#[test]
fn tune_designs_on_a_user_plant_with_delay_and_the_design_holds() {
    let plant = "1/(s^0.9 + 10)";
    let v = json(&[
        "tune",
        "--objective",
        "margin",
        "--controller",
        "ifadrc",
        "--plant",
        plant,
        "--delay",
        "1e-4",
        "--grid",
        "4",
        "--k-range",
        "10:500",
        "--omega-o-range",
        "50:2000",
        "--format",
        "json",
    ]);
    assert_eq!(v["params"]["plant"], plant);
    assert_eq!(v["best"]["worst_point"]["delay"], 1e-4);
    assert_eq!(v["best"]["worst_verdict"], "stable");
    // The returned design, checked with the delay by the argument principle.
    let (k, w) = (
        v["best"]["K"].as_f64().unwrap(),
        v["best"]["omega_o"].as_f64().unwrap(),
    );
    let s = json(&[
        "stability",
        "--plant",
        plant,
        "--delay",
        "1e-4",
        "--k",
        &k.to_string(),
        "--omega-o",
        &w.to_string(),
        "--format",
        "json",
    ]);
    assert_eq!(s["verdict"], "stable");
    assert!(s["critical_delay"].as_f64().unwrap() > 1e-4);
}

/// Named plant parameters: `--set` gives the same analysis as the numbers written in, on every
/// command that takes a plant, and names without values or values without names are errors.
#[test]
fn named_plant_parameters_are_set_on_every_command() {
    let named = [
        "--plant",
        "k/(T*s^alpha + c*s^beta + 1)",
        "--set",
        "k=2.5",
        "--set",
        "T=120",
        "--set",
        "alpha=1.2",
        "--set",
        "c=15",
        "--set",
        "beta=0.6",
    ];
    let numbers = ["--plant", "2.5/(120*s^1.2 + 15*s^0.6 + 1)"];
    let gains = ["--b", "0.0208", "--k", "0.5", "--omega-o", "2"];
    for command in ["stability", "margins"] {
        let mut a = vec![command];
        a.extend(named);
        a.extend(gains);
        a.extend(["--format", "json"]);
        let mut b = vec![command];
        b.extend(numbers);
        b.extend(gains);
        b.extend(["--format", "json"]);
        let (mut x, mut y) = (json(&a), json(&b));
        assert_eq!(
            x["params"]["plant_params"]["alpha"], 1.2,
            "{command}: the values are echoed"
        );
        for v in [&mut x, &mut y] {
            let p = v["params"].as_object_mut().unwrap();
            p.remove("plant");
            p.remove("plant_params");
        }
        assert_eq!(x, y, "{command}");
    }
    for (args, what) in [
        (vec!["stability", "--plant", "k/(s + 1)"], "--set k=VALUE"),
        (
            vec![
                "stability",
                "--plant",
                "k/(s + 1)",
                "--set",
                "k=1",
                "--set",
                "x=2",
            ],
            "no parameter \"x\"",
        ),
        (
            vec!["stability", "--plant", "k/(s + 1)", "--set", "K=1"],
            "taken",
        ),
        (
            vec![
                "stability",
                "--plant",
                "k/(s^alpha + 1)",
                "--set",
                "k=1",
                "--set",
                "alpha=-1",
            ],
            ">= 0",
        ),
    ] {
        let out = foadrc(&args);
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(what), "{args:?}: {err}");
    }
}

#[test]
fn robust_proves_refutes_and_grows() {
    // The paper's IFADRC over gain and pole: proven, with the Ms bound.
    let v = json(&[
        "robust",
        "--uncertain",
        "b0=0.5:2",
        "--uncertain",
        "a0=-20:20",
        "--max-ms",
        "1.6",
        "--format",
        "json",
    ]);
    assert_eq!(v["verdict"], "robustly stable");
    assert_eq!(v["params"]["uncertain"][0]["param"], "b0");
    assert_eq!(v["ms"]["proven"], true);
    assert!(v["ms"]["upper"].as_f64().unwrap() >= v["ms"]["attained"].as_f64().unwrap());
    assert_eq!(v["units"]["omega_max"], "rad/s");
    // A conditionally stable loop: corners and centre stable, the interior not.
    let conditional = [
        "robust",
        "--plant",
        "b0/(s^2 + 0.05*s + 25)",
        "--k",
        "2",
        "--omega-o",
        "5",
        "--b",
        "1",
        "--b0",
        "10.15",
    ];
    let mut a = conditional.to_vec();
    a.extend(["--uncertain", "b0=0.3:20"]);
    let out = String::from_utf8(foadrc(&a).stdout).unwrap();
    assert!(
        out.contains("not robustly stable: certified unstable at b0 = "),
        "{out}"
    );
    let mut a = conditional.to_vec();
    a.extend(["--uncertain", "b0=9:20", "--grow", "--format", "json"]);
    let v = json(&a);
    assert_eq!(v["verdict"], "robustly stable");
    let r = v["growth"]["r"].as_f64().unwrap();
    // The stable branch ends at b0 = 8.6338: r = (10.15 - 8.6338) / (10.15 - 9) = 1.3184.
    assert!((r - 1.3184).abs() < 2e-3, "{r}");
    // Bad input is named.
    for (args, what) in [
        (vec!["robust"], "--uncertain"),
        (vec!["robust", "--uncertain", "K=1:2"], "design"),
        (vec!["robust", "--uncertain", "b0=2:1"], "LO <= HI"),
        (
            vec!["robust", "--uncertain", "b0=1:2", "--max-ms", "0.9"],
            "max_ms",
        ),
        (
            vec!["robust", "--uncertain", "b0=1:2", "--format", "csv"],
            "csv",
        ),
    ] {
        let out = foadrc(&args);
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(what), "{args:?}: {err}");
    }
}

/// Issue 40 item 14: an improper plant has no default `b`; a user plant's echo holds no
/// unused `a0`, `b0`; a horizon clamped to two samples says so instead of naming the pole.
#[test]
fn messages_say_what_was_done() {
    let out = foadrc(&["stability", "--plant", "(s^2+1)/(s+1)"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(
        err.contains("plant") && err.contains("proper plant") && err.contains("--b"),
        "{err}"
    );
    // With --b given the improper plant is analysed.
    assert!(
        foadrc(&["stability", "--plant", "(s^2+1)/(s+1)", "--b", "1"])
            .status
            .success()
    );
    let user = json(&[
        "simulate",
        "--plant",
        "1/(s^0.5+1)",
        "--t-end",
        "0.01",
        "--format",
        "json",
    ]);
    let params = user["params"].as_object().unwrap();
    assert!(
        !params.contains_key("a0") && !params.contains_key("b0"),
        "{params:?}"
    );
    assert!(params.contains_key("b") && params.contains_key("plant"));
    let with_b0 = json(&[
        "simulate",
        "--plant",
        "b0/(s^0.5+1)",
        "--t-end",
        "0.01",
        "--format",
        "json",
    ]);
    let params = with_b0["params"].as_object().unwrap();
    assert!(
        params.contains_key("b0") && !params.contains_key("a0"),
        "{params:?}"
    );
    let paper = json(&["simulate", "--t-end", "0.01", "--format", "json"]);
    assert!(paper["params"]["a0"].is_number() && paper["params"]["b0"].is_number());
    let slow = json(&[
        "simulate",
        "--plant",
        "1/(s^0.5+1)",
        "--fs",
        "0.002",
        "--format",
        "json",
    ]);
    let notes = slow["notes"].to_string();
    assert!(
        notes.contains("t_end defaulted to 1e3 s: two sampling periods at fs = 0.002 Hz"),
        "{notes}"
    );
}

/// Issue 40 item 6: `tune` ends with the line that carries the whole design (controller, mu,
/// b, K, omega_o at full precision, fs, actuator); `margins` with it reproduces the tune's own
/// figures at the nominal point of a box that is a single point.
#[test]
fn tune_prints_the_whole_design_as_flags() {
    let out = foadrc(&[
        "tune",
        "--uncertain",
        "b0=1:1",
        "--grid",
        "6",
        "--k-range",
        "10:1000",
        "--omega-o-range",
        "10:10000",
        "--b",
        "1.1",
        "--u-max",
        "500",
    ]);
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(out.status.success(), "{text}");
    let line = text
        .lines()
        .find_map(|l| l.strip_prefix("design: "))
        .unwrap_or_else(|| panic!("no design line: {text}"));
    let flags: Vec<&str> = line.split_whitespace().collect();
    let value = |flag: &str| {
        let i = flags
            .iter()
            .position(|f| *f == flag)
            .unwrap_or_else(|| panic!("{flag}: {line}"));
        flags[i + 1]
    };
    assert_eq!(value("--controller"), "ifadrc");
    assert_eq!(value("--b"), "1.1");
    assert_eq!(value("--fs"), "8000");
    assert_eq!(value("--u-max"), "500");
    let k: f64 = value("--k").parse().unwrap();
    let head = text.lines().next().unwrap();
    assert!(head.contains(&format!("K = {k:.6}")), "{head} vs {k}");
    // The flags run as they are, and the loop they describe is the tune's (b echoed as given).
    let mut args = vec!["margins", "--format", "json"];
    args.extend(
        flags
            .iter()
            .filter(|f| !f.starts_with("--u-") && **f != "500"),
    );
    let m = json(&args);
    assert_eq!(m["params"]["b"].as_f64(), Some(1.1));
    assert_eq!(m["params"]["K"].as_f64(), Some(k));
}

/// Issue 40 item 13: `bode --fs`. The held plant of `1/(s + 2)` against the textbook
/// zero-order-hold transfer `(1 - e^{-2T}) / (2 (z - e^{-2T}))` (a closed form), and the sampled
/// loop gain at frequencies far below Nyquist against the continuous `L = G H` from `bode`'s
/// plant and controller objects (another code path: the continuous block equations).
#[test]
fn bode_on_the_sampled_loop() {
    let held = json(&[
        "bode",
        "--fs",
        "100",
        "--object",
        "plant",
        "--plant",
        "1/(s+2)",
        "--b",
        "1",
        "--omega",
        "0.5,3,40,300",
        "--format",
        "json",
    ]);
    let column = |v: &Value, k: &str| -> Vec<f64> {
        v[k].as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let (omega, re, im) = (
        column(&held, "omega"),
        column(&held, "re"),
        column(&held, "im"),
    );
    let t = 0.01f64;
    let e = (-2.0 * t).exp();
    for i in 0..omega.len() {
        let z = num_complex::Complex64::from_polar(1.0, omega[i] * t);
        let exact = (1.0 - e) / (2.0 * (z - e));
        let got = num_complex::Complex64::new(re[i], im[i]);
        assert!(
            (got - exact).norm() < 1e-12 * exact.norm(),
            "omega {}: {got} vs {exact}",
            omega[i]
        );
    }
    let sampled = json(&[
        "bode", "--fs", "8000", "--object", "loop", "--omega", "1,10", "--format", "json",
    ]);
    let g = json(&[
        "bode", "--object", "plant", "--omega", "1,10", "--format", "json",
    ]);
    let c = json(&[
        "bode",
        "--object",
        "controller",
        "--omega",
        "1,10",
        "--format",
        "json",
    ]);
    for i in 0..2 {
        let db = column(&g, "magnitude_db")[i] + column(&c, "magnitude_db")[i];
        let phase = column(&g, "phase_deg")[i] + column(&c, "phase_deg")[i] + 180.0;
        let (sdb, sphase) = (
            column(&sampled, "magnitude_db")[i],
            column(&sampled, "phase_deg")[i],
        );
        // omega T <= 1.25e-3: the hold and the discretisation move the loop by well under 1 %.
        assert!((db - sdb).abs() < 0.05, "omega {i}: {db} dB vs {sdb}");
        let dphase = (phase - sphase).rem_euclid(360.0);
        assert!(
            dphase.min(360.0 - dphase) < 1.0,
            "omega {i}: {phase} vs {sphase}"
        );
    }
    let out = foadrc(&[
        "bode", "--fs", "100", "--object", "loop", "--omega", "1,1000",
    ]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("(0, pi fs]"));
    let out = foadrc(&["bode", "--fs", "100", "--object", "compensated"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("loop or plant with --fs"));
}
