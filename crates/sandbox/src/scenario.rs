//! The closed-loop scenario runner: model → controller → plant → logs → frames.
//!
//! Every 1 ms step: read the state from Rapier, run the RNS controller, log, apply `τ^ref` as pure
//! joint torques, step. Frames (when asked) are handed to the render thread every `1/fps`
//! simulated seconds and encoded to PNG beside the simulation ([`crate::video`]).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use nalgebra::{DVector, Point3, Vector3, Vector6};
use rns_control::controller::{ControllerError, MeasuredState, RnsController, StepReport};
use rns_control::{Configuration, Data, Model, ModelError};

use crate::config::{Engine, FeetModel, Robot, SandboxConfig, TorqueLimits, WallModel as ConfigWallModel};
use crate::feasibility::{Feasibility, FeasibilityRecorder, FeasibilityRow};
use crate::output::{write_feasibility_png, write_fig2, Channels, PlotSeries, Recorder, RunSummary, Sample};
use crate::overlay::{FrameState, WallGeometry};
use crate::perturb::{Perturbation, TaskTruth};
use crate::video::FramePipeline;
use rns_plant::{
    ExactPlant, FeetSettings, FootModel, Plant, PlantError, PlantFrames, PlantSettings, RapierPlant, TorqueLimitMode,
    WallModel, WallSettings,
};

/// What one run writes and shows, beyond what the config says.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RunOptions {
    /// Folder for every output file (created if missing).
    pub out_dir: PathBuf,
    /// Render `frames/` and `contact_sheet.png`.
    pub render_frames: bool,
    /// Show a progress bar.
    pub progress: bool,
    /// Write the time-series CSV.
    pub write_csv: bool,
    /// Write `fig2.png`.
    pub write_plot: bool,
}

/// Why a run did not complete.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The cancel flag was raised: Ctrl-C or SIGTERM ([`crate::interrupt`]), or a `--watch`
    /// restart.
    #[error("the run was interrupted (Ctrl-C or SIGTERM) or cancelled")]
    Cancelled,
    /// The URDF could not be loaded.
    #[error("robot model: {0}")]
    Model(#[from] ModelError),
    /// The robot profile or its model is unusable (the message names the file and the key).
    #[error("{0}")]
    Robot(String),
    /// The controller refused its gains, the task or a state.
    #[error("controller: {0}")]
    Controller(#[from] ControllerError),
    /// The plant could not be built.
    #[error("plant: {0}")]
    Plant(PlantError),
    /// No renderer could be had, or rendering failed.
    #[error("rendering: {0} (run with --no-render to write the CSV, summary and plots only)")]
    Render(String),
    /// A frame or the contact sheet could not be written (the message names the file).
    #[error("{0}")]
    Frames(String),
    /// An output file could not be written.
    #[error("cannot write {path}: {message}")]
    Output { path: PathBuf, message: String },
    /// The simulation diverged; what was logged so far is kept.
    #[error("simulation stopped at t = {t:.3} s: {quantity}. {kept}")]
    Diverged { t: f64, quantity: String, kept: String },
    /// The run completed but its feasibility report says infeasible, and `feasibility.strict`
    /// (or `--strict`) asks for a failure. Every output was written.
    #[error("the run is infeasible (feasibility.strict): {}", summary.infeasible_reasons.join("; "))]
    Infeasible { summary: Box<RunSummary> },
    /// The feasibility report could not be set up (a sole without a polygon, ...).
    #[error("feasibility report: {0}")]
    Feasibility(String),
    /// An output failed during the run (the cause names the file and the OS error); what was
    /// logged up to `t` is kept.
    #[error("{cause}; the run stopped at t = {t:.3} s. {kept}")]
    Stopped { t: f64, cause: Box<RunError>, kept: String },
    /// The output folder cannot take the run (in use by another run, a file, not writable).
    #[error("{0}")]
    Folder(#[from] crate::outdir::FolderError),
}

impl RunError {
    /// Whether the machine, not the experiment, failed the run: an output that could not be
    /// written (a full disk, a read-only folder), a busy output folder, an interrupt, no
    /// renderer. A sweep does not count such a run as a result and runs it again on `--resume`;
    /// a diverged simulation, a controller or model error, an infeasible run are results.
    pub fn is_machine_failure(&self) -> bool {
        match self {
            RunError::Cancelled
            | RunError::Render(_)
            | RunError::Frames(_)
            | RunError::Output { .. }
            | RunError::Folder(_) => true,
            RunError::Stopped { cause, .. } => cause.is_machine_failure(),
            RunError::Model(_)
            | RunError::Robot(_)
            | RunError::Controller(_)
            | RunError::Plant(_)
            | RunError::Diverged { .. }
            | RunError::Infeasible { .. }
            | RunError::Feasibility(_) => false,
        }
    }
}

fn output_err(path: &Path, e: impl std::fmt::Display) -> RunError {
    RunError::Output { path: path.to_path_buf(), message: e.to_string() }
}

/// Everything built from a config before the first step: model, plant, controller.
pub struct Setup {
    pub model: Arc<Model>,
    pub data: Data,
    pub plant: Box<dyn Plant + Send>,
    pub controller: RnsController,
    pub q: Configuration,
    pub v: DVector<f64>,
    pub floor_z: f64,
    pub wall: WallGeometry,
    /// The sensor/actuator layer between plant and controller (`[perturbation]`); `data` and
    /// `controller` are on its controller model.
    pub perturbation: Perturbation,
    /// The limits the feasibility report judges the run against.
    pub feasibility: Feasibility,
    /// The plant settled before t = 0 (`simulation.settle_time`), so the t = 0 sample carries
    /// a measured foot reaction.
    pub settled: bool,
    /// The logged joints and the robot's limb groups.
    pub channels: Channels,
}

/// Loads the robot of `config` ([`Robot::load`]: its profile and model), builds the plant and
/// the controller.
pub fn setup(config: &SandboxConfig) -> Result<Setup, RunError> {
    let robot = Robot::load(config).map_err(|e| RunError::Robot(e.to_string()))?;
    setup_robot(config, &robot)
}

/// [`setup`] with the robot already loaded.
pub fn setup_robot(config: &SandboxConfig, robot: &Robot) -> Result<Setup, RunError> {
    let mut model = robot.model.clone();
    let scaled: Vec<f64> = model.armature().iter().map(|a| a * config.robot.armature_scale).collect();
    model.set_armature(&scaled)?;
    model.set_gravity(Vector3::new(0.0, 0.0, -config.simulation.gravity));
    let q = robot.initial_configuration(&model);
    let v = DVector::zeros(model.nv());
    let w = &config.wall;
    let task = robot.task(&config.task);
    let gains = robot.gains(&config.controller);
    let feasibility = Feasibility::new(&model, config, robot).map_err(RunError::Feasibility)?;
    let f = &config.feet;
    let settings = PlantSettings {
        dt: config.simulation.dt,
        substeps: config.simulation.substeps as usize,
        solver_iterations: config.simulation.solver_iterations as usize,
        gravity: config.simulation.gravity,
        wall: WallSettings {
            enabled: true,
            offset: w.offset,
            stiffness: w.stiffness,
            damping: w.damping,
            model: match w.model {
                ConfigWallModel::Spring => WallModel::Spring,
                ConfigWallModel::RapierContact => WallModel::RapierContact,
            },
            half_extents: [0.5 * w.thickness, 0.5 * w.size[0], 0.5 * w.size[1]],
            friction: w.friction,
            friction_stiffness: w.friction_stiffness,
            friction_damping: w.friction_damping,
        },
        feet_fixed: true,
        foot_drift_limit: config.simulation.foot_drift_limit,
        joint_damper_kd: config.controller.k_d,
        joint_friction: crate::perturb::joint_friction(&config.perturbation.friction, model.joint_names()),
        feet: FeetSettings {
            model: match f.model {
                FeetModel::Welded => FootModel::Welded,
                FeetModel::Contact => FootModel::Contact,
            },
            friction: f.friction,
            polygons: Some(feasibility.polygons().clone()),
            tilt_limit: f.tilt_limit,
            contact_frequency: f.contact_frequency,
            contact_damping_ratio: f.contact_damping_ratio,
        },
        torque_limits: match config.simulation.torque_limits {
            TorqueLimits::Monitor => TorqueLimitMode::Monitor,
            TorqueLimits::Saturate => TorqueLimitMode::Saturate,
        },
        effort_limits: feasibility.effort_limits().to_vec(),
        frames: PlantFrames {
            hand: task.right_hand.frame.clone(),
            soles: task.feet.clone(),
            hand_radius: robot.hand_contact_radius,
        },
    };
    let mut plant = build_plant(config.simulation.engine, &model, &q, &settings)?;
    let believed = crate::perturb::shared_controller_model(&model, &config.perturbation)?;
    let controller_model = believed.as_deref().unwrap_or(&model);
    let mut data = Data::new(controller_model);
    let mut controller = RnsController::new(controller_model, &mut data, gains.clone(), &task, &q, &v)?;
    let mut q = q;
    let mut v = v;
    let settle_steps = (config.simulation.settle_time / config.simulation.dt).round() as usize;
    if settle_steps > 0 {
        // The robot has been standing under its t = 0 holding torque: settle the plant's contact
        // and constraint forces, then start the task from the settled state.
        let measured = MeasuredState { q: &q, v: &v, hand_push_force: [plant.hand_push_force(), Vector3::zeros()] };
        let hold = controller.step(controller_model, &mut data, 0.0, &measured)?.tau_ref.clone();
        plant.settle(&hold, settle_steps).map_err(|e| match e {
            PlantError::Diverged { t, quantity } => RunError::Plant(PlantError::Diverged {
                t,
                quantity: format!("while settling before t = 0 (simulation.settle_time): {quantity}"),
            }),
            other => RunError::Plant(other),
        })?;
        plant.state(&mut q, &mut v);
        controller = RnsController::new(controller_model, &mut data, gains.clone(), &task, &q, &v)?;
    }
    let hands = [controller.frames()[2], controller.frames()[3]];
    let perturbation = Perturbation::new(&config.perturbation, config.simulation.dt, &model, believed, &q, &v, hands);
    let sole = controller.frames()[0];
    let floor_z = data.frame_pose[sole.index()].translation.z;
    let hand0 = data.frame_pose[controller.frames()[2].index()].translation.vector;
    let wall = WallGeometry {
        face_x: plant.wall_face_x(),
        thickness: w.thickness,
        center_yz: [hand0.y, hand0.z],
        size: w.size,
    };
    Ok(Setup {
        model: Arc::new(model),
        data,
        plant,
        controller,
        q,
        v,
        floor_z,
        wall,
        perturbation,
        feasibility,
        settled: settle_steps > 0,
        channels: Channels::of(robot),
    })
}

/// The plant of a config: the engine and foot model behind the [`Plant`] interface.
fn build_plant(
    engine: Engine,
    model: &Model,
    q: &Configuration,
    settings: &PlantSettings,
) -> Result<Box<dyn Plant + Send>, RunError> {
    Ok(match engine {
        Engine::Rapier => Box::new(RapierPlant::new(model, q, settings).map_err(RunError::Plant)?),
        Engine::Exact => Box::new(ExactPlant::new(model, q, settings).map_err(RunError::Plant)?),
    })
}

/// What a run knows at one control step, after the controller has run and before the torques are
/// applied. Every output of a run (the recorder, the frames, ...) is a [`StepSink`] fed with it.
pub struct StepView<'a> {
    /// Control step index (0 at t = 0).
    pub step: usize,
    /// Simulated time, s.
    pub t: f64,
    /// The robot model (the plant's, true one).
    pub model: &'a Model,
    /// Kinematics of the plant's state on the true model (`body_pose`, `frame_pose`, `com`, ...;
    /// without perturbation this is the controller's own data of the same state).
    pub data: &'a Data,
    /// The plant's state (base pose and joint angles).
    pub q: &'a Configuration,
    /// The plant's velocity `[v_B; ω_B; θ̇]`.
    pub v: &'a DVector<f64>,
    /// Everything the controller computed, `τ^ref` included.
    pub report: &'a StepReport,
    /// Force of the right hand on the wall, N (world axes: the push along x, the friction it
    /// drags the wall with along y, z).
    pub hand_push_force: Vector3<f64>,
    /// The hand–wall contact: friction, slip velocity, stick or slip (plant truth).
    pub wall_contact: rns_plant::WallContact,
    /// Ground reaction wrench on each sole `[right, left]` (plant measurement, world axes).
    pub foot_wrenches: [Vector6<f64>; 2],
    /// Largest sole displacement from its t = 0 pose, m.
    pub foot_drift: f64,
    /// Number of joints beyond their position limit.
    pub joint_limit_violations: u32,
    /// The true task-space values (hands, CoM, `l_c` and their desired values), from the plant's
    /// state on the true model; the report holds the controller's belief.
    pub truth: &'a TaskTruth,
    /// What the controller was given: base pose and θ, ν, the right hand's push (the plant's state
    /// through the sensor model of `[perturbation]`).
    pub measured_q: &'a Configuration,
    /// See `measured_q`.
    pub measured_v: &'a DVector<f64>,
    /// See `measured_q`.
    pub measured_push_force: Vector3<f64>,
    /// The joint torques the plant applies this step (`τ^ref`, or that of `k'` steps ago with an
    /// actuator delay), N·m.
    pub applied_torque: &'a DVector<f64>,
    /// The feasibility report's values at this step.
    pub feasibility: FeasibilityRow,
    /// The foot wrenches are a measurement (every step but the t = 0 one of an unsettled plant).
    pub has_reaction: bool,
    /// Steps so far at which the plant clamped a torque to its limit.
    pub torque_saturated_steps: u64,
}

/// A consumer of every control step of a run (logs, frames, recordings). A sink that fails stops
/// the run with its error.
pub trait StepSink {
    /// Takes one step.
    fn record(&mut self, view: &StepView) -> Result<(), RunError>;
}

/// Why the closed loop stopped early.
enum Stop {
    /// The simulation diverged (non-finite state, joint far past a limit, sole torn off).
    Diverged { t: f64, quantity: String },
    /// An output of the run failed at `t` (a frame or the CSV could not be written, ...): what
    /// was logged so far is kept.
    Sink { t: f64, error: RunError },
    /// Anything else (the controller refused, cancelled).
    Error(RunError),
}

impl From<RunError> for Stop {
    fn from(e: RunError) -> Self {
        Stop::Error(e)
    }
}

/// The closed loop of `setup` for `steps` steps of `dt` (steps + 1 samples, t = 0 included):
/// read the plant, run the controller, feed every sink, check the joint limits, apply `τ^ref`.
fn simulate(
    s: &mut Setup,
    config: &SandboxConfig,
    steps: usize,
    cancel: Option<&AtomicBool>,
    progress: &ProgressBar,
    sinks: &mut [&mut dyn StepSink],
) -> Result<(), Stop> {
    let dt = config.simulation.dt;
    let margin = config.simulation.joint_limit_margin;
    let Setup { model, data, plant, controller, q, v, perturbation, feasibility, settled, .. } = s;
    let model: &Model = model;
    let believed = perturbation.controller_model().cloned();
    let controller_model: &Model = believed.as_deref().unwrap_or(model);
    let crate::perturb::Parts { sensor, actuator, mut truth } = perturbation.parts();
    let clock = crate::output::StepClock::new(dt);
    for step in 0..=steps {
        let t = step as f64 * dt;
        // The time the outputs write: k × dt without float noise (output::clock).
        let t_out = clock.time(step);
        if cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            // Like a failed output: what was logged so far is kept and the summary says when.
            return Err(Stop::Sink { t: t_out, error: RunError::Cancelled });
        }
        plant.state(q, v);
        let push = plant.hand_push_force();
        // The sensor model (identity without perturbation: the controller gets the state itself).
        let (mq, mv, mpush) = if sensor.is_exact() {
            (&*q, &*v, push)
        } else {
            let m = sensor.measure(q, v, &push);
            (&m.q, &m.v, m.hand_push_force)
        };
        let desired = truth.as_ref().map(|_| controller.timeline().desired(t));
        let measured = MeasuredState { q: mq, v: mv, hand_push_force: [mpush, Vector3::zeros()] };
        let report = match controller.step(controller_model, data, t, &measured) {
            Ok(r) => r,
            Err(ControllerError::NonFiniteState { t, what }) => {
                return Err(Stop::Diverged { t, quantity: format!("{what} is not finite") })
            }
            Err(e) => return Err(Stop::Error(e.into())),
        };
        let (beyond, worst) = joint_limit_excess(model.joint_limits(), q.joints.as_slice(), margin);
        // The truth for the logs: the plant's state on the true model (without perturbation,
        // the controller's own values of the same state).
        let task_truth = match (truth.as_deref_mut(), &desired) {
            (Some(tm), Some(d)) => tm.update(model, q, v, d),
            _ => TaskTruth::from_report(report),
        };
        let true_data: &Data = match truth.as_deref() {
            Some(tm) => tm.data(),
            None => data,
        };
        let applied = actuator.apply(&report.tau_ref);
        let foot_wrenches = plant.foot_wrenches();
        // Judged on the truth: the sole poses of the plant's state, the torques the plant applies.
        let row = feasibility.evaluate(true_data, &foot_wrenches, applied.as_slice(), &v.as_slice()[6..]);
        let view = StepView {
            step,
            t: t_out,
            model,
            data: true_data,
            q,
            v,
            report,
            hand_push_force: push,
            wall_contact: plant.wall_contact(),
            foot_wrenches,
            foot_drift: plant.foot_drift(),
            joint_limit_violations: beyond,
            truth: &task_truth,
            measured_q: mq,
            measured_v: mv,
            measured_push_force: mpush,
            applied_torque: applied,
            feasibility: row,
            has_reaction: step > 0 || *settled,
            torque_saturated_steps: plant.torque_saturated_steps(),
        };
        for sink in sinks.iter_mut() {
            sink.record(&view).map_err(|error| Stop::Sink { t: t_out, error })?;
        }
        if let Some((j, excess)) = worst {
            let name = &model.joint_names()[j];
            let (lo, hi) = model.joint_limits()[j];
            let quantity = format!(
                "joint {name} is {excess:.4} rad beyond its limit [{lo:.4}, {hi:.4}] (allowed margin simulation.joint_limit_margin = {margin} rad)"
            );
            return Err(Stop::Diverged { t: t_out, quantity });
        }
        if step < steps {
            plant.step(applied).map_err(|e| match e {
                PlantError::Diverged { t, quantity } => Stop::Diverged { t, quantity },
                other => Stop::Error(RunError::Plant(other)),
            })?;
        }
        if step % 100 == 0 {
            progress.set_position(step as u64);
        }
    }
    Ok(())
}

/// The number of joints beyond their limits, and the joint farthest beyond `margin` (index,
/// excess in rad), if any.
fn joint_limit_excess(limits: &[(f64, f64)], theta: &[f64], margin: f64) -> (u32, Option<(usize, f64)>) {
    let mut beyond = 0u32;
    let mut worst: Option<(usize, f64)> = None;
    for (j, (&(lo, hi), &th)) in limits.iter().zip(theta).enumerate() {
        let excess = (lo - th).max(th - hi);
        if excess > 0.0 {
            beyond += 1;
        }
        if excess > margin && worst.is_none_or(|(_, e)| excess > e) {
            worst = Some((j, excess));
        }
    }
    (beyond, worst)
}

/// The CSV log, the summary statistics and the Fig. 2 series of a run.
struct RecorderSink {
    recorder: Recorder,
    csv_path: PathBuf,
}

impl StepSink for RecorderSink {
    fn record(&mut self, s: &StepView) -> Result<(), RunError> {
        self.recorder.push(&sample(s)).map_err(|e| output_err(&self.csv_path, e))
    }
}

/// The logged values of a step: one CSV row (and one row of the Rerun recording).
fn sample<'a>(s: &StepView<'a>) -> Sample<'a> {
    // Errors are the truth (plant state, true model); the force reference and the
    // momentum-rate reference are the controller's internals.
    let r = s.report;
    let truth = s.truth;
    Sample {
        t: s.t,
        hand_position: truth.hand_position[0].into(),
        hand_position_des: truth.hand_position_desired[0].into(),
        hand_push_force: s.hand_push_force.into(),
        hand_push_force_des: r.hand_push_force_desired[0].into(),
        hand_force_ref: (-r.hand_force_feedback[0]).into(),
        left_hand_position_error: truth.hand_position_error(1).into(),
        com: truth.com.into(),
        com_des: truth.com_desired.into(),
        angular_momentum_com: truth.angular_momentum_com.into(),
        momentum_rate_ref: r.momentum_rate_ref.into(),
        joint_positions: s.q.joints.as_slice(),
        joint_velocities: &s.v.as_slice()[6..],
        joint_torques: s.applied_torque.as_slice(),
        foot_wrench_right: s.foot_wrenches[0].into(),
        foot_wrench_left: s.foot_wrenches[1].into(),
        foot_drift: s.foot_drift,
        joint_limit_margin_violations: s.joint_limit_violations,
        feasibility: s.feasibility,
        qp: r.qp,
        wall: s.wall_contact.into(),
    }
}

/// Writes the Rerun recording (`output.rerun`, `--rerun`) at the CSV's rate.
#[cfg(feature = "rerun")]
struct RerunSink {
    recording: crate::output::rerun::RerunRecording,
    path: PathBuf,
}

#[cfg(feature = "rerun")]
impl StepSink for RerunSink {
    fn record(&mut self, s: &StepView) -> Result<(), RunError> {
        // The sole CoPs of the feasibility report (NaN where a sole does not press: no point).
        let f = &s.feasibility.feet;
        let cop_world = [f[0].cop_world, f[1].cop_world];
        let r = self.recording.record(s.step, &sample(s), &s.data.body_pose, cop_world);
        r.map_err(|e| output_err(&self.path, e))
    }
}

/// The feasibility report of a run (`crate::feasibility`).
struct FeasibilitySink {
    recorder: FeasibilityRecorder,
    saturated_steps: u64,
}

impl StepSink for FeasibilitySink {
    fn record(&mut self, s: &StepView) -> Result<(), RunError> {
        self.recorder.push(
            s.t,
            &s.feasibility,
            s.report.tau_ref.as_slice(),
            &s.v.as_slice()[6..],
            s.q.joints.as_slice(),
            [s.report.com.x, s.report.com.y],
            s.has_reaction,
        );
        self.saturated_steps = s.torque_saturated_steps;
        Ok(())
    }
}

impl FeasibilitySink {
    fn new(setup: &Setup, config: &SandboxConfig) -> Self {
        let polygons_world = [0, 1].map(|k| {
            let pose = setup.data.frame_pose[setup.feasibility.sole_frames()[k].index()];
            setup.feasibility.polygons()[k]
                .vertices()
                .iter()
                .map(|v| {
                    let p = pose * Point3::new(v.x, v.y, 0.0);
                    [p.x, p.y]
                })
                .collect()
        });
        let mut recorder = FeasibilityRecorder::new(
            &setup.feasibility,
            setup.model.joint_names(),
            setup.model.joint_limits(),
            &config.feasibility,
            polygons_world,
        );
        recorder.reserve_duration(config.simulation.duration);
        Self { recorder, saturated_steps: 0 }
    }
}

/// The names of the run's foot model and torque-limit mode in the summary.
fn mode_names(config: &SandboxConfig) -> (&'static str, &'static str) {
    let feet = match config.feet.model {
        FeetModel::Welded => "welded",
        FeetModel::Contact => "contact",
    };
    let torques = match config.simulation.torque_limits {
        TorqueLimits::Monitor => "monitor",
        TorqueLimits::Saturate => "saturate",
    };
    (feet, torques)
}

/// Hands a [`FrameState`] to the render thread every `1/fps` simulated seconds.
struct FrameSink<'p> {
    pipeline: &'p FramePipeline,
    /// Control steps per frame (≥ 1, fractional when the control rate is not a multiple of fps).
    frame_every: f64,
    next_frame: usize,
}

impl StepSink for FrameSink<'_> {
    fn record(&mut self, s: &StepView) -> Result<(), RunError> {
        // A failed pipeline thread (a frame that cannot be written, ...) stops the run now,
        // not at the next frame.
        if let Some(e) = self.pipeline.failure() {
            return Err(RunError::Frames(format!("frames: {e}")));
        }
        if (s.step as f64) < self.next_frame as f64 * self.frame_every - 1e-9 {
            return Ok(());
        }
        self.next_frame += 1;
        let state = FrameState {
            t: s.t,
            // `data.body_pose` is the FK of the state just read from the plant.
            body_poses: s.data.body_pose.clone(),
            hand: s.truth.hand_position[0],
            push_force: s.hand_push_force.x,
            com: s.truth.com,
        };
        self.pipeline.send(state).map_err(|e| RunError::Frames(format!("frames: {e}")))
    }
}

/// Runs the scenario of `config`, writing into `opts.out_dir`: `timeseries.csv`, `summary.json`,
/// `fig2.png`, `config_used.toml`, and with frames `frames/frame_NNNNN.png` and
/// `contact_sheet.png`. `cancel` is checked every control step.
///
/// The folder is begun as a run folder first ([`crate::outdir::RunFolder`]: locked against a
/// second run, the previous run's files removed). A run that fails after that still writes
/// `summary.json`, with `"status": "failed"`, the reason, the time and the metrics so far.
pub fn run(config: &SandboxConfig, opts: &RunOptions, cancel: Option<&AtomicBool>) -> Result<RunSummary, RunError> {
    let folder = crate::outdir::RunFolder::begin(&opts.out_dir)?;
    let mut partial = PartialRun::default();
    let result = run_in_folder(config, opts, cancel, &mut partial);
    if let Err(e) = &result {
        partial.write_failed_summary(config, &opts.out_dir, e);
    }
    drop(folder);
    result
}

/// What a run knew when it stopped, for the `summary.json` of a failed run.
#[derive(Default)]
struct PartialRun {
    /// The metrics of the samples so far (`None` before the first step).
    summary: Option<RunSummary>,
    /// The simulated time the simulation stopped at, if it diverged.
    stopped_at_t_s: Option<f64>,
}

impl PartialRun {
    fn write_failed_summary(&self, config: &SandboxConfig, out: &Path, e: &RunError) {
        if !config.output.summary {
            return;
        }
        let t = self.stopped_at_t_s.or(self.summary.as_ref().map(|s| s.sim_time_s));
        let outcome = crate::output::RunOutcome::failed(crate::console::error_text(&e.to_string()), t);
        // Best effort: the run's own error is the one to report.
        let _ = crate::output::write_outcome_json(&out.join("summary.json"), &outcome, self.summary.as_ref());
    }
}

fn run_in_folder(
    config: &SandboxConfig,
    opts: &RunOptions,
    cancel: Option<&AtomicBool>,
    partial: &mut PartialRun,
) -> Result<RunSummary, RunError> {
    let started = Instant::now();
    let out = &opts.out_dir;
    std::fs::create_dir_all(out).map_err(|e| output_err(out, e))?;
    let config_path = out.join("config_used.toml");
    std::fs::write(&config_path, config.to_toml_string()).map_err(|e| output_err(&config_path, e))?;

    let mut setup = setup(config)?;
    let steps = (config.simulation.duration / config.simulation.dt).round() as usize;

    let csv_path = out.join("timeseries.csv");
    let recorder = Recorder::new(
        setup.channels.clone(),
        (opts.write_csv && config.output.csv).then_some(csv_path.as_path()),
        config.output.log_every as usize,
    )
    .map_err(|e| output_err(&csv_path, e))?;
    let mut recorder = RecorderSink { recorder, csv_path };
    recorder.recorder.reserve_duration(config.simulation.duration);
    #[cfg(feature = "rerun")]
    let mut rerun = match config.output.rerun_path() {
        Some(path) => Some(start_rerun(&setup, config, steps, path)?),
        None => None,
    };

    let fps = config.render.fps as f64;
    let frame_every = (1.0 / (fps * config.simulation.dt)).max(1.0);
    let pipeline = if opts.render_frames {
        let frames = (steps as f64 / frame_every + 1e-9).floor() as usize + 1;
        let settings = crate::video::pipeline_settings(config, out, setup.wall, setup.floor_z, frames, opts.progress)
            .map_err(RunError::Frames)?;
        Some(FramePipeline::start(Arc::clone(&setup.model), settings).map_err(RunError::Render)?)
    } else {
        None
    };
    let render_info = pipeline.as_ref().map(FramePipeline::render_info);

    let progress = if opts.progress { ProgressBar::new(steps as u64) } else { ProgressBar::hidden() };
    progress.set_style(
        ProgressStyle::with_template("{spinner} simulating [{bar:40}] {pos}/{len} steps ({eta} left)")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let mut feasibility = FeasibilitySink::new(&setup, config);
    let result = {
        let mut frames = pipeline.as_ref().map(|p| FrameSink { pipeline: p, frame_every, next_frame: 0 });
        let mut sinks: Vec<&mut dyn StepSink> = vec![&mut feasibility, &mut recorder];
        if let Some(f) = frames.as_mut() {
            sinks.push(f);
        }
        #[cfg(feature = "rerun")]
        if let Some(r) = rerun.as_mut() {
            sinks.push(r);
        }
        simulate(&mut setup, config, steps, cancel, &progress, &mut sinks)
    };
    progress.finish_and_clear();
    // The feasibility report of the run so far; a stop (a fall, a slide, a divergence, a sink
    // that failed) is one of its reasons.
    match &result {
        Err(Stop::Diverged { t, quantity }) => feasibility.recorder.stopped(*t, quantity),
        Err(Stop::Sink { t, error }) => feasibility.recorder.stopped(*t, &error.to_string()),
        _ => {}
    }
    let report = feasibility.recorder.report(feasibility.saturated_steps);
    let (feet_name, torque_name) = mode_names(config);
    partial.summary = recorder.recorder.summary(started.elapsed().as_secs_f64()).map(|mut s| {
        s.set_feasibility(&report, feet_name, torque_name);
        s
    });
    if let Err(Stop::Diverged { t, .. } | Stop::Sink { t, .. }) = &result {
        partial.stopped_at_t_s = Some(*t);
    }
    // The plots need only the series and the report: they are drawn while the frame pipeline
    // renders and writes the frames still queued (a failure is reported once it has finished).
    let plots = (result.is_ok() && opts.write_plot && config.output.plot)
        .then(|| write_plots(out, recorder.recorder.completed_series(), &report));
    let frames = pipeline.map(|p| p.finish());
    // The recording is closed whatever happened, so that it holds the run up to its end.
    #[cfg(feature = "rerun")]
    let rerun = rerun.map(|r| r.recording.finish().map_err(|e| output_err(&r.path, e)));
    #[cfg(not(feature = "rerun"))]
    let rerun: Option<Result<PathBuf, RunError>> = None;
    match result {
        Ok(()) => {}
        Err(Stop::Error(e)) => return Err(e),
        Err(Stop::Diverged { t, quantity }) => {
            let csv = &recorder.csv_path;
            let mut kept = if opts.write_csv && config.output.csv && recorder.recorder.flush().is_ok() {
                format!("The time series up to that instant is kept in {}.", csv.display())
            } else {
                "No time series was written.".to_string()
            };
            // `run` writes summary.json (status "failed", the feasibility report so far); the
            // plots and the contact sheet of the run so far are written here.
            let mut written = partial_plots(config, opts, recorder.recorder.series(), &report, frames);
            if config.output.summary {
                written.insert(0, out.join("summary.json"));
            }
            if !written.is_empty() {
                let list: Vec<String> = written.iter().map(|p| p.display().to_string()).collect();
                kept.push_str(&format!(" The summary and plots of the run so far: {}.", list.join(", ")));
            }
            match &rerun {
                Some(Ok(rrd)) => {
                    kept.push_str(&format!(" The Rerun recording up to that instant is in {}.", rrd.display()))
                }
                Some(Err(e)) => kept.push_str(&format!(" The Rerun recording is incomplete: {e}.")),
                None => {}
            }
            return Err(RunError::Diverged { t, quantity, kept });
        }
        Err(Stop::Sink { t, error }) => {
            let csv = &recorder.csv_path;
            let wanted = opts.write_csv && config.output.csv;
            let kept = if wanted && recorder.recorder.flush().is_ok() {
                format!("The time series up to t = {t:.3} s is kept in {}.", csv.display())
            } else if let Some(bytes) = std::fs::metadata(csv).ok().map(|m| m.len()).filter(|&b| wanted && b > 0) {
                // A full disk: what reached the disk stays, short of the rows that did not fit.
                format!(
                    "The time series is kept in {} ({bytes} bytes), short of its last rows before t = {t:.3} s \
                     (they could not be written; its last line may be cut).",
                    csv.display()
                )
            } else {
                "No time series was kept.".to_string()
            };
            let kept = match &rerun {
                Some(Ok(rrd)) => format!("{kept} The Rerun recording up to that instant is in {}.", rrd.display()),
                _ => kept,
            };
            return Err(RunError::Stopped { t, cause: Box::new(error), kept });
        }
    }
    if let Some(written) = rerun {
        written?;
    }
    let sim_wall = started.elapsed().as_secs_f64();
    let RecorderSink { recorder, csv_path } = recorder;
    let mut record = recorder.finish(sim_wall).map_err(|e| output_err(&csv_path, e))?;
    record.summary.render = render_info;
    record.summary.set_feasibility(&report, feet_name, torque_name);
    if config.output.summary {
        let path = out.join("summary.json");
        record.summary.write_summary_json(&path).map_err(|e| output_err(&path, e))?;
    }
    if let Some(written) = plots {
        written?;
    }
    if let Some(frames) = frames {
        let written = frames.map_err(RunError::Render)?;
        // No contact-sheet times: no sheet (an empty image is not a PNG anyone wants).
        if !written.keyframes.is_empty() {
            let path = out.join("contact_sheet.png");
            crate::video::write_contact_sheet(&path, &written.keyframes).map_err(RunError::Frames)?;
        }
    }
    if config.feasibility.strict && !record.summary.feasible {
        // `run` then writes summary.json with status "failed" and these metrics.
        partial.summary = Some(record.summary.clone());
        return Err(RunError::Infeasible { summary: Box::new(record.summary) });
    }
    Ok(record.summary)
}

/// Opens the Rerun recording of a run at `path` (its folder created if missing).
#[cfg(feature = "rerun")]
fn start_rerun(setup: &Setup, config: &SandboxConfig, steps: usize, path: PathBuf) -> Result<RerunSink, RunError> {
    use crate::output::rerun::{RerunRecording, RerunSettings};
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| output_err(dir, e))?;
    }
    let settings = RerunSettings {
        path: path.clone(),
        log_every: config.output.log_every as usize,
        last_step: steps,
        floor_z: setup.floor_z,
        wall: setup.wall,
    };
    let recording =
        RerunRecording::create(&setup.model, &setup.channels, settings).map_err(|e| output_err(&path, e))?;
    Ok(RerunSink { recording, path })
}

/// fig2.png and feasibility.png of a finished run into `out`.
fn write_plots(
    out: &Path,
    series: Option<&PlotSeries>,
    report: &crate::feasibility::FeasibilityReport,
) -> Result<(), RunError> {
    let path = out.join("fig2.png");
    let series = series.ok_or_else(|| output_err(&path, "the run recorded no sample"))?;
    write_fig2(&path, series).map_err(|e| output_err(&path, e))?;
    let path = out.join("feasibility.png");
    write_feasibility_png(&path, report).map_err(|e| output_err(&path, e))
}

/// The plots (and the contact sheet) of a run that stopped early: best effort, the files that
/// could be written.
fn partial_plots(
    config: &SandboxConfig,
    opts: &RunOptions,
    series: &PlotSeries,
    report: &crate::feasibility::FeasibilityReport,
    frames: Option<Result<crate::video::FramesWritten, String>>,
) -> Vec<PathBuf> {
    let out = &opts.out_dir;
    let mut written = Vec::new();
    if opts.write_plot && config.output.plot {
        let path = out.join("fig2.png");
        if !series.is_empty() && write_fig2(&path, series).is_ok() {
            written.push(path);
        }
        let path = out.join("feasibility.png");
        if write_feasibility_png(&path, report).is_ok() {
            written.push(path);
        }
    }
    if let Some(Ok(frames)) = frames {
        if !frames.keyframes.is_empty() {
            let path = out.join("contact_sheet.png");
            if crate::video::write_contact_sheet(&path, &frames.keyframes).is_ok() {
                written.push(path);
            }
        }
    }
    written
}

/// Collects the [`FrameState`] of the steps nearest to the requested times.
struct PoseSink<'t> {
    times: &'t [f64],
    dt: f64,
    out: Vec<FrameState>,
}

impl StepSink for PoseSink<'_> {
    fn record(&mut self, s: &StepView) -> Result<(), RunError> {
        for &want in self.times {
            if (want / self.dt).round() as usize == s.step {
                self.out.push(FrameState {
                    t: s.t,
                    body_poses: s.data.body_pose.clone(),
                    hand: s.truth.hand_position[0],
                    push_force: s.hand_push_force.x,
                    com: s.truth.com,
                });
            }
        }
        Ok(())
    }
}

/// Runs the closed loop of `config` for its whole `simulation.duration`, feeding every step to
/// `sinks` (no output files): for tests and tools that watch a run step by step.
pub fn run_with_sinks(config: &SandboxConfig, sinks: &mut [&mut dyn StepSink]) -> Result<(), RunError> {
    let mut setup = setup(config)?;
    let steps = (config.simulation.duration / config.simulation.dt).round() as usize;
    match simulate(&mut setup, config, steps, None, &ProgressBar::hidden(), sinks) {
        Ok(()) => Ok(()),
        Err(Stop::Error(e) | Stop::Sink { error: e, .. }) => Err(e),
        Err(Stop::Diverged { t, quantity }) => Err(RunError::Diverged { t, quantity, kept: String::new() }),
    }
}

/// Body poses of the scenario at the given simulated times (the closed loop without rendering),
/// for the visual regression tests and the contact sheet of the docs.
pub fn poses_at(config: &SandboxConfig, times: &[f64]) -> Result<Vec<FrameState>, RunError> {
    let mut setup = setup(config)?;
    let dt = config.simulation.dt;
    let last = times.iter().cloned().fold(0.0, f64::max);
    let steps = (last / dt).round() as usize;
    let mut poses = PoseSink { times, dt, out: Vec::with_capacity(times.len()) };
    match simulate(&mut setup, config, steps, None, &ProgressBar::hidden(), &mut [&mut poses]) {
        Ok(()) => Ok(poses.out),
        Err(Stop::Error(e) | Stop::Sink { error: e, .. }) => Err(e),
        Err(Stop::Diverged { t, quantity }) => Err(RunError::Diverged { t, quantity, kept: String::new() }),
    }
}
