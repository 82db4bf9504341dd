//! Contact margins of a closed-loop run on the exact model (see `exact_plant`): for the
//! controller's reference foot wrenches and for the welds' constraint wrenches, the smallest CoP
//! distance inside the sole polygon, the largest friction use, the smallest normal force and the
//! largest torsion ratio; the peak errors and the QP's solved and relaxed steps.
#![allow(dead_code)]

use nalgebra::{DVector, Matrix3, Vector2, Vector3, Vector6};
use rns_control::controller::{Distribution, Gains, MeasuredState, RnsController};
use rns_control::task::{SegmentSpec, TaskSpec};
use rns_control::{Data, Model, SolePolygon};

use super::exact_plant::{posture, ExactPlant};

/// The harder variant of the paper's task: CoM 40 mm out and back, push 6 N.
pub fn harder_task() -> TaskSpec {
    let mut hard = TaskSpec::default();
    let out_back =
        |a: f64| vec![SegmentSpec { start: 0.0, end: 5.0, to: a }, SegmentSpec { start: 5.0, end: 10.0, to: 0.0 }];
    hard.com.y = out_back(0.040);
    hard.right_hand.push_force.x = out_back(6.0);
    hard
}

/// Running minima/maxima of the contact quantities of one kind of wrench.
#[derive(Clone, Copy)]
pub struct Margins {
    pub min_cop_mm: f64,
    pub max_friction: f64,
    pub min_fz: f64,
    pub max_torsion_m: f64,
}

impl Margins {
    fn new() -> Self {
        Self { min_cop_mm: f64::INFINITY, max_friction: 0.0, min_fz: f64::INFINITY, max_torsion_m: 0.0 }
    }

    fn push(&mut self, rotation: &Matrix3<f64>, w: &Vector6<f64>, polygon: &SolePolygon) {
        let f = rotation.transpose() * w.fixed_rows::<3>(0);
        let n = rotation.transpose() * w.fixed_rows::<3>(3);
        self.min_fz = self.min_fz.min(f.z);
        if f.z > 0.0 {
            let cop = Vector2::new(-n.y / f.z, n.x / f.z);
            self.min_cop_mm = self.min_cop_mm.min(1e3 * polygon.signed_distance(&cop));
            self.max_friction = self.max_friction.max(f.x.hypot(f.y) / f.z);
            self.max_torsion_m = self.max_torsion_m.max(n.z.abs() / f.z);
        } else {
            self.min_cop_mm = f64::NEG_INFINITY;
            self.max_friction = f64::INFINITY;
        }
    }
}

pub struct Outcome {
    pub reference: Margins,
    pub welded: Margins,
    pub peak_hand_mm: f64,
    pub peak_force_n: f64,
    pub peak_com_mm: f64,
    pub final_hand_mm: f64,
    pub final_com_mm: f64,
    pub solved: u32,
    /// Steps per relaxation level (`Relaxation::code`).
    pub relaxed: [u32; 4],
}

/// 12 s of `task` with `distribution`, from the wiping posture at rest.
pub fn run(model: &Model, task: &TaskSpec, distribution: Distribution) -> Outcome {
    let mut data = Data::new(model);
    let q0 = posture(model);
    let v0 = DVector::zeros(model.nv());
    let gains = Gains { distribution, ..Gains::default() };
    let mut ctl = RnsController::new(model, &mut data, gains, task, &q0, &v0).unwrap();
    let frames = ctl.frames();
    let polygons = [model.sole_polygon(frames[0]).unwrap(), model.sole_polygon(frames[1]).unwrap()];
    let mut plant = ExactPlant::new(model, &data, frames);
    let mut out = Outcome {
        reference: Margins::new(),
        welded: Margins::new(),
        peak_hand_mm: 0.0,
        peak_force_n: 0.0,
        peak_com_mm: 0.0,
        final_hand_mm: 0.0,
        final_com_mm: 0.0,
        solved: 0,
        relaxed: [0; 4],
    };
    for step in 0..=12000 {
        let t = step as f64 * 1e-3;
        let s = MeasuredState { q: &plant.q, v: &plant.v, hand_push_force: [plant.push, Vector3::zeros()] };
        let r = ctl.step(model, &mut data, t, &s).unwrap().clone();
        out.peak_hand_mm = out.peak_hand_mm.max(1e3 * r.hand_position_error[0].norm());
        out.peak_force_n = out.peak_force_n.max(r.hand_force_error[0].x.abs());
        out.peak_com_mm = out.peak_com_mm.max(1e3 * r.com_error.norm());
        out.final_hand_mm = 1e3 * r.hand_position_error[0].norm();
        out.final_com_mm = 1e3 * r.com_error.norm();
        out.solved += u32::from(r.qp.solved);
        out.relaxed[r.qp.relaxed.code() as usize] += 1;
        let rot = |k: usize| *data.frame_pose[frames[k].index()].rotation.to_rotation_matrix().matrix();
        let rotations = [rot(0), rot(1)];
        for k in 0..2 {
            out.reference.push(&rotations[k], &r.foot_wrench_ref[k], &polygons[k]);
        }
        let lambda = plant.step(model, &mut data, &r.tau_ref);
        for k in 0..2 {
            out.welded.push(&rotations[k], &lambda[k], &polygons[k]);
        }
    }
    out
}
