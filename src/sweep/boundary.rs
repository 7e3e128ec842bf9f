//! Critical values along one parameter: every change between stable and not stable, bisected.

use super::point::{Base, Param};
use super::row::SolverCache;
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

/// The initial samples of a search along `param` over `[from, to]`: `samples` points,
/// logarithmic when both ends are positive and span more than a decade.
fn sample_points(param: Param, from: f64, to: f64, samples: usize) -> Result<Vec<f64>> {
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
    Axis {
        param,
        spacing: if from > 0.0 && to / from > 10.0 {
            Spacing::Log(from, to, samples)
        } else {
            Spacing::Lin(from, to, samples)
        },
    }
    .values()
}

/// A named exponent of the plant cannot be bisected: every value needs a common denominator
/// with `mu` within `q_max`, and a bisection's midpoints have ever more digits.
fn refuse_named_exponent(base: &Base, param: Param) -> Result<()> {
    let (Param::Named(name), Some(text)) = (param, base.plant.as_deref()) else {
        return Ok(());
    };
    let template = crate::model::plant::PlantTemplate::parse(text)?;
    if template
        .index(name)
        .is_some_and(|i| template.is_exponent(i))
    {
        return Err(Error::invalid(
            "vary",
            name,
            "a coefficient: a named exponent's values need a common denominator with mu within q_max, which a bisection's midpoints do not have; sweep it on an axis of decimals (--axis NAME=0.5,0.6,...) or prove a range with robust --uncertain NAME=LO:HI --grow",
        ));
    }
    Ok(())
}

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
    refuse_named_exponent(base, param)?;
    let xs = sample_points(param, from, to, samples)?;
    let mut cache = SolverCache::default();
    let base = &base.with_b_fixed();
    let mut verdict_at = |x: f64| -> Result<Verdict> {
        let mut b = base.clone();
        b.set(param, x);
        let (order, params) = cache.resolve(&b)?;
        Ok(cache.verdict(controller, order, &b, &params)?.verdict)
    };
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

/// A robustness figure of [`crate::analysis::margins`] with a limit: where along a parameter the
/// loop stops meeting it (the contour `Ms = 1.6` of a map, along one line).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Figure {
    /// Peak sensitivity, an upper limit.
    Ms,
    /// Peak complementary sensitivity, an upper limit.
    Mt,
    /// Phase margin (degrees, the crossover nearest to instability), a lower limit.
    PhaseMarginDeg,
    /// Gain margin (dB, nearest to instability; none: infinite), a lower limit.
    GainMarginDb,
    /// Delay margin (s; none for a stable loop: infinite), a lower limit.
    DelayMargin,
    /// `|U/Y|` as omega -> infinity, an upper limit.
    NoiseGain,
    /// Closed-loop bandwidth of `V -> Y` (rad/s), a lower limit.
    Bandwidth,
}

impl Figure {
    /// Every figure, by name.
    pub const ALL: [Figure; 7] = [
        Figure::Ms,
        Figure::Mt,
        Figure::PhaseMarginDeg,
        Figure::GainMarginDb,
        Figure::DelayMargin,
        Figure::NoiseGain,
        Figure::Bandwidth,
    ];

    /// Its name (as in the `margins` JSON).
    pub fn name(self) -> &'static str {
        match self {
            Figure::Ms => "ms",
            Figure::Mt => "mt",
            Figure::PhaseMarginDeg => "phase_margin_deg",
            Figure::GainMarginDb => "gain_margin_db",
            Figure::DelayMargin => "delay_margin",
            Figure::NoiseGain => "noise_gain",
            Figure::Bandwidth => "bandwidth",
        }
    }

    /// `true`: the limit is an upper one (`<=`).
    pub fn is_upper_limit(self) -> bool {
        matches!(self, Figure::Ms | Figure::Mt | Figure::NoiseGain)
    }

    /// The figure's value in `m` (`inf` for a margin that does not exist on a stable loop, NaN
    /// for a gain margin withheld after a cut scan).
    pub fn value(self, m: &crate::analysis::margins::Margins) -> f64 {
        let inf = f64::INFINITY;
        match self {
            Figure::Ms => m.ms,
            Figure::Mt => m.mt,
            Figure::PhaseMarginDeg => m.phase_margin_deg.unwrap_or(inf),
            Figure::GainMarginDb if m.gain_margin_withheld.is_some() => f64::NAN,
            Figure::GainMarginDb => m.gain_margin_db.unwrap_or(inf),
            Figure::DelayMargin => m.delay_margin.unwrap_or(inf),
            Figure::NoiseGain => m.noise_gain_hf,
            Figure::Bandwidth => m.bandwidth.unwrap_or(0.0),
        }
    }

    /// Parse `NAME=LIMIT` (e.g. `ms=1.6`, `phase_margin_deg=45`).
    ///
    /// ```
    /// use foadrc::sweep::Figure;
    /// assert_eq!(Figure::parse_limit("ms=1.6").unwrap(), (Figure::Ms, 1.6));
    /// assert!(Figure::parse_limit("zeta=1").is_err());
    /// ```
    pub fn parse_limit(text: &str) -> Result<(Figure, f64)> {
        let names: Vec<&str> = Figure::ALL.iter().map(|f| f.name()).collect();
        let bad = || {
            Error::invalid(
                "on",
                text,
                "FIGURE=LIMIT, FIGURE one of ms mt phase_margin_deg gain_margin_db delay_margin noise_gain bandwidth",
            )
        };
        let (name, limit) = text.split_once('=').ok_or_else(bad)?;
        let k = names
            .iter()
            .position(|n| *n == name.trim())
            .ok_or_else(bad)?;
        let limit: f64 = limit.trim().parse().map_err(|_| bad())?;
        if !limit.is_finite() {
            return Err(bad());
        }
        Ok((Figure::ALL[k], limit))
    }
}

/// Where a figure crosses its limit along one parameter, refined by bisection.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FigureCrossing {
    /// Midpoint of the final bracket.
    pub critical: f64,
    /// Lower end of the bracket.
    pub lower: f64,
    /// Upper end of the bracket.
    pub upper: f64,
    /// The loop is stable and meets the limit at `lower`.
    pub meets_below: bool,
    /// The same at `upper`.
    pub meets_above: bool,
    /// The figure at `lower` (`null`: infinite).
    pub value_below: Option<f64>,
    /// The figure at `upper`.
    pub value_above: Option<f64>,
}

/// Every place along a parameter where the loop starts or stops meeting a figure's limit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FigureBoundary {
    /// The parameter varied.
    pub parameter: String,
    /// The figure.
    pub figure: Figure,
    /// Its limit.
    pub limit: f64,
    /// `<=` or `>=`.
    pub sense: &'static str,
    /// Range searched.
    pub from: f64,
    /// See `from`.
    pub to: f64,
    /// Initial samples.
    pub samples: usize,
    /// Stable and within the limit at `from`.
    pub meets_at_from: bool,
    /// Stable and within the limit at `to`.
    pub meets_at_to: bool,
    /// The changes, in increasing order.
    pub crossings: Vec<FigureCrossing>,
}

/// Where along `param` in `[from, to]` the loop changes between meeting the limit (stable and
/// the figure within it) and not: sampled as [`boundary`] samples, each change bisected to
/// [`BOUNDARY_RTOL`]. For a figure continuous in the parameter (Ms, phase margin away from a
/// change of crossover count) the critical value is where the figure equals the limit.
pub fn figure_boundary(
    controller: Controller,
    base: &Base,
    param: Param,
    (from, to): (f64, f64),
    samples: usize,
    (figure, limit): (Figure, f64),
) -> Result<FigureBoundary> {
    let xs = sample_points(param, from, to, samples)?;
    if param == Param::Mu {
        return Err(Error::invalid(
            "vary",
            "mu",
            "a parameter other than mu with --on (the figures are functions of p/q)",
        ));
    }
    let mut cache = SolverCache::default();
    let base = &base.with_b_fixed();
    let mut at = |x: f64| -> Result<(bool, f64)> {
        let mut b = base.clone();
        b.set(param, x);
        let (order, params) = cache.resolve(&b)?;
        let m = cache.margins(controller, order, &b, &params, None)?;
        let v = figure.value(&m);
        let within = if figure.is_upper_limit() {
            v <= limit
        } else {
            v >= limit
        };
        Ok((m.verdict == Verdict::Stable && within, v))
    };
    let mut meets = Vec::with_capacity(xs.len());
    for &x in &xs {
        meets.push(at(x)?.0);
    }
    let mut crossings = Vec::new();
    for k in 1..xs.len() {
        if meets[k - 1] == meets[k] {
            continue;
        }
        let start = Bracket {
            lo: xs[k - 1],
            hi: xs[k],
            at_lo: meets[k - 1],
            at_hi: meets[k],
        };
        let done = |lo: f64, hi: f64| Ok(hi - lo <= BOUNDARY_RTOL * lo.abs().max(hi.abs()));
        let b = bisect(
            start,
            Midpoint::Arithmetic,
            200,
            done,
            |x| Ok(at(x)?.0),
            |a, b| a == b,
        )?;
        let finite = |v: f64| v.is_finite().then_some(v);
        crossings.push(FigureCrossing {
            critical: b.centre(),
            lower: b.lo,
            upper: b.hi,
            meets_below: b.at_lo,
            meets_above: b.at_hi,
            value_below: finite(at(b.lo)?.1),
            value_above: finite(at(b.hi)?.1),
        });
    }
    Ok(FigureBoundary {
        parameter: param.name().into(),
        figure,
        limit,
        sense: if figure.is_upper_limit() { "<=" } else { ">=" },
        from,
        to,
        samples,
        meets_at_from: meets[0],
        meets_at_to: meets[meets.len() - 1],
        crossings,
    })
}
