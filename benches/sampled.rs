//! The sampled loop on the target: the certified sampled verdict of the paper's loops at 8 kHz
//! (with margins, verdict alone, the held plant built once vs every time) and the export of all
//! nine controller/method variants (coefficients, C99, Rust, JSON, files).
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use foadrc::analysis::sampled::{Implementation, SampledLoop, ZohPlant};
use foadrc::analysis::simulate::SimConfig;
use foadrc::math::fractional::DEFAULT_METHODS;
use foadrc::output::export::{Coefficients, Precision};
use foadrc::Controller;

fn bench(c: &mut Criterion) {
    let exported = Implementation::Exported {
        memory: None,
        precision: Precision::F64,
    };
    for controller in Controller::ALL {
        let cfg = SimConfig::paper(controller);
        for (label, imp) in [
            ("exported_l800", exported),
            ("simulated", Implementation::Simulated),
        ] {
            c.bench_function(&format!("sampled_verdict/{controller}/gl/{label}"), |b| {
                b.iter(|| SampledLoop::new(black_box(&cfg), imp).unwrap().verdict())
            });
        }
        let plant = ZohPlant::new(&cfg.plant, cfg.mu, &cfg.params, cfg.fs).unwrap();
        c.bench_function(
            &format!("sampled_verdict_only/{controller}/gl/plant_reused"),
            |b| {
                b.iter(|| {
                    SampledLoop::with_plant(plant.clone(), black_box(&cfg), exported)
                        .unwrap()
                        .verdict_only()
                })
            },
        );
    }
    let dir = std::env::temp_dir().join("foadrc-bench-export");
    c.bench_function("export/nine_variants/files", |b| {
        b.iter(|| {
            for controller in Controller::ALL {
                for method in DEFAULT_METHODS {
                    let mut cfg = SimConfig::paper(controller);
                    cfg.method = method;
                    let coefs = Coefficients::new(&cfg, None, Precision::F32).unwrap();
                    black_box(
                        coefs
                            .write(&dir.join(format!("{controller}-{method:?}")))
                            .unwrap(),
                    );
                }
            }
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
