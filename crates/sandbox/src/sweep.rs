//! `sandbox sweep`: a grid of config variants run in parallel, one CSV row of metrics each.
//!
//! Every variant is the base config plus one `--vary` value per key, loaded and checked exactly
//! like a `--set` (so a bad value fails before anything runs and the error names the `--vary`
//! argument). Variants never render. Results are written in variant order whatever order the
//! threads finish in, so `sweep.csv` is deterministic.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

use crate::config::{did_you_mean, parse_set_arg, SandboxConfig, SetArg};
use crate::output::RunSummary;
use crate::scenario::{RunError, RunOptions};
use crate::session::{load_checked, write_config_used, Overrides, SessionError};

/// The metric plotted by default: the RMS force-tracking error of the wiping hand, the main
/// outcome of the paper's force-controlled axis.
pub const DEFAULT_METRIC: &str = "rms_hand_force_error_n";

/// Most variants one sweep may have (a typo in a value list should not start a week of runs).
pub const MAX_VARIANTS: usize = 10_000;

/// One `--vary KEY=V1,V2,...`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Vary {
    /// Dotted key path.
    pub key: String,
    /// The values as written (TOML values or bare words).
    pub values: Vec<String>,
}

/// Parse `KEY=V1,V2,...`; commas inside `[]`, `{}` or quotes do not split.
pub fn parse_vary(raw: &str) -> Result<Vary, String> {
    let Some((key, list)) = raw.split_once('=') else {
        return Err(format!(
            "bad --vary argument `{raw}`: expected `key.path=v1,v2,...`, e.g. `controller.k_d=2,5,10`"
        ));
    };
    let values = split_top_level(list).map_err(|e| format!("bad --vary argument `{raw}`: {e}"))?;
    for v in &values {
        parse_set_arg(&format!("{key}={v}")).map_err(|e| format!("bad --vary argument `{raw}`: {e}"))?;
    }
    Ok(Vary { key: key.trim().to_string(), values })
}

fn split_top_level(list: &str) -> Result<Vec<String>, String> {
    let mut values = Vec::new();
    let mut depth = 0i32;
    let mut quote: Option<char> = None;
    let mut current = String::new();
    for c in list.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, ',') if depth == 0 => {
                values.push(std::mem::take(&mut current));
                continue;
            }
            _ => {}
        }
        current.push(c);
    }
    values.push(current);
    if quote.is_some() || depth != 0 {
        return Err("unbalanced brackets or quotes in the value list".into());
    }
    let values: Vec<String> = values.into_iter().map(|v| v.trim().to_string()).collect();
    if values.iter().any(String::is_empty) {
        return Err("empty value in the list (two commas in a row, or a trailing comma)".into());
    }
    Ok(values)
}

/// What `sandbox sweep` runs.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// The base config file.
    pub config_path: PathBuf,
    /// `--set` overrides of the base config.
    pub sets: Vec<SetArg>,
    /// `--out`: the sweep's folder (overrides `output.dir`).
    pub out: Option<PathBuf>,
    /// The varied keys.
    pub vary: Vec<Vary>,
    /// Parallel runs; `None` = number of cores.
    pub jobs: Option<usize>,
    /// The metric plotted against a single varied key.
    pub metric: String,
    /// No per-variant progress lines.
    pub quiet: bool,
    /// `--yes`: start even when the estimate is above the confirmation thresholds.
    pub yes: bool,
}

/// One variant of the grid.
#[derive(Clone, Debug)]
pub struct Variant {
    /// The value chosen for each varied key, in `--vary` order.
    pub values: Vec<String>,
    /// The checked config.
    pub config: SandboxConfig,
}

/// The grid of variants, each loaded and checked; the first `--vary` varies slowest.
pub fn build_variants(opts: &SweepOptions, base_out: &Path) -> Result<Vec<Variant>, SessionError> {
    for (i, v) in opts.vary.iter().enumerate() {
        if opts.vary[..i].iter().any(|w| w.key == v.key) {
            return Err(SessionError::Sweep(format!("--vary {}: the key is varied twice", v.key)));
        }
    }
    let count = opts.vary.iter().try_fold(1usize, |n, v| n.checked_mul(v.values.len()));
    let count = match count {
        Some(n) if n <= MAX_VARIANTS => n,
        _ => {
            return Err(SessionError::Sweep(format!(
                "the grid has more than {MAX_VARIANTS} variants; vary fewer keys or values"
            )));
        }
    };
    let mut variants = Vec::with_capacity(count);
    for index in 0..count {
        let mut rest = index;
        let mut picks = vec![0; opts.vary.len()];
        for (k, v) in opts.vary.iter().enumerate().rev() {
            picks[k] = rest % v.values.len();
            rest /= v.values.len();
        }
        let mut sets = opts.sets.clone();
        let mut values = Vec::with_capacity(opts.vary.len());
        for (v, &p) in opts.vary.iter().zip(&picks) {
            let mut set = parse_set_arg(&format!("{}={}", v.key, v.values[p])).map_err(SessionError::Config)?;
            set.flag = "--vary";
            sets.push(set);
            values.push(v.values[p].clone());
        }
        let overrides = Overrides { out: Some(variant_dir(base_out, index)), no_render: true };
        let config = load_checked(&opts.config_path, &sets, &overrides)?;
        variants.push(Variant { values, config });
    }
    Ok(variants)
}

fn variant_dir(base_out: &Path, index: usize) -> PathBuf {
    base_out.join("sweep").join(format!("variant_{index:03}"))
}

/// Run the sweep with the real runner.
pub fn sweep(opts: &SweepOptions) -> Result<(), SessionError> {
    sweep_with(opts, crate::scenario::run)
}

/// Run the sweep with `runner` (the real one in the binary; tests pass their own).
pub fn sweep_with<F>(opts: &SweepOptions, runner: F) -> Result<(), SessionError>
where
    F: Fn(&SandboxConfig, &RunOptions, Option<&AtomicBool>) -> Result<RunSummary, RunError> + Sync,
{
    let fields = summary_fields();
    if !fields.contains(&opts.metric.as_str()) {
        let hint = did_you_mean(&opts.metric, fields.iter().copied())
            .map_or(String::new(), |s| format!("did you mean `{s}`? "));
        return Err(SessionError::Sweep(format!(
            "--metric {}: not a summary metric; {hint}metrics: {}",
            opts.metric,
            fields.join(", ")
        )));
    }
    let base = load_checked(&opts.config_path, &opts.sets, &Overrides { out: opts.out.clone(), no_render: true })?;
    let base_out = base.output.dir.clone();
    // Before building the variants (10,000 of them take a while to check): what it will cost.
    let count = opts.vary.iter().map(|v| v.values.len()).fold(1usize, |n, k| n.saturating_mul(k));
    if count <= MAX_VARIANTS {
        let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
        // Variants write neither frames nor the CSV.
        let mut variant = base.clone();
        variant.output.csv = false;
        variant.output.frames = false;
        let estimate = crate::budget::sweep_estimate(&variant, count, opts.jobs.map_or(cores, |j| j.min(count)));
        let what = format!("this sweep of {count} variants");
        crate::budget::check(&estimate, &base_out, opts.yes, &what, &crate::budget::run_description(&variant))
            .map_err(SessionError::TooLarge)?;
    }
    let variants = build_variants(opts, &base_out)?;
    // The sweep's folder is a run folder too: locked, the previous sweep's files removed.
    let _folder = crate::outdir::RunFolder::begin(&base_out)?;
    write_config_used(&base, &base_out)?;

    let n = variants.len();
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let jobs = opts.jobs.unwrap_or(cores).clamp(1, n);
    if !opts.quiet {
        eprintln!("[sweep] {n} variants, {jobs} at a time, outputs in {}", base_out.display());
    }
    let next = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<RunSummary, String>>>> = Mutex::new((0..n).map(|_| None).collect());
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(variant) = variants.get(i) else { break };
                let result = run_variant(variant, &runner);
                if !opts.quiet {
                    let done = finished.fetch_add(1, Ordering::Relaxed) + 1;
                    let label = label(opts, variant);
                    match &result {
                        Ok(_) => eprintln!("[sweep] {done}/{n} {label}: done"),
                        Err(e) => eprintln!("[sweep] {done}/{n} {label}: failed: {e}"),
                    }
                }
                results.lock().unwrap_or_else(|p| p.into_inner())[i] = Some(result);
            });
        }
    });
    let results: Vec<Result<RunSummary, String>> = results
        .into_inner()
        .unwrap_or_else(|p| p.into_inner())
        .into_iter()
        .map(|r| r.unwrap_or_else(|| Err("not run".into())))
        .collect();

    let csv_path = base_out.join("sweep.csv");
    let csv = sweep_csv(opts, &variants, &results, fields);
    std::fs::write(&csv_path, csv).map_err(|source| SessionError::Write { path: csv_path.clone(), source })?;
    if !opts.quiet {
        eprintln!("[sweep] wrote {}", csv_path.display());
    }

    let ok = results.iter().filter(|r| r.is_ok()).count();
    if ok == 0 {
        let first = results.iter().find_map(|r| r.as_ref().err()).cloned().unwrap_or_default();
        return Err(SessionError::Sweep(format!("all {n} variants failed; the first: {first}")));
    }
    if let [vary] = opts.vary.as_slice() {
        write_plot(opts, vary, &variants, &results, &base_out)?;
    }
    if ok < n {
        eprintln!("[sweep] warning: {} of {n} variants failed (see the status column of sweep.csv)", n - ok);
    }
    Ok(())
}

fn run_variant<F>(variant: &Variant, runner: &F) -> Result<RunSummary, String>
where
    F: Fn(&SandboxConfig, &RunOptions, Option<&AtomicBool>) -> Result<RunSummary, RunError> + Sync,
{
    let out_dir = variant.config.output.dir.clone();
    let (_folder, _) = crate::session::begin_run(&variant.config).map_err(|e| e.to_string())?;
    let run_opts = RunOptions { out_dir, render_frames: false, progress: false, write_csv: false, write_plot: false };
    runner(&variant.config, &run_opts, None).map_err(|e| e.to_string())
}

fn label(opts: &SweepOptions, variant: &Variant) -> String {
    opts.vary.iter().zip(&variant.values).map(|(v, x)| format!("{}={x}", v.key)).collect::<Vec<_>>().join(" ")
}

fn write_plot(
    opts: &SweepOptions,
    vary: &Vary,
    variants: &[Variant],
    results: &[Result<RunSummary, String>],
    out: &Path,
) -> Result<(), SessionError> {
    let mut points = Vec::new();
    for (variant, result) in variants.iter().zip(results) {
        let Ok(x) = variant.values[0].parse::<f64>() else {
            if !opts.quiet {
                eprintln!("[sweep] no plot: `{}` values are not numbers", vary.key);
            }
            return Ok(());
        };
        if let Ok(summary) = result {
            match metric_value(summary, &opts.metric) {
                Some(y) => points.push((x, y)),
                None => {
                    return Err(SessionError::Sweep(format!("--metric {}: not a numeric summary metric", opts.metric)));
                }
            }
        }
    }
    let path = out.join("sweep.png");
    crate::output::write_metric_plot(&path, &vary.key, &opts.metric, &points)
        .map_err(|source| SessionError::Write { path: path.clone(), source })?;
    if !opts.quiet {
        eprintln!("[sweep] wrote {}", path.display());
    }
    Ok(())
}

fn metric_value(summary: &RunSummary, metric: &str) -> Option<f64> {
    let json = serde_json::to_value(summary).ok()?;
    match json.get(metric)? {
        serde_json::Value::Number(x) => x.as_f64(),
        serde_json::Value::Null => Some(f64::NAN),
        _ => None,
    }
}

/// The CSV: `variant`, the varied keys, `status`, then every summary field in declaration
/// order (3-vectors as `name[0]`..`name[2]`), then `error`.
fn sweep_csv(
    opts: &SweepOptions,
    variants: &[Variant],
    results: &[Result<RunSummary, String>],
    fields: &[&str],
) -> String {
    let mut columns: Vec<String> = Vec::new();
    // Array fields get one column per element; their length comes from a successful run.
    let sample = results.iter().find_map(|r| r.as_ref().ok()).and_then(|s| serde_json::to_value(s).ok());
    for &f in fields {
        match sample.as_ref().and_then(|s| s.get(f)) {
            Some(serde_json::Value::Array(a)) => columns.extend((0..a.len()).map(|i| format!("{f}[{i}]"))),
            _ => columns.push(f.to_string()),
        }
    }
    let mut out = String::new();
    let mut header = vec!["variant".to_string()];
    header.extend(opts.vary.iter().map(|v| v.key.clone()));
    header.push("status".into());
    header.extend(columns.iter().cloned());
    header.push("error".into());
    push_row(&mut out, &header);
    for (i, (variant, result)) in variants.iter().zip(results).enumerate() {
        let mut row = vec![i.to_string()];
        row.extend(variant.values.iter().cloned());
        match result {
            Ok(summary) => {
                row.push("ok".into());
                let json = serde_json::to_value(summary).unwrap_or_default();
                for &f in fields {
                    match json.get(f) {
                        Some(serde_json::Value::Array(a)) => row.extend(a.iter().map(cell)),
                        Some(v) => row.push(cell(v)),
                        None => row.push(String::new()),
                    }
                }
                row.push(String::new());
            }
            Err(e) => {
                row.push("failed".into());
                row.extend(columns.iter().map(|_| String::new()));
                row.push(e.clone());
            }
        }
        push_row(&mut out, &row);
    }
    out
}

fn cell(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::Null => String::new(),
        serde_json::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

fn push_row(out: &mut String, fields: &[String]) {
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

/// The field names of [`RunSummary`] in declaration order, read from its `Deserialize` impl
/// (so the sweep's columns follow the summary without a second list to keep in step).
pub fn summary_fields() -> &'static [&'static str] {
    use serde::Deserialize;
    let mut probe = FieldProbe(&[]);
    let _ = RunSummary::deserialize(&mut probe);
    probe.0
}

struct FieldProbe(&'static [&'static str]);

#[derive(Debug)]
struct ProbeDone;

impl std::fmt::Display for ProbeDone {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("field probe")
    }
}

impl std::error::Error for ProbeDone {}

impl serde::de::Error for ProbeDone {
    fn custom<T: std::fmt::Display>(_: T) -> Self {
        ProbeDone
    }
}

impl<'de> serde::Deserializer<'de> for &mut FieldProbe {
    type Error = ProbeDone;

    fn deserialize_any<V: serde::de::Visitor<'de>>(self, _: V) -> Result<V::Value, ProbeDone> {
        Err(ProbeDone)
    }

    fn deserialize_struct<V: serde::de::Visitor<'de>>(
        self,
        _name: &'static str,
        fields: &'static [&'static str],
        _: V,
    ) -> Result<V::Value, ProbeDone> {
        self.0 = fields;
        Err(ProbeDone)
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf option
        unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier ignored_any
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vary_lists_split_at_top_level_commas() {
        let v = parse_vary("controller.k_pv=[100, 100, 100],[50,50,50]").unwrap();
        assert_eq!(v.key, "controller.k_pv");
        assert_eq!(v.values, ["[100, 100, 100]", "[50,50,50]"]);
        let v = parse_vary("output.dir=\"a,b\",c").unwrap();
        assert_eq!(v.values, ["\"a,b\"", "c"]);
        for bad in ["controller.k_d", "controller.k_d=1,,2", "controller.k_d=[1,2", "x..y=1"] {
            let e = parse_vary(bad).unwrap_err();
            assert!(e.contains(bad), "{e}");
        }
    }

    #[test]
    fn summary_fields_come_from_the_type() {
        let f = summary_fields();
        assert!(f.len() > 10, "{f:?}");
        assert!(f.contains(&DEFAULT_METRIC), "{f:?}");
        assert_eq!(f[0], "steps", "declaration order");
    }

    /// A summary whose metrics are known functions of the config, built from the field list so
    /// the test follows the summary type (3-vectors, the joint name and the optional time are
    /// recognised by their names).
    fn fake_summary(c: &SandboxConfig) -> RunSummary {
        let mut m = serde_json::Map::new();
        for &f in summary_fields() {
            let v = if f.ends_with("_xyz_mm") || f.ends_with("_xyz") {
                serde_json::json!([1.0, 2.0, 3.0])
            } else if f.ends_with("_joint") {
                serde_json::json!("RARM1")
            } else if f.starts_with("first_") {
                serde_json::Value::Null
            } else if f == DEFAULT_METRIC {
                serde_json::json!(c.controller.k_d + c.wall.stiffness / 1000.0)
            } else {
                serde_json::json!(1)
            };
            m.insert(f.to_string(), v);
        }
        serde_json::from_value(serde_json::Value::Object(m)).expect("fake summary matches RunSummary")
    }

    fn sweep_opts(name: &str, vary: &[&str], jobs: usize) -> SweepOptions {
        let dir = std::env::temp_dir().join(format!("sandbox_sweep_unit_{name}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/hoap2.urdf");
        let cfg = dir.join("base.toml");
        std::fs::write(&cfg, format!("[robot]\nurdf = {:?}\n", urdf.display().to_string())).unwrap();
        SweepOptions {
            config_path: cfg,
            sets: vec![parse_set_arg("simulation.duration=2").unwrap()],
            out: Some(dir.join("out")),
            vary: vary.iter().map(|v| parse_vary(v).unwrap()).collect(),
            jobs: Some(jobs),
            metric: DEFAULT_METRIC.into(),
            quiet: true,
            yes: false,
        }
    }

    #[test]
    fn grid_csv_rows_are_in_variant_order_whatever_the_threads_do() {
        let vary = ["controller.k_d=1,2,4", "wall.stiffness=500,1000"];
        let seen = Mutex::new(Vec::new());
        let runner = |c: &SandboxConfig, o: &RunOptions, _: Option<&AtomicBool>| {
            assert!(!o.render_frames && !c.output.frames, "variants never render");
            assert_eq!(c.simulation.duration, 2.0, "--set applies to every variant");
            seen.lock().unwrap().push((c.controller.k_d, c.wall.stiffness));
            Ok(fake_summary(c))
        };
        let parallel = sweep_opts("par", &vary, 3);
        sweep_with(&parallel, runner).unwrap();
        assert_eq!(seen.lock().unwrap().len(), 6);
        let out = parallel.out.clone().unwrap();
        let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
        let rows: Vec<Vec<&str>> = csv.lines().map(|l| l.split(',').collect()).collect();
        assert_eq!(rows.len(), 7, "{csv}");
        assert_eq!(&rows[0][..5], ["variant", "controller.k_d", "wall.stiffness", "status", "steps"]);
        let col = rows[0].iter().position(|h| *h == DEFAULT_METRIC).unwrap();
        let expected = [(1.0, 500.0), (1.0, 1000.0), (2.0, 500.0), (2.0, 1000.0), (4.0, 500.0), (4.0, 1000.0)];
        for (row, (k_d, k)) in rows[1..].iter().zip(expected) {
            assert_eq!(row[1].parse::<f64>().unwrap(), k_d, "first --vary varies slowest");
            assert_eq!(row[2].parse::<f64>().unwrap(), k);
            assert_eq!(row[3], "ok");
            // The fake metric is exact in binary for these inputs (sums of small dyadics and 0.5).
            assert_eq!(row[col].parse::<f64>().unwrap(), k_d + k / 1000.0);
        }
        assert!(rows[0].contains(&"final_com_error_xyz_mm[2]"), "3-vectors get one column per axis");
        assert!(out.join("sweep/variant_005/config_used.toml").is_file());
        assert!(!out.join("sweep.png").exists(), "no plot for two varied keys");

        let serial = sweep_opts("ser", &vary, 1);
        sweep_with(&serial, |c: &SandboxConfig, _: &RunOptions, _: Option<&AtomicBool>| Ok(fake_summary(c))).unwrap();
        let csv1 = std::fs::read_to_string(serial.out.unwrap().join("sweep.csv")).unwrap();
        assert_eq!(csv, csv1, "deterministic: 3 jobs and 1 job give the same bytes");
    }

    #[test]
    fn one_key_sweep_plots_and_failures_are_reported() {
        let opts = sweep_opts("one", &["controller.k_d=1,2,3"], 2);
        let runner = |c: &SandboxConfig, _: &RunOptions, _: Option<&AtomicBool>| {
            if c.controller.k_d == 2.0 {
                Err(RunError::WrongRobot("stand-in failure".into()))
            } else {
                Ok(fake_summary(c))
            }
        };
        sweep_with(&opts, runner).unwrap();
        let out = opts.out.clone().unwrap();
        let png = std::fs::read(out.join("sweep.png")).unwrap();
        assert_eq!(&png[..4], b"\x89PNG");
        let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
        let failed: Vec<&str> = csv.lines().filter(|l| l.contains(",failed,")).collect();
        assert_eq!(failed.len(), 1, "{csv}");
        let why = RunError::WrongRobot("stand-in failure".into()).to_string();
        assert!(failed[0].starts_with("1,2,failed,") && failed[0].ends_with(&why), "{csv}");

        let all_fail = sweep_opts("fail", &["controller.k_d=1,2"], 2);
        let e = sweep_with(&all_fail, |_: &SandboxConfig, _: &RunOptions, _: Option<&AtomicBool>| {
            Err(RunError::WrongRobot("stand-in failure".into()))
        })
        .unwrap_err()
        .to_string();
        assert!(e.contains("all 2 variants failed"), "{e}");
    }

    #[test]
    fn csv_quotes_what_needs_quoting() {
        let mut s = String::new();
        push_row(&mut s, &["a".into(), "[1,2]".into(), "say \"hi\"".into()]);
        assert_eq!(s, "a,\"[1,2]\",\"say \"\"hi\"\"\"\n");
    }
}
