//! Design for performance under robustness constraints: the `(K, omega_o)` that optimises a
//! step-response or bandwidth objective, worst case over an uncertainty box, while every box
//! point meets the limits an engineer signs off (Ms, phase, gain and delay margins, noise gain,
//! the sampled loop at `fs`).
//!
//! **Evaluation of one design** (`design/evaluate.rs`). At every box point (the corners and `points - 1`
//! steps along each range). Without a sampling rate: the continuous closed loop must be stable
//! (with the plant's delay) and its figures ([`crate::analysis::margins`]) within the limits.
//! With a sampling rate `fs`: the continuous loop with the hold's equivalent delay `T/2` added
//! must be stable (a cheap first filter, and the loop that is proven over the box), and the
//! figures constrained and reported are those of the **certified sampled verdict**
//! ([`crate::analysis::sampled`], the simulator's controller at `fs`, Grünwald–Letnikov): the
//! sampled loop stable, its `Ms`, phase, gain and delay margins and its noise gain at the Nyquist
//! frequency, and the sampled loop still stable with the observer bandwidth raised by
//! `sampled_margin` (a safety factor against the sampled limit). The objective is the worst over
//! the box: the largest 2 % settling time, ITAE or load-step IAE of the sampled loop, or the
//! smallest closed-loop bandwidth of `V -> Y`.
//!
//! **Search.** A log grid of `(K, omega_o)` (in parallel, in fixed blocks so that the pruning
//! bound, and with it the result, does not depend on the threads), then compass searches in
//! `(log K, log omega_o)`, moving only to feasible, better designs, down to steps of `1e-3`
//! decades, from the grid's best feasible designs that lie at least two grid steps apart (at
//! most three, in parallel; the grid's best is one, so the result is never worse than a single
//! search from it); the best end wins, and [`Design::search`] says where each ended.
//! Deterministic: no random starts. **Active constraints** are read off the result:
//! every limit that a design `1 %` away (in each of the four directions) violates, and a search
//! range bound the design sits on. A design on no active constraint is a local optimum of the
//! objective itself.

mod active;
mod evaluate;
mod search;
pub mod space;

use super::point::Base;
use super::row::SolverCache;
use super::tune::UncertaintyBox;
use crate::error::{Error, Result};
use crate::math::grid::log_space;
use crate::model::{Actuator, Controller};
use active::active_set_search;
use evaluate::{Bound, Context, Evaluation};
use rayon::prelude::*;
use search::{multi_start, DIRECTIONS};
use serde::Serialize;

/// What a design optimises (worst case over the box).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// Smallest 2 % settling time of the sampled unit step (needs a sampling rate).
    Settling,
    /// Largest closed-loop bandwidth of `V -> Y` (continuous).
    Bandwidth,
    /// Smallest ITAE `sum t |v - y| T` of the sampled unit step (needs a sampling rate).
    Itae,
    /// Smallest IAE `sum |y| T` of the sampled loop's response to a unit load step at the plant
    /// input (reference 0, the load added to the applied `u` from `t = 0`; needs a sampling
    /// rate). The peak deviation and the recovery time are reported beside it.
    Rejection,
}

impl Objective {
    /// The name used by the CLI and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Objective::Settling => "settling",
            Objective::Bandwidth => "bandwidth",
            Objective::Itae => "itae",
            Objective::Rejection => "rejection",
        }
    }

    /// Unit of the objective's value.
    pub fn unit(self) -> &'static str {
        match self {
            Objective::Settling => "s",
            Objective::Bandwidth => "rad/s",
            Objective::Itae => "s^2",
            Objective::Rejection => "s (IAE of y per unit load)",
        }
    }

    /// The search's cost of an objective value, smaller better (`-bandwidth`, the others as
    /// they are); its own inverse (the value of a cost).
    pub fn cost(self, value: f64) -> f64 {
        match self {
            Objective::Bandwidth => -value,
            _ => value,
        }
    }

    fn needs_simulation(self) -> bool {
        !matches!(self, Objective::Bandwidth)
    }
}

impl std::str::FromStr for Objective {
    type Err = Error;
    fn from_str(s: &str) -> Result<Objective> {
        match s {
            "settling" => Ok(Objective::Settling),
            "bandwidth" => Ok(Objective::Bandwidth),
            "itae" => Ok(Objective::Itae),
            "rejection" => Ok(Objective::Rejection),
            _ => Err(Error::invalid(
                "objective",
                s,
                "settling, bandwidth, itae or rejection (or margin for the sector-margin search)",
            )),
        }
    }
}

/// The sampled loop a design must run on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Sampling {
    /// Sampling rate (Hz).
    pub fs: f64,
    /// Horizon of each step response (s).
    pub t_end: f64,
    /// The sampled loop must still behave with `omega_o` multiplied by this (>= 1).
    pub sampled_margin: f64,
    /// The actuator's limits in every simulated run (none: the linear loop); the observer is
    /// fed the applied `u`.
    #[serde(skip_serializing_if = "Actuator::is_none")]
    pub actuator: Actuator,
}

/// Limits every box point must meet (`None`: not constrained, still reported).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct Limits {
    /// Largest peak sensitivity `Ms`.
    pub max_ms: Option<f64>,
    /// Smallest phase margin (degrees, the crossover nearest to instability).
    pub min_phase_margin: Option<f64>,
    /// Smallest gain margin (dB, the phase crossover nearest to instability). Reported for
    /// every sampled design, and for a continuous one only when set.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_gain_margin: Option<f64>,
    /// Smallest delay margin (s).
    pub min_delay_margin: Option<f64>,
    /// Largest feedback noise gain `|U/Y|` (at the Nyquist frequency with a sampling rate, else
    /// as omega -> infinity).
    pub max_noise_gain: Option<f64>,
    /// Largest peak `|u|` of the sampled unit step (the actuator's effort; needs a sampling
    /// rate). Reported only when set.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_effort: Option<f64>,
    /// Largest overshoot of the sampled unit step (percent). Reported only when set.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_overshoot: Option<f64>,
    /// Largest undershoot (the step's initial wrong-way excursion, percent). Reported only when
    /// set.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_undershoot: Option<f64>,
}

impl Limits {
    /// The defaults of `foadrc tune`: `Ms <= 1.6`, phase margin `>= 45` degrees and, with a
    /// sampling rate, a delay margin of the sampled loop (the extra delay it tolerates, the
    /// hold being in it) of at least one sample `1 / fs` (a sample of computation latency).
    pub fn engineering(fs: Option<f64>) -> Limits {
        Limits {
            max_ms: Some(1.6),
            min_phase_margin: Some(45.0),
            min_delay_margin: fs.map(|f| 1.0 / f),
            ..Limits::default()
        }
    }

    fn validate(&self) -> Result<()> {
        let positive = |name: &'static str, v: Option<f64>, what: &'static str| -> Result<()> {
            match v {
                Some(x) if !(x.is_finite() && x > 0.0) => Err(Error::invalid(name, x, what)),
                _ => Ok(()),
            }
        };
        positive("max_ms", self.max_ms, "a peak sensitivity >= 1")?;
        if let Some(m) = self.max_ms {
            if m < 1.0 {
                return Err(Error::invalid("max_ms", m, "a peak sensitivity >= 1"));
            }
        }
        if let Some(pm) = self.min_phase_margin {
            if !(pm.is_finite() && pm > 0.0 && pm < 180.0) {
                return Err(Error::invalid("min_phase_margin", pm, "0 < degrees < 180"));
            }
        }
        positive(
            "min_gain_margin",
            self.min_gain_margin,
            "a gain margin > 0 (dB)",
        )?;
        positive("min_delay_margin", self.min_delay_margin, "a delay > 0 (s)")?;
        positive("max_effort", self.max_effort, "a peak |u| > 0")?;
        for (name, v) in [
            ("max_overshoot", self.max_overshoot),
            ("max_undershoot", self.max_undershoot),
        ] {
            if let Some(x) = v {
                if !(x.is_finite() && x >= 0.0) {
                    return Err(Error::invalid(name, x, "a percentage >= 0"));
                }
            }
        }
        positive("max_noise_gain", self.max_noise_gain, "a gain > 0")
    }

    /// The limits measured on the sampled step response (they need a sampling rate).
    fn step_limits(&self) -> Vec<&'static str> {
        [
            ("max_effort", self.max_effort),
            ("max_overshoot", self.max_overshoot),
            ("max_undershoot", self.max_undershoot),
        ]
        .into_iter()
        .filter_map(|(n, v)| v.map(|_| n))
        .collect()
    }
}

/// What is checked only at the box points (until [`crate::sweep::certified_design`] proves it).
pub const POINTS_ONLY: &str = "checked at points only";

/// What [`design`] searches.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignSpec {
    /// The objective.
    pub objective: Objective,
    /// The limits.
    pub limits: Limits,
    /// The sampled loop (`None`: continuous figures only; then the objective must be bandwidth).
    pub sampling: Option<Sampling>,
    /// Search range of `K`.
    pub k_range: (f64, f64),
    /// Search range of `omega_o`.
    pub omega_o_range: (f64, f64),
    /// Grid points per design axis before the compass search.
    pub grid: usize,
}

/// One constraint's worst case over the box at the chosen design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConstraintReport {
    /// `ms`, `phase_margin_deg`, `delay_margin`, `noise_gain`, `stable`, `sampled`.
    pub name: &'static str,
    /// `<=` or `>=` the limit (`"="` for the pass/fail ones).
    pub sense: &'static str,
    /// The limit (`None`: reported only).
    pub limit: Option<f64>,
    /// The worst value over the box (`stable`, `sampled`: 1 pass, 0 fail; infinite delay
    /// margin: `null`, any delay tolerated).
    pub worst: Option<f64>,
    /// Where it occurs.
    pub at: Base,
    /// `(limit - worst) / limit` for `<=`, `(worst - limit) / limit` for `>=`: how far from
    /// binding (`None` without a limit).
    pub slack: Option<f64>,
    /// A design 1 % away in some direction violates it.
    pub active: bool,
    /// `proven over the box` (by [`crate::sweep::certified_design`]) or `checked at points only`.
    pub proof: &'static str,
}

/// The result of [`design`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Design {
    /// The controller.
    pub controller: Controller,
    /// The objective.
    pub objective: Objective,
    /// `K`.
    #[serde(rename = "K")]
    pub k: f64,
    /// `omega_o`.
    pub omega_o: f64,
    /// The objective's worst value over the box.
    pub objective_value: f64,
    /// The hold's equivalent delay `T/2` (s) added to the plant's for the continuous first
    /// filter and the box proof (`None`: continuous; the figures are the sampled loop's).
    pub hold_delay: Option<f64>,
    /// Where it occurs.
    pub objective_at: Base,
    /// Every constraint at the design.
    pub constraints: Vec<ConstraintReport>,
    /// The names of the active constraints and range bounds (`k_range.hi`, ...).
    pub active: Vec<String>,
    /// Designs evaluated (each over the whole box, or until its first violation).
    pub evaluations: u64,
    /// How the design was searched, and where each local search ended.
    pub search: String,
    /// Remarks.
    pub notes: Vec<String>,
}

/// Find the design (see the module documentation).
///
/// ```
/// use foadrc::sweep::design::{design, DesignSpec, Limits, Objective, Sampling};
/// use foadrc::sweep::{Base, UncertaintyBox};
/// use foadrc::Controller;
/// let spec = DesignSpec {
///     objective: Objective::Bandwidth,
///     limits: Limits { max_ms: Some(1.4), min_phase_margin: Some(50.0), ..Limits::default() },
///     sampling: None,
///     k_range: (10.0, 1000.0),
///     omega_o_range: (10.0, 5000.0),
///     grid: 6,
/// };
/// let nominal = UncertaintyBox { ranges: vec![], points: 2, extra_points: vec![] };
/// let d = design(Controller::Iadrc, &Base::default(), &nominal, &spec).unwrap();
/// let ms = d.constraints.iter().find(|c| c.name == "ms").unwrap();
/// assert!(ms.worst.unwrap() <= 1.4);
/// ```
pub fn design(
    controller: Controller,
    base: &Base,
    uncertainty: &UncertaintyBox,
    spec: &DesignSpec,
) -> Result<Design> {
    design_with(controller, base, uncertainty, spec, &|_| {})
}

/// Where a design search is, for a progress display.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stage {
    /// A feasible design better than every one before it (of the grid, or of a compass
    /// search): what an interrupted search can still give (evaluated at the box points, not
    /// yet refined or certified). From the search's threads, the parallel compass searches
    /// each reporting their own: keep the best of those reported.
    Best {
        /// `K`.
        k: f64,
        /// `omega_o`.
        omega_o: f64,
        /// Its objective's worst value over the box.
        objective_value: f64,
    },
    /// `done` of the grid's `total` designs evaluated.
    Grid {
        /// Designs evaluated.
        done: u64,
        /// Designs on the grid.
        total: u64,
    },
    /// The compass search (designs evaluated so far).
    Refine {
        /// Designs evaluated by the compass search.
        evaluations: u64,
    },
    /// The design and its neighbours over the whole box (the active constraints).
    Neighbours,
    /// The proof over the box, round `round` (0 first; more after counterexamples).
    Proof {
        /// The round.
        round: usize,
    },
}

/// [`design`], telling `progress` where it is (from the search's threads).
pub fn design_with(
    controller: Controller,
    base: &Base,
    uncertainty: &UncertaintyBox,
    spec: &DesignSpec,
    progress: &(dyn Fn(Stage) + Sync),
) -> Result<Design> {
    validate(base, uncertainty, spec)?;
    let points = uncertainty.grid_points(&base.with_b_fixed());
    let (best, evaluations, search) = if points.len() > ACTIVE_SET_ABOVE {
        active_set_search(controller, &points, spec, progress)?
    } else {
        search_on(controller, &points, spec, progress)?
    };
    let ctx = Context {
        controller,
        points: &points,
        spec,
    };
    report(&ctx, best, evaluations, search, progress)
}

/// [`design`] searched on every box point, however many: the reference the active set of a
/// large box is tested against (and a user's way to compare).
pub fn design_on_every_point(
    controller: Controller,
    base: &Base,
    uncertainty: &UncertaintyBox,
    spec: &DesignSpec,
) -> Result<Design> {
    validate(base, uncertainty, spec)?;
    let points = uncertainty.grid_points(&base.with_b_fixed());
    let (best, evaluations, search) = search_on(controller, &points, spec, &|_| {})?;
    let ctx = Context {
        controller,
        points: &points,
        spec,
    };
    report(&ctx, best, evaluations, search, &|_| {})
}

/// Boxes of more grid points than this are searched on an active set of them (the search on
/// the points found worst so far, its design checked at every point, the worst added, until
/// none is violated: `tune`'s README section); smaller ones on every point.
pub const ACTIVE_SET_ABOVE: usize = 16;

/// The search of the module documentation on the box points `points`: the best design, the
/// designs evaluated and the search in words.
fn search_on(
    controller: Controller,
    points: &[Base],
    spec: &DesignSpec,
    progress: &(dyn Fn(Stage) + Sync),
) -> Result<(Evaluation, u64, String)> {
    let ks = log_space(spec.k_range.0, spec.k_range.1, spec.grid);
    let ws = log_space(spec.omega_o_range.0, spec.omega_o_range.1, spec.grid);
    let designs: Vec<(f64, f64)> = ks
        .iter()
        .flat_map(|&k| ws.iter().map(move |&w| (k, w)))
        .collect();
    let ctx = Context {
        controller,
        points,
        spec,
    };
    // The best feasible cost so far: a design whose objective exceeds it at some point cannot
    // be the grid's best (strictly: ties are kept, so the minimum is the one a full grid finds).
    let best_cost = std::sync::Mutex::new(f64::INFINITY);
    let done = std::sync::atomic::AtomicU64::new(0);
    let total = designs.len() as u64;
    let results: Vec<Evaluation> = designs
        .par_iter()
        .map_init(SolverCache::default, |cache, &(k, w)| {
            let lock = || best_cost.lock().unwrap_or_else(|e| e.into_inner());
            let bound = Bound {
                cost: *lock(),
                inclusive: false,
            };
            let e = ctx.evaluate_within(k, w, false, bound, cache)?;
            if e.feasible {
                let mut b = lock();
                if e.cost < *b {
                    *b = e.cost;
                    progress(best_stage(spec, &e));
                }
            }
            let done = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            progress(Stage::Grid { done, total });
            Ok(e)
        })
        .collect::<Result<_>>()?;
    let evaluations = results.len() as u64;
    let stops = first_violations(&results);
    let Some(grid_best) = results
        .iter()
        .filter(|e| e.feasible)
        .map(|e| e.cost)
        .min_by(f64::total_cmp)
    else {
        return Err(infeasible(spec, &stops));
    };
    let (best, more, search) = multi_start(&ctx, results, grid_best, progress)?;
    Ok((best, evaluations + more, search))
}

/// The design `best` over the whole box of `ctx`: its figures at every point, the active
/// constraints (its neighbours 1 % away), the notes.
fn report(
    ctx: &Context<'_>,
    best: Evaluation,
    mut evaluations: u64,
    search: String,
    progress: &(dyn Fn(Stage) + Sync),
) -> Result<Design> {
    let (controller, spec) = (ctx.controller, ctx.spec);
    let mut cache = SolverCache::default();
    progress(Stage::Neighbours);
    // The design over the whole box, and its neighbours 1 % away for the active constraints.
    let full = ctx.evaluate(best.k, best.omega_o, true, &mut cache)?;
    let mut active: Vec<String> = Vec::new();
    let mut notes = Vec::new();
    for &(dk, dw) in &DIRECTIONS[..4] {
        let k = best.k * 1.01f64.powf(dk);
        let w = best.omega_o * 1.01f64.powf(dw);
        if k > spec.k_range.1 || k < spec.k_range.0 {
            push_unique(
                &mut active,
                if dk > 0.0 { "k_range.hi" } else { "k_range.lo" },
            );
            continue;
        }
        if w > spec.omega_o_range.1 || w < spec.omega_o_range.0 {
            let bound = if dw > 0.0 {
                "omega_o_range.hi"
            } else {
                "omega_o_range.lo"
            };
            push_unique(&mut active, bound);
            continue;
        }
        let n = ctx.evaluate(k, w, true, &mut cache)?;
        evaluations += 1;
        for v in &n.violated {
            push_unique(&mut active, v);
        }
        if n.feasible && n.cost < full.cost {
            notes.push(format!(
                "K = {k:.6}, omega_o = {w:.6} (1 % away) is feasible and better ({}): the compass search stopped on a plateau or a ridge",
                n.cost.abs()
            ));
        }
    }
    effort_clip(spec, &full, &mut active, &mut notes);
    if active.is_empty() {
        notes.push(
            "no limit is active: no design 1 % away in K or omega_o is both feasible and better; the best of the local searches (see search), not a proven global optimum".into(),
        );
    }
    if spec.sampling.is_some_and(|s| !s.actuator.is_none()) {
        notes.push(
            "the actuator's limits are in every simulated run (the step, its effort, the load); the margins, verdicts and the sampled check are of the linear loop, limits inactive".into(),
        );
    }
    let constraints = ctx.reports(&full, &active);
    let (objective_value, objective_at) = ctx.objective_worst(&full);
    Ok(Design {
        controller,
        objective: spec.objective,
        k: best.k,
        omega_o: best.omega_o,
        objective_value,
        hold_delay: spec.sampling.map(|s| 0.5 / s.fs),
        objective_at,
        constraints,
        active,
        evaluations,
        search,
        notes,
    })
}

/// The [`Stage::Best`] of a feasible evaluation.
fn best_stage(spec: &DesignSpec, e: &Evaluation) -> Stage {
    Stage::Best {
        k: e.k,
        omega_o: e.omega_o,
        objective_value: spec.objective.cost(e.cost),
    }
}

/// How many grid designs miss each limit first (an evaluation stops at its first violation),
/// most first, and the grid's size.
fn first_violations(results: &[Evaluation]) -> (Vec<(&'static str, usize)>, usize) {
    let mut stops: Vec<(&'static str, usize)> = Vec::new();
    for name in results.iter().filter_map(|e| e.violated.first()) {
        match stops.iter_mut().find(|(n, _)| n == name) {
            Some((_, c)) => *c += 1,
            None => stops.push((name, 1)),
        }
    }
    stops.sort_by_key(|s| std::cmp::Reverse(s.1));
    (stops, results.len())
}

/// No feasible design on the grid: infeasible (not a numerical failure), with the limits that
/// stop the designs.
fn infeasible(spec: &DesignSpec, (stops, total): &(Vec<(&'static str, usize)>, usize)) -> Error {
    Error::Infeasible(format!(
        "no design on the {0} x {0} grid of K in [{1}, {2}], omega_o in [{3}, {4}] meets every limit over the box; the first limit each design misses: {5}: widen the ranges or relax that limit",
        spec.grid, spec.k_range.0, spec.k_range.1, spec.omega_o_range.0, spec.omega_o_range.1,
        stops
            .iter()
            .map(|(n, c)| format!("{n} ({c} of {total})"))
            .collect::<Vec<_>>()
            .join(", ")
    ))
}

/// An actuator that clips `|u|` at or below `--max-effort` makes the limit one that every run
/// meets by saturating: say so, and a run at the clip is the limit reached (active).
fn effort_clip(
    spec: &DesignSpec,
    full: &Evaluation,
    active: &mut Vec<String>,
    notes: &mut Vec<String>,
) {
    if let (Some(limit), Some(s)) = (spec.limits.max_effort, spec.sampling) {
        let reach = s.actuator.u_max.abs().max(s.actuator.u_min.abs());
        if reach.is_finite() && reach <= limit {
            let worst = full
                .points
                .iter()
                .map(|(_, f)| f.effort)
                .fold(0.0f64, f64::max);
            let saturated = worst >= reach * (1.0 - 1e-9);
            notes.push(format!(
                "the actuator keeps |u| <= {} (u in [{}, {}]), so the effort limit {} is met by clipping whatever the design{}",
                crate::format::number(reach),
                crate::format::number(s.actuator.u_min),
                crate::format::number(s.actuator.u_max),
                crate::format::number(limit),
                if saturated {
                    ": the runs saturate (the effort is the actuator's limit, reported as active); without the actuator the same limit is a constraint on the design"
                } else {
                    ": the runs stay inside it"
                }
            ));
            if saturated {
                push_unique(active, "effort");
            }
        }
    }
}

/// Check the search's ranges, grid, limits and sampling against the box (before any work).
fn validate(base: &Base, uncertainty: &UncertaintyBox, spec: &DesignSpec) -> Result<()> {
    uncertainty.check_gain_sign(base)?;
    for (name, (lo, hi)) in [
        ("k_range", spec.k_range),
        ("omega_o_range", spec.omega_o_range),
    ] {
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi) {
            return Err(Error::invalid(name, format!("{lo}:{hi}"), "0 < lo < hi"));
        }
    }
    if spec.grid < 2 {
        return Err(Error::invalid("grid", spec.grid, "at least 2"));
    }
    spec.limits.validate()?;
    match spec.sampling {
        Some(s) => {
            if !(s.fs.is_finite() && s.fs > 0.0) {
                return Err(Error::invalid("fs", s.fs, "a sampling rate > 0 (Hz)"));
            }
            if !(s.t_end.is_finite() && s.t_end > 0.0) {
                return Err(Error::invalid("t_end", s.t_end, "a horizon > 0 (s)"));
            }
            if !(s.sampled_margin.is_finite() && s.sampled_margin >= 1.0) {
                return Err(Error::invalid(
                    "sampled_margin",
                    s.sampled_margin,
                    "a factor >= 1 on omega_o",
                ));
            }
        }
        None if spec.objective.needs_simulation() => {
            return Err(Error::invalid(
                "objective",
                spec.objective.name(),
                "bandwidth without a sampling rate (settling, itae and rejection are measured on the sampled loop: give fs)",
            ))
        }
        None if !spec.limits.step_limits().is_empty() => {
            return Err(Error::invalid(
                "sampling",
                "none",
                "a sampling rate for the limits measured on the sampled step (max_effort, max_overshoot, max_undershoot)",
            ))
        }
        None => {}
    }
    uncertainty.validate()?;
    for &(p, lo, hi) in &uncertainty.ranges {
        base.check(p, lo)?;
        base.check(p, hi)?;
    }
    Ok(())
}

fn push_unique(v: &mut Vec<String>, s: &str) {
    if !v.iter().any(|x| x == s) {
        v.push(s.to_string());
    }
}

/// The 2 % settling time with the last exit from the band interpolated linearly between its
/// samples (a continuous function of the design, unlike the sample index); `inf` if the
/// response has not settled by the end of the horizon.
pub fn settling_time(t: &[f64], y: &[f64], v: f64) -> f64 {
    let band = 0.02 * v.abs();
    let err = |i: usize| (y[i] - v).abs() - band;
    match (0..y.len()).rposition(|i| err(i) > 0.0) {
        None => 0.0,
        Some(i) if i + 1 < y.len() => {
            let (e0, e1) = (err(i), err(i + 1));
            t[i] + (t[i + 1] - t[i]) * e0 / (e0 - e1)
        }
        Some(_) => f64::INFINITY,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settling_time_interpolates_the_last_exit() {
        // y = 1 - e^{-t}: |y - 1| = 0.02 at t = ln 50, to the interpolation error O(dt^2).
        let dt = 1e-3;
        let t: Vec<f64> = (0..=10_000).map(|k| k as f64 * dt).collect();
        let y: Vec<f64> = t.iter().map(|t| 1.0 - (-t).exp()).collect();
        assert!((settling_time(&t, &y, 1.0) - 50f64.ln()).abs() < 1e-7);
        assert_eq!(settling_time(&t, &[1.0; 5], 1.0), 0.0);
        let mut late = vec![1.0; 5];
        late[4] = 1.5;
        assert_eq!(settling_time(&t[..5], &late, 1.0), f64::INFINITY);
    }
}
