//! The Rapier plant of HOAP-2: the "real" robot the RNS controller drives.
//!
//! # What is simulated
//! - The model's bodies (from [`rns_control::Model`], same masses, CoMs, inertias, armature) form
//!   **one reduced-coordinate multibody**: the waist is its free root, each movable joint a
//!   multibody revolute joint with the URDF axis. Rapier's default joint damping (0.1 N·m·s/rad
//!   on every angular DOF, the free root's included) is zeroed; the armature goes to
//!   `Multibody::armature_mut` (root DOFs 0), i.e. onto the diagonal of `M_l` only, as in
//!   `docs/conventions.md`.
//! - **Joint limits are not enforced by Rapier** (no limit rows): they are monitored, see
//!   [`RapierPlant::worst_joint_limit_margin`]. A Rapier limit would silently add impulses the
//!   controller does not know about.
//! - Both soles are welded to a fixed ground body at their t = 0 pose by impulse `FixedJoint`s
//!   (a multibody cannot close a loop); this is the paper's Lagrange-multiplier foot constraint.
//!   [`RapierPlant::foot_wrenches`] decodes the joint impulses into the ground's wrench on each sole.
//! - Or, with [`FootModel::Contact`], no welds: each sole is a 10 mm
//!   box collider (the prism of its support polygon) on its foot link, standing on a static floor
//!   slab whose top face is the sole plane, with Coulomb friction μ (Rapier's multibody contacts
//!   use a friction cone per contact point) and no restitution. [`RapierPlant::foot_wrenches`]
//!   sums the contact impulses; [`Plant::step`] fails when a sole slides (`foot_drift_limit`),
//!   tips (`feet.tilt_limit`) or lifts (no normal force).
//!
//! # Contact feet: Rapier's settings
//! Rapier's contacts are soft: each point is a spring–damper on its effective mass `r` with
//! natural frequency `f` and damping ratio `ζ`, solved as an implicit velocity constraint with the
//! error reduction `erp = dt ω / (dt ω + 2ζ)` per step (`ω = 2πf`) and a matching CFM; the
//! static sink is `F / (r ω²)` and an overdamped spring creeps to it at `≈ ω / 2ζ`. Contacts
//! touching a fixed body use `static_contact_softness`, set from `feet.contact_frequency` and
//! `feet.contact_damping_ratio` (shipped 200 Hz, ζ = 1: critically damped, 0.8 ms, µm of sink;
//! Rapier's 60 Hz, ζ = 10 creeps for 53 ms and lets the soles move 0.05 mm; docs/plants.md "Feet on the
//! floor" has the measurements). Contact recycling (Rapier keeps a pair's points and world lever
//! arms until the pair moved `normalized_contact_recycle_distance`, 5 cm by default) refreshes
//! after 0.1 mm, so a tipping sole's lever arms follow its corners. Substeps and PGS iterations
//! are the scenario's; no contact skin; Rapier's 2 cm prediction distance.
//! - Gravity along −z. Sleeping, self contacts and joint contacts are off.
//! - The wall (see [`WallSettings`](crate::WallSettings)): a kinematic cuboid whose face is at the hand's x at t = 0
//!   plus an offset, with either a virtual spring on the hand point or a real Rapier contact;
//!   either with Coulomb friction μ (`wall.friction`): the stiction model of
//!   [`crate::friction_update`] on the spring, Rapier's contact friction on the
//!   contact (docs/friction.md).
//!
//! # Rapier's root velocity and how it is mapped (measured from the 0.36.1 sources and tested)
//! Rapier's free-root generalized velocity `[v; ω]` is **the world velocity of the root rigid
//! body's centre of mass** (the root link's body Jacobian is the identity and its children's
//! lever arms start at the root's world CoM), while the root *pose* is integrated as
//! `origin += v dt`. The two agree only when the root's local CoM is its frame origin (measured:
//! a lone root with its CoM 0.1 m off its origin, given ω = 1 rad/s and v = 0, keeps its origin
//! fixed and swings its CoM round it, i.e. moves its CoM with zero momentum). So the
//! plant puts the root rigid body's frame **at the waist CoM** (waist axes): `P_root = P_B ·
//! T(c_B)`, with `c_B` the waist CoM in the waist frame. Our `V_B` (velocity of the waist
//! origin) follows from `v_B = v_c + [r]× ω`, `r = R_B c_B`, i.e. `ν = T ν_rapier` with
//! `T = [[I, [r]×, 0], [0, I, 0], [0, 0, I]]`, and `M = T⁻ᵀ M_rapier T⁻¹`
//! (`tests/plant_model.rs` checks this against `rns_control::mass_matrix` to 1e-9).
//!
//! # Solver
//! `dt`, `substeps` (Rapier's `num_solver_iterations`: the TGS-soft substeps) and
//! `solver_iterations` (`num_internal_pgs_iterations` per substep) come from [`PlantSettings`].
//!
//! Rapier is the patched 0.36.1 of `vendor/rapier3d-f64` (patches/README.md): its
//! gyroscopic and Coriolis forces are explicit (`Multibody::set_implicit_coriolis(false)`), so one
//! step integrates `M ν̇ = τ − C − G` by semi-implicit Euler, plus the constraint impulses.
//!
//! # Allocation
//! The plant's own per-step code allocates nothing after [`RapierPlant::new`]; Rapier 0.36 itself
//! still allocates small buffers inside its step (solver vectors, the LU's pivot list; the
//! patched crate factorises the multibody mass matrix in reused storage).

mod build;
mod convert;

use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Translation3, Vector3, Vector6};
use rapier3d_f64::glamx::{DMat3, DQuat, DVec3};
use rapier3d_f64::prelude::*;
use rns_control::{Configuration, JointIndex};

use convert::{pose_from_r, vec_to_r};

#[cfg(doc)]
use super::FootModel;
use super::{
    spring_wall_force, FrictionAnchor, Plant, PlantError, PlantSettings, TorqueLimiter, WallContact, WallModel,
};

/// A sole: welded to the ground (`joint`), standing on the floor (`collider`), or free.
#[derive(Clone, Debug)]
struct Sole {
    body: usize,
    /// Sole frame in its body frame.
    placement: Isometry3<f64>,
    /// Sole frame in the world at t = 0 (after settling).
    pose0: Isometry3<f64>,
    /// The weld's ground frame (the sole frame as built, before settling).
    anchor: Isometry3<f64>,
    joint: Option<ImpulseJointHandle>,
    collider: Option<ColliderHandle>,
}

/// The wall as built.
#[derive(Clone, Debug)]
struct Wall {
    face_x: f64,
    collider: ColliderHandle,
    hand_collider: Option<ColliderHandle>,
}

/// HOAP-2 in Rapier. See the [module docs](self).
pub struct RapierPlant {
    settings: PlantSettings,
    model_name: String,
    joint_names: Vec<String>,
    joint_ids: Vec<JointIndex>,
    joint_limits: Vec<(f64, f64)>,
    t: f64,

    pipeline: PhysicsPipeline,
    params: IntegrationParameters,
    gravity: DVec3,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,

    mb: MultibodyIndex,
    /// Per model body: rigid body and multibody link id.
    handles: Vec<RigidBodyHandle>,
    links: Vec<usize>,
    /// Per DOF: child body, parent body, axis in the child frame, generalized-velocity index.
    dof_child: Vec<usize>,
    dof_parent: Vec<usize>,
    dof_axis: Vec<DVec3>,
    dof_col: Vec<usize>,
    /// Waist CoM in the waist frame (the root rigid body's frame origin).
    root_com: Vector3<f64>,
    /// Local CoM per model body (body frame; the root's is `root_com`).
    body_com: Vec<Vector3<f64>>,

    hand_body: usize,
    hand_placement: Isometry3<f64>,
    soles: [Sole; 2],
    /// The floor's collider (the contact feet stand on it).
    floor: ColliderHandle,
    wall: Option<Wall>,
    /// Current force of the hand on the wall, N (x: the push; y, z: the friction negated).
    push: Vector3<f64>,
    /// The spring wall's stiction anchor, and what the contact did at the current state.
    anchor: FrictionAnchor,
    contact: WallContact,
    /// Per-joint explicit-damper limits, 1/s.
    damper_limits: Vec<f64>,
    /// The actuators' effort limits (`simulation.torque_limits`).
    limiter: TorqueLimiter,
}

impl RapierPlant {
    /// Builds the world from `model` at `q0` (ν = 0). See the module docs for what is built.
    ///
    /// # Errors
    /// Bad settings (named by their config key), a model without the frames of
    /// [`PlantSettings::frames`] (the hand and the two soles) or, for the `rapier-contact` wall,
    /// without a hand ball ([`PlantError::NoHandRadius`]), a prismatic joint, a `q0` that does
    /// not fit, or a joint damper above the stability limit ([`PlantError::UnstableDamping`]).
    pub fn new(
        model: &rns_control::Model,
        q0: &Configuration,
        settings: &PlantSettings,
    ) -> Result<RapierPlant, PlantError> {
        build::build(model, q0, settings)
    }

    /// The settings the plant was built with.
    pub fn settings(&self) -> &PlantSettings {
        &self.settings
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.t
    }

    fn multibody(&self) -> &Multibody {
        self.multibody_joints.get_multibody(self.mb).expect("the plant's multibody exists for its lifetime")
    }

    /// World pose of the waist (model body 0) from the root rigid body at the waist CoM.
    fn waist_pose(&self) -> Isometry3<f64> {
        let root = pose_from_r(self.multibody().link(0).expect("root link").local_to_world());
        root * Translation3::from(-self.root_com)
    }

    /// World pose of model body `b`.
    fn body_pose(&self, b: usize) -> Isometry3<f64> {
        if b == 0 {
            self.waist_pose()
        } else {
            pose_from_r(self.multibody().link(self.links[b]).expect("link").local_to_world())
        }
    }

    /// Reads the state in the project's convention: `q.base` the waist pose, `q.joints` = θ,
    /// `v = [v_B; ω_B; θ̇]` with `v_B` the world velocity of the waist origin. Allocation free.
    ///
    /// # Panics
    /// If `q.joints` or `v` does not have the model's sizes.
    pub fn state(&self, q: &mut Configuration, v: &mut DVector<f64>) {
        let n = self.dof_col.len();
        assert!(
            q.joints.len() == n && v.len() == n + 6,
            "RapierPlant::state: buffers must have {n} joints and {} velocities",
            n + 6
        );
        let mb = self.multibody();
        q.base = self.waist_pose();
        let nu = mb.generalized_velocity();
        let vc = Vector3::new(nu[0], nu[1], nu[2]);
        let w = Vector3::new(nu[3], nu[4], nu[5]);
        let r = q.base.rotation * self.root_com;
        let vb = vc + r.cross(&w);
        v.fixed_rows_mut::<3>(0).copy_from(&vb);
        v.fixed_rows_mut::<3>(3).copy_from(&w);
        for k in 0..n {
            let link = mb.link(self.links[self.dof_child[k]]).expect("link");
            // Revolute joints keep their angle in the AngX coordinate of the joint frame.
            q.joints[k] = link.joint().coords()[3];
            v[6 + k] = nu[self.dof_col[k]];
        }
    }

    /// World velocity of a point `p` (world) of model body `b`, from Rapier's body Jacobian
    /// (`[v_com; ω] = J_b ν_rapier`). Allocation free.
    fn point_velocity(&self, b: usize, p: &Vector3<f64>) -> Vector3<f64> {
        let mb = self.multibody();
        let link = self.links[b];
        let jac = mb.body_jacobian(link);
        let nu = mb.generalized_velocity();
        let mut tw = [0.0; 6];
        for (c, &x) in nu.iter().enumerate() {
            for (r, t) in tw.iter_mut().enumerate() {
                *t += jac[(r, c)] * x;
            }
        }
        let com = self.body_pose(b) * nalgebra::Point3::from(self.body_com[b]);
        let vc = Vector3::new(tw[0], tw[1], tw[2]);
        let w = Vector3::new(tw[3], tw[4], tw[5]);
        vc + w.cross(&(p - com.coords))
    }

    /// World pose of the hand frame ([`crate::PlantFrames::hand`]).
    pub fn hand_pose(&self) -> Isometry3<f64> {
        self.body_pose(self.hand_body) * self.hand_placement
    }

    /// The force the right hand exerts **on the wall**, N (x ≥ 0 = pressing, y and z the
    /// friction it drags the wall with; `f_H = −push` on the hand, `docs/conventions.md`).
    /// Spring model: the spring and friction laws at the current state (the force the next
    /// [`step`](Self::step) applies). Contact model: the contact impulse (normal and friction)
    /// of the last substep divided by its length. 0 without a wall.
    pub fn hand_push_force(&self) -> Vector3<f64> {
        self.push
    }

    /// The hand–wall contact of the last step ([`Plant::wall_contact`]).
    pub fn wall_contact(&self) -> WallContact {
        self.contact
    }

    /// The spring model's push and friction at the current state (the friction moves the
    /// stiction anchor): into `push` and `contact`.
    fn update_spring_wall(&mut self) {
        if self.wall.is_none() {
            return;
        }
        let face_x = self.wall.as_ref().map_or(f64::NAN, |w| w.face_x);
        let p = self.hand_pose().translation.vector;
        let vel = self.point_velocity(self.hand_body, &p);
        (self.push, self.contact) =
            spring_wall_force(&mut self.anchor, p, vel, face_x, &self.settings.wall, self.settings.dt);
    }

    /// The contact model's force from the last step's contact impulses: the normal impulse
    /// (`total_impulse`) and the friction impulse of each contact point, in the tangent basis
    /// Rapier's solver used (`compute_tangent_contact_directions`: `t₁` =
    /// `OrthonormalBasis::orthonormal_vector` of `d = −n`, `t₂ = d × t₁`), acting on collider 1 (on collider 2 with
    /// the opposite sign, as the normal impulse). Into `push` and `contact`; the slip velocity
    /// is the hand point's velocity in the wall plane while it slides (the friction force on
    /// the cone: `|f_t| ≥ (1 − 10⁻³) μ F_n`, Rapier's PGS clamps each point's friction impulse
    /// to `μ λ_n`).
    fn update_contact_wall(&mut self) {
        self.push = Vector3::zeros();
        self.contact = WallContact::default();
        let Some(wall) = &self.wall else { return };
        let Some(hand) = wall.hand_collider else { return };
        let Some(pair) = self.narrow_phase.contact_pair(wall.collider, hand) else { return };
        // total_impulse() is Σ normal·λ with the normal from collider1 to collider2: the impulse
        // on collider2.
        let normal = pair.total_impulse();
        let mut friction_on_1 = DVec3::ZERO;
        for m in pair.solver_manifolds() {
            let d = -m.data.normal;
            let t1 = rapier3d_f64::utils::OrthonormalBasis::orthonormal_vector(d);
            let t2 = d.cross(t1);
            for c in &m.points {
                friction_on_1 += t1 * c.data.tangent_impulse.x + t2 * c.data.tangent_impulse.y;
            }
        }
        let on_2 = normal - friction_on_1;
        let on_hand = if pair.collider2 == hand { on_2 } else { -on_2 };
        let h = self.substep_dt();
        let on_hand = Vector3::new(on_hand.x, on_hand.y, on_hand.z) / h;
        let push = -on_hand.x;
        let friction = Vector3::new(0.0, on_hand.y, on_hand.z);
        // −0 would print as "-0.0" in the logs of a frictionless run.
        self.push = Vector3::new(
            push,
            if friction.y == 0.0 { 0.0 } else { -friction.y },
            if friction.z == 0.0 { 0.0 } else { -friction.z },
        );
        let p = self.hand_pose().translation.vector;
        let vel = self.point_velocity(self.hand_body, &p);
        let touching = push > 0.0;
        let mu = self.settings.wall.friction;
        let sticking = touching && mu > 0.0 && friction.norm() < (1.0 - 1e-3) * mu * push;
        let slip_velocity = if touching && !sticking { Vector3::new(0.0, vel.y, vel.z) } else { Vector3::zeros() };
        self.contact = WallContact { touching, friction, slip_velocity, sticking };
    }

    fn substep_dt(&self) -> f64 {
        self.settings.dt / self.settings.substeps as f64
    }

    /// Applies `tau` (one torque per DOF, N·m) as pure joint torques (`+τ a` on the child body,
    /// `−τ a` on the parent, `a` the world joint axis, so that exactly τ acts on that DOF and
    /// nothing on the others), plus the wall spring on the hand point (spring model), and steps
    /// `dt`. Allocation free in the plant's own code.
    ///
    /// # Errors
    /// A `tau` of the wrong length or with a non-finite entry; [`PlantError::Diverged`] on a
    /// non-finite state or a sole drifting farther than `foot_drift_limit`.
    pub fn step(&mut self, tau: &DVector<f64>) -> Result<(), PlantError> {
        let n = self.dof_col.len();
        if tau.len() != n {
            return Err(PlantError::Torque(format!("{} entries given, the model has {n} joints", tau.len())));
        }
        if let Some(k) = tau.iter().position(|x| !x.is_finite()) {
            return Err(PlantError::Torque(format!("τ[{k}] (joint `{}`) = {}", self.joint_names[k], tau[k])));
        }
        for &h in &self.handles {
            let rb = &mut self.bodies[h];
            rb.reset_forces(false);
            rb.reset_torques(false);
        }
        let tau = self.limiter.apply(tau);
        for k in 0..n {
            let child = self.handles[self.dof_child[k]];
            let parent = self.handles[self.dof_parent[k]];
            let a = *self.bodies[child].rotation() * self.dof_axis[k];
            let t = a * tau[k];
            self.bodies[child].add_torque(t, false);
            self.bodies[parent].add_torque(-t, false);
        }
        if self.settings.wall.model == WallModel::Spring && self.push.x > 0.0 {
            let p = vec_to_r(&self.hand_pose().translation.vector);
            let h = self.handles[self.hand_body];
            self.bodies[h].add_force_at_point(DVec3::new(-self.push.x, -self.push.y, -self.push.z), p, false);
        }
        self.pipeline.step(
            self.gravity,
            &self.params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
        self.t += self.settings.dt;
        self.check_state()?;
        match self.settings.wall.model {
            WallModel::Spring => self.update_spring_wall(),
            WallModel::RapierContact => self.update_contact_wall(),
        }
        Ok(())
    }

    fn check_state(&self) -> Result<(), PlantError> {
        let mb = self.multibody();
        if let Some(i) = mb.generalized_velocity().iter().position(|x| !x.is_finite()) {
            let what = if i < 6 { "base twist".to_string() } else { self.dof_name(i) };
            return Err(PlantError::Diverged { t: self.t, quantity: format!("non-finite velocity of {what}") });
        }
        let root = mb.link(0).expect("root").local_to_world();
        if !(root.translation.is_finite() && root.rotation.is_finite()) {
            return Err(PlantError::Diverged { t: self.t, quantity: "non-finite base pose".into() });
        }
        for (sole, name) in self.soles.iter().zip(&self.settings.frames.soles) {
            if sole.joint.is_none() && sole.collider.is_none() {
                continue;
            }
            self.settings.check_sole_drift(self.t, name, self.sole_drift(sole))?;
            if sole.collider.is_some() {
                let tilt = self.sole_tilt(sole);
                if tilt > self.settings.feet.tilt_limit {
                    return Err(PlantError::Diverged {
                        t: self.t,
                        quantity: format!(
                            "sole `{name}` tilted {:.2}° from its initial orientation (feet.tilt_limit = {:.2}°): the foot tips",
                            tilt.to_degrees(),
                            self.settings.feet.tilt_limit.to_degrees()
                        ),
                    });
                }
                if self.contact_wrench(sole)[2] <= 0.0 {
                    return Err(PlantError::Diverged {
                        t: self.t,
                        quantity: format!(
                            "sole `{name}` lost contact with the floor (normal force 0 N): the foot lifts"
                        ),
                    });
                }
            }
        }
        Ok(())
    }

    fn dof_name(&self, col: usize) -> String {
        match self.dof_col.iter().position(|&c| c == col) {
            Some(k) => format!("joint `{}`", self.joint_names[k]),
            None => format!("DOF {col}"),
        }
    }

    fn sole_pose(&self, sole: &Sole) -> Isometry3<f64> {
        self.body_pose(sole.body) * sole.placement
    }

    fn sole_drift(&self, sole: &Sole) -> f64 {
        (self.sole_pose(sole).translation.vector - sole.pose0.translation.vector).norm()
    }

    /// Angle between a sole's orientation and its initial one, rad.
    fn sole_tilt(&self, sole: &Sole) -> f64 {
        sole.pose0.rotation.angle_to(&self.sole_pose(sole).rotation)
    }

    /// The floor's wrench on a contact sole over the last step, `[f; n]`, world axes, moment
    /// about the sole frame origin (see [`foot_wrenches`](Self::foot_wrenches)).
    fn contact_wrench(&self, sole: &Sole) -> Vector6<f64> {
        let Some(collider) = sole.collider else { return Vector6::zeros() };
        let Some(pair) = self.narrow_phase.contact_pair(self.floor, collider) else { return Vector6::zeros() };
        let foot_is_second = pair.collider2 == collider;
        let origin = vec_to_r(&self.sole_pose(sole).translation.vector);
        let com = self.bodies[self.handles[sole.body]].center_of_mass();
        let (mut f, mut n) = (DVec3::ZERO, DVec3::ZERO);
        for m in pair.solver_manifolds() {
            // The solver pushes collider 1 along −normal and collider 2 along +normal; the
            // friction impulse acts on collider 1 along the tangent basis (t1, −normal × t1).
            let dir1 = -m.data.normal;
            for c in &m.data.solver_contacts {
                let d = &m.points[c.contact_indices()[0] as usize].data;
                let on_first = dir1 * d.impulse + tangent_impulse_world(d, dir1);
                let (on_foot, arm) = if foot_is_second { (-on_first, d.solver_dp2) } else { (on_first, d.solver_dp1) };
                // The solver applies the impulse at the body's CoM plus its (frozen) lever arm.
                let point = com + arm;
                f += on_foot;
                n += (point - origin).cross(on_foot);
            }
        }
        // `impulse` and `tangent_impulse` are the totals over the step's substeps.
        let h = self.settings.dt;
        Vector6::new(f.x / h, f.y / h, f.z / h, n.x / h, n.y / h, n.z / h)
    }

    /// Largest translation of either sole frame from its t = 0 pose, m.
    pub fn foot_drift(&self) -> f64 {
        self.soles.iter().map(|s| self.sole_drift(s)).fold(0.0, f64::max)
    }

    /// The ground's reaction wrench on each sole `[right, left]`, `[f; n]` in world axes, the
    /// moment about the current sole frame origin (N, N·m). Zero with `feet_fixed = false`.
    ///
    /// Contact feet: the sum over the sole's solver contact points of the normal and friction
    /// impulses of the last step (Rapier stores each point's total over the substeps), each
    /// applied where the solver applied it (the foot body's CoM plus the point's lever arm), the
    /// moment taken about the sole origin, divided by `dt`.
    ///
    /// Welded feet: the weld impulses, averaged over the last substep (Rapier keeps the last
    /// substep's joint impulses: wrench = impulse / (dt / substeps)).
    ///
    /// Decoding of the `FixedJoint` impulses (Rapier 0.36 `JointConstraintHelper`): the three
    /// linear rows push along the axes of the joint's first frame (the sole's t = 0 frame, as the
    /// ground is body 1) at the sole origin; the three angular rows use the basis
    /// `sgn · D(q₁, q₂)ᵀ` of the quaternion-error derivative, `D = ½ (v₁v₂ᵀ + w₁w₂ I −
    /// [w₂v₁ + w₁v₂]× + [v₁]×[v₂]×)` (≈ ½ R₁ while the weld holds).
    pub fn foot_wrenches(&self) -> [Vector6<f64>; 2] {
        let h = self.substep_dt();
        let mut out = [Vector6::zeros(); 2];
        for (o, sole) in out.iter_mut().zip(&self.soles) {
            if sole.collider.is_some() {
                *o = self.contact_wrench(sole);
                continue;
            }
            let Some(jh) = sole.joint else { continue };
            let Some(joint) = self.impulse_joints.get(jh) else { continue };
            let lam = joint.impulses;
            let q1 = convert::rot_to_r(&sole.anchor.rotation);
            let q2 = convert::rot_to_r(&(self.body_pose(sole.body) * sole.placement).rotation);
            let basis = DMat3::from_quat(q1);
            // The stored impulses are those of the rows' direction as seen from body 1 (the
            // ground); the wrench on the sole (body 2) is their opposite (checked by
            // tests/plant_step.rs: the soles carry +m g and balance gravity's moment).
            let f = -(basis * DVec3::new(lam[0], lam[1], lam[2])) / h;
            let ang_basis = quat_error_basis(q1, q2);
            let n = -(ang_basis * DVec3::new(lam[3], lam[4], lam[5])) / h;
            *o = Vector6::new(f.x, f.y, f.z, n.x, n.y, n.z);
        }
        out
    }

    /// x of the wall face, m (`NaN` without a wall).
    pub fn wall_face_x(&self) -> f64 {
        self.wall.as_ref().map_or(f64::NAN, |w| w.face_x)
    }

    /// World pose of every model body (the waist first), for the renderer.
    ///
    /// # Panics
    /// If `out` is shorter than the number of model bodies.
    pub fn body_poses(&self, out: &mut [Isometry3<f64>]) {
        assert!(out.len() >= self.handles.len(), "RapierPlant::body_poses: need {} poses", self.handles.len());
        for (b, o) in out.iter_mut().enumerate().take(self.handles.len()) {
            *o = self.body_pose(b);
        }
    }

    /// Rapier's generalized mass matrix at the current configuration (armature included, no
    /// damping term), mapped to the project's coordinates: `T⁻ᵀ M_rapier T⁻¹` (module docs).
    /// Allocates; for tests and diagnostics.
    pub fn generalized_mass_matrix(&mut self) -> DMatrix<f64> {
        let mb = self.multibody_joints.get_multibody_mut(self.mb).expect("multibody");
        // Re-runs Rapier's forward kinematics and assembles M with dt = 0 (no implicit
        // damping/spring diagonal), leaving its LU in `inv_augmented_mass`.
        let _ = mb.dof_inverse_inertia(&self.bodies);
        // `inv_augmented_mass` is the LU factorisation P M = L U of M itself: rebuild M.
        let (perm, l, u) = mb.inv_augmented_mass().clone().unpack();
        let mut m_r = l * u;
        perm.inv_permute_rows(&mut m_r);
        let r = self.waist_pose().rotation * self.root_com;
        let nv = m_r.nrows();
        // T⁻¹ = [[I, -[r]×], [0, I]] on the base block, identity elsewhere.
        let mut tinv = DMatrix::<f64>::identity(nv, nv);
        tinv.view_mut((0, 3), (3, 3)).copy_from(&(-skew(&r)));
        tinv.transpose() * m_r * tinv
    }

    /// The largest stable explicit joint damper `K_d` (acceleration gain, 1/s) at t = 0: the
    /// minimum over the joints of [`joint_damper_limits`](Self::joint_damper_limits).
    ///
    /// Derivation. The RNS damper asks for `θ̈ = −K_d θ̇`; the controller turns it into a torque
    /// `τ ≈ −M_l K_d θ̇`, computed from the state at the start of the step and held during it
    /// (explicit). Taking one joint `j` alone, the torque `−M_jj K_d θ̇_j` changes its rate by
    /// `dt · τ / I_eff,j`, with `1 / I_eff,j = (P)_jj` the plant's effective inverse inertia of
    /// that DOF (the joint block of `M⁻¹`, projected on the foot constraints when the feet are
    /// welded; armature included in `M`). So `θ̇⁺ = (1 − dt K_d M_jj / I_eff,j) θ̇`, stable for
    /// `K_d < 2 I_eff,j / (dt M_jj)`: the torque-gain rule `K_τ < 2 I_eff / dt` with
    /// `K_τ = M_jj K_d`. A controller that applies the full, consistent `M_l` (and projects
    /// on the constraints) cancels the inertia exactly and the limit becomes `2 / dt`.
    pub fn max_stable_joint_damper(&self) -> f64 {
        self.damper_limits.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Per joint, the explicit-damper limit `2 I_eff,j / (dt M_jj)`, 1/s (see
    /// [`max_stable_joint_damper`](Self::max_stable_joint_damper)).
    pub fn joint_damper_limits(&self) -> &[f64] {
        &self.damper_limits
    }

    /// The joint closest to (or farthest past) one of its limits and its margin, rad
    /// (`min(θ − lower, upper − θ)`; negative = outside). Limits are monitored, not enforced.
    pub fn worst_joint_limit_margin(&self) -> (JointIndex, f64) {
        let mb = self.multibody();
        let mut worst = (0, f64::INFINITY);
        for (k, &(lo, hi)) in self.joint_limits.iter().enumerate() {
            let th = mb.link(self.links[self.dof_child[k]]).expect("link").joint().coords()[3];
            let m = (th - lo).min(hi - th);
            if m < worst.1 {
                worst = (k, m);
            }
        }
        (self.joint_ids[worst.0], worst.1)
    }

    /// See [`Plant::settle`]: `steps` steps under `tau`, then velocities zeroed (every link's
    /// rigid body too), the clock back to 0, the sole poses and the saturation count reset. The
    /// welds keep their anchors (their tiny settled error is what carries the load).
    ///
    /// # Errors
    /// As [`step`](Self::step): a bad `tau` or a settling robot that diverges.
    pub fn settle(&mut self, tau: &DVector<f64>, steps: usize) -> Result<(), PlantError> {
        for _ in 0..steps {
            self.step(tau)?;
        }
        {
            let mb = self.multibody_joints.get_multibody_mut(self.mb).expect("multibody");
            mb.generalized_velocity_mut().fill(0.0);
        }
        for &h in &self.handles {
            let rb = &mut self.bodies[h];
            rb.set_linvel(DVec3::ZERO, false);
            rb.set_angvel(DVec3::ZERO, false);
        }
        self.t = 0.0;
        for k in 0..2 {
            self.soles[k].pose0 = self.sole_pose(&self.soles[k]);
        }
        self.limiter.reset_count();
        if self.settings.wall.model == WallModel::Spring {
            self.update_spring_wall();
        }
        Ok(())
    }

    /// The actuator limits the plant applies (`simulation.torque_limits`, the effort limits).
    pub fn torque_limiter(&self) -> &TorqueLimiter {
        &self.limiter
    }

    /// Name of the model the plant was built from.
    pub fn model_name(&self) -> &str {
        &self.model_name
    }
}

impl Plant for RapierPlant {
    fn time(&self) -> f64 {
        RapierPlant::time(self)
    }

    fn state(&self, q: &mut Configuration, v: &mut DVector<f64>) {
        RapierPlant::state(self, q, v)
    }

    fn hand_push_force(&self) -> Vector3<f64> {
        RapierPlant::hand_push_force(self)
    }

    fn wall_contact(&self) -> WallContact {
        RapierPlant::wall_contact(self)
    }

    fn foot_wrenches(&self) -> [Vector6<f64>; 2] {
        RapierPlant::foot_wrenches(self)
    }

    fn foot_drift(&self) -> f64 {
        RapierPlant::foot_drift(self)
    }

    fn wall_face_x(&self) -> f64 {
        RapierPlant::wall_face_x(self)
    }

    fn step(&mut self, tau: &DVector<f64>) -> Result<(), PlantError> {
        RapierPlant::step(self, tau)
    }

    fn settle(&mut self, tau: &DVector<f64>, steps: usize) -> Result<(), PlantError> {
        RapierPlant::settle(self, tau, steps)
    }

    fn torque_saturated_steps(&self) -> u64 {
        self.limiter.saturated_steps()
    }
}

/// The total friction impulse of a contact point over the step, world axes, on the pair's first
/// collider. Rapier stores it as two coordinates in the tangent basis `(t₁, d × t₁)` of the
/// step (`d` = the force direction on collider 1), a basis it does not keep; the last
/// substep's impulse is also kept as a world vector `w` with the same two coordinates `(a, b)`
/// in that basis, which gives it back: `t₁ = (a w − b d × w) / (a² + b²)`. With one substep
/// the total is that last impulse.
fn tangent_impulse_world(d: &ContactData, dir1: DVec3) -> DVec3 {
    let w = d.warmstart_tangent_world;
    let (a, b) = (d.warmstart_tangent_impulse.x, d.warmstart_tangent_impulse.y);
    let total = d.tangent_impulse;
    let norm2 = a * a + b * b;
    if norm2 == 0.0 {
        // No friction at the last substep: the world basis is lost; the total is then the
        // earlier substeps' alone (0 with one substep).
        return DVec3::ZERO;
    }
    if total.x == a && total.y == b {
        return w;
    }
    let t1 = (w * a - dir1.cross(w) * b) / norm2;
    let t2 = dir1.cross(t1);
    t1 * total.x + t2 * total.y
}

/// `[a]×`.
fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Rapier's angular basis of a locked joint: `sgn(q₁·q₂) · D(q₁, q₂)ᵀ` (see
/// [`RapierPlant::foot_wrenches`]).
fn quat_error_basis(q1: DQuat, q2: DQuat) -> DMat3 {
    let v1 = DVec3::new(q1.x, q1.y, q1.z);
    let v2 = DVec3::new(q2.x, q2.y, q2.z);
    let cross =
        |a: DVec3| DMat3::from_cols(DVec3::new(0.0, a.z, -a.y), DVec3::new(-a.z, 0.0, a.x), DVec3::new(a.y, -a.x, 0.0));
    let outer = DMat3::from_cols(v1 * v2.x, v1 * v2.y, v1 * v2.z);
    let d = (outer + DMat3::from_diagonal(DVec3::splat(q1.w * q2.w)) - cross(v1 * q2.w + v2 * q1.w)
        + cross(v1) * cross(v2))
        * 0.5;
    let sgn = if q1.dot(q2) < 0.0 { -1.0 } else { 1.0 };
    d.transpose() * sgn
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_friction_impulse_world_vector_comes_back_from_its_coordinates() {
        // A force direction and a tangent basis as Rapier builds them (t2 = d × t1).
        let d = DVec3::new(0.1, -0.2, 1.0).normalize();
        let t1 = d.cross(DVec3::new(1.0, 0.3, -0.2)).normalize();
        let t2 = d.cross(t1);
        // Last substep (a, b) = (0.3, -0.7), kept also as a world vector; total over the step (1.1, 0.4).
        let mut c = ContactData {
            warmstart_tangent_impulse: nalgebra::Vector2::new(0.3, -0.7),
            warmstart_tangent_world: t1 * 0.3 + t2 * -0.7,
            tangent_impulse: nalgebra::Vector2::new(1.1, 0.4),
            ..ContactData::default()
        };
        let w = tangent_impulse_world(&c, d);
        assert!((w - (t1 * 1.1 + t2 * 0.4)).length() < 1e-14, "{w:?}");
        // One substep: the total is the last impulse itself.
        c.tangent_impulse = c.warmstart_tangent_impulse;
        assert_eq!(tangent_impulse_world(&c, d), c.warmstart_tangent_world);
        // No friction at all.
        assert_eq!(tangent_impulse_world(&ContactData::default(), d), DVec3::ZERO);
    }

    #[test]
    fn quat_error_basis_is_half_rotation_at_zero_error() {
        let q = DQuat::from_axis_angle(DVec3::new(0.3, -0.5, 0.8).normalize(), 0.7);
        let b = quat_error_basis(q, q);
        let r = DMat3::from_quat(q) * 0.5;
        assert!((b - r).abs().to_cols_array().iter().all(|x| *x < 1e-15));
    }
}
