//! Line charts as PNG and SVG with plotters, using embedded DejaVu fonts (no system libraries).
//!
//! Logarithmic axes are drawn as `log10` of the data on a linear axis with `1e<k>` tick labels;
//! non-finite points (e.g. the log of 0) are left out of the curve.

use crate::error::{Error, Result};
use crate::format::push_number;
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

    /// Write a PNG.
    fn write_png(&self, path: &Path) -> Result<()> {
        register_fonts();
        let root = BitMapBackend::new(path, self.size()).into_drawing_area();
        self.draw(&root).map_err(|e| Error::io(path, e))?;
        root.present().map_err(|e| Error::io(path, e))
    }

    /// Write an SVG.
    fn write_svg(&self, path: &Path) -> Result<()> {
        register_fonts();
        let root = SVGBackend::new(path, self.size()).into_drawing_area();
        self.draw(&root).map_err(|e| Error::io(path, e))?;
        root.present().map_err(|e| Error::io(path, e))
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
const PALETTE: [RGBColor; 10] = [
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

fn transform(v: f64, log: bool) -> f64 {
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

fn tick_label(v: f64, log: bool) -> String {
    if log {
        if (v - v.round()).abs() < 1e-9 {
            format!("1e{}", v.round() as i64)
        } else if (-2.0..4.0).contains(&v) {
            // Within a few decades of 1: plain numbers read better than mantissa-exponent.
            format!(
                "{}",
                crate::output::plot::round_significant(10f64.powf(v), 3)
            )
        } else {
            format!("{:.2e}", 10f64.powf(v))
        }
    } else if v.abs() >= 1e4 || (v != 0.0 && v.abs() < 1e-2) {
        format!("{v:.1e}")
    } else {
        format!("{}", (v * 1000.0).round() / 1000.0)
    }
}

/// `x` rounded to `digits` significant digits.
pub fn round_significant(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let scale = 10f64.powi(digits - 1 - x.abs().log10().floor() as i32);
    (x * scale).round() / scale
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
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    let (log_x, log_y) = (p.log_x, p.log_y);
    let xf = move |v: &f64| tick_label(*v, log_x);
    let yf = move |v: &f64| tick_label(*v, log_y);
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
    for (i, (s, pts)) in p.series.iter().zip(curves).enumerate() {
        let color = PALETTE[i % PALETTE.len()].to_rgba();
        let style = ShapeStyle {
            color,
            filled: false,
            stroke_width: 2,
        };
        match s.style {
            Style::Dashed => {
                chart
                    .draw_series(DashedLineSeries::new(pts, 8, 5, style))?
                    .label(s.name.as_str())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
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
    if p.series.iter().any(|s| !s.name.is_empty()) {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .position(SeriesLabelPosition::UpperRight)
            .draw()?;
    }
    Ok(())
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

/// Write [`csv_string`] to `path`.
pub fn write_csv(path: &Path, header: &[&str], columns: &[&[f64]]) -> Result<()> {
    let text = csv_string(header, columns)
        .ok_or_else(|| Error::io(path, "CSV columns of unequal length"))?;
    std::fs::write(path, text).map_err(|e| Error::io(path, e))
}

/// A colour map of a scalar on a 2-D grid, with boundary lines between cells of different class.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct HeatMap {
    /// Title.
    pub title: String,
    /// X axis label.
    pub x_label: String,
    /// Y axis label.
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// Cell centres along x.
    pub x: Vec<f64>,
    /// Cell centres along y.
    pub y: Vec<f64>,
    /// Values, row-major `z[iy * nx + ix]`; `None` is drawn grey. Empty: no cells (overlay only).
    pub z: Vec<Option<f64>>,
    /// `|z|` drawn in full colour (blue positive, red negative, white at 0).
    pub scale: f64,
    /// Label of the colour bar.
    pub z_label: String,
    /// Boundary lines: name and a class per cell (row-major); drawn where neighbours differ.
    pub boundaries: Vec<(String, Vec<bool>)>,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
}

fn diverging(t: f64) -> RGBColor {
    let t = t.clamp(-1.0, 1.0);
    let (end, a) = if t >= 0.0 {
        ((33.0, 102.0, 172.0), t)
    } else {
        ((178.0, 24.0, 43.0), -t)
    };
    let mix = |e: f64| (255.0 + (e - 255.0) * a).round() as u8;
    RGBColor(mix(end.0), mix(end.1), mix(end.2))
}

/// Cell edges in transformed coordinates: midpoints, extended by half a step at the ends.
fn edges(c: &[f64]) -> Vec<f64> {
    let n = c.len();
    if n == 1 {
        return vec![c[0] - 0.5, c[0] + 0.5];
    }
    let mut e = Vec::with_capacity(n + 1);
    e.push(c[0] - 0.5 * (c[1] - c[0]));
    for i in 1..n {
        e.push(0.5 * (c[i - 1] + c[i]));
    }
    e.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
    e
}

impl Drawable for HeatMap {
    fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let with_cells = !self.z.is_empty();
        let (main, bar) = if with_cells {
            root.split_horizontally(self.width * 86 / 100)
        } else {
            root.split_horizontally(self.width)
        };
        let xs: Vec<f64> = self.x.iter().map(|&v| transform(v, self.log_x)).collect();
        let ys: Vec<f64> = self.y.iter().map(|&v| transform(v, self.log_y)).collect();
        let (ex, ey) = (edges(&xs), edges(&ys));
        let (nx, ny) = (xs.len(), ys.len());
        let mut chart = ChartBuilder::on(&main)
            .caption(&self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(42)
            .y_label_area_size(70)
            .build_cartesian_2d(ex[0]..ex[nx], ey[0]..ey[ny])?;
        let (log_x, log_y) = (self.log_x, self.log_y);
        let xf = move |v: &f64| tick_label(*v, log_x);
        let yf = move |v: &f64| tick_label(*v, log_y);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .x_label_formatter(&xf)
            .y_label_formatter(&yf)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .draw()?;
        if with_cells {
            let scale = if self.scale > 0.0 { self.scale } else { 1.0 };
            chart.draw_series((0..ny).flat_map(|iy| (0..nx).map(move |ix| (ix, iy))).map(
                |(ix, iy)| {
                    let color = match self.z.get(iy * nx + ix).copied().flatten() {
                        Some(v) => diverging(v / scale),
                        None => RGBColor(190, 190, 190),
                    };
                    Rectangle::new([(ex[ix], ey[iy]), (ex[ix + 1], ey[iy + 1])], color.filled())
                },
            ))?;
        }
        for (k, (name, class)) in self.boundaries.iter().enumerate() {
            let color = if with_cells && self.boundaries.len() == 1 {
                BLACK.to_rgba()
            } else {
                PALETTE[k % PALETTE.len()].to_rgba()
            };
            let style = ShapeStyle {
                color,
                filled: false,
                stroke_width: 2,
            };
            let mut segments = Vec::new();
            for iy in 0..ny {
                for ix in 0..nx {
                    let c = class[iy * nx + ix];
                    if ix + 1 < nx && class[iy * nx + ix + 1] != c {
                        segments.push(vec![(ex[ix + 1], ey[iy]), (ex[ix + 1], ey[iy + 1])]);
                    }
                    if iy + 1 < ny && class[(iy + 1) * nx + ix] != c {
                        segments.push(vec![(ex[ix], ey[iy + 1]), (ex[ix + 1], ey[iy + 1])]);
                    }
                }
            }
            chart
                .draw_series(
                    segments
                        .into_iter()
                        .map(move |s| PathElement::new(s, style)),
                )?
                .label(name.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        if !self.boundaries.is_empty() {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .position(SeriesLabelPosition::UpperRight)
                .draw()?;
        }
        if with_cells {
            let scale = if self.scale > 0.0 { self.scale } else { 1.0 };
            let mut cb = ChartBuilder::on(&bar)
                .margin_top(40)
                .margin_bottom(54)
                .margin_right(8)
                .y_label_area_size(60)
                .caption(self.z_label.as_str(), ("sans-serif", 13))
                .build_cartesian_2d(0.0..1.0, -scale..scale)?;
            cb.configure_mesh()
                .disable_mesh()
                .disable_x_axis()
                .y_label_formatter(&|v: &f64| format!("{v:.3}"))
                .label_style(("sans-serif", 12))
                .draw()?;
            let steps = 100;
            cb.draw_series((0..steps).map(|i| {
                let a = -scale + 2.0 * scale * i as f64 / steps as f64;
                let b = -scale + 2.0 * scale * (i + 1) as f64 / steps as f64;
                Rectangle::new(
                    [(0.0, a), (1.0, b)],
                    diverging(0.5 * (a + b) / scale).filled(),
                )
            }))?;
        }
        Ok(())
    }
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
        assert_eq!(tick_label(3.0, true), "1e3");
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
