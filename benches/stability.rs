//! Verdict cost at the paper's parameters (degree 14) and for mu = 0.73 (q = 100, degree 273),
//! fast sparse path vs the faer companion reference.
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use foadrc::analysis::stability::{self, VerdictSolver};
use foadrc::math::roots::Method;
use foadrc::model::CharPoly;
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
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).warm_up_time(std::time::Duration::from_millis(300)).measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
