//! The design search widened beyond `(K, omega_o)`: the controller type, its gain estimate `b`
//! and its fractional order `mu` as search dimensions (`foadrc tune --controller auto
//! --b-range auto --mu-range auto`), since ADRC practice tunes `b` as a gain and the best
//! observer is not known before.
//!
//! **Method.** Per controller, an outer search over the dimensions asked for, each point of
//! which is a whole [`super::design`] (its `(K, omega_o)` grid and compass searches): a grid of
//! [`OUTER_POINTS`] values of one dimension, [`OUTER_POINTS_2D`] per dimension for both (log
//! spaced in `b`, linear in `mu`, `mu` rounded to
//! hundredths so that the loop's `q` stays at most 100), in parallel, then a compass search
//! from the grid's best in `(log10 b, mu)`, moving only to strictly better designs, steps
//! halved down to [`MIN_LOG_STEP_B`] decades in `b` and [`MIN_STEP_MU`] in `mu`.
//! Deterministic. IADRC's observer is of integer order: `mu` is not one of its dimensions. The
//! best design per controller is reported, and the best of those (the objective's worst case
//! over the box; ties to the simpler controller, in the order IADRC, FADRC, IFADRC) is the
//! design chosen. What is claimed is what was searched: the best found on that grid and its
//! compass search, not a global optimum over `(b, mu)`.

use super::{design, Design, DesignSpec};
use crate::error::{Error, Result};
use crate::math::grid::log_space;
use crate::sweep::{Base, Param, UncertaintyBox};
use crate::Controller;
use rayon::prelude::*;
use serde::Serialize;

/// Grid points of one outer dimension before the compass search (both searched: 3 each).
pub const OUTER_POINTS: usize = 5;
/// Grid points per dimension when `b` and `mu` are both searched.
pub const OUTER_POINTS_2D: usize = 3;
/// The compass search in `log10 b` stops below this step (decades: 2.3 % in `b`).
pub const MIN_LOG_STEP_B: f64 = 0.01;
/// The compass search in `mu` stops below this step (the hundredths `mu` is rounded to).
pub const MIN_STEP_MU: f64 = 0.01;

/// What is searched besides `(K, omega_o)`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Space {
    /// The controllers tried (one: that controller's design, searched over `b`/`mu`).
    pub controllers: Vec<Controller>,
    /// The range of the controller's gain estimate `b` (`None`: the base's `b`).
    pub b: Option<(f64, f64)>,
    /// The range of the controller's fractional order `mu` (`None`: the base's `mu`).
    pub mu: Option<(f64, f64)>,
}

impl Space {
    /// `b`'s range for `auto`: a decade either side of the base's `b` (as the commands default
    /// it: `b0`, or a user plant's high-frequency gain).
    pub fn b_auto(base: &Base) -> (f64, f64) {
        let b = base.b_value();
        if b > 0.0 {
            (b / 10.0, b * 10.0)
        } else {
            (b * 10.0, b / 10.0)
        }
    }

    /// `mu`'s range for `auto`: `0.1..1.9`, the open interval `(0, 2)` of fractional observers
    /// a tenth inside its ends.
    pub const MU_AUTO: (f64, f64) = (0.1, 1.9);

    fn validate(&self, base: &Base, uncertainty: &UncertaintyBox) -> Result<()> {
        if self.controllers.is_empty() {
            return Err(Error::invalid(
                "controller",
                "none",
                "one or more of iadrc, fadrc, ifadrc (or auto: all three)",
            ));
        }
        if let Some((lo, hi)) = self.b {
            if !(lo.is_finite() && hi.is_finite() && lo < hi && lo * hi > 0.0) {
                return Err(Error::invalid(
                    "b_range",
                    format!("{lo}:{hi}"),
                    "LO:HI with LO < HI, both finite and of one sign (the law divides by b), or auto",
                ));
            }
            if uncertainty.ranges.iter().any(|r| r.0 == Param::B) {
                return Err(Error::invalid(
                    "b_range",
                    format!("{lo}:{hi}"),
                    "either a searched b (--b-range) or an uncertain one (--uncertain b=LO:HI), not both",
                ));
            }
        }
        if let Some((lo, hi)) = self.mu {
            if !(lo > 0.0 && hi < 2.0 && lo < hi) {
                return Err(Error::invalid(
                    "mu_range",
                    format!("{lo}:{hi}"),
                    "LO:HI with 0 < LO < HI < 2, or auto",
                ));
            }
            if base.plant()?.uses_mu() {
                return Err(Error::invalid(
                    "mu_range",
                    format!("{lo}:{hi}"),
                    "a plant that does not contain mu (--mu-range searches the controller's order; the paper's plant b0/(s^mu + a0) is of order mu: give --plant without mu)",
                ));
            }
            if uncertainty.ranges.iter().any(|r| r.0 == Param::Mu) {
                return Err(Error::invalid(
                    "mu_range",
                    format!("{lo}:{hi}"),
                    "either a searched mu (--mu-range) or an uncertain one, not both",
                ));
            }
        }
        Ok(())
    }
}

/// One controller's best design of the search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpaceRow {
    /// The controller.
    pub controller: Controller,
    /// Its best design's `b`.
    pub b: f64,
    /// Its best design's `mu` (`None`: IADRC, of integer order).
    pub mu: Option<f64>,
    /// The best design (`None`: no point of the search was feasible).
    pub design: Option<Design>,
    /// Why there is no design.
    pub error: Option<String>,
    /// The outer points searched (each a whole `(K, omega_o)` design).
    pub points: usize,
    /// The search range bounds the best design sits on (`b_range.lo`, `mu_range.hi`, ...):
    /// a wider range may do better.
    pub at_bound: Vec<String>,
}

/// The search over [`Space`]: every controller's best, and the one chosen.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpaceSearch {
    /// One row per controller, in [`Space::controllers`]' order.
    pub rows: Vec<SpaceRow>,
    /// The row chosen.
    pub chosen: usize,
    /// How it was searched, in words.
    pub search: String,
}

impl SpaceSearch {
    /// The base of the chosen design (its `b` and `mu` set).
    pub fn chosen_base(&self, base: &Base) -> Base {
        let row = &self.rows[self.chosen];
        at(base, row.b, row.mu)
    }
}

/// Where the search is, for a progress display: `done` outer points of `controller`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SpaceStage {
    /// The controller being searched.
    pub controller: Controller,
    /// Outer points (whole designs) done for it.
    pub done: usize,
}

fn at(base: &Base, b: f64, mu: Option<f64>) -> Base {
    let mut out = base.with_b_fixed();
    out.b = Some(b);
    if let Some(mu) = mu {
        out.mu = mu;
    }
    out
}

/// A design's cost (smaller is better), `inf` without one.
fn cost(d: &Result<Design>) -> f64 {
    match d {
        Ok(d) => d.objective.cost(d.objective_value),
        Err(_) => f64::INFINITY,
    }
}

/// Search `space` (see the module documentation).
///
/// ```no_run
/// use foadrc::sweep::design::space::{search_space, Space};
/// use foadrc::sweep::design::{DesignSpec, Limits, Objective};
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
/// let space = Space { controllers: vec![Controller::Iadrc, Controller::Ifadrc], b: Some((0.5, 2.0)), mu: None };
/// let found = search_space(&Base::default(), &nominal, &spec, &space, &|_| {}).unwrap();
/// println!("{:?}", found.rows[found.chosen].design);
/// ```
pub fn search_space(
    base: &Base,
    uncertainty: &UncertaintyBox,
    spec: &DesignSpec,
    space: &Space,
    progress: &(dyn Fn(SpaceStage) + Sync),
) -> Result<SpaceSearch> {
    let design_at = |controller: Controller, at: &Base| design(controller, at, uncertainty, spec);
    search_space_with(base, uncertainty, space, &design_at, progress)
}

/// A point's design: the controller and the base with the point's `b` and `mu`.
pub type DesignAt<'a> = dyn Fn(Controller, &Base) -> Result<Design> + Sync + 'a;

/// [`search_space`] with each point designed by `design_at` (the CLI's: its horizon doubled
/// while the worst-case step does not settle in half of it, as the design kept will be).
pub fn search_space_with(
    base: &Base,
    uncertainty: &UncertaintyBox,
    space: &Space,
    design_at: &DesignAt,
    progress: &(dyn Fn(SpaceStage) + Sync),
) -> Result<SpaceSearch> {
    space.validate(base, uncertainty)?;
    let mut rows = Vec::with_capacity(space.controllers.len());
    for &controller in &space.controllers {
        rows.push(search_one(controller, base, space, design_at, progress)?);
    }
    let key = |r: &SpaceRow| {
        r.design
            .as_ref()
            .map_or(f64::INFINITY, |d| d.objective.cost(d.objective_value))
    };
    let chosen = (0..rows.len())
        .min_by(|&a, &b| key(&rows[a]).total_cmp(&key(&rows[b])).then(a.cmp(&b)))
        .expect("at least one controller");
    if rows[chosen].design.is_none() {
        return Err(Error::Infeasible(format!(
            "no controller has a design that meets every limit over the box: {}",
            rows.iter()
                .map(|r| format!(
                    "{}: {}",
                    r.controller.name(),
                    r.error.as_deref().unwrap_or("")
                ))
                .collect::<Vec<_>>()
                .join("; ")
        )));
    }
    Ok(SpaceSearch {
        search: words(space),
        rows,
        chosen,
    })
}

/// The outer grid's values of one dimension.
fn grid(range: Option<(f64, f64)>, fixed: f64, log: bool, n: usize) -> Vec<f64> {
    match range {
        None => vec![fixed],
        Some((lo, hi)) if log => {
            let (a, b) = (lo.abs(), hi.abs());
            let sign = lo.signum();
            let mut v: Vec<f64> = log_space(a.min(b), a.max(b), n)
                .into_iter()
                .map(|x| sign * x)
                .collect();
            v.sort_by(f64::total_cmp);
            v
        }
        Some((lo, hi)) => {
            let mut v: Vec<f64> = (0..n)
                .map(|i| round_mu(lo + (hi - lo) * i as f64 / (n - 1) as f64))
                .collect();
            v.dedup();
            v
        }
    }
}

fn points_per_dimension(two: bool) -> usize {
    if two {
        OUTER_POINTS_2D
    } else {
        OUTER_POINTS
    }
}

fn round_mu(mu: f64) -> f64 {
    (mu * 100.0).round() / 100.0
}

/// One controller's outer search: the grid, then the compass in `(log10 b, mu)`.
fn search_one(
    controller: Controller,
    base: &Base,
    space: &Space,
    design_at: &DesignAt,
    progress: &(dyn Fn(SpaceStage) + Sync),
) -> Result<SpaceRow> {
    let mu_range = space.mu.filter(|_| controller != Controller::Iadrc);
    let n = points_per_dimension(space.b.is_some() && mu_range.is_some());
    let bs = grid(space.b, base.b_value(), true, n);
    let mus = grid(mu_range, base.mu, false, n);
    let points: Vec<(f64, f64)> = bs
        .iter()
        .flat_map(|&b| mus.iter().map(move |&m| (b, m)))
        .collect();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let with_mu = |m: f64| mu_range.map(|_| m);
    let run = |b: f64, m: f64| -> Result<Design> {
        let d = design_at(controller, &at(base, b, with_mu(m)));
        let done = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        progress(SpaceStage { controller, done });
        d
    };
    let evaluated: Vec<((f64, f64), Result<Design>)> = points
        .par_iter()
        .map(|&(b, m)| ((b, m), run(b, m)))
        .collect();
    // Bad input fails every point alike: the user's to hear. A point with no design (no
    // feasible one, no step that settles) is a point the search moves away from.
    let bad_input =
        |d: &Result<Design>| matches!(d, Err(Error::InvalidParameter { .. } | Error::Parse { .. }));
    if evaluated.iter().all(|(_, d)| bad_input(d)) {
        if let Some((_, Err(e))) = evaluated.first() {
            return Err(e.clone());
        }
    }
    let count = evaluated.len();
    let (mut best_at, mut best) = evaluated
        .into_iter()
        .min_by(|a, b| cost(&a.1).total_cmp(&cost(&b.1)))
        .expect("one point at least");
    let mut searched = count;
    if best.is_ok() && (space.b.is_some() || mu_range.is_some()) {
        let mut step_b = space.b.map_or(0.0, |(lo, hi)| {
            (hi / lo).abs().log10() / (n - 1) as f64 / 2.0
        });
        let mut step_mu = mu_range.map_or(0.0, |(lo, hi)| {
            round_mu((hi - lo) / (n - 1) as f64 / 2.0).max(MIN_STEP_MU)
        });
        while step_b >= MIN_LOG_STEP_B || step_mu >= MIN_STEP_MU {
            let mut moves: Vec<(f64, f64)> = Vec::new();
            if step_b >= MIN_LOG_STEP_B {
                let (lo, hi) = space.b.expect("a b range");
                let (lo, hi) = (lo.min(hi), lo.max(hi));
                for sign in [1.0, -1.0] {
                    let b = (best_at.0 * 10f64.powf(sign * step_b)).clamp(lo, hi);
                    moves.push((b, best_at.1));
                }
            }
            if step_mu >= MIN_STEP_MU {
                let (lo, hi) = mu_range.expect("a mu range");
                for sign in [1.0, -1.0] {
                    let m = round_mu((best_at.1 + sign * step_mu).clamp(lo, hi));
                    moves.push((best_at.0, m));
                }
            }
            let mut improved = false;
            for (b, m) in moves {
                if (b, m) == best_at {
                    continue;
                }
                let d = run(b, m);
                searched += 1;
                if cost(&d) < cost(&best) {
                    (best_at, best) = ((b, m), d);
                    improved = true;
                    break;
                }
            }
            if !improved {
                step_b *= 0.5;
                step_mu = if step_mu > MIN_STEP_MU {
                    round_mu(step_mu * 0.5).max(MIN_STEP_MU)
                } else {
                    0.0
                };
            }
        }
    }
    let (design, error) = match best {
        Ok(d) => (Some(d), None),
        Err(e) => (None, Some(e.to_string())),
    };
    let on = |range: Option<(f64, f64)>, x: f64, name: &'static str| -> Vec<String> {
        match range {
            Some((lo, hi)) if x == lo.min(hi) => vec![format!("{name}.lo")],
            Some((lo, hi)) if x == lo.max(hi) => vec![format!("{name}.hi")],
            _ => vec![],
        }
    };
    let mut at_bound = on(space.b, best_at.0, "b_range");
    at_bound.extend(on(
        mu_range.map(|(lo, hi)| (round_mu(lo), round_mu(hi))),
        best_at.1,
        "mu_range",
    ));
    Ok(SpaceRow {
        controller,
        b: best_at.0,
        mu: (controller != Controller::Iadrc).then_some(best_at.1),
        design,
        error,
        points: searched,
        at_bound,
    })
}

/// The search in words.
fn words(space: &Space) -> String {
    let mut dims = Vec::new();
    if let Some((lo, hi)) = space.b {
        dims.push(format!(
            "b over [{}, {}] ({} log-spaced values, then compass steps halved down to {MIN_LOG_STEP_B} decades)",
            crate::format::number(lo),
            crate::format::number(hi),
            match space.mu {
                Some(_) if space.controllers.contains(&Controller::Iadrc) => format!(
                    "{OUTER_POINTS_2D} with mu, {OUTER_POINTS} for IADRC, whose order is not searched"
                ),
                _ => points_per_dimension(space.mu.is_some()).to_string(),
            }
        ));
    }
    if let Some((lo, hi)) = space.mu {
        dims.push(format!(
            "mu over [{}, {}] for the fractional observers ({} values rounded to hundredths, then compass steps halved down to {MIN_STEP_MU})",
            crate::format::number(lo),
            crate::format::number(hi),
            points_per_dimension(space.b.is_some())
        ));
    }
    let controllers = space
        .controllers
        .iter()
        .map(|c| c.name())
        .collect::<Vec<_>>()
        .join(", ");
    if dims.is_empty() {
        format!("one (K, omega_o) design per controller ({controllers}); the best worst-case objective chosen (ties to the simpler controller)")
    } else {
        format!(
            "per controller ({controllers}): {}, every point a whole (K, omega_o) design, moving only to strictly better designs; the best found per controller shown and the best of those chosen (ties to the simpler controller): the best of this search, not a proven optimum over b and mu",
            dims.join("; ")
        )
    }
}
