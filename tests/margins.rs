//! Robustness figures: the loop gain against the loop closed by hand, the delay margin against
//! the delayed-loop verdict on random loops, and crossings against a 60-digit reference.

use foadrc::analysis::delay::delay_verdict;
use foadrc::analysis::frequency::{response, Object};
use foadrc::analysis::margins::margins;
use foadrc::analysis::stability::Verdict;
use foadrc::model::Plant;
use foadrc::{CharPoly, Controller, Order, Params};
use num_complex::Complex64 as C;

mod common;
use common::Lcg;

/// At every gain crossover `|L| = 1` and `180 + arg L` is the phase margin, with `L = -G C_y`
/// computed from the plant expression and the controller's own `U/Y` (no characteristic
/// polynomial involved); at every phase crossover `L` is real, negative, of modulus `1/GM`.
#[test]
fn crossings_satisfy_their_definitions_on_the_loop_closed_by_hand() {
    let order = Order::parse("0.8").unwrap();
    for text in [
        "b0/(s^mu + a0)",
        "1/(s^0.9 + 10)",
        "(2*s^0.5 + 1)/(s^1.5 + 3*s^0.5 + 4)",
    ] {
        for tau in [0.0, 1e-4] {
            let plant = Plant::parse(text).unwrap().with_delay(tau).unwrap();
            for c in Controller::ALL {
                let p = Params::paper();
                let m = margins(c, order, &p, &plant, Some(8000.0)).unwrap();
                let l = |w: f64| {
                    let fb = response(c, Object::Feedback, 0.8, &p, &[w]).unwrap();
                    -plant.response(C::new(0.0, w), 0.8, p.a0, p.b0) * C::new(fb.re[0], fb.im[0])
                };
                let label = format!("{c} on {text}, delay {tau}");
                assert!(!m.gain_crossovers.is_empty(), "{label}");
                for g in &m.gain_crossovers {
                    let v = l(g.omega);
                    assert!((v.norm() - 1.0).abs() < 1e-9, "{label}: |L| = {}", v.norm());
                    let pm = 180.0 + v.arg().to_degrees();
                    let pm = if pm > 180.0 { pm - 360.0 } else { pm };
                    assert!(
                        (pm - g.phase_margin_deg).abs() < 1e-7,
                        "{label}: {pm} vs {g:?}"
                    );
                }
                for x in &m.phase_crossovers {
                    let v = l(x.omega);
                    assert!(
                        v.re < 0.0 && v.im.abs() < 1e-9 * v.norm(),
                        "{label}: L = {v}"
                    );
                    assert!(
                        (-20.0 * v.norm().log10() - x.gain_margin_db).abs() < 1e-7,
                        "{label}"
                    );
                }
                // Ms is at least every sampled |S| and equals |S| where it is reached.
                for k in 0..400 {
                    let w = 10f64.powf(-2.0 + 9.0 * k as f64 / 399.0);
                    let s = (C::new(1.0, 0.0) + l(w)).inv().norm();
                    assert!(
                        s <= m.ms * (1.0 + 1e-9),
                        "{label}: |S({w})| = {s} > Ms = {}",
                        m.ms
                    );
                }
                if let Some(w) = m.omega_ms {
                    let s = (C::new(1.0, 0.0) + l(w)).inv().norm();
                    assert!((s - m.ms).abs() <= 1e-12 * m.ms, "{label}");
                }
                assert!((m.sm * m.ms - 1.0).abs() < 1e-15);
            }
        }
    }
}

/// The delay margin is the critical extra delay: just below it the delayed loop is stable, just
/// above it unstable (300 random loops, 0 disagreements).
#[test]
fn the_delay_margin_splits_the_delayed_verdicts_on_random_loops() {
    let mut rng = Lcg(13);
    let plants = [
        "b0/(s^mu + a0)",
        "1/(s^1.5 + 3*s^0.5 + 4)",
        "1/(s^0.9 + a0)",
        "b0/(s^1.2 + 0.5*s^0.6 + a0)",
    ];
    let (mut checked, mut tried) = (0, 0);
    while checked < 300 && tried < 3000 {
        tried += 1;
        let controller = Controller::ALL[tried % 3];
        let text = plants[(tried / 3) % plants.len()];
        let order = Order::parse(["0.5", "0.6", "0.8"][(tried / 12) % 3]).unwrap();
        let tau0 = if rng.next() < 0.5 {
            0.0
        } else {
            rng.log_uniform(1e-5, 1e-3)
        };
        let plant = Plant::parse(text).unwrap().with_delay(tau0).unwrap();
        let params = Params::with_omega_o(
            rng.log_uniform(0.1, 50.0),
            rng.log_uniform(0.2, 5.0),
            rng.log_uniform(0.2, 5.0),
            rng.log_uniform(1.0, 500.0),
            rng.log_uniform(1.0, 2000.0),
        );
        let m = margins(controller, order, &params, &plant, None).unwrap();
        let Some(dm) = m.delay_margin else { continue };
        let split = CharPoly::with_plant_split(controller, order, &plant, 100).unwrap();
        let (p0, p1) = split.numeric_parts(&params).unwrap();
        let label = format!(
            "{controller} on {text} (delay {tau0}), mu {}, {params:?}: DM {dm}",
            order.mu
        );
        for (factor, want) in [
            (1.0 - 1e-6, Verdict::Stable),
            (1.0 + 1e-6, Verdict::Unstable),
        ] {
            let v = delay_verdict(&p0, &p1, split.q, tau0 + factor * dm).unwrap();
            assert_eq!(v.verdict, want, "{label} at {factor}: {:?}", v.notes);
        }
        checked += 1;
    }
    assert_eq!(checked, 300, "only {checked} stable loops in {tried} tries");
}

#[test]
fn margins_match_the_high_precision_reference() {
    let reference: serde_json::Value =
        serde_json::from_str(include_str!("reference/margins_reference.json")).unwrap();
    let num = |v: &serde_json::Value| -> f64 { v.as_str().unwrap().parse().unwrap() };
    let mut conditional = 0;
    for case in reference["cases"].as_array().unwrap() {
        let c: Controller = case["controller"].as_str().unwrap().parse().unwrap();
        let text = case["plant"].as_str().unwrap();
        let tau = case["delay"].as_f64().unwrap();
        let order = Order::parse(case["mu"].as_str().unwrap()).unwrap();
        let params = common::reference_gains(&case["params"]);
        let plant = Plant::parse(text).unwrap().with_delay(tau).unwrap();
        let m = margins(c, order, &params, &plant, None).unwrap();
        let label = format!("{c} on {text} (delay {tau})");
        let gains = case["gain_crossovers"].as_array().unwrap();
        assert_eq!(
            m.gain_crossovers.len(),
            gains.len(),
            "{label}: {:?}",
            m.gain_crossovers
        );
        for (g, r) in m.gain_crossovers.iter().zip(gains) {
            let (w, pm) = (num(&r["omega"]), num(&r["phase_margin_deg"]));
            assert!((g.omega - w).abs() <= 1e-8 * w, "{label}: {g:?} vs {w}");
            assert!(
                (g.phase_margin_deg - pm).abs() <= 1e-8 * pm.abs().max(1.0),
                "{label}: {g:?} vs {pm}"
            );
        }
        // With a delay the reference grid resolves the crossovers (2 pi / tau apart) up to 1e6.
        let limit = if tau > 0.0 { 1e6 } else { f64::INFINITY };
        let phases: Vec<(f64, f64)> = case["phase_crossovers"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| (num(&r["omega"]), num(&r["gain_margin_db"])))
            .filter(|r| r.0 <= limit)
            .collect();
        let mine: Vec<_> = m
            .phase_crossovers
            .iter()
            .filter(|p| p.omega <= limit)
            .collect();
        assert_eq!(mine.len(), phases.len(), "{label}: {mine:?} vs {phases:?}");
        for (p, (w, gm)) in mine.iter().zip(&phases) {
            assert!((p.omega - w).abs() <= 1e-8 * w, "{label}: {p:?} vs {w}");
            assert!(
                (p.gain_margin_db - gm).abs() <= 1e-8 * gm.abs().max(1.0),
                "{label}: {p:?} vs {gm}"
            );
        }
        conditional += (phases.len() >= 3) as u32;
        let ms = num(&case["ms"]);
        assert!(
            (m.ms - ms).abs() <= 1e-8 * ms,
            "{label}: Ms {} vs {ms}",
            m.ms
        );
        match case["omega_ms"].as_str() {
            Some(w) => {
                let w: f64 = w.parse().unwrap();
                // The peak's location is flat to second order: 1e-4 relative.
                assert!(
                    (m.omega_ms.unwrap() - w).abs() <= 1e-4 * w,
                    "{label}: {:?} vs {w}",
                    m.omega_ms
                );
            }
            None => assert!(m.omega_ms.is_none(), "{label}: {:?}", m.omega_ms),
        }
    }
    assert!(
        conditional >= 2,
        "conditionally stable cases: {conditional}"
    );
}

/// An integrator in the plant leaves no spurious phase crossover at omega ~ 0 (the quarter turns
/// of the ray are exact, so the terms that must cancel do): python-control agrees
/// (`tests/reference/crosscheck_python_control.py`).
#[test]
fn an_integrating_plant_has_no_phase_crossover_at_zero() {
    let plant = Plant::parse("4/(s^2 + 2*s)").unwrap();
    let p = Params::with_omega_o(10.0, 1.0, 4.0, 10.0, 50.0);
    let m = margins(
        Controller::Iadrc,
        Order::parse("1").unwrap(),
        &p,
        &plant,
        None,
    )
    .unwrap();
    assert!(m.phase_crossovers.is_empty(), "{:?}", m.phase_crossovers);
    assert!((m.gain_crossovers[0].omega - 6.67518415905).abs() < 1e-9);
    assert!((m.phase_margin_deg.unwrap() + 33.7319705898).abs() < 1e-8);
}

/// A biproper plant: `L` tends to `b_n/a_n`, so `|S|` tends to `1/|1 + L(inf)|`, not to 1; the
/// supremum reported must be at least what the loop reaches at high frequency.
#[test]
fn a_biproper_plant_has_its_own_limit_at_infinity() {
    let plant = Plant::parse("(s + 1)/(s + 2)").unwrap();
    let p = Params::paper();
    let m = margins(
        Controller::Ifadrc,
        Order::parse("0.8").unwrap(),
        &p,
        &plant,
        None,
    )
    .unwrap();
    let fb = response(Controller::Ifadrc, Object::Feedback, 0.8, &p, &[1e9]).unwrap();
    let l = -plant.response(C::new(0.0, 1e9), 0.8, p.a0, p.b0) * C::new(fb.re[0], fb.im[0]);
    let s_inf = (C::new(1.0, 0.0) + l).inv().norm();
    assert!(
        m.ms >= s_inf * (1.0 - 1e-6),
        "Ms {} below |S| at 1e9 rad/s {s_inf}",
        m.ms
    );
    // With the IFESO's constant high-frequency feedback (800) an improper plant makes L grow.
    let improper = Plant::parse("(s^2 + 1)/(s + 2)").unwrap();
    let e = margins(
        Controller::Ifadrc,
        Order::parse("0.8").unwrap(),
        &p,
        &improper,
        None,
    );
    assert!(e.unwrap_err().to_string().contains("improper"));
}
