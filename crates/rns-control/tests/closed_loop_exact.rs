//! Closed loop of the RNS controller on the exact model, independent of any physics engine: both
//! soles held by ideal constraints (the paper's Lagrange multipliers: a KKT solve each step,
//! Baumgarte-stabilised), the wall a virtual spring along x at the right hand, semi-implicit Euler
//! with the paper's 1 ms step. The paper's outcome (section 4) must hold on this plant too.

use nalgebra::{DMatrix, DVector, Matrix6xX, Vector3, Vector6};
use rns_control::controller::{Gains, MeasuredState, RnsController};
use rns_control::task::TaskSpec;
use rns_control::{frame_jacobian, frame_jacobian_dot_times_v, Data};

mod model_support;

#[test]
fn paper_scenario_converges_on_the_exact_model() {
    let model = model_support::hoap2();
    let mut data = Data::new(&model);
    let (nv, n) = (model.nv(), model.n_joints());
    let mut q = model_support::wiping_posture(&model);
    let mut v = DVector::zeros(nv);
    let gains = Gains::default();
    let mut ctl = RnsController::new(&model, &mut data, gains, &TaskSpec::default(), &q, &v).unwrap();
    let frames = ctl.frames();
    let wall_x = data.frame_pose[frames[2].index()].translation.x;
    let feet0 = [data.frame_pose[frames[0].index()], data.frame_pose[frames[1].index()]];
    let (k_wall, c_wall) = (1000.0, 5.0);
    let dt = 1e-3;
    let mut jf = DMatrix::zeros(12, nv);
    let mut jac = Matrix6xX::zeros(nv);
    let mut push = Vector3::zeros();
    let (mut peak_hand, mut peak_com, mut max_speed_last_second) = (0.0_f64, 0.0_f64, 0.0_f64);
    let mut final_report = None;
    for step in 0..=12000 {
        let t = step as f64 * dt;
        let s = MeasuredState { q: &q, v: &v, hand_push_force: [push, Vector3::zeros()] };
        let r = ctl.step(&model, &mut data, t, &s).unwrap().clone();
        peak_hand = peak_hand.max(r.hand_position_error[0].norm());
        peak_com = peak_com.max(r.com_error.norm());
        if t >= 11.0 - 1e-9 {
            max_speed_last_second = max_speed_last_second.max(v.rows(6, n).amax());
        }
        if step == 12000 {
            final_report = Some(r.clone());
        }
        // Plant: M ν̇ + C + G = [0; τ] + J_Fᵀ λ + J_Hᵀ f_wall, J_F ν̇ = −J̇_F ν − Baumgarte.
        let mut rhs = -(&data.bias_velocity + &data.bias_gravity);
        for j in 0..n {
            rhs[6 + j] += r.tau_ref[j];
        }
        frame_jacobian(&model, &data, frames[2], &mut jac);
        rhs += jac.transpose() * Vector6::new(-push.x, 0.0, 0.0, 0.0, 0.0, 0.0);
        let mut b = DVector::zeros(12);
        for k in 0..2 {
            frame_jacobian(&model, &data, frames[k], &mut jac);
            jf.rows_mut(6 * k, 6).copy_from(&jac);
            let jdv = frame_jacobian_dot_times_v(&model, &data, frames[k]);
            let vel = &jac * &v;
            let pose = data.frame_pose[frames[k].index()];
            let dp = pose.translation.vector - feet0[k].translation.vector;
            let dr = (pose.rotation * feet0[k].rotation.inverse()).scaled_axis();
            let err = Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z);
            let (kp, kd) = (400.0, 40.0);
            b.rows_mut(6 * k, 6).copy_from(&(-jdv - kd * vel - kp * err));
        }
        let mut kkt = DMatrix::zeros(nv + 12, nv + 12);
        kkt.view_mut((0, 0), (nv, nv)).copy_from(&data.mass_matrix);
        kkt.view_mut((0, nv), (nv, 12)).copy_from(&(-jf.transpose()));
        kkt.view_mut((nv, 0), (12, nv)).copy_from(&jf);
        let mut full = DVector::zeros(nv + 12);
        full.rows_mut(0, nv).copy_from(&rhs);
        full.rows_mut(nv, 12).copy_from(&b);
        let sol = kkt.lu().solve(&full).unwrap();
        let acc = sol.rows(0, nv).into_owned();
        v += acc * dt;
        q.integrate(&v, dt);
        // Wall spring on the right hand.
        rns_control::forward_kinematics(&model, &mut data, &q, &v);
        let x = data.frame_pose[frames[2].index()].translation.x;
        frame_jacobian(&model, &data, frames[2], &mut jac);
        let xdot = (&jac * &v)[0];
        let pen = x - wall_x;
        push = Vector3::new(if pen > 0.0 { (k_wall * pen + c_wall * xdot).max(0.0) } else { 0.0 }, 0.0, 0.0);
    }
    let r = final_report.unwrap();
    // The errors appear (the hand lags its 30 mm stroke and presses 3 mm into the 1000 N/m wall,
    // the CoM lags its 20 mm stroke) ...
    assert!(peak_hand > 2e-3, "peak hand error {peak_hand}");
    assert!(peak_com > 1e-4, "peak CoM error {peak_com}");
    // ... and converge, with the thresholds of the plant issue (section 4 of the paper).
    assert!(r.hand_position_error[0].norm() < 1e-3, "final hand error {:?}", r.hand_position_error[0]);
    assert!(r.hand_force_error[0].x.abs() < 0.05, "final force error {}", r.hand_force_error[0].x);
    assert!(r.com_error.norm() < 1e-3, "final CoM error {:?}", r.com_error);
    assert!(r.angular_momentum_com.norm() < 1e-4, "final l_c {:?}", r.angular_momentum_com);
    assert!(max_speed_last_second < 1e-2, "joint speed over 11-12 s {max_speed_last_second}");
}
