//! `sandbox plot`: any logged channel against time or against another channel, and the
//! channel panels Fig. 2 is made of.
//!
//! A channel is a column of `timeseries.csv` (or of the in-memory Fig. 2 series, under the same
//! names). Its unit is read from the name ([`super::units`]), so axes are labelled from the
//! header alone: `sandbox plot out/timeseries.csv hand_err_x_mm hand_err_y_mm` draws both
//! against `t_s` with the y axis in mm; `--x hand_y_m hand_z_m` draws the hand's path on the
//! wall (a dot marks the first sample).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use plotters::style::RGBColor;

use super::figure::{draw_panel, write_figure, Line, Markers, Panel, PanelGeometry, PALETTE};
use super::table::{Table, TableError};
use super::units::{axis_label, split_unit, Unit};
use super::{Channels, Recorder};

/// The time column every run writes.
pub const TIME_COLUMN: &str = "t_s";
/// Size of a `sandbox plot` image, px.
pub const PLOT_SIZE: (u32, u32) = (1200, 700);

/// Why `sandbox plot` could not draw.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// The CSV or a column in it.
    #[error("{0}")]
    Table(#[from] TableError),
    /// The CSV has no time column and no `--x` was given.
    #[error("{} has no `{TIME_COLUMN}` column to plot against; name one with --x COLUMN", path.display())]
    NoTime { path: PathBuf },
    /// `--out` names something that is not a PNG.
    #[error("--out {}: the plot is a PNG; give FILE.png or a folder", path.display())]
    NotPng { path: PathBuf },
    /// The PNG cannot be written.
    #[error("cannot write {}: {source}", path.display())]
    Write { path: PathBuf, source: std::io::Error },
}

/// One curve of a channel panel: the column it draws, its legend text and colour.
#[derive(Clone, Debug)]
pub(crate) struct Channel<'a> {
    pub column: &'a str,
    pub label: String,
    pub color: RGBColor,
}

/// The curves of `ys` against column `x` of `table`.
pub(crate) fn channel_lines(
    table: &Table,
    x: &str,
    ys: &[Channel<'_>],
    markers: Markers,
) -> Result<Vec<Line>, TableError> {
    let xs = table.column(x)?;
    ys.iter()
        .map(|c| {
            let v = table.column(c.column)?;
            Ok(Line {
                label: c.label.clone(),
                color: c.color,
                points: xs.iter().copied().zip(v.iter().copied()).collect(),
                markers,
            })
        })
        .collect()
}

/// An axis label for channels: the quantity and the units of their names (`"position error
/// [mm]"`; several units are listed, `"value [mm, N]"`).
pub(crate) fn channels_axis_label(quantity: &str, columns: &[&str]) -> String {
    let mut units: Vec<Option<Unit>> = Vec::new();
    for c in columns {
        let u = split_unit(c).1;
        if !units.contains(&u) {
            units.push(u);
        }
    }
    match units.as_slice() {
        [] => quantity.to_string(),
        [one] => axis_label(quantity, *one),
        many => {
            let symbols: Vec<&str> = many.iter().map(|u| u.map_or("1", |u| u.symbol())).collect();
            format!("{quantity} [{}]", symbols.join(", "))
        }
    }
}

/// The label of a column used as the x axis: `time [s]` for `t_s`, else `stem [unit]`.
fn x_axis_label(column: &str) -> String {
    if column == TIME_COLUMN {
        return axis_label("time", Some(Unit::Second));
    }
    let (stem, unit) = split_unit(column);
    axis_label(stem, unit)
}

/// What `sandbox plot` draws.
#[derive(Clone, Debug)]
pub struct PlotRequest<'a> {
    /// The CSV (`out/timeseries.csv`).
    pub csv: &'a Path,
    /// The y columns, at least one.
    pub columns: &'a [String],
    /// The x column; `None` is time (`t_s`).
    pub x: Option<&'a str>,
    /// The PNG, or a folder for it; `None` puts it beside the CSV. The default file name is
    /// `plot_<columns>[_vs_<x>].png`.
    pub out: Option<&'a Path>,
}

/// Draws the request and returns the PNG written and where the data landed on it.
pub fn plot_csv(request: &PlotRequest<'_>) -> Result<(PathBuf, PanelGeometry), PlotError> {
    let table = Table::read_csv(request.csv)?;
    if let Some(line) = table.torn_last_line() {
        crate::console::err(format!(
            "note: {}: its last line ({line}) is cut short (the run stopped while writing it); plotted without it",
            request.csv.display()
        ));
    }
    let x = match request.x {
        Some(x) => x,
        None if table.has(TIME_COLUMN) => TIME_COLUMN,
        None => return Err(PlotError::NoTime { path: request.csv.to_path_buf() }),
    };
    let channels: Vec<Channel<'_>> = request
        .columns
        .iter()
        .enumerate()
        .map(|(i, c)| Channel { column: c, label: c.clone(), color: PALETTE[i % PALETTE.len()] })
        .collect();
    let xy = x != TIME_COLUMN;
    let lines = channel_lines(&table, x, &channels, if xy { Markers::Start } else { Markers::None })?;
    let path = output_path(request, x)?;

    let ys: Vec<&str> = request.columns.iter().map(String::as_str).collect();
    let quantity = match ys.as_slice() {
        [one] => split_unit(one).0,
        _ => "value",
    };
    let y_label = channels_axis_label(quantity, &ys);
    let x_label = x_axis_label(x);
    let mut title = ys.join(", ");
    if title.chars().count() > 90 {
        title = format!("{}… ({} channels)", title.chars().take(80).collect::<String>(), ys.len());
    }
    title = if xy { format!("{title} vs {x} (dot: first sample)") } else { format!("{title} vs time") };
    let x_range = if xy { None } else { table.min_max(x) };
    let geometry = write_figure(&path, PLOT_SIZE, |area| {
        draw_panel(
            area,
            &Panel {
                title: &title,
                x_label: &x_label,
                y_label: &y_label,
                x_range,
                y_zero: false,
                y_range: None,
                lines: &lines,
                missing: &[],
                missing_legend: "",
                empty_note: None,
            },
        )
    })
    .map_err(|source| PlotError::Write { path: path.clone(), source })?;
    Ok((path, geometry))
}

/// The PNG of a request: `--out FILE.png`, or the default name in `--out DIR` or beside the CSV.
fn output_path(request: &PlotRequest<'_>, x: &str) -> Result<PathBuf, PlotError> {
    let default_name = || {
        let clean =
            |s: &str| -> String { s.chars().map(|c| if c.is_ascii_alphanumeric() { c } else { '_' }).collect() };
        let mut name = if request.columns.len() > 3 {
            format!("plot_{}_and_{}_more", clean(&request.columns[0]), request.columns.len() - 1)
        } else {
            format!("plot_{}", request.columns.iter().map(|c| clean(c)).collect::<Vec<_>>().join("+"))
        };
        if x != TIME_COLUMN {
            let _ = write!(name, "_vs_{}", clean(x));
        }
        name.push_str(".png");
        name
    };
    let path = match request.out {
        None => request.csv.parent().unwrap_or(Path::new(".")).join(default_name()),
        Some(out) if out.is_dir() || out.extension().is_none() => out.join(default_name()),
        Some(out) if out.extension().is_some_and(|e| e.eq_ignore_ascii_case("png")) => out.to_path_buf(),
        Some(out) => return Err(PlotError::NotPng { path: out.to_path_buf() }),
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|source| PlotError::Write { path: dir.to_path_buf(), source })?;
    }
    Ok(path)
}

/// A number in at most 6 significant digits, in exponent form outside [1e-3, 1e6).
fn concise(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-3..1e6).contains(&a) {
        // Six significant digits, trailing zeros dropped.
        let decimals = (5 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{v:.3e}")
    }
}

/// The columns of a CSV with their units and ranges, one per line (`sandbox plot FILE --list`).
pub fn list_columns(csv: &Path) -> Result<String, PlotError> {
    let table = Table::read_csv(csv)?;
    let mut out = String::new();
    let span = match table.min_max(TIME_COLUMN) {
        Some((a, b)) => format!(", {TIME_COLUMN} from {} to {} s", concise(a), concise(b)),
        None => String::new(),
    };
    let _ = writeln!(out, "{}: {} columns, {} rows{span}", csv.display(), table.names().count(), table.rows());
    let width = table.names().map(str::len).max().unwrap_or(6).max(6);
    let _ = writeln!(out, "{:<width$}  {:<8}  {:>12}  {:>12}", "column", "unit", "min", "max");
    for name in table.names() {
        let unit = split_unit(name).1.map_or("-", |u| u.symbol());
        let (lo, hi) = match table.min_max(name) {
            Some((lo, hi)) => (concise(lo), concise(hi)),
            None => ("not numeric".to_string(), String::new()),
        };
        let _ = writeln!(out, "{name:<width$}  {unit:<8}  {lo:>12}  {hi:>12}");
    }
    Ok(out)
}

/// The columns a run of the shipped default robot writes to `timeseries.csv`, with their units
/// (`sandbox plot --list` without a file).
pub fn list_run_columns() -> String {
    let channels = Channels::shipped();
    let robot = channels.robot.clone();
    let header = Recorder::new(channels, None, 1).map(|r| r.csv_header()).unwrap_or_default();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Columns of timeseries.csv for the shipped {robot} model ({}; `sandbox plot FILE --list` lists a file's own):",
        header.len()
    );
    let width = header.iter().map(String::len).max().unwrap_or(6).max(6);
    let _ = writeln!(out, "{:<width$}  unit", "column");
    for name in &header {
        let unit = split_unit(name).1.map_or("-", |u| u.symbol());
        let _ = writeln!(out, "{name:<width$}  {unit}");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axis_labels_come_from_the_names() {
        assert_eq!(channels_axis_label("position error", &["hand_err_x_mm", "hand_err_y_mm"]), "position error [mm]");
        assert_eq!(channels_axis_label("value", &["hand_err_x_mm", "hand_force_err_n"]), "value [mm, N]");
        assert_eq!(channels_axis_label("violations", &["joint_limit_violations"]), "violations");
        assert_eq!(x_axis_label("t_s"), "time [s]");
        assert_eq!(x_axis_label("hand_y_m"), "hand_y [m]");
    }

    #[test]
    fn concise_numbers() {
        assert_eq!(concise(12.0), "12");
        assert_eq!(concise(0.0), "0");
        assert_eq!(concise(-3.00012345), "-3.00012");
        assert_eq!(concise(0.00123456789), "0.00123457");
        assert_eq!(concise(1e300), "1.000e300");
        assert_eq!(concise(-2.5e-6), "-2.500e-6");
    }
}
