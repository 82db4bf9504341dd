//! The actuator limits a model reads from the URDF `<limit effort velocity>`: the values as
//! written, "none" (infinite) where the URDF gives none, and a clear error for a negative one.

use rns_control::{Model, ModelError};

const FILE: &str = "limits.urdf";

fn two_links(limit: &str, kind: &str) -> String {
    let link = |n: &str| {
        format!(
            r#"<link name="{n}"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>"#
        )
    };
    format!(
        r#"<?xml version="1.0"?><robot name="r">{}{}<joint name="j" type="{kind}"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>{limit}</joint></robot>"#,
        link("a"),
        link("b")
    )
}

#[test]
fn hoap2_has_ten_newton_metres_and_six_radians_per_second_on_every_joint() {
    let m = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/hoap2.urdf")).unwrap();
    assert_eq!(m.effort_limits().len(), 20);
    assert_eq!(m.velocity_limits().len(), 20);
    assert!(m.effort_limits().iter().all(|&e| e == 10.0), "{:?}", m.effort_limits());
    assert!(m.velocity_limits().iter().all(|&v| v == 6.0), "{:?}", m.velocity_limits());
}

#[test]
fn values_as_written_and_none_where_none_is_given() {
    let m = Model::from_urdf_str(
        &two_links(r#"<limit lower="-1" upper="1" effort="2.5" velocity="3"/>"#, "revolute"),
        FILE,
    )
    .unwrap();
    assert_eq!((m.effort_limits()[0], m.velocity_limits()[0]), (2.5, 3.0));
    // urdf-rs reads an absent effort as 0: no limit.
    let m =
        Model::from_urdf_str(&two_links(r#"<limit lower="-1" upper="1" velocity="3"/>"#, "revolute"), FILE).unwrap();
    assert_eq!((m.effort_limits()[0], m.velocity_limits()[0]), (f64::INFINITY, 3.0));
    // A continuous joint without <limit>: neither.
    let m = Model::from_urdf_str(&two_links("", "continuous"), FILE).unwrap();
    assert_eq!((m.effort_limits()[0], m.velocity_limits()[0]), (f64::INFINITY, f64::INFINITY));
}

#[test]
fn a_negative_limit_is_refused_with_the_joint_and_the_value() {
    let e =
        Model::from_urdf_str(&two_links(r#"<limit lower="-1" upper="1" effort="-2" velocity="3"/>"#, "revolute"), FILE)
            .unwrap_err();
    assert!(matches!(e, ModelError::InvalidActuatorLimit { what: "effort", .. }), "{e:?}");
    let msg = e.to_string();
    assert!(msg.contains(FILE) && msg.contains("`j`") && msg.contains("effort=\"-2\""), "{msg}");
    let e =
        Model::from_urdf_str(&two_links(r#"<limit lower="-1" upper="1" effort="2" velocity="-3"/>"#, "revolute"), FILE)
            .unwrap_err();
    assert!(e.to_string().contains("velocity=\"-3\""), "{e}");
}
