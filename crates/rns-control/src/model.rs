//! The immutable floating-base rigid-body model built from a URDF tree.
//!
//! - The root link (the unique link that is no joint's child) is the 6-DOF floating base,
//!   body 0.
//! - Every movable joint (revolute, continuous, prismatic; 1 DOF each) starts a new body; the
//!   links hanging from it through `fixed` joints are merged into that body (their inertia
//!   lumped at the right place) and stay available as named [`Frame`]s.
//! - **DOF order = order of appearance of the movable joints in the URDF file**
//!   ([`JointIndex`] `k` is `θ[k]`, the column `6 + k` of ν). For HOAP-2 that is RLEG1..6,
//!   LLEG1..6, RARM1..4, LARM1..4. Bodies are kept in a separate topological order (parents
//!   before children) so that a file listing a child joint before its parent still works;
//!   when the file is already topological (HOAP-2), body `k + 1` carries DOF `k`.
//! - A *locked* joint ([`LoadOptions`]) is a movable joint held at a fixed angle: it is merged
//!   like a fixed joint whose origin is the joint's origin moved by that angle (Pinocchio's
//!   reduced model), and is no DOF. `<mimic>` joints are locked by default.

use std::collections::BTreeMap;
use std::path::Path;

use nalgebra::{Isometry3, Matrix3, UnitQuaternion, Vector3};

use crate::error::ModelError;

/// Index of a rigid body of the model (after fixed-joint merging). Body 0 is the floating base.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LinkId(pub(crate) usize);

impl LinkId {
    /// Position in [`Model::bodies`] and in [`Data::body_pose`](crate::Data::body_pose).
    pub fn index(self) -> usize {
        self.0
    }
}

/// How [`Model::from_urdf_file_with`] and [`Model::from_urdf_str_with`] build the model.
/// The default locks the `<mimic>` joints and nothing else.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadOptions {
    /// Movable joints held at a fixed angle and merged into their parent body like fixed
    /// joints (Pinocchio's reduced model): they are no DOF of the model. Each must be a
    /// revolute, continuous or prismatic joint of the URDF.
    pub locked_joints: Vec<String>,
    /// Angle of each locked joint, rad (m for a prismatic joint). A locked joint not named here
    /// is held at 0; a locked `<mimic>` joint not named here at `multiplier · q_leader + offset`,
    /// with its leader's angle: the leader's locked angle when the leader is locked too,
    /// otherwise the leader's entry here, or 0. Entries for joints that stay movable are allowed
    /// and ignored (so a robot's whole posture can be passed). Every name must be a joint of the
    /// URDF or the leader of a `<mimic>`; an angle given here must be finite and, for a joint
    /// with a `<limit>`, within it.
    pub reference_angles: BTreeMap<String, f64>,
    /// Locks every joint with a `<mimic>` (default `true`; a note names them). When `false`,
    /// a mimic joint not in [`locked_joints`](Self::locked_joints) is an independent DOF: its
    /// coupling is ignored, as by Pinocchio's `buildModel` without `mimic`, and a note says so.
    pub lock_mimic_joints: bool,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self { locked_joints: Vec::new(), reference_angles: BTreeMap::new(), lock_mimic_joints: true }
    }
}

/// Index of a named frame (one per URDF link, then those of [`Model::add_frame`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FrameId(pub(crate) usize);

impl FrameId {
    /// Position in [`Model::frames`] and in [`Data::frame_pose`](crate::Data::frame_pose).
    pub fn index(self) -> usize {
        self.0
    }
}

/// DOF index of a movable joint: its coordinate is `θ[index]`, its velocity `ν[6 + index]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct JointIndex(pub(crate) usize);

impl JointIndex {
    /// Index into θ (and into [`Model::joint_names`], [`Model::joint_limits`], ...).
    pub fn index(self) -> usize {
        self.0
    }
}

/// A named frame rigidly attached to a body.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// The URDF link name (or the name given to [`Model::add_frame`]).
    pub name: String,
    /// The body it is attached to.
    pub body: LinkId,
    /// Its placement in the body frame.
    pub placement: Isometry3<f64>,
}

/// The joint that connects a body to its parent.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// The root: 6-DOF free motion, velocity `V_B = [v_B; ω_B]`.
    Floating,
    /// Rotation about the axis (URDF `revolute` or `continuous`), rad.
    Revolute,
    /// Translation along the axis, m.
    Prismatic,
}

/// Geometry of a visual, in the visual's own frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// Box centred at the origin with full edge lengths `size`.
    Box {
        /// Edge lengths (x, y, z), m.
        size: Vector3<f64>,
    },
    /// Cylinder centred at the origin, along local z.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Length along z, m.
        length: f64,
    },
    /// Capsule centred at the origin along local z (urdf-rs extension): `length` is the
    /// cylindrical part, the hemispherical caps add `radius` at each end.
    Capsule {
        /// Radius, m.
        radius: f64,
        /// Length of the cylindrical part along z, m.
        length: f64,
    },
    /// Sphere centred at the origin.
    Sphere {
        /// Radius, m.
        radius: f64,
    },
    /// A mesh file (path as written in the URDF, not resolved), scaled per axis in the
    /// visual's frame.
    ///
    /// Each scale component is finite and non-zero but may be negative: a scale whose product
    /// (the determinant of `diag(scale)`) is negative mirrors the mesh, as URDFs do to reuse a
    /// left part's mesh for the right one (Talos's arms: `scale="1 -1 1"`). Mirroring reverses
    /// the orientation of the triangles, so a renderer must flip their winding (and the sign of
    /// the normals it computes from it) when `scale.x * scale.y * scale.z < 0`.
    Mesh {
        /// File name as written.
        filename: String,
        /// Scale per axis ((1, 1, 1) if absent); finite, non-zero, negative = mirrored.
        scale: Vector3<f64>,
    },
}

/// A visual shape attached to a body.
#[derive(Clone, Debug, PartialEq)]
pub struct Visual {
    /// Placement of the geometry in the body frame.
    pub origin: Isometry3<f64>,
    /// The shape.
    pub geometry: Geometry,
    /// Colour (resolved from the visual's material or the `<robot>`-level named material;
    /// grey `[0.7, 0.7, 0.7, 1]` when none is given).
    pub rgba: [f32; 4],
}

/// A box of a link's `<collision>` geometry (the only collision shape the model reads; the plant
/// makes its own contacts). HOAP-2's sole boxes give the support polygons
/// ([`Model::sole_polygon`]).
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionBox {
    /// The URDF link that declares it.
    pub link: String,
    /// That link's frame.
    pub frame: FrameId,
    /// Placement of the box centre in the link frame (the URDF `<collision><origin>`).
    pub origin: Isometry3<f64>,
    /// Full edge lengths along the box's own x, y, z, m (finite, > 0).
    pub size: Vector3<f64>,
}

/// A rigid body after fixed-joint merging.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Name of the URDF link that starts the body (the movable joint's child, or the root).
    pub name: String,
    /// Parent body (`None` for the floating base).
    pub parent: Option<LinkId>,
    /// The DOF of the joint to the parent (`None` for the floating base).
    pub dof: Option<JointIndex>,
    /// Kind of that joint.
    pub kind: JointKind,
    /// Placement of the joint frame (= this body's frame at θ = 0) in the parent body frame.
    pub joint_placement: Isometry3<f64>,
    /// Unit joint axis in the joint frame (zero for the floating base).
    pub axis: Vector3<f64>,
    /// Mass of the merged body, kg.
    pub mass: f64,
    /// CoM in the body frame, m.
    pub com: Vector3<f64>,
    /// Rotational inertia about the CoM, body axes, kg·m².
    pub inertia: Matrix3<f64>,
    /// Visual shapes, in the body frame.
    pub visuals: Vec<Visual>,
}

/// The floating-base model (immutable except for armature, gravity and added frames).
#[derive(Clone, Debug)]
pub struct Model {
    pub(crate) source: String,
    pub(crate) bodies: Vec<Body>,
    pub(crate) frames: Vec<Frame>,
    pub(crate) collision_boxes: Vec<CollisionBox>,
    pub(crate) joint_names: Vec<String>,
    pub(crate) limits: Vec<(f64, f64)>,
    /// URDF `effort` per DOF, N·m (N for prismatic); `INFINITY` where the URDF gives none.
    pub(crate) effort_limits: Vec<f64>,
    /// URDF `velocity` per DOF, rad/s (m/s); `INFINITY` where the URDF gives none.
    pub(crate) velocity_limits: Vec<f64>,
    pub(crate) armature: Vec<f64>,
    /// DOF index → body index.
    pub(crate) dof_body: Vec<usize>,
    pub(crate) gravity: Vector3<f64>,
    pub(crate) total_mass: f64,
    // Per-body caches for the algorithms (index = body).
    pub(crate) place_rot: Vec<UnitQuaternion<f64>>,
    pub(crate) place_trans: Vec<Vector3<f64>>,
    /// Velocity column `6 + dof` of each body's joint (unused for body 0).
    pub(crate) body_col: Vec<usize>,
    pub(crate) body_armature: Vec<f64>,
    /// Parent body index (`usize::MAX` for body 0).
    pub(crate) parent_idx: Vec<usize>,
    /// What the loader changed or assumed (see [`Model::notes`]).
    pub(crate) notes: Vec<String>,
    /// The locked joints and their angles, file order.
    pub(crate) locked: Vec<(String, f64)>,
}

impl Model {
    /// Reads and builds a model from a URDF file with [`LoadOptions::default`] (the `<mimic>`
    /// joints locked).
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Model, ModelError> {
        Self::from_urdf_file_with(path, &LoadOptions::default())
    }

    /// Reads and builds a model from a URDF file with `options` (locked joints).
    pub fn from_urdf_file_with(path: impl AsRef<Path>, options: &LoadOptions) -> Result<Model, ModelError> {
        let path = path.as_ref();
        let xml = std::fs::read_to_string(path)
            .map_err(|source| ModelError::Io { path: path.display().to_string(), source })?;
        Self::from_urdf_str_with(&xml, &path.display().to_string(), options)
    }

    /// Builds a model from URDF text with [`LoadOptions::default`]; `source` names the file in
    /// error messages.
    pub fn from_urdf_str(xml: &str, source: &str) -> Result<Model, ModelError> {
        Self::from_urdf_str_with(xml, source, &LoadOptions::default())
    }

    /// Builds a model from URDF text with `options`; `source` names the file in error messages.
    pub fn from_urdf_str_with(xml: &str, source: &str, options: &LoadOptions) -> Result<Model, ModelError> {
        crate::urdf::build_model(xml, source, options)
    }

    /// What the loader changed or assumed while building the model, one sentence each, without
    /// the file name (e.g. the `<texture>` elements it ignored, the `<mimic>` joints it locked).
    /// Empty for a URDF taken as written (HOAP-2's).
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// The locked joints (see [`LoadOptions`]) with the angle each is held at, rad (m), in file
    /// order. They are no DOF: [`Model::joint_index`] does not know them.
    pub fn locked_joints(&self) -> &[(String, f64)] {
        &self.locked
    }

    /// Adds an operational frame fixed to the frame `parent` at `placement` (in `parent`'s
    /// frame), like Pinocchio's `addFrame`: e.g. a sole frame below an ankle link when the URDF
    /// has no sole link. Its id follows the existing frames'. Create [`Data`](crate::Data) after
    /// adding frames: a `Data` made before has no room for them.
    ///
    /// # Errors
    /// [`ModelError::AddFrame`] when a frame (a URDF link or an added frame) already has the
    /// name, the name is empty, `parent` is no frame of this model, or `placement` is not
    /// finite.
    pub fn add_frame(&mut self, name: &str, parent: FrameId, placement: Isometry3<f64>) -> Result<FrameId, ModelError> {
        let err =
            |problem: String| ModelError::AddFrame { file: self.source.clone(), frame: name.to_string(), problem };
        if name.is_empty() {
            return Err(err("a frame needs a non-empty name".into()));
        }
        if self.frame_id(name).is_some() {
            return Err(err(
                "a frame of that name exists already (frame names are unique: one per URDF link, then the added ones)"
                    .into(),
            ));
        }
        let Some(p) = self.frames.get(parent.0) else {
            return Err(err(format!(
                "its parent frame id {} is not a frame of this model (it has {} frames)",
                parent.0,
                self.frames.len()
            )));
        };
        let finite = placement.translation.vector.iter().chain(placement.rotation.coords.iter()).all(|v| v.is_finite());
        if !finite {
            return Err(err("its placement is not finite; give a finite translation (m) and rotation".into()));
        }
        let frame = Frame { name: name.to_string(), body: p.body, placement: p.placement * placement };
        self.frames.push(frame);
        Ok(FrameId(self.frames.len() - 1))
    }

    /// Name of the file (or source) the model was built from.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Size of the velocity vector ν: `6 + n`.
    pub fn nv(&self) -> usize {
        6 + self.joint_names.len()
    }

    /// Number `n` of movable DOFs (20 for HOAP-2).
    pub fn n_joints(&self) -> usize {
        self.joint_names.len()
    }

    /// The frame of the URDF link (or added frame) `name`.
    pub fn frame_id(&self, name: &str) -> Option<FrameId> {
        self.frames.iter().position(|f| f.name == name).map(FrameId)
    }

    /// A frame by id.
    ///
    /// # Panics
    /// If `id` does not come from this model.
    pub fn frame(&self, id: FrameId) -> &Frame {
        &self.frames[id.0]
    }

    /// All frames: one per URDF link, in file order, then the frames of [`Model::add_frame`].
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// Every `<collision>` box of the URDF, in file order (links, then their collisions).
    /// Other collision shapes (cylinders, spheres, meshes) are not read.
    pub fn collision_boxes(&self) -> &[CollisionBox] {
        &self.collision_boxes
    }

    /// The support polygon of the sole frame `frame`: the footprint, in that frame's x-y plane,
    /// of the collision boxes of its link (their convex hull), counter-clockwise. Each box must
    /// rest on the frame's sole plane `z = 0` (one face within 1e-9 m of it, the box above).
    /// The error names the file and the link.
    ///
    /// # Panics
    /// If `frame` does not come from this model.
    pub fn sole_polygon(&self, frame: FrameId) -> Result<crate::sole::SolePolygon, ModelError> {
        crate::sole::sole_polygon_of(self, frame)
    }

    /// DOF index of the movable joint `name`.
    pub fn joint_index(&self, name: &str) -> Option<JointIndex> {
        self.joint_names.iter().position(|n| n == name).map(JointIndex)
    }

    /// Joint names per DOF (file order of the movable joints).
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// `(lower, upper)` per DOF; `±INFINITY` for continuous joints.
    pub fn joint_limits(&self) -> &[(f64, f64)] {
        &self.limits
    }

    /// The actuator effort limit `τ_max` per DOF (URDF `<limit effort>`), N·m; `INFINITY` for a
    /// joint whose URDF gives none (no `<limit>`, or `effort` absent or 0, which urdf-rs reads as 0).
    pub fn effort_limits(&self) -> &[f64] {
        &self.effort_limits
    }

    /// The speed limit `θ̇_max` per DOF (URDF `<limit velocity>`), rad/s; `INFINITY` for a joint
    /// whose URDF gives none (no `<limit>`, or `velocity` 0).
    pub fn velocity_limits(&self) -> &[f64] {
        &self.velocity_limits
    }

    /// Unit axis of DOF `j` in its joint frame.
    ///
    /// # Panics
    /// If `j` does not come from this model.
    pub fn joint_axis(&self, j: JointIndex) -> Vector3<f64> {
        self.bodies[self.dof_body[j.0]].axis
    }

    /// The body moved by DOF `j`.
    ///
    /// # Panics
    /// If `j` does not come from this model.
    pub fn joint_body(&self, j: JointIndex) -> LinkId {
        LinkId(self.dof_body[j.0])
    }

    /// Joint armature (reflected rotor inertia) per DOF, added to the diagonal of `M_l` only.
    pub fn armature(&self) -> &[f64] {
        &self.armature
    }

    /// Overrides the armature (one finite value ≥ 0 per DOF).
    pub fn set_armature(&mut self, a: &[f64]) -> Result<(), ModelError> {
        if a.len() != self.n_joints() {
            return Err(ModelError::ArmatureLength {
                file: self.source.clone(),
                expected: self.n_joints(),
                got: a.len(),
            });
        }
        if let Some((k, &value)) = a.iter().enumerate().find(|(_, v)| !(v.is_finite() && **v >= 0.0)) {
            return Err(ModelError::ArmatureValue {
                file: self.source.clone(),
                joint: self.joint_names[k].clone(),
                value,
            });
        }
        self.armature.copy_from_slice(a);
        for (dof, &b) in self.dof_body.iter().enumerate() {
            self.body_armature[b] = a[dof];
        }
        Ok(())
    }

    /// Bodies in topological order (parents first); body 0 is the floating base.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// Sum of all link masses, kg.
    pub fn total_mass(&self) -> f64 {
        self.total_mass
    }

    /// Gravity acceleration in world axes (default `(0, 0, -9.81)` m/s²).
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// Sets gravity (e.g. zero for free-motion checks).
    pub fn set_gravity(&mut self, g: Vector3<f64>) {
        self.gravity = g;
    }
}
