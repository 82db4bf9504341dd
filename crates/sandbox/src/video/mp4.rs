//! `wipe.mp4` through `ffmpeg`: the frames are piped to it raw while they are rendered, so the
//! video is ready when the run ends (H.264, yuv420p, full size padded to even dimensions,
//! `+faststart` so browsers start playing before the download ends). The frames go in as
//! yuv420p, converted here ([`rgba_to_yuv420p`]): a third of the bytes through the pipe, and
//! cheaper than ffmpeg's own conversion (measured in a shipped run: 0.85 ms a frame here,
//! 1.2 ms in libswscale, 640×480).

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use image::RgbaImage;

/// How to get ffmpeg, for the messages.
pub const INSTALL_HINT: &str = "install it (apt-get install ffmpeg, brew install ffmpeg, winget install ffmpeg)";

/// Where and with what the video is written.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VideoSettings {
    /// The ffmpeg executable.
    pub ffmpeg: PathBuf,
    /// The video file.
    pub path: PathBuf,
}

/// `ffmpeg` on the PATH, if any.
pub fn find_ffmpeg() -> Option<PathBuf> {
    let name = if cfg!(windows) { "ffmpeg.exe" } else { "ffmpeg" };
    std::env::split_paths(&std::env::var_os("PATH")?).map(|d| d.join(name)).find(|p| is_executable(p))
}

fn is_executable(p: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        p.metadata().is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
    }
    #[cfg(not(unix))]
    {
        p.is_file()
    }
}

/// The one line printed when `output.video = "auto"` and there is no ffmpeg.
pub fn not_found_notice(mp4: &Path) -> String {
    format!(
        "note: {} not written: ffmpeg is not on the PATH; {INSTALL_HINT} to get it, or set output.video = \"off\"",
        mp4.display()
    )
}

/// A running ffmpeg that encodes the frames written to it.
///
/// Every wait on ffmpeg is bounded: the frames go to its stdin through a feeder thread, and a
/// frame it does not take within [`stall_limit`] (an encoder that stopped reading), or a Ctrl-C
/// while waiting, stops it with a message naming it; its messages are read by another thread and
/// waited for at most 2 s.
pub struct VideoWriter {
    child: Child,
    /// Frames to the feeder thread (at most two in flight), and their buffers back.
    frames: Option<std::sync::mpsc::SyncSender<Vec<u8>>>,
    buffers: std::sync::mpsc::Receiver<Vec<u8>>,
    /// The feeder's write error, if it had one.
    feeder: Option<std::thread::JoinHandle<Option<String>>>,
    stderr: Option<std::sync::mpsc::Receiver<String>>,
    path: PathBuf,
    size: (u32, u32),
    /// Buffers made so far (two at most).
    made: usize,
}

/// How long a frame may wait for ffmpeg to take it (20 s; the environment variable
/// `SANDBOX_FFMPEG_STALL_LIMIT_S` sets another number of seconds, for tests).
pub fn stall_limit() -> Duration {
    let s = std::env::var("SANDBOX_FFMPEG_STALL_LIMIT_S").ok().and_then(|v| v.parse::<f64>().ok());
    Duration::from_secs_f64(s.filter(|s| s.is_finite() && *s > 0.0).unwrap_or(20.0))
}

/// `yuv` ← the RGBA8 (sRGB) image `rgba` of `width × height` as planar yuv420p of the even size
/// `(width + 1) & !1 × (height + 1) & !1`, padded with black: ITU-R BT.601 in limited range
/// (Y 16–235, Cb/Cr 16–240; what ffmpeg assumes for a video without colour tags and what it
/// converts RGB to by default), chroma the mean of each 2×2 block. Integer arithmetic with the
/// usual 8-bit coefficients (the same as libswscale's to within one level).
pub fn rgba_to_yuv420p(rgba: &[u8], width: usize, height: usize, yuv: &mut Vec<u8>) {
    assert_eq!(rgba.len(), 4 * width * height, "frame size");
    let (w2, h2) = ((width + 1) & !1, (height + 1) & !1);
    let (cw, ch) = (w2 / 2, h2 / 2);
    yuv.clear();
    // Black: Y 16, Cb = Cr = 128 (the padding).
    yuv.resize(w2 * h2, 16);
    yuv.resize(w2 * h2 + 2 * cw * ch, 128);
    let (luma, chroma) = yuv.split_at_mut(w2 * h2);
    let (cb, cr) = chroma.split_at_mut(cw * ch);
    let y_of = |p: &[u8]| {
        let (r, g, b) = (i32::from(p[0]), i32::from(p[1]), i32::from(p[2]));
        (((66 * r + 129 * g + 25 * b + 128) >> 8) + 16) as u8
    };
    // (r, g, b) sums of `n` pixels → Cb, Cr of their mean.
    let chroma_of = |(r, g, b): (i32, i32, i32), n: i32| {
        let mean = |v: i32| if n == 4 { (v + 2) >> 2 } else { (v + n / 2) / n };
        let (r, g, b) = (mean(r), mean(g), mean(b));
        (
            (((-38 * r - 74 * g + 112 * b + 128) >> 8) + 128) as u8,
            (((112 * r - 94 * g - 18 * b + 128) >> 8) + 128) as u8,
        )
    };
    let sum = |a: (i32, i32, i32), p: &[u8]| (a.0 + i32::from(p[0]), a.1 + i32::from(p[1]), a.2 + i32::from(p[2]));
    for (y, row) in rgba.chunks_exact(4 * width).enumerate() {
        for (o, p) in luma[y * w2..y * w2 + width].iter_mut().zip(row.chunks_exact(4)) {
            *o = y_of(p);
        }
    }
    // Chroma block by block: two rows at a time, two pixels at a time; a last odd row or column
    // makes blocks of two pixels (one at the corner).
    for cy in 0..height.div_ceil(2) {
        let top = &rgba[4 * 2 * cy * width..][..4 * width];
        let bottom = (2 * cy + 1 < height).then(|| &rgba[4 * (2 * cy + 1) * width..][..4 * width]);
        let (cb_row, cr_row) = (&mut cb[cy * cw..][..cw], &mut cr[cy * cw..][..cw]);
        // Whole 2×2 blocks first, without the edge cases (the loop the compiler vectorises).
        let whole = if bottom.is_some() { width / 2 } else { 0 };
        if let Some(bottom) = bottom {
            let blocks = top.chunks_exact(8).zip(bottom.chunks_exact(8));
            for ((cb, cr), (a, b)) in cb_row.iter_mut().zip(cr_row.iter_mut()).zip(blocks) {
                let s = |c: usize| i32::from(a[c]) + i32::from(a[c + 4]) + i32::from(b[c]) + i32::from(b[c + 4]);
                (*cb, *cr) = chroma_of((s(0), s(1), s(2)), 4);
            }
        }
        for cx in whole..width.div_ceil(2) {
            let x1 = (2 * cx + 1 < width).then_some(2 * cx + 1);
            let mut acc = sum((0, 0, 0), &top[8 * cx..]);
            let mut n = 1;
            if let Some(x1) = x1 {
                acc = sum(acc, &top[4 * x1..]);
                n += 1;
            }
            if let Some(bottom) = bottom {
                acc = sum(acc, &bottom[8 * cx..]);
                n += 1;
                if let Some(x1) = x1 {
                    acc = sum(acc, &bottom[4 * x1..]);
                    n += 1;
                }
            }
            (cb_row[cx], cr_row[cx]) = chroma_of(acc, n);
        }
    }
}

impl VideoWriter {
    /// Starts ffmpeg for frames of `width × height` at `fps` frames per second.
    pub fn start(v: &VideoSettings, width: u32, height: u32, fps: f64) -> Result<VideoWriter, String> {
        // H.264 needs even dimensions for 4:2:0 chroma: `rgba_to_yuv420p` pads by one pixel
        // where odd.
        let (w2, h2) = ((width + 1) & !1, (height + 1) & !1);
        // Encoder threads: the cores the simulation and the render thread leave (at least one).
        // x264's default (1.5 per core) on a 2-core machine that the frames already keep busy
        // spends 0.3 s of system time synchronising its threads over the shipped run, a fifth
        // of its CPU time; one thread encodes those 361 frames in 1.1 s, well within the run.
        let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
        let threads = cores.saturating_sub(2).max(1).to_string();
        let mut child = Command::new(&v.ffmpeg)
            .args(["-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo", "-pixel_format", "yuv420p"])
            .args(["-video_size", &format!("{w2}x{h2}"), "-framerate", &format!("{fps}"), "-i", "pipe:0"])
            .args(["-c:v", "libx264", "-preset", "veryfast", "-crf", "20", "-threads", &threads])
            .args(["-pix_fmt", "yuv420p", "-movflags", "+faststart"])
            .arg(&v.path)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| format!("cannot start {} for {}: {e}", v.ffmpeg.display(), v.path.display()))?;
        let stdin = child.stdin.take();
        // Read ffmpeg's messages as they come, so a chatty ffmpeg never blocks on a full pipe.
        let stderr = child.stderr.take().map(|mut s| {
            let (tx, rx) = std::sync::mpsc::channel();
            std::thread::spawn(move || {
                let mut text = String::new();
                let _ = s.read_to_string(&mut text);
                let _ = tx.send(text);
            });
            rx
        });
        let (frames, to_feed) = std::sync::mpsc::sync_channel::<Vec<u8>>(1);
        let (give_back, buffers) = std::sync::mpsc::channel::<Vec<u8>>();
        let feeder = stdin.map(|mut stdin| {
            std::thread::spawn(move || {
                for buf in to_feed {
                    if let Err(e) = stdin.write_all(&buf) {
                        return Some(e.to_string());
                    }
                    let _ = give_back.send(buf);
                }
                None // the stream is closed: stdin is dropped here, ffmpeg sees its end
            })
        });
        Ok(VideoWriter {
            child,
            frames: Some(frames),
            buffers,
            feeder,
            stderr,
            path: v.path.clone(),
            size: (width, height),
            made: 0,
        })
    }

    fn failed(&mut self, what: &str) -> String {
        drop(self.frames.take());
        let _ = self.child.kill();
        let _ = self.child.wait();
        let said = self.stderr.take().and_then(|r| r.recv_timeout(Duration::from_secs(2)).ok()).unwrap_or_default();
        let said = said.trim();
        let tail: String = said.chars().rev().take(600).collect::<Vec<_>>().into_iter().rev().collect();
        format!(
            "ffmpeg failed writing {}: {what}{}{tail}",
            self.path.display(),
            if tail.is_empty() { "" } else { ": " }
        )
    }

    /// The feeder's error once it ended early.
    fn feeder_error(&mut self) -> String {
        self.feeder.take().and_then(|h| h.join().ok().flatten()).unwrap_or_else(|| "its input closed".into())
    }

    /// Sends one frame (waits at most [`stall_limit`] for ffmpeg to take the one before).
    pub fn write(&mut self, img: &RgbaImage) -> Result<(), String> {
        if img.dimensions() != self.size {
            return Err(format!(
                "{}: frame of {:?} px, expected {:?}",
                self.path.display(),
                img.dimensions(),
                self.size
            ));
        }
        let (w, h) = self.size;
        let start = Instant::now();
        // A buffer: a new one for the first two frames, then one the feeder has written.
        let mut yuv = if self.made < 2 {
            self.made += 1;
            Vec::new()
        } else {
            loop {
                match self.buffers.recv_timeout(Duration::from_millis(50)) {
                    Ok(b) => break b,
                    Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                        let e = self.feeder_error();
                        return Err(self.failed(&e));
                    }
                    Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                        if let Some(e) = self.stalled(start) {
                            return Err(e);
                        }
                    }
                }
            }
        };
        rgba_to_yuv420p(img.as_raw(), w as usize, h as usize, &mut yuv);
        let Some(frames) = self.frames.clone() else { return Ok(()) };
        let mut pending = yuv;
        loop {
            match frames.try_send(pending) {
                Ok(()) => return Ok(()),
                Err(std::sync::mpsc::TrySendError::Disconnected(_)) => {
                    let e = self.feeder_error();
                    return Err(self.failed(&e));
                }
                Err(std::sync::mpsc::TrySendError::Full(b)) => {
                    pending = b;
                    if let Some(e) = self.stalled(start) {
                        return Err(e);
                    }
                    std::thread::sleep(Duration::from_millis(2));
                }
            }
        }
    }

    /// The error to stop with while waiting for ffmpeg since `start`: stalled, or Ctrl-C.
    fn stalled(&mut self, start: Instant) -> Option<String> {
        if crate::interrupt::interrupted() {
            return Some(
                self.failed("interrupted (Ctrl-C or SIGTERM) while waiting for it to take a frame; stopped it"),
            );
        }
        let limit = stall_limit();
        if start.elapsed() > limit {
            let what =
                format!("it stopped reading its input (no frame taken for {} s); stopped it", limit.as_secs_f64());
            return Some(self.failed(&what));
        }
        None
    }

    /// Closes the stream and waits for ffmpeg to finish the file (at most 30 s; after a
    /// failure of the pipeline at most 5 s, for the frames so far). Fails with ffmpeg's own
    /// message when it exits with an error.
    pub fn finish(mut self, pipeline_failed: bool) -> Result<(), String> {
        drop(self.frames.take());
        let limit = Duration::from_secs(if pipeline_failed { 5 } else { 30 });
        let start = Instant::now();
        loop {
            match self.child.try_wait() {
                Ok(Some(status)) if status.success() => {
                    // An "ffmpeg" that exits 0 without the file is not a video.
                    return match std::fs::metadata(&self.path) {
                        Ok(m) if m.len() > 0 => Ok(()),
                        _ => Err(self.failed("it exited with status 0 but wrote no video file")),
                    };
                }
                Ok(Some(status)) => return Err(self.failed(&status.to_string())),
                Ok(None) if start.elapsed() > limit => {
                    return Err(self.failed(&format!("still running after {} s, stopped", limit.as_secs())))
                }
                Ok(None) => std::thread::sleep(Duration::from_millis(20)),
                Err(e) => return Err(self.failed(&e.to_string())),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn solid(w: usize, h: usize, c: [u8; 3]) -> Vec<u8> {
        (0..w * h).flat_map(|_| [c[0], c[1], c[2], 255]).collect()
    }

    #[test]
    fn bt601_limited_range_of_the_primaries_and_black_padding() {
        // BT.601, limited range: (Y, Cb, Cr) of white, black, red, green, blue, to within one
        // level of the exact values 235/128/128, 16/128/128, 81.5/90.2/240, 144.6/53.8/34.2,
        // 41.1/240/109.8.
        for (c, e) in [
            ([255, 255, 255], [235.0, 128.0, 128.0]),
            ([0, 0, 0], [16.0, 128.0, 128.0]),
            ([255, 0, 0], [81.5, 90.2, 240.0]),
            ([0, 255, 0], [144.6, 53.8, 34.2]),
            ([0, 0, 255], [41.1, 240.0, 109.8]),
        ] {
            let mut yuv = Vec::new();
            rgba_to_yuv420p(&solid(4, 2, c), 4, 2, &mut yuv);
            assert_eq!(yuv.len(), 8 + 2 + 2);
            for (got, exp) in [yuv[0], yuv[8], yuv[10]].iter().zip(e) {
                assert!(
                    (f64::from(*got) - exp).abs() <= 1.0,
                    "{c:?}: got {:?}, expected {e:?}",
                    [yuv[0], yuv[8], yuv[10]]
                );
            }
        }
        // 3 × 3 white: padded to 4 × 4 with black; chroma of the partial blocks is still white's.
        let mut yuv = Vec::new();
        rgba_to_yuv420p(&solid(3, 3, [255, 255, 255]), 3, 3, &mut yuv);
        assert_eq!(yuv.len(), 16 + 4 + 4);
        assert_eq!(&yuv[0..4], &[235, 235, 235, 16]);
        assert_eq!(&yuv[12..16], &[16, 16, 16, 16]);
        assert!(yuv[16..].iter().all(|&v| v == 128));
    }

    /// The block loops against the plain definition (each chroma sample the rounded mean of the
    /// pixels of its 2×2 block inside the image), odd sizes included.
    #[test]
    fn chroma_blocks_are_the_means_of_their_pixels() {
        let mut state = 7u32;
        for (w, h) in [(64, 48), (65, 49), (1, 1), (3, 2), (2, 3), (7, 1)] {
            let rgba: Vec<u8> = (0..4 * w * h)
                .map(|_| {
                    state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                    (state >> 24) as u8
                })
                .collect();
            let mut yuv = Vec::new();
            rgba_to_yuv420p(&rgba, w, h, &mut yuv);
            let (w2, h2) = ((w + 1) & !1, (h + 1) & !1);
            let cw = w2 / 2;
            for cy in 0..h2 / 2 {
                for cx in 0..cw {
                    let px: Vec<&[u8]> = [(0, 0), (1, 0), (0, 1), (1, 1)]
                        .iter()
                        .map(|(dx, dy)| (2 * cx + dx, 2 * cy + dy))
                        .filter(|&(x, y)| x < w && y < h)
                        .map(|(x, y)| &rgba[4 * (y * w + x)..][..4])
                        .collect();
                    let n = px.len() as i32;
                    let mean = |c: usize| (px.iter().map(|p| i32::from(p[c])).sum::<i32>() + n / 2) / n;
                    let (r, g, b) = (mean(0), mean(1), mean(2));
                    let cb = (((-38 * r - 74 * g + 112 * b + 128) >> 8) + 128) as u8;
                    let cr = (((112 * r - 94 * g - 18 * b + 128) >> 8) + 128) as u8;
                    let at = w2 * h2 + cy * cw + cx;
                    assert_eq!((yuv[at], yuv[at + cw * (h2 / 2)]), (cb, cr), "{w}×{h}, block ({cx}, {cy})");
                }
            }
        }
    }

    /// Against ffmpeg's own conversion (its default for RGB input, which the video used before):
    /// luma within one level everywhere, chroma within half a level on average (its chroma
    /// filter differs from the 2×2 mean at edges only; on frame 150 of the shipped run: luma
    /// within 1, chroma 0.2 levels on average, 6 at most).
    #[test]
    fn matches_ffmpegs_own_conversion() {
        let Some(ffmpeg) = find_ffmpeg() else {
            eprintln!("ffmpeg not on the PATH: skipped");
            return;
        };
        let (w, h) = (64, 48);
        let rgba: Vec<u8> = (0..w * h)
            .flat_map(|i| {
                let (x, y) = (i % w, i / w);
                // Smooth gradients and one hard-edged square, as in a rendered frame.
                let square = (20..36).contains(&x) && (12..30).contains(&y);
                [(x * 4) as u8, (y * 5) as u8, if square { 230 } else { 40 }, 255]
            })
            .collect();
        let mut ours = Vec::new();
        rgba_to_yuv420p(&rgba, w, h, &mut ours);
        let mut child = Command::new(ffmpeg)
            .args(["-hide_banner", "-loglevel", "error", "-f", "rawvideo", "-pixel_format", "rgba"])
            .args([
                "-video_size",
                &format!("{w}x{h}"),
                "-i",
                "pipe:0",
                "-f",
                "rawvideo",
                "-pix_fmt",
                "yuv420p",
                "pipe:1",
            ])
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .expect("ffmpeg starts");
        let mut stdin = child.stdin.take().expect("stdin");
        let feed = std::thread::spawn(move || stdin.write_all(&rgba));
        let out = child.wait_with_output().expect("ffmpeg runs");
        feed.join().expect("feeder").expect("frame written");
        assert_eq!(out.stdout.len(), ours.len());
        let worst = |a: &[u8], b: &[u8]| a.iter().zip(b).map(|(p, q)| p.abs_diff(*q)).max().unwrap_or(0);
        let (y_ours, y_ff) = (&ours[..w * h], &out.stdout[..w * h]);
        assert!(worst(y_ours, y_ff) <= 1, "luma off by {}", worst(y_ours, y_ff));
        let mean =
            |a: &[u8], b: &[u8]| a.iter().zip(b).map(|(p, q)| f64::from(p.abs_diff(*q))).sum::<f64>() / a.len() as f64;
        let c = mean(&ours[w * h..], &out.stdout[w * h..]);
        assert!(c < 0.5, "chroma off by {c} levels on average");
    }
}
