//! The actuator in the sampled loop: limits far away change nothing (bit for bit), active
//! limits are obeyed sample by sample, and feeding the observer the applied `u` (ADRC's
//! anti-windup) removes the windup that the computed `u` causes (overshoot, recovery time).

use foadrc::analysis::simulate::{simulate, SimConfig, SimResult};
use foadrc::math::fractional::FracMethod;
use foadrc::model::{Actuator, ObserverInput};
use foadrc::Controller;

const CONTROLLERS: [Controller; 3] = [Controller::Iadrc, Controller::Fadrc, Controller::Ifadrc];

fn run(c: Controller, actuator: Actuator, input: ObserverInput, t_end: f64) -> SimResult {
    let mut cfg = SimConfig::paper(c);
    cfg.t_end = t_end;
    cfg.actuator = actuator;
    cfg.observer_input = input;
    simulate(&cfg).unwrap()
}

/// The first sample where two series differ in their bits (`None`: identical).
fn first_difference(a: &[f64], b: &[f64]) -> Option<usize> {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .position(|(x, y)| x.to_bits() != y.to_bits())
}

#[test]
fn limits_far_above_the_peak_leave_the_run_bit_identical() {
    for c in CONTROLLERS {
        for method in [
            FracMethod::Gl,
            FracMethod::Oustaloup {
                order: 5,
                lo: 1e-2,
                hi: 1e5,
            },
            FracMethod::Cfe { order: 5 },
        ] {
            let mut cfg = SimConfig::paper(c);
            cfg.method = method;
            let free = simulate(&cfg).unwrap();
            // A million times the run's own peak |u| and largest slew (the CFE-5 IFADRC run
            // diverges: its peak is ~1e16, and its limits are as far above it).
            let peak = free.u.iter().fold(0.0f64, |m, u| m.max(u.abs()));
            let slew = free
                .u
                .windows(2)
                .fold(0.0f64, |m, w| m.max((w[1] - w[0]).abs()))
                * 8000.0;
            let far = Actuator::new(Some(1e6 * peak), None, Some(1e6 * slew)).unwrap();
            cfg.actuator = far;
            let limited = simulate(&cfg).unwrap();
            let what = format!("{c} {method:?}");
            for (name, a, b) in [
                ("y", &free.y, &limited.y),
                ("u", &free.u, &limited.u),
                ("z1", &free.z1, &limited.z1),
                ("z2", &free.z2, &limited.z2),
                ("f_true", &free.f_true, &limited.f_true),
            ] {
                assert_eq!(first_difference(a, b), None, "{what}: {name}");
            }
            assert_eq!(free.metrics, limited.metrics, "{what}");
            assert_eq!(limited.u_computed.as_deref(), Some(&free.u[..]));
            let activity = limited.limits.unwrap();
            assert_eq!((activity.first_time, activity.fraction), (None, 0.0));
            assert_eq!(free.notes, limited.notes, "{what}: no limit note");
        }
    }
}

#[test]
fn active_limits_are_obeyed_sample_by_sample() {
    let a = Actuator::new(Some(30.0), Some(-2.0), Some(2e4)).unwrap();
    for c in CONTROLLERS {
        let r = run(c, a, ObserverInput::Applied, 0.2);
        let mut prev = 0.0;
        for (k, &u) in r.u.iter().enumerate() {
            assert!((-2.0..=30.0).contains(&u), "{c} step {k}: u = {u}");
            // The bound is rate_max dt = 2.5 computed once; |u - prev| <= it up to one rounding.
            assert!(
                (u - prev).abs() <= 2.5 * (1.0 + 1e-15),
                "{c} step {k}: du = {}",
                u - prev
            );
            prev = u;
        }
        let activity = r.limits.clone().unwrap();
        // IADRC and FADRC kick with K v / b = 150 at t = 0, IFADRC one sample later.
        assert!(activity.first_time.unwrap() <= 1.25e-4, "{c}: {activity:?}");
        assert!(activity.rate_fraction > 0.0 && activity.magnitude_fraction >= 0.0);
        assert!(
            r.notes.iter().any(|n| n.contains("actuator limit active")),
            "{c}: {:?}",
            r.notes
        );
        // The limited loop still settles to the reference (y = 1 needs u = a0/b0 = 10).
        assert!(r.metrics.steady_state_error < 1e-2, "{c}: {:?}", r.metrics);
        assert!(r.u.contains(&30.0), "{c}: the upper limit is reached");
    }
}

/// `(overshoot %, settling time s)` of a run.
fn shape(r: &SimResult) -> (f64, f64) {
    (
        r.metrics.overshoot_percent,
        r.metrics.settling_time.unwrap_or(f64::INFINITY),
    )
}

#[test]
fn the_applied_u_removes_the_windup_of_a_magnitude_limit() {
    // u <= 15 (the step's first kick is 150; y = 1 needs 10): every controller winds up when
    // its observer is fed the computed u (overshoot ~25 %, settling ~0.18 s) and does not when
    // fed the applied one (overshoot < 1 %, settling ~0.07 s).
    let a = Actuator::new(Some(15.0), None, None).unwrap();
    for c in CONTROLLERS {
        let applied = shape(&run(c, a, ObserverInput::Applied, 0.3));
        let computed = shape(&run(c, a, ObserverInput::Computed, 0.3));
        assert!(applied.0 < 1.0, "{c}: anti-windup overshoot {applied:?}");
        assert!(computed.0 > 20.0, "{c}: windup overshoot {computed:?}");
        assert!(
            computed.1 > 2.0 * applied.1,
            "{c}: recovery {computed:?} vs {applied:?}"
        );
    }
}

#[test]
fn the_applied_u_removes_the_windup_of_a_slew_limit() {
    // |du/dt| <= 5 % of the free run's largest slew: IADRC and FADRC wind up with the computed
    // u (overshoot 50 % and 600 %, FADRC never settles); IFADRC's fast compensation keeps the
    // computed u close to the applied one, so both readings coincide there (checked too).
    for (c, rate) in [
        (Controller::Iadrc, 4281.0),
        (Controller::Fadrc, 6788.0),
        (Controller::Ifadrc, 15943.0),
    ] {
        let a = Actuator::new(None, None, Some(rate)).unwrap();
        let applied = shape(&run(c, a, ObserverInput::Applied, 0.2));
        let computed = shape(&run(c, a, ObserverInput::Computed, 0.2));
        assert!(applied.0 < 1.0, "{c}: anti-windup overshoot {applied:?}");
        assert!(applied.1 < 0.06, "{c}: anti-windup settling {applied:?}");
        if c == Controller::Ifadrc {
            assert!(computed.0 < 1.0 && computed.1 < 0.06, "{c}: {computed:?}");
        } else {
            assert!(computed.0 > 40.0, "{c}: windup {computed:?}");
            assert!(
                computed.1 > 3.0 * applied.1,
                "{c}: {computed:?} vs {applied:?}"
            );
        }
    }
}

#[test]
fn bad_actuator_input_is_an_error_naming_the_flag() {
    let mut cfg = SimConfig::paper(Controller::Ifadrc);
    cfg.actuator = Actuator {
        u_min: 5.0,
        u_max: 1.0,
        rate_max: f64::INFINITY,
    };
    let e = simulate(&cfg).unwrap_err().to_string();
    assert!(e.contains("u_min"), "{e}");
    cfg.actuator = Actuator {
        u_min: -1.0,
        u_max: 1.0,
        rate_max: f64::NAN,
    };
    let e = simulate(&cfg).unwrap_err().to_string();
    assert!(e.contains("rate_max"), "{e}");
}

#[test]
fn the_furnace_with_a_limit_stays_bounded_at_its_own_rate() {
    // IFADRC for mu = 1.31 at 20 Hz: an explicit step of the observer's -D^mu z1 term is unstable
    // there (T^(1-mu) = 2.5 > 2) once a limit engages; the implicit step while limited keeps it
    // bounded. With a limit that cuts only the first kicks the run settles as the free one does;
    // with a heater-like limit it sits at the limit, bounded.
    let mut cfg = SimConfig::paper(Controller::Ifadrc);
    cfg.plant = foadrc::model::Plant::parse("1/(14994*s^1.31 + 6009.5*s^0.97 + 1.69)").unwrap();
    cfg.mu = 1.31;
    cfg.params = foadrc::Params::with_omega_o(10.0, 1.0, 6.67e-5, 0.6, 0.6);
    cfg.fs = 20.0;
    cfg.t_end = 300.0;
    let free = simulate(&cfg).unwrap();
    cfg.actuator = Actuator::new(Some(1e4), None, None).unwrap();
    let cut = simulate(&cfg).unwrap();
    assert!(cut.diverged_at.is_none(), "{:?}", cut.notes);
    assert!(cut.limits.as_ref().unwrap().first_time.is_some());
    let (a, b) = (
        free.metrics.settling_time.unwrap(),
        cut.metrics.settling_time.unwrap(),
    );
    assert!((a - b).abs() < 2.0, "free {a} s, limited {b} s");
    cfg.actuator = Actuator::new(Some(20.0), None, None).unwrap();
    let heater = simulate(&cfg).unwrap();
    assert!(heater.diverged_at.is_none(), "{:?}", heater.notes);
    assert!(heater.u.iter().all(|u| u.abs() <= 20.0));
    assert!(heater.z1.iter().all(|z| z.is_finite() && z.abs() < 10.0));
}
