//! Forward kinematics: body and frame poses, body twists and the velocity-product
//! accelerations used by `J̇ν`, the bias terms and RNEA.

use nalgebra::{DVector, Isometry3, Translation3, Unit, UnitQuaternion, Vector6};

use crate::configuration::Configuration;
use crate::data::Data;
use crate::model::{FrameId, JointKind, Model};
use crate::spatial::{ang, lin, motion_cross, stack, SpatialInertia};

/// Computes body poses, frame poses, body twists (`Data::body_velocity`) and the internal
/// spatial quantities (motion subspaces, world inertias, velocity-product accelerations) for
/// `q` and `v = ν = [v_B; ω_B; θ̇]`. Allocation free.
///
/// # Panics
/// If `q.joints` or `v` has the wrong length for `model`, or `data` has fewer frames than
/// `model` (made before [`Model::add_frame`](crate::Model::add_frame) added some).
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &Configuration, v: &DVector<f64>) {
    let n = model.n_joints();
    assert!(
        data.frame_pose.len() >= model.frames.len(),
        "forward_kinematics: data has room for {} frames, the model has {}; make Data::new after Model::add_frame",
        data.frame_pose.len(),
        model.frames.len()
    );
    assert_eq!(q.joints.len(), n, "forward_kinematics: configuration has {} joints, model {}", q.joints.len(), n);
    assert_eq!(v.len(), n + 6, "forward_kinematics: velocity has {} entries, model nv = {}", v.len(), n + 6);
    let rb = q.base.translation.vector;
    data.base_pos = rb;

    // Base: at the frozen reference point r_B, its spatial velocity is V_B itself and its
    // velocity-product acceleration is [v_B × ω_B; 0] (derivative of the base's velocity field
    // at a fixed point, see `spatial`).
    let b0 = &model.bodies[0];
    let r0 = q.base.rotation;
    data.body_pose[0] = q.base;
    data.rot[0] = *r0.to_rotation_matrix().matrix();
    data.pos[0].fill(0.0);
    let v0 = Vector6::new(v[0], v[1], v[2], v[3], v[4], v[5]);
    data.v[0] = v0;
    data.a_bias[0] = stack(&lin(&v0).cross(&ang(&v0)), &nalgebra::Vector3::zeros());
    data.body_velocity[0] = v0;
    data.inertia[0] = SpatialInertia::from_mass_com_inertia(
        b0.mass,
        &(data.rot[0] * b0.com),
        &(data.rot[0] * b0.inertia * data.rot[0].transpose()),
    );

    for b in 1..model.bodies.len() {
        let body = &model.bodies[b];
        let p = model.parent_idx[b];
        let col = model.body_col[b];
        let theta = q.joints[col - 6];
        let qd = v[col];
        let parent_rot = data.body_pose[p].rotation;
        let joint_rot = parent_rot * model.place_rot[b];
        let joint_pos = data.pos[p] + data.rot[p] * model.place_trans[b];
        let axis_world = joint_rot * body.axis;
        let (rot, pos, s) = match body.kind {
            JointKind::Prismatic => {
                (joint_rot, joint_pos + axis_world * theta, stack(&axis_world, &nalgebra::Vector3::zeros()))
            }
            _ => {
                let r = joint_rot * UnitQuaternion::from_axis_angle(&Unit::new_unchecked(body.axis), theta);
                (r, joint_pos, stack(&joint_pos.cross(&axis_world), &axis_world))
            }
        };
        let rm = *rot.to_rotation_matrix().matrix();
        data.rot[b] = rm;
        data.pos[b] = pos;
        data.s[b] = s;
        data.qdot[b] = qd;
        data.body_pose[b] = Isometry3::from_parts(Translation3::from(pos + rb), rot);
        let vb = data.v[p] + s * qd;
        data.v[b] = vb;
        data.a_bias[b] = data.a_bias[p] + motion_cross(&vb, &s) * qd;
        let w = ang(&vb);
        data.body_velocity[b] = stack(&(lin(&vb) + w.cross(&pos)), &w);
        data.inertia[b] = SpatialInertia::from_mass_com_inertia(
            body.mass,
            &(pos + rm * body.com),
            &(rm * body.inertia * rm.transpose()),
        );
    }

    for (k, frame) in model.frames.iter().enumerate() {
        let b = frame.body.0;
        data.frame_pose[k] = data.body_pose[b] * frame.placement;
        data.frame_pos[k] = data.pos[b] + data.rot[b] * frame.placement.translation.vector;
    }
}

/// World twist `[v_o; ω]` of `frame` (`v_o` the velocity of its origin). Needs
/// [`forward_kinematics`] with the velocity of interest.
pub fn frame_velocity(model: &Model, data: &Data, frame: FrameId) -> Vector6<f64> {
    let b = model.frames[frame.0].body.0;
    let p = data.frame_pos[frame.0];
    let vb = data.v[b];
    let w = ang(&vb);
    stack(&(lin(&vb) + w.cross(&p)), &w)
}
