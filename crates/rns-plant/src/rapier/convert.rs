//! Conversions between nalgebra (the project's types) and glamx (Rapier 0.36's math types).
//!
//! Both store quaternions as `[x, y, z, w]` (Hamilton); the conversions copy the numbers
//! unchanged, so a round trip is bit-exact.

#[cfg(test)]
use nalgebra::Matrix3;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
#[cfg(test)]
use rapier3d_f64::glamx::DMat3;
use rapier3d_f64::glamx::{DQuat, DVec3};
use rapier3d_f64::math::Pose;

/// nalgebra vector → glam vector.
#[inline]
pub(crate) fn vec_to_r(v: &Vector3<f64>) -> DVec3 {
    DVec3::new(v.x, v.y, v.z)
}

/// glam vector → nalgebra vector.
#[inline]
pub(crate) fn vec_from_r(v: DVec3) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// nalgebra unit quaternion → glam quaternion.
#[inline]
pub(crate) fn rot_to_r(q: &UnitQuaternion<f64>) -> DQuat {
    DQuat::from_xyzw(q.i, q.j, q.k, q.w)
}

/// glam quaternion → nalgebra unit quaternion (no renormalisation: Rapier keeps it unit).
#[inline]
pub(crate) fn rot_from_r(q: DQuat) -> UnitQuaternion<f64> {
    UnitQuaternion::new_unchecked(Quaternion::new(q.w, q.x, q.y, q.z))
}

/// nalgebra isometry → Rapier pose.
#[inline]
pub(crate) fn pose_to_r(p: &Isometry3<f64>) -> Pose {
    Pose::from_parts(vec_to_r(&p.translation.vector), rot_to_r(&p.rotation))
}

/// Rapier pose → nalgebra isometry.
#[inline]
pub(crate) fn pose_from_r(p: &Pose) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(vec_from_r(p.translation)), rot_from_r(p.rotation))
}

/// nalgebra 3×3 matrix → glam matrix (glam is column-major, so copy column by column).
#[cfg(test)]
#[inline]
pub(crate) fn mat_to_r(m: &Matrix3<f64>) -> DMat3 {
    DMat3::from_cols(
        DVec3::new(m[(0, 0)], m[(1, 0)], m[(2, 0)]),
        DVec3::new(m[(0, 1)], m[(1, 1)], m[(2, 1)]),
        DVec3::new(m[(0, 2)], m[(1, 2)], m[(2, 2)]),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_are_exact_and_agree_on_rotation() {
        let iso = Isometry3::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.4, 0.5, -0.6));
        let back = pose_from_r(&pose_to_r(&iso));
        assert_eq!(back, iso);
        // Same rotation of a vector in both libraries (to rounding).
        let v = Vector3::new(0.7, -0.1, 0.25);
        let a = iso * nalgebra::Point3::from(v);
        let b = vec_from_r(pose_to_r(&iso) * vec_to_r(&v));
        assert!((a.coords - b).norm() < 1e-15, "{a} vs {b}");
        let m = Matrix3::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0);
        let r = mat_to_r(&m);
        let w = vec_from_r(r * vec_to_r(&v));
        assert!((m * v - w).norm() < 1e-14);
    }
}
