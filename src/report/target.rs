//! Section 7.7, "On the target at 8 kHz": the certified sampled verdict of each exported
//! controller at the paper's design, its sampled limit in `omega_o` by bisection on the verdict,
//! the single-precision step deviation and the size of the exported state.

use crate::analysis::discrete::{method_name, quantisation, Coefficients, Precision};
use crate::analysis::sampled::{
    certified_limit, CertifiedLimit, Implementation, LimitParameter, SampledLoop,
};
use crate::analysis::simulate::SimConfig;
use crate::analysis::stability::Verdict;
use crate::error::Result;
use crate::math::fractional::{FracMethod, DEFAULT_METHODS};
use crate::model::Controller;
use rayon::prelude::*;
use serde::Serialize;

/// Sampling rate of the section (Hz).
pub const TARGET_FS: f64 = 8000.0;
/// `omega_o` range of the limit search (rad/s), scan points, relative tolerance of the bisection.
pub const TARGET_LIMIT_SEARCH: (f64, f64, usize, f64) = (10.0, 1e5, 41, 1e-6);
/// Horizon of the f32-against-f64 step response (s).
pub const TARGET_HORIZON: f64 = 0.1;

/// One exported controller.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TargetRow {
    /// Controller.
    pub controller: Controller,
    /// Its approximation of `s^mu`.
    pub method: FracMethod,
    /// Printed method.
    pub method_name: String,
    /// GL memory (samples), if any.
    pub memory: Option<usize>,
    /// Sampled verdict at the paper's design (`omega_o = 400`), f64 coefficients.
    pub verdict: Verdict,
    /// Closed-loop poles outside the unit circle there.
    pub unstable_count: Option<u32>,
    /// The same verdict with f32 coefficients.
    pub verdict_f32: Verdict,
    /// Sampled phase margin (deg), gain margin (dB), delay margin (samples) and `Ms` at the
    /// paper's design (f64).
    pub phase_margin_deg: Option<f64>,
    /// See `phase_margin_deg`.
    pub gain_margin_db: Option<f64>,
    /// See `phase_margin_deg`.
    pub delay_margin_samples: Option<f64>,
    /// See `phase_margin_deg`.
    pub ms: f64,
    /// The certified limit in `omega_o`, f64 coefficients.
    pub limit: CertifiedLimit,
    /// The same with f32 coefficients.
    pub limit_f32: CertifiedLimit,
    /// `max |y_f32 - y_simulate|` over [`TARGET_HORIZON`] (unit step), and `max |u_f32 - u|`.
    pub f32_max_abs_dy: f64,
    /// See `f32_max_abs_dy`.
    pub f32_max_abs_du: f64,
    /// Whether the f32 run diverged.
    pub f32_diverged: bool,
    /// Exported state (scalars of the precision).
    pub state_scalars: usize,
}

fn row(controller: Controller, method: FracMethod) -> Result<TargetRow> {
    let mut cfg = SimConfig::paper(controller);
    cfg.fs = TARGET_FS;
    cfg.t_end = TARGET_HORIZON;
    cfg.method = method;
    let exported = |precision| Implementation::Exported {
        memory: None,
        precision,
    };
    let (lo, hi, points, tol) = TARGET_LIMIT_SEARCH;
    let search = |precision| {
        certified_limit(
            &cfg,
            exported(precision),
            LimitParameter::OmegaO,
            (lo, hi),
            points,
            tol,
        )
    };
    let v = SampledLoop::new(&cfg, exported(Precision::F64))?.verdict();
    let v32 = SampledLoop::new(&cfg, exported(Precision::F32))?.verdict_only();
    let coefs32 = Coefficients::new(&cfg, None, Precision::F32)?;
    let q = quantisation(&cfg, &coefs32)?;
    Ok(TargetRow {
        controller,
        method,
        method_name: method_name(method),
        memory: coefs32.memory,
        verdict: v.verdict,
        unstable_count: v.unstable_count,
        verdict_f32: v32,
        phase_margin_deg: v.phase_margin_deg,
        gain_margin_db: v.gain_margin_db,
        delay_margin_samples: v.delay_margin_samples,
        ms: v.ms,
        limit: search(Precision::F64)?,
        limit_f32: search(Precision::F32)?,
        f32_max_abs_dy: q.max_abs_dy,
        f32_max_abs_du: q.max_abs_du,
        f32_diverged: q.diverged_at.is_some(),
        state_scalars: coefs32.state_scalars,
    })
}

/// Every controller with every method (in parallel; the order of the rows is fixed).
pub(super) fn rows() -> Result<Vec<TargetRow>> {
    let cases: Vec<(Controller, FracMethod)> = Controller::ALL
        .iter()
        .flat_map(|&c| DEFAULT_METHODS.into_iter().map(move |m| (c, m)))
        // The IADRC has no s^mu: one row.
        .filter(|(c, m)| *c != Controller::Iadrc || *m == FracMethod::Gl)
        .collect();
    cases.into_par_iter().map(|(c, m)| row(c, m)).collect()
}

/// The certified limit of the loop `simulate` runs (full memory), to set beside the simulation
/// scan of Section 7.6.
pub(super) fn simulated_limits() -> Result<Vec<CertifiedLimit>> {
    super::verification::limit_cases()
        .into_par_iter()
        .map(|(c, fs)| {
            let mut cfg = SimConfig::paper(c);
            cfg.fs = fs;
            let (lo, hi, points, tol) = TARGET_LIMIT_SEARCH;
            certified_limit(
                &cfg,
                Implementation::Simulated,
                LimitParameter::OmegaO,
                (lo, hi),
                points,
                tol,
            )
        })
        .collect()
}
