//! What `run`, `watch` and `sweep` share: finding and loading the config with the command
//! line's overrides, and writing the configuration a run used beside its outputs.
//!
//! The command line ([`crate::cli`]) only parses flags and calls into [`crate::scenario`],
//! [`crate::watch`] and [`crate::sweep`]; those in turn use this module, never the CLI.

use std::path::{Path, PathBuf};

use crate::config::{load_config, parse_set_arg, ConfigError, SandboxConfig, SetArg};
use crate::scenario::RunError;

/// The shipped config, for running from a checkout without `--config`.
const COMPILED_DEFAULT_CONFIG: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/sandbox.toml");

/// Why a run, a watch or a sweep failed (after the command line itself parsed).
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    /// The config (or the URDF it names) is bad.
    #[error("{0}")]
    Config(#[from] ConfigError),
    /// The run failed.
    #[error("run failed: {0}")]
    Run(#[from] RunError),
    /// A file or folder could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Write {
        /// The file or folder.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A sweep could not be set up or finished.
    #[error("{0}")]
    Sweep(String),
    /// `sandbox plot` could not read its CSV or draw (the message names the file or column).
    #[error("{0}")]
    Plot(String),
}

/// Command-line overrides applied on top of the loaded config.
#[derive(Clone, Debug, Default)]
pub struct Overrides {
    /// `--out DIR`.
    pub out: Option<PathBuf>,
    /// `--no-render`.
    pub no_render: bool,
}

/// Load and check the config at `path` with the `--set` overrides, then apply `--out` and
/// `--no-render`. Everything is checked here, before any run: syntax, keys, ranges, the URDF.
///
/// `--no-render` is applied as the override `output.frames=false` before validation, so the
/// checks that only matter for rendering (the contact-sheet times) do not get in the way.
pub fn load_checked(path: &Path, sets: &[SetArg], overrides: &Overrides) -> Result<SandboxConfig, ConfigError> {
    let mut config = if overrides.no_render {
        let mut sets = sets.to_vec();
        let mut off = parse_set_arg("output.frames=false")?;
        off.flag = "--no-render";
        sets.push(off);
        load_config(path, &sets)?
    } else {
        load_config(path, sets)?
    };
    if let Some(out) = &overrides.out {
        config.output.dir = out.clone();
    }
    Ok(config)
}

/// The config file to use: `--config`, else `assets/sandbox.toml` in the current folder, else
/// the one shipped with the source tree.
pub fn config_path(cli_config: Option<&Path>) -> PathBuf {
    if let Some(p) = cli_config {
        return p.to_path_buf();
    }
    let local = Path::new("assets/sandbox.toml");
    if local.is_file() {
        local.to_path_buf()
    } else {
        PathBuf::from(COMPILED_DEFAULT_CONFIG)
    }
}

/// Write `config_used.toml` into `dir` (created if missing).
pub fn write_config_used(config: &SandboxConfig, dir: &Path) -> Result<PathBuf, SessionError> {
    std::fs::create_dir_all(dir).map_err(|source| SessionError::Write { path: dir.to_path_buf(), source })?;
    let path = dir.join("config_used.toml");
    std::fs::write(&path, config.to_toml_string())
        .map_err(|source| SessionError::Write { path: path.clone(), source })?;
    Ok(path)
}
