//! The controller's model under `[perturbation.model]`: a perturbed copy of the plant's model
//! (rns-control's `Model::with_inertia_scales`, `with_com_offsets`, `with_armature_scale`).

use nalgebra::Vector3;
use rns_control::{Model, ModelError};

use super::noise::{Noise, Stream};
use crate::config::ModelErrorConfig;

/// The model the controller believes in, or `None` when it is the plant's (every value off).
///
/// Body `b` (model body order) gets the mass and inertia factor
/// `mass_scale · (1 + u_b · mass_spread_percent / 100)` with `u_b` uniform in [−1, 1) from the
/// seed's [`Stream::MassSpread`], and the CoM offset `com_offset · (u_x, u_y, u_z)` in its body
/// frame from [`Stream::ComOffset`]; the armature is multiplied by `armature_scale`.
pub fn controller_model(truth: &Model, cfg: &ModelErrorConfig, seed: u64) -> Result<Option<Model>, ModelError> {
    if cfg.is_off() {
        return Ok(None);
    }
    let nb = truth.bodies().len();
    let mut model = truth.clone();
    if cfg.mass_scale != 1.0 || cfg.mass_spread_percent != 0.0 {
        let mut u = Noise::new(seed, Stream::MassSpread);
        let spread = cfg.mass_spread_percent / 100.0;
        let scales: Vec<f64> = (0..nb).map(|_| cfg.mass_scale * (1.0 + spread * u.symmetric())).collect();
        model = model.with_inertia_scales(&scales)?;
    }
    if cfg.com_offset != 0.0 {
        let mut u = Noise::new(seed, Stream::ComOffset);
        let offsets: Vec<Vector3<f64>> =
            (0..nb).map(|_| Vector3::new(u.symmetric(), u.symmetric(), u.symmetric()) * cfg.com_offset).collect();
        model = model.with_com_offsets(&offsets)?;
    }
    if cfg.armature_scale != 1.0 {
        model = model.with_armature_scale(cfg.armature_scale)?;
    }
    Ok(Some(model))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hoap2() -> Model {
        Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/hoap2.urdf")).unwrap()
    }

    #[test]
    fn off_is_none_and_each_knob_changes_only_its_own_quantity() {
        let m = hoap2();
        assert!(controller_model(&m, &ModelErrorConfig::default(), 3).unwrap().is_none());
        let spread = ModelErrorConfig { mass_spread_percent: 10.0, ..Default::default() };
        let a = controller_model(&m, &spread, 3).unwrap().unwrap();
        let b = controller_model(&m, &spread, 3).unwrap().unwrap();
        let c = controller_model(&m, &spread, 4).unwrap().unwrap();
        let masses = |x: &Model| x.bodies().iter().map(|b| b.mass).collect::<Vec<_>>();
        assert_eq!(masses(&a), masses(&b), "deterministic per seed");
        assert_ne!(masses(&a), masses(&c), "another seed, other draws");
        for (pa, p0) in a.bodies().iter().zip(m.bodies()) {
            let r = pa.mass / p0.mass;
            assert!((0.9..1.1).contains(&r), "{r}");
            assert!((pa.inertia - p0.inertia * r).amax() < 1e-15);
            assert_eq!(pa.com, p0.com, "the spread moves no CoM");
        }
        assert_eq!(a.armature(), m.armature());
        // Adding a CoM offset keeps the mass draws (independent streams) and moves every CoM
        // by at most the offset per axis.
        let both = ModelErrorConfig { mass_spread_percent: 10.0, com_offset: 0.004, ..Default::default() };
        let d = controller_model(&m, &both, 3).unwrap().unwrap();
        assert_eq!(masses(&d), masses(&a));
        for (pd, p0) in d.bodies().iter().zip(m.bodies()) {
            let off = pd.com - p0.com;
            assert!(off.amax() <= 0.004 && off.amax() > 0.0, "{off}");
        }
        let arm = ModelErrorConfig { armature_scale: 0.5, ..Default::default() };
        let e = controller_model(&m, &arm, 0).unwrap().unwrap();
        for (x, y) in e.armature().iter().zip(m.armature()) {
            assert_eq!(*x, 0.5 * y);
        }
        assert_eq!(masses(&e), masses(&m));
    }
}
