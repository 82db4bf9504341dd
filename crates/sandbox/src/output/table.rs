//! Named numeric columns: a `timeseries.csv` read back, or the in-memory Fig. 2 series under
//! the same column names. The plots look channels up here by name.

use std::fmt;
use std::path::{Path, PathBuf};

use crate::config::did_you_mean;

/// What can go wrong reading a CSV or finding a channel in it. Every message names the file,
/// and the line or column where there is one.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// The file cannot be read.
    #[error("cannot read {}: {source}", path.display())]
    Read { path: PathBuf, source: std::io::Error },
    /// The file holds no header row.
    #[error("{} is empty: no header row (a run writes one before its first step)", path.display())]
    Empty { path: PathBuf },
    /// The file holds a header but no data row.
    #[error("{} has a header but no data rows", path.display())]
    NoRows { path: PathBuf },
    /// A header names a column twice.
    #[error("{}: column `{column}` appears twice in the header", path.display())]
    DuplicateColumn { path: PathBuf, column: String },
    /// A header field is empty.
    #[error("{}: header field #{index} is empty", path.display())]
    EmptyColumnName { path: PathBuf, index: usize },
    /// A row has a different number of fields than the header.
    #[error("{}:{line}: {fields} fields, the header has {expected}", path.display())]
    Ragged { path: PathBuf, line: usize, fields: usize, expected: usize },
    /// No column of that name.
    #[error("{} has no column `{column}`{hint}", source_name)]
    UnknownColumn { source_name: String, column: String, hint: String },
    /// A cell of a column asked for is not a number.
    #[error("{}:{line}: column `{column}` holds {value:?}, which is not a number", path.display())]
    NotNumeric { path: PathBuf, line: usize, column: String, value: String },
}

/// The first cell of a column that did not parse as a number.
#[derive(Clone, Debug)]
struct BadCell {
    line: usize,
    value: String,
}

/// One named column.
#[derive(Clone, Debug)]
struct Column {
    name: String,
    values: Vec<f64>,
    bad: Option<BadCell>,
}

/// Named numeric columns of equal length.
#[derive(Clone, Debug)]
pub struct Table {
    /// The file it was read from (for messages), or a description of the in-memory source.
    source: Source,
    columns: Vec<Column>,
    rows: usize,
    /// The line number of a cut-short last line that was left out (a run stopped mid-write).
    torn: Option<usize>,
}

#[derive(Clone, Debug)]
enum Source {
    File(PathBuf),
    Memory(String),
}

impl fmt::Display for Source {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Source::File(p) => write!(f, "{}", p.display()),
            Source::Memory(s) => f.write_str(s),
        }
    }
}

/// At most this many characters of a bad cell are echoed in a message.
const ECHO_CHARS: usize = 40;

impl Table {
    /// Reads a CSV with one header row of column names and numeric rows (`timeseries.csv`):
    /// comma-separated, no quoting, `\n` or `\r\n` line ends. A row with another number of
    /// fields than the header is an error naming its line; a cell that is not a number only
    /// fails when its column is asked for ([`Table::column`]).
    pub fn read_csv(path: &Path) -> Result<Self, TableError> {
        let text =
            std::fs::read_to_string(path).map_err(|source| TableError::Read { path: path.to_path_buf(), source })?;
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
        let Some((_, header)) = lines.next() else {
            return Err(TableError::Empty { path: path.to_path_buf() });
        };
        let mut columns: Vec<Column> = Vec::new();
        for (index, name) in header.split(',').map(str::trim).enumerate() {
            if name.is_empty() {
                return Err(TableError::EmptyColumnName { path: path.to_path_buf(), index });
            }
            if columns.iter().any(|c| c.name == name) {
                return Err(TableError::DuplicateColumn { path: path.to_path_buf(), column: name.to_string() });
            }
            columns.push(Column { name: name.to_string(), values: Vec::new(), bad: None });
        }
        let mut rows = 0;
        let mut torn = None;
        // The last line of a file that does not end with a newline may be cut short (a run that
        // stopped while writing it, a full disk): left out, and said so, not an error.
        let last = if text.ends_with('\n') { None } else { text.lines().count().checked_sub(1) };
        for (i, line) in lines {
            let expected = columns.len();
            let mut fields = 0;
            for (c, cell) in line.split(',').enumerate() {
                fields += 1;
                let Some(col) = columns.get_mut(c) else { continue };
                let cell = cell.trim();
                match cell.parse::<f64>() {
                    Ok(v) => col.values.push(v),
                    Err(_) => {
                        col.values.push(f64::NAN);
                        if col.bad.is_none() {
                            col.bad = Some(BadCell { line: i + 1, value: cell.chars().take(ECHO_CHARS).collect() });
                        }
                    }
                }
            }
            if fields < expected && Some(i) == last {
                for col in &mut columns[..fields] {
                    col.values.pop();
                    if col.bad.as_ref().is_some_and(|b| b.line == i + 1) {
                        col.bad = None;
                    }
                }
                torn = Some(i + 1);
                break;
            }
            if fields != expected {
                return Err(TableError::Ragged { path: path.to_path_buf(), line: i + 1, fields, expected });
            }
            rows += 1;
        }
        if rows == 0 {
            return Err(TableError::NoRows { path: path.to_path_buf() });
        }
        Ok(Self { source: Source::File(path.to_path_buf()), columns, rows, torn })
    }

    /// The line number of a cut-short last line that [`Table::read_csv`] left out.
    pub fn torn_last_line(&self) -> Option<usize> {
        self.torn
    }

    /// A table of in-memory columns; `source` describes them in messages. Panics when the
    /// columns differ in length (a programming error, not input).
    pub fn from_columns(source: &str, columns: Vec<(String, Vec<f64>)>) -> Self {
        let rows = columns.first().map_or(0, |c| c.1.len());
        assert!(columns.iter().all(|c| c.1.len() == rows), "table {source}: columns of different lengths");
        Self {
            source: Source::Memory(source.to_string()),
            columns: columns.into_iter().map(|(name, values)| Column { name, values, bad: None }).collect(),
            rows,
            torn: None,
        }
    }

    /// Where the table came from, as messages print it.
    pub fn source(&self) -> String {
        self.source.to_string()
    }

    /// Number of data rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Column names in file order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.columns.iter().map(|c| c.name.as_str())
    }

    /// Whether a column of that name exists.
    pub fn has(&self, name: &str) -> bool {
        self.columns.iter().any(|c| c.name == name)
    }

    /// The values of column `name`. Errors: no such column (with a did-you-mean: a close
    /// spelling, the name with its unit suffix, or the columns that contain it), or a cell of
    /// it is not a number (naming the line).
    pub fn column(&self, name: &str) -> Result<&[f64], TableError> {
        let Some(col) = self.columns.iter().find(|c| c.name == name) else {
            return Err(TableError::UnknownColumn {
                source_name: self.source.to_string(),
                column: name.to_string(),
                hint: self.hint(name),
            });
        };
        if let (Some(bad), Source::File(path)) = (&col.bad, &self.source) {
            return Err(TableError::NotNumeric {
                path: path.clone(),
                line: bad.line,
                column: name.to_string(),
                value: bad.value.clone(),
            });
        }
        Ok(&col.values)
    }

    /// The finite minimum and maximum of a column, `None` when it is not numeric or holds no
    /// finite value.
    pub fn min_max(&self, name: &str) -> Option<(f64, f64)> {
        let col = self.columns.iter().find(|c| c.name == name)?;
        if col.bad.is_some() {
            return None;
        }
        col.values.iter().filter(|v| v.is_finite()).fold(None, |acc, &v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((lo.min(v), hi.max(v))),
        })
    }

    /// "; did you mean `x`?" for an unknown column, and where to see them all.
    fn hint(&self, name: &str) -> String {
        let list = match &self.source {
            Source::File(p) => {
                format!(" (`sandbox plot {} --list` lists its {} columns)", p.display(), self.columns.len())
            }
            Source::Memory(_) => String::new(),
        };
        if let Some(close) = did_you_mean(name, self.names()) {
            return format!("; did you mean `{close}`?{list}");
        }
        // The name without its unit (`hand_err_x` for `hand_err_x_mm`), or a joint name.
        let lower = name.to_ascii_lowercase();
        let stem: Vec<&str> =
            self.names().filter(|c| super::units::split_unit(c).0.eq_ignore_ascii_case(name)).collect();
        let containing: Vec<&str> = self.names().filter(|c| c.to_ascii_lowercase().contains(&lower)).collect();
        let pick = if !stem.is_empty() { stem } else { containing };
        match pick.as_slice() {
            [] => list,
            [one] => format!("; did you mean `{one}`?{list}"),
            many => {
                let shown: Vec<String> = many.iter().take(6).map(|c| format!("`{c}`")).collect();
                let more = if many.len() > 6 { format!(" and {} more", many.len() - 6) } else { String::new() };
                format!("; did you mean one of {}{more}?{list}", shown.join(", "))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(name: &str, text: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("sandbox-table-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn reads_columns_and_finds_them_by_name() {
        let p = write("ok.csv", "t_s,hand_err_x_mm,dq_RARM1_rad_s,tau_RARM1_nm\r\n0,1.5,2,3\n0.01,NaN,inf,-1e-3\n");
        let t = Table::read_csv(&p).unwrap();
        assert_eq!(t.rows(), 2);
        assert_eq!(t.column("t_s").unwrap(), [0.0, 0.01]);
        assert!(t.column("hand_err_x_mm").unwrap()[1].is_nan());
        assert_eq!(t.column("dq_RARM1_rad_s").unwrap()[1], f64::INFINITY);
        assert_eq!(t.min_max("hand_err_x_mm"), Some((1.5, 1.5)));
        let e = t.column("hand_err_y_mm").unwrap_err().to_string();
        assert!(e.contains("has no column `hand_err_y_mm`; did you mean `hand_err_x_mm`?"), "{e}");
        assert!(e.contains("? (`sandbox plot ") && e.ends_with("--list` lists its 4 columns)"), "{e}");
        let e = t.column("hand_err_x").unwrap_err().to_string();
        assert!(e.contains("did you mean `hand_err_x_mm`?"), "{e}");
        let e = t.column("rarm1").unwrap_err().to_string();
        assert!(e.contains("one of `dq_RARM1_rad_s`, `tau_RARM1_nm`"), "{e}");
        let e = t.column("zzz").unwrap_err().to_string();
        assert!(!e.contains("did you mean"), "{e}");
    }

    #[test]
    fn bad_files_name_the_file_and_line() {
        let e = Table::read_csv(&write("empty.csv", "")).unwrap_err().to_string();
        assert!(e.ends_with("empty.csv is empty: no header row (a run writes one before its first step)"), "{e}");
        let e = Table::read_csv(&write("head.csv", "t_s,a_m\n")).unwrap_err().to_string();
        assert!(e.ends_with("head.csv has a header but no data rows"), "{e}");
        let t = Table::read_csv(&write("torn.csv", "t_s,a_m\n0,1\n0.1,2\n0.2,1e")).unwrap();
        assert_eq!((t.rows(), t.torn_last_line()), (3, None), "a last line with every field is a row");
        let t = Table::read_csv(&write("torn2.csv", "t_s,a_m\n0,1\n0.1,2\n0.2")).unwrap();
        assert_eq!((t.rows(), t.torn_last_line()), (2, Some(4)), "a cut-short last line is left out");
        let e = Table::read_csv(&write("ragged.csv", "t_s,a_m\n0,1\n0.1\n")).unwrap_err().to_string();
        assert!(e.ends_with("ragged.csv:3: 1 fields, the header has 2"), "{e}");
        let e = Table::read_csv(&write("dup.csv", "t_s,a_m,a_m\n0,1,2\n")).unwrap_err().to_string();
        assert!(e.contains("column `a_m` appears twice"), "{e}");
        let t = Table::read_csv(&write("text.csv", "t_s,a_m,b_m\n0,1,x\n1,2,3\n")).unwrap();
        assert_eq!(t.column("a_m").unwrap(), [1.0, 2.0]);
        let e = t.column("b_m").unwrap_err().to_string();
        assert!(e.ends_with("text.csv:2: column `b_m` holds \"x\", which is not a number"), "{e}");
        assert_eq!(t.min_max("b_m"), None);
        let e = Table::read_csv(Path::new("/nonexistent/ts.csv")).unwrap_err().to_string();
        assert!(e.starts_with("cannot read /nonexistent/ts.csv: "), "{e}");
    }
}
