//! Frame Jacobians and `J̇ν` (`docs/conventions.md`: `[v_o; ω] = J ν`,
//! `[a_o; ω̇] = J ν̇ + J̇ν`).

use nalgebra::{Matrix6xX, Vector6};

use crate::data::Data;
use crate::model::{FrameId, Model};
use crate::spatial::{ang, lin, stack};

/// Fills `jac` (6 × nv) with the Jacobian of `frame`: base columns `[[I, -[r]×], [0, I]]`
/// (`r` = frame origin − waist origin), one column per joint on the path to the root, zeros
/// elsewhere. Needs [`forward_kinematics`](crate::forward_kinematics). Allocation free when
/// `jac` already has nv columns (it is resized otherwise).
pub fn frame_jacobian(model: &Model, data: &Data, frame: FrameId, jac: &mut Matrix6xX<f64>) {
    let nv = model.nv();
    if jac.ncols() != nv {
        *jac = Matrix6xX::zeros(nv);
    } else {
        jac.fill(0.0);
    }
    let p = data.frame_pos[frame.0];
    for i in 0..3 {
        jac[(i, i)] = 1.0;
        jac[(3 + i, 3 + i)] = 1.0;
    }
    // -[p]× in the linear/angular block.
    jac[(0, 4)] = p.z;
    jac[(0, 5)] = -p.y;
    jac[(1, 3)] = -p.z;
    jac[(1, 5)] = p.x;
    jac[(2, 3)] = p.y;
    jac[(2, 4)] = -p.x;
    let mut b = model.frames[frame.0].body.0;
    while b != 0 {
        let s = &data.s[b];
        let a = ang(s);
        let l = lin(s) + a.cross(&p);
        let col = model.body_col[b];
        jac.fixed_view_mut::<3, 1>(0, col).copy_from(&l);
        jac.fixed_view_mut::<3, 1>(3, col).copy_from(&a);
        b = model.parent_idx[b];
    }
}

/// `J̇ν` of `frame`: the classical acceleration of its origin and its angular acceleration
/// at `ν̇ = 0`. Needs [`forward_kinematics`](crate::forward_kinematics) with the velocity.
pub fn frame_jacobian_dot_times_v(model: &Model, data: &Data, frame: FrameId) -> Vector6<f64> {
    let b = model.frames[frame.0].body.0;
    let p = data.frame_pos[frame.0];
    let a0 = &data.a_bias[b];
    let vb = &data.v[b];
    let w = ang(vb);
    let vp = lin(vb) + w.cross(&p);
    let alpha = ang(a0);
    // Classical acceleration of a body point from the spatial acceleration at a fixed point:
    // a_p = a_lin + α × p + ω × v_p.
    stack(&(lin(a0) + alpha.cross(&p) + w.cross(&vp)), &alpha)
}
