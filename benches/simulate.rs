//! Sampled-loop simulations at 8 kHz over 1 s and 10 s horizons, per fractional-operator method.
//! The plant (and Grünwald–Letnikov) convolutions cost O(N log^2 N); Oustaloup and CFE are O(N).
use criterion::{criterion_group, criterion_main, Criterion};
use foadrc::analysis::simulate::{simulate, SimConfig};
use foadrc::math::fractional::FracMethod;
use foadrc::Controller;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("simulate");
    g.sample_size(10);
    for t_end in [1.0, 10.0] {
        for (name, method) in [
            ("gl", FracMethod::Gl),
            (
                "oustaloup5",
                FracMethod::Oustaloup {
                    order: 5,
                    lo: 1e-2,
                    hi: 1e5,
                },
            ),
            ("cfe5", FracMethod::Cfe { order: 5 }),
        ] {
            let mut cfg = SimConfig::paper(Controller::Fadrc);
            cfg.t_end = t_end;
            cfg.method = method;
            g.bench_function(format!("fadrc/{name}/{t_end}s"), |b| {
                b.iter(|| simulate(&cfg).unwrap())
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
