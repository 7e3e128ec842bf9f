//! The sweep dataset as users meet it: killed at random points and resumed, and read by a real
//! dataframe library (pyarrow, polars or DuckDB; `.ci/run` installs pyarrow in a venv and sets
//! `FOADRC_PYTHON`).

mod common;

use common::Lcg;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("foadrc-dataset-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A sweep slow enough to be killed mid-way on one thread: degree-273 polynomials (mu = 0.73),
/// 36 chunks of 100 rows.
fn sweep_args(out: &Path) -> Vec<String> {
    [
        "sweep",
        "--controller",
        "ifadrc",
        "--mu",
        "0.73",
        "--axis",
        "K=log:1:1000:60",
        "--axis",
        "omega_o=log:10:5000:60",
        "--chunk-size",
        "100",
        "--threads",
        "1",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Every file in `dir` and `dir/chunks` that a reader or a rerun could meet, with the
/// temporaries among them named (for a loud failure message).
fn listing(dir: &Path) -> String {
    let mut out = String::new();
    for sub in [dir.to_path_buf(), dir.join("chunks")] {
        if let Ok(names) = std::fs::read_dir(&sub) {
            let mut names: Vec<String> = names
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            names.sort();
            for n in names {
                let tag = if foadrc::io::is_temporary(&n) {
                    "   <- a killed run's temporary"
                } else {
                    ""
                };
                out.push_str(&format!("  {}/{n}{tag}\n", sub.display()));
            }
        }
    }
    out
}

fn finished_parts(dir: &Path) -> usize {
    std::fs::read_dir(dir.join("chunks"))
        .map(|d| {
            d.flatten()
                .filter(|e| e.file_name().to_string_lossy().starts_with("part-"))
                .count()
        })
        .unwrap_or(0)
}

/// Killed with SIGKILL at points of the run's own progress (not after a fixed sleep, so the
/// test does the same on an idle and on a loaded machine): each round waits until the run has
/// finished at least one more part than before, then kills it wherever it is, usually inside
/// the next part's write. The last `--resume` must give the reference dataset byte for byte and
/// leave no temporary.
#[test]
fn killed_at_random_points_and_resumed_the_dataset_is_identical() {
    let reference = tmp("reference");
    let status = Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args(sweep_args(&reference))
        .output()
        .unwrap();
    assert!(status.status.success());
    let parts = files(&reference.join("chunks"));
    assert_eq!(parts.len(), 36);
    let dir = tmp("killed");
    let mut rng = Lcg(14);
    let mut kills = 0;
    for _ in 0..6 {
        let before = finished_parts(&dir);
        let mut child = Command::new(env!("CARGO_BIN_EXE_foadrc"))
            .args(sweep_args(&dir))
            .arg("--resume")
            .spawn()
            .unwrap();
        // One to three more finished parts, then a short random wait inside the next one.
        let target = before + 1 + (rng.next() * 3.0) as usize;
        while child.try_wait().unwrap().is_none() && finished_parts(&dir) < target {
            std::thread::sleep(Duration::from_millis(1));
        }
        std::thread::sleep(Duration::from_micros((rng.next() * 3000.0) as u64));
        // SIGKILL: no handler runs, a part being written stays a hidden temporary file.
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap();
            kills += 1;
        }
        child.wait().unwrap();
    }
    // At most 6 x 3 of the 36 parts are waited for, so every round kills a running sweep
    // (whatever the machine's speed); a round that found it finished would be a test defect.
    assert_eq!(
        kills,
        6,
        "a round found the sweep finished:\n{}",
        listing(&dir)
    );
    let done = Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args(sweep_args(&dir))
        .arg("--resume")
        .output()
        .unwrap();
    assert!(
        done.status.success(),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    // Every part byte for byte, the spec, and nothing else in the dataset directory.
    assert_eq!(
        files(&dir.join("chunks")),
        parts,
        "stray files after resume:\n{}",
        listing(&dir)
    );
    for p in &parts {
        assert_eq!(
            std::fs::read(dir.join("chunks").join(p)).unwrap(),
            std::fs::read(reference.join("chunks").join(p)).unwrap(),
            "{p}"
        );
    }
    assert_eq!(
        std::fs::read(dir.join("spec.json")).unwrap(),
        std::fs::read(reference.join("spec.json")).unwrap()
    );
    let _ = std::fs::remove_dir_all(&reference);
    let _ = std::fs::remove_dir_all(&dir);
}

fn foadrc(args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "foadrc {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Plant what killed runs leave (a part, a table, a map and a spec temporary, of other PIDs)
/// and check that `--resume`, `--force` and `merge` remove them or never take them for output.
#[test]
fn stale_temporaries_are_removed_by_resume_force_and_merge() {
    let dir = tmp("stale");
    let d = dir.to_str().unwrap();
    let small = [
        "sweep",
        "--controller",
        "iadrc",
        "--axis",
        "K=log:1:1000:6",
        "--axis",
        "omega_o=log:10:5000:5",
        "--chunk-size",
        "4",
        "--quiet",
        "--out",
        d,
    ];
    foadrc(&small);
    let reference: Vec<(String, Vec<u8>)> = files(&dir.join("chunks"))
        .into_iter()
        .map(|p| {
            let bytes = std::fs::read(dir.join("chunks").join(&p)).unwrap();
            (p, bytes)
        })
        .collect();
    assert_eq!(reference.len(), 8);
    let plant = |dir: &Path| {
        for (sub, name) in [
            ("chunks", ".part-000002.parquet.tmp999"),
            ("chunks", ".part-000005.parquet.tmp26645"),
            ("", ".map_stable.png.tmp31337.png"),
            ("", ".sweep.csv.tmp12"),
            ("", ".spec.json.tmp7"),
        ] {
            std::fs::write(dir.join(sub).join(name), "PAR1 half").unwrap();
        }
    };
    let temporaries = |dir: &Path| -> Vec<String> {
        [dir.to_path_buf(), dir.join("chunks")]
            .iter()
            .flat_map(|d| foadrc::io::temporaries(d))
            .map(|p| p.display().to_string())
            .collect()
    };
    // --resume: the missing part is rewritten, every temporary goes.
    plant(&dir);
    std::fs::remove_file(dir.join("chunks/part-000002.parquet")).unwrap();
    let mut resume = small.to_vec();
    resume.push("--resume");
    foadrc(&resume);
    assert!(
        temporaries(&dir).is_empty(),
        "after --resume:\n{}",
        listing(&dir)
    );
    for (p, bytes) in &reference {
        assert_eq!(
            &std::fs::read(dir.join("chunks").join(p)).unwrap(),
            bytes,
            "{p}"
        );
    }
    // Without a flag the directory (temporaries alone count too) is refused.
    let other = tmp("stale-only");
    std::fs::create_dir_all(other.join("chunks")).unwrap();
    std::fs::write(other.join("chunks/.part-000000.parquet.tmp5"), "x").unwrap();
    let mut into_other = small.to_vec();
    let o = other.to_str().unwrap();
    *into_other.last_mut().unwrap() = o;
    let refused = Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args(&into_other)
        .output()
        .unwrap();
    assert!(!refused.status.success());
    assert!(
        String::from_utf8_lossy(&refused.stderr).contains("--force"),
        "{}",
        String::from_utf8_lossy(&refused.stderr)
    );
    // --force: everything of the earlier run goes, temporaries included.
    plant(&dir);
    let mut force = small.to_vec();
    force.push("--force");
    foadrc(&force);
    assert!(
        temporaries(&dir).is_empty(),
        "after --force:\n{}",
        listing(&dir)
    );
    assert_eq!(files(&dir.join("chunks")).len(), 8);
    // merge: a shard's temporaries are not copied, and those of a killed merge in --out go.
    plant(&dir);
    let merged = tmp("stale-merged");
    std::fs::create_dir_all(merged.join("chunks")).unwrap();
    plant(&merged);
    foadrc(&["merge", d, "--out", merged.to_str().unwrap()]);
    assert!(
        temporaries(&merged).is_empty(),
        "after merge:\n{}",
        listing(&merged)
    );
    for (p, bytes) in &reference {
        assert_eq!(
            &std::fs::read(merged.join("chunks").join(p)).unwrap(),
            bytes,
            "{p}"
        );
    }
    // The table as read ignores the temporaries that stand in the shard.
    assert_eq!(temporaries(&dir).len(), 5);
    let table = foadrc::sweep::read_table(&dir).unwrap();
    assert_eq!(table.rows(), 30);
    assert_eq!(table, foadrc::sweep::read_table(&merged).unwrap());
    for d in [&dir, &other, &merged] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// The dataset read by pyarrow (or polars, DuckDB) equals the CSV table cell for cell, typed.
#[test]
fn a_dataframe_library_reads_the_dataset_as_written() {
    let dir = tmp("python");
    let out = Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args([
            "sweep",
            "--axis",
            "K=log:1:1000:30",
            "--axis",
            "omega_o=log:10:5000:20",
            "--a0",
            "-10",
            "--chunk-size",
            "300",
            "--table",
            "csv",
            "--quiet",
            "--out",
            dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let python = std::env::var("FOADRC_PYTHON").unwrap_or_else(|_| "python3".into());
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference/read_dataset.py");
    let run = Command::new(&python)
        .arg(&script)
        .arg(&dir)
        .arg(dir.join("sweep.csv"))
        .output();
    let run = match run {
        Ok(r) => r,
        Err(e) => {
            assert!(
                std::env::var("CI").is_err(),
                "CI must provide a Python with pyarrow (FOADRC_PYTHON): {e}"
            );
            eprintln!("\n*** SKIPPED: no Python ({python}: {e}); the dataset was not read by a dataframe library ***\n");
            return;
        }
    };
    if run.status.code() == Some(3) {
        assert!(
            std::env::var("CI").is_err(),
            "CI must install pyarrow for {python}: {}",
            String::from_utf8_lossy(&run.stderr)
        );
        eprintln!(
            "\n*** SKIPPED: {python} has none of pyarrow, polars, duckdb (pip install pyarrow); the dataset was not read by a dataframe library ***\n"
        );
        return;
    }
    assert!(
        run.status.success(),
        "{}{}",
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr)
    );
    let said = String::from_utf8_lossy(&run.stdout);
    assert!(said.contains("1800 rows"), "{said}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// `--refine-boundary`: every point of the maps' stability boundary lies where the verdict
/// changes (checked on both sides, 1e-6 relative along its grid edge); without it the points
/// are the linear interpolation of the margin, inside the same grid cell.
#[test]
fn the_refined_boundary_sits_where_the_verdict_changes() {
    use foadrc::output::figures::{boundary_contour, stability_field};
    use foadrc::sweep::{run, Axis, Base, RunOptions, SweepSpec};
    use foadrc::Controller;
    let mut spec = SweepSpec::new(Base {
        a0: -10.0,
        ..Base::default()
    });
    spec.controllers = vec![Controller::Ifadrc];
    spec.set_axis(Axis::parse("b=log:0.5:20:9").unwrap());
    spec.set_axis(Axis::parse("omega_o=log:5:500:8").unwrap());
    let table = run(&spec, &RunOptions::default()).unwrap().table.unwrap();
    let (ys, xs) = (
        spec.axes[0].values().unwrap(),
        spec.axes[1].values().unwrap(),
    );
    let margins = table.floats("margin").unwrap();
    let verdicts = table.texts("verdict").unwrap();
    let stable: Vec<bool> = verdicts.iter().map(|v| v == "stable").collect();
    let field = stability_field(margins, &stable, verdicts.iter());
    let verdict_at = |b: f64, w: f64| {
        let mut base = spec.base.with_b_fixed();
        base.b = Some(b);
        base.omega_o = w;
        let (order, params) = base.resolve().unwrap();
        foadrc::analysis::stability::analyze(Controller::Ifadrc, order, &params)
            .unwrap()
            .verdict
    };
    let refined = boundary_contour(&spec, Controller::Ifadrc, (&xs, &ys), &field, true);
    let linear = boundary_contour(&spec, Controller::Ifadrc, (&xs, &ys), &field, false);
    assert!(!refined.is_empty() && refined.len() == linear.len());
    let on_grid = |v: f64, grid: &[f64]| grid.iter().any(|g| (g.log10() - v).abs() < 1e-12);
    let mut checked = 0;
    for seg in &refined {
        for &(tx, ty) in seg {
            let (w, b) = (10f64.powf(tx), 10f64.powf(ty));
            let (lo, hi) = if on_grid(tx, &xs) {
                (
                    verdict_at(b * (1.0 - 1e-6), w),
                    verdict_at(b * (1.0 + 1e-6), w),
                )
            } else {
                assert!(on_grid(ty, &ys), "a boundary point off every grid line");
                (
                    verdict_at(b, w * (1.0 - 1e-6)),
                    verdict_at(b, w * (1.0 + 1e-6)),
                )
            };
            assert_ne!(lo, hi, "no change of verdict at b = {b}, omega_o = {w}");
            checked += 1;
        }
    }
    assert!(checked >= 8, "{checked}");
}
