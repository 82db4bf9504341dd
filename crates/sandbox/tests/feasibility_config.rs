//! The configuration of the feasibility report, the feet and the actuator limits: defaults,
//! overrides and every bad value refused with its key, its place and what is allowed.

use std::path::{Path, PathBuf};

use sandbox::config::{load_config, parse_set_arg, FeetModel, TorqueLimits};

fn shipped() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/sandbox.toml")
}

fn with(sets: &[&str]) -> Result<sandbox::config::SandboxConfig, String> {
    let sets: Vec<_> = sets.iter().map(|s| parse_set_arg(s).unwrap()).collect();
    load_config(&shipped(), &sets).map_err(|e| e.to_string())
}

#[test]
fn defaults_are_the_paper_plus_a_report() {
    let c = with(&[]).unwrap();
    assert_eq!(c.feet.model, FeetModel::Welded);
    assert_eq!(c.feet.friction, 0.5);
    assert!(c.feet.right_sole.is_empty() && c.feet.left_sole.is_empty(), "the URDF's soles");
    assert_eq!(c.simulation.torque_limits, TorqueLimits::Monitor);
    assert!(!c.feasibility.strict);
    assert!(c.robot.effort_limits.is_empty() && c.robot.velocity_limits.is_empty());
}

#[test]
fn overrides_load() {
    let c = with(&[
        "feet.model=contact",
        "feet.friction=0.8",
        "feet.right_sole=[[-0.03,-0.02],[0.05,-0.02],[0.05,0.02],[-0.03,0.02]]",
        "simulation.torque_limits=saturate",
        "robot.effort_limits={RLEG4=12.5}",
        "robot.velocity_limits={LARM1=3.0}",
        "feasibility.cop_margin=0.005",
    ])
    .unwrap();
    assert_eq!(c.feet.model, FeetModel::Contact);
    assert_eq!(c.feet.right_sole.len(), 4);
    assert_eq!(c.simulation.torque_limits, TorqueLimits::Saturate);
    assert_eq!(c.robot.effort_limits["RLEG4"], 12.5);
    // And the round trip through config_used.toml.
    let again = sandbox::config::load_config_str(&c.to_toml_string(), "config_used.toml", &[]).unwrap();
    assert_eq!(again, c);
}

#[test]
fn bad_values_name_the_key_and_what_is_allowed() {
    for (set, words) in [
        ("feet.model=glued", &["feet.model = \"glued\"", "`welded`", "`contact`"][..]),
        ("feet.friction=0", &["feet.friction = 0", "0 < friction ≤ 10"]),
        ("feet.tilt_limit=2", &["feet.tilt_limit = 2", "≤ 1 rad"]),
        ("feet.contact_frequency=-5", &["feet.contact_frequency = -5", "Hz"]),
        ("feet.left_sole=[[0,0],[1,0]]", &["feet.left_sole", "at least 3"]),
        ("feet.right_sole=[[0,0],[1,0],[0.2,0.2],[0,1]]", &["feet.right_sole", "convex"]),
        ("simulation.torque_limits=clip", &["simulation.torque_limits = \"clip\"", "`monitor`", "`saturate`"]),
        ("simulation.settle_time=-1", &["simulation.settle_time = -1", "0 ..= 10 s"]),
        ("feasibility.cop_margin=0.2", &["feasibility.cop_margin = 0.2", "< 0.1 m"]),
        ("feasibility.min_normal_force=-1", &["feasibility.min_normal_force = -1"]),
        ("robot.effort_limits={RLEG4=-1}", &["robot.effort_limits.RLEG4 = -1", "> 0 N·m"]),
        (
            "robot.velocity_limits={RLEG9=1}",
            &["robot.velocity_limits.RLEG9", "names no movable joint", "did you mean `RLEG1`"],
        ),
        ("feasibility.strict=yes", &["feasibility.strict", "bool"]),
    ] {
        let e = with(&[set]).expect_err(set);
        assert!(e.contains(&format!("--set {set}")), "`{set}` names the argument: {e}");
        for w in words {
            assert!(e.contains(w), "`{set}`: `{e}` should contain `{w}`");
        }
    }
}
