//! The exact plant: HOAP-2 on `rns-control`'s own verified dynamics, with no physics engine.
//!
//! # What is simulated
//! The same robot, wall and welds as the Rapier plant ([`super::RapierPlant`]), from the same
//! [`Model`] (the plant keeps its own copy and its own [`Data`]: it shares nothing with the
//! controller), with the equation of motion (paper eq. 1) written directly:
//!
//! `M(q) ν̇ + C(q, ν) + G(q) = [0; τ] + J_Fᵀ λ + J_Hᵀ [−f_w; 0]`
//!
//! with `f_w` the hand's force on the wall: the spring push along x and, with
//! `wall.friction` > 0, the friction of the stiction model ([`crate::friction_update`]) negated
//! along y, z, both evaluated at the state after each step and held over the next, as in the
//! Rapier plant.
//!
//! `M` by CRBA, `C` and `G` by RNEA ([`rns_control::mass_matrix`], [`rns_control::bias_terms`]),
//! `J_F` the two sole frame Jacobians, `J_H` the hand frame Jacobian
//! ([`rns_control::frame_jacobian`]). Each is checked against finite differences and the
//! equation-of-motion identities in `rns-control`'s tests.
//!
//! # One step, and how it matches Rapier 0.36
//! Rapier's TGS-soft step for a multibody with impulse joints (read from `rapier3d-f64` 0.36.1,
//! `staged_island_solver/worker.rs`, `helpers.rs`, `multibody.rs`,
//! `generic_joint_constraint*.rs`), per substep of length `h = dt / substeps`:
//! 1. free velocity `ν_free = ν + h M⁻¹ (τ_gen − C − G)` with the forces held over the step (joint
//!    torques, gravity, the wall's push and friction at the hand point);
//! 2. the weld rows, solved with bias: `J_F ν_b = −β e` (`e` the pose error of each sole from its
//!    t = 0 pose, `β` from Rapier's joint softness, [`weld_bias_rate`]);
//! 3. positions integrated with `ν_b` (root frame at the waist CoM: `r_c += v_c h`,
//!    `R ← exp(ω h) R`; joints `θ += θ̇ h`);
//! 4. the weld rows again without bias (the "relax" pass): `J_F ν⁺ = 0`, Jacobians of step 2.
//!
//! The exact plant does exactly these four things, with the weld rows solved **exactly**
//! (a Schur complement on `M`, below) where Rapier runs `solver_iterations` Gauss–Seidel sweeps
//! from zero impulse (joint warm starting is off in Rapier by default). With one factorisation,
//! `Λ = −A⁻¹ J_F ν_free` is the whole impulse of the step (bias and relax passes together, what
//! Rapier writes back), `Λ₁ = Λ − A⁻¹ β e` the biased one, and
//! `ν_b = ν_free + M⁻¹ J_Fᵀ Λ₁`, `ν⁺ = ν_free + M⁻¹ J_Fᵀ Λ`. The foot wrenches are `Λ / h`
//! (world `[f; n]` at each sole origin as it was at the start of the last substep, since
//! `J_F`'s rows are `[v; ω]` of the sole origin; the weld keeps it within ~1e-10 m of the
//! current one).
//!
//! What differs from Rapier, on purpose or because Rapier is not exact (measured by
//! `tests/cross_plant.rs`, numbers in docs/plants.md, "The exact plant"):
//! - **Exact weld rows**: Rapier's `solver_iterations` = 4 Gauss–Seidel sweeps over the 12
//!   coupled rows, from zero impulse every step, do not converge. On the first step, when the
//!   whole weight comes onto the welds, the soles sink 0.36 µm and the joints pick up up to
//!   2e-3 rad/s (the controller's damper answers with up to 9.5e-4 N·m); afterwards a sole
//!   drift of ~4e-7 m persists, removed each step by the bias and re-made by the sweeps. With
//!   50 sweeps the first steps of the two plants agree to rounding. Here the rows hold to
//!   rounding.
//! - **Velocity-product terms**: unpatched Rapier integrates the Coriolis and gyroscopic terms
//!   semi-implicitly (its free velocity solves with `M + h ∂(Cν)/∂ν`, falling back to explicit
//!   when that injects energy); the patched Rapier the project ships integrates them explicitly
//!   (`Multibody::set_implicit_coriolis(false)`, see patches/README.md), like this
//!   plant, which takes `C(q, ν)` at the start of the step. With Rapier's sweeps converged that
//!   was nearly all of the difference between the plants (8.7e-6 N·m of torque over 1–2 s of the
//!   scenario semi-implicit, 3.1e-7 N·m explicit; `tests/cross_plant.rs`).
//! - What is left differs at `O(h²)` per step, so at `O(h)` over a run (it halves with `h`): two
//!   first-order integrators of the same dynamics. Rapier's velocity lives at the waist CoM and
//!   is read back at the new pose (an `O(h)` one-step difference that does not accumulate); the
//!   other terms are not pinned down.
//! - **The wall force** is `J_Hᵀ f` at the current configuration of each substep; Rapier keeps
//!   the force and its moment about the hand body's CoM from the start of the step (identical
//!   with one substep, the shipped setting).
//! - `solver_iterations` has no meaning here and is ignored; `substeps` is honoured.
//! - **Nothing is shared with the controller**: the controller's `M` is its *model* of the
//!   robot, the plant's `M` the robot itself. They coincide today (same URDF, exact sensing), but
//!   a model-error or sensor layer between them would make a shared `M` silently wrong, so the
//!   plant computes its own kinematics and dynamics (about 40 % of its step). Within the plant
//!   nothing is computed twice: the end-of-step kinematics (for the wall push and the drift
//!   check) are the next step's, and one factorisation serves the free velocity, both weld
//!   passes and the foot wrenches.
//!
//! # The solve
//! `M = LᵀL` is factorised with the tree's sparsity (Featherstone, *Rigid Body Dynamics
//! Algorithms*, §6.5, "LTL"; module `tree_factor`): with the base's six DOFs a chain and every
//! joint DOF a child of its parent body's DOF, processing the DOFs from the leaves to the root
//! produces no fill, so `L` has entries only at (DOF, ancestor DOF): 203 for HOAP-2's 26 DOFs.
//! Then `u = L⁻ᵀ τ_gen`; `Z = L⁻ᵀ J_Fᵀ`, whose columns for a sole live on the path from the
//! sole to the root only (12 of 26 entries, solved on that path); the Schur complement
//! `A = J_F M⁻¹ J_Fᵀ = ZᵀZ` (12 × 12: each sole's block over its path, the coupling over the
//! shared base DOFs; Cholesky on the stack); `J_F ν_free = J_F ν + h Zᵀu`; and each velocity is
//! one sparse solve `ν + L⁻¹ (h u + Z Λ)`. Nothing allocates after [`ExactPlant::new`].
//!
//! # Drift stabilisation
//! The velocity-level weld holds `J_F(q) ν⁺ = 0` at the start-of-step Jacobian, so the soles
//! move by `O(h² |ν|²)` per step; the bias `β e` (≈ `e / h`, as in Rapier) removes that error
//! at the next step, so the drift stays at that second-order level and never accumulates.

mod tree_factor;

use nalgebra::{DVector, Isometry3, Matrix6xX, SMatrix, SVector, UnitQuaternion, Vector3, Vector6};
use rns_control::{Configuration, Data, FrameId, Model};

use super::{
    spring_wall_force, FootModel, FrictionAnchor, Plant, PlantError, PlantSettings, TorqueLimiter, WallContact,
    WallModel,
};
use tree_factor::{TreeFactor, ROOT};

/// Rapier 0.36's default joint softness (`SpringCoefficients::joint_defaults`): natural
/// frequency, Hz. Written here rather than read from Rapier so that a Rapier upgrade that changes
/// it shows in the cross-plant test instead of moving both plants together.
pub const WELD_NATURAL_FREQUENCY_HZ: f64 = 1.0e6;
/// Rapier 0.36's default joint damping ratio (`SpringCoefficients::joint_defaults`).
pub const WELD_DAMPING_RATIO: f64 = 1.0;

/// The weld's position-error feedback rate `β`, 1/s, for a substep `h`: Rapier's
/// `SpringCoefficients::erp_inv_dt`, `ω / (h ω + 2 ζ)` with `ω = 2π f`. For the defaults and
/// h = 1 ms it is 0.99968 / h: nearly the whole pose error is removed in one step.
pub fn weld_bias_rate(h: f64) -> f64 {
    let omega = WELD_NATURAL_FREQUENCY_HZ * std::f64::consts::TAU;
    omega / (h * omega + 2.0 * WELD_DAMPING_RATIO)
}

/// Rows of the two welds (6 per sole).
const NC: usize = 12;

type Mat12 = SMatrix<f64, NC, NC>;
type Vec12 = SVector<f64, NC>;

/// HOAP-2 on the exact model. See the [module docs](self).
pub struct ExactPlant {
    settings: PlantSettings,
    model: Model,
    /// Always holds the forward kinematics of (`q`, `v`); `mass_matrix` holds `L` after a step.
    data: Data,
    q: Configuration,
    v: DVector<f64>,
    t: f64,

    hand: FrameId,
    soles: [FrameId; 2],
    sole_pose0: [Isometry3<f64>; 2],
    /// Wall face x, m (`NaN` without a wall).
    face_x: f64,
    /// Force of the hand on the wall at the current state, N (x: the push; y, z: the friction
    /// negated), applied during the next step.
    push: Vector3<f64>,
    /// The wall friction's stiction anchor and what it did at the current state.
    anchor: FrictionAnchor,
    contact: WallContact,
    /// Ground wrench on each sole over the last substep.
    foot_wrench: [Vector6<f64>; 2],
    /// Waist CoM in the waist frame: the root point Rapier integrates.
    waist_com: Vector3<f64>,

    /// `M = LᵀL` with the tree's sparsity.
    factor: TreeFactor,
    /// Per sole: the DOF of its body, whose path to the root carries the sole's Jacobian.
    sole_dof: [usize; 2],
    /// Number of DOFs the two soles' paths share (the base, and any common trunk).
    shared_dofs: usize,

    // Workspaces.
    /// Generalized force, then `u = L⁻ᵀ τ_gen`.
    force: DVector<f64>,
    /// Velocity increments.
    work: DVector<f64>,
    /// One frame Jacobian.
    jac: Matrix6xX<f64>,
    /// Per sole, `J_sᵀ` then `Z_s = L⁻ᵀ J_sᵀ` on the sole's path (6 columns of the path's
    /// length; zero off the path).
    z: [Vec<f64>; 2],
    /// `J_F ν` and the pose errors `e` of the welds.
    weld_velocity: Vec12,
    weld_error: Vec12,

    damper_limits: Vec<f64>,
    /// The actuator limits (`simulation.torque_limits`, the effort limits).
    limiter: TorqueLimiter,
    /// The torque of the current step after the limiter (a workspace).
    applied: DVector<f64>,
}

impl ExactPlant {
    /// Builds the plant from `model` at `q0` (ν = 0). Gravity is `settings.gravity` along −z
    /// (the model's own gravity is not used).
    ///
    /// # Errors
    /// Bad settings (named by their config key), `wall.model = "rapier-contact"` (the exact
    /// plant has the spring wall only), a model without the frames of
    /// [`PlantSettings::frames`] (the hand and the two soles), a `q0` that does not fit, or a
    /// joint damper above the explicit-integration stability limit
    /// ([`PlantError::UnstableDamping`]).
    pub fn new(model: &Model, q0: &Configuration, settings: &PlantSettings) -> Result<ExactPlant, PlantError> {
        check_settings(settings)?;
        let n = model.n_joints();
        let nv = model.nv();
        super::check_initial_configuration(model, q0)?;
        let frame = |name: &str, why: &'static str| {
            model.frame_id(name).ok_or_else(|| PlantError::MissingFrame {
                model: model.source().to_string(),
                name: name.to_string(),
                why,
            })
        };
        let f = &settings.frames;
        let hand = frame(&f.hand, "the right hand the wall acts on")?;
        let soles = [
            frame(&f.soles[0], "the right sole welded to the ground")?,
            frame(&f.soles[1], "the left sole welded to the ground")?,
        ];

        let mut model = model.clone();
        model.set_gravity(Vector3::new(0.0, 0.0, -settings.gravity));
        let (parent_dof, topo) = dof_tree(&model);
        let factor = TreeFactor::new(&parent_dof, &topo);
        let dof_of = |f: FrameId| model.bodies()[model.frame(f).body.index()].dof.map_or(5, |d| 6 + d.index());
        let sole_dof = [dof_of(soles[0]), dof_of(soles[1])];
        let (path0, path1) = (factor.row(sole_dof[0]).0, factor.row(sole_dof[1]).0);
        let shared_dofs = path0.iter().rev().zip(path1.iter().rev()).take_while(|(a, b)| a == b).count();
        let z = [vec![0.0; 6 * path0.len()], vec![0.0; 6 * path1.len()]];

        let mut data = Data::new(&model);
        let v = DVector::zeros(nv);
        rns_control::forward_kinematics(&model, &mut data, q0, &v);
        let sole_pose0 = [data.frame_pose[soles[0].index()], data.frame_pose[soles[1].index()]];
        let face_x = if settings.wall.enabled {
            data.frame_pose[hand.index()].translation.x + settings.wall.offset
        } else {
            f64::NAN
        };

        let damper_limits = {
            let mut data = data.clone();
            rns_control::mass_matrix(&model, &mut data);
            super::joint_damper_limits(&model, &data, settings, &soles)
        };
        crate::stability::check_joint_damper(&model, settings, &damper_limits)?;

        let limiter = TorqueLimiter::for_model(&model, settings)?;

        let waist_com = model.bodies()[0].com;
        let mut plant = ExactPlant {
            settings: settings.clone(),
            data,
            q: q0.clone(),
            v,
            t: 0.0,
            hand,
            soles,
            sole_pose0,
            face_x,
            push: Vector3::zeros(),
            anchor: FrictionAnchor::default(),
            contact: WallContact::default(),
            foot_wrench: [Vector6::zeros(); 2],
            waist_com,
            factor,
            sole_dof,
            shared_dofs,
            force: DVector::zeros(nv),
            work: DVector::zeros(nv),
            jac: Matrix6xX::zeros(nv),
            z,
            weld_velocity: Vec12::zeros(),
            weld_error: Vec12::zeros(),
            damper_limits,
            limiter,
            applied: DVector::zeros(n),
            model,
        };
        plant.update_wall();
        Ok(plant)
    }

    /// The settings the plant was built with.
    pub fn settings(&self) -> &PlantSettings {
        &self.settings
    }

    /// The plant's own model (the one it was built from, with `settings.gravity`).
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Per joint, the explicit-damper limit `2 I_eff,j / (dt M_jj)` at t = 0, 1/s (the same
    /// rule as [`super::RapierPlant::joint_damper_limits`], from this plant's own dynamics).
    pub fn joint_damper_limits(&self) -> &[f64] {
        &self.damper_limits
    }

    /// The largest stable explicit joint damper `K_d`, 1/s (minimum of
    /// [`joint_damper_limits`](Self::joint_damper_limits)).
    pub fn max_stable_joint_damper(&self) -> f64 {
        self.damper_limits.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Puts the plant at the state (`q`, `v`) (the welds keep their t = 0 poses, the time is
    /// kept): for checks that start from a given motion, such as stepping this plant and
    /// another from one state. The push of the wall is recomputed at that state.
    ///
    /// # Errors
    /// [`PlantError::Configuration`] when the sizes do not fit or a value is not finite.
    pub fn set_state(&mut self, q: &Configuration, v: &DVector<f64>) -> Result<(), PlantError> {
        if q.joints.len() != self.q.joints.len() || v.len() != self.v.len() {
            return Err(PlantError::Configuration(format!(
                "{} joint angles and {} velocities given, the model has {} and {}",
                q.joints.len(),
                v.len(),
                self.q.joints.len(),
                self.v.len()
            )));
        }
        let finite = q.joints.iter().chain(v.iter()).chain(q.base.translation.vector.iter()).all(|x| x.is_finite())
            && q.base.rotation.coords.iter().all(|x| x.is_finite());
        if !finite {
            return Err(PlantError::Configuration("the state is not finite".into()));
        }
        self.q.clone_from(q);
        self.v.copy_from(v);
        rns_control::forward_kinematics(&self.model, &mut self.data, &self.q, &self.v);
        self.update_wall();
        Ok(())
    }

    /// The wall's force at the current state (`data` holds its kinematics): the spring push and
    /// the friction of [`crate::friction_update`] (which moves the stiction anchor), into `push` and
    /// `contact`.
    fn update_wall(&mut self) {
        if !self.settings.wall.enabled {
            return;
        }
        let p = self.data.frame_pose[self.hand.index()].translation.vector;
        let vel = rns_control::frame_velocity(&self.model, &self.data, self.hand);
        let v = Vector3::new(vel[0], vel[1], vel[2]);
        (self.push, self.contact) =
            spring_wall_force(&mut self.anchor, p, v, self.face_x, &self.settings.wall, self.settings.dt);
    }

    /// One substep of length `h` with `tau` and the current push held. `data` holds the
    /// kinematics of (`q`, `v`) on entry and on exit.
    fn substep(&mut self, tau: &DVector<f64>, h: f64) -> Result<(), PlantError> {
        let nv = self.model.nv();
        let (model, data) = (&self.model, &mut self.data);
        rns_control::mass_matrix(model, data);
        rns_control::bias_terms(model, data);

        // τ_gen = [0; τ] − C − G + J_Hᵀ [−push e_x; 0]. (Joint friction, when the plant settings
        // get it, is one more generalized force here.)
        let f = &mut self.force;
        for i in 0..nv {
            f[i] = -(data.bias_velocity[i] + data.bias_gravity[i]);
        }
        for (k, &t) in tau.iter().enumerate() {
            f[6 + k] += t;
        }
        if self.push.x != 0.0 {
            rns_control::frame_jacobian(model, data, self.hand, &mut self.jac);
            for i in 0..nv {
                f[i] -= self.jac[(0, i)] * self.push.x;
            }
            // The friction on the hand, −push along y, z (zero on a frictionless wall, and then
            // skipped so that such a run is bit for bit the frictionless plant's).
            if self.push.y != 0.0 || self.push.z != 0.0 {
                for i in 0..nv {
                    f[i] -= self.jac[(1, i)] * self.push.y + self.jac[(2, i)] * self.push.z;
                }
            }
        }

        // The welds: J_sᵀ on each sole's path, J_F ν and the pose errors e.
        if self.settings.feet_fixed {
            for (s, sole) in self.soles.iter().enumerate() {
                rns_control::frame_jacobian(model, data, *sole, &mut self.jac);
                let path = self.factor.row(self.sole_dof[s]).0;
                let n = path.len();
                let (jac, v) = (self.jac.as_slice(), self.v.as_slice());
                for r in 0..6 {
                    let mut jv = 0.0;
                    for (z, &c) in self.z[s][r * n..(r + 1) * n].iter_mut().zip(path) {
                        let j = jac[r + 6 * c];
                        *z = j;
                        jv += j * v[c];
                    }
                    self.weld_velocity[6 * s + r] = jv;
                }
                let pose = data.frame_pose[sole.index()];
                let p0 = &self.sole_pose0[s];
                let dp = pose.translation.vector - p0.translation.vector;
                let dr = (pose.rotation * p0.rotation.inverse()).scaled_axis();
                self.weld_error.fixed_rows_mut::<3>(6 * s).copy_from(&dp);
                self.weld_error.fixed_rows_mut::<3>(6 * s + 3).copy_from(&dr);
            }
        }

        if !self.factor.factor(&data.mass_matrix) {
            return Err(PlantError::Diverged {
                t: self.t,
                quantity: "the mass matrix is not positive definite".into(),
            });
        }
        self.factor.solve_lt(f.as_mut_slice());

        if self.settings.feet_fixed {
            let beta = weld_bias_rate(h);
            let paths = [self.factor.row(self.sole_dof[0]).0, self.factor.row(self.sole_dof[1]).0];
            let lens = [paths[0].len(), paths[1].len()];
            for s in 0..2 {
                for r in 0..6 {
                    self.factor.solve_lt_path(self.sole_dof[s], &mut self.z[s][r * lens[s]..(r + 1) * lens[s]]);
                }
            }
            // A = ZᵀZ (the two soles' columns overlap on their shared DOFs, the tails of their
            // paths), J_F ν_free = J_F ν + h Zᵀ u.
            let mut a = Mat12::zeros();
            let mut jv_free = self.weld_velocity;
            let shared = self.shared_dofs;
            for s in 0..2 {
                let n = lens[s];
                for r in 0..6 {
                    let zr = &self.z[s][r * n..(r + 1) * n];
                    for r2 in 0..=r {
                        let d: f64 = zr.iter().zip(&self.z[s][r2 * n..(r2 + 1) * n]).map(|(x, y)| x * y).sum();
                        a[(6 * s + r, 6 * s + r2)] = d;
                        a[(6 * s + r2, 6 * s + r)] = d;
                    }
                    let zu: f64 = zr.iter().zip(paths[s]).map(|(x, &c)| x * f[c]).sum();
                    jv_free[6 * s + r] += h * zu;
                }
            }
            let (n0, n1) = (lens[0], lens[1]);
            for r in 0..6 {
                let z0 = &self.z[0][r * n0 + n0 - shared..(r + 1) * n0];
                for r2 in 0..6 {
                    let z1 = &self.z[1][r2 * n1 + n1 - shared..(r2 + 1) * n1];
                    let d: f64 = z0.iter().zip(z1).map(|(x, y)| x * y).sum();
                    a[(r, 6 + r2)] = d;
                    a[(6 + r2, r)] = d;
                }
            }
            if !cholesky_in_place(&mut a) {
                return Err(PlantError::Diverged {
                    t: self.t,
                    quantity: "the foot welds are singular (a leg at a kinematic singularity)".into(),
                });
            }
            let mut lambda = -jv_free;
            cholesky_solve(&a, &mut lambda);
            let mut bias = self.weld_error * beta;
            cholesky_solve(&a, &mut bias);
            let lambda_biased = lambda - bias;
            // Biased velocity: the positions move with it.
            self.velocity_increment(h, &lambda_biased);
            integrate(&mut self.q, &self.v, &self.work, &self.waist_com, h);
            // Relaxed velocity: the end-of-step velocity.
            self.velocity_increment(h, &lambda);
            self.v += &self.work;
            for s in 0..2 {
                self.foot_wrench[s] = lambda.fixed_rows::<6>(6 * s) / h;
            }
        } else {
            self.velocity_increment(h, &Vec12::zeros());
            integrate(&mut self.q, &self.v, &self.work, &self.waist_com, h);
            self.v += &self.work;
        }
        rns_control::forward_kinematics(&self.model, &mut self.data, &self.q, &self.v);
        Ok(())
    }

    /// `work = L⁻¹ (h u + Z λ)` = the velocity change `h M⁻¹ τ_gen + M⁻¹ J_Fᵀ λ`.
    fn velocity_increment(&mut self, h: f64, lambda: &Vec12) {
        self.work.copy_from(&self.force);
        self.work *= h;
        if self.settings.feet_fixed {
            let work = self.work.as_mut_slice();
            for s in 0..2 {
                let path = self.factor.row(self.sole_dof[s]).0;
                let n = path.len();
                for r in 0..6 {
                    let l = lambda[6 * s + r];
                    for (&c, z) in path.iter().zip(&self.z[s][r * n..(r + 1) * n]) {
                        work[c] += z * l;
                    }
                }
            }
        }
        self.factor.solve_l(self.work.as_mut_slice());
    }

    fn check_state(&self) -> Result<(), PlantError> {
        if let Some(i) = self.v.iter().position(|x| !x.is_finite()) {
            let what =
                if i < 6 { "base twist".to_string() } else { format!("joint `{}`", self.model.joint_names()[i - 6]) };
            return Err(PlantError::Diverged { t: self.t, quantity: format!("non-finite velocity of {what}") });
        }
        let b = &self.q.base;
        if !(b.translation.vector.iter().all(|x| x.is_finite()) && b.rotation.coords.iter().all(|x| x.is_finite())) {
            return Err(PlantError::Diverged { t: self.t, quantity: "non-finite base pose".into() });
        }
        if self.settings.feet_fixed {
            for s in 0..2 {
                self.settings.check_sole_drift(self.t, &self.settings.frames.soles[s], self.sole_drift(s))?;
            }
        }
        Ok(())
    }

    fn sole_drift(&self, s: usize) -> f64 {
        let p = self.data.frame_pose[self.soles[s].index()].translation.vector;
        (p - self.sole_pose0[s].translation.vector).norm()
    }
}

impl Plant for ExactPlant {
    fn time(&self) -> f64 {
        self.t
    }

    fn state(&self, q: &mut Configuration, v: &mut DVector<f64>) {
        assert!(
            q.joints.len() == self.q.joints.len() && v.len() == self.v.len(),
            "ExactPlant::state: buffers must have {} joints and {} velocities",
            self.q.joints.len(),
            self.v.len()
        );
        q.base = self.q.base;
        q.joints.copy_from(&self.q.joints);
        v.copy_from(&self.v);
    }

    fn hand_push_force(&self) -> Vector3<f64> {
        self.push
    }

    fn wall_contact(&self) -> WallContact {
        self.contact
    }

    fn foot_wrenches(&self) -> [Vector6<f64>; 2] {
        self.foot_wrench
    }

    fn foot_drift(&self) -> f64 {
        if !self.settings.feet_fixed {
            return 0.0;
        }
        self.sole_drift(0).max(self.sole_drift(1))
    }

    fn wall_face_x(&self) -> f64 {
        self.face_x
    }

    fn step(&mut self, tau: &DVector<f64>) -> Result<(), PlantError> {
        let n = self.model.n_joints();
        if tau.len() != n {
            return Err(PlantError::Torque(format!("{} entries given, the model has {n} joints", tau.len())));
        }
        if let Some(k) = tau.iter().position(|x| !x.is_finite()) {
            return Err(PlantError::Torque(format!("τ[{k}] (joint `{}`) = {}", self.model.joint_names()[k], tau[k])));
        }
        self.applied.copy_from(self.limiter.apply(tau));
        // Moved out for the substeps (which borrow the plant mutably) and back; no allocation.
        let applied = std::mem::replace(&mut self.applied, DVector::zeros(0));
        let h = self.settings.dt / self.settings.substeps as f64;
        let mut result = Ok(());
        for _ in 0..self.settings.substeps {
            result = self.substep(&applied, h);
            if result.is_err() {
                break;
            }
        }
        self.applied = applied;
        result?;
        self.t += self.settings.dt;
        self.check_state()?;
        self.update_wall();
        Ok(())
    }

    /// Steps under the holding torque like [`RapierPlant::settle`](super::RapierPlant::settle),
    /// then zeroes the velocities and the clock. The welds hold exactly from the first step, so
    /// there is no start-up transient to settle here (the state barely moves under the holding
    /// torque); it is done so that both plants start from the same kind of state and the t = 0
    /// sample carries a measured foot reaction.
    fn settle(&mut self, tau: &DVector<f64>, steps: usize) -> Result<(), PlantError> {
        for _ in 0..steps {
            self.step(tau)?;
        }
        self.v.fill(0.0);
        rns_control::forward_kinematics(&self.model, &mut self.data, &self.q, &self.v);
        self.t = 0.0;
        for k in 0..2 {
            self.sole_pose0[k] = self.data.frame_pose[self.soles[k].index()];
        }
        self.limiter.reset_count();
        self.update_wall();
        Ok(())
    }

    fn torque_saturated_steps(&self) -> u64 {
        self.limiter.saturated_steps()
    }
}

/// The root integration of Rapier's multibody: its free root is a rigid body whose frame is at
/// the waist CoM (see `plant/rapier`), so the CoM moves with its own velocity and the waist
/// origin follows the rotation: `r_c += (v_B + ω × R c_B) h`, `R ← exp(ω h) R`,
/// `r_B = r_c − R c_B`; joints `θ += θ̇ h`, with the velocity `v + dv`.
fn integrate(q: &mut Configuration, v: &DVector<f64>, dv: &DVector<f64>, waist_com: &Vector3<f64>, h: f64) {
    let at = |i: usize| v[i] + dv[i];
    let vb = Vector3::new(at(0), at(1), at(2));
    let w = Vector3::new(at(3), at(4), at(5));
    let r = q.base.rotation * waist_com;
    let com = q.base.translation.vector + r + (vb + w.cross(&r)) * h;
    let rot = UnitQuaternion::new_normalize(*(UnitQuaternion::from_scaled_axis(w * h) * q.base.rotation).quaternion());
    q.base.translation.vector = com - rot * waist_com;
    q.base.rotation = rot;
    for (k, th) in q.joints.iter_mut().enumerate() {
        *th += at(6 + k) * h;
    }
}

/// The expanded DOF tree: the base's six DOFs form a chain (0 ← 1 ← … ← 5), a joint DOF's
/// parent is its parent body's DOF (DOF 5 for the waist). Returns the parent of each DOF and the
/// DOFs in a topological order (bodies are stored parents first).
fn dof_tree(model: &Model) -> (Vec<usize>, Vec<usize>) {
    let nv = model.nv();
    let mut parent = vec![ROOT; nv];
    let mut topo = Vec::with_capacity(nv);
    for i in 0..6 {
        parent[i] = if i == 0 { ROOT } else { i - 1 };
        topo.push(i);
    }
    let col = |b: usize| model.bodies()[b].dof.map_or(5, |d| 6 + d.index());
    for (b, body) in model.bodies().iter().enumerate().skip(1) {
        let p = body.parent.expect("non-root body has a parent").index();
        parent[col(b)] = col(p);
        topo.push(col(b));
    }
    (parent, topo)
}

/// In-place Cholesky `A = L Lᵀ` of the weld Schur complement (lower triangle of `a` becomes
/// `L`; the strict upper triangle is left as it was). `false` if `A` is not positive definite
/// (to rounding): a weld row that the other rows and the robot's inertia cannot carry.
fn cholesky_in_place(a: &mut Mat12) -> bool {
    let m = a.as_mut_slice();
    for j in 0..NC {
        let mut d = m[j + NC * j];
        for k in 0..j {
            d -= m[j + NC * k] * m[j + NC * k];
        }
        if !(d > 1e-14 * m[j + NC * j].abs().max(f64::MIN_POSITIVE) && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        m[j + NC * j] = d;
        for i in j + 1..NC {
            let mut x = m[i + NC * j];
            for k in 0..j {
                x -= m[i + NC * k] * m[j + NC * k];
            }
            m[i + NC * j] = x / d;
        }
    }
    true
}

/// Solves `L Lᵀ x = b` in place with the factor of [`cholesky_in_place`].
fn cholesky_solve(l: &Mat12, b: &mut Vec12) {
    let (m, x) = (l.as_slice(), b.as_mut_slice());
    for i in 0..NC {
        let mut s = x[i];
        for k in 0..i {
            s -= m[i + NC * k] * x[k];
        }
        x[i] = s / m[i + NC * i];
    }
    for i in (0..NC).rev() {
        let mut s = x[i];
        for k in i + 1..NC {
            s -= m[k + NC * i] * x[k];
        }
        x[i] = s / m[i + NC * i];
    }
}

/// What the exact plant cannot simulate, on top of [`PlantSettings::check_shared`].
fn check_settings(s: &PlantSettings) -> Result<(), PlantError> {
    s.check_shared()?;
    let unsupported =
        |key, value: &str, allowed| Err(PlantError::Unsupported { engine: "exact", key, value: value.into(), allowed });
    if s.feet.model != FootModel::Welded {
        return unsupported(
            "feet.model",
            "\"contact\"",
            "\"welded\" (standing on a floor needs a collision engine: use simulation.engine = \"rapier\")",
        );
    }
    if s.joint_friction.iter().any(|f| f.coulomb != 0.0 || f.viscous != 0.0) {
        return unsupported(
            "perturbation.friction",
            "a non-zero joint friction",
            "none (the exact plant has no implicit friction solve: use simulation.engine = \"rapier\")",
        );
    }
    if s.wall.enabled && s.wall.model != WallModel::Spring {
        return unsupported(
            "wall.model",
            "\"rapier-contact\"",
            "\"spring\" (a contact needs a collision engine: use simulation.engine = \"rapier\")",
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn hoap2() -> Model {
        Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/hoap2.urdf")).unwrap()
    }

    fn random_state(model: &Model, seed: u64) -> (Configuration, DVector<f64>) {
        // A small deterministic LCG: the unit tests need no rand dependency.
        let mut s = seed;
        let mut r = move || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        let mut q = Configuration::neutral(model);
        for (k, th) in q.joints.iter_mut().enumerate() {
            let (lo, hi) = model.joint_limits()[k];
            *th = 0.5 * (lo + hi) + 0.4 * (hi - lo) * 0.5 * r();
        }
        q.base = Isometry3::new(Vector3::new(r(), r(), r()) * 0.1, Vector3::new(r(), r(), r()) * 0.5);
        let v = DVector::from_fn(model.nv(), |_, _| r());
        (q, v)
    }

    /// The sparse LᵀL reproduces M, the two triangular solves invert it, and the path solve
    /// equals the full one for a right-hand side on a sole's path, at random states.
    #[test]
    fn tree_factorisation_inverts_the_mass_matrix() {
        let model = hoap2();
        let (parent, topo) = dof_tree(&model);
        let nv = model.nv();
        let mut f = TreeFactor::new(&parent, &topo);
        assert_eq!(f.nnz(), 203, "HOAP-2: 21 base entries, 2 × 57 legs, 2 × 34 arms");
        let leaf = 6 + model.joint_index("RLEG6").unwrap().index();
        for seed in 1..4 {
            let (q, v) = random_state(&model, seed);
            let mut data = Data::new(&model);
            rns_control::update_all(&model, &mut data, &q, &v);
            let m = data.mass_matrix.clone();
            assert!(f.factor(&m));
            let mut l = DMatrix::zeros(nv, nv);
            for k in 0..nv {
                let (cols, vals) = f.row(k);
                for (&c, &x) in cols.iter().zip(vals) {
                    l[(k, c)] = x;
                }
            }
            let err = (l.transpose() * &l - &m).amax() / m.amax();
            assert!(err < 1e-14, "LᵀL − M: {err:e}");
            let b = DVector::from_fn(nv, |i, _| (i as f64 * 0.7).sin());
            let mut x = b.clone();
            f.solve_lt(x.as_mut_slice());
            f.solve_l(x.as_mut_slice());
            let res = (&m * &x - &b).amax();
            assert!(res < 1e-10, "M x − b: {res:e}");
            // A right-hand side on the path of the right sole's body.
            let path = f.row(leaf).0.to_vec();
            let mut full = DVector::zeros(nv);
            let mut packed: Vec<f64> = path.iter().map(|&c| (c as f64).cos()).collect();
            for (&c, &x) in path.iter().zip(&packed) {
                full[c] = x;
            }
            f.solve_lt(full.as_mut_slice());
            f.solve_lt_path(leaf, &mut packed);
            for (k, &c) in path.iter().enumerate() {
                assert_eq!(full[c], packed[k], "entry {c}");
            }
            assert!((0..nv).filter(|c| !path.contains(c)).all(|c| full[c] == 0.0), "zero off the path");
        }
    }

    /// The stack Cholesky of the weld Schur complement solves like nalgebra's and refuses a
    /// singular matrix.
    #[test]
    fn weld_cholesky_solves_and_detects_singularity() {
        let b = Mat12::from_fn(|i, j| ((i * 7 + j * 3) as f64).sin());
        let a = b * b.transpose() + Mat12::identity() * 0.1;
        let rhs = Vec12::from_fn(|i, _| (i as f64).cos());
        let mut l = a;
        assert!(cholesky_in_place(&mut l));
        let mut x = rhs;
        cholesky_solve(&l, &mut x);
        let reference = a.cholesky().unwrap().solve(&rhs);
        assert!((x - reference).amax() < 1e-12 * reference.amax(), "{x} vs {reference}");
        // Two equal rows (two welds on one point with one axis twice): rank deficient.
        let mut j = SMatrix::<f64, NC, 26>::from_fn(|i, k| ((i * 5 + k * 11) as f64).cos());
        let row = j.row(0).into_owned();
        j.set_row(6, &row);
        let mut s = j * j.transpose();
        assert!(!cholesky_in_place(&mut s), "a singular weld system is refused");
    }

    #[test]
    fn weld_bias_rate_is_rapiers() {
        // Rapier's own formula on its own defaults.
        let s = rapier3d_f64::dynamics::SpringCoefficients::<f64>::joint_defaults();
        assert_eq!(s.natural_frequency, WELD_NATURAL_FREQUENCY_HZ, "Rapier changed its joint softness");
        assert_eq!(s.damping_ratio, WELD_DAMPING_RATIO, "Rapier changed its joint damping ratio");
        for h in [1e-3, 2.5e-4, 1e-2] {
            let (a, b) = (weld_bias_rate(h), s.erp_inv_dt(h));
            assert!((a - b).abs() <= 1e-12 * b, "h = {h}: {a} vs {b}");
        }
        assert!((weld_bias_rate(1e-3) * 1e-3 - 0.99968).abs() < 1e-5);
    }
}
