//! Unit meshes, instanced with a per-instance model matrix. Triangles are counter-clockwise
//! seen from outside (wgpu's default front face), so back faces can be culled.

use std::f32::consts::TAU;

/// One mesh vertex: position and outward unit normal in the unit mesh frame.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct Vertex {
    pub pos: [f32; 3],
    pub normal: [f32; 3],
}

/// Indexed triangle list.
#[derive(Clone)]
pub(crate) struct Mesh {
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
}

impl Mesh {
    fn new() -> Self {
        Mesh { vertices: Vec::new(), indices: Vec::new() }
    }

    fn vertex(&mut self, pos: [f32; 3], normal: [f32; 3]) -> u32 {
        self.vertices.push(Vertex { pos, normal });
        (self.vertices.len() - 1) as u32
    }
}

/// Segments around cylinders, cones and spheres: smooth at 640×480 for the robot's size.
pub(crate) const SEGMENTS: usize = 20;
/// Segments of the low-detail variants, used for parts a few pixels across (stripe tubes,
/// far joints): triangle count, not pixels, dominates software rasterisers with MSAA.
pub(crate) const SEGMENTS_LOW: usize = 10;

/// Cube [-1, 1]³ with flat faces (4 own vertices per face so normals are sharp).
pub(crate) fn unit_box() -> Mesh {
    let mut m = Mesh::new();
    // (normal, u, v) with u × v = normal so (0,1,2),(0,2,3) over corners
    // -u-v, +u-v, +u+v, -u+v is counter-clockwise seen from outside.
    let faces: [([f32; 3], [f32; 3], [f32; 3]); 6] = [
        ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]),
        ([-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
        ([0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
        ([0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ([0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]),
    ];
    for (n, u, v) in faces {
        let corner =
            |a: f32, b: f32| [n[0] + a * u[0] + b * v[0], n[1] + a * u[1] + b * v[1], n[2] + a * u[2] + b * v[2]];
        let i0 = m.vertex(corner(-1.0, -1.0), n);
        m.vertex(corner(1.0, -1.0), n);
        m.vertex(corner(1.0, 1.0), n);
        m.vertex(corner(-1.0, 1.0), n);
        m.indices.extend_from_slice(&[i0, i0 + 1, i0 + 2, i0, i0 + 2, i0 + 3]);
    }
    m
}

fn ring(k: usize, segments: usize) -> (f32, f32) {
    let a = TAU * k as f32 / segments as f32;
    (a.cos(), a.sin())
}

/// Flat cap at height `z` facing `+z` (`up`) or `-z`.
fn cap(m: &mut Mesh, z: f32, up: bool, segments: usize) {
    let n = [0.0, 0.0, if up { 1.0 } else { -1.0 }];
    let centre = m.vertex([0.0, 0.0, z], n);
    let first = centre + 1;
    for k in 0..segments {
        let (c, s) = ring(k, segments);
        m.vertex([c, s, z], n);
    }
    for k in 0..segments as u32 {
        let a = first + k;
        let b = first + (k + 1) % segments as u32;
        if up {
            m.indices.extend_from_slice(&[centre, a, b]);
        } else {
            m.indices.extend_from_slice(&[centre, b, a]);
        }
    }
}

/// Cylinder of radius 1 along z from -1 to 1, capped, smooth sides.
pub(crate) fn unit_cylinder(segments: usize) -> Mesh {
    let mut m = Mesh::new();
    let first = m.vertices.len() as u32;
    for k in 0..=segments {
        let (c, s) = ring(k, segments);
        m.vertex([c, s, -1.0], [c, s, 0.0]);
        m.vertex([c, s, 1.0], [c, s, 0.0]);
    }
    for k in 0..segments as u32 {
        let b0 = first + 2 * k;
        let t0 = b0 + 1;
        let b1 = b0 + 2;
        let t1 = b0 + 3;
        m.indices.extend_from_slice(&[b0, b1, t1, b0, t1, t0]);
    }
    cap(&mut m, 1.0, true, segments);
    cap(&mut m, -1.0, false, segments);
    m
}

/// Cone with base radius 1 at z = 0 and apex at z = 1 (arrow heads), capped base.
pub(crate) fn unit_cone() -> Mesh {
    let segments = SEGMENTS;
    let mut m = Mesh::new();
    // Side normal of a cone with slope 1: (cos, sin, 1)/√2. The apex is split per segment
    // so each facet's normal is its own.
    let k2 = std::f32::consts::FRAC_1_SQRT_2;
    for k in 0..segments {
        let (c0, s0) = ring(k, segments);
        let (c1, s1) = ring(k + 1, segments);
        let (cm, sm) = {
            let a = TAU * (k as f32 + 0.5) / segments as f32;
            (a.cos(), a.sin())
        };
        let a = m.vertex([c0, s0, 0.0], [c0 * k2, s0 * k2, k2]);
        let b = m.vertex([c1, s1, 0.0], [c1 * k2, s1 * k2, k2]);
        let t = m.vertex([0.0, 0.0, 1.0], [cm * k2, sm * k2, k2]);
        m.indices.extend_from_slice(&[a, b, t]);
    }
    cap(&mut m, 0.0, false, segments);
    m
}

/// UV sphere of radius 1.
pub(crate) fn unit_sphere(segments: usize) -> Mesh {
    let mut m = Mesh::new();
    let rings = segments / 2;
    for i in 0..=rings {
        let theta = std::f32::consts::PI * i as f32 / rings as f32; // from +z down
        let (st, ct) = theta.sin_cos();
        for k in 0..=segments {
            let (c, s) = ring(k, segments);
            let p = [st * c, st * s, ct];
            m.vertex(p, p);
        }
    }
    let row = segments as u32 + 1;
    for i in 0..rings as u32 {
        for k in 0..segments as u32 {
            let a = i * row + k; // upper ring
            let b = a + row; // lower ring
                             // At the poles one of the two triangles has zero area: leave it out.
            if i + 1 < rings as u32 {
                m.indices.extend_from_slice(&[a, b, b + 1]);
            }
            if i > 0 {
                m.indices.extend_from_slice(&[a, b + 1, a + 1]);
            }
        }
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// Every triangle's winding normal must point away from the mesh centre (outward), so
    /// back-face culling keeps the visible side. Tolerance: zero-area triangles at the poles
    /// are skipped; the others are clearly outward (dot > 0).
    fn assert_outward(m: &Mesh, centre: Vector3<f32>) {
        for t in m.indices.chunks(3) {
            let p = |i: u32| Vector3::from(m.vertices[i as usize].pos);
            let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
            let n = (b - a).cross(&(c - a));
            if n.norm() < 1e-9 {
                continue;
            }
            let mid = (a + b + c) / 3.0 - centre;
            assert!(n.dot(&mid) > 0.0, "inward triangle {t:?}");
            // Vertex normals agree with the face side.
            for i in t {
                let vn = Vector3::from(m.vertices[*i as usize].normal);
                assert!(vn.dot(&n) > 0.0, "vertex normal against face {t:?}");
            }
        }
    }

    #[test]
    fn meshes_are_outward_wound() {
        assert_outward(&unit_box(), Vector3::zeros());
        for n in [SEGMENTS, SEGMENTS_LOW] {
            assert_outward(&unit_cylinder(n), Vector3::zeros());
            assert_outward(&unit_sphere(n), Vector3::zeros());
        }
        assert_outward(&unit_cone(), Vector3::new(0.0, 0.0, 0.25));
    }

    /// Incremental frames bound each instance by the image of the cube [-1, 1]³ under its model
    /// matrix (`gpu.rs`, `changed_tiles`): every unit mesh must lie inside it.
    #[test]
    fn unit_meshes_lie_in_the_unit_cube() {
        let mut meshes = vec![unit_box(), unit_cone()];
        for n in [SEGMENTS, SEGMENTS_LOW] {
            meshes.push(unit_cylinder(n));
            meshes.push(unit_sphere(n));
        }
        for m in &meshes {
            for v in &m.vertices {
                assert!(v.pos.iter().all(|c| c.abs() <= 1.0), "vertex {:?} outside [-1, 1]³", v.pos);
            }
        }
    }
}
