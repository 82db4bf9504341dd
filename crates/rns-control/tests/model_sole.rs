//! Sole collision boxes and support polygons: HOAP-2's numbers (98 × 63 mm, centre 9 mm ahead of
//! the ankle axis, sole plane = the `RLEGEE`/`LLEGEE` origin), left/right mirror symmetry, and the
//! errors for boxes that cannot give a polygon.

use nalgebra::Vector2;
use rns_control::{Model, ModelError};

use crate::model_support;

/// The polygon of the issue: x ∈ [−0.040, 0.058] m, y ∈ ±0.0315 m, counter-clockwise from the
/// back-right corner.
const HOAP2_SOLE: [[f64; 2]; 4] = [[-0.040, -0.0315], [0.058, -0.0315], [0.058, 0.0315], [-0.040, 0.0315]];

/// Vertices equal up to a cyclic shift (a polygon has no preferred first vertex).
fn same_polygon(got: &[Vector2<f64>], want: &[[f64; 2]], tol: f64) -> bool {
    let n = want.len();
    got.len() == n
        && (0..n).any(|s| (0..n).all(|i| (got[(s + i) % n] - Vector2::new(want[i][0], want[i][1])).amax() <= tol))
}

#[test]
fn hoap2_soles_are_the_reference_foot_box() {
    let model = model_support::hoap2();
    let boxes = model.collision_boxes();
    assert_eq!(boxes.len(), 2, "one collision box per sole: {boxes:?}");
    for (b, link) in boxes.iter().zip(["RLEGEE", "LLEGEE"]) {
        assert_eq!(b.link, link);
        assert_eq!(b.frame, model.frame_id(link).unwrap());
        // The reference box (0.01, 0.063, 0.098) turned 90° about y, centred 9 mm ahead and 5 mm up.
        assert_eq!(b.size, nalgebra::Vector3::new(0.01, 0.063, 0.098));
        assert!((b.origin.translation.vector - nalgebra::Vector3::new(0.009, 0.0, 0.005)).norm() < 1e-15);
    }
    for link in ["RLEGEE", "LLEGEE"] {
        let poly = model.sole_polygon(model.frame_id(link).unwrap()).unwrap();
        assert!(same_polygon(poly.vertices(), &HOAP2_SOLE, 1e-9), "{link}: {:?}", poly.vertices());
        let v = poly.vertices();
        let area: f64 = 0.5 * (0..v.len()).map(|i| v[i].perp(&v[(i + 1) % v.len()])).sum::<f64>();
        assert!((area - 0.098 * 0.063).abs() < 1e-12, "{link}: counter-clockwise area {area}");
        assert!((poly.inradius() - 0.0315).abs() < 1e-9);
        // The ankle axis (frame origin) is inside, 40 mm from the heel and 31.5 mm from the sides.
        assert!((poly.signed_distance(&Vector2::zeros()) - 0.0315).abs() < 1e-9);
    }
}

#[test]
fn left_sole_mirrors_the_right_one() {
    let model = model_support::hoap2();
    let right = model.sole_polygon(model.frame_id("RLEGEE").unwrap()).unwrap();
    let left = model.sole_polygon(model.frame_id("LLEGEE").unwrap()).unwrap();
    // Mirror y → −y reverses the orientation: reverse the order to compare counter-clockwise lists.
    let mirrored: Vec<[f64; 2]> = right.vertices().iter().rev().map(|p| [p.x, -p.y]).collect();
    assert!(same_polygon(left.vertices(), &mirrored, 1e-12), "{:?} vs {mirrored:?}", left.vertices());
}

fn robot_with_sole(collision: &str) -> String {
    format!(
        r#"<?xml version="1.0"?><robot name="r">
        <link name="base"><inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
        <link name="sole">{collision}</link>
        <joint name="fix" type="fixed"><parent link="base"/><child link="sole"/><origin xyz="0 0 -0.3"/></joint>
        </robot>"#
    )
}

fn sole_error(collision: &str) -> String {
    let xml = robot_with_sole(collision);
    let err = match Model::from_urdf_str(&xml, "feet.urdf") {
        Err(e) => e,
        Ok(m) => m.sole_polygon(m.frame_id("sole").unwrap()).expect_err("the sole must be refused"),
    };
    let msg = err.to_string();
    assert!(msg.contains("feet.urdf") && msg.contains("`sole`"), "names the file and the link: {msg}");
    msg
}

#[test]
fn a_box_on_a_merged_fixed_link_gives_its_polygon() {
    // The sole link hangs from the base by a fixed joint (merged into body 0) and the box is
    // axis-aligned this time: bottom face at z = 0, 0.1 × 0.06 centred at (0.01, 0.002).
    let xml = robot_with_sole(
        r#"<collision><origin xyz="0.01 0.002 0.01"/><geometry><box size="0.1 0.06 0.02"/></geometry></collision>
           <collision><geometry><sphere radius="0.05"/></geometry></collision>"#,
    );
    let m = Model::from_urdf_str(&xml, "feet.urdf").unwrap();
    assert_eq!(m.collision_boxes().len(), 1, "spheres are not read");
    let p = m.sole_polygon(m.frame_id("sole").unwrap()).unwrap();
    assert!(
        same_polygon(p.vertices(), &[[-0.04, -0.028], [0.06, -0.028], [0.06, 0.032], [-0.04, 0.032]], 1e-12),
        "{:?}",
        p.vertices()
    );
}

#[test]
fn bad_boxes_are_errors_naming_file_and_link() {
    let msg = sole_error(r#"<collision><geometry><box size="0.1 0 0.01"/></geometry></collision>"#);
    assert!(msg.contains("collision box of size [0.1, 0.0, 0.01]") && msg.contains("> 0"), "{msg}");
    let msg = sole_error(r#"<collision><geometry><box size="0.1 -0.06 0.01"/></geometry></collision>"#);
    assert!(msg.contains("finite and > 0"), "{msg}");
    let msg =
        sole_error(r#"<collision><origin xyz="0 nan 0"/><geometry><box size="0.1 0.06 0.01"/></geometry></collision>"#);
    assert!(msg.contains("collision origin") && msg.contains("not a finite number"), "{msg}");
    // Centred on the sole plane: half of it below the floor.
    let msg = sole_error(r#"<collision><geometry><box size="0.1 0.06 0.01"/></geometry></collision>"#);
    assert!(msg.contains("does not rest on the sole plane") && msg.contains("z = -0.005"), "{msg}");
    // Tilted 0.1 rad about x, floating above the plane.
    let msg = sole_error(
        r#"<collision><origin xyz="0 0 0.03" rpy="0.1 0 0"/><geometry><box size="0.1 0.06 0.01"/></geometry></collision>"#,
    );
    assert!(msg.contains("does not rest") && msg.contains("lowest point is at z = 0.02"), "{msg}");
    // Tilted 0.1 rad about x and lowered until its lowest edge touches the plane.
    let tilt = 0.1f64;
    let xml = format!(
        r#"<collision><origin xyz="0 0 {}" rpy="{tilt} 0 0"/><geometry><box size="0.1 0.06 0.01"/></geometry></collision>"#,
        0.5 * 0.06 * tilt.sin() + 0.5 * 0.01 * tilt.cos()
    );
    let msg = sole_error(&xml);
    assert!(msg.contains("tilted") && msg.contains("2 corner(s)"), "{msg}");
    let msg = sole_error("");
    assert!(msg.contains("has no <collision> box"), "{msg}");
}

#[test]
fn error_variants() {
    let xml = robot_with_sole(r#"<collision><geometry><box size="0.1 0 0.01"/></geometry></collision>"#);
    assert!(matches!(Model::from_urdf_str(&xml, "f.urdf"), Err(ModelError::InvalidCollisionBox { .. })));
    let m = Model::from_urdf_str(&robot_with_sole(""), "f.urdf").unwrap();
    assert!(matches!(m.sole_polygon(m.frame_id("sole").unwrap()), Err(ModelError::SolePolygon { .. })));
}
