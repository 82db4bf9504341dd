//! Allocations of one qp controller step (counted on this test's thread): none when the paper's wrenches are feasible (no solve), and the
//! solver's own count when the QP runs (Clarabel keeps its buffers between steps; the number is
//! printed with `--nocapture` and bounded here so that a regression shows).

use crate::model_support;
use nalgebra::{DVector, Vector3};
use rns_control::controller::{Distribution, Gains, MeasuredState, QpSettings, Relaxation, RnsController};
use rns_control::task::TaskSpec;
use rns_control::Data;

#[test]
fn qp_step_allocations() {
    let model = model_support::hoap2();
    let mut data = Data::new(&model);
    let q0 = model_support::wiping_posture(&model);
    let v0 = DVector::zeros(model.nv());
    let build = |margin: f64, data: &mut Data| {
        let gains = Gains {
            distribution: Distribution::Qp,
            qp: QpSettings { cop_margin: margin, ..QpSettings::default() },
            ..Gains::default()
        };
        RnsController::new(&model, data, gains, &TaskSpec::default(), &q0, &v0).unwrap()
    };
    let push = [Vector3::new(1.5, 0.0, 0.0), Vector3::zeros()];
    let state = MeasuredState { q: &q0, v: &v0, hand_push_force: push };
    let count = |ctl: &mut RnsController, data: &mut Data, t: f64| {
        // Warm up once, then count three steps.
        let _ = ctl.step(&model, data, t, &state).unwrap();
        let mut solved = true;
        let mut relaxed = Relaxation::None;
        let ((), allocations) = crate::counting_alloc::count(|| {
            for _ in 0..3 {
                let r = ctl.step(&model, data, t, &state).unwrap();
                solved &= r.qp.solved;
                relaxed = relaxed.max(r.qp.relaxed);
            }
        });
        (allocations / 3, solved, relaxed)
    };
    // At rest with desired = current (t = 0): the paper's wrenches are feasible, no solve, no
    // allocation.
    let mut ctl = build(0.005, &mut data);
    let (feasible, solved, _) = count(&mut ctl, &mut data, 0.0);
    assert!(!solved, "the paper's wrenches should be feasible here");
    assert_eq!(feasible, 0, "the qp step without a solve allocated {feasible} times");
    // At t = 2.5 s the CoM is 10 mm behind its desired position and the paper's CoP leaves the
    // 5 mm margin: the QP solves.
    let (solving, solved, relaxed) = count(&mut ctl, &mut data, 2.5);
    assert!(solved, "the QP should have to solve here");
    println!("qp step allocations: {feasible} without a solve, {solving} with a solve (relaxed: {relaxed:?})");
    // Measured: 1 (inside Clarabel's solve); a few more would still be harmless, hundreds would not.
    assert!(solving <= 4, "a solving qp step allocated {solving} times");
}
