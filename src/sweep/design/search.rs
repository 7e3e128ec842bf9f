//! The search of [`super::design`] after its grid: the compass searches from the grid's best
//! separated designs (see the module documentation of [`super`]), their deterministic starts,
//! and the words that say where each ended.

use super::evaluate::{Bound, Context, Evaluation};
use super::{DesignSpec, Objective, Stage};
use crate::error::Result;
use crate::sweep::row::SolverCache;
use rayon::prelude::*;

/// Most compass searches (from the grid's best separated feasible designs).
const MAX_STARTS: usize = 3;

/// The compass searches from the grid's starts (see the module documentation): the best end,
/// the designs evaluated, and the search in words.
pub(super) fn multi_start(
    ctx: &Context<'_>,
    results: Vec<Evaluation>,
    grid_best: f64,
    progress: &(dyn Fn(Stage) + Sync),
) -> Result<(Evaluation, u64, String)> {
    let spec = ctx.spec;
    let (results, mut evaluations) = near_best(ctx, results, grid_best)?;
    let starts = starts(&results, spec.grid);
    // From the grid's best: the axis compass and the one with diagonals too; from the other
    // starts, the one with diagonals.
    let runs: Vec<(&Evaluation, bool)> = std::iter::once((&starts[0], false))
        .chain(starts.iter().map(|s| (s, true)))
        .collect();
    let searched: Vec<(Evaluation, u64)> = runs
        .par_iter()
        .map(|&(start, diagonals)| {
            let mut best = start.clone();
            let mut cache = SolverCache::default();
            let n = refine(ctx, &mut best, diagonals, &mut cache, progress)?;
            Ok((best, n))
        })
        .collect::<Result<_>>()?;
    evaluations += searched.iter().map(|(_, n)| n).sum::<u64>();
    let ends: Vec<f64> = searched.iter().map(|(e, _)| e.cost).collect();
    let best = searched
        .into_iter()
        .map(|(e, _)| e)
        .min_by(|a, b| a.cost.total_cmp(&b.cost))
        .expect("at least one start");
    let search = search_note(spec, &ends, best.cost);
    Ok((best, evaluations, search))
}

/// How far from the grid's best a design may be and still start a compass search (a fraction
/// of the best cost's magnitude).
const START_WITHIN: f64 = 0.5;

/// The grid with every design that may start a search known exactly: those within
/// [`START_WITHIN`] of the grid's best. The grid's pruning stopped designs at the best cost
/// found *so far* (which depends on the threads' timing); each one stopped by that bound alone
/// is evaluated again against the fixed bound `best + START_WITHIN |best|`, so the designs that
/// meet it, and the starts, are the same on every run. Returns the designs evaluated again.
fn near_best(
    ctx: &Context<'_>,
    mut results: Vec<Evaluation>,
    best: f64,
) -> Result<(Vec<Evaluation>, u64)> {
    let bound = Bound {
        cost: best + START_WITHIN * best.abs(),
        inclusive: false,
    };
    // (What a stopped design reached at the points it was evaluated at is a lower bound of its
    // cost: past the bound already, it cannot start a search.)
    let reached = |e: &Evaluation| {
        e.points
            .iter()
            .map(|(_, f)| f.objective)
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let again: Vec<usize> = (0..results.len())
        .filter(|&i| {
            let e = &results[i];
            !e.feasible && e.violated.is_empty() && !bound.exceeded(reached(e))
        })
        .collect();
    let evaluated: Vec<(usize, Evaluation)> = again
        .par_iter()
        .map_init(SolverCache::default, |cache, &i| {
            let (k, w) = (results[i].k, results[i].omega_o);
            Ok((i, ctx.evaluate_within(k, w, false, bound, cache)?))
        })
        .collect::<Result<_>>()?;
    let n = evaluated.len() as u64;
    for (i, e) in evaluated {
        results[i] = e;
    }
    // A design evaluated in full during the grid but beyond the bound is not a start either.
    for e in results.iter_mut() {
        if e.feasible && bound.exceeded(e.cost) {
            e.feasible = false;
        }
    }
    Ok((results, n))
}

/// The starts of the compass searches: the grid's feasible designs (evaluated in full, with a
/// finite cost) by
/// cost, each at least two grid steps (in K or omega_o) from the starts before it, at most
/// [`MAX_STARTS`]; the grid's best first.
fn starts(results: &[Evaluation], grid: usize) -> Vec<Evaluation> {
    let mut order: Vec<usize> = (0..results.len())
        .filter(|&i| results[i].feasible && results[i].cost.is_finite())
        .collect();
    order.sort_by(|&a, &b| results[a].cost.total_cmp(&results[b].cost).then(a.cmp(&b)));
    let cell = |i: usize| ((i / grid) as i64, (i % grid) as i64);
    let mut chosen: Vec<usize> = Vec::new();
    for i in order {
        let (a, b) = cell(i);
        let apart = chosen.iter().all(|&j| {
            let (c, d) = cell(j);
            (a - c).abs().max((b - d).abs()) >= 2
        });
        if apart {
            chosen.push(i);
            if chosen.len() == MAX_STARTS {
                break;
            }
        }
    }
    if chosen.is_empty() {
        // Every feasible design's objective is infinite (no step settles): the grid's first.
        chosen.extend((0..results.len()).find(|&i| results[i].feasible));
    }
    chosen.into_iter().map(|i| results[i].clone()).collect()
}

/// How the design was searched, in words, with where each local search ended.
fn search_note(spec: &DesignSpec, ends: &[f64], best: f64) -> String {
    let shown = |c: f64| match spec.objective {
        Objective::Bandwidth => crate::format::significant(-c, 6),
        _ => crate::format::significant(c, 6),
    };
    let agree = ends
        .iter()
        .filter(|&&c| (c - best).abs() <= 1e-9 * best.abs())
        .count();
    format!(
        "a {0} x {0} log grid of (K, omega_o), then compass searches in (log K, log omega_o) (steps halved down to 1e-3 decades, moving only to feasible, better designs; along the axes from the grid's best, and with the diagonals where the axes fail from it and from the grid's other best feasible designs two grid steps apart, within 50 % of its objective): {1} searches, ended at {2} ({3} of {1} at the best); deterministic, the same inputs give the same design",
        spec.grid,
        ends.len(),
        ends.iter().map(|&c| shown(c)).collect::<Vec<_>>().join(", "),
        agree
    )
}

/// The compass search from `best` in `(log K, log omega_o)`: moves only to feasible, better
/// designs, steps halved down to `1e-3` decades; with `diagonals`, where no move along an axis
/// improves, the diagonals are tried before the step is halved (a limit's boundary that runs
/// diagonally stops an axis compass on a ridge). Returns the designs evaluated.
fn refine(
    ctx: &Context<'_>,
    best: &mut Evaluation,
    diagonals: bool,
    cache: &mut SolverCache,
    progress: &(dyn Fn(Stage) + Sync),
) -> Result<u64> {
    let spec = ctx.spec;
    let mut evaluations = 0;
    let clamp = |x: f64, (lo, hi): (f64, f64)| x.clamp(lo, hi);
    let mut step = ((spec.k_range.1 / spec.k_range.0).log10() / (spec.grid - 1) as f64)
        .max((spec.omega_o_range.1 / spec.omega_o_range.0).log10() / (spec.grid - 1) as f64)
        / 2.0;
    while step > 1e-3 {
        let mut improved = false;
        let moves = if diagonals {
            &DIRECTIONS[..]
        } else {
            &DIRECTIONS[..4]
        };
        for (n, &(dk, dw)) in moves.iter().enumerate() {
            if n == 4 && improved {
                break;
            }
            let k = clamp(best.k * 10f64.powf(dk * step), spec.k_range);
            let w = clamp(best.omega_o * 10f64.powf(dw * step), spec.omega_o_range);
            if (k, w) == (best.k, best.omega_o) {
                continue;
            }
            // Only a strictly better design is taken: one that reaches the best cost at some
            // point is not.
            let bound = Bound {
                cost: best.cost,
                inclusive: true,
            };
            let cand = ctx.evaluate_within(k, w, false, bound, cache)?;
            evaluations += 1;
            progress(Stage::Refine { evaluations });
            if cand.feasible && cand.cost < best.cost {
                *best = cand;
                improved = true;
                progress(super::best_stage(spec, best));
            }
        }
        if !improved {
            step *= 0.5;
        }
    }
    Ok(evaluations)
}

/// The compass's moves: the axes, then the diagonals.
pub(super) const DIRECTIONS: [(f64, f64); 8] = [
    (1.0, 0.0),
    (-1.0, 0.0),
    (0.0, 1.0),
    (0.0, -1.0),
    (1.0, 1.0),
    (-1.0, -1.0),
    (1.0, -1.0),
    (-1.0, 1.0),
];
