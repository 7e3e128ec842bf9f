//! Discrete approximations of the fractional operator `s^alpha` for sampled controllers.
//!
//! - Grünwald–Letnikov with full memory: the weights [`gl_weights`] (used through
//!   [`crate::math::convolution`], so long horizons cost `O(N log^2 N)`).
//! - Oustaloup of order `N` on a band: `2N + 1` zero/pole pairs, each discretised by Tustin and
//!   run as a cascade (never expanded into one polynomial).
//! - CFE of the Tustin operator: the `[n/n]` Padé approximant (the continued-fraction convergent)
//!   of `((1 - z^-1)/(1 + z^-1))^alpha`, factored into real sections.
//!
//! Every section is a real biquad in transposed direct form II, the form a DSP or FPGA runs:
//! `y = b0 v + s1`, `s1 = b1 v - a1 y + s2`, `s2 = b2 v - a2 y`. Conjugate roots share a section
//! (real arithmetic needs them together); **real roots keep a first-order section each**
//! (`b2 = a2 = 0`): Oustaloup's lowest poles sit within `~1e-6` of `z = 1` at 8 kHz, and two of
//! them multiplied into one quadratic put the pole pair's position in `sqrt` of the
//! coefficients' rounding: in single precision the pair moves by `~1e-4`, out of the unit
//! circle (test `paired_real_poles_near_one_leave_the_circle_in_f32`).

use crate::error::{Error, Result};
use crate::math::roots::{Method, RootFinder};
use crate::math::wpoly::SparsePoly;
use num_complex::Complex64 as C;

/// How the controller approximates `s^mu`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FracMethod {
    /// Grünwald–Letnikov, full memory.
    Gl,
    /// Oustaloup of order `order` (2 order + 1 sections) on `[lo, hi]` rad/s.
    Oustaloup {
        /// N.
        order: usize,
        /// Lower band edge (rad/s).
        lo: f64,
        /// Upper band edge (rad/s).
        hi: f64,
    },
    /// Continued-fraction expansion of the Tustin operator, order `order` (the paper's
    /// "discrete order 5").
    Cfe {
        /// n.
        order: usize,
    },
}

/// The three methods at the CLI's defaults: Grünwald–Letnikov, Oustaloup `N = 5` on
/// `[1e-2, 1e5]` rad/s, CFE order 5 (the paper's "discrete order 5").
pub const DEFAULT_METHODS: [FracMethod; 3] = [
    FracMethod::Gl,
    FracMethod::Oustaloup {
        order: 5,
        lo: 1e-2,
        hi: 1e5,
    },
    FracMethod::Cfe { order: 5 },
];

impl FracMethod {
    /// Check orders and band.
    pub fn validate(&self) -> Result<()> {
        match *self {
            FracMethod::Gl => Ok(()),
            FracMethod::Oustaloup { order, lo, hi } => {
                if !(1..=20).contains(&order) {
                    return Err(Error::invalid(
                        "order",
                        order,
                        "an Oustaloup order N in [1, 20]",
                    ));
                }
                if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo < hi) {
                    return Err(Error::invalid(
                        "band",
                        format!("{lo}:{hi}"),
                        "0 < lo < hi (rad/s)",
                    ));
                }
                Ok(())
            }
            FracMethod::Cfe { order } => {
                if !(1..=12).contains(&order) {
                    return Err(Error::invalid("order", order, "a CFE order n in [1, 12]"));
                }
                Ok(())
            }
        }
    }
}

/// The factor on IFADRC's observer step while an actuator limit is active: `1 / (1 + T c)`
/// with `c` the current-sample weight of its `D^mu z1` (`T^-mu` for Grünwald–Letnikov, the
/// filter's direct term otherwise). Fed the applied `u`, the observer's `z1'` carries `-D^mu z1`
/// (through `q_hat`); taken implicitly in its current sample, the step is stable at any rate
/// (explicitly it needs `T c < 2`, false for `mu > 1` at fine rates: `0.05^-0.31 = 2.5` at
/// 20 Hz for `mu = 1.31`).
pub fn limited_step(dt: f64, direct: f64) -> f64 {
    1.0 / (1.0 + dt * direct)
}

/// Grünwald–Letnikov weights `g_j = (-1)^j binom(alpha, j)`, `j = 0..n`.
pub fn gl_weights(alpha: f64, n: usize) -> Vec<f64> {
    let mut g = Vec::with_capacity(n);
    let mut w = 1.0;
    for j in 0..n {
        if j > 0 {
            w *= 1.0 - (alpha + 1.0) / j as f64;
        }
        g.push(w);
    }
    g
}

/// A real second-order section `(b0 + b1 x + b2 x^2) / (1 + a1 x + a2 x^2)`, `x = z^-1`, with
/// its transposed-direct-form-II state.
#[derive(Debug, Clone, Copy)]
struct Biquad {
    c: [f64; 5],
    s1: f64,
    s2: f64,
}

impl Biquad {
    fn new(c: [f64; 5]) -> Biquad {
        Biquad {
            c,
            s1: 0.0,
            s2: 0.0,
        }
    }
}

/// The factors `(1 - x/r)` of the roots `r` as real sections: conjugate pairs multiplied into
/// one quadratic, real roots one linear factor each; ordered by the root's modulus in `z`
/// (`1/|r|`), largest first.
fn root_sections(roots: &[C]) -> Result<Vec<[f64; 3]>> {
    let complex = |r: &C| r.im.abs() > 1e-12 * r.norm();
    let upper: Vec<C> = roots
        .iter()
        .copied()
        .filter(|r| complex(r) && r.im > 0.0)
        .collect();
    let lower = roots.iter().filter(|r| complex(r) && r.im < 0.0).count();
    if upper.len() != lower {
        return Err(Error::Numerical(
            "CFE: complex roots without their conjugates".into(),
        ));
    }
    let mut out: Vec<(f64, [f64; 3])> = upper
        .iter()
        .map(|r| {
            let inv = r.inv();
            (inv.norm(), [1.0, -2.0 * inv.re, inv.norm_sqr()])
        })
        .collect();
    for r in roots.iter().filter(|r| !complex(r)) {
        out.push((1.0 / r.re.abs(), [1.0, -1.0 / r.re, 0.0]));
    }
    out.sort_by(|a, b| b.0.total_cmp(&a.0));
    Ok(out.into_iter().map(|(_, q)| q).collect())
}

/// A cascade of second-order sections with a gain: an IIR approximation of `s^alpha`.
#[derive(Debug, Clone)]
pub struct FracFilter {
    gain: f64,
    sections: Vec<Biquad>,
}

impl FracFilter {
    /// Oustaloup's approximation of `s^alpha` on `[lo, hi]`, Tustin-discretised with step `dt`.
    pub fn oustaloup(alpha: f64, order: usize, lo: f64, hi: f64, dt: f64) -> FracFilter {
        let n = order as i64;
        let m = (2 * order + 1) as f64;
        let ratio = hi / lo;
        let c = 2.0 / dt;
        let mut first: Vec<([f64; 2], [f64; 2])> = Vec::new();
        for k in -n..=n {
            let zero = lo * ratio.powf((k as f64 + n as f64 + 0.5 * (1.0 - alpha)) / m);
            let pole = lo * ratio.powf((k as f64 + n as f64 + 0.5 * (1.0 + alpha)) / m);
            // (s + zero)/(s + pole) with s = c (1 - x)/(1 + x), x = z^-1.
            let den = c + pole;
            first.push((
                [(c + zero) / den, (zero - c) / den],
                [1.0, (pole - c) / den],
            ));
        }
        // Real zeros and poles: one first-order section each (see the module documentation).
        let sections = first
            .iter()
            .map(|(b, a)| Biquad::new([b[0], b[1], 0.0, a[1], 0.0]))
            .collect();
        FracFilter {
            gain: hi.powf(alpha),
            sections,
        }
    }

    /// The `[n/n]` Padé (CFE) approximant of `((2/dt) (1 - x)/(1 + x))^alpha`, `x = z^-1`.
    pub fn cfe_tustin(alpha: f64, order: usize, dt: f64) -> Result<FracFilter> {
        let n = order;
        // Taylor coefficients of (1 - x)^alpha (1 + x)^-alpha up to x^(2n).
        let series = |a: f64, sign: f64| -> Vec<f64> {
            let mut v = vec![1.0; 2 * n + 1];
            for k in 1..=2 * n {
                v[k] = v[k - 1] * (a - (k - 1) as f64) / k as f64 * sign;
            }
            v
        };
        let (s1, s2) = (series(alpha, -1.0), series(-alpha, 1.0));
        let c: Vec<f64> = (0..=2 * n)
            .map(|k| (0..=k).map(|j| s1[j] * s2[k - j]).sum())
            .collect();
        // Denominator q (q0 = 1): sum_{j=1..n} q_j c_{k-j} = -c_k, k = n+1..2n.
        let mat = nalgebra::DMatrix::from_fn(n, n, |i, j| {
            let k = n + 1 + i;
            let idx = k as i64 - (j as i64 + 1);
            if idx >= 0 {
                c[idx as usize]
            } else {
                0.0
            }
        });
        let rhs = nalgebra::DVector::from_fn(n, |i, _| -c[n + 1 + i]);
        let sol = mat
            .lu()
            .solve(&rhs)
            .ok_or_else(|| Error::Numerical(format!("CFE order {n}: singular Padé system")))?;
        let mut q = vec![1.0];
        q.extend(sol.iter().copied());
        let p: Vec<f64> = (0..=n)
            .map(|i| (0..=i).map(|j| q[j] * c[i - j]).sum())
            .collect();
        // Factor: P(x)/Q(x) = (p0/q0) prod (1 - x/rho) / prod (1 - x/sigma).
        let roots = |coefs: &[f64]| -> Result<Vec<C>> {
            let poly = SparsePoly::from_dense(coefs);
            if poly.low_degree() != 0 {
                return Err(Error::Numerical("CFE: zero root".into()));
            }
            Ok(RootFinder::new()
                .roots(&poly, Method::Companion)
                .roots
                .clone())
        };
        let (zeros, poles) = (roots(&p)?, roots(&q)?);
        if zeros.len() != poles.len() {
            return Err(Error::Numerical(format!(
                "CFE order {n}: degree of the approximant dropped"
            )));
        }
        if let Some(bad) = poles.iter().find(|s| s.norm() <= 1.0) {
            return Err(Error::Numerical(format!(
                "CFE order {n}: unstable pole z = {:.4}",
                bad.inv()
            )));
        }
        // Zero and pole sections side by side (largest modulus first); where one side has
        // fewer sections, the rest of the other side's sit over a numerator (denominator) of 1.
        let (zs, ps) = (root_sections(&zeros)?, root_sections(&poles)?);
        let one = [1.0, 0.0, 0.0];
        let sections = (0..zs.len().max(ps.len()))
            .map(|i| {
                let (b, a) = (zs.get(i).unwrap_or(&one), ps.get(i).unwrap_or(&one));
                Biquad::new([b[0], b[1], b[2], a[1], a[2]])
            })
            .collect();
        Ok(FracFilter {
            gain: (2.0 / dt).powf(alpha) * p[0] / q[0],
            sections,
        })
    }

    /// Build the filter for `method` (not for GL, which is a convolution).
    ///
    /// Oustaloup and the CFE approximate orders `|alpha| <= 1` (their zero/pole placement and
    /// the Tustin operator's singularity at `z = -1` are those of a fractional part). An order
    /// `1 < |alpha| < 2` is split as `s^alpha = s^(±1) s^(alpha ∓ 1)`: the fractional part by
    /// the method, the integer part as one more first-order section, the backward difference
    /// `(1 - z^-1)/dt` for `s` or the accumulator `dt/(1 - z^-1)` for `1/s` (with the
    /// observer's one-sample delay, forward Euler, as the integer-order observer's). The split
    /// filter is first-order accurate in `dt` (as Grünwald–Letnikov and the explicit Euler of
    /// the integer states are), exact in its fractional band as the method is.
    pub fn for_method(method: FracMethod, alpha: f64, dt: f64) -> Result<Option<FracFilter>> {
        method.validate()?;
        if alpha.abs() > 1.0 {
            let whole = alpha.signum();
            let filter = Self::for_method(method, alpha - whole, dt)?;
            return Ok(filter.map(|f| f.times_integer(whole > 0.0, dt)));
        }
        Ok(match method {
            FracMethod::Gl => None,
            FracMethod::Oustaloup { order, lo, hi } => {
                Some(FracFilter::oustaloup(alpha, order, lo, hi, dt))
            }
            FracMethod::Cfe { order } => Some(FracFilter::cfe_tustin(alpha, order, dt)?),
        })
    }

    /// This filter times `s` (backward difference, `derivative`) or `1/s` (accumulator).
    fn times_integer(mut self, derivative: bool, dt: f64) -> FracFilter {
        if derivative {
            self.gain /= dt;
            self.sections.push(Biquad::new([1.0, -1.0, 0.0, 0.0, 0.0]));
        } else {
            self.gain *= dt;
            self.sections.push(Biquad::new([1.0, 0.0, 0.0, -1.0, 0.0]));
        }
        self
    }

    /// One sample in, one sample out (transposed direct form II per section).
    pub fn step(&mut self, x: f64) -> f64 {
        let mut v = x * self.gain;
        for s in self.sections.iter_mut() {
            let [b0, b1, b2, a1, a2] = s.c;
            let y = b0 * v + s.s1;
            s.s1 = b1 * v - a1 * y + s.s2;
            s.s2 = b2 * v - a2 * y;
            v = y;
        }
        v
    }

    /// The frequency response at `z = e^{j omega dt}`.
    pub fn response(&self, omega: f64, dt: f64) -> C {
        let x = C::from_polar(1.0, -omega * dt); // z^-1
        self.sections.iter().fold(C::new(self.gain, 0.0), |acc, s| {
            let [b0, b1, b2, a1, a2] = s.c;
            acc * (b0 + x * (b1 + x * b2)) / (1.0 + x * (a1 + x * a2))
        })
    }

    /// The weight of the current input in the output (`gain prod b0`): the filter's direct
    /// feedthrough.
    pub fn direct_term(&self) -> f64 {
        self.sections.iter().fold(self.gain, |acc, s| acc * s.c[0])
    }

    /// Number of second-order sections.
    pub fn sections(&self) -> usize {
        self.sections.len()
    }

    /// The input gain and each section's `[b0, b1, b2, a1, a2]`, as [`Self::step`] applies them
    /// (for exported code).
    pub fn coefficients(&self) -> (f64, Vec<[f64; 5]>) {
        let sections = self.sections.iter().map(|s| s.c).collect();
        (self.gain, sections)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::branch::jw_pow;

    #[test]
    fn gl_weights_are_binomials() {
        let g = gl_weights(0.5, 4);
        assert_eq!(g[0], 1.0);
        assert!(
            (g[1] + 0.5).abs() < 1e-15
                && (g[2] + 0.125).abs() < 1e-15
                && (g[3] + 0.0625).abs() < 1e-15
        );
        // alpha = 1: the backward difference 1, -1, 0, 0.
        assert_eq!(gl_weights(1.0, 4), vec![1.0, -1.0, 0.0, 0.0]);
    }

    #[test]
    fn oustaloup_matches_s_alpha_inside_its_band() {
        let dt = 1.0 / 8000.0;
        for alpha in [0.8, -0.8, 0.5] {
            let f = FracFilter::oustaloup(alpha, 5, 1e-2, 1e5, dt);
            assert_eq!(f.sections(), 11);
            for w in [1.0, 10.0, 100.0, 1000.0] {
                let h = f.response(w, dt);
                let exact = jw_pow(w, alpha);
                // Ripple of an order-5 Oustaloup over 7 decades, plus Tustin warping at 1e3: ~3 %.
                assert!(
                    (h - exact).norm() <= 0.05 * exact.norm(),
                    "alpha {alpha} w {w}: {h} vs {exact}"
                );
            }
        }
    }

    #[test]
    fn cfe_converges_to_the_tustin_operator_away_from_z_equal_plus_minus_one() {
        // The Padé/CFE expansion is about z^-1 = 0; on the unit circle it converges away from the
        // branch points z = +-1 (omega dt = 0 and pi), and slowly near them.
        let dt = 1.0 / 8000.0;
        let err = |alpha: f64, order: usize, wt: f64| {
            let f = FracFilter::cfe_tustin(alpha, order, dt).unwrap();
            let w = wt / dt;
            let x = C::from_polar(1.0, -wt);
            let tustin = ((C::new(1.0, 0.0) - x) / (C::new(1.0, 0.0) + x) * (2.0 / dt)).powf(alpha);
            (f.response(w, dt) - tustin).norm() / tustin.norm()
        };
        for alpha in [0.8, 0.3, -0.8] {
            for wt in [0.5, 1.0, 1.57, 2.5] {
                assert!(
                    err(alpha, 5, wt) < 2e-3,
                    "alpha {alpha} wt {wt}: {}",
                    err(alpha, 5, wt)
                );
                assert!(
                    err(alpha, 8, wt) < err(alpha, 5, wt) && err(alpha, 5, wt) < err(alpha, 3, wt)
                );
            }
            // Near z = 1 (the paper's observer band at 8 kHz: 400 rad/s, omega dt = 0.05) order 5
            // is off by ~12 %: a property of the method, reported, not hidden.
            let low = err(alpha, 5, 0.05);
            assert!(low > 0.05 && low < 0.2, "alpha {alpha}: {low}");
        }
        assert!(FracMethod::Cfe { order: 0 }.validate().is_err());
        assert!(FracMethod::Oustaloup {
            order: 5,
            lo: 10.0,
            hi: 1.0
        }
        .validate()
        .is_err());
    }

    #[test]
    fn second_order_sections_are_the_zero_pole_product() {
        // Independent: Oustaloup's zeros and poles (s + w_z)/(s + w_p) at s = (2/T)(1 - x)/(1 + x),
        // multiplied out directly, against the cascade of biquads.
        let dt = 1.0 / 8000.0;
        for (alpha, order) in [(0.8, 5usize), (-0.8, 4), (0.3, 1)] {
            let (lo, hi) = (1e-2, 1e5);
            let f = FracFilter::oustaloup(alpha, order, lo, hi, dt);
            assert_eq!(f.sections(), 2 * order + 1);
            let m = (2 * order + 1) as f64;
            for theta in [1e-4, 0.05, 1.0, 3.0] {
                let x = C::from_polar(1.0, -theta);
                let s = (1.0 - x) / (1.0 + x) * (2.0 / dt);
                let mut direct = C::new(hi.powf(alpha), 0.0);
                for k in 0..(2 * order + 1) {
                    let zero = lo * (hi / lo).powf((k as f64 + 0.5 * (1.0 - alpha)) / m);
                    let pole = lo * (hi / lo).powf((k as f64 + 0.5 * (1.0 + alpha)) / m);
                    direct *= (s + zero) / (s + pole);
                }
                let cascade = f.response(theta / dt, dt);
                // Each factor b0 + b1 x cancels to ~theta near z = 1: a few ulps / theta each.
                let tol = 1e-13 + (2 * order + 1) as f64 * 4.0 * f64::EPSILON / theta;
                assert!(
                    (cascade - direct).norm() <= tol * direct.norm(),
                    "alpha {alpha} theta {theta}: {cascade} vs {direct}"
                );
            }
        }
        // CFE: between n/2 (all roots complex) and n sections (all real).
        for order in 1..=8 {
            let f = FracFilter::cfe_tustin(0.8, order, dt).unwrap();
            assert!(
                (order.div_ceil(2)..=order).contains(&f.sections()),
                "{order}"
            );
        }
    }

    #[test]
    fn paired_real_poles_near_one_leave_the_circle_in_f32() {
        // Why real roots keep first-order sections: the two lowest Oustaloup poles of s^-0.8 at
        // 8 kHz (band 1e-2..1e5), as one quadratic rounded to f32, against each alone.
        let dt = 1.0 / 8000.0;
        let f = FracFilter::oustaloup(-0.8, 5, 1e-2, 1e5, dt);
        let (_, c) = f.coefficients();
        let (p1, p2) = (-c[0][3], -c[1][3]); // poles z = -a1 of the first two sections
        assert!(
            1.0 - p1 < 1e-5 && 1.0 - p2 < 1e-4 && p1 < 1.0 && p2 < 1.0,
            "{p1} {p2}"
        );
        let r = |x: f64| x as f32 as f64;
        // Alone: each pole stays inside, within rounding of where it was.
        for p in [p1, p2] {
            assert!(r(p) < 1.0 && (r(p) - p).abs() < 1e-7);
        }
        // Paired: z^2 + a1 z + a2 with a1 = -(p1 + p2), a2 = p1 p2 in f32.
        let (a1, a2) = (r(-(p1 + p2)), r(p1 * p2));
        let disc = C::new(a1 * a1 - 4.0 * a2, 0.0).sqrt();
        let roots = [(-a1 + disc) / 2.0, (-a1 - disc) / 2.0];
        let moved = roots
            .iter()
            .map(|z| (z - p1).norm().min((z - p2).norm()))
            .fold(0.0, f64::max);
        let outside = roots.iter().any(|z| z.norm() >= 1.0);
        assert!(moved > 10.0 * (1.0 - p1) || outside, "{roots:?}");
    }

    #[test]
    fn filters_step_like_their_response() {
        // A sine through the filter settles to |H| sin(w t + arg H).
        let dt = 1.0 / 8000.0;
        let mut f = FracFilter::oustaloup(0.6, 4, 1e-1, 1e4, dt);
        let w = 200.0;
        let h = f.response(w, dt);
        let mut last = 0.0;
        let n = 40000;
        for k in 0..n {
            last = f.step((w * k as f64 * dt).sin());
        }
        let t = (n - 1) as f64 * dt;
        let expected = h.norm() * (w * t + h.arg()).sin();
        assert!(
            (last - expected).abs() < 1e-3 * h.norm(),
            "{last} vs {expected}"
        );
    }
}
