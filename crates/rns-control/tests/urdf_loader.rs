//! The loader on the URDFs people really have, one small synthetic case per problem found in
//! example-robot-data (docs/model.md, "What the loader accepts"): point-mass links merged into a
//! body (Talos), rounding noise in inertias (iCub), mirrored meshes (Talos), `<texture/>`
//! without a file (iCub), joints that move no mass (Romeo), `<mimic>` joints and locking (Talos,
//! Romeo, Alex), frames added by hand (G1), and the element and line of every parse error.

use std::collections::BTreeMap;

use nalgebra::{DVector, Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use rns_control::{
    bias_terms, center_of_mass, forward_kinematics, mass_matrix, Configuration, Data, Geometry, LoadOptions, Model,
    ModelError, SolePolygon,
};

const FILE: &str = "wild.urdf";

fn robot(body: &str) -> String {
    format!("<?xml version=\"1.0\"?>\n<robot name=\"r\" xmlns:rns=\"urn:rns-control:urdf\">\n{body}\n</robot>")
}

/// A link of mass `m` with a diagonal inertia `i` (kg·m²) and its CoM at `com`.
fn link(name: &str, m: f64, i: f64, com: &str) -> String {
    format!(
        r#"<link name="{name}"><inertial><origin xyz="{com}"/><mass value="{m}"/><inertia ixx="{i}" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{i}"/></inertial></link>"#
    )
}

fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>{extra}</joint>"#)
}

const LIMIT: &str = r#"<limit lower="-2" upper="2" effort="10" velocity="5"/>"#;

fn load(xml: &str) -> Model {
    Model::from_urdf_str(xml, FILE).unwrap_or_else(|e| panic!("{e}"))
}

fn load_with(xml: &str, options: &LoadOptions) -> Result<Model, ModelError> {
    Model::from_urdf_str_with(xml, FILE, options)
}

/// The error of `xml` (default options); its message must name the file and every item.
fn refused(xml: &str, names: &[&str]) -> ModelError {
    refused_with(xml, &LoadOptions::default(), names)
}

fn refused_with(xml: &str, options: &LoadOptions, names: &[&str]) -> ModelError {
    let err = load_with(xml, options).expect_err("the URDF must be refused");
    let msg = err.to_string();
    assert!(msg.contains(FILE), "message does not name the file: {msg}");
    for n in names {
        assert!(msg.contains(n), "message does not name `{n}`: {msg}");
    }
    err
}

// ---------------------------------------------------------------------------------------------
// 1, 2: inertias.

#[test]
fn a_zero_inertia_point_mass_merged_into_a_proper_body_is_accepted_and_lumped() {
    // Talos's rgbd_optical_frame: 0.01 kg with a zero tensor, fixed to the head.
    let xml = robot(&format!(
        "{}{}{}{}{}",
        link("base", 5.0, 0.05, "0 0 0"),
        link("head", 1.0, 0.01, "0 0 0"),
        joint("neck", "revolute", "base", "head", &format!(r#"<origin xyz="0 0 0.3"/><axis xyz="0 0 1"/>{LIMIT}"#)),
        link("optical_frame", 0.01, 0.0, "0 0 0"),
        joint("optical", "fixed", "head", "optical_frame", r#"<origin xyz="0.1 0 0.05"/>"#),
    ));
    let m = load(&xml);
    let head = &m.bodies()[1];
    assert_eq!(head.name, "head");
    assert!((head.mass - 1.01).abs() < 1e-15);
    // Lumped about the merged CoM c = 0.01 · (0.1, 0, 0.05) / 1.01: each mass's parallel-axis term.
    let c = Vector3::new(0.1, 0.0, 0.05) * (0.01 / 1.01);
    assert!((head.com - c).norm() < 1e-15, "{}", head.com);
    let parallel = |m: f64, r: Vector3<f64>| (nalgebra::Matrix3::identity() * r.norm_squared() - r * r.transpose()) * m;
    let expected =
        nalgebra::Matrix3::identity() * 0.01 + parallel(1.0, -c) + parallel(0.01, Vector3::new(0.1, 0.0, 0.05) - c);
    assert!((head.inertia - expected).abs().max() < 1e-16, "{}", head.inertia - expected);
}

#[test]
fn rounding_noise_in_an_inertia_is_accepted_relative_to_mass_and_size() {
    // iCub's head: 1.34 kg, eigenvalues [2.4e-35, -2.4e-35, 0] (ixy = ±2.4e-35), CoM 0.11 m off
    // the link origin: a point mass with noise, on a joint it moves.
    let noisy = r#"<link name="head"><inertial><origin xyz="0.0185 -0.1108 6.78454e-18"/><mass value="1.33687"/><inertia ixx="0" ixy="2.41e-35" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>"#;
    let xml = robot(&format!(
        "{}{noisy}{}",
        link("base", 5.0, 0.05, "0 0 0"),
        joint("neck", "revolute", "base", "head", &format!(r#"<axis xyz="1 0 0"/>{LIMIT}"#)),
    ));
    let m = load(&xml);
    assert!((m.total_mass() - 6.33687).abs() < 1e-14);
    // Its merged tensor is singular (a point mass), but the joint moves it: accepted, with
    // M's joint entry m · d² (d = its distance from the x axis, 0.1108 m).
    let mut data = Data::new(&m);
    forward_kinematics(&m, &mut data, &Configuration::neutral(&m), &DVector::zeros(m.nv()));
    mass_matrix(&m, &mut data);
    let d2 = 0.1108f64.powi(2) + 6.78454e-18f64.powi(2);
    assert!((data.mass_matrix[(6, 6)] - 1.33687 * d2).abs() < 1e-15, "{}", data.mass_matrix[(6, 6)]);
}

#[test]
fn a_truly_indefinite_inertia_is_still_refused() {
    // Eigenvalue -1e-3 beside two of 1e-2 (a sign error, as romeo_laas_small.urdf's `body`).
    let bad = r#"<link name="bad"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="-0.001"/></inertial></link>"#;
    let xml = robot(&format!(
        "{}{bad}{}",
        link("base", 5.0, 0.05, "0 0 0"),
        joint("j", "revolute", "base", "bad", &format!(r#"<axis xyz="1 0 0"/>{LIMIT}"#)),
    ));
    let err = refused(&xml, &["link `bad`", "-0.001", "positive semi-definite"]);
    assert!(matches!(err, ModelError::InertiaNotPositiveDefinite { .. }), "{err:?}");
    // An off-diagonal term too large for the moments: eigenvalues 0.01 ± 0.02 and 0.01.
    let bad = bad.replace("ixy=\"0\"", "ixy=\"0.02\"").replace("izz=\"-0.001\"", "izz=\"0.01\"");
    let xml = robot(&format!(
        "{}{bad}{}",
        link("base", 5.0, 0.05, "0 0 0"),
        joint("j", "revolute", "base", "bad", &format!(r#"<axis xyz="1 0 0"/>{LIMIT}"#)),
    ));
    assert!(matches!(refused(&xml, &["link `bad`"]), ModelError::InertiaNotPositiveDefinite { .. }));
}

// ---------------------------------------------------------------------------------------------
// 3: mirrored meshes.

fn with_visual(geometry: &str) -> String {
    robot(&format!(
        r#"{}<link name="arm"><inertial><origin xyz="0 0 -0.1"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial><visual><geometry>{geometry}</geometry></visual></link>{}"#,
        link("base", 5.0, 0.05, "0 0 0"),
        joint("shoulder", "revolute", "base", "arm", &format!(r#"<axis xyz="0 1 0"/>{LIMIT}"#)),
    ))
}

#[test]
fn a_mirrored_mesh_is_accepted_and_sizes_must_stay_positive() {
    // Talos's arm_right_1_link: the left mesh with scale="1 -1 1".
    let m = load(&with_visual(r#"<mesh filename="arm_1.stl" scale="1 -1 1"/>"#));
    match &m.bodies()[1].visuals[0].geometry {
        Geometry::Mesh { scale, .. } => {
            assert_eq!(*scale, Vector3::new(1.0, -1.0, 1.0));
            assert!(scale.product() < 0.0, "a negative determinant: mirrored");
        }
        other => panic!("{other:?}"),
    }
    for (geometry, dims) in [
        (r#"<mesh filename="arm_1.stl" scale="1 0 1"/>"#, "[1.0, 0.0, 1.0]"),
        (r#"<mesh filename="arm_1.stl" scale="1 NaN 1"/>"#, "NaN"),
        (r#"<box size="0.1 -0.1 0.1"/>"#, "[0.1, -0.1, 0.1]"),
        (r#"<sphere radius="0"/>"#, "[0.0]"),
    ] {
        let err = refused(&with_visual(geometry), &["link `arm`", dims, "mesh scales finite and non-zero"]);
        assert!(matches!(err, ModelError::InvalidGeometry { .. }), "{err:?}");
    }
}

// ---------------------------------------------------------------------------------------------
// 4: textures and parse errors with element and line.

#[test]
fn textures_without_filename_are_ignored_with_a_note() {
    // iCub: 28 `<texture />` in materials; urdf-rs needs `filename`. Line 4 has the first.
    let xml = robot(&format!(
        "<material name=\"grey\">\n<texture />\n<color rgba=\"0.5 0.5 0.5 1\"/></material>\n{}{}{}",
        link("base", 5.0, 0.05, "0 0 0"),
        r#"<link name="arm"><visual><geometry><sphere radius="0.1"/></geometry><material name="metal"><texture/><color rgba="0 0 0 1"/></material></visual>
           <visual><geometry><sphere radius="0.1"/></geometry><material name="tex"><color rgba="1 1 1 1"/><texture filename="wood.png"/></material></visual></link>"#,
        joint("fix", "fixed", "base", "arm", ""),
    ));
    let m = load(&xml);
    assert_eq!(m.notes().len(), 1, "{:?}", m.notes());
    let note = &m.notes()[0];
    assert!(note.contains("2 <texture> elements without a `filename` were ignored (the first on line 4)"), "{note}");
    // The colours are read as before; a texture with a file is kept by the parser, unused.
    assert_eq!(m.bodies()[0].visuals[0].rgba, [0.0, 0.0, 0.0, 1.0]);
    assert_eq!(m.bodies()[0].visuals.len(), 2);
}

/// A URDF whose line `line` (from 1) holds `element`, every other line valid.
fn error_on_line(element: &str) -> String {
    robot(&format!(
        "{}\n{}\n{element}\n{}",
        link("base", 5.0, 0.05, "0 0 0"),
        link("arm", 1.0, 0.01, "0 0 -0.1"),
        joint("shoulder", "revolute", "base", "arm", &format!(r#"<axis xyz="0 1 0"/>{LIMIT}"#)),
    ))
}

#[test]
fn every_parse_error_names_the_file_the_line_and_the_element() {
    // (the element on line 5, what the message must say)
    let cases: [(&str, &[&str]); 14] = [
        (
            r#"<link name="hand"><visual><geometry><mesh/></geometry></visual></link>"#,
            &["<mesh> in link `hand`", "`filename`"],
        ),
        (
            r#"<link name="hand"><inertial><mass/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#,
            &["<mass> in link `hand`", "`value`", "kg"],
        ),
        (
            r#"<link name="hand"><inertial><mass value="heavy"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>"#,
            &["<mass> in link `hand`", "`value=\"heavy\"` is not a number"],
        ),
        (
            r#"<link name="hand"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0"/></inertial></link>"#,
            &["<inertia> in link `hand`", "`izz`"],
        ),
        (
            r#"<link name="hand"><inertial><mass value="1"/></inertial></link>"#,
            &["<inertial> in link `hand`", "has no <inertia>"],
        ),
        (
            r#"<link name="hand"><visual><origin xyz="0 0"/><geometry><sphere radius="1"/></geometry></visual></link>"#,
            &["<origin> in link `hand`", "not 3 numbers"],
        ),
        (
            r#"<link name="hand"><visual><geometry/></visual></link>"#,
            &["<geometry> in link `hand`", "holds no shape", "box (size)"],
        ),
        (
            r#"<link name="hand"><visual><geometry><cone radius="1"/></geometry></visual></link>"#,
            &["<cone> in link `hand`", "not a URDF shape"],
        ),
        (
            r#"<link name="hand"><collision><origin/><origin/><geometry><sphere radius="1"/></geometry></collision></link>"#,
            &["<origin> in link `hand`", "second <origin>", "at most one"],
        ),
        (
            r#"<link name="hand"><visual><geometry><box size="1 1 1"/></geometry><material name="m"><color rgba="1 1 1"/></material></visual></link>"#,
            &["<color> in link `hand`", "`rgba=\"1 1 1\"` is not 4 numbers"],
        ),
        (r#"<link><visual><geometry><box size="1 1 1"/></geometry></visual></link>"#, &["<link>", "has no `name`"]),
        (
            r#"<joint name="wrist" type="revolute"><parent link="arm"/></joint>"#,
            &["<joint name=\"wrist\">", "has no <child>"],
        ),
        (
            r#"<joint name="wrist" type="revolute"><parent link="arm"/><child link="x"/><limit lower="0" upper="1"/></joint>"#,
            &["<limit> in joint `wrist`", "`velocity`"],
        ),
        (
            r#"<joint name="wrist" type="revolute"><parent link="arm"/><child link="x"/><mimic multiplier="2"/></joint>"#,
            &["<mimic> in joint `wrist`", "`joint`"],
        ),
    ];
    for (element, expect) in cases {
        let err = refused(&error_on_line(element), expect);
        assert!(matches!(err, ModelError::Element { line: 5, .. }), "{element}: {err:?}");
        assert!(err.to_string().starts_with("wild.urdf:5: <"), "{err}");
    }
    // A syntax error: roxmltree's line and column.
    let err = refused(&error_on_line("<link name=\"hand\">"), &["not well-formed XML"]);
    assert!(matches!(err, ModelError::Parse { .. }), "{err:?}");
    assert!(err.to_string().starts_with("wild.urdf:"), "{err}");
    // The root must be <robot>.
    let err = refused("<?xml version=\"1.0\"?>\n<model name=\"m\"/>", &["wild.urdf:2: <model", "<robot>"]);
    assert!(matches!(err, ModelError::Element { line: 2, .. }), "{err:?}");
}

#[test]
fn an_error_only_urdf_rs_sees_is_traced_to_its_element() {
    // An entity from the DTD: roxmltree expands it, urdf-rs's XML reader does not. The check
    // passes (it sees `value="1"`), urdf-rs fails, and parsing each top-level element alone
    // finds the link that holds the reference.
    let xml = format!(
        "<?xml version=\"1.0\"?>\n<!DOCTYPE robot [<!ENTITY m \"1\">]>\n<robot name=\"r\">\n{}\n{}\n{}\n</robot>",
        link("base", 5.0, 0.05, "0 0 0"),
        link("arm", 1.0, 0.01, "0 0 -0.1").replace("value=\"1\"", "value=\"&m;\""),
        joint("shoulder", "revolute", "base", "arm", &format!(r#"<axis xyz="0 1 0"/>{LIMIT}"#)),
    );
    // (Should a later urdf-rs read entities, this case loads and needs another example.)
    let err = Model::from_urdf_str(&xml, FILE).expect_err("urdf-rs 0.9 does not expand DTD entities");
    assert!(matches!(err, ModelError::Element { line: 5, .. }), "{err:?}");
    let msg = err.to_string();
    assert!(msg.starts_with("wild.urdf:5: <link name=\"arm\">: the URDF parser (urdf-rs) refuses it"), "{msg}");
}

// ---------------------------------------------------------------------------------------------
// 5: joints that move no mass.

#[test]
fn a_joint_that_moves_no_mass_is_refused_naming_it_and_loads_when_locked() {
    // Romeo's fingers: massless links on revolute joints. And a point mass on the axis of its
    // joint (`spin`): the row of M is zero too.
    let xml = robot(&format!(
        "{}{}{}{}{}{}{}",
        link("base", 5.0, 0.05, "0 0 0"),
        link("hand", 1.0, 0.01, "0 0 -0.1"),
        joint("wrist", "revolute", "base", "hand", &format!(r#"<axis xyz="0 1 0"/>{LIMIT}"#)),
        link("finger", 0.0, 0.0, "0 0 0"),
        joint(
            "finger_1",
            "revolute",
            "hand",
            "finger",
            &format!(r#"<origin xyz="0.05 0 0"/><axis xyz="0 1 0"/>{LIMIT}"#)
        ),
        link("bead", 0.2, 0.0, "0 0 0.03"),
        joint("spin", "continuous", "hand", "bead", r#"<origin xyz="0 0 -0.2"/><axis xyz="0 0 1"/>"#),
    ));
    let err = refused(&xml, &["joints finger_1, spin moving no mass", "locked_joints"]);
    let ModelError::MasslessJoints { tolerance, .. } = err else { panic!("{err:?}") };
    // 1e-11 · m_total · L², L = 0.2 m (the bead's frame, the farthest from the base).
    assert!((tolerance - 1e-11 * 6.2 * 0.2f64.powi(2)).abs() < 1e-20, "{tolerance}");
    let options = LoadOptions { locked_joints: vec!["finger_1".into(), "spin".into()], ..LoadOptions::default() };
    let m = load_with(&xml, &options).unwrap();
    assert_eq!(m.joint_names(), ["wrist"]);
    assert_eq!(m.locked_joints(), [("finger_1".to_string(), 0.0), ("spin".to_string(), 0.0)]);
    // An armature gives the joint inertia of its own: accepted.
    let xml = xml.replace(r#"<axis xyz="0 0 1"/>"#, r#"<axis xyz="0 0 1"/><rns:armature value="1e-4"/>"#);
    let err = refused(&xml, &["joint finger_1 moving no mass", "lock it"]);
    assert!(!err.to_string().contains("spin"), "{err}");
}

#[test]
fn a_robot_without_mass_is_refused() {
    let xml = robot(&format!(
        "{}{}{}",
        link("base", 0.0, 0.0, "0 0 0"),
        link("arm", 0.0, 0.0, "0 0 -0.1"),
        joint("shoulder", "revolute", "base", "arm", &format!(r#"<axis xyz="0 1 0"/>{LIMIT}"#)),
    ));
    assert!(matches!(refused(&xml, &["total mass of 0 kg"]), ModelError::NoMass { .. }));
    // Without joints too: the base block of M is zero.
    let xml = robot(&link("base", 0.0, 0.0, "0 0 0"));
    assert!(matches!(refused(&xml, &["total mass of 0 kg"]), ModelError::NoMass { .. }));
}

#[test]
fn a_point_mass_off_its_axis_moves_mass() {
    // The same bead 3 cm off the spin axis: M's entry 0.2 · 0.03² is far above the tolerance.
    let xml = robot(&format!(
        "{}{}{}",
        link("base", 5.0, 0.05, "0 0 0"),
        link("bead", 0.2, 0.0, "0.03 0 0"),
        joint("spin", "continuous", "base", "bead", r#"<origin xyz="0 0 -0.2"/><axis xyz="0 0 1"/>"#),
    ));
    assert_eq!(load(&xml).n_joints(), 1);
}

// ---------------------------------------------------------------------------------------------
// 6: locking and mimic joints.

/// A chain base → j1 → l1 → `j2` → l2 (+ a fixed tool frame with a visual and a collision box)
/// → j3 → l3, with `j2` written as given (its type, origin, axis and extra elements).
fn chain(j2_kind: &str, j2_inner: &str) -> String {
    robot(&format!(
        r#"{}{}{}
        <link name="l2"><inertial><origin xyz="0.02 0.01 -0.12" rpy="0.2 0.1 0"/><mass value="0.8"/><inertia ixx="0.004" ixy="0.0002" ixz="0" iyy="0.005" iyz="0.0001" izz="0.002"/></inertial>
          <visual><origin xyz="0 0 -0.1"/><geometry><cylinder radius="0.02" length="0.2"/></geometry></visual>
          <collision><origin xyz="0 0.01 -0.1"/><geometry><box size="0.04 0.04 0.2"/></geometry></collision></link>
        <joint name="j2" type="{j2_kind}"><parent link="l1"/><child link="l2"/>{j2_inner}</joint>
        {}{}{}{}"#,
        link("base", 4.0, 0.04, "0 0 0.05"),
        link("l1", 1.0, 0.003, "0 0.02 -0.1"),
        joint(
            "j1",
            "revolute",
            "base",
            "l1",
            &format!(r#"<origin xyz="0 -0.1 0" rpy="0 0 0.2"/><axis xyz="1 0 0"/>{LIMIT}"#)
        ),
        link("tool", 0.1, 0.0001, "0 0 0.01"),
        joint("tool_fix", "fixed", "l2", "tool", r#"<origin xyz="0 0 -0.2" rpy="0 0.3 0"/>"#),
        link("l3", 0.5, 0.001, "0.01 0 -0.05"),
        joint("j3", "revolute", "tool", "l3", &format!(r#"<origin xyz="0 0 -0.05"/><axis xyz="0 1 0"/>{LIMIT}"#)),
    ))
}

const J2_ORIGIN: (Vector3<f64>, [f64; 3]) = (Vector3::new(0.01, 0.0, -0.25), [0.1, -0.2, 0.3]);

fn j2_origin() -> Isometry3<f64> {
    let (t, [r, p, y]) = J2_ORIGIN;
    Isometry3::from_parts(Translation3::from(t), UnitQuaternion::from_euler_angles(r, p, y))
}

fn origin_element(pose: &Isometry3<f64>) -> String {
    let t = pose.translation.vector;
    let (r, p, y) = pose.rotation.euler_angles();
    format!(r#"<origin xyz="{} {} {}" rpy="{r} {p} {y}"/>"#, t.x, t.y, t.z)
}

/// The two models agree at a few states: M, C + G, CoM, every frame pose, visuals and boxes.
fn assert_same_dynamics(a: &Model, b: &Model) {
    assert_eq!(a.joint_names(), b.joint_names());
    assert_eq!(a.frames().len(), b.frames().len());
    assert_eq!(a.total_mass(), b.total_mass());
    let (mut da, mut db) = (Data::new(a), Data::new(b));
    for (s, angles) in [[0.0, 0.0], [0.7, -1.2], [-1.5, 0.4]].iter().enumerate() {
        let mut q = Configuration::neutral(a);
        q.base = Isometry3::from_parts(
            Translation3::new(0.1, -0.2, 0.9),
            UnitQuaternion::from_euler_angles(0.1 * s as f64, -0.2, 0.3),
        );
        q.joints.copy_from_slice(angles);
        let v = DVector::from_fn(a.nv(), |i, _| 0.3 * (i as f64 + 1.0) * if i % 2 == 0 { 1.0 } else { -1.0 });
        for (m, d) in [(a, &mut da), (b, &mut db)] {
            forward_kinematics(m, d, &q, &v);
            mass_matrix(m, d);
            bias_terms(m, d);
            center_of_mass(m, d);
        }
        let rel = |x: f64, scale: f64| x / scale.max(1e-300);
        let m_scale = db.mass_matrix.amax();
        assert!(rel((&da.mass_matrix - &db.mass_matrix).amax(), m_scale) < 1e-13, "M differs at state {s}");
        let (ga, gb) = (&da.bias_velocity + &da.bias_gravity, &db.bias_velocity + &db.bias_gravity);
        assert!(rel((&ga - &gb).amax(), gb.amax()) < 1e-13, "C + G differs at state {s}: {}", (&ga - &gb).amax());
        assert!((da.com - db.com).norm() < 1e-14, "CoM differs at state {s}");
        for (k, (pa, pb)) in da.frame_pose.iter().zip(&db.frame_pose).enumerate() {
            let dt = (pa.translation.vector - pb.translation.vector).norm();
            let dr = pa.rotation.angle_to(&pb.rotation);
            assert!(dt < 1e-14 && dr < 1e-14, "frame {} differs at state {s}: {dt} m, {dr} rad", a.frames()[k].name);
        }
    }
    for (ba, bb) in a.bodies().iter().zip(b.bodies()) {
        for (va, vb) in ba.visuals.iter().zip(&bb.visuals) {
            assert!((va.origin.to_homogeneous() - vb.origin.to_homogeneous()).amax() < 1e-15);
        }
    }
    for (ca, cb) in a.collision_boxes().iter().zip(b.collision_boxes()) {
        assert_eq!(ca.frame, cb.frame);
        assert!(
            (a.frame(ca.frame).placement.to_homogeneous() - b.frame(cb.frame).placement.to_homogeneous()).amax()
                < 1e-15
        );
    }
}

#[test]
fn a_locked_revolute_joint_is_the_fixed_joint_at_that_angle() {
    let angle = 0.7;
    let axis = Unit::new_normalize(Vector3::new(0.0, 0.6, 0.8));
    let revolute = format!(
        r#"{}<axis xyz="0 0.6 0.8"/><limit lower="-1" upper="1" effort="5" velocity="3"/>"#,
        origin_element(&j2_origin())
    );
    let options = LoadOptions {
        locked_joints: vec!["j2".into()],
        reference_angles: BTreeMap::from([("j2".to_string(), angle), ("j1".to_string(), 0.3)]),
        ..LoadOptions::default()
    };
    let locked = load_with(&chain("revolute", &revolute), &options).unwrap();
    assert_eq!(locked.joint_names(), ["j1", "j3"]);
    assert_eq!(locked.locked_joints(), [("j2".to_string(), angle)]);
    assert!(locked.notes().is_empty(), "{:?}", locked.notes());
    // The reduced model by hand: j2 fixed at origin · Rot(axis, 0.7), as rpy/xyz.
    let at =
        j2_origin() * Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&axis, angle));
    let by_hand = load(&chain("fixed", &origin_element(&at)));
    assert_same_dynamics(&locked, &by_hand);
}

#[test]
fn a_locked_prismatic_joint_is_the_fixed_joint_at_that_offset() {
    let d = -0.04;
    let prismatic = format!(
        r#"{}<axis xyz="0 3 4"/><limit lower="-0.05" upper="0.05" effort="5" velocity="3"/>"#,
        origin_element(&j2_origin())
    );
    let options = LoadOptions {
        locked_joints: vec!["j2".into()],
        reference_angles: BTreeMap::from([("j2".to_string(), d)]),
        ..LoadOptions::default()
    };
    let locked = load_with(&chain("prismatic", &prismatic), &options).unwrap();
    let at = j2_origin() * Translation3::from(Vector3::new(0.0, 0.6, 0.8) * d);
    assert_same_dynamics(&locked, &load(&chain("fixed", &origin_element(&at))));
    // Not named in reference_angles: held at 0, the joint's origin.
    let options = LoadOptions { locked_joints: vec!["j2".into()], ..LoadOptions::default() };
    let at_zero = load_with(&chain("prismatic", &prismatic), &options).unwrap();
    assert_eq!(at_zero.locked_joints(), [("j2".to_string(), 0.0)]);
    assert_same_dynamics(&at_zero, &load(&chain("fixed", &origin_element(&j2_origin()))));
}

#[test]
fn a_mimic_joint_is_locked_at_multiplier_times_its_leader_plus_offset() {
    // j2 follows j1: q2 = -2 q1 + 0.1. With j1 at 0.3 in the reference angles (the posture),
    // j2 is locked at -0.5 and j1 stays a DOF.
    let axis = Unit::new_normalize(Vector3::new(0.0, 0.6, 0.8));
    let mimic = format!(
        r#"{}<axis xyz="0 0.6 0.8"/><limit lower="-1" upper="1" effort="5" velocity="3"/><mimic joint="j1" multiplier="-2" offset="0.1"/>"#,
        origin_element(&j2_origin())
    );
    let xml = chain("revolute", &mimic);
    let options = LoadOptions { reference_angles: BTreeMap::from([("j1".to_string(), 0.3)]), ..LoadOptions::default() };
    let m = load_with(&xml, &options).unwrap();
    assert_eq!(m.joint_names(), ["j1", "j3"]);
    let (name, a) = &m.locked_joints()[0];
    assert_eq!(name, "j2");
    assert!((a - (-0.5)).abs() < 1e-15, "{a}");
    assert_eq!(m.notes().len(), 1, "{:?}", m.notes());
    assert!(
        m.notes()[0].contains("1 <mimic> joint is locked") && m.notes()[0].contains("j2 = -0.5"),
        "{:?}",
        m.notes()
    );
    let at = j2_origin() * Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&axis, *a));
    assert_same_dynamics(&m, &load(&chain("fixed", &origin_element(&at))));

    // Default options (from_urdf_str): the leader at 0, so j2 at the offset 0.1.
    let m = load(&xml);
    assert_eq!(m.locked_joints(), [("j2".to_string(), 0.1)]);

    // The leader locked too: the mimic takes the leader's locked angle.
    let options = LoadOptions {
        locked_joints: vec!["j1".into()],
        reference_angles: BTreeMap::from([("j1".to_string(), -0.2)]),
        ..LoadOptions::default()
    };
    let m = load_with(&xml, &options).unwrap();
    assert_eq!(m.joint_names(), ["j3"]);
    assert_eq!(m.locked_joints(), [("j1".to_string(), -0.2), ("j2".to_string(), 0.5)]);

    // An angle given for the mimic joint itself wins over its coupling.
    let options =
        LoadOptions { reference_angles: BTreeMap::from([("j2".to_string(), 0.25)]), ..LoadOptions::default() };
    assert_eq!(load_with(&xml, &options).unwrap().locked_joints(), [("j2".to_string(), 0.25)]);

    // lock_mimic_joints off: j2 is a DOF of its own, and a note says the coupling is ignored.
    let options = LoadOptions { lock_mimic_joints: false, ..LoadOptions::default() };
    let m = load_with(&xml, &options).unwrap();
    assert_eq!(m.joint_names(), ["j1", "j2", "j3"]);
    assert!(m.notes()[0].contains("couplings of j2 are ignored"), "{:?}", m.notes());
}

#[test]
fn a_mimic_joint_whose_leader_is_not_in_the_urdf_is_locked_with_a_note() {
    // Alex's Psyonic hands: `<mimic joint="index_q1">`, a joint the file does not have.
    let mimic = r#"<axis xyz="1 0 0"/><limit lower="0" upper="2" effort="5" velocity="3"/><mimic joint="index_q1" multiplier="1.05851325" offset="0.72349796"/>"#;
    let xml = chain("revolute", mimic);
    let m = load(&xml);
    assert_eq!(m.locked_joints(), [("j2".to_string(), 0.72349796)]);
    assert!(m.notes().iter().any(|n| n.contains("index_q1 are no joints of this URDF")), "{:?}", m.notes());
    // Its reference angle may be given, although it is no joint.
    let options =
        LoadOptions { reference_angles: BTreeMap::from([("index_q1".to_string(), 1.0)]), ..LoadOptions::default() };
    let (_, a) = load_with(&xml, &options).unwrap().locked_joints()[0].clone();
    assert!((a - (1.05851325 + 0.72349796)).abs() < 1e-15, "{a}");
}

#[test]
fn bad_lock_options_are_refused_naming_the_joint() {
    let revolute = r#"<axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="5" velocity="3"/>"#;
    let xml = chain("revolute", revolute);
    let lock = |names: &[&str], angles: &[(&str, f64)]| LoadOptions {
        locked_joints: names.iter().map(|s| s.to_string()).collect(),
        reference_angles: angles.iter().map(|(n, a)| (n.to_string(), *a)).collect(),
        ..LoadOptions::default()
    };
    let e = refused_with(&xml, &lock(&["j9"], &[]), &["locked joint `j9`", "is no joint of the URDF"]);
    assert!(matches!(e, ModelError::LockedJoint { .. }), "{e:?}");
    let e = refused_with(&xml, &lock(&["tool_fix"], &[]), &["locked joint `tool_fix`", "is a fixed joint"]);
    assert!(matches!(e, ModelError::LockedJoint { .. }), "{e:?}");
    let e =
        refused_with(&xml, &lock(&["j2"], &[("j2", 1.5)]), &["locked joint `j2`", "1.5", "outside its limits [-1, 1]"]);
    assert!(matches!(e, ModelError::LockedJoint { .. }), "{e:?}");
    let e = refused_with(&xml, &lock(&[], &[("jx", 0.1)]), &["`jx`", "names no joint of the URDF"]);
    assert!(matches!(e, ModelError::ReferenceAngle { .. }), "{e:?}");
    let e = refused_with(&xml, &lock(&[], &[("tool_fix", 0.1)]), &["`tool_fix`", "fixed joint"]);
    assert!(matches!(e, ModelError::ReferenceAngle { .. }), "{e:?}");
    let e = refused_with(&xml, &lock(&["j2"], &[("j2", f64::NAN)]), &["`j2`", "not finite"]);
    assert!(matches!(e, ModelError::ReferenceAngle { .. }), "{e:?}");
    // Two mimic joints that follow each other.
    let xml = robot(&format!(
        "{}{}{}{}{}",
        link("base", 4.0, 0.04, "0 0 0"),
        link("a", 1.0, 0.01, "0 0 -0.1"),
        link("b", 1.0, 0.01, "0 0 -0.1"),
        joint("ja", "revolute", "base", "a", &format!(r#"<axis xyz="1 0 0"/>{LIMIT}<mimic joint="jb"/>"#)),
        joint("jb", "revolute", "base", "b", &format!(r#"<axis xyz="1 0 0"/>{LIMIT}<mimic joint="ja"/>"#)),
    ));
    let e = refused(&xml, &["ja, jb", "circle"]);
    assert!(matches!(e, ModelError::MimicCycle { .. }), "{e:?}");
}

// ---------------------------------------------------------------------------------------------
// 7: frames added by hand.

#[test]
fn a_frame_added_below_an_ankle_is_a_sole_frame() {
    // G1: the sole 0.03 m below left_ankle_roll_link, which the URDF has no link for.
    let xml = robot(&format!(
        "{}{}{}",
        link("pelvis", 4.0, 0.04, "0 0 0"),
        link("left_ankle_roll_link", 0.6, 0.001, "0.02 0 -0.02"),
        joint(
            "left_ankle",
            "revolute",
            "pelvis",
            "left_ankle_roll_link",
            &format!(r#"<origin xyz="0 0.1 -0.7"/><axis xyz="1 0 0"/>{LIMIT}"#)
        ),
    ));
    let mut m = load(&xml);
    let ankle = m.frame_id("left_ankle_roll_link").unwrap();
    let below = Isometry3::translation(0.0, 0.0, -0.03);
    let sole = m.add_frame("left_sole", ankle, below).unwrap();
    assert_eq!(sole.index(), 2);
    assert_eq!(m.frame_id("left_sole"), Some(sole));
    assert_eq!(m.frame(sole).body, m.frame(ankle).body);
    let mut data = Data::new(&m);
    let mut q = Configuration::neutral(&m);
    q.joints[0] = 0.4;
    forward_kinematics(&m, &mut data, &q, &DVector::zeros(m.nv()));
    let expected = data.frame_pose[ankle.index()] * below;
    assert!((data.frame_pose[sole.index()].to_homogeneous() - expected.to_homogeneous()).amax() < 1e-15);
    // Its support polygon comes from given vertices (the URDF has no sole box).
    let polygon = SolePolygon::from_vertices(&[[-0.05, -0.03], [0.12, -0.03], [0.12, 0.03], [-0.05, 0.03]]).unwrap();
    assert_eq!(polygon.vertices().len(), 4);

    // Names are unique, the parent must be a frame of this model, the placement finite.
    let e = m.add_frame("left_sole", ankle, below).unwrap_err();
    assert!(matches!(e, ModelError::AddFrame { .. }) && e.to_string().contains("exists already"), "{e}");
    let e = m.add_frame("pelvis", ankle, below).unwrap_err();
    assert!(e.to_string().contains("`pelvis`") && e.to_string().contains("exists already"), "{e}");
    let e = m.add_frame("", ankle, below).unwrap_err();
    assert!(e.to_string().contains("non-empty"), "{e}");
    let mut other = load(&chain("fixed", ""));
    let far = other.frame_id("l3").unwrap();
    let e = m.add_frame("x", far, below).unwrap_err();
    assert!(e.to_string().contains("is not a frame of this model"), "{e}");
    let e = m.add_frame("x", ankle, Isometry3::translation(f64::NAN, 0.0, 0.0)).unwrap_err();
    assert!(e.to_string().contains("not finite"), "{e}");
    assert_eq!(m.frames().len(), 3);
    // On a frame that is itself on a merged link: placements compose.
    let tool = other.frame_id("tool").unwrap();
    let tip = other.add_frame("tip", tool, below).unwrap();
    assert_eq!(other.frame(tip).body, other.frame(tool).body);
    let composed = other.frame(tool).placement * below;
    assert!((other.frame(tip).placement.to_homogeneous() - composed.to_homogeneous()).amax() < 1e-16);
}

// ---------------------------------------------------------------------------------------------
// HOAP-2 is taken as written.

#[test]
fn hoap2_has_no_notes_and_no_locked_joints() {
    let m = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/hoap2.urdf")).unwrap();
    assert!(m.notes().is_empty(), "{:?}", m.notes());
    assert!(m.locked_joints().is_empty());
    assert_eq!(m.n_joints(), 20);
}
