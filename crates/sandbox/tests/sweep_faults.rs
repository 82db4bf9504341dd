//! Sweeps and runs under faults, with real processes of the `sandbox` binary (docs/sweeps.md,
//! "Faults"): a sweep killed with SIGKILL at random moments (whole and sharded) resumes into the
//! bytes of an uninterrupted one; on every kind of folder (run, sweep, shard, `--resume`, merge
//! output) exactly one of two writers proceeds; a disk that fills during a run or a sweep gives a
//! clear error, leaves nothing that looks like a result, and the sweep resumes once space is freed
//! (on a small tmpfs, where this machine lets the test mount one).

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn sandbox() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_sandbox"));
    c.args(["--config", concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/sandbox.toml")]);
    c.stdout(Stdio::piped()).stderr(Stdio::piped());
    c
}

/// A small sweep: 4 variants of 0.1 s runs, one at a time (so that there are many moments
/// between its rows).
fn sweep(out: &Path, extra: &[&str]) -> Command {
    let mut c = sandbox();
    c.args(["--set", "simulation.duration=0.1", "sweep", "--vary", "controller.k_d=4,6,8,10", "--jobs", "1", "-q"]);
    c.arg("--out").arg(out).args(extra);
    c
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stderr), String::from_utf8_lossy(&o.stdout))
}

fn ok(o: Output, what: &str) {
    assert!(o.status.success(), "{what} failed:\n{}", text(&o));
}

fn merge(dirs: &[&Path], out: Option<&Path>) -> Command {
    // No --config: merge takes none.
    let mut c = Command::new(env!("CARGO_BIN_EXE_sandbox"));
    c.args(["sweep", "merge"]).args(dirs).stdout(Stdio::piped()).stderr(Stdio::piped());
    if let Some(out) = out {
        c.arg("--out").arg(out);
    }
    c
}

fn same_results(a: &Path, b: &Path, what: &str) {
    for f in ["sweep.csv", "robustness.csv"] {
        let (x, y) = (std::fs::read(a.join(f)), std::fs::read(b.join(f)));
        assert!(
            matches!((&x, &y), (Ok(x), Ok(y)) if x == y),
            "{what}: {f} of {} differs from the uninterrupted sweep's",
            a.display()
        );
    }
}

/// A small deterministic generator (xorshift), seeded from the clock unless SANDBOX_FAULT_SEED
/// is set; the seed is printed so that a failure can be replayed.
struct Moments(u64);

impl Moments {
    fn new() -> Self {
        let seed = std::env::var("SANDBOX_FAULT_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or_else(|| {
            std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(1, |d| d.as_nanos() as u64)
        });
        eprintln!("sweep_faults: random moments from SANDBOX_FAULT_SEED={seed}");
        Moments(seed | 1)
    }

    /// Uniform in [0, 1).
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn kill_at(mut child: Child, after: Duration) {
    std::thread::sleep(after);
    let _ = child.kill(); // SIGKILL on Unix; an error when it has already exited
    let _ = child.wait();
}

/// SIGKILL at 20 random moments in all (10 of a whole sweep, 10 of a shard), each followed by
/// the documented remedy (`--resume`; the shard run again) and the merge: the result is the
/// uninterrupted sweep's, byte for byte, every time. The moments spread over the whole life of
/// the process (start-up, folder cleaning, journals, runs, results), in one reused folder.
#[test]
fn sigkill_at_random_moments_then_resume_gives_the_uninterrupted_bytes() {
    let reference = dir("faults_reference");
    let start = Instant::now();
    ok(sweep(&reference, &[]).output().unwrap(), "the reference sweep");
    let span = start.elapsed().as_secs_f64() * 1.2;
    let mut moments = Moments::new();

    let whole = dir("faults_whole");
    for trial in 0..10 {
        let at = Duration::from_secs_f64(span * moments.next());
        kill_at(sweep(&whole, &[]).spawn().unwrap(), at);
        ok(sweep(&whole, &["--resume"]).output().unwrap(), &format!("--resume after SIGKILL at {at:?}"));
        same_results(&whole, &reference, &format!("whole sweep, trial {trial}, SIGKILL at {at:?}"));
    }

    let sharded = dir("faults_sharded");
    ok(sweep(&sharded, &["--shard", "2/2"]).output().unwrap(), "shard 2/2");
    for trial in 0..10 {
        let at = Duration::from_secs_f64(span / 2.0 * moments.next());
        // Fresh or half-done: every other trial starts shard 1/2 from nothing.
        if trial % 2 == 0 {
            for f in ["shard-1-of-2.csv", "shard-1-of-2.timing.csv", "shard-1-of-2.json"] {
                let _ = std::fs::remove_file(sharded.join(f));
            }
        }
        kill_at(sweep(&sharded, &["--shard", "1/2"]).spawn().unwrap(), at);
        ok(sweep(&sharded, &["--shard", "1/2"]).output().unwrap(), &format!("shard 1/2 after SIGKILL at {at:?}"));
        ok(merge(&[&sharded], None).output().unwrap(), "merge");
        same_results(&sharded, &reference, &format!("sharded sweep, trial {trial}, SIGKILL at {at:?}"));
    }
}

/// Waits until `path` exists (the first writer is under way).
fn wait_for(path: &Path, child: &mut Child) {
    let t = Instant::now();
    while !path.exists() {
        assert!(child.try_wait().unwrap().is_none(), "the first writer ended before {} appeared", path.display());
        assert!(t.elapsed() < Duration::from_secs(60), "{} never appeared", path.display());
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// The second writer is refused at once, with a message naming the folder; the first one then
/// completes.
fn second_is_refused(mut first: Child, marker: &Path, second: &mut Command, expect: &str, what: &str) {
    wait_for(marker, &mut first);
    let o = second.output().unwrap();
    let still_running = first.try_wait().unwrap().is_none();
    let msg = text(&o);
    assert!(!o.status.success(), "{what}: the second writer proceeded:\n{msg}");
    assert!(msg.contains(expect), "{what}: expected `{expect}` in:\n{msg}");
    assert!(still_running, "{what}: the first writer ended before the second was refused (make it longer)");
    ok(first.wait_with_output().unwrap(), &format!("{what}: the first writer"));
}

#[test]
fn two_writers_on_every_kind_of_folder_exactly_one_proceeds() {
    // Longer runs so that the first writer is still writing when the second starts.
    let long = |out: &Path, extra: &[&str]| {
        let mut c = sweep(out, extra);
        c.args(["--set", "simulation.duration=1", "--seeds", "2"]);
        c
    };
    let reference = dir("writers_reference");
    ok(long(&reference, &[]).output().unwrap(), "the reference sweep");

    // A single run.
    let run = dir("writers_run");
    let mut one = sandbox();
    one.args(["--no-render", "-q", "--set", "simulation.duration=4", "--out"]).arg(&run);
    let mut two = sandbox();
    two.args(["--no-render", "-q", "--set", "simulation.duration=0.1", "--out"]).arg(&run);
    second_is_refused(
        one.spawn().unwrap(),
        &run.join("timeseries.csv"),
        &mut two,
        "in use by another sandbox run",
        "run",
    );

    // Two whole sweeps; a sweep and a --resume; two --resume.
    let whole = dir("writers_sweep");
    let first = long(&whole, &[]).spawn().unwrap();
    second_is_refused(
        first,
        &whole.join("sweep.csv"),
        &mut long(&whole, &[]),
        "in use by another sandbox run",
        "sweep",
    );
    same_results(&whole, &reference, "two sweeps");
    // The marker must be new: the first sweep's journal appears once it holds the folder.
    std::fs::remove_file(whole.join("sweep.csv")).unwrap();
    let first = long(&whole, &[]).spawn().unwrap();
    second_is_refused(
        first,
        &whole.join("sweep.csv"),
        &mut long(&whole, &["--resume"]),
        "another sandbox",
        "sweep + resume",
    );
    same_results(&whole, &reference, "a sweep and a --resume");
    let killed = dir("writers_resume");
    kill_at(long(&killed, &[]).spawn().unwrap(), Duration::from_millis(300));
    let first = long(&killed, &["--resume"]).spawn().unwrap();
    second_is_refused(
        first,
        &killed.join(".shard-1-of-1.lock"),
        &mut long(&killed, &["--resume"]),
        "the sweep in",
        "two --resume",
    );
    same_results(&killed, &reference, "two --resume");

    // Two writers of one shard; a whole sweep or a run beside a shard.
    let shards = dir("writers_shard");
    let first = long(&shards, &["--shard", "1/2"]).spawn().unwrap();
    let marker = shards.join("shard-1-of-2.csv");
    let mut first = first;
    wait_for(&marker, &mut first);
    for (cmd, expect, what) in [
        (long(&shards, &["--shard", "1/2"]), "shard 1/2 in", "one shard twice"),
        (long(&shards, &[]), "in use by a shard of a sweep", "a whole sweep beside a shard"),
        (merge(&[&shards], None), "in use by a shard of a sweep", "a merge beside a shard"),
    ] {
        let mut cmd = cmd;
        let o = cmd.output().unwrap();
        assert!(!o.status.success(), "{what}: proceeded:\n{}", text(&o));
        assert!(text(&o).contains(expect), "{what}: expected `{expect}` in:\n{}", text(&o));
    }
    ok(first.wait_with_output().unwrap(), "the shard");
    // Another shard beside it is fine: shards share their folder.
    ok(long(&shards, &["--shard", "2/2"]).output().unwrap(), "shard 2/2");

    // The merge output, two real merges into one --out. The first reads its shards from a copy
    // whose manifest `shard-1-of-2.json` is a FIFO: it blocks there, after it has locked its
    // output, until the test writes the manifest. The test's open of the FIFO for writing returns
    // only once the merge has opened it for reading, so the second merge surely meets a holder.
    let out = dir("writers_merge_out");
    let held = dir("writers_merge_fifo");
    std::fs::create_dir_all(&held).unwrap();
    for entry in std::fs::read_dir(&shards).unwrap().flatten() {
        let name = entry.file_name();
        if name.to_string_lossy().ends_with(".lock") || entry.path().is_dir() {
            continue;
        }
        std::fs::copy(entry.path(), held.join(&name)).unwrap();
    }
    let fifo = held.join("shard-1-of-2.json");
    let manifest = std::fs::read(&fifo).unwrap();
    std::fs::remove_file(&fifo).unwrap();
    let c_path = std::ffi::CString::new(fifo.as_os_str().as_encoded_bytes()).unwrap();
    // SAFETY: a valid NUL-terminated path; mkfifo only creates a file.
    assert_eq!(unsafe { libc::mkfifo(c_path.as_ptr(), 0o600) }, 0, "mkfifo {}", fifo.display());
    let mut first = merge(&[&held], Some(&out)).spawn().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    let writer_path = fifo.clone();
    std::thread::spawn(move || {
        let _ = tx.send(std::fs::OpenOptions::new().write(true).open(writer_path));
    });
    let deadline = Instant::now() + Duration::from_secs(60);
    let mut writer = loop {
        match rx.recv_timeout(Duration::from_millis(50)) {
            Ok(w) => break w.unwrap(),
            Err(_) if Instant::now() > deadline => panic!("the first merge never read its shards"),
            Err(_) => {
                if let Some(status) = first.try_wait().unwrap() {
                    panic!(
                        "the first merge exited ({status}) before reading its shards: {}",
                        text(&first.wait_with_output().unwrap())
                    );
                }
            }
        }
    };
    let o = merge(&[&shards], Some(&out)).output().unwrap();
    assert!(!o.status.success(), "a second merge into a held --out proceeded:\n{}", text(&o));
    assert!(text(&o).contains("in use by another sandbox run"), "{}", text(&o));
    std::io::Write::write_all(&mut writer, &manifest).unwrap();
    drop(writer);
    ok(first.wait_with_output().unwrap(), "the first merge");
    same_results(&out, &reference, "merged shards");
    // Then a merge into it proceeds.
    ok(merge(&[&shards], Some(&out)).output().unwrap(), "merge");
    same_results(&out, &reference, "merged shards, again");
}

/// Mounts a tmpfs of `kib` KiB at `at`, or says why not (not root, no mount(8), a container
/// without the capability).
fn mount_tmpfs(at: &Path, kib: usize) -> Result<(), String> {
    std::fs::create_dir_all(at).unwrap();
    let o = Command::new("mount")
        .args(["-t", "tmpfs", "-o", &format!("size={kib}k"), "tmpfs"])
        .arg(at)
        .output()
        .map_err(|e| format!("cannot run mount: {e}"))?;
    if o.status.success() {
        Ok(())
    } else {
        Err(format!("mount -t tmpfs failed: {}", String::from_utf8_lossy(&o.stderr).trim()))
    }
}

struct Unmount(PathBuf);

impl Drop for Unmount {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// Fills the file system of `dir` to the last byte with `dir/filler`.
fn fill(dir: &Path) -> PathBuf {
    use std::io::Write;
    let path = dir.join("filler");
    let mut f = std::fs::File::create(&path).unwrap();
    let block = vec![0u8; 4096];
    while f.write_all(&block).is_ok() {}
    while f.write_all(&block[..1]).is_ok() {}
    path
}

#[test]
fn a_full_disk_during_a_run_and_a_sweep_is_reported_and_the_sweep_resumes() {
    let mnt = dir("faults_tmpfs");
    if let Err(why) = mount_tmpfs(&mnt, 4096) {
        eprintln!("SKIPPED a_full_disk_during_a_run_and_a_sweep_is_reported_and_the_sweep_resumes: {why}");
        return;
    }
    let _unmount = Unmount(mnt.clone());

    // A run whose disk fills while it writes its CSV.
    let run = mnt.join("run");
    let mut child = {
        let mut c = sandbox();
        c.args(["--no-render", "-q", "--set", "simulation.duration=3", "--out"]).arg(&run);
        c.spawn().unwrap()
    };
    wait_for(&run.join("timeseries.csv"), &mut child);
    let filler = fill(&mnt);
    let o = child.wait_with_output().unwrap();
    let msg = text(&o);
    assert!(!o.status.success(), "a run on a full disk exited 0:\n{msg}");
    assert!(msg.contains("No space left on device") || msg.contains("free"), "{msg}");
    if let Ok(meta) = std::fs::metadata(run.join("summary.json")) {
        assert!(meta.len() > 0, "a 0-byte summary.json was left:\n{msg}");
    }
    // A plot on the full disk: the file system's words, no Debug text, no 0-byte PNG left.
    let png = mnt.join("plot.png");
    let src = dir("faults_plot_csv");
    std::fs::create_dir_all(&src).unwrap();
    let csv = src.join("timeseries.csv");
    std::fs::write(&csv, "t_s,hand_err_z_mm\n0,0.5\n0.01,0.25\n").unwrap();
    let mut plot = Command::new(env!("CARGO_BIN_EXE_sandbox"));
    plot.arg("plot").arg(&csv).args(["hand_err_z_mm", "--out"]).arg(&png);
    let o = plot.output().unwrap();
    let msg = text(&o);
    assert_eq!(o.status.code(), Some(1), "{msg}");
    assert!(msg.contains("No space left on device") && !msg.contains("Error(") && !msg.contains('{'), "{msg}");
    assert!(!png.exists(), "a partial plot.png was left:\n{msg}");
    std::fs::remove_file(&filler).unwrap();
    let mut again = sandbox();
    again.args(["--no-render", "-q", "--set", "simulation.duration=0.2", "--out"]).arg(&run);
    ok(again.output().unwrap(), "the run once space is freed");

    // A sweep whose disk fills after its first row.
    let reference = dir("faults_disk_reference");
    let long = |out: &Path, extra: &[&str]| {
        let mut c = sweep(out, extra);
        c.args(["--set", "simulation.duration=0.3"]);
        c
    };
    ok(long(&reference, &[]).output().unwrap(), "the reference sweep");
    let swept = mnt.join("sweep");
    let mut child = long(&swept, &[]).spawn().unwrap();
    let t = Instant::now();
    while std::fs::read_to_string(swept.join("sweep.csv")).map_or(0, |s| s.lines().count()) < 2 {
        assert!(child.try_wait().unwrap().is_none() && t.elapsed() < Duration::from_secs(60), "no first row");
        std::thread::sleep(Duration::from_millis(5));
    }
    let filler = fill(&mnt);
    let o = child.wait_with_output().unwrap();
    let msg = text(&o);
    assert!(!o.status.success(), "a sweep on a full disk exited 0:\n{msg}");
    assert!(msg.contains("--resume"), "the message says what to do:\n{msg}");
    let journal = std::fs::read_to_string(swept.join("sweep.csv")).unwrap_or_default();
    assert!(!journal.contains(",failed,"), "a machine failure was written as a result:\n{journal}");
    assert!(!swept.join("robustness.csv").exists(), "robustness.csv of an incomplete sweep");
    std::fs::remove_file(&filler).unwrap();
    ok(long(&swept, &["--resume"]).output().unwrap(), "--resume once space is freed");
    same_results(&swept, &reference, "sweep resumed after a full disk");

    // Read-only: said so, not "only 0 B is free".
    let ro = Command::new("mount").args(["-o", "remount,ro"]).arg(&mnt).status().unwrap();
    assert!(ro.success(), "remount read-only");
    let mut c = sandbox();
    c.args(["--no-render", "-q", "--set", "simulation.duration=0.2", "--out"]).arg(mnt.join("ro_run"));
    let o = c.output().unwrap();
    assert!(!o.status.success() && text(&o).to_lowercase().contains("read-only file system"), "{}", text(&o));
}

/// A damaged shard row (cut short, a word where a number belongs) is refused by the merge before
/// anything is written; a merge into a reused --out leaves no plot of the previous merge.
#[test]
fn merge_checks_every_row_and_leaves_no_stale_plots() {
    let shards = dir("merge_rows");
    for m in ["1/2", "2/2"] {
        ok(sweep(&shards, &["--shard", m]).output().unwrap(), m);
    }
    let out = dir("merge_rows_out");
    ok(merge(&[&shards], Some(&out)).output().unwrap(), "merge");
    assert!(out.join("sweep.png").is_file() && out.join("robustness.png").is_file());
    let journal = shards.join("shard-1-of-2.csv");
    let good = std::fs::read_to_string(&journal).unwrap();
    let rows: Vec<&str> = good.lines().collect();
    let fields: Vec<&str> = rows[1].split(',').collect();
    let cut = format!("{}\n{}\n{}\n", rows[0], fields[..28].join(","), rows[2..].join("\n"));
    let col = rows[0].split(',').position(|h| h == "rms_hand_force_error_n").unwrap();
    let mut worded = fields.clone();
    worded[col] = "oops";
    let worded = format!("{}\n{}\n{}\n", rows[0], worded.join(","), rows[2..].join("\n"));
    let before = std::fs::read(out.join("robustness.csv")).unwrap();
    for (bad, expect) in [(cut, "28 fields"), (worded, "`oops` where a number belongs")] {
        std::fs::write(&journal, bad).unwrap();
        let o = merge(&[&shards], Some(&out)).output().unwrap();
        assert_eq!(o.status.code(), Some(1), "{}", text(&o));
        assert!(text(&o).contains(expect) && text(&o).contains("shard-1-of-2.csv"), "{}", text(&o));
        assert_eq!(std::fs::read(out.join("robustness.csv")).unwrap(), before, "nothing written");
    }
    std::fs::write(&journal, good).unwrap();
    // Another sweep of two non-numeric values merged into the same --out: no plot is drawn for
    // it, and the old ones are gone.
    let words = dir("merge_rows_words");
    for m in ["1/2", "2/2"] {
        let mut c = sandbox();
        c.args(["--set", "simulation.duration=0.1", "sweep", "--vary", "wall.model=rapier-contact,spring", "-q"]);
        c.args(["--shard", m, "--out"]).arg(&words);
        ok(c.output().unwrap(), m);
    }
    ok(merge(&[&words], Some(&out)).output().unwrap(), "merge of the other sweep");
    assert!(!out.join("sweep.png").exists() && !out.join("robustness.png").exists(), "stale plots left");
}

/// Flags and values that used to be dropped or misread are applied or refused with a message
/// naming them.
#[test]
fn every_flag_is_applied_or_refused() {
    // --set before and after `sweep`: both apply, in order.
    let out = dir("flags_sets");
    let mut c = sandbox();
    c.args(["--set", "simulation.duration=0.2", "--set", "controller.k_d=7", "sweep", "--vary", "wall.stiffness=900"]);
    c.args(["--set", "controller.k_d=9", "-q", "--out"]).arg(&out);
    ok(c.output().unwrap(), "sweep");
    let used = std::fs::read_to_string(out.join("runs/variant_000/seed_000/config_used.toml")).unwrap();
    assert!(used.contains("duration = 0.2\n"), "the --set before `sweep` was dropped:\n{used}");
    assert!(used.contains("k_d = 9.0\n"), "the later --set wins:\n{used}");
    for (args, expect) in [
        (vec!["--set", "controller.k_d=1", "sweep", "merge", "x"], "takes no --set"),
        (vec!["--strict", "sweep", "merge", "x"], "takes no --set, --strict"),
        (vec!["sweep", "--vary", "output.dir=a,b"], "not a key a sweep can vary"),
        (vec!["--no-render", "--set", "perturbation.seed=9223372036854775808"], "perturbation.seed"),
        (vec!["--no-render", "--set", "perturbation.sensing.encoder_counts=1"], "too coarse"),
        (
            vec!["--no-render", "--set", "controller.distribution=qp", "--set", "controller.qp.min_normal_force=200"],
            "more than half the robot's weight",
        ),
    ] {
        let mut c = Command::new(env!("CARGO_BIN_EXE_sandbox"));
        c.args(&args).stdout(Stdio::piped()).stderr(Stdio::piped());
        let o = c.output().unwrap();
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", text(&o));
        assert!(text(&o).contains(expect) && !text(&o).contains("serialise"), "{args:?}: {}", text(&o));
    }
    // A global flag given before and after the subcommand: refused, not the first one dropped.
    let o = sandbox().args(["--out", "a", "sweep", "--vary", "controller.k_d=5", "--out", "b"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("--out is given 2 times"), "{}", text(&o));
    // --watch with a missing config file or a bad --set: an error at once, not a wait for ever.
    for args in
        [vec!["--watch", "--config", "/nonexistent/sandbox.toml"], vec!["--watch", "--set", "controller.k_d=-1"]]
    {
        let mut c = if args.contains(&"--config") { Command::new(env!("CARGO_BIN_EXE_sandbox")) } else { sandbox() };
        let mut child = c.args(&args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
        let t = Instant::now();
        while child.try_wait().unwrap().is_none() {
            if t.elapsed() > Duration::from_secs(60) {
                let _ = child.kill();
                panic!("{args:?}: still waiting after 60 s");
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", text(&o));
        assert!(String::from_utf8_lossy(&o.stderr).contains("error: "), "{args:?}: the error on stderr: {}", text(&o));
    }
    #[cfg(unix)]
    {
        let link = dir("flags_dangling");
        std::os::unix::fs::symlink(link.with_file_name("flags_nowhere"), &link).unwrap();
        let o = sandbox().args(["--no-render", "--out"]).arg(&link).output().unwrap();
        assert!(text(&o).contains("is a symbolic link to") && text(&o).contains("does not exist"), "{}", text(&o));
        let _ = std::fs::remove_file(&link);
    }
}

/// A run into `--out .` killed with SIGKILL, then the next run into the same folder: what the
/// killed run wrote goes, the user's own files stay (one from before, a folder of theirs, one
/// saved into the folder while the run was going).
#[test]
fn a_run_after_a_kill_removes_only_what_the_killed_run_wrote() {
    let out = dir("faults_user_files");
    std::fs::create_dir_all(out.join("results")).unwrap();
    std::fs::write(out.join("analysis.txt"), "mine").unwrap();
    std::fs::write(out.join("results/table.csv"), "a,b\n").unwrap();
    let run_here = |duration: &str| {
        let mut c = sandbox();
        c.current_dir(&out).args(["--no-render", "-q", "--set", duration, "--out", "."]);
        c
    };
    let mut child = run_here("simulation.duration=5").spawn().unwrap();
    wait_for(&out.join("timeseries.csv"), &mut child);
    std::fs::write(out.join("notes.md"), "saved during the run").unwrap();
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    assert!(!out.join("summary.json").exists(), "the run was killed before it ended");
    ok(run_here("simulation.duration=0.1").output().unwrap(), "the run after the kill");
    for mine in ["analysis.txt", "results/table.csv", "notes.md"] {
        assert!(out.join(mine).is_file(), "{mine} was removed by the next run");
    }
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"status\": \"ok\""), "{summary}");
}
