//! Frequency responses, mismatch and MSE against closed forms, numeric block-equation solutions,
//! hand-derived asymptotes; the audit of the printed formulas; the figure files.

mod common;
use common::{hand_closed_loop, hand_compensated};
use foadrc::analysis::frequency::{
    mismatch, response, transfer_function, CompiledTf, Object, Target,
};
use foadrc::math::branch::principal_pow;
use foadrc::paper::audit;
use foadrc::{Controller, Params};
use num_complex::Complex64;

type C = Complex64;

fn grid() -> Vec<f64> {
    (0..=120)
        .map(|k| 10f64.powf(-3.0 + k as f64 / 15.0))
        .collect() // 1e-3 .. 1e5
}

fn param_sets() -> Vec<(f64, Params)> {
    vec![
        (0.6, Params::with_omega_o(10.0, 1.0, 1.0, 150.0, 1600.0)),
        (0.8, Params::paper()),
        (0.3, Params::with_omega_o(-5.0, 2.0, 0.7, 40.0, 30.0)),
        (0.95, Params::with_omega_o(100.0, 0.5, 3.0, 800.0, 5000.0)),
    ]
}

#[test]
fn plant_matches_closed_form() {
    for (mu, p) in param_sets() {
        let r = response(Controller::Iadrc, Object::Plant, mu, &p, &grid()).unwrap();
        for (k, &w) in grid().iter().enumerate() {
            let exact = p.b0 / (C::from_polar(w.powf(mu), mu * std::f64::consts::FRAC_PI_2) + p.a0);
            assert!((r.magnitude[k] - exact.norm()).abs() <= 1e-13 * exact.norm());
            let ph = r.phase_deg[k];
            let d = (ph - exact.arg().to_degrees()).rem_euclid(360.0);
            assert!(
                d.min(360.0 - d) < 1e-10,
                "phase {ph} vs {}",
                exact.arg().to_degrees()
            );
        }
    }
}

#[test]
fn compensated_and_closed_loop_match_numeric_block_equations() {
    // At s = j w the compiled derived transfer functions equal a direct LU solve of the hand-written
    // interconnection matrix; rounding of a 6x6 solve with entries up to ~1e10 allows ~1e-10.
    for (mu, p) in param_sets() {
        let v = p.values();
        for c in Controller::ALL {
            let g = CompiledTf::new(&transfer_function(c, Object::Compensated).unwrap(), mu, &p);
            let t = CompiledTf::new(&transfer_function(c, Object::ClosedLoop).unwrap(), mu, &p);
            for &w in &grid() {
                let s = C::new(0.0, w);
                let r = principal_pow(s, mu);
                let (hg, ht) = (hand_compensated(c, s, r, &v), hand_closed_loop(c, s, r, &v));
                assert!((g.at(w) - hg).norm() <= 1e-9 * hg.norm(), "{c} G_o at {w}");
                assert!(
                    (t.at(w) - ht).norm() <= 1e-9 * ht.norm().max(1e-300),
                    "{c} T at {w}"
                );
            }
        }
    }
}

#[test]
fn asymptotes_match_hand_derivations() {
    for (mu, p) in param_sets() {
        // Next-order corrections are O(w^mu) at 0 and O(w^-mu) at infinity: place the probe
        // frequencies where those are ~1e-8 relative.
        let (lo, hi) = (10f64.powf(-8.0 / mu), 10f64.powf(8.0 / mu));
        let at = |c: Controller, o: Object, w: f64| {
            CompiledTf::new(&transfer_function(c, o).unwrap(), mu, &p).at(w)
        };
        let jw = |w: f64| C::new(0.0, w);
        let jwmu = |w: f64| C::from_polar(w.powf(mu), mu * std::f64::consts::FRAC_PI_2);
        // omega -> 0: G_io ~ G_ifo ~ b0 beta2 / (s (b a0 beta1 + b0 beta2)), G_fo ~ same with s^mu.
        let k0 = p.b0 * p.beta2 / (p.b * p.a0 * p.beta1 + p.b0 * p.beta2);
        let close = |a: C, b: C, tol: f64| (a - b).norm() <= tol * b.norm();
        assert!(close(
            at(Controller::Iadrc, Object::Compensated, lo),
            k0 / jw(lo),
            1e-4
        ));
        assert!(close(
            at(Controller::Ifadrc, Object::Compensated, lo),
            k0 / jw(lo),
            1e-4
        ));
        assert!(close(
            at(Controller::Fadrc, Object::Compensated, lo),
            k0 / jwmu(lo),
            1e-3
        ));
        // omega -> infinity: G_io -> b0 / (b s^mu), G_ifo -> b0 / (b s), G_fo -> b0 / (b s^mu).
        let kb = p.b0 / p.b;
        assert!(close(
            at(Controller::Iadrc, Object::Compensated, hi),
            kb / jwmu(hi),
            1e-3
        ));
        assert!(close(
            at(Controller::Ifadrc, Object::Compensated, hi),
            kb / jw(hi),
            1e-3
        ));
        assert!(close(
            at(Controller::Fadrc, Object::Compensated, hi),
            kb / jwmu(hi),
            1e-3
        ));
        // The plant: b0/a0 at 0 and b0 / s^mu at infinity.
        assert!(close(
            at(Controller::Iadrc, Object::Plant, lo),
            C::new(p.b0 / p.a0, 0.0),
            1e-3
        ));
        assert!(close(
            at(Controller::Iadrc, Object::Plant, hi),
            p.b0 / jwmu(hi),
            1e-3
        ));
        // Closed loop: unit DC gain (the extended state integrates the error away), roll-off at infinity.
        for c in Controller::ALL {
            assert!(
                close(at(c, Object::ClosedLoop, lo), C::new(1.0, 0.0), 1e-3),
                "{c} DC gain"
            );
            assert!(at(c, Object::ClosedLoop, hi).norm() < 1e-3, "{c} roll-off");
        }
    }
}

#[test]
fn mismatch_limits_and_closed_forms() {
    for (mu, p) in param_sets() {
        let p = Params { b: p.b0, ..p };
        let omega = grid();
        let m_ifo = mismatch(Controller::Ifadrc, mu, &p, &omega, Target::Integrator).unwrap();
        let m_io = mismatch(Controller::Iadrc, mu, &p, &omega, Target::Integrator).unwrap();
        for (k, &w) in omega.iter().enumerate() {
            // The corrected closed forms (hand-derived) agree with the derived transfer functions.
            let e_ifo = audit::corrected::e_ifo(w, mu, p.a0, p.beta1, p.beta2);
            let e_io = audit::corrected::e_io(w, mu, p.a0, p.beta1, p.beta2);
            assert!(
                (m_ifo.mse[k] - e_ifo).abs() <= 1e-9 * e_ifo.max(1e-300),
                "e_ifo at {w}"
            );
            assert!(
                (m_io.mse[k] - e_io).abs() <= 1e-9 * e_io.max(1e-300),
                "e_io at {w}"
            );
            assert!(
                (m_io.delta_re[k].powi(2) + m_io.delta_im[k].powi(2) - m_io.mse[k]).abs()
                    <= 1e-15 * m_io.mse[k].max(1e-300)
            );
        }
        // omega -> 0: e -> (a0 beta1 / (a0 beta1 + beta2))^2 for both.
        let e0 = (p.a0 * p.beta1 / (p.a0 * p.beta1 + p.beta2)).powi(2);
        let low = mismatch(Controller::Ifadrc, mu, &p, &[1e-9], Target::Integrator)
            .unwrap()
            .mse[0];
        assert!((low - e0).abs() <= 1e-6 * e0.max(1e-12));
        // omega -> infinity: e_ifo -> 0, e_io -> infinity like w^(2 - 2 mu) when mu < 1.
        // e_ifo ~ a0^2 / w^(2 mu) and e_io ~ w^(2 - 2 mu): check both slopes far out.
        let hi = [10f64.powf(8.0 / mu), 10f64.powf(8.0 / mu + 1.0)];
        let ifo = mismatch(Controller::Ifadrc, mu, &p, &hi, Target::Integrator)
            .unwrap()
            .mse;
        let slope_ifo = (ifo[1] / ifo[0]).log10();
        assert!(
            (slope_ifo + 2.0 * mu).abs() < 1e-2,
            "e_ifo slope {slope_ifo}"
        );
        // e_io -> |1 - j w / (j w)^mu|^2 (the IESO leaves the s^mu dynamics uncompensated).
        let io = mismatch(Controller::Iadrc, mu, &p, &hi[..1], Target::Integrator)
            .unwrap()
            .mse[0];
        let w = hi[0];
        let ideal = (C::new(1.0, 0.0)
            - C::new(0.0, w) / C::from_polar(w.powf(mu), mu * std::f64::consts::FRAC_PI_2))
        .norm_sqr();
        assert!(
            (io - ideal).abs() <= 1e-5 * ideal,
            "e_io {io} vs asymptote {ideal}"
        );
    }
    // FADRC against its own target 1/s^mu: Delta = 1 - s^mu G_fo -> 0 at high frequency.
    let m = mismatch(
        Controller::Fadrc,
        0.6,
        &Params::paper(),
        &[1e9],
        Target::FractionalIntegrator,
    )
    .unwrap();
    assert!(m.mse[0] < 1e-6);
}

#[test]
fn audit_table_flags_exactly_the_printed_errors() {
    let rows = audit::run();
    let verdicts: Vec<(&str, bool)> = rows
        .iter()
        .map(|r| (r.equation.as_str(), r.agrees))
        .collect();
    assert_eq!(
        verdicts,
        vec![
            ("eq. 15", true),
            ("eq. 16", true),
            ("eq. 18", true),
            ("eq. 17", false),
            ("eq. 19", true),
            ("eq. 22-23", false),
            ("eq. 24-25", false)
        ]
    );
    for r in &rows {
        if r.agrees {
            assert!(r.max_rel_diff < audit::AGREE_TOL);
        } else {
            // Disagreements are large, not rounding, and come with a corrected form.
            assert!(r.max_rel_diff > 1e-2, "{}: {}", r.equation, r.max_rel_diff);
            assert!(r.corrected.is_some(), "{}", r.equation);
        }
    }
    // The printed forms are implemented as printed: spot values computed by hand.
    let (w, mu, a0, om): (f64, f64, f64, f64) = (100.0, 0.5, 10.0, 20.0);
    let (c, s) = (
        (std::f64::consts::PI / 4.0).cos(),
        (std::f64::consts::PI / 4.0).sin(),
    );
    let n2 = a0 * a0 * (1600.0 + w * w);
    let d2 =
        (a0 * 40.0 + 400.0 + w.powf(1.5) * c).powi(2) + w * w * (a0 + 80.0 - w.sqrt() * s).powi(2);
    assert!((audit::printed::eq24_e_ifo(w, mu, a0, om) - n2 / d2).abs() < 1e-15 * n2 / d2);
    let md = audit::to_markdown(&rows);
    assert_eq!(md.lines().count(), rows.len() + 2);
}

#[test]
fn rounded_values_snapshot() {
    let mut out = String::new();
    let freqs = [1.0, 10.0, 100.0, 1e3, 1e4, 1e5];
    let p = Params::with_omega_o(10.0, 1.0, 1.0, 150.0, 1600.0);
    for c in Controller::ALL {
        let r = response(c, Object::Compensated, 0.6, &p, &freqs).unwrap();
        let m = mismatch(c, 0.6, &p, &freqs, Target::Integrator).unwrap();
        for (k, w) in freqs.iter().enumerate() {
            out.push_str(&format!(
                "{c} w={w:e}: |G_o| {:.6} dB, phase {:.6} deg, e {:.7e}\n",
                r.magnitude_db[k], r.phase_deg[k], m.mse[k]
            ));
        }
    }
    insta::assert_snapshot!("compensated_objects_mu_0_6", out);
}

fn png_size(path: &std::path::Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{path:?} is a PNG");
    let be = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    (be(16), be(20))
}

#[test]
fn figures_are_written_with_data_behind_them() {
    let dir = std::env::temp_dir().join(format!("foadrc-figs-{}", std::process::id()));
    let files = foadrc::output::figures::frequency_figures(&dir).unwrap();
    assert_eq!(
        files.iter().map(|f| f.id.as_str()).collect::<Vec<_>>(),
        [
            "fig4",
            "fig5",
            "fig6",
            "fig7",
            "fig8",
            "fig9",
            "controller_gain"
        ]
    );
    for f in &files {
        let (w, h) = png_size(&dir.join(&f.png));
        assert_eq!(w, 1000);
        assert!(h == 650 || h == 900);
        let svg = std::fs::read_to_string(dir.join(&f.svg)).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains(&format!("width=\"{w}\"")));
        let csv = std::fs::read_to_string(dir.join(&f.csv)).unwrap();
        assert_eq!(
            csv.lines().count(),
            402,
            "{}: header + 401 frequencies",
            f.id
        );
    }
    // The data behind Fig. 4 is the library's mismatch.
    let csv = std::fs::read_to_string(dir.join("fig4.csv")).unwrap();
    let line: Vec<f64> = csv
        .lines()
        .nth(201)
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let p = Params::with_omega_o(10.0, 1.0, 1.0, 150.0, 1600.0);
    let e = mismatch(Controller::Ifadrc, 0.6, &p, &[line[0]], Target::Integrator)
        .unwrap()
        .mse[0];
    assert_eq!(line[2], e);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn fig4_claim_ifeso_matches_the_integrator_better() {
    // The paper's Fig. 4 claim, as stated in the README: e_ifo <= e_io over 1e-2..1e6 rad/s, and
    // by a factor > 50 at 100 rad/s.
    let omega = foadrc::paper::cases::figure_grid();
    let p = Params::with_omega_o(10.0, 1.0, 1.0, 150.0, 1600.0);
    let io = mismatch(Controller::Iadrc, 0.6, &p, &omega, Target::Integrator)
        .unwrap()
        .mse;
    let ifo = mismatch(Controller::Ifadrc, 0.6, &p, &omega, Target::Integrator)
        .unwrap()
        .mse;
    for k in 0..omega.len() {
        assert!(
            ifo[k] <= io[k] * (1.0 + 1e-12),
            "at {}: {} > {}",
            omega[k],
            ifo[k],
            io[k]
        );
    }
    let k100 = omega
        .iter()
        .position(|w| (*w - 100.0).abs() < 1e-9)
        .unwrap();
    assert!(io[k100] / ifo[k100] > 50.0);
}

#[test]
fn feedback_controller_matches_hand_derivation_and_its_high_frequency_gain() {
    // Eliminating u0 = -K z1 (v = 0) and eq. 6 by hand: every observer gives
    // z1 = beta1 y / (D + K + beta1) and z2 = beta2 (y - z1) / D with D = s (IESO, IFESO) or s^mu
    // (FESO); then b u = -K z1 - z2 (IADRC, FADRC) and b u = -z2 - beta1 (y - z1) + s^mu z1
    // (IFADRC, after q_hat = z1' - z1^(mu) with z1' = u0 + beta1 (y - z1)).
    for (mu, p) in param_sets() {
        for c in Controller::ALL {
            let tf = CompiledTf::new(&transfer_function(c, Object::Feedback).unwrap(), mu, &p);
            for &w in &grid() {
                let s = C::new(0.0, w);
                let r = principal_pow(s, mu);
                let d = if c == Controller::Fadrc { r } else { s };
                let z1 = p.beta1 / (d + p.k + p.beta1);
                let z2 = p.beta2 * (1.0 - z1) / d;
                let hand = match c {
                    Controller::Ifadrc => (-z2 - p.beta1 * (1.0 - z1) + r * z1) / p.b,
                    _ => (-p.k * z1 - z2) / p.b,
                };
                let got = tf.at(w);
                assert!(
                    (got - hand).norm() <= 1e-10 * hand.norm(),
                    "{c} mu {mu} w {w}: {got} vs {hand}"
                );
            }
            // High-frequency gain: the IFADRC passes -beta1/b of the measurement straight to u
            // (plus beta1 s^(mu-1) / b, which decays slowly: 6 % at 1e6 rad/s for mu = 0.8); the
            // IADRC rolls off as (K beta1 + beta2) / (b w), the FADRC as ... / (b w^mu).
            let w = 1e9;
            let g = tf.at(w);
            let n = (p.k * p.beta1 + p.beta2) / p.b;
            match c {
                Controller::Ifadrc => {
                    let s = C::new(0.0, w);
                    let lead = p.beta1 * (principal_pow(s, mu) / s - 1.0) / p.b;
                    assert!((g - lead).norm() < 1e-3 * lead.norm(), "{g} vs {lead}");
                }
                _ => {
                    // Leading term (K beta1 + beta2) / (b D), relative correction O((2K + beta1)/|D|).
                    let d = if c == Controller::Fadrc {
                        w.powf(mu)
                    } else {
                        w
                    };
                    let tol = 2.0 * (2.0 * p.k + p.beta1) / d + 1e-9;
                    assert!(
                        (g.norm() * d / n.abs() - 1.0).abs() < tol,
                        "{c} mu {mu}: {} vs 1 within {tol}",
                        g.norm() * d / n.abs()
                    );
                }
            }
        }
    }
}

/// On a user plant with delay, the closed loop `Y/V` and the compensated object from the block
/// equations (formal plant row) equal the loop closed by hand around the controller alone:
/// `u = C_v v + C_y y`, `y = G u`, so `Y/V = G C_v / (1 - G C_y)` with `G` evaluated from the
/// plant expression directly.
#[test]
fn user_plant_responses_equal_the_loop_closed_by_hand() {
    use foadrc::analysis::frequency::response_on;
    use foadrc::model::Plant;
    let plants = [
        "(2*s^0.5 + 1)/(s^1.5 + 3*s^0.5 + 4)",
        "1/(14994*s^1.31 + 6009.5*s^0.97 + 1.69)",
        "b0/(s^1.2 + 0.5*s^0.6 + a0)",
    ];
    let omega = grid();
    for text in plants {
        for tau in [0.0, 3e-3] {
            let plant = Plant::parse(text).unwrap().with_delay(tau).unwrap();
            for c in Controller::ALL {
                for (mu, p) in param_sets() {
                    let cl = response_on(c, Object::ClosedLoop, mu, &p, &plant, &omega).unwrap();
                    let fb = response(c, Object::Feedback, mu, &p, &omega).unwrap();
                    // C_v: U/V of the controller alone, by the same engine (no plant in it).
                    let cv_tf = foadrc::model::controller_alone(c)
                        .transfer(foadrc::Signal::V, foadrc::Signal::U)
                        .unwrap();
                    let cv = CompiledTf::new(&cv_tf, mu, &p);
                    for (i, &w) in omega.iter().enumerate() {
                        let s = C::new(0.0, w);
                        let g = plant.response(s, mu, p.a0, p.b0);
                        let cy = C::new(fb.re[i], fb.im[i]);
                        let hand = g * cv.at(w) / (1.0 - g * cy);
                        let got = C::new(cl.re[i], cl.im[i]);
                        assert!(
                            (got - hand).norm() <= 1e-9 * hand.norm().max(1e-12) + 1e-300,
                            "{c} on {text} (delay {tau}), mu {mu}, omega {w}: {got} vs {hand}"
                        );
                    }
                }
            }
        }
    }
}
