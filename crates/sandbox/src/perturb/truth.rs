//! The true task-space state of a run: what the logs and the summary report.
//!
//! The controller reports its errors as it sees them (its model, its measurement). With a
//! perturbation those are beliefs. The truth is the plant's state on the plant's (true) model:
//! hand positions and CoM from forward kinematics of the plant's `q`, `l_c` from its `ν`, and
//! the desired values the task means — the timeline's offsets from the **true** t = 0 CoM and
//! hand positions.

use nalgebra::{DVector, Vector3};
use rns_control::controller::StepReport;
use rns_control::task::TaskDesired;
use rns_control::{Configuration, Data, FrameId, Model};

/// True (or, without perturbation, reported) task-space values of one step. World axes, SI.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TaskTruth {
    /// Hand positions (right, left), m.
    pub hand_position: [Vector3<f64>; 2],
    /// Desired hand positions, m.
    pub hand_position_desired: [Vector3<f64>; 2],
    /// Centre of mass, m.
    pub com: Vector3<f64>,
    /// Desired centre of mass, m.
    pub com_desired: Vector3<f64>,
    /// Angular momentum about the CoM, kg·m²/s.
    pub angular_momentum_com: Vector3<f64>,
}

impl TaskTruth {
    /// The controller's own values (exact when the controller sees the plant on its model).
    pub fn from_report(r: &StepReport) -> Self {
        Self {
            hand_position: r.hand_position,
            hand_position_desired: r.hand_position_desired,
            com: r.com,
            com_desired: r.com_desired,
            angular_momentum_com: r.angular_momentum_com,
        }
    }

    /// Hand position error, desired − actual, m.
    pub fn hand_position_error(&self, hand: usize) -> Vector3<f64> {
        self.hand_position_desired[hand] - self.hand_position[hand]
    }
}

/// Kinematics of the plant's state on the true model, for [`TaskTruth`]. Allocation free after
/// [`TruthModel::new`].
#[derive(Clone, Debug)]
pub struct TruthModel {
    data: Data,
    hands: [FrameId; 2],
    com0: Vector3<f64>,
    hand0: [Vector3<f64>; 2],
}

impl TruthModel {
    /// Takes the true t = 0 CoM and hand positions from `q0`, `v0` on `model`.
    pub fn new(model: &Model, q0: &Configuration, v0: &DVector<f64>, hands: [FrameId; 2]) -> Self {
        let mut data = Data::new(model);
        rns_control::forward_kinematics(model, &mut data, q0, v0);
        rns_control::center_of_mass(model, &mut data);
        let hand0 = hands.map(|h| data.frame_pose[h.index()].translation.vector);
        Self { com0: data.com, hand0, data, hands }
    }

    /// The truth at the plant's state `q`, `v`, with the task's desired offsets `d`.
    pub fn update(&mut self, model: &Model, q: &Configuration, v: &DVector<f64>, d: &TaskDesired) -> TaskTruth {
        let data = &mut self.data;
        rns_control::forward_kinematics(model, data, q, v);
        rns_control::center_of_mass(model, data);
        rns_control::momentum(model, data);
        let hand = |h: usize| data.frame_pose[self.hands[h].index()].translation.vector;
        TaskTruth {
            hand_position: [hand(0), hand(1)],
            hand_position_desired: [self.hand0[0] + d.hands[0].position, self.hand0[1] + d.hands[1].position],
            com: data.com,
            com_desired: self.com0 + d.com.position,
            angular_momentum_com: data.angular_momentum_com,
        }
    }

    /// The kinematics of the last [`update`](Self::update) (body and frame poses of the plant).
    pub fn data(&self) -> &Data {
        &self.data
    }
}
