//! The runs of a sweep (grid × seeds), their shard assignment and the sweep's definition hash.

use std::path::{Path, PathBuf};

use crate::config::{SandboxConfig, MAX_SEED};

/// Format tag hashed into every definition: bump it when the rows' meaning changes.
const FORMAT: &str = "sandbox-sweep-rows v1";

/// One run: variant `variant` of the grid with its seed number `seed_index`.
#[derive(Clone, Debug)]
pub struct Run {
    /// Position in grid × seeds order (`variant · seeds + seed_index`), the row key.
    pub index: usize,
    /// The variant.
    pub variant: usize,
    /// 0 ..< seeds.
    pub seed_index: usize,
    /// The run's checked config (`perturbation.seed` set, `output.dir` its folder).
    pub config: SandboxConfig,
}

/// The seed of seed number `k` of a variant whose config has `base`: `base + k` (mod 2^63), so
/// seed 0 is the variant's own seed and every run's `config_used.toml` names its seed.
pub fn derived_seed(base: u64, k: usize) -> u64 {
    (base.wrapping_add(k as u64)) & MAX_SEED
}

/// The folder of a run inside the sweep folder.
pub fn run_dir(sweep_dir: &Path, variant: usize, seed_index: usize) -> PathBuf {
    sweep_dir.join("runs").join(format!("variant_{variant:03}")).join(format!("seed_{seed_index:03}"))
}

/// A shard `m/n` (1-based `m`): the runs whose index is `m − 1` modulo `n` (round robin, so each
/// shard gets every part of the grid and their costs balance).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// 1 ..= n.
    pub m: usize,
    /// Number of shards, ≥ 1.
    pub n: usize,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { m: 1, n: 1 };

    /// Does run `index` belong to this shard?
    pub fn owns(&self, index: usize) -> bool {
        index % self.n == self.m - 1
    }

    /// Number of the `total` runs this shard owns.
    pub fn len(&self, total: usize) -> usize {
        (0..total).filter(|&i| self.owns(i)).count()
    }

    /// File stem of this shard's journal and manifest.
    pub fn stem(&self) -> String {
        format!("shard-{}-of-{}", self.m, self.n)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.m, self.n)
    }
}

/// Parses `m/n` (1 ≤ m ≤ n), the form of cargo-nextest's `--partition count:m/n`.
pub fn parse_shard(raw: &str) -> Result<Shard, String> {
    let bad = |why: &str| format!("bad --shard `{raw}`: {why}; expected `m/n` with 1 ≤ m ≤ n, e.g. `2/4`");
    let (m, n) = raw.split_once('/').ok_or_else(|| bad("no `/`"))?;
    let m: usize = m.trim().parse().map_err(|_| bad("m is not a whole number"))?;
    let n: usize = n.trim().parse().map_err(|_| bad("n is not a whole number"))?;
    if n == 0 || m == 0 || m > n {
        return Err(bad("m must be in 1 ..= n"));
    }
    Ok(Shard { m, n })
}

/// The shard of this process from a scheduler's environment (`--shard-from-env`):
///
/// - Slurm job arrays: `SLURM_ARRAY_TASK_ID`, counted from `SLURM_ARRAY_TASK_MIN` (so
///   `--array=0-3` and `--array=1-4` both give shards 1/4 .. 4/4); n is `count` (`--shard-count`)
///   or else `SLURM_ARRAY_TASK_COUNT`. A step other than 1 (`--array=0-6:2`) is refused.
/// - Kubernetes Indexed Jobs: `JOB_COMPLETION_INDEX` (0-based: index 0 is shard 1); n is `count`
///   (`--shard-count`, equal to the Job's `completions`), which Kubernetes does not export.
pub fn shard_from_env(count: Option<usize>, env: impl Fn(&str) -> Option<String>) -> Result<Shard, String> {
    let num = |name: &str| -> Result<Option<usize>, String> {
        match env(name) {
            None => Ok(None),
            Some(v) => {
                v.trim().parse().map(Some).map_err(|_| format!("--shard-from-env: {name}={v:?} is not a whole number"))
            }
        }
    };
    let (m, n) = if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
        if let Some(step) = num("SLURM_ARRAY_TASK_STEP")? {
            if step != 1 {
                return Err(format!(
                    "--shard-from-env: SLURM_ARRAY_TASK_STEP={step}; use a contiguous array (--array=1-N)"
                ));
            }
        }
        let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let n = match (count, num("SLURM_ARRAY_TASK_COUNT")?) {
            (Some(c), Some(s)) if c != s => {
                return Err(format!("--shard-count {c} but the Slurm array has SLURM_ARRAY_TASK_COUNT={s} tasks"))
            }
            (Some(c), _) | (None, Some(c)) => c,
            (None, None) => {
                return Err("--shard-from-env: SLURM_ARRAY_TASK_COUNT is not set; give --shard-count N".into())
            }
        };
        if id < min {
            return Err(format!("--shard-from-env: SLURM_ARRAY_TASK_ID={id} is below SLURM_ARRAY_TASK_MIN={min}"));
        }
        let m = (id - min).checked_add(1).ok_or(format!("--shard-from-env: SLURM_ARRAY_TASK_ID={id} is too large"))?;
        (m, n)
    } else if let Some(index) = num("JOB_COMPLETION_INDEX")? {
        let n = count.ok_or(
            "--shard-from-env with JOB_COMPLETION_INDEX (Kubernetes): give --shard-count N, the Job's completions",
        )?;
        let m = index.checked_add(1).ok_or(format!("--shard-from-env: JOB_COMPLETION_INDEX={index} is too large"))?;
        (m, n)
    } else {
        return Err("--shard-from-env: neither SLURM_ARRAY_TASK_ID (Slurm job array) nor JOB_COMPLETION_INDEX (Kubernetes Indexed Job) is set".into());
    };
    if n == 0 || m > n {
        return Err(format!(
            "--shard-from-env: shard {m} of {n} does not exist (the index is 1-based after conversion, 1 ..= n)"
        ));
    }
    Ok(Shard { m, n })
}

/// 64-bit FNV-1a, for the definition hash (a change detector, not a security measure).
pub fn fnv1a(bytes: &[u8], mut h: u64) -> u64 {
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// FNV-1a's offset basis.
pub const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// The hash of a sweep's definition: the format tag, the CSV header and every run's config with
/// its folder left out and the URDF and profile paths replaced by hashes of their bytes (so shards on
/// machines with different checkouts or output folders agree). 16 hex digits.
pub fn definition_hash(header: &str, runs: &[Run]) -> Result<String, String> {
    let mut h = fnv1a(FORMAT.as_bytes(), FNV_OFFSET);
    h = fnv1a(header.as_bytes(), h);
    let mut file_hashes: Vec<(PathBuf, u64)> = Vec::new();
    let mut hash_of = |path: &Path| -> Result<u64, String> {
        if let Some(&(_, h)) = file_hashes.iter().find(|(p, _)| p == path) {
            return Ok(h);
        }
        let bytes = std::fs::read(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let h = fnv1a(&bytes, FNV_OFFSET);
        file_hashes.push((path.to_path_buf(), h));
        Ok(h)
    };
    for run in runs {
        let mut c = run.config.clone();
        let profile = crate::config::LoadedProfile::load(&c.robot.profile).map_err(|e| e.to_string())?;
        let urdf = if c.robot.urdf.as_os_str().is_empty() { profile.urdf() } else { c.robot.urdf.clone() };
        let uh = hash_of(&urdf)?;
        let ph = hash_of(&profile.path)?;
        c.robot.urdf = PathBuf::from(format!("urdf-fnv1a-{uh:016x}"));
        c.robot.profile = format!("profile-fnv1a-{ph:016x}");
        c.output.dir = PathBuf::from(".");
        h = fnv1a(format!("run {}\n", run.index).as_bytes(), h);
        h = fnv1a(c.to_toml_string().as_bytes(), h);
    }
    Ok(format!("{h:016x}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_runs_round_robin() {
        let total = 11;
        let mut owner = vec![0; total];
        for m in 1..=4 {
            let s = Shard { m, n: 4 };
            for (i, o) in owner.iter_mut().enumerate() {
                if s.owns(i) {
                    *o += m;
                }
            }
        }
        assert_eq!(owner, [1, 2, 3, 4, 1, 2, 3, 4, 1, 2, 3]);
        assert_eq!(Shard { m: 4, n: 4 }.len(total), 2);
        assert!((0..total).all(|i| Shard::ALL.owns(i)));
    }

    #[test]
    fn shard_arguments_parse_or_say_why_not() {
        assert_eq!(parse_shard("2/4").unwrap(), Shard { m: 2, n: 4 });
        for bad in ["0/4", "5/4", "2", "a/4", "1/0", "-1/3"] {
            let e = parse_shard(bad).unwrap_err();
            assert!(e.contains(bad) && e.contains("1 ≤ m ≤ n"), "{e}");
        }
    }

    #[test]
    fn shards_from_slurm_and_kubernetes() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |k: &str| pairs.iter().find(|(n, _)| *n == k).map(|(_, v)| v.to_string())
        };
        let slurm1 =
            env(&[("SLURM_ARRAY_TASK_ID", "3"), ("SLURM_ARRAY_TASK_MIN", "1"), ("SLURM_ARRAY_TASK_COUNT", "4")]);
        assert_eq!(shard_from_env(None, slurm1).unwrap(), Shard { m: 3, n: 4 });
        let slurm0 =
            env(&[("SLURM_ARRAY_TASK_ID", "0"), ("SLURM_ARRAY_TASK_MIN", "0"), ("SLURM_ARRAY_TASK_COUNT", "4")]);
        assert_eq!(shard_from_env(None, slurm0).unwrap(), Shard { m: 1, n: 4 });
        let mismatch = env(&[("SLURM_ARRAY_TASK_ID", "0"), ("SLURM_ARRAY_TASK_COUNT", "4")]);
        assert!(shard_from_env(Some(3), mismatch).unwrap_err().contains("--shard-count 3"));
        let stepped = env(&[("SLURM_ARRAY_TASK_ID", "2"), ("SLURM_ARRAY_TASK_STEP", "2")]);
        assert!(shard_from_env(Some(4), stepped).unwrap_err().contains("contiguous"));
        let k8s = env(&[("JOB_COMPLETION_INDEX", "3")]);
        assert_eq!(shard_from_env(Some(4), k8s).unwrap(), Shard { m: 4, n: 4 });
        assert!(shard_from_env(None, k8s).unwrap_err().contains("--shard-count"));
        assert!(shard_from_env(Some(3), k8s).unwrap_err().contains("shard 4 of 3"));
        let none = env(&[]);
        assert!(shard_from_env(Some(4), none).unwrap_err().contains("neither"));
        // An index at the top of the integer range is refused, not wrapped to shard 0.
        let huge = env(&[("JOB_COMPLETION_INDEX", "18446744073709551615")]);
        assert!(shard_from_env(Some(4), huge).unwrap_err().contains("too large"));
        let huge = env(&[("SLURM_ARRAY_TASK_ID", "18446744073709551615"), ("SLURM_ARRAY_TASK_COUNT", "4")]);
        assert!(shard_from_env(None, huge).unwrap_err().contains("too large"));
        let beyond = env(&[("JOB_COMPLETION_INDEX", "18446744073709551616")]);
        assert!(shard_from_env(Some(4), beyond).unwrap_err().contains("not a whole number"));
    }

    #[test]
    fn derived_seeds_start_at_the_variant_seed() {
        assert_eq!(derived_seed(7, 0), 7);
        assert_eq!(derived_seed(7, 3), 10);
        assert_eq!(derived_seed(MAX_SEED, 1), 0, "wraps inside the allowed range");
    }
}
