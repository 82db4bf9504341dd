//! The Rapier plant in motion: pure joint torques, state read-back in the project's
//! convention, the welded feet and their wrenches, the wall, and input checks.

use nalgebra::{DVector, Isometry3, Vector3};
use rns_control::{Configuration, Data, Model};
use rns_plant::{PlantError, PlantSettings, RapierPlant, WallModel};

use crate::plant_common::{free_settings, model, q_init};

fn read(plant: &RapierPlant, model: &Model) -> (Configuration, DVector<f64>) {
    let mut q = q_init(model);
    let mut v = DVector::zeros(model.nv());
    plant.state(&mut q, &mut v);
    (q, v)
}

#[test]
fn a_pure_joint_torque_acts_on_its_dof_only() {
    let model = model();
    let q0 = q_init(&model);
    let settings = free_settings();
    let mut data = Data::new(&model);
    rns_control::forward_kinematics(&model, &mut data, &q0, &DVector::zeros(model.nv()));
    rns_control::mass_matrix(&model, &mut data);
    for name in ["RLEG4", "LLEG2", "RARM2", "LARM1"] {
        let j = model.joint_index(name).unwrap().index();
        let mut plant = RapierPlant::new(&model, &q0, &settings).unwrap();
        let mut tau = DVector::zeros(model.n_joints());
        tau[j] = 0.2;
        plant.step(&tau).unwrap();
        let (q1, mut v1) = read(&plant, &model);
        // Rapier's velocity lives at the waist CoM; `state` maps it to the waist origin with the
        // lever arm r = R_B c_B of q1. Re-map with the lever arm of q0, the configuration M was
        // evaluated at, so that the check is exact (otherwise the O(dt) rotation of r leaves a
        // ~1e-6 N residue in the base rows).
        let c_b = model.bodies()[0].com;
        let w = Vector3::new(v1[3], v1[4], v1[5]);
        let shift = (q0.base.rotation * c_b - q1.base.rotation * c_b).cross(&w);
        for i in 0..3 {
            v1[i] += shift[i];
        }
        // From rest with no gravity, M(q0) Δν / dt is the generalized force Rapier applied.
        let q_gen = &data.mass_matrix * v1 / settings.dt;
        let mut expected = DVector::zeros(model.nv());
        expected[6 + j] = 0.2;
        let e = (&q_gen - &expected).amax();
        // Exact up to rounding (Δν ~ 1e-3 times M ~ 1..50 over dt = 1e-3 leaves ~1e-12); a
        // torque leaking into another DOF or the base would be ≥ 1e-3 N·m.
        assert!(e < 1e-10, "{name}: max |Q - τ e_j| = {e:.3e} N·m\n{}", q_gen.transpose());
    }
}

#[test]
fn state_read_back_matches_rns_control_kinematics() {
    let model = model();
    let q0 = q_init(&model);
    let settings = free_settings();
    let mut plant = RapierPlant::new(&model, &q0, &settings).unwrap();
    let hand = model.frame_id("RARMEE").unwrap();
    let mut data = Data::new(&model);

    // At t = 0 the read-back is the initial configuration.
    let (q, v) = read(&plant, &model);
    assert!((q.joints.clone() - &q0.joints).amax() < 1e-15);
    assert!((q.base.translation.vector - q0.base.translation.vector).norm() < 1e-15);
    assert!(q.base.rotation.angle_to(&q0.base.rotation) < 1e-15);
    assert_eq!(v.amax(), 0.0);

    // Spin everything up: the free base turns in reaction, so the waist CoM and the waist
    // origin have clearly different velocities.
    let tau = DVector::from_fn(model.n_joints(), |k, _| 0.3 * ((k as f64 * 2.3).cos()));
    for _ in 0..80 {
        plant.step(&tau).unwrap();
    }
    let (q_a, v_a) = read(&plant, &model);
    rns_control::forward_kinematics(&model, &mut data, &q_a, &v_a);
    let p_a = data.frame_pose[hand.index()];
    // Poses: the plant's hand pose (Rapier link pose × frame placement) equals the model's FK at
    // the read-back configuration to rounding.
    let d = plant.hand_pose().inverse() * p_a;
    assert!(d.translation.vector.norm() < 1e-12 && d.rotation.angle() < 1e-12, "hand pose differs: {d}");
    let mut poses = vec![Isometry3::identity(); model.bodies().len()];
    plant.body_poses(&mut poses);
    for (b, p) in poses.iter().enumerate() {
        let d = p.inverse() * data.body_pose[b];
        assert!(d.translation.vector.norm() < 1e-12 && d.rotation.angle() < 1e-12, "body {b}: {d}");
    }

    // Velocities: one more step; the finite difference of the waist origin and the hand origin
    // must match v_B and the model's hand velocity from ν.
    plant.step(&tau).unwrap();
    let (q_b, v_b) = read(&plant, &model);
    rns_control::forward_kinematics(&model, &mut data, &q_b, &v_b);
    let hand_v = rns_control::frame_velocity(&model, &data, hand);
    let p_b = data.frame_pose[hand.index()];
    let fd_hand = (p_b.translation.vector - p_a.translation.vector) / settings.dt;
    let fd_base = (q_b.base.translation.vector - q_a.base.translation.vector) / settings.dt;
    let v_base = Vector3::new(v_b[0], v_b[1], v_b[2]);
    let w = Vector3::new(v_b[3], v_b[4], v_b[5]);
    let com_offset = q_b.base.rotation * model.bodies()[0].com;
    let com_vs_origin = w.cross(&com_offset).norm();
    // Symplectic Euler moves positions with the end-of-step velocity, so the finite difference
    // differs from it by O(dt |ω̇|, dt |ω|² |r|) ≈ 1e-4 relative here. The waist CoM velocity
    // differs from the waist origin velocity by |ω × R c_B|, which must dwarf that tolerance
    // for the test to discriminate.
    let tol = 2e-3 * v_base.norm().max(com_vs_origin);
    assert!(com_vs_origin > 20.0 * tol, "test motion too slow to discriminate: |ω × r| = {com_vs_origin:.3e}");
    assert!(
        (fd_base - v_base).norm() < tol,
        "v_B {v_base} vs finite difference {fd_base} (|ω×r| = {com_vs_origin:.3e})"
    );
    let hv = Vector3::new(hand_v[0], hand_v[1], hand_v[2]);
    assert!((fd_hand - hv).norm() < 2e-3 * hv.norm(), "hand velocity {hv} vs finite difference {fd_hand}");
}

/// A stiff joint-space PD about `q_ref`, torque gains (N·m/rad, N·m·s/rad): well inside the
/// explicit limit `K < 2 I_eff / dt` (I_eff ≥ armature 0.0187 kg·m² → 37 N·m·s/rad).
fn pd(q: &Configuration, v: &DVector<f64>, q_ref: &Configuration, out: &mut DVector<f64>) {
    for k in 0..out.len() {
        out[k] = 30.0 * (q_ref.joints[k] - q.joints[k]) - 1.0 * v[6 + k];
    }
}

#[test]
fn welded_feet_hold_and_carry_the_weight() {
    welded_feet_check(1);
}

#[test]
fn welded_feet_wrenches_with_substeps() {
    // Rapier keeps the last substep's impulses only: the wrench scales them by substeps / dt.
    welded_feet_check(4);
}

fn welded_feet_check(substeps: usize) {
    let model = model();
    let q0 = q_init(&model);
    let mut settings = PlantSettings { substeps, ..PlantSettings::default() };
    settings.wall.enabled = false;
    let mut plant = RapierPlant::new(&model, &q0, &settings).unwrap();
    let mut q = q0.clone();
    let mut v = DVector::zeros(model.nv());
    let mut tau = DVector::zeros(model.n_joints());
    let mut max_drift: f64 = 0.0;
    let steps = (0.5 / settings.dt).round() as usize;
    for _ in 0..steps {
        plant.state(&mut q, &mut v);
        pd(&q, &v, &q0, &mut tau);
        plant.step(&tau).unwrap();
        max_drift = max_drift.max(plant.foot_drift());
    }
    println!("PD-held posture, {substeps} substep(s): max sole drift over 0.5 s = {max_drift:.3e} m");
    // The impulse welds hold to well under 0.1 mm.
    assert!(max_drift < 1e-4, "max sole drift {:.3e} m", max_drift);

    // Newton–Euler for the whole robot over one more step: the ground wrenches plus gravity
    // equal the rate of the momentum (linear, and angular about the world origin). The plant's
    // wrenches are the weld impulses of that step over dt; the momenta come from the model
    // (`data.momentum` = top rows of M ν) at the states before and after.
    let mut data = Data::new(&model);
    let momentum_at = |data: &mut Data, q: &Configuration, v: &DVector<f64>| {
        rns_control::update_all(&model, data, q, v);
        let p = Vector3::new(data.momentum[0], data.momentum[1], data.momentum[2]);
        let l_b = Vector3::new(data.momentum[3], data.momentum[4], data.momentum[5]);
        (p, l_b + q.base.translation.vector.cross(&p), data.com)
    };
    plant.state(&mut q, &mut v);
    let (p0, l0, c0) = momentum_at(&mut data, &q, &v);
    pd(&q, &v, &q0, &mut tau);
    plant.step(&tau).unwrap();
    plant.state(&mut q, &mut v);
    let (p1, l1, c1) = momentum_at(&mut data, &q, &v);
    let mg = model.total_mass() * settings.gravity;
    let g = Vector3::new(0.0, 0.0, -mg);
    let w = plant.foot_wrenches();
    let soles = ["RLEGEE", "LLEGEE"].map(|n| data.frame_pose[model.frame_id(n).unwrap().index()].translation.vector);
    let mut f_sum = Vector3::zeros();
    let mut m_sum = Vector3::zeros();
    for (wr, p) in w.iter().zip(&soles) {
        let f = Vector3::new(wr[0], wr[1], wr[2]);
        let n = Vector3::new(wr[3], wr[4], wr[5]);
        f_sum += f;
        m_sum += p.cross(&f) + n;
    }
    // Each foot carries roughly half of the weight (the posture is nearly symmetric).
    assert!(w[0][2] > 0.3 * mg && w[1][2] > 0.3 * mg, "f_z = {} / {} N of {mg} N", w[0][2], w[1][2]);
    let pdot = (p1 - p0) / settings.dt;
    let ldot = (l1 - l0) / settings.dt;
    let e_f = (f_sum + g - pdot).norm();
    let e_m = (m_sum + ((c0 + c1) * 0.5).cross(&g) - ldot).norm();
    println!("{substeps} substep(s): Σ f = {f_sum:?}, ṗ = {pdot:?}: |Σf + mg − ṗ| = {e_f:.3e} N; moment residual {e_m:.3e} N·m");
    // Time discretisation (momenta at the step ends vs. the impulse over the step) leaves
    // O(dt) of the force variation (measured 6e-4 N, 5e-4 N·m); 0.1 % of the weight, and that
    // times 0.2 m (the CoM height above the soles) for moments, are far below a sign or a
    // lever-arm error (≥ 10 %).
    assert!(e_f < 1e-3 * mg, "force balance off by {e_f} N");
    assert!(e_m < 1e-3 * mg * 0.2, "moment balance off by {e_m} N·m");
}

#[test]
fn welded_feet_hold_a_limp_robot() {
    // τ = 0: the legs fold under gravity (nothing holds the knees), the welds must still hold.
    let model = model();
    let mut settings = PlantSettings::default();
    settings.wall.enabled = false;
    let mut plant = RapierPlant::new(&model, &q_init(&model), &settings).unwrap();
    let tau = DVector::zeros(model.n_joints());
    let mut max_drift: f64 = 0.0;
    for _ in 0..500 {
        plant.step(&tau).unwrap();
        max_drift = max_drift.max(plant.foot_drift());
    }
    println!("limp robot: max sole drift over 0.5 s = {max_drift:.3e} m");
    // The collapse is violent (the waist falls at ~1 m/s, the knees fold fully), far from the
    // scenario; 1 substep × 4 PGS iterations still keep the welds within 0.1 mm (measured
    // 0.098 mm). 0.3 mm allows for solver-order rounding and stays 15× inside the 5 mm limit.
    assert!(max_drift < 3e-4, "max sole drift {:.3e} m", max_drift);
}

#[test]
fn spring_wall_pushes_k_delta_and_makes_no_contact() {
    let model = model();
    let q0 = q_init(&model);
    let delta = 0.003;
    let mut settings = free_settings();
    settings.wall.enabled = true;
    settings.wall.model = WallModel::Spring;
    settings.wall.offset = -delta; // the face is δ behind the hand: the hand is δ past it
    settings.wall.stiffness = 1000.0;
    settings.wall.damping = 5.0;
    let mut plant = RapierPlant::new(&model, &q0, &settings).unwrap();
    let hand_x = plant.hand_pose().translation.x;
    assert!((plant.wall_face_x() - (hand_x - delta)).abs() < 1e-15);
    // At rest: k δ (the damper sees no rate). δ itself carries rounding of x − face_x.
    assert!((plant.hand_push_force().x - 1000.0 * delta).abs() < 1e-9, "{}", plant.hand_push_force());
    // The step applies −push along x on the hand: compared with the same step without the wall,
    // the hand moves back (−x).
    let tau = DVector::zeros(model.n_joints());
    let mut no_wall = free_settings();
    no_wall.wall.enabled = false;
    let mut reference = RapierPlant::new(&model, &q0, &no_wall).unwrap();
    plant.step(&tau).unwrap();
    reference.step(&tau).unwrap();
    assert!(plant.hand_pose().translation.x < reference.hand_pose().translation.x);

    // Contact off: with k = c = 0 the wall is invisible, bit for bit.
    settings.wall.stiffness = 0.0;
    settings.wall.damping = 0.0;
    let mut ghost = RapierPlant::new(&model, &q0, &settings).unwrap();
    let mut reference = RapierPlant::new(&model, &q0, &no_wall).unwrap();
    let tau = DVector::from_fn(model.n_joints(), |k, _| 0.2 * (k as f64).sin());
    for _ in 0..50 {
        ghost.step(&tau).unwrap();
        reference.step(&tau).unwrap();
    }
    assert_eq!(ghost.hand_push_force().x, 0.0);
    let (a, va) = read(&ghost, &model);
    let (b, vb) = read(&reference, &model);
    assert_eq!(a, b);
    assert_eq!(va, vb);
}

#[test]
fn rapier_contact_wall_pushes_back() {
    let model = model();
    let q0 = q_init(&model);
    let mut settings = PlantSettings::default();
    settings.wall.model = WallModel::RapierContact;
    settings.wall.offset = -0.002;
    let mut plant = RapierPlant::new(&model, &q0, &settings).unwrap();
    let mut q = q0.clone();
    let mut v = DVector::zeros(model.nv());
    let mut tau = DVector::zeros(model.n_joints());
    let mut max_push: f64 = 0.0;
    for _ in 0..50 {
        plant.state(&mut q, &mut v);
        pd(&q, &v, &q0, &mut tau);
        plant.step(&tau).unwrap();
        max_push = max_push.max(plant.hand_push_force().x);
    }
    // The PD holds the hand 2 mm inside the wall; the contact must push (the PD's stiffness
    // over the arm gives a few N; anything > 0.1 N proves the contact acts along +x on the wall).
    println!("contact wall: max push {max_push:.3} N");
    assert!(max_push > 0.1 && max_push.is_finite(), "max push {max_push} N");
    // Without a hand ball (a profile without hands.right.contact_radius) that wall is refused;
    // a ball of no size too. The spring wall needs none.
    settings.frames.hand_radius = None;
    let e = RapierPlant::new(&model, &q0, &settings).err().unwrap();
    assert!(matches!(e, PlantError::NoHandRadius), "{e}");
    assert!(e.to_string().contains("hands.right.contact_radius"), "{e}");
    settings.frames.hand_radius = Some(0.0);
    let e = RapierPlant::new(&model, &q0, &settings).err().unwrap();
    assert!(e.to_string().contains("hands.right.contact_radius = 0 is not allowed"), "{e}");
    settings.wall.model = WallModel::Spring;
    settings.frames.hand_radius = None;
    assert!(RapierPlant::new(&model, &q0, &settings).is_ok());
}

#[test]
fn settings_and_inputs_are_checked() {
    let model = model();
    let q0 = q_init(&model);
    let s = PlantSettings { dt: 0.0, ..PlantSettings::default() };
    let e = RapierPlant::new(&model, &q0, &s).err().unwrap();
    assert!(e.to_string().contains("simulation.dt"), "{e}");
    // The explicit damper limit: refuse a K_d above it, accept the default gain 10 1/s.
    let plant = RapierPlant::new(&model, &q0, &PlantSettings::default()).unwrap();
    let limit = plant.max_stable_joint_damper();
    println!("max stable K_d = {limit:.1} 1/s at dt = 1 ms");
    assert!(limit > 10.0 && limit.is_finite());
    let s = PlantSettings { joint_damper_kd: limit * 1.01, ..PlantSettings::default() };
    match RapierPlant::new(&model, &q0, &s) {
        Err(e @ PlantError::UnstableDamping { .. }) => assert!(e.to_string().contains("controller.k_d"), "{e}"),
        other => panic!("expected UnstableDamping, got {:?}", other.err()),
    }
    let s = PlantSettings { joint_damper_kd: 10.0, ..PlantSettings::default() };
    let mut plant = RapierPlant::new(&model, &q0, &s).unwrap();
    // Torque checks.
    let e = plant.step(&DVector::zeros(3)).unwrap_err();
    assert!(matches!(e, PlantError::Torque(_)), "{e}");
    let mut tau = DVector::zeros(model.n_joints());
    tau[2] = f64::NAN;
    let e = plant.step(&tau).unwrap_err();
    assert!(e.to_string().contains("RLEG3"), "{e}");
    // Divergence: a huge torque tears the sole off its weld beyond the drift limit.
    let mut plant =
        RapierPlant::new(&model, &q0, &PlantSettings { foot_drift_limit: 1e-6, ..PlantSettings::default() }).unwrap();
    let mut tau = DVector::zeros(model.n_joints());
    tau[3] = 500.0;
    let mut err = None;
    for _ in 0..100 {
        if let Err(e) = plant.step(&tau) {
            err = Some(e);
            break;
        }
    }
    match err {
        Some(PlantError::Diverged { quantity, .. }) => assert!(quantity.contains("sole"), "{quantity}"),
        other => panic!("expected Diverged, got {other:?}"),
    }
}

#[test]
fn same_inputs_give_bit_identical_runs() {
    let model = model();
    let q0 = q_init(&model);
    let settings = PlantSettings::default();
    let run = || {
        let mut plant = RapierPlant::new(&model, &q0, &settings).unwrap();
        let mut q = q0.clone();
        let mut v = DVector::zeros(model.nv());
        let mut tau = DVector::zeros(model.n_joints());
        for _ in 0..100 {
            plant.state(&mut q, &mut v);
            pd(&q, &v, &q0, &mut tau);
            plant.step(&tau).unwrap();
        }
        plant.state(&mut q, &mut v);
        (q, v, plant.foot_wrenches(), plant.hand_push_force())
    };
    let a = run();
    let b = run();
    assert_eq!(a, b);
    // Print the per-joint damper limits for the record.
    let plant = RapierPlant::new(&model, &q0, &settings).unwrap();
    for (name, l) in model.joint_names().iter().zip(plant.joint_damper_limits()) {
        print!("{name} {l:.0}  ");
    }
    println!();
}
