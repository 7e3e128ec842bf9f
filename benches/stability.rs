//! Verdict cost at the paper's parameters (degree 14) and for mu = 0.73 (q = 100, degree 273),
//! fast sparse path vs the faer companion reference; a user plant with three fractional terms
//! (degree 331) and the paper's loop with an input delay (argument principle, no roots).
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use foadrc::analysis::delay::{analyze_delayed, delay_verdict};
use foadrc::analysis::margins::{margins, MarginSolver};
use foadrc::analysis::stability::{self, VerdictSolver};
use foadrc::math::roots::Method;
use foadrc::model::{CharPoly, Plant};
use foadrc::{Controller, Order, Params};

fn bench(c: &mut Criterion) {
    let params = Params::paper();
    for (label, mu) in [("deg14", "0.8"), ("deg273", "0.73")] {
        let order = Order::parse(mu).unwrap();
        for (mname, method) in [("sparse", Method::Sparse), ("faer", Method::Companion)] {
            let mut solver =
                VerdictSolver::with_method(CharPoly::derive(Controller::Ifadrc, order), method);
            c.bench_function(&format!("verdict/ifadrc/{label}/{mname}"), |b| {
                b.iter(|| solver.verdict(black_box(&params)).unwrap())
            });
        }
        let cp = CharPoly::derive(Controller::Ifadrc, order);
        c.bench_function(&format!("full_report/ifadrc/{label}"), |b| {
            b.iter(|| stability::analyze_with(&cp, black_box(&params), Method::Companion).unwrap())
        });
    }
    user_plants(c);
    for controller in Controller::ALL {
        let order = Order::parse("0.8").unwrap();
        for (label, plant) in [
            ("paper", Plant::paper()),
            ("paper_0.1ms", Plant::paper().with_delay(1e-4).unwrap()),
        ] {
            let solver = MarginSolver::new(controller, order, &plant).unwrap();
            c.bench_function(&format!("margins/{controller}/{label}"), |b| {
                b.iter(|| solver.margins(black_box(&params), Some(8000.0)).unwrap())
            });
            c.bench_function(&format!("margins_cold/{controller}/{label}"), |b| {
                b.iter(|| {
                    margins(controller, order, black_box(&params), &plant, Some(8000.0)).unwrap()
                })
            });
        }
    }
}

fn user_plants(c: &mut Criterion) {
    let order = Order::parse("0.8").unwrap();
    let furnace = Plant::parse("1/(14994*s^1.31 + 6009.5*s^0.97 + 1.69)").unwrap();
    let params = Params::with_omega_o(10.0, 1.0, 1.0 / 14994.0, 1.0, 20.0);
    for (mname, method) in [("sparse", Method::Sparse), ("faer", Method::Companion)] {
        let cp = CharPoly::with_plant(Controller::Ifadrc, order, &furnace, 100).unwrap();
        assert_eq!(cp.nominal_degree(), 331);
        let mut solver = VerdictSolver::with_method(cp, method);
        c.bench_function(&format!("verdict/ifadrc/furnace_deg331/{mname}"), |b| {
            b.iter(|| solver.verdict(black_box(&params)).unwrap())
        });
    }
    // The paper's loop with 0.2 ms of input delay: the certified winding count alone, and the
    // full report (delay-free roots, crossing frequencies, critical delay).
    let paper = Params::paper();
    for controller in Controller::ALL {
        let plant = Plant::paper().with_delay(2e-4).unwrap();
        let cp = CharPoly::with_plant(controller, order, &plant, 100).unwrap();
        let (p0, p1) = cp.numeric_parts(&paper).unwrap();
        c.bench_function(&format!("delay_verdict/{controller}/paper_0.2ms"), |b| {
            b.iter(|| delay_verdict(&p0, &p1, cp.q, black_box(2e-4)).unwrap())
        });
        c.bench_function(&format!("delay_report/{controller}/paper_0.2ms"), |b| {
            b.iter(|| analyze_delayed(&cp, black_box(&paper)).unwrap())
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).warm_up_time(std::time::Duration::from_millis(300)).measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
