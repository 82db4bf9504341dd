//! The per-step recorder: CSV rows, running statistics and the decimated plot series.

use std::fmt::Write as _;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use super::summary::{Errors, Stats};
use super::{Channels, RunSummary, Sample};

/// Period of the in-memory series kept for Fig. 2, s. 10 ms resolves the paper's transients
/// (hundreds of ms) and keeps a 20 s run at 2000 rows.
pub const PLOT_PERIOD_S: f64 = 0.01;
/// Slack on the plot grid: `t = k·dt` accumulates rounding, and a sample nominally on the
/// grid must not be skipped for being 1 ulp early.
const GRID_SLACK_S: f64 = 1e-9;
/// Buffer of the CSV writer: a few hundred rows between system calls.
const CSV_BUFFER_BYTES: usize = 1 << 18;

/// The decimated time series that Fig. 2 draws (one row every [`PLOT_PERIOD_S`], plus the
/// last sample). Errors are desired − actual.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotSeries {
    joint_names: Vec<String>,
    limbs: Vec<(String, Vec<usize>)>,
    robot: String,
    t: Vec<f64>,
    hand_err_mm: Vec<[f64; 3]>,
    force_err_n: Vec<f64>,
    com_err_mm: Vec<[f64; 3]>,
    lc: Vec<[f64; 3]>,
    /// Row-major, `joint_names.len()` values per row.
    dq: Vec<f64>,
}

impl PlotSeries {
    fn new(channels: &Channels) -> Self {
        Self {
            joint_names: channels.joint_names.clone(),
            limbs: channels.limbs.clone(),
            robot: channels.robot.clone(),
            t: Vec::new(),
            hand_err_mm: Vec::new(),
            force_err_n: Vec::new(),
            com_err_mm: Vec::new(),
            lc: Vec::new(),
            dq: Vec::new(),
        }
    }

    fn reserve(&mut self, rows: usize) {
        self.t.reserve(rows);
        self.hand_err_mm.reserve(rows);
        self.force_err_n.reserve(rows);
        self.com_err_mm.reserve(rows);
        self.lc.reserve(rows);
        self.dq.reserve(rows * self.joint_names.len());
    }

    fn push(&mut self, s: &Sample, e: &Errors) {
        self.t.push(s.t);
        self.hand_err_mm.push(e.hand_mm);
        self.force_err_n.push(e.force_n);
        self.com_err_mm.push(e.com_mm);
        self.lc.push(s.angular_momentum_com);
        self.dq.extend_from_slice(s.joint_velocities);
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when no sample has been kept.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// Joint names in DOF order.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// Limb groups `(name, DOF indices)` (empty: one group of every joint).
    pub fn limbs(&self) -> &[(String, Vec<usize>)] {
        &self.limbs
    }

    /// The robot's name (empty when not known).
    pub fn robot(&self) -> &str {
        &self.robot
    }

    /// Time of each row, s.
    pub fn t(&self) -> &[f64] {
        &self.t
    }

    /// Right-hand position error x, y, z, mm (Fig. 2a).
    pub fn hand_position_error_mm(&self) -> &[[f64; 3]] {
        &self.hand_err_mm
    }

    /// Right-hand force error `push_des_x − push_x`, N (Fig. 2b).
    pub fn hand_force_error_n(&self) -> &[f64] {
        &self.force_err_n
    }

    /// CoM error x, y, z, mm (Fig. 2c).
    pub fn com_error_mm(&self) -> &[[f64; 3]] {
        &self.com_err_mm
    }

    /// Angular momentum about the CoM `l_c`, kg·m²/s (Fig. 2d).
    pub fn angular_momentum(&self) -> &[[f64; 3]] {
        &self.lc
    }

    /// Joint velocities of row `row`, rad/s, DOF order. Panics when `row >= self.len()`.
    pub fn joint_velocities(&self, row: usize) -> &[f64] {
        let n = self.joint_names.len();
        &self.dq[row * n..(row + 1) * n]
    }

    /// The velocity of joint `joint` over all rows, rad/s (Fig. 2e–h).
    pub fn joint_velocity(&self, joint: usize) -> impl Iterator<Item = f64> + '_ {
        let n = self.joint_names.len();
        self.dq.iter().skip(joint).step_by(n.max(1)).copied()
    }
}

/// What [`Recorder::finish`] returns.
#[derive(Debug, Clone)]
pub struct RunRecord {
    /// Statistics over every sample.
    pub summary: RunSummary,
    /// Decimated series for [`super::write_fig2`].
    pub series: PlotSeries,
}

/// An owned copy of the latest sample, so that `finish` can write it as the last CSV row.
#[derive(Debug, Clone)]
struct LastSample {
    scalars: Sample<'static>,
    q: Vec<f64>,
    dq: Vec<f64>,
    tau: Vec<f64>,
}

impl LastSample {
    fn new(n: usize) -> Self {
        Self { scalars: Sample::zeros(f64::NAN, &[]), q: vec![0.0; n], dq: vec![0.0; n], tau: vec![0.0; n] }
    }

    fn set(&mut self, s: &Sample) {
        // Field by field: struct-update syntax cannot change the borrow's lifetime.
        self.scalars = Sample {
            t: s.t,
            hand_position: s.hand_position,
            hand_position_des: s.hand_position_des,
            hand_push_force: s.hand_push_force,
            hand_push_force_des: s.hand_push_force_des,
            hand_force_ref: s.hand_force_ref,
            left_hand_position_error: s.left_hand_position_error,
            com: s.com,
            com_des: s.com_des,
            angular_momentum_com: s.angular_momentum_com,
            momentum_rate_ref: s.momentum_rate_ref,
            joint_positions: &[],
            joint_velocities: &[],
            joint_torques: &[],
            foot_wrench_right: s.foot_wrench_right,
            foot_wrench_left: s.foot_wrench_left,
            foot_drift: s.foot_drift,
            joint_limit_margin_violations: s.joint_limit_margin_violations,
            feasibility: s.feasibility,
            qp: s.qp,
            wall: s.wall,
        };
        self.q.copy_from_slice(s.joint_positions);
        self.dq.copy_from_slice(s.joint_velocities);
        self.tau.copy_from_slice(s.joint_torques);
    }

    fn view(&self) -> Sample<'_> {
        Sample { joint_positions: &self.q, joint_velocities: &self.dq, joint_torques: &self.tau, ..self.scalars }
    }
}

struct Csv {
    w: BufWriter<File>,
    path: PathBuf,
    line: String,
    num: ryu::Buffer,
    rows: u64,
}

impl Csv {
    fn err(&self, e: io::Error) -> io::Error {
        io::Error::new(e.kind(), format!("writing {}: {e}", self.path.display()))
    }

    fn write_sample(&mut self, s: &Sample, e: &Errors) -> io::Result<()> {
        self.line.clear();
        format_row(&mut self.line, &mut self.num, s, e);
        let r = self.w.write_all(self.line.as_bytes());
        r.map_err(|e| self.err(e))?;
        self.rows += 1;
        Ok(())
    }
}

/// The CSV column names, in row order. Names carry their unit; errors are desired − actual.
fn header(joint_names: &[String]) -> Vec<String> {
    let mut h: Vec<String> = vec!["t_s".into()];
    let xyz = ["x", "y", "z"];
    let v3 = |h: &mut Vec<String>, prefix: &str, unit: &str| {
        for a in xyz {
            h.push(format!("{prefix}_{a}_{unit}"));
        }
    };
    v3(&mut h, "hand_err", "mm");
    h.push("hand_force_err_n".into());
    v3(&mut h, "com_err", "mm");
    v3(&mut h, "lc", "kgm2s");
    for n in joint_names {
        h.push(format!("dq_{n}_rad_s"));
    }
    for n in joint_names {
        h.push(format!("tau_{n}_nm"));
    }
    for n in joint_names {
        h.push(format!("q_{n}_rad"));
    }
    v3(&mut h, "hand_des", "m");
    v3(&mut h, "com_des", "m");
    v3(&mut h, "force_des", "n");
    v3(&mut h, "force_ref", "n");
    for a in xyz {
        h.push(format!("ldot_ref_f{a}_n"));
    }
    for a in xyz {
        h.push(format!("ldot_ref_m{a}_nm"));
    }
    v3(&mut h, "hand", "m");
    v3(&mut h, "hand_force", "n");
    v3(&mut h, "com", "m");
    v3(&mut h, "lhand_err", "mm");
    for foot in ["foot_r", "foot_l"] {
        for a in xyz {
            h.push(format!("{foot}_f{a}_n"));
        }
        for a in xyz {
            h.push(format!("{foot}_m{a}_nm"));
        }
    }
    h.push("foot_drift_mm".into());
    h.push("joint_limit_violations".into());
    // The feasibility report (sole frames; NaN where a sole does not press).
    for foot in ["foot_r", "foot_l"] {
        for c in ["cop_x_mm", "cop_y_mm", "cop_margin_mm", "normal_force_n", "friction_use", "torsion_use"] {
            h.push(format!("{foot}_{c}"));
        }
    }
    h.push("torque_ratio_max".into());
    h.push("speed_ratio_max".into());
    h.push("torque_over_limit_joints".into());
    // The contact QP: which constraint it relaxed, as a number in the relaxation order (0 none,
    // 1 cop_margin, 2 momentum_rate, 3 solver_failed; numeric like every column), and its
    // interior-point iterations (0: the paper's wrenches were feasible, no solve).
    h.push("qp_relaxed".into());
    h.push("qp_iterations".into());
    // The hand–wall contact (docs/friction.md): the wall's friction on the hand, the hand's
    // sliding velocity over the wall, and 1 while it sticks (0: sliding, off the wall or a
    // frictionless wall).
    h.push("wall_friction_y_n".into());
    h.push("wall_friction_z_n".into());
    h.push("wall_slip_y_mm_s".into());
    h.push("wall_slip_z_mm_s".into());
    h.push("wall_sticking".into());
    h
}

/// The values of the CSV row of `s`, time first, in the order of [`header`], exactly as the
/// CSV holds them (ryu's round-trip form parsed back: bit-identical, NaN included); `line` and
/// `num` are scratch space. The Rerun recording takes its series from here, so they are the
/// CSV's columns whatever columns are added. Allocates nothing once `line` has grown.
#[cfg(feature = "rerun")]
pub(super) fn row_values(line: &mut String, num: &mut ryu::Buffer, s: &Sample, mut put: impl FnMut(f64)) {
    line.clear();
    format_row(line, num, s, &Errors::of(s));
    for field in line.trim_end().split(',') {
        put(field.parse().unwrap_or(f64::NAN));
    }
}

/// One CSV row (with its newline) in the order of [`header`]. Numbers are ryu's shortest
/// round-trip form, so a row is a pure function of the sample's bits.
fn format_row(line: &mut String, num: &mut ryu::Buffer, s: &Sample, e: &Errors) {
    line.push_str(num.format(s.t));
    let mut put = |v: f64| {
        line.push(',');
        line.push_str(num.format(v));
    };
    e.hand_mm.iter().for_each(|&v| put(v));
    put(e.force_n);
    e.com_mm.iter().for_each(|&v| put(v));
    s.angular_momentum_com.iter().for_each(|&v| put(v));
    s.joint_velocities.iter().for_each(|&v| put(v));
    s.joint_torques.iter().for_each(|&v| put(v));
    s.joint_positions.iter().for_each(|&v| put(v));
    s.hand_position_des.iter().for_each(|&v| put(v));
    s.com_des.iter().for_each(|&v| put(v));
    s.hand_push_force_des.iter().for_each(|&v| put(v));
    s.hand_force_ref.iter().for_each(|&v| put(v));
    s.momentum_rate_ref.iter().for_each(|&v| put(v));
    s.hand_position.iter().for_each(|&v| put(v));
    s.hand_push_force.iter().for_each(|&v| put(v));
    s.com.iter().for_each(|&v| put(v));
    e.left_hand_mm.iter().for_each(|&v| put(v));
    s.foot_wrench_right.iter().for_each(|&v| put(v));
    s.foot_wrench_left.iter().for_each(|&v| put(v));
    put(s.foot_drift * 1e3);
    // Writing an integer into a String with spare capacity does not allocate.
    let _ = write!(line, ",{}", s.joint_limit_margin_violations);
    let f = &s.feasibility;
    let mut put = |v: f64| {
        line.push(',');
        line.push_str(num.format(v));
    };
    for foot in &f.feet {
        put(foot.cop[0] * 1e3);
        put(foot.cop[1] * 1e3);
        put(foot.cop_margin * 1e3);
        put(foot.normal_force);
        put(foot.friction_use);
        put(foot.torsion_use);
    }
    put(f.torque_ratio);
    put(f.speed_ratio);
    let _ = write!(line, ",{}", f.torques_over_limit);
    let _ = write!(line, ",{},{}", s.qp.relaxed.code(), s.qp.iterations);
    let w = &s.wall;
    for v in [w.friction[1], w.friction[2], w.slip_velocity[1] * 1e3, w.slip_velocity[2] * 1e3] {
        line.push(',');
        line.push_str(num.format(v));
    }
    let _ = write!(line, ",{}", u8::from(w.sticking));
    line.push('\n');
}

/// Records a run, one [`Sample`] per control step.
///
/// * CSV (optional): header row, then sample 0, `log_every`, `2·log_every`, … and, at
///   [`Recorder::finish`], the last sample if it was not already written. Buffered; after
///   [`Recorder::flush`] the file ends on a complete row.
/// * Statistics over every sample ([`RunSummary`]).
/// * Plot series, one row per [`PLOT_PERIOD_S`] of simulated time ([`PlotSeries`]).
///
/// `push` allocates nothing once the plot series has room (see
/// [`Recorder::reserve_duration`]; without it the series grows by amortised doubling).
pub struct Recorder {
    channels: Channels,
    log_every: usize,
    csv: Option<Csv>,
    stats: Stats,
    series: PlotSeries,
    next_plot_k: u64,
    last: LastSample,
    last_in_csv: bool,
    last_in_series: bool,
}

impl Recorder {
    /// Creates a recorder; with `csv_path`, creates (truncates) the file and writes the
    /// header. `log_every ≥ 1` is the CSV decimation (1 = every step). The error names the
    /// file, the joint or the bad value.
    pub fn new(channels: Channels, csv_path: Option<&Path>, log_every: usize) -> io::Result<Self> {
        channels.validate()?;
        if log_every == 0 {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                "recorder: log_every must be at least 1 (1 writes every step)",
            ));
        }
        let n = channels.len();
        let csv = match csv_path {
            None => None,
            Some(path) => {
                let file = File::create(path)
                    .map_err(|e| io::Error::new(e.kind(), format!("creating {}: {e}", path.display())))?;
                let mut csv = Csv {
                    w: BufWriter::with_capacity(CSV_BUFFER_BYTES, file),
                    path: path.to_path_buf(),
                    // 25 bytes per number is the longest ryu output, plus separators (~75 scalar columns).
                    line: String::with_capacity(26 * (80 + 3 * n)),
                    num: ryu::Buffer::new(),
                    rows: 0,
                };
                let mut head = header(&channels.joint_names).join(",");
                head.push('\n');
                let r = csv.w.write_all(head.as_bytes());
                r.map_err(|e| csv.err(e))?;
                Some(csv)
            }
        };
        Ok(Self {
            series: PlotSeries::new(&channels),
            last: LastSample::new(n),
            channels,
            log_every,
            csv,
            stats: Stats::new(),
            next_plot_k: 0,
            last_in_csv: false,
            last_in_series: false,
        })
    }

    /// Reserves the plot series for a run of `sim_time_s` simulated seconds, so that `push`
    /// never allocates. Optional.
    pub fn reserve_duration(&mut self, sim_time_s: f64) {
        if sim_time_s.is_finite() && sim_time_s > 0.0 {
            // +2: the t = 0 row and the final row.
            let rows = (sim_time_s / PLOT_PERIOD_S).ceil() as usize + 2;
            self.series.reserve(rows);
        }
    }

    /// The CSV column names in row order.
    pub fn csv_header(&self) -> Vec<String> {
        header(&self.channels.joint_names)
    }

    /// Number of samples pushed.
    pub fn steps(&self) -> u64 {
        self.stats.steps()
    }

    /// Number of CSV data rows written so far (0 without a CSV).
    pub fn csv_rows(&self) -> u64 {
        self.csv.as_ref().map_or(0, |c| c.rows)
    }

    /// Records one control step. Fails, recording nothing, when the joint slices do not have
    /// one entry per channel joint, or when `t` is not finite or goes backwards; fails when
    /// the CSV cannot be written.
    pub fn push(&mut self, s: &Sample) -> io::Result<()> {
        self.check(s)?;
        let e = Errors::of(s);
        let index = self.stats.steps();
        self.stats.push(s, &e);
        self.last.set(s);

        self.last_in_series = false;
        let grid = self.next_plot_k as f64 * PLOT_PERIOD_S;
        if s.t >= grid - GRID_SLACK_S {
            self.series.push(s, &e);
            self.last_in_series = true;
            self.next_plot_k = ((s.t + GRID_SLACK_S) / PLOT_PERIOD_S).floor() as u64 + 1;
        }

        self.last_in_csv = false;
        if index.is_multiple_of(self.log_every as u64) {
            if let Some(csv) = &mut self.csv {
                csv.write_sample(s, &e)?;
                self.last_in_csv = true;
            }
        }
        Ok(())
    }

    fn check(&self, s: &Sample) -> io::Result<()> {
        let n = self.channels.len();
        for (what, len) in [
            ("joint_positions", s.joint_positions.len()),
            ("joint_velocities", s.joint_velocities.len()),
            ("joint_torques", s.joint_torques.len()),
        ] {
            if len != n {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidInput,
                    format!("recorder: sample at t = {} s has {len} {what}, the channels name {n} joints", s.t),
                ));
            }
        }
        if !s.t.is_finite() {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("recorder: sample time {} is not finite", s.t),
            ));
        }
        let last = self.stats.t_last();
        if s.t < last {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("recorder: sample time {} s is before the previous sample's {last} s", s.t),
            ));
        }
        Ok(())
    }

    /// Flushes the CSV buffer: the file then ends on a complete row and is valid as it is
    /// (for runs that abort). Cheap to call repeatedly.
    pub fn flush(&mut self) -> io::Result<()> {
        if let Some(csv) = &mut self.csv {
            let r = csv.w.flush();
            r.map_err(|e| csv.err(e))?;
        }
        Ok(())
    }

    /// The plot series so far (also usable for a run that aborts before `finish`).
    pub fn series(&self) -> &PlotSeries {
        &self.series
    }

    /// The plot series with the last sample in it (as [`Recorder::finish`] returns it), for
    /// plots drawn before the run's other outputs are done; `None` before the first sample.
    pub fn completed_series(&mut self) -> Option<&PlotSeries> {
        self.summary(0.0)?;
        if !self.last_in_series {
            let last = self.last.view();
            self.series.push(&last, &Errors::of(&last));
            self.last_in_series = true;
        }
        Some(&self.series)
    }

    /// The summary over the samples so far; `None` before the first sample.
    pub fn summary(&self, wall_time_s: f64) -> Option<RunSummary> {
        self.stats.summary(&self.channels.joint_names, wall_time_s)
    }

    /// Ends the run: writes the last sample to the CSV and the plot series if it is not there
    /// yet, flushes the CSV and returns the summary and the series. Fails when no sample was
    /// pushed or the CSV cannot be written.
    pub fn finish(mut self, wall_time_s: f64) -> io::Result<RunRecord> {
        let summary = self.summary(wall_time_s).ok_or_else(|| {
            io::Error::new(io::ErrorKind::InvalidInput, "recorder: finish called before any sample was pushed")
        })?;
        let last = self.last.view();
        let e = Errors::of(&last);
        if !self.last_in_series {
            self.series.push(&last, &e);
        }
        if let Some(csv) = &mut self.csv {
            if !self.last_in_csv {
                csv.write_sample(&last, &e)?;
            }
        }
        self.flush()?;
        Ok(RunRecord { summary, series: self.series })
    }
}
