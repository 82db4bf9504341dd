//! What each render setting costs on this machine, and what it changes in the picture:
//! `cargo bench -p sandbox --bench render_costs` (about a minute on 2 cores with llvmpipe).
//!
//! Prints three markdown tables (docs/rendering.md, "Rendering costs and the choice of defaults"):
//! 1. antialiasing {1×, 2×, 4× MSAA, FXAA, 4× MSAA + FXAA} × shadows {on, off}, and the shadow-map
//!    size: wall and CPU milliseconds per frame (render + read back, one frame at a time; CPU =
//!    all threads of the process, llvmpipe's included), and the picture difference from a
//!    supersampled reference (the same frame at 4× the size with 4× MSAA, box-filtered down:
//!    64 samples per pixel), as the visual tests score it (3×3 blur, channel > 24/255: bad) and
//!    as the mean absolute difference per channel;
//! 2. PNG encoding of the frames: compression level × filter × RGBA/RGB, CPU ms per frame
//!    (one thread) and bytes per frame.
//!
//! Timing is noisy on a shared 2-core machine, so the configurations are measured interleaved
//! (round robin, `REPEATS` rounds of `FRAMES` frames each) and every cell gives the median and
//! the range over the rounds. The frames are the shipped scenario's (closed loop in Rapier, shipped
//! config and camera) at t = 1, 3, 5, 7, 9 s: robot, wall, reaction arrow, stripe, CoM marker.
//! `RENDER_COSTS_REPEATS=N` changes the number of rounds.

use std::time::Instant;

use image::RgbaImage;
use rns_render::compare::{compare, Tolerance};
use rns_render::{RenderSettings, Renderer, Scene};
use sandbox::config::load_config;
use sandbox::overlay::{build_scene, Stripe};
use sandbox::scenario::{poses_at, setup};

const FRAMES: usize = 10;
/// Passes over the frames per round of the single-thread measurements (the thread clock of
/// /proc ticks in milliseconds on some kernels: a round must be long).
const SINGLE_THREAD_LOOPS: usize = 8;

/// Process CPU time (user + system, every thread), s, from /proc (10 ms ticks; a round is long
/// enough for that to be well under 1 %).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the command name (which is in parentheses and may hold spaces).
    let rest = stat.rsplit_once(')').map(|(_, r)| r).unwrap_or("");
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    // utime and stime are fields 14 and 15 of stat, 12 and 13 after the name.
    (ticks(11) + ticks(12)) / 100.0
}

/// CPU time of the calling thread, s (/proc/thread-self/schedstat, nanoseconds): single-thread
/// costs measured this way do not count the time other processes hold the core.
fn thread_cpu_seconds() -> f64 {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").unwrap_or_default();
    text.split_whitespace().next().and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0) * 1e-9
}

fn median_range(v: &mut [f64]) -> (f64, f64, f64) {
    v.sort_by(|a, b| a.total_cmp(b));
    (v[v.len() / 2], v[0], v[v.len() - 1])
}

fn cell((m, lo, hi): (f64, f64, f64)) -> String {
    format!("{m:.1} ({lo:.1}–{hi:.1})")
}

/// Box-filters `img` down by `k` in each direction (sRGB values averaged, as the resolve does).
fn downscale(img: &RgbaImage, k: u32) -> RgbaImage {
    let (w, h) = (img.width() / k, img.height() / k);
    RgbaImage::from_fn(w, h, |x, y| {
        let mut sum = [0u32; 4];
        for dy in 0..k {
            for dx in 0..k {
                let p = img.get_pixel(x * k + dx, y * k + dy).0;
                for c in 0..4 {
                    sum[c] += u32::from(p[c]);
                }
            }
        }
        let n = k * k;
        image::Rgba(sum.map(|s| ((s + n / 2) / n) as u8))
    })
}

fn mean_abs_diff(a: &RgbaImage, b: &RgbaImage) -> f64 {
    let total: u64 = a
        .as_raw()
        .chunks_exact(4)
        .zip(b.as_raw().chunks_exact(4))
        .map(|(p, q)| (0..3).map(|c| u64::from(p[c].abs_diff(q[c]))).sum::<u64>())
        .sum();
    total as f64 / (3 * a.width() * a.height()) as f64
}

struct Case {
    name: String,
    settings: RenderSettings,
    renderer: Renderer,
    wall_ms: Vec<f64>,
    cpu_ms: Vec<f64>,
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return; // `cargo bench -- --list` asks what is here; nothing criterion-like to list.
    }
    let repeats: usize = std::env::var("RENDER_COSTS_REPEATS").ok().and_then(|v| v.parse().ok()).unwrap_or(5);
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/sandbox.toml");
    let config = load_config(std::path::Path::new(path), &[]).unwrap_or_else(|e| panic!("{e}"));
    let s = setup(&config).unwrap_or_else(|e| panic!("{e}"));
    let (shipped, camera) = config.render.renderer_settings();
    let fps = f64::from(config.render.fps);
    let times: Vec<f64> = (0..=(9.0 * fps) as usize).map(|k| k as f64 / fps).collect();
    let states = poses_at(&config, &times).unwrap_or_else(|e| panic!("{e}"));
    let scene_at = |t: f64| -> Scene {
        let k = (t * fps).round() as usize;
        let stripe = Stripe::of(&s.wall, &states[..=k]);
        let mut scene = Scene::default();
        build_scene(&s.model, &s.wall, s.floor_z, &states[k], &stripe, &mut scene);
        scene
    };
    let scenes: Vec<Scene> = [1.0, 3.0, 5.0, 7.0, 9.0].iter().map(|&t| scene_at(t)).collect();

    let base = RenderSettings { msaa: 1, fxaa: false, shadows: true, shadow_map_size: 1024, ..shipped };
    let mut variants: Vec<(String, RenderSettings)> = Vec::new();
    for shadows in [true, false] {
        let sh = if shadows { "shadows" } else { "no shadows" };
        for (aa, msaa, fxaa) in [
            ("1× (no AA)", 1, false),
            ("2× MSAA", 2, false),
            ("4× MSAA", 4, false),
            ("FXAA", 1, true),
            ("4× MSAA + FXAA", 4, true),
        ] {
            variants.push((format!("{aa}, {sh}"), RenderSettings { msaa, fxaa, shadows, ..base }));
        }
    }
    for size in [512, 2048, 4096] {
        variants.push((
            format!("FXAA, shadows, map {size}²"),
            RenderSettings { fxaa: true, shadow_map_size: size, ..base },
        ));
    }
    // How the cost scales with the number of pixels (fragment work) at fixed geometry.
    for (w, h) in [(320, 240), (1280, 960)] {
        variants.push((format!("1× (no AA), shadows, {w}×{h}"), RenderSettings { width: w, height: h, ..base }));
    }
    // `RENDER_COSTS_ONLY=FXAA` keeps the settings whose name contains that text (profiling).
    if let Ok(only) = std::env::var("RENDER_COSTS_ONLY") {
        variants.retain(|(name, _)| name.contains(&only));
    }
    let mut cases: Vec<Case> = Vec::new();
    let mut adapter = String::new();
    for (name, settings) in variants {
        match Renderer::new(&settings) {
            Ok(r) => {
                adapter = r.adapter_info();
                cases.push(Case { name, settings, renderer: r, wall_ms: Vec::new(), cpu_ms: Vec::new() })
            }
            Err(e) => println!("<!-- {name}: not available on this adapter: {e} -->"),
        }
    }
    println!("adapter: {adapter}; {}×{}; frames at t = 1, 3, 5, 7, 9 s\n", base.width, base.height);

    // Picture difference from a supersampled reference.
    let reference: Vec<RgbaImage> = {
        let big = RenderSettings {
            width: 4 * base.width,
            height: 4 * base.height,
            msaa: 4,
            fxaa: false,
            shadow_map_size: 4096,
            ..base
        };
        let mut r = Renderer::new(&big).unwrap_or_else(|e| panic!("{e}"));
        scenes.iter().map(|sc| downscale(&r.render(sc, &camera).expect("reference"), 4)).collect()
    };
    let mut img = RgbaImage::new(base.width, base.height);
    let mut quality = Vec::new();
    for c in &mut cases {
        if (c.settings.width, c.settings.height) != (base.width, base.height) {
            quality.push((f64::NAN, f64::NAN));
            continue;
        }
        let mut bad = 0.0;
        let mut mad = 0.0;
        for (sc, reference) in scenes.iter().zip(&reference) {
            c.renderer.render_into(sc, &camera, &mut img).expect("render");
            bad += compare(reference, &img, Tolerance::default()).expect("same size").fraction;
            mad += mean_abs_diff(reference, &img);
        }
        let n = scenes.len() as f64;
        quality.push((100.0 * bad / n, mad / n));
    }

    for _ in 0..repeats {
        for c in &mut cases {
            let (t0, c0) = (Instant::now(), cpu_seconds());
            for k in 0..FRAMES {
                c.renderer.render_into(&scenes[k % scenes.len()], &camera, &mut img).expect("render");
            }
            c.wall_ms.push(1e3 * t0.elapsed().as_secs_f64() / FRAMES as f64);
            c.cpu_ms.push(1e3 * (cpu_seconds() - c0) / FRAMES as f64);
        }
    }
    println!("| settings | wall ms/frame | CPU ms/frame | bad pixels vs reference | mean abs. diff (/255) |");
    println!("|---|---|---|---|---|");
    for (c, (bad, mad)) in cases.iter_mut().zip(&quality) {
        let _ = c.settings;
        println!(
            "| {} | {} | {} | {bad:.2} % | {mad:.2} |",
            c.name,
            cell(median_range(&mut c.wall_ms)),
            cell(median_range(&mut c.cpu_ms))
        );
    }

    // PNG encoding of the shipped frames.
    let mut r = Renderer::new(&shipped).unwrap_or_else(|e| panic!("{e}"));
    let frames: Vec<RgbaImage> = scenes.iter().map(|sc| r.render(sc, &camera).expect("render")).collect();

    // The CPU FXAA pass alone, one thread, on frames rendered without it.
    let mut raw = Renderer::new(&RenderSettings { fxaa: false, ..shipped }).unwrap_or_else(|e| panic!("{e}"));
    let plain: Vec<RgbaImage> = scenes.iter().map(|sc| raw.render(sc, &camera).expect("render")).collect();
    let mut fxaa = rns_render::Fxaa::default();
    let mut ms = Vec::new();
    let mut img = plain[0].clone();
    for _ in 0..repeats {
        let t0 = thread_cpu_seconds();
        for _ in 0..SINGLE_THREAD_LOOPS {
            for f in &plain {
                img.copy_from_slice(f);
                fxaa.apply(&mut img, f.width() as usize, f.height() as usize);
            }
        }
        ms.push(1e3 * (thread_cpu_seconds() - t0) / (SINGLE_THREAD_LOOPS * plain.len()) as f64);
    }
    println!("\nFXAA pass alone (thread CPU time): {} ms/frame", cell(median_range(&mut ms)));
    let rgb: Vec<Vec<u8>> =
        frames.iter().map(|f| f.as_raw().chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect()).collect();
    use png::{Compression, DeflateCompression, Filter};
    type Deflate = (&'static str, Option<Compression>, Option<DeflateCompression>);
    let levels: [Deflate; 5] = [
        ("none", Some(Compression::NoCompression), None),
        ("fastest (fdeflate)", Some(Compression::Fastest), None),
        ("fast (fdeflate)", Some(Compression::Fast), None),
        ("zlib level 1", None, Some(DeflateCompression::Level(1))),
        ("balanced (zlib 6)", Some(Compression::Balanced), None),
    ];
    let filters = [("Sub", Filter::Sub), ("Up", Filter::Up), ("Paeth", Filter::Paeth), ("adaptive", Filter::Adaptive)];
    struct PngCase {
        name: String,
        level: Deflate,
        filter: Filter,
        rgb: bool,
        ms: Vec<f64>,
        bytes: usize,
    }
    let mut png_cases = Vec::new();
    for level in levels {
        for &(fname, filter) in &filters {
            for rgb in [false, true] {
                // Only the cheap filters at the slow level, and RGBA only for Sub (the old frames).
                if fname != "Sub" && (level.0 == "balanced (zlib 6)" || !rgb) {
                    continue;
                }
                let name = format!("{}, {fname}, {}", level.0, if rgb { "RGB" } else { "RGBA" });
                png_cases.push(PngCase { name, level, filter, rgb, ms: Vec::new(), bytes: 0 });
            }
        }
    }
    let mut out = Vec::with_capacity(2 << 20);
    for _ in 0..repeats {
        for c in &mut png_cases {
            let t0 = thread_cpu_seconds();
            let mut bytes = 0;
            for (f, rgb) in std::iter::repeat_n(frames.iter().zip(&rgb), SINGLE_THREAD_LOOPS).flatten() {
                out.clear();
                let mut e = png::Encoder::new(&mut out, f.width(), f.height());
                e.set_color(if c.rgb { png::ColorType::Rgb } else { png::ColorType::Rgba });
                e.set_depth(png::BitDepth::Eight);
                if let Some(l) = c.level.1 {
                    e.set_compression(l);
                }
                if let Some(d) = c.level.2 {
                    e.set_deflate_compression(d);
                }
                e.set_filter(c.filter);
                let mut w = e.write_header().expect("png header");
                w.write_image_data(if c.rgb { rgb } else { f.as_raw() }).expect("png data");
                w.finish().expect("png end");
                bytes += out.len();
            }
            c.ms.push(1e3 * (thread_cpu_seconds() - t0) / (SINGLE_THREAD_LOOPS * frames.len()) as f64);
            c.bytes = bytes / (SINGLE_THREAD_LOOPS * frames.len());
        }
    }
    println!("\n| PNG encoding (thread CPU time) | ms/frame | KiB/frame |");
    println!("|---|---|---|");
    for c in &mut png_cases {
        println!("| {} | {} | {} |", c.name, cell(median_range(&mut c.ms)), c.bytes / 1024);
    }
}
