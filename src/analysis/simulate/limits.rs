//! Where the sampled loop stops working as the observer bandwidth grows.

use super::{simulate, SimConfig};
use crate::analysis::stability;
use crate::error::{Error, Result};
use crate::math::grid::{bisect, log_space, Bracket, Midpoint};
use crate::math::order::Order;
use crate::model::{Controller, Params};
use serde::Serialize;

/// Where the sampled loop stops working as `omega_o` grows (the continuous verdict does not see
/// the sampling): the result of [`sampled_omega_o_limit`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampledLimit {
    /// Controller.
    pub controller: Controller,
    /// Sampling rate (Hz).
    pub fs: f64,
    /// Horizon of each run (s).
    pub t_end: f64,
    /// The scanned `omega_o` values and whether the sampled loop behaved (see [`sampled_behaves`]).
    pub scan: Vec<(f64, bool)>,
    /// Largest `omega_o` found behaving below the first failure (`None`: the first point failed).
    pub last_good: Option<f64>,
    /// Smallest failing `omega_o` found after bisection (`None`: no failure in the range).
    pub first_bad: Option<f64>,
    /// Continuous-loop verdict at `first_bad` (stable there: the failure is the sampling's).
    pub continuous_verdict_at_bad: Option<stability::Verdict>,
}

/// The sampled loop *behaves* unless it diverges: a non-finite sample, `|y| >= 10 |v|`, or an
/// error envelope `max |y - v|` over the last 10 % of the horizon above `1e-6 |v|` and more than
/// twice the envelope over 50-60 % (growth, not a slow but decaying oscillation). A
/// finite-horizon test: a loop growing by less than 2x over 40 % of the horizon passes.
pub fn sampled_behaves(cfg: &SimConfig) -> Result<bool> {
    let r = simulate(cfg)?;
    Ok(run_behaves(&r.y, cfg.reference, r.metrics.peak_abs))
}

/// The rule of [`sampled_behaves`] on a finished run's output `y` (reference `v`, `max |y|`).
pub fn run_behaves(y: &[f64], v: f64, peak_abs: f64) -> bool {
    let n = y.len();
    if y.iter().any(|y| !y.is_finite()) || peak_abs >= 10.0 * v.abs() {
        return false;
    }
    let envelope = |a: usize, b: usize| {
        y[n * a / 10..n * b / 10]
            .iter()
            .fold(0.0f64, |m, x| m.max((x - v).abs()))
    };
    let late = envelope(9, 10);
    !(late > 1e-6 * v.abs() && late > 2.0 * envelope(5, 6))
}

/// Scan `omega_o` over `points` log-spaced values in `[lo, hi]` (other parameters from `base`,
/// `beta1 = 2 omega_o`, `beta2 = omega_o^2`), find the first value where the sampled loop stops
/// behaving, and bisect (in log space, `bisections` times) between it and the last good one.
pub fn sampled_omega_o_limit(
    base: &SimConfig,
    (lo, hi): (f64, f64),
    points: usize,
    bisections: usize,
) -> Result<SampledLimit> {
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi) {
        return Err(Error::invalid(
            "omega_o range",
            format!("{lo}:{hi}"),
            "0 < lo < hi",
        ));
    }
    if points < 2 {
        return Err(Error::invalid("points", points, "at least 2"));
    }
    let params_at = |omega_o: f64| {
        let p = base.params;
        Params::with_omega_o(p.a0, p.b0, p.b, p.k, omega_o)
    };
    let at = |omega_o: f64| -> Result<bool> {
        let mut cfg = base.clone();
        cfg.params = params_at(omega_o);
        sampled_behaves(&cfg)
    };
    let mut scan = Vec::with_capacity(points);
    let mut last_good = None;
    let mut first_bad = None;
    for omega_o in log_space(lo, hi, points) {
        let ok = at(omega_o)?;
        scan.push((omega_o, ok));
        if !ok {
            first_bad = Some(omega_o);
            break;
        }
        last_good = Some(omega_o);
    }
    if let (Some(good), Some(bad)) = (last_good, first_bad) {
        let start = Bracket {
            lo: good,
            hi: bad,
            at_lo: true,
            at_hi: false,
        };
        let b = bisect(
            start,
            Midpoint::Geometric,
            bisections,
            |_, _| Ok(false),
            at,
            |a, b| a == b,
        )?;
        last_good = Some(b.lo);
        first_bad = Some(b.hi);
    }
    let continuous_verdict_at_bad = match first_bad {
        Some(w) => Some(
            stability::analyze(
                base.controller,
                Order::from_f64(base.mu, 100)?,
                &params_at(w),
            )?
            .verdict,
        ),
        None => None,
    };
    Ok(SampledLimit {
        controller: base.controller,
        fs: base.fs,
        t_end: base.t_end,
        scan,
        last_good,
        first_bad,
        continuous_verdict_at_bad,
    })
}
