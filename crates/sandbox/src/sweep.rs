//! `sandbox sweep`: a grid of config variants × seeds run in parallel, one CSV row of metrics
//! per run, a robustness table per variant; shardable over many machines and mergeable.
//!
//! Every variant is the base config plus one `--vary` value per key, loaded and checked exactly
//! like a `--set` (so a bad value fails before anything runs and the error names the `--vary`
//! argument). With `--seeds N` every variant runs N times, with `perturbation.seed` = its seed,
//! seed + 1, …, seed + N − 1 (common random numbers: seed k of every variant draws the same
//! noise). Runs never render. Each finished run's row is appended to a journal at once
//! (`sweep::journal`), so a killed sweep keeps its rows; at the end the rows are written in run order
//! (variant slowest, seed fastest), so `sweep.csv` is deterministic whatever the threads, shards
//! or machines did. `--shard m/n` runs every run whose index is m − 1 modulo n ([`plan::Shard`]);
//! [`merge`] joins the shards' journals into the files a one-machine run writes.

mod journal;
mod plan;
mod robustness;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Mutex;

use serde::{Deserialize, Serialize};

pub use journal::{Columns, Journal, WALL_CLOCK_FIELDS};
pub use plan::{definition_hash, derived_seed, parse_shard, run_dir, shard_from_env, Run, Shard};
pub use robustness::{robustness_csv, Table, CRITERIA};

use crate::config::{did_you_mean, parse_set_arg, SandboxConfig, SetArg};
use crate::output::RunSummary;
use crate::scenario::{RunError, RunOptions};
use crate::session::{load_checked, Overrides, SessionError};

/// The metric plotted by default: the RMS force-tracking error of the wiping hand, the main
/// outcome of the paper's force-controlled axis.
pub const DEFAULT_METRIC: &str = "rms_hand_force_error_n";

/// Most runs (variants × seeds) one sweep may have (a typo in a value list should not start a
/// week of runs).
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
    /// `--out`: the sweep's folder (default: `<output.dir>/sweep`).
    pub out: Option<PathBuf>,
    /// The varied keys.
    pub vary: Vec<Vary>,
    /// Parallel runs; `None` = number of cores.
    pub jobs: Option<usize>,
    /// The metric plotted against a single varied key.
    pub metric: String,
    /// No per-run progress lines.
    pub quiet: bool,
    /// Runs per variant (`--seeds`), ≥ 1.
    pub seeds: usize,
    /// Only this shard's runs (`--shard m/n`); a shard resumes: rows already in its journal are
    /// kept and not run again.
    pub shard: Option<Shard>,
    /// Without `--shard`: keep the rows of an interrupted run of the same sweep in the folder
    /// instead of starting afresh.
    pub resume: bool,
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
pub fn build_variants(opts: &SweepOptions, sweep_dir: &Path) -> Result<Vec<Variant>, SessionError> {
    for v in &opts.vary {
        // What a sweep sets for every run itself: varying it would change nothing.
        let why = match v.key.as_str() {
            "output.dir" => Some("every run writes into its own folder under the sweep's --out"),
            "output.frames" | "output.video" => Some("a sweep's runs never render"),
            "output.csv" | "output.plot" => Some("a sweep's runs write no timeseries.csv and no fig2.png"),
            _ => None,
        };
        if let Some(why) = why {
            return Err(SessionError::Sweep(format!("--vary {}: not a key a sweep can vary: {why}", v.key)));
        }
    }
    for (i, v) in opts.vary.iter().enumerate() {
        if opts.vary[..i].iter().any(|w| w.key == v.key) {
            return Err(SessionError::Sweep(format!("--vary {}: the key is varied twice", v.key)));
        }
    }
    let count = opts.vary.iter().try_fold(opts.seeds.max(1), |n, v| n.checked_mul(v.values.len()));
    let count = match count {
        Some(n) if n <= MAX_VARIANTS => n / opts.seeds.max(1),
        _ => {
            return Err(SessionError::Sweep(format!(
                "the sweep has more than {MAX_VARIANTS} runs (variants × --seeds); vary fewer keys or values"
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
        let overrides = Overrides { out: Some(run_dir(sweep_dir, index, 0)), no_render: true };
        let config = load_checked(&opts.config_path, &sets, &overrides)?;
        variants.push(Variant { values, config });
    }
    Ok(variants)
}

/// Every run of the grid: variant `i`, seed number `k` at index `i · seeds + k`, with its
/// derived seed and its folder.
pub fn expand_runs(variants: &[Variant], seeds: usize, sweep_dir: &Path) -> Vec<Run> {
    let mut runs = Vec::with_capacity(variants.len() * seeds);
    for (i, v) in variants.iter().enumerate() {
        for k in 0..seeds {
            let mut config = v.config.clone();
            config.perturbation.seed = derived_seed(v.config.perturbation.seed, k);
            config.output.dir = run_dir(sweep_dir, i, k);
            runs.push(Run { index: i * seeds + k, variant: i, seed_index: k, config });
        }
    }
    runs
}

/// A real summary (one sample of zeros), whose JSON shape gives the columns and which fields
/// are numbers.
pub fn probe_summary() -> RunSummary {
    let channels = crate::output::Channels::shipped();
    let n = channels.len();
    let zeros = vec![0.0; n];
    let mut rec = crate::output::Recorder::new(channels, None, 1).expect("the shipped robot's channels are valid");
    let sample = crate::output::Sample::zeros(0.0, &zeros);
    rec.push(&sample).expect("a valid sample");
    rec.summary(1.0).expect("one sample pushed")
}

/// The summary fields a sweep can plot: the numeric (or optional numeric) columns of
/// `sweep.csv`, in declaration order.
pub fn numeric_metrics() -> Vec<&'static str> {
    let json = serde_json::to_value(probe_summary()).unwrap_or_default();
    summary_fields()
        .iter()
        .copied()
        .filter(|f| !WALL_CLOCK_FIELDS.contains(f))
        .filter(|f| matches!(json.get(*f), Some(serde_json::Value::Number(_) | serde_json::Value::Null)))
        .collect()
}

/// Refuses a `--metric` that is not a numeric column of `sweep.csv`, listing those that are.
pub fn check_metric(metric: &str) -> Result<(), SessionError> {
    let numeric = numeric_metrics();
    if numeric.contains(&metric) {
        return Ok(());
    }
    let why = if WALL_CLOCK_FIELDS.contains(&metric) {
        "a wall-clock time (in timing.csv, not sweep.csv)".to_string()
    } else if summary_fields().contains(&metric) {
        "not a number (a vector or a text field)".to_string()
    } else {
        "not a summary metric".to_string()
    };
    let hint = did_you_mean(metric, numeric.iter().copied()).map_or(String::new(), |s| format!("did you mean `{s}`? "));
    Err(SessionError::Sweep(format!("--metric {metric}: {why}; {hint}numeric metrics: {}", numeric.join(", "))))
}

/// What a shard's `shard-M-of-N.json` records: the sweep it belongs to and where its rows are.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// `sandbox-sweep-shard v1`.
    pub format: String,
    /// [`definition_hash`] of the sweep.
    pub sweep_hash: String,
    /// m (1-based).
    pub shard: usize,
    /// n.
    pub shards: usize,
    /// Runs in the whole sweep.
    pub runs: usize,
    /// Runs of this shard.
    pub runs_in_shard: usize,
    /// The `sweep.csv` header line.
    pub header: String,
}

const MANIFEST_FORMAT: &str = "sandbox-sweep-shard v1";

/// The journals of a shard in `dir`: rows and timing. A whole sweep (1/1) journals straight
/// into `sweep.csv` and `timing.csv`.
fn journal_paths(dir: &Path, shard: Shard) -> (PathBuf, PathBuf) {
    if shard.n == 1 {
        (dir.join("sweep.csv"), dir.join("timing.csv"))
    } else {
        (dir.join(format!("{}.csv", shard.stem())), dir.join(format!("{}.timing.csv", shard.stem())))
    }
}

/// Where a shard's manifest goes: `shard-M-of-N.json`, what `sweep merge` looks for; a whole
/// sweep's (which `--resume` checks) is the hidden `.sandbox-sweep.json`.
fn manifest_path(dir: &Path, shard: Shard) -> PathBuf {
    if shard.n == 1 {
        dir.join(".sandbox-sweep.json")
    } else {
        dir.join(format!("{}.json", shard.stem()))
    }
}

fn remove_if_there(path: &Path) -> Result<(), SessionError> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(SessionError::Write { path: path.to_path_buf(), source: e })
        }
        _ => Ok(()),
    }
}

/// Removes what an earlier sweep left in `dir` (never a single run's files): the run folders,
/// the result files, every shard journal and manifest, and variant folders of the old layout.
fn clean(dir: &Path) -> Result<(), SessionError> {
    let rm = |p: PathBuf| -> Result<(), SessionError> {
        let r = if p.is_dir() { std::fs::remove_dir_all(&p) } else { std::fs::remove_file(&p) };
        match r {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(SessionError::Write { path: p, source: e }),
            _ => Ok(()),
        }
    };
    for name in
        ["runs", "sweep.csv", "timing.csv", "robustness.csv", "sweep.png", "robustness.png", ".sandbox-sweep.json"]
    {
        rm(dir.join(name))?;
    }
    let Ok(entries) = std::fs::read_dir(dir) else { return Ok(()) };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with("shard-") && (name.ends_with(".json") || name.ends_with(".csv")) {
            rm(e.path())?;
        }
    }
    // The layout before runs/: OUT/sweep/variant_NNN.
    let old = dir.join("sweep");
    if let Ok(entries) = std::fs::read_dir(&old) {
        for e in entries.flatten() {
            if e.file_name().to_string_lossy().starts_with("variant_") {
                rm(e.path())?;
            }
        }
        let _ = std::fs::remove_dir(&old);
    }
    Ok(())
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
    check_metric(&opts.metric)?;
    if opts.seeds == 0 {
        return Err(SessionError::Sweep("--seeds 0: a sweep runs every variant at least once".into()));
    }
    let base = load_checked(&opts.config_path, &opts.sets, &Overrides { out: None, no_render: true })?;
    let dir = opts.out.clone().unwrap_or_else(|| base.output.dir.join("sweep"));
    // Before building the variants (10,000 of them take a while to check): what it will cost.
    let n_variants = opts.vary.iter().map(|v| v.values.len()).fold(1usize, |n, k| n.saturating_mul(k));
    let count = n_variants.saturating_mul(opts.seeds);
    if count <= MAX_VARIANTS {
        let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
        let mut variant = base.clone();
        // For the estimate only: what a sweep's run writes: its summary and config_used.toml, no CSV, frames or plots.
        variant.output.csv = false;
        variant.output.frames = false;
        variant.output.plot = false;
        let share = opts.shard.map_or(count, |s| s.len(count));
        let estimate = crate::budget::sweep_estimate(&variant, share, opts.jobs.map_or(cores, |j| j.min(share.max(1))));
        let what = if opts.seeds > 1 || opts.shard.is_some() {
            format!(
                "this sweep of {share} runs ({n_variants} variants × {} seeds{})",
                opts.seeds,
                opts.shard.map_or(String::new(), |s| format!(", shard {s}"))
            )
        } else {
            format!("this sweep of {count} variants")
        };
        crate::budget::check(&estimate, &dir, opts.yes, &what, &crate::budget::run_description(&variant))
            .map_err(SessionError::TooLarge)?;
    }
    let variants = build_variants(opts, &dir)?;
    let runs = expand_runs(&variants, opts.seeds, &dir);
    let keys: Vec<String> = opts.vary.iter().map(|v| v.key.clone()).collect();
    let columns = Columns::new(&keys, &probe_summary());
    let header = columns.header_line();
    let hash = definition_hash(&header, &runs).map_err(SessionError::Sweep)?;
    let shard = opts.shard.unwrap_or(Shard::ALL);
    // A whole sweep's folder is a run folder too: locked exclusively, the previous sweep's files
    // removed. A shard or a --resume writes one journal: the folder lock shared (shards share
    // their folder, each writing only its own files) and the journal's own lock exclusive, so a
    // second writer of the same journal is refused instead of garbling it.
    let what = if shard.n == 1 { "the sweep".to_string() } else { format!("shard {shard}") };
    let lock_name = format!(".{}.lock", shard.stem());
    let (_folder, _locks) = if opts.shard.is_none() && !opts.resume {
        let folder = crate::outdir::RunFolder::begin(&dir)?;
        clean(&dir)?;
        (Some(folder), None)
    } else {
        let locks = crate::outdir::lock_sweep_folder(
            &dir,
            crate::outdir::LockMode::Journal,
            Some((lock_name.as_str(), what.as_str())),
        )?;
        if shard.n == 1 {
            // Written again at the end from every row: never left describing fewer rows.
            for name in ["robustness.csv", "sweep.png", "robustness.png"] {
                remove_if_there(&dir.join(name))?;
            }
        }
        (None, Some(locks))
    };
    std::fs::create_dir_all(&dir).map_err(|source| SessionError::Write { path: dir.clone(), source })?;

    let manifest = Manifest {
        format: MANIFEST_FORMAT.into(),
        sweep_hash: hash.clone(),
        shard: shard.m,
        shards: shard.n,
        runs: runs.len(),
        runs_in_shard: shard.len(runs.len()),
        header: header.clone(),
    };
    let manifest_path = manifest_path(&dir, shard);
    if let Ok(text) = std::fs::read_to_string(&manifest_path) {
        let old: Option<Manifest> = serde_json::from_str(&text).ok();
        if old.as_ref().map(|m| &m.sweep_hash) != Some(&hash) {
            return Err(SessionError::Sweep(format!(
                "{} belongs to another sweep (hash {}; this sweep is {hash}): give another --out, or remove that folder",
                manifest_path.display(),
                old.map_or("unreadable".to_string(), |m| m.sweep_hash)
            )));
        }
    }
    let text = serde_json::to_string_pretty(&manifest).unwrap_or_default() + "\n";
    journal::write_atomic(&manifest_path, &text)
        .map_err(|source| SessionError::Write { path: manifest_path.clone(), source })?;
    let (rows_path, timing_path) = journal_paths(&dir, shard);
    let open =
        |p: &Path, h: &str| Journal::open(p, h).map_err(|source| SessionError::Write { path: p.to_path_buf(), source });
    let (rows_journal, present) = open(&rows_path, &header)?;
    let (timing_journal, _) = open(&timing_path, journal::TIMING_HEADER)?;
    RowCheck::new(&header).check(&rows_path, &present)?;

    let todo: Vec<&Run> = runs.iter().filter(|r| shard.owns(r.index) && !present.contains_key(&r.index)).collect();
    let n = todo.len();
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let jobs = opts.jobs.unwrap_or(cores).clamp(1, n.max(1));
    if !opts.quiet {
        let shard_note = if shard.n > 1 { format!("shard {shard}: ") } else { String::new() };
        let skipped = manifest.runs_in_shard - n;
        let skip_note = if skipped > 0 { format!(" ({skipped} already done)") } else { String::new() };
        eprintln!(
            "[sweep] {shard_note}{n} runs{skip_note} of {} ({} variants × {} seeds), {jobs} at a time, outputs in {}",
            runs.len(),
            variants.len(),
            opts.seeds,
            dir.display()
        );
    }
    let next = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    let journals = Mutex::new((rows_journal, timing_journal));
    let first_error: Mutex<Option<String>> = Mutex::new(None);
    let failed = AtomicUsize::new(0);
    let write_error: Mutex<Option<SessionError>> = Mutex::new(None);
    let machine_failed = AtomicUsize::new(0);
    let first_machine_error: Mutex<Option<String>> = Mutex::new(None);
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(run) = todo.get(i) else { break };
                let what =
                    format!("run {} (variant {}, seed {})", run.index, run.variant, run.config.perturbation.seed);
                let result = match run_one(run, &runner) {
                    Outcome::Result(r) => r.map(|s| *s),
                    Outcome::Machine(e) => {
                        // Not a result of the experiment: no row, so --resume (or the shard run
                        // again) runs it; no new run starts, the machine is likely to fail it too.
                        machine_failed.fetch_add(1, Ordering::Relaxed);
                        first_machine_error.lock().unwrap_or_else(|p| p.into_inner()).get_or_insert_with(|| e.clone());
                        next.store(usize::MAX / 2, Ordering::Relaxed);
                        crate::console::err(format!("[sweep] {what}: not done: {e}"));
                        continue;
                    }
                };
                let row = columns.row(
                    run.index,
                    run.variant,
                    run.config.perturbation.seed,
                    &variants[run.variant].values,
                    &result,
                );
                let timing = journal::timing_row(run.index, &result);
                {
                    let mut j = journals.lock().unwrap_or_else(|p| p.into_inner());
                    if let Err(source) = j.0.append(&row).and_then(|_| j.1.append(&timing)) {
                        let path = rows_path.clone();
                        write_error
                            .lock()
                            .unwrap_or_else(|p| p.into_inner())
                            .get_or_insert(SessionError::Write { path, source });
                        next.store(usize::MAX / 2, Ordering::Relaxed);
                    }
                }
                if let Err(e) = &result {
                    failed.fetch_add(1, Ordering::Relaxed);
                    first_error.lock().unwrap_or_else(|p| p.into_inner()).get_or_insert_with(|| e.clone());
                }
                if !opts.quiet {
                    let done = finished.fetch_add(1, Ordering::Relaxed) + 1;
                    let label = label(opts, &variants[run.variant]);
                    match &result {
                        Ok(_) => eprintln!("[sweep] {done}/{n} {what} {label}: done"),
                        Err(e) => eprintln!("[sweep] {done}/{n} {what} {label}: failed: {e}"),
                    }
                }
            });
        }
    });
    let again = if shard.n == 1 {
        "run the same command with --resume to run them (the rows already written stay)".to_string()
    } else {
        "run the same command again: the shard runs only what is missing".to_string()
    };
    if let Some(e) = write_error.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(SessionError::Sweep(format!(
            "{e}; the sweep stopped, its rows so far are kept; once the cause is fixed, {again}"
        )));
    }
    let machine_failed = machine_failed.into_inner();
    if machine_failed > 0 {
        let first = first_machine_error.into_inner().unwrap_or_else(|p| p.into_inner()).unwrap_or_default();
        let done = finished.load(Ordering::Relaxed);
        return Err(SessionError::Sweep(format!(
            "{machine_failed} run{s} could not be done because of the machine, not the experiment (the first: {first}); \
             the sweep stopped after {done} of {n} runs; {what} is incomplete and has no results yet (no row for those runs, \
             nothing counted in robustness.csv); once the cause is fixed, {again}",
            s = if machine_failed > 1 { "s" } else { "" },
        )));
    }
    let failed = failed.into_inner();

    if shard.n == 1 {
        let read = |p: &Path, h: &str| {
            journal::read_rows(p, h).map_err(|source| SessionError::Write { path: p.to_path_buf(), source })
        };
        let rows = read(&rows_path, &header)?;
        let timing = read(&timing_path, journal::TIMING_HEADER)?;
        let table = robustness::write_results(&dir, &header, &rows, &timing, &opts.metric, opts.quiet)?;
        print!("{table}");
        if !opts.quiet {
            eprintln!("[sweep] wrote {} and robustness.csv, timing.csv beside it", rows_path.display());
        }
    } else if !opts.quiet {
        eprintln!(
            "[sweep] shard {shard} done: rows in {}; when every shard is done: sandbox sweep merge {}",
            rows_path.display(),
            dir.display()
        );
    }
    if n > 0 && failed == n {
        let first = first_error.into_inner().unwrap_or_else(|p| p.into_inner()).unwrap_or_default();
        return Err(SessionError::Sweep(format!("all {n} runs failed; the first: {first}")));
    }
    if failed > 0 {
        eprintln!("[sweep] warning: {failed} of {n} runs failed (see the status column of the rows)");
    }
    Ok(())
}

/// What became of one run.
enum Outcome {
    /// A result of the experiment: its summary, or why the physics, the controller or the
    /// config made it fail. Journaled and counted.
    Result(Result<Box<RunSummary>, String>),
    /// The machine failed it (a file that could not be written, a busy folder, an interrupt):
    /// not a result; not journaled, so it is run again.
    Machine(String),
}

fn run_one<F>(run: &Run, runner: &F) -> Outcome
where
    F: Fn(&SandboxConfig, &RunOptions, Option<&AtomicBool>) -> Result<RunSummary, RunError> + Sync,
{
    let out_dir = run.config.output.dir.clone();
    let _folder = match crate::session::begin_run(&run.config) {
        Ok((folder, _)) => folder,
        Err(e) => return Outcome::Machine(e.to_string()),
    };
    let run_opts = RunOptions { out_dir, render_frames: false, progress: false, write_csv: false, write_plot: false };
    match runner(&run.config, &run_opts, None) {
        Ok(summary) => Outcome::Result(Ok(Box::new(summary))),
        Err(e) if e.is_machine_failure() || crate::interrupt::interrupted() => Outcome::Machine(e.to_string()),
        Err(e) => Outcome::Result(Err(e.to_string())),
    }
}

fn label(opts: &SweepOptions, variant: &Variant) -> String {
    opts.vary.iter().zip(&variant.values).map(|(v, x)| format!("{}={x}", v.key)).collect::<Vec<_>>().join(" ")
}

/// `sandbox sweep merge DIR…`: joins the shard journals found in `dirs` into `sweep.csv`,
/// `timing.csv`, `robustness.csv` and the plots in `out` (default: the first folder). Fails,
/// writing nothing, unless every shard 1..=n of one sweep definition is there, complete.
pub fn merge(dirs: &[PathBuf], out: Option<&Path>, metric: &str, quiet: bool) -> Result<(), SessionError> {
    check_metric(metric)?;
    let Some(first) = dirs.first() else {
        return Err(SessionError::Sweep("sandbox sweep merge: give the shards' folders".into()));
    };
    // Nothing may write the shards while they are read, nor the results while they are
    // written: the output folder exclusively (a second merge, a shard or a run there is
    // refused), the other folders shared with every shard's lock.
    for dir in dirs {
        if !dir.is_dir() {
            return Err(SessionError::Sweep(format!("cannot read {}: not a folder", dir.display())));
        }
    }
    let out = out.unwrap_or(first);
    let out_canonical = std::fs::create_dir_all(out).and_then(|_| std::fs::canonicalize(out));
    let out_canonical = out_canonical.map_err(|source| SessionError::Write { path: out.to_path_buf(), source })?;
    let mut locks = vec![crate::outdir::lock_sweep_folder(out, crate::outdir::LockMode::Results, None)?];
    let mut locked = vec![out_canonical];
    for dir in dirs {
        let canonical = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.clone());
        if !locked.contains(&canonical) {
            locks.push(crate::outdir::lock_sweep_folder(dir, crate::outdir::LockMode::Read, None)?);
            locked.push(canonical);
        }
    }
    let mut shards: Vec<(PathBuf, Manifest)> = Vec::new();
    for dir in dirs {
        let entries =
            std::fs::read_dir(dir).map_err(|e| SessionError::Sweep(format!("cannot read {}: {e}", dir.display())))?;
        let mut found = 0;
        let mut names: Vec<PathBuf> = entries.flatten().map(|e| e.path()).collect();
        names.sort();
        for path in names {
            let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
            if !(name.starts_with("shard-") && name.ends_with(".json")) {
                continue;
            }
            let text = std::fs::read_to_string(&path)
                .map_err(|e| SessionError::Sweep(format!("cannot read {}: {e}", path.display())))?;
            let m: Manifest = serde_json::from_str(&text)
                .map_err(|e| SessionError::Sweep(format!("{} is not a shard manifest: {e}", path.display())))?;
            if m.format != MANIFEST_FORMAT {
                return Err(SessionError::Sweep(format!(
                    "{}: format `{}`, expected `{MANIFEST_FORMAT}`",
                    path.display(),
                    m.format
                )));
            }
            shards.push((dir.clone(), m));
            found += 1;
        }
        if found == 0 {
            return Err(SessionError::Sweep(format!(
                "{} holds no shard manifest (shard-M-of-N.json): not a sweep folder",
                dir.display()
            )));
        }
    }
    let (_, m0) = &shards[0];
    for (dir, m) in &shards {
        if m.sweep_hash != m0.sweep_hash || m.shards != m0.shards {
            return Err(SessionError::Sweep(format!(
                "the shards are not of one sweep: {} has shard {}/{} of sweep {}, {} has shard {}/{} of sweep {}",
                shards[0].0.display(),
                m0.shard,
                m0.shards,
                m0.sweep_hash,
                dir.display(),
                m.shard,
                m.shards,
                m.sweep_hash
            )));
        }
    }
    let n = m0.shards;
    let mut by_shard: BTreeMap<usize, &(PathBuf, Manifest)> = BTreeMap::new();
    for entry in &shards {
        if let Some(prev) = by_shard.insert(entry.1.shard, entry) {
            return Err(SessionError::Sweep(format!(
                "shard {}/{n} is in {} and in {}; give each shard once",
                entry.1.shard,
                prev.0.display(),
                entry.0.display()
            )));
        }
    }
    let missing: Vec<String> = (1..=n).filter(|m| !by_shard.contains_key(m)).map(|m| format!("{m}/{n}")).collect();
    if !missing.is_empty() {
        return Err(SessionError::Sweep(format!(
            "sweep {} is missing shard{} {} of {n}; run them (sandbox sweep … --shard m/{n}) or give their folders",
            m0.sweep_hash,
            if missing.len() > 1 { "s" } else { "" },
            missing.join(", ")
        )));
    }
    let mut rows = BTreeMap::new();
    let mut timing = BTreeMap::new();
    let columns = RowCheck::new(&m0.header);
    for (&m, (dir, man)) in &by_shard {
        let shard = Shard { m, n };
        let (rp, tp) = journal_paths(dir, shard);
        let read = |p: &Path, h: &str| journal::read_rows(p, h).map_err(|e| SessionError::Sweep(e.to_string()));
        let r = read(&rp, &man.header)?;
        let expected: Vec<usize> = (0..man.runs).filter(|&i| shard.owns(i)).collect();
        let absent: Vec<String> = expected.iter().filter(|i| !r.contains_key(i)).map(|i| i.to_string()).collect();
        if let Some(stray) = r.keys().find(|&&i| !shard.owns(i) || i >= man.runs) {
            return Err(SessionError::Sweep(format!("{}: run {stray} does not belong to shard {shard}", rp.display())));
        }
        if !absent.is_empty() {
            let list: Vec<&str> = absent.iter().take(10).map(String::as_str).collect();
            return Err(SessionError::Sweep(format!(
                "shard {shard} in {} is incomplete: {} of {} runs (missing run{} {}{}); resume it by running the same command again",
                dir.display(),
                r.len(),
                expected.len(),
                if absent.len() > 1 { "s" } else { "" },
                list.join(", "),
                if absent.len() > 10 { ", …" } else { "" }
            )));
        }
        columns.check(&rp, &r)?;
        rows.extend(r);
        timing.extend(read(&tp, journal::TIMING_HEADER)?);
    }
    // A previous merge's plots must not stay beside results they do not describe.
    for name in ["sweep.png", "robustness.png"] {
        remove_if_there(&out.join(name))?;
    }
    let table = robustness::write_results(out, &m0.header, &rows, &timing, metric, quiet)?;
    print!("{table}");
    if !quiet {
        eprintln!(
            "[sweep] merged {n} shards of sweep {} ({} runs) into {}",
            m0.sweep_hash,
            rows.len(),
            out.join("sweep.csv").display()
        );
    }
    drop(locks);
    Ok(())
}

/// Checks the rows of a journal before they are used: as many fields as the header, the run
/// index, variant and seed as whole numbers, a status of `ok` or `failed`, and in an `ok` row a
/// number (or nothing) in every numeric column.
struct RowCheck {
    width: usize,
    numeric: Vec<bool>,
    status: usize,
}

impl RowCheck {
    fn new(header: &str) -> Self {
        let names = journal::split_row(header.trim_end_matches('\n'));
        let metrics = numeric_metrics();
        let json = serde_json::to_value(probe_summary()).unwrap_or_default();
        let vectors: Vec<&str> = summary_fields()
            .iter()
            .copied()
            .filter(|f| matches!(json.get(*f), Some(serde_json::Value::Array(a)) if !a.is_empty() && a.iter().all(|v| v.is_number() || v.is_null())))
            .collect();
        let numeric = names
            .iter()
            .map(|n| {
                metrics.contains(&n.as_str())
                    || n.split_once('[').is_some_and(|(base, rest)| vectors.contains(&base) && rest.ends_with(']'))
            })
            .collect();
        let status = names.iter().position(|n| n == "status").unwrap_or(3);
        Self { width: names.len(), numeric, status }
    }

    fn check(&self, path: &Path, rows: &BTreeMap<usize, String>) -> Result<(), SessionError> {
        for (index, line) in rows {
            let f = journal::split_row(line.trim_end_matches('\n'));
            let bad = |why: String| {
                SessionError::Sweep(format!(
                    "{}: the row of run {index} is damaged ({why}); nothing was written. Delete that line and run \
                     the shard again (it runs only what is missing), then merge",
                    path.display()
                ))
            };
            if f.len() != self.width {
                return Err(bad(format!("{} fields, the header has {}", f.len(), self.width)));
            }
            for (k, name) in [(1, "variant"), (2, "seed")] {
                if f[k].parse::<u64>().is_err() {
                    return Err(bad(format!("{name} `{}` is not a whole number", crate::console::clip(&f[k], 40))));
                }
            }
            match f[self.status].as_str() {
                "ok" => {}
                "failed" => continue,
                other => {
                    return Err(bad(format!("status `{}`, expected ok or failed", crate::console::clip(other, 40))))
                }
            }
            for (cell, numeric) in f.iter().zip(&self.numeric) {
                if *numeric && !cell.is_empty() && cell.parse::<f64>().is_err() {
                    return Err(bad(format!("`{}` where a number belongs", crate::console::clip(cell, 40))));
                }
            }
        }
        Ok(())
    }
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
            } else if f.ends_with("_foot") || f == "feet_model" || f == "torque_limit_mode" {
                serde_json::json!("RLEGEE")
            } else if f == "feasible" {
                serde_json::json!(true)
            } else if f == "infeasible_reasons" {
                serde_json::json!([])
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
            seeds: 1,
            shard: None,
            resume: false,
            yes: false,
        }
    }

    fn ok_runner(c: &SandboxConfig, _: &RunOptions, _: Option<&AtomicBool>) -> Result<RunSummary, RunError> {
        Ok(fake_summary(c))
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
        assert_eq!(&rows[0][..7], ["run", "variant", "seed", "controller.k_d", "wall.stiffness", "status", "steps"]);
        let col = rows[0].iter().position(|h| *h == DEFAULT_METRIC).unwrap();
        let expected = [(1.0, 500.0), (1.0, 1000.0), (2.0, 500.0), (2.0, 1000.0), (4.0, 500.0), (4.0, 1000.0)];
        for (i, (row, (k_d, k))) in rows[1..].iter().zip(expected).enumerate() {
            assert_eq!(row[0], i.to_string());
            assert_eq!(row[3].parse::<f64>().unwrap(), k_d, "first --vary varies slowest");
            assert_eq!(row[4].parse::<f64>().unwrap(), k);
            assert_eq!(row[5], "ok");
            // The fake metric is exact in binary for these inputs (sums of small dyadics and 0.5).
            assert_eq!(row[col].parse::<f64>().unwrap(), k_d + k / 1000.0);
        }
        assert!(rows[0].contains(&"final_com_error_xyz_mm[2]"), "3-vectors get one column per axis");
        for wall in WALL_CLOCK_FIELDS {
            assert!(!rows[0].contains(&wall), "{wall} is in timing.csv, not sweep.csv");
        }
        assert!(out.join("runs/variant_005/seed_000/config_used.toml").is_file());
        assert!(!out.join("config_used.toml").exists(), "a sweep writes no single-run file");
        assert!(!out.join("sweep.png").exists(), "no plot for two varied keys");
        let timing = std::fs::read_to_string(out.join("timing.csv")).unwrap();
        assert_eq!(timing.lines().count(), 7);
        assert!(out.join("robustness.csv").is_file());

        let serial = sweep_opts("ser", &vary, 1);
        sweep_with(&serial, ok_runner).unwrap();
        let csv1 = std::fs::read_to_string(serial.out.unwrap().join("sweep.csv")).unwrap();
        assert_eq!(csv, csv1, "deterministic: 3 jobs and 1 job give the same bytes");
    }

    #[test]
    fn one_key_sweep_plots_and_failures_are_reported() {
        let opts = sweep_opts("one", &["controller.k_d=1,2,3"], 2);
        let runner = |c: &SandboxConfig, _: &RunOptions, _: Option<&AtomicBool>| {
            if c.controller.k_d == 2.0 {
                Err(RunError::Robot("stand-in failure".into()))
            } else {
                Ok(fake_summary(c))
            }
        };
        sweep_with(&opts, runner).unwrap();
        let out = opts.out.clone().unwrap();
        let png = std::fs::read(out.join("sweep.png")).unwrap();
        assert_eq!(&png[..4], b"\x89PNG");
        assert_eq!(&std::fs::read(out.join("robustness.png")).unwrap()[..4], b"\x89PNG");
        let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
        let failed: Vec<&str> = csv.lines().filter(|l| l.contains(",failed,")).collect();
        assert_eq!(failed.len(), 1, "{csv}");
        let why = RunError::Robot("stand-in failure".into()).to_string();
        assert!(failed[0].starts_with("1,1,0,2,failed,") && failed[0].ends_with(&why), "{csv}");

        let all_fail = sweep_opts("fail", &["controller.k_d=1,2"], 2);
        let e = sweep_with(&all_fail, |_: &SandboxConfig, _: &RunOptions, _: Option<&AtomicBool>| {
            Err(RunError::Robot("stand-in failure".into()))
        })
        .unwrap_err()
        .to_string();
        assert!(e.contains("all 2 runs failed"), "{e}");
    }

    #[test]
    fn output_keys_a_sweep_sets_itself_cannot_be_varied() {
        for (vary, why) in [("output.dir=\"a\",\"b\"", "its own folder"), ("output.frames=true,false", "never render")]
        {
            let opts = sweep_opts("vary_output", &[vary], 1);
            let e = sweep_with(&opts, ok_runner).unwrap_err().to_string();
            assert!(e.contains("not a key a sweep can vary") && e.contains(why), "{e}");
        }
    }

    #[test]
    fn a_bad_metric_is_refused_before_any_run_listing_only_numeric_metrics() {
        let runs = AtomicUsize::new(0);
        let count = |c: &SandboxConfig, _: &RunOptions, _: Option<&AtomicBool>| {
            runs.fetch_add(1, Ordering::Relaxed);
            Ok(fake_summary(c))
        };
        for (metric, why) in [
            ("final_com_error_xyz_mm", "a vector or a text field"),
            ("max_joint_speed_last_second_joint", "a vector or a text field"),
            ("wall_time_s", "wall-clock"),
            ("rms_hand_force_eror_n", "did you mean `rms_hand_force_error_n`"),
        ] {
            let mut opts = sweep_opts("metric", &["controller.k_d=1,2"], 1);
            opts.metric = metric.into();
            let e = sweep_with(&opts, count).unwrap_err().to_string();
            assert!(e.contains(why), "{e}");
            let list = e.split("numeric metrics: ").nth(1).unwrap();
            assert!(
                list.contains("final_com_error_mm") && !list.contains("_xyz") && !list.contains("second_joint,"),
                "{list}"
            );
        }
        assert_eq!(runs.load(Ordering::Relaxed), 0, "refused before the first run");
    }

    #[test]
    fn seeds_multiply_the_runs_and_a_rerun_leaves_nothing_of_an_old_grid() {
        let mut opts = sweep_opts("seeds", &["controller.k_d=1,2,3,4"], 2);
        sweep_with(&opts, ok_runner).unwrap();
        let out = opts.out.clone().unwrap();
        assert!(out.join("runs/variant_003").is_dir());
        std::fs::create_dir_all(out.join("sweep/variant_007")).unwrap();
        opts.vary = vec![parse_vary("controller.k_d=1,2").unwrap()];
        opts.seeds = 3;
        let seeds = Mutex::new(Vec::new());
        sweep_with(&opts, |c: &SandboxConfig, _: &RunOptions, _: Option<&AtomicBool>| {
            seeds.lock().unwrap().push(c.perturbation.seed);
            Ok(fake_summary(c))
        })
        .unwrap();
        let mut s = seeds.into_inner().unwrap();
        s.sort();
        assert_eq!(s, [0, 0, 1, 1, 2, 2], "seed k of each variant is base + k");
        assert!(!out.join("runs/variant_002").exists() && !out.join("sweep/variant_007").exists());
        assert!(out.join("runs/variant_001/seed_002/config_used.toml").is_file());
        let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
        assert_eq!(csv.lines().count(), 7);
        let rob = std::fs::read_to_string(out.join("robustness.csv")).unwrap();
        assert_eq!(rob.lines().count(), 3, "one row per variant:\n{rob}");
    }

    #[test]
    fn shards_merge_into_the_one_machine_files_and_merge_refuses_bad_sets() {
        let vary = ["controller.k_d=1,2,3", "wall.stiffness=500,1000"];
        let mut single = sweep_opts("whole", &vary, 2);
        single.seeds = 2;
        sweep_with(&single, ok_runner).unwrap();
        let whole = single.out.clone().unwrap();
        let mut sharded = sweep_opts("sharded", &vary, 1);
        sharded.seeds = 2;
        let dir = sharded.out.clone().unwrap();
        for m in [1, 3] {
            sweep_with(&SweepOptions { shard: Some(Shard { m, n: 3 }), ..sharded.clone() }, ok_runner).unwrap();
        }
        let e = merge(std::slice::from_ref(&dir), None, DEFAULT_METRIC, true).unwrap_err().to_string();
        assert!(e.contains("missing shard 2/3"), "{e}");
        sweep_with(&SweepOptions { shard: Some(Shard { m: 2, n: 3 }), ..sharded.clone() }, ok_runner).unwrap();
        merge(std::slice::from_ref(&dir), None, DEFAULT_METRIC, true).unwrap();
        for f in ["sweep.csv", "robustness.csv"] {
            assert_eq!(std::fs::read(dir.join(f)).unwrap(), std::fs::read(whole.join(f)).unwrap(), "{f}");
        }
        // Another definition in the same set of folders is refused.
        let mut other = sweep_opts("other", &["controller.k_d=1,2"], 1);
        other.shard = Some(Shard { m: 1, n: 3 });
        sweep_with(&other, ok_runner).unwrap();
        let e = merge(&[dir.clone(), other.out.clone().unwrap()], None, DEFAULT_METRIC, true).unwrap_err().to_string();
        assert!(e.contains("not of one sweep"), "{e}");
        // A shard folder of another sweep refuses to take this sweep's rows.
        let e = sweep_with(&SweepOptions { out: other.out.clone(), ..sharded.clone() }.with_shard(1, 3), ok_runner)
            .unwrap_err()
            .to_string();
        assert!(e.contains("belongs to another sweep"), "{e}");
    }

    impl SweepOptions {
        fn with_shard(mut self, m: usize, n: usize) -> Self {
            self.shard = Some(Shard { m, n });
            self
        }
    }
}
