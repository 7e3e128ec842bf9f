//! The route in `s` against the roots in `w` (issue 37): the delay-free verdict (with margin
//! and poles) of `2/(5 s^alpha + 1)` under IFADRC (`mu = 0.9`, `K = 1`, `omega_o = 0.5`,
//! `b = 0.4`) at q = 10, 20, 50, 100, 1000, by the route in `s` and, where the degree allows,
//! by the sparse root finder and the companion matrix. The crossover of the automatic rule
//! (`s_route::AUTO_DEGREE`) is read from these rows. The derivation is done once, as sweeps do.
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use foadrc::analysis::stability::VerdictSolver;
use foadrc::math::roots::Method;
use foadrc::model::Plant;
use foadrc::{CharPoly, Controller, Order, Params};

const ROWS: [(&str, u32); 5] = [
    ("0.7", 10),
    ("0.75", 20),
    ("0.72", 50),
    ("0.73", 100),
    ("0.731", 1000),
];

fn bench(c: &mut Criterion) {
    let params = Params::with_omega_o(10.0, 1.0, 0.4, 1.0, 0.5);
    for (alpha, q) in ROWS {
        let plant = Plant::parse(&format!("2/(5*s^{alpha} + 1)")).unwrap();
        let order = Order::parse("0.9").unwrap();
        let cp = CharPoly::with_plant(Controller::Ifadrc, order, &plant, u32::MAX).unwrap();
        assert_eq!(cp.q, q);
        let mut methods = vec![("s", Method::ArgumentPrinciple)];
        if cp.nominal_degree() <= 300 {
            methods.push(("sparse", Method::Sparse));
            methods.push(("companion", Method::Companion));
        }
        for (name, method) in methods {
            // Forced: `shared` would take the route in s above the automatic degree.
            let mut solver = VerdictSolver::forced(cp.clone(), method);
            c.bench_function(&format!("route/{name}/q{q}"), |b| {
                b.iter(|| solver.verdict(black_box(&params)).unwrap())
            });
        }
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).warm_up_time(std::time::Duration::from_millis(300)).measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
