//! Output integrity through the real `sandbox` binary: closed streams do not stop a run, one
//! output folder holds one run (stale files removed, a failed run's summary, a lock against a
//! second run, a config reproduced beside its folder), impossible tasks and huge jobs are
//! refused before anything runs, and messages stay short and plain.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_sandbox");

fn scratch(name: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!(
        "integrity_{name}_{}_{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn shipped_urdf() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/hoap2.urdf")
}

fn sandbox(dir: &Path, args: &[&str]) -> Command {
    let mut c = Command::new(BIN);
    c.args(args).current_dir(dir);
    c
}

fn run(dir: &Path, args: &[&str]) -> Output {
    sandbox(dir, args).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn summary(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    v.sort();
    v
}

/// A writer whose reader is already gone: every write fails with a broken pipe.
fn closed_pipe() -> Stdio {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    Stdio::from(writer)
}

/// Waits for `child` at most `limit`; kills it and fails when it is still running.
fn wait_at_most(child: &mut Child, limit: Duration, what: &str) -> std::process::ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what} still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// A child process killed when the test ends, however it ends.
struct KillOnDrop(Child);

impl Drop for KillOnDrop {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Waits until `dir/.sandbox.lock` holds `pid`: that process has begun its run.
fn wait_for_lock(dir: &Path, child: &mut Child) {
    let start = Instant::now();
    let pid = child.id().to_string();
    loop {
        if std::fs::read_to_string(dir.join(".sandbox.lock")).is_ok_and(|t| t.trim() == pid) {
            return;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the first run ended ({status}) before it was seen holding its folder");
        }
        assert!(start.elapsed() < Duration::from_secs(120), "no lock with pid {pid} in {}", dir.display());
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn closed_stdout_and_stderr_do_not_stop_the_run() {
    let dir = scratch("pipe");
    // Without --quiet the run prints before and after simulating.
    let status = sandbox(&dir, &["--no-render", "--set", "simulation.duration=0.3", "--out", "out"])
        .stdout(closed_pipe())
        .stderr(closed_pipe())
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(0), "a closed stdout must not panic (status 101)");
    assert_eq!(summary(&dir.join("out"))["status"], "ok");
    let csv = std::fs::read_to_string(dir.join("out/timeseries.csv")).unwrap();
    assert!(csv.lines().last().unwrap().starts_with("0.3"), "the whole run was logged");

    // A failing run still says so through its exit status.
    let status = sandbox(&dir, &["--no-render", "--set", "controller.k_pv=[1e300,1e300,1e300]", "--out", "bad"])
        .stdout(closed_pipe())
        .stderr(closed_pipe())
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(1));
    assert_eq!(summary(&dir.join("bad"))["status"], "failed");

    // Watch mode and sweeps print too.
    let status =
        sandbox(&dir, &["--watch", "--watch-max-runs", "1", "--set", "simulation.duration=0.1", "--out", "watch"])
            .stdout(closed_pipe())
            .stderr(closed_pipe())
            .status()
            .unwrap();
    assert_eq!(status.code(), Some(0));
    assert_eq!(summary(&dir.join("watch"))["status"], "ok");
    let status = sandbox(
        &dir,
        &["sweep", "--vary", "controller.k_d=5,10", "--set", "simulation.duration=0.1", "--out", "sweep", "-j", "2"],
    )
    .stdout(closed_pipe())
    .stderr(closed_pipe())
    .status()
    .unwrap();
    assert_eq!(status.code(), Some(0));
    assert!(dir.join("sweep/sweep.csv").is_file());
}

#[test]
fn a_folder_holds_only_its_last_run() {
    let dir = scratch("stale");
    let render = [
        "--set",
        "simulation.duration=0.1",
        "--set",
        "render.width=64",
        "--set",
        "render.height=48",
        "--set",
        "render.contact_sheet_times=[0.0]",
        "--quiet",
        "--out",
        "out",
    ];
    let o = run(&dir, &render);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = dir.join("out");
    assert!(out.join("frames/frame_00003.png").is_file() && out.join("contact_sheet.png").is_file());
    std::fs::write(out.join("notes.txt"), "the user's own file").unwrap();

    // --no-render: the previous run's frames and contact sheet go.
    let o = run(&dir, &["--no-render", "--quiet", "--set", "simulation.duration=0.2", "--out", "out"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        names(&out),
        [
            ".sandbox-run.toml",
            ".sandbox.lock",
            "config_used.toml",
            "feasibility.png",
            "fig2.png",
            "notes.txt",
            "summary.json",
            "timeseries.csv"
        ]
    );
    assert_eq!(summary(&out)["status"], "ok");

    // A failed run: no plot of the previous run beside its partial CSV (the plots there are this
    // run's, up to its stop); its summary says why, when, and what the metrics were up to then.
    let before = std::fs::metadata(out.join("fig2.png")).unwrap().modified().unwrap();
    let o = run(&dir, &["--no-render", "--quiet", "--set", "controller.k_pv=[1e300,1e300,1e300]", "--out", "out"]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        names(&out),
        [
            ".sandbox-run.toml",
            ".sandbox.lock",
            "config_used.toml",
            "feasibility.png",
            "fig2.png",
            "notes.txt",
            "summary.json",
            "timeseries.csv"
        ]
    );
    assert!(std::fs::metadata(out.join("fig2.png")).unwrap().modified().unwrap() > before, "fig2.png is the old run's");
    assert!(stderr(&o).contains("out/fig2.png"), "{}", stderr(&o));
    let s = summary(&out);
    assert_eq!(s["status"], "failed");
    let error = s["error"].as_str().unwrap();
    assert!(error.contains("simulation stopped at t = ") && error.contains("finite"), "{error}");
    let t = s["stopped_at_t_s"].as_f64().unwrap();
    assert!(t > 0.0 && t < 0.01, "{t}");
    assert!(s["steps"].as_u64().unwrap() >= 1 && s["sim_time_s"].as_f64().unwrap() <= t, "{s}");
    assert!(s["non_finite_steps"].as_u64().is_some(), "metrics up to the failure: {s}");
    assert!(stderr(&o).contains(error), "summary.json gives the reason printed");
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    assert!(csv.lines().count() < 5, "the CSV is the failed run's, not the previous one's");
    assert_eq!(std::fs::read_to_string(out.join("notes.txt")).unwrap(), "the user's own file");

    // A run into a folder nested in a run folder is its own run: the outer run keeps it.
    let o = run(&dir, &["--no-render", "--quiet", "--set", "simulation.duration=0.1", "--out", "out/inner"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = run(&dir, &["--no-render", "--quiet", "--set", "simulation.duration=0.1", "--out", "out"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(summary(&out.join("inner"))["status"], "ok", "a nested run folder is never cleaned");
}

#[test]
fn a_second_run_into_a_busy_folder_refuses_at_once_and_a_killed_run_leaves_no_lock() {
    let dir = scratch("lock");
    let out = dir.join("out");
    let mut guard = KillOnDrop(
        sandbox(&dir, &["--no-render", "--quiet", "--set", "simulation.duration=300", "--out", "out"])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap(),
    );
    let first = &mut guard.0;
    wait_for_lock(&out, first);
    let started = Instant::now();
    let o = run(&dir, &["--no-render", "--quiet", "--set", "simulation.duration=0.1", "--out", "out"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("output folder out is in use by another sandbox run"), "{e}");
    assert!(e.contains(&format!("(process {})", first.id())), "names the other run's pid: {e}");
    assert!(started.elapsed() < Duration::from_secs(30), "refused at once, not after a run");
    assert!(first.try_wait().unwrap().is_none(), "the first run goes on");

    // Killed (no chance to clean up): the OS drops the lock, the next run takes the folder.
    first.kill().unwrap();
    first.wait().unwrap();
    let o = run(&dir, &["--no-render", "--quiet", "--set", "simulation.duration=0.2", "--out", "out"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let width = csv.lines().next().unwrap().split(',').count();
    assert!(csv.lines().all(|l| l.split(',').count() == width), "no fused rows");
    assert_eq!(csv.lines().count(), 22, "the header and the new run's 21 rows only");
    assert_eq!(summary(&out)["status"], "ok");
}

/// Ctrl-C (SIGINT) or SIGTERM stops a run at the next control step: exit status 130 at once,
/// the CSV flushed up to that instant, a `summary.json` that says failed and when, the lock gone.
#[cfg(unix)]
#[test]
fn ctrl_c_stops_the_run_cleanly_and_says_when() {
    for signal in ["-INT", "-TERM"] {
        let dir = scratch(&format!("interrupt{signal}"));
        let out = dir.join("out");
        let mut guard = KillOnDrop(
            sandbox(&dir, &["--no-render", "--quiet", "--set", "simulation.duration=300", "--out", "out"])
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap(),
        );
        let child = &mut guard.0;
        wait_for_lock(&out, child);
        // Let it log a few rows first.
        let csv = out.join("timeseries.csv");
        let start = Instant::now();
        while std::fs::metadata(&csv).map_or(0, |m| m.len()) < 100_000 && start.elapsed() < Duration::from_secs(60) {
            std::thread::sleep(Duration::from_millis(20));
        }
        let sent = Instant::now();
        let kill = Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap();
        assert!(kill.success());
        let status = wait_at_most(child, Duration::from_secs(10), "an interrupted run");
        assert!(sent.elapsed() < Duration::from_secs(5), "stopped at once, not at the end");
        let mut e = String::new();
        std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut e).unwrap();
        assert_eq!(status.code(), Some(130), "{signal}: {e}");
        assert!(e.contains("the run was interrupted (Ctrl-C or SIGTERM)") && e.contains("is kept in"), "{e}");
        let s = summary(&out);
        assert_eq!(s["status"], "failed", "{s}");
        let t = s["stopped_at_t_s"].as_f64().unwrap();
        assert!(t > 0.0 && t < 300.0, "{t}");
        // Every row up to the stop is in the CSV, whole.
        let text = std::fs::read_to_string(&csv).unwrap();
        let width = text.lines().next().unwrap().split(',').count();
        assert!(text.lines().all(|l| l.split(',').count() == width), "no torn rows");
        let last: f64 = text.lines().last().unwrap().split(',').next().unwrap().parse().unwrap();
        assert!((last - t).abs() < 0.011, "the CSV ends at the stop: {last} against {t}");
        // The folder is free for the next run.
        let o = run(&dir, &["--no-render", "--quiet", "--set", "simulation.duration=0.1", "--out", "out"]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    }
}

#[test]
fn a_runs_config_is_reproduced_beside_its_folder() {
    let dir = scratch("rerun");
    let o = run(&dir, &["--no-render", "--quiet", "--set", "simulation.duration=0.3", "--out", "out"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let before = std::fs::read(dir.join("out/timeseries.csv")).unwrap();

    let o = run(&dir, &["--quiet", "--config", "out/config_used.toml"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{e}");
    assert!(e.contains("this run writes to out-rerun instead"), "{e}");
    assert_eq!(std::fs::read(dir.join("out/timeseries.csv")).unwrap(), before, "the original run is untouched");
    assert_eq!(std::fs::read(dir.join("out-rerun/timeseries.csv")).unwrap(), before, "reproduced bit for bit");

    let o = run(&dir, &["--quiet", "--config", "out/config_used.toml", "--out", "out"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("--out out holds the config file being run"), "{e}");
    assert_eq!(std::fs::read(dir.join("out/timeseries.csv")).unwrap(), before);
}

/// A config file in `dir` with the shipped URDF (unless it sets its own).
fn config(dir: &Path, text: &str) -> PathBuf {
    let path = dir.join("c.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Refused before anything runs: status 1 within a minute (not after the run: some of these
/// would run for hours), every word in stderr, no output folder.
fn refused(dir: &Path, args: &[&str], words: &[&str]) -> String {
    let mut child =
        sandbox(dir, &[args, &["--out", "out"]].concat()).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
    let mut pipe = child.stderr.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut text = Vec::new();
        std::io::Read::read_to_end(&mut pipe, &mut text).unwrap();
        text
    });
    let status = wait_at_most(&mut child, Duration::from_secs(60), &format!("sandbox {args:?}"));
    let o = Output { status, stdout: Vec::new(), stderr: reader.join().unwrap() };
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    for w in words {
        assert!(e.contains(w), "stderr should contain `{w}`:\n{e}");
    }
    assert!(!dir.join("out").exists(), "nothing may be written before the run");
    e
}

#[test]
fn impossible_tasks_fail_before_the_run_on_their_cause() {
    let dir = scratch("preflight");
    refused(
        &dir,
        &["--set", "task.com.y=[{start=0.0,end=5.0,to=0.5},{start=5.0,end=10.0,to=0.0}]"],
        &[
            "task.com.y[0].to = 0.5",
            "outside the support polygon of the soles RLEGEE and LLEGEE",
            "allowed: task.com.y offsets from -0.071 to 0.070 m",
        ],
    );
    refused(
        &dir,
        &["--set", "wall.offset=0.3"],
        &["wall.offset = 0.3", "beyond the right hand's reach", "allowed: wall.offset ≤ 0.08"],
    );
    let hand = config(
        &dir,
        "[task.right_hand]\nframe = \"RARMEE\"\n\n[task.right_hand.position]\nz = [{ start = 0.0, end = 5.0, to = 0.4 }]\n",
    );
    refused(
        &dir,
        &["--config", hand.to_str().unwrap()],
        &["c.toml:5:37: task.right_hand.position.z[0].to = 0.4", "out of the arm's reach", "joint RARM1"],
    );

    let urdf = std::fs::read_to_string(shipped_urdf()).unwrap();
    let zero = |pick: &dyn Fn(&str) -> bool| {
        let mut out = String::new();
        let mut link = String::new();
        for line in urdf.lines() {
            if let Some(at) = line.find("<link name=\"") {
                let rest = &line[at + 12..];
                link = rest[..rest.find('"').unwrap()].to_string();
            }
            let t = line.trim_start();
            if pick(&link) && t.starts_with("<mass ") {
                out.push_str("<mass value=\"0\"/>");
            } else if pick(&link) && t.starts_with("<inertia ") {
                out.push_str("<inertia ixx=\"0\" iyy=\"0\" izz=\"0\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>");
            } else {
                out.push_str(line);
            }
            out.push('\n');
        }
        out
    };
    std::fs::write(dir.join("zero.urdf"), zero(&|_| true)).unwrap();
    let c = config(&dir, "[robot]\nurdf = \"zero.urdf\"\n");
    refused(
        &dir,
        &["--config", c.to_str().unwrap()],
        &["c.toml:2:8: robot model: the URDF cannot be loaded", "total mass of 0 kg"],
    );
    // Without rotor inertia too: RARM4 then moves nothing at all.
    let arm: String = zero(&|l| l == "RARM4" || l == "RARMEE")
        .lines()
        .filter(|l| !l.contains("<rns:armature"))
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(dir.join("arm.urdf"), arm).unwrap();
    let c = config(&dir, "[robot]\nurdf = \"arm.urdf\"\n");
    refused(
        &dir,
        &["--config", c.to_str().unwrap()],
        &["robot model: the URDF cannot be loaded", "RARM4 moving no mass"],
    );
}

#[test]
fn huge_jobs_need_yes_and_do_not_start_on_a_full_disk() {
    let dir = scratch("huge");
    // 3600 s at 10 kHz without files: small on disk, hours long.
    let long = [
        "--no-render",
        "--set",
        "simulation.duration=3600",
        "--set",
        "simulation.dt=0.0001",
        "--set",
        "output.csv=false",
    ];
    refused(&dir, &long, &["this run would write about", "h (release build", "start only with --yes"]);
    let mut started = KillOnDrop(
        sandbox(&dir, &[&long[..], &["--yes", "--quiet", "--out", "out"]].concat())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap(),
    );
    wait_for_lock(&dir.join("out"), &mut started.0);
    drop(started);
    std::fs::remove_dir_all(dir.join("out")).unwrap();

    // 4096×4096 at 240 frames/s for an hour: terabytes of PNGs, more than any test machine has free.
    let mut c = sandbox::config::SandboxConfig::default();
    c.render.width = 4096;
    c.render.height = 4096;
    c.render.fps = 240;
    c.simulation.duration = 3600.0;
    let bytes = sandbox::budget::run_estimate(&c).bytes;
    let free = sandbox::budget::free_bytes(&dir).unwrap() as f64;
    assert!(bytes > free, "this test assumes less than {} free", sandbox::budget::human_bytes(bytes));
    let monster = [
        "--set",
        "render.width=4096",
        "--set",
        "render.height=4096",
        "--set",
        "render.fps=240",
        "--set",
        "simulation.duration=3600",
        "--yes",
    ];
    refused(&dir, &monster, &["would write about", "TB (864001 frames of 4096×4096", "is free on the disk of out"]);

    // 10,000 variants: refused before building them, not after hours of running them.
    let values = |scale: f64| (1..=100).map(|k| (k as f64 * scale).to_string()).collect::<Vec<_>>().join(",");
    let mut sweep = sandbox(
        &dir,
        &[
            "sweep",
            "--vary",
            &format!("controller.k_d={}", values(0.1)),
            "--vary",
            &format!("wall.stiffness={}", values(10.0)),
            "--out",
            "out",
        ],
    )
    .stdout(Stdio::null())
    .stderr(Stdio::piped())
    .spawn()
    .unwrap();
    let status = wait_at_most(&mut sweep, Duration::from_secs(120), "a sweep of 10,000 variants without --yes");
    let mut e = String::new();
    std::io::Read::read_to_string(&mut sweep.stderr.take().unwrap(), &mut e).unwrap();
    assert_eq!(status.code(), Some(1), "{e}");
    assert!(e.contains("this sweep of 10000 variants would") && e.contains("--yes"), "{e}");
    assert!(!dir.join("out").exists());
}

/// Rust's names for types, which users of a config file never wrote.
const RUST_WORDS: [&str; 15] = [
    "u8", "u16", "u32", "u64", "usize", "i32", "i64", "f32", "f64", "String", "Vec", "Option", "PathBuf", "struct",
    "sequence",
];

fn words(text: &str) -> impl Iterator<Item = &str> {
    text.split(|c: char| !(c.is_alphanumeric() || c == '_')).filter(|w| !w.is_empty())
}

#[test]
fn messages_are_short_plain_and_exit_codes_consistent() {
    let dir = scratch("messages");
    // Numbers concise, in config errors and in run errors alike.
    let e = refused(&dir, &["--set", "simulation.dt=1e300"], &["simulation.dt = 1e300 is out of range"]);
    assert!(e.len() < 400, "{e}");
    let o = run(&dir, &["--no-render", "--quiet", "--set", "simulation.foot_drift_limit=1e-300", "--out", "drift"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("simulation.foot_drift_limit = 1e-297 mm"), "{e}");
    let longest_number = e.split(|c: char| !c.is_ascii_digit()).map(str::len).max().unwrap_or(0);
    assert!(longest_number < 20, "{e}");

    // A 10 MB input gives a short error that still points at it.
    let huge = "x".repeat(10_000_000);
    let c = config(&dir, &format!("[controller]\nk_d = \"{huge}\"\n"));
    let e = refused(
        &dir,
        &["--config", c.to_str().unwrap()],
        &["c.toml:2:7: controller.k_d: invalid type: string", "expected a number"],
    );
    assert!(e.len() < 2000, "{} bytes of stderr", e.len());
    let c = config(&dir, &format!("[controller]\nk_d = 5 {huge}\n"));
    let e = refused(&dir, &["--config", c.to_str().unwrap()], &["c.toml:2:", "TOML syntax error"]);
    assert!(e.len() < 2000, "{} bytes of stderr", e.len());
    // Spaces do not help: a 10 MB line of short words is cut too.
    let spaced = "x ".repeat(5_000_000);
    let c = config(&dir, &format!("[controller]\nk_d = 5 {spaced}\n"));
    let e = refused(&dir, &["--config", c.to_str().unwrap()], &["c.toml:2:", "TOML syntax error"]);
    assert!(e.len() < 8000, "{} bytes of stderr", e.len());

    // --out naming a file.
    std::fs::write(dir.join("afile"), "x").unwrap();
    let o = run(&dir, &["--no-render", "--out", "afile"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("afile is a file, not a folder"), "{}", stderr(&o));

    // No Rust type names.
    for set in [
        "simulation.substeps=2.5",
        "simulation.dt.x=1",
        "task.com.y=5",
        "task.com.y=[5]",
        "wall.model=5",
        "controller.right_hand.force_axes=[1.5,0,0]",
        "output.dir=[1]",
        "render.fps=-3",
    ] {
        let o = run(&dir, &["--set", set, "--out", "out"]);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{set}: {e}");
        let message = e.lines().next().unwrap();
        let rust: Vec<&str> = words(message).filter(|w| RUST_WORDS.contains(w)).collect();
        assert!(rust.is_empty(), "{set}: Rust type names {rust:?} in `{message}`");
    }

    // Exit status: 2 for a malformed command line (--set/--vary syntax included), 1 for a value
    // the config refuses, the same whatever the flag.
    for (args, code) in [
        (&["--set", "controller.k_d"][..], 2),
        (&["--set", "controller.k_pv=[1,"][..], 2),
        (&["--set", "simulation.dt=0.0.1"][..], 2),
        (&["sweep", "--vary", "controller.k_d=[1,"][..], 2),
        (&["sweep", "--vary", "controller.k_d=1,,2"][..], 2),
        (&["--bogus"][..], 2),
        (&["--set", "controller.k_d=-1"][..], 1),
        (&["--set", "controller.k_dd=1"][..], 1),
        (&["--set", "simulation.substeps=2.5"][..], 1),
        (&["sweep", "--vary", "controller.k_d=1,-2"][..], 1),
    ] {
        let o = run(&dir, &[args, &["--out", "out"]].concat());
        assert_eq!(o.status.code(), Some(code), "{args:?}: {}", stderr(&o));
    }
    let help = String::from_utf8(run(&dir, &["--help"]).stdout).unwrap();
    let outputs = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/outputs.md")).unwrap();
    for code in ["0", "1", "2"] {
        assert!(help.contains(&format!("\n  {code}  ")), "--help documents exit status {code}:\n{help}");
        assert!(outputs.contains(&format!("\n| {code} | ")), "docs/outputs.md documents exit status {code}");
    }
}

#[test]
fn a_mesh_that_cannot_be_drawn_is_warned_about_once() {
    let dir = scratch("mesh");
    let urdf = std::fs::read_to_string(shipped_urdf()).unwrap();
    // Two box visuals become meshes.
    let mut n = 0;
    let meshed: String = urdf
        .lines()
        .map(|l| {
            if n < 2 && l.trim_start().starts_with("<geometry><box ") {
                n += 1;
                "      <geometry><mesh filename=\"package://hoap2/meshes/part.stl\"/></geometry>".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert_eq!(n, 2);
    std::fs::write(dir.join("mesh.urdf"), meshed).unwrap();
    let c = config(&dir, "[robot]\nurdf = \"mesh.urdf\"\n");
    let o = run(
        &dir,
        &[
            "sweep",
            "--config",
            c.to_str().unwrap(),
            "--vary",
            "controller.k_d=5,10",
            "--set",
            "simulation.duration=0.05",
            "--out",
            "out",
        ],
    );
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{e}");
    // Both visuals name the one missing file: one line, once, not per variant.
    let warnings: Vec<&str> = e.lines().filter(|l| l.contains("part.stl")).collect();
    assert_eq!(warnings.len(), 1, "once, not per variant:\n{e}");
    assert!(warnings[0].starts_with("warning: ") && warnings[0].contains("is not drawn"), "{e}");
}

#[test]
fn a_config_outside_assets_needs_only_the_keys_it_changes() {
    let dir = scratch("keys");
    let c = config(&dir, "[controller]\nk_d = 5.0\n");
    let o = run(
        &dir,
        &[
            "--config",
            c.to_str().unwrap(),
            "--no-render",
            "--quiet",
            "--set",
            "simulation.duration=0.1",
            "--out",
            "out",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let used = std::fs::read_to_string(dir.join("out/config_used.toml")).unwrap();
    // The shipped robot, by name: its profile names the shipped model wherever the config is.
    assert!(used.lines().any(|l| l == "profile = \"hoap2\""), "{used}");
    assert!(used.lines().any(|l| l == "urdf = \"\""), "{used}");
    let again = sandbox::config::load_config(&dir.join("out/config_used.toml"), &[]).unwrap();
    let model = sandbox::config::Robot::load(&again).unwrap().model;
    assert_eq!(Path::new(model.source()), std::fs::canonicalize(shipped_urdf()).unwrap(), "the shipped model");
}
