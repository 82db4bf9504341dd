//! The explicit-integration stability limit of the joint damper, shared by every plant.

use nalgebra::{DMatrix, Matrix6xX};
use rns_control::{Data, FrameId, Model};

use crate::{PlantError, PlantSettings};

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

/// Refuses `settings.joint_damper_kd` at or above the smallest of `limits` (from
/// [`joint_damper_limits`]), naming the joint whose limit binds; a zero gain is never refused.
pub(crate) fn check_joint_damper(model: &Model, settings: &PlantSettings, limits: &[f64]) -> Result<(), PlantError> {
    if settings.joint_damper_kd > 0.0 {
        let (k, &limit) = limits.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)).expect("at least one joint");
        if settings.joint_damper_kd >= limit {
            return Err(PlantError::UnstableDamping {
                k_d: settings.joint_damper_kd,
                joint: model.joint_names()[k].clone(),
                limit,
                dt: settings.dt,
            });
        }
    }
    Ok(())
}
