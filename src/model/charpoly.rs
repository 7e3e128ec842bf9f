//! Characteristic polynomials in `w = s^(1/q)`, derived from the block equations.

use super::loops::{closed_loop, Controller};
use super::params::Params;
use crate::math::order::Order;
use crate::math::symbolic::SymPoly;
use crate::math::wpoly::SparsePoly;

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
}
