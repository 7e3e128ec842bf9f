//! Profile-likelihood intervals: `{v : SSR_profile(v) <= SSR_min (1 + t^2 / dof)}` with
//! `SSR_profile(v)` the best fit with the parameter held at `v` (the others refitted). For a
//! model linear in its parameters this is exactly the Jacobian interval `p +- t SE`; where the
//! two disagree the linearisation is poor and the profile one is reported.

use super::fit::{local, Map, Residuals};

/// The profile `SSR` with free parameter `j` held at `value`, the others refitted from `best`.
pub fn profile_ssr(
    f: &Residuals,
    maps: &[Map],
    best: &[f64],
    j: usize,
    value: f64,
    m: usize,
) -> Option<f64> {
    let insert = |q: &[f64]| -> Vec<f64> {
        let mut p = Vec::with_capacity(best.len());
        p.extend_from_slice(&q[..j]);
        p.push(value);
        p.extend_from_slice(&q[j..]);
        p
    };
    if best.len() == 1 {
        let r = f(&[value])?;
        return Some(r.iter().map(|v| v * v).sum());
    }
    let g = |q: &[f64]| f(&insert(q));
    let others: Vec<Map> = maps
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != j)
        .map(|(_, m)| *m)
        .collect();
    let start: Vec<f64> = best
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != j)
        .map(|(_, v)| *v)
        .collect();
    local(&g, &others, &start, m).map(|l| l.ssr)
}

/// How far the profile at the linear interval's ends is from the threshold: the excess
/// `SSR - SSR_min` there over the excess the linear model predicts (`1` when linear).
pub fn linearity(
    f: &Residuals,
    maps: &[Map],
    best: &[f64],
    j: usize,
    ends: (f64, f64),
    ssr_min: f64,
    excess: f64,
    m: usize,
) -> Option<(f64, f64)> {
    let at = |v: f64| profile_ssr(f, maps, best, j, v, m).map(|s| (s - ssr_min) / excess);
    Some((at(ends.0)?, at(ends.1)?))
}

/// One end of the profile interval: from the estimate `centre` towards `start` (the linear
/// end) and beyond, up to the bound `limit`; the crossing of `SSR_min + excess` by the Illinois
/// variant of regula falsi to 1e-3 of the linear half-width. `None` when no crossing exists
/// before the bound (the interval reaches the bound).
#[allow(clippy::too_many_arguments)]
pub fn end(
    f: &Residuals,
    maps: &[Map],
    best: &[f64],
    j: usize,
    centre: f64,
    start: f64,
    limit: f64,
    ssr_min: f64,
    excess: f64,
    m: usize,
) -> Option<f64> {
    let g = |v: f64| profile_ssr(f, maps, best, j, v, m).map(|s| s - ssr_min - excess);
    let half = (start - centre).abs();
    let direction = (start - centre).signum();
    let (mut a, mut ga) = (centre, -excess);
    let mut b = start;
    let mut gb = g(b)?;
    // Walk outwards until the threshold is crossed (or the bound is reached).
    let mut reach = half;
    let mut doublings = 0;
    while gb < 0.0 {
        doublings += 1;
        if doublings > 30 {
            return None;
        }
        if (b - limit).abs() <= 1e-12 * limit.abs().max(1.0) {
            return None;
        }
        a = b;
        ga = gb;
        reach *= 2.0;
        b = centre + direction * reach;
        if (b - limit) * direction > 0.0 {
            b = limit;
        }
        gb = g(b)?;
    }
    for _ in 0..30 {
        let c = b - gb * (b - a) / (gb - ga);
        let gc = g(c)?;
        if (c - b).abs() < 1e-3 * half || gc.abs() < 1e-6 * excess {
            return Some(c);
        }
        // Illinois: keep the bracket; halve the kept end's value when it stays.
        if gc * gb < 0.0 {
            a = b;
            ga = gb;
        } else {
            ga *= 0.5;
        }
        b = c;
        gb = gc;
    }
    Some(b)
}
