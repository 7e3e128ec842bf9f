//! `foadrc identify` as a user runs it: the committed thermal log (CSV and the same columns as
//! Parquet), JSON, the figure, `--then robust`, and refusals that name the file, column or flag.

use std::path::PathBuf;
use std::process::{Command, Output};

fn foadrc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args(args)
        .output()
        .expect("runs")
}

fn stdout(o: &Output) -> String {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn stderr(o: &Output) -> String {
    assert!(
        !o.status.success(),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    String::from_utf8(o.stderr.clone()).unwrap()
}

const LOG: &str = "examples/data/thermal_step.csv";

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("foadrc-identify-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn the_thermal_log_in_text_with_the_flags_for_robust_and_tune() {
    let png = scratch("fit.png");
    let out = stdout(&foadrc(&[
        "identify",
        "--data",
        LOG,
        "--png",
        png.to_str().unwrap(),
    ]));
    for needle in [
        "identify k/(T*s^alpha + 1) (template ffopdt): 1500 samples (t, u, y, uniform, T = 0.2 s)",
        "initial state: at rest at t = 0 with u = 0",
        "residuals white",
        "identifiable: yes",
        "--plant \"k/(T*s^alpha + 1)\" --set k=2.5014 --set T=118.7 --set alpha=1.2 --delay 0.94",
        "--uncertain alpha=1.19:1.21",
    ] {
        assert!(out.contains(needle), "{needle}\n{out}");
    }
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
}

#[test]
fn json_from_csv_equals_json_from_parquet() {
    use arrow_array::{ArrayRef, Float64Array, RecordBatch};
    use std::sync::Arc;
    let columns = foadrc::io::table::read_columns(std::path::Path::new(LOG)).unwrap();
    let arrays: Vec<(String, ArrayRef)> = columns
        .into_iter()
        .map(|(n, v)| (n, Arc::new(Float64Array::from(v)) as ArrayRef))
        .collect();
    let batch = RecordBatch::try_from_iter(arrays).unwrap();
    let path = scratch("log.parquet");
    let file = std::fs::File::create(&path).unwrap();
    let mut writer = parquet::arrow::ArrowWriter::try_new(file, batch.schema(), None).unwrap();
    writer.write(&batch).unwrap();
    writer.close().unwrap();
    let csv = stdout(&foadrc(&["identify", "--data", LOG, "--format", "json"]));
    let pq = stdout(&foadrc(&[
        "identify",
        "--data",
        path.to_str().unwrap(),
        "--format",
        "json",
    ]));
    assert_eq!(csv, pq);
    let doc: serde_json::Value = serde_json::from_str(&csv).unwrap();
    assert_eq!(doc["identifiable"], true);
    assert_eq!(
        doc["free"],
        serde_json::json!(["k", "T", "alpha", "delay", "offset"])
    );
}

#[test]
fn then_robust_certifies_a_design_over_the_identified_box() {
    let out = stdout(&foadrc(&[
        "identify",
        "--data",
        LOG,
        "--then",
        "robust --mu 1.2 --k 0.085155 --omega-o 0.063096 --b 0.0208333",
    ]));
    assert!(out.contains("$ foadrc robust --mu 1.2"), "{out}");
    assert!(
        out.contains("robustly stable: proven for every point of the box"),
        "{out}"
    );
}

#[test]
fn refusals_name_the_file_column_or_flag() {
    let bad = scratch("bad.csv");
    std::fs::write(&bad, "t,u,y\n0,1,0\n0.1,1,x\n").unwrap();
    let e = stderr(&foadrc(&["identify", "--data", bad.to_str().unwrap()]));
    assert!(
        e.contains("line 3, column y") && e.contains("bad.csv"),
        "{e}"
    );
    std::fs::write(&bad, "time,input,output\n0,1,0\n").unwrap();
    let e = stderr(&foadrc(&["identify", "--data", bad.to_str().unwrap()]));
    assert!(e.contains("columns t, u, y"), "{e}");
    let e = stderr(&foadrc(&["identify", "--data", "/nonexistent/log.csv"]));
    assert!(e.contains("/nonexistent/log.csv"), "{e}");
    let e = stderr(&foadrc(&["identify", "--data", LOG, "--delay", "soon"]));
    assert!(e.contains("invalid delay = soon"), "{e}");
    let e = stderr(&foadrc(&["identify", "--data", LOG, "--bounds", "alpha=2"]));
    assert!(e.contains("NAME=LO:HI"), "{e}");
    let e = stderr(&foadrc(&["identify", "--data", LOG, "--fix", "gain=2"]));
    assert!(
        e.contains("no parameter \"gain\"") && e.contains("k, T, alpha, delay, offset"),
        "{e}"
    );
    let e = stderr(&foadrc(&["identify", "--data", LOG, "--then", "simulate"]));
    assert!(e.contains("invalid then"), "{e}");
    let e = stderr(&foadrc(&["identify", "--data", LOG, "--png", "fit.jpg"]));
    assert!(e.contains("png"), "{e}");
}

/// Issue 38 item 2: the first 30 rows of the thermal log after its step (6 s of a 119 s time
/// constant) fix no box to design on: the flags carry none, the output says why, and `--then`
/// is refused with that reason instead of designing for a box through (or near) zero.
#[test]
fn a_box_too_wide_to_design_on_is_not_passed_on() {
    let text = std::fs::read_to_string(LOG).unwrap();
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header = lines.next().unwrap();
    // The step is at t = 10 s (row 51): keep 30 rows from there, time from 0.
    let rows: Vec<String> = lines
        .skip(50)
        .take(30)
        .map(|l| {
            let mut cols: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            cols[0] -= 10.0;
            cols[2] -= 20.0;
            cols.iter()
                .map(|v| v.to_string())
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect();
    let short = scratch("short.csv");
    std::fs::write(&short, format!("{header}\n{}\n", rows.join("\n"))).unwrap();
    let args = [
        "identify",
        "--data",
        short.to_str().unwrap(),
        "--delay",
        "none",
        "--offset",
        "zero",
    ];
    let out = stdout(&foadrc(&args));
    assert!(
        out.contains("identifiable: NO") && out.contains("too wide to design on"),
        "{out}"
    );
    assert!(
        !out.contains("--uncertain k=") && !out.contains("--set k=0 "),
        "{out}"
    );
    let mut then = args.to_vec();
    then.extend(["--then", "tune --fs 20"]);
    let err = stderr(&foadrc(&then));
    assert!(
        err.contains("is not run") && err.contains("too wide"),
        "{err}"
    );
}

/// Issue 38's smaller items: a constant input is refused naming the file (it is found only when
/// the fit plans its model), and `--offset` on frequency data is refused instead of ignored.
#[test]
fn refusals_found_late_still_name_the_file_and_the_flag() {
    let constant = scratch("constant.csv");
    let rows: Vec<String> = (0..20)
        .map(|i| format!("{i},1,{}", 0.05 * i as f64))
        .collect();
    std::fs::write(&constant, format!("t,u,y\n{}\n", rows.join("\n"))).unwrap();
    let path = constant.to_str().unwrap();
    let err = stderr(&foadrc(&["identify", "--data", path, "--offset", "free"]));
    assert!(
        err.contains("column u is constant") && err.contains(path),
        "{err}"
    );
    let response = scratch("response.csv");
    let rows: Vec<String> = (1..=20)
        .map(|i| format!("{i},{},{}", 1.0 / i as f64, -0.5 / i as f64))
        .collect();
    std::fs::write(&response, format!("omega,re,im\n{}\n", rows.join("\n"))).unwrap();
    let path = response.to_str().unwrap();
    let err = stderr(&foadrc(&["identify", "--data", path, "--offset", "zero"]));
    assert!(
        err.contains("offset") && err.contains("frequency data"),
        "{err}"
    );
}
