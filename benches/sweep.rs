//! Sweep throughput: verdicts per second on one and on two cores, for the paper case (degree 14)
//! and for mu = 0.73 (q = 100, degree 273). Compare with `benches/numpy_eigvals.py`.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use foadrc::sweep::{run, Axis, Base, RunOptions, SweepSpec};
use foadrc::Controller;

fn spec(mu: f64, n: usize) -> SweepSpec {
    let mut s = SweepSpec::new(Base {
        mu,
        ..Base::default()
    });
    s.controllers = vec![Controller::Ifadrc];
    s.axes
        .push(Axis::parse(&format!("K=log:1:10000:{n}")).unwrap());
    s.axes
        .push(Axis::parse(&format!("omega_o=log:1:100000:{n}")).unwrap());
    s.chunk_size = 1024;
    s
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("sweep");
    g.sample_size(10);
    for (label, mu, n) in [("deg14", 0.8, 100), ("deg273", 0.73, 30)] {
        let s = spec(mu, n);
        g.throughput(Throughput::Elements(s.total_rows()));
        for threads in [1, 2] {
            g.bench_function(format!("{label}/threads{threads}"), |b| {
                b.iter(|| {
                    run(
                        &s,
                        &RunOptions {
                            threads,
                            ..RunOptions::default()
                        },
                    )
                    .unwrap()
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
