//! Every way a URDF (or a model setting) can be refused: the error variant, and a message
//! that names the file and the offending link or joint.

use rns_control::{Model, ModelError};

const FILE: &str = "bad_robot.urdf";

fn robot(body: &str) -> String {
    format!(r#"<?xml version="1.0"?><robot name="r" xmlns:rns="urn:rns-control:urdf">{body}</robot>"#)
}

const LINK_A: &str = r#"<link name="a"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>"#;

fn link(name: &str) -> String {
    LINK_A.replace("\"a\"", &format!("\"{name}\""))
}

fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>{extra}</joint>"#)
}

const LIMIT: &str = r#"<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>"#;

/// Builds the model and returns the error, checking that its message names the file and
/// every given item.
fn fails(xml: &str, names: &[&str]) -> ModelError {
    let err = Model::from_urdf_str(xml, FILE).expect_err("the URDF must be refused");
    let msg = err.to_string();
    assert!(msg.contains(FILE), "message does not name the file: {msg}");
    for n in names {
        assert!(msg.contains(n), "message does not name `{n}`: {msg}");
    }
    err
}

#[test]
fn valid_two_link_robot_loads() {
    // The fixture itself is fine: the failures below come from the one thing each changes.
    let xml = robot(&format!("{}{}{}", link("a"), link("b"), joint("j", "revolute", "a", "b", LIMIT)));
    let m = Model::from_urdf_str(&xml, FILE).unwrap();
    assert_eq!(m.n_joints(), 1);
}

#[test]
fn missing_file() {
    let err = Model::from_urdf_file("/nonexistent/dir/robot.urdf").unwrap_err();
    assert!(matches!(err, ModelError::Io { .. }));
    assert!(err.to_string().contains("/nonexistent/dir/robot.urdf"));
}

#[test]
fn unparsable_xml() {
    // roxmltree's position: line 1, column 36 (the `</robot>` that closes no `<link>`).
    let err = fails("<robot name=\"r\"><link name=\"a\"></robot>", &["bad_robot.urdf:1:", "not well-formed XML"]);
    assert!(matches!(err, ModelError::Parse { line: 1, .. }), "{err:?}");
}

#[test]
fn not_a_urdf_joint_type() {
    // An unknown type string: the element, its line and the allowed types.
    let xml = robot(&format!("{}{}{}", link("a"), link("b"), joint("j", "screw", "a", "b", LIMIT)));
    let err = fails(&xml, &["bad_robot.urdf:1:", "<joint name=\"j\">", "screw", "allowed: revolute, continuous"]);
    assert!(matches!(err, ModelError::Element { line: 1, .. }), "{err:?}");
}

#[test]
fn no_links() {
    assert!(matches!(fails(&robot(""), &[]), ModelError::NoLinks { .. }));
}

#[test]
fn cycle() {
    let xml = robot(&format!(
        "{}{}{}{}{}",
        link("a"),
        link("b"),
        link("c"),
        joint("jbc", "fixed", "b", "c", ""),
        joint("jcb", "fixed", "c", "b", "")
    ));
    let err = fails(&xml, &[]);
    assert!(matches!(err, ModelError::Cycle { .. }), "{err:?}");
    let msg = err.to_string();
    assert!(msg.contains("`b`") || msg.contains("`c`"), "{msg}");
}

#[test]
fn cycle_without_any_root() {
    let xml = robot(&format!(
        "{}{}{}{}",
        link("a"),
        link("b"),
        joint("jab", "fixed", "a", "b", ""),
        joint("jba", "fixed", "b", "a", "")
    ));
    assert!(matches!(fails(&xml, &[]), ModelError::Cycle { .. }));
}

#[test]
fn several_roots() {
    let xml = robot(&format!("{}{}{}", link("a"), link("b"), link("c")));
    let err = fails(&xml, &["a", "b", "c"]);
    assert!(matches!(err, ModelError::MultipleRoots { .. }));
}

#[test]
fn floating_joint_unsupported() {
    let xml = robot(&format!("{}{}{}", link("a"), link("b"), joint("jf", "floating", "a", "b", "")));
    let err = fails(&xml, &["jf", "floating"]);
    assert!(matches!(err, ModelError::UnsupportedJoint { .. }));
}

#[test]
fn planar_joint_unsupported() {
    let xml = robot(&format!("{}{}{}", link("a"), link("b"), joint("jp", "planar", "a", "b", "")));
    let err = fails(&xml, &["jp", "planar"]);
    assert!(matches!(err, ModelError::UnsupportedJoint { .. }));
}

#[test]
fn zero_axis() {
    let extra = r#"<axis xyz="0 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>"#;
    let xml = robot(&format!("{}{}{}", link("a"), link("b"), joint("jz", "revolute", "a", "b", extra)));
    assert!(matches!(fails(&xml, &["jz"]), ModelError::ZeroAxis { .. }));
}

#[test]
fn negative_mass() {
    let neg = LINK_A.replace("\"a\"", "\"heavy\"").replace("value=\"1\"", "value=\"-0.5\"");
    let xml = robot(&format!("{}{}{}", link("a"), neg, joint("j", "revolute", "a", "heavy", LIMIT)));
    assert!(matches!(fails(&xml, &["heavy", "-0.5"]), ModelError::NegativeMass { .. }));
}

#[test]
fn inertia_not_positive_definite() {
    // Eigenvalues 0.02, 0.0, 0.01: singular, which a link may be (a point mass, a rod: only the
    // joints' rows of M must not vanish, urdf_loader.rs); joint axis z sees izz = 0.01.
    let flat = LINK_A.replace("\"a\"", "\"flat\"").replace("ixy=\"0\"", "ixy=\"0.01\"");
    let xml = robot(&format!("{}{}{}", link("a"), flat, joint("j", "revolute", "a", "flat", LIMIT)));
    Model::from_urdf_str(&xml, FILE).expect("a singular, positive semi-definite tensor is accepted");
    // Indefinite: one eigenvalue -1e-3 beside two of 1e-2, far beyond rounding.
    let bad = LINK_A.replace("\"a\"", "\"neg\"").replace("izz=\"0.01\"", "izz=\"-0.001\"");
    let xml = robot(&format!("{}{}{}", link("a"), bad, joint("j", "revolute", "a", "neg", LIMIT)));
    let err = fails(&xml, &["neg", "-0.001", "positive semi-definite"]);
    assert!(matches!(err, ModelError::InertiaNotPositiveDefinite { .. }));
    // Indefinite tensor.
    let bad = LINK_A.replace("\"a\"", "\"neg\"").replace("izz=\"0.01\"", "izz=\"-0.01\"");
    let xml = robot(&format!("{}{}{}", link("a"), bad, joint("j", "revolute", "a", "neg", LIMIT)));
    assert!(matches!(fails(&xml, &["neg"]), ModelError::InertiaNotPositiveDefinite { .. }));
}

#[test]
fn unknown_parent_link() {
    let xml = robot(&format!("{}{}{}", link("a"), link("b"), joint("j", "revolute", "ghost", "b", LIMIT)));
    let err = fails(&xml, &["j", "ghost", "parent"]);
    assert!(matches!(err, ModelError::UnknownLink { role: "parent", .. }));
}

#[test]
fn unknown_child_link() {
    let xml = robot(&format!("{}{}{}", link("a"), link("b"), joint("j", "revolute", "a", "ghost", LIMIT)));
    let err = fails(&xml, &["j", "ghost", "child"]);
    assert!(matches!(err, ModelError::UnknownLink { role: "child", .. }));
}

#[test]
fn duplicate_link() {
    let xml = robot(&format!("{}{}", link("a"), link("a")));
    assert!(matches!(fails(&xml, &["a"]), ModelError::DuplicateLink { .. }));
}

#[test]
fn duplicate_joint() {
    let xml = robot(&format!(
        "{}{}{}{}{}",
        link("a"),
        link("b"),
        link("c"),
        joint("j", "revolute", "a", "b", LIMIT),
        joint("j", "revolute", "a", "c", LIMIT)
    ));
    assert!(matches!(fails(&xml, &["j"]), ModelError::DuplicateJoint { .. }));
}

#[test]
fn link_with_two_parents() {
    let xml = robot(&format!(
        "{}{}{}{}{}",
        link("a"),
        link("b"),
        link("c"),
        joint("j1", "revolute", "a", "c", LIMIT),
        joint("j2", "revolute", "b", "c", LIMIT)
    ));
    assert!(matches!(fails(&xml, &["c", "j1", "j2"]), ModelError::MultipleParents { .. }));
}

#[test]
fn revolute_without_limit() {
    let xml =
        robot(&format!("{}{}{}", link("a"), link("b"), joint("jl", "revolute", "a", "b", r#"<axis xyz="0 1 0"/>"#)));
    assert!(matches!(fails(&xml, &["jl", "limit"]), ModelError::MissingLimit { .. }));
}

#[test]
fn lower_limit_above_upper() {
    let extra = r#"<axis xyz="0 1 0"/><limit lower="1" upper="-1" effort="1" velocity="1"/>"#;
    let xml = robot(&format!("{}{}{}", link("a"), link("b"), joint("jr", "prismatic", "a", "b", extra)));
    assert!(matches!(fails(&xml, &["jr"]), ModelError::InvalidLimits { .. }));
}

#[test]
fn bad_armature_value_in_urdf() {
    let extra = format!("{LIMIT}<rns:armature value=\"-0.1\"/>");
    let xml = robot(&format!("{}{}{}", link("a"), link("b"), joint("ja", "revolute", "a", "b", &extra)));
    assert!(matches!(fails(&xml, &["bad_robot.urdf:1:", "ja", "-0.1"]), ModelError::InvalidArmature { line: 1, .. }));
    let extra = format!("{LIMIT}<rns:armature value=\"lots\"/>");
    let xml = robot(&format!("{}{}{}", link("a"), link("b"), joint("ja", "revolute", "a", "b", &extra)));
    assert!(matches!(fails(&xml, &["ja", "lots"]), ModelError::InvalidArmature { .. }));
}

#[test]
fn armature_of_another_namespace_is_ignored() {
    // Only the urn:rns-control:urdf element counts.
    let extra = format!("{LIMIT}<other:armature xmlns:other=\"urn:x\" value=\"5\"/>");
    let xml = robot(&format!("{}{}{}", link("a"), link("b"), joint("ja", "revolute", "a", "b", &extra)));
    assert_eq!(Model::from_urdf_str(&xml, FILE).unwrap().armature(), [0.0]);
}

#[test]
fn material_defined_nowhere_is_grey_with_a_note() {
    // As urdfdom (and so Pinocchio) reads it: a new material without colour; Talos's
    // talos_reduced_corrected.urdf uses `FlatBlack` this way.
    let vis = r#"<link name="painted"><visual><geometry><sphere radius="0.1"/></geometry><material name="nope"/></visual></link>"#;
    let xml = robot(&format!("{}{}{}", link("a"), vis, joint("j", "fixed", "a", "painted", "")));
    let m = Model::from_urdf_str(&xml, FILE).unwrap();
    assert_eq!(m.bodies()[0].visuals[0].rgba, [0.7, 0.7, 0.7, 1.0]);
    assert_eq!(m.notes().len(), 1, "{:?}", m.notes());
    assert!(
        m.notes()[0].contains("`nope` on link `painted`") && m.notes()[0].contains("default grey"),
        "{:?}",
        m.notes()
    );
}

#[test]
fn non_finite_number() {
    let extra = r#"<origin xyz="0 NaN 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>"#;
    let xml = robot(&format!("{}{}{}", link("a"), link("b"), joint("jn", "revolute", "a", "b", extra)));
    assert!(matches!(fails(&xml, &["jn", "origin"]), ModelError::NonFinite { .. }));
}

#[test]
fn set_armature_wrong_length_and_bad_value() {
    let xml = robot(&format!("{}{}{}", link("a"), link("b"), joint("jx", "revolute", "a", "b", LIMIT)));
    let mut m = Model::from_urdf_str(&xml, FILE).unwrap();
    let err = m.set_armature(&[0.1, 0.2]).unwrap_err();
    assert!(matches!(err, ModelError::ArmatureLength { expected: 1, got: 2, .. }));
    assert!(err.to_string().contains(FILE));
    let err = m.set_armature(&[f64::NAN]).unwrap_err();
    assert!(matches!(err, ModelError::ArmatureValue { .. }));
    assert!(err.to_string().contains("jx"));
    assert_eq!(m.armature(), [0.0]);
    m.set_armature(&[0.3]).unwrap();
    assert_eq!(m.armature(), [0.3]);
}

#[test]
fn visual_with_a_negative_radius() {
    let bad = r#"<link name="b"><visual><geometry><cylinder radius="-5" length="0.1"/></geometry></visual></link>"#;
    let xml = robot(&format!("{}{}{}", link("a"), bad, joint("j", "revolute", "a", "b", LIMIT)));
    let err = fails(&xml, &["link `b`", "must be finite and > 0"]);
    assert!(matches!(err, ModelError::InvalidGeometry { .. }), "{err:?}");
}
