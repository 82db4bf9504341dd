//! Support polygons of the soles: the footprint of a sole link's `<collision>` boxes in its sole
//! plane (`z = 0` of the sole frame), and the geometry that contact constraints and feasibility
//! checks need: the edges as half-planes, the signed distance of a point to the boundary, the
//! largest margin a polygon can be shrunk by.
//!
//! For HOAP-2 (`assets/hoap2.urdf`) the sole box is 0.098 × 0.063 × 0.01 m with its centre 9 mm
//! ahead of the ankle axis, so in the `RLEGEE` / `LLEGEE` frames the polygon is
//! x ∈ [−0.040, 0.058] m, y ∈ [−0.0315, 0.0315] m.

use nalgebra::{Point3, Vector2};

use crate::error::ModelError;
use crate::model::{FrameId, Model};

/// How far (m) a box face may be from the sole plane, or a corner from the face, and still count
/// as lying on it. Far below any manufacturing tolerance, far above the rounding of a 90° URDF
/// rotation (`cos(π/2) ≈ 6e-17`).
const ON_PLANE_TOL: f64 = 1e-9;

/// Why a list of vertices is not a usable support polygon.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct PolygonError(pub String);

/// A convex polygon in a sole plane, vertices counter-clockwise seen from above (+z of the sole
/// frame), at least three, no three collinear, positive area. Units m.
#[derive(Clone, Debug, PartialEq)]
pub struct SolePolygon {
    vertices: Vec<Vector2<f64>>,
}

/// One edge as a half-plane: the polygon is `{p : normal · p ≤ offset}` over all its edges.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Edge {
    /// Outward unit normal.
    pub normal: Vector2<f64>,
    /// `normal · v` for either end vertex `v` of the edge, m.
    pub offset: f64,
}

fn cross(o: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
}

/// Convex hull (Andrew's monotone chain), counter-clockwise, collinear points dropped.
pub fn convex_hull(points: &[Vector2<f64>]) -> Vec<Vector2<f64>> {
    let mut p: Vec<Vector2<f64>> = points.to_vec();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let mut hull: Vec<Vector2<f64>> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Vector2<f64>>> =
            if pass == 0 { Box::new(p.iter()) } else { Box::new(p.iter().rev()) };
        for q in iter {
            while hull.len() >= start + 2 && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], q) <= 0.0 {
                hull.pop();
            }
            hull.push(*q);
        }
        hull.pop();
    }
    hull
}

impl SolePolygon {
    /// A polygon from vertices `[x, y]` (m) given in order around the boundary, clockwise or
    /// counter-clockwise (stored counter-clockwise). It must be convex with at least three
    /// vertices, no repeated or collinear ones, and all numbers finite.
    pub fn from_vertices(points: &[[f64; 2]]) -> Result<Self, PolygonError> {
        if points.len() < 3 {
            return Err(PolygonError(format!(
                "has {} vertices; a support polygon needs at least 3 ([x, y] in m, in order around the sole)",
                points.len()
            )));
        }
        if let Some(i) = points.iter().position(|p| !(p[0].is_finite() && p[1].is_finite())) {
            return Err(PolygonError(format!("vertex {i} is not finite")));
        }
        let mut v: Vec<Vector2<f64>> = points.iter().map(|p| Vector2::new(p[0], p[1])).collect();
        let area2: f64 = (0..v.len()).map(|i| v[i].perp(&v[(i + 1) % v.len()])).sum();
        if area2 < 0.0 {
            v.reverse();
        }
        let n = v.len();
        let scale = v.iter().fold(0.0f64, |a, p| a.max(p.amax())).max(1e-3);
        for i in 0..n {
            let (a, b) = (&v[i], &v[(i + 1) % n]);
            if (b - a).norm() <= ON_PLANE_TOL {
                return Err(PolygonError(format!("repeats a vertex near [{}, {}]", b.x, b.y)));
            }
        }
        for i in 0..n {
            let (a, b, c) = (&v[i], &v[(i + 1) % n], &v[(i + 2) % n]);
            // A left turn (> 0) at every vertex: convex, counter-clockwise, no collinear triple.
            if cross(a, b, c) <= 1e-12 * scale * scale {
                return Err(PolygonError(format!(
                    "is not strictly convex at vertex [{}, {}]; give the vertices of a convex polygon in order",
                    b.x, b.y
                )));
            }
        }
        // A left turn everywhere can still wind around twice (a pentagram): a simple convex
        // polygon is its own convex hull, in the same cyclic order.
        let hull = convex_hull(&v);
        let start = hull.iter().position(|h| *h == v[0]);
        let same = hull.len() == n && start.is_some_and(|s| (0..n).all(|i| hull[(s + i) % n] == v[i]));
        if !same {
            return Err(PolygonError("winds around more than once; give a simple convex polygon".into()));
        }
        Ok(Self { vertices: v })
    }

    /// The vertices, counter-clockwise, m.
    pub fn vertices(&self) -> &[Vector2<f64>] {
        &self.vertices
    }

    /// The edges as half-planes, edge `i` from vertex `i` to vertex `i + 1`.
    pub fn edges(&self) -> impl ExactSizeIterator<Item = Edge> + '_ {
        let n = self.vertices.len();
        (0..n).map(move |i| {
            let (a, b) = (self.vertices[i], self.vertices[(i + 1) % n]);
            let d = b - a;
            let normal = Vector2::new(d.y, -d.x) / d.norm();
            Edge { normal, offset: normal.dot(&a) }
        })
    }

    /// Signed Euclidean distance from `p` to the boundary, m: positive inside, negative outside,
    /// zero on an edge.
    pub fn signed_distance(&self, p: &Vector2<f64>) -> f64 {
        let inside = self.edges().map(|e| e.offset - e.normal.dot(p)).fold(f64::INFINITY, f64::min);
        if inside >= 0.0 {
            // Convex: the nearest boundary point of an inside point is on the nearest edge line.
            return inside;
        }
        let n = self.vertices.len();
        let mut best = f64::INFINITY;
        for i in 0..n {
            let (a, b) = (self.vertices[i], self.vertices[(i + 1) % n]);
            let d = b - a;
            let s = ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
            best = best.min((p - (a + d * s)).norm());
        }
        -best
    }

    /// The polygon's axis-aligned bounding rectangle in the sole frame: its centre and its
    /// half-lengths (X, Y), m. For a box sole (HOAP-2's) it is the polygon itself.
    pub fn bounding_rectangle(&self) -> (Vector2<f64>, Vector2<f64>) {
        let (mut lo, mut hi) = (self.vertices[0], self.vertices[0]);
        for v in &self.vertices {
            lo = lo.inf(v);
            hi = hi.sup(v);
        }
        (0.5 * (lo + hi), 0.5 * (hi - lo))
    }

    /// The largest margin the polygon can be shrunk by and keep a point: the radius of its
    /// largest inscribed circle (for HOAP-2's sole, half its 63 mm width), m.
    pub fn inradius(&self) -> f64 {
        let edges: Vec<Edge> = self.edges().collect();
        let k = edges.len();
        let mut best = 0.0f64;
        // The Chebyshev centre touches three edges (or two parallel ones and any third): try
        // every triple, keep the largest radius that fits inside all edges.
        for i in 0..k {
            for j in (i + 1)..k {
                for l in (j + 1)..k {
                    let rows = [edges[i], edges[j], edges[l]];
                    let m = nalgebra::Matrix3::from_fn(|r, c| if c < 2 { rows[r].normal[c] } else { 1.0 });
                    let rhs = nalgebra::Vector3::new(rows[0].offset, rows[1].offset, rows[2].offset);
                    let Some(sol) = m.lu().solve(&rhs) else { continue };
                    let (p, r) = (Vector2::new(sol[0], sol[1]), sol[2]);
                    if r > best && edges.iter().all(|e| e.normal.dot(&p) + r <= e.offset + 1e-12) {
                        best = r;
                    }
                }
            }
        }
        best
    }
}

/// See [`Model::sole_polygon`].
pub(crate) fn sole_polygon_of(model: &Model, frame: FrameId) -> Result<SolePolygon, ModelError> {
    let link = &model.frame(frame).name;
    let err = |reason: String| ModelError::SolePolygon { file: model.source().to_string(), link: link.clone(), reason };
    let mut footprint = Vec::new();
    let mut boxes = 0;
    for b in model.collision_boxes().iter().filter(|b| b.frame == frame) {
        boxes += 1;
        let h = b.size * 0.5;
        let corners: Vec<Point3<f64>> = (0..8)
            .map(|k| {
                let s = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
                b.origin * Point3::new(s(1) * h.x, s(2) * h.y, s(4) * h.z)
            })
            .collect();
        let z_min = corners.iter().map(|c| c.z).fold(f64::INFINITY, f64::min);
        if z_min.abs() > ON_PLANE_TOL {
            return Err(err(format!(
                "its collision box does not rest on the sole plane: its lowest point is at z = {z_min} m in \
                 the link frame; the box's bottom face must lie in z = 0 (the sole plane is the frame origin)"
            )));
        }
        let bottom: Vec<Vector2<f64>> =
            corners.iter().filter(|c| c.z - z_min <= ON_PLANE_TOL).map(|c| Vector2::new(c.x, c.y)).collect();
        if bottom.len() != 4 {
            return Err(err(format!(
                "its collision box is tilted: {} corner(s) touch the sole plane z = 0, a face needs 4; \
                 rotate the box so that one face lies flat in the sole plane",
                bottom.len()
            )));
        }
        footprint.extend(bottom);
    }
    if boxes == 0 {
        return Err(err(
            "has no <collision> box; the support polygon of a sole is the footprint of a box whose bottom \
             face lies in the sole plane z = 0 of the link (or give the polygon in the configuration)"
                .into(),
        ));
    }
    let hull = convex_hull(&footprint);
    let points: Vec<[f64; 2]> = hull.iter().map(|p| [p.x, p.y]).collect();
    SolePolygon::from_vertices(&points).map_err(|e| err(format!("its collision boxes' footprint {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rect() -> SolePolygon {
        SolePolygon::from_vertices(&[[-0.04, -0.0315], [0.058, -0.0315], [0.058, 0.0315], [-0.04, 0.0315]]).unwrap()
    }

    #[test]
    fn clockwise_input_is_stored_counter_clockwise() {
        let cw = SolePolygon::from_vertices(&[[-0.04, 0.0315], [0.058, 0.0315], [0.058, -0.0315], [-0.04, -0.0315]])
            .unwrap();
        let v = cw.vertices();
        let area2: f64 = (0..4).map(|i| v[i].perp(&v[(i + 1) % 4])).sum();
        assert!((area2 - 2.0 * 0.098 * 0.063).abs() < 1e-15, "{area2}");
    }

    #[test]
    fn signed_distance_inside_on_edge_outside() {
        let p = rect();
        assert!((p.signed_distance(&Vector2::new(0.0, 0.0)) - 0.0315).abs() < 1e-15);
        assert!((p.signed_distance(&Vector2::new(0.05, 0.0)) - 0.008).abs() < 1e-15);
        assert_eq!(p.signed_distance(&Vector2::new(0.058, 0.01)), 0.0);
        assert!((p.signed_distance(&Vector2::new(0.0, -0.04)) + 0.0085).abs() < 1e-15);
        // Outside a corner: the distance to the corner, not to an edge line.
        let d = p.signed_distance(&Vector2::new(0.061, 0.0355));
        assert!((d + 0.005).abs() < 1e-12, "{d}");
    }

    #[test]
    fn edges_and_inradius() {
        let p = rect();
        let edges: Vec<Edge> = p.edges().collect();
        assert_eq!(edges.len(), 4);
        // Bottom edge (y = -0.0315) first: outward normal -y.
        assert!((edges[0].normal - Vector2::new(0.0, -1.0)).norm() < 1e-15 && (edges[0].offset - 0.0315).abs() < 1e-15);
        assert!((p.inradius() - 0.0315).abs() < 1e-12, "{}", p.inradius());
        let tri = SolePolygon::from_vertices(&[[0.0, 0.0], [3.0, 0.0], [0.0, 4.0]]).unwrap();
        assert!((tri.inradius() - 1.0).abs() < 1e-12, "3-4-5 triangle has inradius 1: {}", tri.inradius());
    }

    #[test]
    fn bad_polygons_are_refused() {
        let e = |pts: &[[f64; 2]]| SolePolygon::from_vertices(pts).unwrap_err().to_string();
        assert!(e(&[[0.0, 0.0], [1.0, 0.0]]).contains("at least 3"));
        assert!(e(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]).contains("not strictly convex"));
        assert!(e(&[[0.0, 0.0], [1.0, 0.0], [0.2, 0.2], [0.0, 1.0]]).contains("not strictly convex"));
        assert!(e(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]).contains("repeats"));
        assert!(e(&[[0.0, 0.0], [f64::NAN, 0.0], [0.0, 1.0]]).contains("not finite"));
        // A pentagram: a left turn at every vertex, but it winds twice.
        let star: Vec<[f64; 2]> = (0..5)
            .map(|k| {
                let a = std::f64::consts::TAU * (2 * k) as f64 / 5.0;
                [a.cos(), a.sin()]
            })
            .collect();
        assert!(e(&star).contains("more than once"), "{}", e(&star));
    }
}

/// The torsional rows of the contact wrench cone of a rectangular sole (Caron, Pham, Nakamura,
/// "Stability of surface contacts for humanoid robots: closed-form formulae of the contact
/// wrench cone for rectangular support areas", ICRA 2015, its torsion bounds): the yaw moments that
/// point contacts with friction `μ` at the four corners of a rectangle can exert, given the
/// rest of the wrench. With the moment `τ` taken about the rectangle's centre O and (X, Y) its
/// half-lengths,
///
/// ```text
/// −μ(X+Y) f_z + |Y f_x − μ τ_x| + |X f_y − μ τ_y|  ≤  τ_z  ≤  μ(X+Y) f_z − |Y f_x + μ τ_x| − |X f_y + μ τ_y|
/// ```
///
/// so the yaw capacity vanishes as the CoP reaches a corner (a sole pressing on one corner
/// pivots about it), which a fixed `|n_z| ≤ γ f_z` does not see. Caron's corners carry friction
/// pyramids `|f_x|, |f_y| ≤ μ f_z`; pass `μ/√2` (the pyramid inscribed in the cone) to stay
/// inside true Coulomb cones.
///
/// Returns the 8 rows `a · y ≤ 0` on the sole-frame wrench `y = [f; n]` with the moment `n`
/// about the sole frame origin (`τ = n − c × f`, `c` = the centre).
pub fn rectangle_torsion_rows(centre: &Vector2<f64>, half: &Vector2<f64>, mu: f64) -> [[f64; 6]; 8] {
    let (cx, cy, x, y) = (centre.x, centre.y, half.x, half.y);
    // τ_x = n_x − c_y f_z, τ_y = n_y + c_x f_z, τ_z = n_z − c_x f_y + c_y f_x (as coefficient rows).
    let tx = [0.0, 0.0, -cy, 1.0, 0.0, 0.0];
    let ty = [0.0, 0.0, cx, 0.0, 1.0, 0.0];
    let tz = [cy, -cx, 0.0, 0.0, 0.0, 1.0];
    let fx = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let fy = [0.0, 1.0, 0.0, 0.0, 0.0, 0.0];
    let fz = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
    let mut rows = [[0.0; 6]; 8];
    let mut r = 0;
    // side = −1: τ_min − τ_z ≤ 0 (the moment terms enter with −μ); side = +1: τ_z − τ_max ≤ 0.
    for side in [-1.0, 1.0] {
        for s1 in [-1.0, 1.0] {
            for s2 in [-1.0, 1.0] {
                for c in 0..6 {
                    rows[r][c] = side * tz[c] - mu * (x + y) * fz[c]
                        + s1 * (y * fx[c] + side * mu * tx[c])
                        + s2 * (x * fy[c] + side * mu * ty[c]);
                }
                r += 1;
            }
        }
    }
    rows
}

#[cfg(test)]
mod torsion_tests {
    use super::*;

    /// Net sole-frame wrench (moment about the sole origin) of point forces at the rectangle's
    /// corners.
    fn wrench(centre: &Vector2<f64>, half: &Vector2<f64>, forces: &[[f64; 3]; 4]) -> [f64; 6] {
        let mut w = [0.0; 6];
        for (i, f) in forces.iter().enumerate() {
            let (sx, sy) = ([-1.0, 1.0, 1.0, -1.0][i], [-1.0, -1.0, 1.0, 1.0][i]);
            let p = [centre.x + sx * half.x, centre.y + sy * half.y, 0.0];
            w[0] += f[0];
            w[1] += f[1];
            w[2] += f[2];
            w[3] += p[1] * f[2] - p[2] * f[1];
            w[4] += p[2] * f[0] - p[0] * f[2];
            w[5] += p[0] * f[1] - p[1] * f[0];
        }
        w
    }

    fn dot(a: &[f64; 6], w: &[f64; 6]) -> f64 {
        a.iter().zip(w).map(|(a, w)| a * w).sum()
    }

    /// Every wrench that friction pyramids at the four corners can give satisfies the 8 rows, and
    /// the rows are tight: a pure yaw at the centre reaches μ (X + Y) f_z exactly, and with every
    /// corner force but one zero (the CoP at that corner) no yaw moment is left.
    #[test]
    fn rectangle_rows_hold_every_corner_wrench_and_are_tight() {
        let (c, h, mu) = (Vector2::new(0.009, 0.0), Vector2::new(0.049, 0.0315), 0.4);
        let rows = rectangle_torsion_rows(&c, &h, mu);
        let mut state = 12345u64;
        let mut rand = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64) / ((1u64 << 53) as f64)
        };
        for _ in 0..2000 {
            let mut forces = [[0.0; 3]; 4];
            for f in &mut forces {
                let fz = rand() * 10.0;
                // Often on the pyramid's boundary, where the rows are tight.
                let (a, b) = (2.0 * rand() - 1.0, 2.0 * rand() - 1.0);
                let (a, b) = if rand() < 0.5 { (a.signum(), b.signum()) } else { (a, b) };
                *f = [a * mu * fz, b * mu * fz, fz];
            }
            let w = wrench(&c, &h, &forces);
            for a in &rows {
                assert!(dot(a, &w) <= 1e-12, "row {a:?} on {w:?}: {}", dot(a, &w));
            }
        }
        // Pure yaw: corner forces tangent to the rectangle's diagonal directions.
        let fz = 1.0;
        let t = mu * fz;
        let forces = [[t, -t, fz], [t, t, fz], [-t, t, fz], [-t, -t, fz]];
        let w = wrench(&c, &h, &forces);
        let tau_z_centre = w[5] - c.x * w[1] + c.y * w[0];
        assert!((tau_z_centre - mu * (h.x + h.y) * 4.0 * fz).abs() < 1e-12, "{tau_z_centre}");
        assert!(rows.iter().map(|a| dot(a, &w)).fold(f64::MIN, f64::max).abs() < 1e-12);
        // CoP at the corner (+X, +Y), no horizontal force: the yaw moment must be 0 exactly.
        let forces = [[0.0; 3], [0.0; 3], [0.0, 0.0, fz], [0.0; 3]];
        let mut w = wrench(&c, &h, &forces);
        for a in &rows {
            assert!(dot(a, &w).abs() < 1e-12 || dot(a, &w) < 0.0);
        }
        w[5] += 1e-6;
        assert!(rows.iter().any(|a| dot(a, &w) > 0.0), "a yaw moment at a corner CoP is refused");
    }
}
