//! A frequency sweep over 10^5 points: Bode of the compensated object and the MSE.
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use foadrc::analysis::frequency::{mismatch, response, Grid, Object, Target};
use foadrc::{Controller, Params};

fn bench(c: &mut Criterion) {
    let omega = Grid::Log {
        lo: 1e-2,
        hi: 1e6,
        n: 100_000,
    }
    .points();
    let p = Params::with_omega_o(10.0, 1.0, 1.0, 150.0, 1600.0);
    c.bench_function("bode/ifadrc/compensated/1e5", |b| {
        b.iter(|| {
            response(
                Controller::Ifadrc,
                Object::Compensated,
                0.6,
                black_box(&p),
                &omega,
            )
            .unwrap()
        })
    });
    c.bench_function("mse/iadrc/1e5", |b| {
        b.iter(|| {
            mismatch(
                Controller::Iadrc,
                0.6,
                black_box(&p),
                &omega,
                Target::Integrator,
            )
            .unwrap()
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).warm_up_time(std::time::Duration::from_millis(300)).measurement_time(std::time::Duration::from_secs(2));
    targets = bench
}
criterion_main!(benches);
