//! The output folder of a run: one folder holds one run.
//!
//! # Design
//!
//! A run writes its files straight into its folder (no staging folder and swap: `--out .`,
//! a folder on another file system or a folder whose parent is read-only would make a swap
//! fail or reach outside the folder). What keeps the folder to one run:
//!
//! * **A lock.** [`RunFolder::begin`] takes an exclusive advisory lock on `FOLDER/.sandbox.lock`
//!   (`flock` on Unix, `LockFileEx` on Windows, through `std::fs::File::try_lock`) and writes its
//!   process id into the file. A second run into the same folder refuses at once, naming the
//!   folder and that process id. The operating system drops the lock when the process ends, however
//!   it ends, so a crashed or killed run never leaves the folder locked; the pid left in the
//!   file is only read while the lock is held by someone.
//! * **A manifest.** `FOLDER/.sandbox-run.toml` says what the folder's runs wrote. When a run
//!   begins it lists the entries already there (`kept`: the user's own files, nested run
//!   folders) with `state = "running"`; when it ends (completed, failed, cancelled or panicked:
//!   the guard's `Drop`) it lists the top-level entries it created (`wrote`: new entries named
//!   like an output of sandbox, never a file the user saved there meanwhile) with
//!   `state = "finished"`.
//! * **Cleaning.** Before writing anything, a run removes what the previous run of the folder
//!   wrote: the `wrote` entries of a finished manifest; after a crash (`state = "running"`),
//!   every entry that is not in `kept` and that is named like an output of sandbox
//!   ([`is_output_name`]: a file saved into the folder during or after the run stays). A folder without a manifest that holds a sandbox
//!   `config_used.toml` (written before manifests existed) loses the files a run writes
//!   ([`LEGACY_OUTPUTS`], `frames/frame_*.png`). Anything else is never touched: files the user
//!   put there, and **nested run folders** (a folder that holds a `.sandbox.lock`, or whose
//!   direct sub-folders do: `--out out/kd5` inside `out/`, a sweep's `sweep/variant_NNN/`).
//!   Names in a manifest are single path components; anything else in it is ignored.
//!
//! So after any run the folder holds that run's files (plus the lock and the manifest, plus
//! what the user and nested runs put there). Files a user has open are replaced, not edited
//! in place: on Unix a viewer that holds `fig2.png` open keeps the old picture until it
//! reloads.
//!
//! The lock is re-entrant within one process: [`RunFolder::begin`] on a folder whose run this
//! process has already begun (the command line begins the run, then [`crate::scenario::run`]
//! begins it again for callers that use it directly) returns a handle to the same run and
//! cleans nothing.

use std::collections::BTreeSet;
use std::ffi::OsString;
use std::fs::File;
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, Weak};

use serde::{Deserialize, Serialize};

/// The lock file inside a run folder (holds the process id of the run that has it).
pub const LOCK_FILE: &str = ".sandbox.lock";
/// The manifest inside a run folder.
pub const MANIFEST_FILE: &str = ".sandbox-run.toml";
/// What a single run wrote before manifests existed; removed from a folder that has no
/// manifest but a sandbox `config_used.toml`.
pub const LEGACY_OUTPUTS: [&str; 5] =
    ["config_used.toml", "timeseries.csv", "summary.json", "fig2.png", "contact_sheet.png"];
/// The top-level names a single run or a sweep writes into its folder ([`is_output_name`]).
pub const OUTPUT_NAMES: [&str; 15] = [
    "config_used.toml",
    "timeseries.csv",
    "summary.json",
    "fig2.png",
    "contact_sheet.png",
    "feasibility.png",
    "frames",
    "wipe.mp4",
    "preview.gif",
    "runs",
    "sweep.csv",
    "timing.csv",
    "robustness.csv",
    "sweep.png",
    "robustness.png",
];

/// Whether `name` is one a sandbox run or sweep writes at the top of its folder: one of
/// [`OUTPUT_NAMES`], a sweep's `shard-M-of-N.*` or `.sandbox-sweep.json`, or the temporary
/// `.NAME.tmp-PID` of an atomic write of one of those. Only such entries are ever removed from a
/// folder, so the user's own files (`analysis.txt`, `results/`) stay whatever happened.
pub fn is_output_name(name: &str) -> bool {
    let base = match name.strip_prefix('.').and_then(|n| n.rsplit_once(".tmp-")) {
        Some((base, pid)) if !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()) => base,
        _ => name,
    };
    OUTPUT_NAMES.contains(&base)
        || (base != name && base == MANIFEST_FILE)
        || base == ".sandbox-sweep.json"
        || (base.starts_with("shard-") && (base.ends_with(".json") || base.ends_with(".csv")))
}

/// First line of every `config_used.toml` (see [`crate::config::SandboxConfig::to_toml_string`]).
const CONFIG_USED_HEADER: &str = "# The configuration this run actually used";

/// Why a folder cannot take a run.
#[derive(Debug, thiserror::Error)]
pub enum FolderError {
    /// Another process runs into the folder.
    #[error(
        "output folder {} is in use by another sandbox run (process {pid}); wait for it to finish, \
         or give this run another folder with --out",
        dir.display()
    )]
    Busy {
        /// The folder.
        dir: PathBuf,
        /// The other run's process id as it wrote it (`unknown` if unreadable).
        pid: String,
    },
    /// Shards of a sweep (or a `--resume`) write in the folder: a run, a whole sweep or a merge
    /// cannot begin there.
    #[error(
        "output folder {} is in use by a shard of a sweep or a --resume (see its .shard-*.lock files for \
         their process ids); wait for them to finish, or give this one another folder with --out",
        dir.display()
    )]
    SweepBusy {
        /// The folder.
        dir: PathBuf,
    },
    /// Another process writes this shard of a sweep (or resumes this sweep) in the folder.
    #[error(
        "{what} in {} is being written by another sandbox (process {pid}); wait for it to finish: \
         two writers would garble its rows",
        dir.display()
    )]
    ShardBusy {
        /// The folder.
        dir: PathBuf,
        /// `shard 2/4`, `the sweep`.
        what: String,
        /// The other writer's process id as it wrote it (`unknown` if unreadable).
        pid: String,
    },
    /// The folder is a symbolic link to nothing.
    #[error(
        "output folder {} is a symbolic link to {}, which does not exist; create that folder, or give another \
         folder with --out",
        dir.display(),
        target.display()
    )]
    DanglingLink {
        /// The folder asked for.
        dir: PathBuf,
        /// Where the link points.
        target: PathBuf,
    },
    /// The path (or one of its parents) is a file.
    #[error("output folder {} cannot be used: {} is a file, not a folder; give a folder with --out", dir.display(), file.display())]
    IsAFile {
        /// The folder asked for.
        dir: PathBuf,
        /// The file in the way (the folder itself or a parent).
        file: PathBuf,
    },
    /// The folder, the lock or the manifest could not be created, read or cleaned.
    #[error("output folder {}: cannot {action} {}: {source}", dir.display(), path.display())]
    Io {
        /// The folder.
        dir: PathBuf,
        /// What was being done (`create`, `lock`, `remove`, ...).
        action: &'static str,
        /// The path concerned.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
}

#[derive(Debug, Default, Serialize, Deserialize)]
#[serde(default)]
struct Manifest {
    /// `running` while a run writes, `finished` after it.
    state: String,
    /// Process id of the run.
    pid: u32,
    /// Top-level entries that were there when the run began (not the run's).
    kept: Vec<String>,
    /// Top-level entries the run created (set when it finished).
    wrote: Vec<String>,
}

/// One begun run of a folder, shared by the handles of this process.
struct Active {
    dir: PathBuf,
    /// Keeps the advisory lock for as long as the run lasts.
    _lock: File,
    kept: BTreeSet<OsString>,
}

impl Drop for Active {
    fn drop(&mut self) {
        // Best effort: a manifest that cannot be written leaves `state = "running"`, and the
        // next run then treats every entry not in `kept` as this run's, which is still right.
        let mut wrote: Vec<String> = entries(&self.dir)
            .unwrap_or_default()
            .into_iter()
            .filter(|n| !self.kept.contains(n) && !is_bookkeeping(n) && !holds_a_run(&self.dir.join(n)))
            .filter_map(|n| n.into_string().ok())
            .filter(|n| is_output_name(n))
            .collect();
        wrote.sort();
        let manifest = Manifest {
            state: "finished".into(),
            pid: std::process::id(),
            kept: self.kept.iter().filter_map(|n| n.to_str().map(String::from)).collect(),
            wrote,
        };
        let _ = write_manifest(&self.dir, &manifest);
    }
}

/// Runs this process has begun, by canonical folder.
static ACTIVE: Mutex<Vec<(PathBuf, Weak<Active>)>> = Mutex::new(Vec::new());

/// A begun run of an output folder (see the module docs). The lock is held and the manifest is
/// finished when the last handle of the run is dropped.
#[derive(Clone)]
pub struct RunFolder {
    active: Arc<Active>,
}

impl std::fmt::Debug for RunFolder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunFolder").field("dir", &self.active.dir).finish()
    }
}

impl RunFolder {
    /// Begins a run of `dir`: creates it, takes its lock (or refuses: [`FolderError::Busy`]),
    /// removes the previous run's files and records what is left. Within a process that has
    /// already begun a run of `dir`, returns a handle to that run.
    pub fn begin(dir: &Path) -> Result<RunFolder, FolderError> {
        let io = |action, path: &Path| {
            let dir = dir.to_path_buf();
            let path = path.to_path_buf();
            move |source| FolderError::Io { dir, action, path, source }
        };
        usable_as_a_folder(dir)?;
        std::fs::create_dir_all(dir).map_err(io("create", dir))?;
        let canonical = std::fs::canonicalize(dir).map_err(io("resolve", dir))?;
        let mut active = ACTIVE.lock().unwrap_or_else(|p| p.into_inner());
        active.retain(|(_, w)| w.strong_count() > 0);
        if let Some(existing) = active.iter().find(|(p, _)| *p == canonical).and_then(|(_, w)| w.upgrade()) {
            return Ok(RunFolder { active: existing });
        }

        let lock_path = dir.join(LOCK_FILE);
        let mut lock = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&lock_path)
            .map_err(io("create", &lock_path))?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => return Err(busy(dir, &mut lock)),
            Err(std::fs::TryLockError::Error(e)) => return Err(io("lock", &lock_path)(e)),
        }
        lock.set_len(0).map_err(io("write", &lock_path))?;
        lock.rewind().map_err(io("write", &lock_path))?;
        writeln!(lock, "{}", std::process::id()).map_err(io("write", &lock_path))?;
        lock.flush().map_err(io("write", &lock_path))?;

        clean(dir).map_err(|(path, source)| FolderError::Io {
            dir: dir.to_path_buf(),
            action: "remove",
            path,
            source,
        })?;
        let kept: BTreeSet<OsString> =
            entries(dir).map_err(io("list", dir))?.into_iter().filter(|n| !is_bookkeeping(n)).collect();
        let manifest = Manifest {
            state: "running".into(),
            pid: std::process::id(),
            kept: kept.iter().filter_map(|n| n.to_str().map(String::from)).collect(),
            wrote: Vec::new(),
        };
        write_manifest(dir, &manifest).map_err(io("write", &dir.join(MANIFEST_FILE)))?;
        let run = Arc::new(Active { dir: dir.to_path_buf(), _lock: lock, kept });
        active.push((canonical, Arc::downgrade(&run)));
        Ok(RunFolder { active: run })
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.active.dir
    }
}

/// Locks held on a sweep folder by a shard's writer, a `--resume` or a merge; released when
/// dropped (or when the process ends, however it ends).
#[derive(Debug)]
pub struct FolderLocks {
    _files: Vec<File>,
}

/// How [`lock_sweep_folder`] takes a folder.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LockMode {
    /// Writes one journal (a shard, or `--resume` of a whole sweep): the folder's
    /// `.sandbox.lock` shared (other shards may write beside it; no run, whole sweep or merge
    /// may begin there) and the journal's own lock file exclusive.
    Journal,
    /// Reads the shards (a merge's input folder): the folder lock shared; every
    /// `.shard-*.lock` shared (refused while a shard is written).
    Read,
    /// Writes the merged results (a merge's output folder): the folder lock exclusive (refused
    /// while anything else writes there), every `.shard-*.lock` shared.
    Results,
}

/// Why the exclusive lock of `dir` was refused: held exclusively by a run (its pid is in the
/// file) or shared by sweep shards.
fn busy(dir: &Path, lock: &mut File) -> FolderError {
    if lock.try_lock_shared().is_ok() {
        let _ = lock.unlock();
        return FolderError::SweepBusy { dir: dir.to_path_buf() };
    }
    FolderError::Busy { dir: dir.to_path_buf(), pid: read_pid(lock) }
}

fn open_lock(path: &Path) -> std::io::Result<File> {
    std::fs::OpenOptions::new().read(true).write(true).create(true).truncate(false).open(path)
}

fn read_pid(file: &mut File) -> String {
    let mut pid = String::new();
    let _ = file.rewind().and_then(|_| file.read_to_string(&mut pid));
    let pid = pid.trim();
    if pid.is_empty() {
        "unknown".to_string()
    } else {
        crate::console::clip(pid, 20)
    }
}

fn write_pid(file: &mut File) -> std::io::Result<()> {
    file.set_len(0)?;
    file.rewind()?;
    writeln!(file, "{}", std::process::id())?;
    file.flush()
}

/// Refuses `dir` when it cannot become a folder: a dangling symlink, or a file where it or one
/// of its parents should be.
fn usable_as_a_folder(dir: &Path) -> Result<(), FolderError> {
    if let Some(e) = dangling(dir) {
        return Err(e);
    }
    if let Some(file) = file_in_the_way(dir) {
        return Err(FolderError::IsAFile { dir: dir.to_path_buf(), file });
    }
    Ok(())
}

/// Takes the locks of a sweep folder `dir` for `mode`; `journal_lock` is the file name of the
/// journal's lock (`.shard-2-of-4.lock`), `what` names it in messages (`shard 2/4`). The folder
/// is created if missing. A whole sweep (not resumed) takes [`RunFolder::begin`] instead, which
/// is exclusive.
pub fn lock_sweep_folder(
    dir: &Path,
    mode: LockMode,
    journal_lock: Option<(&str, &str)>,
) -> Result<FolderLocks, FolderError> {
    let io = |action, path: &Path| {
        let dir = dir.to_path_buf();
        let path = path.to_path_buf();
        move |source| FolderError::Io { dir, action, path, source }
    };
    usable_as_a_folder(dir)?;
    if mode != LockMode::Read {
        std::fs::create_dir_all(dir).map_err(io("create", dir))?;
    }
    let mut files = Vec::new();
    let folder_path = dir.join(LOCK_FILE);
    // A folder only read may be read-only: its existing lock files are opened for reading (a
    // shared lock needs no more), and a missing one means no writer.
    let open = |path: &Path| -> std::io::Result<Option<File>> {
        if mode == LockMode::Read {
            match File::open(path) {
                Ok(f) => Ok(Some(f)),
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
                Err(e) => Err(e),
            }
        } else {
            open_lock(path).map(Some)
        }
    };
    let Some(mut folder) = open(&folder_path).map_err(io("open", &folder_path))? else {
        return Ok(FolderLocks { _files: files });
    };
    let taken = if mode == LockMode::Results { folder.try_lock() } else { folder.try_lock_shared() };
    match taken {
        Ok(()) => {}
        Err(std::fs::TryLockError::WouldBlock) => return Err(busy(dir, &mut folder)),
        Err(std::fs::TryLockError::Error(e)) => return Err(io("lock", &folder_path)(e)),
    }
    if mode == LockMode::Results {
        write_pid(&mut folder).map_err(io("write", &folder_path))?;
    }
    files.push(folder);
    if let Some((name, what)) = journal_lock {
        let path = dir.join(name);
        let mut file = open_lock(&path).map_err(io("create", &path))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(FolderError::ShardBusy {
                    dir: dir.to_path_buf(),
                    what: what.to_string(),
                    pid: read_pid(&mut file),
                })
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(io("lock", &path)(e)),
        }
        write_pid(&mut file).map_err(io("write", &path))?;
        files.push(file);
    }
    if mode != LockMode::Journal {
        let mut names: Vec<String> = entries(dir)
            .map_err(io("list", dir))?
            .into_iter()
            .filter_map(|n| n.into_string().ok())
            .filter(|n| n.starts_with(".shard-") && n.ends_with(".lock"))
            .collect();
        names.sort();
        for name in names {
            let path = dir.join(&name);
            let Some(mut file) = open(&path).map_err(io("open", &path))? else { continue };
            match file.try_lock_shared() {
                Ok(()) => files.push(file),
                Err(std::fs::TryLockError::WouldBlock) => {
                    let what = name.trim_start_matches(".shard-").trim_end_matches(".lock").replacen("-of-", "/", 1);
                    let what = if what == "1/1" { "the sweep".to_string() } else { format!("shard {what}") };
                    return Err(FolderError::ShardBusy { dir: dir.to_path_buf(), what, pid: read_pid(&mut file) });
                }
                Err(std::fs::TryLockError::Error(e)) => return Err(io("lock", &path)(e)),
            }
        }
    }
    Ok(FolderLocks { _files: files })
}

/// `dir` as a symbolic link that points to nothing.
fn dangling(dir: &Path) -> Option<FolderError> {
    let link = std::fs::symlink_metadata(dir).ok()?;
    if link.file_type().is_symlink() && std::fs::metadata(dir).is_err() {
        let target = std::fs::read_link(dir).unwrap_or_default();
        return Some(FolderError::DanglingLink { dir: dir.to_path_buf(), target });
    }
    None
}

/// The first of `dir` and its ancestors that exists and is not a folder.
fn file_in_the_way(dir: &Path) -> Option<PathBuf> {
    let mut p = Some(dir);
    while let Some(path) = p {
        if let Ok(meta) = std::fs::metadata(path) {
            return (!meta.is_dir()).then(|| path.to_path_buf());
        }
        p = path.parent().filter(|q| !q.as_os_str().is_empty());
    }
    None
}

fn is_bookkeeping(name: &OsString) -> bool {
    name == LOCK_FILE || name == MANIFEST_FILE
}

/// Whether `path` is a run folder or has one directly inside (a sweep's `sweep/`).
fn holds_a_run(path: &Path) -> bool {
    if !path.is_dir() {
        return false;
    }
    if path.join(LOCK_FILE).exists() {
        return true;
    }
    std::fs::read_dir(path)
        .map(|it| it.flatten().any(|e| e.file_type().is_ok_and(|t| t.is_dir()) && e.path().join(LOCK_FILE).exists()))
        .unwrap_or(false)
}

/// The names of the entries of `dir`.
fn entries(dir: &Path) -> std::io::Result<Vec<OsString>> {
    std::fs::read_dir(dir)?.map(|e| e.map(|e| e.file_name())).collect()
}

fn write_manifest(dir: &Path, m: &Manifest) -> std::io::Result<()> {
    let body = toml::to_string(m).map_err(std::io::Error::other)?;
    let text = format!(
        "# sandbox's record of this output folder: what its last run found here (kept) and wrote.\n\
         # The next run into this folder removes what the last one wrote. See docs/outputs.md, \"Output folders\".\n{body}"
    );
    // Through a temporary file and a rename: a process killed while writing leaves the old
    // manifest or the new one, never a torn one (which would hide what the run wrote).
    let tmp = dir.join(format!(".{MANIFEST_FILE}.tmp-{}", std::process::id()));
    std::fs::write(&tmp, text)?;
    std::fs::rename(&tmp, dir.join(MANIFEST_FILE))
}

/// A plain entry name (one path component, not `.` or `..`).
fn plain_name(name: &str) -> bool {
    let p = Path::new(name);
    !name.is_empty()
        && p.components().count() == 1
        && matches!(p.components().next(), Some(std::path::Component::Normal(_)))
}

/// Removes the previous run's outputs (see the module docs).
fn clean(dir: &Path) -> Result<(), (PathBuf, std::io::Error)> {
    let manifest =
        std::fs::read_to_string(dir.join(MANIFEST_FILE)).ok().and_then(|t| toml::from_str::<Manifest>(&t).ok());
    let doomed: Vec<OsString> = match manifest {
        Some(m) if m.state == "finished" => {
            m.wrote.into_iter().filter(|n| plain_name(n) && is_output_name(n)).map(OsString::from).collect()
        }
        Some(m) => {
            let kept: BTreeSet<OsString> = m.kept.into_iter().map(OsString::from).collect();
            entries(dir)
                .map_err(|e| (dir.to_path_buf(), e))?
                .into_iter()
                .filter(|n| !kept.contains(n) && !is_bookkeeping(n))
                .filter(|n| n.to_str().is_some_and(is_output_name))
                .collect()
        }
        None if is_legacy_run_folder(dir) => {
            let frames = dir.join("frames");
            if let Ok(list) = std::fs::read_dir(&frames) {
                for e in list.flatten() {
                    let name = e.file_name();
                    let name = name.to_string_lossy();
                    if name.starts_with("frame_") && name.ends_with(".png") {
                        std::fs::remove_file(e.path()).map_err(|err| (e.path(), err))?;
                    }
                }
                let _ = std::fs::remove_dir(&frames); // only when empty
            }
            LEGACY_OUTPUTS.iter().map(OsString::from).collect()
        }
        None => Vec::new(),
    };
    for name in doomed {
        let path = dir.join(&name);
        let Ok(meta) = std::fs::symlink_metadata(&path) else { continue };
        let removed = if meta.is_dir() {
            if holds_a_run(&path) {
                continue;
            }
            std::fs::remove_dir_all(&path)
        } else {
            std::fs::remove_file(&path)
        };
        match removed {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err((path, e)),
        }
    }
    Ok(())
}

/// A folder a sandbox run wrote before manifests existed: it has a sandbox `config_used.toml`.
fn is_legacy_run_folder(dir: &Path) -> bool {
    let mut head = [0u8; 64];
    let Ok(mut f) = File::open(dir.join("config_used.toml")) else { return false };
    let n = f.read(&mut head).unwrap_or(0);
    head[..n].starts_with(CONFIG_USED_HEADER.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("sandbox_outdir_{name}_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = entries(dir).unwrap().into_iter().map(|n| n.into_string().unwrap()).collect();
        v.sort();
        v
    }

    #[test]
    fn a_run_removes_what_the_previous_run_wrote_and_nothing_else() {
        let dir = scratch("clean");
        std::fs::create_dir_all(dir.join("notes")).unwrap();
        std::fs::write(dir.join("mine.txt"), "user file").unwrap();
        {
            let _run = RunFolder::begin(&dir).unwrap();
            std::fs::write(dir.join("timeseries.csv"), "1").unwrap();
            // Saved by the user while the run runs: stays.
            std::fs::write(dir.join("a.csv"), "1").unwrap();
            std::fs::create_dir_all(dir.join("frames")).unwrap();
            std::fs::write(dir.join("frames/frame_00000.png"), "x").unwrap();
            // A nested run begun while this one runs is not this run's.
            let _nested = RunFolder::begin(&dir.join("sub")).unwrap();
        }
        let m: Manifest = toml::from_str(&std::fs::read_to_string(dir.join(MANIFEST_FILE)).unwrap()).unwrap();
        assert_eq!(m.state, "finished");
        assert_eq!(m.wrote, ["frames", "timeseries.csv"]);
        {
            let _run = RunFolder::begin(&dir).unwrap();
            assert_eq!(names(&dir), [MANIFEST_FILE, LOCK_FILE, "a.csv", "mine.txt", "notes", "sub"]);
            std::fs::write(dir.join("summary.json"), "2").unwrap();
        }
        assert_eq!(names(&dir), [MANIFEST_FILE, LOCK_FILE, "a.csv", "mine.txt", "notes", "sub", "summary.json"]);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn after_a_crash_everything_not_kept_goes() {
        let dir = scratch("crash");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("mine.txt"), "user file").unwrap();
        let m = Manifest { state: "running".into(), pid: 1, kept: vec!["mine.txt".into()], wrote: vec![] };
        write_manifest(&dir, &m).unwrap();
        std::fs::write(dir.join("timeseries.csv"), "half a row").unwrap();
        std::fs::create_dir_all(dir.join("frames")).unwrap();
        // Saved by the user after the crash: not an output name, so not the crashed run's.
        std::fs::write(dir.join("analysis.txt"), "user file").unwrap();
        std::fs::create_dir_all(dir.join("results")).unwrap();
        let _run = RunFolder::begin(&dir).unwrap();
        assert_eq!(names(&dir), [MANIFEST_FILE, LOCK_FILE, "analysis.txt", "mine.txt", "results"]);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn output_names_are_the_outputs_and_their_temporary_files() {
        for yes in ["summary.json", "frames", "runs", "shard-2-of-4.csv", ".sweep.csv.tmp-123", ".sandbox-sweep.json"] {
            assert!(is_output_name(yes), "{yes}");
        }
        for no in ["analysis.txt", "results", ".sweep.csv.tmp-", ".notes.tmp-1", "summary.json.bak", "shard-1.txt"] {
            assert!(!is_output_name(no), "{no}");
        }
    }

    #[test]
    fn legacy_folders_lose_only_the_known_outputs_and_strangers_nothing() {
        let dir = scratch("legacy");
        std::fs::create_dir_all(dir.join("frames")).unwrap();
        std::fs::write(dir.join("config_used.toml"), format!("{CONFIG_USED_HEADER} (...)\n")).unwrap();
        std::fs::write(dir.join("fig2.png"), "old").unwrap();
        std::fs::write(dir.join("frames/frame_00001.png"), "old").unwrap();
        std::fs::write(dir.join("keep.txt"), "user").unwrap();
        drop(RunFolder::begin(&dir).unwrap());
        assert_eq!(names(&dir), [MANIFEST_FILE, LOCK_FILE, "keep.txt"]);

        let other = scratch("stranger");
        std::fs::create_dir_all(&other).unwrap();
        std::fs::write(other.join("summary.json"), "the user's own").unwrap();
        drop(RunFolder::begin(&other).unwrap());
        assert!(other.join("summary.json").is_file(), "a folder sandbox never wrote keeps its files");
        let _ = std::fs::remove_dir_all(&dir);
        let _ = std::fs::remove_dir_all(&other);
    }

    #[test]
    fn a_manifest_cannot_point_outside_the_folder() {
        let dir = scratch("escape");
        let outside = scratch("escape_target");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::create_dir_all(&outside).unwrap();
        std::fs::write(outside.join("precious"), "x").unwrap();
        let m = Manifest {
            state: "finished".into(),
            pid: 1,
            kept: vec![],
            wrote: vec!["..".into(), outside.display().to_string(), "../x".into()],
        };
        write_manifest(&dir, &m).unwrap();
        drop(RunFolder::begin(&dir).unwrap());
        assert!(outside.join("precious").is_file());
        let _ = std::fs::remove_dir_all(&dir);
        let _ = std::fs::remove_dir_all(&outside);
    }

    #[test]
    fn begin_is_reentrant_in_one_process_and_files_are_refused() {
        let dir = scratch("reentrant");
        let a = RunFolder::begin(&dir).unwrap();
        std::fs::write(dir.join("x.csv"), "1").unwrap();
        let b = RunFolder::begin(&dir).unwrap();
        assert!(dir.join("x.csv").is_file(), "a nested begin cleans nothing");
        drop((a, b));
        let file = dir.join("x.csv");
        let e = RunFolder::begin(&file).unwrap_err().to_string();
        assert!(e.contains("is a file, not a folder"), "{e}");
        let e = RunFolder::begin(&file.join("deeper")).unwrap_err().to_string();
        assert!(e.contains(&format!("{} is a file", file.display())), "{e}");
        #[cfg(unix)]
        {
            let link = dir.join("link");
            std::os::unix::fs::symlink(dir.join("nowhere"), &link).unwrap();
            let e = RunFolder::begin(&link).unwrap_err().to_string();
            assert!(e.contains("symbolic link") && e.contains("nowhere") && e.contains("does not exist"), "{e}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
