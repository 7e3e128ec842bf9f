//! Synthetic logs for the identification tests: the *simulator's* exact sampled plant
//! (`plant_samples`: companion roots in `w` and its own kernel inversion, a route independent of
//! the fit's Talbot evaluation at real exponents), with seeded Gaussian noise.

use foadrc::analysis::identify::TimeData;
use foadrc::analysis::simulate::plant_samples;
use foadrc::model::plant::PlantValues;
use foadrc::model::Plant;
use foadrc::Params;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// A seeded PRBS: random levels 0/1 held for `hold` samples.
pub fn prbs(n: usize, hold: usize, seed: u64) -> Vec<f64> {
    use rand::Rng;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut u = vec![0.0; n];
    let mut level = 1.0;
    for (i, v) in u.iter_mut().enumerate() {
        if i % hold == 0 && i > 0 && rng.gen_bool(0.5) {
            level = 1.0 - level;
        }
        *v = level;
    }
    u
}

/// The exact output of `plant` (with its delay) under `u` held at `fs`, plus noise of standard
/// deviation `noise` times the output's range, plus `level`.
pub fn log(
    plant: &str,
    set: &[(&str, f64)],
    delay: f64,
    u: &[f64],
    fs: f64,
    noise: f64,
    seed: u64,
) -> (TimeData, f64) {
    let values: PlantValues = set.iter().map(|(k, v)| (k.to_string(), *v)).collect();
    let g = Plant::parse_with(plant, &values)
        .unwrap()
        .with_delay(delay)
        .unwrap();
    let clean = plant_samples(&g, 0.8, &Params::paper(), fs, u).unwrap();
    let range = clean.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - clean.iter().cloned().fold(f64::INFINITY, f64::min);
    let normal = Normal::new(0.0, noise * range).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let y: Vec<f64> = clean.iter().map(|v| v + normal.sample(&mut rng)).collect();
    let t = (0..u.len()).map(|i| i as f64 / fs).collect();
    let ideal = fit_percent(&y, &clean);
    (TimeData::new(t, u.to_vec(), y).unwrap(), ideal)
}

/// FOMCON's fit %, written out here (the test's own copy).
pub fn fit_percent(y: &[f64], model: &[f64]) -> f64 {
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let e: f64 = y.iter().zip(model).map(|(a, b)| (a - b).powi(2)).sum();
    let s: f64 = y.iter().map(|a| (a - mean).powi(2)).sum();
    100.0 * (1.0 - (e / s).sqrt())
}

/// The other labelling of the two-term denominator `a1 s^alpha + a2 s^beta`: the same plant
/// either way round.
pub fn other_label(name: &str) -> &str {
    match name {
        "a1" => "a2",
        "a2" => "a1",
        "alpha" => "beta",
        "beta" => "alpha",
        other => other,
    }
}
