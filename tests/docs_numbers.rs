//! Every number the README and the docs pages (`docs/*.md`) quote from a run is checked here
//! against that run, so the documentation cannot drift from the code.
//!
//! # How it works (and how to add a number)
//!
//! 1. A run is a row of [`RUNS`]: a name and the `--set` overrides of the command the docs
//!    show (`sandbox --no-render --set ...`). The test runs every row once through the real
//!    binary (`--no-render --quiet --out <tmp>/<name>`, in parallel) and reads its
//!    `summary.json` (a failed run's too: it has `stopped_at_t_s` and the metrics up to the
//!    stop; a config refused before the run has none) and what it printed. Each row's `--set` arguments must appear in a page, so the
//!    command shown is the command checked.
//! 2. The README or a docs page marks each number with an HTML comment right before it (invisible on GitHub):
//!    * `<!--n:RUN.KEY-->3.00` — `KEY` is a `summary.json` key; the number must equal the run's
//!      value within the precision it is printed with (`3.00` means ±0.005, `4.8e-4` ±5e-6,
//!      `0` exactly 0);
//!    * `` <!--quote:RUN-->`text` `` — the backticked text must appear verbatim in what the run
//!      printed (for a number inside a message: `joint LARM4 is 0.0206 rad beyond its limit`);
//!    * `<!--output:RUN-->` on the line before a fenced code block — the block must appear in
//!      what the run printed, whitespace collapsed, with the run's output folder written `out`.
//! 3. To quote a new number: add its run to [`RUNS`] if it is not there (a 12 s run takes a few
//!    seconds in the test profile; keep the list short), and put the marker in the page. A
//!    marker naming an unknown run or key fails, and so does a run no marker uses.
//!
//! Timings (wall time, frames per second) are benchmarks, not run results: they are not marked.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The runs the README and the docs quote: name, `--set` overrides.
const RUNS: &[(&str, &[&str])] = &[
    ("base", &[]),
    ("khf3", &["controller.right_hand.k_hf=[3,3,3]"]),
    ("kd0", &["controller.k_d=0"]),
    ("khp10", &["controller.right_hand.k_hp=[10,400,400]", "controller.right_hand.k_hv=[40,40,40]"]),
    ("khp100", &["controller.right_hand.k_hp=[100,400,400]", "controller.right_hand.k_hv=[40,40,40]"]),
    ("khp400", &["controller.right_hand.k_hp=[400,400,400]", "controller.right_hand.k_hv=[40,40,40]"]),
    ("khp1000", &["controller.right_hand.k_hp=[1000,400,400]", "controller.right_hand.k_hv=[40,40,40]"]),
    ("foot", &["controller.k_pv=[1e9,1e9,1e9]"]),
    ("com05", &["task.com.y=[{start=0.0,end=5.0,to=0.5}]"]),
    // The feasibility report, the contact feet and the edge scenario (docs/feasibility.md, docs/plants.md).
    ("nosettle", &["simulation.settle_time=0"]),
    ("contact", &["feet.model=contact"]),
    ("contact60", &["feet.model=contact", "feet.contact_frequency=60", "feet.contact_damping_ratio=10"]),
    ("contact1000", &["feet.model=contact", "feet.contact_frequency=1000"]),
    ("edge", &["task.com.y=[{start=0.0,end=5.0,to=0.04},{start=5.0,end=10.0,to=0.0}]"]),
    ("edgecontact", &["task.com.y=[{start=0.0,end=5.0,to=0.04},{start=5.0,end=10.0,to=0.0}]", "feet.model=contact"]),
    // The contact QP on the edge scenario with contact feet, and on the shipped scenario (docs/distribution.md).
    (
        "edgeqp",
        &[
            "task.com.y=[{start=0.0,end=5.0,to=0.04},{start=5.0,end=10.0,to=0.0}]",
            "feet.model=contact",
            "controller.distribution=qp",
        ],
    ),
    (
        "edgeqp_coefficient",
        &[
            "task.com.y=[{start=0.0,end=5.0,to=0.04},{start=5.0,end=10.0,to=0.0}]",
            "feet.model=contact",
            "controller.distribution=qp",
            "controller.qp.torsion_model=coefficient",
        ],
    ),
    ("qp", &["controller.distribution=qp"]),
    ("exact", &["simulation.engine=exact"]),
    ("exact_contact", &["simulation.engine=exact", "wall.model=rapier-contact"]),
];

struct RunResult {
    summary: serde_json::Value,
    printed: String,
}

fn run_all() -> BTreeMap<&'static str, RunResult> {
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("docs_numbers_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let jobs = std::thread::available_parallelism().map_or(2, |n| n.get()).clamp(1, RUNS.len());
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results = std::sync::Mutex::new(BTreeMap::new());
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| loop {
                let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let Some(&(name, sets)) = RUNS.get(i) else { break };
                let out: PathBuf = root.join(name);
                let mut cmd = Command::new(env!("CARGO_BIN_EXE_sandbox"));
                cmd.args(["--no-render", "--quiet", "--out"]).arg(&out);
                for set in sets {
                    cmd.args(["--set", set]);
                }
                let o = cmd.output().unwrap();
                let printed = String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr);
                // The docs show the run's folder as `out`.
                let printed = printed.replace(&out.display().to_string(), "out");
                // A config the loader refuses writes no summary: only its output can be quoted.
                let summary = match std::fs::read_to_string(out.join("summary.json")) {
                    Ok(text) => serde_json::from_str(&text).unwrap(),
                    Err(_) => serde_json::Value::Null,
                };
                results.lock().unwrap().insert(name, RunResult { summary, printed });
            });
        }
    });
    results.into_inner().unwrap()
}

/// The half-unit of the last printed digit of `token` (`3.00` → 0.005, `4.8e-4` → 5e-6).
fn half_unit(token: &str) -> f64 {
    let (mantissa, exp) = match token.split_once(['e', 'E']) {
        Some((m, e)) => (m, e.parse::<i32>().expect("exponent")),
        None => (token, 0),
    };
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    0.5 * 10f64.powi(exp - decimals)
}

/// The number that starts `text` (digits, `.`, `-`, an exponent).
fn leading_number(text: &str) -> &str {
    let end = text
        .char_indices()
        .find(|&(i, c)| {
            !(c.is_ascii_digit()
                || c == '.'
                || (c == '-' && (i == 0 || text[..i].ends_with(['e', 'E'])))
                || ((c == 'e' || c == 'E') && i > 0))
        })
        .map_or(text.len(), |(i, _)| i);
    text[..end].trim_end_matches(['.', 'e', 'E'])
}

fn collapse(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[test]
fn every_number_the_readme_quotes_matches_its_run() {
    let pages = crate::docs_pages::pages();
    for (name, sets) in RUNS {
        for set in *sets {
            assert!(
                pages.iter().any(|(_, text)| text.contains(&format!("--set {set}"))),
                "run {name}: neither the README nor a docs page shows `--set {set}`"
            );
        }
    }
    let runs = run_all();
    let mut used: BTreeMap<&str, usize> = RUNS.iter().map(|(n, _)| (*n, 0)).collect();
    let mut failures = Vec::new();
    let mut checked = 0;
    for (page, text) in &pages {
        let mut rest = text.as_str();
        while let Some(at) = rest.find("<!--") {
            let after = &rest[at + 4..];
            let close = after.find("-->").unwrap_or_else(|| panic!("unclosed HTML comment in {page}"));
            let marker = after[..close].trim();
            let text = &after[close + 3..];
            rest = text;
            let (kind, target) = match marker.split_once(':') {
                Some((k @ ("n" | "quote" | "output"), t)) => (k, t.trim()),
                _ => continue, // another comment
            };
            let run_name = target.split('.').next().unwrap();
            let Some(run) = runs.get(run_name) else {
                failures.push(format!("{page}: <!--{marker}-->: no run `{run_name}` in RUNS"));
                continue;
            };
            *used.get_mut(run_name).unwrap() += 1;
            checked += 1;
            let before = failures.len();
            match kind {
                "n" => {
                    let key = &target[run_name.len() + 1..];
                    let token = leading_number(text);
                    let Ok(printed) = token.parse::<f64>() else {
                        failures.push(format!(
                            "<!--{marker}-->: no number after the marker (`{}`)",
                            &text[..text.len().min(20)]
                        ));
                        continue;
                    };
                    let Some(actual) = run.summary.get(key).and_then(|v| v.as_f64()) else {
                        failures.push(format!("<!--{marker}-->: summary.json of run {run_name} has no number `{key}`"));
                        continue;
                    };
                    let tol = half_unit(token) * (1.0 + 1e-9);
                    if (actual - printed).abs() > tol {
                        failures.push(format!("<!--{marker}-->{token}: the run gives {actual} (allowed ±{tol:e})"));
                    }
                }
                "quote" => {
                    let quoted = text.strip_prefix('`').and_then(|t| t.split_once('`')).map(|(q, _)| q);
                    match quoted {
                        Some(q) if run.printed.contains(q) => {}
                        Some(q) => failures.push(format!(
                            "<!--{marker}-->`{q}`: not in what run {run_name} printed:\n{}",
                            run.printed
                        )),
                        None => failures.push(format!("<!--{marker}-->: no `quoted text` right after the marker")),
                    }
                }
                _ => {
                    let block = text
                        .trim_start()
                        .strip_prefix("```")
                        .and_then(|b| b.split_once('\n'))
                        .and_then(|(_, b)| b.split_once("```"));
                    match block {
                        Some((body, _)) if collapse(&run.printed).contains(&collapse(body)) => {}
                        Some((body, _)) => failures.push(format!(
                            "<!--{marker}-->: the block\n{body}\nis not what run {run_name} printed:\n{}",
                            run.printed
                        )),
                        None => failures.push(format!("<!--{marker}-->: no fenced code block after the marker")),
                    }
                }
            }
            for f in &mut failures[before..] {
                *f = format!("{page}: {f}");
            }
        }
    }
    for (name, n) in used {
        if n == 0 {
            failures.push(format!("run {name} is in RUNS but no marker in the README or docs/ uses it"));
        }
    }
    assert!(checked > 30, "only {checked} markers found");
    assert!(failures.is_empty(), "the documentation disagrees with the runs it quotes:\n{}", failures.join("\n"));
}

#[test]
fn precision_of_a_printed_number() {
    assert_eq!(half_unit("3.00"), 0.005);
    assert!((half_unit("4.8e-4") - 5e-6).abs() < 1e-20);
    assert_eq!(half_unit("0"), 0.5);
    assert_eq!(half_unit("13.0"), 0.05);
    assert_eq!(leading_number("3.00 mm (5.2 s)"), "3.00");
    assert_eq!(leading_number("4.8e-4 mm |"), "4.8e-4");
    assert_eq!(leading_number("6.381 s."), "6.381");
    assert_eq!(leading_number("0 |"), "0");
}
