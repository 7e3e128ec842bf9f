use foadrc::fractional::FracMethod;
use foadrc::simulate::*;
use foadrc::*;
fn main() {
    for c in Controller::ALL {
        for m in [
            FracMethod::Gl,
            FracMethod::Oustaloup {
                order: 5,
                lo: 1e-2,
                hi: 1e5,
            },
            FracMethod::Cfe { order: 5 },
        ] {
            let mut cfg = SimConfig::paper(c);
            cfg.method = m;
            let t0 = std::time::Instant::now();
            let r = simulate(&cfg).unwrap();
            println!(
                "{c} {:?}: {:?} notes {:?} ({:?})",
                m,
                r.metrics,
                r.notes,
                t0.elapsed()
            );
        }
        let ts: Vec<f64> = (1..=10).map(|k| k as f64 * 0.01).collect();
        let y = continuous_step(c, 0.8, &Params::paper(), 1.0, &ts).unwrap();
        let cfg = SimConfig::paper(c);
        let r = simulate(&cfg).unwrap();
        println!(
            "cont {:?}\n sim {:?}",
            y.iter().map(|v| format!("{v:.5}")).collect::<Vec<_>>(),
            (1..=10)
                .map(|k| format!("{:.5}", r.y[k * 80]))
                .collect::<Vec<_>>()
        );
    }
}
