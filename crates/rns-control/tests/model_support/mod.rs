//! Shared helpers of the `model_*` integration tests: a synthetic URDF that exercises every
//! feature of the model builder, the HOAP-2 asset, random states and an RK4 integrator of the
//! free floating-base dynamics.
#![allow(dead_code)]

use nalgebra::{DMatrix, DVector, Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rns_control::{bias_terms, forward_kinematics, mass_matrix, Configuration, Data, Model};

/// A small tree with every feature: joints listed before their parent joint (file order is
/// not topological), revolute / continuous / prismatic joints with oblique non-unit axes,
/// rotated joint origins (rpy), a massive link and a massless one merged by fixed joints, a
/// movable joint hanging from a merged link,
/// a rotated inertial frame, off-diagonal inertias, armature, named and inline materials.
pub const SYNTHETIC: &str = r#"<?xml version="1.0"?>
<robot name="synthetic" xmlns:rns="urn:rns-control:urdf">
  <material name="red"><color rgba="1 0 0 1"/></material>
  <joint name="j_a2" type="continuous">
    <parent link="a1"/><child link="a2"/>
    <origin xyz="0.05 0.02 -0.15" rpy="0.3 -0.2 0.5"/>
    <axis xyz="0 2 1"/>
    <rns:armature value="0.01"/>
  </joint>
  <link name="base">
    <inertial>
      <origin xyz="0.02 -0.01 0.05" rpy="0.1 0.2 -0.3"/>
      <mass value="3.0"/>
      <inertia ixx="0.03" ixy="0.002" ixz="-0.001" iyy="0.04" iyz="0.003" izz="0.02"/>
    </inertial>
    <visual><geometry><box size="0.1 0.2 0.3"/></geometry><material name="red"/></visual>
  </link>
  <link name="a1">
    <inertial>
      <origin xyz="0.01 0.0 -0.08"/>
      <mass value="0.7"/>
      <inertia ixx="0.002" ixy="0.0001" ixz="0" iyy="0.0025" iyz="-0.0002" izz="0.001"/>
    </inertial>
    <visual><geometry><cylinder radius="0.02" length="0.15"/></geometry>
      <material name="inline"><color rgba="0 0.5 1 1"/></material></visual>
  </link>
  <joint name="j_a1" type="revolute">
    <parent link="base"/><child link="a1"/>
    <origin xyz="0.0 -0.1 -0.05" rpy="0 0 0.4"/>
    <axis xyz="1 0.3 -0.2"/>
    <limit lower="-1.5" upper="1.0" effort="10" velocity="5"/>
    <rns:armature value="0.02"/>
  </joint>
  <link name="a2">
    <inertial>
      <origin xyz="0.03 0.01 -0.05"/>
      <mass value="0.4"/>
      <inertia ixx="0.0008" ixy="0" ixz="0.0001" iyy="0.001" iyz="0" izz="0.0006"/>
    </inertial>
  </link>
  <link name="a2_tool">
    <inertial>
      <origin xyz="0.0 0.02 0.01" rpy="0.5 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.0003" ixy="0.00002" ixz="0" iyy="0.0002" iyz="0" izz="0.0004"/>
    </inertial>
    <visual><origin xyz="0 0 0.01"/><geometry><sphere radius="0.02"/></geometry></visual>
  </link>
  <joint name="j_a2_tool" type="fixed">
    <parent link="a2"/><child link="a2_tool"/>
    <origin xyz="0.04 -0.03 -0.09" rpy="0.2 0.1 -0.6"/>
  </joint>
  <link name="tip"/>
  <joint name="j_tip" type="fixed">
    <parent link="a2_tool"/><child link="tip"/>
    <origin xyz="0.0 0.0 -0.05" rpy="0 0.3 0"/>
  </joint>
  <link name="b1">
    <inertial>
      <origin xyz="0 0.01 -0.02"/>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.0012" iyz="0.0001" izz="0.0009"/>
    </inertial>
  </link>
  <joint name="j_b1" type="prismatic">
    <parent link="base"/><child link="b1"/>
    <origin xyz="0.0 0.1 -0.05" rpy="0.1 0 0"/>
    <axis xyz="0.2 0 -1"/>
    <limit lower="-0.05" upper="0.1" effort="50" velocity="1"/>
  </joint>
  <link name="b2">
    <inertial>
      <origin xyz="0.05 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0007" iyz="0" izz="0.0007"/>
    </inertial>
    <visual><geometry><mesh filename="package://x/b2.stl" scale="2 2 2"/></geometry></visual>
  </link>
  <joint name="j_b2" type="revolute">
    <parent link="b1"/><child link="b2"/>
    <origin xyz="0.0 0.0 -0.1" rpy="0 -0.4 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="5"/>
    <rns:armature value="0.005"/>
  </joint>
  <link name="c1">
    <inertial>
      <origin xyz="0.02 0 -0.03"/>
      <mass value="0.2"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.00015"/>
    </inertial>
  </link>
  <link name="b_ee"/>
  <joint name="j_b_ee" type="fixed">
    <parent link="b2"/><child link="b_ee"/>
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="j_c1" type="revolute">
    <parent link="a2_tool"/><child link="c1"/>
    <origin xyz="0.01 0.02 -0.04" rpy="0.3 0 0"/>
    <axis xyz="1 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
"#;

/// The synthetic model.
pub fn synthetic() -> Model {
    Model::from_urdf_str(SYNTHETIC, "synthetic.urdf").expect("synthetic URDF is valid")
}

/// Path of the HOAP-2 asset.
pub fn hoap2_path() -> String {
    format!("{}/../../assets/hoap2.urdf", env!("CARGO_MANIFEST_DIR"))
}

/// The HOAP-2 model.
pub fn hoap2() -> Model {
    Model::from_urdf_file(hoap2_path()).expect("assets/hoap2.urdf loads")
}

/// A seeded random generator (deterministic tests).
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A random configuration: base anywhere within 1 m with any orientation, joints uniform in
/// their limits (±π where unbounded).
pub fn random_configuration(model: &Model, rng: &mut ChaCha8Rng) -> Configuration {
    let t = Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
    let quat = Quaternion::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    );
    let joints = DVector::from_iterator(
        model.n_joints(),
        model.joint_limits().iter().map(|&(lo, hi)| {
            let (lo, hi) = (lo.max(-std::f64::consts::PI), hi.min(std::f64::consts::PI));
            rng.random_range(lo..=hi)
        }),
    );
    Configuration { base: Isometry3::from_parts(Translation3::from(t), UnitQuaternion::new_normalize(quat)), joints }
}

/// A random vector of length `nv` with entries in `[-scale, scale]`.
pub fn random_vector(n: usize, scale: f64, rng: &mut ChaCha8Rng) -> DVector<f64> {
    DVector::from_iterator(n, (0..n).map(|_| rng.random_range(-scale..scale)))
}

/// `ν̇ = M⁻¹(τ − C − G)` at `(q, ν)` for a free-floating robot (no external wrench).
pub fn forward_dynamics(
    model: &Model,
    data: &mut Data,
    q: &Configuration,
    v: &DVector<f64>,
    tau: &DVector<f64>,
) -> DVector<f64> {
    forward_kinematics(model, data, q, v);
    mass_matrix(model, data);
    bias_terms(model, data);
    let rhs = tau - &data.bias_velocity - &data.bias_gravity;
    let chol = data.mass_matrix.clone().cholesky().expect("M is positive definite");
    chol.solve(&rhs)
}

/// State of the free floating-base ODE embedded in R^(7+n+nv): `r_B`, the quaternion
/// `[w, i, j, k]` of `R_B`, θ, ν. Integrating the embedding with plain RK4 keeps the method
/// fourth order (the quaternion is renormalised only when a configuration is read from it).
#[derive(Clone, Debug)]
pub struct State {
    pub r: Vector3<f64>,
    pub quat: Quaternion<f64>,
    pub theta: DVector<f64>,
    pub v: DVector<f64>,
}

impl State {
    pub fn new(q: &Configuration, v: &DVector<f64>) -> Self {
        Self {
            r: q.base.translation.vector,
            quat: *q.base.rotation.quaternion(),
            theta: q.joints.clone(),
            v: v.clone(),
        }
    }

    pub fn configuration(&self) -> Configuration {
        Configuration {
            base: Isometry3::from_parts(Translation3::from(self.r), UnitQuaternion::new_normalize(self.quat)),
            joints: self.theta.clone(),
        }
    }

    fn derivative(&self, model: &Model, data: &mut Data) -> State {
        let q = self.configuration();
        let tau = DVector::zeros(model.nv());
        let a = forward_dynamics(model, data, &q, &self.v, &tau);
        let w = Vector3::new(self.v[3], self.v[4], self.v[5]);
        // Ṙ = [ω]× R with world ω  ⇔  q̇ = ½ (0, ω) ⊗ q.
        let qdot = Quaternion::from_imag(w) * self.quat * 0.5;
        State {
            r: Vector3::new(self.v[0], self.v[1], self.v[2]),
            quat: qdot,
            theta: self.v.rows(6, model.n_joints()).into_owned(),
            v: a,
        }
    }

    fn axpy(&self, k: &State, h: f64) -> State {
        State {
            r: self.r + k.r * h,
            quat: self.quat + k.quat * h,
            theta: &self.theta + &k.theta * h,
            v: &self.v + &k.v * h,
        }
    }

    /// One classical RK4 step of the torque-free, contact-free dynamics.
    pub fn rk4(&self, model: &Model, data: &mut Data, h: f64) -> State {
        let k1 = self.derivative(model, data);
        let k2 = self.axpy(&k1, h / 2.0).derivative(model, data);
        let k3 = self.axpy(&k2, h / 2.0).derivative(model, data);
        let k4 = self.axpy(&k3, h).derivative(model, data);
        State {
            r: self.r + (k1.r + k2.r * 2.0 + k3.r * 2.0 + k4.r) * (h / 6.0),
            quat: self.quat + (k1.quat + k2.quat * 2.0 + k3.quat * 2.0 + k4.quat) * (h / 6.0),
            theta: &self.theta + (&k1.theta + &k2.theta * 2.0 + &k3.theta * 2.0 + &k4.theta) * (h / 6.0),
            v: &self.v + (&k1.v + &k2.v * 2.0 + &k3.v * 2.0 + &k4.v) * (h / 6.0),
        }
    }
}

/// Max |entry| of a matrix.
pub fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0f64, |a, v| a.max(v.abs()))
}

pub use crate::support::posture::wiping_posture;

/// The two sides of the equation of motion (1) for a controller step's references, at the state
/// `data` was updated to: `(M ν̇^ref + C + G, [0; τ^ref] + Σ_feet J_Fᵀ 𝓕_F + Σ_hands J_Hᵀ f_H)`,
/// with `frames` the controller's `[right sole, left sole, right hand, left hand]`.
pub fn equation_of_motion_sides(
    model: &Model,
    data: &Data,
    r: &rns_control::controller::StepReport,
    frames: [rns_control::FrameId; 4],
    jac: &mut nalgebra::Matrix6xX<f64>,
) -> (DVector<f64>, DVector<f64>) {
    let lhs = &data.mass_matrix * &r.acceleration_ref + &data.bias_velocity + &data.bias_gravity;
    let mut rhs = DVector::zeros(model.nv());
    rhs.rows_mut(6, model.n_joints()).copy_from(&r.tau_ref);
    for (k, w) in r.foot_wrench_ref.iter().enumerate() {
        rns_control::frame_jacobian(model, data, frames[k], jac);
        rhs += jac.transpose() * w;
    }
    for (h, f) in r.hand_force_ref.iter().enumerate() {
        rns_control::frame_jacobian(model, data, frames[2 + h], jac);
        rhs += jac.transpose() * nalgebra::Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0);
    }
    (lhs, rhs)
}
