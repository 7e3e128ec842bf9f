//! `tune --controller auto --b-range --mu-range`: the design search widened to the controller
//! type, its gain estimate `b` and its fractional order `mu`. Each claim is checked against
//! designs made independently, one `(controller, b, mu)` at a time, by [`design`] itself: a
//! dense scan of `b`, the three controllers one by one, the outer grid of `mu` point by point.

use foadrc::math::grid::log_space;
use foadrc::sweep::design::space::{search_space, Space, OUTER_POINTS};
use foadrc::sweep::design::{design, Design, DesignSpec, Limits, Objective, Sampling};
use foadrc::sweep::{Base, UncertaintyBox};
use foadrc::Controller;
use serde_json::Value;
use std::process::Command;

/// The paper's plant at 8 kHz, ITAE under the engineering limits (Ms <= 1.6, PM >= 45 deg,
/// delay margin >= 1/fs), a coarse (K, omega_o) grid: ~30 ms a design.
fn spec() -> DesignSpec {
    DesignSpec {
        objective: Objective::Itae,
        limits: Limits::engineering(Some(8000.0)),
        sampling: Some(Sampling {
            fs: 8000.0,
            t_end: 0.1,
            sampled_margin: 2.0,
            actuator: Default::default(),
        }),
        k_range: (1.0, 1000.0),
        omega_o_range: (1.0, 10000.0),
        grid: 6,
    }
}

fn nominal() -> UncertaintyBox {
    UncertaintyBox {
        ranges: vec![],
        points: 2,
        extra_points: vec![],
    }
}

fn with_b(b: f64) -> Base {
    Base {
        b: Some(b),
        ..Base::default()
    }
}

fn same(a: &Design, b: &Design) {
    assert_eq!(
        (a.controller, a.k, a.omega_o, a.objective_value),
        (b.controller, b.k, b.omega_o, b.objective_value)
    );
}

/// The searched `b` (5 log-spaced values over two decades, then the compass down to 0.01
/// decades) against a dense scan of 41 values (0.05 decades apart) designed one by one: the
/// search's worst-case ITAE is within 0.5 % of the scan's best (the objective is smooth in
/// `b` here, its optimum inside the range near `b = 6`: the compass resolves `b` 5x finer than
/// the scan, so it may only be better, but for the curvature between two scan points), and
/// its `b` within one scan step of the scan's. Its design is the one `design` makes at its `b`.
#[test]
fn the_searched_b_is_the_best_of_a_dense_scan() {
    let space = Space {
        controllers: vec![Controller::Iadrc],
        b: Some((0.1, 10.0)),
        mu: None,
    };
    let found = search_space(&Base::default(), &nominal(), &spec(), &space, &|_| {}).unwrap();
    let row = &found.rows[0];
    let d = row.design.as_ref().expect("a design");
    assert!(row.at_bound.is_empty(), "{:?}", row.at_bound);
    same(
        d,
        &design(Controller::Iadrc, &with_b(row.b), &nominal(), &spec()).unwrap(),
    );
    let scan: Vec<(f64, f64)> = log_space(0.1, 10.0, 41)
        .into_iter()
        .filter_map(|b| {
            design(Controller::Iadrc, &with_b(b), &nominal(), &spec())
                .ok()
                .map(|d| (b, d.objective_value))
        })
        .collect();
    let (b_best, scan_best) = scan
        .iter()
        .copied()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert!(
        d.objective_value <= scan_best * 1.005,
        "search {} at b = {} against the scan's {scan_best} at b = {b_best}",
        d.objective_value,
        row.b
    );
    assert!(
        (row.b / b_best).log10().abs() <= 0.05 + 1e-9,
        "b = {} against the scan's {b_best}",
        row.b
    );
}

/// `--controller auto`: each controller's row is that controller's own design, and the one
/// kept has the smallest worst-case objective of the three.
#[test]
fn controller_auto_keeps_the_best_of_the_three_designs() {
    let controllers = vec![Controller::Iadrc, Controller::Fadrc, Controller::Ifadrc];
    let space = Space {
        controllers: controllers.clone(),
        b: None,
        mu: None,
    };
    let found = search_space(&Base::default(), &nominal(), &spec(), &space, &|_| {}).unwrap();
    assert_eq!(found.rows.len(), 3);
    let mut values = vec![];
    for (row, &c) in found.rows.iter().zip(&controllers) {
        let alone = design(c, &Base::default(), &nominal(), &spec()).unwrap();
        same(row.design.as_ref().unwrap(), &alone);
        assert_eq!(row.points, 1);
        values.push(alone.objective_value);
    }
    let best = values.iter().copied().fold(f64::INFINITY, f64::min);
    assert_eq!(
        found.rows[found.chosen]
            .design
            .as_ref()
            .unwrap()
            .objective_value,
        best
    );
}

/// `mu` searched for a fractional observer on a plant without `mu`: the order found is on
/// hundredths, inside the range, never worse than any point of the outer grid (each designed
/// here on its own), and its design is the one `design` makes at that order. IADRC is not
/// searched in `mu` (integer observer).
#[test]
fn the_searched_mu_is_never_worse_than_its_grid() {
    let base = Base {
        plant: Some("2/(s^0.7 + 1)".into()),
        ..Base::default()
    };
    let spec = DesignSpec {
        sampling: Some(Sampling {
            fs: 1000.0,
            t_end: 2.0,
            sampled_margin: 2.0,
            actuator: Default::default(),
        }),
        ..spec()
    };
    let space = Space {
        controllers: vec![Controller::Iadrc, Controller::Fadrc],
        b: None,
        mu: Some((0.3, 1.5)),
    };
    let found = search_space(&base, &nominal(), &spec, &space, &|_| {}).unwrap();
    assert_eq!(found.rows[0].mu, None);
    assert_eq!(found.rows[0].points, 1);
    let row = &found.rows[1];
    let mu = row.mu.unwrap();
    assert!((0.3..=1.5).contains(&mu) && (mu * 100.0 - (mu * 100.0).round()).abs() < 1e-9);
    let at = |mu: f64| Base {
        mu,
        b: Some(base.b_value()),
        ..base.clone()
    };
    let d = row.design.as_ref().unwrap();
    same(
        d,
        &design(Controller::Fadrc, &at(mu), &nominal(), &spec).unwrap(),
    );
    for i in 0..OUTER_POINTS {
        let m = ((0.3 + 1.2 * i as f64 / (OUTER_POINTS - 1) as f64) * 100.0).round() / 100.0;
        if let Ok(g) = design(Controller::Fadrc, &at(m), &nominal(), &spec) {
            assert!(
                d.objective_value <= g.objective_value,
                "mu = {mu}: {} against the grid's mu = {m}: {}",
                d.objective_value,
                g.objective_value
            );
        }
    }
}

fn foadrc(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args(args)
        .output()
        .expect("run foadrc")
}

/// The command line: the table, the design kept carrying all of its parameters, its JSON, and
/// the refusals (each naming its flag).
#[test]
fn the_command_line_search_and_its_refusals() {
    let out = foadrc(&[
        "tune",
        "--controller",
        "auto",
        "--b-range",
        "auto",
        "--objective",
        "itae",
        "--grid",
        "6",
        "--format",
        "json",
        "--quiet",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let rows = v["space"]["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 3);
    let chosen = &rows[v["space"]["chosen"].as_u64().unwrap() as usize];
    assert_eq!(v["controller"], chosen["controller"]);
    assert_eq!(v["params"]["b"], chosen["b"]);
    let text = String::from_utf8(
        foadrc(&[
            "tune",
            "--controller",
            "auto",
            "--objective",
            "itae",
            "--grid",
            "6",
            "--quiet",
        ])
        .stdout,
    )
    .unwrap();
    assert!(
        text.contains("(kept)") && text.contains("design: --controller"),
        "{text}"
    );
    for (args, flag) in [
        (
            vec!["--objective", "itae", "--mu-range", "auto"],
            "mu_range",
        ),
        (vec!["--objective", "itae", "--b-range", "-1:1"], "b_range"),
        (
            vec![
                "--objective",
                "itae",
                "--b-range",
                "auto",
                "--uncertain",
                "b=0.5:2",
            ],
            "b_range",
        ),
        (
            vec!["--controller", "auto", "--objective", "margin"],
            "--controller auto",
        ),
        (vec!["--controller", "pid"], "auto"),
    ] {
        let mut all = vec!["tune", "--grid", "6", "--quiet"];
        all.extend(&args);
        let out = foadrc(&all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains(flag),
            "{args:?}: {err}"
        );
    }
}

/// Off a terminal (here: a pipe) the progress is a line on stderr at the first report (then at
/// most one every 5 s: not tested, a test never times); `--quiet` silences it.
#[test]
fn progress_is_a_line_off_a_terminal_and_nothing_when_quiet() {
    let args = ["tune", "--objective", "itae", "--grid", "6"];
    let out = foadrc(&args);
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    let first = err.lines().next().unwrap_or_default();
    assert!(
        first.starts_with("tune: grid designs (") && first.contains("/36, "),
        "{err}"
    );
    let quiet = foadrc(&[&args[..], &["--quiet"]].concat());
    assert!(quiet.status.success() && quiet.stderr.is_empty());
}

/// Ctrl-C (SIGINT) during a search prints the best design found so far as a `design:` line (or
/// that none meets the limits yet) and exits with 130. The signal is sent once the search has
/// reported its first progress (a 90 000-design grid: minutes of work, so the signal lands
/// inside it however loaded the machine); either printed outcome passes.
#[cfg(unix)]
#[test]
fn an_interrupted_tune_prints_its_best_design_so_far() {
    use std::io::{BufRead, Read};
    let mut child = Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args(["tune", "--objective", "itae", "--grid", "300"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run foadrc");
    let mut err = std::io::BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    err.read_line(&mut line).unwrap();
    assert!(line.starts_with("tune: grid designs"), "{line}");
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(killed.success());
    let status = child.wait().unwrap();
    let mut out = String::new();
    child
        .stdout
        .take()
        .unwrap()
        .read_to_string(&mut out)
        .unwrap();
    assert_eq!(status.code(), Some(130), "{out}");
    assert!(
        out.starts_with("interrupted: the best design found so far (ifadrc, worst-case itae ")
            && out.contains("\ndesign: --controller ifadrc --mu 0.8 --b 1 --k ")
            || out.starts_with("interrupted: no design meeting every limit found yet"),
        "{out}"
    );
}
