//! The 6-row hand task (`task.*_hand.axes = "pose"`): refused on HOAP-2's 4-joint arms; on HOAP-2
//! with two wrist joints added to each arm (6-joint arms, a test-only URDF) the identities of the
//! step hold with 6 rows per hand, the rotational Jacobian rows match finite differences of the
//! hand orientation, the step allocates nothing, and in a closed loop on the exact model the
//! orientation is held while the hand wipes and pushes, where `position` lets it drift.

use nalgebra::{DMatrix, DVector, Isometry3, Matrix6xX, Translation3, UnitQuaternion, Vector3, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rns_control::controller::{ControllerError, Distribution, Gains, MeasuredState, RnsController, StepReport};
use rns_control::task::{HandAxes, TaskSpec};
use rns_control::{frame_jacobian, frame_jacobian_dot_times_v, Configuration, Data, FrameId, Model};

use crate::model_support;

/// Two wrist joints of one arm, inserted between the forearm `{side}ARM4` and the hand frame
/// `{side}ARMEE`: a forearm roll about x at `roll_at` along the forearm, a wrist yaw about z 2 cm
/// further, and a small hand link. The hand frame keeps its place at zero wrist angles.
fn wrist(side: char, roll_at: f64, hand_x: f64) -> (String, String) {
    let joints = format!(
        r#"
  <joint name="{side}WR1" type="revolute">
    <parent link="{side}ARM4"/><child link="{side}WR1"/>
    <origin xyz="{roll_at} 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-1.5" upper="1.5" effort="10" velocity="6"/>
    <rns:armature value="0.0187"/>
  </joint>
  <link name="{side}WR1">
    <inertial><origin xyz="0.01 0 0"/><mass value="0.03"/>
      <inertia ixx="4e-6" ixy="0" ixz="0" iyy="6e-6" iyz="0" izz="6e-6"/></inertial>
  </link>
  <joint name="{side}WR2" type="revolute">
    <parent link="{side}WR1"/><child link="{side}WR2"/>
    <origin xyz="0.02 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.5" upper="1.5" effort="10" velocity="6"/>
    <rns:armature value="0.0187"/>
  </joint>
  <link name="{side}WR2">
    <inertial><origin xyz="0.015 0 -0.003"/><mass value="0.06"/>
      <inertia ixx="1.2e-5" ixy="0" ixz="0" iyy="2e-5" iyz="0" izz="2e-5"/></inertial>
  </link>
"#
    );
    let hand = format!(
        r#"<joint name="{side}ARMEE" type="fixed">
    <parent link="{side}WR2"/>
    <child link="{side}ARMEE"/>
    <origin xyz="{hand_x:.4} 0 -0.0057" rpy="0 0 0"/>"#
    );
    (joints, hand)
}

/// HOAP-2 with a 6-joint arm on each side (RARM1..4, RWR1, RWR2 and the left ones), from
/// `assets/hoap2.urdf`.
fn hoap2_with_wrists() -> Model {
    let mut text = std::fs::read_to_string(model_support::hoap2_path()).unwrap();
    // Hand frames of the asset: 0.1122 m (right) and 0.0876 m (left) along the forearm.
    for (side, ee, roll_at) in [('R', 0.1122, 0.07), ('L', 0.0876, 0.05)] {
        let old = format!(
            "<joint name=\"{side}ARMEE\" type=\"fixed\">\n    <parent link=\"{side}ARM4\"/>\n    <child \
             link=\"{side}ARMEE\"/>\n    <origin xyz=\"{ee} 0 -0.0057\" rpy=\"0 0 0\"/>"
        );
        assert!(text.contains(&old), "assets/hoap2.urdf: the {side}ARMEE joint as this test expects it");
        let (joints, hand) = wrist(side, roll_at, ee - roll_at - 0.02);
        text = text.replace(&old, &format!("{joints}  {hand}"));
    }
    Model::from_urdf_str(&text, "hoap2_with_wrists.urdf").expect("the wrist URDF is valid")
}

/// The wiping posture of HOAP-2, by joint name, with the wrists turned and the arms' yaw (and
/// the left elbow) changed so that each arm is well away from a singular configuration: at this
/// posture and within ±0.2 rad of every joint, σ_min/σ_max of each arm's 6 × 6 Jacobian is
/// above 0.007 (at zero forearm roll the wrist is singular). The ratio is that small mostly
/// because the rows mix m and rad: the 2 cm wrist moves the hand point little.
fn wrist_posture(model: &Model) -> Configuration {
    let hoap2 = model_support::hoap2();
    let base = model_support::wiping_posture(&hoap2);
    let mut q = Configuration::neutral(model);
    for (j, name) in hoap2.joint_names().iter().enumerate() {
        q.joints[model.joint_index(name).unwrap().index()] = base.joints[j];
    }
    for (name, angle) in [
        ("RARM3", 0.4),
        ("RWR1", 0.8),
        ("RWR2", -0.8),
        ("LARM2", 0.3),
        ("LARM3", -0.5),
        ("LARM4", -1.0),
        ("LWR1", -0.8),
        ("LWR2", 0.8),
    ] {
        q.joints[model.joint_index(name).unwrap().index()] = angle;
    }
    q
}

fn pose_task(right: HandAxes, left: HandAxes) -> TaskSpec {
    let mut task = TaskSpec::default();
    task.right_hand.axes = right;
    task.left_hand.axes = left;
    task
}

fn random_state(model: &Model, q0: &Configuration, rng: &mut ChaCha8Rng) -> (Configuration, DVector<f64>) {
    let mut q = q0.clone();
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

fn build(model: &Model, data: &mut Data, gains: Gains, task: &TaskSpec) -> Result<RnsController, ControllerError> {
    let q0 = wrist_posture(model);
    RnsController::new(model, data, gains, task, &q0, &DVector::zeros(model.nv()))
}

/// HOAP-2's arms have 4 joints: six rows cannot be controlled, and the controller says so at
/// construction, naming the key, the hand, the joints and the 6 rows needed.
#[test]
fn pose_on_a_four_joint_arm_is_refused() {
    let model = model_support::hoap2();
    let mut data = Data::new(&model);
    let q0 = model_support::wiping_posture(&model);
    let v0 = DVector::zeros(model.nv());
    for (task, key, frame, side) in [
        (pose_task(HandAxes::Pose, HandAxes::Position), "task.right_hand.axes", "RARMEE", 'R'),
        (pose_task(HandAxes::Position, HandAxes::Pose), "task.left_hand.axes", "LARMEE", 'L'),
    ] {
        let e = RnsController::new(&model, &mut data, Gains::default(), &task, &q0, &v0).err().expect("refused");
        let names = format!("{side}ARM1, {side}ARM2, {side}ARM3, {side}ARM4");
        assert_eq!(
            e,
            ControllerError::PoseNeedsSixJoints {
                key: key.into(),
                frame: frame.into(),
                joints: 4,
                names: names.clone()
            }
        );
        assert_eq!(
            e.to_string(),
            format!(
                "{key} = \"pose\" controls 6 rows of frame `{frame}` (3 position + 3 orientation), but only 4 \
                 joint(s) move it from the base ({names}): \"pose\" needs at least 6 arm joints; use \
                 \"position\" (3 rows) for this hand"
            )
        );
    }
    // The same arm with two wrist joints takes it.
    let model = hoap2_with_wrists();
    let mut data = Data::new(&model);
    let ctl = build(&model, &mut data, Gains::default(), &pose_task(HandAxes::Pose, HandAxes::Pose)).unwrap();
    assert_eq!(ctl.hand_rows(), [6, 6]);
    let ctl = build(&model, &mut data, Gains::default(), &pose_task(HandAxes::Pose, HandAxes::Position)).unwrap();
    assert_eq!(ctl.hand_rows(), [6, 3]);
}

/// The `axes` key reads from the task's TOML, and the orientation gains are checked like the
/// others.
#[test]
fn axes_from_toml_and_orientation_gains_are_checked() {
    let text = r#"
        feet = ["RLEGEE", "LLEGEE"]
        [right_hand]
        frame = "RARMEE"
        axes = "pose"
        [left_hand]
        frame = "LARMEE"
    "#;
    let task: TaskSpec = toml::from_str(text).unwrap();
    assert_eq!((task.right_hand.axes, task.left_hand.axes), (HandAxes::Pose, HandAxes::Position));
    let model = hoap2_with_wrists();
    let mut data = Data::new(&model);
    assert_eq!(build(&model, &mut data, Gains::default(), &task).unwrap().hand_rows(), [6, 3]);
    let e = toml::from_str::<TaskSpec>("[right_hand]\naxes = \"full\"").unwrap_err().to_string();
    assert!(e.contains("unknown variant `full`, expected `position` or `pose`"), "{e}");

    let d = Gains::default();
    assert_eq!((d.right_hand.k_ho, d.right_hand.k_hw), ([400.0; 3], [40.0; 3]));
    assert_eq!((d.left_hand.k_ho, d.left_hand.k_hw), ([400.0; 3], [40.0; 3]));
    for (key, value) in [("controller.right_hand.k_ho[1]", -1.0), ("controller.left_hand.k_hw[2]", f64::NAN)] {
        let mut g = Gains::default();
        if key.contains("k_ho") {
            g.right_hand.k_ho[1] = value;
        } else {
            g.left_hand.k_hw[2] = value;
        }
        match g.validate() {
            Err(ControllerError::BadGain { key: k, value: v }) => {
                assert_eq!(k, key);
                assert!(v.is_nan() || v == value);
            }
            other => panic!("{key}: {other:?}"),
        }
    }
}

/// The rotational rows of the hand Jacobians the controller uses, against central differences
/// of the hand frame's orientation, `ω ≈ log(R(+ε) R(−ε)ᵀ) / 2ε` along every velocity direction
/// (base and joints), at random states. With ε = 1e-6 the truncation error is ~ε² ≈ 1e-12 and
/// the rounding error ~1e-16/ε ≈ 1e-10 on entries of order 1: 1e-8 leaves two orders of margin.
/// Then the controller's orientation error: at t = 0 it is zero, and its derivative along a
/// motion is `−ω` (the rotation vector of `R(0) Rᵀ`), by finite differences of the reported
/// `e_o` against `−J_ω δν`.
#[test]
fn rotational_jacobian_rows_match_finite_differences() {
    let model = hoap2_with_wrists();
    let mut data = Data::new(&model);
    let (nv, eps) = (model.nv(), 1e-6);
    let frames: Vec<FrameId> = ["RARMEE", "LARMEE"].iter().map(|f| model.frame_id(f).unwrap()).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let q0 = wrist_posture(&model);
    let mut jac = Matrix6xX::zeros(nv);
    for _ in 0..5 {
        let (q, v) = random_state(&model, &q0, &mut rng);
        rns_control::update_all(&model, &mut data, &q, &v);
        for &f in &frames {
            frame_jacobian(&model, &data, f, &mut jac);
            let rotation = |data: &mut Data, step: &DVector<f64>| {
                let mut q = q.clone();
                q.integrate(step, 1.0);
                rns_control::forward_kinematics(&model, data, &q, &DVector::zeros(nv));
                data.frame_pose[f.index()].rotation
            };
            let mut worst = 0.0_f64;
            for k in 0..nv {
                let mut step = DVector::zeros(nv);
                step[k] = eps;
                let plus = rotation(&mut data, &step);
                let minus = rotation(&mut data, &(-&step));
                let omega = (plus * minus.inverse()).scaled_axis() / (2.0 * eps);
                let column = jac.fixed_view::<3, 1>(3, k).into_owned();
                worst = worst.max((omega - column).amax());
            }
            assert!(worst < 1e-8, "{}: rotational Jacobian vs finite differences: {worst:e}", model.frame(f).name);
        }
    }

    // The orientation error the controller feeds back.
    let task = pose_task(HandAxes::Pose, HandAxes::Pose);
    let mut ctl = build(&model, &mut data, Gains::default(), &task).unwrap();
    let zero = DVector::zeros(nv);
    let still = [Vector3::zeros(); 2];
    let r = ctl.step(&model, &mut data, 0.0, &MeasuredState { q: &q0, v: &zero, hand_push_force: still }).unwrap();
    // e_o(0) = log(R(0) R(0)ᵀ) = 0 up to the rounding of the quaternion product.
    assert!(r.hand_orientation_error.iter().all(|e| e.amax() < 1e-15), "{:?}", r.hand_orientation_error);
    assert!(r.hand_angular_acceleration_ref.iter().all(|a| a.amax() < 1e-12));
    let dir = DVector::from_fn(nv, |_, _| rng.random_range(-1.0..1.0));
    rns_control::update_all(&model, &mut data, &q0, &zero);
    let mut e = [[Vector3::zeros(); 2]; 2];
    for (i, sign) in [1.0, -1.0].into_iter().enumerate() {
        let mut q = q0.clone();
        q.integrate(&(&dir * (sign * eps)), 1.0);
        let r = ctl.step(&model, &mut data, 0.0, &MeasuredState { q: &q, v: &zero, hand_push_force: still }).unwrap();
        e[i] = r.hand_orientation_error;
        // At rest the angular rows of V̇_H^ref are K_Ho e_o.
        for h in 0..2 {
            assert!((r.hand_angular_acceleration_ref[h] - e[i][h] * 400.0).amax() < 1e-12);
        }
    }
    rns_control::update_all(&model, &mut data, &q0, &zero);
    for (h, &f) in frames.iter().enumerate() {
        frame_jacobian(&model, &data, f, &mut jac);
        let omega = jac.fixed_rows::<3>(3) * &dir;
        let de = (e[0][h] - e[1][h]) / (2.0 * eps);
        assert!((de + omega).amax() < 1e-8, "hand {h}: d e_o/dt = {de:?}, −ω = {:?}", -omega);
        assert!(omega.norm() > 0.1, "the direction turns the hand");
    }
}

/// Relative residual of the equation of motion (1) for the references of `r`:
/// `M ν̇ + C + G = [0; τ] + Σ_feet J_Fᵀ 𝓕_F + Σ_hands J_Hᵀ [f_H; 0]` (the hand moment is zero in
/// both modes). Quantities of size ≤ 1e2 in f64: 1e-9 leaves six orders over rounding.
fn eom_residual(model: &Model, data: &Data, frames: [FrameId; 4], r: &StepReport) -> f64 {
    let (nv, n) = (model.nv(), model.n_joints());
    let mut jac = Matrix6xX::zeros(nv);
    let lhs = &data.mass_matrix * &r.acceleration_ref + &data.bias_velocity + &data.bias_gravity;
    let mut rhs = DVector::zeros(nv);
    rhs.rows_mut(6, n).copy_from(&r.tau_ref);
    for (k, w) in r.foot_wrench_ref.iter().enumerate() {
        frame_jacobian(model, data, frames[k], &mut jac);
        rhs += jac.transpose() * w;
    }
    for (h, f) in r.hand_force_ref.iter().enumerate() {
        frame_jacobian(model, data, frames[2 + h], &mut jac);
        rhs += jac.transpose() * Vector6::new(f.x, f.y, f.z, 0.0, 0.0, 0.0);
    }
    (&lhs - &rhs).amax() / lhs.amax().max(rhs.amax()).max(1.0)
}

/// The identities of the step with 6-row hands, at random states: (1) holds with the hand
/// wrenches `[f_H; 0]`, with the pseudo-inverse and with the contact-QP distribution; the null-space vector gives every hand row its reference,
/// `J_H θ̈_nH = V̇_H^ref` when no axis is force-controlled and the damper is off (rows 12 of
/// 12, tolerance 1e-8 relative: Λ⁻¹ = J_H M_l⁻¹ J_Hᵀ mixes 1/kg and 1/(kg m²), condition number
/// below 1e5 here, times rounding 1e-16 and sums of ~30 terms); the wrench distribution is the
/// 3-row one exactly (the hand moment rows of (14) give m_I,H = 0); the step allocates nothing.
#[test]
fn six_row_hands_satisfy_the_step_identities() {
    let model = hoap2_with_wrists();
    let (nv, n) = (model.nv(), model.n_joints());
    let q0 = wrist_posture(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let pose = pose_task(HandAxes::Pose, HandAxes::Pose);
    let position = pose_task(HandAxes::Position, HandAxes::Position);
    let mut data = Data::new(&model);
    let mut data3 = Data::new(&model);
    let mut ctl = build(&model, &mut data, Gains::default(), &pose).unwrap();
    let mut ctl3 = build(&model, &mut data3, Gains::default(), &position).unwrap();
    let mut motion_gains = Gains { k_d: 0.0, ..Gains::default() };
    motion_gains.right_hand.force_axes = [0, 0, 0];
    let mut data_m = Data::new(&model);
    let mut ctl_m = build(&model, &mut data_m, motion_gains, &pose).unwrap();
    let mut data_qp = Data::new(&model);
    let qp = Gains { distribution: Distribution::Qp, ..Gains::default() };
    let mut ctl_qp = build(&model, &mut data_qp, qp, &pose).unwrap();
    let mut jac = Matrix6xX::zeros(nv);
    for trial in 0..20 {
        let (q, v) = random_state(&model, &q0, &mut rng);
        let push = [Vector3::new(rng.random_range(0.0..4.0), 0.0, 0.0), Vector3::zeros()];
        let t = rng.random_range(0.0..12.0);
        let state = MeasuredState { q: &q, v: &v, hand_push_force: push };
        let r = ctl.step(&model, &mut data, t, &state).unwrap().clone();
        let e = eom_residual(&model, &data, ctl.frames(), &r);
        assert!(e < 1e-9, "trial {trial}: EOM residual {e:e}");
        let frames = ctl_qp.frames();
        let rq = ctl_qp.step(&model, &mut data_qp, t, &state).unwrap();
        let e = eom_residual(&model, &data_qp, frames, rq);
        assert!(e < 1e-9, "trial {trial}: EOM residual {e:e} with the contact QP");
        let frames = ctl.frames();

        let r3 = ctl3.step(&model, &mut data3, t, &state).unwrap();
        assert_eq!(r.foot_wrench_ref, r3.foot_wrench_ref, "trial {trial}");
        assert_eq!(r.hand_force_ref, r3.hand_force_ref, "trial {trial}");
        assert_eq!(r.internal_forces, r3.internal_forces, "trial {trial}");
        assert_eq!(r.hand_acceleration_ref, r3.hand_acceleration_ref, "the translational rows are the same");
        assert_eq!(r.hand_orientation_error, r3.hand_orientation_error, "reported in both modes");
        assert_eq!(r3.hand_angular_acceleration_ref, [Vector3::zeros(); 2]);
        assert!((&r.tau_ref - &r3.tau_ref).amax() > 1e-3, "trial {trial}: the orientation rows act");

        let rm = ctl_m.step(&model, &mut data_m, t, &state).unwrap();
        for h in 0..2 {
            frame_jacobian(&model, &data_m, frames[2 + h], &mut jac);
            let theta_n = rm.null_space_acceleration.rows(6, n);
            let achieved = (jac.view((0, 6), (6, n)) * theta_n).into_owned();
            let mut wanted = Vector6::zeros();
            wanted.fixed_rows_mut::<3>(0).copy_from(&rm.hand_acceleration_ref[h]);
            wanted.fixed_rows_mut::<3>(3).copy_from(&rm.hand_angular_acceleration_ref[h]);
            let e = (achieved - DVector::from_column_slice(wanted.as_slice())).amax() / wanted.amax().max(1.0);
            assert!(e < 1e-8, "trial {trial}, hand {h}: J_H θ̈_nH − V̇_H^ref = {e:e}");
        }
    }

    // No allocation on the per-step path with 12 and with 9 hand rows.
    let mixed = pose_task(HandAxes::Pose, HandAxes::Position);
    let mut data9 = Data::new(&model);
    let mut ctl9 = build(&model, &mut data9, Gains::default(), &mixed).unwrap();
    let (q, v) = random_state(&model, &q0, &mut rng);
    let state = MeasuredState { q: &q, v: &v, hand_push_force: [Vector3::new(1.0, 0.0, 0.0), Vector3::zeros()] };
    let _ = ctl.step(&model, &mut data, 1.0, &state).unwrap();
    let _ = ctl9.step(&model, &mut data9, 1.0, &state).unwrap();
    let ((), allocations) = crate::counting_alloc::count(|| {
        for k in 0..3 {
            let _ = ctl.step(&model, &mut data, 1.0 + k as f64 * 1e-3, &state).unwrap();
            let _ = ctl9.step(&model, &mut data9, 1.0 + k as f64 * 1e-3, &state).unwrap();
        }
    });
    assert_eq!(allocations, 0, "pose steps allocated {allocations} times");
}

/// The exact-model plant of `closed_loop_exact.rs` (`support::exact_plant`) for any model and
/// initial posture: both soles held by ideal constraints (KKT solve, Baumgarte-stabilised), the
/// right hand against a 1000 N/m, 5 N·s/m wall along x, semi-implicit Euler, 1 ms.
struct WallPlant {
    q: Configuration,
    v: DVector<f64>,
    push: Vector3<f64>,
    frames: [FrameId; 4],
    wall_x: f64,
    feet0: [Isometry3<f64>; 2],
}

impl WallPlant {
    fn new(q: Configuration, data: &Data, frames: [FrameId; 4]) -> Self {
        let nv = data.mass_matrix.nrows();
        Self {
            q,
            v: DVector::zeros(nv),
            push: Vector3::zeros(),
            frames,
            wall_x: data.frame_pose[frames[2].index()].translation.x,
            feet0: [data.frame_pose[frames[0].index()], data.frame_pose[frames[1].index()]],
        }
    }

    fn step(&mut self, model: &Model, data: &mut Data, tau: &DVector<f64>) {
        let (nv, n, dt) = (model.nv(), model.n_joints(), 1e-3);
        let frames = self.frames;
        let mut jf = DMatrix::zeros(12, nv);
        let mut jac = Matrix6xX::zeros(nv);
        let mut rhs = -(&data.bias_velocity + &data.bias_gravity);
        for j in 0..n {
            rhs[6 + j] += tau[j];
        }
        frame_jacobian(model, data, frames[2], &mut jac);
        rhs += jac.transpose() * Vector6::new(-self.push.x, 0.0, 0.0, 0.0, 0.0, 0.0);
        let mut b = DVector::zeros(12);
        for k in 0..2 {
            frame_jacobian(model, data, frames[k], &mut jac);
            jf.rows_mut(6 * k, 6).copy_from(&jac);
            let jdv = frame_jacobian_dot_times_v(model, data, frames[k]);
            let vel = &jac * &self.v;
            let pose = data.frame_pose[frames[k].index()];
            let dp = pose.translation.vector - self.feet0[k].translation.vector;
            let dr = (pose.rotation * self.feet0[k].rotation.inverse()).scaled_axis();
            let err = Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z);
            b.rows_mut(6 * k, 6).copy_from(&(-jdv - 40.0 * vel - 400.0 * err));
        }
        let mut kkt = DMatrix::zeros(nv + 12, nv + 12);
        kkt.view_mut((0, 0), (nv, nv)).copy_from(&data.mass_matrix);
        kkt.view_mut((0, nv), (nv, 12)).copy_from(&(-jf.transpose()));
        kkt.view_mut((nv, 0), (12, nv)).copy_from(&jf);
        let mut full = DVector::zeros(nv + 12);
        full.rows_mut(0, nv).copy_from(&rhs);
        full.rows_mut(nv, 12).copy_from(&b);
        let sol = kkt.lu().solve(&full).expect("the KKT matrix is regular");
        self.v += sol.rows(0, nv) * dt;
        self.q.integrate(&self.v, dt);
        rns_control::forward_kinematics(model, data, &self.q, &self.v);
        let x = data.frame_pose[frames[2].index()].translation.x;
        frame_jacobian(model, data, frames[2], &mut jac);
        let xdot = (&jac * &self.v)[0];
        let pen = x - self.wall_x;
        self.push = Vector3::new(if pen > 0.0 { (1000.0 * pen + 5.0 * xdot).max(0.0) } else { 0.0 }, 0.0, 0.0);
    }
}

/// What a closed-loop run of the paper's scenario on the 6-joint arms gives.
struct Run {
    /// Largest orientation error of each hand over the run, rad.
    peak_orientation: [f64; 2],
    /// Largest right-hand position error, m.
    peak_hand: f64,
    /// Largest joint speed over 11–12 s, rad/s.
    late_speed: f64,
    last: StepReport,
}

fn run_scenario(right: HandAxes, left: HandAxes) -> Run {
    let model = hoap2_with_wrists();
    let mut data = Data::new(&model);
    let q0 = wrist_posture(&model);
    let mut ctl = build(&model, &mut data, Gains::default(), &pose_task(right, left)).unwrap();
    let mut plant = WallPlant::new(q0, &data, ctl.frames());
    let n = model.n_joints();
    let mut run = Run { peak_orientation: [0.0; 2], peak_hand: 0.0, late_speed: 0.0, last: ctl.report().clone() };
    for step in 0..=12000 {
        let t = step as f64 * 1e-3;
        let s = MeasuredState { q: &plant.q, v: &plant.v, hand_push_force: [plant.push, Vector3::zeros()] };
        let r = ctl.step(&model, &mut data, t, &s).unwrap();
        for h in 0..2 {
            run.peak_orientation[h] = run.peak_orientation[h].max(r.hand_orientation_error[h].norm());
        }
        run.peak_hand = run.peak_hand.max(r.hand_position_error[0].norm());
        if t >= 11.0 - 1e-9 {
            run.late_speed = run.late_speed.max(plant.v.rows(6, n).amax());
        }
        let tau = r.tau_ref.clone();
        if step == 12000 {
            run.last = r.clone();
        }
        plant.step(&model, &mut data, &tau);
    }
    run
}

/// The paper's scenario (section 4: the right hand moves 30 mm up and back while pressing up
/// to 3 N on the wall, the CoM moves 20 mm sideways and back) on the exact model with 6-joint
/// arms. With `pose` each hand's orientation stays within 5 mrad (0.3°) of its value at t = 0
/// the whole time (measured: 1.2 mrad right, 0.5 mrad left, i.e. the residual angular
/// acceleration of the RNS projection and of the unmodelled `J̇ν` over `K_Ho = 400/s²`) and
/// returns to it (within 0.1 mrad; measured 1e-3 mrad); with `position` nothing holds the
/// orientation, and the redundant wrist and arm motion turns the hands by far more (measured
/// 0.29 and 0.30 rad; asserted: more than 4 × the pose bound). The position and force tasks
/// converge as with HOAP-2's arms in both modes (the thresholds of `closed_loop_exact.rs`).
#[test]
fn pose_holds_the_hand_orientation_in_closed_loop() {
    let pose = run_scenario(HandAxes::Pose, HandAxes::Pose);
    let position = run_scenario(HandAxes::Position, HandAxes::Position);
    println!(
        "peak orientation error (rad): pose {:?}, position {:?}; final: pose {:?}, position {:?}",
        pose.peak_orientation,
        position.peak_orientation,
        pose.last.hand_orientation_error.map(|e| e.norm()),
        position.last.hand_orientation_error.map(|e| e.norm()),
    );
    for (mode, run) in [("pose", &pose), ("position", &position)] {
        let r = &run.last;
        println!(
            "{mode}: peak hand error {:.2e} m, final hand error {:?}, force error {:.2e} N, CoM error {:.2e} m, \
             joint speed over 11-12 s {:.2e} rad/s",
            run.peak_hand,
            r.hand_position_error[0].as_slice(),
            r.hand_force_error[0].x,
            r.com_error.norm(),
            run.late_speed
        );
        assert!(run.peak_hand > 2e-3, "{mode}: the hand lags its stroke: {}", run.peak_hand);
        assert!(r.hand_position_error[0].norm() < 1e-3, "{mode}: final hand error {:?}", r.hand_position_error[0]);
        assert!(r.hand_force_error[0].x.abs() < 0.05, "{mode}: final force error {}", r.hand_force_error[0].x);
        assert!(r.com_error.norm() < 1e-3, "{mode}: final CoM error {:?}", r.com_error);
        assert!(run.late_speed < 1e-2, "{mode}: joint speed over 11-12 s {}", run.late_speed);
    }
    for h in 0..2 {
        assert!(pose.peak_orientation[h] < 5e-3, "hand {h}: pose orientation error {}", pose.peak_orientation[h]);
        assert!(pose.last.hand_orientation_error[h].norm() < 1e-4, "hand {h}");
    }
    assert!(
        position.peak_orientation[0] > 4.0 * pose.peak_orientation[0].max(5e-3),
        "with `position` the right hand should turn: {} rad",
        position.peak_orientation[0]
    );
}
