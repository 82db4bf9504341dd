//! Inverse dynamics (recursive Newton–Euler) and the split bias terms `C`, `G` of eq. (1).

use nalgebra::{DVector, Vector3, Vector6};

use crate::configuration::Configuration;
use crate::data::Data;
use crate::model::Model;
use crate::spatial::{force_cross, motion_cross, stack};

/// `data.tau = M(q) ν̇ + C(q, ν) + G(q)` for `a = ν̇ = [v̇_B; ω̇_B; θ̈]` (`v̇_B` the classical
/// acceleration of the waist origin). The base rows are the wrench `[f; n]` about the waist
/// origin that the base needs, the joint rows the joint torques including `armature·θ̈`.
/// Runs [`forward_kinematics`](crate::forward_kinematics) itself (overwriting the poses and
/// velocities in `data`). Allocation free.
///
/// # Panics
/// If `a` has the wrong length (or `q`, `v`, see `forward_kinematics`).
pub fn rnea(model: &Model, data: &mut Data, q: &Configuration, v: &DVector<f64>, a: &DVector<f64>) {
    crate::kinematics::forward_kinematics(model, data, q, v);
    assert_eq!(a.len(), model.nv(), "rnea: acceleration has {} entries, model nv = {}", a.len(), model.nv());
    let g = model.gravity;
    // Gravity enters as a fictitious upward acceleration of the root.
    let a0 = data.a_bias[0] + Vector6::new(a[0] - g.x, a[1] - g.y, a[2] - g.z, a[3], a[4], a[5]);
    data.acc[0] = a0;
    data.force[0] = body_force(data, 0);
    for b in 1..model.bodies.len() {
        let p = model.parent_idx[b];
        let col = model.body_col[b];
        let s = data.s[b];
        let qd = data.qdot[b];
        data.acc[b] = data.acc[p] + s * a[col] + motion_cross(&data.v[b], &s) * qd;
        data.force[b] = body_force(data, b);
    }
    for b in (1..model.bodies.len()).rev() {
        let col = model.body_col[b];
        let f = data.force[b];
        data.tau[col] = data.s[b].dot(&f) + model.body_armature[b] * a[col];
        data.force[model.parent_idx[b]] += f;
    }
    data.tau.fixed_rows_mut::<6>(0).copy_from(&data.force[0]);
}

#[inline]
fn body_force(data: &Data, b: usize) -> Vector6<f64> {
    let i = &data.inertia[b];
    let v = &data.v[b];
    i.mul_motion(&data.acc[b]) + force_cross(v, &i.mul_motion(v))
}

/// Fills `data.bias_velocity` with `C(q, ν)` (RNEA at `ν̇ = 0`, no gravity) and
/// `data.bias_gravity` with `G(q)` (RNEA at `ν = 0`, `ν̇ = 0`). Needs
/// [`forward_kinematics`](crate::forward_kinematics) with the velocity. Allocation free.
pub fn bias_terms(model: &Model, data: &mut Data) {
    let nb = model.bodies.len();
    for b in 0..nb {
        let i = &data.inertia[b];
        let v = &data.v[b];
        data.force[b] = i.mul_motion(&data.a_bias[b]) + force_cross(v, &i.mul_motion(v));
        data.sub_mass[b] = i.mass;
        data.sub_h[b] = i.h;
    }
    let g = model.gravity;
    for b in (1..nb).rev() {
        let p = model.parent_idx[b];
        let col = model.body_col[b];
        let s = data.s[b];
        let f = data.force[b];
        data.bias_velocity[col] = s.dot(&f);
        data.force[p] += f;
        // The gravity wrench on a subtree needs only its mass and first moment:
        // G = Sᵀ [-m g; -h × g].
        let (m, h) = (data.sub_mass[b], data.sub_h[b]);
        data.bias_gravity[col] = s.dot(&gravity_wrench(m, &h, &g));
        data.sub_mass[p] += m;
        data.sub_h[p] += h;
    }
    data.bias_velocity.fixed_rows_mut::<6>(0).copy_from(&data.force[0]);
    let gw = gravity_wrench(data.sub_mass[0], &data.sub_h[0], &g);
    data.bias_gravity.fixed_rows_mut::<6>(0).copy_from(&gw);
}

#[inline]
fn gravity_wrench(m: f64, h: &Vector3<f64>, g: &Vector3<f64>) -> Vector6<f64> {
    stack(&(-g * m), &(-h.cross(g)))
}
