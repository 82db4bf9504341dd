//! The explicit-integration stability limit of the joint damper, shared by every plant.

use nalgebra::{DMatrix, Matrix6xX};
use rns_control::{Data, FrameId, Model};

use super::PlantSettings;

/// Per joint `2 I_eff,j / (dt M_jj)` (see [`super::RapierPlant::max_stable_joint_damper`]), with
/// `1 / I_eff,j` the joint's diagonal entry of `M⁻¹` projected on the foot welds (when
/// `settings.feet_fixed`). `data` must hold the mass matrix of the initial state and the frame
/// poses; `INFINITY` for a joint without inertia, every entry `INFINITY` when `M` is not positive
/// definite (then nothing can be checked). Construction only: it allocates.
pub fn joint_damper_limits(model: &Model, data: &Data, settings: &PlantSettings, soles: &[FrameId; 2]) -> Vec<f64> {
    let nv = model.nv();
    let m = &data.mass_matrix;
    let minv = m.clone().cholesky().map(|c| c.inverse()).unwrap_or_else(|| DMatrix::from_element(nv, nv, f64::NAN));
    let p = if settings.feet_fixed {
        let mut j = DMatrix::zeros(12, nv);
        let mut jf = Matrix6xX::zeros(nv);
        for (i, f) in soles.iter().enumerate() {
            rns_control::frame_jacobian(model, data, *f, &mut jf);
            j.view_mut((6 * i, 0), (6, nv)).copy_from(&jf);
        }
        let mj = &minv * j.transpose();
        match (&j * &mj).cholesky() {
            Some(c) => &minv - &mj * c.solve(&mj.transpose()),
            None => minv,
        }
    } else {
        minv
    };
    (0..model.n_joints())
        .map(|k| {
            let c = 6 + k;
            let rho = m[(c, c)] * p[(c, c)];
            if rho > 0.0 {
                2.0 / (settings.dt * rho)
            } else {
                f64::INFINITY
            }
        })
        .collect()
}
