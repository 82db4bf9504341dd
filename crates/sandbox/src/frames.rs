//! The frames of a run: what one frame shows (robot, wall, reaction-force arrow, wiped stripe,
//! CoM on the floor) and the threaded pipeline that renders and encodes them beside the
//! simulation.
//!
//! The simulation thread hands a [`FrameState`] to the render thread every `1/fps` simulated
//! seconds; the render thread builds the [`Scene`], renders it and passes the image to PNG
//! encoder threads. Bounded channels keep memory flat; nothing waits for the PNGs until the run
//! ends.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use image::RgbaImage;
use nalgebra::{Isometry3, Point3, Vector3};
use rns_control::Model;

use crate::render::{
    contact_sheet, robot_instances, Arrow, Camera, FloorMarker, Instance, Polyline, RenderSettings, Renderer, Scene,
    Shape,
};

/// Arrow length per newton of hand force, m/N (3 N → 6 cm).
pub const ARROW_M_PER_N: f64 = 0.02;
/// Push force above which the hand counts as wiping (for the stripe), N.
pub const WIPING_FORCE_N: f64 = 0.05;

/// The wall as drawn: its face plane and extent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallGeometry {
    /// x of the face the hand touches, m.
    pub face_x: f64,
    /// Thickness along +x behind the face, m.
    pub thickness: f64,
    /// Centre of the face (y, z), m.
    pub center_yz: [f64; 2],
    /// Extent (width along y, height along z), m.
    pub size: [f64; 2],
}

/// What the simulation knows at a frame instant.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameState {
    /// Simulated time, s.
    pub t: f64,
    /// World pose of every model body.
    pub body_poses: Vec<Isometry3<f64>>,
    /// Right-hand point (frame `RARMEE`), m.
    pub hand: Vector3<f64>,
    /// Push force of the hand on the wall along +x, N.
    pub push_force: f64,
    /// Centre of mass, m.
    pub com: Vector3<f64>,
}

/// Builds the scene of one frame into `scene` (cleared first). `stripe` is the wiped path so far
/// (hand points while pressing), drawn on the wall face.
pub fn build_scene(
    model: &Model,
    wall: &WallGeometry,
    floor_z: f64,
    state: &FrameState,
    stripe: &[Point3<f32>],
    scene: &mut Scene,
) {
    scene.instances.clear();
    scene.arrows.clear();
    scene.polylines.clear();
    scene.floor_markers.clear();
    scene.floor_height = floor_z as f32;
    let wall_center = Vector3::new(wall.face_x + 0.5 * wall.thickness, wall.center_yz[0], wall.center_yz[1]);
    scene.instances.push(Instance {
        shape: Shape::Box {
            half_extents: nalgebra::Vector3::new(0.5 * wall.thickness, 0.5 * wall.size[0], 0.5 * wall.size[1]).cast(),
        },
        pose: Isometry3::translation(wall_center.x, wall_center.y, wall_center.z).cast(),
        color: [0.78, 0.80, 0.86, 1.0],
    });
    robot_instances(model, &state.body_poses, &mut scene.instances);
    if state.push_force > 1e-3 {
        // The wall's reaction on the hand points along −x: drawn from the hand point towards the
        // robot, so that it stands out of the wall.
        let len = state.push_force * ARROW_M_PER_N;
        scene.arrows.push(Arrow {
            origin: Point3::from(state.hand).cast(),
            vector: Vector3::new(-len, 0.0, 0.0).cast(),
            radius: 0.004,
            color: [0.85, 0.15, 0.1, 1.0],
        });
    }
    if stripe.len() >= 2 {
        scene.polylines.push(Polyline { points: stripe.to_vec(), radius: 0.005, color: [0.1, 0.45, 0.9, 1.0] });
    }
    scene.floor_markers.push(FloorMarker {
        xy: [state.com.x as f32, state.com.y as f32],
        radius: 0.012,
        color: [0.95, 0.75, 0.1, 1.0],
    });
}

/// Where a stripe point lies: on the wall face, a hair in front so it is not hidden by the wall.
pub fn stripe_point(wall: &WallGeometry, hand: &Vector3<f64>) -> Point3<f32> {
    Point3::new((wall.face_x - 0.002) as f32, hand.y as f32, hand.z as f32)
}

/// The path of frame `k`: `frames/frame_00000.png`, five digits (ffmpeg `frame_%05d.png`).
pub fn frame_path(frames_dir: &Path, k: usize) -> PathBuf {
    frames_dir.join(format!("frame_{k:05}.png"))
}

/// Settings of the frame pipeline.
pub struct FramePipelineSettings {
    pub render: RenderSettings,
    pub camera: Camera,
    pub frames_dir: PathBuf,
    pub wall: WallGeometry,
    pub floor_z: f64,
    /// Indices of the frames to keep for the contact sheet (see [`keyframe_indices`]).
    pub keyframes: Vec<usize>,
}

/// What the pipeline produced.
pub struct FramesWritten {
    pub frames: usize,
    pub keyframes: Vec<(f64, RgbaImage)>,
    pub adapter: String,
}

/// The render thread and its PNG encoders.
pub struct FramePipeline {
    tx: Option<SyncSender<FrameState>>,
    render: Option<JoinHandle<Result<FramesWritten, String>>>,
    adapter: String,
}

impl FramePipeline {
    /// Starts the threads; fails at once (before any simulation) if no adapter can be had.
    pub fn start(model: Arc<Model>, settings: FramePipelineSettings) -> Result<FramePipeline, String> {
        std::fs::create_dir_all(&settings.frames_dir)
            .map_err(|e| format!("cannot create {}: {e}", settings.frames_dir.display()))?;
        // Frames of an earlier, longer run would otherwise linger after the new last frame.
        if let Ok(entries) = std::fs::read_dir(&settings.frames_dir) {
            for e in entries.flatten() {
                let name = e.file_name();
                let name = name.to_string_lossy();
                if name.starts_with("frame_") && name.ends_with(".png") {
                    let _ = std::fs::remove_file(e.path());
                }
            }
        }
        let (init_tx, init_rx) = sync_channel::<Result<String, String>>(1);
        let (tx, rx) = sync_channel::<FrameState>(8);
        let render = std::thread::Builder::new()
            .name("render".into())
            .spawn(move || render_thread(model, settings, rx, init_tx))
            .map_err(|e| format!("cannot start the render thread: {e}"))?;
        match init_rx.recv() {
            Ok(Ok(adapter)) => Ok(FramePipeline { tx: Some(tx), render: Some(render), adapter }),
            Ok(Err(e)) => {
                let _ = render.join();
                Err(e)
            }
            Err(_) => Err("the render thread stopped before it started".into()),
        }
    }

    /// The adapter in use ("llvmpipe (Vulkan)", ...).
    pub fn adapter(&self) -> &str {
        &self.adapter
    }

    /// Queues one frame (blocks only when the renderer is 8 frames behind).
    pub fn send(&self, state: FrameState) -> Result<(), String> {
        match &self.tx {
            Some(tx) => tx.send(state).map_err(|_| "the render thread stopped early".to_string()),
            None => Err("pipeline closed".into()),
        }
    }

    /// Waits for every frame to be rendered and written.
    pub fn finish(mut self) -> Result<FramesWritten, String> {
        drop(self.tx.take());
        match self.render.take().map(|h| h.join()) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err("the render thread panicked".into()),
            None => Err("pipeline already finished".into()),
        }
    }
}

fn render_thread(
    model: Arc<Model>,
    s: FramePipelineSettings,
    rx: Receiver<FrameState>,
    init: SyncSender<Result<String, String>>,
) -> Result<FramesWritten, String> {
    let mut renderer = match Renderer::new(&s.render) {
        Ok(r) => r,
        Err(e) => {
            let _ = init.send(Err(e.to_string()));
            return Err("no renderer".into());
        }
    };
    let adapter = renderer.adapter_info();
    let _ = init.send(Ok(adapter.clone()));
    // PNG encoders: as many as the machine has cores beyond the simulation and render threads.
    let workers = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(2).saturating_sub(1).clamp(1, 4);
    let (png_tx, png_rx) = sync_channel::<(PathBuf, RgbaImage)>(16);
    let png_rx = Arc::new(Mutex::new(png_rx));
    // Encoded images come back for reuse: a fresh 1.2 MB image per frame costs page faults
    // and zeroing on every frame.
    let (spare_tx, spare_rx) = sync_channel::<RgbaImage>(16);
    let encoders: Vec<JoinHandle<Result<(), String>>> = (0..workers)
        .map(|i| {
            let rx = Arc::clone(&png_rx);
            let spare = spare_tx.clone();
            std::thread::Builder::new()
                .name(format!("png-{i}"))
                .spawn(move || loop {
                    let job = rx.lock().map_err(|_| "png queue poisoned".to_string())?.recv();
                    match job {
                        Ok((path, img)) => {
                            write_png_fast(&path, &img)?;
                            // Full (the renderer has enough spares) or gone: just drop it.
                            let _ = spare.try_send(img);
                        }
                        Err(_) => return Ok(()),
                    }
                })
                .expect("spawning a PNG encoder thread")
        })
        .collect();
    let mut keyframes: Vec<(f64, RgbaImage)> = Vec::new();
    let mut scene = Scene::default();
    let mut stripe: Vec<Point3<f32>> = Vec::new();
    // Frames go out one behind: frame k is read back and queued for PNG while k + 1 renders.
    let mut count = 0usize;
    let mut pending_t: Option<f64> = None;
    let mut submitted = 0usize;
    let mut error: Option<String> = None;
    let mut emit = |img: RgbaImage, t: f64, error: &mut Option<String>| {
        if s.keyframes.contains(&count) {
            keyframes.push((t, img.clone()));
        }
        if png_tx.send((frame_path(&s.frames_dir, count), img)).is_err() {
            *error = Some("a PNG encoder stopped".into());
        }
        count += 1;
    };
    let (w, h) = (s.render.width, s.render.height);
    for state in rx {
        if error.is_some() {
            continue; // drain so the simulation never blocks on a dead renderer
        }
        if state.push_force > WIPING_FORCE_N {
            stripe.push(stripe_point(&s.wall, &state.hand));
        }
        build_scene(&model, &s.wall, s.floor_z, &state, &stripe, &mut scene);
        let mut img = spare_rx.try_recv().unwrap_or_else(|_| RgbaImage::new(w, h));
        match renderer.render_pipelined(&scene, &s.camera, &mut img) {
            Ok(previous) => {
                if let (true, Some(t)) = (previous, pending_t) {
                    emit(img, t, &mut error);
                }
                pending_t = Some(state.t);
                submitted += 1;
            }
            Err(e) => error = Some(format!("rendering frame {submitted} (t = {:.3} s) failed: {e}", state.t)),
        }
    }
    if let (None, Some(t)) = (&error, pending_t) {
        let mut img = RgbaImage::new(w, h);
        match renderer.finish_pipelined(&mut img) {
            Ok(true) => emit(img, t, &mut error),
            Ok(false) => {}
            Err(e) => {
                let k = submitted - 1;
                error = Some(format!("reading back frame {k} (t = {t:.3} s) failed: {e}"));
            }
        }
    }
    drop(png_tx);
    for h in encoders {
        match h.join() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => error = error.or(Some(e)),
            Err(_) => error = error.or(Some("a PNG encoder panicked".into())),
        }
    }
    match error {
        Some(e) => Err(e),
        None => Ok(FramesWritten { frames: count, keyframes, adapter }),
    }
}

/// Writes an RGBA PNG with fast compression: frames are many and large, and the default level
/// costs about three times the time of rendering one.
pub fn write_png_fast(path: &Path, img: &RgbaImage) -> Result<(), String> {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    use image::ImageEncoder;
    let file = std::fs::File::create(path).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    let encoder = PngEncoder::new_with_quality(std::io::BufWriter::new(file), CompressionType::Fast, FilterType::Sub);
    encoder
        .write_image(img.as_raw(), img.width(), img.height(), image::ExtendedColorType::Rgba8)
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// The frames shown for the requested contact-sheet times: frame `round(t · fps)`, clamped to
/// the last frame of a run of `frames` frames (so a time at the very end of a run whose length is
/// not a whole number of frame periods still gets a tile).
pub fn keyframe_indices(times: &[f64], fps: f64, frames: usize) -> Vec<usize> {
    times.iter().map(|t| ((t * fps).round().max(0.0) as usize).min(frames.saturating_sub(1))).collect()
}

/// Tiles the keyframes into one image, four per row.
pub fn write_contact_sheet(path: &Path, keyframes: &[(f64, RgbaImage)]) -> Result<(), String> {
    let sheet = contact_sheet(keyframes, keyframes.len().clamp(1, 4));
    write_png_fast(path, &sheet)
}
