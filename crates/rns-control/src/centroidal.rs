//! Centre of mass, its Jacobian, and the spatial momentum of eq. (2).

use nalgebra::Vector3;

use crate::data::Data;
use crate::model::Model;
use crate::spatial::{ang, lin};

/// Fills `data.com`, `data.com_velocity`, `data.com_jacobian` (3 × nv, `ṙ_c = J_c ν`) and
/// `data.r_bc`. Needs [`forward_kinematics`](crate::forward_kinematics) with the velocity.
/// A massless model gets its CoM at the waist origin. Allocation free.
pub fn center_of_mass(model: &Model, data: &mut Data) {
    let nb = model.bodies.len();
    let mut p = Vector3::zeros();
    for b in 0..nb {
        let i = &data.inertia[b];
        data.sub_mass[b] = i.mass;
        data.sub_h[b] = i.h;
        let v = &data.v[b];
        p += lin(v) * i.mass - i.h.cross(&ang(v));
    }
    for b in (1..nb).rev() {
        let par = model.parent_idx[b];
        let (m, h) = (data.sub_mass[b], data.sub_h[b]);
        data.sub_mass[par] += m;
        data.sub_h[par] += h;
    }
    let mt = data.sub_mass[0];
    let inv = if mt > 0.0 { 1.0 / mt } else { 0.0 };
    let r = data.sub_h[0] * inv;
    data.r_bc = r;
    data.com = data.base_pos + r;
    data.com_velocity = p * inv;
    let j = &mut data.com_jacobian;
    j.fill(0.0);
    for i in 0..3 {
        j[(i, i)] = 1.0;
    }
    // -[r_bc]× for the ω_B columns.
    j[(0, 4)] = r.z;
    j[(0, 5)] = -r.y;
    j[(1, 3)] = -r.z;
    j[(1, 5)] = r.x;
    j[(2, 3)] = r.y;
    j[(2, 4)] = -r.x;
    for b in 1..nb {
        let s = &data.s[b];
        // Linear momentum of the subtree per unit joint rate, over the total mass.
        let c = (lin(s) * data.sub_mass[b] - data.sub_h[b].cross(&ang(s))) * inv;
        j.fixed_view_mut::<3, 1>(0, model.body_col[b]).copy_from(&c);
    }
}

/// Fills `data.momentum` with `𝓛 = [p; l_b] = Σ_bodies I_b V_b` about the waist origin
/// (eq. 2; equal to the top six rows of `M ν`), `data.r_bc` and
/// `data.angular_momentum_com = l_b - r_bc × p`. Needs
/// [`forward_kinematics`](crate::forward_kinematics) with the velocity. Allocation free.
pub fn momentum(model: &Model, data: &mut Data) {
    let mut total = nalgebra::Vector6::zeros();
    let mut mass = 0.0;
    let mut h = Vector3::zeros();
    for b in 0..model.bodies.len() {
        let i = &data.inertia[b];
        total += i.mul_motion(&data.v[b]);
        mass += i.mass;
        h += i.h;
    }
    let r = if mass > 0.0 { h / mass } else { Vector3::zeros() };
    data.momentum = total;
    data.r_bc = r;
    data.angular_momentum_com = ang(&total) - r.cross(&lin(&total));
}
