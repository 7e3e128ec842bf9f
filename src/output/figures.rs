//! Drawing the paper's figures and the sweep maps from computed data ([`crate::paper::figures`],
//! sweep tables): CSV, PNG and SVG files, and the [`FigureFiles`] that name them.

use crate::analysis::stability::StabilityReport;
use crate::error::{Error, Result};
use crate::math::order::Order;
use crate::model::Controller;
use crate::output::heatmap::{contour_segments, contour_segments_refined, HeatMap, Segment};
use crate::output::plot::{transform, write_csv, Drawable, Figure, Panel, Series, Style};
use crate::paper::figures::{
    self as data, BodeFigure, FrequencyFigure, Locus, MseFigure, TimeFigureData,
};
use crate::sweep::{Param, SweepSpec, SweepTable};
use serde::Serialize;
use std::path::Path;

pub use crate::paper::figures::CurveMetrics;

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

impl FigureFiles {
    fn named(id: &str, caption: &str) -> FigureFiles {
        FigureFiles {
            id: id.into(),
            caption: caption.into(),
            csv: format!("{id}.csv"),
            png: format!("{id}.png"),
            svg: format!("{id}.svg"),
        }
    }
}

fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))
}

fn write_pictures(dir: &Path, files: &FigureFiles, figure: &impl Drawable) -> Result<()> {
    figure.write_png(&dir.join(&files.png))?;
    figure.write_svg(&dir.join(&files.svg))
}

fn write_figure(
    dir: &Path,
    id: &str,
    caption: &str,
    figure: &Figure,
    header: &[String],
    columns: &[&[f64]],
) -> Result<FigureFiles> {
    create_dir(dir)?;
    let files = FigureFiles::named(id, caption);
    let header: Vec<&str> = header.iter().map(|s| s.as_str()).collect();
    write_csv(&dir.join(&files.csv), &header, columns)?;
    write_pictures(dir, &files, figure)?;
    Ok(files)
}

fn log_panel(title: &str, y_label: &str, log_y: bool) -> Panel {
    Panel {
        title: title.into(),
        x_label: "omega (rad/s)".into(),
        y_label: y_label.into(),
        log_x: true,
        log_y,
        series: vec![],
    }
}

fn series(label: &str, x: &[f64], y: &[f64], dashed: bool) -> Series {
    Series {
        name: label.into(),
        x: x.to_vec(),
        y: y.to_vec(),
        style: if dashed { Style::Dashed } else { Style::Solid },
    }
}

/// Draw an MSE figure (Fig. 4-7).
pub fn draw_mse(dir: &Path, f: &MseFigure) -> Result<FigureFiles> {
    let mut panel = log_panel(&f.caption, "e = |Delta|^2", true);
    let mut header = vec!["omega".to_string()];
    let mut columns: Vec<&[f64]> = vec![&f.omega];
    for c in &f.curves {
        // A dashed curve is the partner of the solid one before it (e_ifo of the same member,
        // or FADRC against its own target): drawn in its colour.
        let mut s = series(&c.label, &f.omega, &c.y, c.dashed);
        if c.dashed {
            s.style = Style::DashedPartner;
        }
        panel.series.push(s);
        header.push(c.column.clone());
        columns.push(&c.y);
    }
    let fig = Figure {
        panels: vec![panel],
        width: 1000,
        height: 650,
    };
    write_figure(dir, f.id, &f.caption, &fig, &header, &columns)
}

/// Draw a Bode figure (Fig. 8-9, controller gain).
pub fn draw_bode(dir: &Path, f: &BodeFigure) -> Result<FigureFiles> {
    let mut mag = log_panel(&f.title, &f.magnitude_label, false);
    let mut phase = log_panel("", "phase (deg)", false);
    let mut header = vec!["omega".to_string()];
    let mut columns: Vec<&[f64]> = vec![&f.omega];
    for c in &f.curves {
        mag.series.push(series(&c.label, &f.omega, &c.db, c.dashed));
        phase
            .series
            .push(series(&c.label, &f.omega, &c.deg, c.dashed));
        header.push(format!("{}_db", c.column));
        header.push(format!("{}_deg", c.column));
        columns.push(&c.db);
        columns.push(&c.deg);
    }
    if let Some((label, omega)) = &f.marker {
        let (lo, hi) = f
            .curves
            .iter()
            .flat_map(|c| c.db.iter().copied())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
                (l.min(v), h.max(v))
            });
        mag.series.push(Series::dashed(
            label.as_str(),
            vec![*omega, *omega],
            vec![lo, hi],
        ));
    }
    let fig = Figure {
        panels: vec![mag, phase],
        width: 1000,
        height: 900,
    };
    write_figure(dir, f.id, &f.caption, &fig, &header, &columns)
}

/// `|1 + L(j omega)|` of several loops on `omega` (rad/s), with each loop's minimum marked:
/// the distance of the Nyquist curve from `-1` (its inverse is `|S|`). `curves` are
/// `(label, csv column, values)`.
pub fn draw_return_difference(
    dir: &Path,
    (id, title, caption): (&str, &str, &str),
    omega: &[f64],
    curves: &[(String, String, Vec<f64>)],
) -> Result<FigureFiles> {
    let mut panel = log_panel(title, "|1 + L| (distance from -1)", true);
    let mut header = vec!["omega".to_string()];
    let mut columns: Vec<&[f64]> = vec![omega];
    for (label, column, y) in curves {
        panel.series.push(series(label, omega, y, false));
        header.push(column.clone());
        columns.push(y);
    }
    for (label, _, y) in curves {
        if let Some((i, v)) = y.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)) {
            panel.series.push(Series::markers(
                format!("{label}: min {} = 1/Ms", crate::format::number(round_4(*v))),
                vec![omega[i]],
                vec![*v],
            ));
        }
    }
    let fig = Figure {
        panels: vec![panel],
        width: 1000,
        height: 650,
    };
    write_figure(dir, id, caption, &fig, &header, &columns)
}

fn round_4(x: f64) -> f64 {
    crate::output::plot::round_significant(x, 4)
}

/// Fig. 4-9: MSE families and Bode diagrams of the compensated objects, and the feedback
/// controllers' gain (`controller_gain`, not in the paper).
pub fn frequency_figures(dir: &Path) -> Result<Vec<FigureFiles>> {
    data::frequency_figures()?
        .iter()
        .map(|f| match f {
            FrequencyFigure::Mse(m) => draw_mse(dir, m),
            FrequencyFigure::Bode(b) => draw_bode(dir, b),
        })
        .collect()
}

/// Most cells per axis drawn in a stability map.
pub const MAX_MAP_CELLS: usize = 300;

/// Stability maps of a two-axis sweep: the margin as a colour map with the stability boundary,
/// one map per controller, and an overlay of all boundaries. `csv` is the sweep table.
pub fn sweep_maps(
    spec: &SweepSpec,
    table: &SweepTable,
    dir: &Path,
    refine_boundary: bool,
) -> Result<Vec<FigureFiles>> {
    if spec.axes.len() != 2 {
        return Err(Error::invalid(
            "axis",
            spec.axes.len(),
            "exactly two axes for a stability map",
        ));
    }
    let need = |e: Error| match e {
        Error::InvalidParameter { name, value, .. } => Error::InvalidParameter {
            name,
            value,
            expected: "verdict and margin among the sweep outputs for a map",
        },
        e => e,
    };
    let controllers = table.controllers()?;
    let verdicts = table.texts("verdict").map_err(need)?;
    // Over mu the w-margin shrinks with q: colour by the s-plane margin q x margin there.
    let over_mu = spec.axes.iter().any(|a| a.param == Param::Mu);
    let (column, what) = if over_mu && table.floats("margin_s").is_ok() {
        ("margin_s", "s-plane margin q (min|arg w| - pi/(2q))")
    } else {
        ("margin", "stability margin min|arg w| - pi/(2q)")
    };
    let margins = table.floats(column).map_err(need)?;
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
    // Row indices of the picture's cells within one controller's block.
    let cells: Vec<usize> = (0..ny_all)
        .step_by(sy)
        .flat_map(|iy| (0..nx_all).step_by(sx).map(move |ix| iy * nx_all + ix))
        .collect();
    create_dir(dir)?;
    let mut out = Vec::new();
    let mut overlay = Vec::new();
    let (xname, yname) = (spec.axes[1].param.name(), spec.axes[0].param.name());
    // What every map of this sweep shares: axes, labels, height.
    let frame = HeatMap {
        x_label: xname.into(),
        y_label: yname.into(),
        log_x: spec.axes[1].is_log(),
        log_y: spec.axes[0].is_log(),
        x: xs,
        y: ys,
        height: 750,
        ..HeatMap::default()
    };
    for (k, c) in spec.controllers.iter().enumerate() {
        let block = k * n..(k + 1) * n;
        if block.end > table.rows() {
            return Err(Error::Numerical("sweep table shorter than its spec".into()));
        }
        if controllers[block.clone()].iter().any(|r| r != c) {
            return Err(Error::Numerical("sweep table rows out of order".into()));
        }
        let z: Vec<Option<f64>> = cells.iter().map(|i| margins[block.start + i]).collect();
        let stable: Vec<bool> = cells
            .iter()
            .map(|i| verdicts[block.start + i] == "stable")
            .collect();
        let field = stability_field(
            &z,
            &stable,
            cells.iter().map(|i| &verdicts[block.start + i]),
        );
        let boundary = boundary_contour(spec, *c, (&frame.x, &frame.y), &field, refine_boundary);
        let scale = z.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        let title = format!(
            "{}: {what} over {yname} and {xname}",
            c.name().to_uppercase()
        );
        let map = HeatMap {
            title: title.clone(),
            z,
            scale,
            z_label: format!("{column} (rad)"),
            boundaries: vec![("stability boundary".into(), boundary.clone())],
            width: 1000,
            ..frame.clone()
        };
        let caption = format!("{title} (blue: stable, red: unstable, black: boundary)");
        out.push(write_map(
            dir,
            &format!("map_{}", c.name()),
            &caption,
            &map,
        )?);
        let grid = MapCells {
            block: block.clone(),
            cells: &cells,
            stable: &stable,
            stability: &boundary,
        };
        out.extend(figure_maps(dir, table, &frame, *c, &grid)?);
        if let Ok(robust) = table.texts("robust") {
            out.push(robust_map(dir, &frame, *c, &grid, robust, &spec.uncertain)?);
        }
        overlay.push((c.name().to_uppercase(), boundary));
    }
    let title = format!("Stability boundaries over {yname} and {xname}");
    let map = HeatMap {
        title: title.clone(),
        boundaries: overlay,
        width: 900,
        ..frame
    };
    out.push(write_map(dir, "map_boundaries", &title, &map)?);
    Ok(out)
}

/// The limit of the Ms maps: its contour is drawn, cells are coloured by `limit - Ms`.
pub const MAP_MS_LIMIT: f64 = 1.6;
/// The reference of the delay-margin maps: one sample at the paper's 8 kHz (s); cells are
/// coloured by `log10(delay margin / reference)`, its contour drawn.
pub const MAP_DELAY_MARGIN_LIMIT: f64 = 1.25e-4;

/// The stability boundary of controller `c` on a two-axis map with cell centres `x` (second
/// axis), `y` (first axis): the zero contour of `field` ([`stability_field`]) by marching
/// squares, in plot coordinates (log10 on a log axis). With `refine`, every crossing is bisected
/// on the verdict along its grid edge ([`crate::sweep::boundary()`], to 1e-9 relative) instead of
/// interpolating the margin linearly.
pub fn boundary_contour(
    spec: &SweepSpec,
    c: Controller,
    (x, y): (&[f64], &[f64]),
    field: &[f64],
    refine: bool,
) -> Vec<Segment> {
    let (log_x, log_y) = (spec.axes[1].is_log(), spec.axes[0].is_log());
    let tx: Vec<f64> = x.iter().map(|&v| transform(v, log_x)).collect();
    let ty: Vec<f64> = y.iter().map(|&v| transform(v, log_y)).collect();
    let nx = x.len();
    contour_segments_refined(&tx, &ty, field, |a, b, t| {
        if !refine {
            return t;
        }
        let (ia, ib) = ((a % nx, a / nx), (b % nx, b / nx));
        let (param, va, vb, log) = if ia.0 != ib.0 {
            (spec.axes[1].param, x[ia.0], x[ib.0], log_x)
        } else {
            (spec.axes[0].param, y[ia.1], y[ib.1], log_y)
        };
        let mut base = spec.base.with_b_fixed();
        base.set(spec.axes[0].param, y[ia.1]);
        base.set(spec.axes[1].param, x[ia.0]);
        match crate::sweep::boundary(c, &base, param, va.min(vb), va.max(vb), 2) {
            Ok(found) if !found.crossings.is_empty() => {
                let (ta, tb) = (transform(va, log), transform(vb, log));
                ((transform(found.crossings[0].critical, log) - ta) / (tb - ta)).clamp(0.0, 1.0)
            }
            _ => t,
        }
    })
}

/// The field whose zero contour is the stability boundary: the margin, positive exactly on
/// stable cells (a marginal or unstable cell's margin is made negative), `+-1` where a row has
/// no margin (a delayed loop), `NaN` where the point was rejected.
pub fn stability_field<'a>(
    margins: &[Option<f64>],
    stable: &[bool],
    verdicts: impl Iterator<Item = &'a crate::sweep::Text>,
) -> Vec<f64> {
    margins
        .iter()
        .zip(stable)
        .zip(verdicts)
        .map(|((m, &s), v)| match (s, m) {
            (true, Some(m)) => m.max(f64::MIN_POSITIVE),
            (true, None) => 1.0,
            (false, Some(m)) => m.min(0.0) - f64::MIN_POSITIVE,
            (false, None) if v == "error" => f64::NAN,
            (false, None) => -1.0,
        })
        .collect()
}

/// The cells of one controller's map: its rows in the table, the rows drawn, which are stable,
/// and the field of the stability boundary.
#[derive(Clone)]
struct MapCells<'a> {
    block: std::ops::Range<usize>,
    cells: &'a [usize],
    stable: &'a [bool],
    /// The stability boundary's segments.
    stability: &'a [Segment],
}

/// Maps of the robustness figures the sweep computed (`ms`, `delay_margin` among its outputs):
/// stable cells coloured by the figure against its map limit, unstable ones grey, with the
/// stability boundary and the limit's contour.
fn figure_maps(
    dir: &Path,
    table: &SweepTable,
    frame: &HeatMap,
    c: Controller,
    grid: &MapCells,
) -> Result<Vec<FigureFiles>> {
    let MapCells {
        block,
        cells,
        stable,
        stability,
    } = grid.clone();
    let mut out = Vec::new();
    let name = c.name().to_uppercase();
    let over = format!("over {} and {}", frame.y_label, frame.x_label);
    let tx: Vec<f64> = frame.x.iter().map(|&v| transform(v, frame.log_x)).collect();
    let ty: Vec<f64> = frame.y.iter().map(|&v| transform(v, frame.log_y)).collect();
    // (column, title, colour of a stable cell's value (None: infinite), colour label, contour).
    type Colour = fn(Option<f64>) -> f64;
    let figures: [(&str, &str, Colour, String, String); 2] = [
        (
            "ms",
            "peak sensitivity Ms",
            |v| MAP_MS_LIMIT - v.unwrap_or(f64::INFINITY),
            format!("{MAP_MS_LIMIT} - Ms"),
            format!("Ms = {MAP_MS_LIMIT}"),
        ),
        (
            "delay_margin",
            "delay margin",
            |v| v.map_or(f64::INFINITY, |d| (d / MAP_DELAY_MARGIN_LIMIT).log10()),
            "log10(DM / 0.125 ms)".to_string(),
            format!("delay margin = {MAP_DELAY_MARGIN_LIMIT} s"),
        ),
    ];
    for (column, what, colour, z_label, contour) in figures {
        let Ok(values) = table.floats(column) else {
            continue;
        };
        let raw: Vec<Option<f64>> = cells
            .iter()
            .zip(stable)
            .map(|(i, &s)| s.then(|| colour(values[block.start + i])))
            .collect();
        let scale = raw
            .iter()
            .flatten()
            .filter(|v| v.is_finite())
            .fold(0.0f64, |m, v| m.max(v.abs()));
        // An infinite delay margin (|L| < 1 everywhere) is drawn in full colour.
        let z: Vec<Option<f64>> = raw
            .iter()
            .map(|v| v.map(|v| v.clamp(-scale, scale)))
            .collect();
        // The limit's contour: the colour value's zero (NaN off the stable cells).
        let meets: Vec<f64> = raw
            .iter()
            .map(|v| v.map_or(f64::NAN, |v| v.clamp(-1e300, 1e300)))
            .collect();
        let title = format!("{name}: {what} {over}");
        let map = HeatMap {
            title: title.clone(),
            z,
            scale,
            z_label: z_label.clone(),
            boundaries: vec![
                ("stability boundary".into(), stability.to_vec()),
                (contour.clone(), contour_segments(&tx, &ty, &meets)),
            ],
            width: 1000,
            ..frame.clone()
        };
        let caption = format!(
            "{title} (colour: {z_label}, blue meets the map limit, red does not, grey: not stable; lines: stability boundary, {contour})"
        );
        out.push(write_map(
            dir,
            &format!("map_{column}_{}", c.name()),
            &caption,
            &map,
        )?);
    }
    Ok(out)
}

/// The robust map of controller `c`: each cell coloured by its verdict over the box
/// `uncertain` (blue proven, red a counterexample, white undecided, grey rejected), with the
/// nominal stability boundary and the boundary of the proven region.
fn robust_map(
    dir: &Path,
    frame: &HeatMap,
    c: Controller,
    grid: &MapCells,
    robust: &[crate::sweep::table::Text],
    uncertain: &[String],
) -> Result<FigureFiles> {
    let class: Vec<Option<f64>> = grid
        .cells
        .iter()
        .map(|i| match robust[grid.block.start + i].as_ref() {
            "robustly stable" => Some(1.0),
            "not robustly stable" => Some(-1.0),
            "undecided" => Some(0.0),
            _ => None,
        })
        .collect();
    let tx: Vec<f64> = frame.x.iter().map(|&v| transform(v, frame.log_x)).collect();
    let ty: Vec<f64> = frame.y.iter().map(|&v| transform(v, frame.log_y)).collect();
    // The proven region's edge: the zero contour of +1 (proven) / -1 (not proven).
    let proven: Vec<f64> = class
        .iter()
        .map(|v| v.map_or(f64::NAN, |v| if v > 0.0 { 1.0 } else { -1.0 }))
        .collect();
    let title = format!(
        "{}: robust stability over {} (by {} and {})",
        c.name().to_uppercase(),
        uncertain.join(", "),
        frame.y_label,
        frame.x_label
    );
    let map = HeatMap {
        title: title.clone(),
        z: class,
        scale: 1.0,
        z_label: "1 proven, 0 undecided, -1 refuted".into(),
        boundaries: vec![
            (
                "stability boundary (nominal)".into(),
                grid.stability.to_vec(),
            ),
            ("proven region".into(), contour_segments(&tx, &ty, &proven)),
        ],
        width: 1000,
        ..frame.clone()
    };
    let caption = format!(
        "{title} (blue: robustly stable, proven on the whole box; red: a certified-unstable point in the box; white: undecided within the budget; grey: rejected point; lines: nominal stability boundary, edge of the proven region)"
    );
    write_map(dir, &format!("map_robust_{}", c.name()), &caption, &map)
}

/// A map's pictures; its data is the sweep table.
fn write_map(dir: &Path, id: &str, caption: &str, map: &HeatMap) -> Result<FigureFiles> {
    let files = FigureFiles {
        csv: "chunks".into(),
        ..FigureFiles::named(id, caption)
    };
    write_pictures(dir, &files, map)?;
    Ok(files)
}

/// Draw a time figure (Fig. 11-14): sampled curves (clamped to |y| <= 10 in the picture, not in
/// the CSV) and, where computed, the continuous loop dashed.
pub fn draw_time(dir: &Path, f: &TimeFigureData) -> Result<FigureFiles> {
    let mut header = vec!["t".to_string()];
    let mut columns: Vec<&[f64]> = Vec::new();
    let mut panels = Vec::new();
    for p in &f.panels {
        let mut panel = Panel {
            title: p.title.clone(),
            x_label: "t (s)".into(),
            y_label: "y".into(),
            ..Panel::default()
        };
        for c in &p.curves {
            if columns.is_empty() {
                columns.push(&c.t);
            }
            header.push(format!("{}: {}", p.title, c.label).replace(',', ";"));
            let clamped = c.y.iter().map(|y| y.clamp(-10.0, 10.0)).collect();
            panel
                .series
                .push(Series::new(c.label.clone(), c.t.clone(), clamped));
            columns.push(&c.y);
            if let Some(yc) = &c.continuous {
                header.push(format!("{}: {} (continuous)", p.title, c.label).replace(',', ";"));
                panel.series.push(Series::partner(
                    format!("{} (continuous)", c.label),
                    c.t.clone(),
                    yc.clone(),
                ));
                columns.push(yc);
            }
        }
        panels.push(panel);
    }
    let height = 520 * panels.len() as u32;
    let fig = Figure {
        panels,
        width: 1000,
        height,
    };
    write_figure(dir, f.id, &f.caption, &fig, &header, &columns)
}

/// Fig. 11-14: step responses at 8 kHz (Grünwald–Letnikov unless stated), and the paper's CFE
/// order 5 variant of Fig. 11. Returns the figures and the metrics of every curve.
pub fn time_figures(dir: &Path) -> Result<(Vec<FigureFiles>, Vec<CurveMetrics>)> {
    let mut files = Vec::new();
    let mut metrics = Vec::new();
    for f in data::time_figure_data()? {
        files.push(draw_time(dir, &f)?);
        metrics.extend(f.metrics);
    }
    Ok((files, metrics))
}

/// Fig. 10 twice: the roots in `w` of the three loops at the paper's parameters with the sector
/// (`fig10`), and the root locus over `K` with the margin against `K` (`fig10_locus`).
pub fn root_figures(dir: &Path) -> Result<Vec<FigureFiles>> {
    create_dir(dir)?;
    Ok(vec![
        draw_paper_roots(dir, &data::paper_roots()?)?,
        draw_root_loci(dir, &data::root_loci()?)?,
    ])
}

/// The dashed rays `|arg w| = phi` out to `reach`.
fn rays(name: &str, phi: f64, reach: f64) -> Series {
    let (x, y) = (phi.cos() * reach, phi.sin() * reach);
    Series::dashed(name, vec![x, 0.0, x], vec![y, 0.0, -y])
}

fn draw_paper_roots(dir: &Path, roots: &[(Controller, StabilityReport)]) -> Result<FigureFiles> {
    let threshold = Order::from_fraction(4, 5)?.sector_threshold();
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
    for (c, rep) in roots {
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
    let reach = 1.1 * radius;
    plane
        .series
        .push(rays("sector boundary |arg w| = pi/(2q)", threshold, reach));
    plane.series.push(rays(
        "principal sheet |arg w| = pi/q",
        2.0 * threshold,
        reach,
    ));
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
    let files = FigureFiles::named("fig10", "Fig. 10: roots in w of the three loops at the paper's parameters (mu = 4/5, a0 = 10, b0 = b = 1, K = 150, omega_o = 400) with the sector |arg w| = pi/10");
    write_pictures(dir, &files, &fig)?;
    crate::io::write_atomic(&dir.join(&files.csv), &csv)?;
    Ok(files)
}

fn draw_root_loci(dir: &Path, loci: &[Locus]) -> Result<FigureFiles> {
    let threshold = Order::from_fraction(4, 5)?.sector_threshold();
    let mut csv = String::from("controller,K,re_w,im_w,margin_rad\n");
    let mut panels = Vec::new();
    let mut margin_panel = Panel {
        title: "Stability margin min |arg w| - pi/(2q) against K (omega_o = 400)".into(),
        x_label: "K".into(),
        y_label: "margin (rad)".into(),
        log_x: true,
        ..Panel::default()
    };
    for locus in loci {
        let c = locus.controller;
        let (mut re, mut im, mut margins) = (Vec::new(), Vec::new(), Vec::new());
        let mut radius: f64 = 0.0;
        for (&k, (margin, roots)) in locus.gains.iter().zip(&locus.points) {
            margins.push(*margin);
            for &(x, y) in roots {
                csv.push_str(&format!("{},{k},{x},{y},{margin}\n", c.name()));
                re.push(x);
                im.push(y);
                radius = radius.max(x.hypot(y));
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
        panel.series.push(Series::markers(
            "K = 150 (Section V)",
            locus.paper.iter().map(|r| r.0).collect(),
            locus.paper.iter().map(|r| r.1).collect(),
        ));
        panel
            .series
            .push(rays("sector boundary |arg w| = pi/(2q)", threshold, radius));
        panels.push(panel);
        margin_panel.series.push(Series::new(
            c.name().to_uppercase(),
            locus.gains.clone(),
            margins,
        ));
    }
    panels.push(margin_panel);
    let fig = Figure {
        height: 520 * panels.len() as u32,
        panels,
        width: 1000,
    };
    let caption = format!("Fig. 10 as a root locus: the roots in w of the three loops for K = 1..1e4 ({} log-spaced gains; omega_o = 400, a0 = 10, b0 = b = 1, mu = 4/5), the Section V roots marked, and the margin against K", data::LOCUS_GAINS);
    let files = FigureFiles::named("fig10_locus", &caption);
    write_pictures(dir, &files, &fig)?;
    crate::io::write_atomic(&dir.join(&files.csv), &csv)?;
    Ok(files)
}
