//! `simulation.torque_limits = "saturate"` in the plant: the robot moves exactly as if it had
//! been given the clamped torques, and the saturated steps are counted.

use nalgebra::DVector;
use rns_plant::{Plant, PlantSettings, RapierPlant, TorqueLimitMode};

use crate::plant_common::{model, q_init};

#[test]
fn a_saturating_plant_applies_the_clamped_torque_and_counts_the_steps() {
    let model = model();
    let q0 = q_init(&model);
    let n = model.n_joints();
    let limits: Vec<f64> = (0..n).map(|j| 0.5 + 0.1 * j as f64).collect();
    let mut settings = PlantSettings { effort_limits: limits.clone(), ..PlantSettings::default() };
    settings.wall.enabled = false;
    let saturating = PlantSettings { torque_limits: TorqueLimitMode::Saturate, ..settings.clone() };
    let mut a = RapierPlant::new(&model, &q0, &saturating).unwrap();
    let mut b = RapierPlant::new(&model, &q0, &settings).unwrap();
    // Alternating signs, every other joint beyond its limit by up to 3 N·m.
    let tau = DVector::from_fn(n, |j, _| if j % 2 == 0 { (-1f64).powi(j as i32 / 2) * (limits[j] + 3.0) } else { 0.1 });
    let clamped = DVector::from_fn(n, |j, _| tau[j].clamp(-limits[j], limits[j]));
    assert_ne!(tau, clamped);
    for _ in 0..50 {
        a.step(&tau).unwrap();
        b.step(&clamped).unwrap();
    }
    let (mut qa, mut va) = (q0.clone(), DVector::zeros(model.nv()));
    let (mut qb, mut vb) = (q0.clone(), DVector::zeros(model.nv()));
    a.state(&mut qa, &mut va);
    b.state(&mut qb, &mut vb);
    assert_eq!(qa.joints, qb.joints, "bit for bit the clamped torque's motion");
    assert_eq!(va, vb);
    assert_eq!(a.torque_saturated_steps(), 50);
    assert_eq!(b.torque_saturated_steps(), 0, "monitoring clamps nothing");
    assert_eq!(a.torque_limiter().saturated_joints(), (n as u32).div_ceil(2));
    // Within the limits nothing is counted.
    a.step(&clamped).unwrap();
    assert_eq!(a.torque_saturated_steps(), 50);
}
