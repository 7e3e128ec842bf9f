//! Sparse polynomials in `w = s^(1/q)` with real coefficients and integer exponents.
//!
//! Stored as parallel arrays sorted by ascending exponent. Each coefficient carries a magnitude
//! bound `mag_k >= |c_k|` (the sum of the absolute values of the products that formed it), so the
//! rounding bound of an evaluation accounts for cancellation in the coefficients themselves.

use num_complex::Complex64;
use std::ops::{Add, Mul, Neg};

/// A sparse real polynomial `sum_k c_k w^(e_k)`.
type C = Complex64;

#[derive(Debug, Clone, PartialEq, Default)]
/// (Exponents ascend, coefficients are nonzero.)
pub struct SparsePoly {
    exps: Vec<u32>,
    coefs: Vec<f64>,
    mags: Vec<f64>,
}

/// Value and derivative information from one evaluation.
#[derive(Debug, Clone, Copy)]
pub struct Evaluation {
    /// `p(z)`.
    pub value: Complex64,
    /// `p'(z)`.
    pub derivative: Complex64,
    /// `sum_k mag_k |z|^(e_k)`, the scale of the rounding error of `value`.
    pub abs_sum: f64,
    /// `sum_k mag_k e_k |z|^(e_k - 1)`, the scale of the rounding error of `derivative`.
    pub abs_sum_derivative: f64,
}

impl SparsePoly {
    /// From `(exponent, coefficient)` pairs in any order; equal exponents are summed, zeros dropped.
    pub fn new(terms: impl IntoIterator<Item = (u32, f64)>) -> SparsePoly {
        Self::with_magnitudes(terms.into_iter().map(|(e, c)| (e, c, c.abs())))
    }

    /// Like [`Self::new`], with an explicit magnitude bound per term (`mag >= |c|`).
    pub fn with_magnitudes(terms: impl IntoIterator<Item = (u32, f64, f64)>) -> SparsePoly {
        let mut v: Vec<(u32, f64, f64)> = terms.into_iter().collect();
        v.sort_by_key(|t| t.0);
        let mut out = SparsePoly::default();
        for (e, c, m) in v {
            if out.exps.last() == Some(&e) {
                *out.coefs.last_mut().expect("nonempty") += c;
                *out.mags.last_mut().expect("nonempty") += m;
            } else {
                out.exps.push(e);
                out.coefs.push(c);
                out.mags.push(m.max(c.abs()));
            }
        }
        out.drop_zeros();
        out
    }

    /// Empty the polynomial, keeping its buffers.
    pub fn clear(&mut self) {
        self.exps.clear();
        self.coefs.clear();
        self.mags.clear();
    }

    /// Append a term with an exponent above all present ones (zero coefficients are skipped).
    ///
    /// # Panics
    /// If `e` does not exceed the current degree (a programming error, not bad input).
    pub fn push_term(&mut self, e: u32, c: f64, mag: f64) {
        assert!(
            self.exps.last().is_none_or(|&last| e > last),
            "push_term: exponents must ascend"
        );
        if c != 0.0 {
            self.exps.push(e);
            self.coefs.push(c);
            self.mags.push(mag.max(c.abs()));
        }
    }

    /// Like [`Self::reduce`], writing the reduced polynomial into `out` (buffer reuse).
    pub fn reduce_into(&self, out: &mut SparsePoly) -> (u32, u32) {
        let low = self.low_degree();
        let g = self.exponent_gcd();
        out.clear();
        for k in 0..self.exps.len() {
            out.exps.push((self.exps[k] - low) / g);
            out.coefs.push(self.coefs[k]);
            out.mags.push(self.mags[k]);
        }
        (low, g)
    }

    /// Halley's correction `2 p p' / (2 p'^2 - p p'')` (cubic convergence near simple roots).
    #[inline]
    pub fn halley_correction(&self, z: C) -> C {
        let mut value = C::new(0.0, 0.0);
        let mut d1 = C::new(0.0, 0.0); // z p'
        let mut d2 = C::new(0.0, 0.0); // z^2 p''
        let mut power = C::new(1.0, 0.0);
        let mut prev = 0u32;
        for k in 0..self.exps.len() {
            let e = self.exps[k];
            if e > prev {
                power *= z.powu(e - prev);
                prev = e;
            }
            let t = power * self.coefs[k];
            let ef = e as f64;
            value += t;
            d1 += t * ef;
            d2 += t * (ef * (ef - 1.0));
        }
        value * d1 * z * 2.0 / (d1 * d1 * 2.0 - value * d2)
    }

    /// Halley's correction at real `x`.
    #[inline]
    pub fn halley_correction_real(&self, x: f64) -> f64 {
        let mut value = 0.0;
        let mut d1 = 0.0;
        let mut d2 = 0.0;
        let mut power = 1.0;
        let mut prev = 0u32;
        for k in 0..self.exps.len() {
            let e = self.exps[k];
            if e > prev {
                power *= x.powi((e - prev) as i32);
                prev = e;
            }
            let t = power * self.coefs[k];
            let ef = e as f64;
            value += t;
            d1 += t * ef;
            d2 += t * (ef * (ef - 1.0));
        }
        2.0 * value * d1 * x / (2.0 * d1 * d1 - value * d2)
    }

    /// From dense coefficients `a_0 + a_1 w + ...`.
    pub fn from_dense(coefs: &[f64]) -> SparsePoly {
        Self::new(coefs.iter().enumerate().map(|(k, &c)| (k as u32, c)))
    }

    fn drop_zeros(&mut self) {
        let mut k = 0;
        while k < self.exps.len() {
            if self.coefs[k] == 0.0 {
                self.exps.remove(k);
                self.coefs.remove(k);
                self.mags.remove(k);
            } else {
                k += 1;
            }
        }
    }

    /// `(exponent, coefficient)` pairs, ascending.
    pub fn terms(&self) -> impl DoubleEndedIterator<Item = (u32, f64)> + '_ {
        self.exps.iter().copied().zip(self.coefs.iter().copied())
    }

    /// Exponents, ascending.
    pub fn exponents(&self) -> &[u32] {
        &self.exps
    }

    /// Coefficients, in the order of [`Self::exponents`].
    pub fn coefficients(&self) -> &[f64] {
        &self.coefs
    }

    /// Magnitude bounds of the coefficients.
    pub fn magnitudes(&self) -> &[f64] {
        &self.mags
    }

    /// Number of nonzero terms.
    pub fn len(&self) -> usize {
        self.exps.len()
    }

    /// True for the zero polynomial.
    pub fn is_empty(&self) -> bool {
        self.exps.is_empty()
    }

    /// Highest exponent with a nonzero coefficient (0 for the zero polynomial).
    pub fn degree(&self) -> u32 {
        self.exps.last().copied().unwrap_or(0)
    }

    /// Lowest exponent with a nonzero coefficient: the multiplicity of the root `w = 0`.
    pub fn low_degree(&self) -> u32 {
        self.exps.first().copied().unwrap_or(0)
    }

    /// Coefficient of `w^e`.
    pub fn coefficient(&self, e: u32) -> f64 {
        match self.exps.binary_search(&e) {
            Ok(k) => self.coefs[k],
            Err(_) => 0.0,
        }
    }

    /// The gcd `g` of the exponents after removing the factor `w^low_degree`.
    pub fn exponent_gcd(&self) -> u32 {
        let low = self.low_degree();
        self.exps.iter().fold(0, |g, &e| gcd(g, e - low)).max(1)
    }

    /// Divide by `w^low_degree` and substitute `v = w^g` with `g` = [`Self::exponent_gcd`].
    ///
    /// Returns `(low_degree, g, reduced)`: `p(w) = w^low * reduced(w^g)`.
    pub fn reduce(&self) -> (u32, u32, SparsePoly) {
        let low = self.low_degree();
        let g = self.exponent_gcd();
        let reduced = SparsePoly {
            exps: self.exps.iter().map(|&e| (e - low) / g).collect(),
            coefs: self.coefs.clone(),
            mags: self.mags.clone(),
        };
        (low, g, reduced)
    }

    /// Dense coefficients `[a_0, ..., a_degree]`.
    pub fn to_dense(&self) -> Vec<f64> {
        let mut d = vec![0.0; self.degree() as usize + 1];
        for (e, c) in self.terms() {
            d[e as usize] = c;
        }
        d
    }

    /// `p(x)` and `p'(x)` at real `x`.
    pub fn eval_real(&self, x: f64) -> (f64, f64) {
        let mut p = 0.0;
        let mut dp = 0.0;
        for (e, c) in self.terms() {
            p += c * x.powi(e as i32);
            if e > 0 {
                dp += c * e as f64 * x.powi(e as i32 - 1);
            }
        }
        (p, dp)
    }

    /// `p(z)` at complex `z`.
    pub fn eval(&self, z: Complex64) -> Complex64 {
        self.evaluate(z).value
    }

    /// `p(z)`, `p'(z)` and the rounding scales, with incremental powers (`z^(e_k - e_(k-1))`).
    pub fn evaluate(&self, z: Complex64) -> Evaluation {
        let mut value = Complex64::new(0.0, 0.0);
        let mut zdp = Complex64::new(0.0, 0.0); // z p'(z)
        let mut abs_sum = 0.0;
        let mut abs_zd = 0.0;
        let mut power = Complex64::new(1.0, 0.0);
        let mut power_abs = 1.0;
        let za = z.norm();
        let mut prev = 0u32;
        for k in 0..self.exps.len() {
            let e = self.exps[k];
            let step = e - prev;
            if step > 0 {
                power *= z.powu(step);
                power_abs *= za.powi(step as i32);
            }
            prev = e;
            let t = power * self.coefs[k];
            value += t;
            zdp += t * e as f64;
            let m = self.mags[k] * power_abs;
            abs_sum += m;
            abs_zd += m * e as f64;
        }
        let (derivative, abs_sum_derivative) = if za > 0.0 {
            (zdp / z, abs_zd / za)
        } else {
            let c1 = self.coefficient(1);
            (Complex64::new(c1, 0.0), c1.abs())
        };
        Evaluation {
            value,
            derivative,
            abs_sum,
            abs_sum_derivative,
        }
    }

    /// A bound on the relative rounding error of [`Self::evaluate`], in units of `abs_sum`.
    ///
    /// Each term costs at most `2 ceil(log2 e)` complex multiplications (`powu`, relative error
    /// `sqrt(5) u` each), one real scaling and one addition; coefficients carry the error of their
    /// own evaluation (a few `u` relative to their magnitude bound). The factor 2 is headroom.
    pub fn rounding_factor(&self) -> f64 {
        let n = self.degree().max(2) as f64;
        let t = self.len() as f64;
        let per_term = 2.0 * n.log2().ceil() * 5f64.sqrt() + 8.0;
        2.0 * (per_term + t) * f64::EPSILON / 2.0
    }

    /// Multiply every coefficient by `factor` (and its magnitude bound by `|factor|`).
    pub fn scaled(&self, factor: f64) -> SparsePoly {
        SparsePoly {
            exps: self.exps.clone(),
            coefs: self.coefs.iter().map(|c| c * factor).collect(),
            mags: self.mags.iter().map(|m| m * factor.abs()).collect(),
        }
    }
}

fn gcd(a: u32, b: u32) -> u32 {
    let (mut a, mut b) = (a, b);
    while b != 0 {
        (a, b) = (b, a % b);
    }
    a
}

impl Add for &SparsePoly {
    type Output = SparsePoly;
    fn add(self, rhs: &SparsePoly) -> SparsePoly {
        let terms = self
            .exps
            .iter()
            .zip(&self.coefs)
            .zip(&self.mags)
            .chain(rhs.exps.iter().zip(&rhs.coefs).zip(&rhs.mags))
            .map(|((&e, &c), &m)| (e, c, m));
        SparsePoly::with_magnitudes(terms)
    }
}

impl Mul for &SparsePoly {
    type Output = SparsePoly;
    fn mul(self, rhs: &SparsePoly) -> SparsePoly {
        let mut terms = Vec::with_capacity(self.len() * rhs.len());
        for k in 0..self.len() {
            for j in 0..rhs.len() {
                terms.push((
                    self.exps[k] + rhs.exps[j],
                    self.coefs[k] * rhs.coefs[j],
                    self.mags[k] * rhs.mags[j],
                ));
            }
        }
        SparsePoly::with_magnitudes(terms)
    }
}

impl Neg for &SparsePoly {
    type Output = SparsePoly;
    fn neg(self) -> SparsePoly {
        self.scaled(-1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evaluation_and_derivative_match_dense_horner() {
        let p = SparsePoly::new([(0, 3.0), (5, -2.0), (9, 0.5), (14, 1.0)]);
        let dense = p.to_dense();
        let z = Complex64::new(0.7, -0.4);
        let mut h = Complex64::new(0.0, 0.0);
        let mut dh = Complex64::new(0.0, 0.0);
        for &c in dense.iter().rev() {
            dh = dh * z + h;
            h = h * z + c;
        }
        let ev = p.evaluate(z);
        assert!((ev.value - h).norm() < 1e-14);
        assert!((ev.derivative - dh).norm() < 1e-13);
        let (pr, dpr) = p.eval_real(0.9);
        let ev = p.evaluate(Complex64::new(0.9, 0.0));
        assert!((ev.value.re - pr).abs() < 1e-14 && (ev.derivative.re - dpr).abs() < 1e-13);
    }

    #[test]
    fn reduction_by_gcd_and_zero_roots() {
        // w^3 (w^8 + 2 w^4 + 3) -> low 3, g 4, v^2 + 2 v + 3
        let p = SparsePoly::new([(3, 3.0), (7, 2.0), (11, 1.0)]);
        let (low, g, r) = p.reduce();
        assert_eq!((low, g), (3, 4));
        assert_eq!(r.to_dense(), vec![3.0, 2.0, 1.0]);
    }

    #[test]
    fn arithmetic() {
        let a = SparsePoly::new([(0, 1.0), (1, 1.0)]);
        let b = SparsePoly::new([(0, -1.0), (1, 1.0)]);
        assert_eq!((&a * &b).to_dense(), vec![-1.0, 0.0, 1.0]);
        assert_eq!((&a + &(-&a)).len(), 0);
        assert_eq!((&a + &b).to_dense(), vec![0.0, 2.0]);
    }
}
