//! Bounded nonlinear least squares: the `levenberg-marquardt` crate (MINPACK's trust-region
//! Levenberg–Marquardt on nalgebra) on an unconstrained internal vector, bounds by MINUIT's
//! transformations, an analytic or forward-difference Jacobian, and seeded multi-start.
//!
//! Bounds: `p = lo + (hi - lo)(1 + sin theta)/2` for two finite bounds, `p = lo - 1 +
//! sqrt(theta^2 + 1)` (or its mirror) for one, `p = theta` for none (James & Roos, MINUIT).
//! The Jacobian in `theta` is the residuals' own derivatives times `dp/dtheta` where they are
//! given (time data: [`super::sensitivity`]; one pass, counted as one evaluation), else forward
//! differences with step `sqrt(eps) max(|theta|, scale)`; the statistics at the optimum use
//! central differences in `p` (see [`super::stats`]).

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::cell::Cell;

/// Residuals of the free parameters, or `None` where the model cannot be evaluated.
pub type Residuals<'a> = dyn Fn(&[f64]) -> Option<Vec<f64>> + Sync + 'a;

/// The residuals' derivatives in the free parameters (one column per parameter), or `None`
/// where they cannot be formed (the fit then takes forward differences).
pub type Jacobian<'a> = dyn Fn(&[f64]) -> Option<Vec<Vec<f64>>> + Sync + 'a;

/// The map of one parameter between the internal (unconstrained) and external value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Map {
    /// `p = theta`.
    Free,
    /// `p >= lo`.
    Lower(f64),
    /// `p <= hi`.
    Upper(f64),
    /// `lo <= p <= hi`.
    Both(f64, f64),
}

impl Map {
    /// From bounds.
    pub fn new((lo, hi): (f64, f64)) -> Map {
        match (lo.is_finite(), hi.is_finite()) {
            (true, true) => Map::Both(lo, hi),
            (true, false) => Map::Lower(lo),
            (false, true) => Map::Upper(hi),
            (false, false) => Map::Free,
        }
    }

    /// The external value.
    pub fn external(self, theta: f64) -> f64 {
        match self {
            Map::Free => theta,
            Map::Lower(lo) => lo - 1.0 + (theta * theta + 1.0).sqrt(),
            Map::Upper(hi) => hi + 1.0 - (theta * theta + 1.0).sqrt(),
            Map::Both(lo, hi) => lo + (hi - lo) * 0.5 * (1.0 + theta.sin()),
        }
    }

    /// `d external / d theta` at `theta`.
    pub fn slope(self, theta: f64) -> f64 {
        match self {
            Map::Free => 1.0,
            Map::Lower(_) => theta / (theta * theta + 1.0).sqrt(),
            Map::Upper(_) => -theta / (theta * theta + 1.0).sqrt(),
            Map::Both(lo, hi) => (hi - lo) * 0.5 * theta.cos(),
        }
    }

    /// The internal value of `p` (inside the bounds).
    pub fn internal(self, p: f64) -> f64 {
        match self {
            Map::Free => p,
            Map::Lower(lo) => ((p - lo + 1.0).powi(2) - 1.0).max(0.0).sqrt(),
            Map::Upper(hi) => ((hi - p + 1.0).powi(2) - 1.0).max(0.0).sqrt(),
            Map::Both(lo, hi) => (2.0 * (p - lo) / (hi - lo) - 1.0).clamp(-1.0, 1.0).asin(),
        }
    }
}

/// The result of one local fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Local {
    /// The free parameters at the optimum.
    pub values: Vec<f64>,
    /// The sum of squared residuals there.
    pub ssr: f64,
    /// Residual evaluations used (the Jacobian's included).
    pub evaluations: usize,
    /// Why the iteration stopped.
    pub termination: String,
    /// It stopped on its budget of evaluations, not on a convergence test (it can go on).
    pub stopped: bool,
}

/// A local fit's budget: at most `PATIENCE (n + 1)` residual evaluations besides the
/// Jacobian's (MINPACK's `maxfev`).
pub const PATIENCE: usize = 60;

/// The value that stands in for a residual the model cannot produce (a rejected trial step).
const UNEVALUABLE: f64 = 1e100;

struct Problem<'a> {
    f: &'a Residuals<'a>,
    derivatives: Option<&'a Jacobian<'a>>,
    maps: &'a [Map],
    theta: DVector<f64>,
    residuals: Option<DVector<f64>>,
    m: usize,
    evaluations: Cell<usize>,
}

impl Problem<'_> {
    fn external(&self, theta: &DVector<f64>) -> Vec<f64> {
        theta
            .iter()
            .zip(self.maps)
            .map(|(t, m)| m.external(*t))
            .collect()
    }

    fn evaluate(&self, theta: &DVector<f64>) -> Option<DVector<f64>> {
        self.evaluations.set(self.evaluations.get() + 1);
        let r = (self.f)(&self.external(theta))?;
        (r.len() == self.m && r.iter().all(|v| v.is_finite())).then(|| DVector::from_vec(r))
    }
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.theta.copy_from(x);
        self.residuals = Some(
            self.evaluate(x)
                .unwrap_or_else(|| DVector::from_element(self.m, UNEVALUABLE)),
        );
    }

    fn params(&self) -> DVector<f64> {
        self.theta.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        self.residuals.clone()
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let r0 = self.residuals.as_ref()?;
        if r0[0] == UNEVALUABLE {
            return None;
        }
        let n = self.theta.len();
        let mut j = DMatrix::zeros(self.m, n);
        if let Some(derivatives) = self.derivatives {
            self.evaluations.set(self.evaluations.get() + 1);
            let columns = derivatives(&self.external(&self.theta));
            if let Some(columns) =
                columns.filter(|c| c.len() == n && c.iter().all(|c| c.len() == self.m))
            {
                for (c, column) in columns.iter().enumerate() {
                    let slope = self.maps[c].slope(self.theta[c]);
                    for (row, v) in column.iter().enumerate() {
                        j[(row, c)] = v * slope;
                    }
                }
                if j.iter().all(|v| v.is_finite()) {
                    return Some(j);
                }
            }
        }
        for c in 0..n {
            let h = f64::EPSILON.sqrt() * self.theta[c].abs().max(1e-3);
            let mut moved = self.theta.clone();
            moved[c] += h;
            let (r, h) = match self.evaluate(&moved) {
                Some(r) => (r, h),
                None => {
                    moved[c] -= 2.0 * h;
                    (self.evaluate(&moved)?, -h)
                }
            };
            j.set_column(c, &((r - r0) / h));
        }
        Some(j)
    }
}

/// One Levenberg–Marquardt run from `start` (external values inside the bounds).
pub fn local(f: &Residuals, maps: &[Map], start: &[f64], m: usize) -> Option<Local> {
    local_with(f, None, maps, start, m, PATIENCE)
}

/// [`local`] with the residuals' `derivatives` (analytic; `None`: forward differences) and a
/// budget of `patience` (see [`PATIENCE`]).
pub fn local_with(
    f: &Residuals,
    derivatives: Option<&Jacobian>,
    maps: &[Map],
    start: &[f64],
    m: usize,
    patience: usize,
) -> Option<Local> {
    let theta = DVector::from_iterator(
        start.len(),
        start.iter().zip(maps).map(|(p, m)| m.internal(*p)),
    );
    let mut problem = Problem {
        f,
        derivatives,
        maps,
        theta: theta.clone(),
        residuals: None,
        m,
        evaluations: Cell::new(0),
    };
    problem.set_params(&theta);
    if problem.residuals.as_ref()?[0] == UNEVALUABLE {
        return None;
    }
    let (problem, report) = LevenbergMarquardt::new()
        .with_patience(patience)
        .with_ftol(1e-12)
        .with_xtol(1e-12)
        .minimize(problem);
    let values = problem.external(&problem.theta);
    let r = problem.residuals.as_ref()?;
    if r[0] == UNEVALUABLE {
        return None;
    }
    Some(Local {
        values,
        ssr: r.norm_squared(),
        evaluations: problem.evaluations.get(),
        stopped: matches!(
            report.termination,
            levenberg_marquardt::TerminationReason::LostPatience
        ),
        termination: format!("{:?}", report.termination),
    })
}

/// How starts are drawn: per parameter, `(centre, kind)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Spread {
    /// `centre * 10^U(-decades, decades)`, sign kept.
    Decades(f64, f64),
    /// Uniform on `[lo, hi]`.
    Uniform(f64, f64),
}

/// How many starts: seeded draws screened, local runs made, the seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Starts {
    /// Draws screened by one evaluation each.
    pub draws: usize,
    /// Local runs (the guess and the best draws).
    pub runs: usize,
    /// The draws' seed.
    pub seed: u64,
}

/// The starts of a multi-start: the first guess, then the `runs - 1` best of `draws` seeded
/// draws around it (each screened by one evaluation, in parallel).
pub fn starts(
    f: &Residuals,
    maps: &[Map],
    guess: &[f64],
    spread: &[Spread],
    starts: Starts,
) -> Vec<Vec<f64>> {
    let Starts { draws, runs, seed } = starts;
    use rayon::prelude::*;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let inside = |p: f64, map: Map| match map {
        Map::Both(lo, hi) => p.clamp(lo, hi),
        Map::Lower(lo) => p.max(lo),
        Map::Upper(hi) => p.min(hi),
        Map::Free => p,
    };
    let candidates: Vec<Vec<f64>> = (0..draws)
        .map(|_| {
            spread
                .iter()
                .zip(maps)
                .map(|(s, map)| {
                    let p = match *s {
                        Spread::Decades(c, d) => c * 10f64.powf(rng.gen_range(-d..=d)),
                        Spread::Uniform(lo, hi) => rng.gen_range(lo..=hi),
                    };
                    inside(p, *map)
                })
                .collect()
        })
        .collect();
    let mut screened: Vec<(f64, Vec<f64>)> = candidates
        .into_par_iter()
        .filter_map(|c| {
            let r = f(&c)?;
            let ssr: f64 = r.iter().map(|v| v * v).sum();
            ssr.is_finite().then_some((ssr, c))
        })
        .collect();
    screened.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = vec![guess.to_vec()];
    out.extend(
        screened
            .into_iter()
            .take(runs.saturating_sub(1))
            .map(|s| s.1),
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_round_trip_and_respect_bounds() {
        for map in [
            Map::Free,
            Map::Lower(0.5),
            Map::Upper(2.0),
            Map::Both(0.05, 2.5),
        ] {
            for p in [0.06, 0.9, 1.7, 2.4] {
                if matches!(map, Map::Lower(lo) if p < lo)
                    || matches!(map, Map::Upper(hi) if p > hi)
                {
                    continue;
                }
                let back = map.external(map.internal(p));
                assert!((back - p).abs() < 1e-12, "{map:?} {p} {back}");
            }
            for theta in [-1e3, -1.0, 0.0, 3.0, 1e3] {
                let p = map.external(theta);
                match map {
                    Map::Both(lo, hi) => assert!((lo..=hi).contains(&p)),
                    Map::Lower(lo) => assert!(p >= lo),
                    Map::Upper(hi) => assert!(p <= hi),
                    Map::Free => {}
                }
            }
        }
    }

    /// An exponential fit with a bound active at the optimum of the unbounded problem.
    #[test]
    fn bounded_fit_stops_at_the_bound() {
        let t: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
        let y: Vec<f64> = t.iter().map(|t| 2.0 * (-1.3 * t).exp()).collect();
        let f = |p: &[f64]| -> Option<Vec<f64>> {
            Some(
                t.iter()
                    .zip(&y)
                    .map(|(t, y)| p[0] * (-p[1] * t).exp() - y)
                    .collect(),
            )
        };
        let free = local(&f, &[Map::Free, Map::Free], &[1.0, 0.5], 50).unwrap();
        assert!((free.values[0] - 2.0).abs() < 1e-8 && (free.values[1] - 1.3).abs() < 1e-8);
        let maps = [Map::Free, Map::Both(0.1, 1.0)];
        let bounded = local(&f, &maps, &[1.0, 0.5], 50).unwrap();
        assert!(
            (bounded.values[1] - 1.0).abs() < 1e-6,
            "{:?}",
            bounded.values
        );
    }
}
