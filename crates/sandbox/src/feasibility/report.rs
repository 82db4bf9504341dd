//! The run's feasibility record: extremes, first violations, the verdict and the plot series.

use super::{Feasibility, FeasibilityRow};

/// Period of the series kept for `feasibility.png`, s (as Fig. 2's).
const PLOT_PERIOD_S: f64 = 0.01;
/// Slack on the plot grid (see the recorder of Fig. 2).
const GRID_SLACK_S: f64 = 1e-9;
/// A CoP this close outside the polygon (m) is on its edge: the CoP of floor contacts sits on
/// the edge when a sole tips, up to the solver's lever-arm tolerance (0.1 mm recycling distance,
/// `rns_plant::rapier`).
const ON_EDGE: f64 = 1e-4;

/// What the thresholds of a run are.
#[derive(Clone, Debug)]
struct Limits {
    friction: f64,
    effort: Vec<f64>,
    velocity: Vec<f64>,
    position: Vec<(f64, f64)>,
    cop_margin: f64,
    min_normal_force: f64,
    torsion: bool,
}

/// An extreme value, where and when it happened (the first occurrence is kept).
#[derive(Clone, Copy, Debug)]
struct Extreme {
    value: f64,
    at: usize,
    t: f64,
}

impl Extreme {
    const NONE: Extreme = Extreme { value: f64::NAN, at: 0, t: f64::NAN };

    fn max(&mut self, value: f64, at: usize, t: f64) {
        if !value.is_nan() && (self.value.is_nan() || value > self.value) {
            *self = Extreme { value, at, t };
        }
    }

    fn min(&mut self, value: f64, at: usize, t: f64) {
        if !value.is_nan() && (self.value.is_nan() || value < self.value) {
            *self = Extreme { value, at, t };
        }
    }
}

/// The limits whose violation makes a run infeasible.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Cop,
    Lift,
    Friction,
    Torsion,
    Torque,
    Speed,
    Position,
}

/// The first violation of one limit by one sole or joint, and its worst value.
#[derive(Clone, Copy, Debug)]
struct Event {
    kind: Kind,
    /// Sole (0, 1) or joint index.
    at: usize,
    first_t: f64,
    worst: Extreme,
}

/// The series `feasibility.png` draws (one row per 10 ms of simulated time, plus the last).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FeasibilitySeries {
    /// Sole names `[right, left]`.
    pub foot_names: [String; 2],
    /// Joint names in DOF order.
    pub joint_names: Vec<String>,
    /// Limb groups `(name, DOF indices)` of the robot profile.
    pub limbs: Vec<(String, Vec<usize>)>,
    /// Each sole polygon in the world at t = 0, `[x, y]`, m, counter-clockwise.
    pub polygons_world: [Vec<[f64; 2]>; 2],
    /// μ.
    pub friction: f64,
    /// `τ_max` per joint, N·m.
    pub effort: Vec<f64>,
    /// Time of each row, s.
    pub t: Vec<f64>,
    /// CoP in the world `[x, y]` per sole, m (NaN while the sole does not press).
    pub cop_world: [Vec<[f64; 2]>; 2],
    /// The CoM's ground projection `[x, y]`, m.
    pub com_world: Vec<[f64; 2]>,
    /// CoP margin per sole, mm.
    pub cop_margin_mm: [Vec<f64>; 2],
    /// Normal force per sole, N.
    pub normal_force_n: [Vec<f64>; 2],
    /// Friction use `|f_t| / f_n` per sole.
    pub friction_use: [Vec<f64>; 2],
    /// `|τ_j| / τ_max,j`, row-major, one value per joint per row.
    pub torque_ratio: Vec<f64>,
}

impl FeasibilitySeries {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True without rows.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// `|τ_j| / τ_max,j` of joint `j` over the rows.
    pub fn joint_torque_ratio(&self, j: usize) -> impl Iterator<Item = f64> + '_ {
        self.torque_ratio.iter().skip(j).step_by(self.joint_names.len().max(1)).copied()
    }

    fn reserve(&mut self, rows: usize) {
        self.t.reserve(rows);
        self.com_world.reserve(rows);
        for k in 0..2 {
            self.cop_world[k].reserve(rows);
            self.cop_margin_mm[k].reserve(rows);
            self.normal_force_n[k].reserve(rows);
            self.friction_use[k].reserve(rows);
        }
        self.torque_ratio.reserve(rows * self.joint_names.len());
    }

    fn push(&mut self, t: f64, row: &FeasibilityRow, tau: &[f64], com: [f64; 2]) {
        self.t.push(t);
        self.com_world.push(com);
        for k in 0..2 {
            let f = &row.feet[k];
            self.cop_world[k].push([f.cop_world[0], f.cop_world[1]]);
            self.cop_margin_mm[k].push(f.cop_margin * 1e3);
            self.normal_force_n[k].push(f.normal_force);
            self.friction_use[k].push(f.friction_use);
        }
        for (x, lim) in tau.iter().zip(&self.effort) {
            self.torque_ratio.push(x.abs() / lim);
        }
    }
}

/// What the report says about a run: the `summary.json` keys of the feasibility report and the
/// series of `feasibility.png`.
#[derive(Clone, Debug, PartialEq)]
pub struct FeasibilityReport {
    /// Smallest CoP margin over both soles and the run, mm (NaN if no sole ever pressed).
    pub min_cop_margin_mm: f64,
    /// Its sole.
    pub min_cop_margin_foot: String,
    /// Its time, s.
    pub min_cop_margin_t_s: f64,
    /// Largest friction use `|f_t| / f_n` over both soles and the run.
    pub max_friction_ratio: f64,
    /// Its sole.
    pub max_friction_ratio_foot: String,
    /// Its time, s.
    pub max_friction_ratio_t_s: f64,
    /// μ the friction use is judged against.
    pub friction_coefficient: f64,
    /// Largest torsional friction use over both soles and the run.
    pub max_torsion_ratio: f64,
    /// Its sole.
    pub max_torsion_ratio_foot: String,
    /// Smallest normal force over both soles and the steps that carry a reaction, N.
    pub min_foot_normal_force_n: f64,
    /// Its sole.
    pub min_foot_normal_force_foot: String,
    /// Its time, s.
    pub min_foot_normal_force_t_s: f64,
    /// Largest `|τ_j| / τ_max,j` over the joints and the run.
    pub peak_torque_ratio: f64,
    /// Its joint.
    pub peak_torque_joint: String,
    /// Its time, s.
    pub peak_torque_t_s: f64,
    /// Largest `|θ̇_j| / θ̇_max,j`.
    pub peak_speed_ratio: f64,
    /// Its joint.
    pub peak_speed_joint: String,
    /// Its time, s.
    pub peak_speed_t_s: f64,
    /// Steps at which some commanded `|τ_j| > τ_max,j`.
    pub torque_over_limit_steps: u64,
    /// Steps at which the plant clamped a torque (`simulation.torque_limits = "saturate"`).
    pub torque_saturated_steps: u64,
    /// No limit was violated (and the run did not stop).
    pub feasible: bool,
    /// One sentence per violated limit (quantity, sole or joint, time, value), in the order of
    /// their first violation; the stop of a run that stopped last.
    pub infeasible_reasons: Vec<String>,
    /// Time at which the run stopped early, s.
    pub run_stopped_t_s: Option<f64>,
    /// Why the run stopped early.
    pub run_stop_reason: Option<String>,
    /// The series of `feasibility.png`.
    pub series: FeasibilitySeries,
}

/// Records the feasibility of a run, one [`FeasibilityRow`] per control step. Allocation free
/// per step once [`reserve_duration`](Self::reserve_duration) has sized the plot series.
#[derive(Clone, Debug)]
pub struct FeasibilityRecorder {
    limits: Limits,
    min_margin: Extreme,
    max_friction: Extreme,
    max_torsion: Extreme,
    min_normal: Extreme,
    peak_torque: Extreme,
    peak_speed: Extreme,
    over_limit_steps: u64,
    events: Vec<Event>,
    series: FeasibilitySeries,
    next_plot_k: u64,
    last_t: f64,
    last_com: [f64; 2],
    last: Option<(FeasibilityRow, Vec<f64>)>,
    last_in_series: bool,
    stop: Option<(f64, String)>,
}

impl FeasibilityRecorder {
    /// A recorder for the limits of `feasibility`, the joint names and position limits of the
    /// model, the thresholds of `[feasibility]`, and the sole polygons placed in the world at
    /// t = 0 (for the figure).
    pub fn new(
        feasibility: &Feasibility,
        joint_names: &[String],
        position_limits: &[(f64, f64)],
        config: &crate::config::FeasibilityConfig,
        polygons_world: [Vec<[f64; 2]>; 2],
    ) -> Self {
        let n = joint_names.len();
        let limits = Limits {
            friction: feasibility.friction(),
            effort: feasibility.effort_limits().to_vec(),
            velocity: feasibility.velocity_limits().to_vec(),
            position: position_limits.to_vec(),
            cop_margin: config.cop_margin,
            min_normal_force: config.min_normal_force,
            torsion: config.torsional_friction,
        };
        let mut events = Vec::with_capacity(8 + 3 * n);
        for kind in [Kind::Cop, Kind::Lift, Kind::Friction, Kind::Torsion] {
            for at in 0..2 {
                events.push(Event { kind, at, first_t: f64::NAN, worst: Extreme::NONE });
            }
        }
        for kind in [Kind::Torque, Kind::Speed, Kind::Position] {
            for at in 0..n {
                events.push(Event { kind, at, first_t: f64::NAN, worst: Extreme::NONE });
            }
        }
        let series = FeasibilitySeries {
            foot_names: feasibility.sole_names().clone(),
            joint_names: joint_names.to_vec(),
            limbs: feasibility.limbs().to_vec(),
            polygons_world,
            friction: limits.friction,
            effort: limits.effort.clone(),
            ..FeasibilitySeries::default()
        };
        Self {
            limits,
            min_margin: Extreme::NONE,
            max_friction: Extreme::NONE,
            max_torsion: Extreme::NONE,
            min_normal: Extreme::NONE,
            peak_torque: Extreme::NONE,
            peak_speed: Extreme::NONE,
            over_limit_steps: 0,
            events,
            series,
            next_plot_k: 0,
            last_t: f64::NAN,
            last_com: [f64::NAN; 2],
            last: Some((FeasibilityRow::default(), vec![0.0; n])),
            last_in_series: false,
            stop: None,
        }
    }

    /// Sizes the plot series for a run of `sim_time_s` seconds (then `push` never allocates).
    pub fn reserve_duration(&mut self, sim_time_s: f64) {
        if sim_time_s.is_finite() && sim_time_s > 0.0 {
            self.series.reserve((sim_time_s / PLOT_PERIOD_S).ceil() as usize + 2);
        }
    }

    fn event(&mut self, kind: Kind, at: usize) -> &mut Event {
        let n = self.limits.effort.len();
        let i = match kind {
            Kind::Cop => at,
            Kind::Lift => 2 + at,
            Kind::Friction => 4 + at,
            Kind::Torsion => 6 + at,
            Kind::Torque => 8 + at,
            Kind::Speed => 8 + n + at,
            Kind::Position => 8 + 2 * n + at,
        };
        &mut self.events[i]
    }

    /// Marks a violation of `kind` by `at` at `t` with the value `v` (`worst_is_max`: larger is
    /// worse).
    fn violate(&mut self, kind: Kind, at: usize, t: f64, v: f64, worst_is_max: bool) {
        let e = self.event(kind, at);
        if e.first_t.is_nan() {
            e.first_t = t;
        }
        if worst_is_max {
            e.worst.max(v, at, t);
        } else {
            e.worst.min(v, at, t);
        }
    }

    /// Records one step at `t`: its row, the commanded torques `tau`, the joint speeds `dq` and
    /// angles `q`. `has_reaction`: the sole wrenches of this step are a measurement (false for
    /// the t = 0 sample of a plant that has not stepped or settled yet).
    /// `com`: the CoM's ground projection, m (for the figure).
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        t: f64,
        row: &FeasibilityRow,
        tau: &[f64],
        dq: &[f64],
        q: &[f64],
        com: [f64; 2],
        has_reaction: bool,
    ) {
        self.last_t = t;
        self.last_com = com;
        let lim_margin = self.limits.cop_margin;
        let lim_force = self.limits.min_normal_force;
        let mu = self.limits.friction;
        if has_reaction {
            for k in 0..2 {
                let f = row.feet[k];
                self.min_normal.min(f.normal_force, k, t);
                if f.normal_force <= lim_force {
                    self.violate(Kind::Lift, k, t, f.normal_force, false);
                }
                if f.normal_force > 0.0 {
                    self.min_margin.min(f.cop_margin, k, t);
                    if f.cop_margin < lim_margin {
                        self.violate(Kind::Cop, k, t, f.cop_margin, false);
                    }
                    self.max_friction.max(f.friction_use, k, t);
                    if f.friction_use > mu {
                        self.violate(Kind::Friction, k, t, f.friction_use, true);
                    }
                    self.max_torsion.max(f.torsion_use, k, t);
                    if self.limits.torsion && f.torsion_use > 1.0 {
                        self.violate(Kind::Torsion, k, t, f.torsion_use, true);
                    }
                }
            }
        }
        if row.torques_over_limit > 0 {
            self.over_limit_steps += 1;
        }
        for j in 0..tau.len().min(self.limits.effort.len()) {
            let r = tau[j].abs() / self.limits.effort[j];
            self.peak_torque.max(r, j, t);
            if r > 1.0 {
                self.violate(Kind::Torque, j, t, r, true);
            }
            let s = dq[j].abs() / self.limits.velocity[j];
            self.peak_speed.max(s, j, t);
            if s > 1.0 {
                self.violate(Kind::Speed, j, t, s, true);
            }
            let (lo, hi) = self.limits.position[j];
            let excess = (lo - q[j]).max(q[j] - hi);
            if excess > 0.0 {
                self.violate(Kind::Position, j, t, excess, true);
            }
        }
        self.last_in_series = false;
        let grid = self.next_plot_k as f64 * PLOT_PERIOD_S;
        if t >= grid - GRID_SLACK_S {
            self.series.push(t, row, tau, com);
            self.last_in_series = true;
            self.next_plot_k = ((t + GRID_SLACK_S) / PLOT_PERIOD_S).floor() as u64 + 1;
        }
        if let Some((r, x)) = &mut self.last {
            *r = *row;
            if x.len() == tau.len() {
                x.copy_from_slice(tau);
            }
        }
    }

    /// The run stopped at `t` because of `quantity` (a fall, a slide, a joint far past its
    /// limit, a divergence): it is infeasible, and the reason says so.
    pub fn stopped(&mut self, t: f64, quantity: &str) {
        self.stop = Some((t, quantity.to_string()));
    }

    /// The report so far, with the plant's count of saturated steps and a name for each joint.
    pub fn report(&self, torque_saturated_steps: u64) -> FeasibilityReport {
        let joint_names = &self.series.joint_names;
        let foot_names = &self.series.foot_names;
        let foot = |e: &Extreme| if e.value.is_nan() { String::new() } else { foot_names[e.at].clone() };
        let joint = |e: &Extreme| if e.value.is_nan() { String::new() } else { joint_names[e.at].clone() };
        let mut fired: Vec<&Event> = self.events.iter().filter(|e| !e.first_t.is_nan()).collect();
        fired.sort_by(|a, b| a.first_t.total_cmp(&b.first_t));
        let mut reasons: Vec<String> = fired.iter().map(|e| self.sentence(e)).collect();
        if let Some((t, q)) = &self.stop {
            reasons.push(format!("the run stopped at t = {t:.3} s: {q}"));
        }
        let mut series = self.series.clone();
        if !self.last_in_series {
            if let Some((row, tau)) = &self.last {
                if !self.last_t.is_nan() {
                    series.push(self.last_t, row, tau, self.last_com);
                }
            }
        }
        FeasibilityReport {
            min_cop_margin_mm: self.min_margin.value * 1e3,
            min_cop_margin_foot: foot(&self.min_margin),
            min_cop_margin_t_s: self.min_margin.t,
            max_friction_ratio: self.max_friction.value,
            max_friction_ratio_foot: foot(&self.max_friction),
            max_friction_ratio_t_s: self.max_friction.t,
            friction_coefficient: self.limits.friction,
            max_torsion_ratio: self.max_torsion.value,
            max_torsion_ratio_foot: foot(&self.max_torsion),
            min_foot_normal_force_n: self.min_normal.value,
            min_foot_normal_force_foot: foot(&self.min_normal),
            min_foot_normal_force_t_s: self.min_normal.t,
            peak_torque_ratio: self.peak_torque.value,
            peak_torque_joint: joint(&self.peak_torque),
            peak_torque_t_s: self.peak_torque.t,
            peak_speed_ratio: self.peak_speed.value,
            peak_speed_joint: joint(&self.peak_speed),
            peak_speed_t_s: self.peak_speed.t,
            torque_over_limit_steps: self.over_limit_steps,
            torque_saturated_steps,
            feasible: reasons.is_empty(),
            infeasible_reasons: reasons,
            run_stopped_t_s: self.stop.as_ref().map(|s| s.0),
            run_stop_reason: self.stop.as_ref().map(|s| s.1.clone()),
            series,
        }
    }

    fn sentence(&self, e: &Event) -> String {
        let l = &self.limits;
        let w = e.worst;
        let since = |t0: f64| if t0 == w.t { String::new() } else { format!(", first at t = {t0:.3} s") };
        match e.kind {
            Kind::Cop => {
                let sole = &self.series.foot_names[e.at];
                if l.cop_margin > 0.0 {
                    format!(
                        "CoP of sole {sole} comes within feasibility.cop_margin = {:.1} mm of its polygon's edge: margin {:.2} mm at t = {:.3} s{}",
                        l.cop_margin * 1e3,
                        w.value * 1e3,
                        w.t,
                        since(e.first_t)
                    )
                } else if w.value > -ON_EDGE {
                    // A floor contact's CoP cannot leave the sole: on the edge, the sole tips.
                    format!(
                        "CoP of sole {sole} reaches its polygon's edge (margin {:.3} mm) at t = {:.3} s{}: the foot tips about it",
                        w.value * 1e3,
                        w.t,
                        since(e.first_t)
                    )
                } else {
                    format!(
                        "CoP of sole {sole} leaves its polygon: margin {:.2} mm at t = {:.3} s{} (the foot would tip)",
                        w.value * 1e3,
                        w.t,
                        since(e.first_t)
                    )
                }
            }
            Kind::Lift => format!(
                "normal force of sole {} falls to {:.2} N at t = {:.3} s{} (≤ feasibility.min_normal_force = {} N: the foot would lift)",
                self.series.foot_names[e.at],
                w.value,
                w.t,
                since(e.first_t),
                l.min_normal_force
            ),
            Kind::Friction => format!(
                "friction use |f_t|/f_n of sole {} reaches {:.3} at t = {:.3} s{} (> μ = {}: the foot would slide)",
                self.series.foot_names[e.at],
                w.value,
                w.t,
                since(e.first_t),
                l.friction
            ),
            Kind::Torsion if w.value.is_infinite() => format!(
                "sole {} has a yaw moment and no torsional friction capacity left at t = {:.3} s{} (its CoP at an \
                 edge or corner: the foot would spin)",
                self.series.foot_names[e.at],
                w.t,
                since(e.first_t)
            ),
            Kind::Torsion => format!(
                "torsional friction use of sole {} reaches {:.3} at t = {:.3} s{} (> 1: the foot would spin)",
                self.series.foot_names[e.at],
                w.value,
                w.t,
                since(e.first_t)
            ),
            Kind::Torque => format!(
                "torque of joint {} reaches {:.2} N·m = {:.2} × its limit {} N·m at t = {:.3} s{}",
                self.series.joint_names[e.at],
                w.value * l.effort[e.at],
                w.value,
                l.effort[e.at],
                w.t,
                since(e.first_t)
            ),
            Kind::Speed => format!(
                "speed of joint {} reaches {:.3} rad/s = {:.2} × its limit {} rad/s at t = {:.3} s{}",
                self.series.joint_names[e.at],
                w.value * l.velocity[e.at],
                w.value,
                l.velocity[e.at],
                w.t,
                since(e.first_t)
            ),
            Kind::Position => {
                let (lo, hi) = l.position[e.at];
                format!(
                    "joint {} leaves its range [{lo:.4}, {hi:.4}] rad by {:.4} rad at t = {:.3} s{}",
                    self.series.joint_names[e.at],
                    w.value,
                    w.t,
                    since(e.first_t)
                )
            }
        }
    }
}
