//! Perturbed copies of a [`Model`]: the model a controller believes in when it differs from the
//! robot (model-error studies). Each function returns a new immutable model and leaves `self`
//! unchanged; the kinematics (tree, joint placements, axes, frames, limits) are never touched,
//! only the mass properties a controller can get wrong.

use nalgebra::Vector3;

use crate::error::ModelError;
use crate::model::Model;

impl Model {
    /// A copy in which body `b` has its mass and its rotational inertia about its CoM multiplied
    /// by `scales[b]` (CoM unchanged). One factor for every body scales the whole spatial
    /// inertia, so `M(q) − armature` and `G(q)` scale by it exactly.
    ///
    /// # Errors
    /// [`ModelError::PerturbationLength`] unless there is one scale per body;
    /// [`ModelError::PerturbationValue`] for a scale that is not finite and > 0.
    pub fn with_inertia_scales(&self, scales: &[f64]) -> Result<Model, ModelError> {
        self.check_len("the inertia scale", scales.len())?;
        for (b, &s) in scales.iter().enumerate() {
            if !(s.is_finite() && s > 0.0) {
                return Err(self.bad_value("the inertia scale", b, s, "a scale must be finite and > 0"));
            }
        }
        let mut m = self.clone();
        for (body, &s) in m.bodies.iter_mut().zip(scales) {
            body.mass *= s;
            body.inertia *= s;
        }
        m.total_mass = m.bodies.iter().map(|b| b.mass).sum();
        Ok(m)
    }

    /// A copy in which the CoM of body `b` is moved by `offsets[b]` (body frame, m); the mass and
    /// the rotational inertia about the (moved) CoM are kept.
    ///
    /// # Errors
    /// [`ModelError::PerturbationLength`] unless there is one offset per body;
    /// [`ModelError::PerturbationValue`] for a non-finite offset.
    pub fn with_com_offsets(&self, offsets: &[Vector3<f64>]) -> Result<Model, ModelError> {
        self.check_len("the CoM offset", offsets.len())?;
        for (b, o) in offsets.iter().enumerate() {
            if let Some(&x) = o.iter().find(|x| !x.is_finite()) {
                return Err(self.bad_value("the CoM offset", b, x, "offsets must be finite (m)"));
            }
        }
        let mut m = self.clone();
        for (body, o) in m.bodies.iter_mut().zip(offsets) {
            body.com += o;
        }
        Ok(m)
    }

    /// A copy with every joint armature (reflected rotor inertia) multiplied by `scale`.
    ///
    /// # Errors
    /// [`ModelError::ArmatureValue`] for a `scale` that is not finite and ≥ 0.
    pub fn with_armature_scale(&self, scale: f64) -> Result<Model, ModelError> {
        if !(scale.is_finite() && scale >= 0.0) {
            let joint = self.joint_names.first().cloned().unwrap_or_default();
            return Err(ModelError::ArmatureValue { file: self.source.clone(), joint, value: scale });
        }
        let scaled: Vec<f64> = self.armature.iter().map(|a| a * scale).collect();
        let mut m = self.clone();
        m.set_armature(&scaled)?;
        Ok(m)
    }

    fn check_len(&self, what: &'static str, got: usize) -> Result<(), ModelError> {
        if got != self.bodies.len() {
            return Err(ModelError::PerturbationLength {
                file: self.source.clone(),
                what,
                expected: self.bodies.len(),
                got,
            });
        }
        Ok(())
    }

    fn bad_value(&self, what: &'static str, b: usize, value: f64, allowed: &'static str) -> ModelError {
        ModelError::PerturbationValue {
            file: self.source.clone(),
            what,
            body: self.bodies[b].name.clone(),
            value,
            allowed,
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::DVector;

    use crate::{update_all, Configuration, Data, Model};

    use super::*;

    fn hoap2() -> Model {
        Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/hoap2.urdf")).unwrap()
    }

    /// A posture away from every symmetry, moving, so that M, C and G all have every term.
    fn state(model: &Model) -> (Configuration, DVector<f64>) {
        let mut q = Configuration::neutral(model);
        for (k, th) in q.joints.iter_mut().enumerate() {
            *th = 0.1 * ((k as f64) * 0.7).sin();
        }
        q.base = nalgebra::Isometry3::new(Vector3::new(0.01, -0.02, 0.03), Vector3::new(0.05, -0.1, 0.2));
        let v = DVector::from_fn(model.nv(), |i, _| 0.2 * ((i as f64) * 1.3).cos());
        (q, v)
    }

    fn dynamics(model: &Model) -> Data {
        let (q, v) = state(model);
        let mut d = Data::new(model);
        update_all(model, &mut d, &q, &v);
        d
    }

    #[test]
    fn one_scale_scales_the_rigid_body_dynamics_exactly() {
        let m0 = hoap2().with_armature_scale(0.0).unwrap();
        let s = 1.3;
        let m1 = m0.with_inertia_scales(&vec![s; m0.bodies().len()]).unwrap();
        assert!((m1.total_mass() - s * m0.total_mass()).abs() < 1e-12);
        let (d0, d1) = (dynamics(&m0), dynamics(&m1));
        let rel = |a: f64, b: f64| (a - b).abs() / (1.0 + b.abs());
        for (a, b) in d1.mass_matrix.iter().zip(d0.mass_matrix.iter()) {
            assert!(rel(*a, s * b) < 1e-12, "{a} vs {}", s * b);
        }
        for (a, b) in d1.bias_gravity.iter().zip(d0.bias_gravity.iter()) {
            assert!(rel(*a, s * b) < 1e-12);
        }
        for (a, b) in d1.bias_velocity.iter().zip(d0.bias_velocity.iter()) {
            assert!(rel(*a, s * b) < 1e-12);
        }
        // The CoM does not move when every body is scaled alike.
        assert!((d1.com - d0.com).norm() < 1e-15);
        // The original is untouched.
        assert_eq!(dynamics(&m0).mass_matrix, d0.mass_matrix);
    }

    #[test]
    fn per_body_scales_move_the_com_as_the_mass_weighted_mean() {
        let m0 = hoap2();
        let scales: Vec<f64> = (0..m0.bodies().len()).map(|b| 1.0 + 0.1 * ((b as f64) * 2.1).sin()).collect();
        let m1 = m0.with_inertia_scales(&scales).unwrap();
        let d1 = dynamics(&m1);
        // r_c = Σ s_b m_b c_b / Σ s_b m_b with the world CoM c_b of each body (pose from the
        // unperturbed kinematics: the scaling must not change them).
        let d0 = dynamics(&m0);
        let mut num = Vector3::zeros();
        let mut den = 0.0;
        for (b, body) in m0.bodies().iter().enumerate() {
            let c = d0.body_pose[b] * nalgebra::Point3::from(body.com);
            num += c.coords * body.mass * scales[b];
            den += body.mass * scales[b];
        }
        assert!((d1.com - num / den).norm() < 1e-14, "{} vs {}", d1.com, num / den);
        assert_eq!(d1.body_pose, d0.body_pose, "kinematics are untouched");
    }

    #[test]
    fn com_offsets_move_the_total_com_and_keep_the_mass() {
        let m0 = hoap2();
        let nb = m0.bodies().len();
        let zero = m0.with_com_offsets(&vec![Vector3::zeros(); nb]).unwrap();
        assert_eq!(dynamics(&zero).mass_matrix, dynamics(&m0).mass_matrix, "zero offsets: bit-identical");
        let offsets: Vec<Vector3<f64>> =
            (0..nb).map(|b| Vector3::new(0.003, -0.002, 0.001) * ((b as f64) * 0.9).cos()).collect();
        let m1 = m0.with_com_offsets(&offsets).unwrap();
        assert_eq!(m1.total_mass(), m0.total_mass());
        let (d0, d1) = (dynamics(&m0), dynamics(&m1));
        let mut shift = Vector3::zeros();
        for (b, body) in m0.bodies().iter().enumerate() {
            shift += d0.body_pose[b].rotation * offsets[b] * body.mass;
        }
        shift /= m0.total_mass();
        assert!((d1.com - d0.com - shift).norm() < 1e-15, "{} vs {shift}", d1.com - d0.com);
        // Still a mass matrix: symmetric positive definite.
        assert!(d1.mass_matrix.clone().cholesky().is_some());
        assert!((&d1.mass_matrix - d1.mass_matrix.transpose()).amax() < 1e-14);
    }

    #[test]
    fn armature_scale_changes_only_the_joint_diagonal() {
        let m0 = hoap2();
        let m1 = m0.with_armature_scale(2.5).unwrap();
        let (d0, d1) = (dynamics(&m0), dynamics(&m1));
        let n = m0.n_joints();
        for i in 0..m0.nv() {
            for j in 0..m0.nv() {
                let want = if i == j && i >= 6 { 1.5 * m0.armature()[i - 6] } else { 0.0 };
                let got = d1.mass_matrix[(i, j)] - d0.mass_matrix[(i, j)];
                assert!((got - want).abs() < 1e-15, "({i}, {j}): {got} vs {want}");
            }
        }
        assert_eq!(m1.armature().len(), n);
        assert_eq!(d1.bias_gravity, d0.bias_gravity);
    }

    #[test]
    fn bad_perturbations_name_the_body_and_what_is_allowed() {
        let m = hoap2();
        let nb = m.bodies().len();
        let e = m.with_inertia_scales(&[1.0; 3]).unwrap_err().to_string();
        assert!(e.contains(&format!("one value per body ({nb}), 3 given")), "{e}");
        let mut s = vec![1.0; nb];
        s[4] = -0.5;
        let e = m.with_inertia_scales(&s).unwrap_err().to_string();
        assert!(e.contains(&m.bodies()[4].name) && e.contains("= -0.5") && e.contains("> 0"), "{e}");
        let mut o = vec![Vector3::zeros(); nb];
        o[2].y = f64::NAN;
        let e = m.with_com_offsets(&o).unwrap_err().to_string();
        assert!(e.contains(&m.bodies()[2].name) && e.contains("finite"), "{e}");
        assert!(m.with_armature_scale(-1.0).is_err());
        assert!(m.with_armature_scale(f64::INFINITY).is_err());
    }
}
