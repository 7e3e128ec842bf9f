//! Robust stability over boxes (`foadrc::analysis::robust`), one core: the paper's loops over
//! `b0 in [0.5, 2] x a0 in [-20, 20]` (goal: the IFADRC in <= 20 ms), a three-parameter box with
//! an uncertain plant order (goal <= 200 ms), the Ms bound over the box, and `--grow`. And the
//! rows of issue 37: `k/(T s^alpha + 1)` (k = 2, T = 5) with `alpha` at q = 10, 100, 1000,
//! IFADRC `K = 1`, `omega_o = 0.5`, `b = 0.4`, over `k in [1.6, 2.4] x alpha +- 0.01`, with and
//! without 0.4 s of delay (goal <= 50 ms).
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use foadrc::analysis::robust::{Range, RobustLoop, RobustOptions, RobustVerdict};
use foadrc::model::plant::{PlantTemplate, PlantValues};
use foadrc::{Controller, Order, Params};

fn paper(
    controller: Controller,
    plant: &str,
    values: &[(&str, f64)],
    ranges: &[&str],
) -> RobustLoop {
    RobustLoop {
        controller,
        order: Order::parse("0.8").unwrap(),
        params: Params::paper(),
        plant: PlantTemplate::parse(plant).unwrap(),
        values: values
            .iter()
            .map(|(n, v)| (n.to_string(), *v))
            .collect::<PlantValues>(),
        delay: 0.0,
        ranges: ranges.iter().map(|r| Range::parse(r).unwrap()).collect(),
        q_max: 100,
    }
}

fn issue_rows(c: &mut Criterion, opts: &RobustOptions) {
    for (alpha, mu, q) in [(0.7, "1", 10), (0.73, "0.9", 100), (0.731, "0.9", 1000)] {
        for delay in [0.0, 0.4] {
            let l = RobustLoop {
                controller: Controller::Ifadrc,
                order: Order::parse(mu).unwrap(),
                params: Params::with_omega_o(10.0, 1.0, 0.4, 1.0, 0.5),
                plant: PlantTemplate::parse("k/(T*s^alpha + 1)").unwrap(),
                values: [("k", 2.0), ("T", 5.0), ("alpha", alpha)]
                    .iter()
                    .map(|(n, v)| (n.to_string(), *v))
                    .collect::<PlantValues>(),
                delay,
                ranges: vec![
                    Range::parse("k=1.6:2.4").unwrap(),
                    Range::parse(&format!("alpha={}:{}", alpha - 0.01, alpha + 0.01)).unwrap(),
                ],
                q_max: 100,
            };
            let proof = l.prove(opts).unwrap();
            assert_eq!(
                proof.verdict,
                RobustVerdict::RobustlyStable,
                "q = {q}, delay {delay}: {:?}",
                proof.notes
            );
            c.bench_function(&format!("robust/issue37/q{q}/delay{delay}"), |b| {
                b.iter(|| black_box(&l).prove(opts).unwrap())
            });
        }
    }
}

fn bench(c: &mut Criterion) {
    let opts = RobustOptions::default();
    issue_rows(c, &opts);
    for controller in Controller::ALL {
        let l = paper(
            controller,
            "b0/(s^mu + a0)",
            &[],
            &["b0=0.5:2", "a0=-20:20"],
        );
        c.bench_function(&format!("robust/{controller}/b0_a0"), |b| {
            b.iter(|| black_box(&l).prove(&opts).unwrap())
        });
    }
    let three = paper(
        Controller::Ifadrc,
        "b0/(s^alpha + a0)",
        &[("alpha", 0.8)],
        &["alpha=0.7:0.9", "b0=0.8:1.25", "delay=0:0.0001"],
    );
    c.bench_function("robust/ifadrc/alpha_b0_delay", |b| {
        b.iter(|| black_box(&three).prove(&opts).unwrap())
    });
    let iadrc = paper(
        Controller::Iadrc,
        "b0/(s^mu + a0)",
        &[],
        &["b0=0.5:2", "a0=-20:20"],
    );
    let with_ms = RobustOptions {
        max_ms: Some(1.6),
        ..RobustOptions::default()
    };
    c.bench_function("robust/iadrc/b0_a0/ms_bound_1e-3", |b| {
        b.iter(|| black_box(&iadrc).prove(&with_ms).unwrap())
    });
    c.bench_function("robust/iadrc/b0_a0/grow", |b| {
        b.iter(|| black_box(&iadrc).grow(&opts).unwrap())
    });
    c.bench_function("robust/ifadrc/b0/delay_margin", |b| {
        let l = paper(Controller::Ifadrc, "b0/(s^mu + a0)", &[], &["b0=0.5:2"]);
        b.iter(|| black_box(&l).prove_delay_margin(4e-4, &opts).unwrap())
    });
    c.bench_function("robust/ifadrc/b0_a0/phase_margin", |b| {
        let l = paper(
            Controller::Ifadrc,
            "b0/(s^mu + a0)",
            &[],
            &["b0=0.5:2", "a0=-20:20"],
        );
        b.iter(|| black_box(&l).prove_phase_margin(45.0, &opts).unwrap())
    });
    // One row of a robust map: 100 points of a K x omega_o grid (both sides of the robust
    // boundary) over the box, one thread, through the sweep engine.
    let ks: Vec<f64> = (0..100)
        .map(|i| 10f64.powf(3.0 * (i / 10) as f64 / 9.0))
        .collect();
    let ws: Vec<f64> = (0..100)
        .map(|i| 10f64.powf(1.0 + 3.0 * (i % 10) as f64 / 9.0))
        .collect();
    let outputs = ["robust".to_string()];
    let uncertain = ["b0=0.5:2".to_string(), "a0=-20:20".to_string()];
    c.bench_function("robust/ifadrc/map_100_points", |b| {
        b.iter(|| {
            foadrc::sweep::evaluate_points_over(
                &foadrc::sweep::Base::default(),
                &[Controller::Ifadrc],
                &[
                    (foadrc::sweep::Param::K, &ks),
                    (foadrc::sweep::Param::OmegaO, &ws),
                ],
                &outputs,
                &uncertain,
                Some(1),
            )
            .unwrap()
        })
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
