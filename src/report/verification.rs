//! Independent checks: the plant against closed forms, Theorem 1 on a grid, root counts by
//! two methods, where the sampled loops stop working.

use super::derivation::relative_residual;
use crate::analysis::simulate::{
    plant_step, sampled_omega_o_limit, simulate, Disturbance, SampledLimit, SimConfig,
};
use crate::analysis::stability::{analyze_polynomial, analyze_with, Verdict};
use crate::error::Result;
use crate::format::number;
use crate::io::write_atomic;
use crate::math::grid::log_space;
use crate::math::laplace::invert_with_poles;
use crate::math::order::Order;
use crate::math::roots::Method;
use crate::math::wpoly::SparsePoly;
use crate::model::{observer_alone, CharPoly, Controller, Params};
use crate::output::figures::CurveMetrics;
use num_complex::Complex64 as C;
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;
/// The plant simulation against independent step responses.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlantCheck {
    /// What is compared.
    pub check: String,
    /// Largest relative difference.
    pub max_rel_diff: f64,
    /// Tolerance and its reason.
    pub tolerance: String,
    /// Within tolerance.
    pub passes: bool,
}

/// Theorem 1 on a grid: the IFESO's characteristic polynomial `s^(1+mu) + beta1 s + beta2`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObserverGrid {
    /// Orders tested.
    pub mus: Vec<f64>,
    /// `beta1`, `beta2` range (both log-spaced over it) and points per axis.
    pub beta_range: (f64, f64, usize),
    /// Cases.
    pub cases: usize,
    /// Stable / unstable / marginal counts.
    pub stable: usize,
    /// Unstable count.
    pub unstable: usize,
    /// Marginal count.
    pub marginal: usize,
    /// Smallest margin (rad) and where.
    pub min_margin: (f64, String),
}

/// Root counts from eigenvalues and the argument principle on a grid of loops.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CountCheck {
    /// Loops analysed.
    pub loops: usize,
    /// Loops where both counts exist and agree.
    pub agree: usize,
    /// Loops where the argument principle could not decide.
    pub undecided: usize,
    /// Loops where they disagree (each one named).
    pub disagree: Vec<String>,
    /// Largest relative residual of any root.
    pub max_relative_residual: f64,
}

pub(super) fn write_metrics_csv(path: &Path, metrics: &[CurveMetrics]) -> Result<()> {
    let opt = |v: Option<f64>| v.map(number).unwrap_or_default();
    let mut csv = String::from(
        "figure,curve,rise_time,settling_time,overshoot_percent,steady_state_error,iae,itae,peak_abs\n",
    );
    for m in metrics {
        csv.push_str(&format!(
            "{},\"{}\",{},{},{},{},{},{},{}\n",
            m.figure,
            m.label.replace('"', "'"),
            opt(m.metrics.rise_time),
            opt(m.metrics.settling_time),
            number(m.metrics.overshoot_percent),
            number(m.metrics.steady_state_error),
            number(m.metrics.iae),
            number(m.metrics.itae),
            number(m.metrics.peak_abs)
        ));
    }
    write_atomic(path, &csv)
}

pub(super) fn plant_checks() -> Result<Vec<PlantCheck>> {
    let mut out = Vec::new();
    let times = [1e-4, 1e-3, 1e-2, 0.1, 0.5, 1.0];
    // Closed forms: mu = 1 and mu = 1/2 (erfc).
    let mut worst = 0.0f64;
    for a in [10.0f64, 2.5, -3.0] {
        for &t in &times {
            let exact = (1.0 - (-a * t).exp()) / a;
            worst = worst.max((plant_step(1.0, a, t)? - exact).abs() / exact.abs());
        }
    }
    out.push(PlantCheck {
        check: "step response, mu = 1: (1 - e^(-a0 t)) / a0, a0 in {10, 2.5, -3}, t in 1e-4..1 s"
            .into(),
        max_rel_diff: worst,
        tolerance: "1e-12 (a few ulps of the Mittag-Leffler series)".into(),
        passes: worst <= 1e-12,
    });
    let erfc_closed = |a: f64, t: f64| (1.0 - (a * a * t).exp() * libm::erfc(a * t.sqrt())) / a;
    let mut worst = 0.0f64;
    for a in [10.0f64, 2.5, -3.0] {
        for &t in &times {
            let exact = erfc_closed(a, t);
            worst = worst.max((plant_step(0.5, a, t)? - exact).abs() / exact.abs());
        }
    }
    out.push(PlantCheck {
        check: "step response, mu = 1/2: (1 - e^(a0^2 t) erfc(a0 sqrt t)) / a0, same a0 and t"
            .into(),
        max_rel_diff: worst,
        tolerance: "1e-11 (libm erfc is accurate to ~1 ulp; e^(a0^2 t) amplifies its rounding)"
            .into(),
        passes: worst <= 1e-11,
    });
    let mut worst = 0.0f64;
    for mu in [0.3, 0.6, 0.8, 0.95] {
        let ts = [1e-3, 0.05, 0.5, 2.0];
        let inv = invert_with_poles(|s: C| (s * (s.powf(mu) + 10.0)).inv(), &[], &ts)?;
        for (t, v) in ts.iter().zip(inv) {
            worst = worst.max((plant_step(mu, 10.0, *t)? - v).abs() / v.abs());
        }
    }
    out.push(PlantCheck {
        check: "step response, mu in {0.3, 0.6, 0.8, 0.95}, a0 = 10: Mittag-Leffler vs inverse Laplace transform of 1/(s (s^mu + a0)) (parabolic contour)".into(),
        max_rel_diff: worst,
        tolerance: "1e-10 (contour quadrature error ~1e-12, with the conditioning of the sum)".into(),
        passes: worst <= 1e-10,
    });
    // The simulated plant (controller off, driven by a unit step disturbance) against it.
    for a0 in [10.0, -3.0] {
        let mut cfg = SimConfig::paper(Controller::Iadrc);
        cfg.params.k = 0.0;
        cfg.params.beta1 = 0.0;
        cfg.params.beta2 = 0.0;
        cfg.params.a0 = a0;
        cfg.t_end = 0.5;
        cfg.disturbance = Disturbance::Step {
            t0: 0.0,
            amplitude: 1.0,
        };
        let r = simulate(&cfg)?;
        let ts: Vec<f64> = (1..=10).map(|k| r.t[k * (r.t.len() - 1) / 10]).collect();
        let inv = invert_with_poles(
            |s: C| (s * (s.powf(0.8) + a0)).inv(),
            &if a0 < 0.0 {
                vec![C::new((-a0).powf(1.0 / 0.8), 0.0)]
            } else {
                vec![]
            },
            &ts,
        )?;
        let mut worst = 0.0f64;
        for (k, v) in (1..=10).zip(inv) {
            let i = k * (r.t.len() - 1) / 10;
            worst = worst.max((r.y[i] - v).abs() / v.abs());
        }
        out.push(PlantCheck {
            check: format!("simulated plant (8 kHz, controller off, unit step input), mu = 0.8, a0 = {a0}: y vs inverse Laplace transform at 10 instants to 0.5 s"),
            max_rel_diff: worst,
            tolerance: "1e-9 (exact under the zero-order hold; the inversion's quadrature error)".into(),
            passes: worst <= 1e-9,
        });
    }
    Ok(out)
}

/// Range, scan points and bisections of the sampled-limit search (`omega_o` in rad/s).
pub const SAMPLED_RANGE: (f64, f64, usize, usize) = (100.0, 10_000.0, 21, 8);
/// Horizon of each sampled-limit run (s).
pub const SAMPLED_HORIZON: f64 = 1.0;

/// The loops of the sampled-limit tables: every controller at 8 and 16 kHz.
pub(super) fn limit_cases() -> Vec<(Controller, f64)> {
    [8000.0, 16000.0]
        .iter()
        .flat_map(|&fs| Controller::ALL.iter().map(move |&c| (c, fs)))
        .collect()
}

pub(super) fn sampled_limits() -> Result<Vec<SampledLimit>> {
    limit_cases()
        .into_par_iter()
        .map(|(c, fs)| {
            let mut cfg = SimConfig::paper(c);
            cfg.fs = fs;
            cfg.t_end = SAMPLED_HORIZON;
            let (lo, hi, points, bisections) = SAMPLED_RANGE;
            sampled_omega_o_limit(&cfg, (lo, hi), points, bisections)
        })
        .collect()
}

pub(super) fn observer_grid() -> Result<ObserverGrid> {
    let sys = observer_alone(Controller::Ifadrc);
    let char_s = sys.characteristic();
    let mus: Vec<f64> = (1..=19).map(|k| k as f64 * 0.05).collect();
    let (lo, hi, n) = (1e-3f64, 1e6f64, 19usize);
    let betas = log_space(lo, hi, n);
    let mut grid = ObserverGrid {
        mus: mus.clone(),
        beta_range: (lo, hi, n),
        cases: 0,
        stable: 0,
        unstable: 0,
        marginal: 0,
        min_margin: (f64::INFINITY, String::new()),
    };
    for &mu in &mus {
        let order = Order::from_f64(mu, 100)?;
        let terms = char_s.substitute_w(order.p, order.q);
        let nominal = terms.last().map(|t| t.0).unwrap_or(0);
        for &beta1 in &betas {
            for &beta2 in &betas {
                let mut p = Params::paper();
                p.beta1 = beta1;
                p.beta2 = beta2;
                let values = p.values();
                let poly = SparsePoly::new(terms.iter().map(|(e, c)| (*e, c.eval_params(&values))));
                let a = analyze_polynomial(&poly, nominal, order.q, Method::Companion)?;
                grid.cases += 1;
                match a.verdict {
                    Verdict::Stable => grid.stable += 1,
                    Verdict::Unstable => grid.unstable += 1,
                    Verdict::Marginal => grid.marginal += 1,
                }
                if let Some(m) = a.margin {
                    if m < grid.min_margin.0 {
                        grid.min_margin = (
                            m,
                            format!("mu = {mu:.2}, beta1 = {beta1:.3e}, beta2 = {beta2:.3e}"),
                        );
                    }
                }
            }
        }
    }
    Ok(grid)
}

/// The grid of the root-count cross-check: orders (0.73 gives degree 273), `a0`, `K`, `omega_o`.
pub const COUNT_MUS: [&str; 3] = ["0.5", "0.8", "0.73"];
/// See [`COUNT_MUS`].
pub const COUNT_A0S: [f64; 2] = [10.0, -10.0];
/// See [`COUNT_MUS`].
pub const COUNT_KS: [f64; 5] = [1.0, 10.0, 150.0, 1e3, 1e4];
/// See [`COUNT_MUS`].
pub const COUNT_OMEGA_OS: [f64; 4] = [1.0, 20.0, 400.0, 1e4];

pub(super) fn count_check() -> Result<CountCheck> {
    let mut check = CountCheck {
        loops: 0,
        agree: 0,
        undecided: 0,
        disagree: Vec::new(),
        max_relative_residual: 0.0,
    };
    let (mus, a0s, ks, oms) = (COUNT_MUS, COUNT_A0S, COUNT_KS, COUNT_OMEGA_OS);
    for c in Controller::ALL {
        for mu in mus {
            let order = Order::parse(mu)?;
            let cp = CharPoly::derive(c, order);
            for a0 in a0s {
                for &k in &ks {
                    for &om in &oms {
                        let p = Params::with_omega_o(a0, 1.0, 1.0, k, om);
                        // The degree-273 case exercises the fast path (Newton-polygon starts,
                        // Halley, Aberth, faer fallback); the others the companion eigenvalues.
                        let method = if order.q > 20 {
                            Method::Sparse
                        } else {
                            Method::Companion
                        };
                        let rep = analyze_with(&cp, &p, method)?;
                        let poly = cp.numeric(&p);
                        check.loops += 1;
                        for r in &rep.roots {
                            check.max_relative_residual = check
                                .max_relative_residual
                                .max(relative_residual(&poly, r.re, r.im));
                        }
                        match rep.unstable_count_winding {
                            None => check.undecided += 1,
                            Some(n) if n == rep.unstable_count_eig => check.agree += 1,
                            Some(n) => check.disagree.push(format!(
                                "{c} mu = {mu} a0 = {a0} K = {k} omega_o = {om}: eigenvalues {} vs argument principle {n}",
                                rep.unstable_count_eig
                            )),
                        }
                    }
                }
            }
        }
    }
    Ok(check)
}
