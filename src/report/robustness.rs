//! The robustness figures an engineer signs off (gain, phase and delay margins, Ms, Mt,
//! bandwidth, noise gain) of the three loops at the paper's parameters and over the loop-gain
//! variations of Fig. 12-14 (both readings).

use crate::analysis::margins::MarginSolver;
use crate::analysis::sampled::{Implementation, SampledLoop};
use crate::analysis::simulate::SimConfig;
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

/// One loop's figures *sampled at 8 kHz*: the certified sampled verdict of the paper's
/// sampled loop (the plant held exactly, the controller as `simulate` runs it: explicit Euler,
/// full Grünwald–Letnikov memory), at the same cases as [`RobustnessRow`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampledRobustnessRow {
    /// Controller.
    pub controller: Controller,
    /// The reading varied (`None`: the paper's parameters).
    pub reading: Option<GainReading>,
    /// `b0` (the controller keeps `b = 1`).
    pub b0: f64,
    /// `K`.
    pub k: f64,
    /// The sampled verdict.
    pub verdict: Verdict,
    /// Whether it is certified.
    pub certified: bool,
    /// Peak sensitivity `max 1/|1 + L(e^{j omega T})|`.
    pub ms: f64,
    /// Where (rad/s).
    pub omega_ms: f64,
    /// Gain margin nearest to instability (dB; `None`: no phase crossover).
    pub gain_margin_db: Option<f64>,
    /// Phase margin nearest to instability (degrees).
    pub phase_margin_deg: Option<f64>,
    /// Delay margin (s).
    pub delay_margin: Option<f64>,
    /// Delay margin in samples.
    pub delay_margin_samples: Option<f64>,
}

/// The sampled figures at [`ROBUSTNESS_FS`] for the cases of [`rows`].
pub fn sampled_rows(continuous: &[RobustnessRow]) -> Result<Vec<SampledRobustnessRow>> {
    continuous
        .iter()
        .map(|row| {
            let v = sampled_loop(row.controller, row.b0, row.k)?.verdict();
            Ok(SampledRobustnessRow {
                controller: row.controller,
                reading: row.reading,
                b0: row.b0,
                k: row.k,
                verdict: v.verdict,
                certified: v.certified,
                ms: v.ms,
                omega_ms: v.omega_ms,
                gain_margin_db: v.gain_margin_db,
                phase_margin_deg: v.phase_margin_deg,
                delay_margin: v.delay_margin,
                delay_margin_samples: v.delay_margin_samples,
            })
        })
        .collect()
}

/// The paper's sampled loop at 8 kHz with plant gain `b0` (`b = 1`) and `K`.
pub fn sampled_loop(controller: Controller, b0: f64, k: f64) -> Result<SampledLoop> {
    let mut cfg = SimConfig::paper(controller);
    cfg.fs = ROBUSTNESS_FS;
    cfg.params = Params::with_omega_o(PAPER.a0, b0, PAPER.b0, k, PAPER.omega_o);
    SampledLoop::new(&cfg, Implementation::Simulated)
}

/// `|1 + L(e^{j omega T})|` of the three sampled loops at the paper's design on `omega`
/// (rad/s, up to the Nyquist frequency): the distance of the Nyquist curve from `-1`.
pub fn return_difference(omega: &[f64]) -> Result<Vec<(Controller, Vec<f64>)>> {
    let t = 1.0 / ROBUSTNESS_FS;
    Controller::ALL
        .iter()
        .map(|&c| {
            let lp = sampled_loop(c, PAPER.b0, PAPER.k)?;
            Ok((
                c,
                omega
                    .iter()
                    .map(|w| (lp.loop_gain(w * t) + 1.0).norm())
                    .collect(),
            ))
        })
        .collect()
}

/// Id of the figure of [`return_difference_figure`].
pub const RETURN_DIFFERENCE_FIGURE: &str = "sampled_return_difference";

/// The figure of `|1 + L|` of the three sampled loops at the paper's design, 1 rad/s to the
/// Nyquist frequency (400 log-spaced points, the last at `pi fs` itself).
pub fn return_difference_figure(
    dir: &std::path::Path,
) -> Result<crate::output::figures::FigureFiles> {
    let nyquist = std::f64::consts::PI * ROBUSTNESS_FS;
    let omega = crate::math::grid::log_space(1.0, nyquist, 400);
    let curves = return_difference(&omega)?
        .into_iter()
        .map(|(c, y)| {
            (
                c.name().to_uppercase(),
                format!("{}_abs_1_plus_l", c.name()),
                y,
            )
        })
        .collect::<Vec<_>>();
    let caption = format!(
        "The sampled loops at {} kHz (paper's design, the controller as simulated, the plant held exactly): |1 + L(e^(j omega T))|, the distance of the Nyquist curve from -1, up to the Nyquist frequency; its minimum is 1/Ms.",
        ROBUSTNESS_FS / 1000.0
    );
    let title = format!(
        "Sampled loops at {} kHz: distance of L(e^(j omega T)) from -1",
        ROBUSTNESS_FS / 1000.0
    );
    crate::output::figures::draw_return_difference(
        dir,
        (RETURN_DIFFERENCE_FIGURE, &title, &caption),
        &omega,
        &curves,
    )
}

/// The worst sampled `(Ms, phase margin, delay margin)` of one controller's rows (a missing
/// margin counts as infinite; an unstable row as Ms infinite and margins 0).
pub fn worst_sampled(rows: &[SampledRobustnessRow], c: Controller) -> (f64, f64, f64) {
    let inf = f64::INFINITY;
    rows.iter()
        .filter(|r| r.controller == c)
        .fold((0.0f64, inf, inf), |(ms, pm, dm), r| {
            if r.verdict != Verdict::Stable {
                return (inf, pm.min(0.0), dm.min(0.0));
            }
            (
                ms.max(r.ms),
                pm.min(r.phase_margin_deg.unwrap_or(inf)),
                dm.min(r.delay_margin.unwrap_or(inf)),
            )
        })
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
