//! The command line: output schemas, exit codes and messages for bad input.

use std::process::Command;

mod common;
use common::{foadrc, json};

#[test]
fn derive_json_has_the_documented_schema() {
    let mut text = String::new();
    for c in ["iadrc", "fadrc", "ifadrc"] {
        let v = json(&[
            "derive",
            "--controller",
            c,
            "--mu",
            "0.8",
            "--format",
            "json",
        ]);
        assert_eq!(v["params"]["controller"], c);
        assert_eq!(
            (v["params"]["p"].as_u64(), v["params"]["q"].as_u64()),
            (Some(4), Some(5))
        );
        let terms = v["terms"].as_array().unwrap();
        let powers: Vec<u64> = terms.iter().map(|t| t["power"].as_u64().unwrap()).collect();
        assert!(
            powers.windows(2).all(|w| w[0] > w[1]),
            "powers descend: {powers:?}"
        );
        for t in terms {
            let expr = t["coefficient"].as_str().unwrap();
            // Only the documented names, integers and + - * ( ) ^.
            let mut rest = expr.to_string();
            for name in ["beta1", "beta2", "a0", "b0", "b", "K"] {
                rest = rest.replace(name, "");
            }
            assert!(
                rest.chars()
                    .all(|ch| ch.is_ascii_digit() || " +-*()^".contains(ch)),
                "{expr}"
            );
            foadrc::math::symbolic::SymPoly::parse(expr).unwrap();
            text.push_str(&format!("{c} w^{}: {expr}\n", t["power"]));
        }
    }
    insta::assert_snapshot!("derived_polynomials_mu_0_8", text);
}

#[test]
fn derive_text_is_grouped_by_power() {
    let out = foadrc(&["derive", "--controller", "ifadrc"]);
    assert!(out.status.success());
    let s = String::from_utf8(out.stdout).unwrap();
    assert!(s.contains("(b) * w^14"), "{s}");
    assert!(s.contains("(b0*K*beta2) * w^0"), "{s}");
}

#[test]
fn stability_json_carries_the_documented_fields() {
    let v = json(&[
        "stability",
        "--controller",
        "ifadrc",
        "--mu",
        "0.8",
        "--a0",
        "10",
        "--b0",
        "1",
        "--b",
        "1",
        "--k",
        "150",
        "--omega-o",
        "400",
        "--format",
        "json",
    ]);
    for key in [
        "controller",
        "mu",
        "p",
        "q",
        "mu_error",
        "K",
        "omega_o",
        "method",
    ] {
        assert!(v["params"].get(key).is_some(), "missing params.{key}");
    }
    for key in [
        "polynomial",
        "margin_s",
        "roots",
        "threshold",
        "margin",
        "verdict",
        "unstable_count_eig",
        "unstable_count_winding",
        "poles_s",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["verdict"], "stable");
    assert_eq!(v["roots"].as_array().unwrap().len(), 14);
    for r in v["roots"].as_array().unwrap() {
        for k in ["re", "im", "abs_arg", "error_bound"] {
            assert!(r[k].is_f64(), "root field {k}");
        }
    }
    assert!(v["polynomial"][0]["coefficient"].is_f64() && v["polynomial"][0]["power"] == 14);
    // margin_s = q x margin.
    let (m, ms) = (
        v["margin"].as_f64().unwrap(),
        v["margin_s"].as_f64().unwrap(),
    );
    assert!((ms - 5.0 * m).abs() < 1e-15);
    assert!((v["threshold"].as_f64().unwrap() - std::f64::consts::PI / 10.0).abs() < 1e-15);
    // Defaults are the paper's Section V values: the same answer without flags.
    let d = json(&["stability", "--format", "json"]);
    assert_eq!(d["margin"], v["margin"]);
}

#[test]
fn negative_values_and_aliases_are_accepted() {
    let v = json(&[
        "stability",
        "--controller",
        "iadrc",
        "--a0",
        "-10",
        "--b",
        "10",
        "--omega-o",
        "20",
        "--mu",
        "3/5",
        "--format",
        "json",
    ]);
    assert_eq!(v["verdict"], "unstable");
    let v = json(&[
        "stability",
        "--K",
        "150",
        "--omega_o",
        "400",
        "--format",
        "json",
    ]);
    assert_eq!(v["verdict"], "stable");
}

#[test]
fn bad_input_gets_a_clear_message_and_nonzero_exit() {
    let cases: &[(&[&str], &str)] = &[
        (&["derive", "--controller", "pid"], "controller"),
        (
            &["derive", "--controller", "ifadrc", "--mu", "2.5"],
            "(0, 2)",
        ),
        (&["derive", "--controller", "ifadrc", "--mu", "abc"], "mu"),
        (
            &["derive", "--controller", "ifadrc", "--q-max", "0"],
            "q_max",
        ),
        (
            &[
                "derive",
                "--controller",
                "ifadrc",
                "--mu",
                "0.001",
                "--q-max",
                "10",
            ],
            "q_max",
        ),
        (&["stability", "--omega-o", "-1"], "omega_o"),
        (&["stability", "--omega-o", "0"], "omega_o"),
        (&["stability", "--b", "0"], "b = 0"),
        (&["stability", "--k", "nan"], "K"),
        (&["stability", "--a0", "inf"], "a0"),
        (&["stability", "--a0", "ten"], "a0"),
        (&["stability", "--beta2", "nan", "--beta1", "1"], "beta2"),
        (&["stability", "--omega-o", "1e200"], "omega_o"),
        (
            &["stability", "--k", "1e300", "--omega-o", "1e150"],
            "not finite",
        ),
        (&["stability", "--format", "xml"], "format"),
        (
            &[
                "report",
                "--out",
                "/tmp/foadrc-bad-report",
                "--map-points",
                "1",
            ],
            "2 <= map_points",
        ),
        (
            &[
                "report",
                "--out",
                "/tmp/foadrc-bad-report",
                "--analysis",
                "/nonexistent/specs",
            ],
            "/nonexistent/specs",
        ),
    ];
    for (args, needle) in cases {
        let out = foadrc(args);
        assert!(!out.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(needle),
            "{args:?}: message {err:?} should mention {needle:?}"
        );
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    }
}

#[test]
fn bode_and_mse_outputs() {
    let v = json(&[
        "bode",
        "--controller",
        "iadrc",
        "--object",
        "plant",
        "--omega",
        "1,10,100",
        "--format",
        "json",
    ]);
    let keys: Vec<&String> = v.as_object().unwrap().keys().collect();
    assert_eq!(
        keys,
        ["params", "units", "omega", "magnitude_db", "phase_deg"]
    );
    assert_eq!(v["omega"].as_array().unwrap().len(), 3);
    let v = json(&[
        "mse",
        "--controller",
        "ifadrc",
        "--omega",
        "1e-1:1e5:61",
        "--format",
        "json",
    ]);
    let keys: Vec<&String> = v.as_object().unwrap().keys().collect();
    assert_eq!(
        keys,
        ["params", "units", "omega", "delta_re", "delta_im", "mse"]
    );
    assert_eq!(v["mse"].as_array().unwrap().len(), 61);
    let out = foadrc(&["bode", "--omega", "1,2", "--format", "csv"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.lines().next(), Some("omega,magnitude_db,phase_deg"));
    assert_eq!(text.lines().count(), 3);
    // Default grid: two decades beyond the characteristic frequencies.
    let v = json(&["bode", "--format", "json"]);
    let w = v["omega"].as_array().unwrap();
    assert!(w[0].as_f64().unwrap() <= 0.1 && w[w.len() - 1].as_f64().unwrap() >= 1e5);
}

#[test]
fn bode_draws_png_and_svg() {
    let dir = std::env::temp_dir().join(format!("foadrc-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (png, svg) = (dir.join("b.png"), dir.join("b.svg"));
    let out = foadrc(&[
        "bode",
        "--omega",
        "1:1e4:50",
        "--png",
        png.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    // An unwritable path is an error naming the file, not a panic.
    let out = foadrc(&["bode", "--png", "/proc/foadrc/x.png"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("/proc/foadrc"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn audit_lists_the_disagreements() {
    let v = json(&["audit", "--format", "json"]);
    let bad: Vec<&str> = v["rows"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["agrees"] == false)
        .map(|r| r["equation"].as_str().unwrap())
        .collect();
    assert_eq!(bad, ["eq. 17", "eq. 22-23", "eq. 24-25"]);
}

#[test]
fn bad_frequency_input() {
    for (args, needle) in [
        (&["bode", "--omega", "0:10:5"][..], "omega"),
        (&["bode", "--omega", "1:10:1"][..], "omega"),
        (&["bode", "--omega", "1,x"][..], "omega"),
        (&["bode", "--object", "nyquist"][..], "object"),
        (&["mse", "--target", "half"][..], "target"),
        (
            &[
                "bode",
                "--controller",
                "iadrc",
                "--object",
                "observer-qhat-y",
            ][..],
            "q_hat only for ifadrc",
        ),
    ] {
        let out = foadrc(args);
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn simulate_outputs_and_bad_input() {
    let v = json(&[
        "simulate",
        "--controller",
        "ifadrc",
        "--t-end",
        "0.02",
        "--format",
        "json",
    ]);
    for k in ["t", "y", "u", "metrics"] {
        assert!(v.get(k).is_some(), "{k}");
    }
    assert_eq!(v["t"].as_array().unwrap().len(), 161);
    assert!(v["metrics"]["iae"].is_f64());
    let c = json(&[
        "simulate",
        "--controller",
        "ifadrc",
        "--t-end",
        "0.02",
        "--continuous",
        "--format",
        "json",
    ]);
    let (ys, yc) = (v["y"].as_array().unwrap(), c["y"].as_array().unwrap());
    let gap = ys
        .iter()
        .zip(yc)
        .map(|(a, b)| (a.as_f64().unwrap() - b.as_f64().unwrap()).abs())
        .fold(0.0, f64::max);
    assert!(gap < 0.02, "sampled vs continuous: {gap}");
    let out = foadrc(&[
        "simulate",
        "--method",
        "oustaloup",
        "--order",
        "4",
        "--band",
        "1e-1:1e4",
        "--disturbance",
        "step:0.01:0.5",
        "--t-end",
        "0.02",
        "--format",
        "csv",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8(out.stdout)
        .unwrap()
        .starts_with("t,y,u,z1,z2,q_hat,f_true"));
    for (args, needle) in [
        (&["simulate", "--fs", "0"][..], "fs"),
        (&["simulate", "--fs", "-8000"][..], "fs"),
        (&["simulate", "--t-end", "0"][..], "t_end"),
        (&["simulate", "--t-end", "1e5"][..], "samples"),
        (
            &["simulate", "--method", "cfe", "--order", "99"][..],
            "order",
        ),
        (
            &["simulate", "--method", "oustaloup", "--band", "10:1"][..],
            "band",
        ),
        (&["simulate", "--disturbance", "ramp:1"][..], "disturbance"),
        (&["simulate", "--mu", "2.5"][..], "mu"),
    ] {
        let out = foadrc(args);
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// docs/output.md: every JSON output has `params` (echoing its inputs) and `units`, and the
/// same quantity has the same name everywhere.
#[test]
fn every_json_output_follows_the_contract() {
    let loop_keys = [
        "controller",
        "mu",
        "p",
        "q",
        "mu_error",
        "q_max",
        "a0",
        "b0",
        "b",
        "K",
        "omega_o",
        "beta1",
        "beta2",
    ];
    // A user plant without a0, b0 echoes neither (they would be the paper's unused values).
    let user_keys: Vec<&str> = loop_keys
        .iter()
        .copied()
        .filter(|k| *k != "a0" && *k != "b0")
        .collect();
    for args in [
        ["margins", "--plant", "1/(s^0.9 + 10)", "--delay", "1e-4"],
        ["stability", "--plant", "1/(s^0.9 + 10)", "--delay", "1e-4"],
    ] {
        let v = json(&[&args[..], &["--format", "json"]].concat());
        assert!(v["params"].get("a0").is_none() && v["params"].get("b0").is_none());
    }
    let commands: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec!["derive", "--controller", "fadrc"],
            vec!["controller", "mu", "p", "q"],
        ),
        (vec!["stability", "--k", "120"], loop_keys.to_vec()),
        (vec!["margins", "--fs", "8000"], loop_keys.to_vec()),
        (
            vec!["margins", "--plant", "1/(s^0.9 + 10)", "--delay", "1e-4"],
            user_keys.clone(),
        ),
        (
            vec!["stability", "--plant", "1/(s^0.9 + 10)", "--delay", "1e-4"],
            user_keys.clone(),
        ),
        (vec!["bode", "--omega", "1,10"], loop_keys.to_vec()),
        (vec!["mse", "--omega", "1,10"], loop_keys.to_vec()),
        (vec!["simulate", "--t-end", "0.005"], loop_keys.to_vec()),
        (
            vec!["simulate", "--t-end", "0.005", "--continuous"],
            loop_keys.to_vec(),
        ),
        (
            vec![
                "boundary",
                "--vary",
                "K",
                "--from",
                "1",
                "--to",
                "10",
                "--samples",
                "4",
            ],
            loop_keys.to_vec(),
        ),
        (
            vec![
                "tune",
                "--uncertain",
                "b0=0.5:2",
                "--grid",
                "3",
                "--k-range",
                "10:100",
                "--omega-o-range",
                "100:1000",
            ],
            loop_keys.to_vec(),
        ),
        (
            vec!["sweep", "--axis", "K=1,10", "--quiet"],
            vec!["base", "axes", "controllers"],
        ),
        (vec!["audit"], vec![]),
    ];
    for (args, echo) in commands {
        let mut a = args.clone();
        a.extend(["--format", "json"]);
        let v = json(&a);
        assert!(v["params"].is_object(), "{args:?}: no params object");
        assert!(v["units"].is_object(), "{args:?}: no units object");
        for k in echo {
            assert!(v["params"].get(k).is_some(), "{args:?}: params.{k} missing");
        }
        // Shared names: no command uses the old spellings (the echoed spec may list CSV
        // column names, so only the payload is read).
        let mut payload = v.clone();
        payload.as_object_mut().unwrap().remove("params");
        let text = payload.to_string();
        for old in [
            "\"coef\"",
            "\"unstable_count\"",
            "\"rise_time_s\"",
            "\"pole_re\"",
        ] {
            assert!(!text.contains(old), "{args:?} still writes {old}");
        }
        if v.get("margin").is_some() {
            assert_eq!(v["units"]["margin"], "rad", "{args:?}");
        }
    }
    // The K given is the K echoed; the paper's value when not given.
    assert_eq!(
        json(&["stability", "--k", "120", "--format", "json"])["params"]["K"],
        120.0
    );
    assert_eq!(
        json(&["bode", "--omega", "1", "--format", "json"])["params"]["K"],
        150.0
    );
}

#[test]
fn a_closed_stdout_ends_the_program_quietly() {
    use std::io::{BufRead, BufReader};
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args(["sweep", "--axis", "K=lin:1:1000:4000", "--quiet"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap(); // then the reader is dropped: the pipe closes, like `| head -1`
    assert!(first.starts_with("index,controller"));
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.code() == Some(0) || out.status.code() == Some(141),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn pictures_create_directories_and_refuse_other_formats() {
    let dir = std::env::temp_dir().join(format!("foadrc-pictures-{}", std::process::id()));
    let png = dir.join("a/b/s.png");
    let out = foadrc(&[
        "simulate",
        "--t-end",
        "0.01",
        "--format",
        "csv",
        "--png",
        png.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(std::fs::metadata(&png).unwrap().len() > 1000);
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("t,y,u"));
    for (flag, name) in [("--png", "x.jpg"), ("--svg", "x.png"), ("--png", "noext")] {
        let out = foadrc(&["bode", flag, name]);
        assert_eq!(out.status.code(), Some(1));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(name) && err.contains("accepted"), "{err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn simulate_says_when_a_loop_diverges_and_withholds_its_metrics() {
    let v = json(&[
        "simulate",
        "--k",
        "1000",
        "--omega-o",
        "3000",
        "--t-end",
        "0.05",
        "--format",
        "json",
    ]);
    assert_eq!(v["diverged"], true);
    let t = v["diverged_at"].as_f64().unwrap();
    assert!(t > 0.0 && t < 0.05);
    assert!(v["metrics"].is_null() && v["metrics_withheld"].as_str().unwrap().contains("diverged"));
    // A loop that settles keeps its metrics; the IADRC has no q_hat: null in JSON, empty in CSV.
    let ok = json(&[
        "simulate",
        "--controller",
        "iadrc",
        "--t-end",
        "0.05",
        "--format",
        "json",
    ]);
    assert_eq!(ok["diverged"], false);
    assert!(ok["metrics"]["settling_time"].is_f64() && ok["q_hat"].is_null());
    let csv = String::from_utf8(
        foadrc(&[
            "simulate",
            "--controller",
            "iadrc",
            "--t-end",
            "0.001",
            "--format",
            "csv",
        ])
        .stdout,
    )
    .unwrap();
    let row: Vec<&str> = csv.lines().nth(2).unwrap().split(',').collect();
    assert_eq!(row[5], "", "q_hat of the IADRC: {csv}");
    // Not a terminal here: JSON by default; the continuous loop has every series.
    let c = json(&["simulate", "--continuous", "--t-end", "0.01"]);
    for k in [
        "t", "y", "u", "z1", "z2", "q_hat", "f_true", "notes", "metrics",
    ] {
        assert!(c.get(k).is_some(), "continuous: {k}");
    }
    assert_eq!(
        c["u"].as_array().unwrap().len(),
        c["t"].as_array().unwrap().len()
    );
}
