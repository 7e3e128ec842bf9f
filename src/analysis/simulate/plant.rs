//! The plant under a zero-order hold, exactly: the increments of its step response as a
//! convolution kernel, and an unstable plant's growing mode as an exact recursion.

use crate::error::{Error, Result};
use crate::math::branch::principal_pow;
use crate::math::laplace::invert_smooth;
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
