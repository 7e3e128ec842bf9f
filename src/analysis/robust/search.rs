//! The branch and bound of [`super::RobustLoop::prove`]: zero exclusion over cells
//! `[omega_lo, omega_hi] x box`, then the best-first refinement of the `Ms` bound.

use super::enclosure::{Compiled, Parts};
use super::{
    Counterexample, MsBound, OpenCell, RobustLoop, RobustOptions, RobustReport, RobustVerdict,
};
use crate::math::interval::Interval;
use std::collections::BinaryHeap;

/// A cell: a frequency interval and a box.
#[derive(Debug, Clone)]
struct Cell {
    omega: Interval,
    theta: Vec<Interval>,
    depth: u32,
}

/// `Omega` and the tail ratio: the smallest power of 2 (from 1 rad/s) at which the leading
/// terms dominate over the whole box with `|N B| <= ratio |D A|`, `ratio <= target`.
pub(super) fn tail(compiled: &Compiled, whole: &[Interval], target: f64) -> Option<(f64, f64)> {
    let mut rho = 1.0f64;
    for _ in 0..=400 {
        if let Some(ratio) = compiled.tail_ratio(rho, whole) {
            if ratio <= target {
                return Some((rho, ratio));
            }
        }
        rho *= 2.0;
    }
    None
}

/// Cells ordered for the best-first refinement of the `Ms` bound (largest bound first).
struct Ranked {
    bound: f64,
    cell: Cell,
}

impl PartialEq for Ranked {
    fn eq(&self, o: &Self) -> bool {
        self.bound == o.bound
    }
}
impl Eq for Ranked {}
impl PartialOrd for Ranked {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Ranked {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.bound.total_cmp(&o.bound)
    }
}

/// The branch and bound.
pub(super) struct Search<'a> {
    lp: &'a RobustLoop,
    f: &'a Compiled,
    opts: &'a RobustOptions,
    omega_max: f64,
    tail_ratio: f64,
    whole: &'a [Interval],
    cells: usize,
    refutations: usize,
}

/// Deepest split of one cell (a cell that small is at rounding level).
const MAX_DEPTH: u32 = 200;
/// Point verdicts tried on near-zero cells before giving up on refuting.
const MAX_REFUTATIONS: usize = 48;

impl<'a> Search<'a> {
    pub(super) fn new(
        lp: &'a RobustLoop,
        f: &'a Compiled,
        opts: &'a RobustOptions,
        omega_max: f64,
        tail_ratio: f64,
        whole: &'a [Interval],
    ) -> Search<'a> {
        Search {
            lp,
            f,
            opts,
            omega_max,
            tail_ratio,
            whole,
            cells: 0,
            refutations: 0,
        }
    }

    /// The initial cells: `[0, omega_0]` and octaves up to `Omega`.
    fn initial(&self) -> Vec<Cell> {
        let low = (self.omega_max * 2f64.powi(-70)).max(1e-9);
        let mut cells = vec![Cell {
            omega: Interval::new(0.0, low),
            theta: self.whole.to_vec(),
            depth: 0,
        }];
        let mut lo = low;
        while lo < self.omega_max {
            let hi = (lo * 2.0).min(self.omega_max);
            cells.push(Cell {
                omega: Interval::new(lo, hi),
                theta: self.whole.to_vec(),
                depth: 0,
            });
            lo = hi;
        }
        cells
    }

    /// `(|f|_lo, |D A|_hi, excludes zero)` on a cell.
    fn bound(&self, cell: &Cell) -> (f64, f64, bool) {
        let parts = self.f.enclose(cell.omega, &cell.theta);
        let f = parts.f();
        (f.abs_lo(), parts.da().abs_hi(), f.excludes_zero())
    }

    fn centre(cell: &Cell) -> (f64, Vec<f64>) {
        let omega = if cell.omega.lo == 0.0 {
            0.0
        } else {
            (cell.omega.lo * cell.omega.hi).sqrt()
        };
        (omega, cell.theta.iter().map(|t| t.mid()).collect())
    }

    /// Split along the variable whose fixing at its midpoint shrinks the enclosure most.
    fn split(&self, cell: &Cell) -> (Cell, Cell) {
        let width = |p: &Parts| {
            let f = p.f();
            f.re.width() + f.im.width()
        };
        let mut best = (f64::INFINITY, 0usize);
        // Variable 0 is omega, k >= 1 is theta[k - 1].
        for k in 0..=cell.theta.len() {
            let mut probe = cell.clone();
            if k == 0 {
                let m = Self::omega_mid(cell.omega);
                probe.omega = Interval::point(m);
            } else {
                let m = cell.theta[k - 1].mid();
                if cell.theta[k - 1].width() <= 0.0 {
                    continue;
                }
                probe.theta[k - 1] = Interval::point(m);
            }
            let w = width(&self.f.enclose(probe.omega, &probe.theta));
            if w < best.0 {
                best = (w, k);
            }
        }
        let k = best.1;
        let (mut a, mut b) = (cell.clone(), cell.clone());
        a.depth += 1;
        b.depth += 1;
        if k == 0 {
            let m = Self::omega_mid(cell.omega);
            a.omega = Interval::new(cell.omega.lo, m);
            b.omega = Interval::new(m, cell.omega.hi);
        } else {
            let t = cell.theta[k - 1];
            let m = t.mid();
            a.theta[k - 1] = Interval::new(t.lo, m);
            b.theta[k - 1] = Interval::new(m, t.hi);
        }
        (a, b)
    }

    /// Geometric midpoint (arithmetic for a cell starting at 0: it shrinks toward 0 by 16).
    fn omega_mid(omega: Interval) -> f64 {
        if omega.lo == 0.0 {
            omega.hi / 16.0
        } else {
            (omega.lo * omega.hi).sqrt().clamp(omega.lo, omega.hi)
        }
    }

    fn open(&self, cell: &Cell, why: &str) -> OpenCell {
        OpenCell {
            omega: (cell.omega.lo, cell.omega.hi),
            ranges: self
                .lp
                .ranges
                .iter()
                .zip(&cell.theta)
                .map(|(r, t)| (r.param.name().to_string(), t.lo, t.hi))
                .collect(),
            why: why.to_string(),
        }
    }

    /// Try to refute on a cell where `f` comes close to 0: its box's centre and corners.
    fn try_refute(&mut self, cell: &Cell) -> Option<Counterexample> {
        if self.refutations >= MAX_REFUTATIONS {
            return None;
        }
        self.refutations += 1;
        let n = cell.theta.len();
        let mut points = vec![cell.theta.iter().map(|t| t.mid()).collect::<Vec<_>>()];
        if n <= 3 {
            for mask in 0..(1usize << n) {
                points.push(
                    cell.theta
                        .iter()
                        .enumerate()
                        .map(|(i, t)| if mask >> i & 1 == 1 { t.hi } else { t.lo })
                        .collect(),
                );
            }
        }
        self.lp.refute(&points)
    }

    pub(super) fn run(&mut self, report: &mut RobustReport) {
        if let Some((ranked, attained)) = self.exclude_zeros(report) {
            if self.opts.max_ms.is_some() {
                self.refine_ms(report, ranked, attained);
            }
        }
    }

    /// Phase 1: zero exclusion over every cell. Sets the verdict; on a proof returns the
    /// proven cells ranked by their `Ms` bound and the largest `|S|` attained (when `Ms` is
    /// asked for; empty otherwise).
    fn exclude_zeros(
        &mut self,
        report: &mut RobustReport,
    ) -> Option<(BinaryHeap<Ranked>, Attained)> {
        let want_ms = self.opts.max_ms.is_some();
        let mut open: Vec<OpenCell> = Vec::new();
        let mut stack = self.initial();
        stack.reverse();
        // Proven cells with their Ms bound, for the refinement.
        let mut ranked: BinaryHeap<Ranked> = BinaryHeap::new();
        // The largest |S| seen at a point: (value, omega, theta); |S| -> 1 at high frequency.
        let mut attained = (1.0, self.omega_max, Self::centre(&self.initial()[0]).1);
        while let Some(cell) = stack.pop() {
            self.cells += 1;
            let (f_lo, da_hi, excluded) = self.bound(&cell);
            if excluded {
                if want_ms {
                    let (omega, theta) = Self::centre(&cell);
                    track(self.f, omega, &theta, &mut attained);
                    ranked.push(Ranked {
                        bound: ms_upper(da_hi, f_lo),
                        cell,
                    });
                }
                continue;
            }
            if self.cells >= self.opts.max_cells {
                open.push(self.open(&cell, "the budget of cells ran out"));
                open.extend(stack.iter().take(4).map(|c| self.open(c, "not reached")));
                report.notes.push(format!(
                    "{} cells evaluated (--max-cells): the proof is incomplete",
                    self.cells
                ));
                break;
            }
            // A zero of f nearby? Compare the centre's |f| with the size of its terms.
            let (omega, theta) = Self::centre(&cell);
            let (fv, da) = self.f.point(omega, &theta);
            let scale = da.norm().max(fv.norm());
            let near_zero = fv.norm() <= 1e-3 * scale;
            if near_zero && cell.depth >= 12 {
                if let Some(c) = self.try_refute(&cell) {
                    report.verdict = RobustVerdict::NotRobustlyStable;
                    report.counterexample = Some(c);
                    report.cells = self.cells;
                    return None;
                }
            }
            if cell.depth >= MAX_DEPTH {
                open.push(self.open(
                    &cell,
                    "shrank to rounding level with f still possibly 0 (a stability boundary touches the box?)",
                ));
                if open.len() >= 5 {
                    break;
                }
                continue;
            }
            let (a, b) = self.split(&cell);
            stack.push(b);
            stack.push(a);
        }
        report.cells = self.cells;
        if !open.is_empty() {
            open.sort_by(|x, y| {
                let size = |c: &OpenCell| c.omega.1 - c.omega.0;
                size(x).total_cmp(&size(y))
            });
            open.truncate(5);
            report.open_cells = open;
            report.verdict = RobustVerdict::Undecided;
            return None;
        }
        report.verdict = RobustVerdict::RobustlyStable;
        Some((ranked, attained))
    }

    /// Phase 2: refine the `Ms` bound best-first until it meets the attained value (or the
    /// limit is decided, or the budget runs out).
    fn refine_ms(
        &mut self,
        report: &mut RobustReport,
        mut ranked: BinaryHeap<Ranked>,
        mut attained: Attained,
    ) {
        // |S| <= 1/(1 - ratio) beyond Omega, rounded up.
        let tail_ms =
            crate::math::interval::up(1.0 / crate::math::interval::down(1.0 - self.tail_ratio));
        let limit = self.opts.max_ms.unwrap_or(f64::INFINITY);
        self.track_corners(&mut attained);
        loop {
            let top = ranked.peek().map(|r| r.bound).unwrap_or(0.0).max(tail_ms);
            let tight = top <= attained.0 * (1.0 + self.opts.ms_tolerance);
            // A limit inside the gap keeps the refinement going until it is decided.
            let undecided_limit = attained.0 <= limit && limit < top;
            if (tight && !undecided_limit) || attained.0 > limit {
                break;
            }
            if self.cells >= self.opts.max_cells {
                report.notes.push(format!(
                    "the Ms bound stopped at the budget ({} cells): the certified bound and the attained value differ",
                    self.cells
                ));
                break;
            }
            let Some(Ranked { cell, .. }) = ranked.pop() else {
                break;
            };
            if cell.depth >= MAX_DEPTH {
                let (f_lo, da_hi, _) = self.bound(&cell);
                ranked.push(Ranked {
                    bound: ms_upper(da_hi, f_lo),
                    cell,
                });
                report
                    .notes
                    .push("the Ms bound reached rounding level".into());
                break;
            }
            let (a, b) = self.split(&cell);
            for c in [a, b] {
                self.cells += 1;
                let (f_lo, da_hi, _) = self.bound(&c);
                let (omega, theta) = Self::centre(&c);
                track(self.f, omega, &theta, &mut attained);
                ranked.push(Ranked {
                    bound: ms_upper(da_hi, f_lo),
                    cell: c,
                });
            }
        }
        report.cells = self.cells;
        let upper = ranked.peek().map(|r| r.bound).unwrap_or(0.0).max(tail_ms);
        let proven = self.opts.max_ms.map(|m| upper <= m);
        let violated = self.opts.max_ms.is_some_and(|m| attained.0 > m);
        report.ms = Some(MsBound {
            upper,
            attained: attained.0,
            at_omega: attained.1,
            at: self.lp.point(&attained.2),
            limit: self.opts.max_ms,
            proven: if violated { Some(false) } else { proven },
            violated,
        });
    }
}

/// The largest `|S|` seen at a point: `(value, omega, theta)`.
type Attained = (f64, f64, Vec<f64>);

/// Keep the largest `|S|` at a point in `best`.
impl Search<'_> {
    /// `|S|` at the box's corners, where a monotone `|S|` peaks and cell centres never reach:
    /// at each, 33 frequencies over 8 octaves around the largest value attained so far, then
    /// golden section on the best bracket (in `ln omega`) to its local maximum. Only raises the
    /// attained value (a lower bound of `Ms`); the certified upper bound is the cells'.
    fn track_corners(&self, attained: &mut Attained) {
        let d = self.whole.len();
        if d == 0 || d > MAX_CORNER_DIMS {
            return;
        }
        let centre = attained.1.max(1e-9).min(self.omega_max);
        for mask in 0..1usize << d {
            let theta: Vec<f64> = (0..d)
                .map(|i| match mask >> i & 1 {
                    0 => self.whole[i].lo,
                    _ => self.whole[i].hi,
                })
                .collect();
            let at = |ln_omega: f64| {
                let (fv, da) = self.f.point(ln_omega.exp(), &theta);
                let s = da.norm() / fv.norm();
                if s.is_finite() {
                    s
                } else {
                    0.0
                }
            };
            let step = std::f64::consts::LN_2 / 4.0;
            let base = centre.ln();
            let (best_k, _) = (-16i32..=16)
                .map(|k| (k, at(base + step * f64::from(k))))
                .fold(
                    (0, f64::NEG_INFINITY),
                    |b, (k, v)| if v > b.1 { (k, v) } else { b },
                );
            let (mut lo, mut hi) = (
                base + step * f64::from(best_k - 1),
                base + step * f64::from(best_k + 1),
            );
            let ratio = 0.5 * (5f64.sqrt() - 1.0);
            for _ in 0..40 {
                let (x1, x2) = (hi - ratio * (hi - lo), lo + ratio * (hi - lo));
                if at(x1) >= at(x2) {
                    hi = x2;
                } else {
                    lo = x1;
                }
            }
            for ln_omega in [base + step * f64::from(best_k), 0.5 * (lo + hi)] {
                let omega = ln_omega.exp();
                if omega <= self.omega_max {
                    track(self.f, omega, &theta, attained);
                }
            }
        }
    }
}

/// Most uncertain parameters whose corners [`Search::track_corners`] visits (`2^8` corners).
const MAX_CORNER_DIMS: usize = 8;

fn track(f: &Compiled, omega: f64, theta: &[f64], best: &mut Attained) {
    let (fv, da) = f.point(omega, theta);
    let s = da.norm() / fv.norm();
    if s.is_finite() && s > best.0 {
        *best = (s, omega, theta.to_vec());
    }
}

/// `|D A|_hi / |f|_lo`, rounded up (infinite where `|f|_lo = 0`).
fn ms_upper(da_hi: f64, f_lo: f64) -> f64 {
    // A NaN or non-positive bound bounds nothing (and a NaN would vanish in `max`).
    if f_lo.is_nan() || f_lo <= 0.0 || da_hi.is_nan() {
        return f64::INFINITY;
    }
    crate::math::interval::up(da_hi / f_lo)
}
