//! Time domain: the plant against exact step responses, the sampled loops against the continuous
//! closed loop (with the convergence order), and simulated behaviour against stability verdicts.

use foadrc::analysis::simulate::{
    continuous_step, metrics, plant_step, simulate, Disturbance, SimConfig,
};
use foadrc::analysis::stability::Verdict;
use foadrc::math::fractional::FracMethod;
use foadrc::math::laplace::invert_with_poles;
use foadrc::{Controller, Params};
use num_complex::Complex64 as C;

#[test]
fn plant_step_response_matches_closed_forms_and_laplace_inversion() {
    for a in [10.0f64, 2.5, -3.0] {
        for t in [1e-4f64, 1e-2, 0.3, 1.0] {
            // mu = 1: (1 - e^{-a t}) / a.
            let exact1 = (1.0 - (-a * t).exp()) / a;
            assert!(
                (plant_step(1.0, a, t).unwrap() - exact1).abs()
                    <= 1e-13 * exact1.abs().max(1e-300) + 1e-15
            );
            // mu = 1/2: (1 - e^{a^2 t} erfc(a sqrt t)) / a.
            let exact_half = (1.0 - (a * a * t).exp() * libm::erfc(a * t.sqrt())) / a;
            let got = plant_step(0.5, a, t).unwrap();
            assert!(
                (got - exact_half).abs() <= 1e-11 * exact_half.abs(),
                "a {a} t {t}: {got} vs {exact_half}"
            );
        }
    }
    // Other orders: against the Laplace inversion of 1/(s (s^mu + a)) (an independent method).
    for mu in [0.3, 0.8, 0.95] {
        let ts = [1e-3, 0.05, 0.5, 2.0];
        let inv = invert_with_poles(|s: C| (s * (s.powf(mu) + 10.0)).inv(), &[], &ts).unwrap();
        for (t, v) in ts.iter().zip(inv) {
            let ml = plant_step(mu, 10.0, *t).unwrap();
            assert!(
                (ml - v).abs() <= 1e-10 * v.abs(),
                "mu {mu} t {t}: {ml} vs {v}"
            );
        }
    }
}

#[test]
fn open_loop_plant_simulation_is_exact_for_held_inputs() {
    // K = 0 and huge b make u ~ 0 from the controller; instead drive the plant by the disturbance
    // w (which enters like b0 u) with a held sine and compare with the direct convolution of the
    // independently evaluated step response.
    let mut cfg = SimConfig::paper(Controller::Iadrc);
    cfg.params.k = 0.0;
    cfg.params.beta1 = 0.0;
    cfg.params.beta2 = 0.0;
    cfg.t_end = 0.05;
    let omega = 300.0;
    cfg.disturbance = Disturbance::Sine {
        amplitude: 1.0,
        omega,
    };
    let r = simulate(&cfg).unwrap();
    assert!(
        r.u.iter().all(|u| *u == 0.0),
        "no control action with K = 0 and beta = 0"
    );
    let dt = 1.0 / cfg.fs;
    let s: Vec<f64> = (0..r.t.len())
        .map(|m| plant_step(0.8, 10.0, m as f64 * dt).unwrap())
        .collect();
    for n in [1, 10, 100, 400] {
        let direct: f64 = (0..n)
            .map(|k| (omega * k as f64 * dt).sin() * (s[n - k] - s[n - k - 1]))
            .sum();
        assert!(
            (r.y[n] - direct).abs() <= 1e-12,
            "n {n}: {} vs {direct}",
            r.y[n]
        );
    }
    // An unstable plant (a0 = -3): its growing mode is a recursion, the rest a convolution; the
    // step response still comes out as the Mittag-Leffler value.
    let mut unstable = cfg.clone();
    unstable.params.a0 = -3.0;
    unstable.t_end = 0.5;
    unstable.disturbance = Disturbance::Step {
        t0: 0.0,
        amplitude: 1.0,
    };
    let r = simulate(&unstable).unwrap();
    assert!(r.notes.iter().any(|n| n.contains("unstable plant")));
    for n in [1, 50, 1000, 4000] {
        let exact = plant_step(0.8, -3.0, n as f64 * dt).unwrap();
        assert!(
            (r.y[n] - exact).abs() <= 1e-10 * exact.abs(),
            "n {n}: {} vs {exact}",
            r.y[n]
        );
    }
    // A unit step input gives the step response exactly.
    cfg.disturbance = Disturbance::Step {
        t0: 0.0,
        amplitude: 1.0,
    };
    let r = simulate(&cfg).unwrap();
    for n in [1, 7, 200, 400] {
        assert!((r.y[n] - s[n]).abs() <= 1e-13);
    }
}

#[test]
fn sampled_loops_converge_to_the_continuous_closed_loop() {
    // Explicit Euler and Grünwald–Letnikov are first order: halving T should halve the gap. The
    // table is the one `foadrc figures --only time` prints.
    let rows = foadrc::paper::verification::convergence_table().unwrap();
    assert_eq!(rows.len(), 3);
    for r in rows {
        assert!(
            r.gap[0] < 0.05,
            "{}: gap at 8 kHz {}",
            r.controller,
            r.gap[0]
        );
        for o in &r.order {
            assert!(
                (0.7..1.5).contains(o),
                "{}: observed order {o} from gaps {:?}",
                r.controller,
                r.gap
            );
        }
    }
}

#[test]
fn continuous_reference_is_consistent() {
    // Unit DC gain (integral action of the ESO) and zero at t = 0.
    for c in Controller::ALL {
        let y = continuous_step(c, 0.8, &Params::paper(), 1.0, &[0.0, 1.0, 5.0]).unwrap();
        assert_eq!(y[0], 0.0);
        assert!((y[2] - 1.0).abs() < 2e-3, "{c}: y(5) = {}", y[2]);
    }
}

#[test]
fn simulated_behaviour_agrees_with_the_verdict() {
    // Stable loops decay, unstable ones grow (at 32 kHz, over 4 s); the 8 kHz IADRC with
    // omega_o = 6000 (omega_o T = 0.75) and IFADRC with omega_o = 1600 (omega_o T = 0.2) diverge
    // although the continuous loops are stable: flagged as sampling findings, not errors.
    let rows = foadrc::paper::verification::behaviour_table().unwrap();
    for r in &rows {
        assert!(r.agrees, "{r:?}");
    }
    assert!(
        rows.iter().any(|r| r.verdict == Verdict::Stable)
            && rows.iter().any(|r| r.verdict == Verdict::Unstable)
    );
    let findings: Vec<&str> = rows
        .iter()
        .filter(|r| r.sampling_finding)
        .map(|r| r.case.as_str())
        .collect();
    assert_eq!(findings.len(), 2, "{findings:?}");
    assert!(findings[0].contains("omega_o = 6000"));
    assert!(findings[1].contains("omega_o = 1600"));
    // The margin of the near-boundary rows is small and of the right sign.
    let near = rows
        .iter()
        .find(|r| r.case.contains("near boundary"))
        .unwrap();
    assert!(near.margin.unwrap() < 0.0 && near.margin.unwrap() > -0.02);
}

#[test]
fn metrics_of_known_signals() {
    let t: Vec<f64> = (0..1001).map(|k| k as f64 * 1e-3).collect();
    let y: Vec<f64> = t.iter().map(|&t| 1.0 - (-t / 0.1).exp()).collect();
    let m = metrics(&t, &y, 1.0);
    // 10-90 % rise of a first-order lag: tau ln 9 = 0.2197; 2 % settling: tau ln 50 = 0.391.
    assert!((m.rise_time.unwrap() - 0.2197).abs() < 2e-3);
    assert!((m.settling_time.unwrap() - 0.392).abs() < 2e-3);
    assert_eq!(m.overshoot_percent, 0.0);
    assert!((m.iae - 0.1).abs() < 2e-3); // integral of e^{-t/tau} = tau
}

#[test]
fn methods_and_findings() {
    // Oustaloup (N = 5, band 1e-2..1e5) reproduces the GL loop closely for the IFADRC; the paper's
    // "discrete order 5" CFE makes the sampled IFADRC loop diverge at 8 kHz although the
    // continuous loop is stable: a finding about the discretisation, reported, not an error.
    let gl = simulate(&SimConfig::paper(Controller::Ifadrc)).unwrap();
    let mut cfg = SimConfig::paper(Controller::Ifadrc);
    cfg.method = FracMethod::Oustaloup {
        order: 5,
        lo: 1e-2,
        hi: 1e5,
    };
    let ou = simulate(&cfg).unwrap();
    let gap =
        gl.y.iter()
            .zip(&ou.y)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
    // Oustaloup's ripple (order 5 over 7 decades) is ~1-3 % of |s^mu|: the loops differ by ~1 %.
    assert!(gap < 2e-2, "GL vs Oustaloup: {gap}");
    cfg.method = FracMethod::Cfe { order: 5 };
    let cfe = simulate(&cfg).unwrap();
    assert!(
        cfe.metrics.peak_abs > 1e3,
        "CFE-5 IFADRC at 8 kHz was expected to diverge: {:?}",
        cfe.metrics
    );
}

#[test]
fn bad_simulation_input_is_an_error() {
    let base = SimConfig::paper(Controller::Ifadrc);
    type Change = Box<dyn Fn(&mut SimConfig)>;
    let cases: Vec<(Change, &str)> = vec![
        (Box::new(|c| c.fs = 0.0), "fs"),
        (Box::new(|c| c.fs = f64::NAN), "fs"),
        (Box::new(|c| c.t_end = -1.0), "t_end"),
        (Box::new(|c| c.t_end = 1e6), "samples"),
        (Box::new(|c| c.mu = 2.0), "mu"),
        (
            Box::new(|c| c.method = FracMethod::Cfe { order: 40 }),
            "order",
        ),
        (Box::new(|c| c.params.b = 0.0), "b"),
    ];
    for (f, needle) in cases {
        let mut c = base.clone();
        f(&mut c);
        let e = simulate(&c).unwrap_err().to_string();
        assert!(e.contains(needle), "{needle}: {e}");
    }
    assert!(Disturbance::parse("step:0.01:0.5").is_ok());
    assert!(Disturbance::parse("sine:1:300").is_ok());
    for bad in ["ramp", "step:1", "sine:a:b", "file:/nonexistent/w.csv"] {
        assert!(Disturbance::parse(bad).is_err(), "{bad}");
    }
}

#[test]
fn paper_step_responses_snapshot() {
    // Fig. 11 at 8 kHz (GL): rounded samples and metrics, stable across machines.
    let mut out = String::new();
    for c in Controller::ALL {
        let r = simulate(&SimConfig::paper(c)).unwrap();
        let m = &r.metrics;
        out.push_str(&format!(
            "{c}: rise {:.6} s, settling {:.6} s, overshoot {:.4} %, ss error {:.4e}, IAE {:.6e}\n",
            m.rise_time.unwrap(),
            m.settling_time.unwrap(),
            m.overshoot_percent,
            m.steady_state_error,
            m.iae
        ));
        for k in [8, 40, 80, 160, 400, 800] {
            out.push_str(&format!("  y({:.4}) = {:.8}\n", r.t[k], r.y[k]));
        }
    }
    insta::assert_snapshot!("fig11_gl_8khz", out);
}

#[test]
fn sampled_omega_o_limit_brackets_a_sampling_failure() {
    use foadrc::analysis::simulate::{sampled_behaves, sampled_omega_o_limit};
    // IFADRC on the paper's plant at 8 kHz: the continuous loop is stable for every omega_o here,
    // the sampled one stops working near omega_o T ~ 0.1 (report section 7.6).
    let mut cfg = SimConfig::paper(Controller::Ifadrc);
    cfg.t_end = 0.5;
    let limit = sampled_omega_o_limit(&cfg, (100.0, 10_000.0), 11, 8).unwrap();
    let (good, bad) = (limit.last_good.unwrap(), limit.first_bad.unwrap());
    // The bracket after 8 bisections of one log step (a factor 10^(2/10)): 1.585^(1/256).
    assert!(bad > good && bad / good < 1.0019, "{good} .. {bad}");
    assert!(
        (0.05..0.2).contains(&(bad / cfg.fs)),
        "omega_o T = {}",
        bad / 8000.0
    );
    assert_eq!(limit.continuous_verdict_at_bad, Some(Verdict::Stable));
    // Independent re-checks of both ends, and the failure is the sampling's: at 32 kHz the same
    // loop behaves.
    let at = |omega_o: f64, fs: f64| {
        let mut c = cfg.clone();
        c.fs = fs;
        c.params = Params::with_omega_o(10.0, 1.0, 1.0, 150.0, omega_o);
        sampled_behaves(&c).unwrap()
    };
    assert!(at(good, 8000.0));
    assert!(!at(bad, 8000.0));
    assert!(at(bad, 32000.0));
    // The scan stopped at its first failure and every earlier point behaved.
    let (last, rest) = limit.scan.split_last().unwrap();
    assert!(!last.1 && rest.iter().all(|p| p.1));
    // A range without failure: the paper's omega_o and below.
    let none = sampled_omega_o_limit(&cfg, (100.0, 400.0), 3, 4).unwrap();
    assert_eq!(none.first_bad, None);
    assert_eq!(none.continuous_verdict_at_bad, None);
    // Bad input.
    let e = sampled_omega_o_limit(&cfg, (0.0, 10.0), 5, 2).unwrap_err();
    assert!(e.to_string().contains("omega_o range"), "{e}");
    let e = sampled_omega_o_limit(&cfg, (1.0, 10.0), 1, 2).unwrap_err();
    assert!(e.to_string().contains("points"), "{e}");
}
