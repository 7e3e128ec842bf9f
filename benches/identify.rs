//! `identify`, one core (`RAYON_NUM_THREADS=1` is set here, before the first parallel call):
//! a 3-parameter `ffopdt` fit (`k, T, alpha`, delay fixed) from 2000 samples of a noisy step
//! (goal <= 1 s), and a 4-parameter `ffopdt` fit (delay free) from 200 frequency points with 1 %
//! complex noise (goal <= 50 ms); issue 38's two-term fit with a free delay (6 parameters, the
//! initial state chosen by the data) from a 3000-sample PRBS log at 500 Hz starting with the
//! input applied (~600 input changes; goal 10 s, 143-227 s before the hypotheses raced), and
//! `--model auto` on a 2000-sample PRBS log (goal 5 s). The data are made in the bench by the
//! simulator's exact sampled plant and a seeded generator.
use criterion::{criterion_group, criterion_main, Criterion};
use foadrc::analysis::identify::{identify, Data, FrequencyData, Options, TimeData};
use foadrc::analysis::simulate::plant_samples;
use foadrc::model::plant::PlantValues;
use foadrc::model::Plant;
use foadrc::Params;
use num_complex::Complex64 as C;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

fn time_data() -> Data {
    let n = 2000;
    let g = Plant::parse("2/(3*s^0.8 + 1)")
        .unwrap()
        .with_delay(0.5)
        .unwrap();
    let u = vec![1.0; n];
    let clean = plant_samples(&g, 0.8, &Params::paper(), 20.0, &u).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let noise = Normal::new(0.0, 0.02).unwrap();
    let y = clean.iter().map(|v| v + noise.sample(&mut rng)).collect();
    let t = (0..n).map(|i| i as f64 / 20.0).collect();
    Data::Time(TimeData::new(t, u, y).unwrap())
}

/// A seeded PRBS log of `plant` (levels 0/1, held `hold` samples, starting at 1) at `fs`.
fn prbs_data(plant: &str, delay: f64, n: usize, hold: usize, fs: f64) -> Data {
    use rand::Rng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let mut level = 1.0;
    let u: Vec<f64> = (0..n)
        .map(|i| {
            if i % hold == 0 && i > 0 && rng.gen_bool(0.4) {
                level = 1.0 - level;
            }
            level
        })
        .collect();
    let g = Plant::parse(plant).unwrap().with_delay(delay).unwrap();
    let clean = plant_samples(&g, 0.8, &Params::paper(), fs, &u).unwrap();
    let noise = Normal::new(0.0, 0.01).unwrap();
    let y = clean.iter().map(|v| v + noise.sample(&mut rng)).collect();
    let t = (0..n).map(|i| i as f64 / fs).collect();
    Data::Time(TimeData::new(t, u, y).unwrap())
}

fn frequency_data() -> Data {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(6);
    let noise = Normal::new(0.0, 0.01).unwrap();
    let omega: Vec<f64> = (0..200)
        .map(|i| 0.01 * 10f64.powf(3.0 * i as f64 / 199.0))
        .collect();
    let response = omega
        .iter()
        .map(|&w| {
            let jw = C::from_polar(w.powf(1.2), 0.6 * std::f64::consts::PI);
            2.0 / (5.0 * jw + 1.0)
                * C::from_polar(1.0, -0.3 * w)
                * C::new(1.0 + noise.sample(&mut rng), noise.sample(&mut rng))
        })
        .collect();
    Data::Frequency(FrequencyData::new(omega, response).unwrap())
}

fn bench(c: &mut Criterion) {
    std::env::set_var("RAYON_NUM_THREADS", "1");
    let time = time_data();
    let frequency = frequency_data();
    let fixed_delay = Options {
        offset: false,
        initial_state_from_data: false,
        fix: PlantValues::from([("delay".to_string(), 0.5)]),
        ..Options::default()
    };
    let free_delay = Options {
        offset: false,
        initial_state_from_data: false,
        ..Options::default()
    };
    let mut g = c.benchmark_group("identify");
    g.sample_size(10);
    g.bench_function("ffopdt_3_parameters_2000_samples_one_core", |b| {
        b.iter(|| identify(&time, &fixed_delay).unwrap())
    });
    g.bench_function("ffopdt_4_parameters_200_frequencies_one_core", |b| {
        b.iter(|| identify(&frequency, &free_delay).unwrap())
    });
    let prbs = prbs_data("3.2/(0.05*s^1.6 + 0.9*s^0.7 + 1)", 0.015, 3000, 2, 500.0);
    let two_term = Options {
        model: "two-term".into(),
        delay: Some(foadrc::analysis::identify::DelayMode::Free),
        ..Options::default()
    };
    g.bench_function("two_term_free_delay_3000_sample_prbs_one_core", |b| {
        b.iter(|| identify(&prbs, &two_term).unwrap())
    });
    let short = prbs_data("2/(3*s^0.8 + 1)", 0.0, 2000, 10, 20.0);
    let auto = Options {
        model: "auto".into(),
        ..Options::default()
    };
    g.bench_function("model_auto_2000_samples_one_core", |b| {
        b.iter(|| identify(&short, &auto).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
