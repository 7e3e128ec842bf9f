//! Line charts as PNG and SVG with plotters, using embedded DejaVu fonts (no system libraries).
//!
//! Logarithmic axes are drawn as `log10` of the data on a linear axis with `1e<k>` tick labels;
//! non-finite points (e.g. the log of 0) are left out of the curve.

use crate::error::{Error, Result};
use crate::format::push_number;
use plotters::coord::ranged1d::Ranged;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// One curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry.
    pub name: String,
    /// Abscissae (data units, before any log transform).
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// How the points are drawn.
    pub style: Style,
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Style {
    /// A solid line through the points.
    #[default]
    Solid,
    /// A dashed line (for references such as the ideal `1/s`).
    Dashed,
    /// A dashed line in the colour of the series before it (the continuous reference of a
    /// sampled curve).
    DashedPartner,
    /// Unconnected markers (for point sets such as roots).
    Markers,
}

impl Series {
    /// A solid curve.
    pub fn new(name: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Series {
        Series {
            name: name.into(),
            x,
            y,
            style: Style::Solid,
        }
    }

    /// A dashed curve.
    pub fn dashed(name: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Series {
        Series {
            name: name.into(),
            x,
            y,
            style: Style::Dashed,
        }
    }

    /// A dashed line in the colour of the series before it.
    pub fn partner(name: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Series {
        Series {
            name: name.into(),
            x,
            y,
            style: Style::DashedPartner,
        }
    }

    /// Unconnected markers.
    pub fn markers(name: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Series {
        Series {
            name: name.into(),
            x,
            y,
            style: Style::Markers,
        }
    }
}

/// One chart panel.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Panel title.
    pub title: String,
    /// X axis label, with units.
    pub x_label: String,
    /// Y axis label, with units.
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// The curves.
    pub series: Vec<Series>,
}

/// Panels stacked vertically, with a pixel size.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

static FONTS: Once = Once::new();

fn register_fonts() {
    FONTS.call_once(|| {
        // The embedded font is valid by construction; a failure would only lose text.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

/// Something that draws itself on any plotters backend, and so can be written as PNG and SVG.
pub trait Drawable {
    /// Pixel size.
    fn size(&self) -> (u32, u32);

    /// Draw on `root`.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>>;

    /// Write a PNG, anti-aliased by 2 x 2 supersampling (plotters draws lines without).
    /// Atomic ([`crate::io::write_atomic_with`]): a killed run leaves no half image.
    fn write_png(&self, path: &Path) -> Result<()> {
        use super::supersample::{buffer, downsample, Supersampled};
        register_fonts();
        let size = self.size();
        let mut big = buffer(size);
        {
            let root = Supersampled::new(&mut big, size).into_drawing_area();
            self.draw(&root).map_err(|e| Error::io(path, e))?;
            root.present().map_err(|e| Error::io(path, e))?;
        }
        let small = downsample(&big, size);
        crate::io::write_atomic_with(path, |tmp| {
            let mut out = BitMapBackend::new(tmp, size);
            out.blit_bitmap((0, 0), size, &small)
                .map_err(|e| Error::io(path, e))?;
            out.present().map_err(|e| Error::io(path, e))
        })
    }

    /// Write an SVG (atomic, as [`Drawable::write_png`]).
    fn write_svg(&self, path: &Path) -> Result<()> {
        register_fonts();
        crate::io::write_atomic_with(path, |tmp| {
            let root = SVGBackend::new(tmp, self.size()).into_drawing_area();
            self.draw(&root).map_err(|e| Error::io(path, e))?;
            root.present().map_err(|e| Error::io(path, e))
        })
    }
}

impl Drawable for Figure {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let areas = root.split_evenly((self.panels.len().max(1), 1));
        for (panel, area) in self.panels.iter().zip(areas.iter()) {
            draw_panel(area, panel)?;
        }
        Ok(())
    }
}

/// A colour-blind-friendly qualitative palette (Tableau 10).
pub(super) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// A value in plot coordinates: `log10 v` on a log axis (`NaN` for `v <= 0`), else `v`.
pub fn transform(v: f64, log: bool) -> f64 {
    if log {
        if v > 0.0 {
            v.log10()
        } else {
            f64::NAN
        }
    } else {
        v
    }
}

/// A tick label: on a log axis (`v` = log10 of the value) plain numbers, or `10^k` at every
/// decade of an axis that reaches beyond 0.001..1000 (`powers`), never a mantissa such as
/// `3.16e3`; on a linear axis the value rounded.
fn tick_label(v: f64, log: bool, powers: bool) -> String {
    if log {
        let k = v.round();
        if (v - k).abs() < 1e-9 && powers {
            format!("10^{}", k as i64)
        } else {
            format!("{}", round_significant(10f64.powf(v), 3))
        }
    } else if v.abs() >= 1e4 || (v != 0.0 && v.abs() < 1e-2) {
        format!("{v:.1e}")
    } else {
        format!("{}", (v * 1000.0).round() / 1000.0)
    }
}

/// The tick labeller of an axis over `[lo, hi]`: powers of ten when a decade beyond
/// 0.001..1000 is labelled.
pub(super) fn labeller(lo: f64, hi: f64, log: bool) -> impl Fn(&f64) -> String {
    let powers = log
        && ticks(lo, hi, log)
            .0
            .iter()
            .any(|k| (k - k.round()).abs() < 1e-9 && k.abs() > 3.0);
    move |v: &f64| tick_label(*v, log, powers)
}

/// Tick positions of an axis over `[lo, hi]` (transformed coordinates): `(major, minor)`. A log
/// axis has its majors at the decades (with 2 and 5 added when fewer than two decades show) and
/// minors at 2..9 times each decade; a linear one a 1-2-5 step with about six majors.
fn ticks(lo: f64, hi: f64, log: bool) -> (Vec<f64>, Vec<f64>) {
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        return (vec![], vec![]);
    }
    let inside = |v: &f64| *v >= lo - 1e-12 && *v <= hi + 1e-12;
    if log {
        let (k0, k1) = (lo.floor() as i64, hi.ceil() as i64);
        let mut major: Vec<f64> = (k0..=k1).map(|k| k as f64).filter(inside).collect();
        let mut minor: Vec<f64> = (k0..=k1)
            .flat_map(|k| (2..10).map(move |m| k as f64 + (m as f64).log10()))
            .filter(inside)
            .collect();
        if major.len() < 2 {
            // Under two decades: 2 and 5 join the majors, or every multiple when that is
            // still fewer than three ticks.
            let multiples = |ms: &[f64]| -> Vec<f64> {
                (k0..=k1)
                    .flat_map(|k| ms.iter().map(move |m| k as f64 + m.log10()))
                    .filter(inside)
                    .collect()
            };
            let mut extra = multiples(&[2.0, 5.0]);
            if major.len() + extra.len() < 3 {
                extra = multiples(&[2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
            }
            minor.retain(|m| extra.iter().all(|e| (e - m).abs() > 1e-12));
            major.extend(extra);
            major.sort_by(f64::total_cmp);
        }
        // Too many decades: every other (or every k-th) decade labelled, the rest minor.
        let stride = major.len().div_ceil(10).max(1);
        if stride > 1 {
            let all = std::mem::take(&mut major);
            for (i, k) in all.into_iter().enumerate() {
                if i % stride == 0 {
                    major.push(k);
                } else {
                    minor.push(k);
                }
            }
        }
        (major, minor)
    } else {
        let raw = (hi - lo) / 6.0;
        let mag = 10f64.powf(raw.log10().floor());
        let step = [1.0, 2.0, 5.0, 10.0]
            .iter()
            .map(|m| m * mag)
            .find(|s| *s >= raw)
            .unwrap_or(10.0 * mag);
        let first = (lo / step).ceil() as i64;
        let last = (hi / step).floor() as i64;
        let major: Vec<f64> = (first..=last).map(|i| i as f64 * step).collect();
        let minor: Vec<f64> = (first - 1..=last)
            .map(|i| (i as f64 + 0.5) * step)
            .filter(inside)
            .collect();
        (major, minor)
    }
}

/// A linear coordinate over `[lo, hi]` (transformed units) with the ticks of [`ticks`]: majors
/// labelled and drawn bold, minors light.
#[derive(Debug, Clone)]
pub(super) struct TickedAxis {
    lo: f64,
    hi: f64,
    major: Vec<f64>,
    minor: Vec<f64>,
}

pub(super) fn axis(lo: f64, hi: f64, log: bool) -> TickedAxis {
    let (major, minor) = ticks(lo, hi, log);
    TickedAxis {
        lo,
        hi,
        major,
        minor,
    }
}

impl Ranged for TickedAxis {
    type FormatOption = plotters::coord::ranged1d::DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let t = (value - self.lo) / (self.hi - self.lo);
        limit.0 + (t * (limit.1 - limit.0) as f64).round() as i32
    }

    fn key_points<Hint: plotters::coord::ranged1d::KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        match hint.weight() {
            plotters::coord::ranged1d::KeyPointWeight::Bold => self.major.clone(),
            plotters::coord::ranged1d::KeyPointWeight::Any => {
                let mut all = self.major.clone();
                all.extend(&self.minor);
                all
            }
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

/// `x` rounded to `digits` significant digits.
pub fn round_significant(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(digits - 1 - x.abs().log10().floor() as i32);
    let rounded = (x * scale).round() / scale;
    if rounded.is_finite() && rounded != 0.0 {
        rounded
    } else {
        // Beyond the scale's range (subnormal or near-overflow x): round the decimal text.
        format!("{:.*e}", (digits - 1).max(0) as usize, x)
            .parse()
            .unwrap_or(x)
    }
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * (1.0 + lo.abs()) {
        return (lo - 0.5, hi + 0.5);
    }
    let pad = 0.04 * (hi - lo);
    (lo - pad, hi + pad)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let curves: Vec<Vec<(f64, f64)>> = p
        .series
        .iter()
        .map(|s| {
            s.x.iter()
                .zip(&s.y)
                .map(|(&x, &y)| (transform(x, p.log_x), transform(y, p.log_y)))
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect()
        })
        .collect();
    let (x0, x1) = range(curves.iter().flatten().map(|t| t.0));
    let (y0, y1) = range(curves.iter().flatten().map(|t| t.1));
    let named: Vec<&Series> = p.series.iter().filter(|s| !s.name.is_empty()).collect();
    // The title over the whole panel (also when the legend takes a strip beside the plot).
    let area = &area
        .margin(10, 0, 0, 0)
        .titled(&p.title, ("sans-serif", 20))?;
    let legend = legend_place(area.dim_in_pixel(), &named, &curves, (x0, x1), (y0, y1));
    let (plot_area, side) = match legend {
        Legend::Outside(width) => {
            let (w, _) = area.dim_in_pixel();
            let (a, b) = area.split_horizontally(w.saturating_sub(width));
            (a, Some(b))
        }
        _ => (area.clone(), None),
    };
    let mut chart = ChartBuilder::on(&plot_area)
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d(axis(x0, x1, p.log_x), axis(y0, y1, p.log_y))?;
    let xf = labeller(x0, x1, p.log_x);
    let yf = labeller(y0, y1, p.log_y);
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    let mut colour = 0usize;
    for (i, (s, pts)) in p.series.iter().zip(curves).enumerate() {
        if i > 0 && s.style != Style::DashedPartner {
            colour += 1;
        }
        let color = PALETTE[colour % PALETTE.len()].to_rgba();
        let style = ShapeStyle {
            color,
            filled: false,
            stroke_width: 2,
        };
        match s.style {
            Style::Dashed | Style::DashedPartner => {
                chart
                    .draw_series(DashedLineSeries::new(pts, 8, 5, style))?
                    .label(s.name.as_str())
                    .legend(move |(x, y)| {
                        EmptyElement::at((x, y))
                            + PathElement::new(vec![(0, 0), (8, 0)], style)
                            + PathElement::new(vec![(13, 0), (20, 0)], style)
                    });
            }
            Style::Solid => {
                chart
                    .draw_series(LineSeries::new(pts, style))?
                    .label(s.name.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
            }
            Style::Markers => {
                // Hollow circles, growing with the series index so coincident sets stay visible.
                let radius = 4 + 2 * (i as i32 % 3);
                let marker = ShapeStyle {
                    color,
                    filled: false,
                    stroke_width: 2,
                };
                chart
                    .draw_series(
                        pts.into_iter()
                            .map(move |pt| Circle::new(pt, radius, marker)),
                    )?
                    .label(s.name.as_str())
                    .legend(move |(x, y)| Circle::new((x + 10, y), radius, marker));
            }
        }
    }
    match (&legend, side) {
        (Legend::Corner(corner), _) if !named.is_empty() => {
            let corner = corner.clone();
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .position(corner)
                .draw()?;
        }
        (Legend::Outside(_), Some(side)) => draw_side_legend(&side, p)?,
        _ => {}
    }
    Ok(())
}

/// Where a panel's legend goes.
#[derive(Debug, Clone)]
enum Legend {
    /// Inside, in a corner no data point falls under.
    Corner(SeriesLabelPosition),
    /// Beside the plot, in a strip this many pixels wide (every corner would cover data).
    Outside(u32),
}

/// The legend beside the plot: a swatch and the name per series, in the series' colours.
fn draw_side_legend<DB: DrawingBackend>(
    side: &DrawingArea<DB, Shift>,
    p: &Panel,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let mut colour = 0usize;
    let mut row = 0i32;
    for (i, s) in p.series.iter().enumerate() {
        if i > 0 && s.style != Style::DashedPartner {
            colour += 1;
        }
        if s.name.is_empty() {
            continue;
        }
        let style = ShapeStyle {
            color: PALETTE[colour % PALETTE.len()].to_rgba(),
            filled: false,
            stroke_width: 2,
        };
        let y = 20 + 19 * row;
        match s.style {
            Style::Solid => side.draw(&PathElement::new(vec![(4, y), (24, y)], style))?,
            Style::Dashed | Style::DashedPartner => {
                side.draw(&PathElement::new(vec![(4, y), (12, y)], style))?;
                side.draw(&PathElement::new(vec![(17, y), (24, y)], style))?;
            }
            Style::Markers => side.draw(&Circle::new((14, y), 4, style))?,
        }
        side.draw(&Text::new(
            s.name.clone(),
            (30, y - 8),
            ("sans-serif", 14).into_font(),
        ))?;
        row += 1;
    }
    Ok(())
}

/// The first corner (upper right, upper left, lower right, lower left) whose legend box (its
/// size estimated from the labels) covers no data point, on the plot area the chart will have
/// (the panel below its title, less margins and label areas); else a strip beside the plot.
fn legend_place(
    (w, h): (u32, u32),
    named: &[&Series],
    curves: &[Vec<(f64, f64)>],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Legend {
    let chars = named
        .iter()
        .map(|s| s.name.chars().count())
        .max()
        .unwrap_or(0) as f64;
    let (lw, lh) = (40.0 + 7.8 * chars, 14.0 + 19.0 * named.len() as f64);
    let (left, right) = (12.0 + 70.0, w as f64 - 12.0);
    let (top, bottom) = (12.0, h as f64 - 12.0 - 42.0);
    if named.is_empty() || lw > 0.6 * (right - left) || lh > 0.8 * (bottom - top) {
        return Legend::Outside((lw + 16.0) as u32);
    }
    let px = |x: f64| left + (x - x0) / (x1 - x0) * (right - left);
    let py = |y: f64| bottom - (y - y0) / (y1 - y0) * (bottom - top);
    let pad = 10.0;
    let corners = [
        (SeriesLabelPosition::UpperRight, right - lw - pad, top + pad),
        (SeriesLabelPosition::UpperLeft, left + pad, top + pad),
        (
            SeriesLabelPosition::LowerRight,
            right - lw - pad,
            bottom - lh - pad,
        ),
        (
            SeriesLabelPosition::LowerLeft,
            left + pad,
            bottom - lh - pad,
        ),
    ];
    for (corner, bx, by) in corners {
        let covers = curves.iter().any(|c| {
            let step = (c.len() / 4000).max(1);
            c.iter().step_by(step).any(|&(x, y)| {
                let (u, v) = (px(x), py(y));
                u >= bx - 4.0 && u <= bx + lw + 4.0 && v >= by - 4.0 && v <= by + lh + 4.0
            })
        });
        if !covers {
            return Legend::Corner(corner);
        }
    }
    Legend::Outside((lw + 16.0) as u32)
}

/// `header` and columns as CSV text (columns of equal length; numbers in shortest round-trip form).
pub fn csv_string(header: &[&str], columns: &[&[f64]]) -> Option<String> {
    let n = columns.first().map(|c| c.len()).unwrap_or(0);
    if columns.iter().any(|c| c.len() != n) || header.len() != columns.len() {
        return None;
    }
    let mut out = header.join(",");
    out.push('\n');
    for i in 0..n {
        for (j, c) in columns.iter().enumerate() {
            if j > 0 {
                out.push(',');
            }
            push_number(&mut out, c[i]);
        }
        out.push('\n');
    }
    Some(out)
}

/// Write [`csv_string`] to `path` (atomic: [`crate::io::write_atomic`]).
pub fn write_csv(path: &Path, header: &[&str], columns: &[&[f64]]) -> Result<()> {
    let text = csv_string(header, columns)
        .ok_or_else(|| Error::io(path, "CSV columns of unequal length"))?;
    crate::io::write_atomic(path, &text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_columns_and_rounding() {
        let csv = csv_string(&["x", "y"], &[&[1.0, 2.5], &[f64::NAN, -3.0]]).unwrap();
        assert!(csv.starts_with("x,y\n"), "{csv}");
        assert_eq!(csv.lines().count(), 3);
        assert!(csv_string(&["x"], &[&[1.0], &[2.0]]).is_none());
        assert!(csv_string(&["x", "y"], &[&[1.0], &[2.0, 3.0]]).is_none());
        assert_eq!(round_significant(3162.277, 3), 3160.0);
        assert_eq!(round_significant(0.0, 3), 0.0);
        assert_eq!(tick_label(3.0, true, false), "1000");
        assert_eq!(tick_label(-2.0, true, false), "0.01");
        assert_eq!(tick_label(3.0, true, true), "10^3");
        assert_eq!(tick_label(3.5, true, false), "3160");
        // One style per axis: powers of ten as soon as a decade beyond 1000 is labelled.
        assert_eq!(labeller(0.0, 5.0, true)(&2.0), "10^2");
        assert_eq!(labeller(-2.0, 3.0, true)(&2.0), "100");
    }

    #[test]
    fn log_ticks_sit_on_decades_with_minor_ticks_between() {
        let (major, minor) = ticks(-2.2, 6.1, true);
        assert_eq!(major, (-2..=6).map(f64::from).collect::<Vec<_>>());
        assert_eq!(minor.len(), 3 + 8 * 8); // 0.007, 0.008, 0.009, then 2..9 x each full decade
                                            // Fewer than two decades: 2 and 5 join the majors.
        let (major, _) = ticks(0.1, 0.9, true);
        assert!(major.contains(&2f64.log10()) && major.contains(&5f64.log10()));
        // A linear axis: a 1-2-5 step.
        let (major, _) = ticks(0.0, 0.1, false);
        assert_eq!(major.len(), 6);
        assert!((major[1] - 0.02).abs() < 1e-15);
    }

    #[test]
    fn a_figure_is_drawn_at_its_size() {
        let dir = std::env::temp_dir().join(format!("foadrc-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fig = Figure {
            panels: vec![Panel {
                title: "t".into(),
                series: vec![Series::new(
                    "s",
                    vec![1.0, 10.0, 100.0],
                    vec![1.0, 2.0, 3.0],
                )],
                log_x: true,
                ..Panel::default()
            }],
            width: 320,
            height: 240,
        };
        let png = dir.join("f.png");
        fig.write_png(&png).unwrap();
        let bytes = std::fs::read(&png).unwrap();
        // PNG signature, then the IHDR chunk with width and height (big-endian).
        assert_eq!(&bytes[1..4], b"PNG");
        assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), 320);
        assert_eq!(u32::from_be_bytes(bytes[20..24].try_into().unwrap()), 240);
        fig.write_svg(&dir.join("f.svg")).unwrap();
        let svg = std::fs::read_to_string(dir.join("f.svg")).unwrap();
        assert!(svg.contains("width=\"320\""));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
