//! # sandbox
//!
//! HOAP-2 in Rapier under the RNS controller: config and command line, scenario runner, logs and
//! plots, headless wgpu rendering. Conventions: `docs/conventions.md`.

pub mod cli;
pub mod config;
pub mod frames;
pub mod output;
pub mod plant;
pub mod render;
pub mod scenario;
pub mod sweep;
pub mod watch;
