//! `controller_step`: one full control step of HOAP-2 (model update + RNS controller) at random
//! states near the wiping posture, with the paper's pseudo-inverse distribution;
//! `controller_step_g1`, `controller_step_talos`: the same for Unitree G1 (29 joints) and PAL
//! Talos (32 joints), near the posture of their profiles (`assets/robots/<name>/robot.toml`, read
//! by `robots/mod.rs`; Talos: the SRDF's half_sitting with the profile's arm over it), the
//! paper's task (`TaskSpec::default`) on the profile's sole and hand frames (the cost does not
//! depend on the task's amplitudes); and, on HOAP-2, with the contact QP (`distribution = "qp"`):
//! - `controller_step_qp/feasible`: the paper's wrenches satisfy the contact constraints (every
//!   step of the shipped scenario): no solve;
//! - `controller_step_qp/solving`: the steps of the exact closed loop on the harder variant
//!   (CoM 40 mm, push 6 N) where the QP solves (real instances, with their relaxations);
//! - `contact_qp_solve`: the QP alone, forced to solve, on those instances.
//!
//! Instruction counts (stable on a loaded machine, unlike wall time): with
//! `CONTROLLER_STEP_COUNT=N` set, the binary skips criterion and runs N steps of the
//! pseudo-inverse controller of each robot inside the functions `count_controller_steps_hoap2`,
//! `count_controller_steps_g1` and `count_controller_steps_talos`, so that
//! `valgrind --tool=callgrind` reports each one's inclusive cost (docs/performance.md has the
//! command).

use criterion::Criterion;
use nalgebra::{DVector, Vector3, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rns_control::controller::{ContactQpInput, Distribution, Gains, MeasuredState, RnsController};
use rns_control::task::{SegmentSpec, TaskSpec};

mod robots;
#[path = "../examples/support/mod.rs"]
mod support;
use rns_control::{Configuration, Data, Model};
use support::exact_plant;

/// 64 random states near `q0`: joints ±0.1 rad, velocities ±0.3.
fn states_near(model: &Model, q0: &Configuration) -> Vec<(Configuration, DVector<f64>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    (0..64)
        .map(|_| {
            let mut q = q0.clone();
            for j in 0..model.n_joints() {
                q.joints[j] += rng.random_range(-0.1..0.1);
            }
            (q, DVector::from_fn(model.nv(), |_, _| rng.random_range(-0.3..0.3)))
        })
        .collect()
}

/// One robot's pseudo-inverse controller at its 64 states: one control step is [`Self::step`].
struct RobotStep {
    model: Model,
    data: Data,
    ctl: RnsController,
    states: Vec<(Configuration, DVector<f64>)>,
    i: usize,
}

impl RobotStep {
    /// The paper's task on the profile's sole and hand frames, from the profile's posture.
    fn new(name: &'static str) -> Self {
        let robot = robots::load(name);
        let model = robot.model;
        let mut data = Data::new(&model);
        let [rf, lf, rh, lh] = robot.frame_names;
        let mut task = TaskSpec { feet: [rf, lf], ..TaskSpec::default() };
        task.right_hand.frame = rh;
        task.left_hand.frame = lh;
        let v0 = DVector::zeros(model.nv());
        let ctl = RnsController::new(&model, &mut data, Gains::default(), &task, &robot.posture, &v0).unwrap();
        let states = states_near(&model, &robot.posture);
        Self { model, data, ctl, states, i: 0 }
    }

    /// One control step at the next state, t = 2.5 s, 1 N on the right hand.
    #[inline(always)]
    fn step(&mut self) {
        let (q, v) = &self.states[self.i % self.states.len()];
        self.i += 1;
        let s = MeasuredState { q, v, hand_push_force: [Vector3::new(1.0, 0.0, 0.0), Vector3::zeros()] };
        let r = self.ctl.step(&self.model, &mut self.data, 2.5, &s).unwrap();
        std::hint::black_box(r.tau_ref[0]);
    }
}

// One function per robot, each with its own marker so that the compiler cannot merge them.

#[inline(never)]
fn count_controller_steps_hoap2(r: &mut RobotStep, n: u64) {
    std::hint::black_box(1u8);
    (0..n).for_each(|_| r.step());
}

#[inline(never)]
fn count_controller_steps_g1(r: &mut RobotStep, n: u64) {
    std::hint::black_box(2u8);
    (0..n).for_each(|_| r.step());
}

#[inline(never)]
fn count_controller_steps_talos(r: &mut RobotStep, n: u64) {
    std::hint::black_box(3u8);
    (0..n).for_each(|_| r.step());
}

fn bench(c: &mut Criterion) {
    // `controller_step` (HOAP-2: its profile's posture is `support::posture::wiping_posture`),
    // `controller_step_g1`, `controller_step_talos`.
    for name in robots::ROBOTS {
        let mut r = RobotStep::new(name);
        let id = if name == "hoap2" { "controller_step".to_string() } else { format!("controller_step_{name}") };
        c.bench_function(&id, |b| b.iter(|| r.step()));
    }

    let model = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/hoap2.urdf")).unwrap();
    let mut data = Data::new(&model);
    let q0 = support::posture::wiping_posture(&model);
    let v0 = DVector::zeros(model.nv());

    // The contact QP. Real instances: the states of the exact closed loop (welded soles) on the
    // harder variant of the task (CoM 40 mm, push 6 N), where the paper's CoP leaves the soles.
    let mut hard = TaskSpec::default();
    let out_back =
        |a: f64| vec![SegmentSpec { start: 0.0, end: 5.0, to: a }, SegmentSpec { start: 5.0, end: 10.0, to: 0.0 }];
    hard.com.y = out_back(0.040);
    hard.right_hand.push_force.x = out_back(6.0);
    let gains = Gains { distribution: Distribution::Qp, ..Gains::default() };
    let mut qp_ctl = RnsController::new(&model, &mut data, gains, &hard, &q0, &v0).unwrap();
    let frames = qp_ctl.frames();
    let mut plant = exact_plant::ExactPlant::new(&model, &data, frames);
    let mut solving = Vec::new();
    let mut inputs = Vec::new();
    let mut levels = std::collections::BTreeMap::new();
    let mut iterations = 0;
    for step in 0..=12000 {
        let t = step as f64 * 1e-3;
        let s = MeasuredState { q: &plant.q, v: &plant.v, hand_push_force: [plant.push, Vector3::zeros()] };
        let r = qp_ctl.step(&model, &mut data, t, &s).unwrap().clone();
        if r.qp.solved {
            *levels.entry(r.qp.relaxed.as_str()).or_insert(0) += 1;
            iterations += r.qp.iterations;
            solving.push((t, plant.q.clone(), plant.v.clone(), plant.push));
            let q = &plant.q;
            let rb = q.base.translation.vector;
            let pos = |k: usize| data.frame_pose[frames[k].index()].translation.vector - rb;
            let rot = |k: usize| *data.frame_pose[frames[k].index()].rotation.to_rotation_matrix().matrix();
            let mut feet = r.impressed_wrench;
            for h in 0..2 {
                let (f, n) = (r.hand_force_ref[h], pos(2 + h).cross(&r.hand_force_ref[h]));
                feet -= Vector6::new(f.x, f.y, f.z, n.x, n.y, n.z);
            }
            inputs.push(ContactQpInput {
                sole_rotation: [rot(0), rot(1)],
                sole_offset: [pos(0), pos(1)],
                feet_wrench: feet,
                target: r.foot_wrench_paper,
            });
        }
        plant.step(&model, &mut data, &r.tau_ref);
    }
    eprintln!(
        "controller_step_qp: the QP solved at {} of 12001 steps of the harder variant, relaxation levels {levels:?}, \
         {:.1} interior-point iterations per solving step",
        solving.len(),
        iterations as f64 / solving.len().max(1) as f64
    );
    let mut group = c.benchmark_group("controller_step_qp");
    // The paper's wrenches feasible (the shipped scenario's case at every step): no solve.
    let mut feasible_ctl = RnsController::new(
        &model,
        &mut data,
        Gains { distribution: Distribution::Qp, ..Gains::default() },
        &TaskSpec::default(),
        &q0,
        &v0,
    )
    .unwrap();
    let rest = MeasuredState { q: &q0, v: &v0, hand_push_force: [Vector3::zeros(); 2] };
    assert!(!feasible_ctl.step(&model, &mut data, 0.0, &rest).unwrap().qp.solved);
    group.bench_function("feasible", |b| {
        b.iter(|| {
            let r = feasible_ctl.step(&model, &mut data, 0.0, &rest).unwrap();
            std::hint::black_box(r.tau_ref[0]);
        })
    });
    let mut i = 0;
    group.bench_function("solving", |b| {
        b.iter(|| {
            let (t, q, v, push) = &solving[i % solving.len()];
            i += 1;
            let s = MeasuredState { q, v, hand_push_force: [*push, Vector3::zeros()] };
            let r = qp_ctl.step(&model, &mut data, *t, &s).unwrap();
            std::hint::black_box(r.tau_ref[0]);
        })
    });
    group.finish();
    let mut qp = rns_control::controller::ContactQp::new(
        &rns_control::controller::QpSettings::default(),
        qp_ctl.contact_qp().unwrap().polygons().clone(),
        &inputs[0],
    )
    .unwrap();
    let mut i = 0;
    c.bench_function("contact_qp_solve", |b| {
        b.iter(|| {
            let out = qp.solve(&inputs[i % inputs.len()]);
            i += 1;
            std::hint::black_box(out.foot_wrench[0][2]);
        })
    });
}

fn main() {
    if let Ok(n) = std::env::var("CONTROLLER_STEP_COUNT") {
        let n: u64 = n.parse().expect("CONTROLLER_STEP_COUNT is a number of steps");
        let [mut h, mut g, mut t] = robots::ROBOTS.map(RobotStep::new);
        count_controller_steps_hoap2(&mut h, n);
        count_controller_steps_g1(&mut g, n);
        count_controller_steps_talos(&mut t, n);
        println!("ran {n} controller steps of each robot ({})", robots::ROBOTS.join(", "));
        return;
    }
    let mut c = Criterion::default().configure_from_args();
    bench(&mut c);
    c.final_summary();
}
