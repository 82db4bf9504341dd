//! `controller_step`: one full control step of HOAP-2 (model update + RNS controller) at random
//! states near the wiping posture, with the paper's pseudo-inverse distribution; and the same
//! with the contact QP (`distribution = "qp"`):
//! - `controller_step_qp/mixed`: the same 64 states (the QP solves at some of them);
//! - `controller_step_qp/solving`: only states where the paper's wrenches violate a contact
//!   constraint, so the QP solves every step (the cost that matters for the 1 ms period);
//! - `controller_step_qp/feasible`: only states where they do not (no solve);
//! - `contact_qp_solve`: the QP alone, forced to solve, on the inputs of the solving states.

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{DVector, Vector3, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rns_control::controller::{ContactQpInput, Distribution, Gains, MeasuredState, RnsController};
use rns_control::task::TaskSpec;
use rns_control::{Configuration, Data, Model};

fn bench(c: &mut Criterion) {
    let model = Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/hoap2.urdf")).unwrap();
    let mut data = Data::new(&model);
    let mut q0 = Configuration::neutral(&model);
    let posture = [
        0.0, 0.0, -0.523599, 1.047198, -0.523599, 0.0, 0.0, 0.0, -0.523599, 1.047198, -0.523599, 0.0, 0.6, 0.15, 0.0,
        -1.2, 1.745329, 0.0, 0.0, -0.523599,
    ];
    q0.joints.copy_from_slice(&posture);
    let v0 = DVector::zeros(model.nv());
    let mut ctl = RnsController::new(&model, &mut data, Gains::default(), &TaskSpec::default(), &q0, &v0).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let states: Vec<(Configuration, DVector<f64>)> = (0..64)
        .map(|_| {
            let mut q = q0.clone();
            for j in 0..model.n_joints() {
                q.joints[j] += rng.random_range(-0.1..0.1);
            }
            (q, DVector::from_fn(model.nv(), |_, _| rng.random_range(-0.3..0.3)))
        })
        .collect();
    let push = [Vector3::new(1.0, 0.0, 0.0), Vector3::zeros()];
    let mut i = 0;
    c.bench_function("controller_step", |b| {
        b.iter(|| {
            let (q, v) = &states[i % states.len()];
            i += 1;
            let s = MeasuredState { q, v, hand_push_force: push };
            let r = ctl.step(&model, &mut data, 2.5, &s).unwrap();
            std::hint::black_box(r.tau_ref[0]);
        })
    });

    let gains = Gains { distribution: Distribution::Qp, ..Gains::default() };
    let mut qp_ctl = RnsController::new(&model, &mut data, gains, &TaskSpec::default(), &q0, &v0).unwrap();
    let mut solving = Vec::new();
    let mut feasible = Vec::new();
    let mut inputs = Vec::new();
    let frames = qp_ctl.frames();
    for (q, v) in &states {
        let s = MeasuredState { q, v, hand_push_force: push };
        let r = qp_ctl.step(&model, &mut data, 2.5, &s).unwrap().clone();
        if r.qp.solved {
            solving.push((q.clone(), v.clone()));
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
        } else {
            feasible.push((q.clone(), v.clone()));
        }
    }
    eprintln!("controller_step_qp: {} of {} states need a solve", solving.len(), states.len());
    let mut group = c.benchmark_group("controller_step_qp");
    for (name, set) in [("mixed", &states), ("solving", &solving), ("feasible", &feasible)] {
        if set.is_empty() {
            continue;
        }
        let mut i = 0;
        group.bench_function(name, |b| {
            b.iter(|| {
                let (q, v) = &set[i % set.len()];
                i += 1;
                let s = MeasuredState { q, v, hand_push_force: push };
                let r = qp_ctl.step(&model, &mut data, 2.5, &s).unwrap();
                std::hint::black_box(r.tau_ref[0]);
            })
        });
    }
    group.finish();
    if !inputs.is_empty() {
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
}

criterion_group!(benches, bench);
criterion_main!(benches);
