//! The controller's two sections of a configuration file, `[controller]` and `[task]`, read on
//! their own: what a program that drives [`RnsController`](super::RnsController) without the
//! sandbox (the Python bindings, `crates/rns-py`) needs of a sandbox config.
//!
//! Both sections deserialise into the same types the sandbox's config holds
//! ([`Gains`], [`TaskSpec`]): the same keys, the same unknown-key errors, the same defaults
//! ([`Gains::default`] and [`TaskSpec::default`] are the shipped `assets/sandbox.toml`'s values,
//! except the frame names: a frame the document does not name is empty, as in the shipped file,
//! for [`ControllerSections::fill_frames`] to give), and the same checks ([`Gains::validate`],
//! [`TaskTimeline::from_spec`]). Every other table of the document is ignored.

use serde::Deserialize;

use super::{ControllerError, Gains};
use crate::task::TaskSpec;

/// `[controller]` and `[task]` of one configuration document, validated.
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerSections {
    /// `[controller]`: the gains (eqs. 8, 9, 11, 12, 14), the distribution and the QP settings.
    pub gains: Gains,
    /// `[task]`: the CoM, hand and foot timelines and frames.
    pub task: TaskSpec,
}

impl ControllerSections {
    /// Parses TOML text; `origin` (a file path, `<dict>`) names the document in errors. A missing
    /// section or key takes its default.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self, ControllerError> {
        let table: toml::Table =
            text.parse().map_err(|e: toml::de::Error| config_error(origin, e.to_string().trim_end()))?;
        Self::from_toml_table(table, origin)
    }

    /// The sections of a parsed document (the top-level table).
    pub fn from_toml_table(mut table: toml::Table, origin: &str) -> Result<Self, ControllerError> {
        let mut section = |name: &str| -> Result<toml::Value, ControllerError> {
            match table.remove(name) {
                None => Ok(toml::Value::Table(toml::Table::new())),
                Some(v @ toml::Value::Table(_)) => Ok(v),
                Some(other) => {
                    Err(config_error(origin, &format!("[{name}] must be a table, not a {}", other.type_str())))
                }
            }
        };
        let gains = Gains::deserialize(with_defaults(section("controller")?, &Gains::default()))
            .map_err(|e| config_error(origin, &format!("[controller]: {}", e.message())))?;
        // The shipped file's task, whose frame names are empty.
        let mut shipped_task = TaskSpec { feet: [String::new(), String::new()], ..TaskSpec::default() };
        shipped_task.right_hand.frame.clear();
        shipped_task.left_hand.frame.clear();
        let task = TaskSpec::deserialize(with_defaults(section("task")?, &shipped_task))
            .map_err(|e| config_error(origin, &format!("[task]: {}", e.message())))?;
        gains.validate()?;
        Ok(Self { gains, task })
    }

    /// Gives the end-link frames the task leaves empty (`task.feet`, `task.<hand>.frame`), as the
    /// sandbox does from the robot profile: `feet` right then left, `hands` right then left.
    pub fn fill_frames(&mut self, feet: [&str; 2], hands: [&str; 2]) {
        for (given, name) in self.task.feet.iter_mut().zip(feet) {
            if given.is_empty() {
                *given = name.to_string();
            }
        }
        for (given, name) in [&mut self.task.right_hand.frame, &mut self.task.left_hand.frame].into_iter().zip(hands) {
            if given.is_empty() {
                *given = name.to_string();
            }
        }
    }
}

/// `given` with every key it lacks taken from `defaults` at any depth (a table in both is merged,
/// any other value given replaces the default whole): the sandbox's merge of the shipped file
/// under a config, so that a hand table that gives only `push_force` keeps the default position.
fn with_defaults<T: serde::Serialize>(given: toml::Value, defaults: &T) -> toml::Value {
    fn merge(into: &mut toml::Table, defaults: toml::Table) {
        for (key, value) in defaults {
            match into.get_mut(&key) {
                None => {
                    into.insert(key, value);
                }
                Some(toml::Value::Table(given)) => {
                    if let toml::Value::Table(d) = value {
                        merge(given, d);
                    }
                }
                Some(_) => {}
            }
        }
    }
    let (toml::Value::Table(mut given), Ok(toml::Value::Table(d))) = (given, toml::Value::try_from(defaults)) else {
        unreachable!("a section is a table and the defaults serialise to one")
    };
    merge(&mut given, d);
    toml::Value::Table(given)
}

fn config_error(origin: &str, message: &str) -> ControllerError {
    ControllerError::Config { origin: origin.to_string(), message: message.to_string() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::Distribution;

    #[test]
    fn missing_sections_are_the_defaults_and_other_tables_are_ignored() {
        let mut s = ControllerSections::from_toml_str("[wall]\nstiffness = 5.0\n", "<text>").unwrap();
        assert_eq!(s.gains, Gains::default());
        assert_eq!(s.task.feet, ["", ""]);
        s.fill_frames(["RLEGEE", "LLEGEE"], ["RARMEE", "LARMEE"]);
        assert_eq!(s.task, TaskSpec::default());
    }

    #[test]
    fn keys_are_read_and_unknown_keys_refused() {
        let s = ControllerSections::from_toml_str(
            "[controller]\nk_d = 4.0\ndistribution = \"qp\"\n[task.com]\ny = []\n",
            "run.toml",
        )
        .unwrap();
        assert_eq!(s.gains.k_d, 4.0);
        assert_eq!(s.gains.distribution, Distribution::Qp);
        assert!(s.task.com.y.is_empty());
        assert_eq!(s.task.right_hand.frame, "");
        let e = ControllerSections::from_toml_str("[controller]\nk_dd = 4.0\n", "run.toml").unwrap_err().to_string();
        assert!(e.contains("run.toml") && e.contains("k_dd") && e.contains("k_d"), "{e}");
        let e = ControllerSections::from_toml_str("[controller]\nk_d = -1.0\n", "run.toml").unwrap_err().to_string();
        assert!(e.contains("controller.k_d = -1"), "{e}");
        let e = ControllerSections::from_toml_str("controller = 3\n", "run.toml").unwrap_err().to_string();
        assert!(e.contains("[controller] must be a table"), "{e}");
        let mut s =
            ControllerSections::from_toml_str("[task]\nfeet = [\"\", \"L\"]\nright_hand.frame = \"H\"\n", "x").unwrap();
        s.fill_frames(["R", "X"], ["RH", "LH"]);
        assert_eq!(s.task.feet, ["R", "L"]);
        assert_eq!([s.task.right_hand.frame.as_str(), &s.task.left_hand.frame], ["H", "LH"], "given: kept");
    }
}
