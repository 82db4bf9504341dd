//! The closed-loop step on the exact plant allocates nothing: state read-back, the RNS
//! controller, the plant step (dynamics, sparse factorisation, weld solve, integration, wall
//! push) and the foot wrenches, over 3 s of the shipped scenario (the wall push and the motion
//! both active).

use nalgebra::Vector3;
use rns_control::controller::MeasuredState;
use sandbox::config::{load_config, Engine};
use sandbox::scenario::setup;

#[test]
fn closed_loop_step_on_the_exact_plant_allocates_nothing() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/sandbox.toml");
    let mut config = load_config(&path, &[]).unwrap();
    config.simulation.engine = Engine::Exact;
    let mut s = setup(&config).unwrap();
    let dt = config.simulation.dt;
    let steps = 3000;
    let mut pushed = 0.0_f64;
    let mut check = 0.0;
    let mut allocations = 0;
    for k in 0..steps {
        let (push, n) = crate::counting_alloc::count(|| {
            s.plant.state(&mut s.q, &mut s.v);
            let push = s.plant.hand_push_force();
            let state = MeasuredState { q: &s.q, v: &s.v, hand_push_force: [push, Vector3::zeros()] };
            let r = s.controller.step(&s.model, &mut s.data, k as f64 * dt, &state).unwrap();
            s.plant.step(&r.tau_ref).unwrap();
            let feet = s.plant.foot_wrenches();
            check += feet[0][2] + s.plant.foot_drift();
            push
        });
        allocations += n;
        pushed = pushed.max(push.x);
    }
    assert_eq!(allocations, 0, "allocations in {steps} closed-loop steps");
    assert!(pushed > 1.0, "the wall pushed ({pushed} N)");
    assert!(check.is_finite());
}
