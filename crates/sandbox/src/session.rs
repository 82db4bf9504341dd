//! What `run`, `watch` and `sweep` share: finding and loading the config with the command
//! line's overrides, and writing the configuration a run used beside its outputs.
//!
//! The command line ([`crate::cli`]) only parses flags and calls into [`crate::scenario`],
//! [`crate::watch`] and [`crate::sweep`]; those in turn use this module, never the CLI.

use std::path::{Path, PathBuf};

use crate::config::{load_config_checked, parse_set_arg, ConfigError, SandboxConfig, SetArg};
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
    /// The output folder cannot take the run (another run has it, it is a file, ...).
    #[error("{0}")]
    Folder(#[from] crate::outdir::FolderError),
    /// The job is larger than the user agreed to, or than the free disk.
    #[error("{0}")]
    TooLarge(String),
    /// `--rerun` on a sandbox built without the `rerun` feature.
    #[error("{0}")]
    Rerun(String),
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
        load_config_checked(path, &sets, crate::preflight::check)?
    } else {
        load_config_checked(path, sets, crate::preflight::check)?
    };
    if let Some(out) = &overrides.out {
        config.output.dir = out.clone();
    }
    if let Some(note) = keep_config_folder(path, &mut config, overrides.out.is_some())? {
        crate::console::err(format!("note: {note}"));
    }
    note_robot_once(&config);
    warn_ignored_once(&config);
    Ok(config)
}

/// A warning for each setting the run ignores ([`crate::config::ignored_settings`]), each the
/// first time this process meets it (a sweep loads its config once per variant).
fn warn_ignored_once(config: &SandboxConfig) {
    static WARNED: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());
    for w in crate::config::ignored_settings(config) {
        let mut warned = WARNED.lock().unwrap_or_else(|p| p.into_inner());
        if !warned.contains(&w) {
            crate::console::err(format!("warning: {w}"));
            warned.push(w);
        }
    }
}

/// The sibling folder a run of a config that lives in its own output folder writes to.
pub fn rerun_dir(dir: &Path) -> PathBuf {
    let name = dir.file_name().map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    dir.with_file_name(format!("{name}-rerun"))
}

/// A run clears its output folder first, so it must not run into the folder that holds its
/// own config file (`sandbox --config out/config_used.toml` reproducing the run in `out/`).
/// With `--out` given, that is refused; otherwise the outputs go to the sibling
/// [`rerun_dir`] (`out-rerun/`), and the note saying so is returned.
fn keep_config_folder(
    path: &Path,
    config: &mut SandboxConfig,
    explicit_out: bool,
) -> Result<Option<String>, ConfigError> {
    let (Ok(file), Ok(dir)) = (std::fs::canonicalize(path), std::fs::canonicalize(&config.output.dir)) else {
        return Ok(None); // a folder that does not exist yet holds no config
    };
    if !file.starts_with(&dir) {
        return Ok(None);
    }
    let out = config.output.dir.clone();
    if explicit_out {
        return Err(ConfigError::Syntax {
            location: None,
            message: format!(
                "--out {} holds the config file being run ({}), and a run first removes the previous run's \
                 files from its folder; give another folder, e.g. --out {}",
                out.display(),
                path.display(),
                rerun_dir(&out).display()
            ),
        });
    }
    let sibling = rerun_dir(&out);
    config.output.dir = sibling.clone();
    Ok(Some(format!(
        "{} is inside the output folder {}; this run writes to {} instead, so the run it came from stays \
         (give --out to choose)",
        path.display(),
        out.display(),
        sibling.display()
    )))
}

/// Prints the notes of loading the robot (joints locked, elements ignored: `Model::notes`) and
/// a warning for each mesh visual that cannot be drawn (`rns_render::RobotMeshes::warnings`) the
/// first time this process loads that profile and URDF (a sweep loads it once per variant,
/// `--watch` once per save).
fn note_robot_once(config: &SandboxConfig) {
    static NOTED: std::sync::Mutex<Vec<(String, PathBuf)>> = std::sync::Mutex::new(Vec::new());
    let key = (config.robot.profile.clone(), config.robot.urdf.clone());
    {
        let mut noted = NOTED.lock().unwrap_or_else(|p| p.into_inner());
        if noted.contains(&key) {
            return;
        }
        noted.push(key);
    }
    if let Ok(robot) = crate::config::Robot::load(config) {
        for note in robot.model.notes() {
            crate::console::err(format!("note: {}: {note}", robot.model.source()));
        }
        for w in rns_render::RobotMeshes::load(&robot.model, None).warnings() {
            crate::console::err(format!("warning: {w}"));
        }
    }
}

/// Begins the run of `config` in its output folder ([`crate::outdir::RunFolder::begin`]: the
/// lock taken, the previous run's files removed) and writes `config_used.toml` there. Keep the
/// handle for as long as the run lasts.
pub fn begin_run(config: &SandboxConfig) -> Result<(crate::outdir::RunFolder, PathBuf), SessionError> {
    let dir = &config.output.dir;
    let folder = crate::outdir::RunFolder::begin(dir)?;
    let used = write_config_used(config, dir)?;
    Ok((folder, used))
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
