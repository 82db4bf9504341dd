//! The contact-QP distribution: its solutions satisfy the contact constraints, it returns the
//! paper's wrenches when those are feasible, it relaxes infeasible requests in the documented
//! order, and the controller's references still satisfy the equation of motion (1).

use nalgebra::{DVector, Isometry3, Matrix3, Matrix6xX, Translation3, UnitQuaternion, Vector2, Vector3, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rns_control::controller::{
    ContactQp, ContactQpInput, ControllerError, Distribution, Gains, MeasuredState, QpSettings, Relaxation,
    RnsController, StepReport, TorsionModel,
};
use rns_control::sole::rectangle_torsion_rows;
use rns_control::task::TaskSpec;
use rns_control::{Configuration, Data, Model, SolePolygon};

use crate::model_support;

fn random_state(model: &Model, rng: &mut ChaCha8Rng) -> (Configuration, DVector<f64>) {
    let mut q = model_support::wiping_posture(model);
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

fn qp_gains(settings: QpSettings) -> Gains {
    Gains { distribution: Distribution::Qp, qp: settings, ..Gains::default() }
}

fn controller(model: &Model, data: &mut Data, gains: Gains) -> RnsController {
    let q0 = model_support::wiping_posture(model);
    let v0 = DVector::zeros(model.nv());
    RnsController::new(model, data, gains, &TaskSpec::default(), &q0, &v0).expect("controller builds")
}

fn polygons(model: &Model) -> [SolePolygon; 2] {
    [
        model.sole_polygon(model.frame_id("RLEGEE").unwrap()).unwrap(),
        model.sole_polygon(model.frame_id("LLEGEE").unwrap()).unwrap(),
    ]
}

/// The QP input of the step that produced `r` (what the controller hands the QP).
fn input_of(ctl: &RnsController, data: &Data, q: &Configuration, r: &StepReport) -> ContactQpInput {
    let frames = ctl.frames();
    let rb = q.base.translation.vector;
    let pos = |k: usize| data.frame_pose[frames[k].index()].translation.vector - rb;
    let rot = |k: usize| *data.frame_pose[frames[k].index()].rotation.to_rotation_matrix().matrix();
    let mut feet = r.impressed_wrench;
    for h in 0..2 {
        let f = r.hand_force_ref[h];
        let n = pos(2 + h).cross(&f);
        feet -= Vector6::new(f.x, f.y, f.z, n.x, n.y, n.z);
    }
    ContactQpInput {
        sole_rotation: [rot(0), rot(1)],
        sole_offset: [pos(0), pos(1)],
        feet_wrench: feet,
        target: r.foot_wrench_paper,
    }
}

/// Contact quantities of a world-axes foot wrench, computed from the definitions (not from the
/// QP's rows): normal force, friction use ‖f_t‖/f_n, CoP distance inside the polygon, |n_z|/f_n.
struct Contact {
    fz: f64,
    friction_use: f64,
    cop_margin: f64,
    torsion: f64,
}

fn contact(rotation: &Matrix3<f64>, w: &Vector6<f64>, polygon: &SolePolygon) -> Contact {
    let f = rotation.transpose() * w.fixed_rows::<3>(0);
    let n = rotation.transpose() * w.fixed_rows::<3>(3);
    let cop = Vector2::new(-n.y / f.z, n.x / f.z);
    Contact {
        fz: f.z,
        friction_use: f.x.hypot(f.y) / f.z,
        cop_margin: polygon.signed_distance(&cop),
        torsion: n.z.abs() / f.z,
    }
}

/// Checks the output against every constraint that `relaxed` keeps, to the solver's tolerance:
/// 1e-6 N on forces (2e-6 N on the friction cone, which the soft stage meets to ~1.1e-6 N at
/// f_z = f_min) and 1e-6 N·m on the CoP and torsion rows (the interior point stops at 1e-8
/// relative on data of size ≤ 1e2), and the equality to 1e-9 relative (it is projected exactly).
fn assert_constraints(
    s: &QpSettings,
    input: &ContactQpInput,
    w: &[Vector6<f64>; 2],
    relaxed: Relaxation,
    p: &[SolePolygon; 2],
) {
    for k in 0..2 {
        let c = contact(&input.sole_rotation[k], &w[k], &p[k]);
        assert!(c.fz >= s.min_normal_force - 1e-6, "foot {k}: f_z = {} < f_min ({relaxed:?})", c.fz);
        assert!(
            (c.friction_use - s.friction_coefficient) * c.fz <= 2e-6,
            "foot {k}: friction use {} at f_z = {} ({relaxed:?})",
            c.friction_use,
            c.fz
        );
        // CoP and torsion in moment units (N·m): at f_z = f_min the CoP itself is ill-defined.
        let margin = if relaxed >= Relaxation::CopMargin { 0.0 } else { s.cop_margin };
        let cop = (c.cop_margin - margin) * c.fz;
        assert!(cop >= -1e-6, "foot {k}: CoP {} m inside, needs {margin} (f_z = {}, {relaxed:?})", c.cop_margin, c.fz);
        if s.torsional_friction {
            match s.torsion_model {
                TorsionModel::Coefficient => {
                    let excess = (c.torsion - s.torsion_coefficient) * c.fz;
                    assert!(excess <= 1e-6, "foot {k}: |n_z|/f_z = {} ({relaxed:?})", c.torsion);
                }
                TorsionModel::Rectangle => {
                    let r = input.sole_rotation[k].transpose();
                    let (f, n) = (r * w[k].fixed_rows::<3>(0), r * w[k].fixed_rows::<3>(3));
                    let y = [f.x, f.y, f.z, n.x, n.y, n.z];
                    let (centre, half) = p[k].bounding_rectangle();
                    let mu = s.friction_coefficient / std::f64::consts::SQRT_2;
                    for a in rectangle_torsion_rows(&centre, &half, mu) {
                        let v: f64 = a.iter().zip(&y).map(|(a, y)| a * y).sum();
                        assert!(v <= 1e-6, "foot {k}: torsion row {a:?} = {v} > 0 ({relaxed:?})");
                    }
                }
            }
        }
    }
    let mut sum = -input.feet_wrench;
    for k in 0..2 {
        let f = w[k].fixed_rows::<3>(0).into_owned();
        let n = w[k].fixed_rows::<3>(3) + input.sole_offset[k].cross(&f);
        sum += Vector6::new(f.x, f.y, f.z, n.x, n.y, n.z);
    }
    if relaxed < Relaxation::MomentumRate {
        let scale = input.feet_wrench.amax().max(1.0);
        assert!(sum.amax() < 1e-9 * scale, "Σ wrenches misses 𝓕_feet by {:e} ({relaxed:?})", sum.amax());
    }
}

/// At random states and random extra wrenches (so that every constraint becomes active somewhere),
/// the solver's answer satisfies the constraints of its relaxation level.
#[test]
fn qp_solutions_satisfy_the_constraints_at_random_states() {
    let model = model_support::hoap2();
    let mut data = Data::new(&model);
    let settings = QpSettings::default();
    let mut ctl = controller(&model, &mut data, qp_gains(settings.clone()));
    let polys = polygons(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut seen = std::collections::BTreeMap::new();
    for _ in 0..60 {
        let (q, v) = random_state(&model, &mut rng);
        let push = [Vector3::new(rng.random_range(0.0..4.0), 0.0, 0.0), Vector3::zeros()];
        let r =
            ctl.step(&model, &mut data, 3.0, &MeasuredState { q: &q, v: &v, hand_push_force: push }).unwrap().clone();
        let mut input = input_of(&ctl, &data, &q, &r);
        // A random push on the robot: ±4 N, ±0.4 N·m of moment about the waist.
        for i in 0..3 {
            input.feet_wrench[i] += rng.random_range(-4.0..4.0);
            input.feet_wrench[3 + i] += rng.random_range(-0.4..0.4);
        }
        let mut qp = ContactQp::new(&settings, polys.clone(), &input).unwrap();
        let out = qp.solve(&input);
        assert!(out.solved);
        *seen.entry(out.relaxed).or_insert(0) += 1;
        assert_ne!(out.relaxed, Relaxation::SolverFailed);
        assert_constraints(&settings, &input, &out.foot_wrench, out.relaxed, &polys);
        // The controller's own step satisfies them too.
        assert_constraints(&settings, &input_of(&ctl, &data, &q, &r), &r.foot_wrench_ref, r.qp.relaxed, &polys);
    }
    // The random pushes exercise the hard problem and both relaxations.
    assert_eq!(seen.len(), 3, "relaxation levels seen: {seen:?}");
}

/// When the paper's wrenches are feasible they are the unique optimum: `distribute` returns them
/// as they are, and the solver finds them to its tolerance.
#[test]
fn a_feasible_paper_distribution_is_returned() {
    let model = model_support::hoap2();
    let mut data = Data::new(&model);
    let settings = QpSettings::default();
    let mut ctl = controller(&model, &mut data, qp_gains(settings.clone()));
    let mut paper = controller(&model, &mut Data::new(&model), Gains::default());
    let polys = polygons(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut checked = 0;
    for trial in 0..40 {
        let mut q = model_support::wiping_posture(&model);
        for j in 0..model.n_joints() {
            q.joints[j] += rng.random_range(-0.03..0.03);
        }
        let v = DVector::from_fn(model.nv(), |_, _| rng.random_range(-0.05..0.05));
        let state = MeasuredState {
            q: &q,
            v: &v,
            hand_push_force: [Vector3::new(rng.random_range(0.0..3.0), 0.0, 0.0), Vector3::zeros()],
        };
        let t = rng.random_range(0.0..12.0);
        let r = ctl.step(&model, &mut data, t, &state).unwrap().clone();
        let input = input_of(&ctl, &data, &q, &r);
        let qp = ctl.contact_qp().unwrap();
        if !qp.is_feasible(&input, &input.target) {
            continue;
        }
        checked += 1;
        // The controller's step: bit for bit the paper's, no solve.
        assert!(!r.qp.solved && r.qp.relaxed == Relaxation::None);
        assert_eq!(r.foot_wrench_ref, r.foot_wrench_paper);
        let p = paper.step(&model, &mut Data::new(&model), t, &state).unwrap();
        assert_eq!(r.tau_ref, p.tau_ref, "trial {trial}: τ differs from the pseudo-inverse controller");
        // The solver, forced to run, lands on the same wrenches.
        let mut fresh = ContactQp::new(&settings, polys.clone(), &input).unwrap();
        let out = fresh.solve(&input);
        assert_eq!(out.relaxed, Relaxation::None);
        for k in 0..2 {
            let d = (out.foot_wrench[k] - input.target[k]).amax();
            assert!(d < 1e-6 * input.target[k].amax().max(1.0), "trial {trial} foot {k}: solver differs by {d:e}");
        }
    }
    assert!(checked >= 20, "only {checked} feasible cases");
}

/// Both soles flat under the waist, standing posture: a request of the given extra wrench on top
/// of carrying the weight evenly.
fn standing_input(model: &Model, extra: Vector6<f64>) -> ContactQpInput {
    let mut data = Data::new(model);
    let q = model_support::wiping_posture(model);
    rns_control::update_all(model, &mut data, &q, &DVector::zeros(model.nv()));
    let pos = |name: &str| data.frame_pose[model.frame_id(name).unwrap().index()].translation.vector;
    let offsets = [pos("RLEGEE"), pos("LLEGEE")];
    let half = 0.5 * model.total_mass() * 9.81;
    let mut feet = extra;
    let mut target = [Vector6::zeros(); 2];
    for k in 0..2 {
        let f = Vector3::new(0.0, 0.0, half);
        let n = offsets[k].cross(&f);
        feet += Vector6::new(f.x, f.y, f.z, n.x, n.y, n.z);
        target[k] = Vector6::new(0.0, 0.0, half, 0.0, 0.0, 0.0);
    }
    // The paper would split the extra wrench evenly, as forces at the soles plus moments.
    for k in 0..2 {
        target[k] += extra * 0.5;
    }
    ContactQpInput { sole_rotation: [Matrix3::identity(); 2], sole_offset: offsets, feet_wrench: feet, target }
}

/// Each request needs exactly one more relaxation than the previous one, and gets it.
#[test]
fn infeasible_requests_relax_in_the_documented_order() {
    let model = model_support::hoap2();
    let polys = polygons(&model);
    let settings = QpSettings::default();
    let weight = model.total_mass() * 9.81;
    let cases = [
        // A small yaw moment: feasible as it is.
        (Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.1), Relaxation::None),
        // 2.5 N·m of yaw: more than friction (μ f_z at ±39 mm) plus torsion (γ f_z) can give;
        // without the torsional limit it is feasible.
        (Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 2.5), Relaxation::MomentumRate),
        // The net CoP 55 mm ahead of the ankles: inside the soles (58 mm), not the 5 mm margin.
        (Vector6::new(0.0, 0.0, 0.0, 0.0, -0.055 * weight, 0.0), Relaxation::CopMargin),
        // The net CoP 70 mm ahead: outside the soles, the momentum rate must give.
        (Vector6::new(0.0, 0.0, 0.0, 0.0, -0.070 * weight, 0.0), Relaxation::MomentumRate),
        // A pull: the feet would have to lift the robot off the floor.
        (Vector6::new(0.0, 0.0, -1.5 * weight, 0.0, 0.0, 0.0), Relaxation::MomentumRate),
        // Too much sideways force for μ = 0.5.
        (Vector6::new(0.0, 0.6 * weight, 0.0, 0.0, 0.0, 0.0), Relaxation::MomentumRate),
    ];
    for (extra, want) in cases {
        let input = standing_input(&model, extra);
        let mut qp = ContactQp::new(&settings, polys.clone(), &input).unwrap();
        let out = qp.distribute(&input);
        assert_eq!(out.relaxed, want, "extra wrench {extra:?}");
        assert_constraints(&settings, &input, &out.foot_wrench, out.relaxed, &polys);
        // The relaxation is the last resort: with it undone, the problem really is infeasible.
        if want == Relaxation::MomentumRate {
            assert!(out.wrench_residual.amax() > 1e-3, "residual {:?}", out.wrench_residual);
        } else {
            assert_eq!(out.wrench_residual, Vector6::zeros());
        }
        // Without torsional friction the yaw case needs nothing.
        if extra[5] > 1.0 {
            let free = QpSettings { torsional_friction: false, ..settings.clone() };
            let out = ContactQp::new(&free, polys.clone(), &input).unwrap().distribute(&input);
            assert_eq!(out.relaxed, Relaxation::None);
        }
    }
    // The momentum relaxation keeps the contacts and gives the closest wrench: a CoP 70 mm ahead
    // ends on the toe edge of both soles.
    let input = standing_input(&model, Vector6::new(0.0, 0.0, 0.0, 0.0, -0.070 * weight, 0.0));
    let out = ContactQp::new(&settings, polys.clone(), &input).unwrap().distribute(&input);
    for k in 0..2 {
        let c = contact(&Matrix3::identity(), &out.foot_wrench[k], &polys[k]);
        assert!(c.cop_margin.abs() < 1e-6, "foot {k}: CoP {} m from the edge", c.cop_margin);
    }
}

/// The triple (ν̇^ref, wrenches, τ^ref) of the qp controller satisfies eq. (1), also in steps where
/// the QP moved the wrenches or relaxed the momentum rate (then for the achieved momentum rate).
#[test]
fn qp_references_satisfy_the_equation_of_motion() {
    let model = model_support::hoap2();
    let mut data = Data::new(&model);
    // A wide margin makes the QP active at many random states.
    let settings = QpSettings { cop_margin: 0.02, ..QpSettings::default() };
    let mut ctl = controller(&model, &mut data, qp_gains(settings));
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let nv = model.nv();
    let mut jac = Matrix6xX::zeros(nv);
    let mut levels = std::collections::BTreeSet::new();
    for trial in 0..40 {
        let (q, v) = random_state(&model, &mut rng);
        let push = [Vector3::new(rng.random_range(0.0..4.0), 0.0, 0.0), Vector3::zeros()];
        let t = rng.random_range(0.0..12.0);
        let r = ctl.step(&model, &mut data, t, &MeasuredState { q: &q, v: &v, hand_push_force: push }).unwrap().clone();
        levels.insert((r.qp.solved, r.qp.relaxed));
        let (lhs, rhs) = model_support::equation_of_motion_sides(&model, &data, &r, ctl.frames(), &mut jac);
        let e = (&lhs - &rhs).amax() / lhs.amax().max(rhs.amax()).max(1.0);
        assert!(e < 1e-9, "trial {trial} ({:?}): EOM residual {e:e}", r.qp.relaxed);
        let achieved = r.momentum_rate_ref + r.qp.wrench_residual;
        let top = data.mass_matrix.rows(0, 6) * &r.acceleration_ref + data.bias_velocity.rows(0, 6);
        let err = (top - achieved).amax() / achieved.amax().max(1.0);
        assert!(err < 1e-9, "trial {trial}: momentum-rate residual {err:e}");
    }
    assert!(levels.iter().any(|&(solved, _)| solved), "the QP never had to solve: {levels:?}");
    assert!(levels.iter().any(|&(solved, _)| !solved), "the paper's wrenches were never feasible: {levels:?}");
}

#[test]
fn bad_qp_settings_are_errors_naming_the_key() {
    let model = model_support::hoap2();
    let mut data = Data::new(&model);
    let q0 = model_support::wiping_posture(&model);
    let v0 = DVector::zeros(model.nv());
    let build = |s: QpSettings, data: &mut Data| {
        RnsController::new(&model, data, qp_gains(s), &TaskSpec::default(), &q0, &v0).err().map(|e| e.to_string())
    };
    let d = QpSettings::default;
    let msg = build(QpSettings { friction_coefficient: 0.0, ..d() }, &mut data).unwrap();
    assert!(msg.contains("controller.qp.friction_coefficient = 0") && msg.contains("0 < μ ≤ 10"), "{msg}");
    let msg = build(QpSettings { min_normal_force: -1.0, ..d() }, &mut data).unwrap();
    assert!(msg.contains("controller.qp.min_normal_force = -1"), "{msg}");
    let msg = build(QpSettings { moment_weight: 0.0, ..d() }, &mut data).unwrap();
    assert!(msg.contains("controller.qp.moment_weight = 0"), "{msg}");
    let msg = build(QpSettings { cop_margin: 0.04, ..d() }, &mut data).unwrap();
    assert!(msg.contains("controller.qp.cop_margin") && msg.contains("inradius 0.0315"), "{msg}");
    let msg = build(QpSettings { right_sole: vec![[0.0, 0.0], [0.1, 0.0]], ..d() }, &mut data).unwrap();
    assert!(msg.contains("controller.qp.right_sole") && msg.contains("at least 3"), "{msg}");
    // A valid override replaces the URDF polygon.
    let small = vec![[-0.02, -0.02], [0.02, -0.02], [0.02, 0.02], [-0.02, 0.02]];
    let ctl = RnsController::new(
        &model,
        &mut data,
        qp_gains(QpSettings { left_sole: small, ..d() }),
        &TaskSpec::default(),
        &q0,
        &v0,
    )
    .unwrap();
    assert!((ctl.contact_qp().unwrap().polygons()[1].inradius() - 0.02).abs() < 1e-12);
    // The pseudo-inverse controller checks the QP settings too (they are part of the gains).
    let g = Gains { qp: QpSettings { friction_coefficient: f64::NAN, ..d() }, ..Gains::default() };
    let err = RnsController::new(&model, &mut data, g, &TaskSpec::default(), &q0, &v0).err().unwrap();
    assert!(matches!(err, ControllerError::BadQpSetting { .. }), "{err}");
}
