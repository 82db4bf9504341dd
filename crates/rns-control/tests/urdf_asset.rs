//! Checks of the shipped HOAP-2 model `assets/hoap2.urdf`: it loads with `urdf-rs`, has the
//! reference joint order, masses, armature extension and limits, physically valid inertias,
//! and its kinematics put the soles where the reference standing posture puts them.

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};
use std::collections::HashMap;
use std::path::PathBuf;
use urdf_rs::{JointType, Robot};

fn urdf_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/hoap2.urdf")
}

fn robot() -> Robot {
    urdf_rs::read_file(urdf_path()).expect("assets/hoap2.urdf parses with urdf-rs")
}

/// The movable joints in reference `jointId` order (docs/conventions.md).
const JOINTS: [&str; 20] = [
    "RLEG1", "RLEG2", "RLEG3", "RLEG4", "RLEG5", "RLEG6", "LLEG1", "LLEG2", "LLEG3", "LLEG4", "LLEG5", "LLEG6",
    "RARM1", "RARM2", "RARM3", "RARM4", "LARM1", "LARM2", "LARM3", "LARM4",
];

/// The reference standing posture (reference README), same order as `JOINTS`, rad.
const STANDING: [f64; 20] = [
    0.0, 0.0, -0.523599, 1.047198, -0.523599, 0.0, // right leg
    0.0, 0.0, -0.523599, 1.047198, -0.523599, 0.0, // left leg
    1.745329, 0.0, 0.0, -0.523599, // right arm
    1.745329, 0.0, 0.0, -0.523599, // left arm
];

fn movable(robot: &Robot) -> Vec<&urdf_rs::Joint> {
    robot.joints.iter().filter(|j| j.joint_type != JointType::Fixed).collect()
}

#[test]
fn movable_joints_are_the_reference_twenty_in_order() {
    let robot = robot();
    let names: Vec<&str> = movable(&robot).iter().map(|j| j.name.as_str()).collect();
    assert_eq!(names, JOINTS);
    for j in movable(&robot) {
        assert_eq!(j.joint_type, JointType::Revolute, "{}", j.name);
        // Every link frame keeps its parent's orientation: no joint origin rotates.
        assert_eq!(*j.origin.rpy, [0.0; 3], "{}", j.name);
        let a = *j.axis.xyz;
        let unit_count = a.iter().filter(|&&c| c == 1.0).count();
        let zero_count = a.iter().filter(|&&c| c == 0.0).count();
        assert!(unit_count == 1 && zero_count == 2, "{}: axis {:?} not a unit x/y/z", j.name, a);
        assert!(j.limit.effort > 0.0 && j.limit.velocity > 0.0, "{}", j.name);
    }
}

#[test]
fn tree_base_and_end_frames() {
    let robot = robot();
    let parent_of: HashMap<&str, &str> =
        robot.joints.iter().map(|j| (j.child.link.as_str(), j.parent.link.as_str())).collect();
    // ROOT is the only link that is nobody's child.
    let roots: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).filter(|n| !parent_of.contains_key(n)).collect();
    assert_eq!(roots, ["ROOT"]);
    assert_eq!(robot.links.len(), 25, "ROOT + 20 joint links + 4 end frames");
    for (ee, parent, xyz) in [
        ("RLEGEE", "RLEG6", [0.0, 0.0, -0.037]),
        ("LLEGEE", "LLEG6", [0.0, 0.0, -0.037]),
        ("RARMEE", "RARM4", [0.1122, 0.0, -0.0057]),
        ("LARMEE", "LARM4", [0.0876, 0.0, -0.0057]),
    ] {
        let j = robot.joints.iter().find(|j| j.child.link == ee).expect(ee);
        assert_eq!(j.joint_type, JointType::Fixed, "{ee}");
        assert_eq!(j.parent.link, parent, "{ee}");
        assert_eq!(*j.origin.xyz, xyz, "{ee}");
        let link = robot.links.iter().find(|l| l.name == ee).unwrap();
        assert_eq!(link.inertial.mass.value, 0.0, "{ee} is massless");
        assert!(!link.visual.is_empty(), "{ee} carries the foot / hand visual");
    }
    // Each joint link is named like its joint.
    for j in movable(&robot) {
        assert_eq!(j.child.link, j.name);
    }
}

#[test]
fn masses_sum_to_the_reference_total() {
    let robot = robot();
    // Sum of the 21 rigid-body masses of the reference HOAP-2withoutsensor model (ROOT
    // 2.1792978 kg + legs + arms), computed from the reference file: 6.2431648 kg. The URDF
    // copies the figures verbatim, so only decimal round-off can differ.
    const REFERENCE_TOTAL_KG: f64 = 6.2431648;
    let total: f64 = robot.links.iter().map(|l| l.inertial.mass.value).sum();
    assert!((total - REFERENCE_TOTAL_KG).abs() < 1e-9, "total mass {total}");
    let root = robot.links.iter().find(|l| l.name == "ROOT").unwrap();
    assert_eq!(root.inertial.mass.value, 2.1792978);
}

#[test]
fn every_inertia_is_positive_definite_and_physical() {
    let robot = robot();
    for link in robot.links.iter().filter(|l| l.inertial.mass.value > 0.0) {
        let i = &link.inertial.inertia;
        let m = Matrix3::new(i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz);
        let mut e: Vec<f64> = m.symmetric_eigen().eigenvalues.iter().copied().collect();
        e.sort_by(f64::total_cmp);
        assert!(e[0] > 0.0, "{}: inertia not positive definite, eigenvalues {e:?}", link.name);
        // A real body's principal moments obey the triangle inequality (small slack for
        // the 6-digit rounding of the reference figures).
        assert!(e[0] + e[1] >= e[2] * (1.0 - 1e-6), "{}: {e:?}", link.name);
        assert_eq!(*link.inertial.origin.rpy, [0.0; 3], "{}: inertia in link axes", link.name);
    }
}

/// The extension namespace of `<rns:armature>` (see the comment at the top of the URDF).
const RNS_NS: &str = "urn:rns-control:urdf";

/// The `<rns:armature value=".."/>` of every `<joint>`, by joint name.
fn armatures(text: &str) -> HashMap<String, f64> {
    let doc = roxmltree::Document::parse(text).expect("well-formed XML");
    let mut out = HashMap::new();
    for el in doc.descendants().filter(|n| n.has_tag_name((RNS_NS, "armature"))) {
        let joint = el.parent_element().expect("armature has a parent");
        assert!(joint.has_tag_name("joint"), "rns:armature outside a <joint>");
        let name = joint.attribute("name").expect("joint name").to_owned();
        let value: f64 = el.attribute("value").expect("value attribute").parse().unwrap();
        assert!(out.insert(name, value).is_none(), "two armature elements in one joint");
    }
    out
}

#[test]
fn armature_extension_on_every_movable_joint() {
    let text = std::fs::read_to_string(urdf_path()).unwrap();
    assert!(text.contains(r#"<robot name="hoap2" xmlns:rns="urn:rns-control:urdf">"#));
    let arm = armatures(&text);
    assert_eq!(arm.len(), 20, "only the movable joints carry armature");
    for name in JOINTS {
        // Reference rotorInertia: 0.0240 on hip roll (LEG2) and knee (LEG4), 0.0187 elsewhere.
        let expected = if name.ends_with("LEG2") || name.ends_with("LEG4") { 0.0240 } else { 0.0187 };
        assert_eq!(arm.get(name), Some(&expected), "{name}");
    }
}

#[test]
fn limits_contain_the_reference_standing_posture() {
    let robot = robot();
    for (j, &q) in movable(&robot).iter().zip(STANDING.iter()) {
        assert!(j.limit.lower < j.limit.upper, "{}", j.name);
        assert!(
            j.limit.lower <= q && q <= j.limit.upper,
            "{}: standing angle {q} outside [{}, {}]",
            j.name,
            j.limit.lower,
            j.limit.upper
        );
    }
    // Leg ranges are the reference degrees, converted (spot checks, 1e-6 rad = file rounding).
    let knee = movable(&robot)[3];
    assert!((knee.limit.lower - 0.0).abs() < 1e-6);
    assert!((knee.limit.upper - 129f64.to_radians()).abs() < 1e-6);
    let ankle_roll = movable(&robot)[11];
    assert!((ankle_roll.limit.lower + 24f64.to_radians()).abs() < 1e-6);
}

/// World pose of every link frame in the ROOT frame at joint angles `q` (JOINTS order).
fn forward_kinematics(robot: &Robot, q: &[f64; 20]) -> HashMap<String, (Rotation3<f64>, Vector3<f64>)> {
    let angle: HashMap<&str, f64> = JOINTS.iter().copied().zip(q.iter().copied()).collect();
    let mut pose = HashMap::new();
    pose.insert("ROOT".to_owned(), (Rotation3::identity(), Vector3::zeros()));
    // Joints appear parent-first in the file, so one pass suffices.
    for j in &robot.joints {
        let (r_p, p_p) = pose[&j.parent.link];
        let axis = Unit::new_normalize(Vector3::from(*j.axis.xyz));
        let theta = angle.get(j.name.as_str()).copied().unwrap_or(0.0);
        let r = r_p * Rotation3::from_axis_angle(&axis, theta);
        let p = p_p + r_p * Vector3::from(*j.origin.xyz);
        pose.insert(j.child.link.clone(), (r, p));
    }
    pose
}

#[test]
fn standing_posture_puts_the_soles_at_the_reference_root_height() {
    let robot = robot();
    let pose = forward_kinematics(&robot, &STANDING);
    // The reference stands this posture with the root 0.21019 m above the floor; the leg
    // geometry gives 2 * 0.1 * cos(30 deg) + 0.037 = 0.210205 m. 1e-4 m covers the rounding of
    // the reference figure.
    for (sole, y) in [("RLEGEE", -0.039), ("LLEGEE", 0.039)] {
        let (r, p) = pose[sole];
        assert!((p.z + 0.21019).abs() < 1e-4, "{sole} z = {}", p.z);
        assert!(p.x.abs() < 1e-6 && (p.y - y).abs() < 1e-6, "{sole} at {p:?}");
        assert!((r.matrix() - Matrix3::identity()).norm() < 1e-5, "{sole} sole is level");
    }
    // Arms hang: at 100 deg shoulder pitch the upper arm points down and slightly back, the
    // elbow bent 30 deg forward; both hands end below the shoulders (z = 0.145 m).
    for hand in ["RARMEE", "LARMEE"] {
        let (_, p) = pose[hand];
        assert!(p.z < 0.145 - 0.15, "{hand} at {p:?}");
    }
}
