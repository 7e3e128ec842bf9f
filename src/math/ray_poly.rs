//! A polynomial in `w` on the ray `w = t e^{j pi/(2q)}` (the image of `s = j omega`,
//! `t = omega^(1/q)`, on the principal sheet): the coefficients rotated once, so every evaluation
//! is a real-argument sum with incremental powers, and its rounding bounded.
//!
//! For a real polynomial the lower ray `w = t e^{-j pi/(2q)}` (`s = -j omega`) gives the
//! conjugate value.

use super::branch::quarter_turn_polar;
use super::wpoly::SparsePoly;
use num_complex::Complex64;

type C = Complex64;

/// `P(t e^{j pi/(2q)}) = sum (c_k e^{j k pi/(2q)}) t^k` ready for real `t`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RayPoly {
    exps: Vec<u32>,
    rotated: Vec<C>,
    abs: Vec<f64>,
    rounding: f64,
}

impl RayPoly {
    /// `p` on the upper ray of `w = s^(1/q)`.
    ///
    /// ```
    /// use foadrc::math::ray_poly::RayPoly;
    /// use foadrc::SparsePoly;
    /// // 1 + w^5 at q = 5: 1 + j omega.
    /// let p = RayPoly::new(&SparsePoly::new([(0, 1.0), (5, 1.0)]), 5);
    /// let (v, abs) = p.value_abs(2f64.powf(0.2));
    /// assert!((v.re - 1.0).abs() < 1e-15 && (v.im - 2.0).abs() < 1e-15 && (abs - 3.0).abs() < 1e-15);
    /// ```
    pub fn new(p: &SparsePoly, q: u32) -> RayPoly {
        let exps = p.exponents().to_vec();
        let rotated = p
            .terms()
            .map(|(e, a)| quarter_turn_polar(e as i64, q) * a)
            .collect();
        let abs = p.coefficients().iter().map(|a| a.abs()).collect();
        let mut last = 0;
        let mut chain = 0.0;
        for &e in &exps {
            chain += 2.0 * f64::from(e - last + 1).log2().ceil() + 1.0;
            last = e;
        }
        RayPoly {
            rounding: (chain + 2.0 * exps.len() as f64) * f64::EPSILON,
            exps,
            rotated,
            abs,
        }
    }

    /// A bound on the relative rounding of [`Self::value_abs`] in units of the absolute sum:
    /// the powers are formed incrementally, `t^(k_i) = t^(k_(i-1)) t^(k_i - k_(i-1))`, each `powi`
    /// of a gap `g` costing at most `2 ceil(log2 (g + 1))` roundings and the errors adding along
    /// the chain; one rounding per product with a rotated coefficient and per addition. The
    /// rotated coefficients themselves carry a few ulps ([`quarter_turn_polar`]) on top.
    pub fn rounding(&self) -> f64 {
        self.rounding
    }

    /// Exponents, ascending.
    pub fn exponents(&self) -> &[u32] {
        &self.exps
    }

    /// `c_k e^{j k pi/(2q)}`, by exponent.
    pub fn rotated(&self) -> &[C] {
        &self.rotated
    }

    /// `|c_k|`, by exponent.
    pub fn magnitudes(&self) -> &[f64] {
        &self.abs
    }

    /// `t^k` for every exponent, ascending (incremental, see [`Self::rounding`]), each passed to
    /// `term` with its index.
    pub fn powers(&self, t: f64, mut term: impl FnMut(usize, f64)) {
        let mut power = 1.0;
        let mut last = 0;
        for (i, &e) in self.exps.iter().enumerate() {
            power *= t.powi((e - last) as i32);
            last = e;
            term(i, power);
        }
    }

    /// `P` on the ray at `t >= 0`, and `sum |c_k| t^k` (which bounds `|P|` and, times
    /// [`Self::rounding`], its rounding error).
    pub fn value_abs(&self, t: f64) -> (C, f64) {
        let (mut value, mut abs) = (C::new(0.0, 0.0), 0.0);
        self.powers(t, |i, power| {
            value += self.rotated[i] * power;
            abs += self.abs[i] * power;
        });
        (value, abs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ray_value_is_the_polynomial_at_j_omega() {
        // 2 + 3 w^3 - w^7 at q = 4, omega = 1.7: w = omega^(1/4) e^{j pi/8}.
        let p = SparsePoly::new([(0, 2.0), (3, 3.0), (7, -1.0)]);
        let omega: f64 = 1.7;
        let t = omega.powf(0.25);
        let w = C::from_polar(t, std::f64::consts::PI / 8.0);
        let direct = C::new(2.0, 0.0) + 3.0 * w.powu(3) - w.powu(7);
        let ray = RayPoly::new(&p, 4);
        let (v, abs) = ray.value_abs(t);
        assert!(
            (v - direct).norm() <= 8.0 * ray.rounding() * abs,
            "{v} vs {direct}"
        );
        assert!((abs - (2.0 + 3.0 * t.powi(3) + t.powi(7))).abs() <= 1e-15 * abs);
    }
}
