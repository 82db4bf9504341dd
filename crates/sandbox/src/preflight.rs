//! Checks of a config against its robot model before anything runs: what would otherwise fail
//! late, on a symptom (a joint limit after 1.5 s, `τ[0] = NaN`), fails at load time on its
//! cause, naming the config key and the limit it breaks.
//!
//! * **Standing**: the CoM of the initial posture lies over the soles (inside the convex hull of
//!   both sole polygons, in x and y). (That the robot has mass and every joint moves some is
//!   the model loader's check: `rns_control::Model::from_urdf_file_with`.)
//! * **CoM target inside the support polygon**: the desired CoM (`task.com`, offsets from the
//!   CoM at t = 0) stays, in x and y, inside the convex hull of both soles' polygons at
//!   t = 0 ([`rns_control::Model::sole_polygon`], the URDF's sole collision boxes). With the
//!   feet welded the plant would not tip over, but the robot the scenario stands for would, and
//!   the legs run into their joint limits on the way (a 0.5 m target stops on a limit after
//!   1.5 s). A model without sole boxes is not checked.
//! * **Hand targets inside the arm's reach**: every desired hand point (`task.*_hand.position`)
//!   lies within the arm's length of its shoulder. The arm's length is the sum of the distances
//!   between successive joint origins from the shoulder (the arm's first joint) to the hand
//!   frame, the most any posture can stretch it. The shoulder moves with the torso, so targets
//!   may be farther by the CoM's displacement plus [`TORSO_SLACK_M`].
//! * **Wall face reachable**: when the right hand has to push (a positive
//!   `task.right_hand.push_force.x`), the wall face `x = x_hand(0) + wall.offset` is within
//!   the same reach at the hand's height and sideways position.
//!
//! Every check is a necessary condition (a task that passes can still fail); none refuses a
//! task the controller could do.

use nalgebra::{DVector, Point3, Vector2, Vector3};
use rns_control::task::{AxesSpec, SegmentSpec, TaskSpec, TaskTimeline};
use rns_control::{Data, FrameId, JointKind, Model};

use crate::config::{ConfigError, Robot, SandboxConfig};

/// How much farther than the arm's length (plus the CoM displacement) a hand target may be
/// from the shoulder's start, m: the torso can lean and the waist move a little more than the
/// CoM.
pub const TORSO_SLACK_M: f64 = 0.03;

/// Time samples along the task (and every segment end) at which targets are checked.
const SAMPLES: usize = 1000;

/// Runs every check of the module docs; the first problem is returned as a [`ConfigError`]
/// naming its key (the loader adds the file position of that key).
pub fn check(config: &SandboxConfig, robot: &Robot) -> Result<(), ConfigError> {
    let model = &robot.model;
    check_min_normal_force(config, model.total_mass() * config.simulation.gravity)?;
    let task = robot.task(&config.task);
    let Ok(timeline) = TaskTimeline::from_spec(&task) else {
        return Ok(()); // the task's own validation reports it
    };
    let q = robot.initial_configuration(model);
    let mut data = Data::new(model);
    rns_control::update_all(model, &mut data, &q, &DVector::zeros(model.nv()));
    let times = sample_times(config);
    check_com(config, robot, &task, &data, &timeline, &times)?;
    let com_travel = times.iter().map(|&t| timeline.desired(t).com.position.norm()).fold(0.0, f64::max);
    let hands = [(&task.right_hand, 0usize, "task.right_hand"), (&task.left_hand, 1, "task.left_hand")];
    for (spec, i, key) in hands {
        let Some(frame) = model.frame_id(&spec.frame) else { continue };
        let Some(arm) = Arm::of(model, &data, frame) else { continue };
        check_hand_reach(&arm, &spec.position, key, &timeline, i, &times, com_travel)?;
        if i == 0 {
            check_wall_reach(config, &arm, &timeline, &times, com_travel)?;
        }
    }
    Ok(())
}

/// The contact QP's least normal force per sole cannot exceed half the robot's weight: two soles
/// that must each push more than that cannot hold it (every step would relax the constraint).
fn check_min_normal_force(config: &SandboxConfig, weight: f64) -> Result<(), ConfigError> {
    let f_min = config.controller.qp.min_normal_force;
    if config.controller.distribution == rns_control::controller::Distribution::Qp && f_min > 0.5 * weight {
        return Err(ConfigError::invalid(
            "controller.qp.min_normal_force",
            f_min,
            format!(
                "is more than half the robot's weight ({weight:.2} N): both soles cannot each carry that much; \
                 allowed: 0 ≤ f_min ≤ {:.2} N",
                0.5 * weight
            ),
        ));
    }
    Ok(())
}

/// Every segment end and a uniform grid over the task.
fn sample_times(config: &SandboxConfig) -> Vec<f64> {
    let t = &config.task;
    let axes: [&AxesSpec; 5] =
        [&t.com, &t.right_hand.position, &t.right_hand.push_force, &t.left_hand.position, &t.left_hand.push_force];
    let mut times: Vec<f64> = axes.iter().flat_map(|a| [&a.x, &a.y, &a.z]).flatten().map(|s| s.end).collect();
    let end = times.iter().copied().fold(0.0, f64::max);
    times.extend((0..=SAMPLES).map(|k| end * k as f64 / SAMPLES as f64));
    times.sort_by(f64::total_cmp);
    times.dedup();
    times
}

/// The segment of `axis` that sets the value at `t` (the one running, else the last one that
/// ended), with its index.
fn segment_at(axis: &[SegmentSpec], t: f64) -> Option<(usize, &SegmentSpec)> {
    let i = axis.iter().position(|s| t <= s.end).unwrap_or(axis.len().checked_sub(1)?);
    Some((i, &axis[i]))
}

/// The key (`task.com.y[0].to`) and value of the segment of the axis that contributes most to
/// `offset` at `t`.
fn blame(prefix: &str, spec: &AxesSpec, offset: &Vector3<f64>, t: f64, axes: &[usize]) -> (String, String) {
    let lists = [&spec.x, &spec.y, &spec.z];
    let names = ["x", "y", "z"];
    let best = axes
        .iter()
        .copied()
        .filter(|&a| !lists[a].is_empty())
        .max_by(|&a, &b| offset[a].abs().total_cmp(&offset[b].abs()));
    match best.and_then(|a| segment_at(lists[a], t).map(|(i, s)| (a, i, s))) {
        Some((a, i, s)) => (format!("{prefix}.{}[{i}].to", names[a]), crate::console::num(s.to)),
        None => (prefix.to_string(), "[]".to_string()),
    }
}

fn check_com(
    config: &SandboxConfig,
    robot: &Robot,
    task: &TaskSpec,
    data: &Data,
    timeline: &TaskTimeline,
    times: &[f64],
) -> Result<(), ConfigError> {
    let model = &robot.model;
    let mut points = Vec::new();
    let given = [&config.feet.right_sole, &config.feet.left_sole];
    for (side, name) in task.feet.iter().enumerate() {
        let Some(frame) = model.frame_id(name) else { return Ok(()) };
        let vertices = robot.sole_polygon(given[side], side);
        let polygon = if vertices.is_empty() {
            model.sole_polygon(frame).ok()
        } else {
            rns_control::SolePolygon::from_vertices(vertices).ok()
        };
        let Some(polygon) = polygon else { return Ok(()) };
        let pose = data.frame_pose[frame.index()];
        for v in polygon.vertices() {
            let w = pose * Point3::new(v.x, v.y, 0.0);
            points.push(Vector2::new(w.x, w.y));
        }
    }
    let hull = rns_control::sole::convex_hull(&points);
    if hull.len() < 3 {
        return Ok(());
    }
    let c0 = Vector2::new(data.com.x, data.com.y);
    let outside0 = signed_distance(&hull, &c0);
    if outside0 > 0.0 {
        // The robot cannot even stand in its initial posture: blame the posture, not the task.
        let (key, value) = if config.robot.initial_posture.is_empty() {
            ("robot.profile".to_string(), format!("\"{}\"", config.robot.profile))
        } else {
            ("robot.initial_posture".to_string(), "{ .. }".to_string())
        };
        return Err(ConfigError::invalid(
            key,
            value,
            format!(
                "puts the CoM at (x, y) = ({}, {}) m in the initial posture, {} m outside the support \
                 polygon of the soles {} and {} ({}); a standing posture has its CoM over its feet",
                fmt_m(c0.x),
                fmt_m(c0.y),
                fmt_m(outside0),
                task.feet[0],
                task.feet[1],
                extent(&hull),
            ),
        ));
    }
    let at = |t: f64| {
        let offset = timeline.desired(t).com.position;
        (offset, c0 + Vector2::new(offset.x, offset.y))
    };
    // The worst instant is reported.
    let worst = first_max(times.iter().map(|&t| (t, signed_distance(&hull, &at(t).1))));
    if let Some((t, outside)) = worst.filter(|w| w.1 > 0.0) {
        let (offset, c) = at(t);
        let (key, value) = blame("task.com", &config.task.com, &offset, t, &[0, 1]);
        let axis = if key.starts_with("task.com.x") { 0 } else { 1 };
        let other = c[1 - axis];
        let allowed = match chord(&hull, axis, other) {
            Some((lo, hi)) => format!(
                "allowed: task.com.{} offsets from {} to {} m (the polygon at {} = {} m)",
                ["x", "y"][axis],
                fmt_m(lo - c0[axis]),
                fmt_m(hi - c0[axis]),
                ["y", "x"][axis],
                fmt_m(other)
            ),
            None => format!("allowed: offsets that keep the CoM inside the polygon ({})", extent(&hull)),
        };
        return Err(ConfigError::invalid(
            key,
            value,
            format!(
                "puts the CoM target at (x, y) = ({}, {}) m at t = {} s, {} m outside the support \
                 polygon of the soles {} and {} ({}); {allowed}",
                fmt_m(c.x),
                fmt_m(c.y),
                fmt_s(t),
                fmt_m(outside),
                task.feet[0],
                task.feet[1],
                extent(&hull),
            ),
        ));
    }
    Ok(())
}

/// An arm: the shoulder (origin of the first joint below the base), its length and the hand
/// point at t = 0.
struct Arm {
    shoulder_joint: String,
    shoulder: Vector3<f64>,
    length: f64,
    hand0: Vector3<f64>,
}

impl Arm {
    /// The arm of `hand`, or `None` when its chain has a prismatic joint (no fixed length) or
    /// no joint at all.
    fn of(model: &Model, data: &Data, hand: FrameId) -> Option<Arm> {
        let bodies = model.bodies();
        let hand0 = data.frame_pose[hand.index()].translation.vector;
        let mut b = model.frames()[hand.index()].body.index();
        let mut length = 0.0;
        let mut last = hand0;
        loop {
            let body = &bodies[b];
            let parent = body.parent?.index();
            if body.kind == JointKind::Prismatic {
                return None;
            }
            let origin = data.body_pose[b].translation.vector;
            length += (last - origin).norm();
            last = origin;
            if parent == 0 {
                let joint = body.dof.map(|d| model.joint_names()[d.index()].clone()).unwrap_or_default();
                return Some(Arm { shoulder_joint: joint, shoulder: origin, length, hand0 });
            }
            b = parent;
        }
    }

    fn reach(&self, com_travel: f64) -> f64 {
        self.length + com_travel + TORSO_SLACK_M
    }
}

fn check_hand_reach(
    arm: &Arm,
    spec: &AxesSpec,
    key: &str,
    timeline: &TaskTimeline,
    hand: usize,
    times: &[f64],
    com_travel: f64,
) -> Result<(), ConfigError> {
    let reach = arm.reach(com_travel);
    let offset_at = |t: f64| timeline.desired(t).hands[hand].position;
    let distance = |t: f64| (arm.hand0 + offset_at(t) - arm.shoulder).norm();
    // The worst instant is reported.
    let worst = first_max(times.iter().map(|&t| (t, distance(t))));
    if let Some((t, d)) = worst.filter(|w| w.1 > reach) {
        let (key, value) = blame(&format!("{key}.position"), spec, &offset_at(t), t, &[0, 1, 2]);
        return Err(ConfigError::invalid(
            key,
            value,
            format!(
                "puts the hand target {} m from the shoulder (joint {}) at t = {} s, out of the arm's \
                 reach: the arm is {} m long, and the shoulder moves at most about {} m with the torso; \
                 allowed: hand targets within {} m of the shoulder's start",
                fmt_m(d),
                arm.shoulder_joint,
                fmt_s(t),
                fmt_m(arm.length),
                fmt_m(com_travel + TORSO_SLACK_M),
                fmt_m(reach),
            ),
        ));
    }
    Ok(())
}

fn check_wall_reach(
    config: &SandboxConfig,
    arm: &Arm,
    timeline: &TaskTimeline,
    times: &[f64],
    com_travel: f64,
) -> Result<(), ConfigError> {
    if config.controller.right_hand.force_axes[0] != 1 {
        return Ok(());
    }
    let reach = arm.reach(com_travel);
    let face_x = arm.hand0.x + config.wall.offset;
    let mut farthest_x = f64::INFINITY;
    let mut first_push: Option<f64> = None;
    for &t in times {
        let d = timeline.desired(t);
        if d.hands[0].push_force.x <= 0.0 {
            continue;
        }
        first_push.get_or_insert(t);
        let target = arm.hand0 + d.hands[0].position;
        let side = (target.y - arm.shoulder.y).powi(2) + (target.z - arm.shoulder.z).powi(2);
        let x_max = arm.shoulder.x + (reach * reach - side).max(0.0).sqrt();
        farthest_x = farthest_x.min(x_max);
    }
    let Some(t_push) = first_push else { return Ok(()) };
    if face_x <= farthest_x {
        return Ok(());
    }
    Err(ConfigError::invalid(
        "wall.offset",
        crate::console::num(config.wall.offset),
        format!(
            "puts the wall face at x = {} m, beyond the right hand's reach while it has to push on it \
             (task.right_hand.push_force.x is positive from t = {} s): at the wiping height the hand \
             reaches x = {} m at most (arm {} m long from joint {} at x = {} m, plus {} m for the \
             torso); allowed: wall.offset ≤ {} m",
            fmt_m(face_x),
            fmt_s(t_push),
            fmt_m(farthest_x),
            fmt_m(arm.length),
            arm.shoulder_joint,
            fmt_m(arm.shoulder.x),
            fmt_m(com_travel + TORSO_SLACK_M),
            fmt_m(farthest_x - arm.hand0.x),
        ),
    ))
}

/// The first `(t, value)` with the largest value.
fn first_max(items: impl Iterator<Item = (f64, f64)>) -> Option<(f64, f64)> {
    items.fold(None, |best, x| if best.is_none_or(|b: (f64, f64)| x.1 > b.1) { Some(x) } else { best })
}

fn fmt_m(x: f64) -> String {
    let r = format!("{x:.3}");
    if r == "-0.000" {
        "0.000".into()
    } else {
        r
    }
}

fn fmt_s(t: f64) -> String {
    crate::console::num((t * 1000.0).round() / 1000.0)
}

/// `x ∈ [a, b] m, y ∈ [c, d] m` of a polygon.
fn extent(hull: &[Vector2<f64>]) -> String {
    let (mut lo, mut hi) = (Vector2::repeat(f64::INFINITY), Vector2::repeat(f64::NEG_INFINITY));
    for p in hull {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    format!("x ∈ [{}, {}] m, y ∈ [{}, {}] m", fmt_m(lo.x), fmt_m(hi.x), fmt_m(lo.y), fmt_m(hi.y))
}

/// Distance from `p` to the boundary of the convex counter-clockwise polygon: positive outside
/// (the distance to the polygon), negative inside.
fn signed_distance(hull: &[Vector2<f64>], p: &Vector2<f64>) -> f64 {
    let n = hull.len();
    let mut inside = f64::NEG_INFINITY;
    let mut outside: f64 = f64::INFINITY;
    let mut is_outside = false;
    for i in 0..n {
        let (a, b) = (hull[i], hull[(i + 1) % n]);
        let e = b - a;
        let normal = Vector2::new(e.y, -e.x).normalize();
        let d = normal.dot(&(p - a));
        inside = inside.max(d);
        if d > 0.0 {
            is_outside = true;
        }
        let s = ((p - a).dot(&e) / e.norm_squared()).clamp(0.0, 1.0);
        outside = outside.min((a + e * s - p).norm());
    }
    if is_outside {
        outside
    } else {
        inside
    }
}

/// The range of coordinate `axis` (0 = x, 1 = y) over the polygon along the line where the
/// other coordinate equals `other`; `None` when the line misses it.
fn chord(hull: &[Vector2<f64>], axis: usize, other: f64) -> Option<(f64, f64)> {
    let o = 1 - axis;
    let n = hull.len();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..n {
        let (a, b) = (hull[i], hull[(i + 1) % n]);
        let (ao, bo) = (a[o], b[o]);
        if (ao - other) * (bo - other) > 0.0 {
            continue;
        }
        let (v0, v1) = if (bo - ao).abs() < 1e-15 {
            (a[axis], b[axis])
        } else {
            let v = a[axis] + (other - ao) / (bo - ao) * (b[axis] - a[axis]);
            (v, v)
        };
        lo = lo.min(v0.min(v1));
        hi = hi.max(v0.max(v1));
    }
    (lo <= hi).then_some((lo, hi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rns_control::sole::convex_hull;

    fn square() -> Vec<Vector2<f64>> {
        convex_hull(&[
            Vector2::new(0.0, 0.0),
            Vector2::new(1.0, 0.0),
            Vector2::new(1.0, 1.0),
            Vector2::new(0.0, 1.0),
            Vector2::new(0.5, 0.5),
        ])
    }

    fn checked(text: &str) -> Result<(), ConfigError> {
        let config = crate::config::load_config_str(text, "t.toml", &[]).unwrap();
        check(&config, &Robot::load(&config).unwrap())
    }

    #[test]
    fn the_shipped_task_passes_and_impossible_ones_name_their_key() {
        checked("").unwrap();
        let e = checked("[task.com]\ny = [{ start = 0.0, end = 5.0, to = 0.5 }]\n").unwrap_err();
        assert_eq!(e.key(), Some("task.com.y[0].to"), "{e}");
        let s = e.to_string();
        assert!(
            s.contains("outside the support polygon") && s.contains("allowed: task.com.y offsets from -0.0"),
            "{s}"
        );
        let hand = "[task.right_hand]\nframe = \"RARMEE\"\n[task.right_hand.position]\nz = [{ start = 0.0, end = 5.0, to = 0.4 }]\n";
        let e = checked(hand).unwrap_err();
        assert_eq!(e.key(), Some("task.right_hand.position.z[0].to"), "{e}");
        assert!(e.to_string().contains("out of the arm's reach"), "{e}");
        let e = checked("[wall]\noffset = 0.3\n").unwrap_err();
        assert_eq!(e.key(), Some("wall.offset"), "{e}");
        assert!(e.to_string().contains("allowed: wall.offset ≤ 0.0"), "{e}");
        // Just inside: 2 cm of CoM and a wall 5 mm away are fine.
        checked("[wall]\noffset = 0.005\n").unwrap();
        checked("[task.com]\nx = [{ start = 0.0, end = 2.0, to = 0.02 }]\n").unwrap();
    }

    #[test]
    fn a_posture_that_cannot_stand_is_refused() {
        // Ankles pitched forward: the CoM falls behind the heels.
        let e = checked("[robot.initial_posture]\nRLEG5 = 0.5\nLLEG5 = 0.5\n").unwrap_err();
        assert_eq!(e.key(), Some("robot.initial_posture"), "{e}");
        assert!(
            e.to_string().contains("in the initial posture") && e.to_string().contains("outside the support polygon"),
            "{e}"
        );
        checked("[robot.initial_posture]\nRLEG5 = -0.5\nLLEG5 = -0.5\nRLEG3 = -0.5\nLLEG3 = -0.5\n").unwrap();
    }

    /// Massless links are the loader's to refuse, before any check of the sandbox.
    #[test]
    fn massless_models_are_refused_by_the_loader() {
        let urdf = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/hoap2.urdf")).unwrap();
        let e = Model::from_urdf_str(&zero_masses(&urdf, |_| true), "zero.urdf").err().unwrap();
        assert!(e.to_string().contains("total mass of 0 kg"), "{e}");
        // The right forearm and hand without mass and the rotors without inertia: RARM4 moves
        // nothing, its row of M is zero. (With its rotor's armature it would move that.)
        let arm = zero_masses(&urdf, |link| link == "RARM4" || link == "RARMEE");
        let bare: String = arm.lines().filter(|l| !l.contains("<rns:armature")).collect::<Vec<_>>().join("\n");
        let e = Model::from_urdf_str(&bare, "arm.urdf").err().unwrap();
        assert!(e.to_string().contains("RARM4 moving no mass"), "{e}");
    }

    /// `urdf` with mass and inertia 0 in every link `pick` accepts.
    pub(crate) fn zero_masses(urdf: &str, pick: impl Fn(&str) -> bool) -> String {
        let mut out = String::new();
        let mut link = String::new();
        for line in urdf.lines() {
            if let Some(at) = line.find("<link name=\"") {
                let rest = &line[at + 12..];
                link = rest[..rest.find('"').unwrap()].to_string();
            }
            let t = line.trim_start();
            if pick(&link) && t.starts_with("<mass ") {
                out.push_str("      <mass value=\"0\"/>");
            } else if pick(&link) && t.starts_with("<inertia ") {
                out.push_str("      <inertia ixx=\"0\" iyy=\"0\" izz=\"0\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/>");
            } else {
                out.push_str(line);
            }
            out.push('\n');
        }
        out
    }

    #[test]
    fn polygon_geometry() {
        let h = square();
        assert_eq!(h.len(), 4, "the inner point is dropped");
        assert!((signed_distance(&h, &Vector2::new(0.5, 0.5)) + 0.5).abs() < 1e-12);
        assert!((signed_distance(&h, &Vector2::new(2.0, 0.5)) - 1.0).abs() < 1e-12);
        assert!((signed_distance(&h, &Vector2::new(2.0, 2.0)) - 2f64.sqrt()).abs() < 1e-12, "corner distance");
        assert_eq!(chord(&h, 1, 0.25), Some((0.0, 1.0)));
        assert_eq!(chord(&h, 0, 3.0), None);
    }
}
