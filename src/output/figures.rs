//! The paper's figures as data (CSV) and pictures (PNG, SVG): an edge module over the analyses.

use crate::analysis::frequency::{mismatch, response, Grid, Object, Target};
use crate::analysis::stability::analyze;
use crate::error::{Error, Result};
use crate::math::order::Order;
use crate::model::CharPoly;
use crate::model::Controller;
use crate::model::Params;
use crate::output::plot::{write_csv, Drawable, Figure, Panel, Series, Style};
use serde::Serialize;
use std::path::Path;

/// One written figure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FigureFiles {
    /// Short id (`"fig4"`).
    pub id: String,
    /// Caption, with the parameters used.
    pub caption: String,
    /// File names (relative to the output directory).
    pub csv: String,
    /// PNG file name.
    pub png: String,
    /// SVG file name.
    pub svg: String,
}

/// The frequency grid of the figures: 1e-2 to 1e6 rad/s, 50 points per decade.
pub fn figure_grid() -> Vec<f64> {
    Grid::Log {
        lo: 1e-2,
        hi: 1e6,
        n: 401,
    }
    .points()
}

fn write_figure(
    dir: &Path,
    id: &str,
    caption: &str,
    figure: &Figure,
    header: &[&str],
    columns: &[&[f64]],
) -> Result<FigureFiles> {
    std::fs::create_dir_all(dir).map_err(|e| Error::Io {
        path: dir.display().to_string(),
        reason: e.to_string(),
    })?;
    let files = FigureFiles {
        id: id.into(),
        caption: caption.into(),
        csv: format!("{id}.csv"),
        png: format!("{id}.png"),
        svg: format!("{id}.svg"),
    };
    write_csv(&dir.join(&files.csv), header, columns)?;
    figure.write_png(&dir.join(&files.png))?;
    figure.write_svg(&dir.join(&files.svg))?;
    Ok(files)
}

/// Parameters of Fig. 4-9 (the paper gives a0 = 10, omega_o = 1600; K does not enter G_o).
fn fig_params(a0: f64, omega_o: f64) -> Params {
    Params::with_omega_o(a0, 1.0, 1.0, 150.0, omega_o)
}

fn mse_panel(title: &str) -> Panel {
    Panel {
        title: title.into(),
        x_label: "omega (rad/s)".into(),
        y_label: "e = |Delta|^2".into(),
        log_x: true,
        log_y: true,
        series: vec![],
    }
}

/// A family of MSE curves for IADRC and IFADRC over one varied parameter.
fn mse_family(
    dir: &Path,
    id: &str,
    caption: &str,
    cases: &[(String, f64, f64, f64)],
) -> Result<FigureFiles> {
    let omega = figure_grid();
    let mut panel = mse_panel(caption);
    let mut header = vec!["omega".to_string()];
    let mut columns: Vec<Vec<f64>> = vec![omega.clone()];
    for (label, mu, a0, omega_o) in cases {
        let p = fig_params(*a0, *omega_o);
        for (c, name) in [(Controller::Iadrc, "e_io"), (Controller::Ifadrc, "e_ifo")] {
            let m = mismatch(c, *mu, &p, &omega, Target::Integrator)?;
            let series_name = if label.is_empty() {
                name.to_string()
            } else {
                format!("{name}, {label}")
            };
            header.push(series_name.replace(", ", "_").replace(' ', ""));
            panel.series.push(if c == Controller::Iadrc {
                Series::new(series_name, omega.clone(), m.mse.clone())
            } else {
                Series::dashed(series_name, omega.clone(), m.mse.clone())
            });
            columns.push(m.mse);
        }
    }
    let fig = Figure {
        panels: vec![panel],
        width: 1000,
        height: 650,
    };
    let header: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
    let cols: Vec<&[f64]> = columns.iter().map(|c| c.as_slice()).collect();
    write_figure(dir, id, caption, &fig, &header, &cols)
}

/// A Bode figure being assembled: magnitude and phase panels and the CSV columns behind them.
struct BodeFigure {
    omega: Vec<f64>,
    mag: Panel,
    phase: Panel,
    header: Vec<String>,
    columns: Vec<Vec<f64>>,
}

impl BodeFigure {
    fn new(title: &str, magnitude_label: &str) -> BodeFigure {
        let omega = figure_grid();
        let panel = |title: &str, y_label: &str| Panel {
            title: title.into(),
            x_label: "omega (rad/s)".into(),
            y_label: y_label.into(),
            log_x: true,
            ..Panel::default()
        };
        BodeFigure {
            mag: panel(title, magnitude_label),
            phase: panel("", "phase (deg)"),
            header: vec!["omega".into()],
            columns: vec![omega.clone()],
            omega,
        }
    }

    /// One curve in both panels, with columns `<column>_db` and `<column>_deg`.
    fn add(&mut self, label: &str, column: &str, db: Vec<f64>, deg: Vec<f64>, dashed: bool) {
        let series = if dashed { Series::dashed } else { Series::new };
        self.mag
            .series
            .push(series(label, self.omega.clone(), db.clone()));
        self.phase
            .series
            .push(series(label, self.omega.clone(), deg.clone()));
        self.header.push(format!("{column}_db"));
        self.header.push(format!("{column}_deg"));
        self.columns.push(db);
        self.columns.push(deg);
    }

    fn write(self, dir: &Path, id: &str, caption: &str) -> Result<FigureFiles> {
        let fig = Figure {
            panels: vec![self.mag, self.phase],
            width: 1000,
            height: 900,
        };
        let header: Vec<&str> = self.header.iter().map(|s| s.as_str()).collect();
        let cols: Vec<&[f64]> = self.columns.iter().map(|c| c.as_slice()).collect();
        write_figure(dir, id, caption, &fig, &header, &cols)
    }
}

fn bode(
    dir: &Path,
    id: &str,
    caption: &str,
    controller: Controller,
    name: &str,
    mus: &[f64],
) -> Result<FigureFiles> {
    let mut fig = BodeFigure::new(caption, "magnitude (dB)");
    let p = fig_params(10.0, 1600.0);
    for &mu in mus {
        let r = response(controller, Object::Compensated, mu, &p, &fig.omega)?;
        fig.add(
            &format!("{name}, mu = {mu}"),
            &format!("{name}_mu{mu}"),
            r.magnitude_db,
            r.phase_deg,
            false,
        );
    }
    let ideal_db: Vec<f64> = fig.omega.iter().map(|w| -20.0 * w.log10()).collect();
    let ideal_deg = vec![-90.0; fig.omega.len()];
    fig.add("1/s", "integrator", ideal_db, ideal_deg, true);
    fig.write(dir, id, caption)
}

/// Not in the paper: the feedback controller `U/Y` of the three loops at the paper's parameters,
/// with the Nyquist frequency of 8 kHz sampling. The IFADRC's does not roll off (`-> beta1/b`).
fn controller_gain_figure(dir: &Path) -> Result<FigureFiles> {
    let mut fig = BodeFigure::new(
        "Feedback controller U/Y (paper, Section V): magnitude",
        "|U/Y| (dB)",
    );
    for c in Controller::ALL {
        let r = response(c, Object::Feedback, 0.8, &Params::paper(), &fig.omega)?;
        fig.add(
            &c.name().to_uppercase(),
            c.name(),
            r.magnitude_db,
            r.phase_deg,
            false,
        );
    }
    let nyquist = std::f64::consts::PI * 8000.0;
    let (lo, hi) = fig
        .mag
        .series
        .iter()
        .flat_map(|s| s.y.iter().copied())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
    // A marker line only: drawn, not part of the CSV.
    fig.mag.series.push(Series::dashed(
        "Nyquist, 8 kHz",
        vec![nyquist, nyquist],
        vec![lo, hi],
    ));
    fig.write(
        dir,
        "controller_gain",
        "Not in the paper: the feedback controller U/Y of the three loops (mu = 0.8, a0 = 10, b0 = b = 1, K = 150, omega_o = 400; dashed: the Nyquist frequency of 8 kHz sampling). The IADRC rolls off as 1/omega, the FADRC as 1/omega^mu; the IFADRC tends to -beta1/b = -800",
    )
}

/// Fig. 4-9: MSE families and Bode diagrams of the compensated objects, and the feedback
/// controllers' gain (`controller_gain`, not in the paper).
pub fn frequency_figures(dir: &Path) -> Result<Vec<FigureFiles>> {
    let mut out = Vec::new();
    // Fig. 4, plus the FADRC against 1/s and against its own target 1/s^mu.
    {
        let omega = figure_grid();
        let p = fig_params(10.0, 1600.0);
        let caption = "Fig. 4: MSE e = |Delta|^2 for a0 = 10, omega_o = 1600, mu = 0.6";
        let mut panel = mse_panel(caption);
        let mut columns = vec![omega.clone()];
        let curves = [
            (
                "e_io (IADRC vs 1/s)",
                Controller::Iadrc,
                Target::Integrator,
                Style::Solid,
            ),
            (
                "e_ifo (IFADRC vs 1/s)",
                Controller::Ifadrc,
                Target::Integrator,
                Style::Dashed,
            ),
            (
                "e_fo (FADRC vs 1/s)",
                Controller::Fadrc,
                Target::Integrator,
                Style::Solid,
            ),
            (
                "e_fo (FADRC vs 1/s^mu)",
                Controller::Fadrc,
                Target::FractionalIntegrator,
                Style::Dashed,
            ),
        ];
        for (name, c, t, style) in curves {
            let m = mismatch(c, 0.6, &p, &omega, t)?;
            panel.series.push(Series {
                name: name.into(),
                x: omega.clone(),
                y: m.mse.clone(),
                style,
            });
            columns.push(m.mse);
        }
        let fig = Figure {
            panels: vec![panel],
            width: 1000,
            height: 650,
        };
        let cols: Vec<&[f64]> = columns.iter().map(|c| c.as_slice()).collect();
        out.push(write_figure(
            dir,
            "fig4",
            caption,
            &fig,
            &[
                "omega",
                "e_io",
                "e_ifo",
                "e_fo_vs_integrator",
                "e_fo_vs_fractional",
            ],
            &cols,
        )?);
    }
    let mus: Vec<(String, f64, f64, f64)> = [0.2, 0.4, 0.6, 0.8]
        .iter()
        .map(|&m| (format!("mu = {m}"), m, 10.0, 1600.0))
        .collect();
    out.push(mse_family(
        dir,
        "fig5",
        "Fig. 5: MSE under different mu (a0 = 10, omega_o = 1600)",
        &mus,
    )?);
    let a0s: Vec<(String, f64, f64, f64)> = [1.0, 10.0, 100.0]
        .iter()
        .map(|&a| (format!("a0 = {a}"), 0.6, a, 1600.0))
        .collect();
    out.push(mse_family(
        dir,
        "fig6",
        "Fig. 6: MSE under different a0 (mu = 0.6, omega_o = 1600)",
        &a0s,
    )?);
    let oms: Vec<(String, f64, f64, f64)> = [400.0, 800.0, 1600.0, 3200.0]
        .iter()
        .map(|&o| (format!("omega_o = {o}"), 0.6, 10.0, o))
        .collect();
    out.push(mse_family(
        dir,
        "fig7",
        "Fig. 7: MSE under different omega_o (mu = 0.6, a0 = 10)",
        &oms,
    )?);
    out.push(bode(
        dir,
        "fig8",
        "Fig. 8: Bode diagram of G_io (a0 = 10, omega_o = 1600) against 1/s",
        Controller::Iadrc,
        "G_io",
        &[0.6],
    )?);
    out.push(bode(
        dir,
        "fig9",
        "Fig. 9: Bode diagram of G_ifo (a0 = 10, omega_o = 1600) against 1/s",
        Controller::Ifadrc,
        "G_ifo",
        &[0.9],
    )?);
    out.push(controller_gain_figure(dir)?);
    Ok(out)
}

/// Most cells per axis drawn in a stability map.
pub const MAX_MAP_CELLS: usize = 300;

/// Stability maps of a two-axis sweep: the margin as a colour map with the stability boundary,
/// one map per controller, and an overlay of all boundaries. `csv` is the sweep table.
pub fn sweep_maps(
    spec: &crate::sweep::SweepSpec,
    csv: &str,
    dir: &Path,
) -> Result<Vec<FigureFiles>> {
    use crate::output::plot::{Drawable, HeatMap};
    if spec.axes.len() != 2 {
        return Err(Error::invalid(
            "axis",
            spec.axes.len(),
            "exactly two axes for a stability map",
        ));
    }
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let col = |name: &str| {
        header.iter().position(|h| *h == name).ok_or_else(|| {
            Error::invalid(
                "outputs",
                name,
                "verdict and margin among the sweep outputs for a map",
            )
        })
    };
    let (ci, vi, mi) = (col("controller")?, col("verdict")?, col("margin")?);
    let ys_all = spec.axes[0].values()?;
    let xs_all = spec.axes[1].values()?;
    let n = xs_all.len() * ys_all.len();
    // Pictures show at most MAX_MAP_CELLS per axis (every k-th row/column); the CSV has all.
    let (sx, sy) = (
        xs_all.len().div_ceil(MAX_MAP_CELLS),
        ys_all.len().div_ceil(MAX_MAP_CELLS),
    );
    let xs: Vec<f64> = xs_all.iter().copied().step_by(sx).collect();
    let ys: Vec<f64> = ys_all.iter().copied().step_by(sy).collect();
    let (nx_all, ny_all) = (xs_all.len(), ys_all.len());
    let pick = |block: &[Vec<&str>], col: usize| -> Vec<String> {
        (0..ny_all)
            .step_by(sy)
            .flat_map(|iy| (0..nx_all).step_by(sx).map(move |ix| iy * nx_all + ix))
            .map(|i| block[i][col].to_string())
            .collect()
    };
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    std::fs::create_dir_all(dir).map_err(|e| Error::Io {
        path: dir.display().to_string(),
        reason: e.to_string(),
    })?;
    let mut out = Vec::new();
    let mut overlay = Vec::new();
    let (xname, yname) = (spec.axes[1].param.name(), spec.axes[0].param.name());
    for (k, c) in spec.controllers.iter().enumerate() {
        let block = rows
            .get(k * n..(k + 1) * n)
            .ok_or_else(|| Error::Numerical("sweep table shorter than its spec".into()))?;
        if block.iter().any(|r| r[ci] != c.name()) {
            return Err(Error::Numerical("sweep table rows out of order".into()));
        }
        let z: Vec<Option<f64>> = pick(block, mi)
            .iter()
            .map(|v| v.parse::<f64>().ok())
            .collect();
        let stable: Vec<bool> = pick(block, vi).iter().map(|v| v == "stable").collect();
        let scale = z.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        let title = format!(
            "{}: stability margin min|arg w| - pi/(2q) over {yname} and {xname}",
            c.name().to_uppercase()
        );
        let map = HeatMap {
            title: title.clone(),
            x_label: xname.into(),
            y_label: yname.into(),
            log_x: spec.axes[1].is_log(),
            log_y: spec.axes[0].is_log(),
            x: xs.clone(),
            y: ys.clone(),
            z,
            scale,
            z_label: "margin (rad)".into(),
            boundaries: vec![("stability boundary".into(), stable.clone())],
            width: 1000,
            height: 750,
        };
        let id = format!("map_{}", c.name());
        map.write_png(&dir.join(format!("{id}.png")))?;
        map.write_svg(&dir.join(format!("{id}.svg")))?;
        out.push(FigureFiles {
            id: id.clone(),
            caption: format!("{title} (blue: stable, red: unstable, black: boundary)"),
            csv: "sweep.csv".into(),
            png: format!("{id}.png"),
            svg: format!("{id}.svg"),
        });
        overlay.push((c.name().to_uppercase(), stable));
    }
    let title = format!("Stability boundaries over {yname} and {xname}");
    let map = HeatMap {
        title: title.clone(),
        x_label: xname.into(),
        y_label: yname.into(),
        log_x: spec.axes[1].is_log(),
        log_y: spec.axes[0].is_log(),
        x: xs,
        y: ys,
        boundaries: overlay,
        width: 900,
        height: 750,
        ..HeatMap::default()
    };
    map.write_png(&dir.join("map_boundaries.png"))?;
    map.write_svg(&dir.join("map_boundaries.svg"))?;
    out.push(FigureFiles {
        id: "map_boundaries".into(),
        caption: title,
        csv: "sweep.csv".into(),
        png: "map_boundaries.png".into(),
        svg: "map_boundaries.svg".into(),
    });
    Ok(out)
}

/// Metrics of one curve of a time-domain figure.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CurveMetrics {
    /// Figure id.
    pub figure: String,
    /// Curve label.
    pub label: String,
    /// Its step-response metrics.
    pub metrics: crate::analysis::simulate::Metrics,
    /// Simulator notes.
    pub notes: Vec<String>,
}

fn time_figure(
    dir: &Path,
    id: &str,
    caption: &str,
    panels: Vec<(String, Vec<(String, crate::analysis::simulate::SimConfig)>)>,
    with_continuous: bool,
    metrics_out: &mut Vec<CurveMetrics>,
) -> Result<FigureFiles> {
    use crate::analysis::simulate::{continuous_step, simulate};
    let mut header = vec!["t".to_string()];
    let mut columns: Vec<Vec<f64>> = Vec::new();
    let mut figure_panels = Vec::new();
    for (title, curves) in panels {
        let mut panel = Panel {
            title: title.clone(),
            x_label: "t (s)".into(),
            y_label: "y".into(),
            ..Panel::default()
        };
        for (label, cfg) in curves {
            let r = simulate(&cfg)?;
            if columns.is_empty() {
                columns.push(r.t.clone());
            }
            header.push(format!("{title}: {label}").replace(',', ";"));
            panel.series.push(Series::new(
                label.clone(),
                r.t.clone(),
                r.y.iter().map(|y| y.clamp(-10.0, 10.0)).collect(),
            ));
            columns.push(r.y.clone());
            metrics_out.push(CurveMetrics {
                figure: id.into(),
                label: format!("{title}: {label}"),
                metrics: r.metrics.clone(),
                notes: r.notes.clone(),
            });
            if with_continuous {
                let ts: Vec<f64> = r.t.clone();
                let yc = continuous_step(cfg.controller, cfg.mu, &cfg.params, cfg.reference, &ts)?;
                header.push(format!("{title}: {label} (continuous)").replace(',', ";"));
                panel.series.push(Series::dashed(
                    format!("{label} (continuous)"),
                    ts,
                    yc.clone(),
                ));
                columns.push(yc);
            }
        }
        figure_panels.push(panel);
    }
    let height = 520 * figure_panels.len() as u32;
    let fig = Figure {
        panels: figure_panels,
        width: 1000,
        height,
    };
    let header: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
    let cols: Vec<&[f64]> = columns.iter().map(|c| c.as_slice()).collect();
    write_figure(dir, id, caption, &fig, &header, &cols)
}

/// Fig. 11-14: step responses at 8 kHz (Grünwald–Letnikov unless stated), and the paper's CFE
/// order 5 variant of Fig. 11. Returns the figures and the metrics of every curve.
pub fn time_figures(dir: &Path) -> Result<(Vec<FigureFiles>, Vec<CurveMetrics>)> {
    use crate::analysis::simulate::SimConfig;
    use crate::math::fractional::FracMethod;
    let mut metrics = Vec::new();
    let mut out = Vec::new();
    let three = |method: FracMethod| -> Vec<(String, SimConfig)> {
        Controller::ALL
            .iter()
            .map(|&c| {
                let mut cfg = SimConfig::paper(c);
                cfg.method = method;
                (c.name().to_uppercase(), cfg)
            })
            .collect()
    };
    out.push(time_figure(
        dir,
        "fig11",
        "Fig. 11: step responses, K = 150, omega_o = 400, 1/(s^0.8 + 10), 8 kHz, Grünwald–Letnikov (dashed: continuous loop)",
        vec![("three controllers (GL, 8 kHz)".into(), three(FracMethod::Gl))],
        true,
        &mut metrics,
    )?);
    out.push(time_figure(
        dir,
        "fig11_cfe5",
        "Fig. 11 with the paper's 'discrete order 5': CFE of the Tustin operator, order 5, 8 kHz",
        vec![(
            "three controllers (CFE order 5, 8 kHz)".into(),
            three(FracMethod::Cfe { order: 5 }),
        )],
        false,
        &mut metrics,
    )?);
    for (id, c) in [
        ("fig12", Controller::Iadrc),
        ("fig13", Controller::Fadrc),
        ("fig14", Controller::Ifadrc),
    ] {
        let plant_gain: Vec<(String, SimConfig)> = [0.5, 1.0, 2.0]
            .iter()
            .map(|&g| {
                let mut cfg = SimConfig::paper(c);
                cfg.params.b0 = g;
                (format!("b0 = {g} (b = 1)"), cfg)
            })
            .collect();
        let gain_k: Vec<(String, SimConfig)> = [75.0, 150.0, 300.0]
            .iter()
            .map(|&k| {
                let mut cfg = SimConfig::paper(c);
                cfg.params.k = k;
                (format!("K = {k} (b = b0 = 1)"), cfg)
            })
            .collect();
        out.push(time_figure(
            dir,
            id,
            &format!(
                "{}: {} step responses with loop gain variation (two readings)",
                &id.replace("fig", "Fig. "),
                c.name().to_uppercase()
            ),
            vec![
                (
                    format!("{}: plant gain b0 varied, b held", c.name().to_uppercase()),
                    plant_gain,
                ),
                (
                    format!(
                        "{}: controller gain K varied, b = b0",
                        c.name().to_uppercase()
                    ),
                    gain_k,
                ),
            ],
            false,
            &mut metrics,
        )?);
    }
    Ok((out, metrics))
}

/// One line of the sampled-vs-continuous convergence table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConvergenceRow {
    /// Controller.
    pub controller: Controller,
    /// Sampling rates (Hz).
    pub fs: Vec<f64>,
    /// `max |y_sampled - y_continuous|` over the common 2 kHz instants of `(0, t_end]`.
    pub gap: Vec<f64>,
    /// Observed orders `log2(gap_k / gap_(k+1))` (1 for explicit Euler and Grünwald–Letnikov).
    pub order: Vec<f64>,
}

/// Sampled loops (GL) at 8, 16, 32 kHz against the continuous closed loop over 40 ms.
pub fn convergence_table() -> Result<Vec<ConvergenceRow>> {
    use crate::analysis::simulate::{continuous_step, simulate, SimConfig};
    let rates = [8000.0, 16000.0, 32000.0];
    let mut rows = Vec::new();
    for c in Controller::ALL {
        let mut gap = Vec::new();
        for &fs in &rates {
            let mut cfg = SimConfig::paper(c);
            cfg.fs = fs;
            cfg.t_end = 0.04;
            let r = simulate(&cfg)?;
            let stride = (fs / 2000.0) as usize;
            let idx: Vec<usize> = (1..r.t.len()).step_by(stride).collect();
            let ts: Vec<f64> = idx.iter().map(|&i| r.t[i]).collect();
            let yc = continuous_step(c, cfg.mu, &cfg.params, 1.0, &ts)?;
            gap.push(
                idx.iter()
                    .zip(&yc)
                    .map(|(&i, y)| (r.y[i] - y).abs())
                    .fold(0.0, f64::max),
            );
        }
        let order = gap.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
        rows.push(ConvergenceRow {
            controller: c,
            fs: rates.to_vec(),
            gap,
            order,
        });
    }
    Ok(rows)
}

/// One line of the verdict-vs-simulation table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BehaviourRow {
    /// Controller.
    pub controller: Controller,
    /// Parameters, in words.
    pub case: String,
    /// Plant order.
    pub mu: f64,
    /// Loop parameters.
    pub params: Params,
    /// Verdict of the stability analysis.
    pub verdict: crate::analysis::stability::Verdict,
    /// Margin (rad).
    pub margin: Option<f64>,
    /// `max |y - v|` over 50-60 % and 90-100 % of the 4 s horizon at 32 kHz and at 8 kHz.
    pub envelope_32k: (f64, f64),
    /// The same at 8 kHz.
    pub envelope_8k: (f64, f64),
    /// Agreement: stable and decaying, or unstable and growing, at 32 kHz.
    pub agrees: bool,
    /// Sampling finding: the 8 kHz loop behaves differently from the continuous verdict.
    pub sampling_finding: bool,
}

/// Stable, unstable and near-boundary loops: verdict against simulated behaviour.
pub fn behaviour_table() -> Result<Vec<BehaviourRow>> {
    use crate::analysis::simulate::{simulate, SimConfig};
    use crate::analysis::stability::{analyze, Verdict};
    let cases: [(Controller, f64, Params, &str); 7] = [
        (Controller::Ifadrc, 0.8, Params::paper(), "paper, Section V"),
        (
            Controller::Iadrc,
            0.6,
            Params::with_omega_o(-10.0, 1.0, 10.0, 150.0, 20.0),
            "a0 = -10, b = 10, omega_o = 20, mu = 0.6",
        ),
        (
            Controller::Fadrc,
            0.6,
            Params::with_omega_o(-10.0, 1.0, 10.0, 150.0, 20.0),
            "a0 = -10, b = 10, omega_o = 20, mu = 0.6 (near boundary)",
        ),
        (
            Controller::Ifadrc,
            0.8,
            Params::with_omega_o(-10.0, 1.0, 3.0, 150.0, 20.0),
            "a0 = -10, b = 3, omega_o = 20 (b_crit = 4.05)",
        ),
        (
            Controller::Ifadrc,
            0.8,
            Params::with_omega_o(-10.0, 1.0, 6.0, 150.0, 20.0),
            "a0 = -10, b = 6, omega_o = 20 (b_crit = 4.05)",
        ),
        (
            Controller::Iadrc,
            0.8,
            Params::with_omega_o(10.0, 1.0, 1.0, 150.0, 6000.0),
            "paper plant, omega_o = 6000 (omega_o T = 0.75 at 8 kHz)",
        ),
        (
            Controller::Ifadrc,
            0.8,
            Params::with_omega_o(10.0, 1.0, 1.0, 150.0, 1600.0),
            "paper plant, omega_o = 1600 (omega_o T = 0.2 at 8 kHz)",
        ),
    ];
    use rayon::prelude::*;
    // Cases are independent: simulate them in parallel (collect keeps their order).
    cases
        .into_par_iter()
        .map(|(c, mu, p, case)| -> Result<BehaviourRow> {
            let rep = analyze(c, Order::from_f64(mu, 100)?, &p)?;
            let envelope = |fs: f64| -> Result<(f64, f64)> {
                let mut cfg = SimConfig::paper(c);
                cfg.mu = mu;
                cfg.params = p;
                cfg.fs = fs;
                cfg.t_end = 4.0;
                let r = simulate(&cfg)?;
                let n = r.y.len();
                let w = |a: usize, b: usize| {
                    r.y[n * a / 10..n * b / 10]
                        .iter()
                        .fold(0.0f64, |m, y| m.max((y - 1.0).abs()))
                };
                Ok((w(5, 6), w(9, 10)))
            };
            let (e32, e8) = (envelope(32000.0)?, envelope(8000.0)?);
            let growing = |e: (f64, f64)| !e.1.is_finite() || e.1 > 1.5 * e.0;
            let decaying = |e: (f64, f64)| e.1.is_finite() && e.1 < 0.05 && e.1 <= e.0 + 1e-3;
            let agrees = match rep.verdict {
                Verdict::Stable => decaying(e32),
                Verdict::Unstable => growing(e32),
                Verdict::Marginal => true,
            };
            let sampling_finding = match rep.verdict {
                Verdict::Stable => !decaying(e8),
                Verdict::Unstable => !growing(e8),
                Verdict::Marginal => false,
            };
            Ok(BehaviourRow {
                controller: c,
                case: case.into(),
                mu,
                params: p,
                verdict: rep.verdict,
                margin: rep.margin,
                envelope_32k: e32,
                envelope_8k: e8,
                agrees,
                sampling_finding,
            })
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Fig. 10: roots at the paper's parameters and the root locus over K.
// ---------------------------------------------------------------------------------------------

/// Fig. 10 twice: the roots in `w` of the three loops at the paper's parameters with the sector
/// (`fig10`), and the root locus over `K` with the margin against `K` (`fig10_locus`).
pub fn root_figures(dir: &Path) -> Result<Vec<FigureFiles>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    Ok(vec![paper_root_plot(dir)?, root_locus(dir)?])
}

fn paper_root_plot(dir: &Path) -> Result<FigureFiles> {
    let order = Order::from_fraction(4, 5)?;
    let params = Params::paper();
    let mut csv = String::from("controller,re_w,im_w,abs_arg_w,margin_rad,error_bound\n");
    let mut plane = Panel {
        title: "Fig. 10: roots of the characteristic polynomials in w = s^(1/5) (paper, Section V)"
            .into(),
        x_label: "Re w".into(),
        y_label: "Im w".into(),
        ..Panel::default()
    };
    let mut angle = Panel {
        title: "|arg w| against |w|: stable above pi/(2q) = 0.314 rad".into(),
        x_label: "|w|".into(),
        y_label: "|arg w| (rad)".into(),
        log_x: true,
        ..Panel::default()
    };
    let mut radius: f64 = 0.0;
    let mut modulus = (f64::INFINITY, 0.0f64);
    for c in Controller::ALL {
        let rep = analyze(c, order, &params)?;
        let label = c.name().to_uppercase();
        for r in &rep.roots {
            csv.push_str(&format!(
                "{},{},{},{},{},{}\n",
                c.name(),
                r.re,
                r.im,
                r.abs_arg,
                r.abs_arg - rep.threshold,
                r.error_bound
            ));
            let m = r.re.hypot(r.im);
            radius = radius.max(m);
            modulus = (modulus.0.min(m), modulus.1.max(m));
        }
        plane.series.push(Series::markers(
            label.clone(),
            rep.roots.iter().map(|r| r.re).collect(),
            rep.roots.iter().map(|r| r.im).collect(),
        ));
        angle.series.push(Series::markers(
            label,
            rep.roots.iter().map(|r| r.re.hypot(r.im)).collect(),
            rep.roots.iter().map(|r| r.abs_arg).collect(),
        ));
    }
    let threshold = order.sector_threshold();
    let reach = 1.1 * radius;
    for (name, phi) in [
        ("sector boundary |arg w| = pi/(2q)", threshold),
        ("principal sheet |arg w| = pi/q", 2.0 * threshold),
    ] {
        let (x, y) = (phi.cos() * reach, phi.sin() * reach);
        plane
            .series
            .push(Series::dashed(name, vec![x, 0.0, x], vec![y, 0.0, -y]));
    }
    angle.series.push(Series::dashed(
        "pi/(2q)",
        vec![modulus.0 * 0.9, modulus.1 * 1.1],
        vec![threshold; 2],
    ));
    let fig = Figure {
        panels: vec![plane, angle],
        width: 1000,
        height: 1300,
    };
    fig.write_png(&dir.join("fig10.png"))?;
    fig.write_svg(&dir.join("fig10.svg"))?;
    crate::sweep::write_atomic(&dir.join("fig10.csv"), &csv)?;
    Ok(FigureFiles {
            id: "fig10".into(),
            caption: "Fig. 10: roots in w of the three loops at the paper's parameters (mu = 4/5, a0 = 10, b0 = b = 1, K = 150, omega_o = 400) with the sector |arg w| = pi/10".into(),
            csv: "fig10.csv".into(),
            png: "fig10.png".into(),
            svg: "fig10.svg".into(),
        })
}

/// Gains of the root locus: 1 to 1e4, log-spaced.
const LOCUS_GAINS: usize = 121;

/// Fig. 10 as the paper titles it, a root locus: the roots in `w` of each loop as `K` runs over
/// 1..1e4 (omega_o = 400, the rest as in Section V), and the margin against `K`.
fn root_locus(dir: &Path) -> Result<FigureFiles> {
    let order = Order::from_fraction(4, 5)?;
    let threshold = order.sector_threshold();
    let gains = crate::math::grid::log_space(1.0, 1e4, LOCUS_GAINS);
    let mut csv = String::from("controller,K,re_w,im_w,margin_rad\n");
    let mut panels = Vec::new();
    let mut margin_panel = Panel {
        title: "Stability margin min |arg w| - pi/(2q) against K (omega_o = 400)".into(),
        x_label: "K".into(),
        y_label: "margin (rad)".into(),
        log_x: true,
        ..Panel::default()
    };
    for c in Controller::ALL {
        let cp = CharPoly::derive(c, order);
        let (mut re, mut im, mut margins) = (Vec::new(), Vec::new(), Vec::new());
        let mut radius: f64 = 0.0;
        for &k in &gains {
            let mut p = Params::paper();
            p.k = k;
            let rep = crate::analysis::stability::analyze_with(
                &cp,
                &p,
                crate::math::roots::Method::Companion,
            )?;
            let margin = rep.margin.unwrap_or(f64::NAN);
            margins.push(margin);
            for r in &rep.roots {
                csv.push_str(&format!("{},{k},{},{},{margin}\n", c.name(), r.re, r.im));
                re.push(r.re);
                im.push(r.im);
                radius = radius.max(r.re.hypot(r.im));
            }
        }
        let mut panel = Panel {
            title: format!(
                "{}: roots in w for K = 1..1e4 (omega_o = 400, mu = 4/5)",
                c.name().to_uppercase()
            ),
            x_label: "Re w".into(),
            y_label: "Im w".into(),
            ..Panel::default()
        };
        panel
            .series
            .push(Series::markers("roots, K = 1..1e4", re, im));
        let paper = analyze(c, order, &Params::paper())?;
        panel.series.push(Series::markers(
            "K = 150 (Section V)",
            paper.roots.iter().map(|r| r.re).collect(),
            paper.roots.iter().map(|r| r.im).collect(),
        ));
        let (x, y) = (threshold.cos() * radius, threshold.sin() * radius);
        panel.series.push(Series::dashed(
            "sector boundary |arg w| = pi/(2q)",
            vec![x, 0.0, x],
            vec![y, 0.0, -y],
        ));
        panels.push(panel);
        margin_panel
            .series
            .push(Series::new(c.name().to_uppercase(), gains.clone(), margins));
    }
    panels.push(margin_panel);
    let fig = Figure {
        height: 520 * panels.len() as u32,
        panels,
        width: 1000,
    };
    fig.write_png(&dir.join("fig10_locus.png"))?;
    fig.write_svg(&dir.join("fig10_locus.svg"))?;
    crate::sweep::write_atomic(&dir.join("fig10_locus.csv"), &csv)?;
    Ok(FigureFiles {
        id: "fig10_locus".into(),
        caption: "Fig. 10 as a root locus: the roots in w of the three loops for K = 1..1e4 (121 log-spaced gains; omega_o = 400, a0 = 10, b0 = b = 1, mu = 4/5), the Section V roots marked, and the margin against K".into(),
        csv: "fig10_locus.csv".into(),
        png: "fig10_locus.png".into(),
        svg: "fig10_locus.svg".into(),
    })
}
