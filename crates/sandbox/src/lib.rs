//! # sandbox
//!
//! The application around the RNS controller of `rns-control`: the configuration, the closed-loop
//! run of the wiping scenario on a plant of `rns-plant`, the perturbation layer, the feasibility
//! report, the logs, plots and frames (drawn by `rns-render`), and the command line, watch mode
//! and sweeps around them. Conventions: `docs/conventions.md`; the layers: `ARCHITECTURE.md`.
//!
//! Modules follow the data flow in layers, each using only the layers before it
//! (`tests/module_layers.rs` checks it): [`console`] and [`interrupt`] → [`config`] →
//! [`preflight`], [`perturb`], [`feasibility`], [`overlay`], [`outdir`] and [`budget`] →
//! [`output`] and [`video`] → [`scenario`] (one run) → [`session`] → [`watch`] and [`sweep`] →
//! [`cli`].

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
pub mod scenario;

// What a run writes and shows.
pub mod output;
pub mod overlay;
pub mod video;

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
