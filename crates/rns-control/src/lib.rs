//! # rns-control
//!
//! The HOAP-2 model from URDF, floating-base kinematics and dynamics, the task trajectories and
//! the Reaction Null-Space (RNS) motion/force controller of Okawa et al. It depends on no physics
//! engine and no GPU: state in, joint torques out. Conventions: `docs/conventions.md`.

pub mod controller;
pub mod task;
pub mod trajectory;

pub mod all_terms;
pub mod centroidal;
pub mod configuration;
pub mod crba;
pub mod data;
pub mod error;
pub mod jacobian;
pub mod kinematics;
pub mod model;
mod perturbed;
pub mod rnea;
pub mod sole;
pub mod spatial;
mod urdf;

pub use all_terms::update_all;
pub use centroidal::{center_of_mass, momentum};
pub use configuration::Configuration;
pub use crba::mass_matrix;
pub use data::Data;
pub use error::ModelError;
pub use jacobian::{frame_jacobian, frame_jacobian_dot_times_v};
pub use kinematics::{forward_kinematics, frame_velocity};
pub use model::{
    Body, CollisionBox, Frame, FrameId, Geometry, JointIndex, JointKind, LinkId, LoadOptions, Model, Visual,
};
pub use rnea::{bias_terms, rnea};
pub use sole::{PolygonError, SolePolygon};
pub use urdf::RNS_NAMESPACE;
