//! Discrete approximations of the fractional operator `s^alpha` for sampled controllers.
//!
//! - Grünwald–Letnikov with full memory: the weights [`gl_weights`] (used through
//!   [`crate::math::convolution`], so long horizons cost `O(N log^2 N)`).
//! - Oustaloup of order `N` on a band: `2N + 1` zero/pole pairs, each first-order section
//!   discretised by Tustin and run as a cascade (never expanded into one polynomial).
//! - CFE of the Tustin operator: the `[n/n]` Padé approximant (the continued-fraction convergent)
//!   of `((1 - z^-1)/(1 + z^-1))^alpha`, factored into first-order sections.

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

/// A first-order section `y_n = b0 u_n + b1 u_(n-1) - a1 y_(n-1)` (complex coefficients allowed).
#[derive(Debug, Clone, Copy)]
struct Section {
    b0: C,
    b1: C,
    a1: C,
    u1: C,
    y1: C,
}

/// A cascade of first-order sections with a gain: an IIR approximation of `s^alpha`.
#[derive(Debug, Clone)]
pub struct FracFilter {
    gain: f64,
    sections: Vec<Section>,
}

impl FracFilter {
    /// Oustaloup's approximation of `s^alpha` on `[lo, hi]`, Tustin-discretised with step `dt`.
    pub fn oustaloup(alpha: f64, order: usize, lo: f64, hi: f64, dt: f64) -> FracFilter {
        let n = order as i64;
        let m = (2 * order + 1) as f64;
        let ratio = hi / lo;
        let c = 2.0 / dt;
        let mut sections = Vec::new();
        for k in -n..=n {
            let zero = lo * ratio.powf((k as f64 + n as f64 + 0.5 * (1.0 - alpha)) / m);
            let pole = lo * ratio.powf((k as f64 + n as f64 + 0.5 * (1.0 + alpha)) / m);
            // (s + zero)/(s + pole) with s = c (1 - x)/(1 + x), x = z^-1.
            let den = c + pole;
            sections.push(Section {
                b0: C::new((c + zero) / den, 0.0),
                b1: C::new((zero - c) / den, 0.0),
                a1: C::new((pole - c) / den, 0.0),
                u1: C::new(0.0, 0.0),
                y1: C::new(0.0, 0.0),
            });
        }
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
        let sections = zeros
            .iter()
            .zip(&poles)
            .map(|(rho, sigma)| Section {
                b0: C::new(1.0, 0.0),
                b1: -rho.inv(),
                a1: -sigma.inv(),
                u1: C::new(0.0, 0.0),
                y1: C::new(0.0, 0.0),
            })
            .collect();
        Ok(FracFilter {
            gain: (2.0 / dt).powf(alpha) * p[0] / q[0],
            sections,
        })
    }

    /// Build the filter for `method` (not for GL, which is a convolution).
    pub fn for_method(method: FracMethod, alpha: f64, dt: f64) -> Result<Option<FracFilter>> {
        method.validate()?;
        Ok(match method {
            FracMethod::Gl => None,
            FracMethod::Oustaloup { order, lo, hi } => {
                Some(FracFilter::oustaloup(alpha, order, lo, hi, dt))
            }
            FracMethod::Cfe { order } => Some(FracFilter::cfe_tustin(alpha, order, dt)?),
        })
    }

    /// One sample in, one sample out.
    pub fn step(&mut self, x: f64) -> f64 {
        let mut v = C::new(x * self.gain, 0.0);
        for s in self.sections.iter_mut() {
            let y = s.b0 * v + s.b1 * s.u1 - s.a1 * s.y1;
            s.u1 = v;
            s.y1 = y;
            v = y;
        }
        v.re
    }

    /// The frequency response at `z = e^{j omega dt}`.
    pub fn response(&self, omega: f64, dt: f64) -> C {
        let x = C::from_polar(1.0, -omega * dt); // z^-1
        self.sections.iter().fold(C::new(self.gain, 0.0), |acc, s| {
            acc * (s.b0 + s.b1 * x) / (C::new(1.0, 0.0) + s.a1 * x)
        })
    }

    /// Number of first-order sections.
    pub fn sections(&self) -> usize {
        self.sections.len()
    }

    /// The input gain and each section's `(b0, b1, a1)`, as [`Self::step`] applies them
    /// (for exported code).
    pub fn coefficients(&self) -> (f64, Vec<[C; 3]>) {
        let sections = self.sections.iter().map(|s| [s.b0, s.b1, s.a1]).collect();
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
