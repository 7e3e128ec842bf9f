//! The certified sampled verdict against the thing it certifies: long simulations of the same
//! sampled loop on both sides of its limit, and the continuous verdict as `fs` grows.

use foadrc::analysis::sampled::{certified_limit, Implementation, LimitParameter, SampledLoop};
use foadrc::analysis::simulate::{run_behaves, simulate, simulate_with_controller, SimConfig};
use foadrc::analysis::stability::{Verdict, VerdictSolver};
use foadrc::math::fractional::FracMethod;
use foadrc::math::order::Order;
use foadrc::math::roots::Method;
use foadrc::model::Plant;
use foadrc::output::export::{Coefficients, Precision, Target};
use foadrc::{CharPoly, Controller, Params};
use rayon::prelude::*;

const CONTROLLERS: [Controller; 3] = [Controller::Iadrc, Controller::Fadrc, Controller::Ifadrc];

/// Relative distance from the limit inside which a design is marginal (not asserted): a pole
/// that close to the circle grows or decays by less than 2x over 2 s. Every design below is
/// at least this far.
const MARGINAL_BAND: f64 = 1e-3;

/// One design of the agreement test: the loop, which controller runs, and the verdict.
struct Design {
    label: String,
    cfg: SimConfig,
    implementation: Implementation,
}

fn with_omega_o(cfg: &SimConfig, omega_o: f64) -> SimConfig {
    let mut c = cfg.clone();
    let p = cfg.params;
    c.params = Params::with_omega_o(p.a0, p.b0, p.b, p.k, omega_o);
    c
}

/// Designs at `limit (1 + d)` for every `d` in `offsets` (both signs).
fn around(
    label: &str,
    cfg: &SimConfig,
    imp: Implementation,
    offsets: &[f64],
    out: &mut Vec<Design>,
) -> f64 {
    let lim = certified_limit(cfg, imp, LimitParameter::OmegaO, (20.0, 5e4), 30, 1e-9).unwrap();
    let star = lim
        .last_stable
        .unwrap_or_else(|| panic!("{label}: no stable omega_o"));
    assert!(lim.first_unstable.is_some(), "{label}: no limit in range");
    for &d in offsets {
        for sign in [-1.0, 1.0] {
            let omega_o = star * (1.0 + sign * d);
            out.push(Design {
                label: format!("{label} omega_o = {omega_o:.4} ({:+}%)", sign * d * 100.0),
                cfg: with_omega_o(cfg, omega_o),
                implementation: imp,
            });
        }
    }
    star
}

/// The design's run over `t_end` with its controller in the loop: `y`.
fn run(d: &Design, t_end: f64) -> Vec<f64> {
    let mut cfg = d.cfg.clone();
    cfg.t_end = t_end;
    match d.implementation {
        Implementation::Simulated => simulate(&cfg).unwrap().y,
        Implementation::Exported { memory, precision } => {
            let coefs = Coefficients::new(&cfg, memory, precision).unwrap();
            let mut target = Target::new(&coefs);
            let v = cfg.reference;
            simulate_with_controller(&cfg, |_, y| target.step(v, y))
                .unwrap()
                .y
        }
    }
}

/// `max |y - v|` over the tenths `a..b` of the run.
fn envelope(y: &[f64], a: usize, b: usize) -> f64 {
    let n = y.len();
    y[n * a / 10..n * b / 10]
        .iter()
        .fold(0.0f64, |m, x| m.max((x - 1.0).abs()))
}

/// Does the design's 2 s run behave ([`run_behaves`])? A run that behaves by the rule while its
/// error envelope still grows (by less than the rule's 2x) has not decided within 2 s: the slow
/// loops near their limits (CFE-5 IFADRC at ~85 rad/s grows by 5 % per 0.2 s at +0.2 %). Those
/// are run again for 30 s, and counted.
fn simulation_behaves(d: &Design, undecided: &std::sync::atomic::AtomicUsize) -> bool {
    let peak = |y: &[f64]| y.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let y = run(d, 2.0);
    let behaves = run_behaves(&y, 1.0, peak(&y));
    if behaves && envelope(&y, 9, 10) > envelope(&y, 5, 6) && envelope(&y, 9, 10) > 1e-6 {
        undecided.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let long = run(d, 30.0);
        return run_behaves(&long, 1.0, peak(&long));
    }
    behaves
}

#[test]
fn the_verdict_agrees_with_two_second_simulations_around_the_sampled_limits() {
    let mut designs = Vec::new();
    let offsets = [0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2];
    let few = [0.002, 0.05];
    assert!(offsets.iter().chain(&few).all(|d| *d >= MARGINAL_BAND));
    let mut limits = Vec::new();
    for fs in [8000.0, 16000.0] {
        for c in CONTROLLERS {
            let mut cfg = SimConfig::paper(c);
            cfg.fs = fs;
            cfg.t_end = 2.0;
            let label = format!("{} GL {fs} Hz", c.name());
            let star = around(
                &label,
                &cfg,
                Implementation::Simulated,
                &offsets,
                &mut designs,
            );
            limits.push((c, fs, star));
        }
    }
    // The other methods, the exported controller in single precision with its finite memory,
    // an unstable plant and a plant with a delay of 1.5 samples: at 8 kHz.
    for c in CONTROLLERS {
        let mut cfg = SimConfig::paper(c);
        cfg.t_end = 2.0;
        for method in [
            FracMethod::Oustaloup {
                order: 5,
                lo: 1e-2,
                hi: 1e5,
            },
            FracMethod::Cfe { order: 5 },
        ] {
            let mut m = cfg.clone();
            m.method = method;
            let label = format!("{} {method:?}", c.name());
            around(&label, &m, Implementation::Simulated, &few, &mut designs);
        }
        let exported = Implementation::Exported {
            memory: Some(800),
            precision: Precision::F32,
        };
        around(
            &format!("{} GL f32 L = 800", c.name()),
            &cfg,
            exported,
            &few,
            &mut designs,
        );
    }
    let mut unstable = SimConfig::paper(Controller::Ifadrc);
    unstable.t_end = 2.0;
    unstable.params.a0 = -10.0;
    around(
        "ifadrc a0 = -10",
        &unstable,
        Implementation::Simulated,
        &few,
        &mut designs,
    );
    let mut delayed = SimConfig::paper(Controller::Iadrc);
    delayed.t_end = 2.0;
    delayed.plant = Plant::paper().with_delay(1.5 / 8000.0).unwrap();
    around(
        "iadrc tau = 1.5 T",
        &delayed,
        Implementation::Simulated,
        &few,
        &mut designs,
    );
    assert!(designs.len() >= 100, "{} designs", designs.len());

    let undecided = std::sync::atomic::AtomicUsize::new(0);
    let disagreements: Vec<String> = designs
        .par_iter()
        .filter_map(|d| {
            let verdict = SampledLoop::new(&d.cfg, d.implementation)
                .unwrap()
                .verdict();
            assert!(verdict.certified, "{}: {:?}", d.label, verdict.notes);
            let behaves = simulation_behaves(d, &undecided);
            ((verdict.verdict == Verdict::Stable) != behaves).then(|| {
                format!(
                    "{}: verdict {}, simulation behaves {behaves}",
                    d.label, verdict.verdict
                )
            })
        })
        .collect();
    assert!(disagreements.is_empty(), "{disagreements:#?}");
    // Most designs are decided in 2 s; the slow ones re-run are few.
    let undecided = undecided.into_inner();
    assert!(
        undecided <= designs.len() / 10,
        "{undecided} of {} undecided in 2 s",
        designs.len()
    );
    println!("{} designs, {undecided} needed 30 s", designs.len());
    // The limits the report quoted from simulation scans (IFADRC at 8 kHz: ~818 rad/s).
    let ifadrc_8k = limits
        .iter()
        .find(|(c, fs, _)| *c == Controller::Ifadrc && *fs == 8000.0)
        .unwrap()
        .2;
    assert!((ifadrc_8k - 817.548).abs() < 0.01, "{ifadrc_8k}");
}

/// The continuous loop's limit along `parameter` (delay `tau` on the paper plant), by bisection
/// on the certified continuous verdict.
fn continuous_limit(c: Controller, tau: f64, parameter: LimitParameter) -> f64 {
    let order = Order::from_f64(0.8, 100).unwrap();
    let plant = Plant::paper().with_delay(tau).unwrap();
    let mut solver = VerdictSolver::with_method(
        CharPoly::with_plant(c, order, &plant, 100).unwrap(),
        Method::Sparse,
    );
    let p = Params::paper();
    let mut at = |x: f64| {
        let params = match parameter {
            LimitParameter::K => Params::with_omega_o(p.a0, p.b0, p.b, x, 400.0),
            LimitParameter::OmegaO => Params::with_omega_o(p.a0, p.b0, p.b, 150.0, x),
        };
        solver.verdict_delayed(&params, tau).unwrap().verdict == Verdict::Stable
    };
    let (mut lo, mut hi) = (1.0, 1e5);
    assert!(at(lo) && !at(hi));
    while hi / lo > 1.0 + 1e-10 {
        let mid = (lo * hi).sqrt();
        if at(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

#[test]
fn sampled_limits_converge_to_the_continuous_limit_as_fs_grows() {
    // Euler and Grünwald–Letnikov are first-order methods: the sampled limit's relative
    // distance from the continuous one must halve (within 15 %) with every doubling of fs.
    for (c, tau, parameter) in [
        (Controller::Iadrc, 1e-3, LimitParameter::K),
        (Controller::Fadrc, 1e-3, LimitParameter::K),
        (Controller::Ifadrc, 2.5e-4, LimitParameter::OmegaO),
    ] {
        let continuous = continuous_limit(c, tau, parameter);
        let mut previous: Option<f64> = None;
        for fs in [8000.0, 16000.0, 32000.0, 64000.0, 128000.0] {
            let mut cfg = SimConfig::paper(c);
            cfg.fs = fs;
            cfg.plant = Plant::paper().with_delay(tau).unwrap();
            let lim = certified_limit(
                &cfg,
                Implementation::Simulated,
                parameter,
                (1.0, 1e5),
                30,
                1e-9,
            )
            .unwrap();
            let sampled = lim.last_stable.unwrap();
            let gap = 1.0 - sampled / continuous;
            assert!(gap > 0.0, "{c:?} fs {fs}: {sampled} vs {continuous}");
            if let Some(g) = previous {
                let ratio = g / gap;
                assert!(
                    (1.7..2.3).contains(&ratio),
                    "{c:?} fs {fs}: gap {gap:.3e} after {g:.3e}"
                );
            }
            previous = Some(gap);
        }
        assert!(previous.unwrap() < 0.02, "{c:?}: {previous:?}");
    }
}

#[test]
fn single_precision_moves_the_limit_by_rounding_only() {
    for c in CONTROLLERS {
        let cfg = SimConfig::paper(c);
        let limit = |precision| {
            let imp = Implementation::Exported {
                memory: Some(800),
                precision,
            };
            certified_limit(&cfg, imp, LimitParameter::OmegaO, (20.0, 5e4), 30, 1e-9)
                .unwrap()
                .last_stable
                .unwrap()
        };
        let (double, single) = (limit(Precision::F64), limit(Precision::F32));
        assert!(
            (single / double - 1.0).abs() < 1e-5,
            "{c:?}: f64 {double} f32 {single}"
        );
    }
}

fn cli(args: &[&str]) -> (bool, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_foadrc"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

#[test]
fn stability_with_fs_is_the_library_verdict_and_refuses_mixed_flags() {
    let (ok, stdout, stderr) = cli(&[
        "stability",
        "--fs",
        "8000",
        "--method",
        "cfe",
        "--precision",
        "f32",
        "--format",
        "json",
    ]);
    assert!(ok, "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let mut cfg = SimConfig::paper(Controller::Ifadrc);
    cfg.method = FracMethod::Cfe { order: 5 };
    let imp = Implementation::Exported {
        memory: None,
        precision: Precision::F32,
    };
    let lib = SampledLoop::new(&cfg, imp).unwrap().verdict();
    // The CFE-5 finding: the sampled IFADRC at the paper's design is unstable, one pole out.
    assert_eq!(lib.verdict, Verdict::Unstable);
    assert_eq!(v["verdict"], "unstable");
    assert_eq!(v["unstable_count"], 1);
    // (serde_json parses floats to within an ulp)
    assert!((v["ms"].as_f64().unwrap() / lib.ms - 1.0).abs() < 1e-15);
    assert_eq!(v["units"]["delay_margin"], "s");
    assert_eq!(v["params"]["implementation"]["precision"], "f32");
    // An absurd rate is analysed as given (no horizon it never asked for), its digits short.
    let (_, text, stderr) = cli(&["stability", "--fs", "1e300"]);
    assert!(
        text.contains("at 1e300 Hz") && !stderr.contains("t_end"),
        "{text}{stderr}"
    );
    let (ok, text, _) = cli(&["stability", "--fs", "8000", "--as-simulated"]);
    assert!(ok && text.contains("sampled verdict: STABLE") && text.contains("as simulated"));
    for (args, message) in [
        (&["stability", "--method", "gl"][..], "give --fs"),
        (
            &["stability", "--memory", "10"][..],
            "--memory describes the sampled controller",
        ),
        (
            &["stability", "--fs", "8000", "--method", "sparse"][..],
            "is a root finder",
        ),
        (&["stability", "--fs", "0"][..], "invalid fs"),
        (
            &["stability", "--fs", "8000", "--memory", "0"][..],
            "memory",
        ),
        (
            &[
                "stability",
                "--fs",
                "8000",
                "--method",
                "cfe",
                "--order",
                "0",
            ][..],
            "order",
        ),
        (
            &[
                "stability",
                "--fs",
                "8000",
                "--as-simulated",
                "--memory",
                "5",
            ][..],
            "drop --memory",
        ),
        (
            &["stability", "--fs", "8000", "--plant", "(s+1)/(s+2)"][..],
            "strictly proper",
        ),
        (&["stability", "--fs", "0.001"][..], "at fs = 0.001 Hz"),
    ] {
        let (ok, _, stderr) = cli(args);
        assert!(!ok && stderr.contains(message), "{args:?}: {stderr}");
    }
}
