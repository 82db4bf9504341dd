//! Parsing a config: TOML text and `--set` overrides into a validated [`SandboxConfig`].
//!
//! The text is parsed into a spanned table, the overrides are inserted into it with spans that
//! point into a virtual source (the file, then each `--set` argument), and the typed config is
//! deserialised from that table. Every serde error therefore carries a span, which is mapped back
//! to the file's line and column or to the `--set` argument that introduced the value.
//!
//! A key that neither the file nor a `--set` gives takes its value from the shipped
//! `assets/sandbox.toml` (compiled in, [`SHIPPED_CONFIG`]): its entries are merged into the table
//! before deserialising, so the shipped file is the one place where the defaults are written.

use std::borrow::Cow;
use std::ops::Range;
use std::path::Path;

use serde::Deserialize;
use toml::de::{DeArray, DeTable, DeValue};
use toml::Spanned;

use super::{did_you_mean, ConfigError, Location, SandboxConfig};

/// The shipped `assets/sandbox.toml`, as compiled in: every key with its default value.
pub const SHIPPED_CONFIG: &str = include_str!("../../../../assets/sandbox.toml");

/// How the shipped file is named in the (never expected) error that points into it.
const SHIPPED_ORIGIN: &str = "assets/sandbox.toml (the compiled-in defaults)";

/// One `--set key.path=value` override, parsed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SetArg {
    /// The flag it came with (`--set`, `--vary`), for error messages.
    pub flag: &'static str,
    /// The argument exactly as given.
    pub raw: String,
    /// The dotted key path, split (`["controller", "k_pv"]`).
    pub key: Vec<String>,
    /// Byte ranges of each key segment within `raw`.
    key_spans: Vec<Range<usize>>,
    /// Byte range of the value within `raw`.
    value_span: Range<usize>,
}

impl SetArg {
    /// The dotted key path as written (`controller.k_pv`).
    pub fn key_path(&self) -> String {
        self.key.join(".")
    }

    /// The value text as written (a TOML value, or a bare word taken as a string).
    pub fn value_text(&self) -> &str {
        &self.raw[self.value_span.clone()]
    }
}

/// Parse `key.path=value`. Keys are dotted bare TOML keys (`A-Za-z0-9_-`); the value is any TOML
/// value (`0.002`, `[1, 2, 3]`, `"out dir"`, `{ x = [] }`) or a bare word taken as a string
/// (`wall.model=rapier-contact`).
pub fn parse_set_arg(raw: &str) -> Result<SetArg, ConfigError> {
    let bad = |reason: &str| ConfigError::BadSetArg { arg: raw.to_string(), reason: reason.to_string() };
    let Some(eq) = raw.find('=') else {
        return Err(bad("expected `key.path=value`, e.g. `controller.k_d=5`; there is no `=`"));
    };
    let mut key = Vec::new();
    let mut key_spans = Vec::new();
    let mut start = 0;
    for part in raw[..eq].split('.') {
        let trimmed = part.trim();
        let lead = part.len() - part.trim_start().len();
        if trimmed.is_empty() {
            return Err(bad("empty key segment; expected a dotted path like `simulation.dt`"));
        }
        if trimmed.contains('[') {
            return Err(bad("array elements cannot be set one by one; give the whole array, \
                 e.g. `controller.k_pv=[100, 50, 100]`"));
        }
        if let Some(c) = trimmed.chars().find(|c| !(c.is_ascii_alphanumeric() || *c == '_' || *c == '-')) {
            return Err(bad(&format!("`{c}` is not allowed in a key; keys use letters, digits, `_` and `-`")));
        }
        key.push(trimmed.to_string());
        key_spans.push(start + lead..start + lead + trimmed.len());
        start += part.len() + 1;
    }
    let value = &raw[eq + 1..];
    let lead = value.len() - value.trim_start().len();
    let value_span = eq + 1 + lead..eq + 1 + value.trim_end().len();
    if value_span.is_empty() {
        return Err(bad("the value is missing after `=`"));
    }
    // A value that is not TOML is a malformed argument, like a missing `=` (exit status 2).
    let value_text = &raw[value_span.clone()];
    if let Err(e) = DeValue::parse(value_text) {
        if !looks_like_bare_word(value_text) {
            return Err(bad(&format!(
                "`{value_text}` is not a TOML value ({}); write numbers as `5` or `0.002`, arrays as \
                 `[1, 2, 3]`, text as `\"text\"` or a bare word",
                e.message().trim_end()
            )));
        }
    }
    Ok(SetArg { flag: "--set", raw: raw.to_string(), key, key_spans, value_span })
}

/// A check of a loaded config against its robot (profile and model), run by
/// [`load_config_checked`] after the config's own checks. Its errors name a key; the loader adds
/// that key's position in the file or the `--set` argument. The application passes its checks
/// before simulating (`crate::preflight::check`); the configuration itself knows nothing of them.
pub type ModelCheck = fn(&SandboxConfig, &super::Robot) -> Result<(), ConfigError>;

/// Load, override, deserialise and validate the config file at `path`. A relative
/// `robot.profile` or `robot.urdf` is resolved against the file's folder, the robot is built from
/// its profile ([`super::Robot::load`]) and checked against the config
/// ([`SandboxConfig::check_model`]): the task's frame names, the joints the config names and the
/// initial posture inside the joint limits. [`load_config_checked`] adds the checks of the caller.
pub fn load_config(path: &Path, sets: &[SetArg]) -> Result<SandboxConfig, ConfigError> {
    load_config_checked(path, sets, |_, _| Ok(()))
}

/// [`load_config`], then `check` against the robot, with the same error positions.
pub fn load_config_checked(path: &Path, sets: &[SetArg], check: ModelCheck) -> Result<SandboxConfig, ConfigError> {
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io { path: path.to_path_buf(), source })?;
    parse_with_sets(&text, &path.display().to_string(), sets, |c| {
        c.resolve_paths(path.parent().unwrap_or(Path::new("")));
        let robot = super::Robot::load(c)?;
        c.check_model(&robot)?;
        check(c, &robot)
    })
}

/// Parse `text` (named `origin` in errors) with `--set` overrides, deserialise and validate it;
/// no file paths are resolved and no model is loaded.
pub fn load_config_str(text: &str, origin: &str, sets: &[SetArg]) -> Result<SandboxConfig, ConfigError> {
    parse_with_sets(text, origin, sets, |_| Ok(()))
}

/// The virtual source: the file text at offset 0, then every `--set` argument, each after a
/// newline, so one byte offset identifies both the origin and the position.
struct Sources<'a> {
    origin: &'a str,
    text: &'a str,
    sets: Vec<(usize, &'a SetArg)>,
    /// Where the shipped defaults start in the virtual source (after the last `--set`).
    shipped: usize,
}

impl<'a> Sources<'a> {
    fn new(origin: &'a str, text: &'a str, sets: &'a [SetArg]) -> Self {
        let mut offset = text.len() + 1;
        let mut placed = Vec::with_capacity(sets.len());
        for set in sets {
            placed.push((offset, set));
            offset += set.raw.len() + 1;
        }
        Self { origin, text, sets: placed, shipped: offset }
    }

    fn locate(&self, span: Range<usize>) -> Location {
        if span.start >= self.shipped {
            let local = span.start - self.shipped..span.end.saturating_sub(self.shipped);
            return Location::from_span(SHIPPED_ORIGIN, SHIPPED_CONFIG, local, false);
        }
        for &(offset, set) in self.sets.iter().rev() {
            if span.start >= offset {
                let local = span.start - offset..span.end.saturating_sub(offset);
                return Location::from_span(&format!("{} {}", set.flag, set.raw), &set.raw, local, true);
            }
        }
        Location::from_span(self.origin, self.text, span, false)
    }
}

/// Every key of the parsed document with its key span and value span; array elements are
/// `path[i]` with no key span.
struct SpanIndex {
    entries: Vec<IndexEntry>,
}

/// Dotted path, key span (none for array elements), value span.
type IndexEntry = (String, Option<Range<usize>>, Range<usize>);

impl SpanIndex {
    fn build(root: &DeTable<'_>) -> Self {
        let mut entries = Vec::new();
        index_table(root, "", &mut entries);
        Self { entries }
    }

    /// The path of the key whose key span is `span` (unknown-key errors point at the key).
    fn key_at(&self, span: &Range<usize>) -> Option<&str> {
        self.entries.iter().find(|(_, k, _)| k.as_ref() == Some(span)).map(|(p, _, _)| p.as_str())
    }

    /// The innermost key whose value contains `span`.
    fn value_containing(&self, span: &Range<usize>) -> Option<&str> {
        self.entries
            .iter()
            .filter(|(_, _, v)| v.start <= span.start && span.end <= v.end)
            .min_by_key(|(_, _, v)| v.end - v.start)
            .map(|(p, _, _)| p.as_str())
    }

    /// The value span of `path`, or of its closest ancestor present in the document.
    fn value_span(&self, path: &str) -> Option<Range<usize>> {
        let mut p = path;
        loop {
            if let Some((_, _, v)) = self.entries.iter().rev().find(|(q, _, _)| q == p) {
                return Some(v.clone());
            }
            p = match p.rfind(['.', '[']) {
                Some(i) => &p[..i],
                None => return None,
            };
        }
    }
}

fn index_table(table: &DeTable<'_>, prefix: &str, out: &mut Vec<IndexEntry>) {
    for (k, v) in table.iter() {
        let path = if prefix.is_empty() { k.get_ref().to_string() } else { format!("{prefix}.{}", k.get_ref()) };
        out.push((path.clone(), Some(k.span()), v.span()));
        index_value(v.get_ref(), &path, out);
    }
}

fn index_value(value: &DeValue<'_>, path: &str, out: &mut Vec<IndexEntry>) {
    match value {
        DeValue::Table(t) => index_table(t, path, out),
        DeValue::Array(a) => {
            for (i, item) in a.iter().enumerate() {
                let p = format!("{path}[{i}]");
                out.push((p.clone(), None, item.span()));
                index_value(item.get_ref(), &p, out);
            }
        }
        _ => {}
    }
}

fn syntax(location: Location, message: String) -> ConfigError {
    ConfigError::Syntax { location: Some(Box::new(location)), message }
}

fn parse_with_sets(
    text: &str,
    origin: &str,
    sets: &[SetArg],
    resolve: impl FnOnce(&mut SandboxConfig) -> Result<(), ConfigError>,
) -> Result<SandboxConfig, ConfigError> {
    let sources = Sources::new(origin, text, sets);
    let mut root = match DeTable::parse(text) {
        Ok(root) => root.into_inner(),
        Err(e) => {
            let span = e.span().unwrap_or(0..0);
            return Err(syntax(sources.locate(span), format!("TOML syntax error: {}", e.message().trim_end())));
        }
    };
    for &(offset, set) in &sources.sets {
        apply_set(&mut root, set, offset, &sources)?;
    }
    // Positions of what the user gave; the defaults merged next have none to report.
    let index = SpanIndex::build(&root);
    let shipped = match DeTable::parse(SHIPPED_CONFIG) {
        Ok(t) => t,
        Err(e) => return Err(syntax(sources.locate(sources.shipped..sources.shipped), e.message().to_string())),
    };
    merge_defaults(&mut root, shift_table(shipped.into_inner(), sources.shipped), "");
    let total = sources.shipped + SHIPPED_CONFIG.len();
    let de = toml::de::Deserializer::from(Spanned::new(0..total, root));
    let mut config = SandboxConfig::deserialize(de).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        let message = explain_serde_error(e.message(), &span, &index);
        syntax(sources.locate(span), message)
    })?;
    config.validate().map_err(|e| attach_location(e, &index, &sources))?;
    resolve(&mut config).map_err(|e| attach_location(e, &index, &sources))?;
    Ok(config)
}

/// Give a validation error the position of its key, when the key is in the file or a `--set`.
fn attach_location(e: ConfigError, index: &SpanIndex, sources: &Sources<'_>) -> ConfigError {
    match e {
        ConfigError::Invalid { key, value, reason, location: None } => {
            let location = index.value_span(&key).map(|s| Box::new(sources.locate(s)));
            ConfigError::Invalid { key, value, reason, location }
        }
        ConfigError::Model { message, location: None } => {
            let key = if index.value_span("robot.urdf").is_some() { "robot.urdf" } else { "robot.profile" };
            let location = index.value_span(key).map(|s| Box::new(sources.locate(s)));
            ConfigError::Model { message, location }
        }
        ConfigError::Profile { message, location: None } => {
            let location = index.value_span("robot.profile").map(|s| Box::new(sources.locate(s)));
            ConfigError::Profile { message, location }
        }
        ConfigError::Task { key, message, location: None } => {
            let location = index.value_span(&key).map(|s| Box::new(sources.locate(s)));
            ConfigError::Task { key, message, location }
        }
        other => other,
    }
}

/// Insert one override into the document, with spans shifted into the virtual source.
fn apply_set<'a>(
    root: &mut DeTable<'a>,
    set: &'a SetArg,
    offset: usize,
    sources: &Sources<'_>,
) -> Result<(), ConfigError> {
    let value_text = &set.raw[set.value_span.clone()];
    let value_offset = offset + set.value_span.start;
    let value = match DeValue::parse(value_text) {
        Ok(v) => shift(v, value_offset),
        Err(_) if looks_like_bare_word(value_text) => {
            Spanned::new(value_offset..value_offset + value_text.len(), DeValue::String(Cow::Borrowed(value_text)))
        }
        Err(e) => {
            let span = e.span().map_or(value_offset..value_offset, |s| s.start + value_offset..s.end + value_offset);
            return Err(syntax(
                sources.locate(span),
                format!("`{value_text}` is not a TOML value: {}", e.message().trim_end()),
            ));
        }
    };
    let mut table = root;
    let mut path = String::new();
    let last = set.key.len() - 1;
    for (i, (key, kspan)) in set.key.iter().zip(&set.key_spans).enumerate() {
        let kspan = kspan.start + offset..kspan.end + offset;
        if !path.is_empty() {
            path.push('.');
        }
        path.push_str(key);
        if i == last {
            table.remove(key.as_str());
            table.insert(Spanned::new(kspan, Cow::Borrowed(key.as_str())), value);
            return Ok(());
        }
        if table.get(key.as_str()).is_none() {
            let empty = Spanned::new(kspan.clone(), DeValue::Table(DeTable::new()));
            table.insert(Spanned::new(kspan.clone(), Cow::Borrowed(key.as_str())), empty);
        }
        let entry = table.get_mut(key.as_str()).expect("inserted above");
        match entry.get_mut() {
            DeValue::Table(t) => table = t,
            other => {
                return Err(syntax(
                    sources.locate(kspan),
                    format!("`{path}` is a {}, not a table; it has no key `{}`", other.type_str(), set.key[i + 1]),
                ));
            }
        }
    }
    unreachable!("a SetArg has at least one key segment")
}

/// A value that is not valid TOML but is obviously meant as a string (`rapier-contact`, `out2`).
fn looks_like_bare_word(s: &str) -> bool {
    !s.is_empty()
        && !s.starts_with(|c: char| c.is_ascii_digit() || c == '+' || c == '-' || c == '.')
        && s.chars().all(|c| c.is_alphanumeric() || matches!(c, '_' | '-' | '.' | '/' | ':' | '\\'))
}

fn shift<'a>(v: Spanned<DeValue<'a>>, offset: usize) -> Spanned<DeValue<'a>> {
    let span = v.span();
    let span = span.start + offset..span.end + offset;
    let value = match v.into_inner() {
        DeValue::Array(items) => {
            let mut out = DeArray::new();
            for item in items {
                out.push(shift(item, offset));
            }
            DeValue::Array(out)
        }
        DeValue::Table(t) => {
            let mut out = DeTable::new();
            for (k, item) in t {
                let ks = k.span();
                out.insert(Spanned::new(ks.start + offset..ks.end + offset, k.into_inner()), shift(item, offset));
            }
            DeValue::Table(out)
        }
        scalar => scalar,
    };
    Spanned::new(span, value)
}

/// `table` with every span moved by `offset` (into the virtual source).
fn shift_table(table: DeTable<'_>, offset: usize) -> DeTable<'_> {
    match shift(Spanned::new(0..0, DeValue::Table(table)), offset).into_inner() {
        DeValue::Table(t) => t,
        _ => unreachable!("a table stays a table"),
    }
}

/// Tables that are one value, maps by joint name: a file that gives one replaces the shipped one
/// whole instead of adding to it.
const WHOLE_TABLES: &[&str] = &[
    "robot.initial_posture",
    "robot.effort_limits",
    "robot.velocity_limits",
    "perturbation.friction.coulomb_per_joint",
    "perturbation.friction.viscous_per_joint",
];

/// Adds to `into` (at the dotted path `prefix`) every entry of `defaults` it lacks; tables present
/// in both are merged the same way, except [`WHOLE_TABLES`]; any other value the user gave (an
/// array, a number) replaces the default whole.
fn merge_defaults<'a>(into: &mut DeTable<'a>, defaults: DeTable<'a>, prefix: &str) {
    for (key, value) in defaults {
        let path = if prefix.is_empty() { key.get_ref().to_string() } else { format!("{prefix}.{}", key.get_ref()) };
        match into.get_mut(key.get_ref().as_ref()) {
            None => {
                into.insert(key, value);
            }
            Some(given) => {
                if let (DeValue::Table(given), DeValue::Table(_)) = (given.get_mut(), value.get_ref()) {
                    if WHOLE_TABLES.contains(&path.as_str()) {
                        continue;
                    }
                    let DeValue::Table(default) = value.into_inner() else { unreachable!("matched above") };
                    merge_defaults(given, default, &path);
                }
            }
        }
    }
}

/// The backtick-quoted words of a serde message, in order.
fn quoted(message: &str) -> Vec<&str> {
    message.split('`').skip(1).step_by(2).collect()
}

/// Rewrite serde's messages in the config's terms: the key path, the section, a suggestion.
fn explain_serde_error(message: &str, span: &Range<usize>, index: &SpanIndex) -> String {
    let message = message.trim_end();
    if message.starts_with("unknown field") {
        let words = quoted(message);
        let (key, allowed) = match words.split_first() {
            Some((k, rest)) => (*k, rest),
            None => return message.to_string(),
        };
        let path = index.key_at(span).unwrap_or(key);
        let section = path.rsplit_once('.').map(|(s, _)| s);
        let hint = match did_you_mean(key, allowed.iter().copied()) {
            Some(s) => format!("did you mean `{s}`?"),
            None if allowed.is_empty() => "this table takes no keys".to_string(),
            None => format!("allowed keys: {}", list(allowed)),
        };
        return match section {
            Some(section) => format!("unknown key `{key}` in [{section}]; {hint}"),
            None => format!("unknown section `{key}`; {hint}"),
        };
    }
    let path = index.value_containing(span);
    if message.starts_with("unknown variant") {
        let words = quoted(message);
        if let Some((value, allowed)) = words.split_first() {
            let hint = match did_you_mean(value, allowed.iter().copied()) {
                Some(s) => format!("did you mean `{s}`? "),
                None => String::new(),
            };
            let path = path.unwrap_or("value");
            return format!("{path} = \"{value}\" is not allowed; {hint}allowed values: {}", list(allowed));
        }
    }
    let message = plain_type_names(message);
    match path {
        Some(path) => format!("{path}: {message}"),
        None => message,
    }
}

/// serde's messages in the config's words: TOML types, not Rust ones (`expected u32` →
/// `expected a whole number ≥ 0`, `invalid type: map` → `invalid type: table`).
fn plain_type_names(message: &str) -> String {
    let unsigned = "a whole number ≥ 0";
    let signed = "a whole number";
    let words: [(&str, &str); 16] = [
        ("expected u8", unsigned),
        ("expected u16", unsigned),
        ("expected u32", unsigned),
        ("expected u64", unsigned),
        ("expected usize", unsigned),
        ("expected i8", signed),
        ("expected i16", signed),
        ("expected i32", signed),
        ("expected i64", signed),
        ("expected isize", signed),
        ("expected f32", "a number"),
        ("expected f64", "a number"),
        ("expected a sequence", "an array"),
        ("expected a map", "a table"),
        ("expected a borrowed string", "a string"),
        ("expected unit", "nothing"),
    ];
    let mut out = message.to_string();
    for (rust, plain) in words {
        out = replace_word(&out, rust, &format!("expected {plain}"));
    }
    // `expected struct SegmentSpec`, `expected enum WallModel`, `expected tuple struct ...`.
    for (lead, plain) in
        [("expected struct ", "a table"), ("expected tuple struct ", "a table"), ("expected enum ", "a string")]
    {
        while let Some(at) = out.find(lead) {
            let name_end = out[at + lead.len()..]
                .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                .map_or(out.len(), |i| at + lead.len() + i);
            out.replace_range(at..name_end, &format!("expected {plain}"));
        }
    }
    for (rust, plain) in
        [("invalid type: map", "invalid type: table"), ("invalid type: sequence", "invalid type: array")]
    {
        out = out.replace(rust, plain);
    }
    out
}

/// `text` with `word` replaced where it is not followed by a letter, digit or `_`.
fn replace_word(text: &str, word: &str, with: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(at) = rest.find(word) {
        let after = &rest[at + word.len()..];
        out.push_str(&rest[..at]);
        if after.starts_with(|c: char| c.is_alphanumeric() || c == '_') {
            out.push_str(word);
        } else {
            out.push_str(with);
        }
        rest = after;
    }
    out.push_str(rest);
    out
}

fn list(words: &[&str]) -> String {
    words.iter().map(|w| format!("`{w}`")).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_fill_what_is_missing_at_any_depth_and_whole_tables_stay_whole() {
        let parse = |text: &'static str| DeTable::parse(text).unwrap().into_inner();
        let mut user = parse("[a]\nx = 1\n[robot.effort_limits]\nRLEG4 = 2.0\n");
        let defaults = parse("[a]\nx = 5\ny = [1, 2]\n[a.b]\nz = 3\n[robot.effort_limits]\nLLEG4 = 9.0\n[c]\nw = 4\n");
        merge_defaults(&mut user, defaults, "");
        let get = |t: &DeTable<'_>, path: &str| -> String {
            let mut table = t;
            let keys: Vec<&str> = path.split('.').collect();
            for k in &keys[..keys.len() - 1] {
                let DeValue::Table(next) = table.get(*k).unwrap_or_else(|| panic!("{path}")).get_ref() else {
                    panic!("{path}")
                };
                table = next;
            }
            table.get(*keys.last().unwrap()).map_or("missing".to_string(), |v| format!("{:?}", v.get_ref()))
        };
        assert!(get(&user, "a.x").contains('1') && !get(&user, "a.x").contains('5'), "the file's value stays");
        assert_ne!(get(&user, "a.y"), "missing");
        assert_ne!(get(&user, "a.b.z"), "missing");
        assert_ne!(get(&user, "c.w"), "missing");
        assert_ne!(get(&user, "robot.effort_limits.RLEG4"), "missing");
        assert_eq!(get(&user, "robot.effort_limits.LLEG4"), "missing", "a joint map is replaced whole");
    }

    fn sets(args: &[&str]) -> Vec<SetArg> {
        args.iter().map(|a| parse_set_arg(a).unwrap()).collect()
    }

    fn err(text: &str, set: &[&str]) -> ConfigError {
        load_config_str(text, "test.toml", &sets(set)).expect_err("should be rejected")
    }

    #[test]
    fn set_arg_syntax() {
        let s = parse_set_arg("controller.k_pv = [1, 2, 3] ").unwrap();
        assert_eq!(s.key, ["controller", "k_pv"]);
        assert_eq!(s.value_text(), "[1, 2, 3]");
        assert_eq!(s.key_path(), "controller.k_pv");
        for bad in ["controller.k_pv", "=1", "a..b=1", "controller.k_pv[1]=3", "a b=1", "simulation.dt="] {
            let e = parse_set_arg(bad).expect_err(bad);
            assert!(matches!(e, ConfigError::BadSetArg { .. }), "{bad}: {e}");
            assert!(e.to_string().contains(bad), "names the argument: {e}");
        }
    }

    #[test]
    fn set_overrides_file_and_default() {
        let c = load_config_str(
            "[simulation]\ndt = 0.001\n",
            "t",
            &sets(&["simulation.dt=0.002", "controller.k_d=3", "wall.model=rapier-contact"]),
        )
        .unwrap();
        assert_eq!(c.simulation.dt, 0.002);
        assert_eq!(c.controller.k_d, 3.0);
        assert_eq!(c.wall.model, super::super::WallModel::RapierContact);
        assert_eq!(c.simulation.duration, 12.0, "untouched keys keep their default");
    }

    #[test]
    fn unknown_key_did_you_mean_with_line_col() {
        let e = err("[simulation]\ndt = 0.001\n\n[controller]\nk_pvv = [1, 2, 3]\n", &[]);
        let s = e.to_string();
        assert!(s.starts_with("test.toml:5:1: unknown key `k_pvv` in [controller]; did you mean `k_pv`?"), "{s}");
        assert!(s.contains("    k_pvv = [1, 2, 3]\n    ^^^^^"), "{s}");
        let loc = e.location().unwrap();
        assert_eq!((loc.line, loc.col), (5, 1));
    }

    #[test]
    fn unknown_key_lists_allowed_when_nothing_is_close() {
        let s = err("[wall]\nbananas = 1\n", &[]).to_string();
        assert!(s.contains("unknown key `bananas` in [wall]; allowed keys: `offset`, `stiffness`"), "{s}");
        let s = err("[controler]\nk_d = 1\n", &[]).to_string();
        assert!(s.contains("unknown section `controler`; did you mean `controller`?"), "{s}");
        let s = err("[controller.right_hand]\nk_hpp = [1, 1, 1]\n", &[]).to_string();
        assert!(
            s.contains("test.toml:2:1: unknown key `k_hpp` in [controller.right_hand]; did you mean `k_hp`?"),
            "{s}"
        );
    }

    #[test]
    fn set_errors_name_the_argument() {
        let s = err("", &["controller.k_pvv=1"]).to_string();
        assert!(
            s.starts_with("in `--set controller.k_pvv=1`: unknown key `k_pvv` in [controller]; did you mean `k_pv`?"),
            "{s}"
        );
        assert!(s.contains("    controller.k_pvv=1\n               ^^^^^"), "caret under the key: {s}");
        let s = err("", &["simulation.dt=-1"]).to_string();
        assert!(s.starts_with("in `--set simulation.dt=-1`: simulation.dt = -1"), "{s}");
        let e = parse_set_arg("simulation.dt=[1,").unwrap_err().to_string();
        assert!(e.contains("bad --set argument `simulation.dt=[1,`") && e.contains("is not a TOML value"), "{e}");
        let s = err("[simulation]\ndt = 0.001\n", &["simulation.dt.x=1"]).to_string();
        assert!(s.contains("`simulation.dt` is a float, not a table"), "{s}");
        // Not in the file: the default is a number, and serde says so.
        let s = err("", &["simulation.dt.x=1"]).to_string();
        assert!(
            s.contains("--set simulation.dt.x=1")
                && s.contains("simulation.dt: invalid type: table, expected a number"),
            "{s}"
        );
    }

    #[test]
    fn syntax_and_type_errors_have_line_col() {
        let s = err("[simulation]\ndt = = 3\n", &[]).to_string();
        assert!(s.starts_with("test.toml:2:"), "{s}");
        assert!(s.contains("TOML syntax error"), "{s}");
        let s = err("[simulation]\n\nsubsteps = \"many\"\n", &[]).to_string();
        assert!(s.starts_with("test.toml:3:12: simulation.substeps: invalid type: string \"many\""), "{s}");
        let s = err("[wall]\nmodel = \"sprng\"\n", &[]).to_string();
        assert!(s.contains("test.toml:2:9: wall.model = \"sprng\" is not allowed; did you mean `spring`?"), "{s}");
        let s = err("[controller]\nk_pv = [1, 2]\n", &[]).to_string();
        assert!(s.starts_with("test.toml:2:8: controller.k_pv: invalid length 2"), "{s}");
    }

    #[test]
    fn validation_errors_point_at_the_value() {
        let s = err("[controller]\nk_pv = [100, -3, 100]\n", &[]).to_string();
        assert!(s.starts_with("test.toml:2:14: controller.k_pv[1] = -3 is negative; gains must be ≥ 0"), "{s}");
        let s = err("[simulation]\ndt = 0.5\n", &[]).to_string();
        assert!(s.starts_with("test.toml:2:6: simulation.dt = 0.5"), "{s}");
        let gap =
            "[task.com]\ny = [{ start = 0.0, end = 5.0, to = 0.02 },\n     { start = 6.0, end = 10.0, to = 0.0 }]\n";
        let e = err(gap, &[]);
        assert_eq!(e.key(), Some("task.com.y[1]"));
        let s = e.to_string();
        assert!(s.starts_with("test.toml:3:6: task.com.y[1]"), "{s}");
        assert!(s.contains("gap between segments"), "{s}");
    }

    #[test]
    fn round_trip_through_to_toml_string() {
        let mut c = SandboxConfig::default();
        c.controller.k_pv = [123.456, 0.1 + 0.2, 1e-7];
        c.wall.model = super::super::WallModel::RapierContact;
        let text = c.to_toml_string();
        let back = load_config_str(&text, "config_used.toml", &[]).unwrap();
        assert_eq!(back, c, "bit-identical after a round trip:\n{text}");
    }

    #[test]
    fn empty_file_is_the_default() {
        assert_eq!(load_config_str("", "t", &[]).unwrap(), SandboxConfig::default());
    }
}
