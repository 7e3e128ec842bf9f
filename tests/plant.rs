//! User plants and delays against an independent 60-digit reference
//! (`tests/reference/make_plant_reference.py`), and the delay verdict against the critical delay.

use foadrc::analysis::delay::{analyze_delayed, delay_verdict};
use foadrc::analysis::stability::{analyze_with, Verdict, VerdictSolver};
use foadrc::math::roots::Method;
use foadrc::model::Plant;
use foadrc::{CharPoly, Controller, Order, Params};
use num_complex::Complex64;
use serde_json::Value;

mod common;
use common::Lcg;

fn reference() -> Value {
    serde_json::from_str(include_str!("reference/plant_reference.json")).unwrap()
}

fn verdict_of(s: &str) -> Verdict {
    match s {
        "stable" => Verdict::Stable,
        "unstable" => Verdict::Unstable,
        _ => Verdict::Marginal,
    }
}

#[test]
fn user_plants_match_the_high_precision_reference() {
    let reference = reference();
    let cases = reference["cases"].as_array().unwrap();
    let (mut plants, mut near, mut max_degree) = (std::collections::BTreeSet::new(), 0, 0);
    let mut verdicts = std::collections::BTreeSet::new();
    for case in cases {
        let controller: Controller = case["controller"].as_str().unwrap().parse().unwrap();
        let text = case["plant"].as_str().unwrap();
        plants.insert(text.to_string());
        let plant = Plant::parse(text).unwrap();
        let order = Order::parse(case["mu"].as_str().unwrap()).unwrap();
        let params = common::reference_gains(&case["params"]);
        let label = format!("{controller} on {text}, mu = {}, {params:?}", order.mu);
        let cp = CharPoly::with_plant(controller, order, &plant, 100).unwrap();
        assert_eq!(cp.q as u64, case["q"].as_u64().unwrap(), "{label}");
        assert_eq!(
            cp.nominal_degree() as u64,
            case["degree"].as_u64().unwrap(),
            "{label}"
        );
        max_degree = max_degree.max(cp.nominal_degree());
        let expected = verdict_of(case["verdict"].as_str().unwrap());
        verdicts.insert(case["verdict"].as_str().unwrap().to_string());
        let ref_margin: f64 = case["margin"].as_str().unwrap().parse().unwrap();
        if case.get("near_boundary").is_some() {
            near += 1;
            assert!(ref_margin.abs() < 1e-6, "{label}: not near the boundary");
        }
        let refs = common::reference_roots(case);
        for method in [Method::Companion, Method::Sparse] {
            let rep = analyze_with(&cp, &params, method).unwrap();
            assert_eq!(rep.verdict, expected, "{label} {method:?}: {:?}", rep.notes);
            // Root angles carry errors of ~bound/|w|; the margin is good to 1e-10 rad.
            assert!(
                (rep.margin.unwrap() - ref_margin).abs() < 1e-10,
                "{label} {method:?}: margin {:?} vs {ref_margin}",
                rep.margin
            );
            assert_eq!(
                rep.unstable_count_eig as u64,
                case["unstable_count"].as_u64().unwrap(),
                "{label}"
            );
            assert_eq!(
                rep.unstable_count_winding,
                Some(rep.unstable_count_eig),
                "{label}"
            );
            assert_eq!(rep.roots.len(), refs.len(), "{label}");
            assert!(rep.certified, "{label} {method:?}: not certified");
            // Every reference root lies in the disc claimed for some root.
            for z in &refs {
                assert!(
                    rep.roots
                        .iter()
                        .any(|r| (Complex64::new(r.re, r.im) - z).norm() <= r.error_bound),
                    "{label} {method:?}: reference root {z} outside every claimed disc"
                );
            }
        }
        let quick = VerdictSolver::with_method(cp.clone(), Method::Sparse)
            .verdict(&params)
            .unwrap();
        assert_eq!(quick.verdict, expected, "{label} (verdict path)");
    }
    assert!(plants.len() >= 12, "only {} plants", plants.len());
    assert!(near >= 6, "only {near} near-boundary cases");
    assert!(max_degree >= 330, "largest degree {max_degree}");
    assert_eq!(verdicts.len(), 2, "stable and unstable cases: {verdicts:?}");
}

#[test]
fn critical_delays_match_the_reference_and_split_the_verdicts() {
    let reference = reference();
    for case in reference["delays"].as_array().unwrap() {
        let controller: Controller = case["controller"].as_str().unwrap().parse().unwrap();
        let text = case["plant"].as_str().unwrap();
        let order = Order::parse(case["mu"].as_str().unwrap()).unwrap();
        let params = common::reference_gains(&case["params"]);
        let label = format!("{controller} on {text}");
        let plant = Plant::parse(text).unwrap().with_delay(1e-9).unwrap();
        let cp = CharPoly::with_plant(controller, order, &plant, 100).unwrap();
        let rep = analyze_delayed(&cp, &params).unwrap();
        let ref_crossings = case["crossings"].as_array().unwrap();
        assert_eq!(
            rep.crossings.len(),
            ref_crossings.len(),
            "{label}: {:?}",
            rep.crossings
        );
        for (c, r) in rep.crossings.iter().zip(ref_crossings) {
            let omega: f64 = r["omega"].as_str().unwrap().parse().unwrap();
            let delay: f64 = r["delay"].as_str().unwrap().parse().unwrap();
            assert!(
                (c.omega - omega).abs() <= 1e-8 * omega,
                "{label}: {c:?} vs {omega}"
            );
            assert!(
                (c.delay - delay).abs() <= 1e-8 * delay,
                "{label}: {c:?} vs {delay}"
            );
        }
        let free = verdict_of(case["delay_free"].as_str().unwrap());
        assert_eq!(rep.delay_free.verdict, free, "{label}");
        if free != Verdict::Stable {
            assert!(rep.critical_delay.is_none(), "{label}");
            continue;
        }
        let tc = rep.critical_delay.unwrap();
        let (p0, p1) = cp.numeric_parts(&params).unwrap();
        for (factor, want) in [(0.99, Verdict::Stable), (1.01, Verdict::Unstable)] {
            let v = delay_verdict(&p0, &p1, cp.q, factor * tc).unwrap();
            assert_eq!(v.verdict, want, "{label} at {factor} x {tc}: {:?}", v.notes);
        }
    }
}

#[test]
fn winding_at_zero_delay_equals_the_eigenvalue_count_on_random_loops() {
    let mut rng = Lcg(20261215);
    let plants = [
        "b0/(s^mu + a0)",
        "1/(s^1.5 + 3*s^0.5 + 4)",
        "(2*s^0.5 + 1)/(s^1.5 + 3*s^0.5 + 4)",
        "1/(s^0.9 + a0)",
        "b0/(s^1.2 + 0.5*s^0.6 + a0)",
    ];
    let mut compared = 0;
    let mut unstable = 0;
    for i in 0..300 {
        let controller = Controller::ALL[i % 3];
        let text = plants[(i / 3) % plants.len()];
        let mu = ["0.5", "0.6", "0.8"][(i / 15) % 3];
        let order = Order::parse(mu).unwrap();
        let plant = Plant::parse(text).unwrap().with_delay(1.0).unwrap();
        let cp = CharPoly::with_plant(controller, order, &plant, 100).unwrap();
        let a0 = if rng.next() < 0.5 {
            -rng.log_uniform(0.1, 50.0)
        } else {
            rng.log_uniform(0.1, 50.0)
        };
        let params = Params::with_omega_o(
            a0,
            rng.log_uniform(0.2, 5.0),
            rng.log_uniform(0.01, 100.0),
            rng.log_uniform(1.0, 500.0),
            rng.log_uniform(1.0, 2000.0),
        );
        let eig = analyze_with(&cp, &params, Method::Companion).unwrap();
        if !eig.certified || eig.zero_roots > 0 {
            continue;
        }
        let (p0, p1) = cp.numeric_parts(&params).unwrap();
        let v = delay_verdict(&p0, &p1, cp.q, 0.0).unwrap();
        assert_eq!(
            v.unstable_count_winding,
            Some(eig.unstable_count_eig),
            "{controller} on {text}, mu = {mu}, {params:?}"
        );
        compared += 1;
        unstable += (eig.unstable_count_eig > 0) as u32;
    }
    assert!(compared >= 280, "only {compared} loops compared");
    assert!(
        unstable >= 20,
        "only {unstable} unstable loops among {compared}"
    );
}

#[test]
fn sampled_user_plants_match_the_reference_inversion() {
    let reference: Value =
        serde_json::from_str(include_str!("reference/plant_step_reference.json")).unwrap();
    for case in reference["cases"].as_array().unwrap() {
        let text = case["plant"].as_str().unwrap();
        let tau = case["delay"].as_f64().unwrap();
        let plant = Plant::parse(text).unwrap().with_delay(tau).unwrap();
        let fs = 1.0 / case["dt"].as_f64().unwrap();
        let expected: Vec<f64> = case["y"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap().parse().unwrap())
            .collect();
        let y = foadrc::analysis::simulate::plant_samples(
            &plant,
            0.8,
            &Params::paper(),
            fs,
            &vec![1.0; expected.len()],
        )
        .unwrap();
        for (n, (a, b)) in y.iter().zip(&expected).enumerate() {
            // The inversion is good to ~1e-12 of the response's scale; 1e-9 leaves room.
            let scale = expected.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            assert!(
                (a - b).abs() <= 1e-9 * scale,
                "{text} (delay {tau}) at n = {n}: {a} vs {b}"
            );
        }
    }
}

#[test]
fn a_delayed_loops_sampled_response_converges_to_the_continuous_one() {
    use foadrc::analysis::simulate::{continuous_response_on, simulate, SimConfig};
    for (text, tau) in [("1/(s^0.9 + 10)", 2e-4), ("b0/(s^mu + a0)", 3.3e-4)] {
        let plant = Plant::parse(text).unwrap().with_delay(tau).unwrap();
        let mut errors = Vec::new();
        for fs in [8e3, 16e3, 32e3, 64e3] {
            let mut cfg = SimConfig::paper(Controller::Ifadrc);
            cfg.plant = plant.clone();
            cfg.fs = fs;
            cfg.t_end = 0.04;
            let run = simulate(&cfg).unwrap();
            let stride = (fs / 8e3) as usize;
            let t: Vec<f64> = run.t.iter().step_by(stride).copied().collect();
            let y: Vec<f64> = run.y.iter().step_by(stride).copied().collect();
            let c = continuous_response_on(cfg.controller, cfg.mu, &cfg.params, &plant, 1.0, &t)
                .unwrap();
            let err = y
                .iter()
                .zip(&c.y)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            errors.push(err);
        }
        // First order in T (explicit Euler / Grünwald–Letnikov in the controller): each doubling
        // of fs halves the distance; a wrong continuous reference would make it level off.
        for w in errors.windows(2) {
            assert!(w[1] < 0.6 * w[0], "{text}: not converging: {errors:?}");
        }
        assert!(errors[3] < 0.16 * errors[0], "{text}: {errors:?}");
    }
}

/// The paper's plant written with an exact exponent (`s^0.8`, not `s^mu`) goes through the general
/// kernel (Laplace inversion, poles as modes, the disturbance through `1/D`); the paper's own path
/// uses the Mittag-Leffler step response. Two independent routes to the same samples, for a stable
/// and an unstable plant, with a disturbance step.
#[test]
fn the_general_kernel_reproduces_the_mittag_leffler_path() {
    use foadrc::analysis::simulate::{simulate, Disturbance, SimConfig};
    for a0 in [10.0, -10.0] {
        let mut paper = SimConfig::paper(Controller::Ifadrc);
        paper.t_end = 0.05;
        paper.params = Params::with_omega_o(a0, 1.0, 1.0, 150.0, 400.0);
        paper.disturbance = Disturbance::Step {
            t0: 0.02,
            amplitude: 0.5,
        };
        let mut general = paper.clone();
        general.plant = Plant::parse("b0/(s^0.8 + a0)").unwrap();
        assert!(!general.plant.is_paper());
        let (a, b) = (simulate(&paper).unwrap(), simulate(&general).unwrap());
        for (k, (ya, yb)) in a.y.iter().zip(&b.y).enumerate() {
            assert!(
                (ya - yb).abs() < 1e-9 * (1.0 + ya.abs()),
                "a0 = {a0}, sample {k}: {ya} vs {yb}"
            );
        }
        for (ua, ub) in a.u.iter().zip(&b.u) {
            assert!(
                (ua - ub).abs() < 1e-7 * (1.0 + ua.abs()),
                "a0 = {a0}: u {ua} vs {ub}"
            );
        }
        assert_eq!(a.continuous_verdict, b.continuous_verdict);
    }
}
