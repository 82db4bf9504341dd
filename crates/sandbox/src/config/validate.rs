//! Range checks of a [`SandboxConfig`]: every error names the key, the value and what is allowed.

use super::{ConfigError, Engine, FeetModel, SandboxConfig, WallModel};
use rns_control::controller::HandGains;

type Check = Result<(), ConfigError>;

fn in_range<T: PartialOrd + std::fmt::Display + Copy>(key: &str, v: T, lo: T, hi: T, unit: &str) -> Check {
    if v < lo || v > hi {
        return Err(ConfigError::invalid(key, v, format!("is out of range; allowed: {lo} ..= {hi}{unit}")));
    }
    Ok(())
}

fn positive(key: &str, v: f64, what: &str) -> Check {
    if v <= 0.0 {
        return Err(ConfigError::invalid(key, v, format!("is not positive; {what} must be > 0")));
    }
    Ok(())
}

fn gains_nonneg(key: &str, values: &[f64]) -> Check {
    for (i, &v) in values.iter().enumerate() {
        if v < 0.0 {
            let key = if values.len() == 1 { key.to_string() } else { format!("{key}[{i}]") };
            return Err(ConfigError::invalid(key, v, "is negative; gains must be ≥ 0"));
        }
    }
    Ok(())
}

fn hand(prefix: &str, h: &HandGains) -> Check {
    gains_nonneg(&format!("{prefix}.k_hp"), &h.k_hp)?;
    gains_nonneg(&format!("{prefix}.k_hv"), &h.k_hv)?;
    gains_nonneg(&format!("{prefix}.k_hf"), &h.k_hf)?;
    gains_nonneg(&format!("{prefix}.k_ho"), &h.k_ho)?;
    gains_nonneg(&format!("{prefix}.k_hw"), &h.k_hw)?;
    if h.friction_coefficient < 0.0 {
        return Err(ConfigError::invalid(
            format!("{prefix}.friction_coefficient"),
            h.friction_coefficient,
            "is negative; the expected friction coefficient must be ≥ 0",
        ));
    }
    for (i, &a) in h.force_axes.iter().enumerate() {
        if a > 1 {
            return Err(ConfigError::invalid(
                format!("{prefix}.force_axes[{i}]"),
                a,
                "is not a selection; allowed: 0 (motion-controlled axis) or 1 (force-controlled axis)",
            ));
        }
    }
    Ok(())
}

/// `[controller.qp]`: the ranges of the controller's own check, and the polygon overrides.
fn qp_settings(qp: &rns_control::controller::QpSettings) -> Check {
    use rns_control::controller::ControllerError;
    qp.validate().map_err(|e| match e {
        ControllerError::BadQpSetting { key, value, allowed } => {
            ConfigError::invalid(key, value, format!("is out of range; allowed: {allowed}"))
        }
        other => ConfigError::invalid("controller.qp", "(table)", other.to_string()),
    })?;
    for (key, given) in [("controller.qp.right_sole", &qp.right_sole), ("controller.qp.left_sole", &qp.left_sole)] {
        if !given.is_empty() {
            rns_control::SolePolygon::from_vertices(given)
                .map_err(|e| ConfigError::invalid(key, format!("{given:?}"), format!("{e}")))?;
        }
    }
    Ok(())
}

/// With `distribution = "qp"`: each sole polygon (the override, else the URDF collision box of
/// the task's sole frame) exists and the CoP margin leaves something of it.
fn qp_polygons(config: &SandboxConfig, robot: &super::Robot) -> Check {
    let model = &robot.model;
    let gains = robot.gains(&config.controller);
    let qp = &gains.qp;
    let task = robot.task(&config.task);
    let sides = [("right", &qp.right_sole, &task.feet[0]), ("left", &qp.left_sole, &task.feet[1])];
    for (side, given, frame) in sides {
        let key = format!("controller.qp.{side}_sole");
        let polygon = if given.is_empty() {
            let id = model.frame_id(frame).ok_or_else(|| ConfigError::invalid(&key, "[]", "has no sole frame"))?;
            model.sole_polygon(id).map_err(|e| {
                ConfigError::invalid(&key, "[]", format!("is empty, so the polygon comes from the URDF, but {e}"))
            })?
        } else {
            rns_control::SolePolygon::from_vertices(given)
                .map_err(|e| ConfigError::invalid(&key, format!("{given:?}"), format!("{e}")))?
        };
        let r = polygon.inradius();
        if qp.cop_margin >= r {
            return Err(ConfigError::invalid(
                "controller.qp.cop_margin",
                qp.cop_margin,
                format!("leaves nothing of the {side} sole polygon; allowed: 0 ≤ cop_margin < {r} m (its inradius)"),
            ));
        }
    }
    Ok(())
}

/// Every float of the config must be finite; found generically by walking the serialised form,
/// so new keys (here or in the gains and task types) are covered without a list to maintain.
fn all_finite(config: &SandboxConfig) -> Check {
    // The one u64 a TOML integer (i64) cannot hold: said about its key, not by the serialiser.
    if config.perturbation.seed > crate::config::MAX_SEED {
        return Err(ConfigError::invalid(
            "perturbation.seed",
            config.perturbation.seed,
            "is out of range; allowed: 0 ..= 2^63 - 1",
        ));
    }
    let value = toml::Value::try_from(config)
        .map_err(|e| ConfigError::Syntax { location: None, message: format!("cannot serialise the config: {e}") })?;
    walk_finite(&value, &mut String::new())
}

fn walk_finite(value: &toml::Value, path: &mut String) -> Check {
    let len = path.len();
    match value {
        toml::Value::Float(f) if !f.is_finite() => {
            return Err(ConfigError::invalid(path.clone(), f, "is not a finite number; every number must be finite"));
        }
        toml::Value::Table(t) => {
            for (k, v) in t {
                if !path.is_empty() {
                    path.push('.');
                }
                path.push_str(k);
                walk_finite(v, path)?;
                path.truncate(len);
            }
        }
        toml::Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                path.push_str(&format!("[{i}]"));
                walk_finite(v, path)?;
                path.truncate(len);
            }
        }
        _ => {}
    }
    Ok(())
}

impl SandboxConfig {
    /// Check every value against its allowed range (and the task timelines for consistency).
    /// The first problem found is returned, naming the key, the value and what is allowed, e.g.
    /// `controller.k_pv[1] = -3 is negative; gains must be ≥ 0`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        all_finite(self)?;

        let r = &self.robot;
        if r.profile.trim().is_empty() {
            return Err(ConfigError::invalid(
                "robot.profile",
                "\"\"",
                format!(
                    "is empty; give a shipped robot ({}) or the path of a robot.toml",
                    super::robot::shipped_profiles().join(", ")
                ),
            ));
        }
        in_range("robot.armature_scale", r.armature_scale, 0.0, 100.0, "")?;
        for (joint, &a) in &r.initial_posture {
            let key = format!("robot.initial_posture.{joint}");
            in_range(&key, a, -std::f64::consts::PI, std::f64::consts::PI, " rad")?;
        }

        let g = &self.controller;
        gains_nonneg("controller.k_pv", &g.k_pv)?;
        gains_nonneg("controller.k_dv", &g.k_dv)?;
        gains_nonneg("controller.k_domega", &g.k_domega)?;
        gains_nonneg("controller.k_d", &[g.k_d])?;
        hand("controller.right_hand", &g.right_hand)?;
        hand("controller.left_hand", &g.left_hand)?;
        if !(g.pinv_rtol >= rns_control::controller::MIN_PINV_RTOL && g.pinv_rtol < 1.0) {
            return Err(ConfigError::invalid(
                "controller.pinv_rtol",
                g.pinv_rtol,
                "is not a usable relative threshold; allowed: 1e-7 ≤ pinv_rtol < 1",
            ));
        }
        qp_settings(&g.qp)?;

        let w = &self.wall;
        in_range("wall.offset", w.offset, -0.5, 0.5, " m")?;
        positive("wall.stiffness", w.stiffness, "the wall stiffness")?;
        if w.damping < 0.0 {
            return Err(ConfigError::invalid("wall.damping", w.damping, "is negative; damping must be ≥ 0"));
        }
        positive("wall.thickness", w.thickness, "the wall thickness")?;
        positive("wall.size[0]", w.size[0], "the wall width")?;
        positive("wall.size[1]", w.size[1], "the wall height")?;
        in_range("wall.friction", w.friction, 0.0, 2.0, "")?;
        positive("wall.friction_stiffness", w.friction_stiffness, "the stiction spring's stiffness")?;
        if w.friction_damping < 0.0 {
            return Err(ConfigError::invalid(
                "wall.friction_damping",
                w.friction_damping,
                "is negative; damping must be ≥ 0",
            ));
        }

        let s = &self.simulation;
        if !(s.dt >= 1e-5 && s.dt <= 0.01) {
            return Err(ConfigError::invalid("simulation.dt", s.dt, "is out of range; allowed: 1e-5 ≤ dt ≤ 0.01 s"));
        }
        if !(s.duration > 0.0 && s.duration <= 3600.0) {
            return Err(ConfigError::invalid(
                "simulation.duration",
                s.duration,
                "is out of range; allowed: 0 < duration ≤ 3600 s",
            ));
        }
        let steps = s.duration / s.dt;
        if (steps - steps.round()).abs() > 1e-6 * steps.max(1.0) {
            return Err(ConfigError::invalid(
                "simulation.duration",
                s.duration,
                format!("is not a whole number of steps of simulation.dt = {} s; allowed: a multiple of dt", s.dt),
            ));
        }
        in_range("simulation.substeps", s.substeps, 1, 64, "")?;
        in_range("simulation.solver_iterations", s.solver_iterations, 1, 1000, "")?;
        in_range("simulation.gravity", s.gravity, 0.0, 100.0, " m/s²")?;
        positive("simulation.foot_drift_limit", s.foot_drift_limit, "the foot drift limit")?;
        in_range("simulation.joint_limit_margin", s.joint_limit_margin, 0.0, 0.5, " rad")?;
        in_range("simulation.settle_time", s.settle_time, 0.0, 10.0, " s")?;
        self.validate_feet()?;
        self.validate_engine()?;

        let o = &self.output;
        if o.dir.as_os_str().is_empty() {
            return Err(ConfigError::invalid("output.dir", "\"\"", "is empty; give a folder (\".\" for here)"));
        }
        if o.log_every < 1 {
            return Err(ConfigError::invalid("output.log_every", o.log_every, "is out of range; allowed: ≥ 1 steps"));
        }
        if !o.rerun.is_empty() {
            let shown = format!("{:?}", o.rerun);
            if !o.rerun.to_ascii_lowercase().ends_with(".rrd") || o.rerun.ends_with(['/', '\\']) {
                return Err(ConfigError::invalid(
                    "output.rerun",
                    shown,
                    "is not a .rrd file name; allowed: \"\" (no recording) or a path ending in .rrd",
                ));
            }
            if !cfg!(feature = "rerun") {
                return Err(ConfigError::invalid(
                    "output.rerun",
                    shown,
                    "asks for a Rerun recording, but this sandbox was built without the `rerun` feature; \
                     build it with `cargo install --path crates/sandbox --features rerun` (Rust ≥ 1.95) or set \
                     output.rerun = \"\"",
                ));
            }
        }

        let v = &self.render;
        in_range("render.width", v.width, 16, 4096, " px")?;
        in_range("render.height", v.height, 16, 4096, " px")?;
        in_range("render.fps", v.fps, 1, 240, "")?;
        if v.msaa != 1 && v.msaa != 4 {
            return Err(ConfigError::invalid(
                "render.msaa",
                v.msaa,
                "is not a supported sample count; allowed: 1 or 4",
            ));
        }
        in_range("render.shadow_map_size", v.shadow_map_size, 256, 4096, " px")?;
        // Frames are taken at control steps: more frames per second than steps cannot be honoured.
        if o.frames && f64::from(v.fps) * s.dt > 1.0 + 1e-9 {
            return Err(ConfigError::invalid(
                "render.fps",
                v.fps,
                format!(
                    "is above the control rate; allowed: ≤ 1 / simulation.dt = {} frames/s (frames are taken at control steps)",
                    (1.0 / s.dt).floor()
                ),
            ));
        }
        // Only a rendering run shows the contact sheet; a shorter run without frames is fine.
        let times: &[f64] = if o.frames { &v.contact_sheet_times } else { &[] };
        for (i, &t) in times.iter().enumerate() {
            if !(0.0..=s.duration).contains(&t) {
                return Err(ConfigError::invalid(
                    format!("render.contact_sheet_times[{i}]"),
                    t,
                    format!("is outside the run; allowed: 0 ..= {} s (simulation.duration)", s.duration),
                ));
            }
        }
        let c = &v.camera;
        if !(c.fov_deg > 1.0 && c.fov_deg < 179.0) {
            return Err(ConfigError::invalid(
                "render.camera.fov_deg",
                c.fov_deg,
                "is out of range; allowed: 1 < fov_deg < 179",
            ));
        }
        let d2: f64 = c.eye.iter().zip(&c.target).map(|(e, t)| (e - t) * (e - t)).sum();
        if d2 < 1e-12 {
            return Err(ConfigError::invalid(
                "render.camera.target",
                format!("{:?}", c.target),
                "equals render.camera.eye; the camera must look somewhere",
            ));
        }

        self.perturbation.validate(s.dt)?;

        self.validate_task()
    }

    /// `[feet]`, `[feasibility]` and the actuator-limit overrides of `[robot]`.
    fn validate_feet(&self) -> Check {
        let f = &self.feet;
        if !(f.friction > 0.0 && f.friction <= 10.0) {
            return Err(ConfigError::invalid(
                "feet.friction",
                f.friction,
                "is out of range; allowed: 0 < friction ≤ 10",
            ));
        }
        if !(f.tilt_limit > 0.0 && f.tilt_limit <= 1.0) {
            return Err(ConfigError::invalid(
                "feet.tilt_limit",
                f.tilt_limit,
                "is out of range; allowed: 0 < tilt_limit ≤ 1 rad",
            ));
        }
        if !(f.contact_frequency > 0.0 && f.contact_frequency <= 1e4) {
            return Err(ConfigError::invalid(
                "feet.contact_frequency",
                f.contact_frequency,
                "is out of range; allowed: 0 < contact_frequency ≤ 10000 Hz",
            ));
        }
        in_range("feet.contact_damping_ratio", f.contact_damping_ratio, 0.0, 1000.0, "")?;
        for (key, sole) in [("feet.right_sole", &f.right_sole), ("feet.left_sole", &f.left_sole)] {
            if !sole.is_empty() {
                rns_control::SolePolygon::from_vertices(sole).map_err(|e| {
                    ConfigError::invalid(key, format!("{sole:?}"), format!("is not a usable sole polygon: it {e}"))
                })?;
            }
        }
        let a = &self.feasibility;
        if !(a.cop_margin >= 0.0 && a.cop_margin < 0.1) {
            return Err(ConfigError::invalid(
                "feasibility.cop_margin",
                a.cop_margin,
                "is out of range; allowed: 0 ≤ cop_margin < 0.1 m",
            ));
        }
        in_range("feasibility.min_normal_force", a.min_normal_force, 0.0, 1000.0, " N")?;
        for (table, limits, unit) in [
            ("robot.effort_limits", &self.robot.effort_limits, "N·m"),
            ("robot.velocity_limits", &self.robot.velocity_limits, "rad/s"),
        ] {
            for (joint, &v) in limits {
                if v <= 0.0 {
                    return Err(ConfigError::invalid(
                        format!("{table}.{joint}"),
                        v,
                        format!("is not positive; a limit must be > 0 {unit}"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Check the config against the robot it names (the profile's own names were checked when
    /// it was loaded): the task's frame names present, the initial posture inside the joint
    /// limits, the contact QP's sole polygons.
    pub fn check_model(&self, robot: &super::Robot) -> Result<(), ConfigError> {
        let model = &robot.model;
        let urdf = model.source();
        let t = robot.task(&self.task);
        let frames: [(&str, &str); 4] = [
            ("task.right_hand.frame", &t.right_hand.frame),
            ("task.left_hand.frame", &t.left_hand.frame),
            ("task.feet[0]", &t.feet[0]),
            ("task.feet[1]", &t.feet[1]),
        ];
        for (key, name) in frames {
            if model.frame_id(name).is_none() {
                let known: Vec<&str> = model.frames().iter().map(|f| f.name.as_str()).collect();
                let hint = match super::did_you_mean(name, known.iter().copied()) {
                    Some(s) => format!("did you mean \"{s}\"? "),
                    None => String::new(),
                };
                return Err(ConfigError::invalid(
                    key,
                    format!("\"{name}\""),
                    format!("is not a frame of {urdf}; {hint}frames: {}", known.join(", ")),
                ));
            }
        }
        for (j, (&angle, &(lo, hi))) in robot.initial_angles.iter().zip(model.joint_limits()).enumerate() {
            if angle < lo || angle > hi {
                let name = &model.joint_names()[j];
                let (key, whose) = if self.robot.initial_posture.contains_key(name) {
                    (format!("robot.initial_posture.{name}"), String::new())
                } else {
                    (
                        format!("robot.initial_posture.{name}"),
                        format!(" (the profile {}'s posture)", robot.profile.path.display()),
                    )
                };
                return Err(ConfigError::invalid(
                    key,
                    angle,
                    format!("is outside the limits of joint {name}{whose}; allowed: {lo} ..= {hi} rad"),
                ));
            }
        }
        if self.controller.distribution == rns_control::controller::Distribution::Qp {
            qp_polygons(self, robot)?;
        }
        Ok(())
    }

    /// What the chosen plant can simulate (`simulation.engine`). The exact plant has ideal
    /// welds at both soles and the virtual spring wall, and no collision engine.
    fn validate_engine(&self) -> Check {
        if self.simulation.engine != Engine::Exact {
            return Ok(());
        }
        if self.wall.model != WallModel::Spring {
            return Err(ConfigError::invalid(
                "wall.model",
                "\"rapier-contact\"",
                "is not supported by simulation.engine = \"exact\" (it has no collision engine); \
                 allowed with it: \"spring\", or use simulation.engine = \"rapier\"",
            ));
        }
        if self.feet.model != FeetModel::Welded {
            return Err(ConfigError::invalid(
                "feet.model",
                "\"contact\"",
                "is not supported by simulation.engine = \"exact\" (it welds both soles; standing on a \
                 floor needs a collision engine); allowed with it: \"welded\", or use simulation.engine = \"rapier\"",
            ));
        }
        let f = &self.perturbation.friction;
        let nonzero = |key: &str, v: f64| (v != 0.0).then(|| (key.to_string(), v));
        let per_joint = |table: &str, m: &std::collections::BTreeMap<String, f64>| {
            m.iter().find(|(_, v)| **v != 0.0).map(|(j, v)| (format!("perturbation.friction.{table}.{j}"), *v))
        };
        let friction = [
            nonzero("perturbation.friction.coulomb", f.coulomb),
            nonzero("perturbation.friction.viscous", f.viscous),
            per_joint("coulomb_per_joint", &f.coulomb_per_joint),
            per_joint("viscous_per_joint", &f.viscous_per_joint),
        ];
        if let Some((key, value)) = friction.into_iter().flatten().next() {
            return Err(ConfigError::invalid(
                key,
                value,
                "is not supported by simulation.engine = \"exact\" (joint friction is Rapier's implicit \
                 friction solve); allowed with it: 0, or use simulation.engine = \"rapier\"",
            ));
        }
        Ok(())
    }

    /// The task timelines (contiguous segments from 0 s, positive durations, distinct frame
    /// names), checked by the same code the controller builds them with. An empty frame name is
    /// the profile's ([`super::Robot::task`]), checked against the model once it is loaded; here
    /// it stands in as a placeholder of its own.
    fn validate_task(&self) -> Check {
        let mut task = self.task.clone();
        let placeholders =
            ["<profile's right foot>", "<profile's left foot>", "<profile's right hand>", "<profile's left hand>"];
        let [right_foot, left_foot] = &mut task.feet;
        let frames = [right_foot, left_foot, &mut task.right_hand.frame, &mut task.left_hand.frame];
        for (frame, placeholder) in frames.into_iter().zip(placeholders) {
            if frame.is_empty() {
                *frame = placeholder.to_string();
            }
        }
        rns_control::task::TaskTimeline::from_spec(&task).map(|_| ()).map_err(|e| ConfigError::Task {
            key: e.key().to_string(),
            message: e.to_string(),
            location: None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_defaults_are_valid() {
        SandboxConfig::default().validate().unwrap();
    }

    /// The default contact sheet follows the run: nine times from 0 to the duration, the
    /// shipped 12 s run's nine times exactly, and a short rendering run is not refused for it.
    #[test]
    fn the_default_contact_sheet_follows_the_run() {
        let mut c = SandboxConfig::default();
        assert!(c.render.contact_sheet_times.is_empty() && c.output.frames);
        assert_eq!(c.render.contact_sheet_times_of_run(12.0), [0.0, 1.5, 3.0, 4.5, 6.0, 7.5, 9.0, 10.5, 12.0]);
        c.simulation.duration = 0.5;
        c.validate().unwrap();
        let times = c.render.contact_sheet_times_of_run(0.5);
        assert_eq!((times.len(), times[1], times[8]), (9, 0.0625, 0.5));
        c.render.contact_sheet_times = vec![0.25];
        assert_eq!(c.render.contact_sheet_times_of_run(0.5), [0.25]);
    }

    fn reject(edit: impl FnOnce(&mut SandboxConfig), key: &str, words: &[&str]) {
        let mut c = SandboxConfig::default();
        edit(&mut c);
        let e = c.validate().expect_err(key);
        assert_eq!(e.key(), Some(key), "{e}");
        let s = e.to_string();
        for w in words {
            assert!(s.contains(w), "`{s}` should contain `{w}`");
        }
    }

    #[test]
    fn rerun_recording_is_a_rrd_file_and_needs_the_feature() {
        reject(|c| c.output.rerun = "run.txt".into(), "output.rerun", &["\"run.txt\"", "not a .rrd file name"]);
        reject(|c| c.output.rerun = "rec/".into(), "output.rerun", &["not a .rrd file name"]);
        let mut c = SandboxConfig::default();
        c.output.rerun = "run.rrd".into();
        assert_eq!(c.output.rerun_path(), Some(std::path::PathBuf::from("out/run.rrd")));
        if cfg!(feature = "rerun") {
            c.validate().unwrap();
        } else {
            let e = c.validate().unwrap_err().to_string();
            assert!(e.contains("built without the `rerun` feature") && e.contains("--features rerun"), "{e}");
        }
        assert_eq!(SandboxConfig::default().output.rerun_path(), None);
    }

    #[test]
    fn qp_margin_is_checked_against_the_urdf_sole() {
        let mut c = SandboxConfig::default();
        let model = super::super::Robot::load(&c).unwrap();
        c.controller.qp.cop_margin = 0.04;
        // Unused with the pseudo-inverse distribution ...
        c.check_model(&model).unwrap();
        // ... refused with the QP: HOAP-2's sole is 63 mm wide.
        c.controller.distribution = rns_control::controller::Distribution::Qp;
        let e = c.check_model(&model).unwrap_err();
        assert_eq!(e.key(), Some("controller.qp.cop_margin"), "{e}");
        assert!(e.to_string().contains("0 ≤ cop_margin < 0.0315"), "{e}");
        c.controller.qp.cop_margin = 0.01;
        c.check_model(&model).unwrap();
    }

    #[test]
    fn range_errors_name_key_value_and_range() {
        reject(
            |c| c.controller.k_pv[1] = -3.0,
            "controller.k_pv[1]",
            &["controller.k_pv[1] = -3 is negative; gains must be ≥ 0"],
        );
        reject(|c| c.controller.k_d = -1.0, "controller.k_d", &["= -1", "≥ 0"]);
        reject(
            |c| c.controller.right_hand.force_axes[2] = 2,
            "controller.right_hand.force_axes[2]",
            &["= 2", "0", "1"],
        );
        reject(|c| c.simulation.dt = 0.0, "simulation.dt", &["= 0", "1e-5 ≤ dt ≤ 0.01"]);
        reject(|c| c.simulation.substeps = 65, "simulation.substeps", &["= 65", "1 ..= 64"]);
        reject(|c| c.simulation.solver_iterations = 0, "simulation.solver_iterations", &["1 ..= 1000"]);
        reject(|c| c.render.msaa = 2, "render.msaa", &["= 2", "1 or 4"]);
        reject(|c| c.render.width = 8, "render.width", &["16 ..= 4096"]);
        reject(|c| c.render.shadow_map_size = 100, "render.shadow_map_size", &["= 100", "256 ..= 4096"]);
        reject(|c| c.render.fps = 0, "render.fps", &["1 ..= 240"]);
        reject(|c| c.simulation.dt = 1e-300, "simulation.dt", &["1e-5 ≤ dt ≤ 0.01 s"]);
        reject(
            |c| {
                c.simulation.dt = 0.003;
                c.simulation.duration = 0.01;
                c.output.frames = false;
            },
            "simulation.duration",
            &["whole number of steps"],
        );
        reject(
            |c| {
                c.render.fps = 240;
                c.simulation.dt = 0.01;
            },
            "render.fps",
            &["≤ 1 / simulation.dt = 100 frames/s"],
        );
        reject(
            |c| c.render.contact_sheet_times = vec![0.0, 13.0],
            "render.contact_sheet_times[1]",
            &["= 13", "0 ..= 12 s"],
        );
        reject(|c| c.output.log_every = 0, "output.log_every", &["≥ 1"]);
        reject(|c| c.wall.stiffness = 0.0, "wall.stiffness", &["> 0"]);
        reject(|c| c.wall.friction = -0.1, "wall.friction", &["= -0.1", "0 ..= 2"]);
        reject(|c| c.wall.friction = f64::NAN, "wall.friction", &["= NaN"]);
        reject(|c| c.wall.friction_stiffness = 0.0, "wall.friction_stiffness", &["> 0"]);
        reject(|c| c.wall.friction_damping = -1.0, "wall.friction_damping", &["≥ 0"]);
        reject(
            |c| c.controller.right_hand.friction_coefficient = -0.3,
            "controller.right_hand.friction_coefficient",
            &["-0.3"],
        );
        reject(|c| c.simulation.duration = -1.0, "simulation.duration", &["= -1"]);
        reject(|c| c.task.com.y[0].to = f64::NAN, "task.com.y[0].to", &["= NaN", "finite"]);
        reject(|c| c.render.camera.eye[2] = f64::INFINITY, "render.camera.eye[2]", &["= inf", "finite"]);
        reject(|c| _ = c.robot.initial_posture.insert("LARM1".into(), 4.0), "robot.initial_posture.LARM1", &["rad"]);
        reject(
            |c| {
                c.simulation.engine = Engine::Exact;
                c.wall.model = WallModel::RapierContact;
            },
            "wall.model",
            &["wall.model = \"rapier-contact\" is not supported by simulation.engine = \"exact\"", "\"spring\""],
        );
        reject(
            |c| {
                c.simulation.engine = Engine::Exact;
                c.feet.model = FeetModel::Contact;
            },
            "feet.model",
            &["feet.model = \"contact\" is not supported by simulation.engine = \"exact\"", "\"welded\""],
        );
        reject(
            |c| {
                c.simulation.engine = Engine::Exact;
                c.perturbation.friction.viscous_per_joint.insert("RLEG1".into(), 0.0);
                c.perturbation.friction.viscous_per_joint.insert("RLEG4".into(), 0.01);
            },
            "perturbation.friction.viscous_per_joint.RLEG4",
            &["= 0.01 is not supported by simulation.engine = \"exact\""],
        );
        reject(
            |c| c.controller.qp.friction_coefficient = 0.0,
            "controller.qp.friction_coefficient",
            &["= 0 is out of range; allowed: 0 < μ ≤ 10"],
        );
        reject(|c| c.controller.qp.min_normal_force = -0.1, "controller.qp.min_normal_force", &["0 ≤ f_min ≤ 1000 N"]);
        reject(|c| c.controller.qp.moment_weight = 0.0, "controller.qp.moment_weight", &["0 < weight"]);
        reject(
            |c| c.perturbation.sensing.encoder_counts = 1,
            "perturbation.sensing.encoder_counts",
            &["too coarse", "0 (exact angles) or 64"],
        );
        reject(
            |c| c.controller.qp.left_sole = vec![[0.0, 0.0], [0.1, 0.0], [0.2, 0.0]],
            "controller.qp.left_sole",
            &["not strictly convex"],
        );
        reject(
            |c| c.task.right_hand.position.z[0].start = 0.5,
            "task.right_hand.position.z[0]",
            &["must start at 0.0 s"],
        );
    }
}
