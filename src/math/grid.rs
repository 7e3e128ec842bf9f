//! Grids and bisection, written once for every analysis.
//!
//! [`lin_space`] and [`log_space`] give `n` points from `a` to `b` with both ends exact;
//! [`bisect`] narrows a bracket around a change of a side function; [`false_position`] finds a
//! sign change of a continuous function faster (Illinois); [`golden_max`] the peak of a
//! unimodal one; [`threshold`] where a monotone condition starts to hold.

/// `n` points equally spaced from `a` to `b` (both ends exact; `n = 1` gives `[a]`).
pub fn lin_space(a: f64, b: f64, n: usize) -> Vec<f64> {
    spaced(a, b, n, |t| a + t * (b - a))
}

/// `n` points equally spaced in `log10` from `a` to `b` (both `> 0`; both ends exact).
pub fn log_space(a: f64, b: f64, n: usize) -> Vec<f64> {
    let (la, lb) = (a.log10(), b.log10());
    spaced(a, b, n, |t| 10f64.powf(la + t * (lb - la)))
}

fn spaced(a: f64, b: f64, n: usize, at: impl Fn(f64) -> f64) -> Vec<f64> {
    (0..n)
        .map(|k| match k {
            0 => a,
            k if k + 1 == n => b,
            k => at(k as f64 / (n - 1) as f64),
        })
        .collect()
}

/// Where the next point of a bisection goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Midpoint {
    /// `(lo + hi) / 2`.
    Arithmetic,
    /// `sqrt(lo hi)` (a bisection in log space; both ends `> 0`).
    Geometric,
}

/// A bracket `[lo, hi]` with the side-function values at its ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bracket<T> {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// Value at `lo`.
    pub at_lo: T,
    /// Value at `hi`.
    pub at_hi: T,
}

impl<T> Bracket<T> {
    /// `(lo + hi) / 2`.
    pub fn centre(&self) -> f64 {
        0.5 * (self.lo + self.hi)
    }
}

/// Bisect `bracket` until `done(lo, hi)` (checked before every step) or `max_steps` steps:
/// `eval` gives the value at the midpoint, and the midpoint replaces the end whose value is on
/// the same side (`same_side(value, at_lo)`).
pub fn bisect<T, E>(
    mut bracket: Bracket<T>,
    midpoint: Midpoint,
    max_steps: usize,
    mut done: impl FnMut(f64, f64) -> Result<bool, E>,
    mut eval: impl FnMut(f64) -> Result<T, E>,
    same_side: impl Fn(&T, &T) -> bool,
) -> Result<Bracket<T>, E> {
    for _ in 0..max_steps {
        if done(bracket.lo, bracket.hi)? {
            break;
        }
        let mid = match midpoint {
            Midpoint::Arithmetic => 0.5 * (bracket.lo + bracket.hi),
            Midpoint::Geometric => (bracket.lo * bracket.hi).sqrt(),
        };
        let v = eval(mid)?;
        if same_side(&v, &bracket.at_lo) {
            bracket.lo = mid;
            bracket.at_lo = v;
        } else {
            bracket.hi = mid;
            bracket.at_hi = v;
        }
    }
    Ok(bracket)
}

/// A sign change of `f` on `[lo, hi]` (`f(lo)`, `f(hi)` of opposite signs) bisected with
/// [`bisect`] until the midpoint no longer splits the bracket (rounding level); its centre.
pub fn sign_change(f: impl Fn(f64) -> f64, lo: f64, hi: f64, midpoint: Midpoint) -> f64 {
    let split = |lo: f64, hi: f64| {
        let mid = match midpoint {
            Midpoint::Arithmetic => 0.5 * (lo + hi),
            Midpoint::Geometric => (lo * hi).sqrt(),
        };
        mid <= lo || mid >= hi
    };
    let start = Bracket {
        lo,
        hi,
        at_lo: f(lo).is_sign_positive(),
        at_hi: f(hi).is_sign_positive(),
    };
    let done = |lo, hi| Ok::<bool, ()>(split(lo, hi));
    let eval = |x| Ok::<bool, ()>(f(x).is_sign_positive());
    match bisect(start, midpoint, 200, done, eval, |a, b| a == b) {
        Ok(b) => b.centre(),
        Err(()) => unreachable!("the closures never fail"),
    }
}

/// Which way [`threshold`] searches from its start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Toward {
    /// Doubling: the condition, once true, stays true at every larger argument.
    Infinity,
    /// Halving: the condition, once true, stays true at every smaller positive argument.
    Zero,
}

/// A point where a monotone condition holds, at most a factor `1 + rel` beyond where it starts
/// to hold (found by doubling or halving from `start > 0`, then geometric bisection). `None` when
/// it does not hold before `limit` (above `start` for [`Toward::Infinity`], below it for
/// [`Toward::Zero`]). `start` itself is returned when the condition already holds there.
///
/// The bisection is what keeps scans in `t = omega^(1/q)` from overshooting: a factor 2 in `t`
/// is a factor `2^q` in `omega`.
pub fn threshold(
    start: f64,
    toward: Toward,
    limit: f64,
    rel: f64,
    holds: impl Fn(f64) -> bool,
) -> Option<f64> {
    if holds(start) {
        return Some(start);
    }
    let (factor, beyond): (f64, fn(f64, f64) -> bool) = match toward {
        Toward::Infinity => (2.0, |t, limit| t > limit),
        Toward::Zero => (0.5, |t, limit| t < limit),
    };
    let (mut fails, mut ok) = (start, start * factor);
    while !holds(ok) {
        if beyond(ok, limit) || !ok.is_finite() || ok == 0.0 {
            return None;
        }
        fails = ok;
        ok *= factor;
    }
    while (ok / fails).ln().abs() > rel.ln_1p() {
        let mid = (ok * fails).sqrt();
        if mid == ok || mid == fails {
            break;
        }
        if holds(mid) {
            ok = mid;
        } else {
            fails = mid;
        }
    }
    Some(ok)
}

/// Illinois false position on a sign change of `g` in `[lo, hi]`, until the bracket is within
/// `rtol hi` (at most `max_steps` steps; a step that leaves the bracket bisects). Returns the root
/// and the number of evaluations after the two ends'.
pub fn false_position(
    g: impl Fn(f64) -> f64,
    mut lo: f64,
    mut hi: f64,
    rtol: f64,
    max_steps: usize,
) -> (f64, usize) {
    let (mut glo, mut ghi) = (g(lo), g(hi));
    let mut side = 0i8;
    let mut evals = 0;
    for _ in 0..max_steps {
        if hi - lo <= rtol * hi {
            break;
        }
        let mut mid = (lo * ghi - hi * glo) / (ghi - glo);
        if !(mid > lo && mid < hi) {
            mid = 0.5 * (lo + hi);
        }
        let gm = g(mid);
        evals += 1;
        if gm == 0.0 {
            return (mid, evals);
        }
        if (gm > 0.0) == (glo > 0.0) {
            lo = mid;
            glo = gm;
            if side == -1 {
                ghi *= 0.5;
            }
            side = -1;
        } else {
            hi = mid;
            ghi = gm;
            if side == 1 {
                glo *= 0.5;
            }
            side = 1;
        }
    }
    (0.5 * (lo + hi), evals)
}

/// Golden-section search for the maximum of a unimodal `f` on `[a, b]`, one new point per step,
/// while `wide(a, b)` holds. Returns the final bracket's midpoint (the caller evaluates it) and
/// the number of evaluations.
pub fn golden_max(
    f: impl Fn(f64) -> f64,
    mut a: f64,
    mut b: f64,
    wide: impl Fn(f64, f64) -> bool,
) -> (f64, usize) {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let mut c = b - r * (b - a);
    let mut d = a + r * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    let mut evals = 2;
    while wide(a, b) {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = f(d);
        }
        evals += 1;
    }
    (0.5 * (a + b), evals)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sign_changes_are_found_to_rounding() {
        let r = sign_change(|x| x * x - 2.0, 1.0, 2.0, Midpoint::Arithmetic);
        assert!((r - 2f64.sqrt()).abs() <= 2.0 * f64::EPSILON);
        let r = sign_change(|x| x.ln() - 1.0, 1.0, 10.0, Midpoint::Geometric);
        assert!((r - std::f64::consts::E).abs() <= 4.0 * f64::EPSILON * r);
    }

    #[test]
    fn ends_are_exact_and_spacing_is_even() {
        let v = log_space(0.1, 100.0, 120);
        assert_eq!((v[0], v[119]), (0.1, 100.0));
        for w in v.windows(3) {
            let (r1, r2) = ((w[1] / w[0]).ln(), (w[2] / w[1]).ln());
            assert!((r1 - r2).abs() < 1e-12);
        }
        let l = lin_space(-60.0, 60.0, 61);
        assert_eq!((l[0], l[30], l[60]), (-60.0, 0.0, 60.0));
        assert_eq!(log_space(3.0, 4.0, 1), vec![3.0]);
        assert!(lin_space(0.0, 1.0, 0).is_empty());
    }

    #[test]
    fn thresholds_do_not_overshoot() {
        // x^50 > 1e6 from x = 1.318...: doubling alone would stop at 2 (2^50 ~ 1e15).
        let up = threshold(1.0, Toward::Infinity, 1e300, 1e-3, |x| x.powi(50) > 1e6).unwrap();
        assert!(up.powi(50) > 1e6 && (up / 1.001).powi(50) <= 1e6, "{up}");
        let down = threshold(1.0, Toward::Zero, 1e-300, 1e-3, |x| x.powi(50) < 1e-6).unwrap();
        assert!(
            down.powi(50) < 1e-6 && (down * 1.001).powi(50) >= 1e-6,
            "{down}"
        );
        assert_eq!(
            threshold(3.0, Toward::Infinity, 10.0, 1e-3, |x| x > 2.0),
            Some(3.0)
        );
        assert_eq!(
            threshold(1.0, Toward::Infinity, 1e10, 1e-3, |_| false),
            None
        );
        assert_eq!(
            threshold(1.0, Toward::Zero, 1e-10, 1e-3, |x| x.is_nan()),
            None
        );
    }

    #[test]
    fn bisection_finds_a_root_of_a_monotone_side() {
        let start = Bracket {
            lo: 0.0,
            hi: 4.0,
            at_lo: false,
            at_hi: true,
        };
        let b = bisect::<_, ()>(
            start,
            Midpoint::Arithmetic,
            200,
            |lo, hi| Ok(hi - lo <= 1e-12),
            |x| Ok(x * x > 2.0),
            |a, b| a == b,
        )
        .unwrap();
        assert!((b.centre() - 2f64.sqrt()).abs() < 1e-12);
        assert!(!b.at_lo && b.at_hi);
        let g = bisect::<_, ()>(
            Bracket {
                lo: 1.0,
                hi: 1e4,
                at_lo: true,
                at_hi: false,
            },
            Midpoint::Geometric,
            60,
            |_, _| Ok(false),
            |x| Ok(x < 100.0),
            |a, b| a == b,
        )
        .unwrap();
        assert!((g.lo.log10() - 2.0).abs() < 1e-9 && g.hi >= 100.0);
    }
}
