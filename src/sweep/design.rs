//! Design for performance under robustness constraints: the `(K, omega_o)` that optimises a
//! step-response or bandwidth objective, worst case over an uncertainty box, while every box
//! point meets the limits an engineer signs off (Ms, phase margin, delay margin, noise gain, the
//! sampled loop at `fs`).
//!
//! **Evaluation of one design.** At every box point (the corners and `points - 1` steps along
//! each range): the continuous closed loop must be stable (with the plant's delay), its figures
//! ([`crate::analysis::margins`]) within the limits, with a sampling rate taken with the zero-order
//! hold's equivalent delay `T/2` added to the plant's (the first-order effect of sampling on the
//! loop's phase, which a fast design at a slow rate would otherwise not see), and the sampled loop
//! (the simulator's controller at `fs`, Grünwald–Letnikov) must be stable by the certified
//! sampled verdict ([`crate::analysis::sampled`]) at the design and with the observer bandwidth
//! raised by `sampled_margin` (a safety factor against the sampled limit, which the continuous
//! figures do not see). The objective is the worst over the box:
//! the largest 2 % settling time or ITAE of the sampled unit step, or the smallest closed-loop
//! bandwidth of `V -> Y`.
//!
//! **Search.** A log grid of `(K, omega_o)` (every design in parallel), the best feasible one
//! refined by a compass search in `(log K, log omega_o)` that only moves to feasible, better
//! designs, down to steps of `1e-3` decades. **Active constraints** are read off the result:
//! every limit that a design `1 %` away (in each of the four directions) violates, and a search
//! range bound the design sits on. A design on no active constraint is a local optimum of the
//! objective itself.

use super::point::Base;
use super::row::SolverCache;
use super::tune::UncertaintyBox;
use crate::analysis::sampled::{Implementation, SampledLoop};
use crate::analysis::simulate::Disturbance;
use crate::analysis::simulate::{simulate, SimConfig};
use crate::analysis::stability::Verdict;
use crate::error::{Error, Result};
use crate::math::fractional::FracMethod;
use crate::math::grid::log_space;
use crate::model::{Actuator, Controller};
use rayon::prelude::*;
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
    /// sampling rate, a delay margin (beyond the hold's `T/2`, which the figures include) of at
    /// least one sample `1 / fs` (a sample of computation latency tolerated).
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
    /// The hold's equivalent delay `T/2` (s) added to the plant's for the figures (`None`:
    /// continuous).
    pub hold_delay: Option<f64>,
    /// Where it occurs.
    pub objective_at: Base,
    /// Every constraint at the design.
    pub constraints: Vec<ConstraintReport>,
    /// The names of the active constraints and range bounds (`k_range.hi`, ...).
    pub active: Vec<String>,
    /// Designs evaluated (each over the whole box, or until its first violation).
    pub evaluations: u64,
    /// Remarks.
    pub notes: Vec<String>,
}

/// Per box point figures of one design.
#[derive(Debug, Clone)]
struct PointFigures {
    stable: bool,
    ms: f64,
    phase_margin: f64,
    delay_margin: f64,
    noise_gain: f64,
    sampled: bool,
    objective: f64,
    /// Peak `|u|`, overshoot and undershoot (percent) of the sampled step.
    effort: f64,
    overshoot: f64,
    undershoot: f64,
    /// Unit load step: peak deviation and recovery time (rejection objective).
    load_peak: f64,
    load_recovery: f64,
}

/// A design over the box: `None` figures past the first violation when `full` is off.
#[derive(Debug, Clone)]
struct Evaluation {
    k: f64,
    omega_o: f64,
    feasible: bool,
    /// Worst objective as a cost (smaller is better; `-bandwidth`), `inf` when infeasible.
    cost: f64,
    points: Vec<(Base, PointFigures)>,
    violated: Vec<&'static str>,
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
    validate(base, uncertainty, spec)?;
    let points = uncertainty.grid_points(&base.with_b_fixed());
    let ks = log_space(spec.k_range.0, spec.k_range.1, spec.grid);
    let ws = log_space(spec.omega_o_range.0, spec.omega_o_range.1, spec.grid);
    let designs: Vec<(f64, f64)> = ks
        .iter()
        .flat_map(|&k| ws.iter().map(move |&w| (k, w)))
        .collect();
    let ctx = Context {
        controller,
        points: &points,
        spec,
    };
    let results: Vec<Evaluation> = designs
        .par_iter()
        .map_init(SolverCache::default, |cache, &(k, w)| {
            ctx.evaluate(k, w, false, cache)
        })
        .collect::<Result<_>>()?;
    let mut evaluations = results.len() as u64;
    let mut best = results
        .into_iter()
        .filter(|e| e.feasible)
        .min_by(|a, b| a.cost.total_cmp(&b.cost))
        .ok_or_else(|| {
            Error::Numerical(format!(
                "no design on the {0} x {0} grid of K in [{1}, {2}], omega_o in [{3}, {4}] meets every limit over the box: widen the ranges or relax the limits",
                spec.grid, spec.k_range.0, spec.k_range.1, spec.omega_o_range.0, spec.omega_o_range.1
            ))
        })?;
    let mut cache = SolverCache::default();
    evaluations += refine(&ctx, &mut best, &mut cache)?;
    // The design over the whole box, and its neighbours 1 % away for the active constraints.
    let full = ctx.evaluate(best.k, best.omega_o, true, &mut cache)?;
    let mut active: Vec<String> = Vec::new();
    let mut notes = Vec::new();
    for (dk, dw) in DIRECTIONS {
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
    if active.is_empty() {
        notes.push("no limit is active: the design is a local optimum of the objective".into());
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
        notes,
    })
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

/// The compass search from `best` in `(log K, log omega_o)`: moves only to feasible, better
/// designs, steps halved down to `1e-3` decades. Returns the designs evaluated.
fn refine(ctx: &Context<'_>, best: &mut Evaluation, cache: &mut SolverCache) -> Result<u64> {
    let spec = ctx.spec;
    let mut evaluations = 0;
    let clamp = |x: f64, (lo, hi): (f64, f64)| x.clamp(lo, hi);
    let mut step = ((spec.k_range.1 / spec.k_range.0).log10() / (spec.grid - 1) as f64)
        .max((spec.omega_o_range.1 / spec.omega_o_range.0).log10() / (spec.grid - 1) as f64)
        / 2.0;
    while step > 1e-3 {
        let mut improved = false;
        for (dk, dw) in DIRECTIONS {
            let k = clamp(best.k * 10f64.powf(dk * step), spec.k_range);
            let w = clamp(best.omega_o * 10f64.powf(dw * step), spec.omega_o_range);
            if (k, w) == (best.k, best.omega_o) {
                continue;
            }
            let cand = ctx.evaluate(k, w, false, cache)?;
            evaluations += 1;
            if cand.feasible && cand.cost < best.cost {
                *best = cand;
                improved = true;
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    Ok(evaluations)
}

const DIRECTIONS: [(f64, f64); 4] = [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)];

/// `x > limit`, a NaN figure counting as a violation.
fn above(x: f64, limit: f64) -> bool {
    x.is_nan() || x > limit
}

/// `x < limit`, a NaN figure counting as a violation.
fn below(x: f64, limit: f64) -> bool {
    x.is_nan() || x < limit
}

fn push_unique(v: &mut Vec<String>, s: &str) {
    if !v.iter().any(|x| x == s) {
        v.push(s.to_string());
    }
}

struct Context<'a> {
    controller: Controller,
    points: &'a [Base],
    spec: &'a DesignSpec,
}

impl Context<'_> {
    /// Evaluate `(k, omega_o)` over the box; without `full`, stop at the first violation.
    fn evaluate(
        &self,
        k: f64,
        omega_o: f64,
        full: bool,
        cache: &mut SolverCache,
    ) -> Result<Evaluation> {
        let limits = &self.spec.limits;
        let mut out = Evaluation {
            k,
            omega_o,
            feasible: true,
            cost: f64::NEG_INFINITY,
            points: Vec::with_capacity(self.points.len()),
            violated: Vec::new(),
        };
        for p in self.points {
            let mut b = p.clone();
            b.k = k;
            b.omega_o = omega_o;
            let (order, params) = cache.resolve(&b)?;
            let fs = self.spec.sampling.map(|s| s.fs);
            // The figures of the sampled loop: the hold's equivalent delay T/2 added.
            let mut held = b.clone();
            if let Some(f) = fs {
                held.delay += 0.5 / f;
            }
            let m = cache.margins(self.controller, order, &held, &params, fs)?;
            let mut f = PointFigures {
                stable: m.verdict == Verdict::Stable,
                ms: m.ms,
                phase_margin: m.phase_margin_deg.unwrap_or(f64::INFINITY),
                delay_margin: if m.verdict == Verdict::Stable {
                    m.delay_margin.unwrap_or(f64::INFINITY)
                } else {
                    0.0
                },
                noise_gain: m.noise_gain_nyquist.unwrap_or(m.noise_gain_hf),
                sampled: true,
                objective: f64::INFINITY,
                effort: 0.0,
                overshoot: 0.0,
                undershoot: 0.0,
                load_peak: f64::NAN,
                load_recovery: f64::NAN,
            };
            let mut violated: Vec<&'static str> = Vec::new();
            if !f.stable {
                violated.push("stable");
            }
            if limits.max_ms.is_some_and(|l| above(f.ms, l)) {
                violated.push("ms");
            }
            if limits
                .min_phase_margin
                .is_some_and(|l| below(f.phase_margin, l))
            {
                violated.push("phase_margin_deg");
            }
            if limits
                .min_delay_margin
                .is_some_and(|l| below(f.delay_margin, l))
            {
                violated.push("delay_margin");
            }
            if limits
                .max_noise_gain
                .is_some_and(|l| above(f.noise_gain, l))
            {
                violated.push("noise_gain");
            }
            if f.stable && (full || violated.is_empty()) {
                self.run_figures(&b, params, omega_o, &m, &mut f, &mut violated)?;
            }
            if !violated.is_empty() {
                out.feasible = false;
                for v in violated {
                    if !out.violated.contains(&v) {
                        out.violated.push(v);
                    }
                }
            }
            out.cost = out.cost.max(f.objective);
            out.points.push((b, f));
            if !out.feasible && !full {
                break;
            }
        }
        if !out.feasible {
            out.cost = f64::INFINITY;
        }
        Ok(out)
    }

    /// The figures of one box point's simulated runs (the sampled step, the load step) and the
    /// certified sampled verdict, with the limits they violate; without a sampling rate, the
    /// continuous bandwidth objective.
    fn run_figures(
        &self,
        b: &Base,
        params: crate::model::Params,
        omega_o: f64,
        m: &crate::analysis::margins::Margins,
        f: &mut PointFigures,
        violated: &mut Vec<&'static str>,
    ) -> Result<()> {
        let limits = &self.spec.limits;
        if let Some(s) = self.spec.sampling {
            let cfg = SimConfig {
                controller: self.controller,
                mu: b.mu,
                params,
                fs: s.fs,
                t_end: s.t_end,
                method: FracMethod::Gl,
                reference: 1.0,
                disturbance: Disturbance::None,
                plant: b.plant()?,
                actuator: s.actuator,
                observer_input: Default::default(),
                load: Disturbance::None,
                noise: None,
            };
            let run = simulate(&cfg)?;
            let certified_stable = |cfg: &SimConfig| -> Result<bool> {
                Ok(
                    SampledLoop::new(cfg, Implementation::Simulated)?.verdict_only()
                        == Verdict::Stable,
                )
            };
            f.sampled = certified_stable(&cfg)?;
            if f.sampled && s.sampled_margin > 1.0 {
                let mut wider = cfg.clone();
                let q = crate::model::Params::with_omega_o(
                    params.a0,
                    params.b0,
                    params.b,
                    params.k,
                    omega_o * s.sampled_margin,
                );
                wider.params = q;
                f.sampled = certified_stable(&wider)?;
            }
            if !f.sampled {
                violated.push("sampled");
            }
            f.effort = run.u.iter().fold(0.0f64, |m, u| m.max(u.abs()));
            f.overshoot = run.metrics.overshoot_percent;
            f.undershoot = crate::analysis::simulate::undershoot_percent(&run.y, 1.0);
            if limits.max_effort.is_some_and(|l| above(f.effort, l)) {
                violated.push("effort");
            }
            if limits.max_overshoot.is_some_and(|l| above(f.overshoot, l)) {
                violated.push("overshoot_percent");
            }
            if limits
                .max_undershoot
                .is_some_and(|l| above(f.undershoot, l))
            {
                violated.push("undershoot_percent");
            }
            f.objective = match self.spec.objective {
                Objective::Settling => settling_time(&run.t, &run.y, 1.0),
                Objective::Itae => run.metrics.itae,
                Objective::Bandwidth => -m.bandwidth.unwrap_or(0.0),
                Objective::Rejection => {
                    let load = crate::analysis::simulate::load_step_rejection(&cfg)?;
                    f.load_peak = load.peak_deviation;
                    f.load_recovery = load.recovery_time.unwrap_or(f64::INFINITY);
                    load.iae
                }
            };
        } else {
            f.objective = -m.bandwidth.unwrap_or(0.0);
        }
        Ok(())
    }

    fn objective_worst(&self, e: &Evaluation) -> (f64, Base) {
        let (b, f) = e
            .points
            .iter()
            .max_by(|a, b| a.1.objective.total_cmp(&b.1.objective))
            .expect("a box has points");
        let v = match self.spec.objective {
            Objective::Bandwidth => -f.objective,
            _ => f.objective,
        };
        (v, b.clone())
    }

    fn reports(&self, e: &Evaluation, active: &[String]) -> Vec<ConstraintReport> {
        let l = &self.spec.limits;
        let worst = |key: fn(&PointFigures) -> f64, largest: bool| -> (f64, Base) {
            let pick = e.points.iter().max_by(|a, b| {
                let (x, y) = (key(&a.1), key(&b.1));
                if largest {
                    x.total_cmp(&y)
                } else {
                    y.total_cmp(&x)
                }
            });
            let (b, f) = pick.expect("a box has points");
            (key(f), b.clone())
        };
        let mut out = Vec::new();
        let mut push =
            |name: &'static str, sense: &'static str, limit: Option<f64>, (w, at): (f64, Base)| {
                let slack = limit.map(|l| match sense {
                    "<=" => (l - w) / l,
                    ">=" => (w - l) / l,
                    _ => w - l,
                });
                out.push(ConstraintReport {
                    name,
                    sense,
                    limit,
                    worst: w.is_finite().then_some(w),
                    at,
                    slack: slack.filter(|s| s.is_finite()),
                    active: active.iter().any(|a| a == name),
                    proof: POINTS_ONLY,
                });
            };
        push(
            "stable",
            "=",
            Some(1.0),
            worst(|f| f64::from(u8::from(f.stable)), false),
        );
        push("ms", "<=", l.max_ms, worst(|f| f.ms, true));
        push(
            "phase_margin_deg",
            ">=",
            l.min_phase_margin,
            worst(|f| f.phase_margin, false),
        );
        push(
            "delay_margin",
            ">=",
            l.min_delay_margin,
            worst(|f| f.delay_margin, false),
        );
        push(
            "noise_gain",
            "<=",
            l.max_noise_gain,
            worst(|f| f.noise_gain, true),
        );
        if self.spec.sampling.is_some() {
            push(
                "sampled",
                "=",
                Some(1.0),
                worst(|f| f64::from(u8::from(f.sampled)), false),
            );
        }
        // The step's limits and the load step's figures: only when asked for (the table of a
        // tune without them is unchanged).
        if l.max_effort.is_some() {
            push("effort", "<=", l.max_effort, worst(|f| f.effort, true));
        }
        if l.max_overshoot.is_some() {
            push(
                "overshoot_percent",
                "<=",
                l.max_overshoot,
                worst(|f| f.overshoot, true),
            );
        }
        if l.max_undershoot.is_some() {
            push(
                "undershoot_percent",
                "<=",
                l.max_undershoot,
                worst(|f| f.undershoot, true),
            );
        }
        if self.spec.objective == Objective::Rejection {
            push("load_peak", "-", None, worst(|f| f.load_peak, true));
            push("load_recovery", "-", None, worst(|f| f.load_recovery, true));
        }
        out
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
