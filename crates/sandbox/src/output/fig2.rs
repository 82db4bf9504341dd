//! Figures: the eight panels of the paper's Fig. 2 and a metric-vs-key plot for sweeps.
//!
//! Text uses the DejaVu Sans font embedded in the binary (plotters' `ab_glyph` backend), so
//! plots render identically on a machine without system fonts.

use std::io;
use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::PlotSeries;

/// Width of `fig2.png`, px.
pub const FIG2_WIDTH: u32 = 1600;
/// Height of `fig2.png`, px.
pub const FIG2_HEIGHT: u32 = 1800;

/// DejaVu Sans 2.37 (Bitstream Vera licence, see `assets/fonts/LICENSE-DejaVu.txt`).
static DEJAVU_SANS: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
pub(super) const FONT: &str = "sans-serif";

/// Registers the embedded font as plotters' `"sans-serif"` family (all styles). Called by
/// every plot function here; call it yourself before drawing text with plotters elsewhere.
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

/// Tab10-like colours: distinct on white and for the common colour-vision deficiencies.
pub(super) const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
];
/// x, y, z in the usual red, green, blue.
const XYZ: [RGBColor; 3] = [RGBColor(214, 39, 40), RGBColor(44, 160, 44), RGBColor(31, 119, 180)];

struct Line {
    label: String,
    color: RGBColor,
    points: Vec<(f64, f64)>,
    /// Draw a dot at every point (sweeps with few points).
    markers: bool,
}

pub(super) fn plot_err<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> io::Error + '_ {
    move |e| io::Error::other(format!("drawing {}: {e}", path.display()))
}

/// A range that holds every finite value and zero, padded 6 % each side.
fn y_range<'a>(values: impl Iterator<Item = &'a f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for &v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    let span = hi - lo;
    if span <= 0.0 {
        return (-1.0, 1.0);
    }
    (lo - 0.06 * span, hi + 0.06 * span)
}

/// Decimals that tell apart the ~6 labels over a span.
pub(super) fn decimals(span: f64) -> usize {
    let step = span / 6.0;
    if step.is_nan() || step <= 0.0 {
        return 2;
    }
    (-step.log10().floor()).clamp(0.0, 8.0) as usize
}

/// `v` with `decimals` decimals, without the "-0.0" that a tick a rounding error below zero
/// would get.
pub(super) fn tick_label(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_string(),
        _ => s,
    }
}

/// One chart of a figure.
struct Panel<'a> {
    title: &'a str,
    x_desc: &'a str,
    y_desc: &'a str,
    x_range: (f64, f64),
    lines: &'a [Line],
    /// Text drawn inside an empty chart.
    empty_note: Option<&'a str>,
}

fn draw_panel(area: &DrawingArea<BitMapBackend<'_>, Shift>, path: &Path, panel: &Panel<'_>) -> io::Result<()> {
    let &Panel { title, x_desc, y_desc, x_range, lines, empty_note } = panel;
    let err = plot_err(path);
    let (y0, y1) = y_range(lines.iter().flat_map(|l| l.points.iter().map(|p| &p.1)));
    let (x0, x1) = if x_range.1 > x_range.0 { x_range } else { (x_range.0 - 0.5, x_range.0 + 0.5) };
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 24))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(78)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(&err)?;
    let yd = decimals(y1 - y0);
    let xd = decimals(x1 - x0);
    let y_fmt = move |v: &f64| tick_label(*v, yd);
    let x_fmt = move |v: &f64| tick_label(*v, xd);
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_labels(10)
        .y_labels(7)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .bold_line_style(RGBColor(220, 220, 220))
        .light_line_style(RGBColor(242, 242, 242))
        .draw()
        .map_err(&err)?;
    if y0 < 0.0 && y1 > 0.0 {
        chart
            .draw_series(LineSeries::new([(x0, 0.0), (x1, 0.0)], RGBColor(120, 120, 120).stroke_width(1)))
            .map_err(&err)?;
    }
    for line in lines {
        let color = line.color;
        chart
            .draw_series(LineSeries::new(line.points.iter().copied(), color.stroke_width(2)))
            .map_err(&err)?
            .label(line.label.as_str())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 22, y)], color.stroke_width(3)));
        if line.markers {
            chart.draw_series(line.points.iter().map(|&p| Circle::new(p, 5, color.filled()))).map_err(&err)?;
        }
    }
    if let Some(note) = empty_note {
        chart
            .draw_series(std::iter::once(Text::new(
                note.to_string(),
                (x0 + 0.05 * (x1 - x0), 0.5 * (y0 + y1)),
                (FONT, 18),
            )))
            .map_err(&err)?;
    }
    if !lines.is_empty() {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .label_font((FONT, 15))
            .margin(8)
            .draw()
            .map_err(&err)?;
    }
    Ok(())
}

fn xyz_lines(t: &[f64], v: &[[f64; 3]]) -> Vec<Line> {
    (0..3)
        .map(|a| Line {
            label: ["x", "y", "z"][a].to_string(),
            color: XYZ[a],
            points: t.iter().zip(v).map(|(&t, v)| (t, v[a])).collect(),
            markers: false,
        })
        .collect()
}

/// Writes `fig2.png` ([`FIG2_WIDTH`] × [`FIG2_HEIGHT`], 2 columns × 4 rows), the panels of
/// the paper's Fig. 2 against time: (a) right-hand position error, (b) right-hand force
/// error, (c) CoM error, (d) angular momentum about the CoM, (e)–(h) joint velocities of
/// the right leg, left leg, right arm and left arm (joints picked by the name prefixes
/// `RLEG`, `LLEG`, `RARM`, `LARM`). Errors are desired − actual.
pub fn write_fig2(path: &Path, series: &PlotSeries) -> io::Result<()> {
    register_fonts()?;
    if series.is_empty() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("fig2 {}: the series has no samples", path.display()),
        ));
    }
    let err = plot_err(path);
    let t = series.t();
    let x_range = (t[0], t[t.len() - 1]);
    let root = BitMapBackend::new(path, (FIG2_WIDTH, FIG2_HEIGHT)).into_drawing_area();
    root.fill(&WHITE).map_err(&err)?;
    let body = root
        .titled("Fig. 2: RNS motion/force control of HOAP-2 (errors = desired - actual)", (FONT, 28))
        .map_err(&err)?;
    let panels = body.split_evenly((4, 2));

    draw_panel(
        &panels[0],
        path,
        &Panel {
            title: "(a) Right-hand position error",
            x_desc: "time [s]",
            y_desc: "position error [mm]",
            x_range,
            lines: &xyz_lines(t, series.hand_position_error_mm()),
            empty_note: None,
        },
    )?;
    let force = vec![Line {
        label: "x (force axis)".into(),
        color: PALETTE[0],
        points: t.iter().copied().zip(series.hand_force_error_n().iter().copied()).collect(),
        markers: false,
    }];
    draw_panel(
        &panels[1],
        path,
        &Panel {
            title: "(b) Right-hand reaction-force error",
            x_desc: "time [s]",
            y_desc: "force error [N]",
            x_range,
            lines: &force,
            empty_note: None,
        },
    )?;
    draw_panel(
        &panels[2],
        path,
        &Panel {
            title: "(c) CoM position error",
            x_desc: "time [s]",
            y_desc: "position error [mm]",
            x_range,
            lines: &xyz_lines(t, series.com_error_mm()),
            empty_note: None,
        },
    )?;
    draw_panel(
        &panels[3],
        path,
        &Panel {
            title: "(d) Angular momentum about the CoM",
            x_desc: "time [s]",
            y_desc: "angular momentum [kg m²/s]",
            x_range,
            lines: &xyz_lines(t, series.angular_momentum()),
            empty_note: None,
        },
    )?;
    let groups = [
        ("(e) Right-leg joint velocities", "RLEG"),
        ("(f) Left-leg joint velocities", "LLEG"),
        ("(g) Right-arm joint velocities", "RARM"),
        ("(h) Left-arm joint velocities", "LARM"),
    ];
    for (k, (title, prefix)) in groups.iter().enumerate() {
        let lines: Vec<Line> = series
            .joint_names()
            .iter()
            .enumerate()
            .filter(|(_, n)| n.starts_with(prefix))
            .enumerate()
            .map(|(c, (j, name))| Line {
                label: name.clone(),
                color: PALETTE[c % PALETTE.len()],
                points: t.iter().copied().zip(series.joint_velocity(j)).collect(),
                markers: false,
            })
            .collect();
        let note = format!("no joint named {prefix}*");
        draw_panel(
            &panels[4 + k],
            path,
            &Panel {
                title,
                x_desc: "time [s]",
                y_desc: "joint velocity [rad/s]",
                x_range,
                lines: &lines,
                empty_note: lines.is_empty().then_some(note.as_str()),
            },
        )?;
    }
    root.present().map_err(&err)?;
    Ok(())
}

/// Writes a plot of one metric against the varied key of a sweep (sorted by key, line and
/// markers), e.g. `final_hand_force_error_n` vs `gains.force_kp`. Non-finite points are
/// left out; the error names the file when nothing finite remains.
pub fn write_metric_plot(path: &Path, key_name: &str, metric_name: &str, values: &[(f64, f64)]) -> io::Result<()> {
    register_fonts()?;
    let mut points: Vec<(f64, f64)> = values.iter().copied().filter(|(k, v)| k.is_finite() && v.is_finite()).collect();
    if points.is_empty() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("metric plot {}: no finite ({key_name}, {metric_name}) point to draw", path.display()),
        ));
    }
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    let err = plot_err(path);
    let root = BitMapBackend::new(path, (1000, 650)).into_drawing_area();
    root.fill(&WHITE).map_err(&err)?;
    let (k0, k1) = (points[0].0, points[points.len() - 1].0);
    let pad = if k1 > k0 { 0.05 * (k1 - k0) } else { 0.5 };
    let color = PALETTE[0];
    let line = Line { label: metric_name.to_string(), color, points, markers: true };
    let title = format!("{metric_name} vs {key_name}");
    draw_panel(
        &root,
        path,
        &Panel {
            title: &title,
            x_desc: key_name,
            y_desc: metric_name,
            x_range: (k0 - pad, k1 + pad),
            lines: std::slice::from_ref(&line),
            empty_note: None,
        },
    )?;
    root.present().map_err(&err)?;
    Ok(())
}
