//! The traps a new user fell into (issue "A design session without traps"), each reproduced as
//! described and shown gone: margins of unstable loops, the delay margin beside the critical
//! delay, `margins --fs` with and without the hold, figures printed to the digits they have.

use serde_json::Value;

fn foadrc(args: &[&str]) -> String {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn json(args: &[&str]) -> Value {
    let mut a = args.to_vec();
    a.extend(["--format", "json"]);
    serde_json::from_str(&foadrc(&a)).unwrap()
}

/// The thermal process of the issue, with its 0.8 s delay, under the paper's gains: unstable.
const THERMAL: [&str; 4] = [
    "--plant",
    "2.5/(120*s^1.2 + 15*s^0.6 + 1)",
    "--delay",
    "0.8",
];

#[test]
fn an_unstable_loop_has_no_delay_margin_and_its_ms_is_flagged() {
    let m = json(&[&["margins"][..], &THERMAL].concat());
    assert_eq!(m["verdict"], "unstable");
    assert!(m["delay_margin"].is_null());
    let crossovers = m["gain_crossovers"].as_array().unwrap();
    assert!(!crossovers.is_empty());
    assert!(
        crossovers.iter().all(|c| c["delay_margin"].is_null()),
        "{m}"
    );
    let text = foadrc(&[&["margins"][..], &THERMAL].concat());
    assert!(text.contains("delay margin none"), "{text}");
    assert!(
        text.contains("(not a robustness figure: the loop is unstable)"),
        "{text}"
    );
    assert!(!text.contains("delay margin 0."), "{text}");
    // The sampled loop at 0.05 Hz: the same (it printed "delay margin 2462 ms (0.123 samples)").
    let s = json(&[&["stability", "--fs", "0.05"][..], &THERMAL].concat());
    assert_eq!(s["verdict"], "unstable");
    assert!(s["delay_margin"].is_null() && s["delay_margin_samples"].is_null());
    let text = foadrc(&[&["stability", "--fs", "0.05"][..], &THERMAL].concat());
    assert!(
        text.contains("delay margin none (the loop is unstable)")
            && text.contains("not a robustness figure"),
        "{text}"
    );
}

#[test]
fn the_delay_margin_and_the_critical_delay_are_both_named_in_both_commands() {
    let tau = "0.0002";
    let m = json(&["margins", "--delay", tau]);
    let s = json(&["stability", "--delay", tau]);
    let (dm, critical) = (
        m["delay_margin"].as_f64().unwrap(),
        s["critical_delay"].as_f64().unwrap(),
    );
    // margins' extra delay and stability's total delay are one crossing (two methods).
    assert!((critical - (2e-4 + dm)).abs() < 1e-12, "{critical} vs {dm}");
    assert!((m["critical_delay"].as_f64().unwrap() - critical).abs() < 1e-12);
    assert!((s["delay_margin"].as_f64().unwrap() - dm).abs() < 1e-12);
    let text = foadrc(&["margins", "--delay", tau]);
    assert!(
        text.contains(
            "delay margin 0.4997 ms beyond the plant's 0.2 ms (critical delay 0.6997 ms in total)"
        ),
        "{text}"
    );
    let text = foadrc(&["stability", "--delay", tau]);
    assert!(
        text.contains("critical delay: 6.99702680482082e-4 s")
            && text.contains("delay margin 0.4997 ms beyond the plant's 0.2 ms"),
        "{text}"
    );
}

#[test]
fn margins_fs_changes_the_margins_only_with_hold() {
    let plain = json(&["margins"]);
    let at_fs = json(&["margins", "--fs", "8000"]);
    for key in ["phase_margin_deg", "delay_margin", "ms"] {
        assert_eq!(
            plain[key], at_fs[key],
            "{key}: --fs alone keeps the continuous margins"
        );
    }
    // --hold: the hold's T/2 = 62.5 us in the delay, exactly the loop with that delay.
    let held = json(&["margins", "--fs", "8000", "--hold"]);
    let delayed = json(&["margins", "--delay", "0.0000625", "--fs", "8000"]);
    for key in ["phase_margin_deg", "delay_margin", "ms", "critical_delay"] {
        assert_eq!(held[key], delayed[key], "{key}");
    }
    assert_eq!(held["params"]["hold"], 6.25e-5);
    assert_ne!(held["delay_margin"], plain["delay_margin"]);
    let e = std::process::Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args(["margins", "--hold"])
        .output()
        .unwrap();
    assert!(!e.status.success());
    assert!(String::from_utf8_lossy(&e.stderr).contains("--fs"));
}

#[test]
fn text_figures_carry_their_digits_and_times_their_unit() {
    // The peak frequency: 5 significant digits (it printed "at 0.2 rad/s" for 0.179).
    let args = [
        &["stability", "--fs", "20"][..],
        &THERMAL,
        &["--k", "0.05", "--omega-o", "1", "--b", "0.02"],
    ]
    .concat();
    let s = json(&args);
    let text = foadrc(&args);
    let omega_ms = s["omega_ms"].as_f64().unwrap();
    assert!(
        text.contains(&format!(
            "at {} rad/s",
            foadrc::format::significant(omega_ms, 5)
        )),
        "{omega_ms}: {text}"
    );
    // Times in the unit that reads best, 4 significant digits (not "11969.6404 ms").
    if let Some(dm) = s["delay_margin"].as_f64() {
        assert!(text.contains(&foadrc::format::duration(dm)), "{dm}: {text}");
    }
    for (seconds, shown) in [
        (11.9696404, "11.97 s"),
        (5.612e-4, "0.5612 ms"),
        (6.25e-5, "62.5 us"),
    ] {
        assert_eq!(foadrc::format::duration(seconds), shown);
    }
}

#[test]
fn the_bode_conventions_are_those_documented() {
    let bode = |object: &str, extra: &[&str], omega: f64| -> (f64, f64) {
        let o = format!("{omega}");
        let mut args = vec!["bode", "--object", object, "--omega", &o];
        args.extend_from_slice(extra);
        let v = json(&args);
        (
            v["magnitude_db"][0].as_f64().unwrap(),
            v["phase_deg"][0].as_f64().unwrap(),
        )
    };
    // The plant's phase carries its delay: -omega tau.
    let (_, free) = bode("plant", &[], 10.0);
    let (_, delayed) = bode("plant", &["--delay", "0.01"], 10.0);
    assert!(
        (delayed - free + 0.1f64.to_degrees()).abs() < 1e-9,
        "{free} {delayed}"
    );
    // The controller object is U/Y = -H of margins' L = G H: at the gain crossover,
    // |G| |U/Y| = 1 and arg G + arg(U/Y) = arg L + 180 = the phase margin (mod 360).
    let m = json(&["margins"]);
    let c = &m["gain_crossovers"][0];
    let (omega, pm) = (
        c["omega"].as_f64().unwrap(),
        c["phase_margin_deg"].as_f64().unwrap(),
    );
    let (g_db, g_deg) = bode("plant", &[], omega);
    let (h_db, h_deg) = bode("controller", &[], omega);
    assert!((g_db + h_db).abs() < 1e-6, "{g_db} + {h_db}");
    let diff = (g_deg + h_deg - pm).rem_euclid(360.0);
    assert!(
        !(1e-6..=360.0 - 1e-6).contains(&diff),
        "{g_deg} + {h_deg} vs PM {pm}"
    );
}

fn error_of(args: &[&str]) -> String {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args(args)
        .output()
        .unwrap();
    assert!(!out.status.success(), "{args:?} succeeded");
    String::from_utf8(out.stderr).unwrap()
}

#[test]
fn errors_say_what_is_wrong() {
    // A gain range through 0 (it said "numerical failure: no design").
    let e = error_of(&[
        "tune",
        "--plant",
        "b0/(120*s^1.2 + 15*s^0.6 + 1)",
        "--b0",
        "2.5",
        "--uncertain",
        "b0=-1:3",
    ]);
    assert!(e.contains("gain changes sign inside the range"), "{e}");
    let e = error_of(&[
        "tune",
        "--plant",
        "k/(s + 1)",
        "--set",
        "k=1",
        "--uncertain",
        "k=-1:3",
    ]);
    assert!(e.contains("k = 0 is in it"), "{e}");
    // The controller's own estimate b through 0.
    let e = error_of(&["tune", "--uncertain", "b=-1:1"]);
    assert!(e.contains("divides by b"), "{e}");
    // Negative margin limits reach our message (not the parser's usage text).
    let e = error_of(&[
        "robust",
        "--uncertain",
        "b0=0.5:2",
        "--min-phase-margin",
        "-5",
    ]);
    assert!(e.contains("(0, 180) degrees"), "{e}");
    let e = error_of(&[
        "robust",
        "--uncertain",
        "b0=0.5:2",
        "--min-delay-margin",
        "-0.001",
    ]);
    assert!(e.contains("delay margin > 0"), "{e}");
    // A delay written into the plant points to --delay, with its value.
    for plant in [
        "2.5*exp(-0.8*s)/(120*s^1.2 + 15*s^0.6 + 1)",
        "2.5/(120*s^1.2 + 1)*exp(-0.8 s)",
        "2.5*e^(-0.8*s)/(s + 1)",
    ] {
        let e = error_of(&["stability", "--plant", plant]);
        assert!(e.contains("--delay 0.8"), "{plant}: {e}");
    }
}

#[test]
fn a_user_plant_gets_its_own_b_and_the_defaults_are_stated() {
    // b defaulted to b0 = 1 where the plant's high-frequency gain is 2.5/120.
    let plant = ["--plant", "2.5/(120*s^1.2 + 15*s^0.6 + 1)"];
    let m = json(&[&["margins"][..], &plant].concat());
    assert_eq!(m["params"]["b"].as_f64().unwrap(), 2.5 / 120.0);
    let defaulted: Vec<String> = m["params"]["defaulted"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d.as_str().unwrap().to_string())
        .collect();
    assert!(
        defaulted
            .iter()
            .any(|d| d.starts_with("b = 0.0208333 defaulted to the plant's high-frequency gain")),
        "{defaulted:?}"
    );
    assert!(
        defaulted
            .iter()
            .any(|d| d.starts_with("K = 150 is the paper's default")),
        "{defaulted:?}"
    );
    assert!(
        defaulted
            .iter()
            .any(|d| d.starts_with("omega_o = 400 rad/s")),
        "{defaulted:?}"
    );
    // Given values are not listed; --b wins over the derived one.
    let m = json(
        &[
            &[
                "margins",
                "--b",
                "0.05",
                "--k",
                "2",
                "--omega-o",
                "3",
                "--mu",
                "1.2",
            ][..],
            &plant,
        ]
        .concat(),
    );
    assert_eq!(m["params"]["b"], 0.05);
    assert!(m["params"].get("defaulted").is_none(), "{}", m["params"]);
    // The text says it too, and names only the quantities that enter the loop (no a0, b0).
    let text = foadrc(&[&["stability"][..], &plant].concat());
    assert!(text.contains("note: b = 0.0208333 defaulted"), "{text}");
    assert!(
        !text.contains("a0 = 10") && !text.contains("b0 = 1"),
        "{text}"
    );
    let text = foadrc(&[&["stability", "--delay", "0.8"][..], &plant].concat());
    assert!(!text.contains("a0 = 10"), "{text}");
    // The paper's plant: its values are the paper's, nothing to state, output unchanged.
    let paper = json(&["margins"]);
    assert!(paper["params"].get("defaulted").is_none());
    assert!(foadrc(&["stability"]).contains("a0 = 10, b0 = 1, b = 1"));
    // The leading terms decide, whatever their order in the text.
    let g = foadrc::model::Plant::parse("3/(1 + 4*s^0.5 + 8*s^1.5)").unwrap();
    assert_eq!(g.high_frequency_gain(0.8, 10.0, 1.0), (3.0 / 8.0, 1.5));
}
