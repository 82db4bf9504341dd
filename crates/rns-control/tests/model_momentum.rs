//! Spatial momentum of eq. (2), CoM quantities, and conservation of momentum along a free
//! motion (no gravity, no torque, no contact).

use crate::model_support;

use model_support::*;
use nalgebra::{Vector3, Vector6};
use rns_control::{center_of_mass, forward_kinematics, momentum, update_all, Data, Model};

fn models() -> Vec<(&'static str, Model)> {
    vec![("synthetic", synthetic()), ("hoap2", hoap2())]
}

#[test]
fn momentum_is_the_top_of_m_nu_and_the_sum_of_body_momenta() {
    for (name, model) in models() {
        let mut r = rng(21);
        let mut data = Data::new(&model);
        for _ in 0..10 {
            let q = random_configuration(&model, &mut r);
            let v = random_vector(model.nv(), 2.0, &mut r);
            update_all(&model, &mut data, &q, &v);
            let top = (&data.mass_matrix * &v).rows(0, 6).into_owned();
            let err = (Vector6::from_column_slice(top.as_slice()) - data.momentum).abs().max();
            // Both are sums of the same O(1) products in a different order: rounding ~1e-15.
            assert!(err < 1e-12, "{name}: 𝓛 vs top rows of M ν: {err:e}");

            // Independent: Σ_bodies [m v_c; (c - r_B) × m v_c + I_c,world ω] from the body
            // twists and the bodies' own mass data.
            let r_b = q.base.translation.vector;
            let mut sum = Vector6::zeros();
            for (k, body) in model.bodies().iter().enumerate() {
                let pose = data.body_pose[k];
                let tw = data.body_velocity[k];
                let w = Vector3::new(tw[3], tw[4], tw[5]);
                let c = pose.rotation * body.com;
                let v_c = Vector3::new(tw[0], tw[1], tw[2]) + w.cross(&c);
                let p = v_c * body.mass;
                let rot = pose.rotation.to_rotation_matrix();
                let l = (pose.translation.vector + c - r_b).cross(&p)
                    + rot.matrix() * body.inertia * rot.matrix().transpose() * w;
                sum += Vector6::new(p.x, p.y, p.z, l.x, l.y, l.z);
            }
            let err = (sum - data.momentum).abs().max();
            assert!(err < 1e-12, "{name}: 𝓛 vs Σ body momenta: {err:e}");

            // CoM quantities: ṙ_c = p / m, r_bc = r_c - r_B, l_c = l_b - r_bc × p.
            let p = Vector3::new(data.momentum[0], data.momentum[1], data.momentum[2]);
            let lb = Vector3::new(data.momentum[3], data.momentum[4], data.momentum[5]);
            assert!((data.com_velocity - p / model.total_mass()).norm() < 1e-13);
            assert!((data.r_bc - (data.com - r_b)).norm() < 1e-14);
            assert!((data.angular_momentum_com - (lb - data.r_bc.cross(&p))).norm() < 1e-14);
        }
    }
}

/// `[p; l_O]` with `l_O = l_b + r_B × p`, the angular momentum about the fixed world origin.
fn fixed_point_momentum(model: &Model, data: &mut Data, s: &State) -> Vector6<f64> {
    let q = s.configuration();
    forward_kinematics(model, data, &q, &s.v);
    momentum(model, data);
    let p = Vector3::new(data.momentum[0], data.momentum[1], data.momentum[2]);
    let lb = Vector3::new(data.momentum[3], data.momentum[4], data.momentum[5]);
    let lo = lb + q.base.translation.vector.cross(&p);
    Vector6::new(p.x, p.y, p.z, lo.x, lo.y, lo.z)
}

#[test]
fn free_motion_conserves_linear_and_fixed_point_angular_momentum() {
    // Without gravity, torque or contact the total external wrench is zero, so p and the
    // angular momentum about any FIXED point are constant; l_b alone (about the moving waist)
    // is not. RK4 with h = 2 ms over 0.5 s at rates up to 4 rad/s has a global error of order
    // (ω_max h)⁴ ≈ 1e-9 relative (the energy test measures ~1e-11 at this step); we allow
    // 1e-8 of the momentum's size. A missing or mis-scaled velocity-product term in C breaks
    // conservation at O(1e-3) or more.
    for (name, mut model) in models() {
        model.set_gravity(Vector3::zeros());
        let mut r = rng(22);
        let q = random_configuration(&model, &mut r);
        let v = random_vector(model.nv(), 4.0, &mut r);
        let mut data = Data::new(&model);
        let mut s = State::new(&q, &v);
        let h0 = fixed_point_momentum(&model, &mut data, &s);
        let scale = h0.norm();
        let mut lb_moved = 0.0f64;
        let lb0 = data.momentum;
        for _ in 0..250 {
            s = s.rk4(&model, &mut data, 2e-3);
            let h = fixed_point_momentum(&model, &mut data, &s);
            let err = (h - h0).norm() / scale;
            assert!(err < 1e-8, "{name}: momentum drift {err:e}");
            lb_moved = lb_moved.max((data.momentum - lb0).norm() / scale);
        }
        // The waist-origin momentum itself does change (the test is not vacuous).
        assert!(lb_moved > 1e-3, "{name}: l_b barely moved ({lb_moved:e})");
    }
}

#[test]
fn free_fall_momentum_rate_is_the_weight() {
    // With gravity and no torque, ṗ = m g exactly, and the fixed-point angular momentum rate is
    // r_c × m g. One RK4 step of h integrates the constant ṗ exactly; the torque rate varies
    // with the motion, so it is checked to first order over a short step.
    let model = hoap2();
    let mut r = rng(23);
    let q = random_configuration(&model, &mut r);
    let v = random_vector(model.nv(), 1.0, &mut r);
    let mut data = Data::new(&model);
    let s0 = State::new(&q, &v);
    let h0 = fixed_point_momentum(&model, &mut data, &s0);
    center_of_mass(&model, &mut data);
    let mg = model.gravity() * model.total_mass();
    let torque = data.com.cross(&mg);
    let h = 1e-4;
    let s1 = s0.rk4(&model, &mut data, h);
    let h1 = fixed_point_momentum(&model, &mut data, &s1);
    let rate = (h1 - h0) / h;
    assert!((Vector3::new(rate[0], rate[1], rate[2]) - mg).norm() < 1e-9);
    // First-order error: h · d/dt(r_c × m g) ≈ 1e-4 · |ṙ_c| · 61 N ≲ 1e-2.
    assert!((Vector3::new(rate[3], rate[4], rate[5]) - torque).norm() < 2e-2);
}
