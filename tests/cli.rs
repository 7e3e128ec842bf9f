//! The command line: output schemas, exit codes and messages for bad input.

use serde_json::Value;
use std::process::{Command, Output};

fn foadrc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args(args)
        .output()
        .expect("run foadrc")
}

fn json(args: &[&str]) -> Value {
    let out = foadrc(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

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
fn sweep_boundary_tune_merge_from_the_command_line() {
    let out = foadrc(&[
        "sweep",
        "--axis",
        "K=lin:1:100:3",
        "--controller",
        "ifadrc,iadrc",
        "--quiet",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let csv = String::from_utf8(out.stdout).unwrap();
    assert_eq!(csv.lines().count(), 7);
    assert!(csv.starts_with("index,controller,K,p,q,verdict,margin"));
    let v = json(&[
        "sweep",
        "--axis",
        "a0=-20,0,20",
        "--format",
        "json",
        "--quiet",
    ]);
    assert_eq!(v["rows"].as_array().unwrap().len(), 9);
    let v = json(&[
        "boundary",
        "--controller",
        "ifadrc",
        "--vary",
        "b",
        "--from",
        "1",
        "--to",
        "1000",
        "--a0",
        "-10",
        "--omega-o",
        "20",
        "--format",
        "json",
    ]);
    for k in [
        "parameter",
        "critical",
        "lower",
        "upper",
        "verdict_below",
        "verdict_above",
        "crossings",
    ] {
        assert!(v.get(k).is_some(), "{k}");
    }
    assert_eq!(v["verdict_below"], "stable");
    let v = json(&[
        "tune",
        "--objective",
        "margin",
        "--uncertain",
        "b0=0.5:1.5",
        "--uncertain",
        "a0=-20:20",
        "--grid",
        "6",
        "--format",
        "json",
    ]);
    assert!(v["best"]["worst_margin"].as_f64().unwrap() > 0.0);
    // Shards and merge through the CLI, against an unsharded run.
    let base = std::env::temp_dir().join(format!("foadrc-cli-sweep-{}", std::process::id()));
    let d = |n: &str| base.join(n).to_str().unwrap().to_string();
    let args = [
        "sweep",
        "--axis",
        "b=log:0.5:20:9",
        "--axis",
        "omega_o=log:5:500:8",
        "--a0",
        "-10",
        "--chunk-size",
        "16",
        "--quiet",
    ];
    let run = |extra: &[&str]| {
        let mut a = args.to_vec();
        a.extend_from_slice(extra);
        let o = foadrc(&a);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    run(&["--out", &d("whole")]);
    run(&["--out", &d("s0"), "--shard", "0/2"]);
    run(&["--out", &d("s1"), "--shard", "1/2"]);
    let m = foadrc(&[
        "merge",
        &d("s0"),
        &d("s1"),
        "--out",
        &d("merged"),
        "--table",
        "csv",
    ]);
    assert!(m.status.success());
    // The merged dataset is the unsharded one, part for part; the CSV asked for is its table.
    let names: Vec<String> = std::fs::read_dir(base.join("whole/chunks"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 14, "{names:?}"); // 3 x 9 x 8 rows in chunks of 16
    for n in &names {
        assert_eq!(
            std::fs::read(base.join("merged/chunks").join(n)).unwrap(),
            std::fs::read(base.join("whole/chunks").join(n)).unwrap()
        );
    }
    let table = foadrc::sweep::read_table(&base.join("whole")).unwrap();
    assert_eq!(
        std::fs::read_to_string(base.join("merged/sweep.csv")).unwrap(),
        table.to_csv()
    );
    // --table without --out is an error naming it.
    let e = foadrc(&["sweep", "--axis", "K=1,2", "--table", "csv", "--quiet"]);
    assert!(String::from_utf8_lossy(&e.stderr).contains("table"));
    for f in [
        "map_iadrc.png",
        "map_fadrc.svg",
        "map_ifadrc.png",
        "map_boundaries.png",
    ] {
        assert!(
            base.join("whole").join(f).exists() && base.join("merged").join(f).exists(),
            "{f}"
        );
    }
    std::fs::remove_dir_all(&base).unwrap();
}

#[test]
fn bad_sweep_input() {
    for (args, needle) in [
        (&["sweep", "--axis", "Q=lin:1:2:3"][..], "parameter"),
        (&["sweep", "--axis", "K=lin:1:2"][..], "axis"),
        (&["sweep", "--axis", "omega_o=log:-1:2:3"][..], "axis"),
        (&["sweep", "--axis", "b=0,1"][..], "b = 0"),
        (&["sweep", "--shard", "0/2"][..], "--out"),
        (&["sweep", "--resume"][..], "--out"),
        (
            &["sweep", "/nonexistent/spec.toml"][..],
            "/nonexistent/spec.toml",
        ),
        (
            &["boundary", "--vary", "zeta", "--from", "1", "--to", "2"][..],
            "parameter",
        ),
        (
            &["boundary", "--vary", "K", "--from", "2", "--to", "1"][..],
            "from/to",
        ),
        (&["tune", "--uncertain", "K=1:2"][..], "design variables"),
        (&["tune", "--k-range", "5"][..], "k_range"),
        (
            &["merge", "/nonexistent-shard", "--out", "/tmp/x"][..],
            "/nonexistent-shard",
        ),
    ] {
        let out = foadrc(args);
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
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
fn a_sweep_directory_of_another_run_is_refused_unless_resumed_or_forced() {
    let dir = std::env::temp_dir().join(format!("foadrc-refuse-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let d = dir.to_str().unwrap();
    let sweep = |axis: &str, extra: &[&str]| {
        let mut a = vec![
            "sweep",
            "--axis",
            axis,
            "--axis",
            "omega_o=100,400",
            "--out",
            d,
            "--quiet",
        ];
        a.extend_from_slice(extra);
        foadrc(&a)
    };
    assert!(sweep("K=10,100", &[]).status.success());
    assert!(dir.join("map_ifadrc.png").exists());
    let again = sweep("K=10,100", &[]);
    assert_eq!(again.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    assert!(sweep("K=10,100", &["--resume"]).status.success());
    // Another sweep with --force: nothing of the first one stays (its map had 2 x 2 cells).
    let other = foadrc(&[
        "sweep", "--axis", "K=1,2,3", "--out", d, "--quiet", "--force",
    ]);
    assert!(
        other.status.success(),
        "{}",
        String::from_utf8_lossy(&other.stderr)
    );
    assert!(!dir.join("map_ifadrc.png").exists(), "a stale map stayed");
    assert_eq!(foadrc::sweep::read_table(&dir).unwrap().rows(), 9);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn boundary_states_both_sides_and_the_resolution_it_has() {
    let none = foadrc(&["boundary", "--vary", "K", "--from", "1", "--to", "10"]);
    let text = String::from_utf8_lossy(&none.stdout);
    assert!(
        text.contains("no change")
            && text.contains("stable at K = 1")
            && text.contains("stable at K = 10"),
        "{text}"
    );
    let v = json(&[
        "boundary",
        "--vary",
        "mu",
        "--from",
        "0.05",
        "--to",
        "1.95",
        "--a0",
        "-10",
        "--omega-o",
        "20",
        "--format",
        "json",
    ]);
    let c = &v["crossings"][0];
    let (lo, hi) = (
        c["lower_order"].as_str().unwrap(),
        c["upper_order"].as_str().unwrap(),
    );
    let value = |t: &str| {
        let (p, q) = t.split_once('/').unwrap();
        p.parse::<f64>().unwrap() / q.parse::<f64>().unwrap()
    };
    // The bracket is the two orders actually analysed, not a 1e-9 interval between them.
    assert_eq!(c["lower"].as_f64().unwrap(), value(lo));
    assert_eq!(c["upper"].as_f64().unwrap(), value(hi));
    assert!(value(hi) - value(lo) > 1e-6);
    assert_eq!(
        (v["verdict_at_from"].as_str(), v["verdict_at_to"].as_str()),
        (Some("stable"), Some("unstable"))
    );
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
