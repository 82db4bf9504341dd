//! The task description of the paper's scenario, as data (deserialised from the `[task]` table of
//! the config TOML): per-axis piecewise quintic timelines of offsets from the initial values.
//!
//! Every timeline gives *offsets from the value measured at t = 0* (CoM position, hand
//! positions) or absolute values (hand push force, which starts at 0 N). Segments are contiguous:
//! the first starts at 0, each starts where the previous ended; after the last one the final
//! value is held.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::trajectory::{Axes3, Sample3, Timeline};

/// Shortest allowed segment, s (the paper's 1 ms control step).
pub const MIN_SEGMENT_DURATION: f64 = 1e-3;

/// One quintic segment: from the previous segment's end value (0 for the first) to `to`, over
/// `[start, end]` seconds, with zero velocity and acceleration at both ends.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentSpec {
    /// Segment start time, s.
    pub start: f64,
    /// Segment end time, s (> start).
    pub end: f64,
    /// Value reached at `end` (offset from initial, or absolute for forces).
    pub to: f64,
}

/// Timelines of the three world axes; an empty list holds the initial value.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AxesSpec {
    pub x: Vec<SegmentSpec>,
    pub y: Vec<SegmentSpec>,
    pub z: Vec<SegmentSpec>,
}

/// Which rows of a hand are controlled (`task.right_hand.axes`, `task.left_hand.axes`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HandAxes {
    /// The three translational rows (the paper's interpretation for HOAP-2's 4-joint arms):
    /// `J_H`, `M_H`, `S_H` of eqs. (10)–(14) use the translational rows, no moment.
    #[default]
    Position,
    /// All six rows: the position as with `position`, and the hand's orientation held at its
    /// value at t = 0 (motion-controlled, zero moment reference). Needs at least six joints
    /// between the base and the hand frame.
    Pose,
}

impl HandAxes {
    /// The config spelling (`"position"`, `"pose"`).
    pub fn as_str(self) -> &'static str {
        match self {
            HandAxes::Position => "position",
            HandAxes::Pose => "pose",
        }
    }

    /// Rows of the hand in `J_H`, `M_H` and `V̇_H`: 3 or 6.
    pub fn rows(self) -> usize {
        match self {
            HandAxes::Position => 3,
            HandAxes::Pose => 6,
        }
    }
}

/// A hand task: which frame, which rows, the position offsets and the push force timelines. The
/// default has an empty frame name, `axes = "position"` and no segments.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HandTaskSpec {
    /// Name of the hand frame in the model (`RARMEE`, `LARMEE`).
    pub frame: String,
    /// `position` (3 rows, the default) or `pose` (6 rows: the orientation is held at its value
    /// at t = 0 as well).
    pub axes: HandAxes,
    /// Position offsets from the initial hand position, m (motion-controlled axes).
    pub position: AxesSpec,
    /// Force the hand applies to the environment, N (force-controlled axes). The wrench on the
    /// robot used in the equations is its negative.
    pub push_force: AxesSpec,
}

/// The whole task: CoM, both hands, both feet.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TaskSpec {
    /// CoM position offsets from the initial CoM, m.
    pub com: AxesSpec,
    pub right_hand: HandTaskSpec,
    pub left_hand: HandTaskSpec,
    /// Names of the two foot (sole) frames, right then left.
    pub feet: [String; 2],
}

fn out_and_back(amplitude: f64) -> Vec<SegmentSpec> {
    vec![SegmentSpec { start: 0.0, end: 5.0, to: amplitude }, SegmentSpec { start: 5.0, end: 10.0, to: 0.0 }]
}

impl Default for TaskSpec {
    /// The paper's scenario (section 4).
    fn default() -> Self {
        Self {
            com: AxesSpec { y: out_and_back(0.020), ..AxesSpec::default() },
            right_hand: HandTaskSpec {
                frame: "RARMEE".into(),
                axes: HandAxes::Position,
                position: AxesSpec { z: out_and_back(0.030), ..AxesSpec::default() },
                push_force: AxesSpec { x: out_and_back(3.0), ..AxesSpec::default() },
            },
            left_hand: HandTaskSpec { frame: "LARMEE".into(), ..HandTaskSpec::default() },
            feet: ["RLEGEE".into(), "LLEGEE".into()],
        }
    }
}

// ------------------------------------------------------------------------------------------------
// Validation and the evaluated timeline.

/// Why a [`TaskSpec`] was refused. Every variant names the key path of the offending entry
/// (e.g. `task.com.y[1]`, `task.right_hand.frame`), see [`TaskError::key`].
#[derive(Clone, Debug, PartialEq, Error)]
pub enum TaskError {
    /// A segment time or value is NaN or infinite.
    #[error("{key}: must be a finite number (got {value})")]
    NonFinite {
        /// Key path of the field, e.g. `task.com.y[0].end`.
        key: String,
        /// The value given.
        value: f64,
    },
    /// A segment does not end after it starts.
    #[error("{key}: ends at {end:?} s, not at least 1 ms after its start at {start:?} s (a segment needs a positive duration ≥ 0.001 s)")]
    NonPositiveDuration {
        /// Key path of the segment.
        key: String,
        /// Its start, s.
        start: f64,
        /// Its end, s.
        end: f64,
    },
    /// The first segment of a timeline does not start at 0 s.
    #[error("{key}: starts at {start:?} s but the first segment must start at 0.0 s")]
    FirstStart {
        /// Key path of the segment.
        key: String,
        /// Its start, s.
        start: f64,
    },
    /// A segment starts after the previous one ends.
    #[error("{key}: starts at {start:?} s but the previous segment ends at {previous_end:?} s (gap between segments)")]
    Gap {
        /// Key path of the segment.
        key: String,
        /// Its start, s.
        start: f64,
        /// End of the previous segment, s.
        previous_end: f64,
    },
    /// A segment starts before the previous one ends.
    #[error("{key}: starts at {start:?} s but the previous segment ends at {previous_end:?} s (segments overlap)")]
    Overlap {
        /// Key path of the segment.
        key: String,
        /// Its start, s.
        start: f64,
        /// End of the previous segment, s.
        previous_end: f64,
    },
    /// A frame name is empty.
    #[error("{key}: empty frame name; give the name of a frame of the model (e.g. `{example}`)")]
    EmptyFrame {
        /// Key path of the frame name.
        key: &'static str,
        /// The frame the shipped HOAP-2 model uses there.
        example: &'static str,
    },
    /// Two end links name the same frame.
    #[error("{key}: frame `{frame}` is already used by {other}; each end link needs its own frame")]
    DuplicateFrame {
        /// Key path of the later name.
        key: &'static str,
        /// The repeated frame name.
        frame: String,
        /// Key path of the earlier name.
        other: &'static str,
    },
}

impl TaskError {
    /// The key path of the offending entry.
    pub fn key(&self) -> &str {
        match self {
            Self::NonFinite { key, .. }
            | Self::NonPositiveDuration { key, .. }
            | Self::FirstStart { key, .. }
            | Self::Gap { key, .. }
            | Self::Overlap { key, .. } => key,
            Self::EmptyFrame { key, .. } | Self::DuplicateFrame { key, .. } => key,
        }
    }
}

impl TaskSpec {
    /// The four end-link frame names with their key paths, in the order right foot, left foot,
    /// right hand, left hand. The controller looks each up in the model and reports a missing
    /// one under its key.
    pub fn frame_names(&self) -> [(&'static str, &str); 4] {
        [
            ("task.feet[0]", self.feet[0].as_str()),
            ("task.feet[1]", self.feet[1].as_str()),
            ("task.right_hand.frame", self.right_hand.frame.as_str()),
            ("task.left_hand.frame", self.left_hand.frame.as_str()),
        ]
    }

    /// Checks the whole task without keeping the timeline (see [`TaskTimeline::from_spec`]).
    pub fn validate(&self) -> Result<(), TaskError> {
        TaskTimeline::from_spec(self).map(|_| ())
    }
}

/// The desired values of one hand at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HandDesired {
    /// Position offset from the hand position at t = 0, m, world axes.
    pub position: Vector3<f64>,
    /// Its velocity, m/s.
    pub velocity: Vector3<f64>,
    /// Its acceleration, m/s².
    pub acceleration: Vector3<f64>,
    /// Force the hand applies to the environment, N (the wrench on the robot is its negative).
    pub push_force: Vector3<f64>,
}

/// All desired task values at one instant (paper section 4: `r_c^des`, `x_H^des`, `f_H^des`
/// as offsets from t = 0).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TaskDesired {
    /// CoM position offset from the CoM at t = 0, with velocity and acceleration (m, m/s, m/s²).
    pub com: Sample3,
    /// Right hand, then left hand.
    pub hands: [HandDesired; 2],
}

/// The evaluated timelines of one hand.
#[derive(Clone, Debug, PartialEq)]
pub struct HandTimeline {
    /// Position offsets, m.
    pub position: Axes3,
    /// Push force, N.
    pub push_force: Axes3,
}

/// The validated, evaluable task: every [`AxesSpec`] of a [`TaskSpec`] turned into rest-to-rest
/// quintic timelines starting from 0. [`desired`](Self::desired) allocates nothing.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskTimeline {
    com: Axes3,
    hands: [HandTimeline; 2],
}

impl TaskTimeline {
    /// Validates `spec` and builds its timelines. Every segment must have finite `start`, `end`
    /// and `to`, `end > start`; the first segment of each axis starts at 0 s and each later one
    /// exactly where the previous one ends. Frame names must be non-empty and distinct (whether
    /// they exist is checked against the model by the controller, see
    /// [`TaskSpec::frame_names`]). The first problem found is returned, naming its key.
    pub fn from_spec(spec: &TaskSpec) -> Result<Self, TaskError> {
        let hand = |key: &str, h: &HandTaskSpec| -> Result<HandTimeline, TaskError> {
            Ok(HandTimeline {
                position: axes(&format!("{key}.position"), &h.position)?,
                push_force: axes(&format!("{key}.push_force"), &h.push_force)?,
            })
        };
        let timeline = Self {
            com: axes("task.com", &spec.com)?,
            hands: [hand("task.right_hand", &spec.right_hand)?, hand("task.left_hand", &spec.left_hand)?],
        };
        let examples = ["RLEGEE", "LLEGEE", "RARMEE", "LARMEE"];
        let names = spec.frame_names();
        for (i, &(key, name)) in names.iter().enumerate() {
            if name.trim().is_empty() {
                return Err(TaskError::EmptyFrame { key, example: examples[i] });
            }
            if let Some(&(other, _)) = names[..i].iter().find(|(_, n)| *n == name) {
                return Err(TaskError::DuplicateFrame { key, frame: name.to_string(), other });
            }
        }
        Ok(timeline)
    }

    /// The desired task values at time `t` (s). Before 0 the initial values hold, after
    /// [`end_time`](Self::end_time) the final ones, with zero velocity and acceleration.
    pub fn desired(&self, t: f64) -> TaskDesired {
        let hand = |h: &HandTimeline| {
            let p = h.position.sample(t);
            HandDesired {
                position: p.position,
                velocity: p.velocity,
                acceleration: p.acceleration,
                push_force: h.push_force.sample(t).position,
            }
        };
        TaskDesired { com: self.com.sample(t), hands: [hand(&self.hands[0]), hand(&self.hands[1])] }
    }

    /// The last segment end over all axes, s (0 when no axis has a segment).
    pub fn end_time(&self) -> f64 {
        let all = [
            &self.com,
            &self.hands[0].position,
            &self.hands[0].push_force,
            &self.hands[1].position,
            &self.hands[1].push_force,
        ];
        all.iter().filter_map(|a| a.end_time()).fold(0.0, f64::max)
    }

    /// The CoM offset timelines.
    pub fn com(&self) -> &Axes3 {
        &self.com
    }

    /// The timelines of hand `i` (0 = right, 1 = left).
    ///
    /// # Panics
    /// If `i > 1`.
    pub fn hand(&self, i: usize) -> &HandTimeline {
        &self.hands[i]
    }
}

/// Builds the three axes under `key` (e.g. `task.com`), each starting from 0.
fn axes(key: &str, spec: &AxesSpec) -> Result<Axes3, TaskError> {
    Ok(Axes3 {
        x: axis(&format!("{key}.x"), &spec.x)?,
        y: axis(&format!("{key}.y"), &spec.y)?,
        z: axis(&format!("{key}.z"), &spec.z)?,
    })
}

/// Builds one axis under `key` (e.g. `task.com.y`) from 0, checking every segment.
fn axis(key: &str, segments: &[SegmentSpec]) -> Result<Timeline, TaskError> {
    let mut timeline = Timeline::new(0.0);
    for (i, seg) in segments.iter().enumerate() {
        let key = format!("{key}[{i}]");
        for (field, value) in [("start", seg.start), ("end", seg.end), ("to", seg.to)] {
            if !value.is_finite() {
                return Err(TaskError::NonFinite { key: format!("{key}.{field}"), value });
            }
        }
        let previous_end = timeline.end_time();
        match previous_end {
            None if seg.start != 0.0 => return Err(TaskError::FirstStart { key, start: seg.start }),
            Some(previous_end) if seg.start > previous_end => {
                return Err(TaskError::Gap { key, start: seg.start, previous_end })
            }
            Some(previous_end) if seg.start < previous_end => {
                return Err(TaskError::Overlap { key, start: seg.start, previous_end })
            }
            _ => {}
        }
        // A quintic over a vanishing interval has unbounded derivatives (∝ 1/T²): 1 ms, the
        // paper's control step, is the shortest segment a controller can follow.
        if seg.end - seg.start < MIN_SEGMENT_DURATION {
            return Err(TaskError::NonPositiveDuration { key, start: seg.start, end: seg.end });
        }
        // Finite, contiguous, positive duration, starting at the chain's final value: everything
        // `push_rest_to_rest` checks has been checked above under the key.
        timeline.push_rest_to_rest(seg.start, seg.end, seg.to).expect("segment validated above");
    }
    Ok(timeline)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seg(start: f64, end: f64, to: f64) -> SegmentSpec {
        SegmentSpec { start, end, to }
    }

    fn err(spec: &TaskSpec) -> TaskError {
        TaskTimeline::from_spec(spec).expect_err("spec must be refused")
    }

    #[test]
    fn default_scenario_values() {
        let tl = TaskTimeline::from_spec(&TaskSpec::default()).unwrap();
        assert_eq!(tl.end_time(), 10.0);
        // At a knot the later segment starts exactly at the previous target, and after the last
        // segment its target is held: these are exact.
        let d5 = tl.desired(5.0);
        assert_eq!(d5.com.position, Vector3::new(0.0, 0.020, 0.0));
        assert_eq!(d5.hands[0].position, Vector3::new(0.0, 0.0, 0.030));
        assert_eq!(d5.hands[0].push_force, Vector3::new(3.0, 0.0, 0.0));
        assert_eq!(d5.com.velocity, Vector3::zeros());
        assert_eq!(d5.hands[1], HandDesired::default());
        for t in [10.0, 10.001, 12.0, 1e6] {
            let d = tl.desired(t);
            assert_eq!(d.com, Sample3::default(), "t = {t}");
            assert_eq!(d.hands, [HandDesired::default(); 2], "t = {t}");
        }
        // t = 0 and before: the initial (zero) offsets.
        assert_eq!(tl.desired(0.0), TaskDesired::default());
        assert_eq!(tl.desired(-1.0), TaskDesired::default());
        // Half-way through a rest-to-rest quintic: half the step, peak speed 15/8 · Δ/T.
        let d = tl.desired(2.5);
        assert!((d.com.position.y - 0.010).abs() < 1e-15);
        assert!((d.com.velocity.y - 15.0 / 8.0 * 0.020 / 5.0).abs() < 1e-15);
        assert!((d.hands[0].push_force.x - 1.5).abs() < 1e-14);
        let d = tl.desired(7.5);
        assert!((d.hands[0].position.z - 0.015).abs() < 1e-15);
        assert!((d.com.velocity.y + 15.0 / 8.0 * 0.020 / 5.0).abs() < 1e-15);
        // Motion only on the axes the paper moves.
        assert_eq!(d.com.position.x, 0.0);
        assert_eq!(d.hands[0].position.x, 0.0);
        assert_eq!(d.hands[0].push_force.z, 0.0);
    }

    #[test]
    fn default_scenario_is_continuous() {
        let tl = TaskTimeline::from_spec(&TaskSpec::default()).unwrap();
        // Steps of 1 ms: the CoM y acceleration peaks at 10/√3 · Δ/T² ≈ 4.6e-3 m/s² and the jerk
        // at 60 Δ/T³ ≈ 9.6e-3 m/s³, so consecutive samples differ by < 1e-5 in every component
        // (the force, 150× larger, by < 2e-3); a jump at 0, 5 or 10 s would show.
        let mut prev = tl.desired(-0.001);
        for k in 0..=11_000 {
            let d = tl.desired(k as f64 * 0.001);
            assert!((d.com.position - prev.com.position).norm() < 1e-5);
            assert!((d.com.velocity - prev.com.velocity).norm() < 1e-5);
            assert!((d.com.acceleration - prev.com.acceleration).norm() < 1e-5);
            assert!((d.hands[0].push_force - prev.hands[0].push_force).norm() < 2e-3);
            prev = d;
        }
    }

    #[test]
    fn frame_names_in_end_link_order() {
        let spec = TaskSpec::default();
        assert_eq!(
            spec.frame_names(),
            [
                ("task.feet[0]", "RLEGEE"),
                ("task.feet[1]", "LLEGEE"),
                ("task.right_hand.frame", "RARMEE"),
                ("task.left_hand.frame", "LARMEE"),
            ]
        );
        assert_eq!(spec.validate(), Ok(()));
    }

    #[test]
    fn overlap_names_the_key() {
        let mut spec = TaskSpec::default();
        spec.com.y = vec![seg(0.0, 5.0, 0.02), seg(4.0, 10.0, 0.0)];
        let e = err(&spec);
        assert_eq!(e.key(), "task.com.y[1]");
        assert_eq!(
            e.to_string(),
            "task.com.y[1]: starts at 4.0 s but the previous segment ends at 5.0 s (segments overlap)"
        );
    }

    #[test]
    fn gap_names_the_key() {
        let mut spec = TaskSpec::default();
        spec.right_hand.push_force.x = vec![seg(0.0, 5.0, 3.0), seg(6.0, 10.0, 0.0)];
        let e = err(&spec);
        assert_eq!(e.key(), "task.right_hand.push_force.x[1]");
        assert_eq!(
            e.to_string(),
            "task.right_hand.push_force.x[1]: starts at 6.0 s but the previous segment ends at 5.0 s \
             (gap between segments)"
        );
    }

    #[test]
    fn non_positive_duration_names_the_key() {
        let mut spec = TaskSpec::default();
        spec.left_hand.position.z = vec![seg(0.0, 0.0, 0.01)];
        let e = err(&spec);
        assert_eq!(e.key(), "task.left_hand.position.z[0]");
        assert!(e.to_string().contains("positive duration"), "{e}");
        spec.left_hand.position.z = vec![seg(0.0, 2.0, 0.01), seg(2.0, 1.0, 0.0)];
        let e = err(&spec);
        assert_eq!(
            e,
            TaskError::NonPositiveDuration { key: "task.left_hand.position.z[1]".into(), start: 2.0, end: 1.0 }
        );
        assert_eq!(
            e.to_string(),
            "task.left_hand.position.z[1]: ends at 1.0 s, not at least 1 ms after its start at 2.0 s \
             (a segment needs a positive duration ≥ 0.001 s)"
        );
    }

    #[test]
    fn non_finite_names_the_field() {
        for (field, value) in [("start", f64::NAN), ("end", f64::INFINITY), ("to", f64::NAN)] {
            let mut spec = TaskSpec::default();
            let mut s = seg(5.0, 10.0, 0.0);
            match field {
                "start" => s.start = value,
                "end" => s.end = value,
                _ => s.to = value,
            }
            spec.right_hand.position.z[1] = s;
            let e = err(&spec);
            assert_eq!(e.key(), format!("task.right_hand.position.z[1].{field}"));
            assert!(e.to_string().contains("must be a finite number"), "{e}");
            assert!(e.to_string().contains(&format!("{value}")), "{e}");
        }
    }

    #[test]
    fn first_segment_must_start_at_zero() {
        let mut spec = TaskSpec::default();
        spec.com.x = vec![seg(1.0, 2.0, 0.01)];
        let e = err(&spec);
        assert_eq!(e, TaskError::FirstStart { key: "task.com.x[0]".into(), start: 1.0 });
        assert_eq!(e.to_string(), "task.com.x[0]: starts at 1.0 s but the first segment must start at 0.0 s");
        spec.com.x = vec![seg(-1.0, 2.0, 0.01)];
        assert_eq!(err(&spec).key(), "task.com.x[0]");
    }

    #[test]
    fn empty_frame_names_the_key() {
        let mut spec = TaskSpec::default();
        spec.right_hand.frame = String::new();
        let e = err(&spec);
        assert_eq!(e.key(), "task.right_hand.frame");
        assert!(e.to_string().starts_with("task.right_hand.frame: empty frame name"), "{e}");
        let mut spec = TaskSpec::default();
        spec.feet[1] = "  ".into();
        assert_eq!(err(&spec).key(), "task.feet[1]");
    }

    #[test]
    fn duplicate_frame_names_both_keys() {
        let mut spec = TaskSpec::default();
        spec.left_hand.frame = "RARMEE".into();
        let e = err(&spec);
        assert_eq!(e.key(), "task.left_hand.frame");
        assert_eq!(
            e.to_string(),
            "task.left_hand.frame: frame `RARMEE` is already used by task.right_hand.frame; each end \
             link needs its own frame"
        );
    }

    #[test]
    fn hand_axes_from_toml() {
        let spec: HandTaskSpec = toml::from_str("frame = \"RARMEE\"").unwrap();
        assert_eq!(spec.axes, HandAxes::Position, "the default is the paper's 3 rows");
        assert_eq!(spec.axes.rows(), 3);
        let spec: HandTaskSpec = toml::from_str("frame = \"RARMEE\"\naxes = \"pose\"").unwrap();
        assert_eq!((spec.axes, spec.axes.rows(), spec.axes.as_str()), (HandAxes::Pose, 6, "pose"));
        // Written back as the same lowercase string.
        let text = toml::to_string(&spec).unwrap();
        assert!(text.contains("axes = \"pose\""), "{text}");
        // An unknown value names the allowed ones.
        let e = toml::from_str::<HandTaskSpec>("axes = \"orientation\"").unwrap_err().to_string();
        assert!(e.contains("orientation") && e.contains("`position`") && e.contains("`pose`"), "{e}");
        let e = toml::from_str::<HandTaskSpec>("axes = \"Pose\"").unwrap_err().to_string();
        assert!(e.contains("`pose`"), "{e}");
    }

    #[test]
    fn spec_from_toml_round_trips_into_a_timeline() {
        // The sandbox reads `[task]` from TOML; a custom single-axis task parses and evaluates.
        let text = r#"
            feet = ["RLEGEE", "LLEGEE"]
            [com]
            x = [{ start = 0.0, end = 2.0, to = -0.01 }, { start = 2.0, end = 3.0, to = 0.0 }]
            [right_hand]
            frame = "RARMEE"
            [left_hand]
            frame = "LARMEE"
        "#;
        let spec: TaskSpec = toml::from_str(text).unwrap();
        let tl = TaskTimeline::from_spec(&spec).unwrap();
        assert_eq!(tl.end_time(), 3.0);
        assert_eq!(tl.desired(2.0).com.position, Vector3::new(-0.01, 0.0, 0.0));
        assert_eq!(tl.desired(2.0).hands[0], HandDesired::default());
        // A task with no segments at all holds everything and ends at 0.
        let still = TaskSpec { com: AxesSpec::default(), ..spec };
        assert_eq!(TaskTimeline::from_spec(&still).unwrap().end_time(), 0.0);
    }
}
