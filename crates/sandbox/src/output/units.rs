//! Units of logged channels and summary metrics, read from their names.
//!
//! Every column of `timeseries.csv` (counts, ratios and codes aside) and every summary metric
//! ends in its unit (`hand_err_x_mm`, `dq_RARM1_rad_s`, `rms_hand_force_error_n`): the writer
//! names a channel `<quantity>_<Unit::suffix>`, and [`unit_of`] reads the unit back. The
//! recorder's tests check that every CSV column it writes has a unit this module knows (or is
//! one of the known dimensionless ones), so the plots
//! (`sandbox plot`, `fig2.png`, `sweep.png`) can label their axes from the header alone.

/// A physical unit that a channel name can end in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Unit {
    /// Seconds, `_s`.
    Second,
    /// Metres, `_m`.
    Metre,
    /// Millimetres, `_mm`.
    Millimetre,
    /// Newtons, `_n`.
    Newton,
    /// Newton metres, `_nm`.
    NewtonMetre,
    /// Radians, `_rad`.
    Radian,
    /// Radians per second, `_rad_s`.
    RadianPerSecond,
    /// Millimetres per second, `_mm_s` (the hand's slip over the wall).
    MillimetrePerSecond,
    /// Angular momentum, kg·m²/s, `_kgm2s`.
    KilogramSquareMetrePerSecond,
}

/// Name suffixes, longest first where one ends another (`_rad_s` and `_mm_s` before `_s`, `_mm`
/// and `_nm` before `_m`), so the first match is the right one.
const SUFFIXES: [(&str, Unit); 9] = [
    ("_rad_s", Unit::RadianPerSecond),
    ("_mm_s", Unit::MillimetrePerSecond),
    ("_kgm2s", Unit::KilogramSquareMetrePerSecond),
    ("_rad", Unit::Radian),
    ("_mm", Unit::Millimetre),
    ("_nm", Unit::NewtonMetre),
    ("_m", Unit::Metre),
    ("_n", Unit::Newton),
    ("_s", Unit::Second),
];

impl Unit {
    /// The suffix a channel name in this unit ends with (`"_mm"`).
    pub const fn suffix(self) -> &'static str {
        match self {
            Unit::Second => "_s",
            Unit::Metre => "_m",
            Unit::Millimetre => "_mm",
            Unit::Newton => "_n",
            Unit::NewtonMetre => "_nm",
            Unit::Radian => "_rad",
            Unit::RadianPerSecond => "_rad_s",
            Unit::MillimetrePerSecond => "_mm_s",
            Unit::KilogramSquareMetrePerSecond => "_kgm2s",
        }
    }

    /// The unit as printed on an axis (`"mm"`, `"N·m"`, `"kg·m²/s"`).
    pub const fn symbol(self) -> &'static str {
        match self {
            Unit::Second => "s",
            Unit::Metre => "m",
            Unit::Millimetre => "mm",
            Unit::Newton => "N",
            Unit::NewtonMetre => "N·m",
            Unit::Radian => "rad",
            Unit::RadianPerSecond => "rad/s",
            Unit::MillimetrePerSecond => "mm/s",
            Unit::KilogramSquareMetrePerSecond => "kg·m²/s",
        }
    }
}

/// The unit a channel or metric name ends in, and the name without it (`"hand_err_x_mm"` →
/// `("hand_err_x", Some(Millimetre))`). Names without a unit suffix (counts such as
/// `joint_limit_violations`, ratios such as `real_time_factor`) give `None` and the whole name.
pub fn split_unit(name: &str) -> (&str, Option<Unit>) {
    for (suffix, unit) in SUFFIXES {
        if let Some(stem) = name.strip_suffix(suffix) {
            if !stem.is_empty() {
                return (stem, Some(unit));
            }
        }
    }
    (name, None)
}

/// The unit a channel or metric name ends in (see [`split_unit`]).
pub fn unit_of(name: &str) -> Option<Unit> {
    split_unit(name).1
}

/// `"quantity [unit]"`, or the quantity alone for a dimensionless one.
pub fn axis_label(quantity: &str, unit: Option<Unit>) -> String {
    match unit {
        Some(u) => format!("{quantity} [{}]", u.symbol()),
        None => quantity.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suffixes_round_trip_and_the_longest_wins() {
        for (suffix, unit) in SUFFIXES {
            assert_eq!(unit.suffix(), suffix);
            assert_eq!(split_unit(&format!("x{suffix}")), ("x", Some(unit)));
        }
        assert_eq!(split_unit("dq_RARM1_rad_s"), ("dq_RARM1", Some(Unit::RadianPerSecond)));
        assert_eq!(split_unit("tau_RARM1_nm"), ("tau_RARM1", Some(Unit::NewtonMetre)));
        assert_eq!(split_unit("hand_err_x_mm"), ("hand_err_x", Some(Unit::Millimetre)));
        assert_eq!(split_unit("hand_y_m"), ("hand_y", Some(Unit::Metre)));
        assert_eq!(split_unit("q_LARM4_rad"), ("q_LARM4", Some(Unit::Radian)));
        assert_eq!(split_unit("lc_z_kgm2s"), ("lc_z", Some(Unit::KilogramSquareMetrePerSecond)));
        assert_eq!(split_unit("t_s"), ("t", Some(Unit::Second)));
        assert_eq!(split_unit("wall_slip_z_mm_s"), ("wall_slip_z", Some(Unit::MillimetrePerSecond)));
        assert_eq!(split_unit("joint_limit_violations"), ("joint_limit_violations", None));
        assert_eq!(split_unit("_mm"), ("_mm", None), "a bare suffix names no quantity");
        assert_eq!(axis_label("time", Some(Unit::Second)), "time [s]");
        assert_eq!(axis_label("steps", None), "steps");
    }

    /// The writer's side: every column the recorder writes ends in a unit this module reads,
    /// except the counts, ratios and codes; so does every column of the Fig. 2 table, which must be CSV
    /// columns (`sandbox plot` redraws Fig. 2's panels from the log).
    #[test]
    fn every_logged_channel_has_a_unit() {
        let rec = crate::output::Recorder::new(crate::output::Channels::shipped(), None, 1).unwrap();
        let header = rec.csv_header();
        // Counts, ratios and codes (the feasibility report's and the contact QP's columns).
        let dimensionless = |name: &str| {
            ["joint_limit_violations", "torque_ratio_max", "speed_ratio_max", "torque_over_limit_joints"]
                .contains(&name)
                || name.starts_with("qp_")
                || name.ends_with("_friction_use")
                || name.ends_with("_torsion_use")
                || name == "wall_sticking"
        };
        for name in &header {
            if dimensionless(name) {
                assert_eq!(unit_of(name), None, "CSV column {name} is read as having a unit");
            } else {
                assert!(unit_of(name).is_some(), "CSV column {name} has no unit suffix");
            }
        }
        let fig2 = crate::output::fig2_table(rec.series());
        for name in fig2.names() {
            assert!(header.iter().any(|h| h == name), "Fig. 2 channel {name} is not a CSV column");
            assert!(unit_of(name).is_some(), "{name}");
        }
        assert_eq!(fig2.names().count(), 1 + 3 * 3 + 1 + 20);
    }
}
