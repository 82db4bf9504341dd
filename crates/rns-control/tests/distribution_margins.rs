//! The contact margins docs/distribution.md quotes for the two distributions, on the exact model with
//! welded soles (`examples/distribution_margins.rs` prints the whole table): on the shipped
//! scenario the paper's foot wrenches are feasible throughout, so the QP never solves; on the
//! harder variant (CoM 40 mm, push 6 N) the paper's CoP leaves a sole and the QP keeps it on the
//! edge. Bounds are a few percent around the measured values: a drift fails.

use crate::support;

use rns_control::controller::Distribution;
use rns_control::task::TaskSpec;
use rns_control::Model;
use support::margins::{harder_task, run};

fn model() -> Model {
    Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/hoap2.urdf")).unwrap()
}

fn within(what: &str, v: f64, lo: f64, hi: f64) {
    assert!(v >= lo && v <= hi, "{what} = {v}, expected {lo} ..= {hi}");
}

#[test]
fn shipped_scenario_needs_no_qp() {
    let model = model();
    let p = run(&model, &TaskSpec::default(), Distribution::PseudoInverse);
    within("min CoP margin [mm]", p.reference.min_cop_mm, 11.0, 11.4);
    within("max friction use", p.reference.max_friction, 0.085, 0.093);
    within("min f_z [N]", p.reference.min_fz, 29.3, 29.9);
    within("max |n_z|/f_z [mm]", 1e3 * p.reference.max_torsion_m, 5.3, 5.7);
    let q = run(&model, &TaskSpec::default(), Distribution::Qp);
    assert_eq!(q.solved, 0);
    assert_eq!(q.reference.min_cop_mm, p.reference.min_cop_mm);
    assert_eq!(q.peak_com_mm, p.peak_com_mm);
}

#[test]
fn harder_variant_the_qp_keeps_the_cop_in_the_soles() {
    let model = model();
    let p = run(&model, &harder_task(), Distribution::PseudoInverse);
    within("paper: min CoP margin [mm]", p.reference.min_cop_mm, -9.7, -9.2);
    within("paper: max friction use", p.reference.max_friction, 0.13, 0.145);
    let q = run(&model, &harder_task(), Distribution::Qp);
    // The margin is dropped where even 5 mm cannot hold: the CoP then sits on the edge, to the
    // solver's tolerance (1e-6 N·m over ~20 N is far below 1 µm).
    within("qp: min CoP margin [mm]", q.reference.min_cop_mm, -1e-3, 1e-3);
    // The rectangle's torsion rows leave a sole on its edge little yaw: the QP makes the yaw with
    // opposed tangential forces on the two soles instead, using most of the friction cone.
    within("qp: max friction use", q.reference.max_friction, 0.44, 0.455);
    within("qp: min f_z [N]", q.reference.min_fz, 19.5, 20.3);
    within("qp: max |n_z|/f_z [mm]", 1e3 * q.reference.max_torsion_m, 8.5, 8.75);
    within("qp: solved steps", q.solved as f64, 4300.0, 4500.0);
    within("qp: margin dropped", q.relaxed[1] as f64, 1500.0, 1700.0);
    assert_eq!(q.relaxed[2] + q.relaxed[3], 0);
    // The welds give slightly different wrenches than the references ((5) does not impose the
    // feet's constraint on the accelerations).
    within("qp, welds: min CoP margin [mm]", q.welded.min_cop_mm, -0.9, -0.55);
    // With welded feet the task is tracked the same way.
    assert!((q.peak_hand_mm - p.peak_hand_mm).abs() < 1e-3 && (q.peak_com_mm - p.peak_com_mm).abs() < 1e-3);
    within("peak CoM error [mm]", q.peak_com_mm, 1.4, 1.48);
}
