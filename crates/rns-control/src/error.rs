//! Errors raised while building a [`Model`](crate::Model) from a URDF document.
//!
//! Every message names the file (or the `source` given to
//! [`Model::from_urdf_str`](crate::Model::from_urdf_str)) and the offending link or joint, and
//! says what is allowed.

use thiserror::Error;

/// Why a URDF could not be turned into a [`Model`](crate::Model), or why a model setting was
/// refused.
#[derive(Debug, Error)]
pub enum ModelError {
    /// A visual's dimensions are not allowed: a box size, radius or length that is not finite
    /// and > 0, or a mesh scale component that is not finite or is 0.
    #[error(
        "{file}: link `{link}` has a visual with dimensions {dims:?}; box sizes, radii and lengths \
         must be finite and > 0, mesh scales finite and non-zero (a negative scale mirrors the mesh)"
    )]
    InvalidGeometry {
        /// Source file name.
        file: String,
        /// The link.
        link: String,
        /// The dimensions given.
        dims: Vec<f64>,
    },
    /// A collision box whose size is not finite and positive.
    #[error("{file}: link `{link}` has a collision box of size {size:?}; each edge length must be finite and > 0 (m)")]
    InvalidCollisionBox {
        /// Source file name.
        file: String,
        /// The link.
        link: String,
        /// The size as written.
        size: [f64; 3],
    },
    /// A sole frame's support polygon cannot be taken from its collision boxes.
    #[error("{file}: link `{link}`: {reason}")]
    SolePolygon {
        /// Source file name.
        file: String,
        /// The sole link.
        link: String,
        /// What is wrong and what is expected.
        reason: String,
    },
    /// The URDF file could not be read.
    #[error("cannot read URDF file `{path}`: {source}")]
    Io {
        /// The path as given.
        path: String,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The text is not well-formed XML (roxmltree's message and position).
    #[error("{file}:{line}:{column}: not well-formed XML: {message}")]
    Parse {
        /// Source file name.
        file: String,
        /// Line of the error, from 1.
        line: u32,
        /// Column of the error, from 1.
        column: u32,
        /// What the XML parser said.
        message: String,
    },
    /// Well-formed XML, but an element of the URDF is malformed: a required attribute or child
    /// is missing, a number does not parse, an element is repeated, a value is not one of the
    /// allowed ones.
    #[error("{file}:{line}: {element}: {problem}")]
    Element {
        /// Source file name.
        file: String,
        /// Line of the element's start tag, from 1.
        line: u32,
        /// The element as `<tag name="..">`, with the link or joint it belongs to.
        element: String,
        /// What is wrong and what is allowed.
        problem: String,
    },
    /// The document has no `<link>` at all.
    #[error("{file}: the robot has no links; a URDF needs at least the root link (the floating base)")]
    NoLinks {
        /// Source file name.
        file: String,
    },
    /// Two links share a name.
    #[error("{file}: link `{link}` is declared twice; link names must be unique")]
    DuplicateLink {
        /// Source file name.
        file: String,
        /// The repeated name.
        link: String,
    },
    /// Two joints share a name.
    #[error("{file}: joint `{joint}` is declared twice; joint names must be unique")]
    DuplicateJoint {
        /// Source file name.
        file: String,
        /// The repeated name.
        joint: String,
    },
    /// A joint names a parent or child link that is not declared.
    #[error("{file}: joint `{joint}` names {role} link `{link}`, which is not declared")]
    UnknownLink {
        /// Source file name.
        file: String,
        /// The joint.
        joint: String,
        /// `"parent"` or `"child"`.
        role: &'static str,
        /// The unknown link name.
        link: String,
    },
    /// A link is the child of more than one joint.
    #[error(
        "{file}: link `{link}` is the child of both joint `{first}` and joint `{second}`; \
         a URDF must be a tree (each link has at most one parent joint)"
    )]
    MultipleParents {
        /// Source file name.
        file: String,
        /// The link.
        link: String,
        /// First joint naming it as child.
        first: String,
        /// Second joint naming it as child.
        second: String,
    },
    /// The joints form a closed loop.
    #[error(
        "{file}: the kinematic graph has a cycle through link `{link}` (via joint `{joint}`); \
         a URDF must be a tree"
    )]
    Cycle {
        /// Source file name.
        file: String,
        /// A link on the cycle.
        link: String,
        /// The joint whose child that link is.
        joint: String,
    },
    /// More than one link is no joint's child.
    #[error(
        "{file}: several root links ({roots}); exactly one link may be no joint's child \
         (it becomes the 6-DOF floating base)"
    )]
    MultipleRoots {
        /// Source file name.
        file: String,
        /// The root link names, comma separated.
        roots: String,
    },
    /// A joint named in [`LoadOptions::locked_joints`](crate::LoadOptions::locked_joints) that
    /// cannot be locked, or a locked joint's angle that is not allowed.
    #[error("{file}: locked joint `{joint}`: {problem}")]
    LockedJoint {
        /// Source file name.
        file: String,
        /// The joint as named.
        joint: String,
        /// What is wrong and what is allowed.
        problem: String,
    },
    /// An entry of [`LoadOptions::reference_angles`](crate::LoadOptions::reference_angles) that
    /// is not allowed.
    #[error("{file}: reference angle {value} for `{joint}`: {problem}")]
    ReferenceAngle {
        /// Source file name.
        file: String,
        /// The joint as named.
        joint: String,
        /// The angle given, rad (m for a prismatic joint).
        value: f64,
        /// What is wrong and what is allowed.
        problem: String,
    },
    /// `<mimic>` joints that follow each other in a circle.
    #[error("{file}: the <mimic> joints {joints} follow each other in a circle; a mimic joint must lead back to a joint without <mimic>")]
    MimicCycle {
        /// Source file name.
        file: String,
        /// The joints on the circle, comma separated.
        joints: String,
    },
    /// Joints that move no mass: their diagonal entry of `M` (armature included) vanishes, so
    /// `M` is singular and no controller can invert it.
    #[error(
        "{file}: {} {joints} moving no mass: the diagonal entry of M (armature included) is \
         <= {tolerance:.1e} kg·m² (kg for prismatic joints) at the neutral configuration, so M is \
         singular and no controller can invert it; lock {} (LoadOptions::locked_joints, \
         `locked_joints` of a robot profile), or give the links beyond mass off the joint axis, or \
         an <rns:armature>",
        if *count == 1 { "joint" } else { "joints" },
        if *count == 1 { "it" } else { "them" }
    )]
    MasslessJoints {
        /// Source file name.
        file: String,
        /// How many joints.
        count: usize,
        /// The joints, comma separated, in DOF order.
        joints: String,
        /// The threshold, `1e-11 m_total L²` (see `docs/model.md`).
        tolerance: f64,
    },
    /// Every link has mass 0: `M` has no mass to invert.
    #[error("{file}: the robot has a total mass of 0 kg; give its links an <inertial><mass value=\"…\"/> (kg)")]
    NoMass {
        /// Source file name.
        file: String,
    },
    /// [`Model::add_frame`](crate::Model::add_frame) got a name or placement it cannot take.
    #[error("{file}: cannot add frame `{frame}`: {problem}")]
    AddFrame {
        /// Source file name.
        file: String,
        /// The frame's name.
        frame: String,
        /// What is wrong and what is allowed.
        problem: String,
    },
    /// A joint type this model cannot represent.
    #[error(
        "{file}: joint `{joint}` has unsupported type `{kind}`; allowed: revolute, continuous, \
         prismatic, fixed (the root link is the floating base implicitly)"
    )]
    UnsupportedJoint {
        /// Source file name.
        file: String,
        /// The joint.
        joint: String,
        /// Its type (or feature) as written.
        kind: String,
    },
    /// A movable joint with a zero axis.
    #[error("{file}: joint `{joint}` has a zero axis `{axis:?}`; give a non-zero <axis xyz=...>")]
    ZeroAxis {
        /// Source file name.
        file: String,
        /// The joint.
        joint: String,
        /// The axis as written.
        axis: [f64; 3],
    },
    /// A revolute or prismatic joint without `<limit>`.
    #[error(
        "{file}: joint `{joint}` is {kind} but has no <limit lower=.. upper=..>; \
         add one or make it `continuous`"
    )]
    MissingLimit {
        /// Source file name.
        file: String,
        /// The joint.
        joint: String,
        /// `revolute` or `prismatic`.
        kind: &'static str,
    },
    /// `lower > upper`.
    #[error("{file}: joint `{joint}` has lower limit {lower} above upper limit {upper}")]
    InvalidLimits {
        /// Source file name.
        file: String,
        /// The joint.
        joint: String,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// A link with negative mass.
    #[error("{file}: link `{link}` has negative mass {mass} kg; masses must be >= 0")]
    NegativeMass {
        /// Source file name.
        file: String,
        /// The link.
        link: String,
        /// The mass as written.
        mass: f64,
    },
    /// A link's inertia tensor that is not positive semi-definite: an eigenvalue below
    /// `−(1e-6 λ_max + 1e-9 m ℓ²)` (rounding noise is accepted; see `docs/model.md`).
    #[error(
        "{file}: link `{link}` has an inertia tensor with eigenvalues {eigenvalues:?}; a link's \
         inertia must be positive semi-definite (eigenvalues >= 0 up to rounding; a point mass \
         may have a zero tensor)"
    )]
    InertiaNotPositiveDefinite {
        /// Source file name.
        file: String,
        /// The link.
        link: String,
        /// Eigenvalues of the tensor, kg·m².
        eigenvalues: [f64; 3],
    },
    /// A negative `effort` or `velocity` in a joint's `<limit>`.
    #[error(
        "{file}: joint `{joint}`: <limit {what}=\"{value}\"> is negative; give a limit > 0 (or leave it out for none)"
    )]
    InvalidActuatorLimit {
        /// Source file name.
        file: String,
        /// The joint.
        joint: String,
        /// `"effort"` or `"velocity"`.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// A NaN or infinite number where a finite one is needed.
    #[error("{file}: {what} of {item} `{name}` is not a finite number")]
    NonFinite {
        /// Source file name.
        file: String,
        /// `"link"` or `"joint"`.
        item: &'static str,
        /// Its name.
        name: String,
        /// Which attribute.
        what: &'static str,
    },
    /// A malformed `<rns:armature value=".."/>`.
    #[error(
        "{file}:{line}: joint `{joint}`: <rns:armature value=\"{value}\"/> must be a finite number >= 0 \
         (kg·m² for revolute, kg for prismatic joints)"
    )]
    InvalidArmature {
        /// Source file name.
        file: String,
        /// Line of the element, from 1.
        line: u32,
        /// The joint.
        joint: String,
        /// The attribute text.
        value: String,
    },
    /// [`Model::set_armature`](crate::Model::set_armature) got the wrong number of entries.
    #[error("{file}: armature has {got} entries but the model has {expected} joints (one per DOF)")]
    ArmatureLength {
        /// Source file name.
        file: String,
        /// Number of DOFs.
        expected: usize,
        /// Number given.
        got: usize,
    },
    /// [`Model::set_armature`](crate::Model::set_armature) got a negative or non-finite value.
    #[error("{file}: armature {value} for joint `{joint}` must be a finite number >= 0")]
    ArmatureValue {
        /// Source file name.
        file: String,
        /// The joint.
        joint: String,
        /// The value given.
        value: f64,
    },
    /// A perturbed copy of the model ([`Model::with_inertia_scales`](crate::Model::with_inertia_scales),
    /// [`Model::with_com_offsets`](crate::Model::with_com_offsets)) got the wrong number of values.
    #[error("{file}: {what} needs one value per body ({expected}), {got} given")]
    PerturbationLength {
        /// Source file name.
        file: String,
        /// Which perturbation.
        what: &'static str,
        /// Number of bodies.
        expected: usize,
        /// Number given.
        got: usize,
    },
    /// A perturbed copy of the model got a value that makes no physical model (a negative or
    /// non-finite scale, a non-finite offset).
    #[error("{file}: {what} of body `{body}` = {value} is not allowed; {allowed}")]
    PerturbationValue {
        /// Source file name.
        file: String,
        /// Which perturbation.
        what: &'static str,
        /// The body (the URDF link that starts it).
        body: String,
        /// The value given.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
}
