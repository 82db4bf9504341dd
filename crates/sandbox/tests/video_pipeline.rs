//! The frame pipeline and the animation, through the library and through the real binary:
//! a writer that fails stops the run at once (no hang) with the file and the OS error; deleting
//! the frames folder during a real run stops it with exit status 1 and keeps the CSV up to that
//! instant; `preview.gif` has the expected frames and size and matches the PNG frames;
//! `wipe.mp4` is H.264 yuv420p at full (even) size when ffmpeg is on the PATH, and without
//! ffmpeg the run says how to get it.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};

use image::RgbaImage;
use nalgebra::{DVector, Vector3};
use rns_control::{forward_kinematics, Configuration, Data, Model};
use rns_render::compare::{compare, Tolerance};
use rns_render::{Camera, RenderSettings};
use sandbox::overlay::{FrameState, WallGeometry};
use sandbox::video::preview::{decode_frames, downscale_rgb, scale_factor};
use sandbox::video::{frame_path, write_frame_png, FramePipeline, FramePipelineSettings};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sandbox_frames_{name}_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn model() -> Arc<Model> {
    Arc::new(Model::from_urdf_file(root().join("assets/hoap2.urdf")).expect("hoap2.urdf"))
}

fn standing(model: &Model, t: f64) -> FrameState {
    let mut data = Data::new(model);
    let q = Configuration::neutral(model);
    forward_kinematics(model, &mut data, &q, &DVector::zeros(model.nv()));
    FrameState {
        t,
        body_poses: data.body_pose.clone(),
        hand: Vector3::new(0.2, -0.1, 0.0),
        push_force: 1.0,
        com: Vector3::zeros(),
    }
}

fn settings(dir: &Path, writer: sandbox::video::FrameWriter) -> FramePipelineSettings {
    FramePipelineSettings {
        render: RenderSettings { width: 64, height: 48, msaa: 1, fxaa: true, shadows: true, shadow_map_size: 256 },
        camera: Camera::default(),
        frames_dir: dir.join("frames"),
        wall: WallGeometry { face_x: 0.2, thickness: 0.02, center_yz: [-0.1, 0.0], size: [0.4, 0.4] },
        floor_z: -0.21,
        keyframes: vec![0],
        fps: 30.0,
        preview: Some(dir.join("preview.gif")),
        video: None,
        notice: None,
        announce: false,
        writer,
    }
}

/// Frame 5 cannot be written: "disk full". The others are written for real.
fn disk_full_at_5(path: &Path, img: &RgbaImage) -> Result<(), String> {
    if path.ends_with("frame_00005.png") {
        return Err(format!("cannot write {}: {}", path.display(), std::io::Error::from_raw_os_error(28)));
    }
    write_frame_png(path, img)
}

fn panics_at_3(path: &Path, img: &RgbaImage) -> Result<(), String> {
    assert!(!path.ends_with("frame_00003.png"), "writer bug");
    write_frame_png(path, img)
}

/// Sends frames as the simulation does (checking the pipeline every "step") until the
/// pipeline reports a failure; returns the error and how long it took.
fn run_until_failure(p: &FramePipeline, model: &Model) -> (String, Duration) {
    let start = Instant::now();
    for k in 0..10_000 {
        assert!(start.elapsed() < Duration::from_secs(20), "no failure reported after 20 s ({k} frames sent)");
        if let Some(e) = p.failure() {
            return (e, start.elapsed());
        }
        if let Err(e) = p.send(standing(model, k as f64 / 30.0)) {
            return (e, start.elapsed());
        }
    }
    panic!("10000 frames sent and no failure");
}

#[test]
fn a_frame_that_cannot_be_written_stops_the_pipeline_at_once() {
    let dir = temp_dir("disk_full");
    let model = model();
    let p = FramePipeline::start(Arc::clone(&model), settings(&dir, disk_full_at_5)).unwrap_or_else(|e| panic!("{e}"));
    let (e, took) = run_until_failure(&p, &model);
    assert!(e.contains("frame_00005.png") && e.contains("No space left on device"), "{e}");
    assert!(took < Duration::from_secs(10), "took {took:?}");
    let start = Instant::now();
    let finished = p.finish();
    assert!(start.elapsed() < Duration::from_secs(5), "finish took {:?}", start.elapsed());
    let e2 = finished.err().expect("finish reports the failure");
    assert!(e2.contains("frame_00005.png"), "{e2}");
    // What was written before the failure is whole; nothing half-written is left.
    for k in 0..5 {
        let f = frame_path(&dir.join("frames"), k);
        let img = image::open(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert_eq!((img.width(), img.height()), (64, 48));
    }
    let partial: Vec<_> = std::fs::read_dir(dir.join("frames"))
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().ends_with(".partial"))
        .collect();
    assert!(partial.is_empty(), "{partial:?}");
    // The preview of the frames so far is a complete GIF.
    let (frames, _) = decode_frames(&dir.join("preview.gif")).unwrap_or_else(|e| panic!("{e}"));
    assert!(!frames.is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_panicking_writer_stops_the_pipeline_too() {
    let dir = temp_dir("panic");
    let model = model();
    let p = FramePipeline::start(Arc::clone(&model), settings(&dir, panics_at_3)).unwrap_or_else(|e| panic!("{e}"));
    let (e, _) = run_until_failure(&p, &model);
    assert!(e.contains("png-0 thread panicked"), "{e}");
    assert!(p.finish().is_err());
    let _ = std::fs::remove_dir_all(&dir);
}

fn sandbox_cmd(out: &Path, sets: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_sandbox"));
    c.arg("--config").arg(root().join("assets/sandbox.toml")).arg("--out").arg(out).arg("--quiet");
    c.arg("--set").arg("render.contact_sheet_times=[0.0]");
    for s in sets {
        c.arg("--set").arg(s);
    }
    c.stdout(Stdio::piped()).stderr(Stdio::piped());
    c
}

fn wait_with_timeout(child: &mut std::process::Child, limit: Duration) -> std::process::ExitStatus {
    let start = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return s;
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            panic!("the run did not stop within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn read_pipe(p: Option<impl std::io::Read>) -> String {
    let mut s = String::new();
    if let Some(mut p) = p {
        let _ = p.read_to_string(&mut s);
    }
    s
}

#[test]
fn deleting_the_frames_folder_during_a_real_run_stops_it_and_keeps_the_csv() {
    let out = temp_dir("deleted");
    let mut child =
        sandbox_cmd(&out, &["simulation.duration=8", "render.width=160", "render.height=120", "output.video=off"])
            .spawn()
            .expect("sandbox binary");
    let frames = out.join("frames");
    let start = Instant::now();
    while !frame_path(&frames, 5).exists() {
        if let Some(s) = child.try_wait().unwrap() {
            panic!("the run ended ({s}) before frame 5: {}", read_pipe(child.stderr.take()));
        }
        assert!(start.elapsed() < Duration::from_secs(120), "no frame 5 after 120 s");
        std::thread::sleep(Duration::from_millis(5));
    }
    std::fs::remove_dir_all(&frames).unwrap();
    let deleted = Instant::now();
    let status = wait_with_timeout(&mut child, Duration::from_secs(30));
    let stopped_after = deleted.elapsed();
    let stderr = read_pipe(child.stderr.take());
    assert_eq!(status.code(), Some(1), "{stderr}");
    assert!(stopped_after < Duration::from_secs(10), "stopped {stopped_after:?} after the folder went");
    assert!(stderr.contains("frames/frame_") && stderr.contains("No such file or directory"), "{stderr}");
    assert!(stderr.contains("timeseries.csv"), "says where the CSV is: {stderr}");
    // The CSV is flushed up to the instant the run stopped: whole rows, times before the end.
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert!(rows.len() > 10, "{} rows", rows.len());
    let last_t: f64 = rows.last().unwrap().split(',').next().unwrap().parse().unwrap();
    assert!(last_t > 0.1 && last_t < 8.0, "last row at t = {last_t}");
    assert_eq!(rows.last().unwrap().split(',').count(), rows[0].split(',').count(), "last row is whole");
    let _ = std::fs::remove_dir_all(&out);
}

/// The preview and (with ffmpeg) the video of a short real run at 480×361 (odd height).
#[test]
fn preview_and_video_of_a_real_run() {
    let out = temp_dir("preview");
    let o = sandbox_cmd(&out, &["simulation.duration=2", "render.width=480", "render.height=361"])
        .output()
        .expect("sandbox binary");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    // 61 frames at 30 frames/s; the preview keeps every second one (15 frames/s), halved.
    let k = scale_factor(480);
    assert_eq!(k, 2);
    let (frames, delays) = decode_frames(&out.join("preview.gif")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(frames.len(), 31);
    assert_eq!(frames[0].dimensions(), (240, 180));
    let total: u32 = delays.iter().map(|&d| u32::from(d)).sum();
    assert_eq!(total, 200 + 7 + 100, "2 s of frames, the last frame's 1/15 s and a 1 s hold");
    for (gif_frame, png) in [(&frames[0], 0usize), (&frames[30], 60)] {
        let full = image::open(frame_path(&out.join("frames"), png)).unwrap().to_rgba8();
        let mut rgb = Vec::new();
        let (w, h) = downscale_rgb(&full, k, &mut rgb);
        let small = RgbaImage::from_fn(w, h, |x, y| {
            let i = 3 * (y * w + x) as usize;
            image::Rgba([rgb[i], rgb[i + 1], rgb[i + 2], 255])
        });
        let c = compare(&small, gif_frame, Tolerance::default()).unwrap();
        eprintln!(
            "preview frame vs frame_{png:05}.png downscaled: {:.3} % bad, max delta {}",
            100.0 * c.fraction,
            c.max_delta
        );
        assert!(c.passes(), "preview frame vs frame {png}: {c:?}");
    }
    let mp4 = out.join("wipe.mp4");
    if sandbox::video::mp4::find_ffmpeg().is_some() {
        let probe = Command::new("ffprobe")
            .args(["-v", "error", "-select_streams", "v:0", "-count_frames", "-show_entries"])
            .args(["stream=codec_name,pix_fmt,width,height,nb_read_frames", "-of", "csv=p=0"])
            .arg(&mp4)
            .output()
            .expect("ffprobe comes with ffmpeg");
        let info = String::from_utf8_lossy(&probe.stdout);
        assert_eq!(
            info.trim(),
            "h264,480,362,yuv420p,61",
            "ffprobe: {info} {}",
            String::from_utf8_lossy(&probe.stderr)
        );
    } else {
        // The run is --quiet, which keeps the informational "wipe.mp4 not written" line out
        // (without_ffmpeg_auto_says_how_to_get_it_and_mp4_is_refused checks that line); CI runs
        // this test once with ffmpeg hidden from the PATH.
        eprintln!("ffmpeg is not on the PATH: the mp4 path is not tested here (CI installs ffmpeg)");
        assert!(!mp4.exists());
        assert!(!stderr.contains("ffmpeg"), "--quiet prints no note: {stderr}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn without_ffmpeg_auto_says_how_to_get_it_and_mp4_is_refused() {
    let out = temp_dir("no_ffmpeg");
    let empty = out.join("empty_path");
    std::fs::create_dir_all(&empty).unwrap();
    let small = ["simulation.duration=0.1", "render.width=64", "render.height=48"];
    // Not --quiet: the line is informational (--quiet leaves it out).
    let mut cmd = sandbox_cmd(&out, &small);
    let args: Vec<_> = cmd.get_args().filter(|a| *a != "--quiet").map(|a| a.to_os_string()).collect();
    let mut cmd2 = Command::new(cmd.get_program());
    cmd2.args(args);
    let o = cmd2.env("PATH", &empty).output().expect("sandbox binary");
    let _ = &mut cmd;
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    let notes: Vec<&str> = stderr.lines().filter(|l| l.contains("ffmpeg")).collect();
    assert_eq!(notes.len(), 1, "one line: {stderr}");
    assert!(notes[0].contains("wipe.mp4 not written") && notes[0].contains("apt-get install ffmpeg"), "{stderr}");
    assert!(!out.join("wipe.mp4").exists());
    assert!(out.join("preview.gif").exists());

    let mut sets = small.to_vec();
    sets.push("output.video=mp4");
    let o = sandbox_cmd(&out, &sets).env("PATH", &empty).output().expect("sandbox binary");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("output.video = \"mp4\" needs ffmpeg"), "{stderr}");
    let _ = std::fs::remove_dir_all(&out);
}

/// Not a check: writes the first, middle and last frames of `$PREVIEW_GIF` (default
/// `out/preview.gif`) as PNG into `target/visual-preview/`, to look at
/// (`cargo test -p sandbox --test integration video_pipeline:: -- --ignored dump_preview_frames`).
#[test]
#[ignore]
fn dump_preview_frames() {
    let gif = std::env::var_os("PREVIEW_GIF").map(PathBuf::from).unwrap_or_else(|| root().join("out/preview.gif"));
    let (frames, delays) = decode_frames(&gif).unwrap_or_else(|e| panic!("{e}"));
    let dir = root().join("target/visual-preview");
    std::fs::create_dir_all(&dir).unwrap();
    for i in [0, frames.len() / 2, frames.len() - 1] {
        frames[i].save(dir.join(format!("preview_{i:03}.png"))).unwrap();
    }
    eprintln!(
        "{} frames, {} cs in all, written to {}",
        frames.len(),
        delays.iter().map(|&d| u32::from(d)).sum::<u32>(),
        dir.display()
    );
}

/// An "ffmpeg" on the PATH that stops reading (`exec sleep 600`) stops the run within the stall
/// limit with a message naming ffmpeg, instead of hanging; one that exits 0 without writing
/// wipe.mp4 is reported.
#[cfg(unix)]
#[test]
fn a_stalled_or_silent_ffmpeg_is_reported_not_waited_for() {
    use std::os::unix::fs::PermissionsExt;
    let out = temp_dir("fake_ffmpeg");
    let bin = out.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let small = ["simulation.duration=2", "render.width=320", "render.height=240", "output.video=mp4"];
    for (script, expect) in [
        ("#!/bin/sh\nexec sleep 600\n", "stopped reading its input"),
        ("#!/bin/sh\ncat > /dev/null\nexit 0\n", "wrote no video file"),
    ] {
        let ffmpeg = bin.join("ffmpeg");
        std::fs::write(&ffmpeg, script).unwrap();
        std::fs::set_permissions(&ffmpeg, std::fs::Permissions::from_mode(0o755)).unwrap();
        let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap_or_default());
        let run = out.join("run");
        let mut child = sandbox_cmd(&run, &small)
            .env("PATH", path)
            .env("SANDBOX_FFMPEG_STALL_LIMIT_S", "2")
            .spawn()
            .expect("sandbox binary");
        let status = wait_with_timeout(&mut child, Duration::from_secs(120));
        let o = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!status.success(), "{script}: exit 0: {stderr}");
        assert!(stderr.contains("ffmpeg") && stderr.contains(expect), "{script}: {stderr}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// Ctrl-C while an `ffmpeg` that stopped reading holds the run (a stall limit far beyond the
/// test): one SIGINT stops it at once, saying which wait it was in, with status 130.
#[test]
fn one_ctrl_c_stops_a_run_that_waits_on_a_stalled_ffmpeg() {
    use std::os::unix::fs::PermissionsExt;
    let out = temp_dir("stalled_ffmpeg_ctrl_c");
    let bin = out.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let ffmpeg = bin.join("ffmpeg");
    std::fs::write(&ffmpeg, "#!/bin/sh\nexec sleep 600\n").unwrap();
    std::fs::set_permissions(&ffmpeg, std::fs::Permissions::from_mode(0o755)).unwrap();
    let path = format!("{}:{}", bin.display(), std::env::var("PATH").unwrap_or_default());
    let run = out.join("run");
    let small = ["simulation.duration=2", "render.width=320", "render.height=240", "output.video=mp4"];
    let mut child = sandbox_cmd(&run, &small)
        .env("PATH", path)
        .env("SANDBOX_FFMPEG_STALL_LIMIT_S", "600")
        .spawn()
        .expect("sandbox binary");
    // Frames on disk: the run is under way, and the pipe to the stalled ffmpeg is filling.
    let started = Instant::now();
    while std::fs::read_dir(run.join("frames")).map_or(0, |d| d.count()) < 5 {
        assert!(child.try_wait().unwrap().is_none(), "the run ended before its frames");
        assert!(started.elapsed() < Duration::from_secs(120), "no frames");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(500));
    let sent = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(sent.success());
    let interrupted = Instant::now();
    let status = wait_with_timeout(&mut child, Duration::from_secs(30));
    let waited = interrupted.elapsed();
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(status.code(), Some(130), "{stderr}");
    assert!(waited < Duration::from_secs(30), "one SIGINT did not stop it: {stderr}");
    assert!(stderr.contains("ffmpeg") && stderr.contains("interrupted"), "{stderr}");
    let _ = std::fs::remove_dir_all(&out);
}
