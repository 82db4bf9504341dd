//! Figures of a run and of a sweep: the eight panels of the paper's Fig. 2 and a metric-vs-key
//! plot. Both are drawn with the shared panel code of [`super::figure`]; Fig. 2's panels are
//! channel panels of [`super::plot`] over the in-memory series under the CSV's column names,
//! so `sandbox plot out/timeseries.csv hand_err_x_mm hand_err_y_mm hand_err_z_mm` redraws
//! panel (a) from the log, and the axis units come from the same names.

use std::io;
use std::path::Path;

use super::figure::{draw_panel, write_figure, Line, Markers, Missing, Panel, PanelGeometry, PALETTE, XYZ};
use super::plot::{channel_lines, channels_axis_label, Channel, TIME_COLUMN};
use super::table::Table;
use super::units::{axis_label, split_unit, unit_of, Unit};
use super::PlotSeries;

pub use super::figure::register_fonts;

/// Width of `fig2.png`, px.
pub const FIG2_WIDTH: u32 = 1600;
/// Height of `fig2.png`, px.
pub const FIG2_HEIGHT: u32 = 1800;

/// The Fig. 2 series as a table under the column names of `timeseries.csv` (`t_s`,
/// `hand_err_x_mm`, …, `dq_<joint>_rad_s`).
pub fn fig2_table(series: &PlotSeries) -> Table {
    let xyz = ["x", "y", "z"];
    let mut columns: Vec<(String, Vec<f64>)> = vec![(TIME_COLUMN.to_string(), series.t().to_vec())];
    let mut v3 = |prefix: &str, unit: &str, v: &[[f64; 3]]| {
        for (a, axis) in xyz.iter().enumerate() {
            columns.push((format!("{prefix}_{axis}_{unit}"), v.iter().map(|r| r[a]).collect()));
        }
    };
    v3("hand_err", "mm", series.hand_position_error_mm());
    v3("com_err", "mm", series.com_error_mm());
    v3("lc", "kgm2s", series.angular_momentum());
    columns.push(("hand_force_err_n".to_string(), series.hand_force_error_n().to_vec()));
    for (j, name) in series.joint_names().iter().enumerate() {
        columns.push((format!("dq_{name}_rad_s"), series.joint_velocity(j).collect()));
    }
    Table::from_columns("the Fig. 2 series", columns)
}

/// One panel of Fig. 2: a title, the quantity on the y axis and its channels.
struct Fig2Panel<'a> {
    title: String,
    quantity: &'a str,
    channels: Vec<Channel<'a>>,
    /// Shown when there is no channel (a model without joints of that limb).
    empty_note: Option<String>,
}

fn xyz_channels(columns: &'static [&'static str; 3]) -> Vec<Channel<'static>> {
    (0..3).map(|a| Channel { column: columns[a], label: ["x", "y", "z"][a].to_string(), color: XYZ[a] }).collect()
}

/// Writes `fig2.png` ([`FIG2_WIDTH`] wide, 2 columns, [`FIG2_HEIGHT`] / 4 per row: 4 rows for
/// HOAP-2), the panels of the paper's Fig. 2 against time: (a) right-hand position error,
/// (b) right-hand force error, (c) CoM error, (d) angular momentum about the CoM, then the joint
/// velocities of each limb group of the robot profile ((e)–(h) for HOAP-2: right leg, left leg,
/// right arm, left arm). Errors are desired − actual.
pub fn write_fig2(path: &Path, series: &PlotSeries) -> io::Result<()> {
    if series.is_empty() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("fig2 {}: the series has no samples", path.display()),
        ));
    }
    let table = fig2_table(series);
    let t = series.t();
    let x_range = Some((t[0], t[t.len() - 1]));
    let dq_names: Vec<String> = series.joint_names().iter().map(|n| format!("dq_{n}_rad_s")).collect();

    let mut panels = vec![
        Fig2Panel {
            title: "(a) Right-hand position error".to_string(),
            quantity: "position error",
            channels: xyz_channels(&["hand_err_x_mm", "hand_err_y_mm", "hand_err_z_mm"]),
            empty_note: None,
        },
        Fig2Panel {
            title: "(b) Right-hand reaction-force error".to_string(),
            quantity: "force error",
            channels: vec![Channel { column: "hand_force_err_n", label: "x (force axis)".into(), color: PALETTE[0] }],
            empty_note: None,
        },
        Fig2Panel {
            title: "(c) CoM position error".to_string(),
            quantity: "position error",
            channels: xyz_channels(&["com_err_x_mm", "com_err_y_mm", "com_err_z_mm"]),
            empty_note: None,
        },
        Fig2Panel {
            title: "(d) Angular momentum about the CoM".to_string(),
            quantity: "angular momentum",
            channels: xyz_channels(&["lc_x_kgm2s", "lc_y_kgm2s", "lc_z_kgm2s"]),
            empty_note: None,
        },
    ];
    let all: Vec<usize> = (0..series.joint_names().len()).collect();
    let limbs: Vec<(&str, &[usize])> = if series.limbs().is_empty() {
        vec![("All", all.as_slice())]
    } else {
        series.limbs().iter().map(|(n, j)| (n.as_str(), j.as_slice())).collect()
    };
    for (k, (name, joints)) in limbs.iter().enumerate() {
        let letter = char::from(b'e' + (k as u8 % 22));
        let channels: Vec<Channel<'_>> = joints
            .iter()
            .enumerate()
            .map(|(c, &j)| Channel {
                column: &dq_names[j],
                label: series.joint_names()[j].clone(),
                color: PALETTE[c % PALETTE.len()],
            })
            .collect();
        let empty_note = channels.is_empty().then(|| format!("no joint in limb {name}"));
        let title = format!("({letter}) {}-joint velocities", name.replace(' ', "-"));
        let title = title.replacen("-joint", " joint", 1);
        panels.push(Fig2Panel { title, quantity: "joint velocity", channels, empty_note });
    }
    let rows = panels.len().div_ceil(2);
    let height = FIG2_HEIGHT / 4 * rows as u32;
    let robot = if series.robot().is_empty() { "the robot" } else { series.robot() };
    let heading = format!("Fig. 2: RNS motion/force control of {robot} (errors = desired - actual)");

    write_figure(path, (FIG2_WIDTH, height), |root| {
        let body = root.titled(&heading, (super::figure::FONT, 28)).map_err(|e| e.to_string())?;
        let areas = body.split_evenly((rows, 2));
        for (area, p) in areas.iter().zip(&panels) {
            let lines = channel_lines(&table, TIME_COLUMN, &p.channels, Markers::None).map_err(|e| e.to_string())?;
            let columns: Vec<&str> = p.channels.iter().map(|c| c.column).collect();
            // A panel without channels still says what it would show (joint velocities).
            let y_label = if columns.is_empty() {
                axis_label(p.quantity, Some(Unit::RadianPerSecond))
            } else {
                channels_axis_label(p.quantity, &columns)
            };
            draw_panel(
                area,
                &Panel {
                    title: &p.title,
                    x_label: &axis_label("time", unit_of(TIME_COLUMN)),
                    y_label: &y_label,
                    x_range,
                    y_zero: true,
                    y_range: None,
                    lines: &lines,
                    missing: &[],
                    missing_legend: "",
                    empty_note: p.empty_note.as_deref(),
                },
            )?;
        }
        Ok(())
    })
}

/// Writes a plot of one metric against the varied key of a sweep (sorted by key, line and
/// markers), e.g. `rms_hand_force_error_n` vs `controller.k_d`, 1000 × 650 px. Axis units come
/// from the metric's name and the key's documented unit. Each key value in `failed` (a variant
/// that failed) and each non-finite metric value is drawn as a labelled cross on the x axis, so
/// no variant vanishes. The error names the file when no finite point remains.
pub fn write_metric_plot(
    path: &Path,
    key_name: &str,
    metric_name: &str,
    values: &[(f64, f64)],
    failed: &[f64],
) -> io::Result<PanelGeometry> {
    metric_plot(path, key_name, metric_name, values, failed, None)
}

/// [`write_metric_plot`] of a pass rate (`robustness.png`): the y axis is [0, 1] whatever the
/// rates, titled `label`.
pub fn write_pass_rate_plot(
    path: &Path,
    key_name: &str,
    label: &str,
    values: &[(f64, f64)],
) -> io::Result<PanelGeometry> {
    metric_plot(path, key_name, label, values, &[], Some((0.0, 1.0)))
}

fn metric_plot(
    path: &Path,
    key_name: &str,
    metric_name: &str,
    values: &[(f64, f64)],
    failed: &[f64],
    y_range: Option<(f64, f64)>,
) -> io::Result<PanelGeometry> {
    let mut points: Vec<(f64, f64)> = values.iter().copied().filter(|(k, v)| k.is_finite() && v.is_finite()).collect();
    if points.is_empty() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("metric plot {}: no finite ({key_name}, {metric_name}) point to draw", path.display()),
        ));
    }
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut missing: Vec<Missing> = failed.iter().map(|&x| Missing { x, label: "failed".into() }).collect();
    missing.extend(
        values
            .iter()
            .filter(|(k, v)| k.is_finite() && !v.is_finite())
            .map(|&(x, _)| Missing { x, label: "no value".into() }),
    );
    let line = Line { label: metric_name.to_string(), color: PALETTE[0], points, markers: Markers::Every };
    let legend = match (failed.is_empty(), missing.len() > failed.len()) {
        (false, false) => "failed variant (no metric)",
        (true, true) => "metric not finite",
        _ => "failed variant / metric not finite",
    };
    draw_metric_figure(path, key_name, metric_name, std::slice::from_ref(&line), (&missing, legend), y_range)
}

/// The 1000 × 650 px figure of a sweep metric against a key: `lines`, the crosses `missing` on
/// the x axis under their legend, the y axis over `y_range` (or the data and zero).
fn draw_metric_figure(
    path: &Path,
    key_name: &str,
    metric_name: &str,
    lines: &[Line],
    (missing, missing_legend): (&[Missing], &str),
    y_range: Option<(f64, f64)>,
) -> io::Result<PanelGeometry> {
    let (x_label, y_label) = metric_plot_labels(key_name, metric_name);
    let title = format!("{metric_name} vs {key_name}");
    write_figure(path, (1000, 650), |root| {
        draw_panel(
            root,
            &Panel {
                title: &title,
                x_label: &x_label,
                y_label: &y_label,
                x_range: None,
                y_zero: true,
                y_range,
                lines,
                missing,
                missing_legend,
                empty_note: None,
            },
        )
    })
}

/// A plot of one metric against a numeric key with one line per value of a second key (each a
/// `(label, points)` series, line and markers), e.g. the peak stroke error against
/// `wall.friction` for each `friction_compensation` (docs/friction.md), plus an optional
/// horizontal reference line `(label, y)` (grey). 1000 × 650 px; the error names the
/// file when no finite point remains.
pub fn write_metric_lines_plot(
    path: &Path,
    key_name: &str,
    metric_name: &str,
    series: &[(String, Vec<(f64, f64)>)],
    reference: Option<(&str, f64)>,
) -> io::Result<PanelGeometry> {
    let mut lines: Vec<Line> = Vec::new();
    for (i, (label, values)) in series.iter().enumerate() {
        let mut points: Vec<(f64, f64)> =
            values.iter().copied().filter(|(k, v)| k.is_finite() && v.is_finite()).collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        if !points.is_empty() {
            lines.push(Line {
                label: label.clone(),
                color: PALETTE[i % PALETTE.len()],
                points,
                markers: Markers::Every,
            });
        }
    }
    if lines.is_empty() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("metric plot {}: no finite ({key_name}, {metric_name}) point to draw", path.display()),
        ));
    }
    if let Some((label, y)) = reference {
        let (lo, hi) = lines
            .iter()
            .flat_map(|l| l.points.iter().map(|p| p.0))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
        lines.push(Line {
            label: label.to_string(),
            color: plotters::style::RGBColor(140, 140, 140),
            points: vec![(lo, y), (hi, y)],
            markers: Markers::None,
        });
    }
    draw_metric_figure(path, key_name, metric_name, &lines, (&[], ""), None)
}

/// The axis labels of a sweep plot, with units: the key's documented unit
/// (`controller.k_d [1/s]`) and the metric's from its name (`rms_hand_force_error [N]`).
pub fn metric_plot_labels(key_name: &str, metric_name: &str) -> (String, String) {
    let x_label = match crate::config::key_unit(key_name) {
        Some(u) => format!("{key_name} [{u}]"),
        None => key_name.to_string(),
    };
    let (stem, unit) = split_unit(metric_name);
    (x_label, axis_label(stem, unit))
}
