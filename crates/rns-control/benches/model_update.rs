//! One control step's model update: `update_all` (FK, M, C, G, CoM, momentum) plus the four
//! end-frame Jacobians (right and left sole, right and left hand), at 64 random configurations
//! and velocities (seeded ChaCha: joints uniform within their limits, base within ±0.1 m and any
//! orientation, velocities uniform in ±1), cycled; for each shipped robot, smallest first:
//! HOAP-2 (20 joints, nv = 26), Unitree G1 (29, nv = 35), PAL Talos (32, nv = 38), each with
//! the frames of its profile (`assets/robots/<name>/robot.toml`, read by `robots/mod.rs`).
//! Pinocchio's counterpart on the same URDFs: `bench/pinocchio/run.sh`.
//!
//! `cargo bench -p rns-control --bench model_update` (benchmarks `hoap2 update_all + 4 frame
//! Jacobians`, `g1 …`, `talos …`)
//!
//! Instruction counts (stable on a loaded machine, unlike wall time): with
//! `MODEL_UPDATE_COUNT=N` set, the binary skips criterion and runs N updates of each robot inside
//! the functions `count_updates_hoap2`, `count_updates_g1` and `count_updates_talos`, so that
//! `valgrind --tool=callgrind` reports each one's inclusive cost (Pinocchio's twin:
//! `PIN_COUNT=N target/pinocchio/model_update …`; docs/performance.md has the commands).

#[allow(dead_code)] // the posture is controller_step's
mod robots;

use criterion::Criterion;
use nalgebra::{DVector, Isometry3, Matrix6xX, Quaternion, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rns_control::{frame_jacobian, update_all, Configuration, Data, FrameId, Model};
use std::hint::black_box;

/// 64 random states of `model` (the same seed for every robot).
fn random_states(model: &Model) -> Vec<(Configuration, DVector<f64>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    (0..64)
        .map(|_| {
            let joints = DVector::from_iterator(
                model.n_joints(),
                model.joint_limits().iter().map(|&(lo, hi)| rng.random_range(lo..=hi)),
            );
            let quat = Quaternion::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            let t = Vector3::new(rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1));
            let q = Configuration {
                base: Isometry3::from_parts(Translation3::from(t), UnitQuaternion::new_normalize(quat)),
                joints,
            };
            let v = DVector::from_iterator(model.nv(), (0..model.nv()).map(|_| rng.random_range(-1.0..1.0)));
            (q, v)
        })
        .collect()
}

/// A robot with its states, data and Jacobians: one update is [`Self::update`].
struct Bench {
    robot: robots::BenchRobot,
    states: Vec<(Configuration, DVector<f64>)>,
    frames: [FrameId; 4],
    data: Data,
    jacs: Vec<Matrix6xX<f64>>,
    k: usize,
}

impl Bench {
    fn new(name: &'static str) -> Self {
        let robot = robots::load(name);
        let model = &robot.model;
        Self {
            states: random_states(model),
            frames: robot.frames(),
            data: Data::new(model),
            jacs: (0..4).map(|_| Matrix6xX::zeros(model.nv())).collect(),
            k: 0,
            robot,
        }
    }

    /// The model update at the next state.
    #[inline(always)]
    fn update(&mut self) {
        let model = &self.robot.model;
        let (q, v) = &self.states[self.k % self.states.len()];
        self.k += 1;
        update_all(model, &mut self.data, black_box(q), black_box(v));
        for (f, j) in self.frames.iter().zip(self.jacs.iter_mut()) {
            frame_jacobian(model, &self.data, *f, j);
        }
        black_box((&self.data.mass_matrix, &self.jacs));
    }
}

// One function per robot, each with its own marker so that the compiler cannot merge them.

#[inline(never)]
fn count_updates_hoap2(b: &mut Bench, n: u64) {
    black_box(1u8);
    (0..n).for_each(|_| b.update());
}

#[inline(never)]
fn count_updates_g1(b: &mut Bench, n: u64) {
    black_box(2u8);
    (0..n).for_each(|_| b.update());
}

#[inline(never)]
fn count_updates_talos(b: &mut Bench, n: u64) {
    black_box(3u8);
    (0..n).for_each(|_| b.update());
}

fn main() {
    let mut benches = robots::ROBOTS.map(Bench::new);
    if let Ok(n) = std::env::var("MODEL_UPDATE_COUNT") {
        let n: u64 = n.parse().expect("MODEL_UPDATE_COUNT is a number of updates");
        let [h, g, t] = &mut benches;
        count_updates_hoap2(h, n);
        count_updates_g1(g, n);
        count_updates_talos(t, n);
        println!("ran {n} model updates of each robot ({})", robots::ROBOTS.join(", "));
        return;
    }
    let mut c = Criterion::default().configure_from_args();
    for b in &mut benches {
        c.bench_function(&format!("{} update_all + 4 frame Jacobians", b.robot.name), |bencher| {
            bencher.iter(|| b.update())
        });
    }
    c.final_summary();
}
