//! `tune` on the thermal process of issue 27 (`2.5/(120 s^1.2 + 15 s^0.6 + 1)`, 0.8 s delay,
//! 20 Hz, `b0 in [2, 3]`, `b` +-30 %, `--max-effort 10`, 270 s horizon, 9 box points): the whole
//! certified design, as `foadrc tune` runs it (goal <= 10 s on 2 cores); and the box that
//! `identify` returns for the README's thermal log (issue 37: `k/(T s^alpha + 1)`, four uncertain
//! ranges at the default 3 points, 81 box points; goal <= 30 s). The memos of kernels and held
//! plants are warm after the first iteration: the whole cold command is timed in the README.
//! And the search of issue 40 over the controller type and `b` (`--controller auto --b-range
//! 0.1:10`, ITAE, the paper's plant at 8 kHz, a 6 x 6 (K, omega_o) grid per point): its cost
//! against one design of the same kind, the ratio being the points it designs. And issue 40's
//! six-parameter box: the actuator `3.2 e^{-0.015 s}/(0.05 s^1.6 + 0.9 s^0.7 + 1)` as
//! `identify` returned it from a 3000-sample PRBS log (its 95 % box, 64 corners), IFADRC at
//! 500 Hz, `|u| <= 2`, overshoot <= 5 %, the default limits and grid (goal 60 s on 2 cores;
//! 41.8 s on every box point, 14.1 s on the active set, one run of the command each).
use criterion::{criterion_group, criterion_main, Criterion};
use foadrc::sweep::design::{DesignSpec, Limits, Objective, Sampling};
use foadrc::sweep::{certified_design, Base, UncertaintyBox};
use foadrc::Controller;

fn bench(c: &mut Criterion) {
    let b = 2.5 / 120.0;
    let base = Base {
        mu: 1.2,
        b0: 2.5,
        b: Some(b),
        delay: 0.8,
        plant: Some("b0/(120*s^1.2 + 15*s^0.6 + 1)".into()),
        ..Base::default()
    };
    let ranges = ["b0=2:3".to_string(), format!("b={}:{}", 0.7 * b, 1.3 * b)];
    let uncertainty = UncertaintyBox::parse(&ranges, 3).unwrap();
    let spec = DesignSpec {
        objective: Objective::Settling,
        limits: Limits {
            max_effort: Some(10.0),
            ..Limits::engineering(Some(20.0))
        },
        sampling: Some(Sampling {
            fs: 20.0,
            t_end: 270.0,
            sampled_margin: 2.0,
            actuator: foadrc::model::Actuator::NONE,
        }),
        k_range: (0.001, 1.0),
        omega_o_range: (0.01, 100.0),
        grid: 16,
    };
    let mut g = c.benchmark_group("tune");
    g.sample_size(10);
    g.bench_function("thermal_box_9_points_20hz", |bench| {
        bench.iter(|| certified_design(Controller::Ifadrc, &base, &uncertainty, &spec).unwrap())
    });
    let identified = Base {
        mu: 1.2,
        b: Some(0.0208333),
        delay: 0.94,
        plant: Some("k/(T*s^alpha + 1)".into()),
        plant_params: [("k", 2.5014), ("T", 118.7), ("alpha", 1.2)]
            .map(|(n, v)| (n.to_string(), v))
            .into(),
        ..Base::default()
    };
    let ranges = [
        "k=2.4944:2.5085",
        "T=116.5:120.9",
        "alpha=1.19:1.21",
        "delay=0.63:1.24",
    ]
    .map(String::from);
    let identified_box = UncertaintyBox::parse(&ranges, 3).unwrap();
    g.bench_function("thermal_identified_box_81_points_20hz", |bench| {
        bench.iter(|| {
            certified_design(Controller::Ifadrc, &identified, &identified_box, &spec).unwrap()
        })
    });
    let paper_spec = DesignSpec {
        objective: Objective::Itae,
        limits: Limits::engineering(Some(8000.0)),
        sampling: Some(Sampling {
            fs: 8000.0,
            t_end: 0.1,
            sampled_margin: 2.0,
            actuator: Default::default(),
        }),
        k_range: (1.0, 1000.0),
        omega_o_range: (1.0, 10000.0),
        grid: 6,
    };
    let nominal = UncertaintyBox::parse(&[], 2).unwrap();
    g.bench_function("paper_one_design_itae_grid_6", |bench| {
        bench.iter(|| {
            foadrc::sweep::design(Controller::Iadrc, &Base::default(), &nominal, &paper_spec)
                .unwrap()
        })
    });
    let space = foadrc::sweep::design::space::Space {
        controllers: vec![Controller::Iadrc, Controller::Fadrc, Controller::Ifadrc],
        b: Some((0.1, 10.0)),
        mu: None,
    };
    g.bench_function("paper_controller_auto_b_range_itae_grid_6", |bench| {
        bench.iter(|| {
            foadrc::sweep::design::space::search_space(
                &Base::default(),
                &nominal,
                &paper_spec,
                &space,
                &|_| {},
            )
            .unwrap()
        })
    });
    let actuator = Base {
        b: Some(65.1178861788618),
        delay: 0.01499,
        plant: Some("k/(a1*s^alpha + a2*s^beta + 1)".into()),
        plant_params: [
            ("k", 3.2038),
            ("a1", 0.9032),
            ("alpha", 0.7),
            ("a2", 0.0492),
            ("beta", 1.6),
        ]
        .into_iter()
        .map(|(n, v)| (n.to_string(), v))
        .collect(),
        ..Base::default()
    };
    let six = [
        "k=3.1948:3.2128",
        "a1=0.8996:0.9067",
        "alpha=0.69:0.71",
        "a2=0.0462:0.0523",
        "beta=1.58:1.63",
        "delay=0.01459:0.01538",
    ]
    .map(String::from);
    let six_box = UncertaintyBox::parse(&six, 2).unwrap();
    let actuator_spec = DesignSpec {
        objective: Objective::Settling,
        limits: Limits {
            max_overshoot: Some(5.0),
            ..Limits::engineering(Some(500.0))
        },
        sampling: Some(Sampling {
            fs: 500.0,
            t_end: 1.56,
            sampled_margin: 2.0,
            actuator: foadrc::model::Actuator::new(Some(2.0), None, None).unwrap(),
        }),
        k_range: (1.0, 1000.0),
        omega_o_range: (1.0, 10000.0),
        grid: 16,
    };
    g.bench_function("actuator_identified_box_64_corners_500hz", |bench| {
        bench.iter(|| {
            certified_design(Controller::Ifadrc, &actuator, &six_box, &actuator_spec).unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
