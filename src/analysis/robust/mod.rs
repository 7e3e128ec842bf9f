//! Robust stability over a box of plant parameters, proven on the continuum.
//!
//! **The principle (zero exclusion).** For every `theta` in the box the closed loop's
//! characteristic function `f(s; theta) = D A + e^{-s tau} N B` (module `enclosure`) is analytic in
//! the open right half-plane of the principal sheet and continuous up to its boundary, and
//! jointly continuous in `theta`. If
//! 1. the loop is stable at one point of the box (the certified point verdict,
//!    [`crate::analysis::stability`] or [`crate::analysis::delay`] with a delay),
//! 2. `f(j omega; theta) != 0` for every `omega` in `[0, Omega]` and every `theta` in the box,
//! 3. `|N B e^{-s tau}| < |D A|` for every `|s| >= Omega` in the closed right half-plane and
//!    every `theta` (the leading terms dominate: the tail bound of `enclosure`, which needs a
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

mod delay_margin;
mod enclosure;
mod grow;
mod phase_margin;
mod search;

pub use delay_margin::DelayMarginProof;
pub use grow::{Growth, MAX_GROWTH};
pub use phase_margin::PhaseMarginProof;

use crate::analysis::stability::{QuickVerdict, Verdict, VerdictSolver};
use crate::error::{Error, Result};
use crate::math::interval::Interval;
use crate::math::order::Order;
use crate::model::plant::{PlantTemplate, PlantValues};
use crate::model::{CharPoly, Controller, Params};
use enclosure::{Compiled, DimMap};
use search::{tail, Search};
use serde::Serialize;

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

impl RobustLoop {
    /// Check the box against the loop: at least one range, each parameter once, `b` ranges
    /// that exclude 0, delays `>= 0`, names the plant has, exponents within `[0, 20]`, and
    /// `a0`/`b0` only where the plant uses them.
    pub fn validate(&self) -> Result<()> {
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
                    if self.plant.is_exponent(i)
                        && (r.lo < 0.0 || r.hi > crate::model::plant::MAX_EXPONENT as f64)
                    {
                        return Err(Error::invalid(
                            "uncertain",
                            format!("{n}={}:{}", r.lo, r.hi),
                            "an exponent's range within [0, 20]",
                        ));
                    }
                }
                Uncertain::A0 | Uncertain::B0 => {
                    let which = if r.param == Uncertain::A0 {
                        crate::model::PlantParameter::A0
                    } else {
                        crate::model::PlantParameter::B0
                    };
                    if !self.plant.terms().any(|t| t.parameter == Some(which)) {
                        return Err(Error::Parse {
                            name: "uncertain",
                            input: r.param.name().to_string(),
                            reason: format!(
                                "the plant {} has no {} (a range of it would change nothing)",
                                self.plant.text,
                                r.param.name()
                            ),
                        });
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
                let mid = 0.5 * (r.lo + r.hi);
                if r.lo <= v && v <= r.hi {
                    v
                } else if self.is_exponent(&r.param) {
                    simple_decimal_in(r.lo, r.hi, mid)
                } else {
                    mid
                }
            })
            .collect()
    }

    fn is_exponent(&self, p: &Uncertain) -> bool {
        match p {
            Uncertain::Named(n) => self
                .plant
                .index(n)
                .is_some_and(|i| self.plant.is_exponent(i)),
            _ => false,
        }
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
        let (params, values, delay) = self.at(theta);
        let plant = self.plant.instantiate(&values)?.with_delay(delay)?;
        let cp = CharPoly::with_plant_split(self.controller, self.order, &plant, self.q_max)?;
        let mut solver = VerdictSolver::with_method(cp, crate::math::roots::Method::Sparse);
        solver.verdict(&params)
    }

    /// The robustness figures at `theta` (one value per range), by the crossover search of
    /// [`crate::analysis::margins`] (a method independent of the proof).
    pub fn point_margins(&self, theta: &[f64]) -> Result<crate::analysis::margins::Margins> {
        let (params, values, delay) = self.at(theta);
        let plant = self.plant.instantiate(&values)?.with_delay(delay)?;
        crate::analysis::margins::margins(self.controller, self.order, &params, &plant, None)
    }

    /// The loop's parameters, plant values and delay at `theta`.
    fn at(&self, theta: &[f64]) -> (Params, PlantValues, f64) {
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
        (params, values, delay)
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
        self.prove_rotated(opts, None)
    }

    /// [`Self::prove`], with the loop also rotated by `e^{j phi}` for every `phi` in
    /// `[-rotation, rotation]` (an extra dimension of the cells; the phase-margin proof).
    fn prove_rotated(&self, opts: &RobustOptions, rotation: Option<f64>) -> Result<RobustReport> {
        self.validate()?;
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
        if self.order.error > 0.0 {
            // The observer's order is rounded for the w-route's point verdicts and the
            // enclosures alike: the claim is about the loop at p/q, and says so in every format.
            report.notes.push(format!(
                "every verdict here is for mu = {}/{} = {:.9}, not the typed mu = {} (|mu - p/q| = {:.2e}): a loop this close to a boundary can differ; raise --q-max or give the fraction",
                self.order.p,
                self.order.q,
                self.order.p as f64 / self.order.q as f64,
                self.order.mu,
                self.order.error
            ));
        }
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
            &DimMap {
                rotation: rotation.map(|_| self.ranges.len()),
                ..self.dims()
            },
        );
        let mut whole: Vec<Interval> = self
            .ranges
            .iter()
            .map(|r| Interval::new(r.lo, r.hi))
            .collect();
        if let Some(phi) = rotation {
            whole.push(Interval::new(-phi, phi));
        }
        // |S| <= 1/(1 - ratio) above Omega: with a limit on Ms the tail must be tight enough
        // not to decide the bound.
        let target = match opts.max_ms {
            Some(_) => 0.5 * opts.ms_tolerance,
            None => 0.5,
        };
        let Some((omega_max, tail_ratio)) = tail(&compiled, &whole, target) else {
            report.notes.push(
                "the high-frequency end cannot be closed: a leading coefficient may vanish on the box, two leading exponents may meet, the loop is not strictly proper, or a bound of the leading terms under- or overflows double precision (parameters near 1e-308 or 1e308: rescale the problem)"
                    .into(),
            );
            return Ok(report);
        };
        report.omega_max = Some(omega_max);
        let mut search = Search::new(self, &compiled, opts, omega_max, tail_ratio, &whole);
        search.run(&mut report);
        Ok(report)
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
