//! Mesh visuals: the STL files of a model's `<mesh>` visuals, found ([`resolve_mesh_uri`]),
//! read and prepared once, for the renderer to upload ([`super::Renderer::with_robot`]).
//!
//! Each file becomes one mesh in the renderer's unit frame: its bounding box mapped onto
//! [-1, 1]³ (the incremental frames bound every instance by the image of that cube), with
//! normals from the triangles' winding (the normals stored in STL files are often zero or
//! wrong), smooth across edges under [`CREASE_DEG`] and sharp across the others. A visual is
//! then one instance of its file's mesh: its model matrix is the body pose, the visual origin,
//! the URDF scale and the box of the file. Visuals of one file share its mesh; a scale with a
//! negative determinant (a mirrored part, `scale="1 -1 1"`) uses a second mesh of the same file
//! with the winding reversed and the normals turned, so that its faces stay outward.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Matrix4, Point3, Vector3};
use rns_control::{Geometry, Model};

use crate::meshes::{Mesh, Vertex};
use crate::stl;

/// Edges between faces that meet at less than this angle (degrees) are shaded smooth.
pub(crate) const CREASE_DEG: f32 = 40.0;

/// Finds the file a URDF mesh URI names, or `None` when there is none.
///
/// * `package://<pkg>/<rest>`: the longest suffix of `<pkg>/<rest>` that exists as a file
///   under `folder`, so `package://example-robot-data/robots/g1_description/meshes/pelvis.STL`
///   finds `<folder>/meshes/pelvis.STL` (or `<folder>/pelvis.STL`, failing that). A URI with a
///   `..` component finds nothing.
/// * `file://<path>`: that path (`file:///abs/x.stl`, `file://localhost/abs/x.stl`; `%20` and
///   other escapes decoded); a relative one against `folder`.
/// * a plain path: against `folder` when relative.
/// * any other scheme (`http://`, `model://`): nothing.
///
/// `folder` is the robot's folder: by default the URDF file's (see [`RobotMeshes::load`]).
pub fn resolve_mesh_uri(uri: &str, folder: &Path) -> Option<PathBuf> {
    resolve(uri, folder, folder).ok()
}

/// [`resolve_mesh_uri`] with a reason when nothing is found; `package://` URIs are looked up
/// under `package_root`, relative paths under `urdf_dir`.
fn resolve(uri: &str, package_root: &Path, urdf_dir: &Path) -> Result<PathBuf, String> {
    let existing = |p: PathBuf| {
        if p.is_file() {
            Ok(p)
        } else {
            Err(format!("file not found: {}", p.display()))
        }
    };
    if let Some(rest) = uri.strip_prefix("package://") {
        let parts: Vec<&str> = rest.split(['/', '\\']).filter(|p| !p.is_empty() && *p != ".").collect();
        if parts.contains(&"..") {
            return Err("a package:// URI must not contain \"..\"".to_string());
        }
        if parts.is_empty() {
            return Err("the package:// URI names no file".to_string());
        }
        for start in 0..parts.len() {
            let candidate = parts[start..].iter().fold(package_root.to_path_buf(), |p, s| p.join(s));
            if candidate.is_file() {
                return Ok(candidate);
            }
        }
        return Err(format!(
            "file not found: looked for {} under {}, and for every shorter end of that path down to {}",
            parts.join("/"),
            package_root.display(),
            parts[parts.len() - 1]
        ));
    }
    if let Some(rest) = uri.strip_prefix("file://") {
        let decoded = percent_decode(rest)?;
        let path = match decoded.strip_prefix("localhost") {
            Some(abs) if abs.starts_with('/') => abs,
            _ => decoded.as_str(),
        };
        let p = Path::new(path);
        return existing(if p.is_absolute() { p.to_path_buf() } else { urdf_dir.join(p) });
    }
    if let Some((scheme, _)) = uri.split_once("://") {
        return Err(format!(
            "unsupported URI scheme \"{scheme}://\" (package://, file:// and plain paths are resolved)"
        ));
    }
    if uri.is_empty() {
        return Err("the file name is empty".to_string());
    }
    let p = Path::new(uri);
    existing(if p.is_absolute() { p.to_path_buf() } else { urdf_dir.join(p) })
}

/// `%XX` escapes of a `file://` URI, decoded.
fn percent_decode(s: &str) -> Result<String, String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = b.get(i + 1..i + 3).and_then(|h| std::str::from_utf8(h).ok());
            match hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                Some(v) => out.push(v),
                None => return Err(format!("bad %-escape in the file:// URI {s:?}")),
            }
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| format!("the file:// URI {s:?} does not decode to UTF-8"))
}

/// One file's mesh in the unit frame: positions in [-1, 1]³ (`centre + half ⊙ p` in the file's
/// frame), normals for that frame.
pub(crate) struct MeshFile {
    pub mesh: Mesh,
    centre: Vector3<f32>,
    half: Vector3<f32>,
    triangles: usize,
}

/// How one visual is drawn: mesh `variant` of the renderer's robot meshes, with `local` (the
/// URDF scale and the file's box) after the visual's pose.
#[derive(Clone, Copy, Debug)]
pub(crate) struct VisualMesh {
    pub variant: u32,
    pub local: Matrix4<f32>,
    /// Half diagonal of the scaled box: bounds the mesh around its centre.
    pub radius: f32,
}

/// Per visual of a model (in `Model::bodies()` order), how it is drawn.
#[derive(Clone, Debug, Default)]
pub(crate) struct MeshTable {
    /// Index in `visuals` of each body's first visual.
    body_start: Vec<u32>,
    visuals: Vec<Option<VisualMesh>>,
}

/// Where a scene's mesh instance leads.
pub(crate) enum Lookup<'a> {
    Drawn(&'a VisualMesh),
    /// A visual of the model whose file could not be loaded (reported when loading).
    NotLoaded,
    /// No visual of the model the meshes were loaded for.
    Unknown,
}

impl MeshTable {
    /// One body with these visuals: for tests.
    #[cfg(test)]
    pub(crate) fn one_body(visuals: Vec<Option<VisualMesh>>) -> MeshTable {
        MeshTable { body_start: vec![0], visuals }
    }

    pub fn get(&self, body: usize, visual: usize) -> Lookup<'_> {
        let Some(&start) = self.body_start.get(body) else { return Lookup::Unknown };
        let end = self.body_start.get(body + 1).map_or(self.visuals.len(), |&e| e as usize);
        if visual >= end - start as usize {
            return Lookup::Unknown;
        }
        match &self.visuals[start as usize + visual] {
            Some(v) => Lookup::Drawn(v),
            None => Lookup::NotLoaded,
        }
    }
}

/// The mesh visuals of a model, read from their files once: what [`super::Renderer`] uploads
/// ([`super::Renderer::with_robot`], [`super::Renderer::set_robot_meshes`]) to draw the
/// [`super::Shape::Mesh`] instances of [`super::robot_instances`].
///
/// STL files only, binary or ASCII. A visual whose file cannot be found or read, or is in
/// another format (`.dae`, `.obj`), is not drawn and is reported in [`RobotMeshes::warnings`]:
/// one line per file.
#[derive(Default)]
pub struct RobotMeshes {
    files: Vec<MeshFile>,
    /// The meshes to upload: (file, mirrored), in first-use order.
    variants: Vec<(u32, bool)>,
    table: MeshTable,
    warnings: Vec<String>,
    triangles_drawn: usize,
}

/// A URI's outcome while loading: its file's index, or why not, and the links that use it.
struct UriUse<'a> {
    file: Result<u32, String>,
    links: Vec<&'a str>,
}

impl RobotMeshes {
    /// Reads the mesh files of `model`'s visuals. `package://` URIs are resolved under
    /// `mesh_root`, by default the folder of the URDF file (`Model::source()`), relative paths
    /// under the URDF file's folder ([`resolve_mesh_uri`]). Never fails: what cannot be loaded
    /// is left out and reported in [`RobotMeshes::warnings`].
    pub fn load(model: &Model, mesh_root: Option<&Path>) -> RobotMeshes {
        let source = model.source();
        let urdf_dir = Path::new(source).parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let package_root = mesh_root.unwrap_or(urdf_dir);
        let mut out = RobotMeshes::default();
        let mut uris: Vec<(&str, UriUse<'_>)> = Vec::new();
        let mut by_uri: HashMap<&str, usize> = HashMap::new();
        let mut by_path: HashMap<PathBuf, u32> = HashMap::new();
        let mut variant_of: HashMap<(u32, bool), u32> = HashMap::new();
        let mut long_headers: Vec<(PathBuf, usize)> = Vec::new();
        for body in model.bodies() {
            out.table.body_start.push(out.table.visuals.len() as u32);
            for visual in &body.visuals {
                let Geometry::Mesh { filename, scale } = &visual.geometry else {
                    out.table.visuals.push(None);
                    continue;
                };
                let k = *by_uri.entry(filename.as_str()).or_insert_with(|| {
                    let file = resolve_and_read(filename, package_root, urdf_dir).map(|(path, m, header)| {
                        if let Some(i) = by_path.get(&path) {
                            return *i;
                        }
                        if let Some(h) = header {
                            long_headers.push((path.clone(), h));
                        }
                        out.files.push(m);
                        let i = out.files.len() as u32 - 1;
                        by_path.insert(path, i);
                        i
                    });
                    uris.push((filename.as_str(), UriUse { file, links: Vec::new() }));
                    uris.len() - 1
                });
                let entry = &mut uris[k].1;
                let file = match &entry.file {
                    Ok(i) => *i,
                    Err(_) => {
                        if !entry.links.contains(&body.name.as_str()) {
                            entry.links.push(&body.name);
                        }
                        out.table.visuals.push(None);
                        continue;
                    }
                };
                let det = scale.x * scale.y * scale.z;
                let scale: Vector3<f32> = scale.cast();
                if !(det.is_finite() && det != 0.0 && scale.iter().all(|s| s.is_finite() && *s != 0.0)) {
                    out.warnings.push(format!(
                        "{source}: link {}: mesh \"{filename}\" is not drawn: its scale {:?} must be finite and \
                         non-zero",
                        body.name,
                        scale.as_slice()
                    ));
                    out.table.visuals.push(None);
                    continue;
                }
                let mirrored = det < 0.0;
                let variant = *variant_of.entry((file, mirrored)).or_insert_with(|| {
                    out.variants.push((file, mirrored));
                    out.variants.len() as u32 - 1
                });
                let m = &out.files[file as usize];
                let local = Matrix4::new_nonuniform_scaling(&scale)
                    * Matrix4::new_translation(&m.centre)
                    * Matrix4::new_nonuniform_scaling(&m.half);
                let radius = scale.component_mul(&m.half).norm();
                out.triangles_drawn += m.triangles;
                out.table.visuals.push(Some(VisualMesh { variant, local, radius }));
            }
        }
        for (uri, u) in &uris {
            if let Err(reason) = &u.file {
                let links = match u.links.as_slice() {
                    [one] => format!("link {one}"),
                    [first, second] => format!("links {first} and {second}"),
                    [first, rest @ ..] => format!("links {first} and {} more", rest.len()),
                    [] => continue,
                };
                out.warnings.push(format!("{source}: {links}: mesh \"{uri}\" is not drawn: {reason}"));
            }
        }
        if let Some((first, h)) = long_headers.first() {
            let n = long_headers.len();
            out.warnings.push(format!(
                "{source}: {n} STL file{} ha{} a binary header longer than the standard 80 bytes ({h} bytes in {}{}); \
                 drawn anyway, but other STL readers reject such files: rewrite them with an 80-byte header",
                if n == 1 { "" } else { "s" },
                if n == 1 { "s" } else { "ve" },
                first.display(),
                if n == 1 { String::new() } else { format!(" and {} more", n - 1) },
            ));
        }
        out
    }

    /// What could not be loaded, one line per file (and per visual with an unusable scale),
    /// each naming the URDF, the links and the URI; empty when every mesh visual is drawn.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Number of distinct mesh files read.
    pub fn file_count(&self) -> usize {
        self.files.len()
    }

    /// Triangles of the mesh visuals drawn in one frame (each visual counts its file's).
    pub fn triangle_count(&self) -> usize {
        self.triangles_drawn
    }

    /// The world box `(min, max)` around every visual of `model` at `body_poses` (one per body,
    /// as for [`super::robot_instances`]): the loaded meshes by their vertices, primitives by
    /// their boxes; `None` when nothing is drawn. E.g. for standing a robot on the floor (its
    /// lowest point at z = 0) and framing it with a camera.
    pub fn world_bounds(&self, model: &Model, body_poses: &[Isometry3<f64>]) -> Option<(Point3<f64>, Point3<f64>)> {
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        let mut add = |p: Point3<f64>| {
            lo = lo.inf(&p.coords);
            hi = hi.sup(&p.coords);
        };
        for (b, (body, pose)) in model.bodies().iter().zip(body_poses).enumerate() {
            for (v, visual) in body.visuals.iter().enumerate() {
                let world = pose * visual.origin;
                let half = match visual.geometry {
                    Geometry::Box { size } => size * 0.5,
                    Geometry::Cylinder { radius, length } => Vector3::new(radius, radius, 0.5 * length),
                    Geometry::Capsule { radius, length } => Vector3::new(radius, radius, 0.5 * length + radius),
                    Geometry::Sphere { radius } => Vector3::repeat(radius),
                    Geometry::Mesh { .. } => {
                        if let Lookup::Drawn(vm) = self.table.get(b, v) {
                            let (file, _) = self.variants[vm.variant as usize];
                            let m = world.to_homogeneous() * vm.local.cast::<f64>();
                            for p in &self.files[file as usize].mesh.vertices {
                                add(m.transform_point(&Point3::from(Vector3::from(p.pos).cast::<f64>())));
                            }
                        }
                        continue;
                    }
                };
                for k in 0..8 {
                    let s = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
                    add(world * Point3::new(s(1) * half.x, s(2) * half.y, s(4) * half.z));
                }
            }
        }
        (lo.x <= hi.x).then(|| (Point3::from(lo), Point3::from(hi)))
    }

    /// The meshes to upload, in variant order: each file's unit mesh, mirrored or not.
    pub(crate) fn variants(&self) -> impl Iterator<Item = (&Mesh, bool)> {
        self.variants.iter().map(|&(f, mirrored)| (&self.files[f as usize].mesh, mirrored))
    }

    pub(crate) fn table(&self) -> &MeshTable {
        &self.table
    }
}

/// Resolves, checks the format, reads and prepares one file: its path, unit mesh, and the length
/// of its binary header when it is not the standard one.
fn resolve_and_read(
    uri: &str,
    package_root: &Path,
    urdf_dir: &Path,
) -> Result<(PathBuf, MeshFile, Option<usize>), String> {
    // The format from the URI's name: a .dae is refused before it is looked for.
    let name = uri.rsplit(['/', '\\']).next().unwrap_or(uri);
    match name.rsplit_once('.') {
        Some((_, ext)) if ext.eq_ignore_ascii_case("stl") => {}
        Some((_, ext)) => {
            return Err(format!("unsupported mesh format \".{ext}\": the renderer reads STL files only"));
        }
        None => return Err("the file name has no extension: the renderer reads .stl files only".to_string()),
    }
    let path = resolve(uri, package_root, urdf_dir)?;
    let bytes = std::fs::read(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let stl = stl::read(&bytes).map_err(|e| format!("{}: {e}", path.display()))?;
    let mesh = unit_mesh(&stl).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok((path, mesh, stl.header_len))
}

/// The unit-frame mesh of an STL file: one vertex per triangle corner, with the normal of its
/// triangle averaged (area-weighted) over the triangles around that corner that meet it at less
/// than [`CREASE_DEG`]. Triangles of zero area are left out.
pub(crate) fn unit_mesh(stl: &stl::Stl) -> Result<MeshFile, String> {
    let pos: Vec<Vector3<f32>> = stl.positions.iter().map(|p| Vector3::from(*p)).collect();
    let mut lo = Vector3::repeat(f32::INFINITY);
    let mut hi = Vector3::repeat(f32::NEG_INFINITY);
    for t in &stl.triangles {
        for &i in t {
            lo = lo.inf(&pos[i as usize]);
            hi = hi.sup(&pos[i as usize]);
        }
    }
    let centre = 0.5 * (lo + hi);
    let half = 0.5 * (hi - lo);
    let size = half.max();
    // (The coordinates are finite: `stl::read` checks.)
    if size <= 0.0 {
        return Err("all its vertices are one point".to_string());
    }
    // A flat part keeps a thin box, so the unit frame stays invertible.
    let half = half.map(|h| h.max(1e-4 * size));
    // Face normals, |n| = twice the area; those of (numerically) zero area are dropped.
    let area_floor = 1e-12 * size * size;
    let faces: Vec<([u32; 3], Vector3<f32>)> = stl
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| pos[i as usize]);
            (*t, (b - a).cross(&(c - a)))
        })
        .filter(|(_, n)| n.norm() > area_floor)
        .collect();
    if faces.is_empty() {
        return Err("every triangle has zero area".to_string());
    }
    // Triangles around each vertex (compressed rows).
    let mut start = vec![0u32; pos.len() + 1];
    for (t, _) in &faces {
        for &i in t {
            start[i as usize + 1] += 1;
        }
    }
    for i in 0..pos.len() {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut around = vec![0u32; 3 * faces.len()];
    for (f, (t, _)) in faces.iter().enumerate() {
        for &i in t {
            around[fill[i as usize] as usize] = f as u32;
            fill[i as usize] += 1;
        }
    }
    let cos_crease = CREASE_DEG.to_radians().cos();
    let unit: Vec<Vector3<f32>> = faces.iter().map(|(_, n)| n.normalize()).collect();
    let mut mesh = Mesh { vertices: Vec::with_capacity(3 * faces.len()), indices: Vec::with_capacity(3 * faces.len()) };
    for (f, (t, n)) in faces.iter().enumerate() {
        for &i in t {
            let mut sum = *n;
            for &g in &around[start[i as usize] as usize..start[i as usize + 1] as usize] {
                if g as usize != f && unit[g as usize].dot(&unit[f]) >= cos_crease {
                    sum += faces[g as usize].1;
                }
            }
            // Normals of the unit frame: the file's times the box (inverse transpose of 1/half).
            let normal = sum.component_mul(&half).normalize();
            let p = (pos[i as usize] - centre).component_div(&half).map(|c| c.clamp(-1.0, 1.0));
            mesh.indices.push(mesh.vertices.len() as u32);
            mesh.vertices.push(Vertex { pos: p.into(), normal: normal.into() });
        }
    }
    Ok(MeshFile { mesh, centre, half, triangles: faces.len() })
}

/// `mesh` seen in a mirror (drawn with a model matrix of negative determinant): every triangle
/// wound the other way and every normal turned, so that after the mirroring the faces are
/// counter-clockwise from outside again and the normals outward.
pub(crate) fn mirrored(mesh: &Mesh) -> Mesh {
    let vertices = mesh.vertices.iter().map(|v| Vertex { pos: v.pos, normal: v.normal.map(|c| -c) }).collect();
    let indices = mesh.indices.chunks_exact(3).flat_map(|t| [t[0], t[2], t[1]]).collect();
    Mesh { vertices, indices }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stl::{binary, tetrahedron};

    /// A fresh folder under the system's temporary folder, removed when dropped.
    struct TempDir(PathBuf);

    impl TempDir {
        fn new(name: &str) -> TempDir {
            let dir = std::env::temp_dir().join(format!("rns-render-unit-{name}-{}", std::process::id()));
            let _ = std::fs::remove_dir_all(&dir);
            std::fs::create_dir_all(&dir).unwrap();
            TempDir(dir)
        }

        fn file(&self, rel: &str) -> PathBuf {
            let p = self.0.join(rel);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(&p, b"x").unwrap();
            p
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    #[test]
    fn package_uris_find_the_longest_suffix_under_the_folder() {
        let d = TempDir::new("package");
        let short = d.file("meshes/pelvis.STL");
        let uri = "package://example-robot-data/robots/g1_description/meshes/pelvis.STL";
        assert_eq!(resolve_mesh_uri(uri, &d.0), Some(short));
        // A longer suffix wins over a shorter one.
        let long = d.file("g1_description/meshes/pelvis.STL");
        assert_eq!(resolve_mesh_uri(uri, &d.0), Some(long));
        // The file name alone is the shortest suffix.
        let alone = d.file("knee.stl");
        assert_eq!(resolve_mesh_uri("package://pkg/meshes/v2/knee.stl", &d.0), Some(alone));
        assert_eq!(resolve_mesh_uri("package://pkg/meshes/none.stl", &d.0), None);
        assert_eq!(resolve_mesh_uri("package://pkg/../meshes/pelvis.STL", &d.0), None, "no way out of the folder");
        assert_eq!(resolve_mesh_uri("package://", &d.0), None);
        let err = resolve("package://pkg/meshes/none.stl", &d.0, &d.0).unwrap_err();
        assert!(err.contains("pkg/meshes/none.stl") && err.contains(&d.0.display().to_string()), "{err}");
    }

    #[test]
    fn file_uris_and_plain_paths() {
        let d = TempDir::new("file");
        let p = d.file("meshes/a b.stl");
        let abs = p.display().to_string();
        assert_eq!(resolve_mesh_uri(&format!("file://{abs}"), Path::new("/nowhere")), Some(p.clone()));
        assert_eq!(resolve_mesh_uri(&format!("file://localhost{abs}"), Path::new("/nowhere")), Some(p.clone()));
        let escaped = abs.replace(' ', "%20");
        assert_eq!(resolve_mesh_uri(&format!("file://{escaped}"), Path::new("/nowhere")), Some(p.clone()));
        assert_eq!(resolve_mesh_uri("file://meshes/a%20b.stl", &d.0), Some(p.clone()), "relative: under the folder");
        assert_eq!(resolve_mesh_uri("meshes/a b.stl", &d.0), Some(p.clone()));
        assert_eq!(resolve_mesh_uri(&abs, Path::new("/nowhere")), Some(p));
        for bad in ["meshes/none.stl", "file://%zz.stl", "http://host/a.stl", "model://a/meshes/a b.stl", ""] {
            assert_eq!(resolve_mesh_uri(bad, &d.0), None, "{bad}");
        }
        assert!(resolve("http://host/a.stl", &d.0, &d.0).unwrap_err().contains("unsupported URI scheme"));
    }

    fn stl_of(triangles: &[[[f32; 3]; 3]]) -> stl::Stl {
        stl::read(&binary(b"", triangles)).unwrap()
    }

    /// In the file's frame (`centre + half ⊙ p`) with normals mapped back (`n / half`).
    fn file_frame(m: &MeshFile) -> Vec<(Vector3<f32>, Vector3<f32>)> {
        m.mesh
            .vertices
            .iter()
            .map(|v| {
                let p = m.centre + m.half.component_mul(&Vector3::from(v.pos));
                (p, Vector3::from(v.normal).component_div(&m.half).normalize())
            })
            .collect()
    }

    #[test]
    fn unit_meshes_fill_the_unit_cube_with_outward_normals_from_the_winding() {
        // The file's own normals are zero (binary) or wrong (ASCII): the winding decides.
        for bytes in [binary(b"", &tetrahedron()), stl::ascii("solid t", &tetrahedron())] {
            let m = unit_mesh(&stl::read(&bytes).unwrap()).unwrap();
            assert_eq!(m.triangles, 4);
            assert_eq!(m.mesh.vertices.len(), 12, "one vertex per corner");
            for v in &m.mesh.vertices {
                assert!(v.pos.iter().all(|c| c.abs() <= 1.0), "{:?} outside [-1, 1]³", v.pos);
            }
            let lo = m.mesh.vertices.iter().fold(f32::INFINITY, |a, v| a.min(v.pos[0]));
            assert_eq!(lo, -1.0, "the box is the file's box");
            let centroid = Vector3::new(0.25, 0.25, 0.25);
            let verts = file_frame(&m);
            for t in verts.chunks_exact(3) {
                let face = (t[1].0 - t[0].0).cross(&(t[2].0 - t[0].0)).normalize();
                let mid = (t[0].0 + t[1].0 + t[2].0) / 3.0;
                assert!(face.dot(&(mid - centroid)) > 0.0, "counter-clockwise from outside");
                // The tetrahedron's edges are sharp (70.5° and more): each corner has its face's normal.
                for (_, n) in t {
                    assert!((n - face).norm() < 1e-5, "{n} vs face {face}");
                }
            }
        }
    }

    #[test]
    fn gentle_edges_are_smooth_and_creases_stay_sharp() {
        // Two triangles sharing the edge (0,0,0)-(1,0,0), folded by `deg`.
        for (deg, smooth) in [(10.0f32, true), (60.0, false)] {
            let a = deg.to_radians();
            let up = [0.0, -a.sin(), a.cos()];
            let t = [
                [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 1.0, 0.0]],
                [[1.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.5, -up[2], up[1]]],
            ];
            let m = unit_mesh(&stl_of(&t)).unwrap();
            let v = file_frame(&m);
            // The shared corner (0,0,0) in each triangle.
            let n0 = v[0].1;
            let n1 = v[4].1;
            assert_eq!(smooth, (n0 - n1).norm() < 1e-5, "{deg}°: {n0} and {n1}");
            assert!(n0.z > 0.0 && n1.z > 0.0);
        }
    }

    #[test]
    fn degenerate_files_are_errors() {
        let err = |t: [[f32; 3]; 3]| match unit_mesh(&stl_of(&[t])) {
            Ok(_) => panic!("{t:?} is no mesh"),
            Err(e) => e,
        };
        assert!(err([[0.5, 0.5, 0.5]; 3]).contains("one point"));
        assert!(err([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]]).contains("zero area"));
        // A flat part keeps a thin but invertible box.
        let flat = unit_mesh(&stl_of(&[[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]])).unwrap();
        assert!(flat.half.z > 0.0 && flat.mesh.vertices.iter().all(|v| v.normal[2] > 0.99));
    }

    /// The shader's normal: the cofactor of the model matrix's 3×3 part times the vertex normal
    /// (`vs_mesh` in scene.wgsl).
    fn shader_normal(m: &Matrix4<f32>, n: [f32; 3]) -> Vector3<f32> {
        let c = |j: usize| Vector3::new(m[(0, j)], m[(1, j)], m[(2, j)]);
        c(1).cross(&c(2)) * n[0] + c(2).cross(&c(0)) * n[1] + c(0).cross(&c(1)) * n[2]
    }

    /// A part mirrored by its scale (`1 -1 1`) is drawn from the mirrored mesh: after the model
    /// matrix its triangles are counter-clockwise from outside (back faces are culled) and its
    /// normals outward, as the same part mirrored in the file and drawn unscaled.
    #[test]
    fn mirrored_meshes_stay_outward() {
        let file = unit_mesh(&stl_of(&tetrahedron())).unwrap();
        for scale in [Vector3::new(1.0, -1.0, 1.0), Vector3::new(-2.0, 0.5, 1.0), Vector3::new(-1.0, -1.0, -1.0)] {
            let mirrored_scale = scale.x * scale.y * scale.z < 0.0;
            let mesh = if mirrored_scale { mirrored(&file.mesh) } else { file.mesh.clone() };
            let local = Matrix4::new_nonuniform_scaling(&scale)
                * Matrix4::new_translation(&file.centre)
                * Matrix4::new_nonuniform_scaling(&file.half);
            let pose = Isometry3::new(Vector3::new(0.1, 0.2, 0.3), Vector3::new(0.4, -0.2, 0.9)).to_homogeneous();
            let m = pose * local;
            let world = |i: u32| m.transform_point(&Point3::from(Vector3::from(mesh.vertices[i as usize].pos))).coords;
            let centroid =
                (0..mesh.vertices.len() as u32).map(world).sum::<Vector3<f32>>() / mesh.vertices.len() as f32;
            for t in mesh.indices.chunks_exact(3) {
                let (a, b, c) = (world(t[0]), world(t[1]), world(t[2]));
                let face = (b - a).cross(&(c - a));
                let out = (a + b + c) / 3.0 - centroid;
                assert!(face.dot(&out) > 0.0, "scale {scale:?}: triangle {t:?} wound inward");
                for &i in t {
                    let n = shader_normal(&m, mesh.vertices[i as usize].normal);
                    assert!(n.dot(&face) > 0.0, "scale {scale:?}: normal against its face");
                }
            }
        }
    }

    #[test]
    fn mirrored_reverses_the_winding_and_turns_the_normals() {
        let file = unit_mesh(&stl_of(&tetrahedron())).unwrap();
        let m = mirrored(&file.mesh);
        assert_eq!(m.indices[..3], [file.mesh.indices[0], file.mesh.indices[2], file.mesh.indices[1]]);
        for (a, b) in m.vertices.iter().zip(&file.mesh.vertices) {
            assert_eq!(a.pos, b.pos);
            assert_eq!(a.normal, b.normal.map(|c| -c));
        }
    }

    #[test]
    fn the_table_tells_drawn_not_loaded_and_unknown_apart() {
        let vm = VisualMesh { variant: 0, local: Matrix4::identity(), radius: 1.0 };
        // Body 0: a primitive and a mesh; body 1: no visual; body 2: a mesh that did not load.
        let t = MeshTable { body_start: vec![0, 2, 2], visuals: vec![None, Some(vm), None] };
        assert!(matches!(t.get(0, 1), Lookup::Drawn(_)));
        assert!(matches!(t.get(0, 0), Lookup::NotLoaded));
        assert!(matches!(t.get(2, 0), Lookup::NotLoaded));
        for (b, v) in [(0, 2), (1, 0), (2, 1), (3, 0), (usize::MAX, usize::MAX)] {
            assert!(matches!(t.get(b, v), Lookup::Unknown), "({b}, {v})");
        }
    }
}
