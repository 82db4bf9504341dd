//! The unit of each numeric config key, for axis labels (`sweep.png` plots a metric against a
//! varied key). The same units are written in the comments of `assets/sandbox.toml`; a test
//! checks that each entry here appears in the comment above its key there.

/// `(key path, unit as printed)`. Keys not listed are dimensionless or have no plot use.
const KEY_UNITS: &[(&str, &str)] = &[
    ("controller.k_pv", "1/s²"),
    ("controller.k_dv", "1/s"),
    ("controller.k_domega", "1/s"),
    ("controller.k_d", "1/s"),
    ("controller.right_hand.k_hp", "1/s²"),
    ("controller.right_hand.k_hv", "1/s"),
    ("controller.right_hand.k_ho", "1/s²"),
    ("controller.right_hand.k_hw", "1/s"),
    ("controller.left_hand.k_hp", "1/s²"),
    ("controller.left_hand.k_hv", "1/s"),
    ("controller.left_hand.k_ho", "1/s²"),
    ("controller.left_hand.k_hw", "1/s"),
    ("wall.offset", "m"),
    ("wall.stiffness", "N/m"),
    ("wall.damping", "N·s/m"),
    ("wall.thickness", "m"),
    ("wall.size", "m"),
    ("wall.friction_stiffness", "N/m"),
    ("wall.friction_damping", "N·s/m"),
    ("simulation.dt", "s"),
    ("simulation.duration", "s"),
    ("simulation.gravity", "m/s²"),
    ("simulation.foot_drift_limit", "m"),
    ("simulation.joint_limit_margin", "rad"),
    ("render.width", "px"),
    ("render.height", "px"),
    ("render.camera.fov_deg", "deg"),
    ("render.camera.eye", "m"),
    ("render.camera.target", "m"),
];

/// The unit of a config key (`"wall.stiffness"` → `"N/m"`); an index (`k_pv[1]`) is ignored.
pub fn key_unit(key: &str) -> Option<&'static str> {
    let key = key.split('[').next().unwrap_or(key).trim();
    KEY_UNITS.iter().find(|(k, _)| *k == key).map(|(_, u)| *u)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The comment lines right above `key = ...` inside `[section]` of the shipped config.
    fn comment_above(toml: &str, key: &str) -> Option<String> {
        let (section, leaf) = key.rsplit_once('.').unwrap();
        let mut in_section = false;
        let mut comment = Vec::new();
        for line in toml.lines() {
            let l = line.trim();
            if l.starts_with('[') {
                in_section = l == format!("[{section}]");
                comment.clear();
            } else if let Some(c) = l.strip_prefix('#') {
                comment.push(c.trim().to_string());
            } else if in_section && l.split('=').next().map(str::trim) == Some(leaf) {
                return Some(comment.join(" "));
            } else {
                comment.clear();
            }
        }
        None
    }

    #[test]
    fn units_match_the_shipped_config_comments() {
        let toml = include_str!("../../../../assets/sandbox.toml");
        let mut checked = 0;
        for (key, unit) in KEY_UNITS {
            let comment = comment_above(toml, key).unwrap_or_else(|| panic!("{key} is not in assets/sandbox.toml"));
            if comment.is_empty() {
                continue; // e.g. the left hand repeats the right hand's keys without comments
            }
            // The file is ASCII: 1/s^2, N s/m, degrees.
            let written = unit.replace('²', "^2").replace('·', " ").replace("deg", "degree");
            assert!(comment.contains(&written), "{key}: unit {unit:?} ({written:?}) is not in its comment {comment:?}");
            checked += 1;
        }
        assert!(checked >= 15, "{checked}");
        assert_eq!(key_unit("wall.stiffness"), Some("N/m"));
        assert_eq!(key_unit("controller.k_pv[1]"), Some("1/s²"));
        assert_eq!(key_unit("controller.k_hf"), None);
    }
}
