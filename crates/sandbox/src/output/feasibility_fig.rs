//! `feasibility.png`: the feasibility report of a run, drawn to be looked at rather than read.
//!
//! Title: the verdict (green FEASIBLE / red INFEASIBLE and the first reasons). Panels: (a) a top
//! view of both soles, their polygons and the CoP traces; (b) the CoP margins against time;
//! (c) the normal forces; (d) the friction use against μ; (e), (f) every leg and arm joint's
//! `|τ|/τ_max`. Every limit is a dashed red line, so a curve that crosses one is a violation.

use std::io;
use std::ops::Range;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::figure::{decimals, plot_err, register_fonts, tick_label, FONT, PALETTE};
use crate::feasibility::{FeasibilityReport, FeasibilitySeries};

/// Width of `feasibility.png`, px.
pub const FEASIBILITY_WIDTH: u32 = 1600;
/// Height of `feasibility.png`, px.
pub const FEASIBILITY_HEIGHT: u32 = 1560;

/// Right sole blue, left sole orange (the colours of Fig. 2's first two lines).
const FOOT: [RGBColor; 2] = [RGBColor(31, 119, 180), RGBColor(255, 127, 14)];
const LIMIT: RGBColor = RGBColor(214, 39, 40);
const OK_GREEN: RGBColor = RGBColor(30, 140, 60);

// Text through the glyph-placing backend, as in fig2.png (plotters' own spacing gives "tim e").
type Area<'a> = DrawingArea<super::figure::Backend<'a>, Shift>;

/// One curve; NaN values break it into pieces.
struct Curve {
    label: String,
    color: RGBColor,
    points: Vec<(f64, f64)>,
}

/// A horizontal limit line.
struct Limit {
    label: String,
    y: f64,
}

/// The finite runs of `points` (NaN or infinite values end a run).
fn pieces(points: &[(f64, f64)]) -> Vec<&[(f64, f64)]> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, p) in points.iter().enumerate() {
        let finite = p.0.is_finite() && p.1.is_finite();
        match (finite, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                out.push(&points[s..i]);
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push(&points[s..]);
    }
    out
}

/// A thick polyline as separate segments: plotters joins the segments of a wide `LineSeries`
/// with mitres, which shoot far out of the chart where a curve zigzags (a CoP jumping back and
/// forth); separate segments have no joins.
fn segments(points: impl Iterator<Item = (f64, f64)>, style: ShapeStyle) -> Vec<PathElement<(f64, f64)>> {
    let points: Vec<(f64, f64)> = points.collect();
    points.windows(2).map(|w| PathElement::new(vec![w[0], w[1]], style)).collect()
}

/// A y range holding the finite curve values (clipped to `clip`), the limits and `floor`,
/// padded 6 %.
fn y_range(curves: &[Curve], limits: &[Limit], floor: Option<f64>, clip: Option<(f64, f64)>) -> Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut take = |v: f64| {
        if v.is_finite() {
            let v = clip.map_or(v, |(a, b)| v.clamp(a, b));
            lo = lo.min(v);
            hi = hi.max(v);
        }
    };
    curves.iter().flat_map(|c| c.points.iter()).for_each(|p| take(p.1));
    limits.iter().for_each(|l| take(l.y));
    if let Some(f) = floor {
        take(f);
    }
    if hi.is_nan() || lo.is_nan() || hi <= lo {
        let c = if lo.is_finite() { lo } else { 0.0 };
        return c - 1.0..c + 1.0;
    }
    let pad = 0.06 * (hi - lo);
    lo - pad..hi + pad
}

/// A panel of curves against time with dashed limit lines.
struct TimePanel<'a> {
    title: &'a str,
    y_desc: &'a str,
    curves: &'a [Curve],
    limits: &'a [Limit],
    /// A value the y range must include (0 for ratios).
    floor: Option<f64>,
    /// Values are clipped to this range for the y range (a ratio that runs to infinity).
    clip: Option<(f64, f64)>,
}

fn time_panel(area: &Area<'_>, path: &Path, x: Range<f64>, panel: &TimePanel<'_>) -> io::Result<()> {
    let &TimePanel { title, y_desc, curves, limits, floor, clip } = panel;
    let err = plot_err(path);
    let y = y_range(curves, limits, floor, clip);
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 24))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(78)
        .build_cartesian_2d(x.clone(), y.clone())
        .map_err(&err)?;
    let (yd, xd) = (decimals(y.end - y.start), decimals(x.end - x.start));
    let y_fmt = move |v: &f64| tick_label(*v, yd);
    let x_fmt = move |v: &f64| tick_label(*v, xd);
    chart
        .configure_mesh()
        .x_desc("time [s]")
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
    let (ylo, yhi) = (y.start, y.end);
    let clamp = move |p: (f64, f64)| (p.0, p.1.clamp(ylo, yhi));
    for c in curves {
        let color = c.color;
        let mut first = true;
        for piece in pieces(&c.points) {
            let s =
                chart.draw_series(segments(piece.iter().copied().map(clamp), color.stroke_width(2))).map_err(&err)?;
            if first {
                s.label(c.label.as_str())
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 22, y)], color.stroke_width(3)));
                first = false;
            }
        }
    }
    for l in limits {
        chart
            .draw_series(DashedLineSeries::new([(x.start, l.y), (x.end, l.y)], 10, 6, LIMIT.stroke_width(2)))
            .map_err(&err)?
            .label(l.label.as_str())
            // Dashed like the line it stands for (a solid red would read as a red curve).
            .legend(|(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new([(0, 0), (9, 0)], LIMIT.stroke_width(3))
                    + PathElement::new([(14, 0), (22, 0)], LIMIT.stroke_width(3))
            });
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font((FONT, 15))
        .margin(8)
        .draw()
        .map_err(&err)?;
    Ok(())
}

/// (a): the soles seen from above, the robot facing up the page (+x up, its left +y to the
/// left), equal scales, in mm.
fn top_view(area: &Area<'_>, path: &Path, s: &FeasibilitySeries, r: &FeasibilityReport) -> io::Result<()> {
    let err = plot_err(path);
    // Page coordinates (u, v) = (−y, x) in mm.
    let page = |p: &[f64; 2]| (-p[1] * 1e3, p[0] * 1e3);
    let mut pts: Vec<(f64, f64)> = s.polygons_world.iter().flatten().map(page).collect();
    for k in 0..2 {
        pts.extend(s.cop_world[k].iter().filter(|p| p[0].is_finite() && p[1].is_finite()).map(page));
    }
    pts.extend(s.com_world.iter().filter(|p| p[0].is_finite() && p[1].is_finite()).map(page));
    let (mut u0, mut u1, mut v0, mut v1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for &(u, v) in &pts {
        u0 = u0.min(u);
        u1 = u1.max(u);
        v0 = v0.min(v);
        v1 = v1.max(v);
    }
    if !(u1 > u0 && v1 > v0) {
        (u0, u1, v0, v1) = (-100.0, 100.0, -60.0, 80.0);
    }
    // Room below the soles for the legend (lower right), so that it covers no sole corner and no
    // CoP trace (an edge scenario's CoP goes to the right sole's rear outer corner).
    v0 -= 0.3 * (v1 - v0);
    // Equal scales: widen the shorter span to the plot area's aspect ratio.
    let (w, h) = area.dim_in_pixel();
    let (pw, ph) = (w.saturating_sub(120).max(1) as f64, h.saturating_sub(110).max(1) as f64);
    let (mut du, mut dv) = ((u1 - u0) * 1.15 + 10.0, (v1 - v0) * 1.15 + 10.0);
    if du / pw > dv / ph {
        dv = du * ph / pw;
    } else {
        du = dv * pw / ph;
    }
    let (uc, vc) = (0.5 * (u0 + u1), 0.5 * (v0 + v1));
    let (ur, vr) = (uc - 0.5 * du..uc + 0.5 * du, vc - 0.5 * dv..vc + 0.5 * dv);
    let mut chart = ChartBuilder::on(area)
        .caption("(a) Soles from above: polygons and CoP traces", (FONT, 24))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(78)
        .build_cartesian_2d(ur, vr)
        .map_err(&err)?;
    let u_fmt = |u: &f64| tick_label(-*u, 0);
    let v_fmt = |v: &f64| tick_label(*v, 0);
    chart
        .configure_mesh()
        .x_desc("y [mm] (robot's left to the left)")
        .y_desc("x [mm] (forward up)")
        .x_label_formatter(&u_fmt)
        .y_label_formatter(&v_fmt)
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .bold_line_style(RGBColor(225, 225, 225))
        .light_line_style(RGBColor(244, 244, 244))
        .draw()
        .map_err(&err)?;
    for k in 0..2 {
        let color = FOOT[k];
        let poly: Vec<(f64, f64)> = s.polygons_world[k].iter().map(page).collect();
        chart.draw_series(std::iter::once(Polygon::new(poly.clone(), color.mix(0.10).filled()))).map_err(&err)?;
        let mut ring = poly.clone();
        if let Some(&p0) = poly.first() {
            ring.push(p0);
        }
        chart.draw_series(LineSeries::new(ring, BLACK.stroke_width(2))).map_err(&err)?;
        let trace: Vec<(f64, f64)> = s.cop_world[k].iter().map(page).collect();
        let mut first = true;
        for piece in pieces(&trace) {
            let series = chart.draw_series(segments(piece.iter().copied(), color.stroke_width(3))).map_err(&err)?;
            if first {
                series
                    .label(format!("CoP {}", s.foot_names[k]))
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 22, y)], color.stroke_width(4)));
                first = false;
            }
        }
        if let Some(&p) = trace.iter().find(|p| p.0.is_finite() && p.1.is_finite()) {
            chart.draw_series(std::iter::once(Circle::new(p, 6, color.filled()))).map_err(&err)?;
        }
        if let Some(&p) = trace.iter().rev().find(|p| p.0.is_finite() && p.1.is_finite()) {
            chart.draw_series(std::iter::once(Cross::new(p, 8, color.stroke_width(3)))).map_err(&err)?;
        }
        let label = (poly.iter().map(|p| p.0).sum::<f64>() / poly.len().max(1) as f64, v1 + 0.04 * dv);
        chart
            .draw_series(std::iter::once(Text::new(
                s.foot_names[k].clone(),
                label,
                (FONT, 17).into_font().color(&color).pos(plotters::style::text_anchor::Pos::new(
                    plotters::style::text_anchor::HPos::Center,
                    plotters::style::text_anchor::VPos::Bottom,
                )),
            )))
            .map_err(&err)?;
    }
    // The CoM's ground projection: the whole robot's CoP when it stands still.
    let com: Vec<(f64, f64)> = s.com_world.iter().map(page).collect();
    let grey = RGBColor(90, 90, 90);
    let mut first = true;
    for piece in pieces(&com) {
        let series = chart
            .draw_series(DashedLineSeries::new(piece.iter().copied(), 6, 4, grey.stroke_width(2)))
            .map_err(&err)?;
        if first {
            series
                .label("CoM (ground projection)")
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 22, y)], grey.stroke_width(3)));
            first = false;
        }
    }
    // The worst CoP margin, marked where it happened.
    if !r.min_cop_margin_mm.is_nan() {
        let k = usize::from(r.min_cop_margin_foot == s.foot_names[1]);
        let i = s.t.iter().position(|&t| (t - r.min_cop_margin_t_s).abs() < 0.0051);
        if let Some(p) = i.map(|i| page(&s.cop_world[k][i])).filter(|p| p.0.is_finite() && p.1.is_finite()) {
            let colour = if r.min_cop_margin_mm < 0.0 { LIMIT } else { BLACK };
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at(p)
                        + Circle::new((0, 0), 9, colour.stroke_width(3))
                        + Text::new(format!("min margin {:.1} mm", r.min_cop_margin_mm), (12, -22), (FONT, 16)),
                ))
                .map_err(&err)?;
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::LowerRight)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .label_font((FONT, 15))
        .margin(8)
        .draw()
        .map_err(&err)?;
    Ok(())
}

/// Writes `feasibility.png` ([`FEASIBILITY_WIDTH`] × [`FEASIBILITY_HEIGHT`]) for a run's report.
pub fn write_feasibility_png(path: &Path, r: &FeasibilityReport) -> io::Result<()> {
    register_fonts()?;
    let s = &r.series;
    if s.is_empty() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("feasibility figure {}: the series has no samples", path.display()),
        ));
    }
    let err = plot_err(path);
    let root = super::glyphs::GlyphBackend::new(BitMapBackend::new(path, (FEASIBILITY_WIDTH, FEASIBILITY_HEIGHT)))
        .into_drawing_area();
    root.fill(&WHITE).map_err(&err)?;
    let (head, body) = root.split_vertically(96);
    let (verdict, colour) =
        if r.feasible { ("FEASIBLE".to_string(), OK_GREEN) } else { ("INFEASIBLE".to_string(), LIMIT) };
    head.draw(&Text::new(format!("Feasibility report: {verdict}"), (24, 10), (FONT, 32).into_font().color(&colour)))
        .map_err(&err)?;
    let detail = match r.infeasible_reasons.first() {
        Some(first) if r.infeasible_reasons.len() > 1 => {
            format!("{first}  (+{} more in summary.json)", r.infeasible_reasons.len() - 1)
        }
        Some(first) => first.clone(),
        None => format!(
            "min CoP margin {:.1} mm, max friction use {:.3} (μ = {}), peak |τ|/τ_max {:.2}",
            r.min_cop_margin_mm, r.max_friction_ratio, r.friction_coefficient, r.peak_torque_ratio
        ),
    };
    let detail: String = detail.chars().take(150).collect();
    head.draw(&Text::new(detail, (26, 56), (FONT, 18))).map_err(&err)?;

    let panels = body.split_evenly((3, 2));
    let t = &s.t[..];
    let x = t[0]..t[t.len() - 1].max(t[0] + 1e-3);
    top_view(&panels[0], path, s, r)?;

    let per_foot = |v: &[Vec<f64>; 2]| -> Vec<Curve> {
        (0..2)
            .map(|k| Curve {
                label: s.foot_names[k].clone(),
                color: FOOT[k],
                points: t.iter().copied().zip(v[k].iter().copied()).collect(),
            })
            .collect()
    };
    time_panel(
        &panels[1],
        path,
        x.clone(),
        &TimePanel {
            title: "(b) CoP margin to the sole's edge (> 0 inside)",
            y_desc: "margin [mm]",
            curves: &per_foot(&s.cop_margin_mm),
            limits: &[Limit { label: "edge".into(), y: 0.0 }],
            floor: None,
            clip: None,
        },
    )?;
    time_panel(
        &panels[2],
        path,
        x.clone(),
        &TimePanel {
            title: "(c) Normal force on each sole",
            y_desc: "normal force [N]",
            curves: &per_foot(&s.normal_force_n),
            limits: &[Limit { label: "lift-off (0 N)".into(), y: 0.0 }],
            floor: None,
            clip: None,
        },
    )?;
    time_panel(
        &panels[3],
        path,
        x.clone(),
        &TimePanel {
            title: "(d) Friction use |f_t| / f_n",
            y_desc: "friction use",
            curves: &per_foot(&s.friction_use),
            limits: &[Limit { label: format!("μ = {}", s.friction), y: s.friction }],
            floor: Some(0.0),
            clip: Some((0.0, 4.0 * s.friction.max(1e-3))),
        },
    )?;
    // (e) the legs (limb groups whose name says "leg"), (f) every other limb; within a panel the
    // first limb is drawn in the solid palette, the others in the same colours lighter.
    let is_leg = |name: &str| name.to_lowercase().contains("leg");
    let all: Vec<usize> = (0..s.joint_names.len()).collect();
    let limbs: Vec<(&str, &[usize])> = if s.limbs.is_empty() {
        vec![("", all.as_slice())]
    } else {
        s.limbs.iter().map(|(n, j)| (n.as_str(), j.as_slice())).collect()
    };
    let legs: Vec<&(&str, &[usize])> = limbs.iter().filter(|(n, _)| is_leg(n)).collect();
    let others: Vec<&(&str, &[usize])> = limbs.iter().filter(|(n, _)| !is_leg(n)).collect();
    let arms_only = !others.is_empty() && others.iter().all(|(n, _)| n.to_lowercase().contains("arm"));
    let others_title = if arms_only { "(f) Arm joints |τ| / τ_max" } else { "(f) Upper-body joints |τ| / τ_max" };
    for (panel, title, group) in [(&panels[4], "(e) Leg joints |τ| / τ_max", legs), (&panels[5], others_title, others)]
    {
        let first: &[usize] = group.first().map_or(&[], |(_, j)| j);
        let mut joints: Vec<usize> = group.iter().flat_map(|(_, j)| j.iter().copied()).collect();
        joints.sort_unstable();
        let curves: Vec<Curve> = joints
            .iter()
            .enumerate()
            .map(|(c, &j)| Curve {
                label: s.joint_names[j].clone(),
                color: if first.contains(&j) {
                    PALETTE[c % PALETTE.len()]
                } else {
                    let p = PALETTE[c % PALETTE.len()];
                    RGBColor(p.0 / 2 + 120, p.1 / 2 + 120, p.2 / 2 + 120)
                },
                points: t.iter().copied().zip(s.joint_torque_ratio(j)).collect(),
            })
            .collect();
        time_panel(
            panel,
            path,
            x.clone(),
            &TimePanel {
                title,
                y_desc: "|τ| / τ_max",
                curves: &curves,
                limits: &[Limit { label: "limit".into(), y: 1.0 }],
                floor: Some(0.0),
                clip: None,
            },
        )?;
    }
    root.present().map_err(&err)?;
    Ok(())
}
