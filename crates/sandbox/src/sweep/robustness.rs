//! The results of a whole sweep from its rows: `sweep.csv` in run order, `timing.csv`, the
//! robustness table (`robustness.csv` and the console) and the plots. Everything is computed from
//! the rows' text, so a merged sweep and a one-machine sweep give the same bytes.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use super::journal::{push_row, split_row, write_atomic, TIMING_HEADER};
use crate::session::SessionError;

/// The Fig. 2 outcome criteria (`column`, strict upper limit, short name): the paper's
/// requirements at the end of the run.
pub const CRITERIA: [(&str, f64, &str); 4] = [
    ("final_hand_position_error_mm", 1.0, "hand"),
    ("final_hand_force_error_n", 0.05, "force"),
    ("final_com_error_mm", 1.0, "com"),
    ("max_joint_speed_last_second_rad_s", 1e-2, "speed"),
];

/// The summary column of the feasibility report, counted as a criterion when present.
pub const FEASIBLE: &str = "feasible";

/// The parsed rows of `sweep.csv`.
pub struct Table {
    /// Column names.
    pub header: Vec<String>,
    /// Rows in run order, split into fields.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// Parses the header line and the rows (each with its newline).
    pub fn parse(header: &str, rows: &BTreeMap<usize, String>) -> Self {
        Self {
            header: split_row(header.trim_end_matches('\n')),
            rows: rows.values().map(|r| split_row(r.trim_end_matches('\n'))).collect(),
        }
    }

    /// Index of a column.
    pub fn col(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// The varied keys: the columns between `seed` and `status`.
    pub fn keys(&self) -> &[String] {
        let (a, b) = (self.col("seed").unwrap_or(2) + 1, self.col("status").unwrap_or(3));
        &self.header[a..b.max(a)]
    }

    fn num(&self, row: &[String], col: Option<usize>) -> f64 {
        col.and_then(|c| row.get(c)).and_then(|s| s.parse().ok()).unwrap_or(f64::NAN)
    }
}

/// One variant's robustness: pass rates and the median and worst value of each criterion metric.
struct VariantStats {
    variant: String,
    values: Vec<String>,
    runs: usize,
    failed: usize,
    /// Passed runs per criterion (the four, then feasibility when reported), then all together.
    passed: Vec<usize>,
    /// (median, worst) of each criterion metric over the completed runs.
    spread: Vec<(f64, f64)>,
}

fn median(sorted: &[f64]) -> f64 {
    match sorted.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => sorted[n / 2],
        n => 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
    }
}

fn stats(table: &Table) -> (Vec<VariantStats>, bool) {
    let status = table.col("status");
    let variant_col = table.col("variant").unwrap_or(1);
    let key_range = table.col("seed").unwrap_or(2) + 1..status.unwrap_or(3);
    let feasible = table.col(FEASIBLE);
    let crit_cols: Vec<Option<usize>> = CRITERIA.iter().map(|(c, _, _)| table.col(c)).collect();
    let mut out: Vec<VariantStats> = Vec::new();
    let mut samples: Vec<Vec<Vec<f64>>> = Vec::new();
    let n_pass = CRITERIA.len() + usize::from(feasible.is_some()) + 1;
    for row in &table.rows {
        let v = row.get(variant_col).cloned().unwrap_or_default();
        if out.last().is_none_or(|s| s.variant != v) {
            out.push(VariantStats {
                variant: v,
                values: row.get(key_range.clone()).map(<[String]>::to_vec).unwrap_or_default(),
                runs: 0,
                failed: 0,
                passed: vec![0; n_pass],
                spread: Vec::new(),
            });
            samples.push(vec![Vec::new(); CRITERIA.len()]);
        }
        let s = out.last_mut().expect("pushed above");
        let vals = samples.last_mut().expect("pushed above");
        s.runs += 1;
        let ok = status.and_then(|c| row.get(c)).is_some_and(|x| x == "ok");
        if !ok {
            s.failed += 1;
            continue;
        }
        let mut all = true;
        for (k, ((_, limit, _), col)) in CRITERIA.iter().zip(&crit_cols).enumerate() {
            let x = table.num(row, *col);
            let pass = x < *limit;
            s.passed[k] += usize::from(pass);
            all &= pass;
            vals[k].push(if x.is_nan() { f64::INFINITY } else { x });
        }
        if let Some(c) = feasible {
            let pass = row.get(c).is_some_and(|x| x == "true");
            s.passed[CRITERIA.len()] += usize::from(pass);
            all &= pass;
        }
        s.passed[n_pass - 1] += usize::from(all);
    }
    for (s, vals) in out.iter_mut().zip(samples.iter_mut()) {
        s.spread = vals
            .iter_mut()
            .map(|v| {
                v.sort_by(f64::total_cmp);
                (median(v), v.last().copied().unwrap_or(f64::NAN))
            })
            .collect();
    }
    (out, feasible.is_some())
}

/// `robustness.csv`: one row per variant in grid order: `variant`, the varied keys, `runs`,
/// `failed`, `pass_<criterion>` for hand, force, CoM, speed (and `pass_feasible` when the summary
/// reports feasibility), `pass_all`, then `<metric>_median` and `<metric>_worst` of each criterion
/// metric over the runs that completed. Rates are fractions of all runs (a failed run passes
/// nothing); numbers are shortest round-trip decimals.
pub fn robustness_csv(table: &Table) -> String {
    let (stats, feasible) = stats(table);
    let mut header: Vec<String> = vec!["variant".into()];
    header.extend(table.keys().iter().cloned());
    header.extend(["runs".to_string(), "failed".to_string()]);
    header.extend(CRITERIA.iter().map(|(_, _, n)| format!("pass_{n}")));
    if feasible {
        header.push("pass_feasible".into());
    }
    header.push("pass_all".into());
    for (c, _, _) in CRITERIA {
        header.push(format!("{c}_median"));
        header.push(format!("{c}_worst"));
    }
    let mut out = String::new();
    push_row(&mut out, &header);
    let mut num = ryu::Buffer::new();
    let mut f = |x: f64| {
        if x.is_finite() {
            num.format(x).to_string()
        } else if x.is_nan() {
            String::new()
        } else {
            "inf".into()
        }
    };
    for s in &stats {
        let mut row = vec![s.variant.clone()];
        row.extend(s.values.iter().cloned());
        row.push(s.runs.to_string());
        row.push(s.failed.to_string());
        for &p in &s.passed {
            row.push(f(p as f64 / s.runs as f64));
        }
        for &(m, w) in &s.spread {
            row.push(f(m));
            row.push(f(w));
        }
        push_row(&mut out, &row);
    }
    out
}

/// The robustness table for the console.
pub fn robustness_table(table: &Table) -> String {
    let (stats, feasible) = stats(table);
    let mut out = String::new();
    let keys = table.keys().join(" ");
    let _ =
        write!(out, "{:<8} {:<24} {:>5} {:>6}", "variant", if keys.is_empty() { "-" } else { &keys }, "runs", "failed");
    for (_, _, n) in CRITERIA {
        let _ = write!(out, " {:>6}", n);
    }
    if feasible {
        let _ = write!(out, " {:>8}", "feasible");
    }
    let _ = writeln!(out, " {:>6}  median / worst: hand [mm], force [N], CoM [mm], |dq| [rad/s]", "all");
    for s in &stats {
        let _ = write!(out, "{:<8} {:<24} {:>5} {:>6}", s.variant, s.values.join(" "), s.runs, s.failed);
        let pct = |p: usize| format!("{:.0}%", 100.0 * p as f64 / s.runs as f64);
        for (k, &p) in s.passed.iter().enumerate() {
            let width = if feasible && k == CRITERIA.len() { 8 } else { 6 };
            let _ = write!(out, " {:>width$}", pct(p));
        }
        let spread: Vec<String> = s.spread.iter().map(|&(m, w)| format!("{} / {}", short(m), short(w))).collect();
        let _ = writeln!(out, "  {}", spread.join(", "));
    }
    out
}

fn short(x: f64) -> String {
    if x.is_nan() {
        "-".into()
    } else if x.is_infinite() {
        "inf".into()
    } else if x != 0.0 && (x.abs() < 1e-2 || x.abs() >= 1e4) {
        format!("{x:.2e}")
    } else {
        format!("{x:.3}")
    }
}

/// Writes the results of a complete sweep into `dir`: `sweep.csv` (rows in run order),
/// `timing.csv`, `robustness.csv`, and with one numeric varied key `sweep.png` (the median of
/// `metric` per variant against the key) and `robustness.png` (the pass rate of all criteria
/// against the key). Returns the console table.
pub fn write_results(
    dir: &Path,
    header: &str,
    rows: &BTreeMap<usize, String>,
    timing: &BTreeMap<usize, String>,
    metric: &str,
    quiet: bool,
) -> Result<String, SessionError> {
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        write_atomic(&path, text).map_err(|source| SessionError::Write { path, source })
    };
    let mut csv = header.to_string();
    rows.values().for_each(|r| csv.push_str(r));
    write("sweep.csv", &csv)?;
    let mut t = TIMING_HEADER.to_string();
    timing.values().for_each(|r| t.push_str(r));
    write("timing.csv", &t)?;
    let table = Table::parse(header, rows);
    write("robustness.csv", &robustness_csv(&table))?;
    if let [key] = table.keys() {
        plots(dir, &table, key, metric, quiet)?;
    }
    Ok(robustness_table(&table))
}

fn plots(dir: &Path, table: &Table, key: &str, metric: &str, quiet: bool) -> Result<(), SessionError> {
    let (stats, _) = stats(table);
    let mut xs = Vec::with_capacity(stats.len());
    for s in &stats {
        match s.values.first().and_then(|v| v.parse::<f64>().ok()) {
            Some(x) => xs.push(x),
            None => {
                if !quiet {
                    eprintln!("[sweep] no plot: `{key}` values are not numbers");
                }
                return Ok(());
            }
        }
    }
    let mc = table.col(metric);
    let status = table.col("status");
    let variant_col = table.col("variant").unwrap_or(1);
    let (mut medians, mut failed) = (Vec::new(), Vec::new());
    for (s, &x) in stats.iter().zip(&xs) {
        let mut v: Vec<f64> = table
            .rows
            .iter()
            .filter(|r| {
                r.get(variant_col) == Some(&s.variant) && status.and_then(|c| r.get(c)).is_some_and(|x| x == "ok")
            })
            .map(|r| table.num(r, mc))
            .filter(|y| !y.is_nan())
            .collect();
        v.sort_by(f64::total_cmp);
        if v.is_empty() {
            // No run of this variant finished: marked on the axis of sweep.png.
            failed.push(x);
        } else {
            medians.push((x, median(&v)));
        }
    }
    let plot = |name: &str, label: &str, points: &[(f64, f64)], failed: &[f64]| -> Result<(), SessionError> {
        let path = dir.join(name);
        let written = if name == "robustness.png" {
            crate::output::write_pass_rate_plot(&path, key, label, points)
        } else {
            crate::output::write_metric_plot(&path, key, label, points, failed)
        };
        written.map_err(|source| SessionError::Write { path: path.clone(), source })?;
        if !quiet {
            eprintln!("[sweep] wrote {}", path.display());
        }
        Ok(())
    };
    if !medians.is_empty() {
        let seeds = stats.iter().map(|s| s.runs).max().unwrap_or(1);
        let label = if seeds > 1 { format!("{metric} (median of {seeds} seeds)") } else { metric.to_string() };
        plot("sweep.png", &label, &medians, &failed)?;
    }
    let all: Vec<(f64, f64)> =
        stats.iter().zip(&xs).map(|(s, &x)| (x, *s.passed.last().unwrap_or(&0) as f64 / s.runs as f64)).collect();
    // Says what it counts: the feasibility verdict too, when the summaries report it.
    let label = if table.col(FEASIBLE).is_some() {
        "pass rate, all Fig. 2 criteria and feasible"
    } else {
        "pass rate, all Fig. 2 criteria"
    };
    plot("robustness.png", label, &all, &[])?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(lines: &[&str]) -> Table {
        let header = "run,variant,seed,k,status,final_hand_position_error_mm,final_hand_force_error_n,final_com_error_mm,max_joint_speed_last_second_rad_s,error\n";
        let rows: BTreeMap<usize, String> = lines.iter().enumerate().map(|(i, l)| (i, format!("{i},{l}\n"))).collect();
        Table::parse(header, &rows)
    }

    #[test]
    fn pass_rates_medians_and_worst_per_variant() {
        let t = table(&[
            "0,0,1,ok,0.5,0.01,0.2,0.001,",
            "0,1,1,ok,1.5,0.01,0.2,0.001,",
            "0,2,1,ok,0.7,0.06,0.2,0.001,",
            "0,3,1,failed,,,,,diverged",
            "1,0,2,ok,0.25,0.01,0.1,0.5,",
            "1,1,2,ok,0.75,0.01,0.1,0.0078125,",
        ]);
        let csv = robustness_csv(&t);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(
            lines[0],
            "variant,k,runs,failed,pass_hand,pass_force,pass_com,pass_speed,pass_all,\
             final_hand_position_error_mm_median,final_hand_position_error_mm_worst,\
             final_hand_force_error_n_median,final_hand_force_error_n_worst,final_com_error_mm_median,\
             final_com_error_mm_worst,max_joint_speed_last_second_rad_s_median,max_joint_speed_last_second_rad_s_worst"
        );
        // Variant 0: 4 runs, one failed; hand passes 2 (0.5, 0.7), force 2, CoM 3, speed 3, all 1.
        assert_eq!(lines[1], "0,1,4,1,0.5,0.5,0.75,0.75,0.25,0.7,1.5,0.01,0.06,0.2,0.2,0.001,0.001");
        // Variant 1: median of two is their mean.
        assert_eq!(lines[2], "1,2,2,0,1.0,1.0,1.0,0.5,0.5,0.5,0.75,0.01,0.01,0.1,0.1,0.25390625,0.5");
        let console = robustness_table(&t);
        assert!(console.contains("25%") && console.contains("0.700 / 1.500"), "{console}");
    }

    #[test]
    fn feasibility_counts_where_the_summary_reports_it() {
        let header = "run,variant,seed,status,final_hand_position_error_mm,final_hand_force_error_n,final_com_error_mm,max_joint_speed_last_second_rad_s,feasible,error\n";
        let rows: BTreeMap<usize, String> = [
            (0, "0,0,0,ok,0.1,0.01,0.1,0.001,true,\n".to_string()),
            (1, "1,0,1,ok,0.1,0.01,0.1,0.001,false,\n".to_string()),
        ]
        .into_iter()
        .collect();
        let csv = robustness_csv(&Table::parse(header, &rows));
        let lines: Vec<&str> = csv.lines().collect();
        assert!(
            lines[0]
                .starts_with("variant,runs,failed,pass_hand,pass_force,pass_com,pass_speed,pass_feasible,pass_all,"),
            "{}",
            lines[0]
        );
        assert!(lines[1].starts_with("0,2,0,1.0,1.0,1.0,1.0,0.5,0.5,"), "{}", lines[1]);
    }
}
