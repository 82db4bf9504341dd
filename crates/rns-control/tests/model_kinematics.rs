//! Kinematics of the floating-base model: tree building, frame placements, frame Jacobians,
//! `J̇ν` and the CoM Jacobian against central finite differences of forward kinematics.

use crate::model_support;

use model_support::*;
use nalgebra::{DVector, Matrix3xX, Matrix6xX, Vector3, Vector6};
use rns_control::{
    center_of_mass, forward_kinematics, frame_jacobian, frame_jacobian_dot_times_v, frame_velocity, Configuration,
    Data, Geometry, JointKind, Model,
};

/// Central-difference step. The truncation error is ε²/6 · |third derivative| (≲ 1e-12 for
/// these sub-metre, unit-rate motions) and the rounding error ≈ 1e-16 · |x| / ε ≈ 1e-10, so a
/// Jacobian column is exact to ~1e-9 and the tolerance below, 1e-7, leaves a wide margin while
/// still catching any wrong term (those are O(0.01..1)).
const EPS: f64 = 1e-6;
const TOL: f64 = 1e-7;

fn perturbed(q: &Configuration, dir: &DVector<f64>, h: f64) -> Configuration {
    let mut out = q.clone();
    out.integrate(dir, h);
    out
}

/// `[dp/dt; ω]` of every frame for the motion `q ⊕ t·dir`, by central differences.
fn fd_frame_twists(model: &Model, q: &Configuration, dir: &DVector<f64>) -> Vec<Vector6<f64>> {
    let zero = DVector::zeros(model.nv());
    let mut dp = Data::new(model);
    let mut dm = Data::new(model);
    forward_kinematics(model, &mut dp, &perturbed(q, dir, EPS), &zero);
    forward_kinematics(model, &mut dm, &perturbed(q, dir, -EPS), &zero);
    (0..model.frames().len())
        .map(|k| {
            let (a, b) = (&dp.frame_pose[k], &dm.frame_pose[k]);
            let v = (a.translation.vector - b.translation.vector) / (2.0 * EPS);
            let w = (a.rotation * b.rotation.inverse()).scaled_axis() / (2.0 * EPS);
            Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z)
        })
        .collect()
}

fn check_jacobians(model: &Model, seed: u64) {
    let mut r = rng(seed);
    let mut data = Data::new(model);
    let mut jac = Matrix6xX::zeros(model.nv());
    for _ in 0..3 {
        let q = random_configuration(model, &mut r);
        let v = random_vector(model.nv(), 1.0, &mut r);
        forward_kinematics(model, &mut data, &q, &v);
        for col in 0..model.nv() {
            let mut dir = DVector::zeros(model.nv());
            dir[col] = 1.0;
            let fd = fd_frame_twists(model, &q, &dir);
            for (k, frame) in model.frames().iter().enumerate() {
                frame_jacobian(model, &data, model.frame_id(&model.frames()[k].name).unwrap(), &mut jac);
                let err = (jac.column(col) - fd[k]).abs().max();
                assert!(err < TOL, "frame {} column {col}: error {err:e}", frame.name);
            }
        }
        // Frame velocity = J ν.
        for k in 0..model.frames().len() {
            let id = model.frame_id(&model.frames()[k].name).unwrap();
            frame_jacobian(model, &data, id, &mut jac);
            let err = (frame_velocity(model, &data, id) - &jac * &v).abs().max();
            assert!(err < 1e-12, "frame velocity of {}: {err:e}", model.frames()[k].name);
        }
    }
}

#[test]
fn frame_jacobians_match_finite_differences_synthetic() {
    check_jacobians(&synthetic(), 1);
}

#[test]
fn frame_jacobians_match_finite_differences_hoap2() {
    check_jacobians(&hoap2(), 2);
}

fn check_jdot_v(model: &Model, seed: u64) {
    let mut r = rng(seed);
    let mut data = Data::new(model);
    let mut dp = Data::new(model);
    let mut dm = Data::new(model);
    let mut jp = Matrix6xX::zeros(model.nv());
    let mut jm = Matrix6xX::zeros(model.nv());
    for _ in 0..4 {
        let q = random_configuration(model, &mut r);
        let v = random_vector(model.nv(), 1.5, &mut r);
        forward_kinematics(model, &mut data, &q, &v);
        forward_kinematics(model, &mut dp, &perturbed(&q, &v, EPS), &v);
        forward_kinematics(model, &mut dm, &perturbed(&q, &v, -EPS), &v);
        for frame in model.frames() {
            let id = model.frame_id(&frame.name).unwrap();
            // d/dt (J(q(t)) ν) along q̇ = ν with ν constant is J̇ν (ν̇ = 0).
            frame_jacobian(model, &dp, id, &mut jp);
            frame_jacobian(model, &dm, id, &mut jm);
            let fd = (&jp * &v - &jm * &v) / (2.0 * EPS);
            let an = frame_jacobian_dot_times_v(model, &data, id);
            // Same error budget as the Jacobian test, with velocities up to 1.5 per entry and
            // accelerations that are products of up to ~20 such rates.
            let err = (an - fd).abs().max();
            assert!(err < 1e-6, "J̇ν of {}: error {err:e} (value {})", frame.name, an.norm());
        }
    }
}

#[test]
fn jdot_v_matches_finite_differences_synthetic() {
    check_jdot_v(&synthetic(), 3);
}

#[test]
fn jdot_v_matches_finite_differences_hoap2() {
    check_jdot_v(&hoap2(), 4);
}

fn check_com_jacobian(model: &Model, seed: u64) {
    let mut r = rng(seed);
    let mut data = Data::new(model);
    let zero = DVector::zeros(model.nv());
    for _ in 0..3 {
        let q = random_configuration(model, &mut r);
        let v = random_vector(model.nv(), 1.0, &mut r);
        forward_kinematics(model, &mut data, &q, &v);
        center_of_mass(model, &mut data);
        let jc: Matrix3xX<f64> = data.com_jacobian.clone();
        let mut d2 = Data::new(model);
        for col in 0..model.nv() {
            let mut dir = DVector::zeros(model.nv());
            dir[col] = 1.0;
            forward_kinematics(model, &mut d2, &perturbed(&q, &dir, EPS), &zero);
            center_of_mass(model, &mut d2);
            let cp = d2.com;
            forward_kinematics(model, &mut d2, &perturbed(&q, &dir, -EPS), &zero);
            center_of_mass(model, &mut d2);
            let fd = (cp - d2.com) / (2.0 * EPS);
            let err = (jc.column(col) - fd).abs().max();
            assert!(err < TOL, "CoM Jacobian column {col}: {err:e}");
        }
        assert!((data.com_velocity - &jc * &v).abs().max() < 1e-12);
    }
}

#[test]
fn com_jacobian_matches_finite_differences_synthetic() {
    check_com_jacobian(&synthetic(), 5);
}

#[test]
fn com_jacobian_matches_finite_differences_hoap2() {
    check_com_jacobian(&hoap2(), 6);
}

#[test]
fn synthetic_tree_order_frames_and_merging() {
    let m = synthetic();
    // DOF order = file order of the movable joints, although j_a2's parent joint comes later.
    assert_eq!(m.joint_names(), ["j_a2", "j_a1", "j_b1", "j_b2", "j_c1"]);
    assert_eq!(m.nv(), 11);
    assert_eq!(m.n_joints(), 5);
    // Bodies: base, then parents before children.
    let names: Vec<&str> = m.bodies().iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, ["base", "a1", "a2", "b1", "b2", "c1"]);
    for (k, b) in m.bodies().iter().enumerate().skip(1) {
        assert!(b.parent.unwrap().index() < k);
    }
    let a1 = m.joint_index("j_a1").unwrap();
    assert_eq!(a1.index(), 1);
    assert_eq!(m.joint_body(a1).index(), 1);
    assert!((m.joint_axis(a1) - Vector3::new(1.0, 0.3, -0.2).normalize()).norm() < 1e-15);
    assert_eq!(m.bodies()[3].kind, JointKind::Prismatic);
    assert_eq!(m.joint_limits()[0], (f64::NEG_INFINITY, f64::INFINITY));
    assert_eq!(m.joint_limits()[1], (-1.5, 1.0));
    assert_eq!(m.armature(), [0.01, 0.02, 0.0, 0.005, 0.0]);
    // Total mass: 3 + 0.7 + 0.4 + 0.25 + 0.5 + 0.3 + 0.2.
    assert!((m.total_mass() - 5.35).abs() < 1e-12);
    // a2_tool (0.25 kg) is merged into body a2: 0.4 + 0.25.
    assert!((m.bodies()[2].mass - 0.65).abs() < 1e-15);
    // Frames: one per link, in file order; tip = a2_tool ∘ j_tip, in body a2.
    let tip = m.frame(m.frame_id("tip").unwrap());
    assert_eq!(tip.body.index(), 2);
    let tool = m.frame(m.frame_id("a2_tool").unwrap());
    let expect_tool = nalgebra::Isometry3::from_parts(
        nalgebra::Translation3::new(0.04, -0.03, -0.09),
        nalgebra::UnitQuaternion::from_euler_angles(0.2, 0.1, -0.6),
    );
    assert!((tool.placement.to_homogeneous() - expect_tool.to_homogeneous()).abs().max() < 1e-15);
    let expect_tip = expect_tool
        * nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(0.0, 0.0, -0.05),
            nalgebra::UnitQuaternion::from_euler_angles(0.0, 0.3, 0.0),
        );
    assert!((tip.placement.to_homogeneous() - expect_tip.to_homogeneous()).abs().max() < 1e-15);
    assert_eq!(m.frames().len(), 9);
    // A movable joint hanging from a merged link: its placement in body a2 is
    // a2_tool's placement ∘ the joint origin.
    let c1 = &m.bodies()[5];
    assert_eq!(c1.parent.unwrap().index(), 2);
    let expect_c1 = expect_tool
        * nalgebra::Isometry3::from_parts(
            nalgebra::Translation3::new(0.01, 0.02, -0.04),
            nalgebra::UnitQuaternion::from_euler_angles(0.3, 0.0, 0.0),
        );
    assert!((c1.joint_placement.to_homogeneous() - expect_c1.to_homogeneous()).abs().max() < 1e-15);
    // Visuals: materials by name, inline, default; merged visual placed through the fixed joint.
    let base = &m.bodies()[0];
    assert_eq!(base.visuals[0].rgba, [1.0, 0.0, 0.0, 1.0]);
    assert_eq!(m.bodies()[1].visuals[0].rgba, [0.0, 0.5, 1.0, 1.0]);
    let tool_vis = &m.bodies()[2].visuals[0];
    assert_eq!(tool_vis.rgba, [0.7, 0.7, 0.7, 1.0]);
    assert_eq!(tool_vis.geometry, Geometry::Sphere { radius: 0.02 });
    let expect = expect_tool.transform_point(&nalgebra::Point3::new(0.0, 0.0, 0.01));
    assert!((tool_vis.origin.translation.vector - expect.coords).norm() < 1e-15);
    assert_eq!(
        m.bodies()[4].visuals[0].geometry,
        Geometry::Mesh { filename: "package://x/b2.stl".into(), scale: Vector3::new(2.0, 2.0, 2.0) }
    );
}

#[test]
fn merged_com_equals_mass_weighted_link_coms() {
    // Independent of the lumping code: place each URDF link's CoM with the frame poses and the
    // inertial origins written in SYNTHETIC, weight by the link masses.
    let m = synthetic();
    let links: [(&str, f64, [f64; 3]); 7] = [
        ("base", 3.0, [0.02, -0.01, 0.05]),
        ("a1", 0.7, [0.01, 0.0, -0.08]),
        ("a2", 0.4, [0.03, 0.01, -0.05]),
        ("a2_tool", 0.25, [0.0, 0.02, 0.01]),
        ("b1", 0.5, [0.0, 0.01, -0.02]),
        ("b2", 0.3, [0.05, 0.0, 0.0]),
        ("c1", 0.2, [0.02, 0.0, -0.03]),
    ];
    let mut r = rng(7);
    let mut data = Data::new(&m);
    for _ in 0..5 {
        let q = random_configuration(&m, &mut r);
        let v = random_vector(m.nv(), 1.0, &mut r);
        forward_kinematics(&m, &mut data, &q, &v);
        center_of_mass(&m, &mut data);
        let mut sum = Vector3::zeros();
        for (name, mass, c) in links {
            let pose = data.frame_pose[m.frame_id(name).unwrap().index()];
            sum += pose.transform_point(&nalgebra::Point3::from(Vector3::from(c))).coords * mass;
        }
        let com = sum / 5.35;
        assert!((data.com - com).norm() < 1e-14, "{:e}", (data.com - com).norm());
    }
}

#[test]
fn hoap2_structure_and_dof_order() {
    let m = hoap2();
    let expected: Vec<String> = ["RLEG", "LLEG"]
        .iter()
        .flat_map(|s| (1..=6).map(move |k| format!("{s}{k}")))
        .chain(["RARM", "LARM"].iter().flat_map(|s| (1..=4).map(move |k| format!("{s}{k}"))))
        .collect();
    assert_eq!(m.joint_names(), expected.as_slice());
    assert_eq!(m.nv(), 26);
    assert_eq!(m.bodies().len(), 21);
    // The file is topological, so body k + 1 carries DOF k.
    for k in 0..20 {
        assert_eq!(m.bodies()[k + 1].dof.unwrap().index(), k);
    }
    for ee in ["RLEGEE", "LLEGEE", "RARMEE", "LARMEE"] {
        let f = m.frame(m.frame_id(ee).expect("end frame"));
        assert_eq!(m.bodies()[f.body.index()].name, ee.replace("EE", if ee.contains("LEG") { "6" } else { "4" }));
    }
    // Reference end-frame offsets (reference README: RARMEE 0.1122, LARMEE 0.0876 along the forearm).
    let rh = m.frame(m.frame_id("RARMEE").unwrap()).placement.translation.vector;
    let lh = m.frame(m.frame_id("LARMEE").unwrap()).placement.translation.vector;
    assert!((rh - Vector3::new(0.1122, 0.0, -0.0057)).norm() < 1e-12);
    assert!((lh - Vector3::new(0.0876, 0.0, -0.0057)).norm() < 1e-12);
}
