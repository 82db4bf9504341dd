//! The patched Rapier (vendor/rapier3d-f64, `patches/*.diff`) computes what the published crate
//! computes.
//!
//! `patched_step_equals_the_published_crate`: HOAP-2 as a bare Rapier multibody (the URDF's
//! inertias, a free root, Rapier's default joint damping and semi-implicit gyroscopic/Coriolis
//! forces, both soles welded by impulse joints, gravity), at random configurations with random
//! velocities and joint torques. Rapier's augmented mass matrix and the state after one step
//! must equal those of the unpatched rapier3d-f64 0.36.1 to 1e-12 relative (they are in fact
//! identical). The unpatched values are a committed reference, `tests/data/rapier_pristine.json`,
//! recorded by `patches/record-pristine-reference.sh` from this very test compiled against the
//! published crate; the scene is built here from the URDF through Rapier's public API only, so
//! the reference changes only if this file or the URDF does.
//!
//! `explicit_coriolis_step_is_semi_implicit_euler_of_the_model`: the plant's setting (explicit
//! velocity-dependent forces, only in the patched crate) makes one step exactly
//! `ν⁺ = ν + dt M⁻¹ (τ − C(q, ν) − G(q))` with rns-control's M and C.

use nalgebra::{DVector, Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier3d_f64::glamx::{DMat3, DQuat, DVec3};
use rapier3d_f64::prelude::*;
use rns_control::{Configuration, Data, Model};

use crate::plant_common::{model, q_init};

const REFERENCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/rapier_pristine.json");
/// Set (to anything) to record `REFERENCE` instead of checking it; see
/// `patches/record-pristine-reference.sh`.
const RECORD_ENV: &str = "RECORD_RAPIER_PRISTINE_REFERENCE";
const CASES: usize = 4;
const DT: f64 = 1e-3;
const TOL: f64 = 1e-12;

fn vec_r(v: &Vector3<f64>) -> DVec3 {
    DVec3::new(v.x, v.y, v.z)
}

fn pose_r(p: &Isometry3<f64>) -> Pose {
    let q = p.rotation;
    Pose::from_parts(vec_r(&p.translation.vector), DQuat::from_xyzw(q.i, q.j, q.k, q.w))
}

fn mat_r(m: &Matrix3<f64>) -> DMat3 {
    DMat3::from_cols(
        DVec3::new(m[(0, 0)], m[(1, 0)], m[(2, 0)]),
        DVec3::new(m[(0, 1)], m[(1, 1)], m[(2, 1)]),
        DVec3::new(m[(0, 2)], m[(1, 2)], m[(2, 2)]),
    )
}

/// What one case records: Rapier's augmented mass matrix (rebuilt from its LU factors, the
/// only form both crates expose) at the start of the step, then the state after it.
#[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct CaseResult {
    mass_matrix: Vec<f64>,
    velocity: Vec<f64>,
    joint_coords: Vec<f64>,
    root_pose: Vec<f64>,
    foot_impulses: Vec<f64>,
}

/// HOAP-2 as a bare Rapier multibody (free root, sole welds) at `q` with generalized velocity
/// `nu` (Rapier's coordinates), with what stepping it needs.
struct Scene {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    handles: Vec<RigidBodyHandle>,
    links: Vec<usize>,
    mb_index: MultibodyIndex,
    cols: Vec<usize>,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
}

impl Scene {
    fn new(model: &Model, q: &Configuration, nu: &[f64]) -> Scene {
        let mut data = Data::new(model);
        rns_control::forward_kinematics(model, &mut data, q, &DVector::zeros(model.nv()));

        let mut bodies = RigidBodySet::new();
        let colliders = ColliderSet::new();
        let mut impulse_joints = ImpulseJointSet::new();
        let mut multibody_joints = MultibodyJointSet::new();
        let handles: Vec<RigidBodyHandle> = model
            .bodies()
            .iter()
            .enumerate()
            .map(|(b, body)| {
                let mprops = MassProperties::with_inertia_matrix(vec_r(&body.com), body.mass, mat_r(&body.inertia));
                let rb = RigidBodyBuilder::dynamic()
                    .pose(pose_r(&data.body_pose[b]))
                    .additional_mass_properties(mprops)
                    .can_sleep(false);
                bodies.insert(rb)
            })
            .collect();
        for (b, body) in model.bodies().iter().enumerate().skip(1) {
            let p = body.parent.expect("non-root body").index();
            let mut joint: GenericJoint = RevoluteJointBuilder::new(vec_r(&body.axis)).contacts_enabled(false).into();
            let c = Pose::from_rotation(joint.local_frame1.rotation);
            joint.local_frame1 = pose_r(&body.joint_placement) * c;
            joint.local_frame2 = c;
            multibody_joints.insert(handles[p], handles[b], joint, true).expect("multibody joint");
        }
        let ground = bodies.insert(RigidBodyBuilder::fixed());
        for name in ["RLEGEE", "LLEGEE"] {
            let frame = model.frame(model.frame_id(name).expect("sole frame"));
            let weld = FixedJointBuilder::new()
                .local_frame1(pose_r(&data.frame_pose[model.frame_id(name).unwrap().index()]))
                .local_frame2(pose_r(&frame.placement))
                .contacts_enabled(false);
            impulse_joints.insert(ground, handles[frame.body.index()], weld, true);
        }
        for &h in &handles {
            bodies[h].recompute_mass_properties_from_colliders(&colliders);
        }

        let links: Vec<usize> =
            handles.iter().map(|&h| multibody_joints.rigid_body_link(h).expect("every body is a link").id).collect();
        let mb_index = multibody_joints.rigid_body_link(handles[0]).expect("root link").multibody;
        let cols: Vec<usize> = {
            let mb = multibody_joints.get_multibody(mb_index).expect("multibody");
            links[1..].iter().map(|&l| mb.link(l).unwrap().assembly_id()).collect()
        };
        {
            let mb = multibody_joints.get_multibody_mut(mb_index).expect("multibody");
            mb.set_self_contacts_enabled(false);
            mb.forward_kinematics(&bodies, true);
            let mut disp = vec![0.0; mb.ndofs()];
            for (k, &c) in cols.iter().enumerate() {
                disp[c] = q.joints[k];
            }
            mb.apply_displacements(&disp);
            mb.forward_kinematics(&bodies, false);
            mb.update_rigid_bodies(&mut bodies, true);
            mb.generalized_velocity_mut().copy_from_slice(nu);
        }
        Scene {
            bodies,
            colliders,
            impulse_joints,
            multibody_joints,
            handles,
            links,
            mb_index,
            cols,
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
        }
    }

    /// Sets the torque `tau` on each joint (`+τ a` on the child, `−τ a` on the parent).
    fn set_torques(&mut self, model: &Model, tau: &[f64]) {
        for &h in &self.handles {
            self.bodies[h].reset_torques(false);
        }
        for (k, body) in model.bodies().iter().enumerate().skip(1) {
            let (child, parent) = (self.handles[k], self.handles[body.parent.unwrap().index()]);
            let t = *self.bodies[child].rotation() * vec_r(&body.axis) * tau[body.dof.unwrap().index()];
            self.bodies[child].add_torque(t, false);
            self.bodies[parent].add_torque(-t, false);
        }
    }

    fn step(&mut self) {
        let params = IntegrationParameters { dt: DT, ..IntegrationParameters::default() };
        self.pipeline.step(
            DVec3::new(0.0, 0.0, -9.81),
            &params,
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
    }
}

/// HOAP-2 as a Rapier multibody at `q` with generalized velocity `nu` (Rapier's coordinates)
/// and torque `tau` on each joint, stepped once.
fn one_step(model: &Model, q: &Configuration, nu: &[f64], tau: &[f64]) -> CaseResult {
    let mut s = Scene::new(model, q, nu);
    s.set_torques(model, tau);
    s.step();

    let mb = s.multibody_joints.get_multibody(s.mb_index).expect("multibody");
    // The LU of the last substep's augmented mass matrix (at the step's start configuration).
    let (perm, l, u) = mb.inv_augmented_mass().clone().unpack();
    let mut m = l * u;
    perm.inv_permute_rows(&mut m);
    let root_pose = mb.link(0).unwrap().local_to_world();
    let (t, r) = (root_pose.translation, root_pose.rotation);
    CaseResult {
        mass_matrix: m.as_slice().to_vec(),
        velocity: mb.generalized_velocity().iter().copied().collect(),
        joint_coords: s.links[1..].iter().map(|&l| mb.link(l).unwrap().joint().coords()[3]).collect(),
        root_pose: vec![t.x, t.y, t.z, r.x, r.y, r.z, r.w],
        foot_impulses: s.impulse_joints.iter().flat_map(|(_, j)| j.impulses).collect(),
    }
}

/// The random cases: configurations within ±1 rad of the shipped posture (inside the limits),
/// velocities up to 2 rad/s and 0.3 m/s, torques up to 2 N·m.
fn cases(model: &Model) -> Vec<CaseResult> {
    let mut rng = ChaCha8Rng::seed_from_u64(14);
    (0..CASES)
        .map(|_| {
            let mut q = q_init(model);
            q.base = Isometry3::from_parts(
                Translation3::new(rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1), 0.0),
                UnitQuaternion::from_rotation_matrix(&Rotation3::from_scaled_axis(Vector3::new(
                    rng.random_range(-0.3..0.3),
                    rng.random_range(-0.3..0.3),
                    rng.random_range(-0.3..0.3),
                ))),
            );
            for (k, &(lo, hi)) in model.joint_limits().iter().enumerate() {
                let a = q.joints[k];
                q.joints[k] = rng.random_range((a - 1.0).max(lo)..(a + 1.0).min(hi));
            }
            let nu: Vec<f64> = (0..model.nv())
                .map(|i| if i < 3 { rng.random_range(-0.3..0.3) } else { rng.random_range(-2.0..2.0) })
                .collect();
            let tau: Vec<f64> = (0..model.n_joints()).map(|_| rng.random_range(-2.0..2.0)).collect();
            one_step(model, &q, &nu, &tau)
        })
        .collect()
}

fn max_rel_diff(name: &str, got: &[f64], want: &[f64]) -> f64 {
    assert_eq!(got.len(), want.len(), "{name}: {} values, the reference has {}", got.len(), want.len());
    let scale = want.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    got.iter().zip(want).fold(0.0f64, |m, (a, b)| m.max((a - b).abs() / scale))
}

#[test]
fn patched_step_equals_the_published_crate() {
    let model = model();
    let results = cases(&model);
    if std::env::var_os(RECORD_ENV).is_some() {
        if !cfg!(feature = "pristine-rapier") {
            panic!("{RECORD_ENV}: the reference must come from the published crate; run patches/record-pristine-reference.sh");
        }
        std::fs::create_dir_all(std::path::Path::new(REFERENCE).parent().unwrap()).unwrap();
        std::fs::write(REFERENCE, serde_json::to_string(&results).unwrap() + "\n").unwrap();
        println!("recorded {REFERENCE}");
        return;
    }
    let text = std::fs::read_to_string(REFERENCE)
        .unwrap_or_else(|e| panic!("{REFERENCE}: {e} (patches/record-pristine-reference.sh records it)"));
    let reference: Vec<CaseResult> = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{REFERENCE}: {e}"));
    assert_eq!(reference.len(), CASES, "{REFERENCE}: wrong number of cases");
    // Whether the impulse joints' constraint rows are solved, not only assembled: one weld is on.
    assert!(reference.iter().all(|r| r.foot_impulses.iter().any(|x| x.abs() > 1e-3)));
    for (k, (got, want)) in results.iter().zip(&reference).enumerate() {
        for (name, g, w) in [
            ("augmented mass matrix", &got.mass_matrix, &want.mass_matrix),
            ("generalized velocity after the step", &got.velocity, &want.velocity),
            ("joint coordinates after the step", &got.joint_coords, &want.joint_coords),
            ("root pose after the step", &got.root_pose, &want.root_pose),
            ("sole weld impulses", &got.foot_impulses, &want.foot_impulses),
        ] {
            let e = max_rel_diff(name, g, w);
            println!("case {k}: {name}: max |patched − published| / max |published| = {e:.1e}");
            assert!(e <= TOL, "case {k}: {name} differs from the published crate by {e:.3e} (relative)");
        }
    }
}

#[cfg(not(feature = "pristine-rapier"))]
#[test]
fn explicit_coriolis_step_is_semi_implicit_euler_of_the_model() {
    use rns_plant::RapierPlant;
    // Free floating and without gravity, so that one step is the unconstrained dynamics, after
    // torques have spun the robot up for 0.2 s (joint speeds up to 4.6 rad/s).
    let model = model();
    let mut plant = RapierPlant::new(&model, &q_init(&model), &crate::plant_common::free_settings()).expect("plant");
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let tau = DVector::from_fn(model.n_joints(), |_, _| rng.random_range(-0.5..0.5));
    for _ in 0..200 {
        plant.step(&tau).expect("step");
    }
    let mut q = q_init(&model);
    let mut v = DVector::zeros(model.nv());
    plant.state(&mut q, &mut v);
    let mut data = Data::new(&model);
    rns_control::update_all(&model, &mut data, &q, &v);
    let mut rhs = -&data.bias_velocity - &data.bias_gravity;
    let mut joints = rhs.rows_mut(6, model.n_joints());
    joints += &tau;
    let nu_dot = data.mass_matrix.clone().cholesky().expect("M is SPD").solve(&rhs);
    plant.step(&tau).expect("step");
    let mut v_next = DVector::zeros(model.nv());
    plant.state(&mut q, &mut v_next);
    // Compare ω and θ̇: the base's linear velocity is Rapier's root CoM velocity mapped to the
    // waist origin at each step's own pose, which adds an O(dt²) term to its difference.
    let n = model.nv() - 3;
    let dv_plant = (&v_next - &v).rows(3, n).into_owned();
    let dv_model = nu_dot.rows(3, n) * plant.settings().dt;
    let e = (&dv_plant - &dv_model).norm() / dv_model.norm();
    println!(
        "|Δ(ω, θ̇) − dt (M⁻¹(τ − C − G))_(ω, θ̇)| / |Δ(ω, θ̇)| = {e:.2e}, max joint speed {:.2} rad/s",
        v.rows(6, model.n_joints()).amax()
    );
    // Rounding only: measured 8.5e-15. Rapier's semi-implicit default differs by O(dt |θ̇|),
    // measured 1.3e-3 here (with the `pristine-rapier` feature), so 1e-9 tells the two apart.
    assert!(e < 1e-9, "one explicit step is not dt M⁻¹ (τ − C − G): relative error {e:.3e}");
}

/// Everything a step leaves, as bits: the multibody's generalized velocity, joint coordinates,
/// link poses and body jacobians, every link body's pose, next pose and world center of mass,
/// and the LU of the augmented mass matrix.
fn state_bits(s: &Scene) -> Vec<u64> {
    let mb = s.multibody_joints.get_multibody(s.mb_index).expect("multibody");
    let mut x: Vec<f64> = mb.generalized_velocity().iter().copied().collect();
    let pose = |x: &mut Vec<f64>, p: &Pose| {
        let (t, r) = (p.translation, p.rotation);
        x.extend([t.x, t.y, t.z, r.x, r.y, r.z, r.w]);
    };
    for (k, &l) in s.links.iter().enumerate() {
        let link = mb.link(l).unwrap();
        x.extend(link.joint().coords().iter());
        pose(&mut x, link.local_to_world());
        x.extend(mb.body_jacobian(l).iter());
        let rb = &s.bodies[s.handles[k]];
        pose(&mut x, rb.position());
        pose(&mut x, rb.next_position());
        let c = rb.center_of_mass();
        x.extend([c.x, c.y, c.z]);
    }
    let (_, l, u) = mb.inv_augmented_mass().clone().unpack();
    x.extend(l.iter().chain(u.iter()));
    x.iter().map(|v| v.to_bits()).collect()
}

/// The patch skips the forward kinematics at the start of a step when nothing they depend on
/// changed since the previous step's. Scene `skipping` runs as the pipeline does; scene `full`
/// takes a mutable borrow of the multibody before every step, which makes the pipeline re-run
/// them every step as the published crate does. Both get the same user changes (the root body
/// teleported, a link's mass changed, joint coordinates displaced through the multibody, a
/// non-root link body moved), which the skipping scene must notice: their states stay
/// bit-identical for 60 steps.
#[test]
fn step_start_kinematics_skip_changes_nothing() {
    let model = model();
    let q = q_init(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let nu: Vec<f64> = (0..model.nv()).map(|_| rng.random_range(-0.3..0.3)).collect();
    let tau: Vec<f64> = (0..model.n_joints()).map(|_| rng.random_range(-1.0..1.0)).collect();
    let mut skipping = Scene::new(&model, &q, &nu);
    let mut full = Scene::new(&model, &q, &nu);
    for k in 0..60 {
        for s in [&mut skipping, &mut full] {
            s.set_torques(&model, &tau);
            match k {
                10 => {
                    let root = s.handles[0];
                    let p = *s.bodies[root].position();
                    let moved = Pose::from_parts(p.translation + DVec3::new(1e-3, -2e-3, 5e-4), p.rotation);
                    s.bodies[root].set_position(moved, true);
                }
                20 => {
                    let extra = MassProperties::new(DVec3::new(0.01, 0.0, -0.005), 0.05, DVec3::splat(1e-5));
                    s.bodies[s.handles[5]].set_additional_mass_properties(extra, true);
                }
                30 => {
                    let mb = s.multibody_joints.get_multibody_mut(s.mb_index).expect("multibody");
                    let mut disp = vec![0.0; mb.ndofs()];
                    disp[s.cols[3]] = 0.01;
                    mb.apply_displacements(&disp);
                }
                40 => {
                    let h = s.handles[s.handles.len() - 1];
                    let p = *s.bodies[h].position();
                    s.bodies[h]
                        .set_position(Pose::from_parts(p.translation + DVec3::new(0.0, 0.0, 1e-3), p.rotation), true);
                }
                _ => {}
            }
        }
        full.multibody_joints.get_multibody_mut(full.mb_index).expect("multibody");
        skipping.step();
        full.step();
        assert!(
            state_bits(&skipping) == state_bits(&full),
            "step {k}: skipping the step-start kinematics changed the state"
        );
    }
}
