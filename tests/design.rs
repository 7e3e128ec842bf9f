//! `tune` as an engineer uses it: an objective under robustness limits over an uncertainty box.
//! Every figure of the returned design is re-computed independently of the search (by
//! `margins` and `simulate`, from the command line or the library, at every box point).

use foadrc::analysis::margins::margins;
use foadrc::analysis::simulate::{simulate, Disturbance, SimConfig};
use foadrc::model::Plant;
use foadrc::sweep::design::{design, settling_time, DesignSpec, Limits, Objective, Sampling};
use foadrc::sweep::{Base, Param, UncertaintyBox};
use foadrc::{Controller, Order, Params};
use serde_json::Value;
use std::process::Command;

fn json(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args(args)
        .output()
        .expect("run foadrc");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

fn constraint<'a>(v: &'a Value, name: &str) -> &'a Value {
    v["constraints"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == name)
        .unwrap_or_else(|| panic!("no constraint {name}"))
}

/// The README's numbers: `foadrc tune` at its defaults (IFADRC on the paper's plant, settling
/// time at 8 kHz, Ms <= 1.6, phase margin >= 45 deg, delay margin >= 1/fs), every figure the
/// certified sampled verdict's (`stability --fs 8000 --as-simulated`).
#[test]
fn tune_at_its_defaults_gives_the_readme_design_and_margins_and_simulate_confirm_it() {
    let d = json(&["tune", "--format", "json"]);
    let k = d["K"].as_f64().unwrap();
    let w = d["omega_o"].as_f64().unwrap();
    // The design of the README (rounded as printed there). It was K = 1000, omega_o = 402.9
    // while the limits were read off the continuous loop with the hold's T/2 (Ms 1.239 there);
    // the sampled loop of that design has Ms 1.908 (below).
    assert_eq!(format!("{k:.0} {w:.1}"), "1000 320.0", "{d}");
    let settling = d["objective_value"].as_f64().unwrap();
    assert!((settling - 4.548e-3).abs() < 1e-6, "{settling}");
    // Active: K's upper bound (the initial effort K v / b) and the sampled Ms.
    let active: Vec<&str> = d["active"]
        .as_array()
        .unwrap()
        .iter()
        .map(|a| a.as_str().unwrap())
        .collect();
    assert!(
        active.contains(&"k_range.hi") && active.contains(&"ms"),
        "{active:?}"
    );
    // The certified sampled verdict on the returned design: the same figures, every limit met.
    let (ks, ws) = (k.to_string(), w.to_string());
    let sampled = |k: &str, w: &str| {
        json(&[
            "stability",
            "--k",
            k,
            "--omega-o",
            w,
            "--fs",
            "8000",
            "--as-simulated",
            "--format",
            "json",
        ])
    };
    let v = sampled(&ks, &ws);
    assert_eq!(v["verdict"], "stable");
    assert_eq!(v["certified"], true);
    let close = |a: &Value, b: &Value| {
        let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
        (a - b).abs() <= 1e-12 * a.abs()
    };
    for (figure, row) in [
        ("ms", "ms"),
        ("phase_margin_deg", "phase_margin_deg"),
        ("gain_margin_db", "gain_margin_db"),
        ("delay_margin", "delay_margin"),
    ] {
        assert!(
            close(&v[figure], &constraint(&d, row)["worst"]),
            "{figure}: {v} vs {d}"
        );
    }
    let f = |name: &str| v[name].as_f64().unwrap();
    assert!(f("ms") <= 1.6 && f("phase_margin_deg") >= 45.0 && f("delay_margin") >= 1.0 / 8000.0);
    assert_eq!(
        format!(
            "{:.4} {:.1} {:.2} {:.3}",
            f("ms"),
            f("phase_margin_deg"),
            f("gain_margin_db"),
            f("delay_margin") * 1e3
        ),
        "1.5988 111.2 8.53 0.956"
    );
    // The peak is at the Nyquist frequency, where the T/2 approximation does not see it: there
    // `margins` with the hold's T/2 gives Ms 1.183 for the same design.
    assert!(
        (f("omega_ms") - std::f64::consts::PI * 8000.0).abs() < 1.0,
        "{v}"
    );
    let held = json(&[
        "margins",
        "--k",
        &ks,
        "--omega-o",
        &ws,
        "--delay",
        "6.25e-5",
        "--fs",
        "8000",
        "--format",
        "json",
    ]);
    assert_eq!(format!("{:.3}", held["ms"].as_f64().unwrap()), "1.183");
    // The trap the issue found: the old README design meets Ms <= 1.6 by the T/2 figures
    // (1.239) and misses it by 19 % on the sampled loop.
    let old = sampled("1000", "402.91");
    assert_eq!(format!("{:.3}", old["ms"].as_f64().unwrap()), "1.908");
    // The noise gain is the discrete controller's at the Nyquist frequency, |M43/M44|(e^{j pi}).
    let noise = constraint(&d, "noise_gain")["worst"].as_f64().unwrap();
    assert_eq!(format!("{noise:.1}"), "764.8");
    // `simulate` at 8 kHz: the step metrics, and the interpolated settling time within a sample.
    let s = json(&["simulate", "--k", &ks, "--omega-o", &ws, "--format", "json"]);
    let metrics = &s["metrics"];
    let measured = metrics["settling_time"].as_f64().unwrap();
    assert!(measured >= settling && measured - settling <= 1.0 / 8000.0 + 1e-12);
    assert!(metrics["overshoot_percent"].as_f64().unwrap() < 1e-3);
    assert_eq!(
        format!(
            "{:.2} {:.3}",
            metrics["rise_time"].as_f64().unwrap() * 1e3,
            measured * 1e3
        ),
        "2.00 4.625"
    );
    // The paper's own design is slower: its settling time at 8 kHz.
    let paper = json(&["simulate", "--format", "json"]);
    assert!(paper["metrics"]["settling_time"].as_f64().unwrap() > 5.0 * settling);
}

fn spec(objective: Objective, max_ms: f64) -> DesignSpec {
    DesignSpec {
        objective,
        limits: Limits {
            max_ms: Some(max_ms),
            min_phase_margin: Some(45.0),
            min_delay_margin: None,
            max_noise_gain: None,
            ..Limits::default()
        },
        sampling: None,
        k_range: (10.0, 1000.0),
        omega_o_range: (10.0, 5000.0),
        grid: 8,
    }
}

/// Over a box, every reported worst case is the worst of the figures computed directly at every
/// box point, and every limit holds there.
#[test]
fn the_worst_cases_are_the_worst_over_the_box_and_the_active_limit_binds() {
    let ub = UncertaintyBox {
        ranges: vec![(Param::B0, 0.5, 2.0), (Param::A0, -20.0, 20.0)],
        points: 3,
        extra_points: vec![],
    };
    let sp = spec(Objective::Bandwidth, 1.4);
    let d = design(Controller::Iadrc, &Base::default(), &ub, &sp).unwrap();
    let order = Order::parse("0.8").unwrap();
    let at = |k: f64, w: f64| -> Vec<foadrc::analysis::margins::Margins> {
        let mut out = Vec::new();
        for b0 in [0.5, 1.25, 2.0] {
            for a0 in [-20.0, 0.0, 20.0] {
                let p = Params::with_omega_o(a0, b0, 1.0, k, w);
                out.push(margins(Controller::Iadrc, order, &p, &Plant::paper(), None).unwrap());
            }
        }
        out
    };
    let figures = at(d.k, d.omega_o);
    let max_ms = figures.iter().map(|m| m.ms).fold(0.0, f64::max);
    let min_pm = figures
        .iter()
        .map(|m| m.phase_margin_deg.unwrap_or(f64::INFINITY))
        .fold(f64::INFINITY, f64::min);
    let min_bw = figures
        .iter()
        .map(|m| m.bandwidth.unwrap())
        .fold(f64::INFINITY, f64::min);
    let reported = |name: &str| {
        d.constraints
            .iter()
            .find(|c| c.name == name)
            .unwrap()
            .clone()
    };
    assert_eq!(reported("ms").worst, Some(max_ms));
    assert_eq!(reported("phase_margin_deg").worst, Some(min_pm));
    assert_eq!(d.objective_value, min_bw);
    assert!(max_ms <= 1.4 && min_pm >= 45.0);
    assert!(figures
        .iter()
        .all(|m| m.verdict == foadrc::analysis::stability::Verdict::Stable));
    // The worst-case point is where the worst value is.
    let ms_at = &reported("ms").at;
    let p = Params::with_omega_o(ms_at.a0, ms_at.b0, 1.0, d.k, d.omega_o);
    let m = margins(Controller::Iadrc, order, &p, &Plant::paper(), None).unwrap();
    assert_eq!(m.ms, max_ms);
    // Every active limit is violated by a design 1 % away, checked directly.
    assert!(!d.active.is_empty(), "{d:?}");
    for a in &d.active {
        if a.contains("range") {
            continue;
        }
        let violated = [
            (1.01, 1.0),
            (1.0 / 1.01, 1.0),
            (1.0, 1.01),
            (1.0, 1.0 / 1.01),
        ]
        .iter()
        .any(|&(fk, fw)| {
            at(d.k * fk, d.omega_o * fw)
                .iter()
                .any(|m| match a.as_str() {
                    "ms" => m.ms > 1.4,
                    "phase_margin_deg" => m.phase_margin_deg.is_some_and(|pm| pm < 45.0),
                    "stable" => m.verdict != foadrc::analysis::stability::Verdict::Stable,
                    other => panic!("unexpected active limit {other}"),
                })
        });
        assert!(violated, "{a} reported active but no neighbour violates it");
    }
    // A looser Ms limit cannot give a worse objective (the feasible set only grows).
    let loose = design(
        Controller::Iadrc,
        &Base::default(),
        &ub,
        &spec(Objective::Bandwidth, 2.0),
    )
    .unwrap();
    assert!(loose.objective_value >= d.objective_value * (1.0 - 1e-9));
}

#[test]
fn sampled_objectives_and_bad_limits() {
    let nominal = UncertaintyBox {
        ranges: vec![],
        points: 2,
        extra_points: vec![],
    };
    let mut sp = spec(Objective::Settling, 1.6);
    // Settling is measured on the sampled step response: no sampling rate is an error.
    let e = design(Controller::Iadrc, &Base::default(), &nominal, &sp).unwrap_err();
    assert!(e.to_string().contains("objective"), "{e}");
    sp.sampling = Some(Sampling {
        fs: 8000.0,
        t_end: 0.1,
        sampled_margin: 2.0,
        actuator: foadrc::model::Actuator::NONE,
    });
    sp.grid = 5;
    let d = design(Controller::Iadrc, &Base::default(), &nominal, &sp).unwrap();
    assert!(d.objective_value.is_finite() && d.objective_value < 0.1);
    assert_eq!(d.hold_delay, Some(0.5 / 8000.0));
    let sampled = d.constraints.iter().find(|c| c.name == "sampled").unwrap();
    assert_eq!(sampled.worst, Some(1.0));
    for (limits, needle) in [
        (
            Limits {
                max_ms: Some(0.9),
                ..sp.limits
            },
            "max_ms",
        ),
        (
            Limits {
                min_phase_margin: Some(f64::NAN),
                ..sp.limits
            },
            "min_phase_margin",
        ),
        (
            Limits {
                min_delay_margin: Some(-1.0),
                ..sp.limits
            },
            "min_delay_margin",
        ),
        (
            Limits {
                max_noise_gain: Some(0.0),
                ..sp.limits
            },
            "max_noise_gain",
        ),
    ] {
        let bad = DesignSpec {
            limits,
            ..sp.clone()
        };
        let e = design(Controller::Iadrc, &Base::default(), &nominal, &bad).unwrap_err();
        assert!(e.to_string().contains(needle), "{e}");
    }
    // Limits nothing can meet: the error says so and names the ranges.
    let impossible = DesignSpec {
        limits: Limits {
            max_noise_gain: Some(1e-6),
            ..sp.limits
        },
        ..sp.clone()
    };
    let e = design(Controller::Iadrc, &Base::default(), &nominal, &impossible).unwrap_err();
    // Infeasible, not a numerical failure, and the limit that stops the designs named.
    assert!(matches!(e, foadrc::Error::Infeasible(_)), "{e:?}");
    // (Each design is reported by the first limit it misses in the order they are checked;
    // the counts add up to the grid.)
    let text = e.to_string();
    let total = sp.grid * sp.grid;
    let counted: usize = text
        .split(" of ")
        .filter_map(|part| part.rsplit('(').next()?.parse::<usize>().ok())
        .sum();
    assert!(
        text.contains("meets every limit") && text.contains("noise_gain (") && counted == total,
        "{e}"
    );
}

#[test]
fn settling_time_is_the_interpolated_band_exit() {
    let t: Vec<f64> = (0..=4).map(f64::from).collect();
    // |y - 1| - 0.02 = 0.08 at t = 1, -0.02 at t = 2: the exit is at 1.8.
    let y = [0.0, 0.9, 1.0, 1.0, 1.0];
    assert!((settling_time(&t, &y, 1.0) - 1.8).abs() < 1e-12);
}

/// `boundary --on ms=1.2`: the bisected K is where Ms equals the limit, checked by `margins` on
/// both sides of the bracket and at the critical value itself.
#[test]
fn figure_boundaries_are_where_the_figure_equals_its_limit() {
    use foadrc::sweep::{figure_boundary, Figure};
    let order = Order::parse("0.8").unwrap();
    for (controller, param, range, limit) in [
        (
            Controller::Iadrc,
            Param::K,
            (10.0, 5000.0),
            (Figure::Ms, 1.2),
        ),
        (
            Controller::Ifadrc,
            Param::OmegaO,
            (10.0, 5000.0),
            (Figure::DelayMargin, 5e-4),
        ),
        (
            Controller::Fadrc,
            Param::K,
            (10.0, 5000.0),
            (Figure::PhaseMarginDeg, 80.0),
        ),
    ] {
        let b = figure_boundary(controller, &Base::default(), param, range, 60, limit).unwrap();
        assert!(!b.crossings.is_empty(), "{controller} {b:?}");
        for c in &b.crossings {
            assert_ne!(c.meets_below, c.meets_above);
            let value = |x: f64| {
                let mut base = Base::default();
                base.set(param, x);
                let p = base.params().unwrap();
                limit
                    .0
                    .value(&margins(controller, order, &p, &Plant::paper(), None).unwrap())
            };
            let v = value(c.critical);
            assert!(
                (v - limit.1).abs() <= 1e-6 * limit.1,
                "{controller}: {} = {v} at {}",
                limit.0.name(),
                c.critical
            );
            let side = |x: f64| {
                let v = value(x);
                if limit.0.is_upper_limit() {
                    v <= limit.1
                } else {
                    v >= limit.1
                }
            };
            assert_eq!(side(c.lower), c.meets_below);
            assert_eq!(side(c.upper), c.meets_above);
        }
    }
    assert!(Figure::parse_limit("ms").is_err());
    assert!(Figure::parse_limit("ms=inf").is_err());
    let e = figure_boundary(
        Controller::Iadrc,
        &Base::default(),
        Param::Mu,
        (0.5, 0.9),
        10,
        (Figure::Ms, 1.6),
    )
    .unwrap_err();
    assert!(e.to_string().contains("mu"), "{e}");
}

/// A sweep that computes `ms` and `delay_margin` draws their maps with the limit's contour, and
/// the table's Ms agrees with `margins` on a row.
#[test]
fn sweeps_of_ms_and_delay_margin_draw_their_maps() {
    let dir = std::env::temp_dir().join(format!("foadrc-figure-maps-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("spec.toml");
    std::fs::write(
        &spec,
        "controllers = [\"iadrc\"]\noutputs = [\"verdict\", \"margin\", \"ms\", \"delay_margin\"]\n\
         [base]\na0 = -10\n[[axis]]\nparam = \"K\"\nlog = [10, 3000, 6]\n\
         [[axis]]\nparam = \"omega_o\"\nlog = [50, 5000, 7]\n",
    )
    .unwrap();
    let out = dir.join("out");
    let status = Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args([
            "sweep",
            spec.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .status()
        .unwrap();
    assert!(status.success());
    for (file, needle) in [
        ("map_ms_iadrc.svg", "Ms = 1.6"),
        ("map_delay_margin_iadrc.svg", "delay margin = 0.000125 s"),
    ] {
        let svg = std::fs::read_to_string(out.join(file)).unwrap();
        assert!(svg.contains(needle), "{file}");
        assert!(out.join(file.replace(".svg", ".png")).exists());
    }
    let table = foadrc::sweep::read_table(&out).unwrap().to_csv();
    let header: Vec<&str> = table.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let row: Vec<&str> = table.lines().nth(9).unwrap().split(',').collect();
    let (k, w): (f64, f64) = (
        row[col("K")].parse().unwrap(),
        row[col("omega_o")].parse().unwrap(),
    );
    let p = Params::with_omega_o(-10.0, 1.0, 1.0, k, w);
    let m = margins(
        Controller::Iadrc,
        Order::parse("0.8").unwrap(),
        &p,
        &Plant::paper(),
        None,
    )
    .unwrap();
    assert_eq!(row[col("ms")].parse::<f64>().unwrap(), m.ms);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The sampled set-up of the design tests below (8 kHz, 0.1 s).
fn sampled_spec(objective: Objective, limits: Limits, grid: usize) -> DesignSpec {
    DesignSpec {
        objective,
        limits,
        sampling: Some(Sampling {
            fs: 8000.0,
            t_end: 0.1,
            sampled_margin: 2.0,
            actuator: foadrc::model::Actuator::NONE,
        }),
        k_range: (10.0, 1000.0),
        omega_o_range: (10.0, 5000.0),
        grid,
    }
}

/// The design's sampled loop at a box point `at`.
fn sim_config(d: &foadrc::sweep::Design, at: &Base, sp: &DesignSpec) -> SimConfig {
    let mut b = at.clone();
    b.k = d.k;
    b.omega_o = d.omega_o;
    let s = sp.sampling.unwrap();
    let mut cfg = SimConfig::paper(d.controller);
    cfg.mu = b.mu;
    cfg.params = foadrc::Params::with_omega_o(b.a0, b.b0, b.b_value(), d.k, d.omega_o);
    cfg.plant = b.plant().unwrap();
    cfg.fs = s.fs;
    cfg.t_end = s.t_end;
    cfg.actuator = s.actuator;
    cfg
}

#[test]
fn the_rejection_objective_is_the_load_iae_that_simulate_measures() {
    // Worst case over b0 in [0.8, 1.25]: the reported IAE, peak deviation and recovery are
    // those of `simulate --load step:0:1 --reference 0` at the box point named, and no point
    // of the box's grid does worse (between grid points it is checked at points only, as the
    // proof column says).
    let uncertainty = UncertaintyBox::parse(&["b0=0.8:1.25".into()], 3).unwrap();
    let sp = sampled_spec(Objective::Rejection, Limits::engineering(Some(8000.0)), 5);
    let d = design(Controller::Ifadrc, &Base::default(), &uncertainty, &sp).unwrap();
    let load = |at: &Base| {
        let mut cfg = sim_config(&d, at, &sp);
        cfg.reference = 0.0;
        cfg.load = Disturbance::Step {
            t0: 0.0,
            amplitude: 1.0,
        };
        simulate(&cfg).unwrap().rejection.unwrap()
    };
    let worst = load(&d.objective_at);
    assert!(
        (worst.iae - d.objective_value).abs() <= 1e-12 * worst.iae,
        "{} vs {}",
        worst.iae,
        d.objective_value
    );
    for b0 in [0.8, 1.025, 1.25] {
        // The controller keeps b = 1 (the nominal b0) over the box.
        let at = Base {
            b0,
            b: Some(1.0),
            ..Base::default()
        };
        assert!(
            load(&at).iae <= d.objective_value * (1.0 + 1e-12),
            "b0 {b0}"
        );
    }
    let peak = d
        .constraints
        .iter()
        .find(|c| c.name == "load_peak")
        .unwrap();
    let recovery = d
        .constraints
        .iter()
        .find(|c| c.name == "load_recovery")
        .unwrap();
    assert!(peak.worst.unwrap() >= worst.peak_deviation * (1.0 - 1e-12));
    assert!(recovery.worst.unwrap() > 0.0 && recovery.worst.unwrap() < 0.1);
    // A better rejection than the paper's design (K = 150, omega_o = 400) at its worst point.
    let paper = {
        let mut cfg = SimConfig::paper(Controller::Ifadrc);
        cfg.params.b0 = d.objective_at.b0;
        cfg.reference = 0.0;
        cfg.load = Disturbance::Step {
            t0: 0.0,
            amplitude: 1.0,
        };
        simulate(&cfg).unwrap().rejection.unwrap()
    };
    assert!(paper.iae > d.objective_value, "{paper:?}");
}

#[test]
fn max_effort_binds_the_peak_control_of_the_sampled_step() {
    // Free, the settling design kicks with K/b = 1000 at b = 1; with --max-effort 60 the limit is
    // active and every box point's step stays below it (simulate confirms at the worst point).
    let uncertainty = UncertaintyBox::parse(&["b0=0.8:1.25".into()], 2).unwrap();
    let free = design(
        Controller::Ifadrc,
        &Base::default(),
        &uncertainty,
        &sampled_spec(Objective::Settling, Limits::engineering(Some(8000.0)), 5),
    )
    .unwrap();
    assert!(!free.constraints.iter().any(|c| c.name == "effort"));
    let limits = Limits {
        max_effort: Some(60.0),
        ..Limits::engineering(Some(8000.0))
    };
    let sp = sampled_spec(Objective::Settling, limits, 5);
    let d = design(Controller::Ifadrc, &Base::default(), &uncertainty, &sp).unwrap();
    let effort = d.constraints.iter().find(|c| c.name == "effort").unwrap();
    assert!(effort.active && effort.worst.unwrap() <= 60.0, "{effort:?}");
    assert!(d.active.iter().any(|a| a == "effort"), "{:?}", d.active);
    let run = simulate(&sim_config(&d, &effort.at, &sp)).unwrap();
    let peak = run.u.iter().fold(0.0f64, |m, u| m.max(u.abs()));
    assert_eq!(peak, effort.worst.unwrap());
    assert!(
        d.objective_value > free.objective_value,
        "the limit costs speed"
    );
    // Issue 40 item 5: an actuator that clips at the effort limit meets it by saturating;
    // the runs at the clip are the limit reached (active, said), the peak |u| of the run is
    // the clip (simulate), and an actuator far above the peak leaves the limit a constraint.
    for (clip, saturates) in [(60.0, true), (1e6, false)] {
        let clipped = DesignSpec {
            sampling: sp.sampling.map(|s| Sampling {
                actuator: foadrc::model::Actuator::new(Some(clip), None, None).unwrap(),
                ..s
            }),
            limits: Limits {
                max_effort: Some(clip),
                ..Limits::engineering(Some(8000.0))
            },
            ..sp.clone()
        };
        let c = design(Controller::Ifadrc, &Base::default(), &uncertainty, &clipped).unwrap();
        let note = c.notes.iter().find(|n| n.contains("met by clipping"));
        assert!(note.is_some(), "{:?}", c.notes);
        assert_eq!(
            note.unwrap().contains("the runs saturate"),
            saturates,
            "{note:?}"
        );
        assert_eq!(c.active.iter().any(|a| a == "effort"), saturates);
        if saturates {
            let at = &c
                .constraints
                .iter()
                .find(|x| x.name == "effort")
                .unwrap()
                .at;
            let run = simulate(&sim_config(&c, at, &clipped)).unwrap();
            let peak = run.u.iter().fold(0.0f64, |m, u| m.max(u.abs()));
            assert_eq!(peak, clip);
        }
    }
    // Limits measured on the step need the sampled loop.
    let continuous = DesignSpec {
        sampling: None,
        objective: Objective::Bandwidth,
        ..sp
    };
    let e = design(
        Controller::Ifadrc,
        &Base::default(),
        &uncertainty,
        &continuous,
    )
    .unwrap_err();
    assert!(e.to_string().contains("max_effort"), "{e}");
}

#[test]
fn the_rejection_objective_on_the_furnace_at_its_own_rate() {
    // The README's furnace (IFADRC designed for mu = 1.31, b = 1/14994) at 20 Hz over 30 s: the
    // load-step IAE tune reports is the one `simulate --load` measures. The search range is kept
    // narrow (a 2 x 2 grid where the sampled phase margin holds, >= 45.4 deg); a full
    // `foadrc tune --objective rejection --k-range 0.01:10 --omega-o-range 0.01:100` finds
    // K = 10 (its upper bound), omega_o = 0.829, held by the sampled phase margin.
    let base = Base {
        mu: 1.31,
        b: Some(1.0 / 14994.0),
        plant: Some("1/(14994*s^1.31 + 6009.5*s^0.97 + 1.69)".into()),
        ..Base::default()
    };
    let sp = DesignSpec {
        sampling: Some(Sampling {
            fs: 20.0,
            t_end: 30.0,
            sampled_margin: 2.0,
            actuator: foadrc::model::Actuator::NONE,
        }),
        k_range: (0.5, 0.51),
        omega_o_range: (0.5, 0.51),
        grid: 2,
        ..sampled_spec(Objective::Rejection, Limits::engineering(Some(20.0)), 2)
    };
    let nominal = UncertaintyBox::parse(&[], 2).unwrap();
    let d = design(Controller::Ifadrc, &base, &nominal, &sp).unwrap();
    let mut cfg = sim_config(&d, &d.objective_at, &sp);
    cfg.reference = 0.0;
    cfg.load = Disturbance::Step {
        t0: 0.0,
        amplitude: 1.0,
    };
    let r = simulate(&cfg).unwrap().rejection.unwrap();
    assert!(
        (r.iae - d.objective_value).abs() <= 1e-12 * r.iae,
        "{r:?} vs {}",
        d.objective_value
    );
    // The plant's DC gain is 1/1.69: the unit load would move y by 0.59 open loop; the ESO
    // holds the peak deviation near 1e-4 and recovers within the horizon.
    assert!(r.peak_deviation < 1e-3, "{r:?}");
    assert!(r.recovery_time.is_some_and(|t| t < 30.0), "{r:?}");
}

/// Issue 40 item 2: the search on a coarse 6 x 6 grid reaches the optimum that a dense 30 x 30
/// grid (with its own local search) finds, within 0.5 %; on the two boxed loops the axis
/// compass alone (the search before, still the first of `search`'s ends) stopped on the Ms
/// boundary 18 % and 55 % above it. Deterministic: the same inputs, the same design to the bit.
#[test]
fn the_search_finds_what_a_dense_grid_finds() {
    let boxed = UncertaintyBox {
        ranges: vec![(Param::B0, 0.7, 1.4)],
        points: 2,
        extra_points: vec![],
    };
    let nominal = UncertaintyBox {
        ranges: vec![],
        points: 2,
        extra_points: vec![],
    };
    let limits = Limits {
        max_ms: Some(1.6),
        min_phase_margin: Some(45.0),
        min_delay_margin: Some(1.0 / 8000.0),
        max_overshoot: Some(5.0),
        ..Limits::default()
    };
    for (controller, ub, objective) in [
        (Controller::Iadrc, &boxed, Objective::Settling),
        (Controller::Fadrc, &boxed, Objective::Settling),
        (Controller::Iadrc, &nominal, Objective::Settling),
        (Controller::Iadrc, &nominal, Objective::Itae),
    ] {
        let sp = |grid| sampled_spec(objective, limits, grid);
        let coarse = design(controller, &Base::default(), ub, &sp(6)).unwrap();
        let dense = design(controller, &Base::default(), ub, &sp(30)).unwrap();
        assert!(
            coarse.objective_value <= dense.objective_value * 1.005,
            "{controller:?} {objective:?}: {} against the dense grid's {}; {}",
            coarse.objective_value,
            dense.objective_value,
            coarse.search
        );
        let ends: Vec<f64> = coarse
            .search
            .split("ended at ")
            .nth(1)
            .unwrap()
            .split(" (")
            .next()
            .unwrap()
            .split(", ")
            .map(|v| v.parse().unwrap())
            .collect();
        assert!(ends
            .iter()
            .all(|&e| e >= coarse.objective_value * (1.0 - 1e-5)));
        if std::ptr::eq(ub, &boxed) {
            assert!(ends[0] > 1.15 * coarse.objective_value, "{}", coarse.search);
        }
        let again = design(controller, &Base::default(), ub, &sp(6)).unwrap();
        assert_eq!((again.k, again.omega_o), (coarse.k, coarse.omega_o));
    }
}
