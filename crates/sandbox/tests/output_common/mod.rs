//! Synthetic runs shared by the `output_*` tests.
#![allow(dead_code)]

use sandbox::output::{Channels, Sample};

/// Owned per-step data from which a [`Sample`] is borrowed, like the runner's buffers.
pub struct Frame {
    pub t: f64,
    pub hand: [f64; 3],
    pub hand_des: [f64; 3],
    pub push: [f64; 3],
    pub push_des: [f64; 3],
    pub force_ref: [f64; 3],
    pub left_err: [f64; 3],
    pub com: [f64; 3],
    pub com_des: [f64; 3],
    pub lc: [f64; 3],
    pub ldot_ref: [f64; 6],
    pub q: Vec<f64>,
    pub dq: Vec<f64>,
    pub tau: Vec<f64>,
    pub foot_r: [f64; 6],
    pub foot_l: [f64; 6],
    pub drift: f64,
    pub violations: u32,
}

impl Frame {
    pub fn new(n: usize) -> Self {
        Self {
            t: 0.0,
            hand: [0.0; 3],
            hand_des: [0.0; 3],
            push: [0.0; 3],
            push_des: [0.0; 3],
            force_ref: [0.0; 3],
            left_err: [0.0; 3],
            com: [0.0; 3],
            com_des: [0.0; 3],
            lc: [0.0; 3],
            ldot_ref: [0.0; 6],
            q: vec![0.0; n],
            dq: vec![0.0; n],
            tau: vec![0.0; n],
            foot_r: [0.0; 6],
            foot_l: [0.0; 6],
            drift: 0.0,
            violations: 0,
        }
    }

    pub fn sample(&self) -> Sample<'_> {
        Sample {
            t: self.t,
            hand_position: self.hand,
            hand_position_des: self.hand_des,
            hand_push_force: self.push,
            hand_push_force_des: self.push_des,
            hand_force_ref: self.force_ref,
            left_hand_position_error: self.left_err,
            com: self.com,
            com_des: self.com_des,
            angular_momentum_com: self.lc,
            momentum_rate_ref: self.ldot_ref,
            joint_positions: &self.q,
            joint_velocities: &self.dq,
            joint_torques: &self.tau,
            foot_wrench_right: self.foot_r,
            foot_wrench_left: self.foot_l,
            foot_drift: self.drift,
            joint_limit_margin_violations: self.violations,
            feasibility: Default::default(),
            qp: Default::default(),
            wall: Default::default(),
        }
    }
}

pub fn hoap2() -> Channels {
    Channels::shipped()
}

fn after(t: f64, t0: f64) -> f64 {
    (t - t0).max(0.0)
}

/// Decay `exp(-(t - t0)/tau)` that is zero before `t0`.
fn decay(t: f64, t0: f64, tau: f64) -> f64 {
    if t < t0 {
        0.0
    } else {
        (-(t - t0) / tau).exp()
    }
}

/// A realistic-looking run at step `k` of `dt`: the hand reaches the wall at 0.5 s (force
/// error that rings down), wipes along y from 1 s (position error that appears and decays),
/// the CoM shifts sideways between 1 s and 3 s (error and angular momentum bump), legs and
/// arms move accordingly. Deterministic in `k`.
pub fn realistic(f: &mut Frame, k: usize, dt: f64) {
    use std::f64::consts::PI;
    let t = k as f64 * dt;
    f.t = t;
    let wipe = if t > 1.0 { (PI * (t - 1.0)).sin() } else { 0.0 };
    f.hand_des = [0.16, -0.09 + 0.03 * wipe, 0.05];
    let e_hand = [
        1.2e-3 * decay(t, 0.5, 0.25),
        2.0e-3 * wipe * decay(t, 1.0, 1.5),
        0.6e-3 * (2.0 * PI * after(t, 1.0)).sin() * decay(t, 1.0, 0.8),
    ];
    for a in 0..3 {
        f.hand[a] = f.hand_des[a] - e_hand[a];
    }
    let fdes = 5.0 * (after(t, 0.5) / 0.5).min(1.0);
    f.push_des = [fdes, 0.0, 0.0];
    let e_force = 1.8 * decay(t, 0.5, 0.15) * (8.0 * PI * after(t, 0.5)).cos() + 0.3 * wipe * decay(t, 1.0, 2.0);
    f.push = [fdes - e_force, 0.02 * wipe, -0.01 * wipe];
    f.force_ref = [fdes + 0.5 * e_force, 0.0, 0.0];
    f.left_err = [1e-4 * decay(t, 1.0, 0.5), 0.0, 0.0];
    let shift = if t < 1.0 {
        0.0
    } else if t < 3.0 {
        0.5 - 0.5 * (PI * (t - 1.0) / 2.0).cos()
    } else {
        1.0
    };
    f.com_des = [0.01, 0.03 * shift, -0.02];
    let e_com = [
        0.5e-3 * (PI * after(t, 1.0)).sin() * decay(t, 1.0, 1.0),
        4.0e-3 * (PI * after(t, 1.0) / 2.0).sin() * decay(t, 1.0, 1.0),
        0.2e-3 * decay(t, 1.0, 0.3),
    ];
    for a in 0..3 {
        f.com[a] = f.com_des[a] - e_com[a];
    }
    f.lc = [
        0.02 * (PI * after(t, 1.0)).sin() * decay(t, 1.0, 1.2),
        0.008 * (2.0 * PI * after(t, 1.0)).sin() * decay(t, 1.0, 1.0),
        0.004 * wipe * decay(t, 1.0, 3.0),
    ];
    f.ldot_ref = [0.0, 0.3 * wipe, 0.0, 0.01 * wipe, 0.0, 0.0];
    let sway = if (1.0..3.0).contains(&t) { (PI * (t - 1.0) / 2.0).sin() } else { 0.0 };
    for j in 0..f.dq.len() {
        let gain = 1.0 + 0.25 * j as f64;
        let v = match j {
            0..=11 => {
                let side = if j < 6 { 1.0 } else { -1.0 };
                side * 0.02 * gain * sway + 0.01 * gain * decay(t, 0.5, 0.2)
            }
            12..=15 => 0.12 * gain * (PI * after(t, 1.0) + j as f64).cos() * (t > 1.0) as u8 as f64,
            _ => 0.01 * gain * decay(t, 0.5, 0.3) * (6.0 * PI * after(t, 0.5)).sin(),
        };
        f.dq[j] = v;
        f.q[j] += v * dt;
        f.tau[j] = 2.0 * (0.3 * j as f64 + t).sin();
    }
    f.foot_r = [0.1, 0.0, 30.0 - 300.0 * f.com[1], 0.0, 0.2, 0.0];
    f.foot_l = [-0.1, 0.0, 30.0 + 300.0 * f.com[1], 0.0, -0.2, 0.0];
    f.drift = 1e-6 * t;
    f.violations = 0;
}
