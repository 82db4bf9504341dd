//! The Rapier plant is the model: Rapier's generalized mass matrix of HOAP-2 equals
//! `rns_control::mass_matrix` once the root velocity is mapped to the waist origin, and one
//! step from rest follows `M⁻¹ τ`.

use nalgebra::{DMatrix, DVector, Isometry3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rns_control::{Configuration, Data, Model};
use sandbox::plant::{Plant, PlantSettings};

fn model() -> Model {
    Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/hoap2.urdf")).expect("assets/hoap2.urdf loads")
}

/// The project's initial posture, base at the origin.
fn q_init(model: &Model) -> Configuration {
    let leg = [0.0, 0.0, -0.523599, 1.047198, -0.523599, 0.0];
    let mut j = Vec::new();
    j.extend_from_slice(&leg);
    j.extend_from_slice(&leg);
    j.extend_from_slice(&[0.6, 0.15, 0.0, -1.2]);
    j.extend_from_slice(&[1.745329, 0.0, 0.0, -0.523599]);
    assert_eq!(j.len(), model.n_joints());
    Configuration { base: Isometry3::identity(), joints: DVector::from_vec(j) }
}

fn free_settings() -> PlantSettings {
    let mut s = PlantSettings { feet_fixed: false, gravity: 0.0, ..PlantSettings::default() };
    s.wall.enabled = false;
    s
}

fn rel_err(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

#[test]
fn mass_matrix_matches_rns_control_at_random_configurations() {
    let model = model();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut data = Data::new(&model);
    let zero = DVector::zeros(model.nv());
    for trial in 0..6 {
        let mut q = q_init(&model);
        if trial > 0 {
            // Random base pose and joint angles inside the limits (within ±1.5 rad).
            q.base = Isometry3::from_parts(
                Vector3::new(rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5), rng.random_range(-0.5..0.5)).into(),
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
        let mut plant = Plant::new(&model, &q, &free_settings()).expect("plant builds");
        let m_rapier = plant.generalized_mass_matrix();
        rns_control::forward_kinematics(&model, &mut data, &q, &zero);
        rns_control::mass_matrix(&model, &mut data);
        let e = rel_err(&m_rapier, &data.mass_matrix);
        println!("trial {trial}: |M_rapier - M| / |M| = {e:.2e}");
        // Both are exact rigid-body algorithms in f64; Rapier's M comes back through an LU
        // inverse (cond(M) ~ 1e4..1e5), so agreement is ~1e-12; 1e-9 leaves room and still
        // catches any wrong inertia, CoM, axis or armature (those give ≥ 1e-4).
        assert!(e < 1e-9, "trial {trial}: relative error {e:.3e}");
    }
}

#[test]
fn one_step_from_rest_follows_inverse_mass_times_torque() {
    let model = model();
    let q = q_init(&model);
    let settings = free_settings();
    let mut plant = Plant::new(&model, &q, &settings).expect("plant builds");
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
