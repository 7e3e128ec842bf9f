//! One design over the box: the figures at every box point and the limits they violate.
//!
//! **Continuous** (no sampling rate): the closed loop with the plant's delay must be stable and
//! its figures ([`crate::analysis::margins`]) within the limits; the objective is the bandwidth.
//!
//! **Sampled** (a rate `fs`): the continuous loop with the hold's equivalent delay `T/2` added
//! must be stable (the cheap first filter, and the loop [`crate::sweep::certified_design`]
//! proves over the box); then the figures constrained and reported are the **certified sampled
//! verdict's** ([`crate::analysis::sampled`], the simulator's controller at `fs`): the loop
//! stable, `Ms`, the phase, gain and delay margins on the unit circle, the noise gain
//! `|C(e^{j pi})|` at the Nyquist frequency; and the sampled loop stable with `omega_o` raised
//! by `sampled_margin`. Last (only for a design that meets all that at the point), the sampled
//! step and, for the rejection objective, the load step are simulated.

use super::ConstraintReport;
use super::{settling_time, DesignSpec, Objective, POINTS_ONLY};
use crate::analysis::sampled::{Implementation, SampledLoop};
use crate::analysis::simulate::{simulate, Disturbance, SimConfig};
use crate::analysis::stability::Verdict;
use crate::error::Result;
use crate::math::fractional::FracMethod;
use crate::model::{Controller, Params};
use crate::sweep::point::Base;
use crate::sweep::row::SolverCache;
use std::f64::consts::PI;

/// Per box point figures of one design.
#[derive(Debug, Clone)]
pub(super) struct PointFigures {
    stable: bool,
    ms: f64,
    phase_margin: f64,
    gain_margin: f64,
    delay_margin: f64,
    noise_gain: f64,
    sampled: bool,
    pub(super) objective: f64,
    /// Peak `|u|`, overshoot and undershoot (percent) of the sampled step.
    pub(super) effort: f64,
    overshoot: f64,
    undershoot: f64,
    /// Unit load step: peak deviation and recovery time (rejection objective).
    load_peak: f64,
    load_recovery: f64,
}

impl PointFigures {
    /// Ms, the `[phase, gain, delay]` margins (`None`: no crossing, infinite) and the noise gain
    /// of a loop; the delay margin is 0 unless the loop is `stable` (a figure of a stable loop).
    fn set_margins(&mut self, stable: bool, ms: f64, margins: [Option<f64>; 3], noise_gain: f64) {
        let [pm, gm, dm] = margins.map(|m| m.unwrap_or(f64::INFINITY));
        self.ms = ms;
        self.phase_margin = pm;
        self.gain_margin = gm;
        self.delay_margin = if stable { dm } else { 0.0 };
        self.noise_gain = noise_gain;
    }

    /// How far the figure behind limit `name` is past `limits` (the ratio to the limit, or
    /// the excess in percentage points for overshoot and undershoot; infinite for a loop that
    /// is not stable or a figure that is not known): the active set's measure of the worst
    /// point.
    pub(super) fn excess(&self, name: &str, limits: &super::Limits) -> f64 {
        let ratio = |x: f64, limit: Option<f64>, larger_worse: bool| -> f64 {
            match limit {
                Some(_) if x.is_nan() => f64::INFINITY,
                Some(l) if larger_worse => x / l,
                Some(l) => l / x,
                None => 0.0,
            }
        };
        match name {
            "ms" => ratio(self.ms, limits.max_ms, true),
            "phase_margin_deg" => ratio(self.phase_margin, limits.min_phase_margin, false),
            "gain_margin_db" => ratio(self.gain_margin, limits.min_gain_margin, false),
            "delay_margin" => ratio(self.delay_margin, limits.min_delay_margin, false),
            "noise_gain" => ratio(self.noise_gain, limits.max_noise_gain, true),
            "effort" => ratio(self.effort, limits.max_effort, true),
            "overshoot" => limits.max_overshoot.map_or(0.0, |l| self.overshoot - l),
            "undershoot" => limits.max_undershoot.map_or(0.0, |l| self.undershoot - l),
            _ => f64::INFINITY,
        }
    }

    fn new() -> PointFigures {
        PointFigures {
            stable: false,
            ms: f64::NAN,
            phase_margin: f64::NAN,
            gain_margin: f64::NAN,
            delay_margin: 0.0,
            noise_gain: f64::NAN,
            sampled: false,
            objective: f64::INFINITY,
            effort: 0.0,
            overshoot: 0.0,
            undershoot: 0.0,
            load_peak: f64::NAN,
            load_recovery: f64::NAN,
        }
    }
}

/// A design over the box: `None` figures past the first violation when `full` is off.
#[derive(Debug, Clone)]
pub(super) struct Evaluation {
    pub(super) k: f64,
    pub(super) omega_o: f64,
    pub(super) feasible: bool,
    /// Worst objective as a cost (smaller is better; `-bandwidth`), `inf` when infeasible.
    pub(super) cost: f64,
    pub(super) points: Vec<(Base, PointFigures)>,
    pub(super) violated: Vec<&'static str>,
}

/// `x > limit`, a NaN figure counting as a violation.
fn above(x: f64, limit: f64) -> bool {
    x.is_nan() || x > limit
}

/// `x < limit`, a NaN figure counting as a violation.
fn below(x: f64, limit: f64) -> bool {
    x.is_nan() || x < limit
}

/// A cost a design must stay under to be of use (a search's best so far): past it, a design's
/// evaluation stops (it cannot be chosen).
#[derive(Debug, Clone, Copy)]
pub(super) struct Bound {
    pub(super) cost: f64,
    /// Stop at a point whose objective equals the cost too (a search that moves only to
    /// strictly better designs); else only above it (a grid's minimum keeps its ties).
    pub(super) inclusive: bool,
}

impl Bound {
    pub(super) const NONE: Bound = Bound {
        cost: f64::INFINITY,
        inclusive: false,
    };

    pub(super) fn exceeded(self, objective: f64) -> bool {
        objective > self.cost || (self.inclusive && objective == self.cost)
    }
}

pub(super) struct Context<'a> {
    pub(super) controller: Controller,
    pub(super) points: &'a [Base],
    pub(super) spec: &'a DesignSpec,
}

impl Context<'_> {
    /// Evaluate `(k, omega_o)` over the box; without `full`, stop at the first violation.
    pub(super) fn evaluate(
        &self,
        k: f64,
        omega_o: f64,
        full: bool,
        cache: &mut SolverCache,
    ) -> Result<Evaluation> {
        self.evaluate_within(k, omega_o, full, Bound::NONE, cache)
    }

    /// [`Self::evaluate`], stopping (without `full`) as soon as a point's objective exceeds
    /// `bound` too: such a design is infeasible for the search (it cannot be chosen). Without
    /// `full` the points are taken from the one that stopped the last design on (the same set,
    /// so the same verdict and cost; only the work differs).
    pub(super) fn evaluate_within(
        &self,
        k: f64,
        omega_o: f64,
        full: bool,
        bound: Bound,
        cache: &mut SolverCache,
    ) -> Result<Evaluation> {
        let mut out = Evaluation {
            k,
            omega_o,
            feasible: true,
            cost: f64::NEG_INFINITY,
            points: Vec::with_capacity(self.points.len()),
            violated: Vec::new(),
        };
        let n = self.points.len();
        let start = if full { 0 } else { cache.first_point % n };
        for index in (0..n).map(|i| (start + i) % n) {
            let p = &self.points[index];
            let mut b = p.clone();
            b.k = k;
            b.omega_o = omega_o;
            let (f, violated) = match self.spec.sampling {
                None => self.continuous_point(&b, cache)?,
                Some(_) => self.sampled_point(&b, full, cache)?,
            };
            if !violated.is_empty() {
                out.feasible = false;
                for v in violated {
                    if !out.violated.contains(&v) {
                        out.violated.push(v);
                    }
                }
            }
            out.cost = out.cost.max(f.objective);
            let beyond = bound.exceeded(f.objective);
            out.points.push((b, f));
            if !full && (beyond || !out.feasible) {
                out.feasible = false;
                cache.first_point = index;
                break;
            }
        }
        if !out.feasible {
            out.cost = f64::INFINITY;
        }
        Ok(out)
    }

    /// The continuous loop's figures at one box point (the bandwidth objective).
    fn continuous_point(
        &self,
        b: &Base,
        cache: &mut SolverCache,
    ) -> Result<(PointFigures, Vec<&'static str>)> {
        let (order, params) = cache.resolve(b)?;
        let m = cache.margins(self.controller, order, b, &params, None)?;
        let mut f = PointFigures::new();
        f.stable = m.verdict == Verdict::Stable;
        // A withheld gain margin is unknown (NaN: a limit on it is not met), not infinite.
        let gm = match m.gain_margin_withheld {
            Some(_) => Some(f64::NAN),
            None => m.gain_margin_db,
        };
        f.set_margins(
            f.stable,
            m.ms,
            [m.phase_margin_deg, gm, m.delay_margin],
            m.noise_gain_hf,
        );
        f.sampled = true;
        let mut violated = Vec::new();
        if !f.stable {
            violated.push("stable");
        }
        self.margin_limits(&f, &mut violated);
        if f.stable {
            f.objective = -m.bandwidth.unwrap_or(0.0);
        }
        Ok((f, violated))
    }

    /// The sampled loop's figures at one box point (see the module documentation); past the
    /// first violation only when `full`.
    fn sampled_point(
        &self,
        b: &Base,
        full: bool,
        cache: &mut SolverCache,
    ) -> Result<(PointFigures, Vec<&'static str>)> {
        let s = self.spec.sampling.expect("a sampled design");
        let (order, params) = cache.resolve(b)?;
        let mut held = b.clone();
        held.delay += 0.5 / s.fs;
        let mut f = PointFigures::new();
        let mut violated = Vec::new();
        f.stable = cache
            .verdict(self.controller, order, &held, &params)?
            .verdict
            == Verdict::Stable;
        if !f.stable {
            violated.push("stable");
            if !full {
                return Ok((f, violated));
            }
        }
        let cfg = self.sim_config(b, params)?;
        let lp = SampledLoop::new(&cfg, Implementation::Simulated)?;
        let v = lp.verdict();
        f.sampled = v.verdict == Verdict::Stable;
        f.set_margins(
            f.sampled,
            v.ms,
            [v.phase_margin_deg, v.gain_margin_db, v.delay_margin],
            lp.controller_response(PI).norm(),
        );
        if f.sampled && s.sampled_margin > 1.0 {
            let mut wider = cfg.clone();
            wider.params = Params::with_omega_o(
                params.a0,
                params.b0,
                params.b,
                params.k,
                b.omega_o * s.sampled_margin,
            );
            f.sampled = SampledLoop::new(&wider, Implementation::Simulated)?.verdict_only()
                == Verdict::Stable;
        }
        if !f.sampled {
            violated.push("sampled");
        }
        self.margin_limits(&f, &mut violated);
        if f.stable && f.sampled && (full || violated.is_empty()) {
            self.run_figures(&cfg, &mut f, &mut violated, cache, b, order)?;
        }
        Ok((f, violated))
    }

    /// The limits on `Ms` and the margins that `f` violates.
    fn margin_limits(&self, f: &PointFigures, violated: &mut Vec<&'static str>) {
        let l = &self.spec.limits;
        if l.max_ms.is_some_and(|x| above(f.ms, x)) {
            violated.push("ms");
        }
        if l.min_phase_margin.is_some_and(|x| below(f.phase_margin, x)) {
            violated.push("phase_margin_deg");
        }
        if l.min_gain_margin.is_some_and(|x| below(f.gain_margin, x)) {
            violated.push("gain_margin_db");
        }
        if l.min_delay_margin.is_some_and(|x| below(f.delay_margin, x)) {
            violated.push("delay_margin");
        }
        if l.max_noise_gain.is_some_and(|x| above(f.noise_gain, x)) {
            violated.push("noise_gain");
        }
    }

    /// The simulated run of box point `b` at the design's sampling rate (the sampled step).
    fn sim_config(&self, b: &Base, params: Params) -> Result<SimConfig> {
        let s = self.spec.sampling.expect("a sampled design");
        Ok(SimConfig {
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
        })
    }

    /// The figures of one box point's simulated runs (the sampled step, the load step), with
    /// the limits they violate.
    fn run_figures(
        &self,
        cfg: &SimConfig,
        f: &mut PointFigures,
        violated: &mut Vec<&'static str>,
        cache: &mut SolverCache,
        b: &Base,
        order: crate::math::order::Order,
    ) -> Result<()> {
        let limits = &self.spec.limits;
        let run = simulate(cfg)?;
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
            Objective::Bandwidth => {
                // The closed-loop bandwidth of the continuous loop with the hold's T/2.
                let mut held = b.clone();
                held.delay += 0.5 / cfg.fs;
                let m = cache.margins(self.controller, order, &held, &cfg.params, Some(cfg.fs))?;
                -m.bandwidth.unwrap_or(0.0)
            }
            Objective::Rejection => {
                let load = crate::analysis::simulate::load_step_rejection(cfg)?;
                f.load_peak = load.peak_deviation;
                f.load_recovery = load.recovery_time.unwrap_or(f64::INFINITY);
                load.iae
            }
        };
        Ok(())
    }

    pub(super) fn objective_worst(&self, e: &Evaluation) -> (f64, Base) {
        let (b, f) = e
            .points
            .iter()
            .max_by(|a, b| a.1.objective.total_cmp(&b.1.objective))
            .expect("a box has points");
        (self.spec.objective.cost(f.objective), b.clone())
    }

    pub(super) fn reports(&self, e: &Evaluation, active: &[String]) -> Vec<ConstraintReport> {
        let l = &self.spec.limits;
        let sampled = self.spec.sampling.is_some();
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
        // The gain margin: a row of the sampled figures, or of a continuous design that limits it
        // (a continuous tune's table is otherwise unchanged).
        if sampled || l.min_gain_margin.is_some() {
            push(
                "gain_margin_db",
                ">=",
                l.min_gain_margin,
                worst(|f| f.gain_margin, false),
            );
        }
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
        if sampled {
            push(
                "sampled",
                "=",
                Some(1.0),
                worst(|f| f64::from(u8::from(f.sampled)), false),
            );
        }
        // The step's limits and the load step's figures: only when asked for.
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
