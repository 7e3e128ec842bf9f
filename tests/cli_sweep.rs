//! The command line's sweeps, boundaries and merges: outputs, resumption and messages.

mod common;
use common::{foadrc, json};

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
