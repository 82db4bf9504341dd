//! `sandbox --watch`: run, then re-run whenever the config file is saved.
//!
//! The file is polled (modification time and size every `poll`, the content hash when they
//! change), which works the same on every platform and with editors that save by renaming. A
//! run still going when the file changes is cancelled through its `AtomicBool` and restarted
//! with the new content; a bad edit prints the error (with line and column) and the loop waits
//! for the next save. Everything goes to the given writer (stdout in the binary), so a terminal
//! shows one stream.

use std::hash::{Hash, Hasher};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, SystemTime};

use crate::config::{SandboxConfig, SetArg};
use crate::output::RunSummary;
use crate::scenario::{RunError, RunOptions};
use crate::session::{begin_run, load_checked, Overrides, SessionError};

/// What `--watch` watches and how it runs.
#[derive(Clone, Debug)]
pub struct WatchOptions {
    /// The config file.
    pub config_path: PathBuf,
    /// `--set` overrides, applied to every reload.
    pub sets: Vec<SetArg>,
    /// `--out`, `--no-render`.
    pub overrides: Overrides,
    /// `--frames`: render frames too (off by default to keep the loop fast).
    pub frames: bool,
    /// Stop after this many config loads (good or bad); `None` watches forever.
    pub max_runs: Option<usize>,
    /// Polling period.
    pub poll: Duration,
    /// No progress bar.
    pub quiet: bool,
}

/// What identifies one saved version of the file: a cheap stamp and the content hash.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Fingerprint {
    stamp: Option<(SystemTime, u64)>,
    hash: Option<u64>,
}

impl Fingerprint {
    fn read(path: &Path) -> Self {
        let stamp = std::fs::metadata(path).ok().and_then(|m| Some((m.modified().ok()?, m.len())));
        let hash = std::fs::read(path).ok().map(|bytes| {
            let mut h = std::collections::hash_map::DefaultHasher::new();
            bytes.hash(&mut h);
            h.finish()
        });
        Self { stamp, hash }
    }

    /// Re-read only when the stamp moved; report whether the content changed.
    fn refresh(&mut self, path: &Path) -> bool {
        let stamp = std::fs::metadata(path).ok().and_then(|m| Some((m.modified().ok()?, m.len())));
        if stamp == self.stamp && stamp.is_some() {
            return false;
        }
        let new = Self::read(path);
        let changed = new.hash != self.hash;
        *self = new;
        changed
    }
}

/// Editors save in several writes; wait until two polls agree before reloading.
fn settle(path: &Path, fp: &mut Fingerprint, poll: Duration) {
    loop {
        std::thread::sleep(poll / 2);
        if !fp.refresh(path) {
            return;
        }
    }
}

/// The watch loop: its progress into `out` (stdout in the binary), the errors of a load or a run
/// into `err` (stderr). `runner` is [`crate::scenario::run`] in the binary; tests pass their own.
pub fn watch<W, E, F>(opts: &WatchOptions, out: &mut W, err: &mut E, runner: F) -> Result<(), SessionError>
where
    W: Write,
    E: Write,
    F: Fn(&SandboxConfig, &RunOptions, Option<&AtomicBool>) -> Result<RunSummary, RunError> + Sync,
{
    let path = &opts.config_path;
    // Without --frames nothing is rendered, so the config is checked as with --no-render.
    let overrides = Overrides { no_render: opts.overrides.no_render || !opts.frames, ..opts.overrides.clone() };
    let mut fp = Fingerprint::read(path);
    let mut previous: Option<RunSummary> = None;
    let mut loads = 0usize;
    fn say(to: &mut impl Write, text: &str) {
        let _ = writeln!(to, "{text}");
        let _ = to.flush();
    }
    say(out, &format!("[watch] watching {} (Ctrl-C to stop)", path.display()));
    loop {
        loads += 1;
        let outcome = match load_checked(path, &opts.sets, &overrides) {
            // Nothing a save of the file can fix (the file is not there, or a --set is bad: the
            // file alone loads): an error at once, not a wait for ever.
            Err(e) if loads == 1 && (!path.is_file() || load_checked(path, &[], &overrides).is_ok()) => {
                return Err(e.into());
            }
            Err(e) => {
                say(err, &format!("[watch] load {loads}: error: {}", crate::console::error_text(&e.to_string())));
                None
            }
            Ok(config) => Some(run_one(opts, &config, loads, out, &mut fp, &runner)?),
        };
        let restart = match outcome {
            Some(Outcome::Cancelled) => true,
            Some(Outcome::Done(summary)) => {
                say(out, &summary.print_table(previous.as_ref()));
                previous = Some(*summary);
                false
            }
            Some(Outcome::Failed(e)) => {
                say(err, &format!("[watch] run {loads} failed: {}", crate::console::error_text(&e.to_string())));
                false
            }
            None => false,
        };
        if opts.max_runs.is_some_and(|m| loads >= m) {
            say(out, &format!("[watch] stopping after {loads} loads (--watch-max-runs)"));
            return Ok(());
        }
        if !restart {
            say(out, &format!("[watch] waiting for the next save of {}", path.display()));
            while !fp.refresh(path) {
                std::thread::sleep(opts.poll);
            }
        }
        settle(path, &mut fp, opts.poll);
        say(out, &format!("[watch] {} changed; reloading", path.display()));
    }
}

enum Outcome {
    Done(Box<RunSummary>),
    Failed(RunError),
    Cancelled,
}

fn run_one<W, F>(
    opts: &WatchOptions,
    config: &SandboxConfig,
    n: usize,
    out: &mut W,
    fp: &mut Fingerprint,
    runner: &F,
) -> Result<Outcome, SessionError>
where
    W: Write,
    F: Fn(&SandboxConfig, &RunOptions, Option<&AtomicBool>) -> Result<RunSummary, RunError> + Sync,
{
    // Every run of the loop is a run of the folder: the previous run's files go, the lock is held.
    let _folder = match begin_run(config) {
        Ok((folder, _)) => folder,
        Err(SessionError::Folder(e)) => return Ok(Outcome::Failed(RunError::Folder(e))),
        Err(e) => return Err(e),
    };
    let run_opts = RunOptions {
        out_dir: config.output.dir.clone(),
        render_frames: config.output.frames,
        progress: !opts.quiet,
        write_csv: false,
        write_plot: config.output.plot,
    };
    let _ = writeln!(out, "[watch] run {n}: started ({})", run_opts.out_dir.display());
    let _ = out.flush();
    let cancel = AtomicBool::new(false);
    let result = std::thread::scope(|s| {
        let handle = s.spawn(|| runner(config, &run_opts, Some(&cancel)));
        while !handle.is_finished() {
            std::thread::sleep(opts.poll);
            if !cancel.load(Ordering::Relaxed) && fp.refresh(&opts.config_path) {
                cancel.store(true, Ordering::Relaxed);
            }
        }
        handle.join()
    });
    // The runner may notice the flag or finish first; either way the edit wins.
    if cancel.load(Ordering::Relaxed) {
        let _ = writeln!(out, "[watch] run {n}: cancelled (the config changed); restarting");
        return Ok(Outcome::Cancelled);
    }
    match result {
        Ok(Ok(summary)) => {
            let _ = writeln!(out, "[watch] run {n}: done");
            Ok(Outcome::Done(Box::new(summary)))
        }
        Ok(Err(e)) => Ok(Outcome::Failed(e)),
        Err(payload) => std::panic::resume_unwind(payload),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicUsize;
    use std::sync::Mutex;

    fn config_text(k_d: f64) -> String {
        let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/hoap2.urdf");
        format!("[robot]\nurdf = {:?}\n\n[controller]\nk_d = {k_d:?}\n", urdf.display().to_string())
    }

    /// A run in progress is cancelled by a save and restarted with the new content; the
    /// restart is not queued behind the old run.
    #[test]
    fn a_save_cancels_and_restarts_the_running_run() {
        let dir = std::env::temp_dir().join(format!("sandbox_watch_unit_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let cfg = dir.join("w.toml");
        std::fs::write(&cfg, config_text(1.0)).unwrap();
        let opts = WatchOptions {
            config_path: cfg.clone(),
            sets: Vec::new(),
            overrides: Overrides { out: Some(dir.join("out")), no_render: true },
            frames: false,
            max_runs: Some(2),
            poll: Duration::from_millis(20),
            quiet: true,
        };
        let calls = AtomicUsize::new(0);
        let seen = Mutex::new(Vec::new());
        let runner = |c: &SandboxConfig, o: &RunOptions, cancel: Option<&AtomicBool>| {
            seen.lock().unwrap().push(c.controller.k_d);
            assert!(!o.write_csv && !o.render_frames, "watch runs are fast by default");
            if calls.fetch_add(1, Ordering::SeqCst) == 0 {
                // The first run only ends when cancelled (10 s is far beyond the test's edit).
                let cancel = cancel.expect("watch passes a cancel flag");
                for _ in 0..10_000 {
                    if cancel.load(Ordering::Relaxed) {
                        return Err(RunError::Cancelled);
                    }
                    std::thread::sleep(Duration::from_millis(1));
                }
            }
            Err(RunError::Robot("stand-in failure".into()))
        };
        let editor = std::thread::spawn({
            let cfg = cfg.clone();
            move || {
                std::thread::sleep(Duration::from_millis(300));
                std::fs::write(&cfg, config_text(7.0)).unwrap();
            }
        });
        let (mut out, mut err) = (Vec::new(), Vec::new());
        let started = std::time::Instant::now();
        watch(&opts, &mut out, &mut err, runner).unwrap();
        editor.join().unwrap();
        let text = String::from_utf8(out).unwrap();
        let errors = String::from_utf8(err).unwrap();
        assert!(started.elapsed() < Duration::from_secs(5), "the first run was cancelled, not waited for");
        assert!(text.contains("[watch] run 1: cancelled (the config changed); restarting"), "{text}");
        let failed = format!("[watch] run 2 failed: {}", RunError::Robot("stand-in failure".into()));
        assert!(errors.contains(&failed) && !text.contains(&failed), "the failure goes to err:\n{errors}\n--\n{text}");
        assert!(text.contains("stopping after 2 loads"), "{text}");
        assert_eq!(*seen.lock().unwrap(), [1.0, 7.0], "the restart ran the new content");
        let used = std::fs::read_to_string(dir.join("out/config_used.toml")).unwrap();
        assert!(used.contains("k_d = 7.0"), "{used}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
