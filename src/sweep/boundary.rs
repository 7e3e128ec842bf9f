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
    /// For `mu`: the order analysed at `lower` (`"p/q"`); `lower` is its value. The verdict
    /// is a function of `p/q`, so the bracket cannot be narrower than two neighbouring orders
    /// with `q <= q_max`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lower_order: Option<String>,
    /// For `mu`: the order analysed at `upper`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub upper_order: Option<String>,
}

impl Crossing {
    /// Significant digits the bracket resolves (at least 3): `critical` printed with more
    /// would claim a precision the computation does not have.
    pub fn digits(&self) -> usize {
        let width = (self.upper - self.lower).abs();
        let scale = self.critical.abs().max(f64::MIN_POSITIVE);
        if width == 0.0 {
            return 15;
        }
        ((scale / width).log10().floor() as i64 + 1).clamp(3, 15) as usize
    }
}

/// Every change of verdict along one parameter, with the verdicts at both ends of the range.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Boundary {
    /// The parameter varied.
    pub parameter: String,
    /// Range searched.
    pub from: f64,
    /// See `from`.
    pub to: f64,
    /// Initial samples.
    pub samples: usize,
    /// Verdict at `from`.
    pub verdict_at_from: Verdict,
    /// Verdict at `to`.
    pub verdict_at_to: Verdict,
    /// The changes between stable and not stable, in increasing order (empty: none found).
    pub crossings: Vec<Crossing>,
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
    Ok(boundary(controller, base, param, from, to, samples)?.crossings)
}

/// [`boundaries`] with the verdicts at both ends (the verdict everywhere when nothing changes).
pub fn boundary(
    controller: Controller,
    base: &Base,
    param: Param,
    from: f64,
    to: f64,
    samples: usize,
) -> Result<Boundary> {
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
        let mut b = base.clone();
        b.set(param, x);
        let (order, params) = cache.resolve(&b)?;
        Ok(cache.verdict(controller, order, &b, &params)?.verdict)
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
        out.push(crossing(param, base.q_max, b)?);
    }
    Ok(Boundary {
        parameter: param.name().into(),
        from,
        to,
        samples,
        verdict_at_from: verdicts[0],
        verdict_at_to: verdicts[verdicts.len() - 1],
        crossings: out,
    })
}

/// The crossing of a final bracket; for `mu`, the ends are the orders actually analysed.
fn crossing(param: Param, q_max: u32, b: Bracket<Verdict>) -> Result<Crossing> {
    let mut c = Crossing {
        parameter: param.name().into(),
        critical: b.centre(),
        lower: b.lo,
        upper: b.hi,
        verdict_below: b.at_lo,
        verdict_above: b.at_hi,
        lower_order: None,
        upper_order: None,
    };
    if param == Param::Mu {
        let (lo, hi) = (Order::from_f64(b.lo, q_max)?, Order::from_f64(b.hi, q_max)?);
        c.lower = lo.value();
        c.upper = hi.value();
        c.critical = 0.5 * (c.lower + c.upper);
        c.lower_order = Some(format!("{}/{}", lo.p, lo.q));
        c.upper_order = Some(format!("{}/{}", hi.p, hi.q));
    }
    Ok(c)
}
