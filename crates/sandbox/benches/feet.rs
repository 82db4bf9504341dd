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
//! inclusive cost (docs/performance.md has the command).

#[allow(dead_code)] // each benchmark uses part of it
mod support;

use std::hint::black_box;

use criterion::Criterion;
use nalgebra::DVector;
use sandbox::config::{FeetModel, SandboxConfig};
use sandbox::scenario::Setup;
use support::{closed_loop_steps, plant_steps, shipped_config, standing, timed_in_chunks};

fn config(feet: FeetModel) -> SandboxConfig {
    let mut c = shipped_config();
    c.feet.model = feet;
    c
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
    closed_loop_steps(s, dt, 0, steps);
}

#[inline(never)]
fn count_contact_closed_loop_steps(s: &mut Setup, dt: f64, steps: u64) {
    black_box(4u8);
    closed_loop_steps(s, dt, 0, steps);
}

fn timed(c: &mut Criterion, name: &str, config: &SandboxConfig, closed_loop: bool) {
    let dt = config.simulation.dt;
    c.bench_function(name, |b| {
        b.iter_custom(|iters| {
            timed_in_chunks(
                iters,
                || standing(config),
                |(s, tau), n| {
                    if closed_loop {
                        closed_loop_steps(s, dt, 0, n);
                    } else {
                        plant_steps(s, tau, n);
                    }
                },
            )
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
