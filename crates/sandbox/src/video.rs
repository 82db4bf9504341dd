//! The frames of a run: what one frame shows (robot, wall, reaction-force arrow, wiped stripe,
//! CoM on the floor) and the threaded pipeline that renders and writes them beside the
//! simulation.
//!
//! The simulation thread hands a [`FrameState`] to the render thread every `1/fps` simulated
//! seconds; the render thread builds the [`Scene`], renders it (frame k is read back while
//! k + 1 renders) and hands the image to the writers, each on its own thread: the PNG
//! encoder(s), the animated preview ([`preview`], `preview.gif`) and, with ffmpeg, the video
//! ([`mp4`], `wipe.mp4`). Bounded queues keep memory flat.
//!
//! **Failures stop the run.** Any error in any pipeline thread (rendering, readback, a PNG that
//! cannot be written, the preview, ffmpeg) or a panic there is recorded once, with the file
//! and the OS error, in a shared status that the simulation polls every step
//! ([`FramePipeline::failure`]). From then on every writer drains its queue without working, so
//! no thread ever blocks on a dead one: the run stops within a step, and
//! [`FramePipeline::finish`] returns at once. Frames are written to a temporary name and
//! renamed, so every `frame_NNNNN.png` present is complete.

pub mod mp4;
pub mod preview;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use image::RgbaImage;

use rns_control::Model;

use crate::config::{SandboxConfig, VideoMode};
use crate::overlay::{build_scene, FrameState, Stripe, WallGeometry};
use rns_render::{contact_sheet, Camera, RenderInfo, RenderSettings, Renderer, Scene};

/// The path of frame `k`: `frames/frame_00000.png`, five digits (ffmpeg `frame_%05d.png`).
pub fn frame_path(frames_dir: &Path, k: usize) -> PathBuf {
    frames_dir.join(format!("frame_{k:05}.png"))
}

/// Writes one frame to a file; the default is [`write_frame_png`]. Tests inject failing ones.
pub type FrameWriter = fn(&Path, &RgbaImage) -> Result<(), String>;

/// Settings of the frame pipeline.
pub struct FramePipelineSettings {
    pub render: RenderSettings,
    pub camera: Camera,
    pub frames_dir: PathBuf,
    pub wall: WallGeometry,
    pub floor_z: f64,
    /// Indices of the frames to keep for the contact sheet (see [`keyframe_indices`]).
    pub keyframes: Vec<usize>,
    /// Frames per simulated second (the preview's and the video's timing).
    pub fps: f64,
    /// Write the animated preview here (`preview.gif`).
    pub preview: Option<PathBuf>,
    /// Write the video with ffmpeg.
    pub video: Option<mp4::VideoSettings>,
    /// A line for the user at start (e.g. how to get ffmpeg), printed to stderr when
    /// `announce` is set.
    pub notice: Option<String>,
    pub announce: bool,
    /// How each frame file is written.
    pub writer: FrameWriter,
}

/// The pipeline settings of a rendering run of `config` writing into `out_dir`, for a run of
/// `frames` frames. Fails (before anything starts) when `output.video = "mp4"` and ffmpeg is
/// not on the PATH. `announce`: print the notice (no ffmpeg with `"auto"`) to stderr.
pub fn pipeline_settings(
    config: &SandboxConfig,
    out_dir: &Path,
    wall: WallGeometry,
    floor_z: f64,
    frames: usize,
    announce: bool,
) -> Result<FramePipelineSettings, String> {
    let (render, camera) = config.render.renderer_settings();
    let fps = f64::from(config.render.fps);
    let mp4 = out_dir.join("wipe.mp4");
    let (video, notice) = match (config.output.video, mp4::find_ffmpeg()) {
        (VideoMode::Off, _) => (None, None),
        (_, Some(ffmpeg)) => (Some(mp4::VideoSettings { ffmpeg, path: mp4 }), None),
        (VideoMode::Auto, None) => (None, Some(mp4::not_found_notice(&mp4))),
        (VideoMode::Mp4, None) => {
            return Err(format!(
                "output.video = \"mp4\" needs ffmpeg on the PATH, and there is none; {} or set output.video = \"auto\"",
                mp4::INSTALL_HINT
            ))
        }
    };
    Ok(FramePipelineSettings {
        render,
        camera,
        frames_dir: out_dir.join("frames"),
        wall,
        floor_z,
        keyframes: keyframe_indices(&config.render.contact_sheet_times_of_run(config.simulation.duration), fps, frames),
        fps,
        preview: config.output.preview.then(|| out_dir.join("preview.gif")),
        video,
        notice,
        announce,
        writer: write_frame_png,
    })
}

/// What the pipeline produced.
pub struct FramesWritten {
    pub frames: usize,
    pub keyframes: Vec<(f64, RgbaImage)>,
    pub adapter: String,
}

/// The first failure of any pipeline thread, shared by all of them and the simulation.
#[derive(Default)]
struct Status {
    failed: AtomicBool,
    error: Mutex<Option<String>>,
}

impl Status {
    fn fail(&self, message: String) {
        let mut e = self.error.lock().unwrap_or_else(|p| p.into_inner());
        if e.is_none() {
            *e = Some(message);
        }
        self.failed.store(true, Ordering::SeqCst);
    }

    fn failed(&self) -> bool {
        self.failed.load(Ordering::Relaxed)
    }

    fn error(&self) -> Option<String> {
        if !self.failed() {
            return None;
        }
        self.error.lock().unwrap_or_else(|p| p.into_inner()).clone()
    }
}

/// Records a panic of the thread that holds it (a panicking writer must stop the run too).
struct PanicGuard(Arc<Status>, &'static str);

impl Drop for PanicGuard {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.fail(format!("the {} thread panicked", self.1));
        }
    }
}

/// A rendered frame on its way to the writers; the last writer done with it hands the buffer
/// back to the renderer.
struct Job {
    k: usize,
    image: Arc<RgbaImage>,
}

fn recycle(image: Arc<RgbaImage>, spare: &SyncSender<RgbaImage>) {
    // `into_inner`, not `try_unwrap`: when two writers let go of a frame at the same time,
    // both `try_unwrap`s can fail and the frame is freed instead of reused (then the render
    // thread allocates and page-faults a fresh 1.2 MB image); exactly one `into_inner` wins.
    if let Some(img) = Arc::into_inner(image) {
        // Full (the renderer has enough spares) or gone: just drop it.
        let _ = spare.try_send(img);
    }
}

/// The render thread and its writers.
pub struct FramePipeline {
    tx: Option<SyncSender<FrameState>>,
    render: Option<JoinHandle<Result<FramesWritten, String>>>,
    status: Arc<Status>,
    info: RenderInfo,
}

impl FramePipeline {
    /// Starts the threads; fails at once (before any simulation) if no adapter can be had, the
    /// frames folder cannot be made, or a writer cannot start (the preview file, ffmpeg).
    pub fn start(model: Arc<Model>, settings: FramePipelineSettings) -> Result<FramePipeline, String> {
        std::fs::create_dir_all(&settings.frames_dir)
            .map_err(|e| format!("cannot create {}: {e}", settings.frames_dir.display()))?;
        // Frames of an earlier, longer run would otherwise linger after the new last frame.
        if let Ok(entries) = std::fs::read_dir(&settings.frames_dir) {
            for e in entries.flatten() {
                let name = e.file_name();
                let name = name.to_string_lossy();
                if name.starts_with("frame_") && (name.ends_with(".png") || name.ends_with(".png.partial")) {
                    let _ = std::fs::remove_file(e.path());
                }
            }
        }
        if let (true, Some(notice)) = (settings.announce, &settings.notice) {
            use std::io::Write;
            let _ = writeln!(std::io::stderr(), "{notice}");
        }
        let status = Arc::new(Status::default());
        let (init_tx, init_rx) = sync_channel::<Result<RenderInfo, String>>(1);
        let (tx, rx) = sync_channel::<FrameState>(8);
        let st = Arc::clone(&status);
        let render = std::thread::Builder::new()
            .name("render".into())
            .spawn(move || {
                let _guard = PanicGuard(Arc::clone(&st), "render");
                let r = render_thread(model, settings, rx, init_tx, &st);
                if let Err(e) = &r {
                    st.fail(e.clone());
                }
                r
            })
            .map_err(|e| format!("cannot start the render thread: {e}"))?;
        match init_rx.recv() {
            Ok(Ok(info)) => Ok(FramePipeline { tx: Some(tx), render: Some(render), status, info }),
            Ok(Err(e)) => {
                let _ = render.join();
                Err(e)
            }
            Err(_) => Err(status.error().unwrap_or_else(|| "the render thread stopped before it started".into())),
        }
    }

    /// The adapter in use ("llvmpipe (Vulkan)", ...).
    pub fn adapter(&self) -> &str {
        &self.info.adapter
    }

    /// The adapter, backend and settings of the frames (for `summary.json`).
    pub fn render_info(&self) -> RenderInfo {
        self.info.clone()
    }

    /// The first failure of any pipeline thread, if one failed (cheap: one atomic load when
    /// none did; the simulation calls it every step).
    pub fn failure(&self) -> Option<String> {
        self.status.error()
    }

    /// Queues one frame (blocks only while the renderer is 8 frames behind). Fails at once
    /// with the pipeline's first error once a pipeline thread has failed.
    pub fn send(&self, state: FrameState) -> Result<(), String> {
        if let Some(e) = self.status.error() {
            return Err(e);
        }
        match &self.tx {
            Some(tx) => tx
                .send(state)
                .map_err(|_| self.status.error().unwrap_or_else(|| "the render thread stopped early".to_string())),
            None => Err("pipeline closed".into()),
        }
    }

    /// Waits for every frame to be rendered and written (or, after a failure, for the threads
    /// to stop, which they do at once) and returns the first error of any thread.
    pub fn finish(mut self) -> Result<FramesWritten, String> {
        drop(self.tx.take());
        let joined = self.render.take().map(|h| h.join());
        if let Some(e) = self.status.error() {
            return Err(e);
        }
        match joined {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err("the render thread panicked".into()),
            None => Err("pipeline already finished".into()),
        }
    }
}

/// Spawns a writer thread: `work` is called for every job until it fails; after any failure of
/// the pipeline, jobs are drained without work so that the render thread never blocks.
/// `end` runs once the queue is closed, with `failed` telling whether the pipeline failed.
fn spawn_writer<S: Send + 'static>(
    name: &'static str,
    status: &Arc<Status>,
    spare: &SyncSender<RgbaImage>,
    rx: Arc<Mutex<Receiver<Job>>>,
    mut state: S,
    mut work: impl FnMut(&mut S, &Job) -> Result<(), String> + Send + 'static,
    end: impl FnOnce(S, bool) -> Result<(), String> + Send + 'static,
) -> Result<JoinHandle<()>, String> {
    let status = Arc::clone(status);
    let spare = spare.clone();
    std::thread::Builder::new()
        .name(name.into())
        .spawn(move || {
            let _guard = PanicGuard(Arc::clone(&status), name);
            loop {
                let job = match rx.lock() {
                    Ok(rx) => rx.recv(),
                    Err(_) => {
                        status.fail(format!("the {name} queue is poisoned"));
                        return;
                    }
                };
                let Ok(job) = job else { break };
                if !status.failed() {
                    if let Err(e) = work(&mut state, &job) {
                        status.fail(e);
                    }
                }
                recycle(job.image, &spare);
            }
            if let Err(e) = end(state, status.failed()) {
                status.fail(e);
            }
        })
        .map_err(|e| format!("cannot start the {name} thread: {e}"))
}

/// Sends `job` to a writer's queue; waits while the queue is full, but gives up as soon as the
/// pipeline has failed (a writer that died in a panic no longer drains its queue) or the writer
/// is gone. Its error is in the status already.
fn send_unless_failed(q: &SyncSender<Job>, job: Job, status: &Status) {
    let mut job = job;
    loop {
        match q.try_send(job) {
            Ok(()) => return,
            Err(std::sync::mpsc::TrySendError::Full(j)) => {
                if status.failed() {
                    return;
                }
                job = j;
                std::thread::sleep(std::time::Duration::from_micros(200));
            }
            Err(std::sync::mpsc::TrySendError::Disconnected(_)) => return,
        }
    }
}

fn render_thread(
    model: Arc<Model>,
    s: FramePipelineSettings,
    rx: Receiver<FrameState>,
    init: SyncSender<Result<RenderInfo, String>>,
    status: &Arc<Status>,
) -> Result<FramesWritten, String> {
    // Mesh visuals resolve against the URDF's folder; what cannot be loaded the session has
    // warned about once (`session::load_checked`).
    let mut renderer = match Renderer::with_robot(&s.render, &model, None) {
        Ok(r) => r,
        Err(e) => {
            let _ = init.send(Err(e.to_string()));
            return Err("no renderer".into());
        }
    };
    // Consecutive frames differ only around the robot: redraw that (bit for bit the same frames).
    renderer.set_incremental(true);
    let info = renderer.info();
    let adapter = renderer.adapter_info();

    // Encoded images come back for reuse: a fresh 1.2 MB image per frame costs page faults
    // and zeroing on every frame.
    let (spare_tx, spare_rx) = sync_channel::<RgbaImage>(24);
    // PNG encoders: as many as the machine has cores beyond the simulation and render
    // threads (at least one; their queue is shared).
    let workers = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(2).saturating_sub(1).clamp(1, 4);
    let (png_tx, png_rx) = sync_channel::<Job>(16);
    let png_rx = Arc::new(Mutex::new(png_rx));
    let mut writers: Vec<JoinHandle<()>> = Vec::new();
    let mut queues: Vec<(SyncSender<Job>, usize)> = vec![(png_tx, 1)];
    let started = (|| -> Result<(), String> {
        for i in 0..workers {
            let dir = s.frames_dir.clone();
            let writer = s.writer;
            let name = ["png-0", "png-1", "png-2", "png-3"][i];
            writers.push(spawn_writer(
                name,
                status,
                &spare_tx,
                Arc::clone(&png_rx),
                (),
                move |_, job| writer(&frame_path(&dir, job.k), &job.image),
                |_, _| Ok(()),
            )?);
        }
        if let Some(path) = &s.preview {
            let enc = preview::PreviewWriter::new(path, s.render.width, s.render.height, s.fps)?;
            let every = enc.frame_step();
            let (tx, rx) = sync_channel::<Job>(16);
            writers.push(spawn_writer(
                "preview",
                status,
                &spare_tx,
                Arc::new(Mutex::new(rx)),
                Some(enc),
                |enc, job| enc.as_mut().map_or(Ok(()), |e| e.add(&job.image)),
                // After a failure the frames so far still make a valid, shorter animation.
                |enc, _failed| enc.map_or(Ok(()), |e| e.finish().map(|_| ())),
            )?);
            queues.push((tx, every));
        }
        if let Some(v) = &s.video {
            let writer = mp4::VideoWriter::start(v, s.render.width, s.render.height, s.fps)?;
            let (tx, rx) = sync_channel::<Job>(8);
            writers.push(spawn_writer(
                "video",
                status,
                &spare_tx,
                Arc::new(Mutex::new(rx)),
                Some(writer),
                |w, job| w.as_mut().map_or(Ok(()), |w| w.write(&job.image)),
                |w, failed| w.map_or(Ok(()), |w| w.finish(failed)),
            )?);
            queues.push((tx, 1));
        }
        Ok(())
    })();
    // Only the writers hold the PNG queue's receiver: if they all die, sends fail at once.
    drop(png_rx);
    if let Err(e) = started {
        let _ = init.send(Err(e.clone()));
        drop(queues);
        for h in writers {
            let _ = h.join();
        }
        return Err(e);
    }
    let _ = init.send(Ok(info));

    let mut keyframes: Vec<(f64, RgbaImage)> = Vec::new();
    let mut scene = Scene::default();
    let mut stripe = Stripe::default();
    // Frames go out one behind: frame k is read back and handed to the writers while k + 1
    // renders.
    let mut count = 0usize;
    let mut pending_t: Option<f64> = None;
    let mut submitted = 0usize;
    let mut emit = |img: RgbaImage, t: f64| {
        if s.keyframes.contains(&count) {
            keyframes.push((t, img.clone()));
        }
        let image = Arc::new(img);
        for (q, every) in &queues {
            if count.is_multiple_of(*every) {
                send_unless_failed(q, Job { k: count, image: Arc::clone(&image) }, status);
            }
        }
        drop(image);
        count += 1;
    };
    let (w, h) = (s.render.width, s.render.height);
    let mut failed = false;
    for state in rx {
        if status.failed() {
            failed = true;
            break; // dropping the queue makes the simulation's next send fail at once
        }
        stripe.record(&s.wall, &state);
        build_scene(&model, &s.wall, s.floor_z, &state, &stripe, &mut scene);
        let mut img = spare_rx.try_recv().unwrap_or_else(|_| RgbaImage::new(w, h));
        match renderer.render_pipelined(&scene, &s.camera, &mut img) {
            Ok(previous) => {
                if let (true, Some(t)) = (previous, pending_t) {
                    emit(img, t);
                }
                pending_t = Some(state.t);
                submitted += 1;
            }
            Err(e) => {
                status.fail(format!("rendering frame {submitted} (t = {:.3} s) failed: {e}", state.t));
                failed = true;
                break;
            }
        }
    }
    if let (false, Some(t)) = (failed || status.failed(), pending_t) {
        let mut img = RgbaImage::new(w, h);
        match renderer.finish_pipelined(&mut img) {
            Ok(true) => emit(img, t),
            Ok(false) => {}
            Err(e) => status.fail(format!("reading back frame {} (t = {t:.3} s) failed: {e}", submitted - 1)),
        }
    }
    drop(queues);
    for h in writers {
        let _ = h.join();
    }
    match status.error() {
        Some(e) => Err(e),
        None => Ok(FramesWritten { frames: count, keyframes, adapter }),
    }
}

/// Writes a frame as an RGB PNG (the frames are opaque: no alpha channel, a quarter less to
/// compress) with fast compression (fdeflate, Sub filter: docs/rendering.md), to
/// `<path>.partial` first and renamed when complete, so a frame that exists is whole. Errors
/// name the frame and give the OS error.
pub fn write_frame_png(path: &Path, img: &RgbaImage) -> Result<(), String> {
    use std::io::Write;
    let partial = path.with_extension("png.partial");
    let fail = |e: &dyn std::fmt::Display| {
        let _ = std::fs::remove_file(&partial);
        format!("cannot write {}: {e}", path.display())
    };
    let file = std::fs::File::create(&partial).map_err(|e| fail(&e))?;
    let mut out = std::io::BufWriter::with_capacity(1 << 17, file);
    thread_local! {
        // The RGB copy, one per writer thread, reused from frame to frame.
        static RGB: std::cell::RefCell<Vec<u8>> = const { std::cell::RefCell::new(Vec::new()) };
    }
    RGB.with_borrow_mut(|rgb| {
        rgb.resize(3 * img.as_raw().len() / 4, 0);
        for (o, p) in rgb.chunks_exact_mut(3).zip(img.as_raw().chunks_exact(4)) {
            o.copy_from_slice(&p[..3]);
        }
        encode_png(&mut out, rgb, img.width(), img.height(), image::ExtendedColorType::Rgb8)
    })
    .map_err(|e| fail(&e))?;
    // A BufWriter dropped with data in it swallows the error (disk full): flush explicitly.
    out.flush().map_err(|e| fail(&e))?;
    drop(out);
    std::fs::rename(&partial, path).map_err(|e| fail(&e))
}

fn encode_png(
    out: &mut impl std::io::Write,
    data: &[u8],
    width: u32,
    height: u32,
    color: image::ExtendedColorType,
) -> Result<(), String> {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    use image::ImageEncoder;
    PngEncoder::new_with_quality(out, CompressionType::Fast, FilterType::Sub)
        .write_image(data, width, height, color)
        .map_err(|e| match e {
            image::ImageError::IoError(io) => io.to_string(),
            other => other.to_string(),
        })
}

/// Writes an RGBA PNG with fast compression (the contact sheet; frames use
/// [`write_frame_png`]).
pub fn write_png_fast(path: &Path, img: &RgbaImage) -> Result<(), String> {
    use std::io::Write;
    let file = std::fs::File::create(path).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    let mut out = std::io::BufWriter::new(file);
    encode_png(&mut out, img.as_raw(), img.width(), img.height(), image::ExtendedColorType::Rgba8)
        .and_then(|()| out.flush().map_err(|e| e.to_string()))
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// The frames shown for the requested contact-sheet times: frame `round(t · fps)`, clamped to
/// the last frame of a run of `frames` frames (so a time at the very end of a run whose length is
/// not a whole number of frame periods still gets a tile).
pub fn keyframe_indices(times: &[f64], fps: f64, frames: usize) -> Vec<usize> {
    times.iter().map(|t| ((t * fps).round().max(0.0) as usize).min(frames.saturating_sub(1))).collect()
}

/// Columns of the contact sheet of `n` tiles: all in one row up to 4, else 4 or 3 columns,
/// whichever leaves fewer cells of the last row empty (9 → 3 × 3, 8 → 4 × 2, 6 → 3 × 2, 7 →
/// 4 + 3). A short last row is centred by [`contact_sheet`], so no empty cell shows.
pub fn contact_sheet_columns(n: usize) -> usize {
    if n <= 4 {
        return n.max(1);
    }
    let empty = |c: usize| c * n.div_ceil(c) - n;
    if empty(3) < empty(4) {
        3
    } else {
        4
    }
}

/// Tiles the keyframes into one image (see [`contact_sheet_columns`]).
pub fn write_contact_sheet(path: &Path, keyframes: &[(f64, RgbaImage)]) -> Result<(), String> {
    let sheet = contact_sheet(keyframes, contact_sheet_columns(keyframes.len()));
    write_png_fast(path, &sheet)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contact_sheet_rows_are_balanced() {
        let got: Vec<usize> = (1..=12).map(contact_sheet_columns).collect();
        assert_eq!(got, [1, 2, 3, 4, 3, 3, 4, 4, 3, 4, 4, 4]);
    }
}
