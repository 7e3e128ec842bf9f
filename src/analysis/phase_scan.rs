//! The loop gain on the ray `w = omega^(1/q) e^{j pi/(2q)}` ([`Ray`]) and the certified scan
//! for the phase crossovers of a delayed loop ([`delayed_phase_roots`]), for [`super::margins`].
//!
//! **The scan.** `g(t) = Im(e^{-j tau t^q} F(t))`, `F = P_1 conj P_0`, `t = omega^(1/q)`, is
//! stepped from where its lowest term provably dominates ([`root_free_below`]) to where `|L|`
//! provably stays below [`MIN_PHASE_CROSSOVER_GAIN`]. A step `[t_1, t_2]` is taken when one of
//! these holds, tried in order, and otherwise halved:
//!
//! 1. *Monotone phase* ([`monotone_step`]): `theta = arg(e^{-j tau t^q} F)` provably decreases
//!    by less than `pi` (the rotation outruns the turn of `F`): as many roots as sign changes.
//!    Where the delay dominates (high frequency) a step turns `theta` by about `pi/2`.
//! 2. *Taylor model* ([`taylor_step`]): `g(t_1 + s) = g(t_1) + g'(t_1) s + R`,
//!    `|R| <= M_2 s^2 / 2` with `M_2` bounding `|g''|` by the parts' absolute sums: no root when
//!    the model stays off zero, exactly one when `g` changes sign and `g'` keeps its sign. The
//!    next step is aimed past the Newton estimate of the next root.
//! 3. *Lipschitz bounds* (the scan's first form): root-free when `B(t_2) - B(t_1) +
//!    tau (t_2^q - t_1^q) B(t_2)` (`B = (sum |b_j| t^j)(sum |a_k| t^k)`) stays below `|g(t_1)|`;
//!    one root when `g` changes sign and the phase provably turns by less than `pi`.
//!
//! Every bound carries the rounding of the coefficients and powers (`kappa`, relative to the
//! absolute sums). Each root is refined by Illinois false position inside its bracket.

use crate::error::{Error, Result};
use crate::math::branch::quarter_turn_polar;
use crate::math::grid::{false_position, threshold, Toward};
use crate::math::ray_poly::RayPoly;
use crate::math::wpoly::SparsePoly;
use num_complex::Complex64;
use std::f64::consts::PI;

type C = Complex64;

/// Phase crossovers with `|L|` below this are not listed (gain margin above 60 dB; with a delay
/// they repeat every `2 pi / tau` rad/s up to infinity).
pub const MIN_PHASE_CROSSOVER_GAIN: f64 = 1e-3;
/// With a delay, phase crossovers repeat every `2 pi / tau` rad/s: the scan stops after this many
/// (or [`MAX_SCAN_STEPS`] steps) and says where.
pub const MAX_DELAYED_PHASE_CROSSOVERS: usize = 200;
/// Step budget of the delayed phase-crossover scan.
pub const MAX_SCAN_STEPS: usize = 2_000_000;

/// Up to this degree a part is evaluated on the ray by Horner's scheme on its dense rotated
/// coefficients (the paper's loops: degree 14); above it term by term (the cost of a loop at
/// q = 200, degree ~540, is then that of its ten-odd terms).
const DENSE_DEGREE: u32 = 64;

/// A part and its derivatives at one `t` ([`RayPart::jet`]).
#[derive(Debug, Clone, Copy, Default)]
struct Jet {
    value: C,
    slope: C,
    abs: f64,
    abs1: f64,
    abs2: f64,
}

/// One part `P(t e^{j pi/(2q)}) = sum (c_k e^{j k pi/(2q)}) t^k` on the ray, and its magnitude
/// sums.
struct RayPart {
    /// Dense rotated coefficients and magnitudes by power (degree <= [`DENSE_DEGREE`]).
    dense: Option<(Vec<C>, Vec<f64>)>,
    ray: RayPoly,
    /// A bound on the relative rounding of the values and sums (in units of the absolute sum):
    /// the incremental powers' ([`RayPoly::rounding`]; the scan's jets use them whatever the
    /// part's form) or Horner's rule's, two roundings per power.
    power_rounding: f64,
}

impl RayPart {
    fn new(p: &SparsePoly, q: u32) -> RayPart {
        let ray = RayPoly::new(p, q);
        let dense = (p.degree() <= DENSE_DEGREE).then(|| rotate(p, q));
        let horner = if dense.is_some() {
            2.0 * f64::from(p.degree() + 1) * f64::EPSILON
        } else {
            0.0
        };
        RayPart {
            dense,
            power_rounding: ray.rounding().max(horner),
            ray,
        }
    }

    /// `P` on the ray at `t`.
    fn value(&self, t: f64) -> C {
        match &self.dense {
            Some((c, _)) => horner(c, t),
            None => self.ray.value_abs(t).0,
        }
    }

    /// `sum |c_k| t^k` over the terms with `k < below`.
    fn abs_sum(&self, t: f64, below: u32) -> f64 {
        match &self.dense {
            Some((_, m)) => horner_real(&m[..(below as usize).min(m.len())], t),
            None => {
                let (exps, abs) = (self.ray.exponents(), self.ray.magnitudes());
                let mut sum = 0.0;
                self.ray.powers(t, |i, power| {
                    if exps[i] < below {
                        sum += abs[i] * power
                    }
                });
                sum
            }
        }
    }

    /// `P`, `P'` on the ray at `t` and the absolute sums `sum |c_k| t^k` with their first two
    /// derivatives (which bound `|P|`, `|P'|`, `|P''|`), in one pass over the terms.
    fn jet(&self, t: f64) -> Jet {
        let mut jet = Jet::default();
        let (exps, rotated, abs) = (
            self.ray.exponents(),
            self.ray.rotated(),
            self.ray.magnitudes(),
        );
        self.ray.powers(t, |i, power| {
            let (k, a) = (f64::from(exps[i]), abs[i]);
            let (per_t, per_t2) = (power / t, power / (t * t));
            jet.value += rotated[i] * power;
            jet.slope += rotated[i] * (k * per_t);
            jet.abs += a * power;
            jet.abs1 += a * k * per_t;
            jet.abs2 += a * k * (k - 1.0) * per_t2;
        });
        jet
    }

    /// `sum |c_k| t^(k - n)` over the terms with `k < below`: [`RayPart::abs_sum`] divided by
    /// `t^n` without forming `t^n`.
    fn abs_sum_scaled(&self, t: f64, below: u32, n: u32) -> f64 {
        self.ray
            .exponents()
            .iter()
            .zip(self.ray.magnitudes())
            .filter(|(&e, _)| e < below)
            .map(|(&e, &a)| a * t.powi(e as i32 - n as i32))
            .sum()
    }
}

/// `L(j omega)` and friends on the ray `w = omega^(1/q) e^{j pi/(2q)}`: each part rotated once
/// ([`RayPart`]), so every evaluation is a real-argument sum.
pub(super) struct Ray<'a> {
    pub(super) p0: &'a SparsePoly,
    pub(super) p1: &'a SparsePoly,
    pub(super) q: u32,
    pub(super) tau: f64,
    part0: RayPart,
    part1: RayPart,
}

/// `c_k e^{j k pi/(2q)}` by power (dense, ascending), and `|c_k|`.
fn rotate(p: &SparsePoly, q: u32) -> (Vec<C>, Vec<f64>) {
    let mut c = vec![C::new(0.0, 0.0); p.degree() as usize + 1];
    let mut m = vec![0.0; c.len()];
    for (e, a) in p.terms() {
        c[e as usize] = quarter_turn_polar(e as i64, q) * a;
        m[e as usize] = a.abs();
    }
    (c, m)
}

fn horner(c: &[C], t: f64) -> C {
    c.iter().rev().fold(C::new(0.0, 0.0), |v, &a| v * t + a)
}

fn horner_real(c: &[f64], t: f64) -> f64 {
    c.iter().rev().fold(0.0, |v, &a| v * t + a)
}

impl<'a> Ray<'a> {
    pub(super) fn new(p0: &'a SparsePoly, p1: &'a SparsePoly, q: u32, tau: f64) -> Ray<'a> {
        Ray {
            p0,
            p1,
            q,
            tau,
            part0: RayPart::new(p0, q),
            part1: RayPart::new(p1, q),
        }
    }

    /// `e^{-j tau t^q} P_1(w) conj(P_0(w))` at `w = t e^{j pi/(2q)}`: the phase of `L`.
    pub(super) fn rotated_cross(&self, t: f64) -> C {
        C::from_polar(1.0, -self.tau * t.powi(self.q as i32))
            * self.part1.value(t)
            * self.part0.value(t).conj()
    }

    /// The scan's point at `t` ([`ScanPoint`]): with `F = P_1 conj P_0`, `F' = P_1' conj P_0 +
    /// P_1 conj P_0'`, and the rotation `e^{-j tau t^q}` of rate `tau q t^(q-1)`.
    fn scan_point(&self, t: f64) -> ScanPoint {
        let (one, zero) = (self.part1.jet(t), self.part0.jet(t));
        let rotation = C::from_polar(1.0, -self.tau * t.powi(self.q as i32));
        let f = one.value * zero.value.conj();
        let df = one.slope * zero.value.conj() + one.value * zero.slope.conj();
        let rate = self.tau * f64::from(self.q) * t.powi(self.q as i32 - 1);
        ScanPoint {
            t,
            z: rotation * f,
            dz: rotation * (df - C::new(0.0, rate) * f),
            b: one.abs * zero.abs,
            b1: one.abs1 * zero.abs + one.abs * zero.abs1,
            b2: one.abs2 * zero.abs + 2.0 * one.abs1 * zero.abs1 + one.abs * zero.abs2,
        }
    }

    /// `(sum |b_j| t^j) / (|a_n| t^n - sum_(k<n) |a_k| t^k)`, an upper bound on `|L|` at `t`
    /// and (for a strictly proper loop, where it decreases) beyond; infinite where the
    /// denominator is not positive.
    pub(super) fn gain_bound(&self, t: f64) -> f64 {
        let n0 = self.p0.degree();
        let lead = self.p0.coefficient(n0).abs();
        let top = lead * t.powi(n0 as i32);
        let (num, den) = if top.is_finite() {
            (
                self.part1.abs_sum(t, u32::MAX),
                top - self.part0.abs_sum(t, n0),
            )
        } else {
            // Both sides divided by t^n0: no overflow where t^n0 does (q = 1000: t^2731
            // overflows at t = 1.3).
            (
                self.part1.abs_sum_scaled(t, u32::MAX, n0),
                lead - self.part0.abs_sum_scaled(t, n0, n0),
            )
        };
        if den > 0.0 {
            num / den
        } else {
            f64::INFINITY
        }
    }

    pub(super) fn loop_gain(&self, omega: f64) -> C {
        self.loop_gain_at(omega.powf(1.0 / self.q as f64), omega)
    }

    /// `L` at `omega = t^q`, both given.
    pub(super) fn loop_gain_at(&self, t: f64, omega: f64) -> C {
        let l = self.part1.value(t) / self.part0.value(t);
        if self.tau > 0.0 {
            C::from_polar(1.0, -omega * self.tau) * l
        } else {
            l
        }
    }
}

/// Where the delayed phase-crossover scan stopped before its end (at its crossover or step
/// budget).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct ScanCut {
    /// The frequency reached (rad/s).
    pub(super) omega: f64,
    /// A bound on `|L(j omega)|` at every higher frequency (`>= 1`: none).
    pub(super) gain_beyond: f64,
}

/// One point of the scan: `t`, `z = e^{-j tau t^q} F(t)` (so `g = Im z`), `dz = dz/dt` (so
/// `g' = Im dz`), and the absolute bounds `b = B(t)`, `b1 = B'(t)`, `b2 = B''(t)` of `|F|`,
/// `|F'|`, `|F''|` (`B = (sum |b_j| t^j)(sum |a_k| t^k)`, nondecreasing in `t` with its
/// derivatives).
#[derive(Debug, Clone, Copy)]
struct ScanPoint {
    t: f64,
    z: C,
    dz: C,
    b: f64,
    b1: f64,
    b2: f64,
}

/// How a step was certified.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Step {
    MonotonePhase,
    Taylor,
    Lipschitz,
    Tangency,
}

/// Roots of `g(t) = Im(e^{-j tau t^q} P_1 conj P_0)` by a scan that cannot skip one (the module
/// documentation gives its three step rules). The scan runs from where `g`'s lowest term
/// provably dominates ([`root_free_below`]) to where `|L|` provably stays below
/// [`MIN_PHASE_CROSSOVER_GAIN`], both ends found to a factor `1 + 1/(4q)` in `t`.
pub(super) fn delayed_phase_roots(ray: &Ray) -> Result<(Vec<f64>, Option<ScanCut>)> {
    let q = ray.q as i32;
    let tau = ray.tau;
    let g = |t: f64| ray.rotated_cross(t).im;
    let terms = (ray.p0.len() + ray.p1.len()) as f64;
    let kappa = ray.p0.rounding_factor()
        + ray.p1.rounding_factor()
        + ray.part0.power_rounding
        + ray.part1.power_rounding
        + 8.0 * terms * f64::EPSILON;
    let rel = 0.25 / ray.q as f64;
    // |L| <= sum |b| t^k / (|a_n| t^n - rest of P_0), decreasing in t where that denominator is
    // positive (every power of both sums is below n: the plant is strictly proper).
    let upper_l = |t: f64| ray.gain_bound(t);
    let t_hi = threshold(1.0, Toward::Infinity, 1e150, rel, |t| {
        upper_l(t) < MIN_PHASE_CROSSOVER_GAIN
    })
    .ok_or_else(|| Error::Numerical("the loop gain does not decay".into()))?;
    let Some(t_lo) = root_free_below(ray, t_hi, kappa) else {
        return Err(Error::Numerical(
            "the phase of the loop gain could not be bounded near omega = 0 (its lowest terms cancel within rounding)".into(),
        ));
    };
    let mut roots = Vec::new();
    let mut p = ray.scan_point(t_lo);
    let mut h: f64 = 0.01;
    let mut steps = 0usize;
    while p.t < t_hi {
        steps += 1;
        if steps > MAX_SCAN_STEPS || roots.len() >= MAX_DELAYED_PHASE_CROSSOVERS {
            let cut = ScanCut {
                omega: p.t.powi(q),
                gain_beyond: upper_l(p.t),
            };
            return Ok((roots, Some(cut)));
        }
        let p2 = ray.scan_point((p.t * (1.0 + h)).min(t_hi));
        let (g1, g2) = (p.z.im, p2.z.im);
        let changes = g2 != 0.0 && g1 != 0.0 && g2.signum() != g1.signum();
        let step = if monotone_step(ray, &p, &p2, kappa) {
            Some(Step::MonotonePhase)
        } else if taylor_step(ray, &p, &p2, kappa, changes) {
            Some(Step::Taylor)
        } else {
            lipschitz_step(ray, &p, &p2, kappa, changes, h)
        };
        let Some(step) = step else {
            h *= 0.5;
            continue;
        };
        if changes {
            let rtol = 4.0 * f64::EPSILON;
            roots.push(false_position(g, p.t, p2.t, rtol, 200).0);
        }
        h = match step {
            // The next step turns e^{-j tau omega} by pi/2: about two steps a crossover.
            Step::MonotonePhase => ((0.5 * PI / (tau * p2.t.powi(q))).ln_1p() / f64::from(ray.q))
                .exp_m1()
                .min(0.05),
            Step::Tangency => 1e-6,
            // Past the Newton estimate of the next root when g heads for zero.
            Step::Taylor | Step::Lipschitz => {
                let toward = -p2.z.im.signum() * p2.dz.im;
                let aim = if toward > 0.0 {
                    1.5 * p2.z.im.abs() / toward / p2.t
                } else {
                    0.0
                };
                (h * 2.0).max(aim).min(0.05)
            }
        };
        p = p2;
    }
    Ok((roots, None))
}

/// Powers of `t` in the rotation and its rates are rounded within this many ulps at `q`.
fn power_ulps(q: u32) -> f64 {
    (8.0 * f64::from(q).log2() + 8.0) * f64::EPSILON
}

/// Whether the phase `theta = arg(e^{-j tau t^q} F)`, `F = P_1 conj P_0`, provably decreases
/// on `[t_1, t_2]` by less than `pi`, and the signs of `g = |F| sin theta` at both ends are above
/// rounding: then the step holds exactly as many roots of `g` as sign changes (0 or 1), since
/// the multiples of `pi` that `theta` crosses are `pi` apart.
///
/// With `delta = B(t_2) - B(t_1)` (plus rounding) bounding `|F(t) - F(t_1)|` on the step and
/// `r <= |F(t_1)|`, `delta < r` keeps `F` off zero and turns `arg F` by at most
/// `asin(delta / r)`; the rotation adds `tau (omega_2 - omega_1)`. Monotone: `|d arg F/dt| <=
/// B'(t_2) / (r - delta)` is below the rotation's rate `tau q t_1^(q-1)`.
fn monotone_step(ray: &Ray, p1: &ScanPoint, p2: &ScanPoint, kappa: f64) -> bool {
    let tau = ray.tau;
    if !(p1.z.im.abs() > kappa * p1.b && p2.z.im.abs() > kappa * p2.b) {
        return false;
    }
    let r = p1.z.norm() * (1.0 - 4.0 * f64::EPSILON) - kappa * p1.b;
    let delta = (p2.b - p1.b) + kappa * (p1.b + p2.b);
    if !(delta >= 0.0 && delta < r) {
        return false;
    }
    let q = ray.q as i32;
    let ulps = power_ulps(ray.q);
    let rotation = tau * (p2.t.powi(q) * (1.0 + ulps) - p1.t.powi(q) * (1.0 - ulps));
    let turn = (delta / r).asin() * (1.0 + 4.0 * f64::EPSILON);
    if (turn + rotation).is_nan() || turn + rotation >= 0.99 * PI {
        return false;
    }
    let phase_rate = p2.b1 * (1.0 + kappa) / (r - delta);
    let rotation_rate = tau * f64::from(ray.q) * p1.t.powi(q - 1) * (1.0 - ulps);
    phase_rate < rotation_rate
}

/// The Taylor model of `g` on `[t_1, t_2]`: `g(t_1 + s) = g(t_1) + g'(t_1) s + R(s)`,
/// `|R| <= M_2 s^2 / 2`, `M_2 = B'' + 2 rho B' + (rho' + rho^2) B` at `t_2` bounding `|g''|`
/// (`rho = tau q t^(q-1)` the rotation's rate; every term grows with `t`). Certifies no root when
/// `|g(t_1)| - |g'|_toward s - M_2 s^2 / 2 > 0` at `s = t_2 - t_1` (the model's lower bound is
/// concave, so its ends decide), or exactly one when `g` changes sign between two values above
/// rounding and `|g'(t_1)| > M_2 (t_2 - t_1)` (then `g'` keeps its sign).
fn taylor_step(ray: &Ray, p1: &ScanPoint, p2: &ScanPoint, kappa: f64, changes: bool) -> bool {
    let (tau, q) = (ray.tau, ray.q as i32);
    let ulps = power_ulps(ray.q);
    let rate = |t: f64| tau * f64::from(ray.q) * t.powi(q - 1) * (1.0 + ulps);
    let rate_slope =
        tau * f64::from(ray.q) * f64::from(ray.q - 1) * p2.t.powi(q - 2) * (1.0 + ulps);
    let rho2 = rate(p2.t);
    let m2 = (p2.b2 + 2.0 * rho2 * p2.b1 + (rate_slope + rho2 * rho2) * p2.b) * (1.0 + kappa);
    let slope_error = kappa * (p1.b1 + rate(p1.t) * p1.b);
    let (g1, d1) = (p1.z.im, p1.dz.im);
    let g_low = g1.abs() - kappa * p1.b;
    let s = (p2.t - p1.t) * (1.0 + 2.0 * f64::EPSILON);
    if !(g_low > 0.0 && m2.is_finite()) {
        return false;
    }
    if changes {
        p2.z.im.abs() > kappa * p2.b && d1.abs() - slope_error > m2 * s
    } else {
        let toward = (-g1.signum() * d1 + slope_error).max(0.0);
        g_low - toward * s - 0.5 * m2 * s * s > 0.0
    }
}

/// The scan's first rules, by Lipschitz bounds: root-free when the change bound of `g` stays
/// below `|g(t_1)|`; one root when `g` changes sign and the phase provably turns by less than
/// `pi` (or the step is at rounding level); a step at rounding level without a sign change is a
/// tangency, stepped over.
fn lipschitz_step(
    ray: &Ray,
    p1: &ScanPoint,
    p2: &ScanPoint,
    kappa: f64,
    changes: bool,
    h: f64,
) -> Option<Step> {
    let (tau, q) = (ray.tau, ray.q as i32);
    let rotation = tau * (p2.t.powi(q) - p1.t.powi(q));
    let certified = if changes {
        // An odd number of roots: exactly one when the phase of e^{-j tau omega} P_1 conj P_0
        // turns by less than pi on the step (consecutive roots are pi apart in it).
        let (f1, df) = (p1.z.norm(), p2.b - p1.b);
        let turn = if f1 > 2.0 * df {
            std::f64::consts::FRAC_PI_2 * df / (f1 - df) + rotation
        } else {
            f64::INFINITY
        };
        turn < PI
    } else {
        let drift = p2.b - p1.b + rotation * p2.b;
        drift + kappa * (p1.b + p2.b) < p1.z.im.abs()
    };
    if certified {
        Some(Step::Lipschitz)
    } else if h < 1e-13 {
        // |g| at rounding level: a root (sign change) or a tangency; stepped over.
        Some(Step::Tangency)
    } else {
        None
    }
}

/// A `t_lo <= t_start` such that `g(t) = Im(e^{-j tau t^q} P_1 conj P_0)` has no root in
/// `(0, t_lo]`, or `None` when none can be shown.
///
/// With `F = P_1 conj P_0 = sum c_k t^k` on the ray and `theta = tau t^q`,
/// `e^{-j theta} = 1 - j theta + r`, `|r| <= theta^2 / 2`, so
/// `g = sum_k d_k t^k + R` with `d_k = Im c_k - tau Re c_(k-q)` and
/// `|R| <= tau^2 t^(2q) / 2 sum |c_k| t^k`. Below `t_lo` the lowest `d_M` outweighs every other
/// term, `R` and the coefficients' rounding (`kappa` times their magnitudes): divided by `t^M`
/// the rest is increasing in `t`, so the condition found at `t_lo` holds on all of `(0, t_lo]`.
/// A lowest term that is nonzero only within rounding, or a remainder as low as `t^M`, gives
/// `None`: the sign of `g` near 0 is then not known.
fn root_free_below(ray: &Ray, t_start: f64, kappa: f64) -> Option<f64> {
    use std::collections::BTreeMap;
    let q = ray.q;
    let tau = ray.tau;
    // Exponent -> (d_k, magnitude of what was summed into it). Quarter turns are exact, so a
    // part that is zero by structure has magnitude 0.
    let mut d: BTreeMap<u32, (f64, f64)> = BTreeMap::new();
    let mut size: BTreeMap<u32, f64> = BTreeMap::new();
    for ((j, b), mb) in ray.p1.terms().zip(ray.p1.magnitudes()) {
        for ((k, a), ma) in ray.p0.terms().zip(ray.p0.magnitudes()) {
            let rot = quarter_turn_polar(j as i64 - k as i64, q);
            let (v, m) = (b * a, mb * ma);
            let im = d.entry(j + k).or_insert((0.0, 0.0));
            im.0 += rot.im * v;
            im.1 += rot.im.abs() * m;
            let re = d.entry(j + k + q).or_insert((0.0, 0.0));
            re.0 -= tau * rot.re * v;
            re.1 += tau * rot.re.abs() * m;
            *size.entry(j + k).or_insert(0.0) += m;
        }
    }
    let (&top, &(lead, lead_mag)) = d.iter().find(|(_, (_, m))| *m > 0.0)?;
    let floor = lead.abs() - 2.0 * kappa * lead_mag;
    let lowest = *size.keys().next()?;
    if !(floor > 0.0 && floor.is_finite()) || 2 * q + lowest <= top {
        return None;
    }
    let rest = |t: f64| -> f64 {
        let terms: f64 = d
            .range(top + 1..)
            .map(|(&e, &(v, m))| (v.abs() + 2.0 * kappa * m) * t.powi((e - top) as i32))
            .sum();
        let remainder: f64 = size
            .iter()
            .map(|(&e, &m)| m * t.powi((2 * q + e - top) as i32))
            .sum();
        terms + 0.5 * tau * tau * remainder
    };
    threshold(t_start, Toward::Zero, 1e-300, 0.25 / q as f64, |t| {
        rest(t) < floor
    })
}
