//! The default run end to end, through the real binary: `cargo bench -p sandbox --bench
//! default_run` (about 5 minutes on 2 cores).
//!
//! Runs `sandbox` (release) on the shipped config, interleaved round robin with variants, so
//! that the load of a shared machine hits all of them alike, and prints for each the median and
//! range over the rounds of the wall time and of the CPU time (user + system of the process and
//! its children: llvmpipe's threads, ffmpeg):
//! * `shipped`: `sandbox` as a user runs it (frames, preview.gif, wipe.mp4 when ffmpeg is on
//!   the PATH, CSV, plots);
//! * `shipped, no video`: `output.video = "off"`; `…, no preview`: also `output.preview = false`;
//! * `4× MSAA, no FXAA, no preview, no video`: the previous defaults' rendering on this code;
//! * `--no-render`: the simulation and logs alone;
//! * `baseline` when `DEFAULT_RUN_BASELINE=/path/to/an/older/sandbox` is set: that binary with
//!   its own defaults (e.g. a build of the commit before a change), run without `--config` from
//!   a folder without `assets/`, so it reads the shipped config of its own source tree.
//!
//! `DEFAULT_RUN_ROUNDS=N` sets the number of rounds (default 3). Outputs go to a temporary
//! folder.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

/// CPU time of this process's waited-for children (user + system), s, from /proc (10 ms ticks).
fn children_cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let rest = stat.rsplit_once(')').map(|(_, r)| r).unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    // cutime and cstime are fields 16 and 17 of stat, 14 and 15 after the name.
    (ticks(13) + ticks(14)) / 100.0
}

fn stats(v: &mut [f64]) -> String {
    v.sort_by(|a, b| a.total_cmp(b));
    format!("{:.2} ({:.2}–{:.2})", v[v.len() / 2], v[0], v[v.len() - 1])
}

struct Variant {
    name: &'static str,
    exe: PathBuf,
    args: Vec<String>,
    /// Run with `--config assets/sandbox.toml` of this tree (false: the binary's own default).
    own_config: bool,
    wall: Vec<f64>,
    cpu: Vec<f64>,
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let rounds: usize = std::env::var("DEFAULT_RUN_ROUNDS").ok().and_then(|v| v.parse().ok()).unwrap_or(3);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let config = root.join("assets/sandbox.toml");
    let exe = PathBuf::from(env!("CARGO_BIN_EXE_sandbox"));
    let sets = |s: &[&str]| -> Vec<String> { s.iter().flat_map(|k| ["--set".to_string(), k.to_string()]).collect() };
    let mut variants = vec![
        Variant { name: "shipped", exe: exe.clone(), args: vec![], own_config: true, wall: vec![], cpu: vec![] },
        Variant {
            name: "shipped, no video",
            exe: exe.clone(),
            args: sets(&["output.video=off"]),
            own_config: true,
            wall: vec![],
            cpu: vec![],
        },
        Variant {
            name: "4× MSAA, no FXAA, no preview, no video",
            exe: exe.clone(),
            args: sets(&["render.msaa=4", "render.fxaa=false", "output.preview=false", "output.video=off"]),
            own_config: true,
            wall: vec![],
            cpu: vec![],
        },
        Variant {
            name: "--no-render",
            exe: exe.clone(),
            args: vec!["--no-render".into()],
            own_config: true,
            wall: vec![],
            cpu: vec![],
        },
    ];
    if let Some(b) = std::env::var_os("DEFAULT_RUN_BASELINE") {
        variants.push(Variant {
            name: "baseline",
            exe: PathBuf::from(b),
            args: vec![],
            own_config: false,
            wall: vec![],
            cpu: vec![],
        });
    }
    let out = std::env::temp_dir().join(format!("sandbox_default_run_{}", std::process::id()));
    let ffmpeg = sandbox::video::mp4::find_ffmpeg();
    println!(
        "sandbox {} on the shipped config; ffmpeg: {}; {rounds} rounds\n",
        exe.display(),
        ffmpeg.as_ref().map_or("not on the PATH".into(), |p| p.display().to_string())
    );
    for _ in 0..rounds {
        for v in &mut variants {
            let _ = std::fs::remove_dir_all(&out);
            let (t0, c0) = (Instant::now(), children_cpu_seconds());
            let mut cmd = Command::new(&v.exe);
            if v.own_config {
                cmd.arg("--config").arg(&config);
            }
            let status = cmd
                .current_dir(std::env::temp_dir())
                .arg("--out")
                .arg(&out)
                .arg("--quiet")
                .args(&v.args)
                .stdout(Stdio::null())
                .stderr(Stdio::inherit())
                .status()
                .expect("run sandbox");
            assert!(status.success(), "{}: {status}", v.name);
            v.wall.push(t0.elapsed().as_secs_f64());
            v.cpu.push(children_cpu_seconds() - c0);
        }
    }
    let _ = std::fs::remove_dir_all(&out);
    println!("| run | wall s | CPU s |");
    println!("|---|---|---|");
    for v in &mut variants {
        println!("| {} | {} | {} |", v.name, stats(&mut v.wall), stats(&mut v.cpu));
    }
}
