//! Characteristic polynomials in `w = s^(1/q)`, derived from the block equations.

use crate::error::{require_finite, Error, Result};
use crate::model::{closed_loop, Controller};
use crate::order::Order;
use crate::symbolic::{ParamValues, SymPoly, Var};
use crate::wpoly::SparsePoly;
use serde::Serialize;

/// Numeric loop parameters, named as in the paper (`b` is the controller's estimate of `b0`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct Params {
    /// Plant pole parameter `a0` in `b0 / (s^mu + a0)`; `a0 < 0` is an unstable plant.
    pub a0: f64,
    /// Plant gain `b0`.
    pub b0: f64,
    /// Controller's gain estimate `b` (nonzero: the law divides by it).
    pub b: f64,
    /// Proportional gain `K`.
    #[serde(rename = "K")]
    pub k: f64,
    /// Observer gain `beta1`.
    pub beta1: f64,
    /// Observer gain `beta2`.
    pub beta2: f64,
}

impl Params {
    /// Section V of the paper: `a0 = 10`, `b0 = b = 1`, `K = 150`, `omega_o = 400`.
    pub fn paper() -> Params {
        Params::with_omega_o(10.0, 1.0, 1.0, 150.0, 400.0)
    }

    /// Bandwidth parametrisation `beta1 = 2 omega_o`, `beta2 = omega_o^2`.
    pub fn with_omega_o(a0: f64, b0: f64, b: f64, k: f64, omega_o: f64) -> Params {
        Params {
            a0,
            b0,
            b,
            k,
            beta1: 2.0 * omega_o,
            beta2: omega_o * omega_o,
        }
    }

    /// Check every parameter; the error names the parameter and the accepted range.
    pub fn validate(&self) -> Result<()> {
        require_finite("a0", self.a0)?;
        require_finite("b0", self.b0)?;
        require_finite("K", self.k)?;
        require_finite("beta1", self.beta1)?;
        require_finite("beta2", self.beta2)?;
        if !self.b.is_finite() || self.b == 0.0 {
            return Err(Error::invalid(
                "b",
                self.b,
                "a finite nonzero number (the law divides by b)",
            ));
        }
        Ok(())
    }

    /// As the values of the symbolic parameters.
    pub fn values(&self) -> ParamValues {
        ParamValues {
            a0: self.a0,
            b0: self.b0,
            b: self.b,
            k: self.k,
            beta1: self.beta1,
            beta2: self.beta2,
        }
    }
}

/// Check `omega_o` for the bandwidth parametrisation.
pub fn validate_omega_o(omega_o: f64) -> Result<f64> {
    if !omega_o.is_finite() || omega_o <= 0.0 || !(omega_o * omega_o).is_finite() {
        return Err(Error::invalid(
            "omega_o",
            omega_o,
            "a number > 0 (rad/s) whose square beta2 = omega_o^2 is finite",
        ));
    }
    Ok(omega_o)
}

/// One term `coefficient * w^power` with a symbolic coefficient.
#[derive(Debug, Clone, PartialEq)]
pub struct SymTerm {
    /// Power of `w`.
    pub power: u32,
    /// Coefficient, a polynomial in `a0 b0 b K beta1 beta2`.
    pub coefficient: SymPoly,
}

/// A coefficient compiled for fast numeric evaluation: monomials as (integer, exponents).
#[derive(Debug, Clone, PartialEq)]
struct CompiledCoefficient {
    power: u32,
    monomials: Vec<(f64, [u8; 6])>,
}

/// The closed-loop characteristic polynomial of a controller in `w = s^(1/q)`.
#[derive(Debug, Clone, PartialEq)]
pub struct CharPoly {
    /// Which controller.
    pub controller: Controller,
    /// The rational order it was built for.
    pub order: Order,
    /// The characteristic function `det M` in `s` and `r = s^mu` before substitution.
    pub in_s: SymPoly,
    /// Terms in ascending power of `w`.
    pub terms: Vec<SymTerm>,
    compiled: Vec<CompiledCoefficient>,
}

impl CharPoly {
    /// Derive from the closed-loop block equations (determinant of the interconnection matrix).
    ///
    /// ```
    /// use foadrc::{CharPoly, Controller, Order};
    /// let cp = CharPoly::derive(Controller::Ifadrc, Order::parse("0.8").unwrap());
    /// assert_eq!(cp.nominal_degree(), 14); // 2q + p
    /// ```
    pub fn derive(controller: Controller, order: Order) -> CharPoly {
        let in_s = closed_loop(controller).characteristic();
        let terms: Vec<SymTerm> = in_s
            .substitute_w(order.p, order.q)
            .into_iter()
            .map(|(power, coefficient)| SymTerm { power, coefficient })
            .collect();
        let compiled = terms
            .iter()
            .map(|t| CompiledCoefficient {
                power: t.power,
                monomials: t
                    .coefficient
                    .terms()
                    .map(|(m, &c)| {
                        let mut e = [0u8; 6];
                        e.copy_from_slice(&m[2..]);
                        (c as f64, e)
                    })
                    .collect(),
            })
            .collect();
        CharPoly {
            controller,
            order,
            in_s,
            terms,
            compiled,
        }
    }

    /// The highest power of `w` for generic parameters.
    pub fn nominal_degree(&self) -> u32 {
        self.terms.last().map(|t| t.power).unwrap_or(0)
    }

    /// The numeric polynomial at `params`, with coefficient magnitude bounds for rounding.
    pub fn numeric(&self, params: &Params) -> SparsePoly {
        let mut out = SparsePoly::default();
        self.numeric_into(params, &mut out);
        out
    }

    /// Like [`Self::numeric`], reusing the buffers of `out`.
    pub fn numeric_into(&self, params: &Params, out: &mut SparsePoly) {
        let v = [
            params.a0,
            params.b0,
            params.b,
            params.k,
            params.beta1,
            params.beta2,
        ];
        out.clear();
        for cc in &self.compiled {
            let mut sum = 0.0;
            let mut mag = 0.0;
            for (c, e) in &cc.monomials {
                let mut t = *c;
                for (x, &k) in v.iter().zip(e) {
                    // Exponents are small (<= 3 for the built-in loops): multiply, don't powi.
                    for _ in 0..k {
                        t *= x;
                    }
                }
                sum += t;
                mag += t.abs();
            }
            out.push_term(cc.power, sum, mag);
        }
    }

    /// Human-readable form, grouped by power of `w` (highest first).
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        for (i, t) in self.terms.iter().rev().enumerate() {
            let sep = if i == 0 { "  " } else { "+ " };
            out.push_str(&format!("{sep}({}) * w^{}\n", t.coefficient, t.power));
        }
        out
    }

    /// Does any coefficient involve the given parameter?
    pub fn involves(&self, v: Var) -> bool {
        self.terms.iter().any(|t| t.coefficient.contains(v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_params_name_the_parameter() {
        let mut p = Params::paper();
        p.b = 0.0;
        assert!(p.validate().unwrap_err().to_string().contains("b = 0"));
        p = Params::paper();
        p.a0 = f64::NAN;
        assert!(p.validate().unwrap_err().to_string().contains("a0"));
        assert!(validate_omega_o(-1.0)
            .unwrap_err()
            .to_string()
            .contains("omega_o"));
    }
}
