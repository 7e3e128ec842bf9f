//! Delayed loops whose exponents need q = 10 ... 1000 (issues 37 and 41): the plant
//! `2/(5 s^alpha + 1)` with 0.4 s of input delay under IFADRC (`K = 1`, `omega_o = 0.5`,
//! `b = 0.4`). The delayed verdict (argument principle, certified steps) and every margin; the
//! symbolic derivation is done once outside the timed loop, as sweeps and `tune` do.
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use foadrc::analysis::margins::MarginSolver;
use foadrc::analysis::stability::VerdictSolver;
use foadrc::math::roots::Method;
use foadrc::model::Plant;
use foadrc::{CharPoly, Controller, Order, Params};

const ROWS: [(&str, &str, u32); 6] = [
    ("0.9", "0.7", 10),
    ("0.9", "0.72", 50),
    ("0.9", "0.73", 100),
    ("0.73", "0.73", 100),
    ("0.9", "0.735", 200),
    ("0.9", "0.731", 1000),
];

fn bench(c: &mut Criterion) {
    let params = Params::with_omega_o(10.0, 1.0, 0.4, 1.0, 0.5);
    for (mu, alpha, q) in ROWS {
        let plant = Plant::parse(&format!("2/(5*s^{alpha} + 1)"))
            .unwrap()
            .with_delay(0.4)
            .unwrap();
        let order = Order::parse(mu).unwrap();
        let cp = CharPoly::with_plant_split(Controller::Ifadrc, order, &plant, u32::MAX).unwrap();
        assert_eq!(cp.q, q);
        let mut verdict = VerdictSolver::with_method(cp, Method::Sparse);
        let tag = format!("q{q}_mu{mu}");
        c.bench_function(&format!("delayed/verdict/{tag}"), |b| {
            b.iter(|| verdict.verdict(black_box(&params)).unwrap())
        });
        let margins = MarginSolver::new(Controller::Ifadrc, order, &plant).unwrap();
        c.bench_function(&format!("delayed/margins/{tag}"), |b| {
            b.iter(|| margins.margins(black_box(&params), None).unwrap())
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).warm_up_time(std::time::Duration::from_millis(300)).measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
