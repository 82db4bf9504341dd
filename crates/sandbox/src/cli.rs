//! The `sandbox` command line: one run, `--watch`, and `sweep`.
//!
//! Bad input (config, URDF, flags) is rejected before anything runs, with a message naming the
//! file, line, column, key and what is allowed. Exit status (`--help`, docs/outputs.md): 0 done, 1 the
//! configuration or the run failed, 2 the command line is malformed, 130 a run stopped by Ctrl-C
//! or SIGTERM ([`crate::interrupt`]). Nothing is printed with
//! `println!`: see [`crate::console`].

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use clap::{Args, Parser, Subcommand};

use crate::config::{parse_set_arg, SetArg};
use crate::scenario::{self, RunOptions};
use crate::session::{begin_run, config_path, load_checked, Overrides, SessionError};

const EXAMPLES: &str = "\
Examples:
  sandbox                                      run the shipped scenario, outputs in out/
  sandbox --set controller.k_d=5 --out out/kd5 one gain changed
  sandbox --config my.toml --no-render         CSV, summary and fig2.png only
  sandbox --config my.toml --watch             re-run on every save of my.toml
  sandbox sweep --vary controller.k_d=2,5,10,20 --jobs 4
  sandbox sweep --vary wall.stiffness=500,1000 --vary controller.right_hand.k_hf=[0.5,0,0],[1,0,0]
  sandbox sweep --vary perturbation.latency.sensor_steps=0,2,4 --seeds 10
  sandbox sweep --vary controller.k_d=2,5,10 --shard 2/4 --out sweep_a   then: sandbox sweep merge sweep_a
  sandbox plot out/timeseries.csv hand_err_x_mm hand_err_y_mm hand_err_z_mm
  sandbox plot out/timeseries.csv --x hand_y_m hand_z_m --out out/hand_path.png
  sandbox plot out/timeseries.csv --list
  sandbox --no-render --rerun out/run.rrd       also a Rerun recording (build with --features rerun)

Keys are documented in assets/sandbox.toml. A --set value is a TOML value (0.002, [1, 2, 3],
\"text\") or a bare word taken as a string (wall.model=rapier-contact).

Output folder: a run first removes what the previous run of its folder wrote, and refuses a
folder another run is using. `sandbox --config out/config_used.toml` writes to out-rerun/.

Exit status:
  0  done (a sweep: at least one variant ran)
  1  the configuration, the model or the task is invalid (in the file or in a --set/--vary
     value), the output folder cannot be used, the job is too large (--yes), or the run failed
  2  the command line is malformed: unknown flag, missing value, a --set/--vary that is not
     KEY=VALUE with a TOML value
  130  a run stopped by Ctrl-C or SIGTERM (its CSV and a failed summary.json are kept; a second
     Ctrl-C ends the process at once)";

/// HOAP-2 under the Reaction Null-Space motion/force controller, simulated in Rapier.
///
/// Runs the scenario of the config (both feet fixed, the CoM moves sideways, the right hand
/// wipes a wall under force control) and writes the CSV log, summary.json, fig2.png, the
/// rendered frames, contact_sheet.png and config_used.toml into the output folder.
#[derive(Debug, Parser)]
#[command(name = "sandbox", version, after_help = EXAMPLES)]
pub struct Cli {
    /// Sub-command; without one, run the scenario once (or keep re-running with --watch).
    #[command(subcommand)]
    pub command: Option<Command>,

    /// Config file [default: assets/sandbox.toml in the current folder, else the shipped one].
    #[arg(long, short = 'c', value_name = "FILE", global = true)]
    pub config: Option<PathBuf>,

    /// Override one config key, e.g. `--set controller.k_d=5`; repeatable, applied in order
    /// after the file, checked like the file. (Not a clap `global`: clap would replace the ones
    /// before `sweep` by those after it; `sweep` has its own, applied after these.)
    #[arg(long = "set", short = 's', value_name = "KEY=VALUE", value_parser = parse_set_flag)]
    pub set: Vec<SetArg>,

    /// Output folder (overrides `output.dir`; relative to the current folder).
    #[arg(long, short = 'o', value_name = "DIR", global = true)]
    pub out: Option<PathBuf>,

    /// Do not render frames or the contact sheet (CSV, summary and plots only).
    #[arg(long)]
    pub no_render: bool,

    /// Also write a Rerun recording of the run to FILE.rrd (relative to the current folder;
    /// overrides `output.rerun`). Needs a sandbox built with `--features rerun`; open the file
    /// with `rerun FILE.rrd`.
    #[arg(long, value_name = "FILE.rrd")]
    pub rerun: Option<PathBuf>,

    /// No progress bar and no informational lines.
    #[arg(long, short = 'q', global = true)]
    pub quiet: bool,

    /// Exit with status 1 when the run's feasibility report says infeasible (after writing every
    /// output); the same as `--set feasibility.strict=true`.
    #[arg(long, global = true)]
    pub strict: bool,

    /// Run once, then re-run whenever the config file is saved; a run still going is
    /// cancelled and restarted. Writes summary.json and fig2.png (no CSV, no frames unless
    /// --frames) and prints the summary table with the change from the previous run.
    #[arg(long, short = 'w')]
    pub watch: bool,

    /// Start a job estimated above 10 GB of files or 1 hour of run time (without it, such a
    /// job is refused; a job that does not fit on the free disk is refused either way).
    #[arg(long, short = 'y', global = true)]
    pub yes: bool,

    /// With --watch: also render frames and the contact sheet on every run.
    #[arg(long, requires = "watch")]
    pub frames: bool,

    /// With --watch: stop after this many config loads (good or bad); for tests.
    #[arg(long, requires = "watch", hide = true, value_name = "N")]
    pub watch_max_runs: Option<usize>,

    /// With --watch: how often the config file is checked for changes, ms.
    #[arg(long, requires = "watch", hide = true, value_name = "MS", default_value_t = 200)]
    pub watch_poll_ms: u64,
}

/// Sub-commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run a grid of variants of the config in parallel and tabulate their metrics.
    ///
    /// Every combination of the --vary values is one variant (the first --vary varies
    /// slowest), run --seeds times. Each run goes without rendering into
    /// DIR/runs/variant_NNN/seed_KKK/ (DIR: --out, default <output.dir>/sweep); one row per run
    /// lands in DIR/sweep.csv as it finishes, the per-variant pass rates of the Fig. 2 criteria
    /// in DIR/robustness.csv, and with exactly one --vary of numbers DIR/sweep.png and
    /// DIR/robustness.png plot the metric and the pass rate against the key.
    Sweep(SweepArgs),

    /// Plot logged channels of a CSV against time, or against another channel.
    ///
    /// `sandbox plot out/timeseries.csv hand_err_x_mm hand_err_y_mm` draws the columns against
    /// t_s; `--x hand_y_m hand_z_m` draws hand_z_m against hand_y_m (an XY path; a dot marks the
    /// first sample). Units come from the column names (`_mm`, `_n`, `_rad_s`, ...). The PNG goes
    /// to --out FILE.png (or into --out DIR), by default beside the CSV as
    /// plot_<columns>[_vs_<x>].png. `--list` shows the columns with their units and ranges
    /// (without a CSV: the columns a run writes).
    // This text is the `--help` of the subcommand, not Markdown.
    #[allow(rustdoc::broken_intra_doc_links, rustdoc::invalid_html_tags)]
    Plot(PlotArgs),
}

/// Arguments of `sandbox plot`.
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// The CSV, e.g. out/timeseries.csv.
    #[arg(value_name = "CSV", required_unless_present = "list")]
    pub csv: Option<PathBuf>,

    /// Columns to draw (the y axis).
    #[arg(value_name = "COLUMN", required_unless_present = "list")]
    pub columns: Vec<String>,

    /// The column on the x axis [default: t_s].
    #[arg(long, value_name = "COLUMN")]
    pub x: Option<String>,

    /// List the columns with their units instead of plotting.
    #[arg(long, conflicts_with_all = ["columns", "x"])]
    pub list: bool,
}

/// Arguments of `sandbox sweep`.
#[derive(Debug, Args)]
#[command(subcommand_negates_reqs = true, args_conflicts_with_subcommands = true)]
pub struct SweepArgs {
    /// `merge`: join the shards of a sweep.
    #[command(subcommand)]
    pub command: Option<SweepCommand>,

    /// Override one config key of every variant, e.g. `--set simulation.duration=2`; repeatable,
    /// applied after the `--set`s given before `sweep`, in command-line order.
    #[arg(long = "set", short = 's', value_name = "KEY=VALUE", value_parser = parse_set_flag)]
    pub set: Vec<SetArg>,

    /// A key and its values, `KEY=V1,V2,...`; repeatable. Commas inside brackets, braces or
    /// quotes do not split (`controller.k_pv=[100,100,100],[50,50,50]`).
    #[arg(long, required = true, value_name = "KEY=V1,V2,...", value_parser = crate::sweep::parse_vary)]
    pub vary: Vec<crate::sweep::Vary>,

    /// Runs per variant: seeds s, s + 1, …, s + N − 1 with s = perturbation.seed of the variant.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub seeds: u32,

    /// Run only shard m of n (1-based): the runs whose index is m − 1 modulo n. A shard writes
    /// DIR/shard-M-of-N.csv as runs finish and skips runs already there when re-run.
    #[arg(long, value_name = "M/N", value_parser = crate::sweep::parse_shard, conflicts_with = "shard_from_env")]
    pub shard: Option<crate::sweep::Shard>,

    /// Take the shard from the scheduler: SLURM_ARRAY_TASK_ID (from SLURM_ARRAY_TASK_MIN, n =
    /// SLURM_ARRAY_TASK_COUNT) or JOB_COMPLETION_INDEX (0-based, n = --shard-count).
    #[arg(long)]
    pub shard_from_env: bool,

    /// With --shard-from-env: the number of shards n (required for Kubernetes Indexed Jobs).
    #[arg(long, value_name = "N", requires = "shard_from_env", value_parser = clap::value_parser!(u32).range(1..))]
    pub shard_count: Option<u32>,

    /// Without --shard: keep the rows of an interrupted run of the same sweep in DIR and run
    /// only the missing ones (default: start afresh).
    #[arg(long)]
    pub resume: bool,

    /// Variants run at the same time [default: the number of cores].
    #[arg(long, short = 'j', value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub jobs: Option<u32>,

    /// The summary metric plotted against a single varied key.
    #[arg(long, value_name = "NAME", default_value = crate::sweep::DEFAULT_METRIC)]
    pub metric: String,
}

/// Sub-commands of `sandbox sweep`.
#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Join the shards of one sweep into sweep.csv, timing.csv, robustness.csv and the plots,
    /// byte-identical to a one-machine run; fails unless every shard of one sweep definition is
    /// present and complete. Writes into --out, default the first DIR.
    Merge(MergeArgs),
}

/// Arguments of `sandbox sweep merge`.
#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The folders the shards wrote into (each holds shard-M-of-N.json and its rows).
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,

    /// The summary metric plotted against a single varied key.
    #[arg(long, value_name = "NAME", default_value = crate::sweep::DEFAULT_METRIC)]
    pub metric: String,
}

fn parse_set_flag(raw: &str) -> Result<SetArg, String> {
    parse_set_arg(raw).map_err(|e| e.to_string())
}

/// The binary's entry point: parse the command line, run, map errors to exit codes.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Err(e) = once_across_levels(std::env::args_os().skip(1)) {
        crate::console::err(format!("error: {e}"));
        return ExitCode::from(2);
    }
    match execute(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let _ = std::io::stdout().flush();
            crate::console::err(format!("error: {}", crate::console::error_text(&e.to_string())));
            if crate::interrupt::interrupted() {
                ExitCode::from(crate::interrupt::EXIT_STATUS)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}

/// `--config` and `--out` are clap `global` flags: given both before and after a subcommand
/// (`sandbox --out a sweep --out b`), clap keeps the later one without a word (given twice at one
/// level it refuses them itself). Refused here, so that no flag is silently dropped.
fn once_across_levels(args: impl Iterator<Item = std::ffi::OsString>) -> Result<(), String> {
    let (mut config, mut out) = (0, 0);
    for arg in args {
        let Some(a) = arg.to_str() else { continue };
        if a == "--" {
            break;
        }
        let is = |long: &str, short: &str| {
            a == long
                || a.starts_with(&format!("{long}="))
                || a == short
                || (a.starts_with(short) && a.len() > 2 && !a[2..].starts_with('-'))
        };
        config += usize::from(is("--config", "-c"));
        out += usize::from(is("--out", "-o"));
    }
    for (name, n) in [("--config", config), ("--out", out)] {
        if n > 1 {
            return Err(format!(
                "{name} is given {n} times (before and after the subcommand); give it once: \
                 only one value can be used"
            ));
        }
    }
    Ok(())
}

/// Run what the command line asks for.
pub fn execute(cli: &Cli) -> Result<(), SessionError> {
    let path = config_path(cli.config.as_deref());
    let mut sets = cli.set.clone();
    if cli.strict {
        let mut strict = parse_set_arg("feasibility.strict=true")?;
        strict.flag = "--strict";
        sets.push(strict);
    }

    let overrides = Overrides { out: cli.out.clone(), no_render: cli.no_render };
    let sets = with_rerun(&sets, cli.rerun.as_deref())?;
    match &cli.command {
        Some(Command::Sweep(_)) if cli.rerun.is_some() => Err(SessionError::Sweep(
            "`sandbox sweep` takes no --rerun (output.rerun in the config gives each variant its own recording)".into(),
        )),
        Some(Command::Sweep(args)) => {
            if cli.no_render || cli.watch {
                return Err(SessionError::Sweep(
                    "`sandbox sweep` takes neither --watch nor --no-render (variants never render)".into(),
                ));
            }
            if let Some(SweepCommand::Merge(m)) = &args.command {
                if !cli.set.is_empty() || cli.strict || cli.config.is_some() {
                    return Err(SessionError::Sweep(
                        "`sandbox sweep merge` takes no --set, --strict or --config: it joins the rows the shards \
                         wrote, and their sweep's definition is fixed (give those to the shards)"
                            .into(),
                    ));
                }
                return crate::sweep::merge(&m.dirs, cli.out.as_deref(), &m.metric, cli.quiet);
            }
            let mut sets = sets;
            sets.extend(args.set.iter().cloned());
            let shard = if args.shard_from_env {
                let count = args.shard_count.map(|c| c as usize);
                Some(crate::sweep::shard_from_env(count, |k| std::env::var(k).ok()).map_err(SessionError::Sweep)?)
            } else {
                args.shard
            };
            crate::sweep::sweep(&crate::sweep::SweepOptions {
                config_path: path,
                sets,
                out: cli.out.clone(),
                vary: args.vary.clone(),
                jobs: args.jobs.map(|j| j as usize),
                metric: args.metric.clone(),
                quiet: cli.quiet,
                seeds: args.seeds as usize,
                shard,
                resume: args.resume,
                yes: cli.yes,
            })
        }
        Some(Command::Plot(args)) => plot(cli, args),
        None if cli.watch => {
            let opts = crate::watch::WatchOptions {
                config_path: path,
                sets,
                overrides,
                frames: cli.frames,
                max_runs: cli.watch_max_runs,
                poll: Duration::from_millis(cli.watch_poll_ms.max(1)),
                quiet: cli.quiet,
            };
            crate::watch::watch(&opts, &mut std::io::stdout(), &mut std::io::stderr(), scenario::run)
        }
        None => run_once(&path, &sets, &overrides, cli.quiet, cli.yes),
    }
}

/// `--rerun FILE` as the override `output.rerun = "<absolute FILE>"` after the `--set`s: checked
/// like the config key, recorded in config_used.toml, and independent of `--out`.
fn with_rerun(sets: &[SetArg], rerun: Option<&Path>) -> Result<Vec<SetArg>, SessionError> {
    let mut sets = sets.to_vec();
    if let (Some(file), false) = (rerun, cfg!(feature = "rerun")) {
        return Err(SessionError::Rerun(format!(
            "--rerun {}: this sandbox was built without the `rerun` feature (output.rerun), so it cannot write \
             Rerun recordings; build it with `cargo install --path crates/sandbox --features rerun` (Rust ≥ 1.95), \
             or run without --rerun",
            file.display()
        )));
    }
    if let Some(file) = rerun {
        let abs =
            std::path::absolute(file).map_err(|source| SessionError::Write { path: file.to_path_buf(), source })?;
        let value = toml::Value::String(abs.to_string_lossy().into_owned());
        let mut set = parse_set_arg(&format!("output.rerun={value}"))?;
        set.flag = "--rerun";
        sets.push(set);
    }
    Ok(sets)
}

fn plot(cli: &Cli, args: &PlotArgs) -> Result<(), SessionError> {
    if cli.config.is_some() || !cli.set.is_empty() || cli.no_render || cli.watch || cli.rerun.is_some() || cli.strict {
        return Err(SessionError::Plot(
            "`sandbox plot` reads a CSV; it takes no --config, --set, --no-render, --watch, --rerun or --strict".into(),
        ));
    }
    let text = match (&args.csv, args.list) {
        (None, _) => crate::output::plot::list_run_columns(),
        (Some(csv), true) => crate::output::plot::list_columns(csv).map_err(|e| SessionError::Plot(e.to_string()))?,
        (Some(csv), false) => {
            let request = crate::output::plot::PlotRequest {
                csv,
                columns: &args.columns,
                x: args.x.as_deref(),
                out: cli.out.as_deref(),
            };
            let (path, _) = crate::output::plot::plot_csv(&request).map_err(|e| SessionError::Plot(e.to_string()))?;
            if cli.quiet {
                return Ok(());
            }
            format!("wrote {}\n", path.display())
        }
    };
    print!("{text}");
    Ok(())
}

fn run_once(path: &Path, sets: &[SetArg], overrides: &Overrides, quiet: bool, yes: bool) -> Result<(), SessionError> {
    let config = load_checked(path, sets, overrides)?;
    let out_dir = config.output.dir.clone();
    let estimate = crate::budget::run_estimate(&config);
    crate::budget::check(&estimate, &out_dir, yes, "this run", &crate::budget::run_description(&config))
        .map_err(SessionError::TooLarge)?;
    let (_folder, used) = begin_run(&config)?;
    if !quiet {
        crate::console::out(format_args!(
            "config: {}\noutputs: {} (config used: {})",
            path.display(),
            out_dir.display(),
            used.display()
        ));
    }
    let opts = RunOptions {
        out_dir,
        render_frames: config.output.frames,
        progress: !quiet,
        write_csv: config.output.csv,
        write_plot: config.output.plot,
    };
    let summary = match scenario::run(&config, &opts, Some(crate::interrupt::install())) {
        Ok(s) => s,
        Err(scenario::RunError::Infeasible { summary }) => {
            crate::console::out_raw(summary.print_table(None));
            return Err(scenario::RunError::Infeasible { summary }.into());
        }
        Err(e) => return Err(e.into()),
    };
    crate::console::out_raw(summary.print_table(None));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn clap_definition_is_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn flags_parse() {
        let cli =
            Cli::try_parse_from(["sandbox", "--set", "simulation.dt=0.002", "-s", "controller.k_d=3", "--no-render"])
                .unwrap();
        assert_eq!(cli.set.len(), 2);
        assert_eq!(cli.set[1].key_path(), "controller.k_d");
        assert!(cli.no_render && cli.command.is_none());
        let cli =
            Cli::try_parse_from(["sandbox", "sweep", "--vary", "controller.k_d=1,2", "--config", "x.toml", "-j", "3"])
                .unwrap();
        match cli.command {
            Some(Command::Sweep(a)) => {
                assert_eq!(a.vary[0].values, ["1", "2"]);
                assert_eq!(a.jobs, Some(3));
            }
            _ => panic!("sweep expected"),
        }
        assert_eq!(cli.config.as_deref(), Some(Path::new("x.toml")));
        let e = Cli::try_parse_from(["sandbox", "--set", "nokey"]).unwrap_err().to_string();
        assert!(e.contains("bad --set argument `nokey`"), "{e}");
        assert!(Cli::try_parse_from(["sandbox", "--frames"]).is_err(), "--frames needs --watch");
        assert!(Cli::try_parse_from(["sandbox", "sweep"]).is_err(), "sweep needs --vary");
        let cli =
            Cli::try_parse_from(["sandbox", "sweep", "--vary", "controller.k_d=1", "--seeds", "3", "--shard", "2/4"])
                .unwrap();
        match cli.command {
            Some(Command::Sweep(a)) => {
                assert_eq!((a.seeds, a.shard), (3, Some(crate::sweep::Shard { m: 2, n: 4 })));
                assert!(a.command.is_none());
            }
            _ => panic!("sweep expected"),
        }
        let cli = Cli::try_parse_from(["sandbox", "sweep", "merge", "a", "b", "--out", "m"]).unwrap();
        match cli.command {
            Some(Command::Sweep(SweepArgs { command: Some(SweepCommand::Merge(m)), .. })) => {
                assert_eq!(m.dirs, [PathBuf::from("a"), PathBuf::from("b")]);
                assert_eq!(cli.out.as_deref(), Some(Path::new("m")));
            }
            _ => panic!("sweep merge expected"),
        }
        for bad in [
            &["sandbox", "sweep", "--vary", "x.y=1", "--shard", "5/4"][..],
            &["sandbox", "sweep", "--vary", "x.y=1", "--shard", "1/2", "--shard-from-env"],
            &["sandbox", "sweep", "--vary", "x.y=1", "--shard-count", "4"],
            &["sandbox", "sweep", "--vary", "x.y=1", "--seeds", "0"],
            &["sandbox", "sweep", "merge"],
        ] {
            assert!(Cli::try_parse_from(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn default_config_path_falls_back_to_the_source_tree() {
        assert_eq!(config_path(Some(Path::new("a.toml"))), PathBuf::from("a.toml"));
        let p = config_path(None);
        assert!(p.ends_with("assets/sandbox.toml"), "{}", p.display());
    }
}
