//! The cost of standing on the floor: one Rapier step, and one closed-loop step (state read-back,
//! RNS controller, plant step), with both feet welded (the paper, the shipped default) and with
//! contact feet (`feet.model = "contact"`: two box soles on a static floor, Coulomb friction),
//! both at the shipped settings otherwise.
//!
//! The bare step applies the controller's static holding torque of t = 0 to the settled robot;
//! the closed-loop step runs the scenario from t = 0. Both restart every 2000 steps, outside the
//! timed region.
//!
//! Instruction counts (stable on a loaded machine, unlike wall time): with `FEET_STEP_COUNT=N`
//! set, the binary skips criterion and runs N steps of each kind inside the functions
//! `count_welded_plant_steps`, `count_contact_plant_steps`, `count_welded_closed_loop_steps` and
//! `count_contact_closed_loop_steps`, so that `valgrind --tool=callgrind` reports each one's
//! inclusive cost (README "Performance" has the command).

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::Criterion;
use nalgebra::{DVector, Vector3};
use rns_control::controller::MeasuredState;
use sandbox::config::{load_config, FeetModel, SandboxConfig};
use sandbox::scenario::{setup, Setup};

fn config(feet: FeetModel) -> SandboxConfig {
    let mut c =
        load_config(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/sandbox.toml")), &[])
            .expect("shipped config loads");
    c.feet.model = feet;
    c
}

/// A fresh, settled scenario and the controller's static holding torque of t = 0.
fn standing(config: &SandboxConfig) -> (Setup, DVector<f64>) {
    let mut s = setup(config).expect("setup");
    let m = MeasuredState { q: &s.q, v: &s.v, hand_push_force: [Vector3::zeros(); 2] };
    let tau = s.controller.step(&s.model, &mut s.data, 0.0, &m).expect("step").tau_ref.clone();
    (s, tau)
}

/// `steps` bare plant steps under a constant torque.
#[inline(never)]
fn plant_steps(s: &mut Setup, tau: &DVector<f64>, steps: u64) {
    for _ in 0..steps {
        s.plant.step(black_box(tau)).expect("plant step");
    }
}

/// `steps` closed-loop steps (state, controller, plant) from t = 0.
#[inline(never)]
fn closed_loop_steps(s: &mut Setup, dt: f64, steps: u64) {
    let Setup { model, data, plant, controller, q, v, .. } = s;
    for k in 0..steps {
        plant.state(q, v);
        let push = plant.hand_push_force();
        let m = MeasuredState { q, v, hand_push_force: [push, Vector3::zeros()] };
        let r = controller.step(model, data, k as f64 * dt, &m).expect("controller step");
        plant.step(black_box(&r.tau_ref)).expect("plant step");
    }
}

// Each `count_*` function differs from its twin by a marker, so that the compiler cannot merge
// the identical bodies into one symbol (it did: callgrind then saw the welded name only).

#[inline(never)]
fn count_welded_plant_steps(s: &mut Setup, tau: &DVector<f64>, steps: u64) {
    black_box(1u8);
    plant_steps(s, tau, steps);
}

#[inline(never)]
fn count_contact_plant_steps(s: &mut Setup, tau: &DVector<f64>, steps: u64) {
    black_box(2u8);
    plant_steps(s, tau, steps);
}

#[inline(never)]
fn count_welded_closed_loop_steps(s: &mut Setup, dt: f64, steps: u64) {
    black_box(3u8);
    closed_loop_steps(s, dt, steps);
}

#[inline(never)]
fn count_contact_closed_loop_steps(s: &mut Setup, dt: f64, steps: u64) {
    black_box(4u8);
    closed_loop_steps(s, dt, steps);
}

fn timed(c: &mut Criterion, name: &str, config: &SandboxConfig, closed_loop: bool) {
    let dt = config.simulation.dt;
    let chunk_len = 2000u64;
    c.bench_function(name, |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            let mut done = 0;
            while done < iters {
                let (mut s, tau) = standing(config);
                let chunk = (iters - done).min(chunk_len);
                let start = Instant::now();
                if closed_loop {
                    closed_loop_steps(&mut s, dt, chunk);
                } else {
                    plant_steps(&mut s, &tau, chunk);
                }
                total += start.elapsed();
                done += chunk;
            }
            total
        })
    });
}

fn main() {
    let welded = config(FeetModel::Welded);
    let contact = config(FeetModel::Contact);
    if let Ok(n) = std::env::var("FEET_STEP_COUNT") {
        let n: u64 = n.parse().expect("FEET_STEP_COUNT is a number of steps");
        let (mut s, tau) = standing(&welded);
        count_welded_plant_steps(&mut s, &tau, n);
        let (mut s, tau) = standing(&contact);
        count_contact_plant_steps(&mut s, &tau, n);
        let (mut s, _) = standing(&welded);
        count_welded_closed_loop_steps(&mut s, welded.simulation.dt, n);
        let (mut s, _) = standing(&contact);
        count_contact_closed_loop_steps(&mut s, contact.simulation.dt, n);
        println!("ran {n} steps of each: welded and contact plant steps, welded and contact closed-loop steps");
        return;
    }
    let mut c = Criterion::default().configure_from_args();
    timed(&mut c, "plant_step_welded", &welded, false);
    timed(&mut c, "plant_step_contact", &contact, false);
    timed(&mut c, "closed_loop_step_welded", &welded, true);
    timed(&mut c, "closed_loop_step_contact", &contact, true);
    c.final_summary();
}
