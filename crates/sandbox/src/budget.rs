//! What a job will cost before it starts: disk and time, estimated from the config.
//!
//! A job whose estimate is above [`CONFIRM_BYTES`] of files or [`CONFIRM_SECONDS`] of run time
//! starts only with `--yes`; one whose files would not fit on the free disk of the output folder
//! does not start at all. The estimates are rough on purpose (within a factor of about two) and
//! err on the large side:
//!
//! * a PNG frame takes `0.12 B/px · w·h + 170 B · √(w·h)` (measured on the shipped scene, fast
//!   PNG compression: 50 kB at 320×240, 128 kB at 640×480, 330 kB at 1280×960, 850 kB at
//!   2560×1920);
//! * a CSV row takes 2.3 kB (20 joints; 1201 rows of the shipped run are 2.7 MB);
//! * a control step takes [`SECONDS_PER_STEP`] and a 640×480 frame with 4× MSAA
//!   [`SECONDS_PER_FRAME_640X480`], scaled by the pixel count (halved without MSAA): the
//!   release-build benchmarks of docs/performance.md on a 2-core machine without a GPU (a GPU renders far
//!   faster).

use std::path::Path;

use crate::config::SandboxConfig;

/// Files above this many bytes need `--yes` (10 GB).
pub const CONFIRM_BYTES: f64 = 10e9;
/// Jobs estimated to take longer than this many seconds need `--yes` (1 hour).
pub const CONFIRM_SECONDS: f64 = 3600.0;
/// Time of one closed-loop control step (state, controller, Rapier step), s.
pub const SECONDS_PER_STEP: f64 = 150e-6;
/// Time to render, read back and encode one 640×480 frame with 4× MSAA and shadows, s.
pub const SECONDS_PER_FRAME_640X480: f64 = 0.031;
/// Bytes of one CSV row.
pub const CSV_ROW_BYTES: f64 = 2300.0;
/// `summary.json` and `config_used.toml`, which every run writes: a bound, bytes.
const RUN_BYTES: f64 = 50e3;
/// `fig2.png` and `feasibility.png` (`output.plot`): a bound, bytes.
const PLOT_BYTES: f64 = 1.5e6;
/// The contact sheet and `preview.gif` of a rendering run: a bound, bytes.
const SHEET_BYTES: f64 = 2e6;

/// The estimated cost of a job.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Bytes written.
    pub bytes: f64,
    /// Wall time, s.
    pub seconds: f64,
    /// Frames rendered.
    pub frames: f64,
}

/// Bytes of one PNG frame of `width × height`.
pub fn frame_bytes(width: u32, height: u32) -> f64 {
    let px = f64::from(width) * f64::from(height);
    0.12 * px + 170.0 * px.sqrt()
}

/// The cost of one run of `config` (frames when `output.frames`, the CSV when `output.csv`).
pub fn run_estimate(config: &SandboxConfig) -> Estimate {
    let s = &config.simulation;
    let steps = (s.duration / s.dt).round() + 1.0;
    let o = &config.output;
    let r = &config.render;
    let frames = if o.frames { (s.duration * f64::from(r.fps) + 1e-9).floor() + 1.0 } else { 0.0 };
    let px_scale = f64::from(r.width) * f64::from(r.height) / (640.0 * 480.0);
    let msaa_scale = if r.msaa == 4 { 1.0 } else { 0.5 };
    let csv_rows = if o.csv { steps / f64::from(o.log_every.max(1)) + 2.0 } else { 0.0 };
    Estimate {
        bytes: RUN_BYTES
            + if o.plot { PLOT_BYTES } else { 0.0 }
            + if o.frames { SHEET_BYTES } else { 0.0 }
            + frames * frame_bytes(r.width, r.height)
            + csv_rows * CSV_ROW_BYTES,
        seconds: steps * SECONDS_PER_STEP + frames * SECONDS_PER_FRAME_640X480 * px_scale * msaa_scale,
        frames,
    }
}

/// The cost of a sweep: `variants` runs like `variant`, `jobs` at a time.
pub fn sweep_estimate(variant: &SandboxConfig, variants: usize, jobs: usize) -> Estimate {
    let one = run_estimate(variant);
    let n = variants as f64;
    Estimate { bytes: n * one.bytes, seconds: n * one.seconds / jobs.max(1) as f64, frames: n * one.frames }
}

/// `1.7 TB`, `54 MB`, `800 kB`.
pub fn human_bytes(b: f64) -> String {
    for (unit, scale) in [("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)] {
        if b >= scale {
            return format!("{:.1} {unit}", b / scale);
        }
    }
    format!("{b:.0} B")
}

/// `2.5 h`, `3 min`, `17 s`, `12 days`.
pub fn human_seconds(s: f64) -> String {
    if s >= 2.0 * 86400.0 {
        format!("{:.0} days", s / 86400.0)
    } else if s >= 3600.0 {
        format!("{:.1} h", s / 3600.0)
    } else if s >= 60.0 {
        format!("{:.0} min", s / 60.0)
    } else {
        format!("{s:.0} s")
    }
}

/// The free bytes of the file system that `dir` (or its nearest existing parent) is on.
pub fn free_bytes(dir: &Path) -> Option<u64> {
    let mut p = Some(dir);
    while let Some(path) = p {
        if path.exists() {
            return fs4::available_space(path).ok();
        }
        p = path.parent().map(|q| if q.as_os_str().is_empty() { Path::new(".") } else { q });
    }
    None
}

/// Why the nearest existing folder of `dir` cannot be written (read-only file system or
/// folder), found by creating and removing a file there; `None` when it can.
fn not_writable(dir: &Path) -> Option<String> {
    let mut p = Some(dir);
    while let Some(path) = p {
        if path.is_dir() {
            let probe = path.join(format!(".sandbox-write-probe-{}", std::process::id()));
            return match std::fs::OpenOptions::new().write(true).create_new(true).open(&probe) {
                Ok(_) => {
                    let _ = std::fs::remove_file(&probe);
                    None
                }
                Err(e) if e.kind() == std::io::ErrorKind::ReadOnlyFilesystem => {
                    Some(format!("{} is on a read-only file system", path.display()))
                }
                Err(e) if e.kind() == std::io::ErrorKind::PermissionDenied => {
                    Some(format!("{} is read-only for this user ({e})", path.display()))
                }
                Err(_) => None,
            };
        }
        p = path.parent().map(|q| if q.as_os_str().is_empty() { Path::new(".") } else { q });
    }
    None
}

/// Refuses a job that would not fit on the free disk of `dir`, or that is above the
/// confirmation thresholds without `yes`. `what` describes the job (`this run`, `this sweep of
/// 10000 variants`), `why` what makes it large (`1201 frames of 4096×4096`).
pub fn check(estimate: &Estimate, dir: &Path, yes: bool, what: &str, why: &str) -> Result<(), String> {
    let size = format!(
        "{what} would write about {} ({why}) and take about {} (release build, 2 CPU cores, no GPU)",
        human_bytes(estimate.bytes),
        human_seconds(estimate.seconds)
    );
    if let Some(free) = free_bytes(dir) {
        if estimate.bytes > free as f64 {
            // A read-only file system reports no free space: say what it is.
            if let Some(why) = not_writable(dir) {
                return Err(format!("cannot write into {}: {why}; give another folder with --out", dir.display()));
            }
            return Err(format!(
                "{size}, but only {} is free on the disk of {}; free some space, or make it smaller \
                 (--no-render, render.width/height/fps, simulation.duration, output.log_every)",
                human_bytes(free as f64),
                dir.display()
            ));
        }
    }
    if !yes && (estimate.bytes > CONFIRM_BYTES || estimate.seconds > CONFIRM_SECONDS) {
        return Err(format!(
            "{size}; jobs above {} or {} start only with --yes (add --yes to start it)",
            human_bytes(CONFIRM_BYTES),
            human_seconds(CONFIRM_SECONDS)
        ));
    }
    Ok(())
}

/// What makes a run large, for [`check`]'s message.
pub fn run_description(config: &SandboxConfig) -> String {
    let e = run_estimate(config);
    let steps = (config.simulation.duration / config.simulation.dt).round() + 1.0;
    if e.frames > 0.0 {
        format!(
            "{} frames of {}×{} and {} control steps",
            e.frames as u64, config.render.width, config.render.height, steps as u64
        )
    } else {
        format!("{} control steps", steps as u64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_run_is_small_and_the_monster_is_not() {
        let shipped = run_estimate(&SandboxConfig::default());
        assert_eq!(shipped.frames, 361.0);
        assert!(shipped.bytes > 40e6 && shipped.bytes < 100e6, "{}", human_bytes(shipped.bytes));
        assert!(shipped.seconds > 5.0 && shipped.seconds < 60.0, "{}", human_seconds(shipped.seconds));
        check(&shipped, Path::new("."), false, "this run", "x").unwrap();

        let mut huge = SandboxConfig::default();
        huge.render.width = 4096;
        huge.render.height = 4096;
        huge.render.fps = 240;
        huge.simulation.duration = 3600.0;
        let e = run_estimate(&huge);
        assert!(e.bytes > 1e12, "{}", human_bytes(e.bytes));
        let long = Estimate { bytes: 1e6, seconds: 1e5, frames: 0.0 };
        let msg = check(&long, Path::new("."), false, "this run", "many steps").unwrap_err();
        assert!(msg.contains("--yes") && msg.contains("27.8 h") && msg.contains("many steps"), "{msg}");
        check(&long, Path::new("."), true, "this run", "many steps").unwrap();
        let free = free_bytes(Path::new(".")).unwrap() as f64;
        let msg =
            check(&Estimate { bytes: 2.0 * free + 1e9, ..long }, Path::new("."), true, "this run", "x").unwrap_err();
        assert!(msg.contains("is free on the disk"), "--yes does not override a full disk: {msg}");

        let mut variant = SandboxConfig::default();
        variant.output.frames = false;
        variant.output.csv = false;
        let sweep = sweep_estimate(&variant, 10_000, 2);
        assert!(sweep.seconds > 3600.0, "10,000 variants take hours: {}", human_seconds(sweep.seconds));
    }

    #[test]
    fn units() {
        assert_eq!(human_bytes(1.7e12), "1.7 TB");
        assert_eq!(human_bytes(999.0), "999 B");
        assert_eq!(human_seconds(17.2), "17 s");
        assert_eq!(human_seconds(9000.0), "2.5 h");
        assert_eq!(human_seconds(17.0 * 86400.0), "17 days");
    }
}
