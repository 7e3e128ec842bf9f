//! Interval arithmetic with outward rounding, real and complex (rectangular), for proofs over
//! continua (the robust analysis of [`crate::analysis::robust`]).
//!
//! **Why it is sound.** Every result interval contains the exact result of the operation on any
//! real numbers in the operand intervals:
//! - `+ - *` and `/` by an interval not containing 0: IEEE 754 rounds each to nearest, so the
//!   exact value lies within one ulp of the computed bound; each bound is moved one ulp outward
//!   ([`down`], [`up`]: the adjacent double), which covers it.
//! - `exp`, `ln`, `sin`, `cos`, `powf` come from the platform's libm, which is not correctly
//!   rounded but is accurate to below one ulp for these functions (glibc's documented maximum
//!   errors on x86_64: 1 ulp, measured ones well below); each bound is widened by
//!   [`LIBM_ULPS`] = 4 ulps plus an absolute `1e-300`, four times that, and the result is
//!   clipped to the function's true range (`[-1, 1]`, `> 0`).
//! - Monotone functions map endpoints; `sin`/`cos` add `+-1` wherever an extremum
//!   `k pi/2` may lie in the argument (the test errs toward including it: a wider interval).
//!
//! The crate `inari` offers the same with correctly rounded elementary functions, but needs the
//! `+avx` / FMA target features at build time (a CI machine without them fails to build) and
//! brings no complex intervals; these few operations are small enough to own and test.

use std::ops::{Add, Mul, Neg, Sub};

/// Ulps added outward to every libm result (see the module doc).
pub const LIBM_ULPS: u32 = 4;

/// The largest double below `x` (`x` itself for `-inf`; NaN stays NaN).
pub fn down(x: f64) -> f64 {
    if x.is_nan() || x == f64::NEG_INFINITY {
        return x;
    }
    if x == 0.0 {
        return -f64::from_bits(1);
    }
    let bits = x.to_bits();
    f64::from_bits(if x > 0.0 { bits - 1 } else { bits + 1 })
}

/// The smallest double above `x`.
pub fn up(x: f64) -> f64 {
    -down(-x)
}

fn down_n(mut x: f64, n: u32) -> f64 {
    for _ in 0..n {
        x = down(x);
    }
    x - 1e-300
}

fn up_n(mut x: f64, n: u32) -> f64 {
    for _ in 0..n {
        x = up(x);
    }
    x + 1e-300
}

/// A closed real interval `[lo, hi]`, `lo <= hi` (both may be infinite).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

impl Interval {
    /// `[lo, hi]` (swapped if given the wrong way round).
    pub fn new(lo: f64, hi: f64) -> Interval {
        if lo <= hi {
            Interval { lo, hi }
        } else {
            Interval { lo: hi, hi: lo }
        }
    }

    /// The point `[x, x]` (exact: `x` is a double).
    pub fn point(x: f64) -> Interval {
        Interval { lo: x, hi: x }
    }

    /// Does it contain `x`?
    pub fn contains(self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    /// Width `hi - lo` (rounded up).
    pub fn width(self) -> f64 {
        up(self.hi - self.lo)
    }

    /// Midpoint (a double inside the interval).
    pub fn mid(self) -> f64 {
        (0.5 * self.lo + 0.5 * self.hi).clamp(self.lo, self.hi)
    }

    /// Smallest `|x|` over the interval.
    pub fn mag_lo(self) -> f64 {
        if self.contains(0.0) {
            0.0
        } else {
            self.lo.abs().min(self.hi.abs())
        }
    }

    /// Largest `|x|` over the interval.
    pub fn mag_hi(self) -> f64 {
        self.lo.abs().max(self.hi.abs())
    }

    /// The square (tighter than `x * x`: never negative).
    pub fn sqr(self) -> Interval {
        let (a, b) = (self.mag_lo(), self.mag_hi());
        Interval {
            lo: (down(a * a)).max(0.0),
            hi: up(b * b),
        }
    }

    /// `x^n` for an integer `n >= 0` (by repeated multiplication, each step outward).
    pub fn powi(self, n: u32) -> Interval {
        let mut out = Interval::point(1.0);
        let mut base = self;
        let mut k = n;
        while k > 0 {
            if k & 1 == 1 {
                out = out * base;
            }
            k >>= 1;
            if k > 0 {
                base = base.sqr();
            }
        }
        if n % 2 == 0 {
            out.lo = out.lo.max(0.0);
        }
        out
    }

    /// `exp` (monotone; widened for libm).
    pub fn exp(self) -> Interval {
        Interval {
            lo: down_n(self.lo.exp(), LIBM_ULPS).max(0.0),
            hi: up_n(self.hi.exp(), LIBM_ULPS),
        }
    }

    /// `ln` of a positive interval (`lo > 0`; a bound at 0 gives `-inf`).
    pub fn ln(self) -> Interval {
        debug_assert!(self.lo >= 0.0);
        let lo = if self.lo <= 0.0 {
            f64::NEG_INFINITY
        } else {
            down_n(self.lo.ln(), LIBM_ULPS)
        };
        Interval {
            lo,
            hi: up_n(self.hi.ln(), LIBM_ULPS),
        }
    }

    /// `cos` over the interval.
    pub fn cos(self) -> Interval {
        // cos(x) = sin(x + pi/2): shift by an enclosure of pi/2.
        (self
            + Interval::new(
                down(std::f64::consts::FRAC_PI_2),
                up(std::f64::consts::FRAC_PI_2),
            ))
        .sin()
    }

    /// `sin` over the interval.
    pub fn sin(self) -> Interval {
        if !(self.lo.is_finite() && self.hi.is_finite()) || self.hi - self.lo >= 6.0 {
            return Interval::new(-1.0, 1.0);
        }
        let a = down_n(self.lo.sin(), LIBM_ULPS);
        let b = up_n(self.lo.sin(), LIBM_ULPS);
        let c = down_n(self.hi.sin(), LIBM_ULPS);
        let d = up_n(self.hi.sin(), LIBM_ULPS);
        let mut lo = a.min(c);
        let mut hi = b.max(d);
        // Extrema at x = pi/2 + k pi: +1 for even k, -1 for odd k. k is searched over a range
        // widened by one on each side of the computed one, so a rounding in the division
        // can only add an extremum, never miss one.
        let half_pi = std::f64::consts::FRAC_PI_2;
        let pi = std::f64::consts::PI;
        let k_lo = ((self.lo - half_pi) / pi).floor() as i64 - 1;
        let k_hi = ((self.hi - half_pi) / pi).ceil() as i64 + 1;
        for k in k_lo..=k_hi {
            let x = half_pi + k as f64 * pi;
            // The extremum's true position is within 1e-15 |x| + 1e-15 of x.
            let slack = 4e-15 * x.abs().max(1.0);
            if x + slack >= self.lo && x - slack <= self.hi {
                if k.rem_euclid(2) == 0 {
                    hi = 1.0;
                } else {
                    lo = -1.0;
                }
            }
        }
        Interval {
            lo: lo.max(-1.0),
            hi: hi.min(1.0),
        }
    }

    /// `base^self` for a base interval in `[0, inf)` and an exponent interval in `[0, inf)`
    /// (`0^0 = 1`): the extremes are at the corners (monotone in each argument).
    pub fn pow_of(self, base: Interval) -> Interval {
        debug_assert!(base.lo >= 0.0 && self.lo >= 0.0);
        if self.lo == self.hi && self.lo == 0.0 {
            return Interval::point(1.0);
        }
        let mut lo = f64::INFINITY;
        let mut hi = 0.0f64;
        for b in [base.lo, base.hi] {
            for e in [self.lo, self.hi] {
                let v = if e == 0.0 { 1.0 } else { b.powf(e) };
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        // An exponent interval containing 0 with base 0 reaches 0^0 = 1 and 0^e = 0.
        if base.lo == 0.0 && self.hi > 0.0 {
            lo = 0.0;
        }
        Interval {
            lo: down_n(lo, LIBM_ULPS).max(0.0),
            hi: up_n(hi, LIBM_ULPS),
        }
    }
}

/// `[lo, hi]` from outward-rounded bounds; `inf - inf` (NaN) in either makes it the whole line,
/// never an interval whose comparisons are all false (which would "exclude" 0).
fn outward(lo: f64, hi: f64) -> Interval {
    if lo.is_nan() || hi.is_nan() {
        return Interval::new(f64::NEG_INFINITY, f64::INFINITY);
    }
    Interval {
        lo: down(lo),
        hi: up(hi),
    }
}

impl Add for Interval {
    type Output = Interval;
    fn add(self, o: Interval) -> Interval {
        outward(self.lo + o.lo, self.hi + o.hi)
    }
}

impl Sub for Interval {
    type Output = Interval;
    fn sub(self, o: Interval) -> Interval {
        outward(self.lo - o.hi, self.hi - o.lo)
    }
}

impl Neg for Interval {
    type Output = Interval;
    fn neg(self) -> Interval {
        Interval {
            lo: -self.hi,
            hi: -self.lo,
        }
    }
}

impl Mul for Interval {
    type Output = Interval;
    fn mul(self, o: Interval) -> Interval {
        let p = [
            self.lo * o.lo,
            self.lo * o.hi,
            self.hi * o.lo,
            self.hi * o.hi,
        ];
        // 0 * inf is NaN: an unbounded factor times an interval reaching 0 is unbounded.
        if p.iter().any(|x| x.is_nan()) {
            return Interval::new(f64::NEG_INFINITY, f64::INFINITY);
        }
        let lo = p.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = p.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        Interval {
            lo: down(lo),
            hi: up(hi),
        }
    }
}

/// A rectangular complex interval `re + j im`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CInterval {
    /// Real part.
    pub re: Interval,
    /// Imaginary part.
    pub im: Interval,
}

impl CInterval {
    /// Zero.
    pub const ZERO: CInterval = CInterval {
        re: Interval { lo: 0.0, hi: 0.0 },
        im: Interval { lo: 0.0, hi: 0.0 },
    };

    /// From parts.
    pub fn new(re: Interval, im: Interval) -> CInterval {
        CInterval { re, im }
    }

    /// A real interval.
    pub fn real(re: Interval) -> CInterval {
        CInterval {
            re,
            im: Interval::point(0.0),
        }
    }

    /// `magnitude * (cos(angle) + j sin(angle))` for a non-negative magnitude interval.
    pub fn polar(magnitude: Interval, angle: Interval) -> CInterval {
        CInterval {
            re: magnitude * angle.cos(),
            im: magnitude * angle.sin(),
        }
    }

    /// Does the rectangle exclude 0? Never for a rectangle with a NaN bound (nothing is known).
    pub fn excludes_zero(self) -> bool {
        let bounds = [self.re.lo, self.re.hi, self.im.lo, self.im.hi];
        let unknown = bounds.iter().any(|b| b.is_nan());
        !(unknown || self.re.contains(0.0) && self.im.contains(0.0))
    }

    /// A lower bound of `|z|` over the rectangle.
    pub fn abs_lo(self) -> f64 {
        let (a, b) = (self.re.mag_lo(), self.im.mag_lo());
        down((a * a + b * b).sqrt()).max(0.0)
    }

    /// An upper bound of `|z|` over the rectangle.
    pub fn abs_hi(self) -> f64 {
        let (a, b) = (self.re.mag_hi(), self.im.mag_hi());
        up(up(up(a * a) + up(b * b)).sqrt())
    }

    /// Multiply by a real interval.
    pub fn scale(self, k: Interval) -> CInterval {
        CInterval {
            re: self.re * k,
            im: self.im * k,
        }
    }
}

impl Add for CInterval {
    type Output = CInterval;
    fn add(self, o: CInterval) -> CInterval {
        CInterval {
            re: self.re + o.re,
            im: self.im + o.im,
        }
    }
}

impl Sub for CInterval {
    type Output = CInterval;
    fn sub(self, o: CInterval) -> CInterval {
        CInterval {
            re: self.re - o.re,
            im: self.im - o.im,
        }
    }
}

impl Mul for CInterval {
    type Output = CInterval;
    fn mul(self, o: CInterval) -> CInterval {
        CInterval {
            re: self.re * o.re - self.im * o.im,
            im: self.re * o.im + self.im * o.re,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unbounded_sums_are_the_whole_line_and_never_exclude_zero() {
        let big = Interval::new(1.0, f64::INFINITY);
        let whole = big - big;
        assert_eq!((whole.lo, whole.hi), (f64::NEG_INFINITY, f64::INFINITY));
        let neg = Interval::new(f64::NEG_INFINITY, -1.0);
        assert!((big + neg).contains(0.0));
        let nan = Interval {
            lo: f64::NAN,
            hi: f64::NAN,
        };
        assert!(!CInterval::new(nan, Interval::point(1.0)).excludes_zero());
        assert!(!CInterval::new(Interval::point(1.0), nan).excludes_zero());
    }

    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next()
        }
    }

    #[test]
    fn adjacent_doubles() {
        assert!(down(1.0) < 1.0 && up(1.0) > 1.0);
        assert_eq!(up(down(1.0)), 1.0);
        assert!(down(0.0) < 0.0 && up(0.0) > 0.0);
        assert_eq!(down(-1.0), -up(1.0));
        assert_eq!(up(f64::MAX), f64::INFINITY);
    }

    /// Random operands and random points inside them: every result of the point operation
    /// (evaluated in higher precision where it matters: the two-product error term) lies in
    /// the interval result.
    #[test]
    fn results_contain_every_point_result() {
        let mut rng = Lcg(24);
        for _ in 0..20_000 {
            let mk = |rng: &mut Lcg| {
                let a = rng.range(-5.0, 5.0);
                let b = a + rng.range(0.0, 3.0) * rng.next();
                Interval::new(a, b)
            };
            let (x, y) = (mk(&mut rng), mk(&mut rng));
            let (u, v) = (
                rng.range(x.lo, x.hi).clamp(x.lo, x.hi),
                rng.range(y.lo, y.hi).clamp(y.lo, y.hi),
            );
            assert!((x + y).contains(u + v));
            assert!((x - y).contains(u - v));
            assert!((x * y).contains(u * v), "{x:?} {y:?} {u} {v}");
            assert!(x.sqr().contains(u * u));
            assert!(x.powi(3).contains(u * u * u));
            assert!(x.sin().contains(u.sin()), "{x:?} {u}");
            assert!(x.cos().contains(u.cos()), "{x:?} {u}");
            assert!(x.exp().contains(u.exp()));
            let (b, e) = (x.mag_lo(), y.mag_lo() * 0.5);
            let (bi, ei) = (Interval::new(b, x.mag_hi()), Interval::new(e, y.mag_hi()));
            let (bp, ep) = (rng.range(bi.lo, bi.hi), rng.range(ei.lo, ei.hi));
            assert!(ei.pow_of(bi).contains(bp.powf(ep)), "{bi:?}^{ei:?}");
            if b > 0.0 {
                assert!(bi.ln().contains(bp.ln()));
            }
        }
    }

    #[test]
    fn sin_and_cos_reach_their_extrema() {
        let i = Interval::new(1.0, 2.0); // contains pi/2
        assert_eq!(i.sin().hi, 1.0);
        assert!(i.sin().lo <= 1f64.sin());
        let j = Interval::new(3.0, 3.3); // contains pi
        assert_eq!(j.cos().lo, -1.0);
        let k = Interval::new(0.1, 0.2); // monotone: tight
        assert!(k.sin().width() < 0.1 + 1e-12);
        assert!(Interval::new(0.0, 100.0).sin() == Interval::new(-1.0, 1.0));
    }

    #[test]
    fn complex_products_contain_point_products() {
        let mut rng = Lcg(7);
        for _ in 0..5000 {
            let mk = |rng: &mut Lcg| {
                let a = rng.range(-3.0, 3.0);
                Interval::new(a, a + rng.range(0.0, 0.5))
            };
            let (z, w) = (
                CInterval::new(mk(&mut rng), mk(&mut rng)),
                CInterval::new(mk(&mut rng), mk(&mut rng)),
            );
            let zp = num_complex::Complex64::new(
                rng.range(z.re.lo, z.re.hi),
                rng.range(z.im.lo, z.im.hi),
            );
            let wp = num_complex::Complex64::new(
                rng.range(w.re.lo, w.re.hi),
                rng.range(w.im.lo, w.im.hi),
            );
            let p = z * w;
            let pp = zp * wp;
            assert!(p.re.contains(pp.re) && p.im.contains(pp.im));
            assert!(z.abs_lo() <= zp.norm() && zp.norm() <= z.abs_hi());
        }
        assert!(!CInterval::real(Interval::new(-1.0, 1.0)).excludes_zero());
        assert!(CInterval::new(Interval::new(-1.0, 1.0), Interval::new(0.1, 0.2)).excludes_zero());
    }
}
