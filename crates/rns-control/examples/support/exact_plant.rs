//! The exact-model plant of `tests/closed_loop_exact.rs`, shared by the `distribution_margins`
//! example and the `controller_step` benchmark: both soles held by ideal constraints (a KKT solve
//! each step, Baumgarte-stabilised), the wall a 1000 N/m, 5 N·s/m spring along x at the right
//! hand, semi-implicit Euler with the paper's 1 ms step.
#![allow(dead_code)]

use nalgebra::{DMatrix, DVector, Isometry3, Matrix6xX, Vector3, Vector6};
use rns_control::{frame_jacobian, frame_jacobian_dot_times_v, Configuration, Data, FrameId, Model};

pub use super::posture::wiping_posture as posture;

pub struct ExactPlant {
    pub q: Configuration,
    pub v: DVector<f64>,
    /// Push of the right hand on the wall, N.
    pub push: Vector3<f64>,
    frames: [FrameId; 4],
    wall_x: f64,
    feet0: [Isometry3<f64>; 2],
}

impl ExactPlant {
    /// At the wiping posture, at rest; `data` must hold its kinematics (the controller's `new`
    /// writes them). `frames`: RF, LF, RH, LH.
    pub fn new(model: &Model, data: &Data, frames: [FrameId; 4]) -> Self {
        Self {
            q: posture(model),
            v: DVector::zeros(model.nv()),
            push: Vector3::zeros(),
            frames,
            wall_x: data.frame_pose[frames[2].index()].translation.x,
            feet0: [data.frame_pose[frames[0].index()], data.frame_pose[frames[1].index()]],
        }
    }

    /// One step with torques `tau`; `data` holds the model terms at the current state (the
    /// controller's step writes them). Returns the soles' constraint wrenches on the robot.
    pub fn step(&mut self, model: &Model, data: &mut Data, tau: &DVector<f64>) -> [Vector6<f64>; 2] {
        let (nv, n, dt) = (model.nv(), model.n_joints(), 1e-3);
        let frames = self.frames;
        let mut jf = DMatrix::zeros(12, nv);
        let mut jac = Matrix6xX::zeros(nv);
        // M ν̇ + C + G = [0; τ] + J_Fᵀ λ + J_Hᵀ f_wall, J_F ν̇ = −J̇_F ν − Baumgarte.
        let mut rhs = -(&data.bias_velocity + &data.bias_gravity);
        for j in 0..n {
            rhs[6 + j] += tau[j];
        }
        frame_jacobian(model, data, frames[2], &mut jac);
        rhs += jac.transpose() * Vector6::new(-self.push.x, 0.0, 0.0, 0.0, 0.0, 0.0);
        let mut b = DVector::zeros(12);
        for k in 0..2 {
            frame_jacobian(model, data, frames[k], &mut jac);
            jf.rows_mut(6 * k, 6).copy_from(&jac);
            let jdv = frame_jacobian_dot_times_v(model, data, frames[k]);
            let vel = &jac * &self.v;
            let pose = data.frame_pose[frames[k].index()];
            let dp = pose.translation.vector - self.feet0[k].translation.vector;
            let dr = (pose.rotation * self.feet0[k].rotation.inverse()).scaled_axis();
            let err = Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z);
            b.rows_mut(6 * k, 6).copy_from(&(-jdv - 40.0 * vel - 400.0 * err));
        }
        let mut kkt = DMatrix::zeros(nv + 12, nv + 12);
        kkt.view_mut((0, 0), (nv, nv)).copy_from(&data.mass_matrix);
        kkt.view_mut((0, nv), (nv, 12)).copy_from(&(-jf.transpose()));
        kkt.view_mut((nv, 0), (12, nv)).copy_from(&jf);
        let mut full = DVector::zeros(nv + 12);
        full.rows_mut(0, nv).copy_from(&rhs);
        full.rows_mut(nv, 12).copy_from(&b);
        let sol = kkt.lu().solve(&full).expect("the KKT matrix is regular");
        let lambda = [
            Vector6::from_iterator(sol.rows(nv, 6).iter().copied()),
            Vector6::from_iterator(sol.rows(nv + 6, 6).iter().copied()),
        ];
        let acc = sol.rows(0, nv).into_owned();
        self.v += acc * dt;
        self.q.integrate(&self.v, dt);
        rns_control::forward_kinematics(model, data, &self.q, &self.v);
        let x = data.frame_pose[frames[2].index()].translation.x;
        frame_jacobian(model, data, frames[2], &mut jac);
        let xdot = (&jac * &self.v)[0];
        let pen = x - self.wall_x;
        self.push = Vector3::new(if pen > 0.0 { (1000.0 * pen + 5.0 * xdot).max(0.0) } else { 0.0 }, 0.0, 0.0);
        lambda
    }
}
