//! The closed-loop scenario runner (the lead replaces this placeholder with the real runner).
//!
//! Placeholder: only the interface the command line calls. [`run`] refuses with
//! [`RunError::NotImplemented`] so that the CLI, `--watch` and `sweep` can be built and their
//! error paths tested before the runner exists.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use crate::config::SandboxConfig;
use crate::output::RunSummary;

/// What one run writes and shows, beyond what the config says.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RunOptions {
    /// Folder for every output file (created if missing).
    pub out_dir: PathBuf,
    /// Render `frames/` and `contact_sheet.png`.
    pub render_frames: bool,
    /// Show a progress bar.
    pub progress: bool,
    /// Write the time-series CSV.
    pub write_csv: bool,
    /// Write `fig2.png`.
    pub write_plot: bool,
}

/// Why a run did not complete.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The runner is not written yet.
    #[error("the scenario runner is not implemented yet")]
    NotImplemented,
    /// The cancel flag was raised (a `--watch` restart).
    #[error("the run was cancelled")]
    Cancelled,
}

/// Run the scenario of `config`; `cancel` is checked every control step.
pub fn run(config: &SandboxConfig, opts: &RunOptions, cancel: Option<&AtomicBool>) -> Result<RunSummary, RunError> {
    let _ = (config, opts, cancel);
    Err(RunError::NotImplemented)
}
