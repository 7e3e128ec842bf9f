//! Sampled-loop simulations at 8 kHz over 1 s and 10 s horizons, per fractional-operator method.
//! The plant (and Grünwald–Letnikov) convolutions cost O(N log^2 N); Oustaloup and CFE are O(N).
//! And the start of a derived horizon (issue 37: the slowest pole, by the route in `s` at large
//! q) on the loops `2 e^{-0.4 s}/(5 s^alpha + 1)`, IFADRC, `K = 1`, `omega_o = 0.5`.
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use foadrc::analysis::simulate::{horizon_start, simulate, SimConfig};
use foadrc::math::fractional::FracMethod;
use foadrc::model::Plant;
use foadrc::{Controller, Params};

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
    let mut g = c.benchmark_group("horizon");
    g.sample_size(10);
    for (alpha, mu, q) in [("0.7", 1.0, 10), ("0.73", 0.9, 100), ("0.731", 0.9, 1000)] {
        let mut cfg = SimConfig::paper(Controller::Ifadrc);
        cfg.mu = mu;
        cfg.params = Params::with_omega_o(10.0, 1.0, 0.4, 1.0, 0.5);
        cfg.plant = Plant::parse(&format!("2/(5*s^{alpha} + 1)"))
            .unwrap()
            .with_delay(0.4)
            .unwrap();
        let start = horizon_start(&cfg);
        assert!(start.reason.contains("slowest pole"), "{}", start.reason);
        g.bench_function(format!("start/q{q}"), |b| {
            b.iter(|| horizon_start(black_box(&cfg)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
