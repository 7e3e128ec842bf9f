//! Critical values along one parameter: every change between stable and not stable, bisected.

use super::engine::SolverCache;
use super::point::{Base, Param};
use super::spec::{Axis, Spacing};
use crate::analysis::stability::Verdict;
use crate::error::{Error, Result};
use crate::math::grid::{bisect, Bracket, Midpoint};
use crate::math::order::Order;
use crate::model::Controller;
use serde::Serialize;

/// A change of verdict along one parameter, refined by bisection.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Crossing {
    /// The parameter varied.
    pub parameter: String,
    /// Midpoint of the final bracket.
    pub critical: f64,
    /// Lower end of the bracket.
    pub lower: f64,
    /// Upper end of the bracket.
    pub upper: f64,
    /// Verdict at `lower`.
    pub verdict_below: Verdict,
    /// Verdict at `upper`.
    pub verdict_above: Verdict,
}

/// Relative tolerance of the bisection.
pub const BOUNDARY_RTOL: f64 = 1e-9;

/// All changes between stable and not stable along `param` in `[from, to]`.
///
/// The interval is sampled (`samples` points, logarithmic when both ends are positive and span
/// more than a decade), each change is bisected to `BOUNDARY_RTOL` relative. For `mu`, the
/// bracket also stops when both ends round to the same `p/q` (resolution limited by `q_max`).
pub fn boundaries(
    controller: Controller,
    base: &Base,
    param: Param,
    from: f64,
    to: f64,
    samples: usize,
) -> Result<Vec<Crossing>> {
    if !(from.is_finite() && to.is_finite() && from < to) {
        return Err(Error::invalid(
            "from/to",
            format!("{from}..{to}"),
            "finite bounds with from < to",
        ));
    }
    if samples < 2 {
        return Err(Error::invalid("samples", samples, "at least 2"));
    }
    let mut cache = SolverCache::default();
    let base = &base.with_b_fixed();
    let mut verdict_at = |x: f64| -> Result<Verdict> {
        let mut b = *base;
        b.set(param, x);
        let (order, params) = cache.resolve(&b)?;
        Ok(cache.verdict(controller, order, &params)?.verdict)
    };
    let xs = Axis {
        param,
        spacing: if from > 0.0 && to / from > 10.0 {
            Spacing::Log(from, to, samples)
        } else {
            Spacing::Lin(from, to, samples)
        },
    }
    .values()?;
    let mut verdicts = Vec::with_capacity(xs.len());
    for &x in &xs {
        verdicts.push(verdict_at(x)?);
    }
    let stable = |v: &Verdict| *v == Verdict::Stable;
    let mut out = Vec::new();
    for k in 1..xs.len() {
        if stable(&verdicts[k - 1]) == stable(&verdicts[k]) {
            continue;
        }
        let start = Bracket {
            lo: xs[k - 1],
            hi: xs[k],
            at_lo: verdicts[k - 1],
            at_hi: verdicts[k],
        };
        let done = |lo: f64, hi: f64| -> Result<bool> {
            if hi - lo <= BOUNDARY_RTOL * lo.abs().max(hi.abs()) {
                return Ok(true);
            }
            // For mu the resolution ends where both ends round to the same p/q.
            Ok(param == Param::Mu && {
                let (a, b) = (
                    Order::from_f64(lo, base.q_max)?,
                    Order::from_f64(hi, base.q_max)?,
                );
                (a.p, a.q) == (b.p, b.q)
            })
        };
        let b = bisect(
            start,
            Midpoint::Arithmetic,
            200,
            done,
            &mut verdict_at,
            |v, w| stable(v) == stable(w),
        )?;
        out.push(Crossing {
            parameter: param.name().into(),
            critical: b.centre(),
            lower: b.lo,
            upper: b.hi,
            verdict_below: b.at_lo,
            verdict_above: b.at_hi,
        });
    }
    Ok(out)
}
