//! The preallocated workspace of the algorithms.

use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Matrix3xX, Vector3, Vector6};

use crate::model::Model;
use crate::spatial::SpatialInertia;

/// Results and scratch buffers of the kinematics/dynamics functions. Created once by
/// [`Data::new`]; no function that fills it allocates.
///
/// All vectors are in world axes (`docs/conventions.md`). Which function fills which field is
/// said on each field.
#[derive(Clone, Debug)]
pub struct Data {
    /// World pose of each body ([`forward_kinematics`](crate::forward_kinematics)).
    pub body_pose: Vec<Isometry3<f64>>,
    /// World twist `[v_o; ω]` of each body, `v_o` the velocity of the body origin
    /// ([`forward_kinematics`](crate::forward_kinematics)).
    pub body_velocity: Vec<Vector6<f64>>,
    /// World pose of each frame ([`forward_kinematics`](crate::forward_kinematics)).
    pub frame_pose: Vec<Isometry3<f64>>,
    /// `M(q)`, nv × nv, both triangles filled, armature on the diagonal of `M_l`
    /// ([`mass_matrix`](crate::mass_matrix)).
    pub mass_matrix: DMatrix<f64>,
    /// `C(q, ν) = [C_B; c_l]` ([`bias_terms`](crate::bias_terms)).
    pub bias_velocity: DVector<f64>,
    /// `G(q) = [G_B; g_l]` ([`bias_terms`](crate::bias_terms)).
    pub bias_gravity: DVector<f64>,
    /// `M ν̇ + C + G` ([`rnea`](crate::rnea())).
    pub tau: DVector<f64>,
    /// Centre of mass `r_c` ([`center_of_mass`](crate::center_of_mass)).
    pub com: Vector3<f64>,
    /// `ṙ_c` ([`center_of_mass`](crate::center_of_mass)).
    pub com_velocity: Vector3<f64>,
    /// `J_c` (3 × nv) with `ṙ_c = J_c ν` ([`center_of_mass`](crate::center_of_mass)).
    pub com_jacobian: Matrix3xX<f64>,
    /// `𝓛 = [p; l_b]`, spatial momentum about the waist origin (eq. 2)
    /// ([`momentum`](crate::momentum)).
    pub momentum: Vector6<f64>,
    /// `l_c = l_b - r_bc × p` ([`momentum`](crate::momentum)).
    pub angular_momentum_com: Vector3<f64>,
    /// `r_bc = r_c - r_B` ([`momentum`](crate::momentum) and
    /// [`center_of_mass`](crate::center_of_mass)).
    pub r_bc: Vector3<f64>,

    // Spatial quantities about the frozen reference point r_B (see `spatial`).
    pub(crate) base_pos: Vector3<f64>,
    pub(crate) rot: Vec<Matrix3<f64>>,
    pub(crate) pos: Vec<Vector3<f64>>,
    pub(crate) frame_pos: Vec<Vector3<f64>>,
    pub(crate) s: Vec<Vector6<f64>>,
    pub(crate) v: Vec<Vector6<f64>>,
    pub(crate) a_bias: Vec<Vector6<f64>>,
    pub(crate) acc: Vec<Vector6<f64>>,
    pub(crate) qdot: Vec<f64>,
    pub(crate) inertia: Vec<SpatialInertia>,
    pub(crate) composite: Vec<SpatialInertia>,
    pub(crate) force: Vec<Vector6<f64>>,
    pub(crate) sub_mass: Vec<f64>,
    pub(crate) sub_h: Vec<Vector3<f64>>,
}

impl Data {
    /// Allocates every buffer for `model`.
    pub fn new(model: &Model) -> Self {
        let nb = model.bodies().len();
        let nf = model.frames().len();
        let nv = model.nv();
        Self {
            body_pose: vec![Isometry3::identity(); nb],
            body_velocity: vec![Vector6::zeros(); nb],
            frame_pose: vec![Isometry3::identity(); nf],
            mass_matrix: DMatrix::zeros(nv, nv),
            bias_velocity: DVector::zeros(nv),
            bias_gravity: DVector::zeros(nv),
            tau: DVector::zeros(nv),
            com: Vector3::zeros(),
            com_velocity: Vector3::zeros(),
            com_jacobian: Matrix3xX::zeros(nv),
            momentum: Vector6::zeros(),
            angular_momentum_com: Vector3::zeros(),
            r_bc: Vector3::zeros(),
            base_pos: Vector3::zeros(),
            rot: vec![Matrix3::identity(); nb],
            pos: vec![Vector3::zeros(); nb],
            frame_pos: vec![Vector3::zeros(); nf],
            s: vec![Vector6::zeros(); nb],
            v: vec![Vector6::zeros(); nb],
            a_bias: vec![Vector6::zeros(); nb],
            acc: vec![Vector6::zeros(); nb],
            qdot: vec![0.0; nb],
            inertia: vec![SpatialInertia::zero(); nb],
            composite: vec![SpatialInertia::zero(); nb],
            force: vec![Vector6::zeros(); nb],
            sub_mass: vec![0.0; nb],
            sub_h: vec![Vector3::zeros(); nb],
        }
    }
}
