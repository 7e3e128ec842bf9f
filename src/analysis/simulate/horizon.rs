//! A simulation horizon from the loop, not from the paper: the paper's `0.1 s` is three samples of
//! a thermal process sampled at 20 Hz.
//!
//! **Start.** Ten time constants `1/sigma` of the closed loop's slowest pole on the principal
//! sheet (`s = w^q`, the rightmost root of the characteristic polynomial without the delay,
//! `sigma = -Re s`), plus the plant's delay. A fractional loop also decays along its branch cut,
//! without a pole; with no stable pole the start is ten times the plant's own time scale
//! ([`plant_time_scale`]).
//!
//! **Check.** The step is then simulated and the horizon doubled (at most [`MAX_DOUBLINGS`]
//! times, and never past [`MAX_DEFAULT_SAMPLES`]) until the 2 % settling time is at most half
//! of it, so the response is seen settled and staying there.

use super::{simulate, SimConfig};
use crate::analysis::stability::{self, Verdict};
use crate::error::Result;
use crate::math::order::{Order, DEFAULT_Q_MAX};
use crate::model::{CharPoly, Plant};

/// Most doublings of the starting horizon.
pub const MAX_DOUBLINGS: u32 = 6;
/// Most samples of a derived horizon.
pub const MAX_DEFAULT_SAMPLES: f64 = 2e6;

/// A derived horizon and how it was derived.
#[derive(Debug, Clone, PartialEq)]
pub struct Horizon {
    /// The horizon (s).
    pub t_end: f64,
    /// How it was derived, for the output's notes.
    pub reason: String,
}

/// The plant's time scale `(|c_hi| / |c_lo|)^(1 / (e_hi - e_lo))` (s) from the highest- and
/// lowest-order terms `c s^e` of its denominator: the inverse of the frequency where the two
/// are equal in magnitude (`1/a0^(1/mu)` for `1/(s^mu + a0)`). `None` for a one-term
/// denominator.
pub fn plant_time_scale(plant: &Plant, mu: f64, a0: f64, b0: f64) -> Option<f64> {
    let order = Order::from_f64(mu, DEFAULT_Q_MAX).ok()?;
    let (q, den) = plant.denominator_in_w(order.p, order.q, a0, b0);
    let terms: Vec<(u32, f64)> = den.terms().filter(|(_, c)| *c != 0.0).collect();
    let (lo, hi) = (
        terms.iter().min_by_key(|t| t.0)?,
        terms.iter().max_by_key(|t| t.0)?,
    );
    if hi.0 == lo.0 {
        return None;
    }
    let tau = (hi.1.abs() / lo.1.abs()).powf(q as f64 / (hi.0 - lo.0) as f64);
    tau.is_finite().then_some(tau)
}

/// The horizon's start for the step of `cfg` (its `t_end` ignored) and how it was derived,
/// before any simulation: ten time constants of the slowest closed-loop pole (the verdict's
/// dominant pole, by the route in `s` when `q` is large), else of the plant, plus the delay
/// (the module documentation). [`default_horizon`] then checks it by simulating.
pub fn horizon_start(cfg: &SimConfig) -> Horizon {
    let delay = cfg.plant.delay;
    let (t_end, mut reason) = match slowest_pole_decay(cfg) {
        Some(sigma) => (
            10.0 / sigma + delay,
            format!(
                "10 time constants of the closed loop's slowest pole (Re s = {})",
                crate::format::significant(-sigma, 4)
            ),
        ),
        None => match plant_time_scale(&cfg.plant, cfg.mu, cfg.params.a0, cfg.params.b0) {
            Some(tau) => (
                10.0 * tau + delay,
                format!(
                    "10 times the plant's time scale {} (no stable closed-loop pole on the principal sheet)",
                    crate::format::duration(tau)
                ),
            ),
            None => (0.1 + delay, "the paper's 0.1 s (no time scale found)".to_string()),
        },
    };
    if delay > 0.0 {
        reason.push_str(", plus the delay");
    }
    Horizon { t_end, reason }
}

/// The horizon for the step of `cfg` (its `t_end` ignored), see the module documentation.
pub fn default_horizon(cfg: &SimConfig) -> Result<Horizon> {
    let Horizon {
        mut t_end,
        mut reason,
    } = horizon_start(cfg);
    let cap = MAX_DEFAULT_SAMPLES / cfg.fs;
    let derived = round_up(t_end);
    t_end = derived.min(cap).max(2.0 / cfg.fs);
    if t_end > derived {
        reason = format!(
            "two sampling periods at fs = {} Hz (longer than the {} of {reason})",
            crate::format::rate(cfg.fs),
            crate::format::duration(derived)
        );
    } else if t_end < derived {
        reason = format!(
            "{} samples at most (shorter than the {} of {reason})",
            crate::format::number(MAX_DEFAULT_SAMPLES),
            crate::format::duration(derived)
        );
    }
    for doubling in 0..=MAX_DOUBLINGS {
        let run = simulate(&SimConfig {
            t_end,
            ..cfg.clone()
        })?;
        match run.metrics.settling_time {
            Some(ts) if ts <= 0.5 * t_end => {
                if doubling > 0 {
                    reason.push_str(&format!(
                        ", doubled {doubling} time(s) to see the step settle (2 % at {})",
                        crate::format::duration(ts)
                    ));
                }
                return Ok(Horizon { t_end, reason });
            }
            _ if run.diverged_at.is_some() => {
                reason.push_str("; the step diverges (a longer horizon would not settle it)");
                return Ok(Horizon { t_end, reason });
            }
            _ if doubling == MAX_DOUBLINGS || 2.0 * t_end > cap => {
                reason.push_str(&format!(
                    "; the step has not settled within {} (2 % band)",
                    crate::format::duration(t_end)
                ));
                return Ok(Horizon { t_end, reason });
            }
            _ => t_end = round_up(2.0 * t_end),
        }
    }
    unreachable!("the loop returns at its last doubling")
}

/// `t` rounded up to two significant digits (a horizon that reads well: 349.7 s -> 350 s).
fn round_up(t: f64) -> f64 {
    if !(t.is_finite() && t > 0.0) {
        return t;
    }
    // Divide by an exact power of ten (not multiply by an inexact one): 3.4, not 3.4000000000000004.
    let digits = 1 - t.log10().floor() as i32;
    if digits > 0 {
        let scale = 10f64.powi(digits);
        (t * scale).ceil() / scale
    } else {
        let unit = 10f64.powi(-digits);
        (t / unit).ceil() * unit
    }
}

/// `-Re s` of the closed loop's rightmost principal-sheet pole (without the delay), if stable.
fn slowest_pole_decay(cfg: &SimConfig) -> Option<f64> {
    let order = Order::from_f64(cfg.mu, DEFAULT_Q_MAX).ok()?;
    let free = cfg.plant.clone().with_delay(0.0).ok()?;
    let cp = CharPoly::with_plant(cfg.controller, order, &free, DEFAULT_Q_MAX).ok()?;
    let v = stability::VerdictSolver::with_method(cp, crate::math::roots::Method::Sparse)
        .verdict(&cfg.params)
        .ok()?;
    let pole = v.dominant_pole?;
    (v.verdict == Verdict::Stable && pole.re < 0.0).then_some(-pole.re)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn horizons_are_rounded_up_to_two_digits() {
        assert_eq!(round_up(349.69), 350.0);
        assert_eq!(round_up(0.1), 0.1);
        assert_eq!(round_up(0.01234), 0.013);
        assert_eq!(round_up(3.328).to_string(), "3.4");
        assert_eq!(round_up(0.208).to_string(), "0.21");
    }

    #[test]
    fn the_plant_time_scale_of_the_paper_plant_is_one_over_a0_to_the_one_over_mu() {
        let tau = plant_time_scale(&Plant::paper(), 0.8, 10.0, 1.0).unwrap();
        assert!((tau - 10f64.powf(-1.0 / 0.8)).abs() < 1e-14, "{tau}");
    }
}
