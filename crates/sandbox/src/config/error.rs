//! Config errors: what went wrong, where (file or `--set` argument, line, column) and what is
//! allowed.

use std::fmt;
use std::path::PathBuf;

/// Where in the user's input an error is: a file position or a `--set` argument.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Location {
    /// The file path, or `--set ARG` for a command-line override.
    pub origin: String,
    /// 1-based line.
    pub line: usize,
    /// 1-based column, in characters.
    pub col: usize,
    /// The text of the offending line.
    pub line_text: String,
    /// How many characters to underline (at least 1).
    pub width: usize,
    /// True when the origin is a `--set` argument rather than a file.
    pub is_set_arg: bool,
}

impl Location {
    /// Locate the byte range `span` of `text`, which came from `origin`.
    pub fn from_span(origin: &str, text: &str, span: std::ops::Range<usize>, is_set_arg: bool) -> Self {
        let start = floor_char_boundary(text, span.start.min(text.len()));
        let end = floor_char_boundary(text, span.end.clamp(start, text.len()));
        let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = text[start..].find('\n').map_or(text.len(), |i| start + i);
        let line = text[..start].matches('\n').count() + 1;
        let col = text[line_start..start].chars().count() + 1;
        let line_text = text[line_start..line_end].trim_end_matches('\r').to_string();
        let width = text[start..end.min(line_end)].chars().count().max(1);
        let origin = crate::console::clip(origin, SNIPPET_CHARS);
        Self { origin, line, col, line_text, width, is_set_arg }
    }

    /// The offending line with a caret under the error, indented for the terminal. A long line
    /// is shown as a window of `SNIPPET_CHARS` characters around the error.
    pub fn snippet(&self) -> String {
        let (text, col, width) = window(&self.line_text, self.col, self.width);
        let pad = " ".repeat(col.saturating_sub(1));
        format!("    {text}\n    {pad}{}", "^".repeat(width))
    }
}

/// Longest quoted input line (and `--set` argument named as the origin), in characters.
pub const SNIPPET_CHARS: usize = 160;

/// A window of `line` around the 1-based column `col` (marked `…` where cut), with the column
/// and the caret width inside it.
fn window(line: &str, col: usize, width: usize) -> (String, usize, usize) {
    let n = line.chars().count();
    if n <= SNIPPET_CHARS {
        return (line.to_string(), col, width);
    }
    let first = col.saturating_sub(1).saturating_sub(SNIPPET_CHARS / 3).min(n.saturating_sub(SNIPPET_CHARS));
    let mut text: String = line.chars().skip(first).take(SNIPPET_CHARS).collect();
    let mut col = col - first;
    if first > 0 {
        text.insert(0, '…');
        col += 1;
    }
    if first + SNIPPET_CHARS < n {
        text.push('…');
    }
    let width = width.min(SNIPPET_CHARS + 1 - (col - usize::from(first > 0))).max(1);
    (text, col, width)
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Why a config could not be loaded or is not valid.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read config file {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A TOML syntax error, a wrong value type, an unknown key: anything with a position.
    #[error("{}", located(location, message))]
    Syntax {
        /// Where.
        location: Option<Box<Location>>,
        /// What, including the key path and the allowed keys or type.
        message: String,
    },
    /// A `--set` / `--vary` argument that is not `key.path=value`.
    #[error("bad --set argument `{arg}`: {reason}")]
    BadSetArg {
        /// The argument as given.
        arg: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A value outside its allowed range.
    #[error("{}", located(location, &format!("{key} = {value} {reason}")))]
    Invalid {
        /// Dotted key path, e.g. `controller.k_pv[1]`.
        key: String,
        /// The offending value as written back.
        value: String,
        /// Why, and what is allowed, e.g. `is negative; gains must be ≥ 0`.
        reason: String,
        /// Where the key is in the file or the `--set` arguments; `None` for a default.
        location: Option<Box<Location>>,
    },
    /// The robot model of the profile (or `robot.urdf`) cannot be built (the message names the
    /// URDF file and the link or joint).
    #[error("{}", located(location, &format!("robot model: the URDF cannot be loaded: {message}")))]
    Model {
        /// The model loader's message.
        message: String,
        /// Where `robot.urdf` is set, if in the file or a `--set`.
        location: Option<Box<Location>>,
    },
    /// The robot profile of `robot.profile` cannot be read or is inconsistent with its URDF
    /// (the message names the profile file, the key and what is allowed).
    #[error("{}", located(location, &format!("robot.profile: {message}")))]
    Profile {
        /// What is wrong.
        message: String,
        /// Where `robot.profile` is set, if in the file or a `--set`.
        location: Option<Box<Location>>,
    },
    /// The task timelines are inconsistent.
    #[error("{}", located(location, message))]
    Task {
        /// Key path of the offending entry, e.g. `task.com.y[1]`.
        key: String,
        /// The timeline validation's message (it starts with the key).
        message: String,
        /// Where the `[task]` table is, if in the file.
        location: Option<Box<Location>>,
    },
}

fn located(location: &Option<Box<Location>>, message: &str) -> String {
    match location {
        None => message.to_string(),
        Some(loc) if loc.is_set_arg => format!("in `{}`: {message}\n{}", loc.origin, loc.snippet()),
        Some(loc) => format!("{}:{}:{}: {message}\n{}", loc.origin, loc.line, loc.col, loc.snippet()),
    }
}

impl ConfigError {
    /// The location of the error, if it has one.
    pub fn location(&self) -> Option<&Location> {
        match self {
            Self::Syntax { location, .. }
            | Self::Invalid { location, .. }
            | Self::Task { location, .. }
            | Self::Model { location, .. }
            | Self::Profile { location, .. } => location.as_deref(),
            Self::Io { .. } | Self::BadSetArg { .. } => None,
        }
    }

    /// The dotted key path the error is about, if any.
    pub fn key(&self) -> Option<&str> {
        match self {
            Self::Invalid { key, .. } | Self::Task { key, .. } => Some(key),
            _ => None,
        }
    }

    pub(crate) fn invalid(key: impl Into<String>, value: impl fmt::Display, reason: impl Into<String>) -> Self {
        Self::Invalid { key: key.into(), value: value.to_string(), reason: reason.into(), location: None }
    }
}
