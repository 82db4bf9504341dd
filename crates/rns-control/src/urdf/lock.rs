//! Which joints [`LoadOptions`] locks, and at which angle (docs/model.md, "Locking and
//! `<mimic>` joints"): the joints it names, and the `<mimic>` joints unless
//! `lock_mimic_joints` is off. A locked joint named in `reference_angles` is held there, a
//! locked mimic joint at `multiplier · q_leader + offset`, any other at 0.

use std::collections::{BTreeSet, HashMap, HashSet};

use urdf_rs::JointType;

use crate::error::ModelError;
use crate::model::LoadOptions;

/// The locked joints' angles, `Some(angle)` per URDF joint (file order), `None` for the others;
/// pushes the notes it owes. `has_limit` names the joints with a `<limit>`.
pub(super) fn resolve(
    robot: &urdf_rs::Robot,
    has_limit: &HashSet<&str>,
    options: &LoadOptions,
    file: &str,
    notes: &mut Vec<String>,
) -> Result<Vec<Option<f64>>, ModelError> {
    let nj = robot.joints.len();
    let mut r = Resolver {
        robot,
        options,
        file,
        index: robot.joints.iter().enumerate().map(|(k, j)| (j.name.as_str(), k)).collect(),
        locked: vec![false; nj],
        angle: vec![None; nj],
        stack: Vec::new(),
        missing_leaders: BTreeSet::new(),
    };
    for name in &options.locked_joints {
        match r.index.get(name.as_str()) {
            None => {
                return Err(r.lock_err(
                    name,
                    "is no joint of the URDF; locked_joints must name its revolute, continuous or prismatic joints"
                        .into(),
                ))
            }
            Some(&k) if r.fixed(k) => {
                return Err(r.lock_err(
                    name,
                    "is a fixed joint; only revolute, continuous and prismatic joints can be locked (a fixed \
                     joint is merged anyway)"
                        .into(),
                ))
            }
            Some(&k) => r.locked[k] = true,
        }
    }
    let mut mimic_locked = Vec::new();
    let mut mimic_free = Vec::new();
    for k in (0..nj).filter(|&k| r.mimic(k).is_some() && !r.locked[k]) {
        if options.lock_mimic_joints {
            mimic_locked.push(k);
        } else {
            mimic_free.push(k);
        }
    }
    for &k in &mimic_locked {
        r.locked[k] = true;
    }
    r.check_reference_angles()?;
    for k in 0..nj {
        if r.locked[k] {
            r.angle(k)?;
        }
    }

    // An angle asked for explicitly must lie within the joint's limits; a derived one gets a note.
    let mut outside = Vec::new();
    for k in (0..nj).filter(|&k| r.locked[k]) {
        let j = &robot.joints[k];
        let a = r.angle[k].expect("every locked joint is resolved");
        let limited = j.joint_type != JointType::Continuous && has_limit.contains(j.name.as_str());
        let (lo, hi) = (j.limit.lower, j.limit.upper);
        // 1e-9 rad (m): far below any joint's resolution, far above the rounding of
        // `multiplier · q + offset`.
        if limited && lo <= hi && (a < lo - 1e-9 || a > hi + 1e-9) {
            if options.reference_angles.contains_key(&j.name) {
                return Err(r.lock_err(
                    &j.name,
                    format!("its reference angle {a} is outside its limits [{lo}, {hi}]; give an angle within them"),
                ));
            }
            outside.push(format!("{} at {a} (limits [{lo}, {hi}])", j.name));
        }
    }

    let names = |ks: &[usize]| ks.iter().map(|&k| robot.joints[k].name.as_str()).collect::<Vec<_>>().join(", ");
    if !mimic_locked.is_empty() {
        let list: Vec<String> = mimic_locked
            .iter()
            .map(|&k| format!("{} = {}", robot.joints[k].name, r.angle[k].expect("resolved")))
            .collect();
        let n = list.len();
        notes.push(format!(
            "{n} <mimic> joint{} locked (LoadOptions::lock_mimic_joints) at multiplier × leader + offset, in rad \
             (m if prismatic), and merged into their parent bodies like fixed joints: {}",
            if n == 1 { " is" } else { "s are" },
            list.join(", ")
        ));
    }
    if !r.missing_leaders.is_empty() {
        let list: Vec<&str> = r.missing_leaders.iter().map(String::as_str).collect();
        notes.push(format!(
            "the <mimic> leader(s) {} are no joints of this URDF; the joints that mimic them are locked as if \
             each leader were at its reference angle (or 0)",
            list.join(", ")
        ));
    }
    if !outside.is_empty() {
        notes.push(format!("locked outside their <limit>: {}", outside.join(", ")));
    }
    if !mimic_free.is_empty() {
        notes.push(format!(
            "lock_mimic_joints is off: the <mimic> couplings of {} are ignored, each is an independent DOF",
            names(&mimic_free)
        ));
    }
    Ok((0..nj).map(|k| if r.locked[k] { r.angle[k] } else { None }).collect())
}

struct Resolver<'a> {
    robot: &'a urdf_rs::Robot,
    options: &'a LoadOptions,
    file: &'a str,
    /// Joint name → index.
    index: HashMap<&'a str, usize>,
    locked: Vec<bool>,
    /// Resolved angles of locked joints.
    angle: Vec<Option<f64>>,
    /// The mimic joints being resolved, innermost last (to detect circles).
    stack: Vec<usize>,
    missing_leaders: BTreeSet<String>,
}

impl<'a> Resolver<'a> {
    fn fixed(&self, k: usize) -> bool {
        self.robot.joints[k].joint_type == JointType::Fixed
    }

    /// The `<mimic>` of a movable joint (a fixed joint's is meaningless and ignored).
    fn mimic(&self, k: usize) -> Option<&'a urdf_rs::Mimic> {
        let j = &self.robot.joints[k];
        if j.joint_type == JointType::Fixed {
            None
        } else {
            j.mimic.as_ref()
        }
    }

    fn lock_err(&self, joint: &str, problem: String) -> ModelError {
        ModelError::LockedJoint { file: self.file.to_string(), joint: joint.to_string(), problem }
    }

    /// Every reference angle is finite and names a movable joint or a mimic leader the URDF lacks.
    fn check_reference_angles(&self) -> Result<(), ModelError> {
        let leaders: HashSet<&str> =
            (0..self.robot.joints.len()).filter_map(|k| self.mimic(k).map(|m| m.joint.as_str())).collect();
        for (name, &value) in &self.options.reference_angles {
            let problem = if !value.is_finite() {
                Some("is not finite; give an angle in rad (m for a prismatic joint)")
            } else {
                match self.index.get(name.as_str()) {
                    Some(&k) if self.fixed(k) => {
                        Some("names a fixed joint, which has no angle; name revolute, continuous or prismatic joints")
                    }
                    Some(_) => None,
                    None if leaders.contains(name.as_str()) => None,
                    None => Some(
                        "names no joint of the URDF (nor the leader of a <mimic>); name its revolute, continuous \
                         or prismatic joints",
                    ),
                }
            };
            if let Some(problem) = problem {
                return Err(ModelError::ReferenceAngle {
                    file: self.file.to_string(),
                    joint: name.clone(),
                    value,
                    problem: problem.into(),
                });
            }
        }
        Ok(())
    }

    /// The angle of the locked joint `k`: its reference angle, else its mimic coupling, else 0.
    fn angle(&mut self, k: usize) -> Result<f64, ModelError> {
        if let Some(a) = self.angle[k] {
            return Ok(a);
        }
        let j = &self.robot.joints[k];
        let a = if let Some(&a) = self.options.reference_angles.get(&j.name) {
            a
        } else if let Some(m) = self.mimic(k) {
            if let Some(pos) = self.stack.iter().position(|&s| s == k) {
                let circle: Vec<&str> = self.stack[pos..].iter().map(|&s| self.robot.joints[s].name.as_str()).collect();
                return Err(ModelError::MimicCycle { file: self.file.to_string(), joints: circle.join(", ") });
            }
            let (mul, off) = (m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0));
            if !(mul.is_finite() && off.is_finite()) {
                return Err(ModelError::NonFinite {
                    file: self.file.to_string(),
                    item: "joint",
                    name: j.name.clone(),
                    what: "<mimic> multiplier or offset",
                });
            }
            let reference = self.options.reference_angles.get(&m.joint).copied().unwrap_or(0.0);
            let leader = match self.index.get(m.joint.as_str()) {
                Some(&l) if self.fixed(l) => 0.0,
                Some(&l) if self.locked[l] => {
                    self.stack.push(k);
                    let a = self.angle(l)?;
                    self.stack.pop();
                    a
                }
                Some(_) => reference,
                None => {
                    self.missing_leaders.insert(m.joint.clone());
                    reference
                }
            };
            mul * leader + off
        } else {
            0.0
        };
        self.angle[k] = Some(a);
        Ok(a)
    }
}
