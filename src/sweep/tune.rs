//! Gain selection: the `(K, omega_o)` with the largest worst-case margin over an uncertainty box.

use super::boundary::BOUNDARY_RTOL;
use super::point::{Base, Param};
use super::row::SolverCache;
use crate::analysis::stability::Verdict;
use crate::error::{Error, Result};
use crate::math::grid::{bisect, log_space, Bracket, Midpoint};
use crate::model::{validate_omega_o, Controller};
use rayon::prelude::*;
use serde::Serialize;

/// An uncertainty box: each listed parameter ranges over `[lo, hi]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UncertaintyBox {
    /// `(parameter, lo, hi)`.
    pub ranges: Vec<(Param, f64, f64)>,
    /// Points per range (>= 2; the corners are always included).
    pub points: usize,
    /// Points added to the grid (`tune`'s certification adds its counterexamples here): the
    /// values of some of the ranged parameters, the others at the base.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub extra_points: Vec<Vec<(Param, f64)>>,
}

impl UncertaintyBox {
    /// Parse `NAME=LO:HI` entries (NAME: mu a0 b0 b delay, or a named parameter of the plant) with `points` per range.
    ///
    /// ```
    /// use foadrc::sweep::{Param, UncertaintyBox};
    /// let b = UncertaintyBox::parse(&["b0=0.5:2".to_string()], 3).unwrap();
    /// assert_eq!(b.ranges, vec![(Param::B0, 0.5, 2.0)]);
    /// assert!(UncertaintyBox::parse(&["K=1:2".to_string()], 3).is_err());
    /// ```
    pub fn parse(entries: &[String], points: usize) -> Result<UncertaintyBox> {
        let mut ranges = Vec::new();
        for u in entries {
            let bad = || Error::invalid("uncertain", u, "NAME=LO:HI, e.g. b0=0.5:2");
            let (name, range) = u.split_once('=').ok_or_else(bad)?;
            let p: Param = name.trim().parse()?;
            if matches!(p, Param::K | Param::OmegaO) {
                return Err(Error::invalid("uncertain", u, "a plant or model parameter (mu a0 b0 b); K and omega_o are the design variables"));
            }
            let (lo, hi) = range.split_once(':').ok_or_else(bad)?;
            let num = |t: &str| t.trim().parse::<f64>().map_err(|_| bad());
            ranges.push((p, num(lo)?, num(hi)?));
        }
        let b = UncertaintyBox {
            ranges,
            points,
            extra_points: vec![],
        };
        b.validate()?;
        Ok(b)
    }

    /// Check the point count and every range (`lo <= hi`, not NaN).
    pub fn validate(&self) -> Result<()> {
        if self.points < 2 {
            return Err(Error::invalid(
                "box_points",
                self.points,
                "at least 2 (the corners)",
            ));
        }
        for &(p, lo, hi) in &self.ranges {
            if lo.is_nan() || hi.is_nan() || lo > hi {
                return Err(Error::invalid("uncertainty range", p.name(), "lo <= hi"));
            }
        }
        Ok(())
    }

    /// Refuse a box over which the plant's gain changes sign: `b0` (or the controller's `b`, or
    /// a named parameter that multiplies every numerator term) ranging over 0. No controller
    /// with one fixed gain estimate `b` can work for both signs; the search would only report
    /// "no design".
    pub fn check_gain_sign(&self, base: &Base) -> Result<()> {
        let text = base.plant.as_deref().unwrap_or(crate::model::DEFAULT_PLANT);
        let template = crate::model::plant::PlantTemplate::parse(text)?;
        let in_every_numerator_term = |p: Param| -> bool {
            let mut terms = template.numerator.iter().peekable();
            terms.peek().is_some()
                && terms.all(|t| match p {
                    Param::B0 => t.parameter == Some(crate::model::PlantParameter::B0),
                    Param::Named(n) => template.index(n).is_some_and(|i| t.factors.contains(&i)),
                    _ => false,
                })
        };
        for &(p, lo, hi) in &self.ranges {
            let gain = p == Param::B || in_every_numerator_term(p);
            if gain && lo <= 0.0 && hi >= 0.0 {
                return Err(Error::Parse {
                    name: "uncertain",
                    input: format!("{}={}:{}", p.name(), lo, hi),
                    reason: if p == Param::B {
                        "the controller's gain estimate b passes through 0 inside the range (the law divides by b): bound it away from 0".to_string()
                    } else {
                        format!(
                            "the plant's gain changes sign inside the range ({} = 0 is in it): no controller with one gain estimate b works for both signs; split the range at 0 and design for each sign, or bound it away from 0",
                            p.name()
                        )
                    },
                });
            }
        }
        Ok(())
    }

    /// Every point of the box grid (`points` per range, corners included), around `base`.
    pub(super) fn grid_points(&self, base: &Base) -> Vec<Base> {
        let mut out = vec![base.clone()];
        for &(p, lo, hi) in &self.ranges {
            let n = self.points;
            let mut next = Vec::with_capacity(out.len() * n);
            for b in &out {
                for k in 0..n {
                    let mut c = b.clone();
                    c.set(p, lo + (hi - lo) * k as f64 / (n - 1) as f64);
                    next.push(c);
                }
            }
            out = next;
        }
        for extra in &self.extra_points {
            let mut c = base.clone();
            for &(p, v) in extra {
                c.set(p, v);
            }
            out.push(c);
        }
        out
    }
}

/// The worst case of one design over the box.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorstCase {
    /// `K`.
    #[serde(rename = "K")]
    pub k: f64,
    /// `omega_o`.
    pub omega_o: f64,
    /// Smallest s-plane margin `q * margin` over the box (radians; negative: unstable
    /// somewhere). This is what [`tune`] maximises: unlike the w-margin it does not shrink with
    /// `q`, so box points of different orders compare fairly.
    pub worst_margin_s: f64,
    /// The w-margin `min |arg w| - pi/(2q)` at the worst point (radians).
    pub worst_margin: f64,
    /// The box point where it occurs.
    pub worst_point: Base,
    /// The verdict there.
    pub worst_verdict: Verdict,
}

fn worst_case(
    controller: Controller,
    points: &[Base],
    k: f64,
    omega_o: f64,
    cache: &mut SolverCache,
) -> Result<WorstCase> {
    let mut worst: Option<WorstCase> = None;
    for p in points {
        let mut b = p.clone();
        b.k = k;
        b.omega_o = omega_o;
        let (order, params) = cache.resolve(&b)?;
        let mut v = cache.verdict(controller, order, &b, &params)?;
        if b.delay > 0.0 {
            // A delayed loop has no roots and so no sector margin: take the delay-free loop's
            // margin, and count it only while the delayed loop is stable.
            let mut free = b.clone();
            free.delay = 0.0;
            let f = cache.verdict(controller, order, &free, &params)?;
            v.margin = f.margin;
            v.margin_s = f.margin_s;
            if v.verdict != Verdict::Stable {
                v.margin = v.margin.map(|m| m.min(0.0));
                v.margin_s = v.margin_s.map(|m| m.min(0.0));
            }
        }
        // A marginal verdict counts as no margin at all.
        let floor = |m: Option<f64>| match (v.verdict, m) {
            (Verdict::Marginal, Some(m)) => m.min(0.0),
            (_, Some(m)) => m,
            (_, None) => f64::NEG_INFINITY,
        };
        let m = floor(v.margin_s);
        if worst.as_ref().is_none_or(|w| m < w.worst_margin_s) {
            worst = Some(WorstCase {
                k,
                omega_o,
                worst_margin_s: m,
                worst_margin: floor(v.margin),
                worst_point: b,
                worst_verdict: v.verdict,
            });
        }
    }
    worst.ok_or_else(|| Error::invalid("box", "empty", "at least one point"))
}

/// Samples of the K range (log spaced) before the stable intervals are bisected.
pub const K_RANGE_SAMPLES: usize = 200;

/// Result of [`tune`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TuneResult {
    /// The controller.
    pub controller: Controller,
    /// The best design found and its worst case.
    pub best: WorstCase,
    /// `omega_o` at which the stable K range is given.
    pub omega_o_for_k_range: f64,
    /// Intervals of K (within the search range) stable over the whole box at that `omega_o`.
    pub stable_k_ranges: Vec<(f64, f64)>,
    /// Designs evaluated.
    pub evaluations: u64,
}

/// Maximise the worst-case s-plane margin (`q * margin`) over the box on a log grid of `(K, omega_o)`, refine by a
/// compass search in log space, and find the K intervals that are stable over the whole box.
pub fn tune(
    controller: Controller,
    base: &Base,
    uncertainty: &UncertaintyBox,
    k_range: (f64, f64),
    omega_o_range: (f64, f64),
    grid: usize,
    omega_o_for_k_range: Option<f64>,
) -> Result<TuneResult> {
    uncertainty.check_gain_sign(base)?;
    for (name, (lo, hi)) in [("k_range", k_range), ("omega_o_range", omega_o_range)] {
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi) {
            return Err(Error::invalid(name, format!("{lo}:{hi}"), "0 < lo < hi"));
        }
    }
    if grid < 2 {
        return Err(Error::invalid("grid", grid, "at least 2"));
    }
    uncertainty.validate()?;
    for &(p, lo, hi) in &uncertainty.ranges {
        base.check(p, lo)?;
        base.check(p, hi)?;
    }
    let points = uncertainty.grid_points(&base.with_b_fixed());
    let ks = log_space(k_range.0, k_range.1, grid);
    let ws = log_space(omega_o_range.0, omega_o_range.1, grid);
    let designs: Vec<(f64, f64)> = ks
        .iter()
        .flat_map(|&k| ws.iter().map(move |&w| (k, w)))
        .collect();
    let results: Vec<WorstCase> = designs
        .par_iter()
        .map_init(SolverCache::default, |cache, &(k, w)| {
            worst_case(controller, &points, k, w, cache)
        })
        .collect::<Result<_>>()?;
    let mut evaluations = (results.len() * points.len()) as u64;
    let mut best = results
        .into_iter()
        .fold(None::<WorstCase>, |b, r| match b {
            Some(b) if b.worst_margin_s >= r.worst_margin_s => Some(b),
            _ => Some(r),
        })
        .ok_or_else(|| Error::Numerical("empty design grid".into()))?;
    // Compass search in (log K, log omega_o), kept inside the ranges.
    let mut cache = SolverCache::default();
    let mut step = ((k_range.1 / k_range.0).log10() / (grid - 1) as f64).max(1e-3);
    while step > 1e-4 {
        let mut improved = false;
        for (dk, dw) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
            let k = (best.k * 10f64.powf(dk * step)).clamp(k_range.0, k_range.1);
            let w = (best.omega_o * 10f64.powf(dw * step)).clamp(omega_o_range.0, omega_o_range.1);
            let cand = worst_case(controller, &points, k, w, &mut cache)?;
            evaluations += points.len() as u64;
            if cand.worst_margin_s > best.worst_margin_s {
                best = cand;
                improved = true;
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    // Stable K intervals at the chosen omega_o.
    let w = omega_o_for_k_range.unwrap_or(best.omega_o);
    validate_omega_o(w)?;
    let ks = log_space(k_range.0, k_range.1, K_RANGE_SAMPLES);
    let mut stable = Vec::with_capacity(ks.len());
    for &k in &ks {
        stable.push(
            worst_case(controller, &points, k, w, &mut cache)?.worst_verdict == Verdict::Stable,
        );
        evaluations += points.len() as u64;
    }
    let mut refine = |lo: f64, hi: f64, lo_stable: bool| -> Result<f64> {
        let start = Bracket {
            lo,
            hi,
            at_lo: lo_stable,
            at_hi: !lo_stable,
        };
        let stable_at = |k: f64| -> Result<bool> {
            Ok(worst_case(controller, &points, k, w, &mut cache)?.worst_verdict == Verdict::Stable)
        };
        let done = |lo: f64, hi: f64| Ok(hi - lo <= BOUNDARY_RTOL * hi);
        let edge = bisect(
            start,
            Midpoint::Arithmetic,
            usize::MAX,
            done,
            stable_at,
            |a, b| a == b,
        )?;
        Ok(edge.centre())
    };
    let mut ranges = Vec::new();
    let mut start: Option<f64> = if stable[0] { Some(ks[0]) } else { None };
    for i in 1..ks.len() {
        if stable[i] != stable[i - 1] {
            let edge = refine(ks[i - 1], ks[i], stable[i - 1])?;
            if stable[i] {
                start = Some(edge);
            } else if let Some(s) = start.take() {
                ranges.push((s, edge));
            }
        }
    }
    if let Some(s) = start {
        ranges.push((s, ks[ks.len() - 1]));
    }
    Ok(TuneResult {
        controller,
        best,
        omega_o_for_k_range: w,
        stable_k_ranges: ranges,
        evaluations,
    })
}
