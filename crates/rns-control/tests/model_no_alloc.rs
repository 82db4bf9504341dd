//! The per-step functions (the model's and the RNS controller step) allocate nothing once
//! `Data` and the controller exist, and are deterministic.

use crate::model_support::*;
use nalgebra::Matrix6xX;
use rns_control::{
    bias_terms, center_of_mass, forward_kinematics, frame_jacobian, frame_jacobian_dot_times_v, frame_velocity,
    mass_matrix, momentum, rnea, update_all, Data,
};

#[test]
fn step_functions_allocate_nothing_and_are_deterministic() {
    let model = hoap2();
    let mut r = rng(41);
    let q = random_configuration(&model, &mut r);
    let v = random_vector(model.nv(), 1.0, &mut r);
    let a = random_vector(model.nv(), 1.0, &mut r);
    let mut data = Data::new(&model);
    let mut jac = Matrix6xX::zeros(model.nv());
    let frames: Vec<_> = ["RLEGEE", "LLEGEE", "RARMEE", "LARMEE"].iter().map(|n| model.frame_id(n).unwrap()).collect();
    let mut q2 = q.clone();
    let q0 = wiping_posture(&model);
    let mut ctl = rns_control::controller::RnsController::new(
        &model,
        &mut data,
        rns_control::controller::Gains::default(),
        &rns_control::task::TaskSpec::default(),
        &q0,
        &nalgebra::DVector::zeros(model.nv()),
    )
    .unwrap();
    let push = [nalgebra::Vector3::new(1.5, 0.0, 0.0), nalgebra::Vector3::zeros()];

    let ((), allocations) = crate::counting_alloc::count(|| {
        for _ in 0..3 {
            update_all(&model, &mut data, &q, &v);
            forward_kinematics(&model, &mut data, &q, &v);
            mass_matrix(&model, &mut data);
            bias_terms(&model, &mut data);
            center_of_mass(&model, &mut data);
            momentum(&model, &mut data);
            for &f in &frames {
                frame_jacobian(&model, &data, f, &mut jac);
                std::hint::black_box(frame_jacobian_dot_times_v(&model, &data, f));
                std::hint::black_box(frame_velocity(&model, &data, f));
            }
            rnea(&model, &mut data, &q, &v, &a);
            q2.integrate(&v, 1e-3);
            let state = rns_control::controller::MeasuredState { q: &q0, v: &v, hand_push_force: push };
            std::hint::black_box(ctl.step(&model, &mut data, 2.5, &state).unwrap().tau_ref[0]);
        }
    });
    assert_eq!(allocations, 0, "the step functions allocated {allocations} times");

    // Same inputs, fresh workspace: bit-identical outputs.
    let mut other = Data::new(&model);
    update_all(&model, &mut data, &q, &v);
    update_all(&model, &mut other, &q, &v);
    assert_eq!(data.mass_matrix, other.mass_matrix);
    assert_eq!(data.bias_velocity, other.bias_velocity);
    assert_eq!(data.bias_gravity, other.bias_gravity);
    assert_eq!(data.momentum, other.momentum);
    assert_eq!(data.com_jacobian, other.com_jacobian);
}
