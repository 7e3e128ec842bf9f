//! The plant under a zero-order hold, exactly: the increments of its step response as a
//! convolution kernel, and an unstable plant's growing mode as an exact recursion.

use crate::error::{Error, Result};
use crate::math::branch::principal_pow;
use crate::math::laplace::{invert_smooth, invert_smooth_scaled, Contour, NODES};
use mittagleffler::MittagLeffler;
use num_complex::Complex64 as C;

/// The plant's unit-gain step response `S(t) = t^mu E_{mu,mu+1}(-a0 t^mu)` (`S(0) = 0`).
pub fn plant_step(mu: f64, a0: f64, t: f64) -> Result<f64> {
    if t <= 0.0 {
        return Ok(0.0);
    }
    let tm = t.powf(mu);
    let e = (-a0 * tm).mittag_leffler(mu, mu + 1.0).ok_or_else(|| {
        Error::Numerical(format!(
            "Mittag-Leffler E_(mu, mu+1) failed at z = {}",
            -a0 * tm
        ))
    })?;
    Ok(tm * e.re)
}

/// The sampled plant `1/(s^mu + a0)` at step `dt` over `n` samples.
///
/// A stable plant: `h_m = S(m dt) - S((m-1) dt)` from the Mittag-Leffler function. An unstable
/// one (`a0 < 0`) has the real pole `lambda = |a0|^(1/mu)` on the principal sheet with residue
/// `R = 1/(mu |a0|)` in `S(s) = 1/(s (s^mu + a0))`: its mode `R e^{lambda t}` is run as the exact
/// recursion [`PlantKernel::advance_mode`] and only the bounded rest `S - R e^{lambda t}`
/// (inverted from the pole-free transform) goes through the convolution, so no digits are lost
/// to a growing kernel.
#[derive(Clone)]
pub(super) struct PlantKernel {
    /// Convolution kernel (increments of the bounded part of the step response), `h[0] = 0`.
    pub h: Vec<f64>,
    /// `(e^{lambda dt}, R (e^{lambda dt} - 1))` of the unstable mode, if any.
    mode: Option<(f64, f64)>,
    /// `(lambda, R)` of the unstable mode, if any.
    pub unstable: Option<(f64, f64)>,
}

impl PlantKernel {
    pub(super) fn new(mu: f64, a0: f64, dt: f64, n: usize, t_end: f64) -> Result<PlantKernel> {
        let unstable = (a0 < 0.0).then(|| ((-a0).powf(1.0 / mu), 1.0 / (mu * -a0)));
        let mut h = vec![0.0; n];
        match unstable {
            None => {
                let mut s_prev = 0.0;
                for (m, hm) in h.iter_mut().enumerate().skip(1) {
                    let s = plant_step(mu, a0, m as f64 * dt)?;
                    *hm = s - s_prev;
                    s_prev = s;
                }
            }
            Some((lambda, residue)) => {
                let times: Vec<f64> = (1..n).map(|m| m as f64 * dt).collect();
                let plant = |s: C| (s * (principal_pow(s, mu) + a0)).inv();
                let (_, rest) = invert_smooth(plant, &[C::new(lambda, 0.0)], &times)?;
                let mut prev = -residue; // S_rest(0) = S(0) - R = -R
                for (m, hm) in h.iter_mut().enumerate().skip(1) {
                    *hm = rest[m - 1] - prev;
                    prev = rest[m - 1];
                }
                if !(lambda * t_end).is_finite() || lambda * t_end > 700.0 {
                    return Err(Error::invalid("t_end", t_end, "a horizon with |a0|^(1/mu) t_end <= 700 for an unstable plant (e^(lambda t) must stay finite)"));
                }
            }
        }
        // Exact recursion of the unstable mode: E_(n+1) = e^{lambda T} E_n + R (e^{lambda T} - 1) x_n.
        let mode = unstable.map(|(l, r)| ((l * dt).exp(), r * ((l * dt).exp() - 1.0)));
        Ok(PlantKernel { h, mode, unstable })
    }

    /// The unstable mode's next value after the held input `x` (0 for a stable plant).
    pub(super) fn advance_mode(&self, mode: f64, x: f64) -> f64 {
        let (grow, gain) = self.mode.unwrap_or((0.0, 0.0));
        grow * mode + gain * x
    }
}

/// A growing (or undamped) mode `R e^{p t}` of a general plant's step response, run as an exact
/// recursion on the delayed held input (see [`GeneralKernel`]).
#[derive(Debug, Clone, Copy)]
struct Mode {
    residue: C,
    /// `e^{p T}`.
    rho: C,
    /// `e^{p theta}`, `theta = lag T - tau` in `(0, T]`.
    entry: C,
}

/// Any commensurate plant `N(s) e^{-s tau} / D(s)` under a zero-order hold, exactly at the
/// samples: `y_n = sum_j x_j [S(nT - jT - tau) - S(nT - (j+1)T - tau)]` with `S` the step
/// response of `N/D` (`S = 0` for `t <= 0`).
///
/// `S` comes from the Laplace inversion of `N(s)/(s D(s))` ([`crate::math::laplace`]) with the
/// principal-sheet poles of `D` (roots of `D(w)`, `w = s^(1/q)`, `|arg w| < pi/q`) removed and
/// added back as exact modes `R e^{p t}`: decaying ones inside the kernel, growing or undamped ones
/// (`Re p >= 0`) as recursions `A_n = e^{pT} A_{n-1} + e^{p theta} x_{n-lag}`, output
/// `R (A_n - A_{n-1})`, so no digits are lost to a growing kernel. The delay
/// `tau = (lag - 1) T + (T - theta)` is a shift of `lag` samples and a fractional remainder,
/// both exact: the kernel samples `S` at `mT - tau`.
#[derive(Clone)]
pub(super) struct GeneralKernel {
    /// Convolution kernel (increments of the bounded part), `h[0] = 0`.
    pub h: Vec<f64>,
    modes: Vec<Mode>,
    /// `floor(tau / T) + 1`.
    lag: usize,
    /// Mode states `A_{n-1}`.
    state: Vec<C>,
    /// Held inputs so far (for the delayed mode input).
    inputs: Vec<f64>,
}

/// Poles closer than this (relative) to the negative real axis are left inside the contour.
const CUT_TOLERANCE: f64 = 1e-9;

/// A transform `N(s)/D(s)` with `N`, `D` sums of terms `c s^beta` ([`Plant::power_terms`]):
/// evaluated anywhere on the principal branch, or at every node of the inversion contour of
/// one time with one real power per term ([`invert_smooth_scaled`]).
///
/// [`Plant::power_terms`]: crate::model::Plant::power_terms
#[derive(Debug, Clone)]
pub(super) struct PowerRatio {
    num: Vec<(f64, f64)>,
    den: Vec<(f64, f64)>,
}

impl PowerRatio {
    /// `[N, D]` as `(c, beta)` terms.
    pub(super) fn new([num, den]: [Vec<(f64, f64)>; 2]) -> PowerRatio {
        PowerRatio { num, den }
    }

    fn side(terms: &[(f64, f64)], s: C) -> C {
        terms
            .iter()
            .map(|&(c, beta)| {
                if beta == 0.0 {
                    C::new(c, 0.0)
                } else {
                    c * principal_pow(s, beta)
                }
            })
            .sum()
    }

    /// `N(s)/D(s)`.
    pub(super) fn eval(&self, s: C) -> C {
        Self::side(&self.num, s) / Self::side(&self.den, s)
    }

    /// `sigma_k^beta` for every term and node, numerator terms first.
    fn node_powers(&self, nodes: &[C]) -> Vec<Vec<C>> {
        self.num
            .iter()
            .chain(&self.den)
            .map(|&(_, beta)| {
                nodes
                    .iter()
                    .map(|&z| {
                        if beta == 0.0 {
                            C::new(1.0, 0.0)
                        } else {
                            principal_pow(z, beta)
                        }
                    })
                    .collect()
            })
            .collect()
    }
}

impl GeneralKernel {
    /// The kernel of `transfer` with denominator poles `poles` on the principal sheet, delay
    /// `tau`.
    pub(super) fn new(
        transfer: &PowerRatio,
        poles: &[C],
        tau: f64,
        dt: f64,
        n: usize,
    ) -> Result<GeneralKernel> {
        let lag = (tau / dt).floor() as usize + 1;
        let theta = lag as f64 * dt - tau;
        // Remove every pole but those on (or rounding-close to) the negative real axis and 0.
        let removed: Vec<C> = poles
            .iter()
            .copied()
            .filter(|p| p.norm() > 0.0 && !(p.re < 0.0 && p.im.abs() <= CUT_TOLERANCE * p.norm()))
            .collect();
        let step = |s: C| transfer.eval(s) / s;
        // On the contour of each time: s^beta = scale^beta sigma_k^beta (scale > 0).
        let nodes = Contour::new(NODES).nodes().to_vec();
        let powers = transfer.node_powers(&nodes);
        let split = transfer.num.len();
        let mut scaled = vec![C::new(0.0, 0.0); powers.len()];
        let at_nodes = |scale: f64, out: &mut [C]| {
            let terms = transfer.num.iter().chain(&transfer.den);
            for (factor, &(c, beta)) in scaled.iter_mut().zip(terms) {
                *factor = C::new(if beta == 0.0 { c } else { c * scale.powf(beta) }, 0.0);
            }
            for (k, v) in out.iter_mut().enumerate() {
                let side = |range: std::ops::Range<usize>| -> C {
                    range.map(|i| scaled[i] * powers[i][k]).sum()
                };
                let (num, den) = (side(0..split), side(split..powers.len()));
                *v = num / den / (nodes[k] * scale);
            }
        };
        // Sample times t_m = m T - tau > 0 for m >= lag: theta + (m - lag) T.
        let times: Vec<f64> = (lag..n).map(|m| theta + (m - lag) as f64 * dt).collect();
        let (residues, rest) = if times.is_empty() {
            (vec![C::new(0.0, 0.0); removed.len()], vec![])
        } else {
            invert_smooth_scaled(step, at_nodes, &removed, &times)?
        };
        let mut modes = Vec::new();
        let mut value = vec![0.0; n]; // S(m T - tau) without the growing modes
        for (i, &t) in times.iter().enumerate() {
            let mut v = rest[i];
            for (&p, &r) in removed.iter().zip(&residues) {
                if p.re < 0.0 {
                    v += (r * (p * t).exp()).re;
                }
            }
            value[lag + i] = v;
        }
        for (&p, &r) in removed.iter().zip(&residues) {
            if p.re >= 0.0 {
                modes.push(Mode {
                    residue: r,
                    rho: (p * dt).exp(),
                    entry: (p * theta).exp(),
                });
            }
        }
        let mut h = vec![0.0; n];
        for m in 1..n {
            h[m] = value[m] - value[m - 1];
        }
        if h.iter().any(|v| !v.is_finite()) {
            return Err(Error::Numerical(
                "the plant's step response is not finite at the samples".into(),
            ));
        }
        Ok(GeneralKernel {
            h,
            state: vec![C::new(0.0, 0.0); modes.len()],
            modes,
            lag,
            inputs: Vec::with_capacity(n),
        })
    }

    /// Does the plant have growing or undamped modes?
    pub(super) fn growing_modes(&self) -> Vec<C> {
        self.modes.iter().map(|m| m.rho.ln()).collect()
    }

    /// The modes' part of `y_n` (call once per step, before [`Self::push`] of `x_n`).
    pub(super) fn mode_output(&mut self, n: usize) -> f64 {
        let x = n
            .checked_sub(self.lag)
            .and_then(|j| self.inputs.get(j))
            .copied()
            .unwrap_or(0.0);
        let mut y = 0.0;
        for (m, a) in self.modes.iter().zip(self.state.iter_mut()) {
            let next = m.rho * *a + m.entry * x;
            y += (m.residue * (next - *a)).re;
            *a = next;
        }
        y
    }

    /// Record the held input `x_n`.
    pub(super) fn push(&mut self, x: f64) {
        self.inputs.push(x);
    }
}
