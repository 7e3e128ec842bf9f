//! Robust stability over a box of plant parameters, proven on the continuum.
//!
//! **The principle (zero exclusion).** For every `theta` in the box the closed loop's
//! characteristic function `f(s; theta) = D A + e^{-s tau} N B` ([`enclosure`]) is analytic in
//! the open right half-plane of the principal sheet and continuous up to its boundary, and
//! jointly continuous in `theta`. If
//! 1. the loop is stable at one point of the box (the certified point verdict,
//!    [`crate::analysis::stability`] or [`crate::analysis::delay`] with a delay),
//! 2. `f(j omega; theta) != 0` for every `omega` in `[0, Omega]` and every `theta` in the box,
//! 3. `|N B e^{-s tau}| < |D A|` for every `|s| >= Omega` in the closed right half-plane and
//!    every `theta` (the leading terms dominate: [`enclosure`]'s tail bound, which needs a
//!    strictly proper loop and a leading coefficient that does not vanish on the box),
//!
//! then the number of right-half-plane zeros is the same for every `theta` (the argument
//! principle on the contour made of the axis segment and the arc of radius `Omega`, on which
//! `f` never vanishes; the box is connected), hence zero: the loop is stable on the whole box.
//! Negative frequencies need no check: `f` has real coefficients, `f(-j omega) = conj f(j omega)`.
//!
//! **Condition 2, proven.** Branch and bound over cells `[omega_lo, omega_hi] x box`: on each,
//! an interval enclosure of `f` with outward rounding ([`crate::math::interval`]) that excludes
//! 0 proves the cell; otherwise the cell is split along the variable whose fixing shrinks the
//! enclosure most. A cell is never proven by sampling, so the verdict cannot be fooled by a
//! zero between samples.
//!
//! **The verdicts.** `robustly stable` is the proof above. `not robustly stable` comes with a
//! point of the box whose point verdict is certified unstable (corners and centre are tried
//! first, then the parameters of cells where `f` comes close to 0). `undecided` when the
//! budget of cells runs out or a cell shrinks to rounding level around a zero of `f` (a box
//! that touches a stability boundary is never proven); the smallest unresolved cells are
//! returned with the reason.
//!
//! **Sensitivity.** With a limit `Ms_max` the same cells prove `|S| = |D A| / |f| <= Ms_max`
//! (`|f|_lo Ms_max >= |D A|_hi`), and the certified upper bound of `Ms` over the box is refined
//! best-first next to the largest value attained at a point.

mod enclosure;

use crate::analysis::stability::{QuickVerdict, Verdict, VerdictSolver};
use crate::error::{Error, Result};
use crate::math::interval::Interval;
use crate::math::order::Order;
use crate::model::plant::{PlantTemplate, PlantValues};
use crate::model::{CharPoly, Controller, Params};
use enclosure::{Compiled, DimMap};
use serde::Serialize;
use std::collections::BinaryHeap;

/// The default budget of cells (the paper's loops over their boxes need a few thousand).
pub const DEFAULT_MAX_CELLS: usize = 200_000;

/// An uncertain quantity of the loop.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Uncertain {
    /// The paper plant's `a0` (also in a user plant's coefficients).
    A0,
    /// The plant gain `b0`.
    B0,
    /// The controller's gain estimate `b` (a gain-estimate mismatch).
    B,
    /// The input delay in seconds.
    Delay,
    /// A named parameter of the plant expression (coefficient or exponent).
    Named(String),
}

impl Uncertain {
    /// The name as the user spells it.
    pub fn name(&self) -> &str {
        match self {
            Uncertain::A0 => "a0",
            Uncertain::B0 => "b0",
            Uncertain::B => "b",
            Uncertain::Delay => "delay",
            Uncertain::Named(n) => n,
        }
    }
}

/// One uncertain range `lo <= value <= hi`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Range {
    /// What is uncertain.
    pub param: Uncertain,
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl Range {
    /// Parse `NAME=LO:HI` (`b0=0.5:2`, `alpha=1.1:1.3`, `delay=0:0.9`).
    pub fn parse(text: &str) -> Result<Range> {
        let bad = || {
            Error::invalid(
                "uncertain",
                text,
                "NAME=LO:HI with NAME one of a0, b0, b, delay or a named plant parameter, LO <= HI finite",
            )
        };
        let (name, range) = text.split_once('=').ok_or_else(bad)?;
        let (lo, hi) = range.split_once(':').ok_or_else(bad)?;
        let lo: f64 = lo.trim().parse().map_err(|_| bad())?;
        let hi: f64 = hi.trim().parse().map_err(|_| bad())?;
        if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
            return Err(bad());
        }
        let name = name.trim();
        let param = match name {
            "a0" => Uncertain::A0,
            "b0" => Uncertain::B0,
            "b" => Uncertain::B,
            "delay" => Uncertain::Delay,
            other => {
                if matches!(other, "K" | "omega_o" | "beta1" | "beta2" | "mu") {
                    return Err(Error::invalid(
                        "uncertain",
                        text,
                        "a plant quantity (a0, b0, delay, a named plant parameter) or the controller's b: K, omega_o, beta1, beta2 and mu are the design, fixed here",
                    ));
                }
                crate::model::plant::check_name(other)?;
                Uncertain::Named(other.to_string())
            }
        };
        Ok(Range { param, lo, hi })
    }
}

/// A loop with a fixed controller and a plant with uncertain parameters.
#[derive(Debug, Clone)]
pub struct RobustLoop {
    /// The controller.
    pub controller: Controller,
    /// The observer's order.
    pub order: Order,
    /// Nominal loop parameters (`a0`, `b0`, `b` nominal where uncertain).
    pub params: Params,
    /// The plant expression.
    pub plant: PlantTemplate,
    /// Nominal values of its named parameters.
    pub values: PlantValues,
    /// Nominal input delay (seconds).
    pub delay: f64,
    /// The uncertain ranges.
    pub ranges: Vec<Range>,
    /// Bound on `q` for the point verdicts.
    pub q_max: u32,
}

/// Options of the proof.
#[derive(Debug, Clone, PartialEq)]
pub struct RobustOptions {
    /// Most cells evaluated before `undecided`.
    pub max_cells: usize,
    /// Prove `Ms <= max_ms` on the box (and bound `Ms` over it).
    pub max_ms: Option<f64>,
    /// Relative gap at which the `Ms` bound stops refining.
    pub ms_tolerance: f64,
}

impl Default for RobustOptions {
    fn default() -> RobustOptions {
        RobustOptions {
            max_cells: DEFAULT_MAX_CELLS,
            max_ms: None,
            ms_tolerance: 1e-3,
        }
    }
}

/// The verdict over the box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum RobustVerdict {
    /// Proven stable for every point of the box.
    #[serde(rename = "robustly stable")]
    RobustlyStable,
    /// A point of the box is certified unstable.
    #[serde(rename = "not robustly stable")]
    NotRobustlyStable,
    /// Neither proven nor refuted within the budget.
    #[serde(rename = "undecided")]
    Undecided,
}

impl std::fmt::Display for RobustVerdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            RobustVerdict::RobustlyStable => "robustly stable",
            RobustVerdict::NotRobustlyStable => "not robustly stable",
            RobustVerdict::Undecided => "undecided",
        })
    }
}

/// A point of the box, one value per range (in JSON an object `{"b0": 1.25, ...}` in the
/// order of the ranges).
#[derive(Debug, Clone, PartialEq)]
pub struct BoxPoint {
    /// `(name, value)` in the order of the ranges.
    pub values: Vec<(String, f64)>,
}

impl Serialize for BoxPoint {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(self.values.len()))?;
        for (n, v) in &self.values {
            m.serialize_entry(n, v)?;
        }
        m.end()
    }
}

/// A certified-unstable point of the box.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Counterexample {
    /// Where.
    pub point: BoxPoint,
    /// Its point verdict.
    pub verdict: QuickVerdict,
}

/// A cell the proof could not resolve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OpenCell {
    /// Its frequency interval (rad/s).
    pub omega: (f64, f64),
    /// Its ranges, one per uncertain parameter.
    pub ranges: Vec<(String, f64, f64)>,
    /// Why it stayed open.
    pub why: String,
}

/// `Ms` over the box: certified upper bound and the largest value attained at a point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MsBound {
    /// Certified: `|S(j omega; theta)| <= upper` on the whole box.
    pub upper: f64,
    /// Attained at `at` (a lower bound of the true maximum).
    pub attained: f64,
    /// The frequency of the attained value (rad/s).
    pub at_omega: f64,
    /// The point of the box of the attained value.
    pub at: BoxPoint,
    /// The limit asked for, if any, and whether it is proven.
    pub limit: Option<f64>,
    /// `upper <= limit`: proven on the box (`Some(false)`: violated or not decided).
    pub proven: Option<bool>,
    /// `attained > limit`: the point `at` violates the limit.
    pub violated: bool,
}

/// The result over the box.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobustReport {
    /// The verdict.
    pub verdict: RobustVerdict,
    /// The nominal point and its certified verdict.
    pub nominal: BoxPoint,
    /// Its point verdict.
    pub nominal_verdict: QuickVerdict,
    /// A certified-unstable point (for `not robustly stable`).
    pub counterexample: Option<Counterexample>,
    /// `Omega`: above it the leading terms dominate on the whole box (`None`: never shown).
    pub omega_max: Option<f64>,
    /// Cells evaluated.
    pub cells: usize,
    /// The smallest unresolved cells (for `undecided`), at most 5.
    pub open_cells: Vec<OpenCell>,
    /// `Ms` over the box (with a limit, or always when asked).
    pub ms: Option<MsBound>,
    /// Notes (why undecided, what was assumed).
    pub notes: Vec<String>,
}

/// Largest scaling [`RobustLoop::grow`] tries.
pub const MAX_GROWTH: f64 = 64.0;

/// The result of [`RobustLoop::grow`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Growth {
    /// The largest proven scaling (`None`: not even the nominal point is proven stable).
    pub r: Option<f64>,
    /// Proofs run.
    pub proofs: usize,
    /// The verdict of the smallest box tried beyond `r` (its counterexample, if any).
    pub beyond: Option<RobustReport>,
    /// `r` reached [`MAX_GROWTH`] without failing.
    pub capped: bool,
}

/// A cell: a frequency interval and a box.
#[derive(Debug, Clone)]
struct Cell {
    omega: Interval,
    theta: Vec<Interval>,
    depth: u32,
}

impl RobustLoop {
    fn check(&self) -> Result<()> {
        if self.ranges.is_empty() {
            return Err(Error::invalid(
                "uncertain",
                "none",
                "at least one --uncertain NAME=LO:HI",
            ));
        }
        for (i, r) in self.ranges.iter().enumerate() {
            if self.ranges[..i].iter().any(|o| o.param == r.param) {
                return Err(Error::invalid(
                    "uncertain",
                    r.param.name(),
                    "each parameter once",
                ));
            }
            match &r.param {
                Uncertain::B if r.lo <= 0.0 && r.hi >= 0.0 => {
                    return Err(Error::invalid(
                        "uncertain",
                        format!("b={}:{}", r.lo, r.hi),
                        "a range of b that excludes 0 (the law divides by b)",
                    ))
                }
                Uncertain::Delay if r.lo < 0.0 => {
                    return Err(Error::invalid(
                        "uncertain",
                        format!("delay={}:{}", r.lo, r.hi),
                        "delays >= 0 (seconds)",
                    ))
                }
                Uncertain::Named(n) => {
                    let i = self.plant.index(n).ok_or_else(|| Error::Parse {
                        name: "uncertain",
                        input: n.clone(),
                        reason: format!(
                            "the plant {} has no parameter {n:?} (its named parameters: {})",
                            self.plant.text,
                            self.plant.names().join(", ")
                        ),
                    })?;
                    if self.plant.is_exponent(i) && r.lo < 0.0 {
                        return Err(Error::invalid(
                            "uncertain",
                            format!("{n}={}:{}", r.lo, r.hi),
                            "an exponent's range within [0, 20]",
                        ));
                    }
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// The nominal point: each parameter's nominal value where it lies in its range, else the
    /// range's midpoint (for an exponent, the shortest decimal near it inside the range).
    pub fn nominal(&self) -> Vec<f64> {
        self.ranges
            .iter()
            .map(|r| {
                let v = self.value_of(&r.param);
                if r.lo <= v && v <= r.hi {
                    v
                } else {
                    simple_decimal_in(r.lo, r.hi, 0.5 * (r.lo + r.hi))
                }
            })
            .collect()
    }

    fn value_of(&self, p: &Uncertain) -> f64 {
        match p {
            Uncertain::A0 => self.params.a0,
            Uncertain::B0 => self.params.b0,
            Uncertain::B => self.params.b,
            Uncertain::Delay => self.delay,
            Uncertain::Named(n) => self.values.get(n).copied().unwrap_or(f64::NAN),
        }
    }

    fn named_values(&self) -> Vec<f64> {
        self.plant
            .names()
            .iter()
            .map(|n| self.values.get(*n).copied().unwrap_or(f64::NAN))
            .collect()
    }

    fn dims(&self) -> DimMap {
        let mut dims = DimMap {
            named: vec![None; self.plant.names().len()],
            ..DimMap::default()
        };
        for (i, r) in self.ranges.iter().enumerate() {
            match &r.param {
                Uncertain::A0 => dims.a0 = Some(i),
                Uncertain::B0 => dims.b0 = Some(i),
                Uncertain::B => dims.b = Some(i),
                Uncertain::Delay => dims.delay = Some(i),
                Uncertain::Named(n) => {
                    if let Some(k) = self.plant.index(n) {
                        dims.named[k] = Some(i);
                    }
                }
            }
        }
        dims
    }

    fn point(&self, theta: &[f64]) -> BoxPoint {
        BoxPoint {
            values: self
                .ranges
                .iter()
                .zip(theta)
                .map(|(r, &v)| (r.param.name().to_string(), v))
                .collect(),
        }
    }

    /// The certified point verdict at `theta` (one value per range). Named exponents must be
    /// decimals the plant accepts (see [`Self::nominal`]).
    pub fn point_verdict(&self, theta: &[f64]) -> Result<QuickVerdict> {
        let mut params = self.params;
        let mut values = self.values.clone();
        let mut delay = self.delay;
        for (r, &v) in self.ranges.iter().zip(theta) {
            match &r.param {
                Uncertain::A0 => params.a0 = v,
                Uncertain::B0 => params.b0 = v,
                Uncertain::B => params.b = v,
                Uncertain::Delay => delay = v,
                Uncertain::Named(n) => {
                    values.insert(n.clone(), v);
                }
            }
        }
        let plant = self.plant.instantiate(&values)?.with_delay(delay)?;
        let cp = CharPoly::with_plant_split(self.controller, self.order, &plant, self.q_max)?;
        let mut solver = VerdictSolver::with_method(cp, crate::math::roots::Method::Sparse);
        solver.verdict(&params)
    }

    /// Prove or refute stability over the box (see the module doc).
    ///
    /// ```
    /// use foadrc::analysis::robust::{Range, RobustLoop, RobustOptions, RobustVerdict};
    /// use foadrc::model::plant::{PlantTemplate, PlantValues};
    /// use foadrc::{Controller, Order, Params};
    /// let lp = RobustLoop {
    ///     controller: Controller::Ifadrc,
    ///     order: Order::parse("0.8").unwrap(),
    ///     params: Params::paper(),
    ///     plant: PlantTemplate::parse("b0/(s^mu + a0)").unwrap(),
    ///     values: PlantValues::new(),
    ///     delay: 0.0,
    ///     ranges: vec![Range::parse("b0=0.5:2").unwrap(), Range::parse("a0=-20:20").unwrap()],
    ///     q_max: 100,
    /// };
    /// let report = lp.prove(&RobustOptions::default()).unwrap();
    /// assert_eq!(report.verdict, RobustVerdict::RobustlyStable);
    /// ```
    pub fn prove(&self, opts: &RobustOptions) -> Result<RobustReport> {
        self.check()?;
        if let Some(m) = opts.max_ms {
            if !(m.is_finite() && m > 1.0) {
                return Err(Error::invalid("max_ms", m, "a finite limit > 1"));
            }
        }
        if opts.max_cells == 0 {
            return Err(Error::invalid("max_cells", 0, "max_cells >= 1"));
        }
        let nominal = self.nominal();
        let nominal_verdict = self.point_verdict(&nominal)?;
        let mut report = RobustReport {
            verdict: RobustVerdict::Undecided,
            nominal: self.point(&nominal),
            nominal_verdict: nominal_verdict.clone(),
            counterexample: None,
            omega_max: None,
            cells: 0,
            open_cells: vec![],
            ms: None,
            notes: vec![],
        };
        if nominal_verdict.verdict != Verdict::Stable || !nominal_verdict.certified {
            if nominal_verdict.verdict == Verdict::Unstable && nominal_verdict.certified {
                report.verdict = RobustVerdict::NotRobustlyStable;
                report.counterexample = Some(Counterexample {
                    point: report.nominal.clone(),
                    verdict: nominal_verdict,
                });
            } else {
                report.notes.push(format!(
                    "the nominal point's verdict is {} (certified: {}): the proof needs one certified-stable point",
                    nominal_verdict.verdict,
                    nominal_verdict.certified
                ));
            }
            return Ok(report);
        }
        // Corners and centre first: a cheap refutation.
        if let Some(c) = self.refute(&self.corner_points()) {
            report.verdict = RobustVerdict::NotRobustlyStable;
            report.counterexample = Some(c);
            return Ok(report);
        }
        let compiled = Compiled::new(
            self.controller,
            (self.order.p, self.order.q),
            &self.plant,
            &self.named_values(),
            &self.params,
            self.delay,
            &self.dims(),
        );
        let whole: Vec<Interval> = self
            .ranges
            .iter()
            .map(|r| Interval::new(r.lo, r.hi))
            .collect();
        // |S| <= 1/(1 - ratio) above Omega: with a limit on Ms the tail must be tight enough
        // not to decide the bound.
        let target = match opts.max_ms {
            Some(_) => 0.5 * opts.ms_tolerance,
            None => 0.5,
        };
        let Some((omega_max, tail_ratio)) = tail(&compiled, &whole, target) else {
            report.notes.push(
                "the high-frequency end cannot be closed: a leading coefficient may vanish on the box, two leading exponents may meet, or the loop is not strictly proper"
                    .into(),
            );
            return Ok(report);
        };
        report.omega_max = Some(omega_max);
        let mut search = Search::new(self, &compiled, opts, omega_max, tail_ratio, &whole);
        search.run(&mut report);
        Ok(report)
    }

    /// The same loop with every range scaled by `r` about the nominal point:
    /// `[nom - r (nom - lo), nom + r (hi - nom)]`.
    pub fn scaled(&self, r: f64) -> RobustLoop {
        let nominal = self.nominal();
        let mut out = self.clone();
        for (range, &nom) in out.ranges.iter_mut().zip(&nominal) {
            range.lo = nom - r * (nom - range.lo);
            range.hi = nom + r * (range.hi - nom);
            if range.param == Uncertain::Delay {
                range.lo = range.lo.max(0.0);
            }
        }
        out.set_nominal(&nominal);
        out
    }

    /// Pin the nominal values (so a scaled box keeps its centre of scaling).
    fn set_nominal(&mut self, nominal: &[f64]) {
        for (r, &v) in self.ranges.clone().iter().zip(nominal) {
            match &r.param {
                Uncertain::A0 => self.params.a0 = v,
                Uncertain::B0 => self.params.b0 = v,
                Uncertain::B => self.params.b = v,
                Uncertain::Delay => self.delay = v,
                Uncertain::Named(n) => {
                    self.values.insert(n.clone(), v);
                }
            }
        }
    }

    /// The largest scaling `r` of the box about its nominal point that is still proven
    /// (bisected to `1e-3` relative; searched up to `r = 64`), with the verdict just beyond.
    pub fn grow(&self, opts: &RobustOptions) -> Result<Growth> {
        self.check()?;
        let proven = |r: f64| -> (bool, Option<RobustReport>) {
            match self.scaled(r).prove(opts) {
                Ok(rep) => (rep.verdict == RobustVerdict::RobustlyStable, Some(rep)),
                Err(_) => (false, None),
            }
        };
        let (ok0, rep0) = proven(0.0);
        if !ok0 {
            return Ok(Growth {
                r: None,
                proofs: 1,
                beyond: rep0,
                capped: false,
            });
        }
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        let mut proofs = 1;
        let mut beyond;
        loop {
            proofs += 1;
            let (ok, rep) = proven(hi);
            if !ok {
                beyond = rep;
                break;
            }
            lo = hi;
            if hi >= MAX_GROWTH {
                return Ok(Growth {
                    r: Some(hi),
                    proofs,
                    beyond: None,
                    capped: true,
                });
            }
            hi *= 2.0;
        }
        while hi - lo > 1e-3 * hi {
            let mid = 0.5 * (lo + hi);
            proofs += 1;
            let (ok, rep) = proven(mid);
            if ok {
                lo = mid;
            } else {
                hi = mid;
                beyond = rep;
            }
        }
        Ok(Growth {
            r: Some(lo),
            proofs,
            beyond,
            capped: false,
        })
    }

    /// Corners (up to 2^4 of them) and the centre of the box, as valid points.
    fn corner_points(&self) -> Vec<Vec<f64>> {
        let n = self.ranges.len();
        let mut out = vec![self.nominal()];
        let corners = if n <= 4 { 1usize << n } else { 0 };
        for mask in 0..corners {
            out.push(
                self.ranges
                    .iter()
                    .enumerate()
                    .map(|(i, r)| if mask >> i & 1 == 1 { r.hi } else { r.lo })
                    .collect(),
            );
        }
        out.push(self.ranges.iter().map(|r| 0.5 * (r.lo + r.hi)).collect());
        out
    }

    /// The first certified-unstable point among `points` (exponents moved to short decimals
    /// inside their ranges; points whose verdict fails are skipped).
    fn refute(&self, points: &[Vec<f64>]) -> Option<Counterexample> {
        for p in points {
            let p = self.snap(p);
            if let Ok(v) = self.point_verdict(&p) {
                if v.verdict == Verdict::Unstable && v.certified {
                    return Some(Counterexample {
                        point: self.point(&p),
                        verdict: v,
                    });
                }
            }
        }
        None
    }

    /// Exponents to the shortest decimal within 1e-3 of the range width (so `q` stays small).
    fn snap(&self, theta: &[f64]) -> Vec<f64> {
        self.ranges
            .iter()
            .zip(theta)
            .map(|(r, &v)| match &r.param {
                Uncertain::Named(n)
                    if self
                        .plant
                        .index(n)
                        .is_some_and(|i| self.plant.is_exponent(i)) =>
                {
                    let slack = 1e-3 * (r.hi - r.lo);
                    simple_decimal_in((v - slack).max(r.lo), (v + slack).min(r.hi), v)
                }
                _ => v,
            })
            .collect()
    }
}

/// The shortest decimal in `[lo, hi]` nearest `target` (fewest digits after the point).
fn simple_decimal_in(lo: f64, hi: f64, target: f64) -> f64 {
    for digits in 0..=8 {
        let scale = 10f64.powi(digits);
        let x = (target * scale).round() / scale;
        if lo <= x && x <= hi {
            return x;
        }
        for x in [(lo * scale).ceil() / scale, (hi * scale).floor() / scale] {
            if lo <= x && x <= hi {
                return x;
            }
        }
    }
    target.clamp(lo, hi)
}

/// `Omega` and the tail ratio: the smallest power of 2 (from 1 rad/s) at which the leading
/// terms dominate over the whole box with `|N B| <= ratio |D A|`, `ratio <= target`.
fn tail(compiled: &Compiled, whole: &[Interval], target: f64) -> Option<(f64, f64)> {
    let mut rho = 1.0f64;
    for _ in 0..=400 {
        if let Some(ratio) = compiled.tail_ratio(rho, whole) {
            if ratio <= target {
                return Some((rho, ratio));
            }
        }
        rho *= 2.0;
    }
    None
}

/// Cells ordered for the best-first refinement of the `Ms` bound (largest bound first).
struct Ranked {
    bound: f64,
    cell: Cell,
}

impl PartialEq for Ranked {
    fn eq(&self, o: &Self) -> bool {
        self.bound == o.bound
    }
}
impl Eq for Ranked {}
impl PartialOrd for Ranked {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Ranked {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.bound.total_cmp(&o.bound)
    }
}

/// The branch and bound.
struct Search<'a> {
    lp: &'a RobustLoop,
    f: &'a Compiled,
    opts: &'a RobustOptions,
    omega_max: f64,
    tail_ratio: f64,
    whole: &'a [Interval],
    cells: usize,
    refutations: usize,
}

/// Deepest split of one cell (a cell that small is at rounding level).
const MAX_DEPTH: u32 = 200;
/// Point verdicts tried on near-zero cells before giving up on refuting.
const MAX_REFUTATIONS: usize = 48;

impl<'a> Search<'a> {
    fn new(
        lp: &'a RobustLoop,
        f: &'a Compiled,
        opts: &'a RobustOptions,
        omega_max: f64,
        tail_ratio: f64,
        whole: &'a [Interval],
    ) -> Search<'a> {
        Search {
            lp,
            f,
            opts,
            omega_max,
            tail_ratio,
            whole,
            cells: 0,
            refutations: 0,
        }
    }

    /// The initial cells: `[0, omega_0]` and octaves up to `Omega`.
    fn initial(&self) -> Vec<Cell> {
        let low = (self.omega_max * 2f64.powi(-70)).max(1e-9);
        let mut cells = vec![Cell {
            omega: Interval::new(0.0, low),
            theta: self.whole.to_vec(),
            depth: 0,
        }];
        let mut lo = low;
        while lo < self.omega_max {
            let hi = (lo * 2.0).min(self.omega_max);
            cells.push(Cell {
                omega: Interval::new(lo, hi),
                theta: self.whole.to_vec(),
                depth: 0,
            });
            lo = hi;
        }
        cells
    }

    /// `(|f|_lo, |D A|_hi, excludes zero)` on a cell.
    fn bound(&self, cell: &Cell) -> (f64, f64, bool) {
        let parts = self.f.enclose(cell.omega, &cell.theta);
        let f = parts.f();
        (f.abs_lo(), parts.da().abs_hi(), f.excludes_zero())
    }

    fn centre(cell: &Cell) -> (f64, Vec<f64>) {
        let omega = if cell.omega.lo == 0.0 {
            0.0
        } else {
            (cell.omega.lo * cell.omega.hi).sqrt()
        };
        (omega, cell.theta.iter().map(|t| t.mid()).collect())
    }

    /// Split along the variable whose fixing at its midpoint shrinks the enclosure most.
    fn split(&self, cell: &Cell) -> (Cell, Cell) {
        let width = |p: &enclosure::Parts| {
            let f = p.f();
            f.re.width() + f.im.width()
        };
        let mut best = (f64::INFINITY, 0usize);
        // Variable 0 is omega, k >= 1 is theta[k - 1].
        for k in 0..=cell.theta.len() {
            let mut probe = cell.clone();
            if k == 0 {
                let m = Self::omega_mid(cell.omega);
                probe.omega = Interval::point(m);
            } else {
                let m = cell.theta[k - 1].mid();
                if cell.theta[k - 1].width() <= 0.0 {
                    continue;
                }
                probe.theta[k - 1] = Interval::point(m);
            }
            let w = width(&self.f.enclose(probe.omega, &probe.theta));
            if w < best.0 {
                best = (w, k);
            }
        }
        let k = best.1;
        let (mut a, mut b) = (cell.clone(), cell.clone());
        a.depth += 1;
        b.depth += 1;
        if k == 0 {
            let m = Self::omega_mid(cell.omega);
            a.omega = Interval::new(cell.omega.lo, m);
            b.omega = Interval::new(m, cell.omega.hi);
        } else {
            let t = cell.theta[k - 1];
            let m = t.mid();
            a.theta[k - 1] = Interval::new(t.lo, m);
            b.theta[k - 1] = Interval::new(m, t.hi);
        }
        (a, b)
    }

    /// Geometric midpoint (arithmetic for a cell starting at 0: it shrinks toward 0 by 16).
    fn omega_mid(omega: Interval) -> f64 {
        if omega.lo == 0.0 {
            omega.hi / 16.0
        } else {
            (omega.lo * omega.hi).sqrt().clamp(omega.lo, omega.hi)
        }
    }

    fn open(&self, cell: &Cell, why: &str) -> OpenCell {
        OpenCell {
            omega: (cell.omega.lo, cell.omega.hi),
            ranges: self
                .lp
                .ranges
                .iter()
                .zip(&cell.theta)
                .map(|(r, t)| (r.param.name().to_string(), t.lo, t.hi))
                .collect(),
            why: why.to_string(),
        }
    }

    /// Try to refute on a cell where `f` comes close to 0: its box's centre and corners.
    fn try_refute(&mut self, cell: &Cell) -> Option<Counterexample> {
        if self.refutations >= MAX_REFUTATIONS {
            return None;
        }
        self.refutations += 1;
        let n = cell.theta.len();
        let mut points = vec![cell.theta.iter().map(|t| t.mid()).collect::<Vec<_>>()];
        if n <= 3 {
            for mask in 0..(1usize << n) {
                points.push(
                    cell.theta
                        .iter()
                        .enumerate()
                        .map(|(i, t)| if mask >> i & 1 == 1 { t.hi } else { t.lo })
                        .collect(),
                );
            }
        }
        self.lp.refute(&points)
    }

    fn run(&mut self, report: &mut RobustReport) {
        let want_ms = self.opts.max_ms.is_some();
        let mut open: Vec<OpenCell> = Vec::new();
        let mut stack = self.initial();
        stack.reverse();
        // Proven cells with their Ms bound, for the refinement.
        let mut ranked: BinaryHeap<Ranked> = BinaryHeap::new();
        // The largest |S| seen at a point: (value, omega, theta); |S| -> 1 at high frequency.
        let mut attained = (1.0, self.omega_max, Self::centre(&self.initial()[0]).1);
        // Phase 1: zero exclusion.
        while let Some(cell) = stack.pop() {
            self.cells += 1;
            let (f_lo, da_hi, excluded) = self.bound(&cell);
            if excluded {
                if want_ms {
                    let (omega, theta) = Self::centre(&cell);
                    track(self.f, omega, &theta, &mut attained);
                    ranked.push(Ranked {
                        bound: ms_upper(da_hi, f_lo),
                        cell,
                    });
                }
                continue;
            }
            if self.cells >= self.opts.max_cells {
                open.push(self.open(&cell, "the budget of cells ran out"));
                open.extend(stack.iter().take(4).map(|c| self.open(c, "not reached")));
                report.notes.push(format!(
                    "{} cells evaluated (--max-cells): the proof is incomplete",
                    self.cells
                ));
                break;
            }
            // A zero of f nearby? Compare the centre's |f| with the size of its terms.
            let (omega, theta) = Self::centre(&cell);
            let (fv, da) = self.f.point(omega, &theta);
            let scale = da.norm().max(fv.norm());
            let near_zero = fv.norm() <= 1e-3 * scale;
            if near_zero && cell.depth >= 12 {
                if let Some(c) = self.try_refute(&cell) {
                    report.verdict = RobustVerdict::NotRobustlyStable;
                    report.counterexample = Some(c);
                    report.cells = self.cells;
                    return;
                }
            }
            if cell.depth >= MAX_DEPTH {
                open.push(self.open(
                    &cell,
                    "shrank to rounding level with f still possibly 0 (a stability boundary touches the box?)",
                ));
                if open.len() >= 5 {
                    break;
                }
                continue;
            }
            let (a, b) = self.split(&cell);
            stack.push(b);
            stack.push(a);
        }
        report.cells = self.cells;
        if !open.is_empty() {
            open.sort_by(|x, y| {
                let size = |c: &OpenCell| c.omega.1 - c.omega.0;
                size(x).total_cmp(&size(y))
            });
            open.truncate(5);
            report.open_cells = open;
            report.verdict = RobustVerdict::Undecided;
            return;
        }
        report.verdict = RobustVerdict::RobustlyStable;
        if !want_ms {
            return;
        }
        // Phase 2: refine the Ms bound best-first until it meets the attained value (or the
        // limit is decided, or the budget runs out).
        let tail_ms = 1.0 / (1.0 - self.tail_ratio);
        let limit = self.opts.max_ms.unwrap_or(f64::INFINITY);
        loop {
            let top = ranked.peek().map(|r| r.bound).unwrap_or(0.0).max(tail_ms);
            let tight = top <= attained.0 * (1.0 + self.opts.ms_tolerance);
            // A limit inside the gap keeps the refinement going until it is decided.
            let undecided_limit = attained.0 <= limit && limit < top;
            if (tight && !undecided_limit) || attained.0 > limit {
                break;
            }
            if self.cells >= self.opts.max_cells {
                report.notes.push(format!(
                    "the Ms bound stopped at the budget ({} cells): the certified bound and the attained value differ",
                    self.cells
                ));
                break;
            }
            let Some(Ranked { cell, .. }) = ranked.pop() else {
                break;
            };
            if cell.depth >= MAX_DEPTH {
                let (f_lo, da_hi, _) = self.bound(&cell);
                ranked.push(Ranked {
                    bound: ms_upper(da_hi, f_lo),
                    cell,
                });
                report
                    .notes
                    .push("the Ms bound reached rounding level".into());
                break;
            }
            let (a, b) = self.split(&cell);
            for c in [a, b] {
                self.cells += 1;
                let (f_lo, da_hi, _) = self.bound(&c);
                let (omega, theta) = Self::centre(&c);
                track(self.f, omega, &theta, &mut attained);
                ranked.push(Ranked {
                    bound: ms_upper(da_hi, f_lo),
                    cell: c,
                });
            }
        }
        report.cells = self.cells;
        let upper = ranked.peek().map(|r| r.bound).unwrap_or(0.0).max(tail_ms);
        let proven = self.opts.max_ms.map(|m| upper <= m);
        let violated = self.opts.max_ms.is_some_and(|m| attained.0 > m);
        report.ms = Some(MsBound {
            upper,
            attained: attained.0,
            at_omega: attained.1,
            at: self.lp.point(&attained.2),
            limit: self.opts.max_ms,
            proven: if violated { Some(false) } else { proven },
            violated,
        });
    }
}

/// Keep the largest `|S|` at a point in `best`.
fn track(f: &Compiled, omega: f64, theta: &[f64], best: &mut (f64, f64, Vec<f64>)) {
    let (fv, da) = f.point(omega, theta);
    let s = da.norm() / fv.norm();
    if s.is_finite() && s > best.0 {
        *best = (s, omega, theta.to_vec());
    }
}

/// `|D A|_hi / |f|_lo`, rounded up (infinite where `|f|_lo = 0`).
fn ms_upper(da_hi: f64, f_lo: f64) -> f64 {
    if f_lo <= 0.0 {
        return f64::INFINITY;
    }
    crate::math::interval::up(da_hi / f_lo)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_decimals_inside_a_range() {
        assert_eq!(simple_decimal_in(0.7, 0.9, 0.8), 0.8);
        assert_eq!(simple_decimal_in(1.1234, 1.1236, 1.12351), 1.1235);
        assert_eq!(simple_decimal_in(2.0, 2.0, 2.0), 2.0);
        let x = simple_decimal_in(0.123456, 0.123457, 0.1234565);
        assert!((0.123456..=0.123457).contains(&x));
    }

    #[test]
    fn scaling_keeps_the_nominal_point() {
        let lp = RobustLoop {
            controller: Controller::Iadrc,
            order: Order::parse("0.8").unwrap(),
            params: Params::paper(),
            plant: PlantTemplate::parse("b0/(s^mu + a0)").unwrap(),
            values: PlantValues::new(),
            delay: 0.0,
            ranges: vec![
                Range::parse("b0=0.5:2").unwrap(),
                Range::parse("delay=0:0.001").unwrap(),
            ],
            q_max: 100,
        };
        let half = lp.scaled(0.5);
        assert_eq!((half.ranges[0].lo, half.ranges[0].hi), (0.75, 1.5));
        assert_eq!((half.ranges[1].lo, half.ranges[1].hi), (0.0, 0.0005));
        assert_eq!(half.nominal(), vec![1.0, 0.0]);
        let zero = lp.scaled(0.0);
        assert_eq!((zero.ranges[0].lo, zero.ranges[0].hi), (1.0, 1.0));
    }
}
