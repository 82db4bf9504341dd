//! `preview.gif`: a small animation of the rendered frames, made while they are rendered.
//!
//! GIF because it is the one animated format that every browser, chat client, README renderer
//! and image viewer plays without a plug-in or a system package (APNG and WebP animations do
//! not play in several chat clients and desktop viewers; see docs/rendering.md for the measured
//! comparison). Its limits are handled so that the preview stays faithful and small:
//!
//! * **Size and rate**: frames are box-filtered down by an integer factor to at most 400 px wide
//!   (640×480 → 320×240) and every `round(fps / 15)`-th frame is kept (30 → 15 frames/s), with
//!   delays in whole centiseconds that add up to the simulated time (7, 6, 7, …); the last
//!   frame is held for a second before the loop restarts.
//! * **256 colours**: one global palette, learned (NeuQuant) from the first frame plus ramps of
//!   the annotation colours that appear later (reaction arrow, stripe, CoM marker), and an
//!   ordered (4×4 Bayer) dither. Ordered dithering depends only on the pixel and its position,
//!   so the static background gets the same indices in every frame.
//! * **Only what changed**: each frame after the first is the bounding box of the pixels whose
//!   index changed, unchanged pixels inside it transparent (they keep the previous frame).
//!
//! The shipped 12 s run gives about 0.3 MB (181 frames of 320×240) and costs about 0.3 s of
//! CPU in all.

use std::borrow::Cow;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use image::RgbaImage;

/// Widest preview frame, px.
pub const MAX_WIDTH: u32 = 400;
/// Target frame rate of the preview, frames/s.
pub const TARGET_FPS: f64 = 15.0;
/// How long the last frame is held before the animation loops, s.
pub const HOLD_LAST_S: f64 = 1.0;
/// Palette index of "unchanged" (transparent) pixels.
const TRANSPARENT: u8 = 255;
/// Colours learned for the palette (the remaining index is the transparent one).
const LEARNED: usize = 255;

/// Integer downscale factor for frames `width` wide.
pub fn scale_factor(width: u32) -> u32 {
    width.div_ceil(MAX_WIDTH).max(1)
}

/// Every how many rendered frames one goes into the preview, at `fps` rendered frames/s.
pub fn frame_step(fps: f64) -> usize {
    (fps / TARGET_FPS).round().max(1.0) as usize
}

/// Box-filters an RGBA image down by `k` (sRGB values averaged) into packed RGB, `out` reused.
/// Edge pixels that do not fill a whole block are dropped (640 / 3 → 213 px).
pub fn downscale_rgb(img: &RgbaImage, k: u32, out: &mut Vec<u8>) -> (u32, u32) {
    let (w, h) = (img.width() / k, img.height() / k);
    out.clear();
    out.reserve(3 * (w * h) as usize);
    let raw = img.as_raw();
    let stride = 4 * img.width() as usize;
    if k == 2 {
        downscale_by_2(raw, stride, w, h, out);
    } else {
        downscale_box(raw, stride, k, w, h, out);
    }
    (w, h)
}

/// [`downscale_box`] for `k = 2` (the shipped 640 → 320), two rows at a time.
fn downscale_by_2(raw: &[u8], stride: usize, w: u32, h: u32, out: &mut Vec<u8>) {
    for y in 0..h as usize {
        let (top, bottom) = (&raw[2 * y * stride..][..8 * w as usize], &raw[(2 * y + 1) * stride..][..8 * w as usize]);
        for (a, b) in top.chunks_exact(8).zip(bottom.chunks_exact(8)) {
            let s = |c: usize| {
                let sum = u32::from(a[c]) + u32::from(a[c + 4]) + u32::from(b[c]) + u32::from(b[c + 4]);
                ((sum + 2) / 4) as u8
            };
            out.extend_from_slice(&[s(0), s(1), s(2)]);
        }
    }
}

/// Means of the `k × k` blocks of the RGBA rows `raw` (`stride` bytes apart), `w × h` of them.
fn downscale_box(raw: &[u8], stride: usize, k: u32, w: u32, h: u32, out: &mut Vec<u8>) {
    let n = k * k;
    for y in 0..h as usize {
        for x in 0..w as usize {
            let mut sum = [0u32; 3];
            for dy in 0..k as usize {
                let row = &raw[(y * k as usize + dy) * stride..];
                for dx in 0..k as usize {
                    let p = &row[4 * (x * k as usize + dx)..];
                    sum[0] += u32::from(p[0]);
                    sum[1] += u32::from(p[1]);
                    sum[2] += u32::from(p[2]);
                }
            }
            out.extend(sum.map(|s| ((s + n / 2) / n) as u8));
        }
    }
}

/// 4×4 Bayer matrix, values 0..15.
const BAYER: [[u8; 4]; 4] = [[0, 8, 2, 10], [12, 4, 14, 6], [3, 11, 1, 9], [15, 7, 13, 5]];
/// Amplitude of the dither, in 8-bit levels (about the spacing of the palette's colours in the
/// smooth gradients of sky and floor).
const DITHER: f32 = 10.0;

/// The palette and a 15-bit colour → index cache.
struct Palette {
    rgb: Vec<u8>,
    lut: Vec<u8>,
    known: Vec<bool>,
    /// Dithered level of each (4×4 Bayer cell, 8-bit level): 16 rows of 256.
    dithered: Vec<u8>,
}

impl Palette {
    /// Learns the palette from `rgb` (packed) plus shade ramps of `extra` colours.
    fn learn(rgb: &[u8], extra: &[[f32; 3]]) -> Palette {
        let mut sample: Vec<u8> = Vec::with_capacity(rgb.len() / 3 * 4 + 4096);
        for p in rgb.chunks_exact(3) {
            sample.extend_from_slice(&[p[0], p[1], p[2], 255]);
        }
        // Each annotation colour as lit and shaded surfaces show it, enough pixels of each that
        // NeuQuant gives it palette entries although the first frame hardly shows it.
        let per = (rgb.len() / 3 / 150).max(64);
        for c in extra {
            for shade in [0.35f32, 0.5, 0.65, 0.8, 0.95, 1.1] {
                let v = c.map(|x| (x * shade * 255.0).clamp(0.0, 255.0) as u8);
                for _ in 0..per {
                    sample.extend_from_slice(&[v[0], v[1], v[2], 255]);
                }
            }
        }
        let nq = color_quant::NeuQuant::new(10, LEARNED, &sample);
        let mut rgb: Vec<u8> = nq.color_map_rgb();
        rgb.resize(3 * 256, 0);
        Palette { rgb, lut: vec![0; 1 << 15], known: vec![false; 1 << 15], dithered: Vec::new() }
    }

    /// The nearest palette entry (never the transparent one) of a 5-bit-per-channel colour.
    fn index(&mut self, r: u8, g: u8, b: u8) -> u8 {
        let key = (usize::from(r >> 3) << 10) | (usize::from(g >> 3) << 5) | usize::from(b >> 3);
        if !self.known[key] {
            // Centre of the 5-bit cell.
            let c = [(r & !7) | 4, (g & !7) | 4, (b & !7) | 4].map(i32::from);
            let mut best = (i32::MAX, 0u8);
            for (i, p) in self.rgb.chunks_exact(3).take(LEARNED).enumerate() {
                let d: i32 = (0..3).map(|k| (i32::from(p[k]) - c[k]).pow(2)).sum();
                if d < best.0 {
                    best = (d, i as u8);
                }
            }
            self.lut[key] = best.1;
            self.known[key] = true;
        }
        self.lut[key]
    }

    /// Palette indices of a packed RGB image, ordered-dithered.
    fn map(&mut self, rgb: &[u8], width: u32, out: &mut Vec<u8>) {
        out.clear();
        let w = width as usize;
        if self.dithered.is_empty() {
            // Every (Bayer cell, level) pair: the float dither once, not per pixel.
            self.dithered = (0..16 * 256)
                .map(|i| {
                    let (cell, c) = (i / 256, (i % 256) as f32);
                    let d = (f32::from(BAYER[cell / 4][cell % 4]) + 0.5) / 16.0 - 0.5;
                    (c + d * DITHER).round().clamp(0.0, 255.0) as u8
                })
                .collect();
        }
        for (y, row) in rgb.chunks_exact(3 * w).enumerate() {
            for (x, p) in row.chunks_exact(3).enumerate() {
                let table = &self.dithered[256 * (4 * (y & 3) + (x & 3))..][..256];
                let v = |c: u8| table[usize::from(c)];
                let idx = self.index(v(p[0]), v(p[1]), v(p[2]));
                out.push(idx);
            }
        }
    }
}

/// Streams the preview to its file, one rendered frame at a time.
pub struct PreviewWriter {
    path: PathBuf,
    encoder: Option<gif::Encoder<BufWriter<File>>>,
    palette: Option<Palette>,
    k: u32,
    fps: f64,
    step: usize,
    size: (u32, u32),
    rgb: Vec<u8>,
    current: Vec<u8>,
    previous: Vec<u8>,
    patch: Vec<u8>,
    /// The frame waiting for its delay (known when the next one comes): indices, rectangle.
    pending: Option<(Vec<u8>, [u16; 4])>,
    /// Preview frames so far (written or pending).
    frames: usize,
}

/// What [`PreviewWriter::finish`] wrote.
#[derive(Clone, Debug, PartialEq)]
pub struct PreviewStats {
    pub path: PathBuf,
    pub frames: usize,
    pub width: u32,
    pub height: u32,
    pub bytes: u64,
}

impl PreviewWriter {
    /// A preview of frames `width × height` rendered at `fps`, written to `path` (created now,
    /// so a folder that cannot take it fails before the run).
    pub fn new(path: &Path, width: u32, height: u32, fps: f64) -> Result<PreviewWriter, String> {
        let k = scale_factor(width);
        let size = (width / k, height / k);
        if size.0 == 0 || size.1 == 0 || size.0 > u32::from(u16::MAX) || size.1 > u32::from(u16::MAX) {
            return Err(format!("cannot write {}: frames of {width}×{height} px", path.display()));
        }
        let file = File::create(path).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        // The encoder starts with the first frame (it needs the palette).
        let _ = file;
        Ok(PreviewWriter {
            path: path.to_path_buf(),
            encoder: None,
            palette: None,
            k,
            fps,
            step: frame_step(fps),
            size,
            rgb: Vec::new(),
            current: Vec::new(),
            previous: Vec::new(),
            patch: Vec::new(),
            pending: None,
            frames: 0,
        })
    }

    /// Every how many rendered frames [`PreviewWriter::add`] expects one.
    pub fn frame_step(&self) -> usize {
        self.step
    }

    fn err(&self, e: impl std::fmt::Display) -> String {
        format!("cannot write {}: {e}", self.path.display())
    }

    /// Delay of preview frame `i` (centiseconds), so that the delays add up to the frames'
    /// times.
    fn delay(&self, i: usize) -> u16 {
        let at = |j: usize| (100.0 * (j * self.step) as f64 / self.fps).round();
        (at(i + 1) - at(i)).clamp(1.0, f64::from(u16::MAX)) as u16
    }

    fn write_pending(&mut self, delay: u16) -> Result<(), String> {
        let Some((indices, [left, top, width, height])) = self.pending.take() else { return Ok(()) };
        let frame = gif::Frame {
            delay,
            dispose: gif::DisposalMethod::Keep,
            transparent: Some(TRANSPARENT),
            left,
            top,
            width,
            height,
            buffer: Cow::Borrowed(&indices),
            ..gif::Frame::default()
        };
        let r = match &mut self.encoder {
            Some(e) => e.write_frame(&frame).map_err(|e| e.to_string()),
            None => Ok(()),
        };
        self.patch = indices;
        r.map_err(|e| self.err(e))
    }

    /// Adds one rendered frame (the caller passes every [`PreviewWriter::frame_step`]-th).
    pub fn add(&mut self, frame: &RgbaImage) -> Result<(), String> {
        let (w, h) = downscale_rgb(frame, self.k, &mut self.rgb);
        if (w, h) != self.size {
            return Err(self.err(format!(
                "frame of {}×{} px, expected the first frame's size",
                frame.width(),
                frame.height()
            )));
        }
        if self.palette.is_none() {
            let colours: Vec<[f32; 3]> =
                [crate::overlay::ARROW_COLOR, crate::overlay::STRIPE_COLOR, crate::overlay::COM_MARKER_COLOR]
                    .iter()
                    .map(|c| [c[0], c[1], c[2]])
                    .collect();
            let palette = Palette::learn(&self.rgb, &colours);
            let file = File::create(&self.path).map_err(|e| self.err(e))?;
            let mut enc = gif::Encoder::new(BufWriter::with_capacity(1 << 16, file), w as u16, h as u16, &palette.rgb)
                .map_err(|e| self.err(e))?;
            enc.set_repeat(gif::Repeat::Infinite).map_err(|e| self.err(e))?;
            self.encoder = Some(enc);
            self.palette = Some(palette);
        }
        let mut current = std::mem::take(&mut self.current);
        if let Some(p) = &mut self.palette {
            p.map(&self.rgb, w, &mut current);
        }
        // The rectangle of changed indices (all of it for the first frame).
        let (mut x0, mut y0, mut x1, mut y1) = (w, h, 0u32, 0u32);
        if self.previous.len() == current.len() {
            for y in 0..h {
                let row = (y * w) as usize..((y + 1) * w) as usize;
                let (a, b) = (&self.previous[row.clone()], &current[row]);
                if a == b {
                    continue;
                }
                let first = a.iter().zip(b).position(|(p, q)| p != q).unwrap_or(0) as u32;
                let last = w - 1 - a.iter().rev().zip(b.iter().rev()).position(|(p, q)| p != q).unwrap_or(0) as u32;
                x0 = x0.min(first);
                x1 = x1.max(last);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        } else {
            (x0, y0, x1, y1) = (0, 0, w - 1, h - 1);
        }
        let mut patch = std::mem::take(&mut self.patch);
        patch.clear();
        let rect = if x0 > x1 {
            // Nothing changed: one transparent pixel keeps the timing.
            patch.push(TRANSPARENT);
            [0, 0, 1, 1]
        } else {
            let first = self.previous.len() != current.len();
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let i = (y * w + x) as usize;
                    let c = current[i];
                    patch.push(if !first && self.previous[i] == c { TRANSPARENT } else { c });
                }
            }
            [x0 as u16, y0 as u16, (x1 - x0 + 1) as u16, (y1 - y0 + 1) as u16]
        };
        let delay = self.delay(self.frames.saturating_sub(1));
        self.write_pending(delay)?;
        self.pending = Some((patch, rect));
        self.previous = current;
        self.frames += 1;
        Ok(())
    }

    /// Writes the last frame (held [`HOLD_LAST_S`] longer) and the file's end. A preview with
    /// no frame writes no file.
    pub fn finish(mut self) -> Result<PreviewStats, String> {
        if self.frames == 0 {
            let _ = std::fs::remove_file(&self.path);
            return Ok(PreviewStats { path: self.path.clone(), frames: 0, width: 0, height: 0, bytes: 0 });
        }
        let last = self.delay(self.frames - 1).saturating_add((100.0 * HOLD_LAST_S) as u16);
        self.write_pending(last)?;
        let enc = self.encoder.take().ok_or_else(|| self.err("no encoder"))?;
        let mut out = enc.into_inner().map_err(|e| self.err(e))?;
        std::io::Write::flush(&mut out).map_err(|e| self.err(e))?;
        drop(out);
        let bytes = std::fs::metadata(&self.path).map(|m| m.len()).unwrap_or(0);
        Ok(PreviewStats {
            path: self.path.clone(),
            frames: self.frames,
            width: self.size.0,
            height: self.size.1,
            bytes,
        })
    }
}

/// The frames of a GIF as full RGBA canvases (each frame drawn over the previous one, honouring
/// transparency; every file this module writes uses "keep" disposal). For tests and tools.
pub fn decode_frames(path: &Path) -> Result<(Vec<RgbaImage>, Vec<u16>), String> {
    let file = File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::Indexed);
    let mut d = opts.read_info(file).map_err(|e| format!("{}: {e}", path.display()))?;
    let (w, h) = (u32::from(d.width()), u32::from(d.height()));
    let global = d.global_palette().map(<[u8]>::to_vec).unwrap_or_default();
    let mut canvas = RgbaImage::new(w, h);
    let mut frames = Vec::new();
    let mut delays = Vec::new();
    while let Some(f) = d.read_next_frame().map_err(|e| format!("{}: {e}", path.display()))? {
        let pal = f.palette.as_deref().unwrap_or(&global);
        for y in 0..u32::from(f.height) {
            for x in 0..u32::from(f.width) {
                let i = f.buffer[(y * u32::from(f.width) + x) as usize];
                if Some(i) == f.transparent {
                    continue;
                }
                let c = &pal[3 * usize::from(i)..3 * usize::from(i) + 3];
                canvas.put_pixel(u32::from(f.left) + x, u32::from(f.top) + y, image::Rgba([c[0], c[1], c[2], 255]));
            }
        }
        frames.push(canvas.clone());
        delays.push(f.delay);
    }
    Ok((frames, delays))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(w: u32, h: u32, box_x: u32) -> RgbaImage {
        RgbaImage::from_fn(w, h, |x, y| {
            if (box_x..box_x + 20).contains(&x) && (20..40).contains(&y) {
                image::Rgba([220, 40, 30, 255])
            } else {
                // A sky-like gradient.
                image::Rgba([(100 + y / 3) as u8, (140 + y / 4) as u8, 230, 255])
            }
        })
    }

    #[test]
    fn frames_delays_and_size_round_trip() {
        let dir = std::env::temp_dir().join(format!("sandbox_preview_unit_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("p.gif");
        let mut p = PreviewWriter::new(&path, 160, 120, 30.0).unwrap();
        assert_eq!(p.frame_step(), 2);
        for i in 0..7 {
            p.add(&frame(160, 120, 10 + 5 * i)).unwrap();
        }
        p.add(&frame(160, 120, 40)).unwrap(); // same as the previous frame: a 1×1 patch
        let stats = p.finish().unwrap();
        assert_eq!((stats.frames, stats.width, stats.height), (8, 160, 120));
        let (frames, delays) = decode_frames(&path).unwrap();
        assert_eq!(frames.len(), 8);
        // 15 frames/s: frame i shows at round(100 i / 15) cs, so 7, 6, 7, 7, 6, …; the last one
        // is held a second longer.
        assert_eq!(delays, [7, 6, 7, 7, 6, 7, 7, 100 + 6]);
        // The last frame shows the box where the last rendered frame has it, in its colour.
        let last = &frames[7];
        let p = last.get_pixel(50, 30).0;
        assert!(p[0] > 180 && p[1] < 90, "box pixel {p:?}");
        let bg = last.get_pixel(5, 100).0;
        let want = frame(160, 120, 40).get_pixel(5, 100).0;
        for c in 0..3 {
            assert!((i32::from(bg[c]) - i32::from(want[c])).abs() <= 14, "background {bg:?} vs {want:?}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn downscale_averages_blocks() {
        let img = RgbaImage::from_fn(4, 2, |x, _| image::Rgba([if x < 2 { 0 } else { 200 }, 10, 20, 255]));
        let mut out = Vec::new();
        assert_eq!(downscale_rgb(&img, 2, &mut out), (2, 1));
        assert_eq!(out, [0, 10, 20, 200, 10, 20]);
        assert_eq!(scale_factor(640), 2);
        assert_eq!(scale_factor(160), 1);
        assert_eq!(scale_factor(1920), 5);
        // The fast path for k = 2 gives the general one's means, odd sizes included.
        let mut state = 12345u32;
        let img = RgbaImage::from_fn(641, 481, |_, _| {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            image::Rgba((state >> 8).to_le_bytes())
        });
        let (mut fast, mut general) = (Vec::new(), Vec::new());
        let (w, h) = downscale_rgb(&img, 2, &mut fast);
        downscale_box(img.as_raw(), 4 * 641, 2, w, h, &mut general);
        assert_eq!((w, h), (320, 240));
        assert_eq!(fast, general);
    }
}
