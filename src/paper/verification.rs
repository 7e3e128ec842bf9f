//! Verification tables shared by the report and `foadrc figures`: the sampled loops against the
//! continuous loop (convergence order), and the stability verdict against simulated behaviour.

use crate::analysis::simulate::{continuous_step, simulate, SimConfig};
use crate::analysis::stability::{analyze, Verdict};
use crate::error::Result;
use crate::math::order::Order;
use crate::model::{Controller, Params};
use rayon::prelude::*;
use serde::Serialize;

/// One line of the sampled-vs-continuous convergence table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConvergenceRow {
    /// Controller.
    pub controller: Controller,
    /// Sampling rates (Hz).
    pub fs: Vec<f64>,
    /// `max |y_sampled - y_continuous|` over the common 2 kHz instants of `(0, t_end]`.
    pub gap: Vec<f64>,
    /// Observed orders `log2(gap_k / gap_(k+1))` (1 for explicit Euler and Grünwald–Letnikov).
    pub order: Vec<f64>,
}

/// Sampling rates (Hz) of the convergence table.
pub const CONVERGENCE_RATES: [f64; 3] = [8000.0, 16000.0, 32000.0];
/// Horizon of the convergence table (s).
pub const CONVERGENCE_HORIZON: f64 = 0.04;
/// Rate (Hz) of the instants the convergence table compares at.
pub const CONVERGENCE_COMPARE_RATE: f64 = 2000.0;

/// Sampled loops (GL) at 8, 16, 32 kHz against the continuous closed loop over 40 ms.
pub fn convergence_table() -> Result<Vec<ConvergenceRow>> {
    let rates = CONVERGENCE_RATES;
    let mut rows = Vec::new();
    for c in Controller::ALL {
        let mut gap = Vec::new();
        for &fs in &rates {
            let mut cfg = SimConfig::paper(c);
            cfg.fs = fs;
            cfg.t_end = CONVERGENCE_HORIZON;
            let r = simulate(&cfg)?;
            let stride = (fs / CONVERGENCE_COMPARE_RATE) as usize;
            let idx: Vec<usize> = (1..r.t.len()).step_by(stride).collect();
            let ts: Vec<f64> = idx.iter().map(|&i| r.t[i]).collect();
            let yc = continuous_step(c, cfg.mu, &cfg.params, 1.0, &ts)?;
            gap.push(
                idx.iter()
                    .zip(&yc)
                    .map(|(&i, y)| (r.y[i] - y).abs())
                    .fold(0.0, f64::max),
            );
        }
        let order = gap.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        rows.push(ConvergenceRow {
            controller: c,
            fs: rates.to_vec(),
            gap,
            order,
        });
    }
    Ok(rows)
}

/// One line of the verdict-vs-simulation table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BehaviourRow {
    /// Controller.
    pub controller: Controller,
    /// Parameters, in words.
    pub case: String,
    /// Plant order.
    pub mu: f64,
    /// Loop parameters.
    pub params: Params,
    /// Verdict of the stability analysis.
    pub verdict: Verdict,
    /// Margin (rad).
    pub margin: Option<f64>,
    /// `max |y - v|` over 50-60 % and 90-100 % of the 4 s horizon at 32 kHz and at 8 kHz.
    pub envelope_32k: (f64, f64),
    /// The same at 8 kHz.
    pub envelope_8k: (f64, f64),
    /// Agreement: stable and decaying, or unstable and growing, at 32 kHz.
    pub agrees: bool,
    /// Sampling finding: the 8 kHz loop behaves differently from the continuous verdict.
    pub sampling_finding: bool,
}

/// Horizon of the verdict-vs-simulation runs (s).
pub const BEHAVIOUR_HORIZON: f64 = 4.0;
/// Sampling rates (Hz) of those runs: close to the continuous loop, and the paper's.
pub const BEHAVIOUR_FS: (f64, f64) = (32000.0, 8000.0);

/// Stable, unstable and near-boundary loops: verdict against simulated behaviour.
pub fn behaviour_table() -> Result<Vec<BehaviourRow>> {
    let cases: [(Controller, f64, Params, &str); 7] = [
        (Controller::Ifadrc, 0.8, Params::paper(), "paper, Section V"),
        (
            Controller::Iadrc,
            0.6,
            Params::with_omega_o(-10.0, 1.0, 10.0, 150.0, 20.0),
            "a0 = -10, b = 10, omega_o = 20, mu = 0.6",
        ),
        (
            Controller::Fadrc,
            0.6,
            Params::with_omega_o(-10.0, 1.0, 10.0, 150.0, 20.0),
            "a0 = -10, b = 10, omega_o = 20, mu = 0.6 (near boundary)",
        ),
        (
            Controller::Ifadrc,
            0.8,
            Params::with_omega_o(-10.0, 1.0, 3.0, 150.0, 20.0),
            "a0 = -10, b = 3, omega_o = 20 (b_crit = 4.05)",
        ),
        (
            Controller::Ifadrc,
            0.8,
            Params::with_omega_o(-10.0, 1.0, 6.0, 150.0, 20.0),
            "a0 = -10, b = 6, omega_o = 20 (b_crit = 4.05)",
        ),
        (
            Controller::Iadrc,
            0.8,
            Params::with_omega_o(10.0, 1.0, 1.0, 150.0, 6000.0),
            "paper plant, omega_o = 6000 (omega_o T = 0.75 at 8 kHz)",
        ),
        (
            Controller::Ifadrc,
            0.8,
            Params::with_omega_o(10.0, 1.0, 1.0, 150.0, 1600.0),
            "paper plant, omega_o = 1600 (omega_o T = 0.2 at 8 kHz)",
        ),
    ];
    // Cases are independent: simulate them in parallel (collect keeps their order).
    cases
        .into_par_iter()
        .map(|(c, mu, p, case)| -> Result<BehaviourRow> {
            let rep = analyze(c, Order::from_f64(mu, 100)?, &p)?;
            let envelope = |fs: f64| -> Result<(f64, f64)> {
                let mut cfg = SimConfig::paper(c);
                cfg.mu = mu;
                cfg.params = p;
                cfg.fs = fs;
                cfg.t_end = BEHAVIOUR_HORIZON;
                let r = simulate(&cfg)?;
                let n = r.y.len();
                let w = |a: usize, b: usize| {
                    r.y[n * a / 10..n * b / 10]
                        .iter()
                        .fold(0.0f64, |m, y| m.max((y - 1.0).abs()))
                };
                Ok((w(5, 6), w(9, 10)))
            };
            let (e32, e8) = (envelope(BEHAVIOUR_FS.0)?, envelope(BEHAVIOUR_FS.1)?);
            let growing = |e: (f64, f64)| !e.1.is_finite() || e.1 > 1.5 * e.0;
            let decaying = |e: (f64, f64)| e.1.is_finite() && e.1 < 0.05 && e.1 <= e.0 + 1e-3;
            let agrees = match rep.verdict {
                Verdict::Stable => decaying(e32),
                Verdict::Unstable => growing(e32),
                Verdict::Marginal => true,
            };
            let sampling_finding = match rep.verdict {
                Verdict::Stable => !decaying(e8),
                Verdict::Unstable => !growing(e8),
                Verdict::Marginal => false,
            };
            Ok(BehaviourRow {
                controller: c,
                case: case.into(),
                mu,
                params: p,
                verdict: rep.verdict,
                margin: rep.margin,
                envelope_32k: e32,
                envelope_8k: e8,
                agrees,
                sampling_finding,
            })
        })
        .collect()
}
