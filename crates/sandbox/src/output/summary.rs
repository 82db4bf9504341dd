//! Summary statistics over every sample of a run, and their JSON / table forms.

use std::collections::VecDeque;
use std::fmt::Write as _;
use std::io;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::Sample;

/// Width of the window of `max_joint_speed_last_second_rad_s`, s.
const LAST_WINDOW_S: f64 = 1.0;
/// Slack on the window start: `t = k·dt` accumulates rounding, and a sample that is nominally
/// exactly 1 s before the last one belongs to the window. 1 ns is far below any control period.
const WINDOW_SLACK_S: f64 = 1e-9;

/// One-line statistics of a run, written to `summary.json` and compared between runs.
///
/// All errors are desired − actual; norms are Euclidean over x, y, z. "final" is the last
/// sample, "peak" the maximum over every sample, "rms" the root mean square over every sample
/// (uniform steps assumed). Non-finite values (a diverged run) are counted in
/// `non_finite_steps` and left out of peaks and RMS; a non-finite number is written to JSON as
/// `null` and read back as NaN.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSummary {
    /// Number of samples pushed (control steps).
    pub steps: u64,
    /// Simulated time of the last sample, s.
    #[serde(with = "f64_or_null")]
    pub sim_time_s: f64,
    /// Wall-clock time of the run, s, as given to `finish`.
    #[serde(with = "f64_or_null")]
    pub wall_time_s: f64,
    /// `sim_time_s / wall_time_s` (NaN when the wall time is not positive).
    #[serde(with = "f64_or_null")]
    pub real_time_factor: f64,

    /// |hand position error| at the last sample, mm.
    #[serde(with = "f64_or_null")]
    pub final_hand_position_error_mm: f64,
    /// Right-hand position error x, y, z at the last sample, mm.
    #[serde(with = "vec3_or_null")]
    pub final_hand_position_error_xyz_mm: [f64; 3],
    /// |push_des_x − push_x| at the last sample, N.
    #[serde(with = "f64_or_null")]
    pub final_hand_force_error_n: f64,
    /// |CoM error| at the last sample, mm.
    #[serde(with = "f64_or_null")]
    pub final_com_error_mm: f64,
    /// CoM error x, y, z at the last sample, mm.
    #[serde(with = "vec3_or_null")]
    pub final_com_error_xyz_mm: [f64; 3],
    /// |l_c| at the last sample, kg·m²/s.
    #[serde(with = "f64_or_null")]
    pub final_angular_momentum: f64,
    /// l_c x, y, z at the last sample, kg·m²/s.
    #[serde(with = "vec3_or_null")]
    pub final_angular_momentum_xyz: [f64; 3],
    /// |left-hand position error| at the last sample, mm.
    #[serde(with = "f64_or_null")]
    pub final_left_hand_position_error_mm: f64,

    /// Largest |θ̇| over all joints and the samples with `t ≥ t_last − 1 s`, rad/s.
    #[serde(with = "f64_or_null")]
    pub max_joint_speed_last_second_rad_s: f64,
    /// The joint that reached `max_joint_speed_last_second_rad_s`.
    pub max_joint_speed_last_second_joint: String,

    /// Largest |hand position error| over the run, mm.
    #[serde(with = "f64_or_null")]
    pub peak_hand_position_error_mm: f64,
    /// Time of `peak_hand_position_error_mm`, s.
    #[serde(with = "f64_or_null")]
    pub peak_hand_position_error_t_s: f64,
    /// Largest |hand position error| along each of x, y, z over the run, mm (z: along the
    /// shipped stroke; x: the wall penetration).
    #[serde(default, with = "vec3_or_null")]
    pub peak_hand_position_error_xyz_mm: [f64; 3],
    /// Largest |hand force error| over the run, N.
    #[serde(with = "f64_or_null")]
    pub peak_hand_force_error_n: f64,
    /// Time of `peak_hand_force_error_n`, s.
    #[serde(with = "f64_or_null")]
    pub peak_hand_force_error_t_s: f64,
    /// Largest |CoM error| over the run, mm.
    #[serde(with = "f64_or_null")]
    pub peak_com_error_mm: f64,
    /// Time of `peak_com_error_mm`, s.
    #[serde(with = "f64_or_null")]
    pub peak_com_error_t_s: f64,
    /// Largest |l_c| over the run, kg·m²/s.
    #[serde(with = "f64_or_null")]
    pub peak_angular_momentum: f64,
    /// Largest |θ̇| over the run and all joints, rad/s.
    #[serde(with = "f64_or_null")]
    pub peak_joint_speed_rad_s: f64,
    /// Largest |τ| over the run and all joints, N·m.
    #[serde(with = "f64_or_null")]
    pub peak_joint_torque_nm: f64,

    /// RMS of |hand position error| over the run, mm.
    #[serde(with = "f64_or_null")]
    pub rms_hand_position_error_mm: f64,
    /// RMS of the hand force error over the run, N.
    #[serde(with = "f64_or_null")]
    pub rms_hand_force_error_n: f64,
    /// RMS of |CoM error| over the run, mm.
    #[serde(with = "f64_or_null")]
    pub rms_com_error_mm: f64,

    /// Largest sole displacement from its t = 0 pose over the run, mm.
    #[serde(with = "f64_or_null")]
    pub max_foot_drift_mm: f64,
    /// Smallest ground normal force (z of the reaction) on either sole over the run after t = 0
    /// (the reaction of a step is known once the plant has taken it), N; a value near or below
    /// zero means a foot (nearly) lifted or is held by a constraint. A run's summary holds the
    /// feasibility report's value (sole-frame normal force over every step with a measured
    /// reaction, the settled t = 0 one included): the true minimum over the motion, no solver
    /// start-up transient (`simulation.settle_time`).
    #[serde(with = "f64_or_null")]
    pub min_foot_normal_force_n: f64,
    /// Sum over steps of the number of joints beyond their limits (steps × joints).
    pub joint_limit_violations: u64,
    /// Number of samples that held a non-finite number.
    pub non_finite_steps: u64,
    /// Time of the first sample that held a non-finite number, s.
    pub first_non_finite_t_s: Option<f64>,

    // The feasibility report (docs/feasibility.md; `crate::feasibility`), filled by the
    // runner with [`RunSummary::set_feasibility`]; `null` (None) where not evaluated or
    // undefined. `min_foot_normal_force_n` above is its normal-force minimum.
    /// Smallest signed distance of either sole's CoP to its polygon's edges (positive inside), mm.
    #[serde(default)]
    pub min_cop_margin_mm: Option<f64>,
    /// The sole of `min_cop_margin_mm` (`RLEGEE` / `LLEGEE`).
    #[serde(default)]
    pub min_cop_margin_foot: String,
    /// The time of `min_cop_margin_mm`, s.
    #[serde(default)]
    pub min_cop_margin_t_s: Option<f64>,
    /// Largest friction use `|f_t| / f_n` of either sole.
    #[serde(default)]
    pub max_friction_ratio: Option<f64>,
    /// Its sole.
    #[serde(default)]
    pub max_friction_ratio_foot: String,
    /// Its time, s.
    #[serde(default)]
    pub max_friction_ratio_t_s: Option<f64>,
    /// The friction coefficient μ the friction use is judged against (`feet.friction`).
    #[serde(default)]
    pub friction_coefficient: Option<f64>,
    /// Largest torsional friction use of either sole (`τ_z / τ_max` of the sole rectangle's contact
    /// wrench cone, see `feasibility::geometry`; infinite, so `null` in summary.json, when a yaw
    /// moment met no capacity).
    #[serde(default)]
    pub max_torsion_ratio: Option<f64>,
    /// Its sole.
    #[serde(default)]
    pub max_torsion_ratio_foot: String,
    /// The sole of `min_foot_normal_force_n`.
    #[serde(default)]
    pub min_foot_normal_force_foot: String,
    /// The time of `min_foot_normal_force_n`, s.
    #[serde(default)]
    pub min_foot_normal_force_t_s: Option<f64>,
    /// Largest `|τ_j| / τ_max,j` over the joints and the run (`τ` as commanded).
    #[serde(default)]
    pub peak_torque_ratio: Option<f64>,
    /// Its joint.
    #[serde(default)]
    pub peak_torque_joint: String,
    /// Its time, s.
    #[serde(default)]
    pub peak_torque_t_s: Option<f64>,
    /// Largest `|θ̇_j| / θ̇_max,j`.
    #[serde(default)]
    pub peak_speed_ratio: Option<f64>,
    /// Its joint.
    #[serde(default)]
    pub peak_speed_joint: String,
    /// Its time, s.
    #[serde(default)]
    pub peak_speed_t_s: Option<f64>,
    /// Steps at which some commanded `|τ_j|` exceeded `τ_max,j`.
    #[serde(default)]
    pub torque_over_limit_steps: u64,
    /// Steps at which the plant clamped a torque to its limit (`simulation.torque_limits =
    /// "saturate"`; 0 when monitoring).
    #[serde(default)]
    pub torque_saturated_steps: u64,
    /// `feet.model` of the run (`welded` / `contact`).
    #[serde(default)]
    pub feet_model: String,
    /// `simulation.torque_limits` of the run (`monitor` / `saturate`).
    #[serde(default)]
    pub torque_limit_mode: String,
    /// No limit of the feasibility report was violated and the run did not stop early.
    #[serde(default = "yes")]
    pub feasible: bool,
    /// One sentence per violated limit, naming the quantity, the sole or joint, the time and the
    /// value, in the order they were first violated (a stopped run's stop last, which
    /// `summary.json` also gives as `status`, `error` and `stopped_at_t_s`).
    #[serde(default)]
    pub infeasible_reasons: Vec<String>,
    /// Steps at which the contact QP ran its solver (the paper's foot wrenches violated a
    /// contact constraint); 0 with the pseudo-inverse distribution.
    #[serde(default)]
    pub qp_solved_steps: u64,
    /// Steps at which the contact QP had to relax a constraint (any level).
    #[serde(default)]
    pub qp_relaxed_steps: u64,
    /// Steps at which it dropped the CoP margin (and no more).
    #[serde(default)]
    pub qp_relaxed_cop_margin_steps: u64,
    /// Steps at which it softened the momentum rate (the contacts still held).
    #[serde(default)]
    pub qp_relaxed_momentum_rate_steps: u64,
    /// Steps at which its solver failed (the paper's wrenches were used).
    #[serde(default)]
    pub qp_solver_failed_steps: u64,
    /// Largest momentum-rate shortfall of a softened step, max |component| of the achieved minus
    /// the reference impressed wrench, N or N·m; 0 when the momentum rate was never softened.
    #[serde(default, with = "f64_or_null")]
    pub qp_max_momentum_residual: f64,
    /// Largest friction force of the wall on the hand `|f_t|` over the run, N (0 on a
    /// frictionless wall; docs/friction.md).
    #[serde(default, with = "f64_or_null")]
    pub peak_wall_friction_n: f64,
    /// Distance the hand slid over the wall while touching it (the integral of the slip speed),
    /// mm; on a frictionless wall, the whole path in contact.
    #[serde(default, with = "f64_or_null")]
    pub wall_slip_distance_mm: f64,
    /// Steps at which the hand stuck to the wall (touching, friction inside the cone).
    #[serde(default)]
    pub wall_stick_steps: u64,
    /// Steps at which the hand slid over the wall (touching, not sticking).
    #[serde(default)]
    pub wall_slip_steps: u64,
    /// Changes from sticking to sliding or back while touching.
    #[serde(default)]
    pub wall_stick_slip_transitions: u64,
    /// Height of the wiped stripe: the z extent of the hand's path while touching the wall, mm
    /// (the shipped stroke is 30 mm).
    #[serde(default, with = "f64_or_null")]
    pub wiped_stripe_mm: f64,
    /// What drew the frames (adapter, backend, MSAA samples, FXAA, shadows, size); absent in
    /// a run without frames. Written, not read back: it describes the run, it is not a metric
    /// (so `sweep`, whose variants never render, does not list it).
    #[serde(skip_serializing_if = "Option::is_none", skip_deserializing)]
    pub render: Option<rns_render::RenderInfo>,
}

fn yes() -> bool {
    true
}

/// Running statistics, updated with every sample without allocating (the last-second window
/// is a monotonic deque whose length is bounded by the samples in one second; it is
/// preallocated for a 1 ms step and only grows, amortised, for a finer one).
#[derive(Debug, Clone)]
pub(crate) struct Stats {
    steps: u64,
    t_last: f64,
    final_hand: [f64; 3],
    final_force: f64,
    final_com: [f64; 3],
    final_lc: [f64; 3],
    final_left_hand: [f64; 3],
    peak_hand: Peak,
    peak_hand_xyz: [f64; 3],
    peak_force: Peak,
    peak_com: Peak,
    peak_lc: f64,
    peak_speed: f64,
    peak_torque: f64,
    sum_sq_hand: f64,
    sum_sq_force: f64,
    sum_sq_com: f64,
    finite_steps: u64,
    max_drift_mm: f64,
    min_normal_force: f64,
    violations: u64,
    non_finite_steps: u64,
    first_non_finite_t: Option<f64>,
    qp_solved: u64,
    /// Steps per [`Relaxation`](rns_control::controller::Relaxation) level, in its order.
    qp_relaxed: [u64; 4],
    qp_max_residual: f64,
    wall: WallStats,
    /// (t, max |θ̇| at t, joint index), values strictly decreasing from front to back, so the
    /// front is the maximum over the window.
    window: VecDeque<(f64, f64, usize)>,
}

#[derive(Debug, Clone, Copy)]
struct Peak {
    value: f64,
    t: f64,
}

impl Peak {
    const NONE: Peak = Peak { value: f64::NAN, t: f64::NAN };

    /// Keeps the first occurrence of the maximum; ignores non-finite values.
    fn update(&mut self, value: f64, t: f64) {
        if value.is_finite() && (self.value.is_nan() || value > self.value) {
            *self = Peak { value, t };
        }
    }
}

/// Maximum that ignores NaN and starts from NaN ("no finite value yet").
fn fmax(acc: f64, v: f64) -> f64 {
    if v.is_finite() && (acc.is_nan() || v > acc) {
        v
    } else {
        acc
    }
}

fn fmin(acc: f64, v: f64) -> f64 {
    if v.is_finite() && (acc.is_nan() || v < acc) {
        v
    } else {
        acc
    }
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn sub_mm(des: [f64; 3], act: [f64; 3]) -> [f64; 3] {
    [(des[0] - act[0]) * 1e3, (des[1] - act[1]) * 1e3, (des[2] - act[2]) * 1e3]
}

/// Derived per-sample error channels shared by the CSV, the statistics and the plot series.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Errors {
    pub hand_mm: [f64; 3],
    pub force_n: f64,
    pub com_mm: [f64; 3],
    pub left_hand_mm: [f64; 3],
}

impl Errors {
    pub fn of(s: &Sample) -> Self {
        Self {
            hand_mm: sub_mm(s.hand_position_des, s.hand_position),
            force_n: s.hand_push_force_des[0] - s.hand_push_force[0],
            com_mm: sub_mm(s.com_des, s.com),
            left_hand_mm: [
                s.left_hand_position_error[0] * 1e3,
                s.left_hand_position_error[1] * 1e3,
                s.left_hand_position_error[2] * 1e3,
            ],
        }
    }
}

/// The hand–wall contact's running statistics (docs/friction.md).
#[derive(Debug, Clone)]
struct WallStats {
    peak_friction: f64,
    /// m.
    slip_distance: f64,
    stick_steps: u64,
    slip_steps: u64,
    transitions: u64,
    /// Stick (true) or slip of the last touching sample; `None` off the wall.
    last: Option<bool>,
    t_last: f64,
    /// z range of the hand while touching, m (`[+∞, −∞]` before the first touch).
    stripe: [f64; 2],
}

impl WallStats {
    fn new() -> Self {
        WallStats {
            peak_friction: 0.0,
            slip_distance: 0.0,
            stick_steps: 0,
            slip_steps: 0,
            transitions: 0,
            last: None,
            t_last: f64::NAN,
            stripe: [f64::INFINITY, f64::NEG_INFINITY],
        }
    }

    /// Adds a sample: the friction peak, the slip distance over the step since the last sample
    /// (its slip speed held), the stick and slip steps and their changes, the stripe.
    fn push(&mut self, s: &Sample) {
        let w = &s.wall;
        self.peak_friction = fmax(self.peak_friction, norm(w.friction));
        let dt = s.t - self.t_last;
        self.t_last = s.t;
        if !w.touching {
            self.last = None;
            return;
        }
        if dt.is_finite() {
            let slip = norm(w.slip_velocity);
            if slip.is_finite() {
                self.slip_distance += slip * dt;
            }
        }
        if w.sticking {
            self.stick_steps += 1;
        } else {
            self.slip_steps += 1;
        }
        if self.last.is_some_and(|l| l != w.sticking) {
            self.transitions += 1;
        }
        self.last = Some(w.sticking);
        let z = s.hand_position[2];
        if z.is_finite() {
            self.stripe = [self.stripe[0].min(z), self.stripe[1].max(z)];
        }
    }
}

fn sample_is_finite(s: &Sample) -> bool {
    let arrays3 = [
        s.hand_position,
        s.hand_position_des,
        s.hand_push_force,
        s.hand_push_force_des,
        s.hand_force_ref,
        s.left_hand_position_error,
        s.com,
        s.com_des,
        s.angular_momentum_com,
    ];
    arrays3.iter().flatten().all(|v| v.is_finite())
        && s.momentum_rate_ref.iter().all(|v| v.is_finite())
        && s.foot_wrench_right.iter().all(|v| v.is_finite())
        && s.foot_wrench_left.iter().all(|v| v.is_finite())
        && s.foot_drift.is_finite()
        && s.joint_positions.iter().all(|v| v.is_finite())
        && s.joint_velocities.iter().all(|v| v.is_finite())
        && s.joint_torques.iter().all(|v| v.is_finite())
}

impl Stats {
    pub fn new() -> Self {
        Self {
            steps: 0,
            t_last: f64::NAN,
            final_hand: [f64::NAN; 3],
            final_force: f64::NAN,
            final_com: [f64::NAN; 3],
            final_lc: [f64::NAN; 3],
            final_left_hand: [f64::NAN; 3],
            peak_hand: Peak::NONE,
            peak_hand_xyz: [f64::NAN; 3],
            peak_force: Peak::NONE,
            peak_com: Peak::NONE,
            peak_lc: f64::NAN,
            peak_speed: f64::NAN,
            peak_torque: f64::NAN,
            sum_sq_hand: 0.0,
            sum_sq_force: 0.0,
            sum_sq_com: 0.0,
            finite_steps: 0,
            max_drift_mm: f64::NAN,
            min_normal_force: f64::NAN,
            violations: 0,
            non_finite_steps: 0,
            first_non_finite_t: None,
            qp_solved: 0,
            qp_relaxed: [0; 4],
            qp_max_residual: 0.0,
            wall: WallStats::new(),
            // 1 s of 1 ms steps plus slack.
            window: VecDeque::with_capacity(1024),
        }
    }

    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Time of the last sample, NaN before the first.
    pub fn t_last(&self) -> f64 {
        self.t_last
    }

    /// Adds one sample; `e` are its derived errors. `t` has been checked finite and
    /// non-decreasing by the caller.
    pub fn push(&mut self, s: &Sample, e: &Errors) {
        let t = s.t;
        self.steps += 1;
        self.t_last = t;
        self.final_hand = e.hand_mm;
        self.final_force = e.force_n;
        self.final_com = e.com_mm;
        self.final_lc = s.angular_momentum_com;
        self.final_left_hand = e.left_hand_mm;

        let finite = sample_is_finite(s);
        if !finite {
            self.non_finite_steps += 1;
            self.first_non_finite_t.get_or_insert(t);
        }

        let hand = norm(e.hand_mm);
        let com = norm(e.com_mm);
        self.peak_hand.update(hand, t);
        for (p, e) in self.peak_hand_xyz.iter_mut().zip(e.hand_mm) {
            *p = fmax(*p, e.abs());
        }
        self.peak_force.update(e.force_n.abs(), t);
        self.peak_com.update(com, t);
        self.peak_lc = fmax(self.peak_lc, norm(s.angular_momentum_com));
        if finite {
            // RMS only over fully finite samples so one NaN does not poison the whole run.
            self.finite_steps += 1;
            self.sum_sq_hand += hand * hand;
            self.sum_sq_force += e.force_n * e.force_n;
            self.sum_sq_com += com * com;
        }
        self.max_drift_mm = fmax(self.max_drift_mm, s.foot_drift * 1e3);
        // The plant knows the ground reaction only once it has stepped: the t = 0 sample carries
        // no reaction yet.
        if s.t > 0.0 {
            self.min_normal_force = fmin(self.min_normal_force, fmin(s.foot_wrench_right[2], s.foot_wrench_left[2]));
        }
        self.violations += u64::from(s.joint_limit_margin_violations);
        self.qp_solved += u64::from(s.qp.solved);
        self.qp_relaxed[s.qp.relaxed as usize] += 1;
        self.qp_max_residual = fmax(self.qp_max_residual, s.qp.wrench_residual.amax());
        self.wall.push(s);

        let mut speed = f64::NAN;
        let mut joint = 0;
        for (i, dq) in s.joint_velocities.iter().enumerate() {
            let a = dq.abs();
            if a.is_finite() && (speed.is_nan() || a > speed) {
                speed = a;
                joint = i;
            }
        }
        for tau in s.joint_torques {
            self.peak_torque = fmax(self.peak_torque, tau.abs());
        }
        self.peak_speed = fmax(self.peak_speed, speed);

        let start = t - LAST_WINDOW_S - WINDOW_SLACK_S;
        while self.window.front().is_some_and(|&(tf, _, _)| tf < start) {
            self.window.pop_front();
        }
        if speed.is_finite() {
            // Older entries that are not larger can never be the window maximum again: the
            // new one outlives them.
            while self.window.back().is_some_and(|&(_, v, _)| v <= speed) {
                self.window.pop_back();
            }
            self.window.push_back((t, speed, joint));
        }
    }

    /// The summary so far; `None` before the first sample.
    pub fn summary(&self, joint_names: &[String], wall_time_s: f64) -> Option<RunSummary> {
        if self.steps == 0 {
            return None;
        }
        let rms = |sum: f64| {
            if self.finite_steps == 0 {
                f64::NAN
            } else {
                (sum / self.finite_steps as f64).sqrt()
            }
        };
        let (last_speed, last_joint) = match self.window.front() {
            Some(&(_, v, j)) => (v, joint_names.get(j).cloned().unwrap_or_default()),
            None => (f64::NAN, String::new()),
        };
        Some(RunSummary {
            steps: self.steps,
            sim_time_s: self.t_last,
            wall_time_s,
            real_time_factor: if wall_time_s > 0.0 { self.t_last / wall_time_s } else { f64::NAN },
            final_hand_position_error_mm: norm(self.final_hand),
            final_hand_position_error_xyz_mm: self.final_hand,
            final_hand_force_error_n: self.final_force.abs(),
            final_com_error_mm: norm(self.final_com),
            final_com_error_xyz_mm: self.final_com,
            final_angular_momentum: norm(self.final_lc),
            final_angular_momentum_xyz: self.final_lc,
            final_left_hand_position_error_mm: norm(self.final_left_hand),
            max_joint_speed_last_second_rad_s: last_speed,
            max_joint_speed_last_second_joint: last_joint,
            peak_hand_position_error_mm: self.peak_hand.value,
            peak_hand_position_error_t_s: self.peak_hand.t,
            peak_hand_position_error_xyz_mm: self.peak_hand_xyz,
            peak_hand_force_error_n: self.peak_force.value,
            peak_hand_force_error_t_s: self.peak_force.t,
            peak_com_error_mm: self.peak_com.value,
            peak_com_error_t_s: self.peak_com.t,
            peak_angular_momentum: self.peak_lc,
            peak_joint_speed_rad_s: self.peak_speed,
            peak_joint_torque_nm: self.peak_torque,
            rms_hand_position_error_mm: rms(self.sum_sq_hand),
            rms_hand_force_error_n: rms(self.sum_sq_force),
            rms_com_error_mm: rms(self.sum_sq_com),
            max_foot_drift_mm: self.max_drift_mm,
            min_foot_normal_force_n: self.min_normal_force,
            joint_limit_violations: self.violations,
            non_finite_steps: self.non_finite_steps,
            first_non_finite_t_s: self.first_non_finite_t,
            // Not evaluated by the recorder: see `RunSummary::set_feasibility`.
            min_cop_margin_mm: None,
            min_cop_margin_foot: String::new(),
            min_cop_margin_t_s: None,
            max_friction_ratio: None,
            max_friction_ratio_foot: String::new(),
            max_friction_ratio_t_s: None,
            friction_coefficient: None,
            max_torsion_ratio: None,
            max_torsion_ratio_foot: String::new(),
            min_foot_normal_force_foot: String::new(),
            min_foot_normal_force_t_s: None,
            peak_torque_ratio: None,
            peak_torque_joint: String::new(),
            peak_torque_t_s: None,
            peak_speed_ratio: None,
            peak_speed_joint: String::new(),
            peak_speed_t_s: None,
            torque_over_limit_steps: 0,
            torque_saturated_steps: 0,
            feet_model: String::new(),
            torque_limit_mode: String::new(),
            feasible: true,
            infeasible_reasons: Vec::new(),
            qp_solved_steps: self.qp_solved,
            qp_relaxed_steps: self.qp_relaxed[1..].iter().sum(),
            qp_relaxed_cop_margin_steps: self.qp_relaxed[1],
            qp_relaxed_momentum_rate_steps: self.qp_relaxed[2],
            qp_solver_failed_steps: self.qp_relaxed[3],
            qp_max_momentum_residual: self.qp_max_residual,
            peak_wall_friction_n: self.wall.peak_friction,
            wall_slip_distance_mm: self.wall.slip_distance * 1e3,
            wall_stick_steps: self.wall.stick_steps,
            wall_slip_steps: self.wall.slip_steps,
            wall_stick_slip_transitions: self.wall.transitions,
            wiped_stripe_mm: if self.wall.stripe[0] <= self.wall.stripe[1] {
                (self.wall.stripe[1] - self.wall.stripe[0]) * 1e3
            } else {
                0.0
            },
            render: None,
        })
    }
}

/// `Some(v)` for a finite `v`.
fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// Whether a smaller value of a table row is better (errors) or the row is neutral.
#[derive(Clone, Copy, PartialEq)]
enum Sense {
    LowerIsBetter,
    HigherIsBetter,
    Neutral,
}

/// How a run ended, the first keys of `summary.json`: `"status": "ok"` for a completed run;
/// `"status": "failed"` with `"error"` (the reason, as printed) and `"stopped_at_t_s"` (the
/// simulated time it stopped at; `null` when it stopped before the first step) for a failed
/// one, whose metrics are those of the samples up to that instant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunOutcome {
    /// `ok` or `failed`.
    pub status: String,
    /// Why the run failed.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub error: Option<String>,
    /// Simulated time of the stop, s.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub stopped_at_t_s: Option<f64>,
}

impl RunOutcome {
    /// A completed run.
    pub fn ok() -> Self {
        Self { status: "ok".into(), error: None, stopped_at_t_s: None }
    }

    /// A failed run: why, and when (simulated time; `None` before the first step).
    pub fn failed(error: impl Into<String>, stopped_at_t_s: Option<f64>) -> Self {
        Self {
            status: "failed".into(),
            error: Some(error.into()),
            stopped_at_t_s: stopped_at_t_s.filter(|t| t.is_finite()),
        }
    }
}

/// `summary.json`: the outcome, then the metrics (none when the run failed before its first
/// step).
#[derive(Serialize)]
struct SummaryFile<'a> {
    #[serde(flatten)]
    outcome: &'a RunOutcome,
    #[serde(flatten)]
    summary: Option<&'a RunSummary>,
}

/// Writes `summary.json` for `outcome` with the metrics so far, if any (pretty JSON, one
/// trailing newline).
pub fn write_outcome_json(path: &Path, outcome: &RunOutcome, summary: Option<&RunSummary>) -> io::Result<()> {
    let mut text = serde_json::to_string_pretty(&SummaryFile { outcome, summary }).map_err(io::Error::other)?;
    text.push('\n');
    // Through a temporary file and a rename: a full disk leaves no empty or cut summary.json
    // (the temporary file is removed), and a reader sees the old file or the whole new one.
    let err = |e: io::Error| io::Error::new(e.kind(), format!("writing summary {}: {e}", path.display()));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    if let Err(e) = std::fs::write(&tmp, text) {
        let _ = std::fs::remove_file(&tmp);
        return Err(err(e));
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        err(e)
    })
}

impl RunSummary {
    /// Takes the feasibility report's keys (the normal-force minimum included: the report's is
    /// taken over every step that carries a measured reaction, the settled t = 0 one too), and
    /// the run's foot model and torque-limit mode.
    pub fn set_feasibility(
        &mut self,
        r: &crate::feasibility::FeasibilityReport,
        feet_model: &str,
        torque_limit_mode: &str,
    ) {
        self.min_cop_margin_mm = finite(r.min_cop_margin_mm);
        self.min_cop_margin_foot = r.min_cop_margin_foot.clone();
        self.min_cop_margin_t_s = finite(r.min_cop_margin_t_s);
        self.max_friction_ratio = finite(r.max_friction_ratio);
        self.max_friction_ratio_foot = r.max_friction_ratio_foot.clone();
        self.max_friction_ratio_t_s = finite(r.max_friction_ratio_t_s);
        self.friction_coefficient = finite(r.friction_coefficient);
        self.max_torsion_ratio = finite(r.max_torsion_ratio);
        self.max_torsion_ratio_foot = r.max_torsion_ratio_foot.clone();
        self.min_foot_normal_force_n = r.min_foot_normal_force_n;
        self.min_foot_normal_force_foot = r.min_foot_normal_force_foot.clone();
        self.min_foot_normal_force_t_s = finite(r.min_foot_normal_force_t_s);
        self.peak_torque_ratio = finite(r.peak_torque_ratio);
        self.peak_torque_joint = r.peak_torque_joint.clone();
        self.peak_torque_t_s = finite(r.peak_torque_t_s);
        self.peak_speed_ratio = finite(r.peak_speed_ratio);
        self.peak_speed_joint = r.peak_speed_joint.clone();
        self.peak_speed_t_s = finite(r.peak_speed_t_s);
        self.torque_over_limit_steps = r.torque_over_limit_steps;
        self.torque_saturated_steps = r.torque_saturated_steps;
        self.feet_model = feet_model.to_string();
        self.torque_limit_mode = torque_limit_mode.to_string();
        self.feasible = r.feasible;
        self.infeasible_reasons = r.infeasible_reasons.clone();
    }

    /// The feasibility verdict for the console: one line, plus one indented line per reason.
    /// Empty when the report was not evaluated.
    pub fn verdict(&self) -> String {
        if self.feet_model.is_empty() {
            return String::new();
        }
        let mut out = String::new();
        let nan = f64::NAN;
        let margin = |v: Option<f64>, at: &str| v.map_or("-".to_string(), |v| format!("{v:.2} mm ({at})"));
        let _ = writeln!(
            out,
            "feasibility ({} feet, torques {}): {}; min CoP margin {}, max friction use {:.3} (mu = {}), peak |tau|/tau_max {:.3} ({})",
            self.feet_model,
            self.torque_limit_mode,
            if self.feasible { "FEASIBLE" } else { "INFEASIBLE" },
            margin(self.min_cop_margin_mm, &self.min_cop_margin_foot),
            self.max_friction_ratio.unwrap_or(nan),
            self.friction_coefficient.unwrap_or(nan),
            self.peak_torque_ratio.unwrap_or(nan),
            self.peak_torque_joint
        );
        for r in &self.infeasible_reasons {
            let _ = writeln!(out, "  - {r}");
        }
        out
    }

    /// Writes the summary of a completed run as pretty JSON (one trailing newline), after
    /// `"status": "ok"` (see [`RunOutcome`]).
    pub fn write_summary_json(&self, path: &Path) -> io::Result<()> {
        write_outcome_json(path, &RunOutcome::ok(), Some(self))
    }

    /// Reads a summary written by [`RunSummary::write_summary_json`] (e.g. the previous run
    /// for `--watch`); the error names the file.
    pub fn read_summary_json(path: &Path) -> io::Result<Self> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| io::Error::new(e.kind(), format!("reading summary {}: {e}", path.display())))?;
        serde_json::from_str(&text).map_err(|e| {
            io::Error::new(io::ErrorKind::InvalidData, format!("summary {} is not a run summary: {e}", path.display()))
        })
    }

    fn table_rows(&self) -> Vec<(&'static str, f64, Sense)> {
        use Sense::*;
        vec![
            ("sim time [s]", self.sim_time_s, Neutral),
            ("steps", self.steps as f64, Neutral),
            ("wall time [s]", self.wall_time_s, LowerIsBetter),
            ("real-time factor", self.real_time_factor, HigherIsBetter),
            ("final hand pos err [mm]", self.final_hand_position_error_mm, LowerIsBetter),
            ("final hand force err [N]", self.final_hand_force_error_n, LowerIsBetter),
            ("final CoM err [mm]", self.final_com_error_mm, LowerIsBetter),
            ("final |l_c| [kg m2/s]", self.final_angular_momentum, LowerIsBetter),
            ("final left-hand err [mm]", self.final_left_hand_position_error_mm, LowerIsBetter),
            ("max |dq| last 1 s [rad/s]", self.max_joint_speed_last_second_rad_s, LowerIsBetter),
            ("peak hand pos err [mm]", self.peak_hand_position_error_mm, LowerIsBetter),
            ("peak hand force err [N]", self.peak_hand_force_error_n, LowerIsBetter),
            ("peak CoM err [mm]", self.peak_com_error_mm, LowerIsBetter),
            ("peak |l_c| [kg m2/s]", self.peak_angular_momentum, LowerIsBetter),
            ("peak |dq| [rad/s]", self.peak_joint_speed_rad_s, LowerIsBetter),
            ("peak |tau| [N m]", self.peak_joint_torque_nm, LowerIsBetter),
            ("rms hand pos err [mm]", self.rms_hand_position_error_mm, LowerIsBetter),
            ("rms hand force err [N]", self.rms_hand_force_error_n, LowerIsBetter),
            ("rms CoM err [mm]", self.rms_com_error_mm, LowerIsBetter),
            ("max foot drift [mm]", self.max_foot_drift_mm, LowerIsBetter),
            ("min foot normal force [N]", self.min_foot_normal_force_n, Neutral),
            ("joint-limit violations", self.joint_limit_violations as f64, LowerIsBetter),
            ("non-finite steps", self.non_finite_steps as f64, LowerIsBetter),
            ("min CoP margin [mm]", self.min_cop_margin_mm.unwrap_or(f64::NAN), HigherIsBetter),
            ("peak |tau|/tau_max", self.peak_torque_ratio.unwrap_or(f64::NAN), LowerIsBetter),
            ("qp solved steps", self.qp_solved_steps as f64, Neutral),
            ("qp relaxed steps", self.qp_relaxed_steps as f64, LowerIsBetter),
        ]
    }

    /// A one-screen table of the metrics, with the change from `previous` when given (used by
    /// `--watch`). Each line is `metric  value  [previous  change  better|worse]`.
    pub fn print_table(&self, previous: Option<&RunSummary>) -> String {
        let rows = self.table_rows();
        let prev_rows = previous.map(|p| p.table_rows());
        let mut out = String::new();
        if prev_rows.is_some() {
            let _ = writeln!(out, "{:<27} {:>11} {:>11} {:>20}", "metric", "value", "previous", "change");
        } else {
            let _ = writeln!(out, "{:<27} {:>11}", "metric", "value");
        }
        for (i, &(label, value, sense)) in rows.iter().enumerate() {
            let count = COUNTS.contains(&label);
            let _ = write!(out, "{label:<27} {:>11}", fmt_num(value, count));
            if let Some(prev) = &prev_rows {
                let old = prev[i].1;
                let delta = value - old;
                let (change, verdict) = if value.to_bits() == old.to_bits() || delta == 0.0 {
                    ("=".to_string(), "")
                } else if !delta.is_finite() {
                    ("-".to_string(), "")
                } else {
                    let verdict = if sense == Sense::Neutral {
                        ""
                    } else if (delta < 0.0) == (sense == Sense::LowerIsBetter) {
                        "better"
                    } else {
                        "worse"
                    };
                    let d = fmt_num(delta, count);
                    let d = if delta > 0.0 { format!("+{d}") } else { d };
                    let change = if old != 0.0 && old.is_finite() {
                        format!("{d} ({:+.0}%)", 100.0 * delta / old.abs())
                    } else {
                        d
                    };
                    (change, verdict)
                };
                let _ = write!(out, " {:>11} {change:>20} {verdict}", fmt_num(old, count));
            }
            let trimmed = out.trim_end().len();
            out.truncate(trimmed);
            out.push('\n');
        }
        let fastest = &self.max_joint_speed_last_second_joint;
        let _ = writeln!(out, "fastest joint in last 1 s: {}", if fastest.is_empty() { "-" } else { fastest });
        if let Some(t) = self.first_non_finite_t_s {
            let _ = writeln!(out, "WARNING: first non-finite value at t = {t:.4} s");
        }
        out.push_str(&self.verdict());
        out
    }
}

/// Table rows that are counts, printed as integers.
const COUNTS: [&str; 5] =
    ["steps", "joint-limit violations", "non-finite steps", "qp solved steps", "qp relaxed steps"];

fn fmt_num(v: f64, count: bool) -> String {
    if !v.is_finite() {
        return if v.is_nan() { "-".into() } else { format!("{v}") };
    }
    if count {
        format!("{v:.0}")
    } else if v != 0.0 && (v.abs() >= 1e5 || v.abs() < 1e-3) {
        format!("{v:.3e}")
    } else {
        format!("{v:.4}")
    }
}

/// Serde for an `f64` that may be NaN/inf: written as `null`, read back as NaN.
mod f64_or_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else {
            s.serialize_none()
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}

/// Serde for a `[f64; 3]` whose entries may be non-finite (see [`f64_or_null`]).
mod vec3_or_null {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &[f64; 3], s: S) -> Result<S::Ok, S::Error> {
        let o = v.map(|x| x.is_finite().then_some(x));
        o.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
        let o = <[Option<f64>; 3]>::deserialize(d)?;
        Ok(o.map(|x| x.unwrap_or(f64::NAN)))
    }
}
