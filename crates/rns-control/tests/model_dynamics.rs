//! Dynamics of the floating-base model (eq. 1): CRBA mass matrix, RNEA, the C/G split, an
//! independent kinetic-energy check and conservation of energy along a free motion.

use crate::model_support;

use model_support::*;
use nalgebra::{DMatrix, DVector, Matrix3, Point3, UnitQuaternion, Vector3};
use rns_control::{
    bias_terms, center_of_mass, forward_kinematics, frame_velocity, mass_matrix, rnea, update_all, Data, Model,
};

fn models() -> Vec<(&'static str, Model)> {
    vec![("synthetic", synthetic()), ("hoap2", hoap2())]
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    for (name, model) in models() {
        let mut r = rng(11);
        let mut data = Data::new(&model);
        for _ in 0..10 {
            let q = random_configuration(&model, &mut r);
            let v = DVector::zeros(model.nv());
            forward_kinematics(&model, &mut data, &q, &v);
            mass_matrix(&model, &mut data);
            let m = &data.mass_matrix;
            assert_eq!(max_abs(&(m - m.transpose())), 0.0, "{name}: M not symmetric");
            let eig = m.clone().symmetric_eigen().eigenvalues;
            // The lightest HOAP-2 link (RLEG1, 39 g) still gives eigenvalues ≳ 1e-6 kg·m²;
            // rounding in M is ~1e-16 · max|M| ≈ 1e-16, so a positive minimum is meaningful.
            assert!(eig.min() > 1e-7, "{name}: min eigenvalue {}", eig.min());
        }
    }
}

#[test]
fn mass_matrix_is_the_acceleration_derivative_of_rnea() {
    for (name, model) in models() {
        let mut r = rng(12);
        let mut data = Data::new(&model);
        let nv = model.nv();
        for _ in 0..5 {
            let q = random_configuration(&model, &mut r);
            let v = random_vector(nv, 1.0, &mut r);
            forward_kinematics(&model, &mut data, &q, &v);
            mass_matrix(&model, &mut data);
            let m = data.mass_matrix.clone();
            rnea(&model, &mut data, &q, &v, &DVector::zeros(nv));
            let t0 = data.tau.clone();
            let mut fd = DMatrix::zeros(nv, nv);
            for k in 0..nv {
                let mut a = DVector::zeros(nv);
                a[k] = 1.0;
                rnea(&model, &mut data, &q, &v, &a);
                fd.set_column(k, &(&data.tau - &t0));
            }
            // RNEA is linear in ν̇, so a unit step is exact up to rounding of the O(10) N
            // gravity and velocity terms it subtracts: ~1e-14.
            let err = max_abs(&(&fd - &m));
            assert!(err < 1e-12, "{name}: |M - dRNEA/da| = {err:e}");
        }
    }
}

#[test]
fn rnea_equals_m_a_plus_c_plus_g_and_the_bias_split_holds() {
    for (name, mut model) in models() {
        let mut r = rng(13);
        let nv = model.nv();
        for _ in 0..5 {
            let mut data = Data::new(&model);
            let q = random_configuration(&model, &mut r);
            let v = random_vector(nv, 2.0, &mut r);
            let a = random_vector(nv, 3.0, &mut r);
            update_all(&model, &mut data, &q, &v);
            let expect = &data.mass_matrix * &a + &data.bias_velocity + &data.bias_gravity;
            let (c, g) = (data.bias_velocity.clone(), data.bias_gravity.clone());
            rnea(&model, &mut data, &q, &v, &a);
            let err = (&data.tau - &expect).abs().max();
            assert!(err < 1e-11, "{name}: rnea vs M a + C + G: {err:e}");
            // G = RNEA(q, 0, 0); C = RNEA(q, ν, 0) without gravity.
            rnea(&model, &mut data, &q, &DVector::zeros(nv), &DVector::zeros(nv));
            assert!((&data.tau - &g).abs().max() < 1e-12, "{name}: G");
            let g_saved = model.gravity();
            model.set_gravity(Vector3::zeros());
            let mut d0 = Data::new(&model);
            rnea(&model, &mut d0, &q, &v, &DVector::zeros(nv));
            assert!((&d0.tau - &c).abs().max() < 1e-12, "{name}: C");
            model.set_gravity(g_saved);
            // G_B is the weight about the waist origin: [-m g; -(r_c - r_B) × m g].
            center_of_mass(&model, &mut data);
            let mg = model.gravity() * model.total_mass();
            let gb_lin = Vector3::new(g[0], g[1], g[2]);
            let gb_ang = Vector3::new(g[3], g[4], g[5]);
            assert!((gb_lin + mg).norm() < 1e-12);
            assert!((gb_ang + data.r_bc.cross(&mg)).norm() < 1e-12);
        }
    }
}

#[test]
fn armature_is_added_to_the_joint_diagonal_only() {
    let mut model = hoap2();
    let mut r = rng(14);
    let q = random_configuration(&model, &mut r);
    let v = DVector::zeros(model.nv());
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, &q, &v);
    mass_matrix(&model, &mut data);
    let with = data.mass_matrix.clone();
    let arm = model.armature().to_vec();
    // README of the asset: 0.024 on hip roll and knee, 0.0187 elsewhere.
    for (k, name) in model.joint_names().iter().enumerate() {
        let expect = if name.ends_with("LEG2") || name.ends_with("LEG4") { 0.024 } else { 0.0187 };
        assert_eq!(arm[k], expect, "{name}");
    }
    model.set_armature(&vec![0.0; model.n_joints()]).unwrap();
    mass_matrix(&model, &mut data);
    let diff = &with - &data.mass_matrix;
    for i in 0..model.nv() {
        for j in 0..model.nv() {
            let expect = if i == j && i >= 6 { arm[i - 6] } else { 0.0 };
            assert!((diff[(i, j)] - expect).abs() < 1e-15, "({i},{j})");
        }
    }
    // RNEA adds armature·θ̈ to the joint torques only.
    let a = random_vector(model.nv(), 1.0, &mut r);
    rnea(&model, &mut data, &q, &v, &a);
    let without = data.tau.clone();
    model.set_armature(&arm).unwrap();
    rnea(&model, &mut data, &q, &v, &a);
    for i in 0..model.nv() {
        let expect = if i >= 6 { arm[i - 6] * a[i] } else { 0.0 };
        assert!((data.tau[i] - without[i] - expect).abs() < 1e-14);
    }
}

/// The synthetic URDF's inertials as written: (link, mass, com, rpy, [ixx ixy ixz iyy iyz izz]).
#[allow(clippy::type_complexity)]
const SYNTHETIC_INERTIALS: [(&str, f64, [f64; 3], [f64; 3], [f64; 6]); 7] = [
    ("base", 3.0, [0.02, -0.01, 0.05], [0.1, 0.2, -0.3], [0.03, 0.002, -0.001, 0.04, 0.003, 0.02]),
    ("a1", 0.7, [0.01, 0.0, -0.08], [0.0; 3], [0.002, 0.0001, 0.0, 0.0025, -0.0002, 0.001]),
    ("a2", 0.4, [0.03, 0.01, -0.05], [0.0; 3], [0.0008, 0.0, 0.0001, 0.001, 0.0, 0.0006]),
    ("a2_tool", 0.25, [0.0, 0.02, 0.01], [0.5, 0.0, 0.0], [0.0003, 0.00002, 0.0, 0.0002, 0.0, 0.0004]),
    ("b1", 0.5, [0.0, 0.01, -0.02], [0.0; 3], [0.001, 0.0, 0.0, 0.0012, 0.0001, 0.0009]),
    ("b2", 0.3, [0.05, 0.0, 0.0], [0.0; 3], [0.0002, 0.0, 0.0, 0.0007, 0.0, 0.0007]),
    ("c1", 0.2, [0.02, 0.0, -0.03], [0.0; 3], [0.0001, 0.0, 0.0, 0.0002, 0.0, 0.00015]),
];

#[test]
fn kinetic_energy_equals_the_sum_over_urdf_links() {
    // ½ νᵀ M ν (armature removed) against Σ_links ½ (m |v_c|² + ωᵀ I_world ω), computed from the
    // frame twists of each URDF link and the raw inertials above. It checks the merging of
    // fixed-joint children (a2_tool, rotated inertial frames) and every entry of M that a
    // generic ν touches, independently of the body data the algorithms use.
    let mut model = synthetic();
    model.set_armature(&[0.0; 5]).unwrap();
    let mut r = rng(15);
    let mut data = Data::new(&model);
    for _ in 0..10 {
        let q = random_configuration(&model, &mut r);
        let v = random_vector(model.nv(), 2.0, &mut r);
        forward_kinematics(&model, &mut data, &q, &v);
        mass_matrix(&model, &mut data);
        let t_m = 0.5 * v.dot(&(&data.mass_matrix * &v));
        let mut t_links = 0.0;
        for (name, m, c, rpy, i) in SYNTHETIC_INERTIALS {
            let id = model.frame_id(name).unwrap();
            let pose = data.frame_pose[id.index()];
            let tw = frame_velocity(&model, &data, id);
            let w = Vector3::new(tw[3], tw[4], tw[5]);
            let c_world = pose.transform_point(&Point3::from(Vector3::from(c))).coords;
            let v_c = Vector3::new(tw[0], tw[1], tw[2]) + w.cross(&(c_world - pose.translation.vector));
            let rot = (pose.rotation * UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2])).to_rotation_matrix();
            let ic = Matrix3::new(i[0], i[1], i[2], i[1], i[3], i[4], i[2], i[4], i[5]);
            let iw = rot.matrix() * ic * rot.matrix().transpose();
            t_links += 0.5 * (m * v_c.norm_squared() + w.dot(&(iw * w)));
        }
        assert!((t_m - t_links).abs() < 1e-12 * t_m.max(1.0), "T from M {t_m}, from links {t_links}");
    }
}

/// Total energy T + V (T includes the rotor energy ½ a θ̇², V = -m g·r_c) of a torque-free,
/// contact-free motion.
fn energy(model: &Model, data: &mut Data, s: &State) -> f64 {
    let q = s.configuration();
    forward_kinematics(model, data, &q, &s.v);
    mass_matrix(model, data);
    center_of_mass(model, data);
    0.5 * s.v.dot(&(&data.mass_matrix * &s.v)) - model.total_mass() * model.gravity().dot(&data.com)
}

fn energy_drift(model: &Model, s0: &State, h: f64, t_end: f64) -> f64 {
    let mut data = Data::new(model);
    let e0 = energy(model, &mut data, s0);
    let steps = (t_end / h).round() as usize;
    let mut s = s0.clone();
    let mut worst: f64 = 0.0;
    for _ in 0..steps {
        s = s.rk4(model, &mut data, h);
        worst = worst.max((energy(model, &mut data, &s) - e0).abs());
    }
    worst / e0.abs().max(1.0)
}

#[test]
fn free_motion_conserves_energy_with_fourth_order_error() {
    // With zero torque and no contact, dE/dt = νᵀ(τ - C - G) + d/dt(V) - ... = 0 exactly; the
    // only drift is RK4's O(h⁴) global error. Halving h must cut the drift by about 2⁴ = 16
    // (we ask for > 8 to allow for the pre-asymptotic regime), and the drift at the coarse
    // step must be small. Any inconsistency between M, C and G (a wrong term in either)
    // produces an O(1)·h⁰ drift that neither shrinks with h nor stays small.
    for (name, model) in models() {
        let mut r = rng(16);
        let mut q = random_configuration(&model, &mut r);
        // Keep joints away from nothing in particular: limits are not enforced in free motion.
        q.base.translation.vector = Vector3::zeros();
        let v = random_vector(model.nv(), 4.0, &mut r);
        let s0 = State::new(&q, &v);
        let coarse = energy_drift(&model, &s0, 2e-2, 1.0);
        let fine = energy_drift(&model, &s0, 1e-2, 1.0);
        eprintln!("{name}: relative energy drift {coarse:e} (h = 20 ms), {fine:e} (h = 10 ms)");
        assert!(coarse < 1e-5, "{name}: drift {coarse:e}");
        assert!(fine < coarse / 8.0, "{name}: drift did not scale as h⁴: {coarse:e} -> {fine:e}");
    }
}

#[test]
fn bias_terms_need_no_mass_matrix() {
    // bias_terms alone (after FK) gives the same C and G as inside update_all.
    let model = hoap2();
    let mut r = rng(17);
    let q = random_configuration(&model, &mut r);
    let v = random_vector(model.nv(), 1.0, &mut r);
    let mut a = Data::new(&model);
    let mut b = Data::new(&model);
    update_all(&model, &mut a, &q, &v);
    forward_kinematics(&model, &mut b, &q, &v);
    bias_terms(&model, &mut b);
    assert_eq!(a.bias_velocity, b.bias_velocity);
    assert_eq!(a.bias_gravity, b.bias_gravity);
}
