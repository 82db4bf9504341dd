//! # sandbox
//!
//! HOAP-2 in Rapier under the RNS controller of `rns-control`: the plant, the closed-loop
//! scenario runner, logs and plots, headless wgpu rendering, and the configuration, command line,
//! watch mode and sweeps around them. Conventions: `docs/conventions.md`.
//!
//! Modules follow the data flow: model (`rns-control`) → controller (`rns-control`) →
//! [`plant`] → [`scenario`] (with the [`feasibility`] report) → [`output`] and [`frames`]/[`render`]; [`config`], [`session`],
//! [`watch`] and [`sweep`] drive it, and [`cli`] parses the command line on top of them.

// The physics and the run.
pub mod feasibility;
pub mod plant;
pub mod scenario;

// What a run writes and shows.
pub mod frames;
pub mod output;
pub mod render;

// How users drive it: the config, what run/watch/sweep share, and the command line on top.
pub mod config;
pub mod session;
pub mod sweep;
pub mod watch;

pub mod cli;
