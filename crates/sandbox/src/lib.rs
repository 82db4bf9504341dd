//! # sandbox
//!
//! HOAP-2 in Rapier under the RNS controller of `rns-control`: the plant, the closed-loop
//! scenario runner, logs and plots, headless wgpu rendering, and the configuration, command line,
//! watch mode and sweeps around them. Conventions: `docs/conventions.md`.
//!
//! Modules follow the data flow: model (`rns-control`) → controller (`rns-control`) →
//! [`plant`] → [`scenario`] (with the [`feasibility`] report) → [`output`] and [`frames`]/[`render`]; [`config`], [`session`],
//! [`watch`] and [`sweep`] drive it, and [`cli`] parses the command line on top of them.

// Printing never panics: `println!`, `print!`, `eprintln!` and `eprint!` panic when the stream
// is closed (`sandbox | head -1`), which would kill a run halfway. Inside this crate they are
// these versions (macros defined here are in scope in every module below), which drop the text
// instead; see `console`.
#[allow(unused_macros)]
macro_rules! println {
    ($($arg:tt)*) => { $crate::console::out(format_args!($($arg)*)) };
}
#[allow(unused_macros)]
macro_rules! print {
    ($($arg:tt)*) => { $crate::console::out_raw(format_args!($($arg)*)) };
}
#[allow(unused_macros)]
macro_rules! eprintln {
    ($($arg:tt)*) => { $crate::console::err(format_args!($($arg)*)) };
}
#[allow(unused_macros)]
macro_rules! eprint {
    ($($arg:tt)*) => { $crate::console::err_raw(format_args!($($arg)*)) };
}

// The physics and the run.
pub mod feasibility;
pub mod perturb;
pub mod plant;
pub mod scenario;

// What a run writes and shows.
pub mod frames;
pub mod output;
pub mod render;

// How users drive it: the config, what run/watch/sweep share, and the command line on top.
pub mod budget;
pub mod config;
pub mod console;
pub mod interrupt;
pub mod outdir;
pub mod preflight;
pub mod session;
pub mod sweep;
pub mod watch;

pub mod cli;
