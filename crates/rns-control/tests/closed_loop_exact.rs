//! Closed loop of the RNS controller on the exact model, independent of any physics engine: both
//! soles held by ideal constraints (the paper's Lagrange multipliers: a KKT solve each step,
//! Baumgarte-stabilised), the wall a virtual spring along x at the right hand, semi-implicit Euler
//! with the paper's 1 ms step. The paper's outcome (section 4) must hold on this plant too.

use rns_control::controller::{Gains, MeasuredState, RnsController};
use rns_control::task::TaskSpec;
use rns_control::Data;

use crate::model_support;
use crate::support::exact_plant::ExactPlant;

#[test]
fn paper_scenario_converges_on_the_exact_model() {
    let model = model_support::hoap2();
    let mut data = Data::new(&model);
    let n = model.n_joints();
    let q0 = model_support::wiping_posture(&model);
    let v0 = nalgebra::DVector::zeros(model.nv());
    let mut ctl = RnsController::new(&model, &mut data, Gains::default(), &TaskSpec::default(), &q0, &v0).unwrap();
    let mut plant = ExactPlant::new(&model, &data, ctl.frames());
    let dt = 1e-3;
    let (mut peak_hand, mut peak_com, mut max_speed_last_second) = (0.0_f64, 0.0_f64, 0.0_f64);
    let mut final_report = None;
    for step in 0..=12000 {
        let t = step as f64 * dt;
        let s = MeasuredState { q: &plant.q, v: &plant.v, hand_push_force: [plant.push, nalgebra::Vector3::zeros()] };
        let r = ctl.step(&model, &mut data, t, &s).unwrap().clone();
        peak_hand = peak_hand.max(r.hand_position_error[0].norm());
        peak_com = peak_com.max(r.com_error.norm());
        if t >= 11.0 - 1e-9 {
            max_speed_last_second = max_speed_last_second.max(plant.v.rows(6, n).amax());
        }
        if step == 12000 {
            final_report = Some(r.clone());
        }
        plant.step(&model, &mut data, &r.tau_ref);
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
