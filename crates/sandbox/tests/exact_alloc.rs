//! The closed-loop step on the exact plant allocates nothing: state read-back, the RNS
//! controller, the plant step (dynamics, sparse factorisation, weld solve, integration, wall
//! push) and the foot wrenches, over 3 s of the shipped scenario (the wall push and the motion
//! both active), on the frictionless wall and on a wall with friction (stiction model, friction
//! compensation in the controller).

use nalgebra::Vector3;
use rns_control::controller::MeasuredState;
use sandbox::config::{load_config, parse_set_arg, Engine};
use sandbox::scenario::setup;

#[test]
fn closed_loop_step_on_the_exact_plant_allocates_nothing() {
    // The paper's frictionless wall, then a sliding wipe: the wall's stiction model (μ = 0.3) and
    // the controller's friction compensation, from the model and from the measured force.
    for sets in [
        &[][..],
        &[
            "wall.friction=0.3",
            "controller.right_hand.friction_compensation=\"model\"",
            "controller.right_hand.friction_coefficient=0.3",
        ][..],
        &["wall.friction=0.3", "controller.right_hand.friction_compensation=\"measured\""][..],
    ] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/sandbox.toml");
        let args: Vec<_> = sets.iter().map(|s| parse_set_arg(s).unwrap()).collect();
        let mut config = load_config(&path, &args).unwrap();
        config.simulation.engine = Engine::Exact;
        let mut s = setup(&config).unwrap();
        let dt = config.simulation.dt;
        let steps = 3000;
        let mut pushed = 0.0_f64;
        let mut check = 0.0;
        let mut allocations = 0;
        let (mut friction, mut compensation) = (0.0_f64, 0.0_f64);
        for k in 0..steps {
            let (push, n) = crate::counting_alloc::count(|| {
                s.plant.state(&mut s.q, &mut s.v);
                let push = s.plant.hand_push_force();
                let state = MeasuredState { q: &s.q, v: &s.v, hand_push_force: [push, Vector3::zeros()] };
                let r = s.controller.step(&s.model, &mut s.data, k as f64 * dt, &state).unwrap();
                compensation = compensation.max(r.hand_friction_compensation[0].norm());
                s.plant.step(&r.tau_ref).unwrap();
                friction = friction.max(s.plant.wall_contact().friction.norm());
                let feet = s.plant.foot_wrenches();
                check += feet[0][2] + s.plant.foot_drift();
                push
            });
            allocations += n;
            pushed = pushed.max(push.x);
        }
        assert_eq!(allocations, 0, "allocations in {steps} closed-loop steps with {sets:?}");
        assert!(pushed > 1.0, "the wall pushed ({pushed} N) with {sets:?}");
        assert!(check.is_finite());
        // The friction paths ran: the wall's friction and the controller's compensation act
        // (μ F_n: about 0.6 N at the 2 N push by 3 s), or are zero without them.
        let with_friction = !sets.is_empty();
        assert_eq!(friction > 0.05, with_friction, "peak wall friction {friction} N with {sets:?}");
        assert_eq!(compensation > 0.05, with_friction, "peak compensation {compensation} N with {sets:?}");
    }
}
