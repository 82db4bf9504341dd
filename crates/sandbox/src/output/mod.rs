//! Run outputs: the per-step time-series recorder (CSV), the run summary (`summary.json`,
//! one-screen table for `--watch`) and the figures (`fig2.png`, the eight panels of the
//! paper's Fig. 2, and a metric-vs-key plot for sweeps), and `sandbox plot` of any logged
//! channel ([`plot`]); every plot is drawn by one panel module with units read from the channel
//! names ([`units`]).
//!
//! The closed-loop runner builds one [`Sample`] per 1 ms control step (borrowing its own
//! buffers, so building it costs nothing) and hands it to [`Recorder::push`]. The recorder
//!
//! * writes every `log_every`-th sample (and always the first and the last) as one CSV row,
//! * updates the summary statistics with **every** sample,
//! * keeps a 10 ms decimated copy of the series that Fig. 2 needs.
//!
//! After the run, [`Recorder::finish`] flushes the CSV and returns a [`RunRecord`]: the
//! [`RunSummary`] and the [`PlotSeries`] that [`write_fig2`] draws.
//!
//! Sign conventions (see `docs/conventions.md`): every vector is in world axes, SI units;
//! errors are **desired − actual** (the paper's `(·)^err = (·)^des − (·)`), the hand force is
//! the push force of the right hand on the wall (positive = pressing along +x), so the force
//! error is `push_des_x − push_x`.

mod clock;
mod feasibility_fig;
mod fig2;
mod figure;
mod glyphs;
pub mod plot;
mod record;
#[cfg(feature = "rerun")]
pub mod rerun;
mod summary;
pub mod table;
pub mod units;

pub use clock::StepClock;
pub use feasibility_fig::{write_feasibility_png, FEASIBILITY_HEIGHT, FEASIBILITY_WIDTH};
pub use fig2::{
    fig2_table, metric_plot_labels, register_fonts, write_fig2, write_metric_lines_plot, write_metric_plot,
    write_pass_rate_plot, FIG2_HEIGHT, FIG2_WIDTH,
};
pub use figure::PanelGeometry;
pub use glyphs::GlyphBackend;
pub use record::{PlotSeries, Recorder, RunRecord, PLOT_PERIOD_S};
pub use summary::{write_outcome_json, RunOutcome, RunSummary};

/// Names of the logged channels that depend on the robot: the joints, and the limb groups the
/// plots show them in (from the robot profile).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Channels {
    /// Joint names in DOF order (URDF order of appearance of the movable joints; for HOAP-2
    /// RLEG1..6, LLEG1..6, RARM1..4, LARM1..4). They become CSV column names, so they must be
    /// non-empty, unique and free of `,`, `"` and whitespace.
    pub joint_names: Vec<String>,
    /// Limb groups `(name, DOF indices)`, in the order Fig. 2 shows them, one panel each; empty:
    /// one panel of every joint.
    pub limbs: Vec<(String, Vec<usize>)>,
    /// The robot's name, for titles (`HOAP-2`).
    pub robot: String,
}

impl Channels {
    /// The channels of `robot`: its joints and its profile's limb groups.
    pub fn of(robot: &crate::config::Robot) -> Self {
        Self {
            joint_names: robot.model.joint_names().to_vec(),
            limbs: robot.limbs.clone(),
            robot: robot.name().to_string(),
        }
    }

    /// Joints without limb groups or a robot name.
    pub fn joints(joint_names: Vec<String>) -> Self {
        Self { joint_names, limbs: Vec::new(), robot: String::new() }
    }

    /// The channels of the shipped default robot (`robot.profile` of `assets/sandbox.toml`,
    /// HOAP-2's 20 joints), for what needs a robot before any config is read (`sandbox plot
    /// --list` without a file).
    ///
    /// # Panics
    /// When the shipped profile does not load (a broken checkout; a test checks it does).
    pub fn shipped() -> Self {
        static SHIPPED: std::sync::OnceLock<Channels> = std::sync::OnceLock::new();
        SHIPPED
            .get_or_init(|| {
                let robot = crate::config::Robot::load(&crate::config::SandboxConfig::default())
                    .unwrap_or_else(|e| panic!("the shipped robot profile loads: {e}"));
                Channels::of(&robot)
            })
            .clone()
    }

    /// Number of joints `n`.
    pub fn len(&self) -> usize {
        self.joint_names.len()
    }

    /// True when there are no joints.
    pub fn is_empty(&self) -> bool {
        self.joint_names.is_empty()
    }

    /// Checks that the names can be CSV column names; the error names the offending joint.
    pub fn validate(&self) -> std::io::Result<()> {
        let bad = |msg: String| Err(std::io::Error::new(std::io::ErrorKind::InvalidInput, msg));
        for (i, name) in self.joint_names.iter().enumerate() {
            if name.is_empty() {
                return bad(format!("output channels: joint name #{i} is empty"));
            }
            if name.chars().any(|c| c == ',' || c == '"' || c.is_whitespace()) {
                return bad(format!(
                    "output channels: joint name #{i} {name:?} contains ',', '\"' or whitespace, \
                     which cannot appear in a CSV column name"
                ));
            }
            if self.joint_names[..i].contains(name) {
                return bad(format!("output channels: joint name {name:?} appears twice (#{i}); names must be unique"));
            }
        }
        Ok(())
    }
}

/// Everything logged at one control step. World axes, SI units.
///
/// The struct only borrows the joint arrays, so the runner can build one per step from its
/// own buffers without allocating.
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    /// Simulated time, s. Must be finite and non-decreasing from one push to the next.
    pub t: f64,
    /// Right-hand (RARMEE) position, m.
    pub hand_position: [f64; 3],
    /// Desired right-hand position, m.
    pub hand_position_des: [f64; 3],
    /// Push force of the right hand on the wall, N (x is the force-controlled axis,
    /// positive = pressing; the force on the hand is its negative).
    pub hand_push_force: [f64; 3],
    /// Desired push force, N.
    pub hand_push_force_des: [f64; 3],
    /// The force reference `f_H^ref` of eq. 14, expressed as a push force, N.
    pub hand_force_ref: [f64; 3],
    /// Left-hand position error, desired − actual, m.
    pub left_hand_position_error: [f64; 3],
    /// Centre of mass, m.
    pub com: [f64; 3],
    /// Desired centre of mass, m.
    pub com_des: [f64; 3],
    /// Angular momentum about the CoM `l_c` (eq. 7 convention), kg·m²/s.
    pub angular_momentum_com: [f64; 3],
    /// Spatial momentum-rate reference `𝓛̇^ref = [ṗ^ref; l̇^ref]` (linear first), N and N·m.
    pub momentum_rate_ref: [f64; 6],
    /// Joint positions θ, rad, one per joint in DOF order.
    pub joint_positions: &'a [f64],
    /// Joint velocities θ̇, rad/s.
    pub joint_velocities: &'a [f64],
    /// Joint torques τ, N·m.
    pub joint_torques: &'a [f64],
    /// Reaction wrench of the ground on the right sole `[f; n]`, N and N·m.
    pub foot_wrench_right: [f64; 6],
    /// Reaction wrench of the ground on the left sole `[f; n]`, N and N·m.
    pub foot_wrench_left: [f64; 6],
    /// Largest displacement of either sole from its t = 0 pose, m.
    pub foot_drift: f64,
    /// Number of joints beyond their position limit at this step.
    pub joint_limit_margin_violations: u32,
    /// The feasibility report's values at this step (CoP, margins, normal forces, friction use,
    /// torque and speed ratios; `crate::feasibility`).
    pub feasibility: crate::feasibility::FeasibilityRow,
    /// What the contact QP did at this step (default with the pseudo-inverse distribution).
    pub qp: rns_control::controller::QpStepReport,
    /// The hand–wall contact (docs/friction.md): the wall's friction on the hand, N (world
    /// axes, in the wall plane), the hand's sliding velocity over the wall, m/s, whether the
    /// hand touches the wall and whether it sticks.
    pub wall: WallSample,
}

/// The hand–wall contact of a [`Sample`] (the plant's [`rns_plant::WallContact`] as numbers).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WallSample {
    /// Friction force of the wall on the hand, world axes, N.
    pub friction: [f64; 3],
    /// Sliding velocity of the hand over the wall, world axes, m/s (zero while sticking).
    pub slip_velocity: [f64; 3],
    /// The hand touches the wall.
    pub touching: bool,
    /// The hand sticks (touching, μ > 0, friction inside the cone).
    pub sticking: bool,
}

impl From<rns_plant::WallContact> for WallSample {
    fn from(c: rns_plant::WallContact) -> Self {
        WallSample {
            friction: c.friction.into(),
            slip_velocity: c.slip_velocity.into(),
            touching: c.touching,
            sticking: c.sticking,
        }
    }
}

impl<'a> Sample<'a> {
    /// A sample at time `t` with every quantity zero and `joints` (zeros, one per joint, or
    /// empty) as the joint positions, velocities and torques: a placeholder to overwrite, or the
    /// probe of what a summary looks like.
    pub fn zeros(t: f64, joints: &'a [f64]) -> Sample<'a> {
        Sample {
            t,
            hand_position: [0.0; 3],
            hand_position_des: [0.0; 3],
            hand_push_force: [0.0; 3],
            hand_push_force_des: [0.0; 3],
            hand_force_ref: [0.0; 3],
            left_hand_position_error: [0.0; 3],
            com: [0.0; 3],
            com_des: [0.0; 3],
            angular_momentum_com: [0.0; 3],
            momentum_rate_ref: [0.0; 6],
            joint_positions: joints,
            joint_velocities: joints,
            joint_torques: joints,
            foot_wrench_right: [0.0; 6],
            foot_wrench_left: [0.0; 6],
            foot_drift: 0.0,
            joint_limit_margin_violations: 0,
            feasibility: crate::feasibility::FeasibilityRow::default(),
            qp: Default::default(),
            wall: WallSample::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hoap2_names_are_valid_and_in_dof_order() {
        let c = Channels::shipped();
        assert_eq!(c.robot, "HOAP-2");
        let limbs: Vec<(&str, usize)> = c.limbs.iter().map(|(n, j)| (n.as_str(), j.len())).collect();
        assert_eq!(limbs, [("Right leg", 6), ("Left leg", 6), ("Right arm", 4), ("Left arm", 4)]);
        assert_eq!(c.len(), 20);
        assert_eq!(c.joint_names[0], "RLEG1");
        assert_eq!(c.joint_names[6], "LLEG1");
        assert_eq!(c.joint_names[12], "RARM1");
        assert_eq!(c.joint_names[19], "LARM4");
        c.validate().unwrap();
    }

    #[test]
    fn bad_names_are_rejected_with_the_name() {
        for (names, needle) in [
            (vec!["A", ""], "#1 is empty"),
            (vec!["A", "B,C"], "\"B,C\""),
            (vec!["A B"], "\"A B\""),
            (vec!["A", "B", "A"], "\"A\" appears twice"),
        ] {
            let c = Channels::joints(names.into_iter().map(String::from).collect());
            let err = c.validate().unwrap_err().to_string();
            assert!(err.contains(needle), "{err:?} should contain {needle:?}");
        }
    }
}
