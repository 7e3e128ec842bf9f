//! The robustness figures an engineer signs off (gain, phase and delay margins, Ms, Mt,
//! bandwidth, noise gain) of the three loops at the paper's parameters and over the loop-gain
//! variations of Fig. 12-14 (both readings).

use crate::analysis::margins::MarginSolver;
use crate::analysis::stability::Verdict;
use crate::error::Result;
use crate::math::order::Order;
use crate::model::{Controller, Params, Plant, PAPER};
use crate::paper::cases::{GainReading, CONTROLLER_GAINS, PLANT_GAINS};
use serde::Serialize;

/// The sampling rate of the Nyquist noise gain: the paper's 8 kHz.
pub const ROBUSTNESS_FS: f64 = 8000.0;

/// One loop's figures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobustnessRow {
    /// Controller.
    pub controller: Controller,
    /// The reading varied (`None`: the paper's parameters).
    pub reading: Option<GainReading>,
    /// `b0` (the controller keeps `b = 1`).
    pub b0: f64,
    /// `K`.
    pub k: f64,
    /// Closed-loop verdict.
    pub verdict: Verdict,
    /// Peak sensitivity.
    pub ms: f64,
    /// Peak complementary sensitivity.
    pub mt: f64,
    /// Phase margin nearest to instability (degrees; `None`: no gain crossover).
    pub phase_margin_deg: Option<f64>,
    /// Gain margin nearest to instability (dB; `None`: no phase crossover, infinite).
    pub gain_margin_db: Option<f64>,
    /// Delay margin (s).
    pub delay_margin: Option<f64>,
    /// Closed-loop bandwidth `V -> Y` (rad/s).
    pub bandwidth: Option<f64>,
    /// `|U/Y|` as omega -> infinity.
    pub noise_gain_hf: f64,
    /// `|U/Y|` at the 8 kHz Nyquist frequency.
    pub noise_gain_nyquist: f64,
}

/// Every controller at the paper's parameters, then `b0` over [`PLANT_GAINS`] and `K` over
/// [`CONTROLLER_GAINS`] (the nominal value once).
pub fn rows() -> Result<Vec<RobustnessRow>> {
    let order = Order::parse(PAPER.mu)?;
    let mut out = Vec::new();
    for c in Controller::ALL {
        let solver = MarginSolver::new(c, order, &Plant::paper())?;
        let mut cases = vec![(None, PAPER.b0, PAPER.k)];
        cases.extend(
            PLANT_GAINS
                .iter()
                .filter(|&&g| g != PAPER.b0)
                .map(|&g| (Some(GainReading::PlantGain), g, PAPER.k)),
        );
        cases.extend(
            CONTROLLER_GAINS
                .iter()
                .filter(|&&k| k != PAPER.k)
                .map(|&k| (Some(GainReading::ControllerGain), PAPER.b0, k)),
        );
        for (reading, b0, k) in cases {
            let p = Params::with_omega_o(PAPER.a0, b0, PAPER.b0, k, PAPER.omega_o);
            let m = solver.margins(&p, Some(ROBUSTNESS_FS))?;
            out.push(RobustnessRow {
                controller: c,
                reading,
                b0,
                k,
                verdict: m.verdict,
                ms: m.ms,
                mt: m.mt,
                phase_margin_deg: m.phase_margin_deg,
                gain_margin_db: m.gain_margin_db,
                delay_margin: m.delay_margin,
                bandwidth: m.bandwidth,
                noise_gain_hf: m.noise_gain_hf,
                noise_gain_nyquist: m.noise_gain_nyquist.unwrap_or(f64::NAN),
            });
        }
    }
    Ok(out)
}

/// The worst of each figure over one controller's rows: `(max Ms, min phase margin, min delay
/// margin)`, a missing margin counting as infinite.
pub fn worst(rows: &[RobustnessRow], c: Controller) -> (f64, f64, f64) {
    let inf = f64::INFINITY;
    rows.iter()
        .filter(|r| r.controller == c)
        .fold((0.0f64, inf, inf), |(ms, pm, dm), r| {
            (
                ms.max(r.ms),
                pm.min(r.phase_margin_deg.unwrap_or(inf)),
                dm.min(r.delay_margin.unwrap_or(inf)),
            )
        })
}
