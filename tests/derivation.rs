//! The derived characteristic polynomials and transfer functions against independent computations.

use foadrc::math::branch::principal_pow;
use foadrc::math::symbolic::{ParamValues, SymPoly};
use foadrc::model::{closed_loop, compensated_object, observer_alone};
use foadrc::{CharPoly, Controller, Order, Params, Signal};
mod common;
use common::hand_matrix;
use num_complex::Complex64;
use rand::{Rng, SeedableRng};

type C = Complex64;

fn random_params(rng: &mut impl Rng) -> ParamValues {
    ParamValues {
        a0: rng.gen_range(-20.0..20.0),
        b0: rng.gen_range(0.2..3.0),
        b: rng.gen_range(0.2..3.0),
        k: rng.gen_range(1.0..300.0),
        beta1: rng.gen_range(1.0..100.0),
        beta2: rng.gen_range(1.0..2000.0),
    }
}

fn random_s(rng: &mut impl Rng) -> C {
    C::from_polar(rng.gen_range(0.1..50.0), rng.gen_range(-3.0..3.0))
}

#[test]
fn ifadrc_polynomial_equals_printed_eq15_term_by_term() {
    // eq. 15 as printed, with w^(2q+p), w^(2q), w^(q+p), w^q, w^0.
    let printed = [
        ("2q+p", "b"),
        ("2q", "b0*beta1 + a0*b"),
        ("q+p", "b*K + beta1*b - beta1*b0"),
        ("q", "a0*b*beta1 + a0*b*K + K*b0*beta1 + b0*beta2"),
        ("0", "b0*beta2*K"),
    ];
    for mu in ["0.8", "0.6", "0.73", "1/3"] {
        let order = Order::parse(mu).unwrap();
        let (p, q) = (order.p, order.q);
        let cp = CharPoly::derive(Controller::Ifadrc, order);
        assert_eq!(cp.terms.len(), printed.len(), "mu = {mu}");
        for (label, expr) in printed {
            let power = match label {
                "2q+p" => 2 * q + p,
                "2q" => 2 * q,
                "q+p" => q + p,
                "q" => q,
                _ => 0,
            };
            let term = cp
                .terms
                .iter()
                .find(|t| t.power == power)
                .expect("power present");
            assert_eq!(
                term.coefficient,
                foadrc::model::Coefficient::Exact(SymPoly::parse(expr).unwrap()),
                "w^{label}, mu = {mu}"
            );
        }
    }
}

#[test]
fn characteristic_function_equals_numeric_determinant() {
    // det(M) from an LU factorisation of the hand-written matrix, at random complex s, must be a
    // fixed multiple (+-1 after normalisation) of the derived polynomial evaluated at (s, s^mu).
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    for c in Controller::ALL {
        let sym = closed_loop(c).characteristic();
        let mut ratio: Option<C> = None;
        for _ in 0..50 {
            let p = random_params(&mut rng);
            let s = random_s(&mut rng);
            let mu = rng.gen_range(0.05..0.99);
            let r = principal_pow(s, mu);
            let (m, _, _) = hand_matrix(c, s, r, &p);
            let det = m.determinant();
            let derived = sym.eval(s, r, &p);
            let k = det / derived;
            // Relative agreement: rounding in LU of a 6x6 with entries up to ~2000 is ~1e-13.
            let r0 = *ratio.get_or_insert(k);
            assert!((k - r0).norm() < 1e-9, "{c}: ratio {k} vs {r0}");
        }
        let r0 = ratio.unwrap();
        assert!(
            (r0.norm() - 1.0).abs() < 1e-9 && r0.im.abs() < 1e-9,
            "{c}: det/derived = {r0}"
        );
    }
}

#[test]
fn characteristic_in_w_evaluates_like_in_s() {
    // Substitution s = w^q, r = w^p, checked at random w.
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    for c in Controller::ALL {
        for mu in ["0.8", "0.6", "0.73"] {
            let order = Order::parse(mu).unwrap();
            let cp = CharPoly::derive(c, order);
            let p = random_params(&mut rng);
            let params = Params {
                a0: p.a0,
                b0: p.b0,
                b: p.b,
                k: p.k,
                beta1: p.beta1,
                beta2: p.beta2,
            };
            let num = cp.numeric(&params);
            for _ in 0..10 {
                let w = C::from_polar(rng.gen_range(0.5..1.5), rng.gen_range(-3.0..3.0));
                let in_w = num.eval(w);
                let in_s = cp.in_s.eval(w.powu(order.q), w.powu(order.p), &p);
                assert!(
                    (in_w - in_s).norm() <= 1e-12 * in_s.norm().max(1.0),
                    "{c} {mu}"
                );
            }
        }
    }
}

#[test]
fn transfer_functions_match_numeric_solution() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(3);
    for c in Controller::ALL {
        let sys = closed_loop(c);
        let vy = sys.transfer(Signal::V, Signal::Y).unwrap();
        let wy = sys.transfer(Signal::D, Signal::Y).unwrap();
        let vu = sys.transfer(Signal::V, Signal::U).unwrap();
        for _ in 0..30 {
            let p = random_params(&mut rng);
            let s = random_s(&mut rng);
            let mu = rng.gen_range(0.05..0.99);
            let (m, bv, bw) = hand_matrix(c, s, principal_pow(s, mu), &p);
            let lu = m.lu();
            let xv = lu.solve(&bv).unwrap();
            let xw = lu.solve(&bw).unwrap();
            for (tf, x, idx) in [(&vy, &xv, 0), (&wy, &xw, 0), (&vu, &xv, 1)] {
                let got = tf.eval(s, mu, &p);
                assert!(
                    (got - x[idx]).norm() <= 1e-9 * x[idx].norm().max(1e-12),
                    "{c}: {got} vs {}",
                    x[idx]
                );
            }
        }
    }
}

#[test]
fn compensated_objects_match_hand_derivation() {
    // G_o = Y/U0 with the observer in the loop; closed forms derived by hand (see
    // reports/derivations: G_io = b0 (s^2 + beta1 s + beta2) / (s [b (r + a0)(s + beta1) + b0 beta2]),
    // G_ifo = b0 (s r + beta1 s + beta2) / (s [b (r + a0)(s + beta1) + b0 (beta1 s + beta2 - beta1 r)]).
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let gio = compensated_object(Controller::Iadrc)
        .transfer(Signal::U0, Signal::Y)
        .unwrap();
    let gifo = compensated_object(Controller::Ifadrc)
        .transfer(Signal::U0, Signal::Y)
        .unwrap();
    for _ in 0..30 {
        let p = random_params(&mut rng);
        let s = random_s(&mut rng);
        let mu = rng.gen_range(0.05..0.99);
        let r = principal_pow(s, mu);
        let hand_io = p.b0 * (s * s + p.beta1 * s + p.beta2)
            / (s * (p.b * (r + p.a0) * (s + p.beta1) + p.b0 * p.beta2));
        let hand_ifo = p.b0 * (s * r + p.beta1 * s + p.beta2)
            / (s * (p.b * (r + p.a0) * (s + p.beta1)
                + p.b0 * (p.beta1 * s + p.beta2 - p.beta1 * r)));
        let got_io = gio.eval(s, mu, &p);
        let got_ifo = gifo.eval(s, mu, &p);
        assert!((got_io - hand_io).norm() <= 1e-10 * hand_io.norm());
        assert!((got_ifo - hand_ifo).norm() <= 1e-10 * hand_ifo.norm());
    }
}

#[test]
fn paper_eq17_numerator_disagrees_with_derivation() {
    // eq. 17 prints G_io = (b0 s + omega_o^2) / (s (b0 omega_o^2 + a0 b (s + 2 omega_o) + b s^mu (s + 2 omega_o))).
    // The denominator matches the derivation; the numerator should be b0 (s + omega_o)^2.
    // (The paper also writes U_o/Y for what is Y/U_o.) This test documents the disagreement.
    let gio = compensated_object(Controller::Iadrc)
        .transfer(Signal::U0, Signal::Y)
        .unwrap();
    let (a0, b0, b, omega_o, mu) = (10.0, 1.0, 1.0, 1600.0, 0.6);
    let p = Params::with_omega_o(a0, b0, b, 150.0, omega_o).values();
    let s = C::new(0.0, 100.0);
    let r = principal_pow(s, mu);
    let den =
        s * (b0 * omega_o * omega_o + a0 * b * (s + 2.0 * omega_o) + b * r * (s + 2.0 * omega_o));
    let printed = (b0 * s + omega_o * omega_o) / den;
    let corrected = b0 * (s + omega_o) * (s + omega_o) / den;
    let derived = gio.eval(s, mu, &p);
    assert!((derived - corrected).norm() < 1e-12 * corrected.norm());
    assert!(
        (derived - printed).norm() > 0.1 * derived.norm(),
        "eq. 17 as printed would agree"
    );
}

#[test]
fn observers_reproduce_eq16_and_eq18() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(9);
    let ieso = observer_alone(Controller::Iadrc);
    let ifeso = observer_alone(Controller::Ifadrc);
    let tf = |sys: &foadrc::BlockSystem, from, to| sys.transfer(from, to).unwrap();
    let (i_z1y, i_z1u, i_z2y, i_z2u) = (
        tf(&ieso, Signal::Y, Signal::Z1),
        tf(&ieso, Signal::U, Signal::Z1),
        tf(&ieso, Signal::Y, Signal::Z2),
        tf(&ieso, Signal::U, Signal::Z2),
    );
    let (f_z1y, f_z1u, f_z2y, f_z2u, f_qy) = (
        tf(&ifeso, Signal::Y, Signal::Z1),
        tf(&ifeso, Signal::U, Signal::Z1),
        tf(&ifeso, Signal::Y, Signal::Z2),
        tf(&ifeso, Signal::U, Signal::Z2),
        tf(&ifeso, Signal::Y, Signal::QHAT),
    );
    for _ in 0..30 {
        let p = random_params(&mut rng);
        let omega_o = (p.beta2).sqrt();
        let q = Params::with_omega_o(p.a0, p.b0, p.b, p.k, omega_o).values();
        let s = random_s(&mut rng);
        let mu = rng.gen_range(0.05..0.99);
        let r = principal_pow(s, mu);
        let (w1, w2) = (2.0 * omega_o, omega_o * omega_o);
        let close = |a: C, b: C| (a - b).norm() <= 1e-10 * b.norm().max(1e-300);
        // eq. 16 (IESO), as printed.
        let d = s * s + w1 * s + w2;
        assert!(close(i_z1y.eval(s, mu, &q), (w1 * s + w2) / d));
        assert!(close(i_z1u.eval(s, mu, &q), q.b * s / d));
        assert!(close(i_z2y.eval(s, mu, &q), w2 * s / d));
        assert!(close(i_z2u.eval(s, mu, &q), -w2 * q.b / d));
        // eq. 18 (IFESO), as printed except s^alpha, read as s^mu (alpha is not defined in the paper).
        let d = s * r + w1 * s + w2;
        assert!(close(f_z1y.eval(s, mu, &q), (w1 * s + w2) / d));
        assert!(close(f_z1u.eval(s, mu, &q), q.b * s / d));
        assert!(close(f_z2y.eval(s, mu, &q), w2 * r / d));
        assert!(close(f_z2u.eval(s, mu, &q), -q.b * w2 / d));
        // Q = (s - s^mu) Z1
        assert!(close(f_qy.eval(s, mu, &q), (s - r) * (w1 * s + w2) / d));
    }
}

#[test]
fn json_expressions_parse_back_to_the_same_polynomials() {
    for c in Controller::ALL {
        let cp = CharPoly::derive(c, Order::parse("0.6").unwrap());
        for t in &cp.terms {
            let text = t.coefficient.to_string();
            assert!(text
                .chars()
                .all(|ch| ch.is_ascii_alphanumeric() || " +-*^()_".contains(ch)));
            assert_eq!(Some(&SymPoly::parse(&text).unwrap()), t.coefficient.exact());
        }
    }
}

#[test]
fn fadrc_is_a_polynomial_in_s_mu() {
    // FESO + plant only involve r = s^mu: exponents are multiples of p, the gcd reduction finds it.
    let order = Order::parse("0.8").unwrap();
    let cp = CharPoly::derive(Controller::Fadrc, order);
    let num = cp.numeric(&Params::paper());
    let (low, g, reduced) = num.reduce();
    assert_eq!((low, g, reduced.degree()), (0, 4, 3));
}
