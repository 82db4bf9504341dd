//! Rows of a sweep and the append-only files they are written to as runs finish.
//!
//! A row is one line of `sweep.csv` (no line breaks inside: error messages are flattened). A
//! journal is a CSV file with the header line and then rows in the order runs finished; each
//! row is appended with one `write` of the whole line to a file opened for appending, so a
//! process killed at any instant leaves complete rows and at most a torn last line without its
//! newline, which [`Journal::open`] and [`read_rows`] drop.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs::{File, OpenOptions};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};

use crate::output::RunSummary;

/// Summary fields that depend on the machine, not on the sweep: kept out of `sweep.csv` (so a
/// merged sweep is byte-identical to a one-machine run) and written to `timing.csv` instead.
pub const WALL_CLOCK_FIELDS: [&str; 2] = ["wall_time_s", "real_time_factor"];

/// The columns of `sweep.csv`: `run`, `variant`, `seed`, the varied keys, `status`, every
/// summary field but the wall-clock ones (3-vectors as `name[0]`..`name[2]`), `error`.
#[derive(Clone, Debug)]
pub struct Columns {
    /// Column names.
    pub names: Vec<String>,
    /// Summary fields in column order with their number of columns (1, or 3 for vectors).
    fields: Vec<(&'static str, usize)>,
}

impl Columns {
    /// The columns for the varied `keys`; the summary's shape comes from `probe` (a real summary).
    pub fn new(keys: &[String], probe: &RunSummary) -> Self {
        let json = serde_json::to_value(probe).unwrap_or_default();
        let mut names: Vec<String> = vec!["run".into(), "variant".into(), "seed".into()];
        names.extend(keys.iter().cloned());
        names.push("status".into());
        let mut fields = Vec::new();
        for &f in super::summary_fields() {
            if WALL_CLOCK_FIELDS.contains(&f) {
                continue;
            }
            match json.get(f) {
                Some(serde_json::Value::Array(a)) if is_vector(a) => {
                    names.extend((0..a.len()).map(|i| format!("{f}[{i}]")));
                    fields.push((f, a.len()));
                }
                _ => {
                    names.push(f.to_string());
                    fields.push((f, 1));
                }
            }
        }
        names.push("error".into());
        Self { names, fields }
    }

    /// The header line, with its newline.
    pub fn header_line(&self) -> String {
        let mut s = String::new();
        push_row(&mut s, &self.names);
        s
    }

    /// The row of one run, with its newline.
    pub fn row(
        &self,
        index: usize,
        variant: usize,
        seed: u64,
        values: &[String],
        result: &Result<RunSummary, String>,
    ) -> String {
        let mut row = vec![index.to_string(), variant.to_string(), seed.to_string()];
        row.extend(values.iter().cloned());
        match result {
            Ok(summary) => {
                row.push("ok".into());
                let json = serde_json::to_value(summary).unwrap_or_default();
                for &(f, width) in &self.fields {
                    match json.get(f) {
                        Some(serde_json::Value::Array(a)) if is_vector(a) => {
                            row.extend((0..width).map(|i| a.get(i).map_or(String::new(), cell)))
                        }
                        Some(v) => row.push(cell(v)),
                        None => row.extend((0..width).map(|_| String::new())),
                    }
                }
                row.push(String::new());
            }
            Err(e) => {
                row.push("failed".into());
                for &(_, width) in &self.fields {
                    row.extend((0..width).map(|_| String::new()));
                }
                row.push(e.replace(['\n', '\r'], " "));
            }
        }
        let mut s = String::new();
        push_row(&mut s, &row);
        s
    }
}

/// The header of `timing.csv`.
pub const TIMING_HEADER: &str = "run,wall_time_s,real_time_factor\n";

/// The `timing.csv` row of one run (empty cells for a failed run).
pub fn timing_row(index: usize, result: &Result<RunSummary, String>) -> String {
    let mut num = ryu::Buffer::new();
    match result {
        Ok(s) => {
            let w = if s.wall_time_s.is_finite() { num.format(s.wall_time_s).to_string() } else { String::new() };
            let r =
                if s.real_time_factor.is_finite() { num.format(s.real_time_factor).to_string() } else { String::new() };
            format!("{index},{w},{r}\n")
        }
        Err(_) => format!("{index},,\n"),
    }
}

/// A fixed-length numeric array (a 3-vector), one column per element; other arrays (the
/// feasibility report's sentences) are one column.
fn is_vector(a: &[serde_json::Value]) -> bool {
    a.iter().all(|v| v.is_number() || v.is_null())
}

fn cell(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Null => String::new(),
        serde_json::Value::String(s) => s.clone(),
        serde_json::Value::Array(a) => a.iter().map(cell).collect::<Vec<_>>().join("; "),
        other => other.to_string(),
    }
}

/// Appends `fields` as one CSV line, quoting what needs it.
pub fn push_row(out: &mut String, fields: &[String]) {
    for (i, f) in fields.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        if f.contains([',', '"', '\n', '\r']) {
            let _ = write!(out, "\"{}\"", f.replace('"', "\"\""));
        } else {
            out.push_str(f);
        }
    }
    out.push('\n');
}

/// Splits one CSV line (no newline) into its fields, undoing [`push_row`]'s quoting.
pub fn split_row(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            (true, '"') => quoted = false,
            (false, '"') => quoted = true,
            (false, ',') => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// The run index of a row (its first field).
fn row_index(line: &str) -> Option<usize> {
    line.split(',').next()?.parse().ok()
}

/// An append-only journal of rows.
pub struct Journal {
    file: File,
    path: PathBuf,
}

impl Journal {
    /// Opens the journal at `path` for appending. A missing file is created with `header`. An
    /// existing one must start with `header`; its torn last line (no newline) is cut off, and
    /// the complete rows are returned by run index.
    pub fn open(path: &Path, header: &str) -> io::Result<(Journal, BTreeMap<usize, String>)> {
        let err = |e: io::Error| io::Error::new(e.kind(), format!("{}: {e}", path.display()));
        // O_APPEND: every write lands at the end of the file as it is then, whatever another
        // process did to it (the folder locks keep a second writer out; this keeps a row whole).
        let mut file = OpenOptions::new().read(true).append(true).create(true).open(path).map_err(err)?;
        let mut text = String::new();
        file.read_to_string(&mut text).map_err(err)?;
        let complete = text.rfind('\n').map_or(0, |i| i + 1);
        if complete < text.len() {
            // A torn last line (or a torn header) of a killed writer.
            file.set_len(complete as u64).map_err(err)?;
            text.truncate(complete);
        }
        let mut rows = BTreeMap::new();
        if text.is_empty() {
            file.write_all(header.as_bytes()).map_err(err)?;
        } else {
            rows = parse_rows(&text, header, path, header != TIMING_HEADER)?;
        }
        Ok((Journal { file, path: path.to_path_buf() }, rows))
    }

    /// Appends one complete line (with its newline) in a single write and flushes it to the OS.
    pub fn append(&mut self, line: &str) -> io::Result<()> {
        debug_assert!(line.ends_with('\n') && !line[..line.len() - 1].contains('\n'));
        self.file
            .write_all(line.as_bytes())
            .and_then(|_| self.file.flush())
            .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", self.path.display())))
    }
}

/// The complete rows of the journal at `path` by run index (a torn last line is ignored).
pub fn read_rows(path: &Path, header: &str) -> io::Result<BTreeMap<usize, String>> {
    let text =
        std::fs::read_to_string(path).map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", path.display())))?;
    let complete = text.rfind('\n').map_or(0, |i| i + 1);
    parse_rows(&text[..complete], header, path, header != TIMING_HEADER)
}

/// The rows of a journal's text by run index. With `strict`, a run twice with different rows is
/// an error (a result must not change); otherwise (`timing.csv`, wall-clock times of a run that
/// was run again) the last row wins.
fn parse_rows(text: &str, header: &str, path: &Path, strict: bool) -> io::Result<BTreeMap<usize, String>> {
    let bad = |msg: String| io::Error::new(io::ErrorKind::InvalidData, format!("{}: {msg}", path.display()));
    let Some(body) = text.strip_prefix(header) else {
        let first = text.lines().next().unwrap_or("");
        return Err(bad(format!(
            "its columns are not those of this sweep (first line `{}`); it belongs to another sweep",
            first.chars().take(120).collect::<String>()
        )));
    };
    let mut rows = BTreeMap::new();
    for (k, line) in body.lines().enumerate() {
        let index = row_index(line).ok_or_else(|| bad(format!("row {} does not start with a run index", k + 2)))?;
        let mut full = line.to_string();
        full.push('\n');
        if let Some(old) = rows.insert(index, full) {
            if strict && old != rows[&index] {
                return Err(bad(format!("run {index} appears twice with different results")));
            }
        }
    }
    Ok(rows)
}

/// Writes `text` to `path` through a temporary file in the same folder and a rename, so
/// readers see either the old file or the whole new one.
pub fn write_atomic(path: &Path, text: &str) -> io::Result<()> {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let err = |p: &Path, e: io::Error| io::Error::new(e.kind(), format!("{}: {e}", p.display()));
    std::fs::write(&tmp, text).map_err(|e| err(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| err(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip_through_quoting() {
        let fields: Vec<String> = ["3", "[1,2]", "say \"hi\"", "", "a,b"].iter().map(|s| s.to_string()).collect();
        let mut line = String::new();
        push_row(&mut line, &fields);
        assert_eq!(line, "3,\"[1,2]\",\"say \"\"hi\"\"\",,\"a,b\"\n");
        assert_eq!(split_row(line.trim_end_matches('\n')), fields);
    }

    #[test]
    fn a_journal_drops_its_torn_tail_and_refuses_another_header() {
        let dir = std::env::temp_dir().join(format!("sandbox_journal_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("j.csv");
        let header = "run,x\n";
        let (mut j, rows) = Journal::open(&path, header).unwrap();
        assert!(rows.is_empty());
        j.append("4,1.5\n").unwrap();
        j.append("1,2.5\n").unwrap();
        drop(j);
        // A kill in the middle of a write: a line without its newline.
        std::fs::OpenOptions::new().append(true).open(&path).unwrap().write_all(b"7,3.").unwrap();
        assert_eq!(read_rows(&path, header).unwrap().keys().copied().collect::<Vec<_>>(), [1, 4]);
        let (mut j, rows) = Journal::open(&path, header).unwrap();
        assert_eq!(rows.keys().copied().collect::<Vec<_>>(), [1, 4]);
        j.append("7,3.5\n").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "run,x\n4,1.5\n1,2.5\n7,3.5\n");
        let e = Journal::open(&path, "run,y\n").err().unwrap().to_string();
        assert!(e.contains("another sweep") && e.contains("j.csv"), "{e}");
        write_atomic(&dir.join("a.csv"), "x\n").unwrap();
        assert_eq!(std::fs::read_to_string(dir.join("a.csv")).unwrap(), "x\n");
    }
}
