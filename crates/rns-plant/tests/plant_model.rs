//! The Rapier plant is the model: Rapier's generalized mass matrix of HOAP-2 (and of every
//! shipped robot) equals
//! `rns_control::mass_matrix` once the root velocity is mapped to the waist origin, and one
//! step from rest follows `M⁻¹ τ`.

use nalgebra::{DMatrix, DVector, Isometry3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rns_control::Data;
use rns_plant::{PlantSettings, RapierPlant};

use crate::plant_common::{free_settings, model, q_init};

fn rel_err(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

#[test]
fn mass_matrix_matches_rns_control_at_random_configurations() {
    mass_matrix_matches(&model(), &free_settings(), "HOAP-2");
}

/// The same on every other shipped robot: Unitree G1 (29 joints) and PAL Talos (32, its grippers'
/// mimic joints locked by the loader). Their wall hand and soles are named for the plant.
#[test]
fn mass_matrix_matches_rns_control_on_every_shipped_robot() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots");
    for (urdf, hand, soles, name) in [
        ("g1/g1_29dof_rev_1_0.urdf", "right_rubber_hand", ["right_ankle_roll_link", "left_ankle_roll_link"], "G1"),
        ("talos/talos_reduced.urdf", "gripper_right_base_link", ["right_sole_link", "left_sole_link"], "Talos"),
    ] {
        let model = rns_control::Model::from_urdf_file(format!("{root}/{urdf}")).unwrap();
        let mut settings = free_settings();
        settings.frames =
            rns_plant::PlantFrames { hand: hand.into(), soles: soles.map(String::from), hand_radius: Some(0.015) };
        mass_matrix_matches(&model, &settings, name);
    }
}

fn mass_matrix_matches(model: &rns_control::Model, settings: &PlantSettings, name: &str) {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut data = Data::new(model);
    let zero = DVector::zeros(model.nv());
    for trial in 0..6 {
        let mut q = if name == "HOAP-2" { q_init(model) } else { rns_control::Configuration::neutral(model) };
        if trial > 0 {
            // Random base pose and joint angles inside the limits (within ±1.5 rad).
            q.base = Isometry3::from_parts(
                Vector3::new(rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5))
                    .into(),
                UnitQuaternion::from_scaled_axis(Vector3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                )),
            );
            for (k, &(lo, hi)) in model.joint_limits().iter().enumerate() {
                q.joints[k] = rng.random_range(lo.max(-1.5)..hi.min(1.5));
            }
        }
        let mut plant = RapierPlant::new(model, &q, settings).expect("plant builds");
        let m_rapier = plant.generalized_mass_matrix();
        rns_control::forward_kinematics(model, &mut data, &q, &zero);
        rns_control::mass_matrix(model, &mut data);
        let e = rel_err(&m_rapier, &data.mass_matrix);
        println!("{name} trial {trial}: |M_rapier - M| / |M| = {e:.2e}");
        // Both are exact rigid-body algorithms in f64 and Rapier's M is rebuilt from its own
        // LU factors, so they agree to rounding (measured 6e-17..9e-17). 1e-9 leaves room and
        // still catches any wrong inertia, CoM, axis, armature or velocity mapping (≥ 1e-7:
        // glamx's closed-form inertia eigen solver alone gave 3e-7, see plant/build.rs).
        assert!(e < 1e-9, "{name} trial {trial}: relative error {e:.3e}");
    }
}

#[test]
fn one_step_from_rest_follows_inverse_mass_times_torque() {
    let model = model();
    let q = q_init(&model);
    let settings = free_settings();
    let mut plant = RapierPlant::new(&model, &q, &settings).expect("plant builds");
    let mut data = Data::new(&model);
    let zero = DVector::zeros(model.nv());
    rns_control::forward_kinematics(&model, &mut data, &q, &zero);
    rns_control::mass_matrix(&model, &mut data);
    let n = model.n_joints();
    let tau = DVector::from_fn(n, |k, _| 0.05 * ((k as f64 * 1.7).sin() + 0.3));
    plant.step(&tau).expect("step");
    let mut q1 = q.clone();
    let mut v1 = DVector::zeros(model.nv());
    plant.state(&mut q1, &mut v1);
    // No gravity, at rest: C = G = 0, so ν̇ = M⁻¹ [0; τ].
    let mut f = DVector::zeros(model.nv());
    f.rows_mut(6, n).copy_from(&tau);
    let expected = data.mass_matrix.clone().cholesky().expect("M > 0").solve(&f);
    let got = v1 / settings.dt;
    let e = (&got - &expected).norm() / expected.norm();
    // Rapier's first step is exactly dt M(q0)⁻¹ Q (symplectic Euler from rest); reading it
    // back at q1 rotates the waist-CoM lever arm by ω dt, an O(dt² |ω̇| |r|) ≈ 1e-7 relative
    // change. 1e-5 is far below what a wrong mapping or a wrong torque (≥ 1e-2) gives.
    assert!(e < 1e-5, "relative error {e:.3e}\n got {}\n expected {}", got.transpose(), expected.transpose());
}

/// Free floating, no gravity, internal torques `τ_k(t) = 0.3 sin(10 t + k)` for 0.3 s at step
/// `dt`: returns the CoM drift (m), the largest linear momentum (kg·m/s) and the largest
/// waist angular speed (rad/s).
fn free_floating_run(dt: f64) -> (f64, f64, f64) {
    let model = model();
    let q0 = q_init(&model);
    let settings = PlantSettings { dt, ..free_settings() };
    let mut plant = RapierPlant::new(&model, &q0, &settings).expect("plant builds");
    let mut data = Data::new(&model);
    let mut q = q0.clone();
    let mut v = DVector::zeros(model.nv());
    rns_control::update_all(&model, &mut data, &q0, &v);
    let c0 = data.com;
    let (mut max_p, mut max_w): (f64, f64) = (0.0, 0.0);
    let steps = (0.3 / dt).round() as usize;
    let mut tau = DVector::zeros(model.n_joints());
    for step in 0..steps {
        let t = step as f64 * dt;
        for k in 0..tau.len() {
            tau[k] = 0.3 * (10.0 * t + k as f64).sin();
        }
        plant.step(&tau).expect("step");
        plant.state(&mut q, &mut v);
        rns_control::update_all(&model, &mut data, &q, &v);
        max_p = max_p.max(data.momentum.fixed_rows::<3>(0).norm());
        max_w = max_w.max(v.fixed_rows::<3>(3).norm());
    }
    ((data.com - c0).norm(), max_p, max_w)
}

#[test]
fn free_floating_robot_keeps_its_centre_of_mass() {
    // No gravity, no contact, only internal torques: the CoM must stay put. Reading the root's
    // generalized velocity at the wrong point (waist origin vs. waist CoM) would drag it by
    // about |ω_B| |R c_B| t ≈ 0.8 · 0.13 · 0.3 ≈ 3e-2 m here. What remains is the O(dt) error
    // of Rapier's semi-implicit Euler step (it does not conserve momentum exactly): check that
    // it is small and shrinks with dt.
    let (d1, p1, w1) = free_floating_run(1e-3);
    let (d4, p4, _) = free_floating_run(2.5e-4);
    println!("free floating 0.3 s: dt 1 ms: CoM drift {d1:.2e} m, max |p| {p1:.2e}; dt 0.25 ms: {d4:.2e} m, {p4:.2e}; max |ω_B| {w1:.2} rad/s");
    assert!(w1 > 0.5, "test motion too weak: max |ω_B| = {w1}");
    let wrong_convention = w1 * 0.13 * 0.3;
    assert!(d1 < 1e-2 * wrong_convention, "CoM drift {d1:.3e} m");
    // First order: a quarter of the step gives about a quarter of the drift (< 0.4 allows for
    // the higher-order part).
    assert!(d4 < 0.4 * d1, "drift does not shrink with dt: {d1:.3e} → {d4:.3e}");
}
