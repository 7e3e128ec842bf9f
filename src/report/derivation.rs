//! Derivation and roots: the polynomials next to eq. 15, the roots at the paper's parameters.

use crate::analysis::stability::{analyze, StabilityReport, Verdict};
use crate::error::Result;
use crate::math::order::Order;
use crate::math::wpoly::SparsePoly;
use crate::model::{CharPoly, Controller, Params};
use crate::paper::audit;
use serde::Serialize;

/// One power of `w` in the derived characteristic polynomials (mu = 4/5).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PolyRow {
    /// Power of `w`.
    pub power: u32,
    /// Coefficient per controller (IADRC, FADRC, IFADRC), empty where absent.
    pub coefficients: [String; 3],
    /// The printed eq. 15 coefficient (IFADRC), empty where absent.
    pub printed_eq15: String,
}

/// The root analysis of one controller at the paper's parameters.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RootSummary {
    /// Controller.
    pub controller: Controller,
    /// Degree in `w`.
    pub degree: u32,
    /// Verdict.
    pub verdict: Verdict,
    /// Margin `min |arg w| - pi/(2q)` (rad).
    pub margin: Option<f64>,
    /// The same in the s plane, `q * margin` (rad).
    pub margin_s: Option<f64>,
    /// Roots in the sector: eigenvalues / argument principle.
    pub unstable_count_eig: u32,
    /// From the argument principle.
    pub unstable_count_winding: Option<u32>,
    /// All roots certified.
    pub certified: bool,
    /// Largest inclusion radius.
    pub max_error_bound: f64,
    /// Largest residual `|P(w)| / sum |a_k| |w|^k` over the roots.
    pub max_relative_residual: f64,
    /// Rightmost principal-sheet pole `(Re s, Im s)`.
    pub dominant_pole: Option<(f64, f64)>,
    /// Principal-sheet pole count.
    pub principal_poles: usize,
    /// Notes of the analysis.
    pub notes: Vec<String>,
}

pub(super) fn polynomial_rows() -> Vec<PolyRow> {
    let order = Order::from_fraction(4, 5).expect("4/5 is a valid order");
    let polys: Vec<CharPoly> = Controller::ALL
        .iter()
        .map(|&c| CharPoly::derive(c, order))
        .collect();
    let mut powers: Vec<u32> = polys
        .iter()
        .flat_map(|cp| cp.terms.iter().map(|t| t.power))
        .chain(audit::PRINTED_EQ15.iter().map(|t| t.0))
        .collect();
    powers.sort_unstable_by(|a, b| b.cmp(a));
    powers.dedup();
    let rows = powers
        .into_iter()
        .map(|power| PolyRow {
            power,
            coefficients: std::array::from_fn(|i| {
                polys[i]
                    .terms
                    .iter()
                    .find(|t| t.power == power)
                    .map(|t| t.coefficient.to_string())
                    .unwrap_or_default()
            }),
            printed_eq15: audit::PRINTED_EQ15
                .iter()
                .find(|t| t.0 == power)
                .map(|t| t.1.to_string())
                .unwrap_or_default(),
        })
        .collect();
    rows
}

pub(super) fn relative_residual(poly: &SparsePoly, re: f64, im: f64) -> f64 {
    let z = num_complex::Complex64::new(re, im);
    let scale: f64 = poly
        .terms()
        .map(|(e, c)| c.abs() * z.norm().powi(e as i32))
        .sum();
    poly.eval(z).norm() / scale
}

fn summarize(rep: &StabilityReport, poly: &SparsePoly) -> RootSummary {
    let dominant = rep
        .poles_s
        .iter()
        .max_by(|a, b| a.re.total_cmp(&b.re))
        .map(|p| (p.re, p.im));
    RootSummary {
        controller: rep.controller,
        degree: rep.degree,
        verdict: rep.verdict,
        margin: rep.margin,
        margin_s: rep.margin_s,
        unstable_count_eig: rep.unstable_count_eig,
        unstable_count_winding: rep.unstable_count_winding,
        certified: rep.certified,
        max_error_bound: rep.roots.iter().fold(0.0, |m, r| m.max(r.error_bound)),
        max_relative_residual: rep
            .roots
            .iter()
            .fold(0.0, |m, r| m.max(relative_residual(poly, r.re, r.im))),
        dominant_pole: dominant,
        principal_poles: rep.poles_s.len(),
        notes: rep.notes.clone(),
    }
}

pub(super) fn paper_roots() -> Result<Vec<RootSummary>> {
    let order = Order::from_fraction(4, 5)?;
    let params = Params::paper();
    Controller::ALL
        .iter()
        .map(|&c| {
            let rep = analyze(c, order, &params)?;
            Ok(summarize(
                &rep,
                &CharPoly::derive(c, order).numeric(&params),
            ))
        })
        .collect()
}
