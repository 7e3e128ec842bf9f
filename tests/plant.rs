//! User plants and delays: verdicts, critical delays, consistency with the delay-free analysis.

use foadrc::analysis::delay::{analyze_delayed, delay_verdict};
use foadrc::analysis::stability::{analyze_with, Verdict};
use foadrc::math::roots::Method;
use foadrc::model::Plant;
use foadrc::{CharPoly, Controller, Order, Params};

fn order() -> Order {
    Order::parse("0.8").unwrap()
}

#[test]
fn paper_loops_have_a_critical_delay_that_splits_the_verdicts() {
    for c in Controller::ALL {
        let plant = Plant::paper().with_delay(1e-6).unwrap();
        let cp = CharPoly::with_plant(c, order(), &plant, 100).unwrap();
        let t = std::time::Instant::now();
        let rep = analyze_delayed(&cp, &Params::paper()).unwrap();
        eprintln!("{c}: {:?} crossings {:?} steps {} in {:?}", rep.critical_delay, rep.crossings, rep.steps, t.elapsed());
        let tc = rep.critical_delay.expect("a critical delay");
        for (f, want) in [(0.99, Verdict::Stable), (1.01, Verdict::Unstable)] {
            let plant = Plant::paper().with_delay(f * tc).unwrap();
            let cp = CharPoly::with_plant(c, order(), &plant, 100).unwrap();
            let (p0, p1) = cp.numeric_parts(&Params::paper()).unwrap();
            let t = std::time::Instant::now();
            let v = delay_verdict(&p0, &p1, cp.q, f * tc).unwrap();
            eprintln!("  {f}: {:?} {:?} steps {} {:?}", v.verdict, v.unstable_count, v.steps, t.elapsed());
            assert_eq!(v.verdict, want, "{c} at {f} x {tc}");
        }
    }
}

#[test]
fn winding_at_zero_delay_equals_the_eigenvalue_count() {
    for c in Controller::ALL {
        let cp = CharPoly::with_plant(c, order(), &Plant::paper().with_delay(1e-300).unwrap(), 100).unwrap();
        let p = Params::paper();
        let (p0, p1) = cp.numeric_parts(&p).unwrap();
        let v = delay_verdict(&p0, &p1, cp.q, 0.0).unwrap();
        let r = analyze_with(&cp, &p, Method::Companion).unwrap();
        assert_eq!(v.unstable_count, Some(r.unstable_count_eig), "{c}");
    }
}
