//! The closed-loop scenario runner: model → controller → plant → logs → frames.
//!
//! Every 1 ms step: read the state from Rapier, run the RNS controller, log, apply `τ^ref` as pure
//! joint torques, step. Frames (when asked) are handed to the render thread every `1/fps`
//! simulated seconds and encoded to PNG beside the simulation ([`crate::frames`]).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use nalgebra::{DVector, Point3, Vector3};
use rns_control::controller::{ControllerError, MeasuredState, RnsController};
use rns_control::{Configuration, Data, Model, ModelError};

use crate::config::{Engine, SandboxConfig, WallModel as ConfigWallModel};
use crate::frames::{FramePipeline, FramePipelineSettings, FrameState, WallGeometry};
use crate::output::{write_fig2, Channels, Recorder, RunSummary, Sample};
use crate::plant::{ExactPlant, Plant, PlantError, PlantSettings, RapierPlant, WallModel, WallSettings};
use crate::render::{Camera, RenderSettings};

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
    /// The cancel flag was raised (a `--watch` restart).
    #[error("the run was cancelled")]
    Cancelled,
    /// The URDF could not be loaded.
    #[error("robot model: {0}")]
    Model(#[from] ModelError),
    /// The model is not a HOAP-2-like robot the scenario can drive.
    #[error("robot model: {0}")]
    WrongRobot(String),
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
}

fn output_err(path: &Path, e: impl std::fmt::Display) -> RunError {
    RunError::Output { path: path.to_path_buf(), message: e.to_string() }
}

/// Everything built from a config before the first step: model, plant, controller.
pub struct Setup {
    pub model: Model,
    pub data: Data,
    pub plant: Box<dyn Plant + Send>,
    pub controller: RnsController,
    pub q: Configuration,
    pub v: DVector<f64>,
    pub floor_z: f64,
    pub wall: WallGeometry,
}

/// The initial configuration of a config: base at the world origin (the inertial frame coincides
/// with B at t = 0, as in the paper), joints from `robot.initial_posture`.
pub fn initial_configuration(model: &Model, config: &SandboxConfig) -> Configuration {
    let mut q = Configuration::neutral(model);
    let angles = config.robot.initial_posture.joint_angles();
    for (j, a) in angles.iter().enumerate().take(model.n_joints()) {
        q.joints[j] = *a;
    }
    q
}

/// Loads the model, builds the plant and the controller of `config`.
pub fn setup(config: &SandboxConfig) -> Result<Setup, RunError> {
    let mut model = Model::from_urdf_file(&config.robot.urdf)?;
    if model.n_joints() != crate::config::N_JOINTS {
        return Err(RunError::WrongRobot(format!(
            "{}: the scenario drives HOAP-2's {} joints (legs 6 + 6, arms 4 + 4); this model has {}",
            model.source(),
            crate::config::N_JOINTS,
            model.n_joints()
        )));
    }
    let scaled: Vec<f64> = model.armature().iter().map(|a| a * config.robot.armature_scale).collect();
    model.set_armature(&scaled)?;
    model.set_gravity(Vector3::new(0.0, 0.0, -config.simulation.gravity));
    let q = initial_configuration(&model, config);
    let v = DVector::zeros(model.nv());
    let w = &config.wall;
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
        },
        feet_fixed: true,
        foot_drift_limit: config.simulation.foot_drift_limit,
        joint_damper_kd: config.controller.k_d,
    };
    let plant = build_plant(config.simulation.engine, &model, &q, &settings)?;
    let mut data = Data::new(&model);
    let controller = RnsController::new(&model, &mut data, config.controller.clone(), &config.task, &q, &v)?;
    let sole = controller.frames()[0];
    let floor_z = data.frame_pose[sole.index()].translation.z;
    let hand0 = data.frame_pose[controller.frames()[2].index()].translation.vector;
    let wall = WallGeometry {
        face_x: plant.wall_face_x(),
        thickness: w.thickness,
        center_yz: [hand0.y, hand0.z],
        size: w.size,
    };
    Ok(Setup { model, data, plant, controller, q, v, floor_z, wall })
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

/// The render settings and camera of a config.
pub fn render_settings(config: &SandboxConfig) -> (RenderSettings, Camera) {
    let r = &config.render;
    let settings = RenderSettings {
        width: r.width,
        height: r.height,
        msaa: r.msaa,
        shadows: r.shadows,
        ..RenderSettings::default()
    };
    let c = &r.camera;
    let camera = Camera {
        eye: Point3::new(c.eye[0] as f32, c.eye[1] as f32, c.eye[2] as f32),
        target: Point3::new(c.target[0] as f32, c.target[1] as f32, c.target[2] as f32),
        up: nalgebra::Vector3::z(),
        fov_y_deg: c.fov_deg as f32,
    };
    (settings, camera)
}

/// Runs the scenario of `config`, writing into `opts.out_dir`: `timeseries.csv`, `summary.json`,
/// `fig2.png`, `config_used.toml`, and with frames `frames/frame_NNNNN.png` and
/// `contact_sheet.png`. `cancel` is checked every control step.
pub fn run(config: &SandboxConfig, opts: &RunOptions, cancel: Option<&AtomicBool>) -> Result<RunSummary, RunError> {
    let started = Instant::now();
    let out = &opts.out_dir;
    std::fs::create_dir_all(out).map_err(|e| output_err(out, e))?;
    let config_path = out.join("config_used.toml");
    std::fs::write(&config_path, config.to_toml_string()).map_err(|e| output_err(&config_path, e))?;

    let Setup { model, mut data, mut plant, mut controller, mut q, mut v, floor_z, wall } = setup(config)?;
    let dt = config.simulation.dt;
    let steps = (config.simulation.duration / dt).round() as usize;

    let csv_path = out.join("timeseries.csv");
    let mut recorder = Recorder::new(
        Channels { joint_names: model.joint_names().to_vec() },
        (opts.write_csv && config.output.csv).then_some(csv_path.as_path()),
        config.output.log_every as usize,
    )
    .map_err(|e| output_err(&csv_path, e))?;
    recorder.reserve_duration(config.simulation.duration);

    let model = Arc::new(model);
    let fps = config.render.fps as f64;
    let frame_every = (1.0 / (fps * dt)).max(1.0);
    let pipeline = if opts.render_frames {
        let (render, camera) = render_settings(config);
        let settings = FramePipelineSettings {
            render,
            camera,
            frames_dir: out.join("frames"),
            wall,
            floor_z,
            keyframes: crate::frames::keyframe_indices(
                &config.render.contact_sheet_times,
                fps,
                (steps as f64 / frame_every + 1e-9).floor() as usize + 1,
            ),
        };
        Some(FramePipeline::start(Arc::clone(&model), settings).map_err(RunError::Render)?)
    } else {
        None
    };

    let progress = if opts.progress { ProgressBar::new(steps as u64) } else { ProgressBar::hidden() };
    progress.set_style(
        ProgressStyle::with_template("{spinner} simulating [{bar:40}] {pos}/{len} steps ({eta} left)")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let limits = model.joint_limits().to_vec();
    let margin = config.simulation.joint_limit_margin;
    let mut next_frame = 0usize;
    let mut result: Result<(), RunError> = Ok(());
    for step in 0..=steps {
        let t = step as f64 * dt;
        if cancel.is_some_and(|c| c.load(Ordering::Relaxed)) {
            result = Err(RunError::Cancelled);
            break;
        }
        plant.state(&mut q, &mut v);
        let push = plant.hand_push_force();
        let report = match controller.step(
            &model,
            &mut data,
            t,
            &MeasuredState { q: &q, v: &v, hand_push_force: [push, Vector3::zeros()] },
        ) {
            Ok(r) => r,
            Err(ControllerError::NonFiniteState { t, what }) => {
                result = Err(diverged(t, format!("{what} is not finite"), &mut recorder, opts, &csv_path));
                break;
            }
            Err(e) => {
                result = Err(e.into());
                break;
            }
        };
        let mut beyond = 0u32;
        let mut worst: Option<(usize, f64)> = None;
        for (j, &(lo, hi)) in limits.iter().enumerate() {
            let excess = (lo - q.joints[j]).max(q.joints[j] - hi);
            if excess > 0.0 {
                beyond += 1;
            }
            if excess > margin && worst.is_none_or(|(_, e)| excess > e) {
                worst = Some((j, excess));
            }
        }
        let feet = plant.foot_wrenches();
        let hand_force_ref = -report.hand_force_feedback[0];
        let sample = Sample {
            t,
            hand_position: report.hand_position[0].into(),
            hand_position_des: report.hand_position_desired[0].into(),
            hand_push_force: push.into(),
            hand_push_force_des: report.hand_push_force_desired[0].into(),
            hand_force_ref: hand_force_ref.into(),
            left_hand_position_error: report.hand_position_error[1].into(),
            com: report.com.into(),
            com_des: report.com_desired.into(),
            angular_momentum_com: report.angular_momentum_com.into(),
            momentum_rate_ref: report.momentum_rate_ref.into(),
            joint_positions: q.joints.as_slice(),
            joint_velocities: &v.as_slice()[6..],
            joint_torques: report.tau_ref.as_slice(),
            foot_wrench_right: feet[0].into(),
            foot_wrench_left: feet[1].into(),
            foot_drift: plant.foot_drift(),
            joint_limit_margin_violations: beyond,
        };
        if let Err(e) = recorder.push(&sample) {
            result = Err(output_err(&csv_path, e));
            break;
        }
        if let Some(p) = &pipeline {
            if (step as f64) >= next_frame as f64 * frame_every - 1e-9 {
                let state = FrameState {
                    t,
                    body_poses: data.body_pose.clone(),
                    hand: report.hand_position[0],
                    push_force: push.x,
                    com: report.com,
                    // `data.body_pose` is the FK of the state just read from Rapier.
                };
                next_frame += 1;
                if let Err(e) = p.send(state) {
                    result = Err(RunError::Render(e));
                    break;
                }
            }
        }
        if let Some((j, excess)) = worst {
            let name = &model.joint_names()[j];
            let quantity = format!(
                "joint {name} is {excess:.4} rad beyond its limit [{:.4}, {:.4}] (allowed margin simulation.joint_limit_margin = {margin} rad)",
                limits[j].0, limits[j].1
            );
            result = Err(diverged(t, quantity, &mut recorder, opts, &csv_path));
            break;
        }
        let tau = &report.tau_ref;
        if step < steps {
            if let Err(e) = plant.step(tau) {
                result = Err(match e {
                    PlantError::Diverged { t, quantity } => diverged(t, quantity, &mut recorder, opts, &csv_path),
                    other => RunError::Plant(other),
                });
                break;
            }
        }
        if step % 100 == 0 {
            progress.set_position(step as u64);
        }
    }
    progress.finish_and_clear();
    let frames = pipeline.map(|p| p.finish());
    result?;
    let sim_wall = started.elapsed().as_secs_f64();
    let record = recorder.finish(sim_wall).map_err(|e| output_err(&csv_path, e))?;
    if config.output.summary {
        let path = out.join("summary.json");
        record.summary.write_summary_json(&path).map_err(|e| output_err(&path, e))?;
    }
    if opts.write_plot && config.output.plot {
        let path = out.join("fig2.png");
        write_fig2(&path, &record.series).map_err(|e| output_err(&path, e))?;
    }
    if let Some(frames) = frames {
        let written = frames.map_err(RunError::Render)?;
        // No contact-sheet times: no sheet (an empty image is not a PNG anyone wants).
        if !written.keyframes.is_empty() {
            let path = out.join("contact_sheet.png");
            crate::frames::write_contact_sheet(&path, &written.keyframes).map_err(RunError::Frames)?;
        }
    }
    Ok(record.summary)
}

/// Flushes what was logged, and says where it is kept.
fn diverged(t: f64, quantity: String, recorder: &mut Recorder, opts: &RunOptions, csv: &Path) -> RunError {
    let kept = if opts.write_csv && recorder.flush().is_ok() {
        format!("The time series up to that instant is kept in {}.", csv.display())
    } else {
        "No time series was written.".to_string()
    };
    RunError::Diverged { t, quantity, kept }
}

/// Body poses of the scenario at the given simulated times (the closed loop without rendering),
/// for the visual regression tests and the contact sheet of the README.
pub fn poses_at(config: &SandboxConfig, times: &[f64]) -> Result<Vec<FrameState>, RunError> {
    let Setup { model, mut data, mut plant, mut controller, mut q, mut v, .. } = setup(config)?;
    let dt = config.simulation.dt;
    let last = times.iter().cloned().fold(0.0, f64::max);
    let steps = (last / dt).round() as usize;
    let mut out = Vec::with_capacity(times.len());
    for step in 0..=steps {
        let t = step as f64 * dt;
        plant.state(&mut q, &mut v);
        let push = plant.hand_push_force();
        let report = controller.step(
            &model,
            &mut data,
            t,
            &MeasuredState { q: &q, v: &v, hand_push_force: [push, Vector3::zeros()] },
        )?;
        for &want in times {
            if (want / dt).round() as usize == step {
                out.push(FrameState {
                    t,
                    body_poses: data.body_pose.clone(),
                    hand: report.hand_position[0],
                    push_force: push.x,
                    com: report.com,
                });
            }
        }
        if step < steps {
            plant.step(&report.tau_ref).map_err(|e| match e {
                PlantError::Diverged { t, quantity } => RunError::Diverged { t, quantity, kept: String::new() },
                other => RunError::Plant(other),
            })?;
        }
    }
    Ok(out)
}
