//! Colour maps of a scalar on a 2-D grid (stability and robustness maps) with the boundary
//! lines between classes, by marching squares, drawn with the axes and fonts of
//! [`super::plot`].

use super::plot::*;
use plotters::coord::Shift;
use plotters::prelude::*;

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
    /// Contour lines: name and segments in transformed coordinates (log10 on a log axis), e.g.
    /// from [`contour_segments`].
    pub boundaries: Vec<(String, Vec<Segment>)>,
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

/// The zero contour of `field` (row-major over centres `xs` x `ys`) by marching squares: in each
/// square of four neighbouring centres, the points where `field` changes sign on an edge
/// (linear interpolation) joined pairwise; a saddle (two opposite corners of each sign) is split
/// by the sign of the mean. Squares with an undefined (`NaN`) corner draw nothing.
pub fn contour_segments(xs: &[f64], ys: &[f64], field: &[f64]) -> Vec<Segment> {
    contour_segments_refined(xs, ys, field, |_, _, t| t)
}

/// A contour segment between two points.
pub type Segment = [(f64, f64); 2];

/// [`contour_segments`] with each crossing's position on its edge from `refine(a, b, t)`: `a`,
/// `b` the row-major indices of the edge's two centres, `t` the linear interpolation's fraction
/// from `a` to `b`; the result is the fraction used.
pub fn contour_segments_refined(
    xs: &[f64],
    ys: &[f64],
    field: &[f64],
    mut refine: impl FnMut(usize, usize, f64) -> f64,
) -> Vec<Segment> {
    let (nx, ny) = (xs.len(), ys.len());
    let mut out = Vec::new();
    if nx < 2 || ny < 2 || field.len() != nx * ny {
        return out;
    }
    let at = |ix: usize, iy: usize| field[iy * nx + ix];
    for iy in 0..ny - 1 {
        for ix in 0..nx - 1 {
            // Corners counter-clockwise: (x0,y0), (x1,y0), (x1,y1), (x0,y1).
            let c = [
                (xs[ix], ys[iy], at(ix, iy)),
                (xs[ix + 1], ys[iy], at(ix + 1, iy)),
                (xs[ix + 1], ys[iy + 1], at(ix + 1, iy + 1)),
                (xs[ix], ys[iy + 1], at(ix, iy + 1)),
            ];
            let flat = [
                iy * nx + ix,
                iy * nx + ix + 1,
                (iy + 1) * nx + ix + 1,
                (iy + 1) * nx + ix,
            ];
            if c.iter().any(|p| p.2.is_nan()) {
                continue;
            }
            let pos = |p: &(f64, f64, f64)| p.2 >= 0.0;
            let mut points = Vec::with_capacity(4);
            for e in 0..4 {
                let (a, b) = (c[e], c[(e + 1) % 4]);
                if pos(&a) != pos(&b) {
                    let t = refine(flat[e], flat[(e + 1) % 4], a.2 / (a.2 - b.2));
                    points.push((e, (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1))));
                }
            }
            match points.len() {
                2 => out.push([points[0].1, points[1].1]),
                4 => {
                    // Saddle: the mean decides which corners connect.
                    let mean = c.iter().map(|p| p.2).sum::<f64>() / 4.0;
                    let corner0_pos = pos(&c[0]);
                    if (mean >= 0.0) == corner0_pos {
                        out.push([points[0].1, points[1].1]);
                        out.push([points[2].1, points[3].1]);
                    } else {
                        out.push([points[3].1, points[0].1]);
                        out.push([points[1].1, points[2].1]);
                    }
                }
                _ => {}
            }
        }
    }
    out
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
            .build_cartesian_2d(
                axis(ex[0], ex[nx], self.log_x),
                axis(ey[0], ey[ny], self.log_y),
            )?;
        let xf = labeller(ex[0], ex[nx], self.log_x);
        let yf = labeller(ey[0], ey[ny], self.log_y);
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
            // One bitmap for all cells (an SVG carries it as one embedded PNG image).
            let scale = if self.scale > 0.0 { self.scale } else { 1.0 };
            let (px, py) = chart.plotting_area().get_pixel_range();
            let (w, h) = (
                (px.end - px.start).max(1) as usize,
                (py.end - py.start).max(1) as usize,
            );
            let mut buf = vec![0u8; 3 * w * h];
            let cell = |edges: &[f64], v: f64| -> usize {
                edges[1..edges.len() - 1].partition_point(|e| *e <= v)
            };
            let ix_of: Vec<usize> = (0..w)
                .map(|i| cell(&ex, ex[0] + (i as f64 + 0.5) / w as f64 * (ex[nx] - ex[0])))
                .collect();
            for j in 0..h {
                let y = ey[ny] - (j as f64 + 0.5) / h as f64 * (ey[ny] - ey[0]);
                let iy = cell(&ey, y);
                for (i, &ix) in ix_of.iter().enumerate() {
                    let RGBColor(r, g, b) = match self.z.get(iy * nx + ix).copied().flatten() {
                        Some(v) => diverging(v / scale),
                        None => RGBColor(190, 190, 190),
                    };
                    buf[3 * (j * w + i)..3 * (j * w + i) + 3].copy_from_slice(&[r, g, b]);
                }
            }
            if let Some(image) = BitMapElement::<_>::with_owned_buffer(
                (px.start, py.start),
                (w as u32, h as u32),
                buf,
            ) {
                main.draw(&image)?;
            }
        }
        for (k, (name, field)) in self.boundaries.iter().enumerate() {
            let color = if with_cells && k == 0 {
                BLACK.to_rgba()
            } else {
                PALETTE[k % PALETTE.len()].to_rgba()
            };
            let style = ShapeStyle {
                color,
                filled: false,
                stroke_width: 2,
            };
            let segments = field.clone();
            // A boundary that does not cross this map says so, rather than a legend entry
            // for a line the reader cannot find.
            let label = if segments.is_empty() {
                format!("{name} (none in this range)")
            } else {
                name.clone()
            };
            chart
                .draw_series(
                    segments
                        .into_iter()
                        .map(move |s| PathElement::new(s.to_vec(), style)),
                )?
                .label(label)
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
            self.draw_colour_bar(&bar)?;
        }
        Ok(())
    }
}

impl HeatMap {
    /// The colour bar beside the map: the diverging scale from `-scale` to `scale`.
    fn draw_colour_bar<DB: DrawingBackend>(
        &self,
        bar: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let scale = if self.scale > 0.0 { self.scale } else { 1.0 };
        let mut cb = ChartBuilder::on(bar)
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
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn marching_squares_follow_the_zero_contour() {
        // f = x - 0.3 on a 3 x 3 grid of centres at 0, 0.5, 1: the contour is the line x = 0.3.
        let xs = [0.0, 0.5, 1.0];
        let f: Vec<f64> = (0..9).map(|i| xs[i % 3] - 0.3).collect();
        let segs = contour_segments(&xs, &xs, &f);
        // A refinement moves the crossing along its edge: here onto x = 0.4.
        let moved = contour_segments_refined(&xs, &xs, &f, |a, b, _| if a < b { 0.8 } else { 0.2 });
        assert!(moved.iter().all(|s| (s[0].0 - 0.4).abs() < 1e-12));
        assert_eq!(segs.len(), 2);
        for s in &segs {
            assert!(
                (s[0].0 - 0.3).abs() < 1e-12 && (s[1].0 - 0.3).abs() < 1e-12,
                "{s:?}"
            );
        }
        // No sign change: no segment.
        assert!(contour_segments(&xs, &xs, &[1.0; 9]).is_empty());
    }
}
