//! Scene description (what to draw) and its lowering to per-mesh instance lists.

use nalgebra::{Isometry3, Matrix4, Point3, Translation3, UnitQuaternion, Vector3};

use super::robot_meshes::{Lookup, MeshTable};
use super::RenderError;

/// A solid: a primitive centred on its pose origin, or a mesh visual of the robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// Axis-aligned box in the local frame, `half_extents` along local x, y, z (m).
    Box {
        /// Half sizes along local x, y, z (m), each ≥ 0.
        half_extents: Vector3<f32>,
    },
    /// Cylinder along local z, from `-half_length` to `+half_length` (m).
    Cylinder {
        /// Radius (m), ≥ 0.
        radius: f32,
        /// Half of the length along local z (m), ≥ 0.
        half_length: f32,
    },
    /// Sphere.
    Sphere {
        /// Radius (m), ≥ 0.
        radius: f32,
    },
    /// A mesh visual of the robot: the `visual`-th visual of body `body` of the model
    /// (indices into `Model::bodies()` and its `visuals`), as [`crate::robot_instances`] makes
    /// them. The renderer draws it from the mesh it loaded for that visual
    /// ([`crate::Renderer::with_robot`]), with its URDF scale and the file's own frame after
    /// the instance's pose (the body pose times the visual origin). A renderer that has no mesh
    /// for it leaves it out and says so once in [`crate::Renderer::warnings`].
    Mesh {
        /// Index of the body in `Model::bodies()`.
        body: usize,
        /// Index of the visual in that body's `visuals`.
        visual: usize,
    },
}

/// One solid object: a robot link visual, the wall, a table...
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Instance {
    /// Geometry in the local frame.
    pub shape: Shape,
    /// Local frame in the world.
    pub pose: Isometry3<f32>,
    /// sRGB colour in 0..1; alpha is ignored (everything is opaque).
    pub color: [f32; 4],
}

/// A straight arrow from `origin` to `origin + vector`: cylinder shaft plus cone head.
///
/// The caller chooses the scale: for a force `f` (N) drawn at `s` m/N, pass `vector = s f`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arrow {
    /// Tail of the arrow, world (m).
    pub origin: Point3<f32>,
    /// Tail to tip, world (m). A zero vector draws nothing.
    pub vector: Vector3<f32>,
    /// Shaft radius (m); the head is 2.2× wider and at most 6 shaft radii long (and at most
    /// half the arrow).
    pub radius: f32,
    /// sRGB colour in 0..1.
    pub color: [f32; 4],
}

/// A tube through `points` (segments joined by spheres), e.g. the wiped stripe on the wall.
#[derive(Clone, Debug, PartialEq)]
pub struct Polyline {
    /// Vertices, world (m). Fewer than one point draws nothing; one point draws a sphere.
    pub points: Vec<Point3<f32>>,
    /// Tube radius (m).
    pub radius: f32,
    /// sRGB colour in 0..1.
    pub color: [f32; 4],
}

/// A flat disc lying on the floor, e.g. the CoM ground projection. Discs later in
/// [`Scene::floor_markers`] lie on top of earlier ones.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FloorMarker {
    /// Centre (x, y) on the floor, world (m).
    pub xy: [f32; 2],
    /// Disc radius (m).
    pub radius: f32,
    /// sRGB colour in 0..1.
    pub color: [f32; 4],
}

/// Everything one frame shows. World frame of `docs/conventions.md` (z up, metres).
///
/// `instances` are solid objects. `arrows`, `polylines` and `floor_markers` are annotations:
/// drawn like solids where they are in view, and where a solid hides them (the CoM marker
/// between the legs, the reaction arrow inside the hand, the stripe behind the forearm) drawn
/// again over it at [`ANNOTATION_XRAY_OPACITY`], so they are never lost from view.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// Solid objects.
    pub instances: Vec<Instance>,
    /// z of the infinite floor plane (m); about -0.21 for HOAP-2 standing (feet below the
    /// waist, which is the world origin at t = 0).
    pub floor_height: f32,
    /// Arrows (forces, velocities...).
    pub arrows: Vec<Arrow>,
    /// Tubes (trajectories, the wiped stripe).
    pub polylines: Vec<Polyline>,
    /// Discs on the floor.
    pub floor_markers: Vec<FloorMarker>,
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            instances: Vec::new(),
            floor_height: -0.21,
            arrows: Vec::new(),
            polylines: Vec::new(),
            floor_markers: Vec::new(),
        }
    }
}

/// Opacity of the hidden parts of annotations drawn over what hides them (0..1).
pub const ANNOTATION_XRAY_OPACITY: f32 = 0.55;

/// A pinhole camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position, world (m).
    pub eye: Point3<f32>,
    /// Looked-at point, world (m).
    pub target: Point3<f32>,
    /// Up direction, world (need not be unit, must not be parallel to `target - eye`).
    pub up: Vector3<f32>,
    /// Vertical field of view (degrees), in (0, 180).
    pub fov_y_deg: f32,
}

/// Eye of [`Camera::default`], world frame, m (also the `[render.camera]` default).
pub const DEFAULT_EYE: [f64; 3] = [-0.26, -0.72, 0.18];
/// Target of [`Camera::default`], world frame, m.
pub const DEFAULT_TARGET: [f64; 3] = [0.07, 0.0, 0.0];
/// Vertical field of view of [`Camera::default`], degrees.
pub const DEFAULT_FOV_DEG: f64 = 44.0;

impl Default for Camera {
    /// Behind-right of HOAP-2, a little above the head: the whole robot, the face of the wall
    /// at x ≈ 0.19 m with the hand on it, and the floor at z ≈ -0.21 m are in frame. (A camera
    /// in front of the wall, x > 0.2, would see the wall's back instead of the robot.) The
    /// default of `[render.camera]` in the sandbox config.
    fn default() -> Self {
        Camera {
            eye: Point3::from(nalgebra::Vector3::from(DEFAULT_EYE).cast::<f32>()),
            target: Point3::from(nalgebra::Vector3::from(DEFAULT_TARGET).cast::<f32>()),
            up: Vector3::z(),
            fov_y_deg: DEFAULT_FOV_DEG as f32,
        }
    }
}

impl Camera {
    /// Near clip distance (m): close enough for a camera 5 cm from the robot.
    pub const NEAR: f32 = 0.01;
    /// Far clip distance (m): the floor is faded into the sky long before.
    pub const FAR: f32 = 60.0;

    /// World-to-clip matrix for wgpu's clip space (depth in [0, 1]), right-handed view.
    pub(crate) fn view_proj(&self, aspect: f32) -> Matrix4<f32> {
        let view = Matrix4::look_at_rh(&self.eye, &self.target, &self.up);
        let f = 1.0 / (0.5 * self.fov_y_deg.to_radians()).tan();
        let (n, fa) = (Self::NEAR, Self::FAR);
        #[rustfmt::skip]
        let proj = Matrix4::new(
            f / aspect, 0.0, 0.0, 0.0,
            0.0, f, 0.0, 0.0,
            0.0, 0.0, fa / (n - fa), n * fa / (n - fa),
            0.0, 0.0, -1.0, 0.0,
        );
        proj * view
    }

    pub(crate) fn validate(&self) -> Result<(), RenderError> {
        let finite = self.eye.coords.iter().all(|v| v.is_finite())
            && self.target.coords.iter().all(|v| v.is_finite())
            && self.up.iter().all(|v| v.is_finite());
        if !finite {
            return Err(RenderError::InvalidScene(format!("camera eye/target/up must be finite, got {self:?}")));
        }
        if !(self.fov_y_deg > 0.5 && self.fov_y_deg < 179.0) {
            return Err(RenderError::InvalidScene(format!(
                "camera fov_y_deg = {} must be in (0.5, 179) degrees",
                self.fov_y_deg
            )));
        }
        let forward = self.target - self.eye;
        if forward.norm() < 1e-6 {
            return Err(RenderError::InvalidScene("camera eye and target coincide".to_string()));
        }
        if forward.cross(&self.up).norm() < 1e-6 * forward.norm() * self.up.norm().max(1e-30) {
            return Err(RenderError::InvalidScene(
                "camera up is zero or parallel to the viewing direction".to_string(),
            ));
        }
        Ok(())
    }
}

/// Output size and quality.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderSettings {
    /// Image width (px).
    pub width: u32,
    /// Image height (px).
    pub height: u32,
    /// MSAA sample count: 1 or 4 (guaranteed on every backend); others if the adapter has them.
    /// Always the count asked for, never "the most the adapter has": a driver update that
    /// raises the maximum must not silently change the images or the cost.
    pub msaa: u32,
    /// FXAA (a post-process antialiasing pass over the resolved image) on/off. With `msaa: 1`
    /// it gives edges close to 4× MSAA for a fraction of the cost on a software rasteriser.
    pub fxaa: bool,
    /// Shadow mapping on/off.
    pub shadows: bool,
    /// Side of the square shadow map (px).
    pub shadow_map_size: u32,
}

impl Default for RenderSettings {
    /// 640×480, no MSAA + FXAA, 1024² shadow map (about 0.7 mm per texel over the robot and
    /// the wall, finer than a pixel at this size). See docs/rendering.md (rendering costs) for why.
    fn default() -> Self {
        RenderSettings { width: 640, height: 480, msaa: 1, fxaa: true, shadows: true, shadow_map_size: 1024 }
    }
}

/// Mesh kinds, in instance-buffer order. One draw call each.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum MeshKind {
    Box = 0,
    Cylinder = 1,
    Cone = 2,
    Sphere = 3,
    CylinderLow = 4,
    SphereLow = 5,
}

/// Number of mesh kinds.
pub(crate) const N_KINDS: usize = 6;

/// Level of detail: round parts whose radius projects to fewer than [`Lod::LOW_BELOW_PX`]
/// pixels use the low-detail meshes (the difference is invisible at that size).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Lod {
    pub eye: Vector3<f32>,
    /// Pixels per unit of `radius / distance` (half the image height over tan(fov/2)).
    pub px_per_rad: f32,
}

impl Lod {
    pub const LOW_BELOW_PX: f32 = 6.0;
}

/// Per-instance GPU data: model matrix columns (unit mesh → world) and linear colour.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct InstanceRaw {
    pub model: [[f32; 4]; 4],
    pub color: [f32; 4],
}

/// Reusable per-kind instance lists (cleared, never shrunk, so steady-state frames do not
/// allocate) plus the bounds of what casts shadows. `lists` are the solid objects: one list per
/// [`MeshKind`], then one per robot mesh (`MeshTable`'s variants); `annotations` the arrows,
/// polylines and floor markers, which are drawn a second time where something hides them (see
/// [`Scene`]).
pub(crate) struct InstanceLists {
    pub lists: Vec<Vec<InstanceRaw>>,
    pub annotations: [Vec<InstanceRaw>; N_KINDS],
    /// `None`: always the detailed meshes.
    pub lod: Option<Lod>,
    pub bounds_min: Vector3<f32>,
    pub bounds_max: Vector3<f32>,
    pub any: bool,
    /// Draw spheres that lie inside another solid too (off by default: they show nothing).
    pub keep_enclosed: bool,
    /// Per solid instance of the scene being lowered: a sphere wholly inside another solid
    /// ([`sphere_is_inside`]), not drawn.
    hidden: Vec<bool>,
    /// The robot's mesh visuals: how each is drawn.
    meshes: MeshTable,
    /// Mesh instances of the last scene that [`InstanceLists::meshes`] knows nothing of (not
    /// drawn), and the index of the first.
    pub unknown_meshes: usize,
    pub first_unknown_mesh: usize,
}

impl Default for InstanceLists {
    fn default() -> Self {
        InstanceLists {
            lists: vec![Vec::new(); N_KINDS],
            annotations: Default::default(),
            lod: None,
            bounds_min: Vector3::repeat(f32::MAX),
            bounds_max: Vector3::repeat(f32::MIN),
            any: false,
            keep_enclosed: false,
            hidden: Vec::new(),
            meshes: MeshTable::default(),
            unknown_meshes: 0,
            first_unknown_mesh: 0,
        }
    }
}

/// Whether the sphere (centre `c`, world; `radius`) lies strictly inside the solid `shape`
/// posed at `pose` as the renderer draws it: cylinders are prisms inscribed in their circle,
/// with [`super::meshes::SEGMENTS_LOW`] sides at the coarsest; spheres are not tested as
/// containers. Every sphere mesh lies inside its sphere.
///
/// Such a sphere changes no pixel: every ray from an eye outside the solid meets the solid's
/// surface before the sphere, whatever is drawn first. Nor, in practice, the shadow map: the
/// solid's surface is nearer the light too, by at least the gap between the two, which the
/// depth bias exceeds only on faces the light grazes (the shipped run's frames are the same
/// with and without these spheres: tested).
fn sphere_is_inside(c: &Vector3<f32>, radius: f32, shape: &Shape, pose: &Isometry3<f32>) -> bool {
    let q = pose.inverse_transform_vector(&(c - pose.translation.vector));
    match *shape {
        Shape::Box { half_extents: h } => (0..3).all(|i| q[i].abs() + radius < h[i]),
        Shape::Cylinder { radius: r, half_length } => {
            let inradius = r * (std::f32::consts::PI / super::meshes::SEGMENTS_LOW as f32).cos();
            q.xy().norm() + radius < inradius && q.z.abs() + radius < half_length
        }
        Shape::Sphere { .. } | Shape::Mesh { .. } => false,
    }
}

fn srgb_to_linear(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Names a scene element in error messages ("arrows[2]") without allocating on the happy
/// path, which runs every frame.
struct Item(&'static str, usize);

impl std::fmt::Display for Item {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}[{}]", self.0, self.1)
    }
}

fn check_color(what: &Item, c: &[f32; 4]) -> Result<[f32; 4], RenderError> {
    if c.iter().all(|v| v.is_finite()) {
        Ok([srgb_to_linear(c[0]), srgb_to_linear(c[1]), srgb_to_linear(c[2]), 1.0])
    } else {
        Err(RenderError::InvalidScene(format!("{what}: colour {c:?} must be finite")))
    }
}

fn check_len(what: &Item, name: &str, v: f32) -> Result<(), RenderError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(RenderError::InvalidScene(format!("{what}: {name} = {v} must be finite and >= 0")))
    }
}

fn check_point(what: &Item, p: &Point3<f32>) -> Result<(), RenderError> {
    if p.coords.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(RenderError::InvalidScene(format!("{what}: point {:?} must be finite", p.coords.as_slice())))
    }
}

/// Rotation taking local +z to the unit vector `dir`.
fn z_to(dir: &Vector3<f32>) -> UnitQuaternion<f32> {
    UnitQuaternion::rotation_between(&Vector3::z(), dir).unwrap_or_else(|| {
        // Only fails for dir ≈ -z.
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f32::consts::PI)
    })
}

impl InstanceLists {
    /// Draws the robot's mesh visuals with `table`, whose variants are the meshes after the
    /// [`MeshKind`]s.
    pub fn set_meshes(&mut self, table: MeshTable, variants: usize) {
        self.meshes = table;
        self.lists.resize_with(N_KINDS + variants, Vec::new);
    }

    pub fn clear(&mut self) {
        for l in self.lists.iter_mut().chain(self.annotations.iter_mut()) {
            l.clear();
        }
        self.any = false;
        self.unknown_meshes = 0;
        self.bounds_min = Vector3::repeat(f32::MAX);
        self.bounds_max = Vector3::repeat(f32::MIN);
    }

    /// Adds a unit mesh scaled by `scale` (local axes) then posed by `pose`, to the solid
    /// objects or (`annotation`) to the annotations. `radius` bounds the scaled mesh around the
    /// pose origin (for the shadow frustum).
    fn push(
        &mut self,
        annotation: bool,
        kind: MeshKind,
        pose: &Isometry3<f32>,
        scale: Vector3<f32>,
        radius: f32,
        color: [f32; 4],
    ) {
        if scale.iter().any(|s| *s <= 0.0) {
            return; // degenerate: nothing visible
        }
        let m = pose.to_homogeneous() * Matrix4::new_nonuniform_scaling(&scale);
        let mut model = [[0.0; 4]; 4];
        for (c, col) in model.iter_mut().enumerate() {
            for (r, v) in col.iter_mut().enumerate() {
                *v = m[(r, c)];
            }
        }
        let t = pose.translation.vector;
        let kind = match (kind, self.lod) {
            (MeshKind::Cylinder | MeshKind::Sphere, Some(lod)) => {
                // Cross-section radius (local x = y for both).
                let dist = (t - lod.eye).norm().max(1e-6);
                if scale.x * lod.px_per_rad / dist < Lod::LOW_BELOW_PX {
                    if kind == MeshKind::Sphere {
                        MeshKind::SphereLow
                    } else {
                        MeshKind::CylinderLow
                    }
                } else {
                    kind
                }
            }
            _ => kind,
        };
        // Alpha tells the shader what it is: 1 a solid, 0 an annotation (not shadowed).
        let (lists, alpha): (&mut [Vec<InstanceRaw>], f32) =
            if annotation { (&mut self.annotations, 0.0) } else { (&mut self.lists, 1.0) };
        lists[kind as usize].push(InstanceRaw { model, color: [color[0], color[1], color[2], alpha] });
        self.extend_bounds(&t, radius);
    }

    /// Adds a solid instance of robot mesh `mesh`: `local` (its unit frame to the visual's)
    /// then `pose`.
    fn push_mesh(&mut self, mesh: &super::robot_meshes::VisualMesh, pose: &Isometry3<f32>, color: [f32; 4]) {
        let m = pose.to_homogeneous() * mesh.local;
        let mut model = [[0.0; 4]; 4];
        for (c, col) in model.iter_mut().enumerate() {
            for (r, v) in col.iter_mut().enumerate() {
                *v = m[(r, c)];
            }
        }
        self.lists[N_KINDS + mesh.variant as usize]
            .push(InstanceRaw { model, color: [color[0], color[1], color[2], 1.0] });
        self.extend_bounds(&Vector3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]), mesh.radius);
    }

    fn extend_bounds(&mut self, centre: &Vector3<f32>, radius: f32) {
        let r = Vector3::repeat(radius);
        self.bounds_min = self.bounds_min.inf(&(centre - r));
        self.bounds_max = self.bounds_max.sup(&(centre + r));
        self.any = true;
    }

    /// Fills `hidden`: which spheres of `instances` lie inside another instance.
    fn hide_enclosed_spheres(&mut self, instances: &[Instance]) {
        self.hidden.clear();
        self.hidden.resize(instances.len(), false);
        if self.keep_enclosed {
            return;
        }
        for (i, sphere) in instances.iter().enumerate() {
            let Shape::Sphere { radius } = sphere.shape else { continue };
            if radius <= 0.0 {
                continue; // not drawn anyway, and not in the bounds
            }
            let c = sphere.pose.translation.vector;
            self.hidden[i] = instances.iter().enumerate().any(|(j, solid)| {
                // Cheap rejection first: the solid's bounding ball must hold the sphere.
                let reach = match solid.shape {
                    Shape::Box { half_extents: h } => h.norm(),
                    Shape::Cylinder { radius, half_length } => radius.hypot(half_length),
                    Shape::Sphere { .. } | Shape::Mesh { .. } => return false,
                };
                j != i
                    && (c - solid.pose.translation.vector).norm() + radius < reach
                    && sphere_is_inside(&c, radius, &solid.shape, &solid.pose)
            });
        }
    }

    /// Lowers a scene to instance lists; validates every number first so a bad value is
    /// reported by name instead of drawing garbage.
    pub fn build(&mut self, scene: &Scene) -> Result<(), RenderError> {
        self.clear();
        if !scene.floor_height.is_finite() {
            return Err(RenderError::InvalidScene(format!("floor_height = {} must be finite", scene.floor_height)));
        }
        for (i, inst) in scene.instances.iter().enumerate() {
            let what = Item("instances", i);
            check_color(&what, &inst.color)?;
            let p = &inst.pose;
            if !(p.translation.vector.iter().all(|v| v.is_finite()) && p.rotation.coords.iter().all(|v| v.is_finite()))
            {
                return Err(RenderError::InvalidScene(format!("{what}: pose must be finite, got {p:?}")));
            }
            match inst.shape {
                Shape::Box { half_extents: h } => {
                    for (name, v) in ["half_extents.x", "half_extents.y", "half_extents.z"].iter().zip(h.iter()) {
                        check_len(&what, name, *v)?;
                    }
                }
                Shape::Cylinder { radius, half_length } => {
                    check_len(&what, "radius", radius)?;
                    check_len(&what, "half_length", half_length)?;
                }
                Shape::Sphere { radius } => check_len(&what, "radius", radius)?,
                Shape::Mesh { .. } => {}
            }
        }
        self.hide_enclosed_spheres(&scene.instances);
        for (i, inst) in scene.instances.iter().enumerate() {
            let color = check_color(&Item("instances", i), &inst.color)?;
            let p = &inst.pose;
            if self.hidden[i] {
                // Its bounds still count, so the light frustum is that of the whole scene.
                if let Shape::Sphere { radius } = inst.shape {
                    self.extend_bounds(&p.translation.vector, radius);
                }
                continue;
            }
            match inst.shape {
                Shape::Box { half_extents: h } => self.push(false, MeshKind::Box, p, h, h.norm(), color),
                Shape::Cylinder { radius, half_length } => {
                    let s = Vector3::new(radius, radius, half_length);
                    self.push(false, MeshKind::Cylinder, p, s, s.norm(), color);
                }
                Shape::Sphere { radius } => {
                    self.push(false, MeshKind::Sphere, p, Vector3::repeat(radius), radius, color)
                }
                Shape::Mesh { body, visual } => match self.meshes.get(body, visual) {
                    Lookup::Drawn(mesh) => {
                        let mesh = *mesh;
                        self.push_mesh(&mesh, p, color);
                    }
                    // Reported once, when the meshes were loaded.
                    Lookup::NotLoaded => {}
                    Lookup::Unknown => {
                        if self.unknown_meshes == 0 {
                            self.first_unknown_mesh = i;
                        }
                        self.unknown_meshes += 1;
                    }
                },
            }
        }
        for (i, a) in scene.arrows.iter().enumerate() {
            let what = Item("arrows", i);
            let color = check_color(&what, &a.color)?;
            check_point(&what, &a.origin)?;
            check_point(&what, &Point3::from(a.vector))?;
            check_len(&what, "radius", a.radius)?;
            let len = a.vector.norm();
            if len < 1e-7 || a.radius <= 0.0 {
                continue;
            }
            let dir = a.vector / len;
            let rot = z_to(&dir);
            let head_len = (6.0 * a.radius).min(0.5 * len);
            let head_r = 2.2 * a.radius;
            let shaft_len = len - head_len;
            if shaft_len > 0.0 {
                let c = a.origin + dir * (0.5 * shaft_len);
                let pose = Isometry3::from_parts(Translation3::from(c.coords), rot);
                let s = Vector3::new(a.radius, a.radius, 0.5 * shaft_len);
                self.push(true, MeshKind::Cylinder, &pose, s, s.norm(), color);
            }
            // Unit cone: base radius 1 at z = 0, apex at z = 1.
            let base = a.origin + dir * shaft_len;
            let pose = Isometry3::from_parts(Translation3::from(base.coords), rot);
            let s = Vector3::new(head_r, head_r, head_len);
            self.push(true, MeshKind::Cone, &pose, s, s.norm(), color);
        }
        for (i, pl) in scene.polylines.iter().enumerate() {
            let what = Item("polylines", i);
            let color = check_color(&what, &pl.color)?;
            check_len(&what, "radius", pl.radius)?;
            for p in &pl.points {
                check_point(&what, p)?;
            }
            if pl.radius <= 0.0 {
                continue;
            }
            let r = pl.radius;
            for p in &pl.points {
                let pose = Isometry3::translation(p.x, p.y, p.z);
                self.push(true, MeshKind::Sphere, &pose, Vector3::repeat(r), r, color);
            }
            for w in pl.points.windows(2) {
                let d = w[1] - w[0];
                let len = d.norm();
                if len < 1e-7 {
                    continue;
                }
                let c = w[0] + 0.5 * d;
                let pose = Isometry3::from_parts(Translation3::from(c.coords), z_to(&(d / len)));
                let s = Vector3::new(r, r, 0.5 * len);
                self.push(true, MeshKind::Cylinder, &pose, s, s.norm(), color);
            }
        }
        for (i, m) in scene.floor_markers.iter().enumerate() {
            let what = Item("floor_markers", i);
            let color = check_color(&what, &m.color)?;
            check_len(&what, "radius", m.radius)?;
            if !(m.xy[0].is_finite() && m.xy[1].is_finite()) {
                return Err(RenderError::InvalidScene(format!("{what}: xy {:?} must be finite", m.xy)));
            }
            // A 2 mm thick disc resting on the floor: thick enough to win the depth test
            // against the floor at any sensible distance, thin enough to look flat. Each later
            // marker is 0.5 mm higher, so stacked discs (a dot in a ring) do not fight.
            let half = 0.001 + 0.00025 * i as f32;
            let pose = Isometry3::translation(m.xy[0], m.xy[1], scene.floor_height + half);
            let s = Vector3::new(m.radius, m.radius, half);
            self.push(true, MeshKind::Cylinder, &pose, s, m.radius, color);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arrow_lowers_to_shaft_and_head_with_the_right_length() {
        let scene = Scene {
            arrows: vec![Arrow {
                origin: Point3::new(0.1, 0.2, 0.3),
                vector: Vector3::new(0.0, 0.0, -0.2),
                radius: 0.005,
                color: [1.0, 0.0, 0.0, 1.0],
            }],
            ..Scene::default()
        };
        let mut l = InstanceLists::default();
        l.build(&scene).unwrap();
        assert_eq!(l.annotations[MeshKind::Cylinder as usize].len(), 1);
        assert_eq!(l.annotations[MeshKind::Cone as usize].len(), 1);
        assert!(l.lists.iter().all(|k| k.is_empty()), "an arrow is an annotation, not a solid");
        // Cone apex = base + model * (0,0,1): must land on the arrow tip (0.1, 0.2, 0.1).
        let cone = l.annotations[MeshKind::Cone as usize][0].model;
        let apex: Vec<f32> = (0..3).map(|r| cone[3][r] + cone[2][r]).collect();
        for (a, e) in apex.iter().zip([0.1, 0.2, 0.1]) {
            assert!((a - e).abs() < 1e-6, "apex {apex:?}"); // f32 rounding only
        }
        // Shaft ends where the head starts: 0.2 - 6 * 0.005 = 0.17 m long.
        let shaft = l.annotations[MeshKind::Cylinder as usize][0].model;
        let half = (shaft[2][0].powi(2) + shaft[2][1].powi(2) + shaft[2][2].powi(2)).sqrt();
        assert!((half - 0.085).abs() < 1e-6);
    }

    #[test]
    fn bad_numbers_are_named() {
        let scene = Scene {
            instances: vec![Instance {
                shape: Shape::Sphere { radius: -1.0 },
                pose: Isometry3::identity(),
                color: [1.0; 4],
            }],
            ..Scene::default()
        };
        let err = InstanceLists::default().build(&scene).unwrap_err().to_string();
        assert!(err.contains("instances[0]") && err.contains("radius"), "{err}");
    }

    #[test]
    fn polyline_has_a_sphere_per_point_and_a_cylinder_per_segment() {
        let scene = Scene {
            polylines: vec![Polyline {
                points: vec![
                    Point3::new(0.0, 0.0, 0.0),
                    Point3::new(0.0, 0.1, 0.0),
                    Point3::new(0.0, 0.1, 0.0), // repeated: no segment
                    Point3::new(0.0, 0.2, 0.1),
                ],
                radius: 0.004,
                color: [0.0, 0.0, 1.0, 1.0],
            }],
            ..Scene::default()
        };
        let mut l = InstanceLists::default();
        l.build(&scene).unwrap();
        assert_eq!(l.annotations[MeshKind::Sphere as usize].len(), 4);
        assert_eq!(l.annotations[MeshKind::Cylinder as usize].len(), 2);
    }

    /// A robot mesh instance: its list (after the mesh kinds), its model matrix (pose, then the
    /// unit frame), its bounds for the light; unknown ones counted; and a second frame reuses
    /// every list (the per-frame path does not allocate).
    #[test]
    fn mesh_instances_go_to_their_mesh_list_and_frames_reuse_the_lists() {
        use crate::robot_meshes::{MeshTable, VisualMesh};
        let local = Matrix4::new_translation(&Vector3::new(0.0, 0.1, 0.0))
            * Matrix4::new_nonuniform_scaling(&Vector3::new(0.1, -0.2, 0.3));
        let mesh = VisualMesh { variant: 1, local, radius: 0.4 };
        let mut l = InstanceLists::default();
        l.set_meshes(MeshTable::one_body(vec![None, Some(mesh)]), 2);
        assert_eq!(l.lists.len(), N_KINDS + 2);
        let inst = |visual: usize| Instance {
            shape: Shape::Mesh { body: 0, visual },
            pose: Isometry3::translation(1.0, 2.0, 3.0),
            color: [1.0; 4],
        };
        let scene = Scene { instances: vec![inst(1), inst(0), inst(5), inst(1)], ..Scene::default() };
        l.build(&scene).unwrap();
        assert_eq!(l.lists[N_KINDS + 1].len(), 2);
        assert!(l.lists[..N_KINDS + 1].iter().all(|k| k.is_empty()), "visual 0 did not load: not drawn");
        assert_eq!((l.unknown_meshes, l.first_unknown_mesh), (1, 2), "visual 5 does not exist");
        let m = l.lists[N_KINDS + 1][0].model;
        assert_eq!(m[3][..3], [1.0, 2.1, 3.0], "pose after the unit frame's offset");
        assert_eq!([m[0][0], m[1][1], m[2][2]], [0.1, -0.2, 0.3]);
        assert!((l.bounds_min - Vector3::new(0.6, 1.7, 2.6)).norm() < 1e-6, "{}", l.bounds_min);
        let buffers = |l: &InstanceLists| l.lists.iter().map(|v| (v.as_ptr(), v.capacity())).collect::<Vec<_>>();
        let before = buffers(&l);
        l.build(&scene).unwrap();
        assert_eq!(buffers(&l), before, "the lists of the frame before are reused");
    }

    #[test]
    fn small_round_parts_use_the_low_detail_meshes() {
        let sphere = |r: f32| Instance {
            shape: Shape::Sphere { radius: r },
            pose: Isometry3::translation(1.0, 0.0, 0.0),
            color: [1.0; 4],
        };
        let scene = Scene { instances: vec![sphere(0.003), sphere(0.02)], ..Scene::default() };
        let mut l = InstanceLists { lod: Some(Lod { eye: Vector3::zeros(), px_per_rad: 659.0 }), ..Default::default() };
        l.build(&scene).unwrap();
        // 0.003 m at 1 m → 2 px < 6: low; 0.02 m → 13 px: detailed.
        assert_eq!(l.lists[MeshKind::SphereLow as usize].len(), 1);
        assert_eq!(l.lists[MeshKind::Sphere as usize].len(), 1);
    }
}
