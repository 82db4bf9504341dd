//! The one way every plot of the sandbox is drawn: a [`Panel`] (title, axes with units, curves,
//! legend) on a PNG [`write_figure`] opens. `fig2.png`, `sweep.png` and `sandbox plot` all go
//! through [`draw_panel`].
//!
//! * Axis labels carry their unit (`time [s]`), read from the channel names ([`super::units`]).
//! * The legend goes into the corner of the plotting area where it hides the fewest curve
//!   pixels (none, where such a corner exists), so it never covers the last point of a sweep.
//! * Non-finite values break a curve instead of drawing a spike to the border.
//! * [`Missing`] values (a failed sweep variant) are drawn as a labelled cross on the x axis,
//!   and listed in the legend, rather than left out.
//! * Text goes through [`GlyphBackend`] with the embedded DejaVu Sans, so plots look the same on
//!   every machine and letters are spaced by the font's metrics.

use std::io;
use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::glyphs::{GlyphBackend, DEJAVU_SANS};

/// The backend of every sandbox plot.
pub(crate) type Backend<'a> = GlyphBackend<BitMapBackend<'a>>;
/// A drawing area of a sandbox plot, in pixels.
pub(crate) type Area<'a> = DrawingArea<Backend<'a>, Shift>;

/// The font family name the plots ask plotters for.
pub(crate) const FONT: &str = "sans-serif";

/// Registers the embedded font as plotters' `"sans-serif"` family (all styles). Every plot
/// function calls it; plotters' text measurement of legends and multi-line text uses it.
pub fn register_fonts() -> io::Result<()> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        for style in [FontStyle::Normal, FontStyle::Bold] {
            plotters::style::register_font(FONT, style, DEJAVU_SANS)
                .map_err(|_| "the embedded DejaVu Sans font cannot be parsed".to_string())?;
        }
        Ok(())
    })
    .clone()
    .map_err(io::Error::other)
}

/// Tab10 colours without its grey: distinct on white and for the common colour-vision
/// deficiencies.
pub(crate) const PALETTE: [RGBColor; 9] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
];
/// x, y, z in the usual red, green, blue.
pub(crate) const XYZ: [RGBColor; 3] = [RGBColor(214, 39, 40), RGBColor(44, 160, 44), RGBColor(31, 119, 180)];
/// Colour of [`Missing`] marks.
pub(crate) const MISSING_COLOR: RGBColor = RGBColor(200, 0, 0);

/// Where a curve gets markers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Markers {
    /// A plain line.
    None,
    /// A dot at every point (sweeps with few points).
    Every,
    /// A dot at the first point: where an XY path starts.
    Start,
}

/// One curve of a panel.
#[derive(Clone, Debug)]
pub(crate) struct Line {
    /// Legend text.
    pub label: String,
    pub color: RGBColor,
    /// Points in data coordinates; a non-finite coordinate breaks the line there.
    pub points: Vec<(f64, f64)>,
    pub markers: Markers,
}

/// An x at which a value is missing (a failed sweep variant): a cross on the x axis with a
/// short label above it.
#[derive(Clone, Debug)]
pub(crate) struct Missing {
    pub x: f64,
    pub label: String,
}

/// One chart of a figure.
pub(crate) struct Panel<'a> {
    pub title: &'a str,
    /// Axis descriptions with their units (see [`super::units::axis_label`]).
    pub x_label: &'a str,
    pub y_label: &'a str,
    /// The x range; `None` takes it from the data (and the missing marks), padded 5 %.
    pub x_range: Option<(f64, f64)>,
    /// Whether the y range must hold zero (errors, velocities); otherwise it fits the data.
    pub y_zero: bool,
    /// A fixed y range (a pass rate: [0, 1]); `None` takes it from the data.
    pub y_range: Option<(f64, f64)>,
    pub lines: &'a [Line],
    pub missing: &'a [Missing],
    /// Legend text of the missing marks.
    pub missing_legend: &'a str,
    /// Text drawn inside a chart with no curve.
    pub empty_note: Option<&'a str>,
}

/// Where a panel's data landed on the image, for tests and callers that annotate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PanelGeometry {
    /// Plotting area in image pixels: left, top, right, bottom (exclusive).
    pub plot_px: (i32, i32, i32, i32),
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    /// The legend box in image pixels, when drawn.
    pub legend_px: Option<(i32, i32, i32, i32)>,
}

impl PanelGeometry {
    /// The image pixel of a data point (y grows downwards).
    pub fn to_px(&self, x: f64, y: f64) -> (f64, f64) {
        let (l, t, r, b) = self.plot_px;
        let fx = (x - self.x_range.0) / (self.x_range.1 - self.x_range.0);
        let fy = (y - self.y_range.0) / (self.y_range.1 - self.y_range.0);
        (l as f64 + fx * (r - 1 - l) as f64, b as f64 - 1.0 - fy * (b - 1 - t) as f64)
    }
}

/// Opens a `width × height` PNG at `path`, white, lets `draw` fill it, and writes it. Errors
/// name the file.
pub(crate) fn write_figure<T>(
    path: &Path,
    (width, height): (u32, u32),
    draw: impl FnOnce(&Area<'_>) -> Result<T, String>,
) -> io::Result<T> {
    register_fonts()?;
    let err = |e: String| io::Error::other(format!("drawing {}: {e}", path.display()));
    let root = GlyphBackend::new(BitMapBackend::new(path, (width, height))).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let out = draw(&root).map_err(err)?;
    let presented = root.present();
    // A backend that was not saved tries again when dropped: drop it before cleaning up.
    drop(root);
    if let Err(e) = presented {
        // The encoder opened (and truncated) the file before it failed: leave no partial PNG.
        let _ = std::fs::remove_file(path);
        return Err(io::Error::other(written_error(e)));
    }
    Ok(out)
}

/// Why the PNG could not be written, in words: the encoder's or the file system's own message
/// (`No space left on device (os error 28)`), not the backend's Debug text of it.
fn written_error(e: DrawingAreaErrorKind<plotters_bitmap::BitMapBackendError>) -> String {
    use plotters_backend::DrawingErrorKind;
    use plotters_bitmap::BitMapBackendError;
    match e {
        DrawingAreaErrorKind::BackendError(DrawingErrorKind::DrawingError(BitMapBackendError::ImageError(e))) => {
            e.to_string()
        }
        DrawingAreaErrorKind::BackendError(DrawingErrorKind::DrawingError(BitMapBackendError::IOError(e))) => {
            e.to_string()
        }
        other => other.to_string(),
    }
}

/// A range that holds every finite value (and zero with `zero`), padded `pad` each side; a
/// single value gets a range around it.
fn data_range(values: impl Iterator<Item = f64>, zero: bool, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = if zero { (0.0f64, 0.0f64) } else { (f64::INFINITY, f64::NEG_INFINITY) };
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span <= 0.0 {
        let half = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return (lo - half, hi + half);
    }
    (lo - pad * span, hi + pad * span)
}

/// An error of drawing the figure at `path` (feasibility.png draws with plotters directly).
pub(crate) fn plot_err<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> io::Error + '_ {
    move |e| io::Error::other(format!("drawing {}: {e}", path.display()))
}

/// Decimals that tell apart the ~6 labels over a span.
pub(crate) fn decimals(span: f64) -> usize {
    let step = span / 6.0;
    if step.is_nan() || step <= 0.0 {
        return 2;
    }
    (-step.log10().floor()).clamp(0.0, 8.0) as usize
}

/// `v` with `decimals` decimals, without the "-0.0" that a tick a rounding error below zero
/// would get; from 10⁶ up in scientific notation with at most three decimals (`3e15`,
/// `2.5e7`), so that a diverged run's axis reads instead of running to 16 digits.
pub(crate) fn tick_label(v: f64, decimals: usize) -> String {
    if v.abs() >= 1e6 && v.is_finite() {
        let s = format!("{v:.3e}");
        let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        return format!("{mantissa}e{exponent}");
    }
    let s = format!("{v:.decimals$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_string(),
        _ => s,
    }
}

/// The runs of finite points of a curve.
fn finite_runs(points: &[(f64, f64)]) -> impl Iterator<Item = &[(f64, f64)]> {
    points.split(|p| !(p.0.is_finite() && p.1.is_finite())).filter(|run| !run.is_empty())
}

fn draw_err<E: std::fmt::Display>(what: &'static str) -> impl Fn(E) -> String {
    move |e| format!("{what}: {e}")
}

const TICK_FONT: u32 = 15;
const DESC_FONT: u32 = 17;
const LEGEND_FONT: u32 = 15;

/// Draws `panel` into `area` and says where its data went.
pub(crate) fn draw_panel(area: &Area<'_>, panel: &Panel<'_>) -> Result<PanelGeometry, String> {
    let all_points = || panel.lines.iter().flat_map(|l| l.points.iter().copied());
    let (x0, x1) = match panel.x_range {
        Some((a, b)) if b > a => (a, b),
        Some((a, _)) => (a - 0.5, a + 0.5),
        None => data_range(all_points().map(|p| p.0).chain(panel.missing.iter().map(|m| m.x)), false, 0.05),
    };
    let (y0, y1) = match panel.y_range {
        Some((a, b)) if b > a => (a, b),
        _ => data_range(all_points().map(|p| p.1), panel.y_zero, 0.06),
    };
    let (xd, yd) = (decimals(x1 - x0), decimals(y1 - y0));
    let x_fmt = move |v: &f64| tick_label(*v, xd);
    let y_fmt = move |v: &f64| tick_label(*v, yd);

    // Room for the widest y tick label, the axis description and their gaps.
    let tick_style = TextStyle::from((FONT, TICK_FONT));
    let widest = [y0, y1, 0.5 * (y0 + y1)]
        .iter()
        .map(|v| area.estimate_text_size(&y_fmt(v), &tick_style).map_or(60, |s| s.0))
        .max()
        .unwrap_or(60);
    let y_label_area = (widest + DESC_FONT + 34).max(78);
    // The last x tick label is centred on the right border: leave room for its half.
    let x_half = [x0, x1]
        .iter()
        .map(|v| area.estimate_text_size(&x_fmt(v), &tick_style).map_or(0, |s| s.0 / 2))
        .max()
        .unwrap_or(0);
    let right_margin = (x_half + 6).max(14);

    let mut chart = ChartBuilder::on(area)
        .caption(panel.title, (FONT, 24))
        .margin(14)
        .margin_right(right_margin)
        .x_label_area_size(48)
        .y_label_area_size(y_label_area)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(draw_err("chart"))?;
    chart
        .configure_mesh()
        .x_desc(panel.x_label)
        .y_desc(panel.y_label)
        .x_labels(10)
        .y_labels(7)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style((FONT, TICK_FONT))
        .axis_desc_style((FONT, DESC_FONT))
        .bold_line_style(RGBColor(220, 220, 220))
        .light_line_style(RGBColor(242, 242, 242))
        .draw()
        .map_err(draw_err("axes"))?;
    if y0 < 0.0 && y1 > 0.0 {
        chart
            .draw_series(LineSeries::new([(x0, 0.0), (x1, 0.0)], RGBColor(120, 120, 120).stroke_width(1)))
            .map_err(draw_err("zero line"))?;
    }
    for line in panel.lines {
        let color = line.color;
        for run in finite_runs(&line.points) {
            chart
                .draw_series(LineSeries::new(run.iter().copied(), color.stroke_width(2)))
                .map_err(draw_err("curve"))?;
        }
        let dots: Box<dyn Iterator<Item = (f64, f64)>> = match line.markers {
            Markers::None => Box::new(std::iter::empty()),
            Markers::Every => Box::new(finite_runs(&line.points).flatten().copied()),
            Markers::Start => Box::new(finite_runs(&line.points).flatten().copied().take(1)),
        };
        chart.draw_series(dots.map(|p| Circle::new(p, 5, color.filled()))).map_err(draw_err("markers"))?;
    }
    // Missing values: a cross on the x axis (a little above it, so the axis line does not hide
    // it), labelled above.
    let mark_y = y0 + 0.04 * (y1 - y0);
    for m in panel.missing.iter().filter(|m| m.x.is_finite()) {
        chart
            .draw_series(std::iter::once(Cross::new((m.x, mark_y), 7, MISSING_COLOR.stroke_width(3))))
            .map_err(draw_err("missing mark"))?;
        let style = TextStyle::from((FONT, 14)).color(&MISSING_COLOR).pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Bottom,
        ));
        chart
            .draw_series(std::iter::once(Text::new(m.label.clone(), (m.x, y0 + 0.09 * (y1 - y0)), style)))
            .map_err(draw_err("missing label"))?;
    }
    if let Some(note) = panel.empty_note {
        chart
            .draw_series(std::iter::once(Text::new(
                note.to_string(),
                (x0 + 0.05 * (x1 - x0), 0.5 * (y0 + y1)),
                (FONT, 18),
            )))
            .map_err(draw_err("note"))?;
    }

    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let mut geometry = PanelGeometry {
        plot_px: (xr.start, yr.start, xr.end, yr.end),
        x_range: (x0, x1),
        y_range: (y0, y1),
        legend_px: None,
    };
    geometry.legend_px = draw_legend(area, panel, &geometry)?;
    Ok(geometry)
}

/// One legend row: a curve's stroke (and dot) or the missing-value cross.
enum Swatch {
    Line(RGBColor, Markers),
    Cross,
}

const LEGEND_PAD: i32 = 8;
const LEGEND_ROW: i32 = 21;
const SWATCH_W: i32 = 26;
/// Distance of the legend from the plotting area's border.
const LEGEND_INSET: i32 = 6;

/// Draws the legend in the corner of the plotting area that hides the fewest curve pixels.
fn draw_legend(
    area: &Area<'_>,
    panel: &Panel<'_>,
    geometry: &PanelGeometry,
) -> Result<Option<(i32, i32, i32, i32)>, String> {
    let mut rows: Vec<(&str, Swatch)> =
        panel.lines.iter().map(|l| (l.label.as_str(), Swatch::Line(l.color, l.markers))).collect();
    if !panel.missing.is_empty() {
        rows.push((panel.missing_legend, Swatch::Cross));
    }
    if rows.is_empty() {
        return Ok(None);
    }
    let style = TextStyle::from((FONT, LEGEND_FONT));
    let text_w = rows.iter().map(|(t, _)| area.estimate_text_size(t, &style).map_or(0, |s| s.0 as i32)).max();
    let w = 2 * LEGEND_PAD + SWATCH_W + 8 + text_w.unwrap_or(0);
    let h = 2 * LEGEND_PAD + LEGEND_ROW * rows.len() as i32 - 4;

    // Curve pixels, sampled every ~2 px along each segment, and the missing marks.
    let mut occupied: Vec<(f64, f64)> = Vec::new();
    for line in panel.lines {
        for run in finite_runs(&line.points) {
            let px: Vec<(f64, f64)> = run.iter().map(|&(x, y)| geometry.to_px(x, y)).collect();
            occupied.push(px[0]);
            for seg in px.windows(2) {
                let (a, b) = (seg[0], seg[1]);
                let n = ((b.0 - a.0).hypot(b.1 - a.1) / 2.0).ceil().clamp(1.0, 10_000.0) as usize;
                occupied.extend((1..=n).map(|k| {
                    let f = k as f64 / n as f64;
                    (a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1))
                }));
            }
        }
    }
    let (y0, y1) = geometry.y_range;
    for m in panel.missing {
        let (x, y) = geometry.to_px(m.x, y0 + 0.06 * (y1 - y0));
        for dy in [-20.0, -10.0, 0.0] {
            occupied.push((x, y + dy));
        }
    }
    let (l, t, r, b) = geometry.plot_px;
    let corners = [
        (r - LEGEND_INSET - w, t + LEGEND_INSET),
        (l + LEGEND_INSET, t + LEGEND_INSET),
        (r - LEGEND_INSET - w, b - LEGEND_INSET - h),
        (l + LEGEND_INSET, b - LEGEND_INSET - h),
    ];
    let hidden = |&(cx, cy): &(i32, i32)| {
        let (x0, y0, x1, y1) = ((cx - 3) as f64, (cy - 3) as f64, (cx + w + 3) as f64, (cy + h + 3) as f64);
        occupied.iter().filter(|p| p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1).count()
    };
    // The first corner among the least hiding ones (min_by_key keeps the first minimum).
    let &(cx, cy) = corners.iter().min_by_key(|c| hidden(c)).unwrap_or(&corners[0]);

    // `area` is in its own pixels; the geometry is in image pixels.
    let (bx, by) = area.get_base_pixel();
    let (cx, cy) = (cx - bx, cy - by);
    area.draw(&Rectangle::new([(cx, cy), (cx + w, cy + h)], WHITE.mix(0.9).filled())).map_err(draw_err("legend"))?;
    area.draw(&Rectangle::new([(cx, cy), (cx + w, cy + h)], RGBColor(160, 160, 160).stroke_width(1)))
        .map_err(draw_err("legend"))?;
    for (i, (text, swatch)) in rows.iter().enumerate() {
        let yc = cy + LEGEND_PAD + LEGEND_ROW * i as i32 + (LEGEND_ROW - 4) / 2;
        let xs = cx + LEGEND_PAD;
        match *swatch {
            Swatch::Line(color, markers) => {
                area.draw(&PathElement::new([(xs, yc), (xs + SWATCH_W, yc)], color.stroke_width(3)))
                    .map_err(draw_err("legend"))?;
                if markers != Markers::None {
                    area.draw(&Circle::new((xs + SWATCH_W / 2, yc), 4, color.filled())).map_err(draw_err("legend"))?;
                }
            }
            Swatch::Cross => {
                area.draw(&Cross::new((xs + SWATCH_W / 2, yc), 6, MISSING_COLOR.stroke_width(3)))
                    .map_err(draw_err("legend"))?;
            }
        }
        let text_style = style.pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Left,
            plotters::style::text_anchor::VPos::Center,
        ));
        area.draw_text(text, &text_style, (xs + SWATCH_W + 8, yc)).map_err(draw_err("legend"))?;
    }
    Ok(Some((cx + bx, cy + by, cx + bx + w, cy + by + h)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges() {
        assert_eq!(data_range([1.0, 3.0].into_iter(), false, 0.0), (1.0, 3.0));
        assert_eq!(data_range([1.0, 3.0].into_iter(), true, 0.0), (0.0, 3.0));
        assert_eq!(data_range([2.0].into_iter(), false, 0.06), (1.9, 2.1));
        assert_eq!(data_range([0.0, f64::NAN].into_iter(), false, 0.06), (-1.0, 1.0));
        assert_eq!(data_range(std::iter::empty(), false, 0.06), (-1.0, 1.0));
        assert_eq!(tick_label(-0.0001, 2), "0.00");
        assert_eq!(tick_label(-0.5, 1), "-0.5");
        // Huge values, as a diverged run logs them: short, and still told apart.
        assert_eq!(tick_label(3e15, 0), "3e15");
        assert_eq!(tick_label(-2.5e15, 0), "-2.5e15");
        assert_eq!(tick_label(1_234_567.0, 0), "1.235e6");
        assert_eq!(tick_label(999_999.0, 0), "999999");
    }

    #[test]
    fn runs_break_at_non_finite_points() {
        let p = [(0.0, 1.0), (1.0, f64::NAN), (2.0, 1.0), (3.0, 2.0), (f64::INFINITY, 0.0)];
        let runs: Vec<_> = finite_runs(&p).collect();
        assert_eq!(runs, [&p[0..1], &p[2..4]]);
    }
}
