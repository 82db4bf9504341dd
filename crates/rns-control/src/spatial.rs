//! Spatial (6-D) algebra in **world axes about a fixed reference point**, linear part first.
//!
//! The dynamics algorithms (`crba`, `rnea`, `centroidal`) express every twist, wrench and
//! spatial inertia in world axes about the point of space that coincides with the waist origin
//! `r_B` at the current instant (frozen, i.e. fixed in the world while the formulas are
//! evaluated). Because that point is fixed, Featherstone's world-frame recursions hold
//! unchanged, and because it coincides with `r_B`, the spatial velocity of the base *is* the
//! paper's `V_B = [v_B; ω_B]` and a wrench about it *is* the base wrench of eq. (1): the map
//! `T = [[I, [r_B]×], [0, I]]` between world-origin quantities and `V_B` becomes the identity,
//! and the numbers stay well conditioned wherever the robot stands.
//!
//! - motion (twist) `[v; ω]`: `v` is the velocity of the body point at the reference point;
//! - force (wrench) `[f; n]`: `n` is the moment about the reference point.

use nalgebra::{Matrix3, Vector3, Vector6};

/// `[a]×`, the cross-product matrix: `skew(a) * b == a × b`.
#[inline]
pub fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// Linear part (first three entries) of a 6-vector.
#[inline]
pub fn lin(x: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(x[0], x[1], x[2])
}

/// Angular part (last three entries) of a 6-vector.
#[inline]
pub fn ang(x: &Vector6<f64>) -> Vector3<f64> {
    Vector3::new(x[3], x[4], x[5])
}

/// Stacks a linear and an angular part into a 6-vector `[l; a]`.
#[inline]
pub fn stack(l: &Vector3<f64>, a: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(l.x, l.y, l.z, a.x, a.y, a.z)
}

/// Motion cross product `v × m` (the spatial derivative of a motion vector `m` carried by a
/// frame moving with twist `v`): `[ω × m_v + v × m_ω; ω × m_ω]`.
#[inline]
pub fn motion_cross(v: &Vector6<f64>, m: &Vector6<f64>) -> Vector6<f64> {
    let (vl, va) = (lin(v), ang(v));
    let (ml, ma) = (lin(m), ang(m));
    stack(&(va.cross(&ml) + vl.cross(&ma)), &va.cross(&ma))
}

/// Force cross product `v ×* f = [ω × f; ω × n + v × f]` (dual of [`motion_cross`]).
#[inline]
pub fn force_cross(v: &Vector6<f64>, f: &Vector6<f64>) -> Vector6<f64> {
    let (vl, va) = (lin(v), ang(v));
    let (ff, fn_) = (lin(f), ang(f));
    stack(&va.cross(&ff), &(va.cross(&fn_) + vl.cross(&ff)))
}

/// Rigid-body spatial inertia in world axes about the reference point: mass `m`, first mass
/// moment `h = m c` (`c` the CoM relative to the reference point) and the rotational inertia
/// `ibar` about the reference point (`I_c - m [c]×[c]×`). The 6×6 matrix is
/// `[[m I, -[h]×], [[h]×, ibar]]`. These ten numbers add up across bodies, which is what the
/// composite-rigid-body algorithm needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpatialInertia {
    /// Mass, kg.
    pub mass: f64,
    /// First mass moment `m c`, kg·m.
    pub h: Vector3<f64>,
    /// Rotational inertia about the reference point, kg·m².
    pub ibar: Matrix3<f64>,
}

impl SpatialInertia {
    /// The inertia of nothing.
    pub fn zero() -> Self {
        Self { mass: 0.0, h: Vector3::zeros(), ibar: Matrix3::zeros() }
    }

    /// From mass `m`, CoM `c` (relative to the reference point) and the rotational inertia
    /// `i_c` about the CoM, all in the same axes (parallel-axis theorem).
    #[inline]
    pub fn from_mass_com_inertia(m: f64, c: &Vector3<f64>, i_c: &Matrix3<f64>) -> Self {
        // -m [c]×[c]× = m (|c|² I - c cᵀ)
        let ibar = i_c + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m;
        Self { mass: m, h: c * m, ibar }
    }

    /// `I v`: the momentum `[m v - h × ω; h × v + ibar ω]` of a body moving with twist `v`.
    #[inline]
    pub fn mul_motion(&self, v: &Vector6<f64>) -> Vector6<f64> {
        let (vl, va) = (lin(v), ang(v));
        stack(&(vl * self.mass - self.h.cross(&va)), &(self.h.cross(&vl) + self.ibar * va))
    }

    /// Adds another inertia about the same point in the same axes.
    #[inline]
    pub fn add_assign(&mut self, other: &SpatialInertia) {
        self.mass += other.mass;
        self.h += other.h;
        self.ibar += other.ibar;
    }

    /// CoM relative to the reference point (zero for a massless body).
    pub fn com(&self) -> Vector3<f64> {
        if self.mass > 0.0 {
            self.h / self.mass
        } else {
            Vector3::zeros()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn momentum_matches_point_mass_mechanics() {
        // A point mass of 2 kg at c moving with twist V: p = m (v + ω × c), l = c × p.
        let c = Vector3::new(0.3, -0.2, 0.5);
        let inertia = SpatialInertia::from_mass_com_inertia(2.0, &c, &Matrix3::zeros());
        let v = Vector6::new(0.1, 0.2, -0.3, 0.7, -0.4, 0.9);
        let h = inertia.mul_motion(&v);
        let vc = lin(&v) + ang(&v).cross(&c);
        let p = vc * 2.0;
        assert!((lin(&h) - p).norm() < 1e-15);
        assert!((ang(&h) - c.cross(&p)).norm() < 1e-15);
    }

    #[test]
    fn cross_products_are_dual() {
        // (v × m)ᵀ f = -mᵀ (v ×* f): the defining duality of the two cross products.
        let v = Vector6::new(0.1, 0.2, -0.3, 0.7, -0.4, 0.9);
        let m = Vector6::new(-0.5, 0.3, 0.2, 0.1, 0.6, -0.8);
        let f = Vector6::new(1.5, -0.3, 0.4, -0.2, 0.1, 0.3);
        let lhs = motion_cross(&v, &m).dot(&f);
        let rhs = -m.dot(&force_cross(&v, &f));
        assert!((lhs - rhs).abs() < 1e-15);
        assert!((skew(&ang(&v)) * lin(&m) - ang(&v).cross(&lin(&m))).norm() < 1e-16);
    }
}
