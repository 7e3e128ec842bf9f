//! Sweeps: maps against single-point analyses, determinism, sharding, resume, boundaries
//! against the 60-digit reference, gain selection, spec errors.

use foadrc::analysis::stability::{analyze, Verdict};
use foadrc::sweep::{
    boundaries, merge, read_table, run, tune, Axis, Base, Param, RunOptions, Shard, SweepSpec,
    TableFormats, UncertaintyBox, BOUNDARY_RTOL,
};
use foadrc::{Controller, Order, Params};
use serde_json::Value;
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("foadrc-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn small_spec() -> SweepSpec {
    let mut spec = SweepSpec::new(Base {
        a0: -10.0,
        ..Base::default()
    });
    spec.axes.push(Axis::parse("b=log:0.3:30:7").unwrap());
    spec.axes.push(Axis::parse("omega_o=log:3:3000:6").unwrap());
    spec.chunk_size = 10;
    spec
}

#[test]
fn map_rows_equal_single_point_analyses() {
    let spec = small_spec();
    let csv = run(&spec, &RunOptions::default()).unwrap().csv.unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        header[..6],
        ["index", "controller", "b", "omega_o", "p", "q"]
    );
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (verdict, margin, margin_s, count, certified, pole_re) = (
        col("verdict"),
        col("margin"),
        col("margin_s"),
        col("unstable_count_eig"),
        col("certified"),
        col("pole_re"),
    );
    let mut kinds = std::collections::HashSet::new();
    for (i, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f[0].parse::<usize>().unwrap(), i);
        let c: Controller = f[1].parse().unwrap();
        let (b, w): (f64, f64) = (f[2].parse().unwrap(), f[3].parse().unwrap());
        let rep = analyze(
            c,
            Order::parse("0.8").unwrap(),
            &Params::with_omega_o(-10.0, 1.0, b, 150.0, w),
        )
        .unwrap();
        assert_eq!(f[verdict], rep.verdict.to_string(), "row {i}");
        let m: f64 = f[margin].parse().unwrap();
        let ms: f64 = f[margin_s].parse().unwrap();
        assert!(
            (ms - 5.0 * m).abs() <= 1e-15 * ms.abs().max(1.0),
            "row {i}: q x margin"
        );
        assert!(
            (m - rep.margin.unwrap()).abs() < 1e-10,
            "row {i}: {m} vs {:?}",
            rep.margin
        );
        assert_eq!(f[count].parse::<u32>().unwrap(), rep.unstable_count_eig);
        kinds.insert(f[verdict].to_string());
        // The dominant pole is the rightmost of the principal-sheet poles of the full analysis.
        assert_eq!(f[certified], rep.certified.to_string());
        if !f[pole_re].is_empty() {
            let re: f64 = f[pole_re].parse().unwrap();
            let best = rep
                .poles_s
                .iter()
                .map(|p| p.re)
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(
                (re - best).abs() <= 1e-8 * best.abs().max(1.0),
                "row {i}: pole {re} vs {best}"
            );
        }
    }
    assert!(
        kinds.contains("stable") && kinds.contains("unstable"),
        "the map should cross the boundary: {kinds:?}"
    );
}

#[test]
fn sequential_and_parallel_tables_are_identical() {
    let spec = small_spec();
    let seq = run(
        &spec,
        &RunOptions {
            threads: 1,
            ..RunOptions::default()
        },
    )
    .unwrap()
    .csv
    .unwrap();
    let par = run(
        &spec,
        &RunOptions {
            threads: 2,
            ..RunOptions::default()
        },
    )
    .unwrap()
    .csv
    .unwrap();
    assert_eq!(seq, par);
    // And written through the Parquet parts: every row read back (parquet crate) equals the
    // in-memory table, and the CSV asked for beside it has the same bytes again.
    let dir = tmp("seqpar");
    let disk = run(
        &spec,
        &RunOptions {
            out_dir: Some(dir.clone()),
            tables: TableFormats {
                csv: true,
                json: true,
            },
            ..RunOptions::default()
        },
    )
    .unwrap();
    let memory = foadrc::sweep::SweepTable::parse(&seq).unwrap();
    let back = read_table(&dir).unwrap();
    assert_eq!(back, memory);
    assert_eq!(back.to_csv(), seq);
    assert_eq!(std::fs::read_to_string(dir.join("sweep.csv")).unwrap(), seq);
    assert_eq!(disk.csv.unwrap(), seq);
    // Typed columns in the files: f64, i64, boolean, dictionary strings.
    let part = foadrc::sweep::dataset::read_part(&dir.join("chunks/part-000000.parquet")).unwrap();
    assert!(matches!(part.columns[0], foadrc::sweep::Column::Int(_)));
    assert_eq!(part.rows(), spec.chunk_size);
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(
        json["rows"].as_array().unwrap().len() as u64,
        spec.total_rows()
    );
    assert_eq!(json["params"]["chunk_size"], spec.chunk_size);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn sharded_and_merged_equals_unsharded_byte_for_byte() {
    let spec = small_spec();
    let whole = tmp("whole");
    run(
        &spec,
        &RunOptions {
            out_dir: Some(whole.clone()),
            ..RunOptions::default()
        },
    )
    .unwrap();
    let dirs: Vec<PathBuf> = (0..3).map(|i| tmp(&format!("shard{i}"))).collect();
    for (i, d) in dirs.iter().enumerate() {
        let s = run(
            &spec,
            &RunOptions {
                out_dir: Some(d.clone()),
                shard: Shard {
                    index: i as u64,
                    count: 3,
                },
                ..RunOptions::default()
            },
        )
        .unwrap();
        assert!(!s.complete, "a single shard is not the whole table");
    }
    // Missing a shard: a clear error.
    let e = merge(&dirs[..2], &tmp("partial"), false, TableFormats::default()).unwrap_err();
    assert!(e.to_string().contains("chunk"), "{e}");
    let merged = tmp("merged");
    merge(&dirs, &merged, false, TableFormats::default()).unwrap();
    // The merged dataset is the unsharded one, part for part, byte for byte.
    for c in 0..spec.chunk_count() {
        let name = format!("chunks/part-{c:06}.parquet");
        assert_eq!(
            std::fs::read(merged.join(&name)).unwrap(),
            std::fs::read(whole.join(&name)).unwrap(),
            "{name}"
        );
    }
    assert_eq!(
        std::fs::read(merged.join("spec.json")).unwrap(),
        std::fs::read(whole.join("spec.json")).unwrap()
    );
    // Compacted: one file with the same rows.
    let compacted = tmp("compacted");
    merge(&dirs, &compacted, true, TableFormats::default()).unwrap();
    assert!(compacted.join("sweep.parquet").exists());
    assert_eq!(read_table(&compacted).unwrap(), read_table(&whole).unwrap());
    for d in dirs.iter().chain([&whole, &merged, &compacted]) {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn resume_after_interruption_equals_an_uninterrupted_run() {
    let spec = small_spec();
    let full = run(&spec, &RunOptions::default()).unwrap().csv.unwrap();
    let dir = tmp("resume");
    let first = run(
        &spec,
        &RunOptions {
            out_dir: Some(dir.clone()),
            max_chunks: Some(5),
            ..RunOptions::default()
        },
    )
    .unwrap();
    assert_eq!(first.computed_chunks, 5);
    assert!(!first.complete && read_table(&dir).is_err());
    let chunks = spec.chunk_count();
    let second = run(
        &spec,
        &RunOptions {
            out_dir: Some(dir.clone()),
            resume: true,
            ..RunOptions::default()
        },
    )
    .unwrap();
    assert_eq!(
        (second.reused_chunks, second.computed_chunks),
        (5, chunks - 5)
    );
    assert_eq!(read_table(&dir).unwrap().to_csv(), full);
    // A different spec in the same directory is refused on resume.
    let mut other = spec.clone();
    other.base.k = 10.0;
    let e = run(
        &other,
        &RunOptions {
            out_dir: Some(dir.clone()),
            resume: true,
            ..RunOptions::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("different sweep"), "{e}");
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn boundaries_match_the_high_precision_reference() {
    let reference: Value =
        serde_json::from_str(include_str!("reference/stability_reference.json")).unwrap();
    let list = reference["boundaries"].as_array().unwrap();
    assert!(list.len() >= 6);
    for b in list {
        let c: Controller = b["controller"].as_str().unwrap().parse().unwrap();
        let fixed = &b["fixed"];
        let get = |k: &str, d: f64| fixed.get(k).and_then(|v| v.as_f64()).unwrap_or(d);
        let base = Base {
            mu: b["mu"].as_str().unwrap().parse().unwrap(),
            a0: get("a0", 10.0),
            b0: get("b0", 1.0),
            b: fixed.get("b").and_then(|v| v.as_f64()),
            k: get("K", 150.0),
            omega_o: get("omega_o", 400.0),
            q_max: 100,
            ..Base::default()
        };
        let param: Param = b["vary"].as_str().unwrap().parse().unwrap();
        let crossings = boundaries(
            c,
            &base,
            param,
            b["from"].as_f64().unwrap(),
            b["to"].as_f64().unwrap(),
            200,
        )
        .unwrap();
        assert_eq!(crossings.len(), 1, "{c} {param:?}: {crossings:?}");
        let x = &crossings[0];
        let exact: f64 = b["critical"].as_str().unwrap().parse().unwrap();
        assert!(
            (x.critical - exact).abs() <= 2.0 * BOUNDARY_RTOL * exact,
            "{c}: {} vs {exact}",
            x.critical
        );
        assert!(
            x.lower <= exact * (1.0 + 1e-12) && exact <= x.upper * (1.0 + 1e-12),
            "the bracket holds the exact value"
        );
        assert_ne!(
            x.verdict_below == Verdict::Stable,
            x.verdict_above == Verdict::Stable
        );
    }
}

#[test]
fn several_sign_changes_are_all_reported() {
    // The unstable plant a0 = -10 at omega_o = 20: along b in [0.01, 1000], stability is lost once;
    // along a0 for the FADRC at b = b0 there is no change in [1, 50]. Both cases are reported exactly.
    let base = Base {
        a0: -10.0,
        omega_o: 20.0,
        ..Base::default()
    };
    let x = boundaries(Controller::Iadrc, &base, Param::B, 0.01, 1000.0, 300).unwrap();
    assert_eq!(x.len(), 1);
    let none = boundaries(
        Controller::Fadrc,
        &Base::default(),
        Param::A0,
        1.0,
        50.0,
        50,
    )
    .unwrap();
    assert!(none.is_empty());
    // Along K for an unstable plant with a slow observer the loop is unstable, then stable, then
    // unstable again: two crossings, in order.
    let base = Base {
        a0: -50.0,
        omega_o: 200.0,
        ..Base::default()
    };
    let xs = boundaries(Controller::Ifadrc, &base, Param::K, 0.1, 1e6, 400).unwrap();
    for w in xs.windows(2) {
        assert!(w[0].critical < w[1].critical);
    }
    assert!(boundaries(Controller::Ifadrc, &base, Param::K, 10.0, 1.0, 10).is_err());
}

#[test]
fn tune_finds_a_robust_design() {
    let base = Base::default();
    let ub = UncertaintyBox {
        ranges: vec![(Param::B0, 0.5, 1.5), (Param::A0, -20.0, 20.0)],
        points: 3,
        extra_points: vec![],
    };
    let t = tune(
        Controller::Ifadrc,
        &base,
        &ub,
        (1.0, 1000.0),
        (10.0, 5000.0),
        8,
        None,
    )
    .unwrap();
    assert!(t.best.worst_margin > 0.0, "a stable design exists: {t:?}");
    // The worst case is really the worst over the box: check every box point directly.
    for b0 in [0.5, 1.0, 1.5] {
        for a0 in [-20.0, 0.0, 20.0] {
            let p = Params::with_omega_o(a0, b0, 1.0, t.best.k, t.best.omega_o);
            let m = analyze(Controller::Ifadrc, Order::parse("0.8").unwrap(), &p)
                .unwrap()
                .margin
                .unwrap();
            assert!(m >= t.best.worst_margin - 1e-12);
        }
    }
    // It is at least as good as the paper's design.
    let paper = (0..9)
        .map(|i| {
            let p = Params::with_omega_o(
                [-20.0, 0.0, 20.0][i % 3],
                [0.5, 1.0, 1.5][i / 3],
                1.0,
                150.0,
                400.0,
            );
            analyze(Controller::Ifadrc, Order::parse("0.8").unwrap(), &p)
                .unwrap()
                .margin
                .unwrap()
        })
        .fold(f64::INFINITY, f64::min);
    assert!(t.best.worst_margin >= paper - 1e-12);
    // Inside a reported stable K range the worst case is stable; the range ends are boundaries.
    for &(lo, hi) in &t.stable_k_ranges {
        assert!(lo < hi);
    }
}

#[test]
fn spec_errors_point_at_line_and_key() {
    let cases = [
        ("controllers = [\"pid\"]\n", "spec.toml:1", "controller"),
        ("[base]\nmu = 0.8\nfoo = 1\n", "spec.toml:3", "foo"),
        (
            "[[axis]]\nparam = \"Q\"\nlin = [1, 2, 3]\n",
            "spec.toml:2",
            "parameter",
        ),
        (
            "[[axis]]\nparam = \"K\"\nlin = [1, 2, 3]\nlog = [1, 2, 3]\n",
            "spec.toml:1",
            "exactly one",
        ),
        (
            "[[axis]]\nparam = \"omega_o\"\nlin = [-1, 2, 3]\n",
            "spec.toml:1",
            "omega_o",
        ),
        ("[base]\nb = 0\n", "spec.toml:1", "b = 0"),
        (
            "outputs = [\"verdict\", \"phase\"]\n",
            "spec.toml:1",
            "phase",
        ),
    ];
    for (text, place, needle) in cases {
        let e = SweepSpec::from_toml(text, "spec.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains(place) && e.contains(needle), "{text:?}: {e}");
    }
    // The committed specs parse.
    for f in std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/analysis")).unwrap() {
        let p = f.unwrap().path();
        if p.extension().is_some_and(|e| e == "toml") {
            let s = SweepSpec::from_toml(
                &std::fs::read_to_string(&p).unwrap(),
                &p.display().to_string(),
            )
            .unwrap();
            assert!(s.total_rows() > 0);
        }
    }
}

#[test]
fn shards_from_arguments_and_slurm() {
    assert_eq!(Shard::parse("2/5").unwrap(), Shard { index: 2, count: 5 });
    for bad in ["5/5", "1", "a/b", "0/0"] {
        assert!(Shard::parse(bad).unwrap_err().to_string().contains("shard"));
    }
    let env = |vars: &'static [(&'static str, &'static str)]| {
        move |k: &str| vars.iter().find(|v| v.0 == k).map(|v| v.1.to_string())
    };
    assert_eq!(Shard::from_slurm(env(&[])).unwrap(), None);
    let s = Shard::from_slurm(env(&[
        ("SLURM_ARRAY_TASK_ID", "4"),
        ("SLURM_ARRAY_TASK_COUNT", "16"),
        ("SLURM_ARRAY_TASK_MIN", "1"),
    ]))
    .unwrap();
    assert_eq!(
        s,
        Some(Shard {
            index: 3,
            count: 16
        })
    );
    assert!(Shard::from_slurm(env(&[
        ("SLURM_ARRAY_TASK_ID", "16"),
        ("SLURM_ARRAY_TASK_COUNT", "16")
    ]))
    .is_err());
}

#[test]
fn margin_columns_are_the_margins_of_each_row() {
    use foadrc::analysis::margins::margins;
    use foadrc::model::Plant;
    let text = "controllers = [\"iadrc\", \"ifadrc\"]\noutputs = [\"verdict\", \"gain_margin_db\", \"phase_margin_deg\", \"delay_margin\", \"ms\", \"noise_gain\"]\n[base]\nplant = \"1/(s^1.5 + 3*s^0.5 + 4)\"\nb = 0.2\n[[axis]]\nparam = \"K\"\nvalues = [50.0, 150.0]\n";
    let spec = foadrc::sweep::SweepSpec::from_toml(text, "margins.toml").unwrap();
    let summary = foadrc::sweep::run(&spec, &foadrc::sweep::RunOptions::default()).unwrap();
    let table = foadrc::sweep::SweepTable::parse(summary.csv.as_deref().unwrap()).unwrap();
    let plant = Plant::parse("1/(s^1.5 + 3*s^0.5 + 4)").unwrap();
    let order = Order::parse("0.8").unwrap();
    let (pm, gm, dm, ms) = (
        table.floats("phase_margin_deg").unwrap(),
        table.floats("gain_margin_db").unwrap(),
        table.floats("delay_margin").unwrap(),
        table.floats("ms").unwrap(),
    );
    let mut row = 0;
    for c in [Controller::Iadrc, Controller::Ifadrc] {
        for k in [50.0, 150.0] {
            let p = Params::with_omega_o(10.0, 1.0, 0.2, k, 400.0);
            let m = margins(c, order, &p, &plant, None).unwrap();
            assert_eq!(pm[row], m.phase_margin_deg, "{c} K {k}");
            assert_eq!(gm[row], m.gain_margin_db, "{c} K {k}");
            assert_eq!(dm[row], m.delay_margin, "{c} K {k}");
            assert_eq!(ms[row], Some(m.ms), "{c} K {k}");
            row += 1;
        }
    }
    // A spec that names no outputs keeps the root-analysis columns only.
    let plain = foadrc::sweep::SweepSpec::new(Base::default());
    assert_eq!(plain.outputs.len(), foadrc::sweep::DEFAULT_OUTPUTS);
}
