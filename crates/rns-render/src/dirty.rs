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

/// An axis-aligned box `[lo, hi]` in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Aabb {
    pub lo: Vector3<f32>,
    pub hi: Vector3<f32>,
}

impl Aabb {
    /// The smallest box around `points`.
    pub fn around(points: &[Vector3<f32>]) -> Aabb {
        let mut b = Aabb { lo: Vector3::repeat(f32::MAX), hi: Vector3::repeat(f32::MIN) };
        for p in points {
            b.lo = b.lo.inf(p);
            b.hi = b.hi.sup(p);
        }
        b
    }

    fn corners(&self) -> [Vector3<f32>; 8] {
        std::array::from_fn(|k| {
            let pick = |bit: usize, i: usize| if k & bit == 0 { self.lo[i] } else { self.hi[i] };
            Vector3::new(pick(1, 0), pick(2, 1), pick(4, 2))
        })
    }

    /// A box around the part of `receiver` that this box, swept along `−light` for every
    /// distance in `[0, t_max]`, passes through; `None` when the sweep misses it.
    ///
    /// Per axis, the distances at which the moving interval overlaps the receiver's form an
    /// interval (a slab test); over their common part `[t0, t1]` the moving box stays in the
    /// box spanned by its positions at `t0` and `t1`, cut here to the receiver.
    fn swept_into(&self, receiver: &Aabb, light: &Vector3<f32>, t_max: f32) -> Option<Aabb> {
        let (mut t0, mut t1) = (0.0f32, t_max);
        for i in 0..3 {
            let l = light[i];
            // Positions at t: [lo − t l, hi − t l]; overlap ⇔ lo − t l ≤ r.hi and hi − t l ≥ r.lo.
            if l == 0.0 {
                if self.lo[i] > receiver.hi[i] || self.hi[i] < receiver.lo[i] {
                    return None;
                }
                continue;
            }
            let (a, b) = ((self.lo[i] - receiver.hi[i]) / l, (self.hi[i] - receiver.lo[i]) / l);
            t0 = t0.max(a.min(b));
            t1 = t1.min(a.max(b));
        }
        if t0 > t1 {
            return None;
        }
        let (s0, s1) = (light * t0, light * t1);
        let swept = Aabb { lo: self.lo - s0.sup(&s1), hi: self.hi - s0.inf(&s1) };
        Some(Aabb { lo: swept.lo.sup(&receiver.lo), hi: swept.hi.inf(&receiver.hi) })
    }
}

/// How shadows are cast in a frame, for [`mark_box_and_shadow`].
pub(crate) struct Shadowing<'a> {
    /// Unit vector towards the light, `z > 0`.
    pub light: Vector3<f32>,
    pub floor_z: f32,
    /// Boxes around every shadowed instance that did not change since the frame before
    /// (those that changed are redrawn wherever they are, shadow and all).
    pub still_receivers: &'a [Aabb],
}

/// Where an instance can change pixels: marks on `mask` the screen rectangle around its box
/// `corners` ([`box_corners`], grown by the shadow lookup's reach) and, with `shadowing`,
/// around every place where its shadow falls or fell.
///
/// Why that covers the shadow: the shadow map changes only in the light-space footprint of the
/// box; a receiver in front of the box (nearer the light) is lit or shadowed by what is in
/// front of it, so only receivers behind it, on the rays through it, can change: points of the
/// set swept from the box along the light down to the floor (the eye is above the floor and
/// every visible receiver is on or above it: checked by the caller). A pixel shows one of
///
/// * an instance that changed: redrawn around its old and its new pose anyway;
/// * the floor: the swept set meets it in the projection of the box onto the floor along the
///   light, the convex hull of its projected corners;
/// * an instance that did not change (`still_receivers`): the swept set meets it inside
///   [`Aabb::swept_into`];
/// * the sky, which is not shadowed.
///
/// So the rectangles around those three sets bound every pixel the shadow can change, and they
/// leave out the floor and the wall between an instance and its shadow, which the swept set's
/// own screen rectangle would include. The growth covers the shadow lookup's reach (filter
/// taps, normal offset).
///
/// `view_proj`: world → clip. Returns false (marking may be partial) when a point is at or
/// behind the eye plane, where the projection means nothing: the caller then redraws the whole
/// frame.
pub(crate) fn mark_box_and_shadow(
    mask: &mut TileMask,
    view_proj: &Matrix4<f32>,
    width: u32,
    height: u32,
    corners: &[Vector3<f32>; 8],
    shadowing: Option<&Shadowing<'_>>,
) -> bool {
    let mut mark = |points: &[Vector3<f32>]| match screen_box(view_proj, width, height, points) {
        Some(b) => {
            mask.mark(b[0], b[1], b[2], b[3]);
            true
        }
        None => false,
    };
    if !mark(corners) {
        return false;
    }
    let Some(s) = shadowing else { return true };
    let light = &s.light;
    // Along −light to the floor; a point already below the floor casts on nothing visible.
    let to_floor = |p: &Vector3<f32>| ((p.z - s.floor_z) / light.z).max(0.0);
    let on_floor = corners.map(|p| p - light * to_floor(&p));
    if !mark(&on_floor) {
        return false;
    }
    let caster = Aabb::around(corners);
    let t_max = to_floor(&caster.hi);
    for receiver in s.still_receivers {
        if let Some(part) = caster.swept_into(receiver, light, t_max) {
            if !mark(&part.corners()) {
                return false;
            }
        }
    }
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

    /// Looking straight down from 2 m: on a 512-px image, world (x, y) at height z shows at
    /// pixel (256 + 443.4 x / (2 − z), 256 − 443.4 y / (2 − z)).
    fn top_view() -> Matrix4<f32> {
        let view =
            Matrix4::look_at_rh(&nalgebra::Point3::new(0.0, 0.0, 2.0), &nalgebra::Point3::origin(), &Vector3::y());
        Matrix4::new_perspective(1.0, 60f32.to_radians(), 0.1, 10.0) * view
    }

    /// The model matrix of a cube of half side `h` centred at `c`.
    fn cube(c: [f32; 3], h: f32) -> [[f32; 4]; 4] {
        let mut m = [[0.0; 4]; 4];
        for (i, col) in m.iter_mut().enumerate().take(3) {
            col[i] = h;
        }
        m[3] = [c[0], c[1], c[2], 1.0];
        m
    }

    fn covers(outer: &TileMask, inner: &TileMask) -> bool {
        inner.bits.iter().zip(&outer.bits).all(|(i, o)| !i || *o)
    }

    #[test]
    fn the_shadow_is_marked_where_it_falls_and_not_between() {
        let vp = top_view();
        // A still box at x = −0.5, 0.5 m up, in the way of the shadow.
        let still = Aabb::around(&box_corners(&cube([-0.5, 0.0, 0.5], 0.03), 0.0));
        fn shadowing(still_receivers: &[Aabb]) -> Shadowing<'_> {
            Shadowing { light: Vector3::new(1.0, 0.0, 1.0).normalize(), floor_z: 0.0, still_receivers }
        }
        let mark = |corners: &[Vector3<f32>; 8], s: Option<&Shadowing>| {
            let mut m = mask(512, 512);
            assert!(mark_box_and_shadow(&mut m, &vp, 512, 512, corners, s));
            m
        };
        // A small box 1 m above the floor: its shadow falls 1 m towards −x, and on the way it
        // passes through the still box.
        let above = box_corners(&cube([0.0, 0.0, 1.0], 0.02), 0.0);
        let still = [still];
        let with = mark(&above, Some(&shadowing(&still)));
        let alone = mark(&above, None);
        let floor = mark(&box_corners(&cube([-1.0, 0.0, 0.0], 0.02), 0.0), None);
        let on_still = mark(&box_corners(&cube([-0.5, 0.0, 0.5], 0.02), 0.0), None);
        assert!(covers(&with, &alone), "the box itself is not covered");
        assert!(covers(&with, &floor), "the shadow on the floor is not covered");
        assert!(covers(&with, &on_still), "the shadow on the still box is not covered");
        // The floor between the still box and the shadow, at x = −0.85, receives nothing.
        let between = mark(&box_corners(&cube([-0.85, 0.0, 0.0], 0.0), 0.0), None);
        assert!(between.bits.iter().zip(&with.bits).all(|(b, w)| !(*b && *w)), "the floor between is marked");
        // Without the still box, the tiles over it stay clear.
        let without = mark(&above, Some(&shadowing(&[])));
        assert!(with.count() > without.count());
        assert!(!covers(&without, &on_still));
        // A receiver beside the sweep (at y = 0.3) gets nothing.
        let aside = [Aabb::around(&box_corners(&cube([-0.5, 0.3, 0.5], 0.03), 0.0))];
        assert_eq!(mark(&above, Some(&shadowing(&aside))), without);
        // A point behind the eye cannot be projected: the caller redraws everything.
        let behind = box_corners(&cube([0.0, 0.0, 3.0], 0.02), 0.0);
        let mut m = mask(512, 512);
        assert!(!mark_box_and_shadow(&mut m, &vp, 512, 512, &behind, Some(&shadowing(&[]))));
        // The margin grows every axis at both ends.
        let grown = box_corners(&cube([0.0, 0.0, 0.0], 0.02), 0.01);
        assert!(grown.iter().all(|p| p.iter().all(|v| (v.abs() - 0.03).abs() < 1e-6)));
    }

    #[test]
    fn a_swept_box_meets_a_receiver_in_the_slab_interval() {
        let light = Vector3::new(1.0, 0.0, 1.0).normalize();
        let caster = Aabb { lo: Vector3::new(-0.1, -0.1, 0.9), hi: Vector3::new(0.1, 0.1, 1.1) };
        // A wall at x ∈ [−0.6, −0.5]: reached after sliding 0.4..0.7 in x (and as much down).
        let wall = Aabb { lo: Vector3::new(-0.6, -1.0, 0.0), hi: Vector3::new(-0.5, 1.0, 2.0) };
        let part = caster.swept_into(&wall, &light, 10.0).unwrap();
        let close = |a: Vector3<f32>, b: [f32; 3]| (a - Vector3::from(b)).amax() < 1e-5;
        assert!(close(part.lo, [-0.6, -0.1, 0.2]), "{part:?}");
        assert!(close(part.hi, [-0.5, 0.1, 0.7]), "{part:?}");
        // Sweeping stops at `t_max` (the floor): a wall farther away is not reached.
        assert_eq!(caster.swept_into(&wall, &light, 0.3 * 2f32.sqrt()), None);
        // Light parallel to an axis the boxes do not share: never met.
        let up = Vector3::z();
        assert_eq!(caster.swept_into(&wall, &up, 10.0), None);
        let below = Aabb { lo: Vector3::new(-0.05, -0.05, 0.0), hi: Vector3::new(0.05, 0.05, 0.1) };
        let part = caster.swept_into(&below, &up, 10.0).unwrap();
        assert_eq!(part, below);
    }
}
