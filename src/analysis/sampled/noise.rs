//! How much white sensor noise reaches the control: the sampled loop's `H2` gain from a noise
//! sample `n_k` added to `y_k` to the applied `u_k`.
//!
//! With the controller `C = M43/M44` (from `y` to `-u`) and the held plant `P`, the noise
//! reaches `u` through `T = -C/(1 + P C) = -M43/(M44 + P M43)`; for white noise of standard
//! deviation `sd` the stationary RMS of `u` is `sd sqrt((1/pi) int_0^pi |T(e^{j theta})|^2 d theta)`
//! (Parseval). The integrand is even and `2 pi`-periodic, so the trapezoidal rule on a uniform
//! grid converges fast; [`NOISE_POINTS`] intervals, doubled until two estimates agree to
//! `1e-6`, leave the quadrature far below the statistics of any run it is compared with.

use super::SampledLoop;
use num_complex::Complex64 as C;
use std::f64::consts::PI;

/// Initial trapezoid intervals on `[0, pi]`.
pub const NOISE_POINTS: usize = 2048;

impl SampledLoop {
    /// The discrete controller `C(e^{j theta}) = M43/M44`, from `y` to `-u` (the controller
    /// as `U/Y = -C`): `|C(e^{j pi})|` is the feedback noise gain at the Nyquist frequency.
    ///
    /// ```
    /// use foadrc::analysis::sampled::{Implementation, SampledLoop};
    /// use foadrc::analysis::simulate::SimConfig;
    /// use foadrc::Controller;
    /// let l = SampledLoop::new(&SimConfig::paper(Controller::Iadrc), Implementation::Simulated).unwrap();
    /// assert!(l.controller_response(std::f64::consts::PI).norm() > 1.0);
    /// ```
    pub fn controller_response(&self, theta: f64) -> C {
        let (m44, m43) = self.controller.minors(theta);
        m43 / m44
    }

    /// `T(e^{j theta})` from a sensor-noise sample to the applied `u` (see the module
    /// documentation).
    pub fn noise_to_control(&self, theta: f64) -> C {
        let p = self.plant.response(theta).value;
        let (m44, m43) = self.controller.minors(theta);
        -m43 / (m44 + p * m43)
    }

    /// The RMS of `u` per unit standard deviation of white sensor noise (the loop must be
    /// stable for the figure to be a stationary RMS).
    ///
    /// ```
    /// use foadrc::analysis::sampled::{Implementation, SampledLoop};
    /// use foadrc::analysis::simulate::SimConfig;
    /// use foadrc::Controller;
    /// let l = SampledLoop::new(&SimConfig::paper(Controller::Ifadrc), Implementation::Simulated).unwrap();
    /// let g = l.noise_rms_gain();
    /// assert!(g > 100.0 && g < 2000.0, "{g}");
    /// ```
    pub fn noise_rms_gain(&self) -> f64 {
        let power = |intervals: usize| {
            let h = PI / intervals as f64;
            let f = |i: usize| self.noise_to_control(i as f64 * h).norm_sqr();
            let inner: f64 = (1..intervals).map(f).sum();
            (inner + 0.5 * (f(0) + f(intervals))) * h / PI
        };
        let mut intervals = NOISE_POINTS;
        let mut previous = power(intervals);
        while intervals < 1 << 18 {
            intervals *= 2;
            let next = power(intervals);
            if (next - previous).abs() <= 1e-6 * next {
                return next.sqrt();
            }
            previous = next;
        }
        previous.sqrt()
    }
}
