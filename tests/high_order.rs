//! Loops whose order is above one (`1 < mu < 2`) in the time domain: the plant's step response and
//! the continuous closed loop against an independent inversion (mpmath at 30 digits, from the
//! block equations: `tests/reference/make_high_order_reference.py`), the sampled loop converging
//! to the continuous one at first order, and the certified sampled verdict against simulations
//! either side of its limit.

use foadrc::analysis::sampled::{certified_limit, Implementation, LimitParameter, SampledLoop};
use foadrc::analysis::simulate::{continuous_step, plant_step, run_behaves, simulate, SimConfig};
use foadrc::analysis::stability::Verdict;
use foadrc::math::fractional::FracMethod;
use foadrc::{Controller, Params};
use serde_json::Value;

const CONTROLLERS: [Controller; 3] = [Controller::Iadrc, Controller::Fadrc, Controller::Ifadrc];

fn reference() -> Value {
    serde_json::from_str(include_str!("reference/high_order_reference.json")).unwrap()
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_str().unwrap().parse().unwrap())
        .collect()
}

/// The reference design (stable for every order and controller of the reference).
fn design(r: &Value) -> Params {
    let f = |k: &str| r[k].as_f64().unwrap();
    Params::with_omega_o(f("a0"), f("b0"), f("b"), f("k"), f("omega_o"))
}

fn config(c: Controller, mu: f64, p: Params, fs: f64, t_end: f64) -> SimConfig {
    let mut cfg = SimConfig::paper(c);
    cfg.mu = mu;
    cfg.params = p;
    cfg.fs = fs;
    cfg.t_end = t_end;
    cfg
}

#[test]
fn plant_and_continuous_loop_match_the_independent_inversion() {
    let r = reference();
    let p = design(&r);
    let times = numbers(&r["times"]);
    let plant_times = numbers(&r["plant_times"]);
    for case in r["cases"].as_array().unwrap() {
        let mu: f64 = case["mu"].as_str().unwrap().parse().unwrap();
        // The Mittag-Leffler step response t^mu E_(mu,mu+1)(-a0 t^mu): Garrappa's algorithm is
        // good to ~1e-14 relative; 1e-12 leaves room.
        for (t, want) in plant_times.iter().zip(numbers(&case["plant_step"])) {
            let got = plant_step(mu, p.a0, *t).unwrap();
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1e-3),
                "mu {mu}: S({t}) = {got} vs {want}"
            );
        }
        // The continuous loop, by foadrc's own inversion with the poles removed: 1e-9 of the
        // response's scale (the standard; the inversion is good to ~1e-12).
        for c in CONTROLLERS {
            let want = numbers(&case["y"][c.name()]);
            let scale = want.iter().fold(0.0f64, |m, y| m.max(y.abs()));
            let got = continuous_step(c, mu, &p, 1.0, &times).unwrap();
            for ((t, a), b) in times.iter().zip(&got).zip(&want) {
                assert!(
                    (a - b).abs() <= 1e-9 * scale,
                    "mu {mu} {c}: y({t}) = {a} vs {b}"
                );
            }
        }
    }
}

#[test]
fn sampled_loops_converge_to_the_continuous_loop_at_first_order() {
    let r = reference();
    let p = design(&r);
    let t_end = 3.0;
    let rates = [500.0, 1000.0, 2000.0];
    for case in r["cases"].as_array().unwrap() {
        let mu: f64 = case["mu"].as_str().unwrap().parse().unwrap();
        for c in CONTROLLERS {
            let mut gaps = Vec::new();
            for fs in rates {
                let run = simulate(&config(c, mu, p, fs, t_end)).unwrap();
                let stride = (fs / 100.0) as usize; // compare at 100 Hz
                let idx: Vec<usize> = (1..run.t.len()).step_by(stride).collect();
                let ts: Vec<f64> = idx.iter().map(|&i| run.t[i]).collect();
                let yc = continuous_step(c, mu, &p, 1.0, &ts).unwrap();
                let gap = idx
                    .iter()
                    .zip(&yc)
                    .map(|(&i, y)| (run.y[i] - y).abs())
                    .fold(0.0, f64::max);
                gaps.push(gap);
            }
            let orders: Vec<f64> = gaps.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
            assert!(gaps[2] < 5e-3, "mu {mu} {c}: gap {gaps:?}");
            for o in &orders {
                assert!(
                    (0.8..1.3).contains(o),
                    "mu {mu} {c}: observed order {o} from gaps {gaps:?}"
                );
            }
        }
    }
}

#[test]
fn the_other_methods_follow_grunwald_letnikov_above_one() {
    // Oustaloup and CFE of the fractional part times s (or 1/s): the same loop to within the
    // approximations' band error. Band [1e-2, 1e3] rad/s below Nyquist (3142 rad/s at 1 kHz).
    // The CFE of the Tustin operator is a Padé approximant at high frequency: FADRC's
    // fractional integral s^-0.31 at this slow loop's frequencies (~1 rad/s, omega T ~ 1e-3)
    // is outside where it is accurate (y(3 s) 0.18 against GL's 0.46), so FADRC is compared
    // with Oustaloup only.
    let r = reference();
    let p = design(&r);
    for mu in [1.31, 1.8] {
        for c in CONTROLLERS {
            let gl = simulate(&config(c, mu, p, 1000.0, 3.0)).unwrap();
            for method in [
                FracMethod::Oustaloup {
                    order: 5,
                    lo: 1e-2,
                    hi: 1e3,
                },
                FracMethod::Cfe { order: 5 },
            ] {
                if c == Controller::Fadrc && matches!(method, FracMethod::Cfe { .. }) {
                    continue;
                }
                let mut cfg = config(c, mu, p, 1000.0, 3.0);
                cfg.method = method;
                let run = simulate(&cfg).unwrap();
                // Oustaloup's band error ~1 %; the CFE's at this loop's low frequencies ~5 %.
                let tol = match method {
                    FracMethod::Cfe { .. } => 0.06,
                    _ => 0.02,
                };
                let gap = run
                    .y
                    .iter()
                    .zip(&gl.y)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                assert!(gap < tol, "mu {mu} {c} {method:?}: max |y - y_GL| = {gap}");
            }
        }
    }
}

#[test]
fn the_sampled_verdict_agrees_with_simulations_either_side_of_its_limit() {
    // The limit along omega_o of the sampled loop at 2 kHz, found by the certified verdict;
    // designs 1 % and 5 % either side are simulated for 2 s (4000 samples), and those whose
    // error envelope still grows by less than the rule's 2x run again for 30 s (a pole 1 %
    // past the limit grows slowly): no disagreement.
    let r = reference();
    let p = design(&r);
    let mut disagreements = Vec::new();
    let (mut designs, mut reruns) = (0, 0);
    for mu in [1.2, 1.31, 1.5, 1.8] {
        for c in CONTROLLERS {
            let cfg = config(c, mu, p, 2000.0, 2.0);
            let lim = certified_limit(
                &cfg,
                Implementation::Simulated,
                LimitParameter::OmegaO,
                (1.0, 1e7),
                30,
                1e-9,
            )
            .unwrap();
            let star = lim
                .last_stable
                .unwrap_or_else(|| panic!("mu {mu} {c}: no stable omega_o"));
            assert!(lim.first_unstable.is_some(), "mu {mu} {c}: no limit");
            for d in [-0.05, -0.01, 0.01, 0.05] {
                let omega_o = star * (1.0 + d);
                let mut at = cfg.clone();
                at.params = Params::with_omega_o(p.a0, p.b0, p.b, p.k, omega_o);
                let verdict = SampledLoop::new(&at, Implementation::Simulated)
                    .unwrap()
                    .verdict();
                assert!(verdict.certified, "mu {mu} {c}: {:?}", verdict.notes);
                // The run's own rule, on a horizon long enough for the slow loop to grow: the
                // error envelope against the continuous response, not against the step.
                let behaves = |t_end: f64| {
                    let mut long = at.clone();
                    long.t_end = t_end;
                    let run = simulate(&long).unwrap();
                    let late = envelope(&run.y, 9, 10);
                    let growing = late > envelope(&run.y, 5, 6) && late > 1e-6;
                    (run_behaves(&run.y, 1.0, run.metrics.peak_abs), growing)
                };
                let behaves = match behaves(2.0) {
                    (true, true) => {
                        reruns += 1;
                        behaves(30.0).0
                    }
                    (b, _) => b,
                };
                designs += 1;
                if (verdict.verdict == Verdict::Stable) != behaves {
                    disagreements.push(format!(
                        "mu {mu} {c} omega_o {omega_o:.4} ({d:+}): verdict {}, behaves {behaves}",
                        verdict.verdict
                    ));
                }
            }
        }
    }
    assert_eq!(designs, 48);
    assert!(disagreements.is_empty(), "{disagreements:#?}");
    println!("{designs} designs, {reruns} needed 30 s");
}

/// `max |y - 1|` over the tenths `a..b` of a run.
fn envelope(y: &[f64], a: usize, b: usize) -> f64 {
    let n = y.len();
    y[n * a / 10..n * b / 10]
        .iter()
        .fold(0.0f64, |m, x| m.max((x - 1.0).abs()))
}
