//! The exported C controller, compiled with the machine's C compiler (`cc -std=c99 -Wall -Wextra
//! -Werror -O2`), driven with the `y` sequence of `simulate` on the same design, gives back
//! `simulate`'s `u`: to 1e-12 of max |u| in double precision (the simulator sums the
//! Grünwald–Letnikov memory by FFT, the target directly; the filters are the same operations in
//! the same order), and within a few 1e-4 in single precision. The `no_std` Rust module, built by
//! `rustc`, gives the same `u` bit for bit where no memory sum is involved.
//!
//! Without a C compiler the test fails under CI and is skipped with a message outside it.

use foadrc::analysis::simulate::{simulate, SimConfig};
use foadrc::math::fractional::FracMethod;
use foadrc::output::export::{quantisation, Coefficients, Precision, Target};
use foadrc::Controller;
use std::io::Write;
use std::path::Path;
use std::process::{Command, Stdio};

const DRIVER: &str = r#"#include <stdio.h>
#include "controller.h"
int main(void)
{
    static foadrc_state s;
    double y;
    foadrc_init(&s);
    while (scanf("%lf", &y) == 1)
        printf("%.17g\n", (double)foadrc_step(&s, (foadrc_real)1.0, (foadrc_real)y));
    return 0;
}
"#;

fn have_cc() -> bool {
    let ok = Command::new("cc").arg("--version").output().is_ok();
    if !ok {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI needs a C compiler (cc) for the export test"
        );
        eprintln!(
            "SKIPPED LOUDLY: no C compiler `cc` on this machine; the exported C is not compiled"
        );
    }
    ok
}

/// Compile the export in `dir` with the driver and run it on `y`.
fn run_c(dir: &Path, y: &[f64]) -> Vec<f64> {
    std::fs::write(dir.join("main.c"), DRIVER).unwrap();
    let exe = dir.join("drive");
    let out = Command::new("cc")
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-O2", "-o"])
        .arg(&exe)
        .arg(dir.join("main.c"))
        .arg(dir.join("controller.c"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "cc failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    drive(&exe, y)
}

fn methods() -> [FracMethod; 3] {
    [
        FracMethod::Gl,
        FracMethod::Oustaloup {
            order: 5,
            lo: 1e-2,
            hi: 1e5,
        },
        FracMethod::Cfe { order: 3 },
    ]
}

#[test]
fn exported_c_reproduces_simulate_for_every_controller_and_method() {
    if !have_cc() {
        return;
    }
    let root = std::env::temp_dir().join(format!("foadrc-export-{}", std::process::id()));
    // The paper's order and one above 1 (the fractional part by the method, `s` or `1/s` as
    // one more section; the paper's gains are stable there, `foadrc stability --mu 1.31`).
    for (controller, mu) in [Controller::Iadrc, Controller::Fadrc, Controller::Ifadrc]
        .into_iter()
        .flat_map(|c| [(c, 0.8), (c, 1.31)])
    {
        for method in methods() {
            let mut cfg = SimConfig::paper(controller);
            cfg.t_end = 0.05;
            cfg.method = method;
            cfg.mu = mu;
            let sim = simulate(&cfg).unwrap();
            let n = sim.y.len();
            let scale = sim.u.iter().fold(0.0f64, |m, u| m.max(u.abs()));
            for (precision, tol) in [(Precision::F64, 1e-12), (Precision::F32, 5e-4)] {
                let dir = root.join(format!(
                    "{}-{mu}-{:?}-{precision:?}",
                    controller.name(),
                    method
                ));
                // Memory covering the horizon: the same sums as the simulator's full memory.
                let coefs = Coefficients::new(&cfg, Some(n), precision).unwrap();
                coefs.write(&dir).unwrap();
                let u = run_c(&dir, &sim.y);
                assert_eq!(u.len(), n);
                // The library's model of the target (`Target`) is the compiled C, bit for bit.
                let mut target = Target::new(&coefs);
                for (k, (&y, &uc)) in sim.y.iter().zip(&u).enumerate() {
                    let ut = target.step(1.0, y);
                    assert!(
                        ut.to_bits() == uc.to_bits(),
                        "{controller:?} mu {mu} {method:?} {precision:?} step {k}: Target {ut:e} vs C {uc:e}"
                    );
                }
                let worst = u
                    .iter()
                    .zip(&sim.u)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0f64, f64::max);
                assert!(
                    worst <= tol * scale,
                    "{controller:?} mu {mu} {method:?} {precision:?}: max |u_c - u_sim| = {worst:e} (max |u| {scale:e})"
                );
            }
        }
    }
    let _ = std::fs::remove_dir_all(&root);
}

const RUST_DRIVER: &str = r#"mod controller;
use std::io::BufRead;
fn main() {
    let mut s = controller::State::new();
    for line in std::io::stdin().lock().lines() {
        let y: f64 = line.unwrap().trim().parse().unwrap();
        let u = controller::step(&mut s, 1.0, y as controller::Real);
        println!("{:?}", u as f64);
    }
}
"#;

fn rustc() -> String {
    std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into())
}

/// Compile `controller.rs` as a `no_std` library (it must not need std), then with a driver,
/// and run it on `y`.
fn run_rust(dir: &Path, y: &[f64]) -> Vec<f64> {
    std::fs::write(dir.join("lib.rs"), "#![no_std]\npub mod controller;\n").unwrap();
    let lib = Command::new(rustc())
        .args([
            "--edition",
            "2021",
            "--crate-type",
            "rlib",
            "-D",
            "warnings",
            "--out-dir",
        ])
        .arg(dir)
        .arg(dir.join("lib.rs"))
        .output()
        .unwrap();
    assert!(
        lib.status.success(),
        "no_std build: {}",
        String::from_utf8_lossy(&lib.stderr)
    );
    std::fs::write(dir.join("main.rs"), RUST_DRIVER).unwrap();
    let exe = dir.join("drive-rs");
    let out = Command::new(rustc())
        .args(["--edition", "2021", "-D", "warnings", "-o"])
        .arg(&exe)
        .arg(dir.join("main.rs"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "rustc: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    drive(&exe, y)
}

#[test]
fn exported_rust_module_is_no_std_and_reproduces_simulate() {
    let root = std::env::temp_dir().join(format!("foadrc-export-rs-{}", std::process::id()));
    for controller in [Controller::Iadrc, Controller::Fadrc, Controller::Ifadrc] {
        for method in methods() {
            let mut cfg = SimConfig::paper(controller);
            cfg.t_end = 0.02;
            cfg.method = method;
            let sim = simulate(&cfg).unwrap();
            let dir = root.join(format!("{}-{:?}", controller.name(), method));
            let coefs = Coefficients::new(&cfg, Some(sim.y.len()), Precision::F64).unwrap();
            coefs.write(&dir).unwrap();
            let u = run_rust(&dir, &sim.y);
            let worst = u
                .iter()
                .zip(&sim.u)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0f64, f64::max);
            let scale = sim.u.iter().fold(0.0f64, |m, u| m.max(u.abs()));
            if coefs.memory.is_none() {
                // The same operations in the same order: the same bits.
                assert_eq!(worst, 0.0, "{controller:?} {method:?}");
            } else {
                assert!(
                    worst <= 1e-12 * scale,
                    "{controller:?} {method:?}: {worst:e}"
                );
            }
        }
    }
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn coefficients_state_the_memory_bound_and_the_state_size() {
    let mut cfg = SimConfig::paper(Controller::Ifadrc);
    cfg.method = FracMethod::Gl;
    let c = Coefficients::new(&cfg, Some(100), Precision::F64).unwrap();
    // g_i of s^0.8: g_0 = 1, the rest negative, summing to 0; the tail beyond L is what is left.
    let tail: f64 = foadrc::math::fractional::gl_weights(0.8, 200_001)[101..]
        .iter()
        .map(|g| g.abs())
        .sum();
    // Beyond N = 2e5 terms, |g_i| ~ i^(-1-mu) / |Gamma(-mu)| leaves N^-mu / (mu |Gamma(-mu)|).
    let gamma_minus_mu = 4.590843711998803 / -0.8; // Gamma(-0.8) = Gamma(0.2) / (-0.8)
    let rest = 2e5f64.powf(-0.8) / (0.8 * f64::abs(gamma_minus_mu));
    let bound = c.truncation_bound.unwrap();
    assert!(bound >= tail, "{bound} vs {tail}");
    assert!(
        (bound - tail - rest).abs() < 1e-3 * (bound - tail),
        "{bound} vs {tail} + {rest}"
    );
    assert_eq!((c.gl_weights.len(), c.state_scalars), (101, 4 + 100));
    assert!(Coefficients::new(&cfg, Some(0), Precision::F64).is_err());
    let mut cfe = SimConfig::paper(Controller::Fadrc);
    cfe.method = FracMethod::Cfe { order: 3 };
    let c = Coefficients::new(&cfe, None, Precision::F32).unwrap();
    // CFE-3's zeros and poles are real: one first-order section each.
    assert_eq!((c.filters.len(), c.filters[0].sections.len()), (2, 3));
    assert!(c.c_source().contains("float") || c.c_header().contains("float"));
}

#[test]
fn the_export_command_writes_the_files_and_rejects_bad_flags() {
    let dir = std::env::temp_dir().join(format!("foadrc-export-cli-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args([
            "export",
            "--controller",
            "fadrc",
            "--method",
            "oustaloup",
            "--order",
            "3",
        ])
        .args(["--format", "json", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["files"].as_array().unwrap().len(), 4);
    let coefs: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("coefficients.json")).unwrap())
            .unwrap();
    assert_eq!(coefs["filters"].as_array().unwrap().len(), 2);
    // 2N + 1 = 7 real zero/pole pairs, one first-order section each.
    assert_eq!(coefs["filters"][0]["sections"].as_array().unwrap().len(), 7);
    for bad in [
        &["--fs", "-8000"][..],
        &["--method", "cfe", "--order", "40"],
        &["--memory", "0"],
    ] {
        let out = Command::new(env!("CARGO_BIN_EXE_foadrc"))
            .arg("export")
            .args(bad)
            .arg("--out")
            .arg(&dir)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains("expected"),
            "{bad:?}: {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_target_in_the_loop_gives_the_simulated_step_in_f64_and_states_the_f32_deviation() {
    for controller in [Controller::Iadrc, Controller::Fadrc, Controller::Ifadrc] {
        for method in methods() {
            let mut cfg = SimConfig::paper(controller);
            cfg.t_end = 0.05;
            cfg.method = method;
            let n = (cfg.t_end * cfg.fs) as usize + 1;
            let double = Coefficients::new(&cfg, Some(n), Precision::F64).unwrap();
            let q64 = quantisation(&cfg, &double).unwrap();
            if double.memory.is_none() {
                assert_eq!(q64.max_abs_dy, 0.0, "{controller:?} {method:?}");
            } else {
                assert!(
                    q64.max_abs_dy <= 1e-12 * q64.max_abs_y,
                    "{controller:?} {method:?}: {q64:?}"
                );
            }
            let single = Coefficients::new(&cfg, Some(n), Precision::F32).unwrap();
            let q32 = quantisation(&cfg, &single).unwrap();
            // Single precision moves the step, measurably but far below the step's scale.
            assert!(q32.max_abs_dy > 0.0, "{controller:?} {method:?}: {q32:?}");
            assert!(
                q32.max_abs_dy < 1e-3 * q32.max_abs_y,
                "{controller:?} {method:?}: {q32:?}"
            );
        }
    }
}

/// Run a compiled driver: `y` one per line in, `u` one per line out.
fn drive(exe: &Path, y: &[f64]) -> Vec<f64> {
    let mut child = Command::new(exe)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let input: String = y.iter().map(|v| format!("{v:?}\n")).collect();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect()
}

#[test]
fn exported_code_clamps_bit_for_bit_as_the_simulator() {
    // Magnitude, one-sided and slew limits, active for part of the run: the C (both precisions)
    // is the library's Target bit for bit, the Rust module too, and in double precision both
    // give simulate's applied u (bit for bit without a memory sum, to 1e-12 with one).
    use foadrc::model::Actuator;
    let have_c = have_cc();
    let root = std::env::temp_dir().join(format!("foadrc-export-lim-{}", std::process::id()));
    let limits = [
        Actuator::new(Some(20.0), None, None).unwrap(),
        Actuator::new(Some(30.0), Some(-2.0), Some(2e4)).unwrap(),
        Actuator::new(Some(25.0), Some(f64::NEG_INFINITY), None).unwrap(),
    ];
    for controller in [Controller::Iadrc, Controller::Fadrc, Controller::Ifadrc] {
        for method in [FracMethod::Gl, FracMethod::Cfe { order: 3 }] {
            for (i, actuator) in limits.iter().enumerate() {
                let mut cfg = SimConfig::paper(controller);
                cfg.t_end = 0.03;
                cfg.method = method;
                cfg.actuator = *actuator;
                let sim = simulate(&cfg).unwrap();
                let activity = sim.limits.clone().unwrap();
                assert!(
                    activity.fraction > 0.01,
                    "{controller:?} {i}: the limit is not active ({activity:?})"
                );
                let n = sim.y.len();
                let label = format!("{}-{method:?}-{i}", controller.name());
                let dir = root.join(&label);
                let coefs = Coefficients::new(&cfg, Some(n), Precision::F64).unwrap();
                coefs.write(&dir).unwrap();
                let exact = coefs.memory.is_none();
                let check = |u: &[f64], what: &str| {
                    for (k, (a, b)) in u.iter().zip(&sim.u).enumerate() {
                        let ok = if exact {
                            a.to_bits() == b.to_bits()
                        } else {
                            (a - b).abs() <= 1e-12 * 40.0
                        };
                        assert!(ok, "{label} {what} step {k}: {a:e} vs simulate {b:e}");
                    }
                };
                let mut target = Target::new(&coefs);
                let tu: Vec<f64> = sim.y.iter().map(|&y| target.step(1.0, y)).collect();
                check(&tu, "Target");
                check(&run_rust(&dir, &sim.y), "Rust module");
                if have_c {
                    for precision in [Precision::F64, Precision::F32] {
                        let dir = root.join(format!("{label}-{precision:?}"));
                        let coefs = Coefficients::new(&cfg, Some(n), precision).unwrap();
                        coefs.write(&dir).unwrap();
                        let u = run_c(&dir, &sim.y);
                        let mut target = Target::new(&coefs);
                        for (k, (&y, &uc)) in sim.y.iter().zip(&u).enumerate() {
                            let ut = target.step(1.0, y);
                            assert!(
                                ut.to_bits() == uc.to_bits(),
                                "{label} {precision:?} step {k}: Target {ut:e} vs C {uc:e}"
                            );
                        }
                    }
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&root);
}
