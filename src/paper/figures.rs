//! The data behind the paper's figures, computed from the cases in [`super::cases`]: curves with
//! their labels and CSV columns, ready for [`crate::output::figures`] to draw. Nothing here
//! draws or writes files.

use super::cases::{
    figure_grid, frequency_params, mse_families, time_figures, CurveKey, MseFamily, TimeFigure,
    FIG9_MU, FREQUENCY_A0, FREQUENCY_MU, FREQUENCY_OMEGA_O,
};
use crate::analysis::frequency::{mismatch, response, Object, Target};
use crate::analysis::simulate::{continuous_step, simulate, Metrics};
use crate::analysis::stability::{analyze, analyze_with, StabilityReport};
use crate::error::Result;
use crate::math::grid::log_space;
use crate::math::order::Order;
use crate::math::roots::Method;
use crate::model::{CharPoly, Controller, Params};
use serde::Serialize;

/// One computed curve over a figure's x grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Legend label.
    pub label: String,
    /// CSV column name.
    pub column: String,
    /// Values.
    pub y: Vec<f64>,
    /// Drawn dashed (a reference or the second of a pair).
    pub dashed: bool,
}

/// An MSE figure (Fig. 4-7): `e = |Delta|^2` curves over the figure grid.
#[derive(Debug, Clone, PartialEq)]
pub struct MseFigure {
    /// Figure id.
    pub id: &'static str,
    /// Caption (also the title).
    pub caption: String,
    /// Frequencies (rad/s).
    pub omega: Vec<f64>,
    /// Curves, in CSV column order.
    pub curves: Vec<Curve>,
}

/// One curve of a Bode figure: magnitude (dB) and phase (deg).
#[derive(Debug, Clone, PartialEq)]
pub struct BodeCurve {
    /// Legend label.
    pub label: String,
    /// CSV column stem (`<column>_db`, `<column>_deg`).
    pub column: String,
    /// Magnitude (dB).
    pub db: Vec<f64>,
    /// Unwrapped phase (deg).
    pub deg: Vec<f64>,
    /// Drawn dashed.
    pub dashed: bool,
}

/// A Bode figure (Fig. 8-9, the feedback controllers' gain).
#[derive(Debug, Clone, PartialEq)]
pub struct BodeFigure {
    /// Figure id.
    pub id: &'static str,
    /// Caption.
    pub caption: String,
    /// Title of the magnitude panel.
    pub title: String,
    /// Y label of the magnitude panel.
    pub magnitude_label: String,
    /// Frequencies (rad/s).
    pub omega: Vec<f64>,
    /// Curves.
    pub curves: Vec<BodeCurve>,
    /// A vertical marker in the magnitude panel (drawn, not in the CSV): label and frequency.
    pub marker: Option<(String, f64)>,
}

/// Fig. 4: the three observers' mismatch at mu = 0.6, and the FADRC against its own target.
pub fn fig4() -> Result<MseFigure> {
    let omega = figure_grid();
    let p = frequency_params(FREQUENCY_A0, FREQUENCY_OMEGA_O);
    let curves = [
        (
            "e_io (IADRC vs 1/s)",
            "e_io",
            Controller::Iadrc,
            Target::Integrator,
            false,
        ),
        (
            "e_ifo (IFADRC vs 1/s)",
            "e_ifo",
            Controller::Ifadrc,
            Target::Integrator,
            true,
        ),
        (
            "e_fo (FADRC vs 1/s)",
            "e_fo_vs_integrator",
            Controller::Fadrc,
            Target::Integrator,
            false,
        ),
        (
            "e_fo (FADRC vs 1/s^mu)",
            "e_fo_vs_fractional",
            Controller::Fadrc,
            Target::FractionalIntegrator,
            true,
        ),
    ];
    let curves = curves
        .into_iter()
        .map(|(label, column, c, target, dashed)| {
            Ok(Curve {
                label: label.into(),
                column: column.into(),
                y: mismatch(c, FREQUENCY_MU, &p, &omega, target)?.mse,
                dashed,
            })
        })
        .collect::<Result<_>>()?;
    Ok(MseFigure {
        id: "fig4",
        caption: "Fig. 4: MSE e = |Delta|^2 for a0 = 10, omega_o = 1600, mu = 0.6".into(),
        omega,
        curves,
    })
}

/// A family of Fig. 5-7: `e_io` (solid) and `e_ifo` (dashed) for each member.
pub fn mse_family(family: &MseFamily) -> Result<MseFigure> {
    let omega = figure_grid();
    let mut curves = Vec::new();
    for case in family.cases() {
        let p = frequency_params(case.a0, case.omega_o);
        for (c, name) in [(Controller::Iadrc, "e_io"), (Controller::Ifadrc, "e_ifo")] {
            let label = format!("{name}, {}", case.label);
            curves.push(Curve {
                column: label.replace(", ", "_").replace(' ', ""),
                label,
                y: mismatch(c, case.mu, &p, &omega, Target::Integrator)?.mse,
                dashed: c == Controller::Ifadrc,
            });
        }
    }
    Ok(MseFigure {
        id: family.id,
        caption: family.caption.into(),
        omega,
        curves,
    })
}

/// Fig. 8 (`G_io`, mu = 0.6) or Fig. 9 (`G_ifo`, mu = 0.9) against `1/s`.
pub fn compensated_bode(controller: Controller) -> Result<BodeFigure> {
    let (id, name, mu) = match controller {
        Controller::Ifadrc => ("fig9", "G_ifo", FIG9_MU),
        _ => ("fig8", "G_io", FREQUENCY_MU),
    };
    let caption = format!(
        "{}: Bode diagram of {name} (a0 = 10, omega_o = 1600) against 1/s",
        id.replace("fig", "Fig. ")
    );
    let omega = figure_grid();
    let p = frequency_params(FREQUENCY_A0, FREQUENCY_OMEGA_O);
    let r = response(controller, Object::Compensated, mu, &p, &omega)?;
    let curves = vec![
        BodeCurve {
            label: format!("{name}, mu = {mu}"),
            column: format!("{name}_mu{mu}"),
            db: r.magnitude_db,
            deg: r.phase_deg,
            dashed: false,
        },
        BodeCurve {
            label: "1/s".into(),
            column: "integrator".into(),
            db: omega.iter().map(|w| -20.0 * w.log10()).collect(),
            deg: vec![-90.0; omega.len()],
            dashed: true,
        },
    ];
    Ok(BodeFigure {
        id,
        title: caption.clone(),
        caption,
        magnitude_label: "magnitude (dB)".into(),
        omega,
        curves,
        marker: None,
    })
}

/// The Nyquist frequency of the paper's 8 kHz sampling (rad/s).
pub const NYQUIST_8KHZ: f64 = std::f64::consts::PI * 8000.0;

/// Not in the paper: the feedback controller `U/Y` of the three loops at the paper's
/// parameters, with the Nyquist frequency of 8 kHz sampling. The IFADRC's does not roll off.
pub fn controller_gain() -> Result<BodeFigure> {
    let omega = figure_grid();
    let curves = Controller::ALL
        .iter()
        .map(|&c| {
            let r = response(c, Object::Feedback, 0.8, &Params::paper(), &omega)?;
            Ok(BodeCurve {
                label: c.name().to_uppercase(),
                column: c.name().into(),
                db: r.magnitude_db,
                deg: r.phase_deg,
                dashed: false,
            })
        })
        .collect::<Result<_>>()?;
    Ok(BodeFigure {
        id: "controller_gain",
        caption: "Not in the paper: the feedback controller U/Y of the three loops (mu = 0.8, a0 = 10, b0 = b = 1, K = 150, omega_o = 400; dashed: the Nyquist frequency of 8 kHz sampling). The IADRC rolls off as 1/omega, the FADRC as 1/omega^mu; the IFADRC tends to -beta1/b = -800".into(),
        title: "Feedback controller U/Y (paper, Section V): magnitude".into(),
        magnitude_label: "|U/Y| (dB)".into(),
        omega,
        curves,
        marker: Some(("Nyquist, 8 kHz".into(), NYQUIST_8KHZ)),
    })
}

/// The frequency figures in the order the report shows them.
pub enum FrequencyFigure {
    /// Fig. 4-7.
    Mse(MseFigure),
    /// Fig. 8-9 and the controller gain.
    Bode(BodeFigure),
}

/// Fig. 4-9 and the controller gain.
pub fn frequency_figures() -> Result<Vec<FrequencyFigure>> {
    let mut out = vec![FrequencyFigure::Mse(fig4()?)];
    for family in &mse_families() {
        out.push(FrequencyFigure::Mse(mse_family(family)?));
    }
    out.push(FrequencyFigure::Bode(compensated_bode(Controller::Iadrc)?));
    out.push(FrequencyFigure::Bode(compensated_bode(Controller::Ifadrc)?));
    out.push(FrequencyFigure::Bode(controller_gain()?));
    Ok(out)
}

/// Metrics of one curve of a time-domain figure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CurveMetrics {
    /// Figure id.
    pub figure: String,
    /// Curve label (`"<panel title>: <curve label>"`).
    pub label: String,
    /// What the curve is (for lookups; not written to report.json).
    #[serde(skip)]
    pub key: CurveKey,
    /// Its step-response metrics.
    pub metrics: Metrics,
    /// Simulator notes.
    pub notes: Vec<String>,
}

/// One simulated curve, with the continuous loop on the same instants where asked.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeCurveData {
    /// Legend label.
    pub label: String,
    /// Sample instants (s).
    pub t: Vec<f64>,
    /// Sampled output.
    pub y: Vec<f64>,
    /// Continuous closed loop at `t`.
    pub continuous: Option<Vec<f64>>,
}

/// A computed panel.
#[derive(Debug, Clone, PartialEq)]
pub struct TimePanelData {
    /// Title.
    pub title: String,
    /// Curves.
    pub curves: Vec<TimeCurveData>,
}

/// A computed time figure and the metrics of its curves.
#[derive(Debug, Clone, PartialEq)]
pub struct TimeFigureData {
    /// Figure id.
    pub id: &'static str,
    /// Caption.
    pub caption: String,
    /// Panels.
    pub panels: Vec<TimePanelData>,
    /// One entry per curve, in order.
    pub metrics: Vec<CurveMetrics>,
}

/// Simulate every curve of `fig`.
pub fn time_figure(fig: &TimeFigure) -> Result<TimeFigureData> {
    let mut metrics = Vec::new();
    let mut panels = Vec::new();
    for panel in &fig.panels {
        let mut curves = Vec::new();
        for curve in &panel.curves {
            let cfg = &curve.config;
            let r = simulate(cfg)?;
            metrics.push(CurveMetrics {
                figure: fig.id.into(),
                label: format!("{}: {}", panel.title, curve.label),
                key: curve.key,
                metrics: r.metrics.clone(),
                notes: r.notes.clone(),
            });
            let continuous = if fig.with_continuous {
                Some(continuous_step(
                    cfg.controller,
                    cfg.mu,
                    &cfg.params,
                    cfg.reference,
                    &r.t,
                )?)
            } else {
                None
            };
            curves.push(TimeCurveData {
                label: curve.label.clone(),
                t: r.t,
                y: r.y,
                continuous,
            });
        }
        panels.push(TimePanelData {
            title: panel.title.clone(),
            curves,
        });
    }
    Ok(TimeFigureData {
        id: fig.id,
        caption: fig.caption.clone(),
        panels,
        metrics,
    })
}

/// Fig. 11-14, computed.
pub fn time_figure_data() -> Result<Vec<TimeFigureData>> {
    time_figures().iter().map(time_figure).collect()
}

/// The roots of one loop at the paper's parameters (Fig. 10).
pub fn paper_roots() -> Result<Vec<(Controller, StabilityReport)>> {
    let order = Order::from_fraction(4, 5)?;
    Controller::ALL
        .iter()
        .map(|&c| Ok((c, analyze(c, order, &Params::paper())?)))
        .collect()
}

/// Gains of the root locus: 1 to 1e4, log-spaced.
pub const LOCUS_GAINS: usize = 121;

/// One loop's root locus over `K` (Fig. 10 as a locus).
#[derive(Debug, Clone, PartialEq)]
pub struct Locus {
    /// Controller.
    pub controller: Controller,
    /// The gains.
    pub gains: Vec<f64>,
    /// Per gain: the margin (NaN when undefined) and the roots `(re, im)` in `w`.
    pub points: Vec<(f64, Vec<(f64, f64)>)>,
    /// The Section V roots (K = 150).
    pub paper: Vec<(f64, f64)>,
}

/// The root loci of the three loops over `K = 1..1e4` (omega_o = 400, mu = 4/5).
pub fn root_loci() -> Result<Vec<Locus>> {
    let order = Order::from_fraction(4, 5)?;
    let gains = log_space(1.0, 1e4, LOCUS_GAINS);
    Controller::ALL
        .iter()
        .map(|&c| {
            let cp = CharPoly::derive(c, order);
            let mut points = Vec::with_capacity(gains.len());
            for &k in &gains {
                let mut p = Params::paper();
                p.k = k;
                let rep = analyze_with(&cp, &p, Method::Companion)?;
                let roots = rep.roots.iter().map(|r| (r.re, r.im)).collect();
                points.push((rep.margin.unwrap_or(f64::NAN), roots));
            }
            let paper = analyze(c, order, &Params::paper())?;
            Ok(Locus {
                controller: c,
                gains: gains.clone(),
                points,
                paper: paper.roots.iter().map(|r| (r.re, r.im)).collect(),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fig4_columns_and_bode_reference() {
        let f = fig4().unwrap();
        let cols: Vec<&str> = f.curves.iter().map(|c| c.column.as_str()).collect();
        assert_eq!(
            cols,
            ["e_io", "e_ifo", "e_fo_vs_integrator", "e_fo_vs_fractional"]
        );
        assert!(f.curves.iter().all(|c| c.y.len() == f.omega.len()));
        let b = compensated_bode(Controller::Ifadrc).unwrap();
        assert_eq!(b.id, "fig9");
        // The reference curve is exactly 1/s: -20 dB per decade, -90 degrees.
        let ideal = &b.curves[1];
        assert!((ideal.db[0] - 40.0).abs() < 1e-12 && ideal.deg.iter().all(|d| *d == -90.0));
    }
}
