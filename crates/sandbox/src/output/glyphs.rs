//! Text for the plots: a plotters backend wrapper that lays glyphs out correctly.
//!
//! plotters 0.3.7 draws `ab_glyph` text by rasterising each glyph into its pixel bounding box
//! and pasting that box at the pen position, truncated to whole pixels. The box starts at the
//! glyph's left side bearing, which plotters drops, while the pen still advances by the full
//! advance width: every glyph moves left by its own bearing, so the gaps between letters are
//! off by the difference of two bearings. In DejaVu Sans `m` has a wide bearing and `e`, `t`
//! narrow ones, hence "tim e" and "tim e [s]" on every axis of `fig2.png`.
//!
//! [`GlyphBackend`] wraps any backend and replaces its `draw_text` and `estimate_text_size`:
//! each glyph is outlined at its subpixel pen position (advances and kerning as plotters
//! measures them, so plotters' own layout estimates stay valid) and drawn at its true pixel
//! bounds. The layout box keeps plotters' height (size / 1.24) and puts the baseline so that
//! capitals are centred in it: tick labels sit on their ticks. One font is used for every
//! family and style: the embedded DejaVu Sans.

use ab_glyph::{point, Font, FontRef, GlyphId, PxScale, ScaleFont};
use plotters::prelude::DrawingBackend;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind};

/// DejaVu Sans 2.37 (Bitstream Vera licence, see `assets/fonts/LICENSE-DejaVu.txt`).
pub(crate) static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// plotters' line height for a font size (`FontDataInternal::estimate_layout`).
const LINE_HEIGHT_PER_SIZE: f64 = 1.0 / 1.24;

/// Pen positions of the glyphs of a line of text, from x = 0, and the advance width.
pub(crate) struct GlyphRun {
    pub glyphs: Vec<(GlyphId, f32)>,
    pub width: f32,
}

/// Lays out `text` on one line at pixel size `size`: advance widths plus kerning, as plotters
/// measures text.
pub(crate) fn layout(font: &FontRef<'_>, size: f32, text: &str) -> GlyphRun {
    let scaled = font.as_scaled(PxScale::from(size));
    let mut glyphs = Vec::with_capacity(text.len());
    let mut pen = 0.0f32;
    let mut prev: Option<GlyphId> = None;
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(p) = prev {
            pen += scaled.kern(p, id);
        }
        glyphs.push((id, pen));
        pen += scaled.h_advance(id);
        prev = Some(id);
    }
    GlyphRun { glyphs, width: pen }
}

/// The embedded font, parsed once.
pub(crate) fn font() -> &'static FontRef<'static> {
    use std::sync::OnceLock;
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    // The font is compiled in and checked by a test; it cannot fail to parse at run time.
    FONT.get_or_init(|| FontRef::try_from_slice(DEJAVU_SANS).expect("the embedded DejaVu Sans parses"))
}

/// A backend that draws text with correct glyph placement (see the module docs) and passes
/// everything else to `B`.
pub struct GlyphBackend<B> {
    inner: B,
    font: &'static FontRef<'static>,
}

impl<B> GlyphBackend<B> {
    /// Wraps `inner`.
    pub fn new(inner: B) -> Self {
        Self { inner, font: font() }
    }

    /// Layout box `(width, height)` and baseline of `text` at `size`, px.
    fn metrics(&self, text: &str, size: f64) -> (GlyphRun, i32, i32, f32) {
        let run = layout(self.font, size as f32, text);
        let height = (size * LINE_HEIGHT_PER_SIZE) as i32;
        // Capitals centred in the box: baseline = box centre + half the cap height.
        let scaled = self.font.as_scaled(PxScale::from(size as f32));
        let cap =
            self.font.outline_glyph(scaled.scaled_glyph('H')).map_or(0.7 * size as f32, |g| g.px_bounds().height());
        let baseline = 0.5 * (height as f32 + cap);
        let width = run.width.round() as i32;
        (run, width, height, baseline)
    }
}

impl<B: DrawingBackend> DrawingBackend for GlyphBackend<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.blit_bitmap(pos, size, src)
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        let (_, width, height, _) = self.metrics(text, style.size());
        Ok((width.max(0) as u32, height.max(0) as u32))
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let size = style.size();
        let (run, width, height, baseline) = self.metrics(text, size);
        let anchor = style.anchor();
        let dx = match anchor.h_pos {
            HPos::Left => 0,
            HPos::Right => -width,
            HPos::Center => -width / 2,
        };
        let dy = match anchor.v_pos {
            VPos::Top => 0,
            VPos::Center => -height / 2,
            VPos::Bottom => -height,
        };
        let transform = style.transform();
        let (w, h) = self.inner.get_size();
        let font = self.font;
        let scale = PxScale::from(size as f32);
        let mut result = Ok(());
        for &(id, pen) in &run.glyphs {
            let glyph = id.with_scale_and_position(scale, point(pen, baseline));
            let Some(outlined) = font.outline_glyph(glyph) else { continue };
            let bounds = outlined.px_bounds();
            let (x0, y0) = (bounds.min.x as i32, bounds.min.y as i32);
            outlined.draw(|gx, gy, coverage| {
                if result.is_err() || coverage <= 0.0 {
                    return;
                }
                let (x, y) = transform.transform(x0 + gx as i32 + dx, y0 + gy as i32 + dy);
                let (x, y) = (pos.0 + x, pos.1 + y);
                if x >= 0 && y >= 0 && (x as u32) < w && (y as u32) < h {
                    let c = BackendColor { alpha: color.alpha * f64::from(coverage.min(1.0)), rgb: color.rgb };
                    result = self.inner.draw_pixel((x, y), c);
                }
            });
            if result.is_err() {
                break;
            }
        }
        result
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::*;

    #[test]
    fn the_embedded_font_parses_and_lays_out_like_plotters() {
        let f = FontRef::try_from_slice(DEJAVU_SANS).unwrap();
        let run = layout(&f, 20.0, "time");
        assert_eq!(run.glyphs.len(), 4);
        assert_eq!(run.glyphs[0].1, 0.0);
        // Pens strictly increase by the advances (no kerning pair in "time").
        let s = f.as_scaled(PxScale::from(20.0));
        let adv: f32 = "time".chars().map(|c| s.h_advance(s.glyph_id(c))).sum();
        assert!((run.width - adv).abs() < 1e-3);
    }

    const W: u32 = 200;
    const H: u32 = 60;
    const SIZE: f64 = 40.0;
    const X0: i32 = 10;

    /// "time" drawn at size 40 from x = 10, through `GlyphBackend` or plotters' own text path.
    fn render(fixed: bool) -> Vec<u8> {
        crate::output::register_fonts().unwrap();
        let mut buf = vec![255u8; (W * H * 3) as usize];
        {
            let style = TextStyle::from((crate::output::figure::FONT, SIZE)).color(&BLACK);
            let bitmap = BitMapBackend::with_buffer(&mut buf, (W, H));
            if fixed {
                let root = GlyphBackend::new(bitmap).into_drawing_area();
                root.draw_text("time", &style, (X0, 10)).unwrap();
                root.present().unwrap();
            } else {
                let root = bitmap.into_drawing_area();
                root.draw_text("time", &style, (X0, 10)).unwrap();
                root.present().unwrap();
            }
        }
        buf
    }

    /// Column ranges `[start, end)` that hold ink (any channel darker than 160).
    fn ink_runs(buf: &[u8]) -> Vec<(i32, i32)> {
        let inked = |x: u32| (0..H).any(|y| buf[((y * W + x) * 3) as usize] < 160);
        let mut runs = Vec::new();
        let mut start = None;
        for x in 0..W {
            match (inked(x), start) {
                (true, None) => start = Some(x as i32),
                (false, Some(s)) => {
                    runs.push((s, x as i32));
                    start = None;
                }
                _ => {}
            }
        }
        runs
    }

    /// Where each glyph's ink starts by the font's metrics: pen + left side bearing.
    fn expected_starts() -> Vec<f32> {
        let f = font();
        let s = f.as_scaled(PxScale::from(SIZE as f32));
        layout(f, SIZE as f32, "time").glyphs.iter().map(|&(id, pen)| X0 as f32 + pen + s.h_side_bearing(id)).collect()
    }

    fn spaced_by_the_font(buf: &[u8]) -> Result<(), String> {
        let runs = ink_runs(buf);
        let want = expected_starts();
        if runs.len() != want.len() {
            return Err(format!("{} separate letters, want {}: {runs:?}", runs.len(), want.len()));
        }
        for ((start, _), w) in runs.iter().zip(&want) {
            if (*start as f32 - w).abs() > 1.0 {
                return Err(format!("letter starts at x = {start}, the font puts it at {w:.2}: {runs:?} vs {want:?}"));
            }
        }
        Ok(())
    }

    /// The cause of "tim e" in fig2.png: plotters pastes each glyph at its pen position without
    /// the side bearing. Our backend puts every letter where the font's metrics do; plotters'
    /// own path fails the same check.
    #[test]
    fn letters_are_spaced_by_the_font_metrics() {
        spaced_by_the_font(&render(true)).unwrap();
        let old = spaced_by_the_font(&render(false));
        assert!(old.is_err(), "plotters' own text path passes the spacing check: {old:?}");
        eprintln!("plotters' own text path: {}", old.unwrap_err());
    }
}
