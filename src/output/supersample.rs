//! Anti-aliased PNGs by 2 x 2 supersampling: plotters' bitmap backend draws lines, polygons and
//! circles without anti-aliasing (plotters issue #350), so a figure is drawn at twice the size
//! (coordinates, stroke widths and radii doubled) and box-filtered down. Text keeps plotters'
//! own anti-aliased glyphs: it is rasterised at the figure's size and each pixel covers its 2 x 2
//! block, so it comes out as it would at 1x.

use plotters::prelude::*;
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

/// The supersampling factor.
const F: i32 = 2;

/// A backend of the figure's size drawing into a bitmap backend `F` times as large.
pub(super) struct Supersampled<'a> {
    inner: BitMapBackend<'a>,
    size: (u32, u32),
}

impl<'a> Supersampled<'a> {
    /// Draw a `size` figure into `buffer` (RGB, `F^2` times the pixels of `size`).
    pub(super) fn new(buffer: &'a mut [u8], size: (u32, u32)) -> Supersampled<'a> {
        let big = (size.0 * F as u32, size.1 * F as u32);
        Supersampled {
            inner: BitMapBackend::with_buffer(buffer, big),
            size,
        }
    }
}

/// The RGB buffer a [`Supersampled`] backend of `size` draws into (white).
pub(super) fn buffer(size: (u32, u32)) -> Vec<u8> {
    vec![255; (size.0 * size.1) as usize * (F * F) as usize * 3]
}

/// Box-filter the supersampled RGB `big` down to `size` (rounded to nearest).
pub(super) fn downsample(big: &[u8], size: (u32, u32)) -> Vec<u8> {
    let (w, h) = (size.0 as usize, size.1 as usize);
    let f = F as usize;
    let stride = w * f * 3;
    let mut out = vec![0u8; w * h * 3];
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let mut sum = 0u32;
                for dy in 0..f {
                    for dx in 0..f {
                        sum += big[(y * f + dy) * stride + (x * f + dx) * 3 + c] as u32;
                    }
                }
                let n = (f * f) as u32;
                out[(y * w + x) * 3 + c] = ((sum + n / 2) / n) as u8;
            }
        }
    }
    out
}

/// A style with its stroke width scaled.
struct Scaled<'s, S: BackendStyle>(&'s S);

impl<S: BackendStyle> BackendStyle for Scaled<'_, S> {
    fn color(&self) -> BackendColor {
        self.0.color()
    }
    fn stroke_width(&self) -> u32 {
        self.0.stroke_width() * F as u32
    }
}

/// A point's position in the big picture: the centre of its `F x F` block.
fn up(p: BackendCoord) -> BackendCoord {
    (p.0 * F + F / 2, p.1 * F + F / 2)
}

type Res<'a> = Result<(), DrawingErrorKind<<BitMapBackend<'a> as DrawingBackend>::ErrorType>>;

impl<'a> DrawingBackend for Supersampled<'a> {
    type ErrorType = <BitMapBackend<'a> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }

    fn ensure_prepared(&mut self) -> Res<'a> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Res<'a> {
        self.inner.present()
    }

    fn draw_pixel(&mut self, point: BackendCoord, color: BackendColor) -> Res<'a> {
        for dy in 0..F {
            for dx in 0..F {
                self.inner
                    .draw_pixel((point.0 * F + dx, point.1 * F + dy), color)?;
            }
        }
        Ok(())
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Res<'a> {
        if style.stroke_width() == 1 {
            // A 1 px line is an F px band in the big picture: F parallel 1 px lines.
            let (dx, dy) = ((to.0 - from.0).abs(), (to.1 - from.1).abs());
            for k in 0..F {
                let off = if dx >= dy { (0, k) } else { (k, 0) };
                let (a, b) = (
                    (from.0 * F + off.0, from.1 * F + off.1),
                    (to.0 * F + off.0, to.1 * F + off.1),
                );
                self.inner.draw_line(a, b, &style.color())?;
            }
            return Ok(());
        }
        self.inner.draw_line(up(from), up(to), &Scaled(style))
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Res<'a> {
        let a = (upper_left.0 * F, upper_left.1 * F);
        let b = (bottom_right.0 * F + F - 1, bottom_right.1 * F + F - 1);
        if fill {
            // The bitmap backend fills [a, b) in x and y: scale the ends as they are.
            let end = (bottom_right.0 * F, bottom_right.1 * F);
            return self.inner.draw_rect(a, end, style, true);
        }
        for k in 0..(style.stroke_width().max(1) as i32 * F) {
            let (a, b) = ((a.0 + k, a.1 + k), (b.0 - k, b.1 - k));
            self.inner.draw_rect(a, b, &style.color(), false)?;
        }
        Ok(())
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Res<'a> {
        if style.stroke_width() == 1 {
            let mut last: Option<BackendCoord> = None;
            for p in path {
                if let Some(q) = last {
                    self.draw_line(q, p, style)?;
                }
                last = Some(p);
            }
            return Ok(());
        }
        self.inner
            .draw_path(path.into_iter().map(up), &Scaled(style))
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Res<'a> {
        self.inner
            .draw_circle(up(center), radius * F as u32, &Scaled(style), fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Res<'a> {
        self.inner.fill_polygon(vert.into_iter().map(up), style)
    }

    fn estimate_text_size<TStyle: BackendTextStyle>(
        &self,
        text: &str,
        style: &TStyle,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        self.inner.estimate_text_size(text, style)
    }

    fn blit_bitmap(&mut self, pos: BackendCoord, (iw, ih): (u32, u32), src: &[u8]) -> Res<'a> {
        let (bw, bh) = (iw as usize * F as usize, ih as usize * F as usize);
        let mut big = vec![0u8; bw * bh * 3];
        for y in 0..bh {
            for x in 0..bw {
                let s = ((y / F as usize) * iw as usize + x / F as usize) * 3;
                big[(y * bw + x) * 3..(y * bw + x) * 3 + 3].copy_from_slice(&src[s..s + 3]);
            }
        }
        self.inner
            .blit_bitmap((pos.0 * F, pos.1 * F), (bw as u32, bh as u32), &big)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_diagonal_line_gets_intermediate_shades_and_a_filled_box_stays_exact() {
        let size = (40, 40);
        let mut big = buffer(size);
        {
            let root = Supersampled::new(&mut big, size).into_drawing_area();
            root.draw(&Rectangle::new([(0, 0), (9, 9)], BLACK.filled()))
                .unwrap();
            let style = plotters::style::Color::stroke_width(&BLACK, 2);
            root.draw(&PathElement::new(vec![(10, 12), (39, 30)], style))
                .unwrap();
            root.present().unwrap();
        }
        let small = downsample(&big, size);
        let px = |x: usize, y: usize| small[(y * 40 + x) * 3];
        // The box covers the pixels it covers at 1x, exactly.
        let mut one = vec![255u8; 40 * 40 * 3];
        {
            let root = BitMapBackend::with_buffer(&mut one, size).into_drawing_area();
            root.draw(&Rectangle::new([(0, 0), (9, 9)], BLACK.filled()))
                .unwrap();
            root.present().unwrap();
        }
        // (a ring one pixel beyond the box, short of the line's anti-aliased edge at (10, 12))
        for y in 0..11 {
            for x in 0..11 {
                if x < 10 || y < 10 {
                    assert_eq!(px(x, y), one[(y * 40 + x) * 3], "({x}, {y})");
                }
            }
        }
        // The slanted line's edge pixels are grey: anti-aliased.
        let greys = (10..40)
            .flat_map(|x| (10..35).map(move |y| (x, y)))
            .filter(|&(x, y)| (1..255).contains(&px(x, y)))
            .count();
        assert!(greys > 20, "only {greys} intermediate pixels");
    }
}
