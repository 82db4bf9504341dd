//! Robot profiles: a robot as data (`assets/robots/<name>/robot.toml`), and the [`Robot`] a run
//! drives, resolved from the profile and the config's `[robot]` overrides.
//!
//! A profile names the URDF (and optionally an SRDF whose `group_state` is the reference
//! posture, as example-robot-data ships for Talos), the reference posture as a map from joint
//! name to angle, the two feet and the two hands (an existing frame, or a frame added on a link
//! at a fixed offset, as TSID and Pinocchio's `addFrame` do for robots without sole links), the
//! sole polygons (or the URDF's sole collision boxes), limb groups for plots and reports, locked
//! joints, armature and actuator-limit overrides. Nothing in the sandbox hard-codes a joint
//! count, a frame name or a limb layout: they all come from here. Reference: `docs/robots.md`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use rns_control::{Configuration, LoadOptions, Model};
use serde::{Deserialize, Serialize};

use super::{did_you_mean, ConfigError, SandboxConfig};

/// The profile `robot.profile` names when it is a bare name: `assets/robots/<name>/robot.toml`.
pub const PROFILE_FILE: &str = "robot.toml";

/// The shipped robots folder of the source tree this binary was built from.
const COMPILED_ROBOTS_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots");

/// `assets/robots/robot.toml`-style file: one robot, as data.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotProfile {
    /// The robot's name in titles and reports (`HOAP-2`, `Unitree G1`).
    pub name: String,
    /// The URDF, relative to the profile's folder.
    pub urdf: PathBuf,
    /// An SRDF, relative to the profile's folder, whose `group_state` [`Self::srdf_posture`] is
    /// the reference posture (the `posture` map overrides it joint by joint).
    #[serde(default)]
    pub srdf: Option<PathBuf>,
    /// The name of the SRDF's `group_state` (Talos: `half_sitting`).
    #[serde(default)]
    pub srdf_posture: Option<String>,
    /// Reference posture: joint name → angle (rad, or m for a prismatic joint). Joints named
    /// neither here nor in the SRDF's posture are at 0.
    #[serde(default)]
    pub posture: BTreeMap<String, f64>,
    /// Joints held at their posture angle and merged into their parent body (Pinocchio's reduced
    /// model). Mimic joints are locked as well, unless `lock_mimic_joints = false`.
    #[serde(default)]
    pub locked_joints: Vec<String>,
    /// Lock every `<mimic>` joint (the loader's default; said in a note).
    #[serde(default = "yes")]
    pub lock_mimic_joints: bool,
    /// Armature (reflected rotor inertia) per joint, kg·m², overriding the URDF's.
    #[serde(default)]
    pub armature: BTreeMap<String, f64>,
    /// Effort limits overriding the URDF's, N·m, by joint name.
    #[serde(default)]
    pub effort_limits: BTreeMap<String, f64>,
    /// Speed limits overriding the URDF's, rad/s, by joint name.
    #[serde(default)]
    pub velocity_limits: BTreeMap<String, f64>,
    /// The two soles: `[feet.right]`, `[feet.left]`.
    pub feet: Sides,
    /// The two hands: `[hands.right]` (the wiping hand), `[hands.left]` (the free hand).
    pub hands: Sides,
    /// Limb groups, in the order plots show them (`[[limbs]]`): each a name and its joints.
    pub limbs: Vec<Limb>,
}

fn yes() -> bool {
    true
}

/// The right and the left end link of a pair (feet or hands).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sides {
    /// The right one.
    pub right: EndLink,
    /// The left one.
    pub left: EndLink,
}

/// A foot or a hand: the frame the controller drives.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EndLink {
    /// The frame's name: a URDF link, or the name of the frame added on `link`.
    pub frame: String,
    /// Add `frame` on this URDF link at `origin`, `rpy` (for a URDF without a sole or hand link).
    #[serde(default)]
    pub link: Option<String>,
    /// Position of the added frame in `link`'s frame, m.
    #[serde(default)]
    pub origin: [f64; 3],
    /// Orientation of the added frame in `link`'s frame (URDF roll-pitch-yaw), rad.
    #[serde(default)]
    pub rpy: [f64; 3],
    /// Feet only: the sole polygon, `[x, y]` vertices in the sole frame, m, in order around it;
    /// empty: the footprint of the sole link's URDF collision box.
    #[serde(default)]
    pub polygon: Vec<[f64; 2]>,
    /// Hands only: radius of the ball on the hand that touches the wall of
    /// `wall.model = "rapier-contact"`, m, its front point at the hand frame. Needed by that wall
    /// model on the wiping hand (`[hands.right]`).
    #[serde(default)]
    pub contact_radius: Option<f64>,
}

/// A limb group: a name for plots and reports, and its joints.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limb {
    /// Shown in panel titles (`Right leg`).
    pub name: String,
    /// Joint names, in the order shown.
    pub joints: Vec<String>,
}

/// Why a profile cannot be used; every message names the profile file and the key.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct ProfileError(pub String);

/// A profile's file, read and parsed, with its folder.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedProfile {
    /// The profile file.
    pub path: PathBuf,
    /// Its content.
    pub profile: RobotProfile,
}

/// Where `robot.profile` points: a bare name is `assets/robots/<name>/robot.toml` of the current
/// folder, else of the source tree this binary was built from; anything with a `/` or ending in
/// `.toml` is a path (a relative one is resolved against the config file's folder by
/// [`SandboxConfig::resolve_paths`]).
pub fn profile_path(profile: &str) -> PathBuf {
    if is_path(profile) {
        return PathBuf::from(profile);
    }
    let local = Path::new("assets/robots").join(profile).join(PROFILE_FILE);
    let path = if local.is_file() { local } else { Path::new(COMPILED_ROBOTS_DIR).join(profile).join(PROFILE_FILE) };
    std::fs::canonicalize(&path).unwrap_or(path)
}

/// True when `robot.profile` is a path rather than the name of a shipped robot.
pub fn is_path(profile: &str) -> bool {
    profile.contains('/') || profile.contains('\\') || profile.ends_with(".toml")
}

/// The names of the shipped robots (folders of `assets/robots` with a `robot.toml`).
pub fn shipped_profiles() -> Vec<String> {
    let dir =
        if Path::new("assets/robots").is_dir() { PathBuf::from("assets/robots") } else { COMPILED_ROBOTS_DIR.into() };
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| e.path().join(PROFILE_FILE).is_file())
        .filter_map(|e| e.file_name().into_string().ok())
        .collect();
    names.sort();
    names
}

impl LoadedProfile {
    /// Reads and parses the profile `robot.profile` names.
    pub fn load(profile: &str) -> Result<Self, ProfileError> {
        let path = profile_path(profile);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            let known = if is_path(profile) {
                String::new()
            } else {
                format!("; shipped robots: {}", shipped_profiles().join(", "))
            };
            ProfileError(format!("cannot read the robot profile {}: {e}{known}", path.display()))
        })?;
        Self::parse(&text, &path)
    }

    /// Parses a profile's text; `path` is where it is (relative paths inside resolve against its
    /// folder) and names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self, ProfileError> {
        let profile: RobotProfile = toml::from_str(text).map_err(|e| {
            let at = e.span().map(|s| line_col(text, s.start)).unwrap_or_default();
            ProfileError(format!("{}{at}: {}", path.display(), e.message().trim_end()))
        })?;
        Ok(Self { path: path.to_path_buf(), profile })
    }

    fn dir(&self) -> &Path {
        self.path.parent().unwrap_or(Path::new(""))
    }

    /// The profile's URDF, resolved against its folder (canonical when it exists).
    pub fn urdf(&self) -> PathBuf {
        let joined = self.dir().join(&self.profile.urdf);
        std::fs::canonicalize(&joined).unwrap_or_else(|_| std::path::absolute(&joined).unwrap_or(joined))
    }

    fn err(&self, key: &str, reason: impl std::fmt::Display) -> ProfileError {
        ProfileError(format!("{}: {key} {reason}", self.path.display()))
    }

    /// The reference posture: the SRDF's `group_state`, then the `posture` map over it.
    pub fn posture(&self) -> Result<BTreeMap<String, f64>, ProfileError> {
        let p = &self.profile;
        let mut posture = BTreeMap::new();
        match (&p.srdf, &p.srdf_posture) {
            (None, None) => {}
            (Some(srdf), Some(state)) => {
                let file = self.dir().join(srdf);
                let text = std::fs::read_to_string(&file).map_err(|e| {
                    self.err("srdf", format!("= \"{}\": cannot read {}: {e}", srdf.display(), file.display()))
                })?;
                posture = srdf_group_state(&text, state)
                    .map_err(|m| self.err("srdf_posture", format!("= \"{state}\": {}: {m}", file.display())))?;
            }
            (Some(_), None) => {
                return Err(self.err("srdf", "is given without srdf_posture; name the SRDF's group_state to use"))
            }
            (None, Some(_)) => return Err(self.err("srdf_posture", "is given without srdf; name the SRDF file")),
        }
        posture.extend(p.posture.iter().map(|(k, v)| (k.clone(), *v)));
        Ok(posture)
    }
}

/// `:line:column` of byte `offset` in `text` (1-based).
fn line_col(text: &str, offset: usize) -> String {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    format!(":{line}:{col}")
}

/// The joint values of the SRDF's `<group_state name="...">` (the `root_joint` of a floating
/// base, which has 7 values, is left out: the sandbox places the base itself).
pub fn srdf_group_state(text: &str, state: &str) -> Result<BTreeMap<String, f64>, String> {
    let doc = roxmltree::Document::parse(text).map_err(|e| format!("not valid XML: {e}"))?;
    let mut names = Vec::new();
    for gs in doc.descendants().filter(|n| n.has_tag_name("group_state")) {
        let name = gs.attribute("name").unwrap_or_default();
        if name != state {
            names.push(name.to_string());
            continue;
        }
        let mut out = BTreeMap::new();
        for j in gs.children().filter(|n| n.has_tag_name("joint")) {
            let joint = j.attribute("name").unwrap_or_default();
            let value = j.attribute("value").unwrap_or_default();
            let values: Vec<&str> = value.split_whitespace().collect();
            if values.len() != 1 {
                // The free-flyer root (7 values) or a multi-DOF joint: not a joint angle.
                continue;
            }
            let v: f64 = values[0].parse().map_err(|_| {
                let line = doc.text_pos_at(j.range().start).row;
                format!("line {line}: joint `{joint}` has value \"{value}\", which is not a number")
            })?;
            out.insert(joint.to_string(), v);
        }
        return Ok(out);
    }
    Err(format!("has no group_state of that name; it has: {}", names.join(", ")))
}

/// A profile resolved against its URDF and the config's `[robot]` overrides: the model a run
/// drives and every robot fact the sandbox needs.
#[derive(Clone, Debug)]
pub struct Robot {
    /// The profile as read.
    pub profile: LoadedProfile,
    /// The model: the URDF with the locked joints merged, the added foot and hand frames and the
    /// armature overrides (not yet scaled by `robot.armature_scale`).
    pub model: Model,
    /// The initial joint angles in DOF order: profile posture, then `robot.initial_posture`.
    pub initial_angles: Vec<f64>,
    /// Feet frames, right then left.
    pub feet: [String; 2],
    /// Hand frames: the wiping (right) hand, then the free (left) hand.
    pub hands: [String; 2],
    /// Sole polygons the profile gives (empty: the URDF's collision box), right then left.
    pub sole_polygons: [Vec<[f64; 2]>; 2],
    /// Radius of the wiping hand's contact ball (`hands.right.contact_radius`), m.
    pub hand_contact_radius: Option<f64>,
    /// Limb groups as DOF indices; joints in no group of the profile are gathered in a last
    /// group named "Other".
    pub limbs: Vec<(String, Vec<usize>)>,
    /// Effort limit overrides: the profile's, then the config's.
    pub effort_limits: BTreeMap<String, f64>,
    /// Speed limit overrides: the profile's, then the config's.
    pub velocity_limits: BTreeMap<String, f64>,
}

impl Robot {
    /// Loads the profile of `config.robot.profile`, its URDF (or `robot.urdf` when set) and
    /// checks every name the profile and the config give against the model.
    pub fn load(config: &SandboxConfig) -> Result<Self, ConfigError> {
        let r = &config.robot;
        let profile =
            LoadedProfile::load(&r.profile).map_err(|e| ConfigError::Profile { message: e.0, location: None })?;
        Self::from_profile(profile, config)
    }

    /// [`Self::load`] with the profile already read.
    pub fn from_profile(profile: LoadedProfile, config: &SandboxConfig) -> Result<Self, ConfigError> {
        let perr = |e: ProfileError| ConfigError::Profile { message: e.0, location: None };
        let r = &config.robot;
        let p = &profile.profile;
        let posture = profile.posture().map_err(perr)?;
        let urdf = if r.urdf.as_os_str().is_empty() { profile.urdf() } else { r.urdf.clone() };
        if !urdf.is_file() {
            return Err(if r.urdf.as_os_str().is_empty() {
                perr(profile.err("urdf", format!("= \"{}\": {} does not exist", p.urdf.display(), urdf.display())))
            } else {
                ConfigError::invalid(
                    "robot.urdf",
                    format!("\"{}\"", urdf.display()),
                    "does not exist or is not a file (a relative path is resolved against the config file's folder)",
                )
            });
        }
        let mut locked_joints = p.locked_joints.clone();
        locked_joints.extend(r.locked_joints.iter().filter(|j| !p.locked_joints.contains(j)).cloned());
        let options =
            LoadOptions { locked_joints, reference_angles: posture.clone(), lock_mimic_joints: p.lock_mimic_joints };
        let model = Model::from_urdf_file_with(&urdf, &options).map_err(|e| match e {
            // The loader's words, under the profile's key.
            rns_control::ModelError::ReferenceAngle { joint, value, problem, .. } => {
                let from = if p.posture.contains_key(&joint) { "" } else { " (from the SRDF's group_state)" };
                perr(profile.err(&format!("posture.{joint}"), format!("= {value}{from}: {problem}")))
            }
            rns_control::ModelError::LockedJoint { joint, problem, .. } if r.locked_joints.contains(&joint) => {
                ConfigError::invalid("robot.locked_joints", format!("[.., \"{joint}\", ..]"), problem)
            }
            rns_control::ModelError::LockedJoint { joint, problem, .. } => {
                perr(profile.err("locked_joints", format!("has \"{joint}\": {problem}")))
            }
            other => ConfigError::Model { message: other.to_string(), location: None },
        })?;
        Self::assemble(profile, config, model)
    }

    /// The robot of `profile` and `config` on a model already loaded (with the profile's locked
    /// joints): adds the profile's frames and armature, checks every name.
    pub fn assemble(profile: LoadedProfile, config: &SandboxConfig, mut model: Model) -> Result<Self, ConfigError> {
        let perr = |e: ProfileError| ConfigError::Profile { message: e.0, location: None };
        let r = &config.robot;
        let p = &profile.profile;
        let mut posture = profile.posture().map_err(perr)?;
        let joint_names = model.joint_names().to_vec();
        let source = model.source().to_string();
        let unknown_joint = |key: String, joint: &str, value: String| {
            let hint = match did_you_mean(joint, joint_names.iter().map(String::as_str)) {
                Some(s) => format!("did you mean `{s}`? "),
                None => String::new(),
            };
            (key, value, format!("names no movable joint of {source}; {hint}joints: {}", joint_names.join(", ")))
        };
        let locked_names: Vec<String> = model.locked_joints().iter().map(|(n, _)| n.clone()).collect();
        let locked: BTreeSet<&str> = locked_names.iter().map(String::as_str).collect();
        // The profile's own names.
        for (table, map) in [
            ("posture", &p.posture),
            ("armature", &p.armature),
            ("effort_limits", &p.effort_limits),
            ("velocity_limits", &p.velocity_limits),
        ] {
            for (joint, v) in map {
                if model.joint_index(joint).is_none() && !(table == "posture" && locked.contains(joint.as_str())) {
                    let (k, v, why) = unknown_joint(format!("{table}.{joint}"), joint, v.to_string());
                    return Err(perr(profile.err(&k, format!("= {v} {why}"))));
                }
            }
        }
        if p.srdf.is_some() {
            // An SRDF posture may name joints the reduced model locked (grippers): drop those.
            posture.retain(|j, _| model.joint_index(j).is_some() || locked.contains(j.as_str()));
        }
        for (key, map, unit) in
            [("effort_limits", &p.effort_limits, "N·m"), ("velocity_limits", &p.velocity_limits, "rad/s")]
        {
            if let Some((j, v)) = map.iter().find(|(_, v)| !(v.is_finite() && **v > 0.0)) {
                return Err(perr(
                    profile.err(&format!("{key}.{j}"), format!("= {v} is not positive; a limit must be > 0 {unit}")),
                ));
            }
        }
        if !p.armature.is_empty() {
            let mut a = model.armature().to_vec();
            for (joint, &v) in &p.armature {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(perr(profile.err(
                        &format!("armature.{joint}"),
                        format!("= {v} is not allowed; armature must be ≥ 0 kg·m²"),
                    )));
                }
                a[model.joint_index(joint).expect("checked above").index()] = v;
            }
            model.set_armature(&a).map_err(|e| ConfigError::Model { message: e.to_string(), location: None })?;
        }
        // Frames added on links, then every end-link frame must exist.
        let sides = [
            ("feet.right", &p.feet.right),
            ("feet.left", &p.feet.left),
            ("hands.right", &p.hands.right),
            ("hands.left", &p.hands.left),
        ];
        for (key, end) in sides {
            if let Some(link) = &end.link {
                let parent = model.frame_id(link).ok_or_else(|| {
                    perr(profile.err(
                        &format!("{key}.link"),
                        format!("= \"{link}\" is not a link of {source}{}", frame_hint(&model, link)),
                    ))
                })?;
                let [x, y, z] = end.origin;
                let [ro, pi, ya] = end.rpy;
                if end.origin.iter().chain(&end.rpy).any(|v| !v.is_finite()) {
                    return Err(perr(profile.err(&format!("{key}.origin"), "must be finite")));
                }
                let placement =
                    Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_euler_angles(ro, pi, ya));
                model
                    .add_frame(&end.frame, parent, placement)
                    .map_err(|e| perr(profile.err(&format!("{key}.frame"), format!("= \"{}\": {e}", end.frame))))?;
            } else if model.frame_id(&end.frame).is_none() {
                return Err(perr(profile.err(
                    &format!("{key}.frame"),
                    format!(
                        "= \"{}\" is not a frame of {source}{} (or give `link` to add it)",
                        end.frame,
                        frame_hint(&model, &end.frame)
                    ),
                )));
            }
        }
        for (key, end) in [("hands.right", &p.hands.right), ("hands.left", &p.hands.left)] {
            if !end.polygon.is_empty() {
                return Err(perr(profile.err(&format!("{key}.polygon"), "is for feet only")));
            }
            if let Some(r) = end.contact_radius.filter(|r| !(r.is_finite() && *r > 0.0)) {
                return Err(perr(profile.err(&format!("{key}.contact_radius"), format!("= {r} must be > 0 m"))));
            }
        }
        for (key, end) in [("feet.right", &p.feet.right), ("feet.left", &p.feet.left)] {
            if end.contact_radius.is_some() {
                return Err(perr(profile.err(&format!("{key}.contact_radius"), "is for hands only")));
            }
        }
        if config.wall.model == super::WallModel::RapierContact && p.hands.right.contact_radius.is_none() {
            return Err(perr(profile.err(
                "hands.right.contact_radius",
                "is missing, and wall.model = \"rapier-contact\" needs it: the radius of the ball on the \
                 wiping hand that touches the wall, m, its front point at the hand frame",
            )));
        }
        // Every sole has a polygon: the profile's, else its URDF collision box.
        for (key, end) in [("feet.right", &p.feet.right), ("feet.left", &p.feet.left)] {
            let polygon = if end.polygon.is_empty() {
                let frame = model.frame_id(&end.frame).expect("checked above");
                model.sole_polygon(frame).map(|_| ()).map_err(|e| {
                    format!("is empty, so the polygon comes from the URDF, but {e}; give the sole's vertices, polygon = [[x, y], ...] (m, in the sole frame)")
                })
            } else {
                rns_control::SolePolygon::from_vertices(&end.polygon).map(|_| ()).map_err(|e| format!("{e}"))
            };
            if let Err(why) = polygon {
                return Err(perr(profile.err(&format!("{key}.polygon"), why)));
            }
        }
        // Limbs.
        let mut limbs = Vec::with_capacity(p.limbs.len() + 1);
        let mut grouped = vec![false; model.n_joints()];
        for (i, limb) in p.limbs.iter().enumerate() {
            let mut dofs = Vec::with_capacity(limb.joints.len());
            for joint in &limb.joints {
                let Some(j) = model.joint_index(joint) else {
                    if locked.contains(joint.as_str()) {
                        continue;
                    }
                    let (k, v, why) = unknown_joint(format!("limbs[{i}].joints"), joint, format!("\"{joint}\""));
                    return Err(perr(profile.err(&k, format!("has {v}, which {why}"))));
                };
                if grouped[j.index()] {
                    return Err(perr(profile.err(
                        &format!("limbs[{i}].joints"),
                        format!("has \"{joint}\" a second time; a joint is in one limb"),
                    )));
                }
                grouped[j.index()] = true;
                dofs.push(j.index());
            }
            limbs.push((limb.name.clone(), dofs));
        }
        let rest: Vec<usize> = (0..model.n_joints()).filter(|&j| !grouped[j]).collect();
        if !rest.is_empty() {
            limbs.push(("Other".to_string(), rest));
        }
        // The config's overrides.
        let mut angles = vec![0.0; model.n_joints()];
        for (joint, &a) in &posture {
            if let Some(j) = model.joint_index(joint) {
                angles[j.index()] = a;
            }
        }
        for (joint, &a) in &r.initial_posture {
            let Some(j) = model.joint_index(joint) else {
                let (k, v, why) = unknown_joint(format!("robot.initial_posture.{joint}"), joint, a.to_string());
                return Err(ConfigError::invalid(k, v, why));
            };
            angles[j.index()] = a;
        }
        let mut effort_limits = p.effort_limits.clone();
        let mut velocity_limits = p.velocity_limits.clone();
        for (table, ours, theirs) in [
            ("robot.effort_limits", &mut effort_limits, &r.effort_limits),
            ("robot.velocity_limits", &mut velocity_limits, &r.velocity_limits),
        ] {
            for (joint, &v) in theirs {
                if model.joint_index(joint).is_none() {
                    let (k, v, why) = unknown_joint(format!("{table}.{joint}"), joint, v.to_string());
                    return Err(ConfigError::invalid(k, v, why));
                }
                ours.insert(joint.clone(), v);
            }
        }
        for (friction_key, map) in [
            ("perturbation.friction.coulomb_per_joint", &config.perturbation.friction.coulomb_per_joint),
            ("perturbation.friction.viscous_per_joint", &config.perturbation.friction.viscous_per_joint),
        ] {
            if let Some((joint, v)) = map.iter().find(|(j, _)| model.joint_index(j).is_none()) {
                let (k, v, why) = unknown_joint(format!("{friction_key}.{joint}"), joint, v.to_string());
                return Err(ConfigError::invalid(k, v, why));
            }
        }
        Ok(Self {
            feet: [p.feet.right.frame.clone(), p.feet.left.frame.clone()],
            hands: [p.hands.right.frame.clone(), p.hands.left.frame.clone()],
            sole_polygons: [p.feet.right.polygon.clone(), p.feet.left.polygon.clone()],
            hand_contact_radius: p.hands.right.contact_radius,
            limbs,
            effort_limits,
            velocity_limits,
            initial_angles: angles,
            model,
            profile,
        })
    }

    /// The robot's name (`HOAP-2`).
    pub fn name(&self) -> &str {
        &self.profile.profile.name
    }

    /// The initial configuration of a run: base at the world origin (the inertial frame
    /// coincides with B at t = 0, as in the paper), joints at [`Self::initial_angles`].
    pub fn initial_configuration(&self, model: &Model) -> Configuration {
        let mut q = Configuration::neutral(model);
        for (j, a) in self.initial_angles.iter().enumerate().take(model.n_joints()) {
            q.joints[j] = *a;
        }
        q
    }

    /// The task with the profile's frames where it leaves them empty (`task.feet`,
    /// `task.<hand>.frame`).
    pub fn task(&self, task: &rns_control::task::TaskSpec) -> rns_control::task::TaskSpec {
        let mut t = task.clone();
        for (given, profile) in t.feet.iter_mut().zip(&self.feet) {
            if given.is_empty() {
                given.clone_from(profile);
            }
        }
        for (hand, profile) in [(&mut t.right_hand, &self.hands[0]), (&mut t.left_hand, &self.hands[1])] {
            if hand.frame.is_empty() {
                hand.frame.clone_from(profile);
            }
        }
        t
    }

    /// The gains with the profile's sole polygons where `[controller.qp]` leaves them empty.
    pub fn gains(&self, gains: &rns_control::controller::Gains) -> rns_control::controller::Gains {
        let mut g = gains.clone();
        for (given, side) in [(&mut g.qp.right_sole, 0), (&mut g.qp.left_sole, 1)] {
            if given.is_empty() {
                given.clone_from(&self.sole_polygons[side]);
            }
        }
        g
    }

    /// The sole polygon overrides of `[feet]`/`[controller.qp]` (when given), else the profile's.
    pub fn sole_polygon<'a>(&'a self, given: &'a [[f64; 2]], side: usize) -> &'a [[f64; 2]] {
        if given.is_empty() {
            &self.sole_polygons[side]
        } else {
            given
        }
    }
}

fn frame_hint(model: &Model, name: &str) -> String {
    match did_you_mean(name, model.frames().iter().map(|f| f.name.as_str())) {
        Some(s) => format!("; did you mean \"{s}\"?"),
        None => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shipped(name: &str) -> PathBuf {
        Path::new(COMPILED_ROBOTS_DIR).join(name).join(PROFILE_FILE)
    }

    /// The robot of the HOAP-2 profile text `edit` makes of the shipped one (written beside the
    /// shipped profile's URDF so that its relative paths hold), or the error.
    fn hoap2_with(edit: impl Fn(String) -> String) -> Result<Robot, ConfigError> {
        let text = edit(std::fs::read_to_string(shipped("hoap2")).unwrap());
        let profile = LoadedProfile::parse(&text, &shipped("hoap2"))
            .map_err(|e| ConfigError::Profile { message: e.0, location: None })?;
        Robot::from_profile(profile, &SandboxConfig::default())
    }

    fn refused(edit: impl Fn(String) -> String, words: &[&str]) {
        let e = match hoap2_with(edit) {
            Ok(_) => panic!("refused"),
            Err(e) => e.to_string(),
        };
        for w in words {
            assert!(e.contains(w), "{e:?} should contain {w:?}");
        }
    }

    #[test]
    fn every_shipped_profile_loads() {
        assert_eq!(shipped_profiles(), ["g1", "hoap2", "talos"]);
        for (name, dof, feet, limbs) in
            [("hoap2", 20, "RLEGEE", 4), ("g1", 29, "right_sole", 5), ("talos", 32, "right_sole_link", 5)]
        {
            let config = SandboxConfig {
                robot: super::super::RobotConfig { profile: name.into(), ..SandboxConfig::default().robot },
                ..SandboxConfig::default()
            };
            let robot = Robot::load(&config).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(robot.model.n_joints(), dof, "{name}");
            assert_eq!(robot.feet[0], feet, "{name}");
            assert!(robot.model.frame_id(&robot.hands[0]).is_some(), "{name}");
            assert_eq!(robot.limbs.len(), limbs, "{name}: every joint in a limb, no \"Other\"");
            let grouped: usize = robot.limbs.iter().map(|(_, j)| j.len()).sum();
            assert_eq!(grouped, dof, "{name}");
        }
    }

    /// Talos's reference posture is the SRDF's half_sitting, with the profile's joints over it.
    #[test]
    fn the_srdf_group_state_is_the_base_posture() {
        let config = SandboxConfig {
            robot: super::super::RobotConfig { profile: "talos".into(), ..SandboxConfig::default().robot },
            ..SandboxConfig::default()
        };
        let robot = Robot::load(&config).unwrap();
        let q = |n: &str| robot.initial_angles[robot.model.joint_index(n).unwrap().index()];
        assert_eq!(q("leg_left_4_joint"), 0.859395, "half_sitting");
        assert_eq!(q("torso_2_joint"), 0.006761, "half_sitting");
        assert_eq!(q("arm_right_4_joint"), -1.6, "the profile's [posture]");
        let srdf = std::fs::read_to_string(shipped("talos").with_file_name("talos.srdf")).unwrap();
        let e = srdf_group_state(&srdf, "standing").unwrap_err();
        assert!(e.contains("half_sitting"), "{e}");
    }

    /// G1's sole frames are added on the ankle links, 35 mm below them.
    #[test]
    fn added_frames_sit_on_their_link() {
        let config = SandboxConfig {
            robot: super::super::RobotConfig { profile: "g1".into(), ..SandboxConfig::default().robot },
            ..SandboxConfig::default()
        };
        let robot = Robot::load(&config).unwrap();
        let m = &robot.model;
        let mut data = rns_control::Data::new(m);
        let q = robot.initial_configuration(m);
        rns_control::forward_kinematics(m, &mut data, &q, &nalgebra::DVector::zeros(m.nv()));
        for (sole, ankle) in [("right_sole", "right_ankle_roll_link"), ("left_sole", "left_ankle_roll_link")] {
            let s = data.frame_pose[m.frame_id(sole).unwrap().index()];
            let a = data.frame_pose[m.frame_id(ankle).unwrap().index()];
            let d = a.inverse() * s;
            assert!((d.translation.vector - nalgebra::Vector3::new(0.0, 0.0, -0.035)).norm() < 1e-15, "{sole}");
            assert!(d.rotation.angle() < 1e-15, "{sole}");
            // The posture stands flat: hip + knee + ankle pitch = 0.
            assert!(s.rotation.angle() < 1e-12, "{sole} is level: {}", s.rotation.angle());
        }
    }

    #[test]
    fn inconsistent_profiles_are_refused_naming_the_key() {
        refused(
            |t| t.replace("frame = \"RLEGEE\"", "frame = \"RLEGE\""),
            &["robot.toml: feet.right.frame = \"RLEGE\" is not a frame of", "did you mean \"RLEGEE\"?"],
        );
        refused(
            |t| t.replace("RARM1 = 0.6", "RARM9 = 0.6"),
            &["robot.toml: posture.RARM9 = 0.6: names no joint of the URDF"],
        );
        refused(
            |t| t.replace("joints = [\"LARM1\", \"LARM2\"", "joints = [\"RARM1\", \"LARM2\""),
            &["limbs[3].joints has \"RARM1\" a second time"],
        );
        refused(
            |t| t.replace("joints = [\"LARM1\"", "joints = [\"LARM0\""),
            &["limbs[3].joints has \"LARM0\", which names no movable joint"],
        );
        refused(|t| format!("{t}\n[effort_limits]\nRLEG4 = -1.0\n"), &["effort_limits.RLEG4 = -1 is not positive"]);
        refused(|t| format!("{t}\n[armature]\nRLEG9 = 0.01\n"), &["armature.RLEG9 = 0.01 names no movable joint"]);
        refused(
            |t| t.replace("name = \"HOAP-2\"", "name = \"HOAP-2\"\nsrdf = \"talos.srdf\""),
            &["srdf is given without srdf_posture"],
        );
        refused(
            |t| t.replace("[feet.left]", "[feet.left]\nlink = \"NOLINK\""),
            &["feet.left.link = \"NOLINK\" is not a link"],
        );
        refused(
            |t| {
                t.replace(
                    "[hands.left]\nframe = \"LARMEE\"",
                    "[hands.left]\nframe = \"LARMEE\"\npolygon = [[0.0, 0.0]]",
                )
            },
            &["hands.left.polygon is for feet only"],
        );
        refused(
            |t| t.replace("[feet.left]\nframe = \"LLEGEE\"", "[feet.left]\nframe = \"LLEGEE\"\ncontact_radius = 0.01"),
            &["feet.left.contact_radius is for hands only"],
        );
        refused(
            |t| t.replace("contact_radius = 0.015", "contact_radius = -0.015"),
            &["hands.right.contact_radius = -0.015 must be > 0 m"],
        );
        refused(
            |t| t.replace("name = \"HOAP-2\"", "name = \"HOAP-2\"\nheight = 0.5"),
            &["robot.toml:5:1", "unknown field `height`"],
        );
        refused(
            |t| t.replace("urdf = \"../../hoap2.urdf\"", "urdf = \"nope.urdf\""),
            &["urdf = \"nope.urdf\"", "does not exist"],
        );
        refused(
            |t| t.replace("name = \"HOAP-2\"", "name = \"HOAP-2\"\nlocked_joints = [\"RLEGEE\"]"),
            &["locked_joints has \"RLEGEE\""],
        );
        // A frame added under a name the URDF already has.
        refused(
            |t| t.replace("[feet.right]\nframe = \"RLEGEE\"", "[feet.right]\nframe = \"RLEG6\"\nlink = \"RLEGEE\""),
            &["feet.right.frame = \"RLEG6\""],
        );
    }

    /// The wiping hand's contact ball reaches the robot; without it the spring wall runs and the
    /// `rapier-contact` wall is refused, naming the profile's key.
    #[test]
    fn the_rapier_contact_wall_needs_the_hand_ball() {
        assert_eq!(hoap2_with(|t| t).unwrap().hand_contact_radius, Some(0.015));
        let without = |t: String| t.replace("contact_radius = 0.015", "");
        assert_eq!(hoap2_with(without).unwrap().hand_contact_radius, None);
        let text = without(std::fs::read_to_string(shipped("hoap2")).unwrap());
        let profile = LoadedProfile::parse(&text, &shipped("hoap2")).unwrap();
        let mut config = SandboxConfig::default();
        config.wall.model = super::super::WallModel::RapierContact;
        let e = Robot::from_profile(profile, &config).unwrap_err().to_string();
        assert!(
            e.contains(
                "robot.toml: hands.right.contact_radius is missing, and wall.model = \"rapier-contact\" needs it"
            ),
            "{e}"
        );
    }

    /// `robot.locked_joints` reduces the model like the profile's: HOAP-2 without its right
    /// elbow (held at the posture's -1.2 rad) has 19 joints and the hand where it was.
    #[test]
    fn the_config_locks_joints_too() {
        let mut config = SandboxConfig::default();
        let full = Robot::load(&config).unwrap();
        config.robot.locked_joints = vec!["RARM4".into()];
        let reduced = Robot::load(&config).unwrap();
        assert_eq!(reduced.model.n_joints(), 19);
        assert_eq!(reduced.model.locked_joints(), [("RARM4".to_string(), -1.2)]);
        let hand = |r: &Robot| {
            let mut data = rns_control::Data::new(&r.model);
            let q = r.initial_configuration(&r.model);
            rns_control::forward_kinematics(&r.model, &mut data, &q, &nalgebra::DVector::zeros(r.model.nv()));
            data.frame_pose[r.model.frame_id("RARMEE").unwrap().index()].translation.vector
        };
        assert!((hand(&full) - hand(&reduced)).norm() < 1e-12);
        config.robot.locked_joints = vec!["RARM9".into()];
        let e = Robot::load(&config).unwrap_err().to_string();
        assert!(e.starts_with("robot.locked_joints = [.., \"RARM9\", ..]"), "{e}");
    }

    #[test]
    fn unknown_profiles_list_the_shipped_ones() {
        let e = LoadedProfile::load("hoap3").unwrap_err().0;
        assert!(e.contains("hoap3/robot.toml") && e.contains("shipped robots: g1, hoap2, talos"), "{e}");
        assert!(is_path("my/robot.toml") && is_path("robot.toml") && !is_path("g1"));
    }
}
