//! The plant under a zero-order hold on the unit circle, with a proven error bound.
//!
//! The samples of the held plant are `y_n = sum_i h_i u_(n-i)` with `h_i = S(iT - tau) -
//! S((i-1)T - tau)` (`S` the step response, as the simulator runs it), so
//! `P(z) = (1 - z^-1) Z[S(nT - tau)]`, and by Poisson summation on the unit circle
//! `z = e^{j theta}`:
//!
//! `P(e^{j theta}) = (1 - e^{-j theta})/T sum_k F(j omega_k)`, `F(s) = G(s) e^{-s tau}/s`,
//! `omega_k = (theta + 2 pi k)/T`.
//!
//! For an unstable plant this is the analytic continuation of the z-transform from `|z| > e^{pT}`
//! (its poles `e^{pT}` are off the circle). The sum converges like `k^(-1-rho)` (`rho` the
//! relative degree, 0.8 for the paper): far too slowly to truncate. So:
//!
//! - `|k| <= K`: summed directly;
//! - `|k| > K`: `G = w^-r N~(1/w)/D~(1/w)` (`w = s^(1/q)`, `r` the relative degree in `w`) is
//!   expanded in powers of `1/w`, `G = sum_(m<M) c_m w^(-r-m) + R_M`. Each pure power's tail is a
//!   Hurwitz zeta value ([`crate::math::zeta`], with its bound): `sum_(k>K) (j omega_k)^-beta =
//!   e^{-j pi beta/2} (2 pi/T)^-beta zeta(beta, K + 1 + theta/(2 pi))` and the mirror image for
//!   `k < -K`. With a delay of a whole number `d` of samples the tail only gains the factor
//!   `e^{-j theta d}`; with a fractional part `f`, the terms carry `e^{-j 2 pi k f}` and each
//!   tail is a Lerch sum ([`crate::math::lerch`], summation by parts, with its bound), `K`
//!   raised until `(K + 1) 2 sin(pi f) >= 80` (at most 2048).
//! - The remainder: `R_M = w^-(r+M) E(1/w)/D~(1/w)` exactly, with `E` the polynomial left by the
//!   series division, so `|F_rem(j omega)| <= C omega^-gamma` for `omega >= omega_min`,
//!   `gamma = 1 + (r+M)/q`, and its tail is bounded by the first term plus the integral.
//!
//! `K` is the first alias count where `D~` is dominated by its leading term (`|x| <= 1/10`) and
//! `M` is raised until the remainder's tail is below `1e-14` of the leading term's: for the
//! paper's plant at 8 kHz, `K = 1` and a handful of terms.

use crate::analysis::stability;
use crate::error::{Error, Result};
use crate::math::lerch::lerch_phi;
use crate::math::order::{Order, DEFAULT_Q_MAX};
use crate::math::ray_poly::RayPoly;
use crate::math::roots::Method;
use crate::math::zeta::hurwitz_zeta;
use crate::model::{Params, Plant};
use num_complex::Complex64 as C;
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Most powers of `1/w` in the expansion.
const MAX_SERIES: usize = 400;
/// Fewest direct aliases on each side: from `K = 10` on, every zeta argument is `>= 10.5`,
/// where Euler–Maclaurin needs no direct terms (cheaper than fewer aliases and more powers).
const MIN_ALIASES: usize = 10;
/// Most direct aliases on each side.
const MAX_ALIASES: usize = 1 << 16;
/// Most direct aliases on each side when the delay has a fractional part `f`: the tail's Lerch
/// sums ([`lerch_phi`]) gain `(beta + i)/(a |1 - z|)` per order, `|1 - z| = 2 sin(pi f)`, so
/// the aliases are raised until `a |1 - z| >= LERCH_REACH`, at most to this many.
const FRACTIONAL_DELAY_ALIASES: usize = 2048;
/// `a |1 - z|` the first tail term must reach (see [`FRACTIONAL_DELAY_ALIASES`]): 20 orders
/// then gain about `1e-15` for `beta ~ 2`.
const LERCH_REACH: f64 = 80.0;

/// `P(e^{j theta})` with its bound, and the factor that removes the unstable poles.
#[derive(Debug, Clone, Copy)]
pub struct ZohValue {
    /// The sampled plant's frequency response.
    pub value: C,
    /// `|value - exact| <= bound`.
    pub bound: f64,
    /// `prod_i (1 - rho_i e^{-j theta})` over the unstable poles `rho_i = e^{p_i T}` (1 if none).
    pub unstable_factor: C,
}

/// The held plant of one loop at one sampling rate (see the module documentation).
#[derive(Debug, Clone)]
pub struct ZohPlant {
    /// `N(w)`, `D(w)` at the plant parameters, `w = s^(1/q)`, on the ray of `s = j omega`.
    num: RayPoly,
    den: RayPoly,
    q: u32,
    dt: f64,
    /// Whole samples of the delay.
    delay_samples: f64,
    /// Fractional part of the delay in samples, in `[0, 1)`.
    delay_fraction: f64,
    /// Expansion terms `(beta, c)`: `F ~ c s^-beta`.
    series: Vec<(f64, f64)>,
    /// Bound on both remainder tails (before the factor `|1 - e^{-j theta}|/T`).
    remainder_tail: f64,
    aliases: usize,
    /// `e^{p T}` of the plant's poles with `Re p > 0` on the principal sheet.
    unstable: Vec<C>,
    /// Poles on the imaginary axis (to rounding): the verdict is marginal.
    undamped: Vec<C>,
    /// `G(0)`.
    dc_gain: f64,
    /// Responses computed so far, by `theta` bits (shared by the clones: a design search
    /// samples the same held plant at the same frequencies for every candidate controller).
    responses: std::sync::Arc<std::sync::Mutex<std::collections::HashMap<u64, ZohValue>>>,
}

/// Most responses one held plant remembers.
const RESPONSES_REMEMBERED: usize = 1 << 16;

/// The high-frequency expansion of `N~/D~` in powers of `x = 1/w` (see the module
/// documentation): its inputs.
struct Expansion<'a> {
    /// `N~`, `D~` coefficients in `x`.
    n_rev: &'a [f64],
    d_rev: &'a [f64],
    /// Relative degree in `w` and the denominator `q` of the exponents.
    r: u32,
    q: u32,
    /// `sigma` and `omega` at the last direct alias.
    s_max: f64,
    w_min: f64,
    dt: f64,
    /// `|D~(0)|` and the tail `sum_(k>=1) |d_k| s_max^k` bounding `D~` from below.
    d0: f64,
    tail: f64,
}

impl Expansion<'_> {
    /// The coefficients `c_m` until the remainder's tail is below `1e-14` of the leading term's
    /// (at most [`MAX_SERIES`]), and that tail.
    fn series(&self) -> (Vec<f64>, f64) {
        let Expansion {
            n_rev,
            d_rev,
            r,
            q,
            s_max,
            w_min,
            dt,
            d0,
            tail,
        } = *self;
        let (dn, dd) = (n_rev.len() - 1, d_rev.len() - 1);
        let qf = q as f64;
        let mut c: Vec<f64> = Vec::new();
        let mut remainder_tail = f64::INFINITY;
        let lead = |c: &[f64]| {
            c.iter()
                .enumerate()
                .find(|(_, v)| **v != 0.0)
                .map(|(m, v)| {
                    let beta = 1.0 + (r as f64 + m as f64) / qf;
                    v.abs() * w_min.powf(-beta) * (1.0 + w_min * dt / TAU / (beta - 1.0))
                })
                .unwrap_or(0.0)
        };
        for m in 0..=MAX_SERIES {
            // Remainder after m terms: E = (N~ - D~ C_m) / x^m.
            let len = (dn + 1).max(dd + m);
            let mut e = vec![0.0; len + 1];
            for (i, v) in n_rev.iter().enumerate() {
                e[i] += v;
            }
            for (i, d) in d_rev.iter().enumerate() {
                for (j, cj) in c.iter().enumerate() {
                    e[i + j] -= d * cj;
                }
            }
            let e_bound = e[m.min(e.len())..]
                .iter()
                .rev()
                .fold(0.0, |acc: f64, v| acc * s_max + v.abs());
            let gamma = 1.0 + (r as f64 + m as f64) / qf;
            let cb = e_bound / (d0 - tail);
            remainder_tail = 2.0
                * cb
                * (w_min.powf(-gamma) + dt / TAU * w_min.powf(1.0 - gamma) / (gamma - 1.0));
            if m > 0 && remainder_tail <= 1e-14 * lead(&c) {
                break;
            }
            if m == MAX_SERIES {
                break;
            }
            let next = (n_rev.get(m).copied().unwrap_or(0.0)
                - (1..=m.min(dd)).map(|i| d_rev[i] * c[m - i]).sum::<f64>())
                / d_rev[0];
            c.push(next);
        }
        (c, remainder_tail)
    }
}

impl ZohPlant {
    /// The held plant `plant` (with its delay) at `fs`, with `mu`, `a0`, `b0` as in the loop.
    pub fn new(plant: &Plant, mu: f64, params: &Params, fs: f64) -> Result<ZohPlant> {
        if !(fs.is_finite() && fs > 0.0) {
            return Err(Error::invalid("fs", fs, "a sampling rate > 0 (Hz)"));
        }
        let dt = 1.0 / fs;
        let (a0, b0) = (params.a0, params.b0);
        let order = Order::from_f64(mu, DEFAULT_Q_MAX)?;
        let (q, num, den) = plant.in_w(order.p, order.q, a0, b0);
        if num.is_empty() {
            return Err(Error::invalid(
                "plant",
                plant,
                "a plant with a nonzero numerator",
            ));
        }
        if den.degree() <= num.degree() {
            return Err(Error::invalid(
                "plant",
                plant,
                "a strictly proper plant for the sampled loop (a held input through a biproper plant has a direct feedthrough)",
            ));
        }
        let free = plant.clone().with_delay(0.0)?;
        let g0 = free.response(C::new(0.0, 0.0), mu, a0, b0);
        if !(g0.re.is_finite() && den.coefficient(0) != 0.0) {
            return Err(Error::invalid(
                "plant",
                plant,
                "a plant without a pole at s = 0 (D(0) != 0) for the sampled verdict",
            ));
        }
        let (unstable, undamped) = unstable_poles(&den, q, dt)?;
        let r = den.degree() - num.degree();
        let (dn, dd) = (num.degree() as usize, den.degree() as usize);
        // N~(x) = sum n_e x^(dN - e), D~(x) = sum d_e x^(dD - e), x = 1/w.
        let mut n_rev = vec![0.0; dn + 1];
        for (e, c) in num.terms() {
            n_rev[dn - e as usize] = c;
        }
        let mut d_rev = vec![0.0; dd + 1];
        for (e, c) in den.terms() {
            d_rev[dd - e as usize] = c;
        }
        let d0 = d_rev[0].abs();
        let tail_of = |x: f64| {
            d_rev[1..]
                .iter()
                .rev()
                .fold(0.0, |acc, d| acc * x + d.abs())
                * x
        };
        let omega_min = |k: usize| TAU / dt * (k as f64 + 0.5);
        let sigma = |k: usize| omega_min(k).powf(-1.0 / q as f64);
        let mut aliases = MIN_ALIASES;
        while tail_of(sigma(aliases)) > 0.1 * d0 {
            aliases *= 2;
            if aliases > MAX_ALIASES {
                return Err(Error::Numerical(format!(
                    "the plant's high-frequency expansion does not converge by {} aliases at fs = {} Hz (a sampling rate this low leaves the aliases below the plant's corner frequencies)",
                    MAX_ALIASES,
                    crate::format::rate(fs)
                )));
            }
        }
        let (delay_samples, delay_fraction) = split_delay(plant.delay * fs);
        if delay_fraction > 0.0 {
            let reach = LERCH_REACH / (2.0 * (PI * delay_fraction).sin());
            aliases = aliases.max((reach.ceil() as usize).min(FRACTIONAL_DELAY_ALIASES));
        }
        let (s_max, w_min) = (sigma(aliases), omega_min(aliases));
        let qf = q as f64;
        // Series c_m of N~/D~.
        let expansion = Expansion {
            n_rev: &n_rev,
            d_rev: &d_rev,
            r,
            q,
            s_max,
            w_min,
            dt,
            d0,
            tail: tail_of(s_max),
        };
        let (c, remainder_tail) = expansion.series();
        let series = c
            .iter()
            .enumerate()
            .filter(|(_, v)| **v != 0.0)
            .map(|(m, v)| (1.0 + (r as f64 + m as f64) / qf, *v))
            .collect();
        Ok(ZohPlant {
            num: RayPoly::new(&num, q),
            den: RayPoly::new(&den, q),
            q,
            dt,
            delay_samples,
            delay_fraction,
            series,
            remainder_tail,
            aliases,
            unstable,
            undamped,
            dc_gain: g0.re,
            responses: Default::default(),
        })
    }

    /// `e^{pT}` of the plant's unstable poles (`Re p > 0`, principal sheet).
    pub fn unstable_poles(&self) -> &[C] {
        &self.unstable
    }

    /// Poles on the imaginary axis (to rounding), as `e^{pT}` on the unit circle.
    pub fn undamped_poles(&self) -> &[C] {
        &self.undamped
    }

    /// Direct aliases summed on each side of `k = 0`.
    pub fn aliases(&self) -> usize {
        self.aliases
    }

    /// Terms of the high-frequency expansion.
    pub fn series_terms(&self) -> usize {
        self.series.len()
    }

    /// `P(e^{j theta})`, `0 <= theta <= pi`, with its error bound.
    pub fn response(&self, theta: f64) -> ZohValue {
        let key = theta.to_bits();
        let lock = || self.responses.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(v) = lock().get(&key) {
            return *v;
        }
        let v = self.compute_response(theta);
        let mut memo = lock();
        if memo.len() < RESPONSES_REMEMBERED {
            memo.insert(key, v);
        }
        v
    }

    fn compute_response(&self, theta: f64) -> ZohValue {
        let x = C::from_polar(1.0, -theta); // z^-1
        let unstable_factor = self
            .unstable
            .iter()
            .fold(C::new(1.0, 0.0), |acc, rho| acc * (1.0 - rho * x));
        if theta == 0.0 {
            return ZohValue {
                value: C::new(self.dc_gain, 0.0),
                bound: 4.0 * f64::EPSILON * self.dc_gain.abs(),
                unstable_factor,
            };
        }
        let dt = self.dt;
        let (d, f) = (self.delay_samples, self.delay_fraction);
        // G(j omega) = N(w)/D(w) on the ray w = |omega|^(1/q) e^{j pi/(2q)} (principal
        // branch), its conjugate for omega < 0 (real coefficients), and a bound on its relative
        // rounding: each part's (RayPoly::rounding and the rotated coefficients' few ulps, in
        // units of its absolute sum) over its modulus, and a few ulps for the quotient.
        let inv_q = 1.0 / self.q as f64;
        let (kn, kd) = (
            self.num.rounding() + 8.0 * f64::EPSILON,
            self.den.rounding() + 8.0 * f64::EPSILON,
        );
        let g = |omega: f64| {
            let t = omega.abs().powf(inv_q);
            let ((n, an), (d, ad)) = (self.num.value_abs(t), self.den.value_abs(t));
            let v = n / d;
            let rel = kn * an / n.norm() + kd * ad / d.norm() + 8.0 * f64::EPSILON;
            (if omega >= 0.0 { v } else { v.conj() }, rel)
        };
        // Delay phase of alias k: -theta (d + f) - 2 pi k f, reduced exactly in k f (x - floor x
        // is exact).
        let delay = |k: i64| {
            if d == 0.0 && f == 0.0 {
                return C::new(1.0, 0.0);
            }
            let x = k as f64 * f;
            C::from_polar(1.0, -theta * (d + f) - TAU * (x - x.floor()))
        };
        let mut sum = C::new(0.0, 0.0);
        let (mut rounding, mut magnitude) = (0.0, 0.0);
        let kmax = self.aliases as i64;
        for k in -kmax..=kmax {
            let omega = (theta + TAU * k as f64) / dt;
            let (gk, rel) = g(omega);
            let term = gk * delay(k) / C::new(0.0, omega);
            // |re| + |im| >= |term|: a bound without hypot's cost.
            let size = term.re.abs() + term.im.abs();
            rounding += size * rel;
            magnitude += size;
            sum += term;
        }
        // The recursive sum of n terms is off by at most (n - 1) u sum |term| (to first order).
        rounding += (2 * kmax + 2) as f64 * f64::EPSILON * magnitude;
        let mut bound = self.remainder_tail + rounding;
        // (the product with the hold factor below adds a few ulps of the value)
        let (a_pos, a_neg) = (
            kmax as f64 + 1.0 + theta / TAU,
            kmax as f64 + 1.0 - theta / TAU,
        );
        let scale = dt / TAU;
        for &(beta, c) in &self.series {
            let base = c * scale.powf(beta);
            if f == 0.0 {
                let (zp, ep) = hurwitz_zeta(beta, a_pos).expect("beta > 1, a > 0");
                let (zn, en) = hurwitz_zeta(beta, a_neg).expect("beta > 1, a > 0");
                let turn = FRAC_PI_2 * beta;
                sum += delay(0) * base * (C::from_polar(zp, -turn) + C::from_polar(zn, turn));
                bound += base.abs() * (ep + en);
            } else {
                // sum_(k > K) e^{-j 2 pi k f} (k + theta/2pi)^-beta = z^(K+1) Phi(f, beta, a_pos),
                // and for k < -K the conjugate phase: z^-(K+1) conj Phi(f, beta, a_neg); the
                // delay's theta part as in the direct sum (delay(+-(K+1)) carries both).
                // (0 < f < 1, beta > 1, a > 1/2: always defined; an undefined one would leave
                // the value uncertified, never wrong.)
                let undefined = (C::new(0.0, 0.0), f64::INFINITY);
                let (pp, ep) = lerch_phi(f, beta, a_pos).unwrap_or(undefined);
                let (pn, en) = lerch_phi(f, beta, a_neg).unwrap_or(undefined);
                let turn = C::from_polar(1.0, -FRAC_PI_2 * beta);
                let tail = delay(kmax + 1) * turn * pp + delay(-kmax - 1) * turn.conj() * pn.conj();
                sum += base * tail;
                bound += base.abs() * (ep + en + 16.0 * f64::EPSILON * (pp.norm() + pn.norm()));
            }
        }
        // (1 - e^{-j theta}) / T = 2 j sin(theta/2) e^{-j theta/2} / T.
        let hold = C::from_polar(2.0 * (theta / 2.0).sin() / dt, FRAC_PI_2 - theta / 2.0);
        let value = hold * sum;
        ZohValue {
            value,
            bound: hold.norm() * bound + 4.0 * f64::EPSILON * value.norm(),
            unstable_factor,
        }
    }
}

/// `(whole, fraction)` of a delay in samples, the fraction snapped to 0 within rounding.
fn split_delay(samples: f64) -> (f64, f64) {
    let whole = samples.round();
    if (samples - whole).abs() <= 1e-9 * samples.max(1.0) {
        return (whole, 0.0);
    }
    (samples.floor(), samples - samples.floor())
}

/// The denominator's principal-sheet poles as `e^{pT}`: `(Re p > 0, Re p = 0 to rounding)`.
fn unstable_poles(den: &crate::SparsePoly, q: u32, dt: f64) -> Result<(Vec<C>, Vec<C>)> {
    if den.degree() == 0 {
        return Ok((vec![], vec![]));
    }
    let analysis = stability::analyze_polynomial(den, den.degree(), q, Method::Companion)?;
    let (mut unstable, mut undamped) = (vec![], vec![]);
    for p in &analysis.poles_s {
        let p = C::new(p.re, p.im);
        let rho = (p * dt).exp();
        if p.re.abs() <= 1e-9 * p.norm() {
            undamped.push(rho);
        } else if p.re > 0.0 {
            unstable.push(rho);
        }
    }
    Ok((unstable, undamped))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper(a0: f64) -> Params {
        let mut p = Params::paper();
        p.a0 = a0;
        p
    }

    /// `h_m` from the response by the inverse DFT over `n` points on the circle (aliasing error
    /// `sum_(j >= 1) h_(m + j n)`, small for a decaying kernel).
    fn kernel_from_response(z: &ZohPlant, n: usize, m: usize) -> f64 {
        let mut acc = C::new(0.0, 0.0);
        for i in 0..n {
            let theta = TAU * i as f64 / n as f64;
            let v = if theta <= PI {
                z.response(theta).value
            } else {
                z.response(TAU - theta).value.conj()
            };
            acc += v * C::from_polar(1.0, theta * m as f64);
        }
        acc.re / n as f64
    }

    #[test]
    fn inverse_dft_gives_back_the_mittag_leffler_kernel() {
        // Independent: h_m = b0 [S(mT) - S((m-1)T)] with S(t) = t^mu E_(mu, mu+1)(-a0 t^mu)
        // (Garrappa's Mittag-Leffler), against the aliasing-sum response transformed back.
        use crate::analysis::simulate::plant_step;
        let fs = 8000.0;
        let z = ZohPlant::new(&Plant::paper(), 0.8, &paper(10.0), fs).unwrap();
        assert!(
            z.series_terms() >= 2 && z.aliases() == MIN_ALIASES,
            "{:?}",
            z.series
        );
        let dt = 1.0 / fs;
        let n = 1 << 16;
        let h = |i: usize| {
            plant_step(0.8, 10.0, i as f64 * dt).unwrap()
                - plant_step(0.8, 10.0, (i - 1) as f64 * dt).unwrap()
        };
        for m in [1usize, 2, 5, 40, 300] {
            let exact = h(m);
            // The DFT folds h_(m + n j) onto h_m; those are summed for j <= 200 (the rest,
            // ~ h_n sum_(j > 200) j^-1.8 ~ 1e-11, is below the tolerance).
            let folded: f64 = (1..=200).map(|j| h(m + j * n)).sum();
            let back = kernel_from_response(&z, n, m);
            assert!(
                (back - exact - folded).abs() < 1e-10,
                "m {m}: {back} vs {exact} + {folded}"
            );
        }
    }

    #[test]
    fn a_fractional_delay_shifts_the_mittag_leffler_kernel() {
        // The paper's plant delayed by 2.3 samples: h_m = b0 [S(mT - tau) - S((m-1)T - tau)]
        // (S = 0 before 0), against the response with its Lerch tails transformed back.
        use crate::analysis::simulate::plant_step;
        let fs = 8000.0;
        let dt = 1.0 / fs;
        let tau = 2.3 * dt;
        let plant = Plant::paper().with_delay(tau).unwrap();
        let z = ZohPlant::new(&plant, 0.8, &paper(10.0), fs).unwrap();
        // 2 sin(0.3 pi) = 1.618: K = ceil(80/1.618) = 50 aliases, not 2048.
        assert_eq!(z.aliases(), 50);
        let step = |t: f64| {
            if t <= 0.0 {
                0.0
            } else {
                plant_step(0.8, 10.0, t).unwrap()
            }
        };
        let h = |i: usize| step(i as f64 * dt - tau) - step((i as f64 - 1.0) * dt - tau);
        let n = 1 << 16;
        for m in [1usize, 2, 3, 4, 7, 40, 300] {
            let folded: f64 = (1..=200).map(|j| h(m + j * n)).sum();
            let back = kernel_from_response(&z, n, m);
            assert!(
                (back - h(m) - folded).abs() < 1e-10,
                "m {m}: {back} vs {} + {folded}",
                h(m)
            );
        }
        for theta in [1e-3, 0.5, 3.0] {
            let r = z.response(theta);
            assert!(
                r.bound < 1e-12 * r.value.norm(),
                "theta {theta}: {:e}",
                r.bound
            );
        }
    }

    #[test]
    fn first_order_plant_has_the_textbook_zoh_transfer() {
        // 1/(s + 2) held: (1 - e^{-2T}) / (2 (z - e^{-2T})); mu-free plant, K from the bound.
        let g = Plant::parse("1/(s + 2)").unwrap();
        let fs = 100.0;
        let z = ZohPlant::new(&g, 0.8, &paper(10.0), fs).unwrap();
        // (1 - e) and z - e without cancellation: -expm1(-2T) and (z - 1) + (1 - e).
        let one_minus_e = -(-2.0f64 / fs).exp_m1();
        for theta in [1e-6, 0.01, 0.3, 1.0, 2.0, PI] {
            let r = z.response(theta);
            let z_minus_1 = C::from_polar(2.0 * (theta / 2.0).sin(), PI / 2.0 + theta / 2.0);
            let exact = one_minus_e / 2.0 / (z_minus_1 + one_minus_e);
            assert!(
                (r.value - exact).norm() <= r.bound + 1e-15 * exact.norm(),
                "theta {theta}: {} vs {exact} (bound {:e})",
                r.value,
                r.bound
            );
            assert!(r.bound < 1e-12 * exact.norm(), "bound {:e}", r.bound);
        }
    }

    #[test]
    fn delays_shift_the_kernel() {
        // 1/(s + 2) with a delay of 2, 2.5 and 2.97 samples: y_n = sum h_i u_(n-i) with the
        // modified z-transform; the response must equal the textbook one within its bound, and
        // the bound be tight (the Lerch tails: 1e-12 where the plain Abel bound gave 1e-5).
        let fs = 100.0;
        let dt = 1.0 / fs;
        for (tau, tol) in [(2.0 * dt, 1e-12), (2.5 * dt, 1e-12), (2.97 * dt, 1e-12)] {
            let g = Plant::parse("1/(s + 2)").unwrap().with_delay(tau).unwrap();
            let z = ZohPlant::new(&g, 0.8, &paper(10.0), fs).unwrap();
            let e = (-2.0 * dt).exp();
            let (d, f) = ((tau / dt).floor(), tau / dt - (tau / dt).floor());
            for theta in [0.01, 0.5, 2.0] {
                let zz = C::from_polar(1.0, theta);
                // Held input through e^{-s (d + f) T}/(s + 2): h_i = S(iT - tau) - S((i-1)T - tau).
                // Z = z^-d [ (1 - e^{-2(1-f)T}) z^-1 + (e^{-2(1-f)T} - e^{-2T}) z^-2 ] / (2 (1 - e z^-1)).
                let e1 = (-2.0 * (1.0 - f) * dt).exp();
                let exact =
                    zz.powf(-d) * ((1.0 - e1) / zz + (e1 - e) / (zz * zz)) / (2.0 * (1.0 - e / zz));
                let r = z.response(theta);
                assert!(
                    (r.value - exact).norm() <= r.bound + 1e-14,
                    "tau {tau} theta {theta}: {} vs {exact} (bound {:e})",
                    r.value,
                    r.bound
                );
                assert!(r.bound < tol, "bound {:e}", r.bound);
            }
        }
    }

    #[test]
    fn unstable_plant_has_its_pole_outside() {
        let fs = 8000.0;
        let z = ZohPlant::new(&Plant::paper(), 0.8, &paper(-10.0), fs).unwrap();
        assert_eq!(z.unstable_poles().len(), 1);
        let lambda = 10f64.powf(1.0 / 0.8);
        assert!((z.unstable_poles()[0].re - (lambda / fs).exp()).abs() < 1e-12);
        // The response stays finite on the circle and the factor vanishes nowhere there.
        for theta in [1e-4, 0.1, 1.0, PI] {
            let r = z.response(theta);
            assert!(r.value.norm().is_finite() && r.unstable_factor.norm() > 1e-6);
        }
        let bad = Plant::parse("b0/(s^mu)").unwrap();
        assert!(ZohPlant::new(&bad, 0.8, &paper(10.0), fs)
            .unwrap_err()
            .to_string()
            .contains("s = 0"));
        let biproper = Plant::parse("(s + 1)/(s + 2)").unwrap();
        assert!(ZohPlant::new(&biproper, 0.8, &paper(10.0), fs)
            .unwrap_err()
            .to_string()
            .contains("strictly proper"));
    }
}
