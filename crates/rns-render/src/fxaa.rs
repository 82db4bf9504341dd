//! FXAA 3.11 ("quality" variant, Timothy Lottes, NVIDIA 2009–2011) on the CPU, over the frame
//! read back from the GPU.
//!
//! Per pixel: the luma contrast of the four neighbours decides whether this is an edge (most
//! pixels, sky and floor, stop there); on an edge, its direction comes from the 3×3
//! neighbourhood, both ends of the edge are searched along it (between the two rows it
//! separates, 5 steps of 1, 1.5, 2, 4 and 12 pixels: Lottes' preset 12), and the pixel is
//! blended with its neighbour across the edge by its position along the edge (a long edge gets a
//! linear ramp, as coverage would give), at least by the sub-pixel amount of an isolated pixel.
//! Luma is computed from the sRGB values (perceptual, as FXAA expects); the blend is in linear
//! light, as an MSAA resolve or a GPU sampler would blend.
//!
//! Why on the CPU: on a software rasteriser (llvmpipe) the same algorithm as a fragment shader
//! costs 20 ms a frame at 640×480 (its SIMD blocks run the edge search as long as their slowest
//! pixel, with gathers for every tap); this code costs about 3 ms (docs/rendering.md, "Rendering costs and the choice of defaults").
//! On a real GPU it is still cheap beside the readback. Deterministic: same input, same output.
//! In a frame sequence only the pixels near what changed are filtered again
//! ([`Fxaa::apply_frame`], see `dirty.rs`).

use super::dirty::{TileMask, TILE};

/// Smallest contrast treated as an edge, absolute and relative to the local maximum luma
/// (Lottes' "high quality" values).
const EDGE_THRESHOLD_MIN: f32 = 0.0625;
const EDGE_THRESHOLD_MAX: f32 = 0.125;
/// The same in 8-bit luma levels, as constants so that the edge test vectorises:
/// `EDGE_THRESHOLD_MIN · 255` rounded, and the shift that divides by `1 / EDGE_THRESHOLD_MAX`
/// (a power of two).
const MIN_LEVEL: u8 = (EDGE_THRESHOLD_MIN * 255.0 + 0.5) as u8;
const MAX_SHIFT: u32 = ((1.0 / EDGE_THRESHOLD_MAX) as u32).trailing_zeros();
/// Amount of sub-pixel blending (0 = off, 1 = softer); Lottes' default.
const SUBPIXEL_QUALITY: f32 = 0.75;
/// Steps along the edge, pixels (preset 12); they add up to less than [`REACH_PX`].
const STEPS: [f32; 5] = [1.0, 1.5, 2.0, 4.0, 12.0];

/// Reusable buffers of [`Fxaa::apply`] (no allocation per frame once sized).
#[derive(Default)]
pub struct Fxaa {
    /// Luma of every pixel, 0..255.
    luma: Vec<u8>,
    /// Edge-test result of each pixel of one row (non-zero: an edge).
    edges: Vec<u8>,
    changes: Vec<(u32, [u8; 3])>,
    to_linear: Vec<f32>,
    to_srgb: Vec<u8>,
    /// Incremental frames ([`Fxaa::apply_frame`]): the last output and the frame it is of
    /// (`luma` then holds that frame's input luma).
    prev: Vec<u8>,
    prev_frame: Option<u64>,
    /// Pixels to filter this frame (the changed tiles grown by the filter's reach).
    reach: TileMask,
    spans: Vec<(usize, usize)>,
}

/// How far (pixels) the output of a pixel depends on the input: the 3×3 neighbourhood, the
/// edge search (20.5 px along the edge, bilinear: 22) and the neighbour it blends with.
pub(crate) const REACH_PX: u32 = 22;

/// Rec. 601 luma of the sRGB values, weights out of 256 (integer, so that the passes over it
/// vectorise).
fn luma_of(p: &[u8]) -> u8 {
    ((77 * u32::from(p[0]) + 150 * u32::from(p[1]) + 29 * u32::from(p[2]) + 128) >> 8) as u8
}

/// Entries of the linear → sRGB table (12 bits: finer than 8-bit sRGB steps everywhere).
const TO_SRGB_N: usize = 4096;

impl Fxaa {
    fn tables(&mut self) {
        if self.to_linear.is_empty() {
            self.to_linear = (0..256)
                .map(|v| {
                    let c = v as f32 / 255.0;
                    if c <= 0.04045 {
                        c / 12.92
                    } else {
                        ((c + 0.055) / 1.055).powf(2.4)
                    }
                })
                .collect();
            self.to_srgb = (0..TO_SRGB_N)
                .map(|i| {
                    let l = i as f32 / (TO_SRGB_N - 1) as f32;
                    let c = if l <= 0.003_130_8 { 12.92 * l } else { 1.055 * l.powf(1.0 / 2.4) - 0.055 };
                    (c * 255.0 + 0.5).clamp(0.0, 255.0) as u8
                })
                .collect();
        }
    }

    /// Antialiases the RGBA8 (sRGB) image `rgba` of `width × height` in place; alpha is kept.
    pub fn apply(&mut self, rgba: &mut [u8], width: usize, height: usize) {
        assert_eq!(rgba.len(), 4 * width * height, "FXAA: buffer size");
        self.prev_frame = None;
        if width < 3 || height < 3 {
            return;
        }
        self.tables();
        self.luma.clear();
        self.luma.extend(rgba.chunks_exact(4).map(luma_of));
        self.changes.clear();
        for y in 0..height {
            self.filter_row(rgba, width, height, y, 0, width);
        }
        self.apply_changes(rgba);
    }

    /// [`Fxaa::apply`] to frame number `frame` of a sequence, filtering only what can differ
    /// from the output of frame `base` when `changed = Some((tiles, base))` says that only
    /// those tiles of the input differ from frame `base`'s input and `base` was the frame this
    /// filter saw last; otherwise (and for the first frame) the whole image. The output is
    /// bit for bit that of [`Fxaa::apply`]: outside the changed tiles grown by [`REACH_PX`]
    /// every input a pixel depends on is the same, so is its output, copied from frame `base`.
    pub(crate) fn apply_frame(
        &mut self,
        rgba: &mut [u8],
        width: usize,
        height: usize,
        frame: u64,
        changed: Option<(&TileMask, u64)>,
    ) {
        let incremental = match changed {
            Some((_, base)) => self.prev_frame == Some(base) && self.prev.len() == rgba.len(),
            None => false,
        };
        let (Some((dirty, _)), true, true) = (changed, incremental, width >= 3 && height >= 3) else {
            self.apply(rgba, width, height);
            self.prev.clear();
            self.prev.extend_from_slice(rgba);
            self.prev_frame = Some(frame);
            return;
        };
        assert_eq!(rgba.len(), 4 * width * height, "FXAA: buffer size");
        // The input luma changes only in the changed tiles.
        for y in 0..height {
            dirty.row_spans(y as u32, &mut self.spans);
            for &(a, b) in &self.spans {
                let (luma, px) =
                    (&mut self.luma[y * width + a..y * width + b], &rgba[4 * (y * width + a)..4 * (y * width + b)]);
                for (l, p) in luma.iter_mut().zip(px.chunks_exact(4)) {
                    *l = luma_of(p);
                }
            }
        }
        let mut reach = std::mem::take(&mut self.reach);
        reach.dilate_from(dirty, REACH_PX.div_ceil(TILE));
        self.changes.clear();
        let mut spans = std::mem::take(&mut self.spans);
        for y in 0..height {
            reach.row_spans(y as u32, &mut spans);
            for &(a, b) in &spans {
                self.filter_row(rgba, width, height, y, a, b);
            }
        }
        self.apply_changes(rgba);
        // Filtered spans are the new output; the rest is frame `base`'s output.
        for y in 0..height {
            reach.row_spans(y as u32, &mut spans);
            let row = 4 * y * width..4 * (y + 1) * width;
            let (out, prev) = (&mut rgba[row.clone()], &mut self.prev[row]);
            let mut x = 0;
            for &(a, b) in spans.iter().chain(std::iter::once(&(width, width))) {
                out[4 * x..4 * a].copy_from_slice(&prev[4 * x..4 * a]);
                prev[4 * a..4 * b].copy_from_slice(&out[4 * a..4 * b]);
                x = b;
            }
        }
        self.spans = spans;
        self.reach = reach;
        self.prev_frame = Some(frame);
    }

    /// Edge test of pixels `x0..x1` of row `y` and, for each edge pixel that changes, its new
    /// colour pushed to `changes` (the image itself is changed after the last row, so every
    /// pixel reads the unfiltered input).
    fn filter_row(&mut self, rgba: &[u8], w: usize, h: usize, y: usize, x0: usize, x1: usize) {
        // Border pixels repeat their edge neighbour, as a clamped texture would.
        let luma = &self.luma;
        let row = |y: isize| &luma[y.clamp(0, h as isize - 1) as usize * w..][..w];
        let (up, cur, down) = (row(y as isize - 1), row(y as isize), row(y as isize + 1));
        // Thresholds in luma levels: range < max(MIN, MAX · local maximum) is no edge.
        let test = |c: u8, n: u8, s: u8, wl: u8, e: u8| {
            let lo = c.min(n).min(s).min(wl).min(e);
            let hi = c.max(n).max(s).max(wl).max(e);
            u8::from(hi - lo >= MIN_LEVEL.max(hi >> MAX_SHIFT))
        };
        let mut edges = std::mem::take(&mut self.edges);
        edges.clear();
        edges.resize(x1 - x0, 0);
        let (first, last) = (x0.max(1), x1.min(w - 1));
        if x0 == 0 {
            edges[0] = test(cur[0], up[0], down[0], cur[0], cur[1]);
        }
        // Branch-free over the interior, on zipped slices (no bounds checks) and with constant
        // thresholds, so that it vectorises.
        if first < last {
            let (c, n, s) = (&cur[first..last], &up[first..last], &down[first..last]);
            let (wl, e) = (&cur[first - 1..last - 1], &cur[first + 1..last + 1]);
            let pixels = c.iter().zip(n).zip(s).zip(wl).zip(e);
            for (o, ((((&c, &n), &s), &wl), &e)) in edges[first - x0..last - x0].iter_mut().zip(pixels) {
                *o = test(c, n, s, wl, e);
            }
        }
        if x1 == w {
            edges[w - 1 - x0] = test(cur[w - 1], up[w - 1], down[w - 1], cur[w - 2], cur[w - 1]);
        }
        // Most pixels are no edge: skip them eight at a time.
        for (k, chunk) in edges.chunks(8).enumerate() {
            if chunk.len() == 8 && u64::from_ne_bytes(chunk.try_into().unwrap_or_default()) == 0 {
                continue;
            }
            for (i, _) in chunk.iter().enumerate().filter(|(_, &e)| e != 0) {
                let x = x0 + 8 * k + i;
                if let Some(c) = self.edge_pixel(rgba, w, h, x, y) {
                    self.changes.push(((y * w + x) as u32, c));
                }
            }
        }
        self.edges = edges;
    }

    fn apply_changes(&self, rgba: &mut [u8]) {
        for &(p, c) in &self.changes {
            let i = 4 * p as usize;
            rgba[i..i + 3].copy_from_slice(&c);
        }
    }

    /// The new colour of edge pixel (x, y), `None` when it stays as it is.
    fn edge_pixel(&self, rgba: &[u8], width: usize, height: usize, x: usize, y: usize) -> Option<[u8; 3]> {
        let (w, h) = (width as isize, height as isize);
        let luma = &self.luma;
        let at = |x: isize, y: isize| f32::from(luma[(y.clamp(0, h - 1) * w + x.clamp(0, w - 1)) as usize]) / 255.0;
        // Luma between rows/columns: linear interpolation of the luma buffer (the GPU
        // original samples the colour bilinearly; the luma of that average is nearly the same).
        // Positions are ≥ -21 (the longest search step from the image border): truncating
        // after an offset of 64 is the floor, without the libm call.
        let sample = |x: f32, y: f32| {
            let (xi, yi) = ((x + 64.0) as isize - 64, (y + 64.0) as isize - 64);
            let (fx, fy) = (x - xi as f32, y - yi as f32);
            let top = at(xi, yi) * (1.0 - fx) + at(xi + 1, yi) * fx;
            let bottom = at(xi, yi + 1) * (1.0 - fx) + at(xi + 1, yi + 1) * fx;
            top * (1.0 - fy) + bottom * fy
        };
        let (x, y) = (x as isize, y as isize);
        let (c, n, s, wl, e) = (at(x, y), at(x, y - 1), at(x, y + 1), at(x - 1, y), at(x + 1, y));
        let range = c.max(n).max(s).max(wl).max(e) - c.min(n).min(s).min(wl).min(e);
        let (nw, ne, sw, se) = (at(x - 1, y - 1), at(x + 1, y - 1), at(x - 1, y + 1), at(x + 1, y + 1));
        let (ns, we) = (n + s, wl + e);
        let (west, east, north, south) = (nw + sw, ne + se, nw + ne, sw + se);
        let edge_h = (-2.0 * wl + west).abs() + 2.0 * (-2.0 * c + ns).abs() + (-2.0 * e + east).abs();
        let edge_v = (-2.0 * n + north).abs() + 2.0 * (-2.0 * c + we).abs() + (-2.0 * s + south).abs();
        let horizontal = edge_h >= edge_v;
        // Across the edge: 1 on the negative side (-y or -x), 2 on the positive side.
        let (l1, l2) = if horizontal { (n, s) } else { (wl, e) };
        let (g1, g2) = (l1 - c, l2 - c);
        let steepest1 = g1.abs() >= g2.abs();
        let gradient_scaled = 0.25 * g1.abs().max(g2.abs());
        let (sign, local_average) = if steepest1 { (-1.0, 0.5 * (l1 + c)) } else { (1.0, 0.5 * (l2 + c)) };
        // Walk along the edge, half a pixel across, both ways.
        let (px, py) = (x as f32, y as f32);
        let (ox, oy) = if horizontal { (1.0, 0.0) } else { (0.0, 1.0) };
        let (sx, sy) = if horizontal { (px, py + 0.5 * sign) } else { (px + 0.5 * sign, py) };
        let (mut d1, mut d2) = (0.0f32, 0.0f32);
        let (mut end1, mut end2) = (0.0f32, 0.0f32);
        let (mut reached1, mut reached2) = (false, false);
        for step in STEPS {
            if !reached1 {
                d1 += step;
                end1 = sample(sx - ox * d1, sy - oy * d1) - local_average;
                reached1 = end1.abs() >= gradient_scaled;
            }
            if !reached2 {
                d2 += step;
                end2 = sample(sx + ox * d2, sy + oy * d2) - local_average;
                reached2 = end2.abs() >= gradient_scaled;
            }
            if reached1 && reached2 {
                break;
            }
        }
        let towards1 = d1 < d2;
        let pixel_offset = -d1.min(d2) / (d1 + d2) + 0.5;
        // Shift only when the luma at the nearer end varies the same way as at the centre.
        let correct = ((if towards1 { end1 } else { end2 }) < 0.0) != (c < local_average);
        let edge_offset = if correct { pixel_offset } else { 0.0 };
        let average = (1.0 / 12.0) * (2.0 * (ns + we) + west + east);
        let sub1 = ((average - c).abs() / range).clamp(0.0, 1.0);
        let sub2 = (-2.0 * sub1 + 3.0) * sub1 * sub1;
        let offset = edge_offset.max(sub2 * sub2 * SUBPIXEL_QUALITY);
        if offset <= 0.0 {
            return None;
        }
        // Blend with the neighbour across the edge on the steep side, in linear light.
        let (nx, ny) = if horizontal { (x, y + sign as isize) } else { (x + sign as isize, y) };
        let (nx, ny) = (nx.clamp(0, w - 1), ny.clamp(0, h - 1));
        let i = (4 * (y * w + x)) as usize;
        let j = (4 * (ny * w + nx)) as usize;
        let mut out = [0u8; 3];
        for k in 0..3 {
            let a = self.to_linear[rgba[i + k] as usize];
            let b = self.to_linear[rgba[j + k] as usize];
            let l = a + (b - a) * offset;
            out[k] = self.to_srgb[((l * (TO_SRGB_N - 1) as f32) + 0.5) as usize];
        }
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hard, slightly slanted edge (black below a line of slope 1/8, white above).
    fn slanted_edge(w: usize, h: usize) -> Vec<u8> {
        let mut img = vec![0u8; 4 * w * h];
        for y in 0..h {
            for x in 0..w {
                let white = (y as f32) < 0.5 * h as f32 + x as f32 / 8.0;
                let v = if white { 255 } else { 0 };
                img[4 * (y * w + x)..4 * (y * w + x) + 4].copy_from_slice(&[v, v, v, 255]);
            }
        }
        img
    }

    #[test]
    fn integer_thresholds_are_the_fractions() {
        assert_eq!((MIN_LEVEL, MAX_SHIFT), (16, 3));
        assert_eq!(f32::from(MIN_LEVEL), (EDGE_THRESHOLD_MIN * 255.0).round());
        assert_eq!((1u32 << MAX_SHIFT) as f32, 1.0 / EDGE_THRESHOLD_MAX);
    }

    #[test]
    fn flat_images_are_unchanged_and_hard_edges_get_intermediate_values() {
        let mut f = Fxaa::default();
        let mut flat = vec![120u8; 4 * 32 * 16];
        let before = flat.clone();
        f.apply(&mut flat, 32, 16);
        assert_eq!(flat, before);

        let (w, h) = (64, 32);
        let mut img = slanted_edge(w, h);
        let before = img.clone();
        f.apply(&mut img, w, h);
        let grey = |v: &[u8]| v.chunks_exact(4).filter(|p| p[0] > 20 && p[0] < 235).count();
        assert_eq!(grey(&before), 0);
        // Every column crosses the edge once: most get a ramp pixel.
        assert!(grey(&img) > w / 2, "{} intermediate pixels", grey(&img));
        // Far from the edge nothing changed.
        assert_eq!(&img[..4 * w * 4], &before[..4 * w * 4]);
        assert!(img.chunks_exact(4).all(|p| p[3] == 255), "alpha kept");
    }

    /// `apply_frame` filters only near the changed tiles and copies the rest from the frame
    /// before: the result must be exactly `apply` of the whole image, also for pixels outside
    /// the changed tiles whose edge search runs into them (a long, shallow edge that the change
    /// moves).
    #[test]
    fn incremental_frames_equal_whole_frames() {
        let (w, h) = (160, 48);
        // Slope 1/48: runs of 48 pixels, longer than the search (20.5 px); the change (x in
        // 66..78, lifted 2 rows) lies in one 16-px tile column with its padding, and the run
        // 48..96 crosses it, so pixels left of that tile search into it.
        let edge = |lift: usize| {
            let mut img = vec![0u8; 4 * w * h];
            for y in 0..h {
                for x in 0..w {
                    let l = if (66..78).contains(&x) { lift as f32 } else { 0.0 };
                    let white = (y as f32) < 0.5 * h as f32 + x as f32 / 48.0 - l;
                    let v = if white { 230 } else { 20 };
                    img[4 * (y * w + x)..4 * (y * w + x) + 4].copy_from_slice(&[v, v, v, 255]);
                }
            }
            img
        };
        let (a, b) = (edge(0), edge(2));
        // The tiles where b differs from a.
        let mut dirty = TileMask::default();
        dirty.reset(w as u32, h as u32);
        for y in 0..h {
            for x in 0..w {
                if a[4 * (y * w + x)..][..4] != b[4 * (y * w + x)..][..4] {
                    dirty.mark(x as f32, y as f32, x as f32, y as f32);
                }
            }
        }
        assert!(!dirty.is_full() && !dirty.is_empty());
        let mut expected = b.clone();
        Fxaa::default().apply(&mut expected, w, h);
        let mut f = Fxaa::default();
        let mut first = a.clone();
        f.apply_frame(&mut first, w, h, 0, None);
        let mut got = b.clone();
        f.apply_frame(&mut got, w, h, 1, Some((&dirty, 0)));
        let differing = got.chunks_exact(4).zip(expected.chunks_exact(4)).filter(|(p, q)| p != q).count();
        assert_eq!(differing, 0, "{differing} pixels differ from filtering the whole frame");
        // Relative to a frame the filter did not see last: filtered whole, still right.
        let mut again = b.clone();
        f.apply_frame(&mut again, w, h, 2, Some((&dirty, 0)));
        assert!(again == expected);
    }

    #[test]
    fn the_ramp_follows_the_position_along_the_edge() {
        // Along a step of slope 1/8 each 8-pixel run of the edge row blends more towards its
        // end (coverage of a slanted edge grows linearly): the blend is monotonic within a run.
        let (w, h) = (64, 32);
        let mut img = slanted_edge(w, h);
        Fxaa::default().apply(&mut img, w, h);
        let row = h / 2 + 3; // the edge rises one row every 8 columns: x = 24..31 are on this row
        let vals: Vec<u8> = (25..31).map(|x| img[4 * (row * w + x)]).collect();
        let ups = vals.windows(2).filter(|p| p[1] > p[0]).count();
        let downs = vals.windows(2).filter(|p| p[1] < p[0]).count();
        assert!(ups == 0 || downs == 0, "not monotonic along the run: {vals:?}");
        assert!(vals.first() != vals.last(), "no ramp: {vals:?}");
    }
}
