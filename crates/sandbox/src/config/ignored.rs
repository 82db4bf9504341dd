//! Settings that a config may hold but the run it describes does not use: each is worth a
//! warning, since a user who changed it expects it to act.
//!
//! A setting counts as set when it differs from the shipped value ([`SandboxConfig::default`],
//! `assets/sandbox.toml`): the merged config holds every key, and a key left at the shipped value
//! cannot have been meant to change anything.

use rns_control::controller::{Distribution, FrictionCompensation, HandGains};

use super::{Engine, SandboxConfig};

/// One sentence per setting of `config` that its run ignores, naming the key and what would make
/// it act; empty when every changed setting is used.
pub fn ignored_settings(config: &SandboxConfig) -> Vec<String> {
    let shipped = SandboxConfig::default();
    let mut out = Vec::new();
    if config.controller.distribution == Distribution::PseudoInverse && config.controller.qp != shipped.controller.qp {
        out.push(
            "controller.qp.* differs from the shipped values, but controller.distribution = \"pseudo-inverse\" \
             does not use the contact QP; set controller.distribution = \"qp\" for it to act"
                .to_string(),
        );
    }
    if config.simulation.engine == Engine::Exact {
        for (key, value, default) in [
            ("simulation.substeps", config.simulation.substeps, shipped.simulation.substeps),
            ("simulation.solver_iterations", config.simulation.solver_iterations, shipped.simulation.solver_iterations),
        ] {
            if value != default {
                out.push(format!(
                    "{key} = {value} is a Rapier setting; simulation.engine = \"exact\" ignores it \
                     (one exact step per control step)"
                ));
            }
        }
    }
    for (name, hand, shipped_hand) in [
        ("right_hand", &config.controller.right_hand, &shipped.controller.right_hand),
        ("left_hand", &config.controller.left_hand, &shipped.controller.left_hand),
    ] {
        if uses_no_friction_coefficient(hand) && hand.friction_coefficient != shipped_hand.friction_coefficient {
            out.push(format!(
                "controller.{name}.friction_coefficient = {} is used only by friction_compensation = \"model\" \
                 (this run has friction_compensation = \"{}\")",
                hand.friction_coefficient,
                format!("{:?}", hand.friction_compensation).to_lowercase()
            ));
        }
    }
    out
}

fn uses_no_friction_coefficient(hand: &HandGains) -> bool {
    hand.friction_compensation != FrictionCompensation::Model
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_config_ignores_nothing() {
        assert!(ignored_settings(&SandboxConfig::default()).is_empty());
    }

    #[test]
    fn each_ignored_setting_is_named() {
        let mut c = SandboxConfig::default();
        c.controller.qp.cop_margin += 0.001;
        c.simulation.engine = Engine::Exact;
        c.simulation.substeps += 1;
        c.controller.right_hand.friction_coefficient = 0.5;
        let w = ignored_settings(&c);
        assert_eq!(w.len(), 3, "{w:?}");
        assert!(w[0].starts_with("controller.qp.*") && w[0].contains("distribution = \"qp\""), "{}", w[0]);
        assert!(w[1].starts_with("simulation.substeps = ") && w[1].contains("exact"), "{}", w[1]);
        assert!(
            w[2].contains("controller.right_hand.friction_coefficient = 0.5") && w[2].contains("\"off\""),
            "{}",
            w[2]
        );
        // Each is used, so none is named: the QP, Rapier, the model compensation.
        c.controller.distribution = Distribution::Qp;
        c.simulation.engine = Engine::Rapier;
        c.controller.right_hand.friction_compensation = FrictionCompensation::Model;
        assert!(ignored_settings(&c).is_empty());
    }
}
