//! `cargo xtask bench`: runs every registered benchmark case and writes
//! `BENCHMARKS.md` from criterion's medians.
//!
//! A case is one module with a `pub const CASE: Case`; adding a case is one
//! line in [`CASES`]. Each case says which `cargo bench` to run and turns
//! the estimates it left under `<target>/criterion` into table rows.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};

mod case_a;
mod case_b;
mod case_e;

/// The cases, in the order of the table.
const CASES: &[&Case] = &[
    &case_a::CASE,
    &case_a::COMPILED,
    &case_b::CASE,
    &case_e::CASE,
];

/// Everything after this line in BENCHMARKS.md is kept as written by hand.
const NOTES_MARKER: &str = "<!-- notes: kept by `cargo xtask bench` -->";

/// One benchmark case.
pub struct Case {
    /// Arguments of `cargo bench` that run it, e.g. `["-p", "ferrovia-eom", "--bench", "wagon"]`.
    pub bench_args: &'static [&'static str],
    /// A paragraph for BENCHMARKS.md: what is measured against what.
    pub description: &'static str,
    /// Table rows from the estimates of the last run.
    pub rows: fn(&Estimates) -> Result<Vec<Row>>,
    /// How many times to run it: each median in the table is the fastest of
    /// the runs' medians. Short cases run three times because the shared
    /// machine's load changes minute by minute (the closed form alone
    /// measured 52 to 74 ns for the same code).
    pub runs: usize,
}

/// One line of the table: builder median against its reference.
pub struct Row {
    pub case: String,
    pub median_ns: f64,
    pub reference_ns: f64,
    /// Largest ratio that meets the target; None for a row that is reported only.
    pub target: Option<f64>,
    /// Anything else worth a column (e.g. simulated seconds per wall second).
    pub note: String,
}

/// Criterion's output folder.
pub struct Estimates {
    pub criterion: PathBuf,
}

impl Estimates {
    /// Median (ns) of benchmark `group/id` of the last run.
    pub fn median(&self, group: &str, id: &str) -> Result<f64> {
        let path = self
            .criterion
            .join(group)
            .join(id)
            .join("new")
            .join("estimates.json");
        let json = self.json(&path)?;
        json["median"]["point_estimate"]
            .as_f64()
            .with_context(|| format!("no median.point_estimate in {}", path.display()))
    }

    /// A JSON file a benchmark wrote next to criterion's output.
    pub fn json(&self, path: &Path) -> Result<serde_json::Value> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        serde_json::from_str(&text).with_context(|| format!("cannot parse {}", path.display()))
    }
}

pub fn bench(root: &Path, run: bool) -> Result<ExitCode> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let target = match std::env::var_os("CARGO_TARGET_DIR") {
        Some(dir) if !dir.is_empty() => {
            let dir = PathBuf::from(dir);
            if dir.is_absolute() {
                dir
            } else {
                root.join(dir)
            }
        }
        _ => root.join("target"),
    };
    let est = Estimates {
        criterion: target.join("criterion"),
    };

    // Per case, the rows of each run.
    let mut runs: Vec<Vec<Vec<Row>>> = Vec::new();
    for case in CASES {
        let mut case_runs = Vec::new();
        for _ in 0..if run { case.runs.max(1) } else { 1 } {
            if run {
                let status = std::process::Command::new(&cargo)
                    .current_dir(root)
                    .arg("bench")
                    .args(case.bench_args)
                    .args(["--", "--noplot"])
                    .status()
                    .context("cannot run cargo bench")?;
                if !status.success() {
                    bail!("cargo bench {:?} failed: {status}", case.bench_args);
                }
            }
            case_runs.push((case.rows)(&est)?);
        }
        runs.push(case_runs);
    }

    let mut rows = Vec::new();
    let mut all_met = true;
    for case_runs in runs {
        for r in fastest(case_runs) {
            let ratio = r.median_ns / r.reference_ns;
            let target = match r.target {
                Some(t) => {
                    let met = ratio <= t;
                    all_met &= met;
                    format!("<= {t} ({})", if met { "met" } else { "not met" })
                }
                None => "-".to_string(),
            };
            rows.push(format!(
                "| {} | {} | {} | {ratio:.2} | {target} | {} |",
                r.case,
                format_ns(r.median_ns),
                format_ns(r.reference_ns),
                r.note
            ));
        }
    }
    let commands: Vec<String> = CASES
        .iter()
        .map(|c| format!("`cargo bench {} -- --noplot`", c.bench_args.join(" ")))
        .collect();
    let descriptions: Vec<&str> = CASES
        .iter()
        .map(|c| c.description)
        .filter(|d| !d.is_empty())
        .collect();

    let path = root.join("BENCHMARKS.md");
    let notes = std::fs::read_to_string(&path)
        .ok()
        .and_then(|t| t.split_once(NOTES_MARKER).map(|(_, n)| n.to_string()))
        .unwrap_or_else(|| "\n".into());
    let text = format!(
        "# Benchmarks\n\n\
         Written by `cargo xtask bench` from criterion's medians \
         (`<target>/criterion/<group>/<id>/new/estimates.json`). Cases a and b run \
         three times and each median below is the fastest of the three runs' medians \
         (the shared machine's load changes minute by minute).\n\n\
         - machine: {}\n\
         - date: {}\n\
         - rustc: {}\n\n\
         {}\n\n\
         | case | median | reference median | ratio | target | |\n\
         |---|---|---|---|---|---|\n\
         {}\n\n\
         Targets {}.\n\n\
         How to reproduce: `cargo xtask bench` (runs {}, honours \
         `CARGO_TARGET_DIR`, rewrites this file above the notes marker).\n\n\
         {NOTES_MARKER}{notes}",
        crate::machine(),
        crate::command_line("date", &["-u", "+%Y-%m-%d %H:%M UTC"]),
        crate::command_line("rustc", &["-V"]),
        descriptions.join("\n\n"),
        rows.join("\n"),
        if all_met { "met" } else { "not all met" },
        commands.join(", then "),
    );
    std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
    println!("wrote BENCHMARKS.md");
    for row in &rows {
        println!("{row}");
    }
    Ok(ExitCode::SUCCESS)
}

/// One row per row of the first run: each median the fastest over the
/// runs, and with several runs the ratio of every run in its note.
fn fastest(runs: Vec<Vec<Row>>) -> Vec<Row> {
    let mut it = runs.into_iter();
    let Some(mut first) = it.next() else {
        return Vec::new();
    };
    let mut ratios: Vec<Vec<f64>> = first
        .iter()
        .map(|r| vec![r.median_ns / r.reference_ns])
        .collect();
    for run in it {
        for ((best, r), rs) in first.iter_mut().zip(run).zip(&mut ratios) {
            rs.push(r.median_ns / r.reference_ns);
            best.median_ns = best.median_ns.min(r.median_ns);
            best.reference_ns = best.reference_ns.min(r.reference_ns);
        }
    }
    for (r, rs) in first.iter_mut().zip(ratios) {
        if rs.len() > 1 {
            let each: Vec<String> = rs.iter().map(|x| format!("{x:.2}")).collect();
            r.note = format!(
                "{}; ratio in each of {} runs: {}",
                r.note,
                rs.len(),
                each.join(", ")
            );
        }
    }
    first
}

pub(crate) fn format_ns(ns: f64) -> String {
    if ns >= 1.0e9 {
        format!("{:.3} s", ns / 1.0e9)
    } else if ns >= 1.0e6 {
        format!("{:.2} ms", ns / 1.0e6)
    } else if ns >= 1.0e3 {
        format!("{:.3} us", ns / 1.0e3)
    } else {
        format!("{ns:.1} ns")
    }
}

#[cfg(test)]
mod tests {
    use super::{Row, fastest};

    fn row(median_ns: f64, reference_ns: f64) -> Row {
        Row {
            case: "a".into(),
            median_ns,
            reference_ns,
            target: Some(1.2),
            note: "n".into(),
        }
    }

    /// Each side takes its fastest run; every run's own ratio is listed.
    #[test]
    fn the_fastest_median_of_each_side_and_every_ratio() {
        let rows = fastest(vec![
            vec![row(70.0, 60.0)],
            vec![row(62.0, 52.0)],
            vec![row(64.0, 55.0)],
        ]);
        assert_eq!(rows.len(), 1);
        assert_eq!((rows[0].median_ns, rows[0].reference_ns), (62.0, 52.0));
        assert_eq!(rows[0].note, "n; ratio in each of 3 runs: 1.17, 1.19, 1.16");
        let one = fastest(vec![vec![row(2.0, 1.0)]]);
        assert_eq!(one[0].note, "n");
    }
}
