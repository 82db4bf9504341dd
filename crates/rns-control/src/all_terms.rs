//! All the terms of the equation of motion at once, for callers that want every quantity of one
//! state (the controller, each step). Like Pinocchio's `computeAllTerms`, it is its own file: it
//! only calls the algorithms, each of which lives in its own module and takes [`Data`].

use nalgebra::DVector;

use crate::{Configuration, Data, Model};

/// Everything the controller needs at one step: [`forward_kinematics`](crate::forward_kinematics),
/// [`mass_matrix`](crate::mass_matrix), [`bias_terms`](crate::bias_terms),
/// [`center_of_mass`](crate::center_of_mass) and [`momentum`](crate::momentum). Frame Jacobians
/// are then available through [`frame_jacobian`](crate::frame_jacobian).
pub fn update_all(model: &Model, data: &mut Data, q: &Configuration, v: &DVector<f64>) {
    crate::kinematics::forward_kinematics(model, data, q, v);
    crate::crba::mass_matrix(model, data);
    crate::rnea::bias_terms(model, data);
    crate::centroidal::center_of_mass(model, data);
    crate::centroidal::momentum(model, data);
}
