//! Incremental frames: the part of the image that can differ from the frame drawn before.
//!
//! In a run the camera, the light, the floor, the sky and the wall stay where they are; only
//! the robot and the annotations move, and they cover well under half of the image. When the
//! uniforms of two consecutive frames are equal and only some instances changed, a pixel can
//! change only where a changed instance (its old or its new pose) is drawn, or where it casts
//! or stopped casting a shadow. [`TileMask`] marks those places on a grid of
//! [`TILE`]-pixel tiles (conservatively: any superset is correct, since a pixel drawn again
//! from the same inputs gets the same value); the renderer draws only the marked tiles and
//! keeps the rest of its colour target, and [`super::Fxaa`] filters only the pixels whose
//! neighbourhood changed. The frames are bit for bit those of a full redraw (tested).

use nalgebra::{Matrix4, Vector3, Vector4};

/// Side of a mask tile, pixels.
pub(crate) const TILE: u32 = 16;

/// Pixels added around every projected bound: rasterisation rules, the 2×2 quads of the
/// floor's derivatives and rounding of the projection itself are well inside this.
const PAD_PX: f32 = 2.0;

/// A boolean grid of [`TILE`] × [`TILE`] pixel tiles over a `width × height` image.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub(crate) struct TileMask {
    width: u32,
    height: u32,
    cols: u32,
    rows: u32,
    bits: Vec<bool>,
}

impl TileMask {
    /// Resizes to `width × height` with every tile clear (no allocation once sized).
    pub fn reset(&mut self, width: u32, height: u32) {
        self.width = width;
        self.height = height;
        self.cols = width.div_ceil(TILE);
        self.rows = height.div_ceil(TILE);
        self.bits.clear();
        self.bits.resize((self.cols * self.rows) as usize, false);
    }

    /// Marks every tile.
    pub fn fill(&mut self) {
        self.bits.iter_mut().for_each(|b| *b = true);
    }

    #[cfg(test)]
    pub fn is_empty(&self) -> bool {
        !self.bits.iter().any(|&b| b)
    }

    #[cfg(test)]
    pub fn is_full(&self) -> bool {
        self.bits.iter().all(|&b| b)
    }

    /// Number of marked tiles.
    #[cfg(test)]
    pub fn count(&self) -> usize {
        self.bits.iter().filter(|&&b| b).count()
    }

    fn get(&self, c: u32, r: u32) -> bool {
        self.bits[(r * self.cols + c) as usize]
    }

    /// Marks the tiles touched by the pixel rectangle `[x0, x1] × [y0, y1]` (any real numbers,
    /// padded by [`PAD_PX`], clipped to the image).
    pub fn mark(&mut self, x0: f32, y0: f32, x1: f32, y1: f32) {
        if [x0, y0, x1, y1].iter().any(|v| v.is_nan()) {
            // Nothing is known about where it is.
            self.fill();
            return;
        }
        let (x0, x1) = (x0.min(x1) - PAD_PX, x0.max(x1) + PAD_PX);
        let (y0, y1) = (y0.min(y1) - PAD_PX, y0.max(y1) + PAD_PX);
        if !(x1 >= 0.0 && y1 >= 0.0 && x0 < self.width as f32 && y0 < self.height as f32) {
            return; // off screen
        }
        let tile = |v: f32, n: u32| ((v.max(0.0) / TILE as f32) as u32).min(n - 1);
        let (c0, c1) = (tile(x0, self.cols), tile(x1, self.cols));
        let (r0, r1) = (tile(y0, self.rows), tile(y1, self.rows));
        for r in r0..=r1 {
            for c in c0..=c1 {
                self.bits[(r * self.cols + c) as usize] = true;
            }
        }
    }

    /// `self` ← `other` grown by `tiles` tiles in every direction (a square neighbourhood).
    pub fn dilate_from(&mut self, other: &TileMask, tiles: u32) {
        self.reset(other.width, other.height);
        for r in 0..other.rows {
            for c in 0..other.cols {
                if other.get(c, r) {
                    let (c0, c1) = (c.saturating_sub(tiles), (c + tiles).min(other.cols - 1));
                    let (r0, r1) = (r.saturating_sub(tiles), (r + tiles).min(other.rows - 1));
                    for rr in r0..=r1 {
                        for cc in c0..=c1 {
                            self.bits[(rr * self.cols + cc) as usize] = true;
                        }
                    }
                }
            }
        }
    }

    /// Disjoint scissor rectangles `[x, y, width, height]` (pixels, inside the image) that
    /// cover every marked tile: the runs of each tile row, a run continued downwards while the
    /// next row has the same run. Disjoint matters: blended passes must touch a pixel once.
    pub fn scissor_rects(&self, out: &mut Vec<[u32; 4]>) {
        out.clear();
        // Open rectangles: (first col, end col, first row).
        let mut open: Vec<(u32, u32, u32)> = Vec::new();
        let mut runs: Vec<(u32, u32)> = Vec::new();
        let emit = |out: &mut Vec<[u32; 4]>, (c0, c1, r0): (u32, u32, u32), r_end: u32| {
            let (x, y) = (c0 * TILE, r0 * TILE);
            let w = (c1 * TILE).min(self.width) - x;
            let h = (r_end * TILE).min(self.height) - y;
            out.push([x, y, w, h]);
        };
        for r in 0..=self.rows {
            runs.clear();
            if r < self.rows {
                runs.extend(self.runs(r));
            }
            let mut k = 0;
            while k < open.len() {
                let (c0, c1, _) = open[k];
                if let Some(j) = runs.iter().position(|&(a, b)| a == c0 && b == c1) {
                    runs.swap_remove(j);
                    k += 1;
                } else {
                    emit(out, open.swap_remove(k), r);
                }
            }
            open.extend(runs.iter().map(|&(a, b)| (a, b, r)));
        }
        // Deterministic order (top to bottom, left to right) whatever the bookkeeping did.
        out.sort_unstable_by_key(|r| (r[1], r[0]));
    }

    /// The smallest rectangle `[x, y, width, height]` (pixels, inside the image) around every
    /// marked tile; `None` when none is marked.
    pub fn bounding_rect(&self) -> Option<[u32; 4]> {
        let (mut c0, mut r0, mut c1, mut r1) = (u32::MAX, u32::MAX, 0, 0);
        for r in 0..self.rows {
            for c in 0..self.cols {
                if self.get(c, r) {
                    (c0, r0, c1, r1) = (c0.min(c), r0.min(r), c1.max(c + 1), r1.max(r + 1));
                }
            }
        }
        (c1 > 0).then(|| {
            let (x, y) = (c0 * TILE, r0 * TILE);
            [x, y, (c1 * TILE).min(self.width) - x, (r1 * TILE).min(self.height) - y]
        })
    }

    /// The pixel spans `[x0, x1)` of image row `y` that lie in marked tiles, appended to
    /// `out` left to right (adjacent tiles form one span).
    pub fn row_spans(&self, y: u32, out: &mut Vec<(usize, usize)>) {
        out.clear();
        out.extend(self.runs(y / TILE).map(|(a, b)| ((a * TILE) as usize, ((b * TILE).min(self.width)) as usize)));
    }

    /// The runs of marked tiles of tile row `r`: `(first column, end column)`, left to right.
    fn runs(&self, r: u32) -> impl Iterator<Item = (u32, u32)> + '_ {
        let mut c = 0;
        std::iter::from_fn(move || {
            while c < self.cols && !self.get(c, r) {
                c += 1;
            }
            if c == self.cols {
                return None;
            }
            let start = c;
            while c < self.cols && self.get(c, r) {
                c += 1;
            }
            Some((start, c))
        })
    }
}

/// The corners of an instance's box: the image of the cube [-1, 1]³ under the model matrix
/// `m` (columns), every axis lengthened by `margin` metres at both ends (so the box contains
/// every point within `margin` of the instance).
pub(crate) fn box_corners(m: &[[f32; 4]; 4], margin: f32) -> [Vector3<f32>; 8] {
    let c = Vector3::new(m[3][0], m[3][1], m[3][2]);
    let axis = |i: usize| {
        let a = Vector3::new(m[i][0], m[i][1], m[i][2]);
        let n = a.norm();
        if n > 0.0 {
            a * (1.0 + margin / n)
        } else {
            Vector3::zeros()
        }
    };
    let (a, b, d) = (axis(0), axis(1), axis(2));
    std::array::from_fn(|k| {
        let s = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
        c + a * s(1) + b * s(2) + d * s(4)
    })
}

/// Where an instance can change pixels: marks on `mask` the screen rectangle around its box
/// `corners` ([`box_corners`], grown by the shadow lookup's reach), together with its shadow,
/// i.e. every point swept from the box along the light direction down to the floor.
///
/// Why that covers the shadow: the shadow map changes only in the light-space footprint of the
/// box; a receiver in front of the box (nearer the light) is lit or shadowed by what is in
/// front of it, so only receivers behind it, on the rays through it, can change, and every
/// visible receiver is on or above the floor (the eye is above the floor: checked by the
/// caller). The swept set lies in the convex hull of the box's corners and of their projections
/// onto the floor along the light, whose screen bounds are those of the 16 projected points.
/// The growth covers the shadow lookup's reach (filter taps, normal offset).
///
/// `view_proj`: world → clip; `light`: unit vector towards the light, `light.z > 0`. Returns
/// false (nothing marked) when a point is at or behind the eye plane, where the projection
/// means nothing: the caller then redraws the whole frame.
pub(crate) fn mark_box_and_shadow(
    mask: &mut TileMask,
    view_proj: &Matrix4<f32>,
    width: u32,
    height: u32,
    corners: &[Vector3<f32>; 8],
    light: &Vector3<f32>,
    floor_z: f32,
) -> bool {
    let (mut lo_x, mut lo_y, mut hi_x, mut hi_y) = (f32::MAX, f32::MAX, f32::MIN, f32::MIN);
    for p in corners {
        // Along −light to the floor; a point already below the floor casts on nothing visible.
        let s = ((p.z - floor_z) / light.z).max(0.0);
        for q in [*p, p - light * s] {
            let Some((x, y)) = project(view_proj, width, height, &q) else { return false };
            lo_x = lo_x.min(x);
            hi_x = hi_x.max(x);
            lo_y = lo_y.min(y);
            hi_y = hi_y.max(y);
        }
    }
    mask.mark(lo_x, lo_y, hi_x, hi_y);
    true
}

/// Pixel position of world point `q` through `view_proj` on a `width × height` image (y down);
/// `None` at or behind the eye plane (or NaN), where a projection means nothing.
fn project(view_proj: &Matrix4<f32>, width: u32, height: u32, q: &Vector3<f32>) -> Option<(f32, f32)> {
    let clip = view_proj * Vector4::new(q.x, q.y, q.z, 1.0);
    if clip.w.is_nan() || clip.w <= 1e-4 {
        return None;
    }
    Some(((clip.x / clip.w * 0.5 + 0.5) * width as f32, (0.5 - clip.y / clip.w * 0.5) * height as f32))
}

/// Pixel bounds `[x0, y0, x1, y1]`, padded by a pixel, of the points `corners` through
/// `view_proj`; `None` when one cannot be projected.
pub(crate) fn screen_box(
    view_proj: &Matrix4<f32>,
    width: u32,
    height: u32,
    corners: &[Vector3<f32>],
) -> Option<[f32; 4]> {
    let mut b = [f32::MAX, f32::MAX, f32::MIN, f32::MIN];
    for p in corners {
        let (x, y) = project(view_proj, width, height, p)?;
        b = [b[0].min(x - 1.0), b[1].min(y - 1.0), b[2].max(x + 1.0), b[3].max(y + 1.0)];
    }
    Some(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mask(w: u32, h: u32) -> TileMask {
        let mut m = TileMask::default();
        m.reset(w, h);
        m
    }

    /// Every pixel of the rectangles, counted once each.
    fn covered(rects: &[[u32; 4]], w: u32, h: u32) -> Vec<u8> {
        let mut hits = vec![0u8; (w * h) as usize];
        for r in rects {
            assert!(r[0] + r[2] <= w && r[1] + r[3] <= h, "rect {r:?} leaves the {w}×{h} image");
            for y in r[1]..r[1] + r[3] {
                for x in r[0]..r[0] + r[2] {
                    hits[(y * w + x) as usize] += 1;
                }
            }
        }
        hits
    }

    #[test]
    fn scissor_rects_cover_the_marked_tiles_exactly_once() {
        // 100 × 70: partial tiles on the right and at the bottom.
        let (w, h) = (100, 70);
        let mut m = mask(w, h);
        m.mark(3.0, 3.0, 40.0, 20.0);
        m.mark(60.0, 10.0, 99.0, 69.0);
        m.mark(20.0, 50.0, 21.0, 51.0);
        let mut rects = Vec::new();
        m.scissor_rects(&mut rects);
        let hits = covered(&rects, w, h);
        let mut spans = Vec::new();
        for y in 0..h {
            m.row_spans(y, &mut spans);
            for x in 0..w {
                let inside = spans.iter().any(|&(a, b)| (a..b).contains(&(x as usize)));
                let tile = m.get(x / TILE, y / TILE);
                assert_eq!(inside, tile, "row span at ({x}, {y})");
                assert_eq!(hits[(y * w + x) as usize], u8::from(tile), "pixel ({x}, {y})");
            }
        }
        // The tall run on the right is one rectangle, not one per tile row.
        assert!(rects.len() < 8, "{rects:?}");
        assert_eq!(m.bounding_rect(), Some([0, 0, 100, 70]));
        m.reset(w, h);
        assert_eq!(m.bounding_rect(), None);
        m.mark(40.0, 40.0, 41.0, 41.0);
        assert_eq!(m.bounding_rect(), Some([32, 32, 16, 16]));
    }

    #[test]
    fn marks_are_padded_clipped_and_nan_marks_everything() {
        let mut m = mask(64, 64);
        m.mark(-50.0, -50.0, -10.0, -10.0);
        assert!(m.is_empty(), "off screen");
        m.mark(24.0, 24.0, 24.0, 24.0);
        // 24 ± 2 px stays in tile (1, 1).
        assert_eq!(m.count(), 1);
        m.mark(31.0, 1.0, 31.0, 1.0);
        // 29..33 crosses into column 2; 1 - 2 < 0 clips to row 0.
        assert_eq!(m.count(), 3);
        m.mark(f32::NAN, 0.0, 1.0, 1.0);
        assert!(m.is_full());
    }

    #[test]
    fn dilation_grows_by_whole_tiles_and_stops_at_the_border() {
        let mut m = mask(160, 160);
        m.mark(80.0, 80.0, 80.0, 80.0); // tiles 4..=5 with the padding
        assert_eq!(m.count(), 4);
        let mut d = TileMask::default();
        d.dilate_from(&m, 2);
        assert_eq!(d.count(), 36); // cols 2..=7 × rows 2..=7
        m.reset(160, 160);
        m.mark(0.0, 0.0, 0.0, 0.0);
        d.dilate_from(&m, 2);
        assert_eq!(d.count(), 9);
    }

    #[test]
    fn the_shadow_sweep_reaches_the_floor_along_the_light() {
        // Looking straight down from 2 m: screen x = world x, screen y = −world y (scaled).
        let view =
            Matrix4::look_at_rh(&nalgebra::Point3::new(0.0, 0.0, 2.0), &nalgebra::Point3::origin(), &Vector3::y());
        let proj = Matrix4::new_perspective(1.0, 60f32.to_radians(), 0.1, 10.0);
        let vp = proj * view;
        let light = Vector3::new(1.0, 0.0, 1.0).normalize();
        let mut with = mask(256, 256);
        let mut without = mask(256, 256);
        // A small box 0.5 m above the floor: its shadow is 0.5 m towards −x.
        let cube = |c: [f32; 3], h: f32| {
            let mut m = [[0.0; 4]; 4];
            for (i, col) in m.iter_mut().enumerate().take(3) {
                col[i] = h;
            }
            m[3] = [c[0], c[1], c[2], 1.0];
            m
        };
        let above = box_corners(&cube([0.0, 0.0, 0.5], 0.02), 0.0);
        assert!(mark_box_and_shadow(&mut with, &vp, 256, 256, &above, &light, 0.0));
        let shadow = box_corners(&cube([-0.5, 0.0, 0.0], 0.02), 0.0);
        assert!(mark_box_and_shadow(&mut without, &vp, 256, 256, &shadow, &light, 0.0));
        // The shadow's own tiles are inside the swept mask.
        for (a, b) in without.bits.iter().zip(&with.bits) {
            assert!(!a || *b, "the shadow on the floor is not covered");
        }
        // A point behind the eye cannot be projected: the caller redraws everything.
        let behind = box_corners(&cube([0.0, 0.0, 3.0], 0.02), 0.0);
        assert!(!mark_box_and_shadow(&mut with, &vp, 256, 256, &behind, &light, 0.0));
        // The margin grows every axis at both ends.
        let grown = box_corners(&cube([0.0, 0.0, 0.0], 0.02), 0.01);
        assert!(grown.iter().all(|p| p.iter().all(|v| (v.abs() - 0.03).abs() < 1e-6)));
    }
}
