//! `wipe.mp4` through `ffmpeg`: the frames are piped to it raw while they are rendered, so the
//! video is ready when the run ends (H.264, yuv420p, full size padded to even dimensions,
//! `+faststart` so browsers start playing before the download ends).

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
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
pub struct VideoWriter {
    child: Child,
    stdin: Option<ChildStdin>,
    stderr: Option<std::thread::JoinHandle<String>>,
    path: PathBuf,
    size: (u32, u32),
}

impl VideoWriter {
    /// Starts ffmpeg for frames of `width × height` at `fps` frames per second.
    pub fn start(v: &VideoSettings, width: u32, height: u32, fps: f64) -> Result<VideoWriter, String> {
        let mut child = Command::new(&v.ffmpeg)
            .args(["-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo", "-pixel_format", "rgba"])
            .args(["-video_size", &format!("{width}x{height}"), "-framerate", &format!("{fps}"), "-i", "pipe:0"])
            // H.264 needs even dimensions for 4:2:0 chroma: pad by one pixel where odd.
            .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", "libx264", "-preset", "veryfast", "-crf", "20"])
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
            std::thread::spawn(move || {
                let mut text = String::new();
                let _ = s.read_to_string(&mut text);
                text
            })
        });
        Ok(VideoWriter { child, stdin, stderr, path: v.path.clone(), size: (width, height) })
    }

    fn failed(&mut self, what: &str) -> String {
        drop(self.stdin.take());
        let _ = self.child.kill();
        let _ = self.child.wait();
        let said = self.stderr.take().and_then(|h| h.join().ok()).unwrap_or_default();
        let said = said.trim();
        let tail: String = said.chars().rev().take(600).collect::<Vec<_>>().into_iter().rev().collect();
        format!(
            "ffmpeg failed writing {}: {what}{}{tail}",
            self.path.display(),
            if tail.is_empty() { "" } else { ": " }
        )
    }

    /// Sends one frame.
    pub fn write(&mut self, img: &RgbaImage) -> Result<(), String> {
        if img.dimensions() != self.size {
            return Err(format!(
                "{}: frame of {:?} px, expected {:?}",
                self.path.display(),
                img.dimensions(),
                self.size
            ));
        }
        let r = match &mut self.stdin {
            Some(s) => s.write_all(img.as_raw()),
            None => Ok(()),
        };
        r.map_err(|e| self.failed(&e.to_string()))
    }

    /// Closes the stream and waits for ffmpeg to finish the file (at most 30 s; after a
    /// failure of the pipeline at most 5 s, for the frames so far). Fails with ffmpeg's own
    /// message when it exits with an error.
    pub fn finish(mut self, pipeline_failed: bool) -> Result<(), String> {
        drop(self.stdin.take());
        let limit = Duration::from_secs(if pipeline_failed { 5 } else { 30 });
        let start = Instant::now();
        loop {
            match self.child.try_wait() {
                Ok(Some(status)) if status.success() => return Ok(()),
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
