//! The route in `s` (no roots in `w`; `foadrc::analysis::s_route`) against two independent
//! computations:
//! - 232 seeded random loops `k e^{-tau s}/(T s^alpha + 1)` (IADRC, FADRC, IFADRC; exponents at
//!   hundredths and thousandths, so `q` from 2 to 1000; 123 with a delay) whose right-half-plane
//!   pole counts come from `tests/reference/make_s_route_reference.py`: the argument principle in
//!   `s` on the controller's block equations with the exponents as typed (no polynomial in `w`).
//!   The count must agree on every loop (0 disagreements; none undecided: no loop of the seed
//!   lies within rounding of the boundary).
//! - the w-route (companion eigenvalues of the polynomial in `w`) on every loop both can do:
//!   the same verdict and count, the same margin and the same poles on the principal sheet.
//!   Tolerances: the margin to `1e-9` rad in `s` and the poles to `1e-8` relative; both routes
//!   polish their roots to rounding (`~q` ulps in `s = w^q`), far inside these.

use foadrc::analysis::stability::{analyze_with, Verdict, VerdictSolver};
use foadrc::math::roots::Method;
use foadrc::model::Plant;
use foadrc::{CharPoly, Controller, Order, Params};
use serde_json::Value;

fn reference() -> Vec<Value> {
    let text = include_str!("reference/s_route_reference.json");
    let v: Value = serde_json::from_str(text).unwrap();
    v["cases"].as_array().unwrap().clone()
}

fn f(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap()
}

/// The loop of a reference case, its polynomial built with `q_max` (the bound of the w-route).
fn case_loop(case: &Value, q_max: u32) -> (CharPoly, Params) {
    let text = format!(
        "{}/({}*s^{} + 1)",
        f(case, "k"),
        f(case, "T"),
        f(case, "alpha")
    );
    let plant = Plant::parse(&text)
        .unwrap()
        .with_delay(f(case, "delay"))
        .unwrap();
    let controller: Controller = case["controller"].as_str().unwrap().parse().unwrap();
    let order = Order::parse(case["mu"].as_str().unwrap()).unwrap();
    let params = Params::from_gains(
        10.0,
        1.0,
        Some(f(case, "b")),
        f(case, "K"),
        f(case, "omega_o"),
        None,
        None,
    )
    .unwrap();
    let cp = CharPoly::with_plant_split(controller, order, &plant, q_max).unwrap();
    (cp, params)
}

#[test]
fn every_random_loop_gets_the_reference_count_at_every_q() {
    let cases = reference();
    assert!(cases.len() >= 200, "{} cases", cases.len());
    let (mut large_q, mut delayed, mut unstable) = (0, 0, 0);
    for (i, case) in cases.iter().enumerate() {
        let (cp, params) = case_loop(case, 100);
        let want = case["unstable_count"].as_u64().unwrap() as u32;
        let v = VerdictSolver::with_method(cp.clone(), Method::Companion)
            .verdict(&params)
            .unwrap();
        let label = format!("case {i} (q = {}): {case}", cp.q);
        assert_eq!(v.unstable_count, want, "{label}: {v:?}");
        let verdict = if want == 0 {
            Verdict::Stable
        } else {
            Verdict::Unstable
        };
        assert_eq!(v.verdict, verdict, "{label}: {v:?}");
        assert!(v.certified || cp.has_delay(), "{label}: {v:?}");
        large_q += usize::from(cp.q >= 100);
        delayed += usize::from(cp.has_delay());
        unstable += usize::from(want > 0);
    }
    // The seed covers what it claims.
    assert!(
        large_q >= 60 && delayed >= 100 && unstable >= 30,
        "{large_q} {delayed} {unstable}"
    );
}

#[test]
fn the_route_in_s_and_the_roots_in_w_agree_wherever_both_can_decide() {
    let (mut compared, mut bisected) = (0, 0);
    for case in reference() {
        if f(&case, "delay") > 0.0 {
            continue;
        }
        let (cp, params) = case_loop(&case, 1000);
        if cp.nominal_degree() > 400 {
            continue;
        }
        let s = analyze_with(&cp, &params, Method::ArgumentPrinciple).unwrap();
        let w = analyze_with(&cp, &params, Method::Companion).unwrap();
        let label = format!("q = {}, degree {}: {case}", cp.q, cp.nominal_degree());
        assert_eq!(s.method, Method::ArgumentPrinciple);
        assert_eq!(s.verdict, w.verdict, "{label}");
        assert_eq!(
            s.unstable_count_winding,
            Some(w.unstable_count_eig),
            "{label}"
        );
        let (ms, mw) = (s.margin_s.unwrap(), w.margin_s.unwrap());
        // From the poles: to their rounding; from the bisection: to its stated tolerance.
        let tolerance = if s.poles_s.is_empty() {
            // A sheet without poles (the margin is from a root beyond it, margin_s > pi/2)
            // is the bisection's by design; a sheet with poles should have had them found.
            bisected += usize::from(!w.poles_s.is_empty());
            foadrc::analysis::s_route::MARGIN_TOLERANCE
        } else {
            1e-9
        };
        assert!(
            (ms - mw).abs() <= tolerance,
            "{label}: margin_s {ms} vs {mw}"
        );
        // The poles on the principal sheet: the same set (the route in s finds them all or
        // none; with none, the margin came from the bisection and is checked above).
        if !s.poles_s.is_empty() {
            assert_eq!(s.poles_s.len(), w.poles_s.len(), "{label}");
            for p in &s.poles_s {
                let nearest = w
                    .poles_s
                    .iter()
                    .map(|x| ((x.re - p.re).powi(2) + (x.im - p.im).powi(2)).sqrt())
                    .fold(f64::INFINITY, f64::min);
                let scale = (p.re * p.re + p.im * p.im).sqrt();
                assert!(
                    nearest <= 1e-8 * scale,
                    "{label}: pole {p:?} off by {nearest}"
                );
            }
        }
        compared += 1;
    }
    assert!(compared >= 60, "{compared} loops compared");
    // Newton finds every pole on the sheet where there are some (the bisection is the fallback).
    assert!(
        bisected * 20 <= compared,
        "{bisected} of {compared} bisected"
    );
    eprintln!("{compared} loops compared, {bisected} margins by bisection");
}

#[test]
fn a_loop_on_the_boundary_is_marginal_on_the_route_in_s() {
    // s^2 + 1 as a polynomial in w = s^(1/2): w^4 + 1, roots at |arg w| = pi/4 = pi/(2q).
    let p = foadrc::SparsePoly::new([(0, 1.0), (4, 1.0)]);
    let a = foadrc::analysis::s_route::sector_analysis(&p, 2).unwrap();
    assert_eq!(a.verdict, Verdict::Marginal, "{a:?}");
    assert_eq!(a.count, None);
    assert!(
        a.notes.iter().any(|n| n.contains("imaginary axis")),
        "{a:?}"
    );
    // A root at s = 0 is said, not dropped.
    let p = foadrc::SparsePoly::new([(1, 1.0), (3, 1.0)]);
    let a = foadrc::analysis::s_route::sector_analysis(&p, 2).unwrap();
    assert_eq!((a.verdict, a.zero_roots), (Verdict::Marginal, 1), "{a:?}");
}
