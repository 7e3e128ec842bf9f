//! Profile-likelihood intervals: `{v : SSR_profile(v) <= SSR_min (1 + t^2 / dof)}` with
//! `SSR_profile(v)` the best fit with the parameter held at `v` (the others refitted). For a
//! model linear in its parameters this is exactly the Jacobian interval `p +- t SE`; where the
//! two disagree the linearisation is poor and the profile one is reported.

use super::fit::{local, Map, Residuals};
use std::cell::{Cell, RefCell};

/// One profile point: parameter `j` held at `value`, and the SSR of the others' best fit.
struct Point {
    j: usize,
    value: f64,
    ssr: f64,
}

/// The optimum a profile starts from.
pub struct Profile<'a> {
    /// Residuals of the free parameters.
    pub f: &'a Residuals<'a>,
    /// Their bound maps.
    pub maps: &'a [Map],
    /// The optimum.
    pub best: &'a [f64],
    /// `SSR` there.
    pub ssr_min: f64,
    /// The allowed excess `SSR_min t^2 / dof` (the interval's edge).
    pub excess: f64,
    /// Residual count.
    pub m: usize,
    /// Every profile point fitted so far (each is fitted once, from the optimum: a start from
    /// a neighbouring profile point can sit in another valley and bend the profile).
    points: RefCell<Vec<Point>>,
    /// Model evaluations spent.
    evaluations: Cell<usize>,
}

impl<'a> Profile<'a> {
    /// The profile of the optimum `best` (free parameters, their bound maps) of the residuals
    /// `f` (`m` of them), with the interval's edge at `SSR_min + excess`.
    pub fn new(
        f: &'a Residuals<'a>,
        maps: &'a [Map],
        best: &'a [f64],
        (ssr_min, excess): (f64, f64),
        m: usize,
    ) -> Profile<'a> {
        Profile {
            f,
            maps,
            best,
            ssr_min,
            excess,
            m,
            points: RefCell::new(vec![]),
            evaluations: Cell::new(0),
        }
    }

    /// Model evaluations spent on the profile so far.
    pub fn evaluations(&self) -> usize {
        self.evaluations.get()
    }

    /// The profile `SSR` with free parameter `j` held at `value`, the others refitted from the
    /// optimum.
    pub fn ssr(&self, j: usize, value: f64) -> Option<f64> {
        if self.best.len() == 1 {
            self.evaluations.set(self.evaluations.get() + 1);
            let r = (self.f)(&[value])?;
            return Some(r.iter().map(|v| v * v).sum());
        }
        if let Some(p) = self
            .points
            .borrow()
            .iter()
            .find(|p| p.j == j && p.value == value)
        {
            return Some(p.ssr);
        }
        let insert = |q: &[f64]| -> Vec<f64> {
            let mut p = Vec::with_capacity(self.best.len());
            p.extend_from_slice(&q[..j]);
            p.push(value);
            p.extend_from_slice(&q[j..]);
            p
        };
        let g = |q: &[f64]| (self.f)(&insert(q));
        let without = |v: &[Map]| -> Vec<Map> {
            v.iter()
                .enumerate()
                .filter(|(i, _)| *i != j)
                .map(|(_, m)| *m)
                .collect()
        };
        let start: Vec<f64> = self
            .best
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != j)
            .map(|(_, v)| *v)
            .collect();
        let fitted = local(&g, &without(self.maps), &start, self.m)?;
        self.evaluations
            .set(self.evaluations.get() + fitted.evaluations);
        self.points.borrow_mut().push(Point {
            j,
            value,
            ssr: fitted.ssr,
        });
        Some(fitted.ssr)
    }

    /// The excess `SSR - SSR_min` at the two ends of the linear interval of `j`, over the
    /// excess the linear model predicts there (both `1` when the model is linear).
    pub fn linearity(&self, j: usize, ends: (f64, f64)) -> Option<(f64, f64)> {
        let at = |v: f64| self.ssr(j, v).map(|s| (s - self.ssr_min) / self.excess);
        Some((at(ends.0)?, at(ends.1)?))
    }

    /// One end of the profile interval of `j`: from the estimate `centre` towards `start` (the
    /// linear end) and beyond, up to the bound `limit`; the crossing of `SSR_min + excess` by
    /// the Illinois variant of regula falsi to 1e-3 of the linear half-width. `None` when no
    /// crossing exists before the bound (the interval reaches the bound).
    pub fn end(&self, j: usize, centre: f64, start: f64, limit: f64) -> Option<f64> {
        let g = |v: f64| self.ssr(j, v).map(|s| s - self.ssr_min - self.excess);
        let half = (start - centre).abs();
        let direction = (start - centre).signum();
        let (mut a, mut ga) = (centre, -self.excess);
        let mut b = start;
        let mut gb = g(b)?;
        // Walk outwards until the threshold is crossed (or the bound is reached).
        let mut reach = half;
        let mut doublings = 0;
        while gb < 0.0 {
            doublings += 1;
            if doublings > 30 || (b - limit).abs() <= 1e-12 * limit.abs().max(1.0) {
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
            if (c - b).abs() < 1e-3 * half || gc.abs() < 1e-6 * self.excess {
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
}
