//! Standing still with both feet welded: the plant's measured sole wrenches, through the
//! feasibility geometry, give back the statics computed by hand.
//!
//! Static indeterminacy: with both soles welded the robot is a closed chain, and the 12 weld
//! reactions are *not* fixed by the statics of the whole robot (6 equations): any internal wrench
//! (the legs squeezing or twisting the floor between the feet) can be added. They are fixed by
//! the joint torques: at rest `[0; τ] + J_Fᵀ λ = G` has exactly one solution `λ` for a given
//! `τ` (`J_F` has full rank 12). So the test chooses the standing case by choosing `τ`: the
//! holding torque of the distribution with **no internal wrench**, in which each sole carries a
//! purely vertical force through a point of its own x axis at the CoM's x. That distribution
//! follows from the CoM and the feet alone (the lever rule across the feet, the CoM's x along
//! them), the plant must reproduce it, and the report must read it back:
//! - `Σ f_z = m g` within 1e-6 relative;
//! - each CoP at `(x_c − x_sole, 0)` in its sole frame, the weight split
//!   `F_R = m g (y_L − y_c) / (y_L − y_R)`, `F_L = m g − F_R`;
//! - friction use 0 (no tangential force anywhere), to the solver's residual.
//!
//! The same on contact feet checks the decoding of the floor's contact forces against gravity.

use nalgebra::{DVector, Matrix6xX, Vector2, Vector3, Vector6};
use rns_control::Data;
use rns_plant::{FootModel, PlantSettings, RapierPlant};
use sandbox::feasibility::geometry;

use crate::plant_common::{model, q_init};

#[test]
fn standing_still_the_welded_soles_carry_the_weight_at_the_hand_computed_cops() {
    standing(FootModel::Welded, 1e-6, 1e-6, 1e-5);
}

/// The same on contact feet: the floor's contact forces, summed point by point with their
/// moments about the sole origins, must carry the weight at the same CoPs (the reaction is set
/// by τ in the same way: the floor closes the same loop, as long as every point sticks and
/// presses). The floor's friction converges more loosely than the welds.
#[test]
fn standing_still_on_the_floor_the_contact_forces_carry_the_weight_at_the_same_cops() {
    standing(FootModel::Contact, 1e-6, 1e-5, 1e-4);
}

/// The holding torque of the no-internal-wrench distribution at `q` (module docs), with that
/// distribution's weight split and CoPs (world).
struct Statics {
    tau: DVector<f64>,
    split: [f64; 2],
    cop_world: [Vector3<f64>; 2],
}

fn statics(model: &rns_control::Model, q: &rns_control::Configuration, g: f64) -> Statics {
    let nv = model.nv();
    let mut data = Data::new(model);
    rns_control::update_all(model, &mut data, q, &DVector::zeros(nv));
    let mg = model.total_mass() * g;
    let c = data.com;
    let soles = ["RLEGEE", "LLEGEE"].map(|n| model.frame_id(n).unwrap());
    let o = soles.map(|s| data.frame_pose[s.index()].translation.vector);
    // The lever rule across the feet and the CoM's x along them.
    let f_r = mg * (o[1].y - c.y) / (o[1].y - o[0].y);
    let split = [f_r, mg - f_r];
    let cop_world = [0, 1].map(|k| Vector3::new(c.x, o[k].y, o[k].z));
    let mut lambda = DVector::zeros(12);
    for k in 0..2 {
        let f = Vector3::new(0.0, 0.0, split[k]);
        let n = (cop_world[k] - o[k]).cross(&f);
        lambda.fixed_rows_mut::<3>(6 * k).copy_from(&f);
        lambda.fixed_rows_mut::<3>(6 * k + 3).copy_from(&n);
    }
    let mut j_f = nalgebra::DMatrix::zeros(12, nv);
    let mut jk = Matrix6xX::zeros(nv);
    for k in 0..2 {
        rns_control::frame_jacobian(model, &data, soles[k], &mut jk);
        j_f.view_mut((6 * k, 0), (6, nv)).copy_from(&jk);
    }
    // At rest: [0; τ] + J_Fᵀ λ = G. The base rows are the whole robot's statics, which λ meets
    // by construction (checked); the joint rows give the holding torque.
    let generalized = &data.bias_gravity - j_f.transpose() * &lambda;
    let base_residual = generalized.rows(0, 6).amax();
    assert!(base_residual < 1e-9 * mg, "λ does not balance gravity: {base_residual:.3e}");
    Statics { tau: generalized.rows(6, model.n_joints()).into_owned(), split, cop_world }
}

/// `force_tol`: relative to m g; `cop_tol`: m; `friction_tol`: of the friction use.
fn standing(feet: FootModel, force_tol: f64, cop_tol: f64, friction_tol: f64) {
    let model = model();
    let nv = model.nv();
    let mut settings = PlantSettings::default();
    settings.wall.enabled = false;
    settings.feet.model = feet;
    let g = settings.gravity;
    let mg = model.total_mass() * g;
    let mut q = q_init(&model);
    let mut v = DVector::zeros(nv);
    let mut plant = RapierPlant::new(&model, &q, &settings).unwrap();
    // Standing under a pure feed-forward torque is an unstable equilibrium (with both soles held
    // the upper body keeps 6 DOF: an inverted pendulum), so the torque must be the holding torque
    // of the state the plant actually settles in (the welds' and the floor's µm of give): settle,
    // recompute at the settled state, settle again.
    let mut s = statics(&model, &q, g);
    for _ in 0..3 {
        plant.settle(&s.tau, 100).unwrap();
        plant.state(&mut q, &mut v);
        s = statics(&model, &q, g);
    }
    plant.settle(&s.tau, 100).unwrap();
    for _ in 0..20 {
        plant.step(&s.tau).unwrap();
    }
    plant.state(&mut q, &mut v);
    assert!(v.amax() < 1e-6, "standing still: |ν| = {:.3e}", v.amax());
    let mut data = Data::new(&model);
    rns_control::update_all(&model, &mut data, &q, &v);
    let soles = ["RLEGEE", "LLEGEE"].map(|n| model.frame_id(n).unwrap());

    let w = plant.foot_wrenches();
    let sum_fz = w[0][2] + w[1][2];
    println!("Σ f_z = {sum_fz} N, m g = {mg} N, relative error {:.3e}", (sum_fz - mg).abs() / mg);
    assert!((sum_fz - mg).abs() < 1e-6 * mg, "Σ f_z = {sum_fz} N, m g = {mg} N");
    for k in 0..2 {
        let pose = data.frame_pose[soles[k].index()];
        let sw = geometry::to_sole_frame(&Vector6::from_column_slice(w[k].as_slice()), &pose);
        let cop = geometry::centre_of_pressure(&sw).expect("the sole presses");
        let local = pose.inverse() * nalgebra::Point3::from(s.cop_world[k]);
        let by_hand = Vector2::new(local.x, local.y);
        println!(
            "sole {k}: f_n = {:.6} N (by hand {:.6}), CoP = ({:.6}, {:.6}) mm (by hand ({:.6}, {:.6})), friction use {:.3e}",
            geometry::normal_force(&sw),
            s.split[k],
            cop.x * 1e3,
            cop.y * 1e3,
            by_hand.x * 1e3,
            by_hand.y * 1e3,
            geometry::friction_use(&sw)
        );
        assert!((geometry::normal_force(&sw) - s.split[k]).abs() < force_tol * mg, "sole {k} normal force");
        // 1 µm (welded), 10 µm (contact; both measured < 1 nm): a lever-arm or sign error in the
        // decoding, the frame change or the CoP formula moves it by centimetres.
        assert!((cop - by_hand).norm() < cop_tol, "sole {k}: CoP {cop:?} m, by hand {by_hand:?} m");
        // The solver's tangential residual (measured: use 3e-6 welded, 1.5e-5 on the floor, i.e.
        // 0.1 mN and 0.4 mN) against the 0.09 that the shipped run's squeeze of the feet reaches.
        let u = geometry::friction_use(&sw);
        assert!(u < friction_tol, "sole {k}: friction use {u}");
    }
}
