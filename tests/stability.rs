//! Stability analysis against an independent 60-digit reference, snapshots, and special cases.

use foadrc::analysis::stability::{
    analyze, analyze_polynomial, analyze_with, Verdict, VerdictSolver,
};
use foadrc::math::roots::Method;
use foadrc::model::CharPoly;
use foadrc::{Controller, Order, Params, SparsePoly};
use num_complex::Complex64;
use rand::{Rng, SeedableRng};
use serde_json::Value;

mod common;

fn sig(x: f64, digits: usize) -> String {
    // Rounded to `digits` significant digits; values below 1e-12 print as 0 (machine-independent).
    if x.abs() < 1e-12 {
        return "0".into();
    }
    format!("{:.*e}", digits - 1, x)
}

fn verdict_of(s: &str) -> Verdict {
    match s {
        "stable" => Verdict::Stable,
        "unstable" => Verdict::Unstable,
        _ => Verdict::Marginal,
    }
}

#[test]
fn matches_high_precision_reference() {
    let text = include_str!("reference/stability_reference.json");
    let reference: Value = serde_json::from_str(text).unwrap();
    let cases = reference["cases"].as_array().unwrap();
    let mut per_controller = std::collections::HashMap::new();
    let mut near_boundary = 0;
    for case in cases {
        let controller: Controller = case["controller"].as_str().unwrap().parse().unwrap();
        *per_controller.entry(controller).or_insert(0) += 1;
        let mu = case["mu"].as_str().unwrap();
        let order = Order::parse(mu).unwrap();
        assert_eq!(
            (order.p as u64, order.q as u64),
            (case["p"].as_u64().unwrap(), case["q"].as_u64().unwrap())
        );
        let prm = &case["params"];
        let get = |k: &str| prm[k].as_f64().unwrap();
        let params = Params {
            a0: get("a0"),
            b0: get("b0"),
            b: get("b"),
            k: get("K"),
            beta1: get("beta1"),
            beta2: get("beta2"),
        };
        let expected = verdict_of(case["verdict"].as_str().unwrap());
        let ref_margin: f64 = case["margin"].as_str().unwrap().parse().unwrap();
        let label = format!("{controller} mu={mu} {params:?}");
        if case.get("near_boundary").is_some() {
            near_boundary += 1;
            assert!(ref_margin.abs() < 1e-5, "{label}: not near the boundary");
        }
        let cp = CharPoly::derive(controller, order);
        for method in [Method::Companion, Method::Sparse] {
            let rep = analyze_with(&cp, &params, method).unwrap();
            assert_eq!(
                rep.verdict, expected,
                "{label} {method:?}: notes {:?}",
                rep.notes
            );
            // Margin: the root angles carry errors of ~bound/|w| ~ 1e-13; 1e-10 leaves room.
            assert!(
                (rep.margin.unwrap() - ref_margin).abs() < 1e-10,
                "{label}: margin {:?} vs {ref_margin}",
                rep.margin
            );
            assert_eq!(
                rep.zero_roots as u64,
                case["zero_roots"].as_u64().unwrap(),
                "{label}"
            );
            assert_eq!(
                rep.unstable_count_eig as u64,
                case["unstable_count"].as_u64().unwrap(),
                "{label}"
            );
            if rep.zero_roots == 0 {
                assert_eq!(
                    rep.unstable_count_winding,
                    Some(rep.unstable_count_eig),
                    "{label}"
                );
            }
            // Every reference root lies inside the disc the analysis claims for its root.
            let refs = common::reference_roots(case);
            let nonzero: Vec<_> = rep.roots.iter().collect();
            assert_eq!(nonzero.len(), refs.len(), "{label}");
            for z in &refs {
                let hit = nonzero
                    .iter()
                    .any(|r| (Complex64::new(r.re, r.im) - z).norm() <= r.error_bound);
                assert!(
                    hit,
                    "{label} {method:?}: reference root {z} not inside any claimed disc"
                );
            }
            if rep.certified {
                for r in &nonzero {
                    assert!(
                        r.error_bound < 1e-9 * (r.re.hypot(r.im)).max(1.0),
                        "{label}: loose bound {}",
                        r.error_bound
                    );
                }
            }
        }
        // The verdict-only path agrees.
        let quick = VerdictSolver::new(controller, order)
            .verdict(&params)
            .unwrap();
        assert_eq!(quick.verdict, expected, "{label} quick");
        assert!(
            (quick.margin.unwrap() - ref_margin).abs() < 1e-10,
            "{label} quick margin"
        );
    }
    for c in Controller::ALL {
        assert!(
            per_controller[&c] >= 20,
            "{c}: only {} reference cases",
            per_controller[&c]
        );
    }
    assert!(
        near_boundary >= 6,
        "too few near-boundary cases: {near_boundary}"
    );
}

#[test]
fn paper_parameters_snapshot() {
    let mut out = String::new();
    for c in Controller::ALL {
        let rep = analyze(c, Order::parse("0.8").unwrap(), &Params::paper()).unwrap();
        out.push_str(&format!(
            "{c}: verdict {}, margin {} rad, certified {}, inside {} / {:?}\n",
            rep.verdict,
            sig(rep.margin.unwrap(), 8),
            rep.certified,
            rep.unstable_count_eig,
            rep.unstable_count_winding
        ));
        for r in &rep.roots {
            out.push_str(&format!(
                "  w = {} {} j  |arg| {}\n",
                sig(r.re, 8),
                sig(r.im, 8),
                sig(r.abs_arg, 8)
            ));
        }
        for p in &rep.poles_s {
            out.push_str(&format!("  s = {} {} j\n", sig(p.re, 8), sig(p.im, 8)));
        }
    }
    insta::assert_snapshot!("paper_roots", out);
}

#[test]
fn root_at_zero_is_marginal() {
    // K = 0 removes the constant term b0 beta2 K: roots at w = 0 (poles at s = 0).
    for c in Controller::ALL {
        let mut p = Params::paper();
        p.k = 0.0;
        let rep = analyze(c, Order::parse("0.8").unwrap(), &p).unwrap();
        assert_eq!(rep.verdict, Verdict::Marginal, "{c}");
        assert!(rep.zero_roots > 0);
        assert!(
            rep.notes.iter().any(|n| n.contains("w = 0")),
            "{:?}",
            rep.notes
        );
    }
}

#[test]
fn degree_drop_is_reported() {
    // Nominal degree 14 but the top coefficient vanished: roots at infinity are reported.
    let p = SparsePoly::new([(0, 2.4e7), (5, 2.895e5), (9, 150.0), (10, 810.0)]);
    let a = analyze_polynomial(&p, 14, 5, Method::Companion).unwrap();
    assert_eq!((a.degree, a.degree_drop), (10, 4));
    assert!(
        a.notes.iter().any(|n| n.contains("degree drop")),
        "{:?}",
        a.notes
    );
    assert_eq!(a.roots.len(), 10);
}

#[test]
fn roots_on_the_boundary_are_marginal() {
    // (w - e^{i theta})(w - e^{-i theta}) with theta exactly the sector angle pi/(2q).
    let q = 5;
    let theta = std::f64::consts::PI / (2.0 * q as f64);
    let p = SparsePoly::new([(0, 1.0), (1, -2.0 * theta.cos()), (2, 1.0)]);
    let a = analyze_polynomial(&p, 2, q, Method::Companion).unwrap();
    assert_eq!(a.verdict, Verdict::Marginal, "{:?}", a);
    assert!(a.margin.unwrap().abs() < 1e-14);
    // Slightly off the boundary (1e-6 rad) the verdict is certain either way.
    for (d, v) in [(1e-6, Verdict::Stable), (-1e-6, Verdict::Unstable)] {
        let t = theta + d;
        let p = SparsePoly::new([(0, 1.0), (1, -2.0 * t.cos()), (2, 1.0)]);
        let a = analyze_polynomial(&p, 2, q, Method::Companion).unwrap();
        assert_eq!(a.verdict, v);
        assert!((a.margin.unwrap() - d).abs() < 1e-12);
    }
}

#[test]
fn high_q_order_is_handled() {
    // mu = 0.73 -> q = 100: degree 273 for IADRC and IFADRC, 219 (= 3 * 73, gcd 73) for FADRC.
    let order = Order::parse("0.73").unwrap();
    assert_eq!(order.q, 100);
    for c in Controller::ALL {
        let cp = CharPoly::derive(c, order);
        let companion = analyze_with(&cp, &Params::paper(), Method::Companion).unwrap();
        let sparse = analyze_with(&cp, &Params::paper(), Method::Sparse).unwrap();
        assert!(companion.certified && sparse.certified, "{c}");
        assert_eq!(companion.verdict, sparse.verdict);
        assert_eq!(
            companion.unstable_count_winding,
            Some(companion.unstable_count_eig),
            "{c}"
        );
        assert_eq!(companion.roots.len() as u32, companion.degree);
        for r in &sparse.roots {
            let z = Complex64::new(r.re, r.im);
            let d = companion
                .roots
                .iter()
                .map(|s| (Complex64::new(s.re, s.im) - z).norm())
                .fold(f64::INFINITY, f64::min);
            // Two certified discs holding the same root overlap: distance <= sum of the bounds.
            assert!(
                d <= 2.0 * r.error_bound.max(1e-15),
                "{c}: {d} vs {}",
                r.error_bound
            );
        }
    }
    let f = analyze(Controller::Fadrc, order, &Params::paper()).unwrap();
    assert_eq!((f.exponent_gcd, f.degree), (73, 219));
}

#[test]
fn residuals_are_at_rounding_level() {
    // |P(w)| at each reported root, relative to sum |a_k| |w|^k, is O(n u).
    let order = Order::parse("0.8").unwrap();
    for c in Controller::ALL {
        let cp = CharPoly::derive(c, order);
        let poly = cp.numeric(&Params::paper());
        let rep = analyze_with(&cp, &Params::paper(), Method::Companion).unwrap();
        for r in &rep.roots {
            let ev = poly.evaluate(Complex64::new(r.re, r.im));
            assert!(
                ev.value.norm() <= 1e-13 * ev.abs_sum,
                "{c}: residual {}",
                ev.value.norm() / ev.abs_sum
            );
        }
    }
}

#[test]
fn winding_and_eigenvalue_counts_agree_on_random_loops() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(2026);
    let mut unstable = 0;
    for i in 0..300 {
        let c = Controller::ALL[i % 3];
        let mu = ["0.8", "0.6", "0.5", "0.9", "0.35", "0.7"][i % 6];
        let order = Order::parse(mu).unwrap();
        let params = Params::with_omega_o(
            rng.gen_range(-60.0..60.0),
            rng.gen_range(0.2..5.0),
            rng.gen_range(0.2..50.0),
            rng.gen_range(0.5..2000.0),
            10f64.powf(rng.gen_range(0.0..3.5)),
        );
        let cp = CharPoly::derive(c, order);
        let rep = analyze_with(&cp, &params, Method::Companion).unwrap();
        if rep.verdict == Verdict::Unstable {
            unstable += 1;
        }
        if let Some(wc) = rep.unstable_count_winding {
            assert_eq!(wc, rep.unstable_count_eig, "{c} {mu} {params:?}");
        } else {
            assert_eq!(
                rep.verdict,
                Verdict::Marginal,
                "undecided winding must come with a marginal verdict"
            );
        }
        // Fast path agrees with the reference.
        let quick = VerdictSolver::new(c, order).verdict(&params).unwrap();
        assert_eq!(quick.verdict, rep.verdict, "{c} {mu} {params:?}");
        assert_eq!(quick.unstable_count, rep.unstable_count_eig);
        assert!((quick.margin.unwrap() - rep.margin.unwrap()).abs() < 1e-10);
    }
    assert!(
        unstable > 20,
        "the random set should contain unstable loops: {unstable}"
    );
}

#[test]
fn bad_parameters_are_errors_not_panics() {
    let order = Order::parse("0.8").unwrap();
    for (name, f) in [
        (
            "b",
            Box::new(|p: &mut Params| p.b = 0.0) as Box<dyn Fn(&mut Params)>,
        ),
        ("a0", Box::new(|p: &mut Params| p.a0 = f64::NAN)),
        ("K", Box::new(|p: &mut Params| p.k = f64::INFINITY)),
        ("beta2", Box::new(|p: &mut Params| p.beta2 = f64::NAN)),
    ] {
        let mut p = Params::paper();
        f(&mut p);
        let e = analyze(Controller::Ifadrc, order, &p).unwrap_err();
        assert!(e.to_string().contains(name), "{name}: {e}");
        assert!(VerdictSolver::new(Controller::Ifadrc, order)
            .verdict(&p)
            .is_err());
    }
    // Parameters so large the coefficients overflow: an error, not NaN output.
    let mut p = Params::paper();
    p.k = 1e300;
    p.beta2 = 1e300;
    assert!(analyze(Controller::Ifadrc, order, &p).is_err());
}
