//! The joint-space inertia matrix `M(q)` of eq. (1) by the composite-rigid-body algorithm.

use crate::data::Data;
use crate::model::Model;
use crate::spatial::SpatialInertia;

/// Accumulates the composite (subtree) inertias into `data.composite`.
pub(crate) fn composite_inertias(model: &Model, data: &mut Data) {
    data.composite.copy_from_slice(&data.inertia);
    for b in (1..model.bodies.len()).rev() {
        let c = data.composite[b];
        data.composite[model.parent_idx[b]].add_assign(&c);
    }
}

/// Fills `data.mass_matrix` (both triangles) with `M(q)`: `M_B` is the composite inertia of the
/// whole robot about the waist origin, `M_Bl` the momenta of the subtrees per unit joint rate,
/// `M_l` the joint block plus the armature on its diagonal. Needs
/// [`forward_kinematics`](crate::forward_kinematics). Allocation free.
pub fn mass_matrix(model: &Model, data: &mut Data) {
    composite_inertias(model, data);
    let m = &mut data.mass_matrix;
    m.fill(0.0);
    for b in 1..model.bodies.len() {
        let s = &data.s[b];
        let f = data.composite[b].mul_motion(s);
        let col = model.body_col[b];
        m[(col, col)] = s.dot(&f) + model.body_armature[b];
        let mut j = model.parent_idx[b];
        while j != 0 {
            let c2 = model.body_col[j];
            let val = data.s[j].dot(&f);
            m[(c2, col)] = val;
            m[(col, c2)] = val;
            j = model.parent_idx[j];
        }
        for r in 0..6 {
            m[(r, col)] = f[r];
            m[(col, r)] = f[r];
        }
    }
    write_base_block(&data.composite[0], m);
}

fn write_base_block(c: &SpatialInertia, m: &mut nalgebra::DMatrix<f64>) {
    // [[m I, -[h]×], [[h]×, ibar]]
    let h = c.h;
    for i in 0..3 {
        m[(i, i)] = c.mass;
        for k in 0..3 {
            // Average the two triangles: R I Rᵀ is symmetric only up to rounding, and M must
            // be exactly symmetric.
            m[(3 + i, 3 + k)] = 0.5 * (c.ibar[(i, k)] + c.ibar[(k, i)]);
        }
    }
    let hx = crate::spatial::skew(&h);
    for i in 0..3 {
        for k in 0..3 {
            m[(3 + i, k)] = hx[(i, k)];
            m[(k, 3 + i)] = hx[(i, k)];
        }
    }
}
