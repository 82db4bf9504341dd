//! Identities of the RNS controller step (paper eqs. 1, 3, 5, 13–15) at random states of HOAP-2.

use nalgebra::{DVector, Isometry3, Matrix6xX, Translation3, UnitQuaternion, Vector3, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rns_control::controller::{internal_force_map, ControllerError, Gains, MeasuredState, RnsController};
use rns_control::task::TaskSpec;
use rns_control::{frame_jacobian, rnea, Configuration, Data, Model};

use crate::model_support;

fn model() -> Model {
    model_support::hoap2()
}

fn posture(model: &Model) -> Configuration {
    model_support::wiping_posture(model)
}

fn random_state(model: &Model, rng: &mut ChaCha8Rng) -> (Configuration, DVector<f64>) {
    let mut q = posture(model);
    for j in 0..model.n_joints() {
        q.joints[j] += rng.random_range(-0.2..0.2);
    }
    let axis = Vector3::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
    q.base = Isometry3::from_parts(
        Translation3::new(rng.random_range(-0.05..0.05), rng.random_range(-0.05..0.05), rng.random_range(-0.05..0.05)),
        UnitQuaternion::from_scaled_axis(axis * 0.1),
    );
    let v = DVector::from_fn(model.nv(), |_, _| rng.random_range(-0.5..0.5));
    (q, v)
}

fn controller(model: &Model, data: &mut Data, gains: Gains) -> RnsController {
    let q0 = posture(model);
    let v0 = DVector::zeros(model.nv());
    RnsController::new(model, data, gains, &TaskSpec::default(), &q0, &v0).expect("controller builds")
}

fn rel_err(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).amax() / a.amax().max(b.amax()).max(1.0)
}

/// The triple (ν̇^ref, end-link wrenches, τ^ref) satisfies the full equation of motion (1):
/// M ν̇ + C + G = [F_B; τ] + Σ_feet J_Fᵀ 𝓕_F + Σ_hands J_Hᵀ f_H. Everything is computed in f64
/// from quantities of size ≤ 1e2, so 1e-9 relative leaves six orders of margin over rounding.
#[test]
fn references_satisfy_the_equation_of_motion() {
    let model = model();
    let mut data = Data::new(&model);
    let mut ctl = controller(&model, &mut data, Gains::default());
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let nv = model.nv();
    let mut jac = Matrix6xX::zeros(nv);
    for trial in 0..20 {
        let (q, v) = random_state(&model, &mut rng);
        let push = [Vector3::new(rng.random_range(0.0..4.0), 0.0, 0.0), Vector3::zeros()];
        let t = rng.random_range(0.0..12.0);
        let r = ctl.step(&model, &mut data, t, &MeasuredState { q: &q, v: &v, hand_push_force: push }).unwrap().clone();
        let (lhs, rhs) = model_support::equation_of_motion_sides(&model, &data, &r, ctl.frames(), &mut jac);
        let e = rel_err(&lhs, &rhs);
        assert!(e < 1e-9, "trial {trial}: EOM residual {e:e}");
        // [M_B M_Bl] ν̇^ref + C_B = 𝓛̇^ref + F_B (F_B = 0).
        let top = data.mass_matrix.rows(0, 6) * &r.acceleration_ref + data.bias_velocity.rows(0, 6);
        let err = (top - r.momentum_rate_ref).amax() / r.momentum_rate_ref.amax().max(1.0);
        assert!(err < 1e-9, "trial {trial}: momentum-rate residual {err:e}");
    }
}

/// The null-space term of (5) changes no momentum rate: with a different joint damper (which
/// changes [V̇_Bn; θ̈_n] of (12)) the acceleration references change but M_BBl ν̇^ref does not.
#[test]
fn null_space_term_changes_no_momentum_rate() {
    let model = model();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..10 {
        let (q, v) = random_state(&model, &mut rng);
        let state = MeasuredState { q: &q, v: &v, hand_push_force: [Vector3::new(1.0, 0.0, 0.0), Vector3::zeros()] };
        let mut out = Vec::new();
        for k_d in [0.0, 50.0] {
            let mut data = Data::new(&model);
            let mut ctl = controller(&model, &mut data, Gains { k_d, ..Gains::default() });
            let r = ctl.step(&model, &mut data, 3.0, &state).unwrap().clone();
            let rate = data.mass_matrix.rows(0, 6) * &r.acceleration_ref;
            out.push((r.acceleration_ref.clone(), rate, r.null_space_acceleration.clone()));
        }
        assert!((&out[0].2 - &out[1].2).amax() > 1.0, "the damper must change the null-space vector");
        assert!((&out[0].0 - &out[1].0).amax() > 1e-3, "and the acceleration references");
        let d = (&out[0].1 - &out[1].1).amax() / out[0].1.amax().max(1.0);
        assert!(d < 1e-10, "momentum rate changed by {d:e}");
    }
}

/// (13)(14): P_f E = 0; the distributed wrenches give back 𝓕_imp = 𝓛̇^ref + G_B on B; the hands'
/// reference forces equal S_H f_H^ref along force axes and vanish along motion axes.
#[test]
fn wrench_distribution_identities() {
    let model = model();
    let mut data = Data::new(&model);
    let mut ctl = controller(&model, &mut data, Gains::default());
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..20 {
        let (q, v) = random_state(&model, &mut rng);
        let push = [Vector3::new(rng.random_range(0.0..4.0), 0.0, 0.0), Vector3::zeros()];
        let r =
            ctl.step(&model, &mut data, 4.0, &MeasuredState { q: &q, v: &v, hand_push_force: push }).unwrap().clone();
        let frames = ctl.frames();
        let rb = q.base.translation.vector;
        let pos: [Vector3<f64>; 4] =
            std::array::from_fn(|k| data.frame_pose[frames[k].index()].translation.vector - rb);
        let e = internal_force_map(&pos);
        for c in 0..6 {
            let (mut f, mut n) = (Vector3::zeros(), Vector3::zeros());
            for k in 0..4 {
                let fk = e.fixed_view::<3, 1>(3 * k, c).into_owned();
                f += fk;
                n += pos[k].cross(&fk);
            }
            assert!(f.norm() < 1e-12 && n.norm() < 1e-12, "P_f E ≠ 0 in column {c}");
        }
        // Σ [f; n + r × f] over the end links = 𝓕_imp.
        let mut w = Vector6::zeros();
        let forces = [
            r.foot_wrench_ref[0].fixed_rows::<3>(0).into_owned(),
            r.foot_wrench_ref[1].fixed_rows::<3>(0).into_owned(),
            r.hand_force_ref[0],
            r.hand_force_ref[1],
        ];
        let moments = [
            r.foot_wrench_ref[0].fixed_rows::<3>(3).into_owned(),
            r.foot_wrench_ref[1].fixed_rows::<3>(3).into_owned(),
            Vector3::zeros(),
            Vector3::zeros(),
        ];
        for k in 0..4 {
            let top = w.fixed_rows::<3>(0) + forces[k];
            w.fixed_rows_mut::<3>(0).copy_from(&top);
            let bottom = w.fixed_rows::<3>(3) + moments[k] + pos[k].cross(&forces[k]);
            w.fixed_rows_mut::<3>(3).copy_from(&bottom);
        }
        let err = (w - r.impressed_wrench).amax() / r.impressed_wrench.amax();
        assert!(err < 1e-10, "distributed wrenches miss 𝓕_imp by {err:e}");
        // Right hand: x force-controlled, y, z motion; left hand: all motion.
        let sel = r.hand_force_feedback[0];
        assert!((r.hand_force_ref[0].x - sel.x).abs() < 1e-9, "{} vs {}", r.hand_force_ref[0].x, sel.x);
        assert!(r.hand_force_ref[0].y.abs() < 1e-9 && r.hand_force_ref[0].z.abs() < 1e-9);
        assert!(r.hand_force_ref[1].norm() < 1e-9);
    }
}

/// At rest in the initial posture, desired values equal to the current ones: 𝓛̇^ref = 0, ν̇^ref = 0 and
/// τ^ref is the static torque that holds the robot: g_l − J_Fᵀ 𝓕_F^ref with the feet carrying the weight
/// (RNEA at zero velocity and acceleration gives g_l).
#[test]
fn static_holding_torque_at_rest() {
    let model = model();
    let mut data = Data::new(&model);
    let mut ctl = controller(&model, &mut data, Gains::default());
    let q = posture(&model);
    let v = DVector::zeros(model.nv());
    let r = ctl
        .step(&model, &mut data, 0.0, &MeasuredState { q: &q, v: &v, hand_push_force: [Vector3::zeros(); 2] })
        .unwrap()
        .clone();
    assert!(r.momentum_rate_ref.amax() < 1e-12);
    assert!(r.acceleration_ref.amax() < 1e-12);
    rnea(&model, &mut data, &q, &v, &DVector::zeros(model.nv()));
    let mut expected = data.tau.rows(6, model.n_joints()).into_owned();
    let mut jac = Matrix6xX::zeros(model.nv());
    for k in 0..2 {
        frame_jacobian(&model, &data, ctl.frames()[k], &mut jac);
        expected -= jac.columns(6, model.n_joints()).transpose() * r.foot_wrench_ref[k];
    }
    assert!((&r.tau_ref - &expected).amax() < 1e-10, "τ^ref ≠ static torque");
    // The feet carry the whole weight: Σ f_z = m g.
    let fz = r.foot_wrench_ref[0].z + r.foot_wrench_ref[1].z;
    let weight = model.total_mass() * 9.81;
    assert!((fz - weight).abs() < 1e-9 * weight, "feet carry {fz} N, weight {weight} N");
    // Hands carry nothing.
    assert!(r.hand_force_ref[0].norm() < 1e-9 && r.hand_force_ref[1].norm() < 1e-9);
}

#[test]
fn bad_gains_and_states_are_errors() {
    let model = model();
    let mut data = Data::new(&model);
    let q0 = posture(&model);
    let v0 = DVector::zeros(model.nv());
    let spec = TaskSpec::default();
    let build = |gains: Gains, spec: &TaskSpec, data: &mut Data| {
        RnsController::new(&model, data, gains, spec, &q0, &v0).err().map(|e| e.to_string())
    };
    let mut g = Gains::default();
    g.k_pv[1] = -3.0;
    assert!(build(g, &spec, &mut data).unwrap().contains("controller.k_pv[1] = -3"));
    let g = Gains { k_d: f64::NAN, ..Gains::default() };
    assert!(build(g, &spec, &mut data).unwrap().contains("controller.k_d = NaN"));
    let mut g = Gains::default();
    g.right_hand.force_axes[2] = 2;
    assert!(build(g, &spec, &mut data).unwrap().contains("controller.right_hand.force_axes[2] = 2"));
    let mut s = TaskSpec::default();
    s.left_hand.frame = "LHAND".into();
    let msg = build(Gains::default(), &s, &mut data).unwrap();
    assert!(msg.contains("task.left_hand.frame") && msg.contains("LHAND"), "{msg}");
    let mut s = TaskSpec::default();
    s.com.y[1].start = 4.0;
    let msg = build(Gains::default(), &s, &mut data).unwrap();
    assert!(msg.contains("task.com.y[1]"), "{msg}");

    let mut ctl = controller(&model, &mut data, Gains::default());
    let mut v = v0.clone();
    v[8] = f64::NAN;
    let err = ctl
        .step(&model, &mut data, 1.5, &MeasuredState { q: &q0, v: &v, hand_push_force: [Vector3::zeros(); 2] })
        .unwrap_err();
    assert_eq!(err, ControllerError::NonFiniteState { t: 1.5, what: "velocity" });
    assert!(err.to_string().contains("t = 1.5 s"));
    let short = DVector::zeros(3);
    let err = ctl
        .step(&model, &mut data, 0.0, &MeasuredState { q: &q0, v: &short, hand_push_force: [Vector3::zeros(); 2] })
        .unwrap_err();
    assert!(matches!(err, ControllerError::StateSize { .. }));
}

/// Friction compensation (docs/controller.md, "Friction compensation"): `"model"` puts the
/// expected friction `−μ̂ F_n^des û` on the motion axes of the right hand's `f_H^ref` (û the
/// desired sliding direction, up at t = 2.5 s of the stroke), `"measured"` the measured
/// tangential force on the hand; the force axis and the left hand keep the paper's references,
/// `"off"` ignores the tangential measurement bit for bit, and with either compensation the
/// references still satisfy the equation of motion (1).
#[test]
fn friction_compensation_goes_into_the_hand_wrench() {
    use rns_control::controller::FrictionCompensation;
    let model = model();
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let nv = model.nv();
    let mut jac = Matrix6xX::zeros(nv);
    let with = |mode, mu_hat| {
        let mut g = Gains::default();
        g.right_hand.friction_compensation = mode;
        g.right_hand.friction_coefficient = mu_hat;
        g
    };
    for _ in 0..5 {
        let (q, v) = random_state(&model, &mut rng);
        let measured = [Vector3::new(1.6, 0.1, -0.4), Vector3::zeros()];
        let normal_only = [Vector3::new(1.6, 0.0, 0.0), Vector3::zeros()];
        let step = |gains: Gains, push: [Vector3<f64>; 2], data: &mut Data| {
            let mut ctl = controller(&model, data, gains);
            let r =
                ctl.step(&model, data, 2.5, &MeasuredState { q: &q, v: &v, hand_push_force: push }).unwrap().clone();
            (r, ctl.frames())
        };
        let mut data = Data::new(&model);
        let (off, _) = step(with(FrictionCompensation::Off, 0.7), measured, &mut data);
        let (paper, _) = step(Gains::default(), normal_only, &mut data);
        assert!(off.tau_ref.iter().zip(paper.tau_ref.iter()).all(|(a, b)| a.to_bits() == b.to_bits()));
        assert_eq!(off.hand_friction_compensation[0], Vector3::zeros());
        for (mode, expect) in [
            (FrictionCompensation::Model, Vector3::new(0.0, 0.0, -0.3 * paper.hand_push_force_desired[0].x)),
            (FrictionCompensation::Measured, Vector3::new(0.0, -0.1, 0.4)),
        ] {
            let (r, frames) = step(with(mode, 0.3), measured, &mut data);
            assert!(paper.hand_push_force_desired[0].x > 1.0, "the hand presses at 2.5 s");
            assert!(
                (r.hand_friction_compensation[0] - expect).norm() < 1e-12,
                "{mode:?}: {}",
                r.hand_friction_compensation[0]
            );
            let f = r.hand_force_ref[0];
            assert!((f.x - paper.hand_force_ref[0].x).abs() < 1e-9, "{mode:?}: the force axis moved");
            assert!((f.y - expect.y).abs() < 1e-9 && (f.z - expect.z).abs() < 1e-9, "{mode:?}: f_H^ref = {f}");
            assert!(r.hand_force_ref[1].norm() < 1e-9, "{mode:?}: the left hand");
            // (1) with the compensated hand force.
            let (lhs, rhs) = model_support::equation_of_motion_sides(&model, &data, &r, frames, &mut jac);
            let e = rel_err(&lhs, &rhs);
            assert!(e < 1e-9, "{mode:?}: EOM residual {e:e}");
        }
    }
}
