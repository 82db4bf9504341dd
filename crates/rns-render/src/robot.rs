//! Robot adapter: model visuals + body poses → scene instances.

use nalgebra::Isometry3;
use rns_control::{Geometry, Model};

use super::{Instance, Shape};

/// Appends one [`Instance`] per visual of every body, posed at `body_poses[i] * visual.origin`
/// (world), with the visual's URDF colour.
///
/// `body_poses` is `rns_control::Data::body_pose` after `forward_kinematics` (or the plant's
/// body poses), one per `model.bodies()` entry; extra bodies on either side are ignored.
/// Capsules become a cylinder plus two end spheres. A mesh visual becomes a [`Shape::Mesh`]
/// naming the visual, drawn by a renderer that loaded the model's meshes
/// ([`crate::Renderer::with_robot`]); the others leave it out and say so in
/// [`crate::Renderer::warnings`]. `out` is not cleared, so a caller can add the robot to a
/// scene that already holds the wall.
pub fn robot_instances(model: &Model, body_poses: &[Isometry3<f64>], out: &mut Vec<Instance>) {
    for (b, (body, pose)) in model.bodies().iter().zip(body_poses).enumerate() {
        for (v, visual) in body.visuals.iter().enumerate() {
            let world: Isometry3<f32> = (pose * visual.origin).cast();
            let color = visual.rgba;
            match &visual.geometry {
                Geometry::Box { size } => {
                    out.push(Instance { shape: Shape::Box { half_extents: (size * 0.5).cast() }, pose: world, color })
                }
                Geometry::Cylinder { radius, length } => out.push(Instance {
                    shape: Shape::Cylinder { radius: *radius as f32, half_length: (0.5 * length) as f32 },
                    pose: world,
                    color,
                }),
                Geometry::Capsule { radius, length } => {
                    let (r, h) = (*radius as f32, (0.5 * length) as f32);
                    out.push(Instance { shape: Shape::Cylinder { radius: r, half_length: h }, pose: world, color });
                    for end in [-h, h] {
                        out.push(Instance {
                            shape: Shape::Sphere { radius: r },
                            pose: world * Isometry3::translation(0.0, 0.0, end),
                            color,
                        });
                    }
                }
                Geometry::Sphere { radius } => {
                    out.push(Instance { shape: Shape::Sphere { radius: *radius as f32 }, pose: world, color })
                }
                Geometry::Mesh { .. } => {
                    out.push(Instance { shape: Shape::Mesh { body: b, visual: v }, pose: world, color })
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use nalgebra::{DVector, Translation3, UnitQuaternion};
    use rns_control::{forward_kinematics, Configuration, Data};

    fn z_axis(p: &Isometry3<f32>) -> Vector3<f32> {
        p.rotation * Vector3::z()
    }

    fn hoap2() -> Model {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/hoap2.urdf");
        Model::from_urdf_file(path).expect("assets/hoap2.urdf loads")
    }

    #[test]
    fn every_primitive_visual_becomes_an_instance_at_its_world_pose() {
        let model = hoap2();
        let mut data = Data::new(&model);
        let q = Configuration::neutral(&model);
        forward_kinematics(&model, &mut data, &q, &DVector::zeros(model.nv()));
        let mut out = Vec::new();
        robot_instances(&model, &data.body_pose, &mut out);
        let expected: usize = model
            .bodies()
            .iter()
            .flat_map(|b| &b.visuals)
            .map(|v| match v.geometry {
                Geometry::Capsule { .. } => 3,
                _ => 1,
            })
            .sum();
        assert!(expected > 10, "HOAP-2 has visuals on most links");
        assert_eq!(out.len(), expected);
        // First visual of the first body with one: pose = body pose * origin (f32 rounding).
        let (bi, body) = model.bodies().iter().enumerate().find(|(_, b)| !b.visuals.is_empty()).unwrap();
        let want: Isometry3<f32> = (data.body_pose[bi] * body.visuals[0].origin).cast();
        assert!((out[0].pose.translation.vector - want.translation.vector).norm() < 1e-6);
        assert!((z_axis(&out[0].pose) - z_axis(&want)).norm() < 1e-6);
    }

    #[test]
    fn poses_follow_the_bodies() {
        let model = hoap2();
        // Moving every body by 1 m along y moves every instance by 1 m along y.
        let mut data = Data::new(&model);
        let q = Configuration::neutral(&model);
        forward_kinematics(&model, &mut data, &q, &DVector::zeros(model.nv()));
        let shift = Isometry3::from_parts(Translation3::new(0.0, 1.0, 0.0), UnitQuaternion::identity());
        let shifted: Vec<_> = data.body_pose.iter().map(|p| shift * p).collect();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        robot_instances(&model, &data.body_pose, &mut a);
        robot_instances(&model, &shifted, &mut b);
        for (x, y) in a.iter().zip(&b) {
            let d = y.pose.translation.vector - x.pose.translation.vector;
            assert!((d - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-5, "{d:?}");
        }
    }
}
