//! Tolerant image comparison for visual regression tests.
//!
//! Both images are blurred with a 3×3 box filter (so one-pixel antialiasing and rasterisation
//! differences between GPUs and drivers mostly cancel), then a pixel is *bad* when any RGB
//! channel differs by more than [`Tolerance::channel_threshold`]. The comparison fails when
//! the fraction of bad pixels exceeds [`Tolerance::max_fraction`].

use image::{Rgba, RgbaImage};

/// Pass/fail thresholds of [`compare`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// Largest allowed per-channel difference (0..255) after the blur.
    pub channel_threshold: u8,
    /// Largest allowed fraction of bad pixels (0..1).
    pub max_fraction: f64,
}

impl Default for Tolerance {
    /// 24/255 per channel, 0.2 % of the pixels: calibrated in `tests/visual.rs`.
    fn default() -> Self {
        Tolerance { channel_threshold: 24, max_fraction: 0.002 }
    }
}

/// Outcome of [`compare`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Comparison {
    /// Pixels whose blurred difference exceeds the threshold.
    pub bad_pixels: usize,
    /// All pixels.
    pub total_pixels: usize,
    /// `bad_pixels / total_pixels`.
    pub fraction: f64,
    /// Largest blurred per-channel difference anywhere (0..255).
    pub max_delta: u8,
    /// The tolerance used.
    pub tolerance: Tolerance,
}

impl Comparison {
    /// True when the fraction of bad pixels is within the tolerance.
    pub fn passes(&self) -> bool {
        self.fraction <= self.tolerance.max_fraction
    }
}

/// 3×3 box blur of the RGB channels (edge pixels average their in-image neighbours), ×9 kept
/// as integers so the result is exact and deterministic.
fn blur9(img: &RgbaImage) -> Vec<[u16; 3]> {
    let (w, h) = (img.width() as i64, img.height() as i64);
    let mut out = vec![[0u16; 3]; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            let mut sum = [0u32; 3];
            let mut n = 0u32;
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let (sx, sy) = (x + dx, y + dy);
                    if sx < 0 || sy < 0 || sx >= w || sy >= h {
                        continue;
                    }
                    let p = img.get_pixel(sx as u32, sy as u32);
                    for k in 0..3 {
                        sum[k] += u32::from(p[k]);
                    }
                    n += 1;
                }
            }
            // Rescale edge sums to a 9-sample sum.
            let o = &mut out[(y * w + x) as usize];
            for k in 0..3 {
                o[k] = ((sum[k] * 9 + n / 2) / n) as u16;
            }
        }
    }
    out
}

/// Per-pixel blurred max-channel difference (0..255).
fn deltas(expected: &RgbaImage, actual: &RgbaImage) -> Vec<u8> {
    let (a, b) = (blur9(expected), blur9(actual));
    a.iter()
        .zip(&b)
        .map(|(p, q)| {
            let d = (0..3).map(|k| (i32::from(p[k]) - i32::from(q[k])).unsigned_abs()).max().unwrap_or(0);
            ((d + 4) / 9).min(255) as u8
        })
        .collect()
}

/// Compares `actual` with `expected`.
///
/// # Errors
/// When the sizes differ (the message gives both).
pub fn compare(expected: &RgbaImage, actual: &RgbaImage, tolerance: Tolerance) -> Result<Comparison, String> {
    if expected.dimensions() != actual.dimensions() {
        return Err(format!(
            "image sizes differ: expected {:?}, actual {:?}",
            expected.dimensions(),
            actual.dimensions()
        ));
    }
    let d = deltas(expected, actual);
    let bad = d.iter().filter(|v| **v > tolerance.channel_threshold).count();
    let total = d.len();
    Ok(Comparison {
        bad_pixels: bad,
        total_pixels: total,
        fraction: if total == 0 { 0.0 } else { bad as f64 / total as f64 },
        max_delta: d.iter().copied().max().unwrap_or(0),
        tolerance,
    })
}

/// A picture of the difference: the actual image dimmed to grey, bad pixels in red, pixels
/// with a visible but tolerated difference in yellow. Sizes must match (else the actual
/// image is returned unchanged).
pub fn diff_image(expected: &RgbaImage, actual: &RgbaImage, tolerance: Tolerance) -> RgbaImage {
    if expected.dimensions() != actual.dimensions() {
        return actual.clone();
    }
    let d = deltas(expected, actual);
    let mut out = actual.clone();
    for (p, delta) in out.pixels_mut().zip(d) {
        let grey = ((u32::from(p[0]) + u32::from(p[1]) + u32::from(p[2])) / 6) as u8;
        *p = if delta > tolerance.channel_threshold {
            Rgba([255, 0, 0, 255])
        } else if delta > tolerance.channel_threshold / 3 {
            Rgba([255, 220, 0, 255])
        } else {
            Rgba([grey, grey, grey, 255])
        };
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_pixel_noise_is_blurred_away_but_a_moved_edge_is_not() {
        let base = RgbaImage::from_pixel(100, 100, Rgba([50, 50, 50, 255]));
        // A lone pixel off by 200 spreads to 200/9 ≈ 22 < 24: tolerated.
        let mut noisy = base.clone();
        noisy.put_pixel(50, 50, Rgba([250, 250, 250, 255]));
        let c = compare(&base, &noisy, Tolerance::default()).unwrap();
        assert_eq!(c.bad_pixels, 0);
        assert_eq!(c.max_delta, 22);
        // A 10×10 block off by 200: the block (≥ 4/9·200 = 89) and the outer ring except its
        // corners (3/9·200 = 67 > 24; corners 22) fail: 100 + 40 = 140 pixels = 1.4 % > 0.2 %.
        let mut block = base.clone();
        for y in 20..30 {
            for x in 20..30 {
                block.put_pixel(x, y, Rgba([250, 250, 250, 255]));
            }
        }
        let c = compare(&base, &block, Tolerance::default()).unwrap();
        assert_eq!(c.bad_pixels, 140);
        assert!(!c.passes());
        assert!(compare(&base, &RgbaImage::new(10, 10), Tolerance::default()).is_err());
    }
}
