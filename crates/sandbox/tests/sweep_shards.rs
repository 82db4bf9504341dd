//! Sharded sweeps with real processes of the `sandbox` binary (docs/sweeps.md, "Sharding"): four shards in
//! parallel and a merge give the bytes of the one-machine sweep; a shard killed mid-run resumes
//! without redoing its finished runs, and the merge refuses until it is complete; a killed whole
//! sweep keeps its finished rows in sweep.csv and `--resume` completes it.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// A short Monte Carlo: 2 variants × 4 seeds of 0.3 s with joint-angle noise.
fn sweep(out: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_sandbox"));
    c.args(["--config", concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/sandbox.toml")]);
    c.args(["--set", "simulation.duration=0.3", "--set", "perturbation.sensing.joint_angle_noise=1e-4"]);
    c.args(["sweep", "--vary", "controller.k_d=5,10", "--seeds", "4", "--jobs", "1", "--out"]);
    c.arg(out);
    c.args(extra);
    c.stdout(Stdio::piped()).stderr(Stdio::piped());
    c
}

fn ok(out: Output, what: &str) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{what} failed:\n{err}\n{}", String::from_utf8_lossy(&out.stdout));
    err
}

fn merge(dirs: &[&Path]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_sandbox"));
    c.args(["sweep", "merge"]).args(dirs);
    c.output().unwrap()
}

fn same_files(a: &Path, b: &Path) {
    for f in ["sweep.csv", "robustness.csv"] {
        let (x, y) = (std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap());
        assert!(x == y, "{f} differs between {} and {}", a.display(), b.display());
    }
}

#[test]
fn four_parallel_shards_merge_into_the_single_run_and_a_killed_shard_resumes() {
    let single = dir("shards_single");
    ok(sweep(&single, &[]).output().unwrap(), "the one-machine sweep");
    let csv = std::fs::read_to_string(single.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 9, "one row per run:\n{csv}");
    assert!(single.join("timing.csv").is_file() && !csv.contains("wall_time_s"));

    // Four shards at once into one folder, then the merge.
    let four = dir("shards_four");
    let children: Vec<_> = (1..=4).map(|m| sweep(&four, &["--shard", &format!("{m}/4")]).spawn().unwrap()).collect();
    for (m, c) in children.into_iter().enumerate() {
        ok(c.wait_with_output().unwrap(), &format!("shard {}/4", m + 1));
    }
    assert!(!four.join("sweep.csv").exists(), "shards write only their own journals");
    ok(merge(&[&four]), "merge");
    same_files(&single, &four);

    // Two shards in two folders (two machines); shard 1 is killed after its first row.
    let (a, b) = (dir("shards_kill_a"), dir("shards_kill_b"));
    ok(sweep(&b, &["--shard", "2/2"]).output().unwrap(), "shard 2/2");
    let mut child = sweep(&a, &["--shard", "1/2"]).spawn().unwrap();
    let journal = a.join("shard-1-of-2.csv");
    let start = Instant::now();
    while std::fs::read_to_string(&journal).map_or(0, |t| t.lines().count()) < 2 {
        assert!(start.elapsed() < Duration::from_secs(120), "no row appeared");
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(child.try_wait().unwrap().is_none(), "the shard must still be running when killed");
    child.kill().unwrap();
    child.wait().unwrap();
    // Complete rows only (a kill inside a write would leave a torn line, dropped on resume).
    let rows_before = std::fs::read_to_string(&journal).unwrap().matches('\n').count() - 1;
    assert!((1..4).contains(&rows_before), "{rows_before} rows when killed");
    let refused = merge(&[&a, &b]);
    assert!(!refused.status.success());
    let why = String::from_utf8_lossy(&refused.stderr);
    assert!(why.contains("shard 1/2") && why.contains("incomplete"), "{why}");
    // Resumed: only the missing runs are done.
    let log = ok(sweep(&a, &["--shard", "1/2"]).output().unwrap(), "resumed shard 1/2");
    assert!(log.contains(&format!("{} runs ({rows_before} already done)", 4 - rows_before)), "{log}");
    ok(merge(&[&a, &b]), "merge after the resume");
    same_files(&single, &a);

    // A whole sweep killed after its first row keeps that row in sweep.csv; --resume runs only
    // the missing runs and ends with the one-machine bytes.
    let killed = dir("shards_killed_whole");
    let mut child = sweep(&killed, &[]).spawn().unwrap();
    let whole_csv = killed.join("sweep.csv");
    let start = Instant::now();
    while std::fs::read_to_string(&whole_csv).map_or(0, |t| t.matches('\n').count()) < 2 {
        assert!(start.elapsed() < Duration::from_secs(120), "no row appeared");
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let kept = std::fs::read_to_string(&whole_csv).unwrap();
    assert!(kept.starts_with("run,variant,seed,controller.k_d,status,") && kept.matches('\n').count() >= 2, "{kept}");
    ok(sweep(&killed, &["--resume"]).output().unwrap(), "resumed sweep");
    same_files(&single, &killed);

    // A shard of another sweep definition is refused by the merge.
    let other = dir("shards_other");
    let mut c = sweep(&other, &["--shard", "2/2"]);
    c.args(["--set", "wall.damping=6"]);
    ok(c.output().unwrap(), "another sweep's shard");
    let refused = merge(&[&a, &other]);
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("not of one sweep"));
}
