//! The actuator between the controller and the plant: magnitude limits `u_min <= u <= u_max` and
//! a slew-rate limit `|du/dt| <= rate_max`, and which `u` the observer is fed.
//!
//! Per sample, with `u_c` the computed control and `u_(k-1)` the previously applied one (0 before
//! the first sample), the applied control is
//!
//! ```text
//! u_r = min(max(u_c, u_(k-1) - rate_max T), u_(k-1) + rate_max T)     (slew)
//! u_k = min(max(u_r, u_min), u_max)                                   (magnitude)
//! ```
//!
//! written as comparisons (`if u > hi { hi } else if u < lo { lo } else { u }`), so a NaN stays NaN
//! (a diverging run is still seen) and the exported code clamps with the same operations.
//!
//! **Anti-windup.** ADRC's own: the observer is fed the *applied* `u_k`, so its total-disturbance
//! estimate `z2` sees what the plant received and does not integrate the part of `u_c` the
//! actuator cut off. In the observers' equations (eq. 5, 8, 10) `b u` is `b u_k`; for IFADRC,
//! `z1' = z2 + b u_k + q_hat + beta1 (y - z1)` with `q_hat` as the sample computed it, which is the
//! unlimited `z1' = u0 + beta1 (y - z1)` plus `b (u_k - u_c)`, its `-D^mu z1` taken implicitly in
//! the current sample while limited ([`crate::math::fractional::limited_step`]: stable at any
//! rate, also for `mu > 1`). [`ObserverInput::Computed`] feeds
//! the computed `u_c` instead (a controller without anti-windup, for comparison).

use crate::error::{Error, Result};
use serde::Serialize;

/// Limits of the actuator (infinite: none).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Actuator {
    /// Smallest applied control.
    pub u_min: f64,
    /// Largest applied control.
    pub u_max: f64,
    /// Largest slew rate `|du/dt|` (per second).
    pub rate_max: f64,
}

/// Which control the observer is fed (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ObserverInput {
    /// The applied, limited `u` (ADRC's anti-windup).
    #[default]
    Applied,
    /// The computed `u` (no anti-windup: the observer winds up while a limit is active).
    Computed,
}

impl ObserverInput {
    /// Whether this is the default (for serde's `skip_serializing_if`).
    pub fn is_applied(&self) -> bool {
        *self == ObserverInput::Applied
    }
}

impl Default for Actuator {
    fn default() -> Self {
        Actuator::NONE
    }
}

impl Actuator {
    /// No limit.
    pub const NONE: Actuator = Actuator {
        u_min: f64::NEG_INFINITY,
        u_max: f64::INFINITY,
        rate_max: f64::INFINITY,
    };

    /// Limits from the command-line flags: `u_min` defaults to `-u_max` (symmetric); without
    /// `u_max`, `u_max` is `+inf` (a one-sided limit `u >= u_min`); `rate_max` defaults to none.
    ///
    /// ```
    /// use foadrc::model::Actuator;
    /// let a = Actuator::new(Some(10.0), None, None).unwrap();
    /// assert_eq!((a.u_min, a.u_max), (-10.0, 10.0));
    /// assert!(Actuator::new(Some(1.0), Some(2.0), None).is_err());
    /// ```
    pub fn new(u_max: Option<f64>, u_min: Option<f64>, rate_max: Option<f64>) -> Result<Actuator> {
        let u_max_value = u_max.unwrap_or(f64::INFINITY);
        let u_min_value = match (u_min, u_max) {
            (Some(lo), _) => lo,
            (None, Some(hi)) => -hi,
            (None, None) => f64::NEG_INFINITY,
        };
        let a = Actuator {
            u_min: u_min_value,
            u_max: u_max_value,
            rate_max: rate_max.unwrap_or(f64::INFINITY),
        };
        a.validate()?;
        Ok(a)
    }

    /// Check the limits: `u_min < u_max` (not NaN), `rate_max > 0`.
    pub fn validate(&self) -> Result<()> {
        if self.u_max.is_nan() || self.u_max == f64::NEG_INFINITY {
            return Err(Error::invalid("u_max", self.u_max, "a number (or +inf)"));
        }
        if self.u_min.is_nan() || self.u_min == f64::INFINITY {
            return Err(Error::invalid("u_min", self.u_min, "a number (or -inf)"));
        }
        if self.u_min >= self.u_max {
            return Err(Error::invalid(
                "u_min",
                format!("{} with u_max = {}", self.u_min, self.u_max),
                "u_min < u_max (u_min defaults to -u_max)",
            ));
        }
        if self.rate_max.is_nan() || self.rate_max <= 0.0 {
            return Err(Error::invalid(
                "rate_max",
                self.rate_max,
                "a slew rate > 0 (per second)",
            ));
        }
        Ok(())
    }

    /// No limit at all.
    pub fn is_none(&self) -> bool {
        *self == Actuator::NONE
    }

    /// The largest change per sample `rate_max T` at step `dt`.
    pub fn rate_step(&self, dt: f64) -> f64 {
        self.rate_max * dt
    }

    /// The applied control after `previous` for the computed `u` (see the module
    /// documentation); `rate_step` is [`Self::rate_step`].
    pub fn apply(&self, u: f64, previous: f64, rate_step: f64) -> f64 {
        let mut a = u;
        if self.rate_max.is_finite() {
            a = clamp(a, previous - rate_step, previous + rate_step);
        }
        clamp(a, self.u_min, self.u_max)
    }
}

/// `x` clamped to `[lo, hi]` by comparisons (NaN stays NaN).
pub fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    if x > hi {
        hi
    } else if x < lo {
        lo
    } else {
        x
    }
}

/// Where the actuator limited a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LimitActivity {
    /// First time (s) the applied control differed from the computed one (`None`: never).
    pub first_time: Option<f64>,
    /// Fraction of samples where it did.
    pub fraction: f64,
    /// Fraction of samples at the magnitude limits `u_min` or `u_max`.
    pub magnitude_fraction: f64,
    /// Fraction of samples where the slew limit cut the step.
    pub rate_fraction: f64,
}

impl LimitActivity {
    /// From the computed and applied controls of a run at step `dt`.
    pub fn of(actuator: &Actuator, computed: &[f64], applied: &[f64], dt: f64) -> LimitActivity {
        let n = computed.len().max(1) as f64;
        let limited: Vec<bool> = computed
            .iter()
            .zip(applied)
            .map(|(c, a)| c.to_bits() != a.to_bits() && c.is_finite())
            .collect();
        let at_magnitude = applied
            .iter()
            .zip(&limited)
            .filter(|(a, l)| **l && (**a == actuator.u_min || **a == actuator.u_max))
            .count();
        let count = limited.iter().filter(|l| **l).count();
        LimitActivity {
            first_time: limited.iter().position(|l| *l).map(|k| k as f64 * dt),
            fraction: count as f64 / n,
            magnitude_fraction: at_magnitude as f64 / n,
            rate_fraction: (count - at_magnitude) as f64 / n,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slew_then_magnitude_and_nan_passes() {
        let a = Actuator::new(Some(1.0), Some(-0.5), Some(100.0)).unwrap();
        let step = a.rate_step(1e-3); // 0.1 per sample
        assert_eq!(a.apply(0.05, 0.0, step), 0.05);
        assert_eq!(a.apply(5.0, 0.0, step), 0.1);
        assert_eq!(a.apply(5.0, 0.95, step), 1.0);
        assert_eq!(a.apply(-5.0, -0.45, step), -0.5);
        assert!(a.apply(f64::NAN, 0.0, step).is_nan());
        assert_eq!(Actuator::NONE.apply(1e300, 0.0, 0.0), 1e300);
    }

    #[test]
    fn bad_limits_name_the_parameter() {
        for (args, name) in [
            ((Some(1.0), Some(1.0), None), "u_min"),
            ((Some(f64::NAN), None, None), "u_max"),
            ((None, None, Some(0.0)), "rate_max"),
            ((None, None, Some(-1.0)), "rate_max"),
        ] {
            let e = Actuator::new(args.0, args.1, args.2)
                .unwrap_err()
                .to_string();
            assert!(e.contains(name), "{e}");
        }
        let one_sided = Actuator::new(None, Some(0.0), None).unwrap();
        assert_eq!((one_sided.u_min, one_sided.u_max), (0.0, f64::INFINITY));
    }

    #[test]
    fn activity_counts_magnitude_and_slew() {
        let a = Actuator::new(Some(1.0), None, Some(1.0)).unwrap();
        let computed = [0.5, 2.0, 0.2, 0.3];
        let applied = [0.5, 1.0, 0.2, 0.25];
        let act = LimitActivity::of(&a, &computed, &applied, 0.5);
        assert_eq!(act.first_time, Some(0.5));
        assert_eq!(act.fraction, 0.5);
        assert_eq!(act.magnitude_fraction, 0.25);
        assert_eq!(act.rate_fraction, 0.25);
    }
}
