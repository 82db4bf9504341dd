//! The feasibility report: would a real HOAP-2 standing on a floor do what this run did?
//!
//! Every control step, [`Feasibility::evaluate`] turns the plant's measured sole wrenches, the
//! commanded torques and the joint speeds into a [`FeasibilityRow`]: per sole the centre of
//! pressure, its margin to the sole polygon's edges, the normal force, the friction use and the
//! torsional friction use ([`geometry`]); the largest `|τ_j| / τ_max,j` and `|θ̇_j| / θ̇_max,j`.
//! The row goes into the CSV and into a [`FeasibilityRecorder`], which keeps the extremes, the
//! first violation of each limit and a decimated series for `feasibility.png`, and at the end
//! gives a [`FeasibilityReport`]: the summary keys and the verdict with one sentence per
//! violated limit (quantity, sole or joint, time, value).
//!
//! Limits: the sole polygons from the URDF's sole collision boxes (`feet.right_sole`,
//! `feet.left_sole` override them), μ = `feet.friction`, `τ_max` and `θ̇_max` from the URDF's
//! `effort` and `velocity` (`robot.effort_limits`, `robot.velocity_limits` override them per
//! joint), the position limits from the URDF, the thresholds of `[feasibility]`.

pub mod geometry;
mod report;

pub use report::{FeasibilityRecorder, FeasibilityReport, FeasibilitySeries};

use nalgebra::{Vector2, Vector6};
use rns_control::{Data, FrameId, Model, SolePolygon};

use crate::config::{Robot, SandboxConfig};

/// What the report computes for one sole at one step. NaN where undefined (the CoP, its margin
/// and the torsion of a sole that does not press).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootRow {
    /// CoP in the sole frame, m.
    pub cop: [f64; 2],
    /// CoP in the world, m (x, y, z).
    pub cop_world: [f64; 3],
    /// Signed distance of the CoP to the nearest polygon edge, m, positive inside.
    pub cop_margin: f64,
    /// Normal force, N (> 0 pressing).
    pub normal_force: f64,
    /// `|f_t| / f_n`.
    pub friction_use: f64,
    /// `τ_z / τ_max` (or `τ_z / τ_min`) of the sole rectangle's contact wrench cone ([`geometry::torsion_use`]).
    pub torsion_use: f64,
}

impl Default for FootRow {
    fn default() -> Self {
        Self {
            cop: [f64::NAN; 2],
            cop_world: [f64::NAN; 3],
            cop_margin: f64::NAN,
            normal_force: 0.0,
            friction_use: 0.0,
            torsion_use: f64::NAN,
        }
    }
}

/// One step of the report (a plain copyable value: building it allocates nothing).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FeasibilityRow {
    /// `[right, left]` sole.
    pub feet: [FootRow; 2],
    /// Largest `|τ_j| / τ_max,j` (0 when no joint has a limit).
    pub torque_ratio: f64,
    /// The joint of `torque_ratio`.
    pub torque_joint: usize,
    /// Largest `|θ̇_j| / θ̇_max,j`.
    pub speed_ratio: f64,
    /// The joint of `speed_ratio`.
    pub speed_joint: usize,
    /// Joints with `|τ_j| > τ_max,j` at this step.
    pub torques_over_limit: u32,
}

/// The limits a run is judged against, and the per-step evaluation.
#[derive(Clone, Debug)]
pub struct Feasibility {
    soles: [FrameId; 2],
    sole_names: [String; 2],
    polygons: [SolePolygon; 2],
    friction: f64,
    effort: Vec<f64>,
    velocity: Vec<f64>,
    limbs: Vec<(String, Vec<usize>)>,
}

impl Feasibility {
    /// The limits of `config` for `model`: sole polygons (config override, else the URDF's sole
    /// collision boxes), μ, the effort and speed limits with their overrides.
    ///
    /// # Errors
    /// A sole frame missing, a sole without a polygon, an override naming no joint (the message
    /// names the URDF, the link or the key).
    pub fn new(model: &Model, config: &SandboxConfig, robot: &Robot) -> Result<Self, String> {
        let feet = robot.task(&config.task).feet;
        let frame =
            |name: &str| model.frame_id(name).ok_or_else(|| format!("{}: no sole frame `{name}`", model.source()));
        let soles = [frame(&feet[0])?, frame(&feet[1])?];
        let polygons = sole_polygons(model, config, robot, &soles)?;
        let (effort, velocity) = actuator_limits(model, robot)?;
        Ok(Self {
            soles,
            sole_names: feet,
            polygons,
            friction: config.feet.friction,
            effort,
            velocity,
            limbs: robot.limbs.clone(),
        })
    }

    /// The robot's limb groups `(name, DOF indices)`, for the figure.
    pub fn limbs(&self) -> &[(String, Vec<usize>)] {
        &self.limbs
    }

    /// The sole frames' names `[right, left]`.
    pub fn sole_names(&self) -> &[String; 2] {
        &self.sole_names
    }

    /// The sole polygons `[right, left]` in their sole frames.
    pub fn polygons(&self) -> &[SolePolygon; 2] {
        &self.polygons
    }

    /// The sole frames `[right, left]`.
    pub fn sole_frames(&self) -> [FrameId; 2] {
        self.soles
    }

    /// μ.
    pub fn friction(&self) -> f64 {
        self.friction
    }

    /// `τ_max` per joint, N·m (`INFINITY` = none).
    pub fn effort_limits(&self) -> &[f64] {
        &self.effort
    }

    /// `θ̇_max` per joint, rad/s (`INFINITY` = none).
    pub fn velocity_limits(&self) -> &[f64] {
        &self.velocity
    }

    /// One step: the sole wrenches `wrenches` (`[f; n]`, world axes, moment about each sole
    /// origin: [`rns_plant::Plant::foot_wrenches`]) with the sole poses of `data`
    /// (`frame_pose` of the measured state), the commanded torques `tau` and the joint speeds
    /// `dq`. Allocation free.
    pub fn evaluate(&self, data: &Data, wrenches: &[Vector6<f64>; 2], tau: &[f64], dq: &[f64]) -> FeasibilityRow {
        let mut row = FeasibilityRow::default();
        for k in 0..2 {
            let pose = data.frame_pose[self.soles[k].index()];
            let w = geometry::to_sole_frame(&wrenches[k], &pose);
            let foot = &mut row.feet[k];
            foot.normal_force = geometry::normal_force(&w);
            foot.friction_use = geometry::friction_use(&w);
            if let Some(p) = geometry::centre_of_pressure(&w) {
                foot.cop = [p.x, p.y];
                let pw = pose * nalgebra::Point3::new(p.x, p.y, 0.0);
                foot.cop_world = [pw.x, pw.y, pw.z];
                foot.cop_margin = geometry::cop_margin(&self.polygons[k], &Vector2::new(p.x, p.y));
                foot.torsion_use = geometry::torsion_use(&w, &self.polygons[k], self.friction);
            }
        }
        let (ratio, joint, over) = worst_ratio(tau, &self.effort);
        row.torque_ratio = ratio;
        row.torque_joint = joint;
        row.torques_over_limit = over;
        let (ratio, joint, _) = worst_ratio(dq, &self.velocity);
        row.speed_ratio = ratio;
        row.speed_joint = joint;
        row
    }
}

/// Largest `|x_j| / lim_j` (0 for no limit), its index, and how many exceed 1.
fn worst_ratio(x: &[f64], limits: &[f64]) -> (f64, usize, u32) {
    let (mut best, mut at, mut over) = (0.0f64, 0usize, 0u32);
    for (j, (&v, &lim)) in x.iter().zip(limits).enumerate() {
        let r = v.abs() / lim;
        if r > 1.0 {
            over += 1;
        }
        if r > best || r.is_nan() && !best.is_nan() {
            best = r;
            at = j;
        }
    }
    (best, at, over)
}

/// The sole polygons of `config`: `feet.right_sole` / `feet.left_sole` when given, else the
/// footprint of the sole link's URDF collision box.
pub fn sole_polygons(
    model: &Model,
    config: &SandboxConfig,
    robot: &Robot,
    soles: &[FrameId; 2],
) -> Result<[SolePolygon; 2], String> {
    let one = |k: usize, given: &[[f64; 2]], key: &str| {
        let given = robot.sole_polygon(given, k);
        if given.is_empty() {
            model.sole_polygon(soles[k]).map_err(|e| format!("{e} (or set {key})"))
        } else {
            SolePolygon::from_vertices(given).map_err(|e| format!("{key} {e}"))
        }
    };
    Ok([one(0, &config.feet.right_sole, "feet.right_sole")?, one(1, &config.feet.left_sole, "feet.left_sole")?])
}

/// `(τ_max, θ̇_max)` per joint: the URDF's `effort` and `velocity` with the overrides of the
/// profile and of `robot.effort_limits` and `robot.velocity_limits`.
pub fn actuator_limits(model: &Model, robot: &Robot) -> Result<(Vec<f64>, Vec<f64>), String> {
    let mut effort = model.effort_limits().to_vec();
    let mut velocity = model.velocity_limits().to_vec();
    for (table, over, out) in [
        ("robot.effort_limits", &robot.effort_limits, &mut effort),
        ("robot.velocity_limits", &robot.velocity_limits, &mut velocity),
    ] {
        for (joint, &v) in over {
            let j = model
                .joint_index(joint)
                .ok_or_else(|| format!("{table}.{joint}: {} has no joint `{joint}`", model.source()))?;
            out[j.index()] = v;
        }
    }
    Ok((effort, velocity))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn worst_ratio_finds_the_joint_and_counts() {
        let (r, j, over) = worst_ratio(&[1.0, -25.0, 12.0], &[10.0, 10.0, 10.0]);
        assert_eq!((r, j, over), (2.5, 1, 2));
        let (r, _, over) = worst_ratio(&[5.0], &[f64::INFINITY]);
        assert_eq!((r, over), (0.0, 0));
    }
}
