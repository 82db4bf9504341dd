//! The bare Rapier step of HOAP-2 and one closed-loop step (state read-back + RNS controller +
//! plant step), both at the scenario defaults (shipped `assets/sandbox.toml`: dt = 1 ms,
//! 1 substep × 4 PGS iterations, both feet welded, spring wall): `plant_step`,
//! `closed_loop_step`. The same for Unitree G1 and PAL Talos on their shipped scenarios
//! (`assets/scenarios/g1_wipe.toml`, `talos_wipe.toml`: the same settings, welded feet):
//! `plant_step_g1`, `closed_loop_step_g1`, `plant_step_talos`, `closed_loop_step_talos`.
//! (G1's bare step restarts every 1000 steps: `support::RobotScenario::bare_rapier_chunk`.)
//!
//! The bare step applies the controller's static holding torque of t = 0, so the robot stands
//! still as it does in the scenario (a limp robot would fold and measure Rapier on a collapsing
//! robot instead). The closed-loop step runs the scenario itself from t = 0; both restart from
//! the initial posture every 2000 steps, outside the timed region.
//!
//! Instruction counts (stable on a loaded machine, unlike wall time): with
//! `PLANT_STEP_COUNT=N` set, the binary skips criterion and runs N bare steps then N closed-loop
//! steps from t = 0, inside the functions `count_plant_steps` and `count_closed_loop_steps`
//! (HOAP-2), `count_plant_steps_g1`, `count_closed_loop_steps_g1`, `count_plant_steps_talos` and
//! `count_closed_loop_steps_talos`, so that `valgrind --tool=callgrind` reports each one's
//! inclusive cost (docs/performance.md has the command; N ≤ 1000 for G1's bare steps).

#[allow(dead_code)] // each benchmark uses part of it
mod support;

use std::hint::black_box;

use criterion::Criterion;
use nalgebra::DVector;
use sandbox::config::SandboxConfig;
use sandbox::scenario::{setup, Setup};
use support::{
    closed_loop_steps, plant_steps, scenario_config, shipped_config, standing, timed_in_chunks, timed_in_chunks_of,
    ROBOT_SCENARIOS,
};

#[inline(never)]
fn count_plant_steps(s: &mut Setup, tau: &DVector<f64>, steps: u64) {
    plant_steps(s, tau, steps);
}

#[inline(never)]
fn count_closed_loop_steps(s: &mut Setup, dt: f64, steps: u64) {
    closed_loop_steps(s, dt, 0, steps);
}

// G1's and Talos's, each with its own marker so that the compiler cannot merge the bodies.

#[inline(never)]
fn count_plant_steps_g1(s: &mut Setup, tau: &DVector<f64>, steps: u64) {
    black_box(1u8);
    plant_steps(s, tau, steps);
}

#[inline(never)]
fn count_closed_loop_steps_g1(s: &mut Setup, dt: f64, steps: u64) {
    black_box(2u8);
    closed_loop_steps(s, dt, 0, steps);
}

#[inline(never)]
fn count_plant_steps_talos(s: &mut Setup, tau: &DVector<f64>, steps: u64) {
    black_box(3u8);
    plant_steps(s, tau, steps);
}

#[inline(never)]
fn count_closed_loop_steps_talos(s: &mut Setup, dt: f64, steps: u64) {
    black_box(4u8);
    closed_loop_steps(s, dt, 0, steps);
}

fn bench(c: &mut Criterion, suffix: &str, bare_chunk: u64, config: &SandboxConfig) {
    let dt = config.simulation.dt;
    c.bench_function(&format!("plant_step{suffix}"), |b| {
        b.iter_custom(|iters| {
            timed_in_chunks_of(bare_chunk, iters, || standing(config), |(s, tau), n| plant_steps(s, tau, n))
        })
    });
    c.bench_function(&format!("closed_loop_step{suffix}"), |b| {
        b.iter_custom(|iters| {
            timed_in_chunks(iters, || setup(config).expect("setup"), |s, n| closed_loop_steps(s, dt, 0, n))
        })
    });
}

fn main() {
    let config = shipped_config();
    if let Ok(n) = std::env::var("PLANT_STEP_COUNT") {
        let n: u64 = n.parse().expect("PLANT_STEP_COUNT is a number of steps");
        let (mut s, tau) = standing(&config);
        count_plant_steps(&mut s, &tau, n);
        let mut s = setup(&config).expect("setup");
        count_closed_loop_steps(&mut s, config.simulation.dt, n);
        let g1 = scenario_config(ROBOT_SCENARIOS[1].path);
        let (mut s, tau) = standing(&g1);
        count_plant_steps_g1(&mut s, &tau, n);
        let mut s = setup(&g1).expect("setup");
        count_closed_loop_steps_g1(&mut s, g1.simulation.dt, n);
        let talos = scenario_config(ROBOT_SCENARIOS[2].path);
        let (mut s, tau) = standing(&talos);
        count_plant_steps_talos(&mut s, &tau, n);
        let mut s = setup(&talos).expect("setup");
        count_closed_loop_steps_talos(&mut s, talos.simulation.dt, n);
        println!("ran {n} bare plant steps and {n} closed-loop steps of each robot (HOAP-2, G1, Talos)");
        return;
    }
    let mut c = Criterion::default().configure_from_args();
    for r in &ROBOT_SCENARIOS {
        bench(&mut c, r.suffix, r.bare_rapier_chunk, &scenario_config(r.path));
    }
    c.final_summary();
}
