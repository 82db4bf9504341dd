//! The `sandbox` command line: one run, `--watch`, and `sweep`.
//!
//! Bad input (config, URDF, flags) is rejected before anything runs, with a message naming the
//! file, line, column, key and what is allowed. Exit status (`--help`, README): 0 done, 1 the
//! configuration or the run failed, 2 the command line is malformed. Nothing is printed with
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

Keys are documented in assets/sandbox.toml. A --set value is a TOML value (0.002, [1, 2, 3],
\"text\") or a bare word taken as a string (wall.model=rapier-contact).

Output folder: a run first removes what the previous run of its folder wrote, and refuses a
folder another run is using. `sandbox --config out/config_used.toml` writes to out-rerun/.

Exit status:
  0  done (a sweep: at least one variant ran)
  1  the configuration, the model or the task is invalid (in the file or in a --set/--vary
     value), the output folder cannot be used, the job is too large (--yes), or the run failed
  2  the command line is malformed: unknown flag, missing value, a --set/--vary that is not
     KEY=VALUE with a TOML value";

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
    /// after the file, checked like the file.
    #[arg(long = "set", short = 's', value_name = "KEY=VALUE", value_parser = parse_set_flag, global = true)]
    pub set: Vec<SetArg>,

    /// Output folder (overrides `output.dir`; relative to the current folder).
    #[arg(long, short = 'o', value_name = "DIR", global = true)]
    pub out: Option<PathBuf>,

    /// Do not render frames or the contact sheet (CSV, summary and plots only).
    #[arg(long)]
    pub no_render: bool,

    /// No progress bar and no informational lines.
    #[arg(long, short = 'q', global = true)]
    pub quiet: bool,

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
    /// slowest). Each variant runs without rendering, in OUT/sweep/variant_NNN/; the metrics
    /// land in OUT/sweep.csv (the varied keys, then the summary metrics), and with exactly one
    /// --vary of numbers, OUT/sweep.png plots the metric against the key.
    Sweep(SweepArgs),
}

/// Arguments of `sandbox sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// A key and its values, `KEY=V1,V2,...`; repeatable. Commas inside brackets, braces or
    /// quotes do not split (`controller.k_pv=[100,100,100],[50,50,50]`).
    #[arg(long, required = true, value_name = "KEY=V1,V2,...", value_parser = crate::sweep::parse_vary)]
    pub vary: Vec<crate::sweep::Vary>,

    /// Variants run at the same time [default: the number of cores].
    #[arg(long, short = 'j', value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub jobs: Option<u32>,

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
    match execute(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let _ = std::io::stdout().flush();
            crate::console::err(format!("error: {}", crate::console::error_text(&e.to_string())));
            ExitCode::FAILURE
        }
    }
}

/// Run what the command line asks for.
pub fn execute(cli: &Cli) -> Result<(), SessionError> {
    let path = config_path(cli.config.as_deref());
    let overrides = Overrides { out: cli.out.clone(), no_render: cli.no_render };
    match &cli.command {
        Some(Command::Sweep(args)) => {
            if cli.no_render || cli.watch {
                return Err(SessionError::Sweep(
                    "`sandbox sweep` takes neither --watch nor --no-render (variants never render)".into(),
                ));
            }
            crate::sweep::sweep(&crate::sweep::SweepOptions {
                config_path: path,
                sets: cli.set.clone(),
                out: cli.out.clone(),
                vary: args.vary.clone(),
                jobs: args.jobs.map(|j| j as usize),
                metric: args.metric.clone(),
                quiet: cli.quiet,
                yes: cli.yes,
            })
        }
        None if cli.watch => {
            let opts = crate::watch::WatchOptions {
                config_path: path,
                sets: cli.set.clone(),
                overrides,
                frames: cli.frames,
                max_runs: cli.watch_max_runs,
                poll: Duration::from_millis(cli.watch_poll_ms.max(1)),
                quiet: cli.quiet,
            };
            crate::watch::watch(&opts, &mut std::io::stdout(), scenario::run)
        }
        None => run_once(&path, &cli.set, &overrides, cli.quiet, cli.yes),
    }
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
    let summary = scenario::run(&config, &opts, None)?;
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
            None => panic!("sweep expected"),
        }
        assert_eq!(cli.config.as_deref(), Some(Path::new("x.toml")));
        let e = Cli::try_parse_from(["sandbox", "--set", "nokey"]).unwrap_err().to_string();
        assert!(e.contains("bad --set argument `nokey`"), "{e}");
        assert!(Cli::try_parse_from(["sandbox", "--frames"]).is_err(), "--frames needs --watch");
        assert!(Cli::try_parse_from(["sandbox", "sweep"]).is_err(), "sweep needs --vary");
    }

    #[test]
    fn default_config_path_falls_back_to_the_source_tree() {
        assert_eq!(config_path(Some(Path::new("a.toml"))), PathBuf::from("a.toml"));
        let p = config_path(None);
        assert!(p.ends_with("assets/sandbox.toml"), "{}", p.display());
    }
}
