//! The sandbox configuration: one TOML file, typed, with the shipped values as defaults.
//!
//! Every section rejects unknown keys (with a did-you-mean hint) and every missing key takes the
//! shipped default, so a config file only needs the keys it changes. The defaults are written
//! once, in the shipped, commented `assets/sandbox.toml` ([`SHIPPED_CONFIG`], compiled in): the
//! loader merges it under the file and the overrides, and [`SandboxConfig::default`] is that file.
//!
//! Loading ([`load_config`], [`load_config_str`]) parses, applies `--set key.path=value`
//! overrides, deserialises and [validates](SandboxConfig::validate); every error names the file
//! (or the `--set` argument), the line and column, the key path, the value and what is allowed.

mod error;
mod ignored;
mod load;
mod perturbation;
pub mod robot;
mod suggest;
mod units;
mod validate;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

pub use error::{ConfigError, Location};
pub use ignored::ignored_settings;
pub use load::{load_config, load_config_checked, load_config_str, parse_set_arg, ModelCheck, SetArg, SHIPPED_CONFIG};
pub use perturbation::{FrictionConfig, LatencyConfig, ModelErrorConfig, PerturbationConfig, SensingConfig, MAX_SEED};
pub use robot::{LoadedProfile, Robot, RobotProfile};
pub use suggest::{did_you_mean, edit_distance};
pub use units::key_unit;

/// The whole configuration of one sandbox run. A key a config file leaves out takes the shipped
/// `assets/sandbox.toml`'s value ([`SHIPPED_CONFIG`], merged in by the loader), so that file is
/// where every default is written, and [`SandboxConfig::default`] is that file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SandboxConfig {
    /// The robot model and its initial posture.
    pub robot: RobotConfig,
    /// Gains of the RNS controller (paper eqs. 8, 9, 11, 12, 14).
    pub controller: rns_control::controller::Gains,
    /// The task timelines (CoM, hands, feet).
    pub task: rns_control::task::TaskSpec,
    /// The wall the right hand wipes.
    pub wall: WallConfig,
    /// Time stepping and the physics engine.
    pub simulation: SimulationConfig,
    /// What is written where.
    pub output: OutputConfig,
    /// Headless rendering of frames and the contact sheet.
    pub render: RenderConfig,
    /// Model error, sensing, latency and joint friction (all off by default).
    pub perturbation: PerturbationConfig,
    /// The feet: welded (the paper) or standing on a floor with friction.
    pub feet: FeetConfig,
    /// The feasibility report: what counts as physically possible.
    pub feasibility: FeasibilityConfig,
}

/// `[robot]`: the robot profile, its overrides, the rotor-inertia scale.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    /// The robot profile: the name of a shipped robot (`hoap2`, `g1`, `talos`: the folders of
    /// `assets/robots/`) or the path of a `robot.toml` (a relative one is resolved against the
    /// config file's folder). See [`robot`].
    pub profile: String,
    /// A URDF replacing the profile's (same joints and frames, other numbers: a perturbed copy,
    /// say); empty: the profile's. A relative path is resolved against the config file's folder.
    pub urdf: PathBuf,
    /// Factor applied to every joint armature (reflected rotor inertia) read from the URDF:
    /// 1 = as modelled, 0 = no rotor inertia. One scalar rather than a list of 20 values so that
    /// `sandbox sweep --vary robot.armature_scale=0,0.5,1` studies its effect.
    pub armature_scale: f64,
    /// Joints held at their posture angle and merged into their parent body, beside the
    /// profile's `locked_joints` (Pinocchio's reduced model; the posture's angle, else 0).
    pub locked_joints: Vec<String>,
    /// Joint angles at t = 0 overriding the profile's posture, rad, by joint name.
    pub initial_posture: BTreeMap<String, f64>,
    /// Effort limits `τ_max` overriding the URDF's `effort`, N·m, by joint name.
    pub effort_limits: BTreeMap<String, f64>,
    /// Speed limits overriding the URDF's `velocity`, rad/s, by joint name.
    pub velocity_limits: BTreeMap<String, f64>,
}

/// How the wall pushes back on the hand.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallModel {
    /// A virtual spring-damper on the hand frame origin along -x while it is past the face.
    Spring,
    /// A Rapier collider; the force comes from the contact solver.
    RapierContact,
}

/// Which plant simulates the robot (`simulation.engine`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Engine {
    /// One Rapier multibody, soles welded by impulse joints (`rns_plant::RapierPlant`).
    Rapier,
    /// `rns-control`'s own dynamics with ideal welds, no physics engine (`rns_plant::ExactPlant`):
    /// fast, for sweeps and Monte Carlo; welded feet and the spring wall only.
    Exact,
}

/// `[wall]`: the wall plane `x = x_hand(0) + offset` in front of the robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallConfig {
    /// Wall face position beyond the right hand's x at t = 0, m (0 = touching).
    pub offset: f64,
    /// Spring stiffness of the `spring` model, N/m.
    pub stiffness: f64,
    /// Damping of the `spring` model, N·s/m.
    pub damping: f64,
    /// Contact model.
    pub model: WallModel,
    /// Wall thickness along x, m (collider and rendering).
    pub thickness: f64,
    /// Wall extent `[width along y, height along z]`, m, centred on the hand at t = 0.
    pub size: [f64; 2],
    /// Coulomb friction coefficient μ between the hand and the wall (0 = frictionless, the
    /// paper's wall). Both wall models: the spring wall's stiction model
    /// (`rns_plant::friction_update`), Rapier's contact friction (docs/friction.md).
    pub friction: f64,
    /// Stiffness of the spring wall's stiction spring (the hand to its anchor on the wall), N/m.
    pub friction_stiffness: f64,
    /// Damping of the stiction spring, N·s/m.
    pub friction_damping: f64,
}

/// `[simulation]`: time stepping and the plant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationConfig {
    /// Control and physics step, s.
    pub dt: f64,
    /// Simulated time, s.
    pub duration: f64,
    /// Physics substeps per control step.
    pub substeps: u32,
    /// Rapier solver iterations per substep.
    pub solver_iterations: u32,
    /// Gravity magnitude along -z, m/s².
    pub gravity: f64,
    /// A run fails when a foot moves farther than this from its initial position, m.
    pub foot_drift_limit: f64,
    /// A joint past its limit counts as a violation; one past it by more than this stops the
    /// run, rad.
    pub joint_limit_margin: f64,
    /// What the actuators do with a torque beyond its effort limit.
    pub torque_limits: TorqueLimits,
    /// The robot stands under its t = 0 holding torque this long before t = 0, s.
    pub settle_time: f64,
    /// The plant: `rapier` or `exact`.
    pub engine: Engine,
}

/// `simulation.torque_limits`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TorqueLimits {
    /// Apply the commanded torque; the feasibility report flags a torque beyond its limit.
    Monitor,
    /// Apply `clamp(τ, ±τ_max)` and count the saturated steps.
    Saturate,
}

/// `feet.model`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FeetModel {
    /// Both soles welded to the ground (the paper).
    Welded,
    /// Box soles standing on a static floor with friction.
    Contact,
}

/// `[feet]`: how the soles meet the ground.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeetConfig {
    /// Welded or standing on the floor.
    pub model: FeetModel,
    /// Coulomb friction coefficient μ between the soles and the floor.
    pub friction: f64,
    /// Right sole polygon override, `[x, y]` vertices in the sole frame, m; empty: the URDF's.
    pub right_sole: Vec<[f64; 2]>,
    /// Left sole polygon override; empty: the URDF's.
    pub left_sole: Vec<[f64; 2]>,
    /// Contact feet: a run stops when a sole turns more than this from its initial orientation, rad.
    pub tilt_limit: f64,
    /// Contact feet: natural frequency of Rapier's contact softness against the floor, Hz.
    pub contact_frequency: f64,
    /// Contact feet: damping ratio of that softness.
    pub contact_damping_ratio: f64,
}

/// `[feasibility]`: the thresholds of the feasibility report.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeasibilityConfig {
    /// An infeasible run exits with status 1 (also `--strict`).
    pub strict: bool,
    /// The CoP must stay at least this far inside each sole polygon, m.
    pub cop_margin: f64,
    /// Each sole must press on the floor with more than this, N.
    pub min_normal_force: f64,
    /// Count the torsional friction use in the verdict.
    pub torsional_friction: bool,
}

/// `[output]`: which files a run writes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputConfig {
    /// Output folder, relative to the current directory.
    pub dir: PathBuf,
    /// Write the time-series CSV log.
    pub csv: bool,
    /// Write `summary.json`.
    pub summary: bool,
    /// Write the Fig. 2 style plot `fig2.png`.
    pub plot: bool,
    /// Render `frames/` and `contact_sheet.png`.
    pub frames: bool,
    /// Log one CSV row every this many control steps.
    pub log_every: u32,
    /// Rerun recording of the run (`.rrd`), relative to `dir`; empty: none. Needs the `rerun`
    /// cargo feature.
    pub rerun: String,
    /// Write `preview.gif`, a small animation of the frames, with them.
    pub preview: bool,
    /// Write `wipe.mp4` (H.264) of the frames with ffmpeg: see [`VideoMode`].
    pub video: VideoMode,
}

impl OutputConfig {
    /// The Rerun recording's path (`output.rerun` inside `output.dir`; an absolute path stays
    /// as it is), or `None` when no recording is asked for.
    pub fn rerun_path(&self) -> Option<PathBuf> {
        (!self.rerun.is_empty()).then(|| self.dir.join(&self.rerun))
    }
}

/// `output.video`: whether a rendering run also writes `wipe.mp4` through `ffmpeg`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum VideoMode {
    /// When `ffmpeg` is on the PATH; otherwise one line says how to get it.
    Auto,
    /// Never.
    Off,
    /// Always: a rendering run without `ffmpeg` on the PATH is refused before it starts.
    Mp4,
}

/// `[render]`: headless wgpu rendering.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderConfig {
    /// Frame width, px.
    pub width: u32,
    /// Frame height, px.
    pub height: u32,
    /// Frames per simulated second.
    pub fps: u32,
    /// Multisample count (1 or 4), used as given (never "the adapter's maximum").
    pub msaa: u32,
    /// FXAA post-process antialiasing.
    pub fxaa: bool,
    /// Shadow mapping on or off.
    pub shadows: bool,
    /// Side of the square shadow map, px.
    pub shadow_map_size: u32,
    /// Simulated times shown in `contact_sheet.png`, s; each inside `[0, duration]` (checked
    /// only when `output.frames` is on). Empty: nine times evenly over the run
    /// ([`RenderConfig::contact_sheet_times_of_run`]).
    pub contact_sheet_times: Vec<f64>,
    /// The camera.
    pub camera: CameraConfig,
}

impl RenderConfig {
    /// The contact sheet's times for a run of `duration` seconds: `contact_sheet_times`, or, when
    /// it is empty, nine times evenly from 0 to `duration` (`k · duration / 8`, so the shipped
    /// 12 s run shows 0, 1.5, …, 12 s and a shorter run its own span).
    pub fn contact_sheet_times_of_run(&self, duration: f64) -> Vec<f64> {
        if self.contact_sheet_times.is_empty() {
            (0..9).map(|k| f64::from(k) * duration / 8.0).collect()
        } else {
            self.contact_sheet_times.clone()
        }
    }
}

/// `[render.camera]`: a perspective camera looking at `target`, z up.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraConfig {
    /// Eye position, world frame, m.
    pub eye: [f64; 3],
    /// Point looked at, world frame, m.
    pub target: [f64; 3],
    /// Vertical field of view, degrees.
    pub fov_deg: f64,
}

impl Default for SandboxConfig {
    /// The shipped `assets/sandbox.toml` (as compiled in), its `robot.urdf` as written there.
    fn default() -> Self {
        static SHIPPED: std::sync::OnceLock<SandboxConfig> = std::sync::OnceLock::new();
        SHIPPED
            .get_or_init(|| {
                load_config_str(SHIPPED_CONFIG, "assets/sandbox.toml", &[])
                    .unwrap_or_else(|e| panic!("the shipped assets/sandbox.toml is a valid config: {e}"))
            })
            .clone()
    }
}

impl RenderConfig {
    /// What the renderer needs of this section: its settings and the camera.
    pub fn renderer_settings(&self) -> (rns_render::RenderSettings, rns_render::Camera) {
        let settings = rns_render::RenderSettings {
            width: self.width,
            height: self.height,
            msaa: self.msaa,
            fxaa: self.fxaa,
            shadows: self.shadows,
            shadow_map_size: self.shadow_map_size,
        };
        let c = &self.camera;
        let camera = rns_render::Camera {
            eye: nalgebra::Point3::new(c.eye[0] as f32, c.eye[1] as f32, c.eye[2] as f32),
            target: nalgebra::Point3::new(c.target[0] as f32, c.target[1] as f32, c.target[2] as f32),
            up: nalgebra::Vector3::z(),
            fov_y_deg: c.fov_deg as f32,
        };
        (settings, camera)
    }
}

impl SandboxConfig {
    /// The config as TOML, every key written out, so that loading it gives back exactly this
    /// config (floats are written in shortest round-trip form). Written as `config_used.toml`
    /// beside the outputs of a run.
    pub fn to_toml_string(&self) -> String {
        let body = toml::to_string(self).unwrap_or_else(|e| {
            // Only non-finite floats or non-UTF-8 paths can fail; a validated config has neither.
            format!("# could not serialise the config: {e}\n")
        });
        format!(
            "# The configuration this run actually used (defaults and --set overrides applied).\n\
             # Reproduce the run with: sandbox --config <this file>\n\n{body}"
        )
    }

    /// Resolve a relative `robot.urdf` and a relative profile path against `base_dir` (the
    /// config file's folder) and make them absolute, so that `config_used.toml`, written
    /// elsewhere, still finds the model. A profile given by name stays a name.
    pub fn resolve_paths(&mut self, base_dir: &Path) {
        if !self.robot.urdf.as_os_str().is_empty() && self.robot.urdf.is_relative() {
            let joined = base_dir.join(&self.robot.urdf);
            self.robot.urdf = std::path::absolute(&joined).unwrap_or(joined);
        }
        if robot::is_path(&self.robot.profile) && Path::new(&self.robot.profile).is_relative() {
            let joined = base_dir.join(&self.robot.profile);
            let abs = std::path::absolute(&joined).unwrap_or(joined);
            self.robot.profile = abs.display().to_string();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/sandbox.toml")
    }

    /// Every key the config has is written in the shipped file (which is where its default
    /// lives): the serialised default config names no key the file lacks.
    #[test]
    fn the_shipped_file_writes_every_key() {
        fn keys(prefix: &str, value: &toml::Value, out: &mut Vec<String>) {
            if let toml::Value::Table(t) = value {
                for (k, v) in t {
                    let path = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                    out.push(path.clone());
                    keys(&path, v, out);
                }
            }
        }
        let mut written = Vec::new();
        keys("", &toml::Value::Table(SHIPPED_CONFIG.parse().unwrap()), &mut written);
        let mut all = Vec::new();
        keys("", &toml::Value::try_from(SandboxConfig::default()).unwrap(), &mut all);
        let missing: Vec<&String> = all.iter().filter(|k| !written.contains(k)).collect();
        assert!(missing.is_empty(), "assets/sandbox.toml does not write {missing:?}");
        assert!(all.len() > 100, "{} keys", all.len());
    }

    /// A file gives what it names; everything else is the shipped default, and a table or an
    /// array the file gives replaces the default whole (a map of joint limits is the file's own).
    #[test]
    fn a_file_overrides_only_what_it_names() {
        let d = SandboxConfig::default();
        assert_eq!(load_config_str("", "<empty>", &[]).unwrap(), d);
        let c = load_config_str(
            "[wall]\nstiffness = 2000.0\n[robot.effort_limits]\nRLEG4 = 12.0\n\
             [task.com]\ny = [{ start = 0.0, end = 1.0, to = 0.01 }]\n",
            "<text>",
            &[],
        )
        .unwrap();
        let mut expected = d.clone();
        expected.wall.stiffness = 2000.0;
        expected.robot.effort_limits.insert("RLEG4".to_string(), 12.0);
        expected.task.com.y = c.task.com.y.clone();
        assert_eq!(c, expected);
        assert_eq!(c.task.com.y.len(), 1, "the array replaces the shipped one");
        assert_ne!(d.task.com.y, c.task.com.y);
        // The defaults are the shipped file's values, not a second copy in code.
        assert_eq!(d.wall.stiffness, 1000.0);
        assert_eq!(d.render.width, 640);
        assert!(d.robot.effort_limits.is_empty());
    }

    /// `rns_control::controller::ControllerSections` (what the Python bindings read a config's
    /// `[controller]` and `[task]` with) gives the gains and the task the sandbox runs: for the
    /// shipped file and every shipped scenario, the frames it leaves empty filled from the robot
    /// profile as the sandbox fills them.
    #[test]
    fn the_controller_sections_read_alone_are_the_sandboxs() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets");
        let mut files = vec![root.join("sandbox.toml")];
        for e in std::fs::read_dir(root.join("scenarios")).unwrap() {
            files.push(e.unwrap().path());
        }
        assert!(files.len() >= 4, "{files:?}");
        for f in files {
            let c = load_config(&f, &[]).unwrap();
            let text = std::fs::read_to_string(&f).unwrap();
            let mut s = rns_control::controller::ControllerSections::from_toml_str(&text, &f.display().to_string())
                .unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(s.gains, c.controller, "{}", f.display());
            let robot = Robot::load(&c).unwrap();
            let task = robot.task(&c.task);
            s.fill_frames([&robot.feet[0], &robot.feet[1]], [&robot.hands[0], &robot.hands[1]]);
            assert_eq!(s.task, task, "{}", f.display());
        }
    }

    #[test]
    fn the_shipped_file_runs_the_hoap2_profile() {
        let c = load_config(&shipped(), &[]).unwrap();
        assert_eq!(c.robot.profile, "hoap2");
        let robot = Robot::load(&c).unwrap();
        assert!(robot.model.source().ends_with("assets/hoap2.urdf"), "{}", robot.model.source());
        assert_eq!(robot.name(), "HOAP-2");
        assert_eq!(robot.feet, ["RLEGEE", "LLEGEE"]);
        assert_eq!(robot.hands, ["RARMEE", "LARMEE"]);
    }

    /// `config_used.toml` lands in the output folder, so its paths must not depend on where the
    /// original config was.
    #[test]
    fn paths_are_absolute_after_loading_a_relative_config() {
        let dir = std::env::temp_dir().join(format!("rns-config-paths-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let profile = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/robots/hoap2/robot.toml");
        let text = std::fs::read_to_string(&profile).unwrap().replace(
            "urdf = \"../../hoap2.urdf\"",
            &format!("urdf = {:?}", shipped().parent().unwrap().join("hoap2.urdf")),
        );
        std::fs::write(dir.join("robot.toml"), text).unwrap();
        std::fs::write(dir.join("run.toml"), "[robot]\nprofile = \"robot.toml\"\nurdf = \"../hoap2-copy.urdf\"\n")
            .unwrap();
        std::fs::copy(shipped().parent().unwrap().join("hoap2.urdf"), dir.parent().unwrap().join("hoap2-copy.urdf"))
            .unwrap();
        let c = load_config(&dir.join("run.toml"), &[]).unwrap();
        assert!(Path::new(&c.robot.profile).is_absolute(), "{}", c.robot.profile);
        assert!(c.robot.urdf.is_absolute() && c.robot.urdf.is_file(), "{}", c.robot.urdf.display());
        let again = load_config_str(&c.to_toml_string(), "config_used.toml", &[]).unwrap();
        assert_eq!(again, c);
        assert_eq!(Robot::load(&again).unwrap().model.source(), c.robot.urdf.display().to_string());
        std::fs::remove_dir_all(&dir).ok();
        std::fs::remove_file(dir.parent().unwrap().join("hoap2-copy.urdf")).ok();
    }

    #[test]
    fn the_initial_posture_is_the_profiles_with_the_configs_overrides() {
        let c = load_config_str("[robot.initial_posture]\nRARM1 = 0.5\n", "<text>", &[]).unwrap();
        let robot = Robot::load(&c).unwrap();
        let q = &robot.initial_angles;
        let j = |n: &str| robot.model.joint_index(n).unwrap().index();
        assert_eq!(q[j("RLEG4")], 1.047198, "RLEG4 knee, the profile's");
        assert_eq!(q[j("LARM1")], 1.745329, "LARM1, the profile's");
        assert_eq!(q[j("RARM1")], 0.5, "the config's override");
        let e = Robot::load(&load_config_str("[robot.initial_posture]\nRARM9 = 0.5\n", "<text>", &[]).unwrap())
            .unwrap_err();
        assert!(e.to_string().contains("robot.initial_posture.RARM9") && e.to_string().contains("RARM1"), "{e}");
    }
}
