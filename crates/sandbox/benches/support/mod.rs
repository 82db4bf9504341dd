//! What the plant benchmarks share (`plant_step`, `feet`, `exact_step`): the shipped config and
//! the shipped robots' scenarios, a standing robot, the bare plant step and the closed-loop step, and timing them in chunks that
//! each restart from the initial posture outside the timed region.

use std::hint::black_box;
use std::time::{Duration, Instant};

use nalgebra::{DVector, Vector3};
use rns_control::controller::MeasuredState;
use sandbox::config::{load_config, SandboxConfig};
use sandbox::scenario::{setup, Setup};

/// Steps timed from one fresh start: long enough that the setup between chunks does not matter,
/// short enough that the scenario stays in its first seconds.
pub const CHUNK: u64 = 2000;

/// The shipped `assets/sandbox.toml`.
pub fn shipped_config() -> SandboxConfig {
    load_config(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/sandbox.toml")), &[])
        .expect("shipped config loads")
}

/// A shipped robot's scenario for the plant benchmarks.
pub struct RobotScenario {
    /// The benchmarks' name suffix (`_g1`, `_talos`; HOAP-2's is empty).
    pub suffix: &'static str,
    /// The scenario, relative to `assets/`.
    pub path: &'static str,
    /// Steps per chunk of the bare Rapier step, under the constant t = 0 torque (no feedback):
    /// [`CHUNK`], except G1's 1000, whose right sole drifts past `simulation.foot_drift_limit`
    /// (5 mm) in Rapier's weld after 1.4 s of it (the closed loop holds it).
    pub bare_rapier_chunk: u64,
}

/// The shipped robots and their scenarios, smallest first: HOAP-2 (`assets/sandbox.toml`, 20
/// joints), Unitree G1 (`assets/scenarios/g1_wipe.toml`, 29 joints), PAL Talos
/// (`assets/scenarios/talos_wipe.toml`, 32 joints).
pub const ROBOT_SCENARIOS: [RobotScenario; 3] = [
    RobotScenario { suffix: "", path: "sandbox.toml", bare_rapier_chunk: CHUNK },
    RobotScenario { suffix: "_g1", path: "scenarios/g1_wipe.toml", bare_rapier_chunk: 1000 },
    RobotScenario { suffix: "_talos", path: "scenarios/talos_wipe.toml", bare_rapier_chunk: CHUNK },
];

/// A shipped scenario, `path` relative to `assets/` (welded feet, as shipped: checked).
pub fn scenario_config(path: &str) -> SandboxConfig {
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets").join(path);
    let config = load_config(&file, &[]).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    assert!(matches!(config.feet.model, sandbox::config::FeetModel::Welded), "{path}: welded feet");
    config
}

/// A fresh (settled) scenario and the controller's static holding torque of t = 0.
pub fn standing(config: &SandboxConfig) -> (Setup, DVector<f64>) {
    let mut s = setup(config).expect("setup");
    let m = MeasuredState { q: &s.q, v: &s.v, hand_push_force: [Vector3::zeros(); 2] };
    let tau = s.controller.step(&s.model, &mut s.data, 0.0, &m).expect("step").tau_ref.clone();
    (s, tau)
}

/// `steps` bare plant steps under a constant torque.
#[inline(never)]
pub fn plant_steps(s: &mut Setup, tau: &DVector<f64>, steps: u64) {
    for _ in 0..steps {
        s.plant.step(black_box(tau)).expect("plant step");
    }
}

/// `steps` closed-loop steps (state read-back, controller, plant step) from step `k0` on.
#[inline(never)]
pub fn closed_loop_steps(s: &mut Setup, dt: f64, k0: u64, steps: u64) {
    let Setup { model, data, plant, controller, q, v, .. } = s;
    for k in k0..k0 + steps {
        plant.state(q, v);
        let push = plant.hand_push_force();
        let m = MeasuredState { q, v, hand_push_force: [push, Vector3::zeros()] };
        let r = controller.step(model, data, k as f64 * dt, &m).expect("controller step");
        plant.step(black_box(&r.tau_ref)).expect("plant step");
    }
}

/// The time of `iters` steps for criterion's `iter_custom`: in chunks of at most [`CHUNK`], each
/// from a fresh `start()` (not timed), `run(state, n)` doing the `n` timed steps.
pub fn timed_in_chunks<S>(iters: u64, start: impl FnMut() -> S, run: impl FnMut(&mut S, u64)) -> Duration {
    timed_in_chunks_of(CHUNK, iters, start, run)
}

/// [`timed_in_chunks`] with chunks of at most `chunk` steps.
pub fn timed_in_chunks_of<S>(
    chunk: u64,
    iters: u64,
    mut start: impl FnMut() -> S,
    mut run: impl FnMut(&mut S, u64),
) -> Duration {
    let mut total = Duration::ZERO;
    let mut done = 0;
    while done < iters {
        let mut state = start();
        let chunk = (iters - done).min(chunk);
        let t0 = Instant::now();
        run(&mut state, chunk);
        total += t0.elapsed();
        done += chunk;
    }
    total
}
