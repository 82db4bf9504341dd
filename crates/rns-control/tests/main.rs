//! rns-control's integration tests, in one binary so that they link once. Each module is one
//! topic; `model_support` and the examples' `support` hold what several share.

// Allocations are counted per thread, so the allocation tests run beside the others.
#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;

mod counting_alloc;
mod model_support;
#[path = "../examples/support/mod.rs"]
mod support;

mod closed_loop_exact;
mod controller;
mod controller_pose;
mod controller_qp;
mod controller_qp_alloc;
mod distribution_margins;
mod model_actuator_limits;
mod model_dynamics;
mod model_errors;
mod model_hoap2;
mod model_kinematics;
mod model_momentum;
mod model_no_alloc;
mod model_sole;
mod pinocchio_reference;
mod urdf_asset;
mod urdf_loader;
mod urdf_wild;
