//! The plant: the "real" robot the RNS controller drives, behind one interface ([`Plant`]).
//!
//! The runner only ever talks to a `dyn Plant`: it reads the measured state and the contact
//! wrenches, hands it the joint torques and steps it. Engines and foot models are plant options
//! behind that interface; [`RapierPlant`] is HOAP-2 as one Rapier multibody (module [`rapier`]),
//! [`ExactPlant`] the same robot on `rns-control`'s own dynamics with ideal welds (module
//! [`exact`]).
//! The wall the right hand wipes ([`WallSettings`], [`spring_push`]) is shared by every plant.

mod actuator;
pub mod exact;
mod friction;
pub mod rapier;
mod stability;
mod wall;

pub use actuator::{TorqueLimitMode, TorqueLimiter};
pub use exact::ExactPlant;
pub use friction::{friction_torque, JointFriction};
pub use rapier::RapierPlant;
pub(crate) use stability::joint_damper_limits;
pub use wall::{friction_update, spring_push, spring_wall_force, FrictionAnchor, WallContact, WallModel, WallSettings};

use nalgebra::{DVector, Vector3, Vector6};
use rns_control::{Configuration, SolePolygon};

/// What the runner needs of a simulated robot. Every method but [`step`](Plant::step) reads
/// the state the last step left; none allocates.
pub trait Plant {
    /// Simulated time, s.
    fn time(&self) -> f64;

    /// The state in the project's convention (docs/conventions.md): `q.base` the waist pose,
    /// `q.joints` = θ, `v = [v_B; ω_B; θ̇]` with `v_B` the world velocity of the waist origin.
    ///
    /// # Panics
    /// If `q.joints` or `v` does not have the model's sizes.
    fn state(&self, q: &mut Configuration, v: &mut DVector<f64>);

    /// The force the right hand exerts **on the wall**, world axes, N (+x = pressing; y, z the
    /// friction the hand drags the wall with, [`WallContact::friction`] negated): what a wrist
    /// force sensor reads. The force on the hand is its negative.
    fn hand_push_force(&self) -> Vector3<f64>;

    /// The hand–wall contact over the last step: friction force, slip velocity, stick or slip
    /// (the same state [`hand_push_force`](Plant::hand_push_force) reports the force of).
    fn wall_contact(&self) -> WallContact;

    /// The ground's reaction wrench on each sole `[right, left]`, `[f; n]` in world axes with
    /// the moment about the current sole frame origin (N, N·m), over the last step.
    fn foot_wrenches(&self) -> [Vector6<f64>; 2];

    /// Largest translation of either sole frame from its t = 0 pose, m.
    fn foot_drift(&self) -> f64;

    /// x of the wall face, m (`NaN` without a wall).
    fn wall_face_x(&self) -> f64;

    /// Applies `tau` (one torque per joint, N·m) as pure joint torques for one step `dt`.
    ///
    /// # Errors
    /// A `tau` of the wrong length or with a non-finite entry; [`PlantError::Diverged`] when
    /// the state blows up or a sole leaves its place.
    fn step(&mut self, tau: &DVector<f64>) -> Result<(), PlantError>;

    /// Settles the plant before t = 0: the robot has been standing under the holding torque
    /// `tau` for `steps` steps, so the contact and constraint forces of the first step are the
    /// static ones rather than a solver's start-up transient. Afterwards the velocities are
    /// zero, the time is 0 again, the sole poses of [`foot_drift`](Plant::foot_drift) are the
    /// settled ones and no step counts as saturated. The default does nothing: a plant whose
    /// constraint forces are exact from the first step (no warm-up) has nothing to settle.
    ///
    /// # Errors
    /// As [`step`](Plant::step).
    fn settle(&mut self, tau: &DVector<f64>, steps: usize) -> Result<(), PlantError> {
        let _ = (tau, steps);
        Ok(())
    }

    /// Steps since t = 0 at which the actuator limits clamped at least one joint
    /// ([`TorqueLimitMode::Saturate`]; always 0 when monitoring). Plants pass every commanded
    /// torque through a [`TorqueLimiter`] built from [`PlantSettings::torque_limits`] and
    /// [`PlantSettings::effort_limits`].
    fn torque_saturated_steps(&self) -> u64;
}

/// The frames a plant acts on: the hand the wall pushes and the two soles. A run takes them from
/// its robot profile; the default is the shipped HOAP-2's (`RARMEE`, `RLEGEE`, `LLEGEE`, a
/// 15 mm hand ball).
#[derive(Clone, Debug, PartialEq)]
pub struct PlantFrames {
    /// The hand frame the wall acts on (the wiping hand).
    pub hand: String,
    /// The sole frames welded to (or standing on) the ground: `[right, left]`.
    pub soles: [String; 2],
    /// Radius of the ball on the hand that touches the wall of [`WallModel::RapierContact`], m,
    /// its front point at the hand frame (the profile's `hands.right.contact_radius`); `None`:
    /// that wall model is refused ([`PlantError::NoHandRadius`]).
    pub hand_radius: Option<f64>,
}

impl Default for PlantFrames {
    fn default() -> Self {
        Self { hand: "RARMEE".into(), soles: ["RLEGEE".into(), "LLEGEE".into()], hand_radius: Some(0.015) }
    }
}

/// How the soles meet the ground (`feet.model`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FootModel {
    /// Both soles welded to the ground at their t = 0 pose (the paper's Lagrange multipliers).
    #[default]
    Welded,
    /// Each sole is a box collider standing on a static floor with Coulomb friction, no weld:
    /// the robot can tip, slide or lift a foot.
    Contact,
}

/// The feet and the floor.
#[derive(Clone, Debug, PartialEq)]
pub struct FeetSettings {
    /// Welded or standing on the floor.
    pub model: FootModel,
    /// Coulomb friction coefficient μ between the soles and the floor (contact model).
    pub friction: f64,
    /// Support polygon of each sole in its sole frame `[right, left]` (the sole collider's
    /// footprint, 10 mm thick); `None`: the model's sole collision boxes
    /// ([`rns_control::Model::sole_polygon`]).
    pub polygons: Option<[SolePolygon; 2]>,
    /// Contact model: [`Plant::step`] fails once a sole has turned farther than this from its
    /// settled orientation, rad (a tipping foot).
    pub tilt_limit: f64,
    /// Contact model: Rapier's contact softness against the floor
    /// (`IntegrationParameters::static_contact_softness`): natural frequency, Hz.
    pub contact_frequency: f64,
    /// Contact model: damping ratio of that softness.
    pub contact_damping_ratio: f64,
}

impl Default for FeetSettings {
    fn default() -> Self {
        Self {
            model: FootModel::Welded,
            friction: 0.5,
            polygons: None,
            tilt_limit: 0.05,
            contact_frequency: 200.0,
            contact_damping_ratio: 1.0,
        }
    }
}

/// Solver and scenario settings of the plant.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantSettings {
    /// Physics step (= control step), s.
    pub dt: f64,
    /// Rapier substeps per step (`IntegrationParameters::num_solver_iterations`), ≥ 1.
    pub substeps: usize,
    /// PGS iterations per substep (`num_internal_pgs_iterations`), ≥ 1.
    pub solver_iterations: usize,
    /// Gravity magnitude along −z, m/s² (0 for free-floating checks).
    pub gravity: f64,
    /// The wall.
    pub wall: WallSettings,
    /// Weld both soles to the ground at their t = 0 pose (the scenario). `false` leaves the
    /// robot free-floating (for model checks).
    pub feet_fixed: bool,
    /// [`Plant::step`] fails once a sole has moved farther than this from its t = 0 position, m.
    pub foot_drift_limit: f64,
    /// The controller's joint damper `K_d` (eq. 12, an acceleration gain, 1/s) checked against
    /// [`RapierPlant::max_stable_joint_damper`] (and the exact plant's) at construction; 0 skips the check.
    pub joint_damper_kd: f64,
    /// Friction of each joint in DOF order ([`JointFriction`], the law in [`friction_torque`]);
    /// empty = none.
    pub joint_friction: Vec<JointFriction>,
    /// The feet (used when `feet_fixed`).
    pub feet: FeetSettings,
    /// What the actuators do with a torque beyond its effort limit.
    pub torque_limits: TorqueLimitMode,
    /// Effort limit `τ_max` per joint, N·m (`INFINITY` = none); empty: the model's URDF
    /// `effort` ([`rns_control::Model::effort_limits`]).
    pub effort_limits: Vec<f64>,
    /// The hand and sole frames.
    pub frames: PlantFrames,
}

impl Default for PlantSettings {
    fn default() -> Self {
        Self {
            dt: 0.001,
            substeps: 1,
            solver_iterations: 4,
            gravity: 9.81,
            wall: WallSettings::default(),
            feet_fixed: true,
            foot_drift_limit: 0.005,
            joint_damper_kd: 0.0,
            joint_friction: Vec::new(),
            feet: FeetSettings::default(),
            torque_limits: TorqueLimitMode::Monitor,
            effort_limits: Vec::new(),
            frames: PlantFrames::default(),
        }
    }
}

impl PlantSettings {
    /// A sole `drift` m from its t = 0 pose (NaN: unknown) beyond `foot_drift_limit` stops the
    /// run at `t`.
    ///
    /// # Errors
    /// [`PlantError::Diverged`] naming the sole and the distance.
    pub fn check_sole_drift(&self, t: f64, sole: &str, drift: f64) -> Result<(), PlantError> {
        if drift.is_nan() || drift > self.foot_drift_limit {
            return Err(PlantError::Diverged {
                t,
                quantity: format!(
                    "sole `{sole}` moved {:.3} mm from its initial pose (simulation.foot_drift_limit = {} mm)",
                    drift * 1e3,
                    self.foot_drift_limit * 1e3
                ),
            });
        }
        Ok(())
    }

    /// The checks every plant makes of its settings: the step, substeps, gravity, the drift
    /// limit, the joint damper and the wall's numbers. Each plant adds its own.
    ///
    /// # Errors
    /// [`PlantError::Setting`] naming the config key of the first bad value.
    pub fn check_shared(&self) -> Result<(), PlantError> {
        let bad = |key, value: f64, allowed| Err(PlantError::Setting { key, value, allowed });
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return bad("simulation.dt", self.dt, "a finite step > 0 s");
        }
        if self.substeps == 0 {
            return bad("simulation.substeps", 0.0, "an integer ≥ 1");
        }
        if !self.gravity.is_finite() {
            return bad("simulation.gravity", self.gravity, "a finite value, m/s²");
        }
        if !(self.foot_drift_limit.is_finite() && self.foot_drift_limit > 0.0) {
            return bad("simulation.foot_drift_limit", self.foot_drift_limit, "a finite distance > 0 m");
        }
        if !(self.joint_damper_kd.is_finite() && self.joint_damper_kd >= 0.0) {
            return bad("controller.k_d", self.joint_damper_kd, "a finite gain ≥ 0 1/s");
        }
        let w = &self.wall;
        if w.enabled {
            if !w.offset.is_finite() {
                return bad("wall.offset", w.offset, "a finite distance, m");
            }
            if !(w.stiffness.is_finite() && w.stiffness >= 0.0) {
                return bad("wall.stiffness", w.stiffness, "a finite stiffness ≥ 0 N/m");
            }
            if !(w.damping.is_finite() && w.damping >= 0.0) {
                return bad("wall.damping", w.damping, "a finite damping ≥ 0 N·s/m");
            }
            if !(w.friction.is_finite() && w.friction >= 0.0) {
                return bad("wall.friction", w.friction, "a finite coefficient ≥ 0");
            }
            if !(w.friction_stiffness.is_finite() && w.friction_stiffness > 0.0) {
                return bad("wall.friction_stiffness", w.friction_stiffness, "a finite stiffness > 0 N/m");
            }
            if !(w.friction_damping.is_finite() && w.friction_damping >= 0.0) {
                return bad("wall.friction_damping", w.friction_damping, "a finite damping ≥ 0 N·s/m");
            }
            if let Some(&h) = w.half_extents.iter().find(|h| !(h.is_finite() && **h > 0.0)) {
                return bad("wall.half_extents", h, "three finite half extents > 0 m");
            }
        }
        Ok(())
    }
}

/// Checks an initial configuration for a plant of `model`: one finite angle per joint and a
/// finite base pose.
///
/// # Errors
/// [`PlantError::Configuration`] saying what does not fit.
pub fn check_initial_configuration(model: &rns_control::Model, q0: &Configuration) -> Result<(), PlantError> {
    let n = model.n_joints();
    if q0.joints.len() != n {
        return Err(PlantError::Configuration(format!(
            "{} joint angles given, model {} has {n}",
            q0.joints.len(),
            model.source()
        )));
    }
    if let Some(k) = q0.joints.iter().position(|x| !x.is_finite()) {
        return Err(PlantError::Configuration(format!("joint `{}` = {}", model.joint_names()[k], q0.joints[k])));
    }
    let (t, r) = (q0.base.translation.vector, q0.base.rotation);
    if !(t.iter().all(|x| x.is_finite()) && r.coords.iter().all(|x| x.is_finite())) {
        return Err(PlantError::Configuration("the base pose is not finite".into()));
    }
    Ok(())
}

/// Why the plant could not be built or stepped.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum PlantError {
    /// A setting is out of its allowed range.
    #[error("{key} = {value} is not allowed: {allowed}")]
    Setting {
        /// Config key (e.g. `simulation.dt`).
        key: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// The model lacks a frame the plant needs.
    #[error("model {model}: no link named `{name}` ({why})")]
    MissingFrame {
        /// Model source file.
        model: String,
        /// The missing link name.
        name: String,
        /// What it is used for.
        why: &'static str,
    },
    /// A joint kind the plant does not build.
    #[error("model {model}: joint `{joint}` is {kind}; the plant supports revolute joints only")]
    UnsupportedJoint {
        /// Model source file.
        model: String,
        /// Joint name.
        joint: String,
        /// Its kind.
        kind: &'static str,
    },
    /// `wall.model = "rapier-contact"` without a hand ball ([`PlantFrames::hand_radius`]).
    #[error(
        "wall.model = \"rapier-contact\" needs the radius of the ball on the hand that touches the wall \
         (the robot profile's hands.right.contact_radius, m)"
    )]
    NoHandRadius,
    /// The initial configuration does not fit the model or is not finite.
    #[error("initial configuration: {0}")]
    Configuration(String),
    /// The torque vector has the wrong length or a non-finite entry.
    #[error("joint torque: {0}")]
    Torque(String),
    /// The explicit joint damper would make the explicit integration unstable.
    #[error(
        "controller.k_d = {k_d} 1/s is above the explicit-integration stability limit {limit:.1} 1/s \
         of joint `{joint}` at dt = {dt} s (limit = 2 I_eff / (dt M_jj)); lower controller.k_d or simulation.dt"
    )]
    UnstableDamping {
        /// The configured gain.
        k_d: f64,
        /// The joint whose margin binds.
        joint: String,
        /// The limit, 1/s.
        limit: f64,
        /// The step, s.
        dt: f64,
    },
    /// A sole's support polygon could not be had from the model.
    #[error("{0}")]
    SolePolygon(String),
    /// An option this plant cannot simulate.
    #[error("{key} = {value} is not supported by the {engine} plant; allowed: {allowed}")]
    Unsupported {
        /// The plant (`simulation.engine`).
        engine: &'static str,
        /// Config key of the option.
        key: &'static str,
        /// The value given.
        value: String,
        /// What this plant supports.
        allowed: &'static str,
    },
    /// Rapier refused to build the articulation (internal error).
    #[error("rapier refused {0}")]
    Rapier(String),
    /// The simulation blew up.
    #[error("plant diverged at t = {t:.4} s: {quantity}")]
    Diverged {
        /// Simulated time, s.
        t: f64,
        /// What went wrong.
        quantity: String,
    },
}
