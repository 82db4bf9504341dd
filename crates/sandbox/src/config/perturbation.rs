//! `[perturbation]`: what separates the controller from a perfect robot (model error, sensing,
//! latency) and the joint friction of the plant. Every value is off by default; with every value
//! off, a run is bit-identical to a run without the section. The layer that applies them is
//! [`crate::perturb`].

use serde::{Deserialize, Serialize};

use std::collections::BTreeMap;

use super::ConfigError;

/// Largest seed: TOML integers are signed 64-bit.
pub const MAX_SEED: u64 = i64::MAX as u64;
/// Fewest encoder counts per revolution `perturbation.sensing.encoder_counts` may have (0 aside).
pub const MIN_ENCODER_COUNTS: u32 = 64;

/// `[perturbation]`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PerturbationConfig {
    /// Seed of every random draw (model error, noise); a run is a pure function of its config,
    /// seed included. 0 ..= 2^63 − 1.
    pub seed: u64,
    /// The controller's model differs from the plant's.
    pub model: ModelErrorConfig,
    /// What the controller measures differs from the plant's state.
    pub sensing: SensingConfig,
    /// Whole-step delays between plant and controller.
    pub latency: LatencyConfig,
    /// Joint friction in the plant (the controller does not know about it).
    pub friction: FrictionConfig,
}

/// `[perturbation.model]`: the controller's model, derived from the URDF's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ModelErrorConfig {
    /// Factor on every link's mass and rotational inertia, 0.1 ..= 10.
    pub mass_scale: f64,
    /// Each link gets a further factor uniform in `1 ± mass_spread_percent / 100`, 0 ..= 90.
    pub mass_spread_percent: f64,
    /// Each link's CoM moves by a random vector, each axis uniform in ± this, m, 0 ..= 0.05.
    pub com_offset: f64,
    /// Factor on every joint armature of the controller's model (the plant keeps
    /// `robot.armature_scale`), 0 ..= 100.
    pub armature_scale: f64,
}

/// `[perturbation.sensing]`: Gaussian noise (σ, SI units, independent per axis and per step),
/// a first-order low-pass on the force and encoder quantisation.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensingConfig {
    /// σ of the joint-angle noise, rad.
    pub joint_angle_noise: f64,
    /// σ of the joint-velocity noise, rad/s.
    pub joint_velocity_noise: f64,
    /// σ of the base-position noise per axis, m.
    pub base_position_noise: f64,
    /// σ of the base-orientation noise per axis (a small rotation `exp([δ]×)` on the left), rad.
    pub base_orientation_noise: f64,
    /// σ of the base linear-velocity noise per axis, m/s.
    pub base_linear_velocity_noise: f64,
    /// σ of the base angular-velocity noise per axis, rad/s.
    pub base_angular_velocity_noise: f64,
    /// σ of the measured hand-force noise per axis, N.
    pub force_noise: f64,
    /// Cut-off of a first-order low-pass on the measured hand force (after the noise), Hz;
    /// 0 = no filter, else 0 < f ≤ 1 / (2 dt).
    pub force_cutoff_hz: f64,
    /// Encoder counts per joint revolution (θ is rounded to a multiple of 2π / counts after the
    /// noise); 0 = exact angles.
    pub encoder_counts: u32,
}

/// `[perturbation.latency]`: whole control steps.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LatencyConfig {
    /// `k`: the controller at step n sees the measurement of step n − k, 0 ..= 1000.
    pub sensor_steps: u32,
    /// `k'`: the torques computed at step n are applied at step n + k', 0 ..= 1000.
    pub actuator_steps: u32,
}

/// `[perturbation.friction]`: Coulomb and viscous friction of every joint, or per joint.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FrictionConfig {
    /// Coulomb (dry) friction torque of every joint, N·m, 0 ..= 100.
    pub coulomb: f64,
    /// Viscous friction of every joint, N·m·s/rad, 0 ..= 100.
    pub viscous: f64,
    /// Per joint, by joint name, replacing `coulomb` for the joints named, N·m.
    pub coulomb_per_joint: BTreeMap<String, f64>,
    /// Per joint, by joint name, replacing `viscous` for the joints named, N·m·s/rad.
    pub viscous_per_joint: BTreeMap<String, f64>,
}

impl Default for ModelErrorConfig {
    fn default() -> Self {
        Self { mass_scale: 1.0, mass_spread_percent: 0.0, com_offset: 0.0, armature_scale: 1.0 }
    }
}

impl ModelErrorConfig {
    /// True when the controller's model is the plant's.
    pub fn is_off(&self) -> bool {
        *self == Self::default()
    }
}

impl SensingConfig {
    /// True when the controller measures the plant's state exactly.
    pub fn is_off(&self) -> bool {
        *self == Self::default()
    }
}

impl FrictionConfig {
    /// `(coulomb, viscous)` of each joint of `joint_names` (DOF order).
    pub fn per_joint(&self, joint_names: &[String]) -> Vec<(f64, f64)> {
        joint_names
            .iter()
            .map(|j| {
                let c = self.coulomb_per_joint.get(j).copied().unwrap_or(self.coulomb);
                let v = self.viscous_per_joint.get(j).copied().unwrap_or(self.viscous);
                (c, v)
            })
            .collect()
    }

    /// True when no joint has friction.
    pub fn is_off(&self) -> bool {
        self.coulomb == 0.0
            && self.viscous == 0.0
            && self.coulomb_per_joint.values().chain(self.viscous_per_joint.values()).all(|&v| v == 0.0)
    }
}

impl PerturbationConfig {
    /// True when nothing is perturbed (the seed alone changes nothing).
    pub fn is_off(&self) -> bool {
        self.model.is_off()
            && self.sensing.is_off()
            && self.latency == LatencyConfig::default()
            && self.friction.is_off()
    }

    /// Range checks; `dt` is `simulation.dt` (the filter's cut-off is bounded by Nyquist).
    pub(crate) fn validate(&self, dt: f64) -> Result<(), ConfigError> {
        if self.seed > MAX_SEED {
            return Err(ConfigError::invalid(
                "perturbation.seed",
                self.seed,
                "is out of range; allowed: 0 ..= 2^63 - 1",
            ));
        }
        let m = &self.model;
        range("perturbation.model.mass_scale", m.mass_scale, 0.1, 10.0, "")?;
        range("perturbation.model.mass_spread_percent", m.mass_spread_percent, 0.0, 90.0, " %")?;
        range("perturbation.model.com_offset", m.com_offset, 0.0, 0.05, " m")?;
        range("perturbation.model.armature_scale", m.armature_scale, 0.0, 100.0, "")?;
        let s = &self.sensing;
        for (key, v, hi, unit) in [
            ("joint_angle_noise", s.joint_angle_noise, 1.0, " rad"),
            ("joint_velocity_noise", s.joint_velocity_noise, 100.0, " rad/s"),
            ("base_position_noise", s.base_position_noise, 1.0, " m"),
            ("base_orientation_noise", s.base_orientation_noise, 1.0, " rad"),
            ("base_linear_velocity_noise", s.base_linear_velocity_noise, 100.0, " m/s"),
            ("base_angular_velocity_noise", s.base_angular_velocity_noise, 100.0, " rad/s"),
            ("force_noise", s.force_noise, 1000.0, " N"),
        ] {
            range(&format!("perturbation.sensing.{key}"), v, 0.0, hi, unit)?;
        }
        // A quantum of 2π / counts: with fewer than 64 counts (5.6°) every joint angle of a
        // posture rounds to one of a few values (1 count: every angle to 0).
        if s.encoder_counts != 0 && s.encoder_counts < MIN_ENCODER_COUNTS {
            return Err(ConfigError::invalid(
                "perturbation.sensing.encoder_counts",
                s.encoder_counts,
                format!("is too coarse; allowed: 0 (exact angles) or {MIN_ENCODER_COUNTS} ..= 4294967295 counts per revolution"),
            ));
        }
        let nyquist = 0.5 / dt;
        if !(s.force_cutoff_hz == 0.0 || (s.force_cutoff_hz > 0.0 && s.force_cutoff_hz <= nyquist)) {
            return Err(ConfigError::invalid(
                "perturbation.sensing.force_cutoff_hz",
                s.force_cutoff_hz,
                format!("is out of range; allowed: 0 (no filter) or 0 < f ≤ 1 / (2 simulation.dt) = {nyquist} Hz"),
            ));
        }
        let l = &self.latency;
        range("perturbation.latency.sensor_steps", l.sensor_steps, 0, 1000, " steps")?;
        range("perturbation.latency.actuator_steps", l.actuator_steps, 0, 1000, " steps")?;
        let f = &self.friction;
        range("perturbation.friction.coulomb", f.coulomb, 0.0, 100.0, " N·m")?;
        range("perturbation.friction.viscous", f.viscous, 0.0, 100.0, " N·m·s/rad")?;
        for (key, list, unit) in [
            ("coulomb_per_joint", &f.coulomb_per_joint, " N·m"),
            ("viscous_per_joint", &f.viscous_per_joint, " N·m·s/rad"),
        ] {
            for (joint, &v) in list {
                range(&format!("perturbation.friction.{key}.{joint}"), v, 0.0, 100.0, unit)?;
            }
        }
        Ok(())
    }
}

fn range<T: PartialOrd + std::fmt::Display + Copy>(
    key: &str,
    v: T,
    lo: T,
    hi: T,
    unit: &str,
) -> Result<(), ConfigError> {
    if v < lo || v > hi {
        return Err(ConfigError::invalid(key, v, format!("is out of range; allowed: {lo} ..= {hi}{unit}")));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{load_config_str, SandboxConfig};

    #[test]
    fn off_by_default_and_every_part_switches_it_on() {
        assert!(PerturbationConfig::default().is_off());
        let with_seed = PerturbationConfig { seed: 7, ..Default::default() };
        assert!(with_seed.is_off(), "a seed alone perturbs nothing");
        for text in [
            "[perturbation.model]\nmass_scale = 1.1",
            "[perturbation.model]\ncom_offset = 0.001",
            "[perturbation.sensing]\nencoder_counts = 4096",
            "[perturbation.sensing]\nforce_cutoff_hz = 50.0",
            "[perturbation.latency]\nactuator_steps = 1",
            "[perturbation.friction]\nviscous = 0.01",
        ] {
            let c = load_config_str(text, "t.toml", &[]).unwrap();
            assert!(!c.perturbation.is_off(), "{text}");
        }
    }

    #[test]
    fn bad_values_name_the_key_and_the_range() {
        for (text, key, words) in [
            ("[perturbation.model]\nmass_scale = 0.0", "perturbation.model.mass_scale", "0.1 ..= 10"),
            (
                "[perturbation.sensing]\njoint_angle_noise = -1e-3",
                "perturbation.sensing.joint_angle_noise",
                "0 ..= 1 rad",
            ),
            ("[perturbation.sensing]\nforce_cutoff_hz = 600.0", "perturbation.sensing.force_cutoff_hz", "= 500 Hz"),
            ("[perturbation.latency]\nsensor_steps = 1001", "perturbation.latency.sensor_steps", "0 ..= 1000"),
            (
                "[perturbation.friction]\ncoulomb_per_joint = { RLEG4 = 101.0 }",
                "perturbation.friction.coulomb_per_joint.RLEG4",
                "0 ..= 100",
            ),
        ] {
            let e = load_config_str(text, "t.toml", &[]).unwrap_err();
            assert_eq!(e.key(), Some(key), "{e}");
            let s = e.to_string();
            assert!(s.contains(words) && s.contains("t.toml:2:"), "{s}");
        }
        let e = load_config_str("[perturbation]\nseed = -1", "t.toml", &[]).unwrap_err().to_string();
        assert!(e.contains("t.toml:2:8") && e.contains("seed"), "{e}");
        let e = load_config_str("[perturbation.sensing]\nnoise = 1.0", "t.toml", &[]).unwrap_err().to_string();
        assert!(e.contains("unknown key `noise` in [perturbation.sensing]"), "{e}");
    }

    #[test]
    fn per_joint_friction_replaces_the_common_value() {
        let mut f = FrictionConfig { coulomb: 0.1, viscous: 0.02, ..Default::default() };
        let names: Vec<String> = ["A", "B", "C"].map(String::from).to_vec();
        assert_eq!(f.per_joint(&names), vec![(0.1, 0.02); 3]);
        f.viscous_per_joint.insert("B".into(), 5.0);
        let p = f.per_joint(&names);
        assert_eq!(p, vec![(0.1, 0.02), (0.1, 5.0), (0.1, 0.02)]);
        let c = SandboxConfig {
            perturbation: PerturbationConfig { friction: f, ..Default::default() },
            ..Default::default()
        };
        c.validate().unwrap();
    }
}
