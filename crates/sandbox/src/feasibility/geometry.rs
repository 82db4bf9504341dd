//! The contact geometry of one sole, as plain functions of its reaction wrench.
//!
//! Conventions: the wrench is the floor's reaction **on** the sole, expressed in the sole frame
//! (`RLEGEE` / `LLEGEE`: origin in the sole plane, z up out of the floor), the moment about the
//! sole frame origin. Lengths in m, forces in N, moments in N·m.
//!
//! - Normal force `f_n = f_z`; a sole pushes on the floor only while `f_n > 0`.
//! - Centre of pressure: the point `p` of the sole plane about which the moment has no
//!   horizontal part. A force `f` at `p = (p_x, p_y, 0)` has the moment `p × f` about the origin,
//!   whose x and y parts are `(p_y f_z, −p_x f_z)`, so `p = (−n_y / f_z, n_x / f_z)`.
//! - CoP margin: the signed distance of `p` to the nearest edge of the sole polygon, positive
//!   inside ([`SolePolygon::signed_distance`]); the CoP of a real floor contact can never leave
//!   the polygon, so a negative margin is a wrench no floor can give.
//! - Friction use `|f_t| / f_n` with `f_t = (f_x, f_y)`: Coulomb friction holds it while it is
//!   at most μ.
//! - Torsional friction use: the yaw moment against the largest one friction can give with the
//!   rest of the wrench as it is, from the contact wrench cone of the polygon's bounding
//!   rectangle (Caron, Pham, Nakamura, ICRA 2015): with `τ` the moment about the rectangle's
//!   centre and (X, Y) its half-lengths, `τ_min ≤ τ_z ≤ τ_max` where
//!   `τ_max = μ(X+Y) f_z − |Y f_x + μ τ_x| − |X f_y + μ τ_y|` and
//!   `τ_min = −μ(X+Y) f_z + |Y f_x − μ τ_x| + |X f_y − μ τ_y|`. The use is `τ_z / τ_max` (or
//!   `τ_z / τ_min` for a negative yaw). Any pressure and friction distribution over the rectangle
//!   with pointwise friction pyramids of μ gives a wrench in that cone, and the Coulomb cone lies
//!   inside the pyramid, so a use above 1 is certainly infeasible: the sole would spin. The
//!   capacity shrinks to 0 as the CoP nears a corner, and with it the moment a sole can take
//!   (a sole on one corner pivots about it), which a bound of the moment alone would miss.

use nalgebra::{Isometry3, Vector2, Vector3, Vector6};
use rns_control::SolePolygon;

/// A sole's reaction wrench in its own frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SoleWrench {
    /// Force on the sole, sole axes, N.
    pub force: Vector3<f64>,
    /// Moment on the sole about the sole frame origin, sole axes, N·m.
    pub moment: Vector3<f64>,
}

/// The plant's measurement `[f; n]` (world axes, moment about the sole origin) in the sole frame
/// of world pose `sole`: both parts rotated by `Rᵀ` (the reference point is already the origin).
pub fn to_sole_frame(world: &Vector6<f64>, sole: &Isometry3<f64>) -> SoleWrench {
    let r = sole.rotation.inverse();
    SoleWrench {
        force: r * Vector3::new(world[0], world[1], world[2]),
        moment: r * Vector3::new(world[3], world[4], world[5]),
    }
}

/// The normal force `f_n = f_z`, N (> 0: pressing on the floor).
pub fn normal_force(w: &SoleWrench) -> f64 {
    w.force.z
}

/// The centre of pressure in the sole plane, m; `None` when the sole does not press (`f_n ≤ 0`).
pub fn centre_of_pressure(w: &SoleWrench) -> Option<Vector2<f64>> {
    let fz = w.force.z;
    (fz > 0.0).then(|| Vector2::new(-w.moment.y / fz, w.moment.x / fz))
}

/// Signed distance of the CoP to the nearest edge of `polygon`, m, positive inside.
pub fn cop_margin(polygon: &SolePolygon, cop: &Vector2<f64>) -> f64 {
    polygon.signed_distance(cop)
}

/// `|f_t| / f_n`: 0 without tangential force, `INFINITY` for a tangential force on a sole that
/// does not press.
pub fn friction_use(w: &SoleWrench) -> f64 {
    let ft = w.force.x.hypot(w.force.y);
    if ft == 0.0 {
        0.0
    } else if w.force.z > 0.0 {
        ft / w.force.z
    } else {
        f64::INFINITY
    }
}

/// The free moment about the CoP `cop`, `n_z − (p_x f_y − p_y f_x)`, N·m.
pub fn moment_about_cop(w: &SoleWrench, cop: &Vector2<f64>) -> f64 {
    w.moment.z - (cop.x * w.force.y - cop.y * w.force.x)
}

/// Torsional friction use `τ_z / τ_max` (or `τ_z / τ_min`) of the contact wrench cone of
/// `polygon`'s bounding rectangle (module docs); 0 without yaw moment, `INFINITY` with a yaw
/// moment the wrench leaves no capacity for.
pub fn torsion_use(w: &SoleWrench, polygon: &SolePolygon, mu: f64) -> f64 {
    let (c, half) = polygon.bounding_rectangle();
    let (f, n) = (&w.force, &w.moment);
    let (tx, ty, tz) = (n.x - c.y * f.z, n.y + c.x * f.z, n.z - c.x * f.y + c.y * f.x);
    let (x, y) = (half.x, half.y);
    let bound = if tz > 0.0 {
        mu * (x + y) * f.z - (y * f.x + mu * tx).abs() - (x * f.y + mu * ty).abs()
    } else if tz < 0.0 {
        -mu * (x + y) * f.z + (y * f.x - mu * tx).abs() + (x * f.y - mu * ty).abs()
    } else {
        return 0.0;
    };
    if tz / bound > 0.0 {
        tz / bound
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    /// HOAP-2's sole: x ∈ [−40, 58] mm, y ∈ ±31.5 mm.
    fn sole() -> SolePolygon {
        SolePolygon::from_vertices(&[[-0.040, -0.0315], [0.058, -0.0315], [0.058, 0.0315], [-0.040, 0.0315]]).unwrap()
    }

    /// The wrench of a force `f` applied at the sole-plane point `(px, py)` plus a free moment
    /// `mz`, about the origin.
    fn at(px: f64, py: f64, f: Vector3<f64>, mz: f64) -> SoleWrench {
        let m = Vector3::new(px, py, 0.0).cross(&f) + Vector3::new(0.0, 0.0, mz);
        SoleWrench { force: f, moment: m }
    }

    #[test]
    fn cop_of_a_force_applied_at_a_point_is_that_point() {
        let w = at(0.021, -0.013, Vector3::new(2.0, -1.0, 30.0), 0.05);
        let p = centre_of_pressure(&w).unwrap();
        assert!((p - Vector2::new(0.021, -0.013)).norm() < 1e-15, "{p}");
        assert!((moment_about_cop(&w, &p) - 0.05).abs() < 1e-15);
        assert_eq!(normal_force(&w), 30.0);
        assert!(centre_of_pressure(&at(0.0, 0.0, Vector3::new(0.0, 0.0, 0.0), 0.0)).is_none());
        assert!(centre_of_pressure(&at(0.0, 0.0, Vector3::new(0.0, 0.0, -5.0), 0.0)).is_none(), "pulling");
    }

    #[test]
    fn margin_inside_on_the_edge_and_outside() {
        let poly = sole();
        let f = Vector3::new(0.0, 0.0, 30.0);
        // Inside: 9 mm ahead of the ankle, 10 mm to the left: nearest edge y = +31.5 mm, 21.5 mm away.
        let p = centre_of_pressure(&at(0.009, 0.010, f, 0.0)).unwrap();
        assert!((cop_margin(&poly, &p) - 0.0215).abs() < 1e-12);
        // The centre of the sole: 31.5 mm from the long edges (49 mm from the short ones).
        let p = centre_of_pressure(&at(0.009, 0.0, f, 0.0)).unwrap();
        assert!((cop_margin(&poly, &p) - 0.0315).abs() < 1e-12);
        // On the front edge x = 58 mm.
        let p = centre_of_pressure(&at(0.058, 0.0, f, 0.0)).unwrap();
        assert!(cop_margin(&poly, &p).abs() < 1e-12, "{}", cop_margin(&poly, &p));
        // Outside, 5 mm beyond the heel: -5 mm.
        let p = centre_of_pressure(&at(-0.045, 0.0, f, 0.0)).unwrap();
        assert!((cop_margin(&poly, &p) + 0.005).abs() < 1e-12);
        // Outside a corner by (3, 4) mm: the distance to the corner, -5 mm.
        let p = centre_of_pressure(&at(0.061, 0.0355, f, 0.0)).unwrap();
        assert!((cop_margin(&poly, &p) + 0.005).abs() < 1e-12);
        // The same wrench from a moment alone: 30 N at the origin plus n_x = 0.03 N·m moves the
        // CoP 1 mm to the left.
        let w = SoleWrench { force: f, moment: Vector3::new(0.03, 0.0, 0.0) };
        let p = centre_of_pressure(&w).unwrap();
        assert!((p - Vector2::new(0.0, 0.001)).norm() < 1e-15, "{p}");
    }

    #[test]
    fn friction_use_is_tangential_over_normal() {
        assert_eq!(friction_use(&at(0.0, 0.0, Vector3::new(0.0, 0.0, 30.0), 0.0)), 0.0);
        let u = friction_use(&at(0.0, 0.0, Vector3::new(3.0, -4.0, 20.0), 0.0));
        assert!((u - 0.25).abs() < 1e-15);
        assert_eq!(friction_use(&at(0.0, 0.0, Vector3::new(1.0, 0.0, 0.0), 0.0)), f64::INFINITY);
        assert_eq!(friction_use(&at(0.0, 0.0, Vector3::new(0.0, 0.0, 0.0), 0.0)), 0.0);
    }

    #[test]
    fn torsion_use_from_the_rectangle_contact_wrench_cone() {
        let poly = sole();
        // CoP at the sole centre (9 mm, 0), no horizontal force: friction pyramids at the four
        // corners resist a yaw of at most μ (X + Y) f_z = 0.5 · 0.0805 m · 30 N, either way.
        let cap = 0.5 * (0.049 + 0.0315) * 30.0;
        for mz in [0.2, -0.2] {
            let w = at(0.009, 0.0, Vector3::new(0.0, 0.0, 30.0), mz);
            assert!((torsion_use(&w, &poly, 0.5) - 0.2 / cap).abs() < 1e-12, "{mz}");
        }
        assert_eq!(torsion_use(&at(0.009, 0.0, Vector3::new(0.0, 0.0, 30.0), 0.0), &poly, 0.5), 0.0);
        // Halfway to the (+x, +y) corner the capacity has halved; at the corner nothing is left.
        let w = at(0.009 + 0.0245, 0.01575, Vector3::new(0.0, 0.0, 30.0), 0.2);
        assert!((torsion_use(&w, &poly, 0.5) - 0.2 / (0.5 * cap)).abs() < 1e-9, "{}", torsion_use(&w, &poly, 0.5));
        let w = at(0.058, 0.0315, Vector3::new(0.0, 0.0, 30.0), 1e-6);
        assert_eq!(torsion_use(&w, &poly, 0.5), f64::INFINITY);
        // The same limit as the contact QP's rows (rns-control), with the same μ.
        let rows = rns_control::sole::rectangle_torsion_rows(
            &nalgebra::Vector2::new(0.009, 0.0),
            &nalgebra::Vector2::new(0.049, 0.0315),
            0.5,
        );
        for (px, py, fx, fy, mz) in [(0.02, -0.01, 3.0, -2.0, 0.3), (-0.03, 0.02, -4.0, 1.0, -0.25)] {
            let w = at(px, py, Vector3::new(fx, fy, 30.0), mz);
            let y = [w.force.x, w.force.y, w.force.z, w.moment.x, w.moment.y, w.moment.z];
            let worst = rows.iter().map(|a| a.iter().zip(&y).map(|(a, y)| a * y).sum::<f64>()).fold(f64::MIN, f64::max);
            assert_eq!(
                torsion_use(&w, &poly, 0.5) > 1.0,
                worst > 0.0,
                "({px}, {py}): use {}",
                torsion_use(&w, &poly, 0.5)
            );
        }
    }

    #[test]
    fn the_world_measurement_turns_into_the_sole_frame() {
        // A sole turned 90° about z at (1, 2, 0): a world +x force is the sole's -y.
        let sole = Isometry3::from_parts(
            Translation3::new(1.0, 2.0, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2),
        );
        let w = to_sole_frame(&Vector6::new(1.0, 0.0, 30.0, 0.0, 0.3, 0.0), &sole);
        assert!((w.force - Vector3::new(0.0, -1.0, 30.0)).norm() < 1e-15, "{}", w.force);
        assert!((w.moment - Vector3::new(0.3, 0.0, 0.0)).norm() < 1e-15, "{}", w.moment);
        // n_x = 0.3 about the sole origin with 30 N: the CoP is 10 mm to the sole's left.
        let p = centre_of_pressure(&w).unwrap();
        assert!((p - Vector2::new(0.0, 0.01)).norm() < 1e-15, "{p}");
    }
}
