//! The exact plant (`simulation.engine = "exact"`): one step is the equation of motion with ideal
//! welds, standing still the welds carry the weight, free flight conserves momentum to first
//! order in dt, and it refuses what it cannot simulate. Its agreement with the Rapier plant is
//! `tests/cross_plant.rs`.

use nalgebra::{DVector, Isometry3, Matrix6xX, Translation3, Vector3};
use rns_control::controller::MeasuredState;
use rns_control::{Configuration, Data, Model};
use rns_plant::{ExactPlant, Plant, PlantError, PlantFrames, PlantSettings, RapierPlant, WallModel};
use sandbox::config::{load_config, Engine};
use sandbox::scenario::setup;

use crate::plant_common::{free_settings, model, q_init};

/// A small deterministic generator in [-1, 1).
fn rng(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

fn read(plant: &dyn Plant, model: &Model) -> (Configuration, DVector<f64>) {
    let mut q = q_init(model);
    let mut v = DVector::zeros(model.nv());
    plant.state(&mut q, &mut v);
    (q, v)
}

/// From a moving state with the hand in the wall: `M (ν⁺ − ν)/dt + C + G = [0; τ] −
/// J_Hᵀ [push e_x; 0] + J_Fᵀ w` with `w` the reported foot wrenches, and `J_F ν⁺ = 0`.
#[test]
fn one_step_is_the_equation_of_motion_with_ideal_welds() {
    let model = model();
    let q0 = q_init(&model);
    let settings = PlantSettings::default();
    let mut plant = ExactPlant::new(&model, &q0, &settings).unwrap();
    let mut r = rng(7);
    let mut q = q0.clone();
    // 1 mm forward: the hand is 1 mm into the wall, the soles 1 mm off their welds (the bias
    // pulls them back; the end-of-step velocity does not depend on it).
    q.base = Translation3::new(1e-3, 0.0, 0.0) * q.base;
    for th in q.joints.iter_mut() {
        *th += 1e-3 * r();
    }
    let v = DVector::from_fn(model.nv(), |_, _| 0.2 * r());
    plant.set_state(&q, &v).unwrap();
    let push = plant.hand_push_force().x;
    assert!(push > 0.5, "the hand presses: {push}");
    let tau = DVector::from_fn(model.n_joints(), |_, _| r());
    plant.step(&tau).unwrap();
    let (_, v1) = read(&plant, &model);
    let w = plant.foot_wrenches();

    let mut data = Data::new(&model);
    let mut gravity_model = model.clone();
    gravity_model.set_gravity(Vector3::new(0.0, 0.0, -settings.gravity));
    rns_control::update_all(&gravity_model, &mut data, &q, &v);
    let mut res = &data.mass_matrix * (&v1 - &v) / settings.dt + &data.bias_velocity + &data.bias_gravity;
    for k in 0..model.n_joints() {
        res[6 + k] -= tau[k];
    }
    let mut j = Matrix6xX::zeros(model.nv());
    rns_control::frame_jacobian(&model, &data, model.frame_id("RARMEE").unwrap(), &mut j);
    res += j.row(0).transpose() * push;
    let mut weld_velocity = 0.0_f64;
    for (s, name) in PlantFrames::default().soles.iter().enumerate() {
        rns_control::frame_jacobian(&model, &data, model.frame_id(name).unwrap(), &mut j);
        res -= j.transpose() * w[s];
        weld_velocity = weld_velocity.max((&j * &v1).amax());
    }
    // Terms of 1..60 N; the solve is exact to rounding.
    assert!(res.amax() < 1e-9, "equation-of-motion residual {:.3e}\n{}", res.amax(), res.transpose());
    assert!(weld_velocity < 1e-12, "sole velocity at the step's Jacobian {weld_velocity:.3e}");
    // The bias took the soles back to their welds: 1 − β dt = 3e-4 of the ~1.3 mm offset is
    // left, plus the second-order error of the linearised weld (the offset is also a rotation).
    assert!(plant.foot_drift() < 1e-5, "{}", plant.foot_drift());
}

/// The shipped robot under its static holding torque (the controller at t = 0) stays put: no
/// motion, no drift, and the two soles carry exactly the weight with balanced moments.
#[test]
fn standing_still_the_welds_carry_the_weight() {
    let mut config =
        load_config(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/sandbox.toml"), &[]).unwrap();
    config.simulation.engine = Engine::Exact;
    let mut s = setup(&config).unwrap();
    let state = MeasuredState { q: &s.q, v: &s.v, hand_push_force: [Vector3::zeros(); 2] };
    let tau = s.controller.step(&s.model, &mut s.data, 0.0, &state).unwrap().tau_ref.clone();
    for _ in 0..1000 {
        s.plant.step(&tau).unwrap();
    }
    let (q, v) = read(s.plant.as_ref(), &s.model);
    // Rounding only (the holding torque and M, G agree to ~1e-14; 1000 steps).
    assert!(v.amax() < 1e-10, "moved: {:.3e}", v.amax());
    assert!(s.plant.foot_drift() < 1e-12, "{:.3e}", s.plant.foot_drift());
    let mut data = Data::new(&s.model);
    rns_control::update_all(&s.model, &mut data, &q, &v);
    let weight = s.model.total_mass() * config.simulation.gravity;
    let (mut f, mut n) = (Vector3::zeros(), Vector3::zeros());
    for (w, name) in s.plant.foot_wrenches().iter().zip(&PlantFrames::default().soles) {
        let p = data.frame_pose[s.model.frame_id(name).unwrap().index()].translation.vector;
        let fs = w.fixed_rows::<3>(0).into_owned();
        f += fs;
        n += w.fixed_rows::<3>(3) + (p - data.com).cross(&fs);
        assert!(fs.z > 0.3 * weight, "{name} carries {:.3} N of {weight:.3} N", fs.z);
    }
    assert!((f - Vector3::new(0.0, 0.0, weight)).amax() < 1e-9 * weight, "Σ f = {f:?}, m g = {weight}");
    assert!(n.amax() < 1e-9 * weight, "Σ moment about the CoM {n:?}");
}

/// Free flight (no gravity, no welds, no wall, no torque): the linear momentum and the angular
/// momentum about the CoM are constant in the continuous dynamics; the semi-implicit Euler step
/// keeps them to first order in dt (the error halves with dt) and small.
#[test]
fn free_flight_conserves_momentum_to_first_order() {
    let model = model();
    let q0 = q_init(&model);
    let mut r = rng(11);
    let v0 = DVector::from_fn(model.nv(), |_, _| 0.5 * r());
    let mut errors = Vec::new();
    for dt in [1e-3, 5e-4] {
        let settings = PlantSettings { dt, ..free_settings() };
        let mut plant = ExactPlant::new(&model, &q0, &settings).unwrap();
        plant.set_state(&q0, &v0).unwrap();
        let mut data = Data::new(&model);
        let momentum = |q: &Configuration, v: &DVector<f64>, data: &mut Data| {
            rns_control::update_all(&model, data, q, v);
            (data.momentum.fixed_rows::<3>(0).into_owned(), data.angular_momentum_com)
        };
        let (p0, l0) = momentum(&q0, &v0, &mut data);
        let tau = DVector::zeros(model.n_joints());
        for _ in 0..(0.5 / dt).round() as usize {
            plant.step(&tau).unwrap();
        }
        let (q, v) = read(&plant, &model);
        let (p, l) = momentum(&q, &v, &mut data);
        errors.push(((p - p0).norm() / p0.norm(), (l - l0).norm() / l0.norm()));
    }
    let (e1, e2) = (errors[0], errors[1]);
    for (a, b, what) in [(e1.0, e2.0, "linear momentum"), (e1.1, e2.1, "angular momentum about the CoM")] {
        assert!(a < 1e-3, "{what}: relative drift {a:.3e} over 0.5 s");
        let order = a / b;
        assert!(
            (1.7..2.3).contains(&order),
            "{what}: drift {a:.3e} at dt = 1 ms, {b:.3e} at 0.5 ms (ratio {order:.2})"
        );
    }
}

#[test]
fn it_refuses_what_it_cannot_simulate_and_bad_inputs() {
    let model = model();
    let q0 = q_init(&model);
    let mut s = PlantSettings::default();
    s.wall.model = WallModel::RapierContact;
    let e = ExactPlant::new(&model, &q0, &s).err().expect("no contact wall");
    assert!(matches!(e, PlantError::Unsupported { key: "wall.model", .. }), "{e}");
    assert!(e.to_string().contains("not supported by the exact plant"), "{e}");
    let mut s = PlantSettings::default();
    s.feet.model = rns_plant::FootModel::Contact;
    let e = ExactPlant::new(&model, &q0, &s).err().expect("no contact feet");
    assert!(matches!(e, PlantError::Unsupported { key: "feet.model", .. }), "{e}");
    let s = PlantSettings {
        joint_friction: vec![rns_plant::JointFriction { coulomb: 0.01, viscous: 0.0 }; model.n_joints()],
        ..PlantSettings::default()
    };
    let e = ExactPlant::new(&model, &q0, &s).err().expect("no joint friction");
    assert!(matches!(e, PlantError::Unsupported { key: "perturbation.friction", .. }), "{e}");
    let e = ExactPlant::new(&model, &q0, &PlantSettings { dt: 0.0, ..PlantSettings::default() }).err().unwrap();
    assert!(matches!(e, PlantError::Setting { key: "simulation.dt", .. }), "{e}");
    let e = ExactPlant::new(&model, &q0, &PlantSettings { substeps: 0, ..PlantSettings::default() }).err().unwrap();
    assert!(matches!(e, PlantError::Setting { key: "simulation.substeps", .. }), "{e}");

    // The explicit-damper limit: the same rule and the same numbers as the Rapier plant's.
    let exact = ExactPlant::new(&model, &q0, &PlantSettings::default()).unwrap();
    let rapier = RapierPlant::new(&model, &q0, &PlantSettings::default()).unwrap();
    for (k, (a, b)) in exact.joint_damper_limits().iter().zip(rapier.joint_damper_limits()).enumerate() {
        assert!((a - b).abs() <= 1e-9 * b, "joint {k}: {a} vs {b}");
    }
    let k_d = 1.01 * exact.max_stable_joint_damper();
    let e = ExactPlant::new(&model, &q0, &PlantSettings { joint_damper_kd: k_d, ..PlantSettings::default() })
        .err()
        .unwrap();
    assert!(matches!(e, PlantError::UnstableDamping { .. }), "{e}");

    let mut plant = ExactPlant::new(&model, &q0, &PlantSettings::default()).unwrap();
    let e = plant.step(&DVector::zeros(3)).unwrap_err();
    assert!(matches!(e, PlantError::Torque(_)) && e.to_string().contains("3 entries"), "{e}");
    let mut tau = DVector::zeros(model.n_joints());
    tau[4] = f64::NAN;
    let e = plant.step(&tau).unwrap_err();
    assert!(e.to_string().contains("RLEG5"), "{e}");
    let bad = Configuration { base: Isometry3::identity(), joints: DVector::zeros(2) };
    assert!(matches!(plant.set_state(&bad, &DVector::zeros(model.nv())), Err(PlantError::Configuration(_))));
}

/// A torque no weld can hold: the run stops with the time and the quantity.
#[test]
fn divergence_stops_with_the_time_and_the_quantity() {
    let model = model();
    let q0 = q_init(&model);
    let mut plant = ExactPlant::new(&model, &q0, &PlantSettings::default()).unwrap();
    let mut tau = DVector::zeros(model.n_joints());
    tau[3] = 1e4; // RLEG4, the right knee
    let mut err = None;
    for _ in 0..1000 {
        if let Err(e) = plant.step(&tau) {
            err = Some(e);
            break;
        }
    }
    let e = err.expect("diverges");
    let PlantError::Diverged { t, quantity } = &e else { panic!("{e}") };
    assert!(*t > 0.0 && *t < 1.0, "{e}");
    assert!(quantity.contains("sole") || quantity.contains("non-finite") || quantity.contains("singular"), "{e}");
}

#[test]
fn same_inputs_give_bit_identical_states() {
    let model = model();
    let q0 = q_init(&model);
    let run = || {
        let mut plant = ExactPlant::new(&model, &q0, &PlantSettings::default()).unwrap();
        let tau = DVector::from_fn(model.n_joints(), |i, _| 0.01 * (i as f64).sin());
        for _ in 0..300 {
            plant.step(&tau).unwrap();
        }
        read(&plant, &model)
    };
    let (a, b) = (run(), run());
    assert!(a.0 == b.0 && a.1 == b.1);
}
