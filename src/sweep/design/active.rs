//! Large boxes (more than [`super::ACTIVE_SET_ABOVE`] grid points): the search on an **active
//! set** of box points instead of every point for every candidate design. The search of the
//! module documentation runs on the points found worst so far (first one corner); its design
//! is then evaluated at every point of the box, each on its own; every limit it violates
//! somewhere brings the point where it is furthest past that limit into the set, a point whose objective is
//! worse than the set's worst brings the worst such point, and the search runs again, until
//! the design meets every limit at every point with its worst objective on the set. The set's
//! search is a relaxation of the whole box's (fewer points: every design looks at least as good
//! on it), so its end, once feasible at every point with the same worst case, is a design the
//! whole box's search could not beat from where it stands; the figures reported are the whole
//! box's (the report evaluates every point). The cost per candidate is the set's size, not the
//! box's (64 corners of a six-parameter box, 729 points at three per range).

use super::evaluate::{Context, Evaluation};
use super::{search_on, DesignSpec, Stage};
use crate::error::Result;
use crate::sweep::row::SolverCache;
use crate::sweep::Base;
use crate::Controller;
use rayon::prelude::*;

/// [`search_on`] over `points` by an active set of them (see the module documentation).
pub(super) fn active_set_search(
    controller: Controller,
    points: &[Base],
    spec: &DesignSpec,
    progress: &(dyn Fn(Stage) + Sync),
) -> Result<(Evaluation, u64, String)> {
    let mut active: Vec<usize> = vec![0];
    let mut evaluations = 0;
    let mut round = 0;
    loop {
        round += 1;
        let subset: Vec<Base> = active.iter().map(|&i| points[i].clone()).collect();
        let (best, n, search) = search_on(controller, &subset, spec, progress)?;
        evaluations += n + 1;
        let checks: Vec<(usize, Evaluation)> = (0..points.len())
            .into_par_iter()
            .filter(|i| !active.contains(i))
            .map_init(SolverCache::default, |cache, i| {
                let ctx = Context {
                    controller,
                    points: std::slice::from_ref(&points[i]),
                    spec,
                };
                Ok((i, ctx.evaluate(best.k, best.omega_o, true, cache)?))
            })
            .collect::<Result<_>>()?;
        // Per violated limit, the point where the design is furthest past it.
        let mut new: Vec<usize> = Vec::new();
        let mut worst: Vec<(&'static str, usize, f64)> = Vec::new();
        for (i, e) in &checks {
            let figures = &e.points[0].1;
            for &name in &e.violated {
                let excess = figures.excess(name, &spec.limits);
                match worst.iter_mut().find(|w| w.0 == name) {
                    Some(w) if excess > w.2 => (w.1, w.2) = (*i, excess),
                    Some(_) => {}
                    None => worst.push((name, *i, excess)),
                }
            }
        }
        for (_, i, _) in worst {
            if !new.contains(&i) {
                new.push(i);
            }
        }
        if let Some((i, _)) = checks
            .iter()
            .filter(|(_, e)| e.feasible && e.cost > best.cost)
            .max_by(|a, b| a.1.cost.total_cmp(&b.1.cost))
        {
            if !new.contains(i) {
                new.push(*i);
            }
        }
        if new.is_empty() {
            let search = format!(
                "{search}; on an active set of {} of the {} box points ({round} round(s): the search on the points found worst so far, its design then checked at every point, until it meets every limit everywhere with its worst objective on the set)",
                active.len(),
                points.len()
            );
            return Ok((best, evaluations, search));
        }
        // (Every point added is new: the set grows each round, to every point at the most.)
        active.extend(new);
        active.sort_unstable();
    }
}
