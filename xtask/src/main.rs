//! Repository tasks: `cargo xtask <task>`.
//!
//! - `schema`: writes `schemas/model.schema.json` from `ferrovia_model::spec::Document`.
//! - `schema --check`: fails when the committed schema is stale.
//! - `codegen`: writes the generated modules of `crates/ferrovia-codegen/generated/`
//!   from their traces ([`codegen`]).
//! - `codegen --check`: fails when one of them is stale.
//! - `bench`: runs every benchmark case: a and b ([`bench::CASES`],
//!   criterion), d (the URDF robots) and c (`bench-train`), and writes
//!   `BENCHMARKS.md` from criterion's estimates: one command for all of it.
//! - `bench --report-only`: writes `BENCHMARKS.md` from the last run's estimates.
//! - `bench-train [--report-only]`: benchmark case c (freight train, sparse,
//!   N = 1..1000, [`case_c`]); rewrites only its section of `BENCHMARKS.md`
//!   (kept below the notes marker, so `bench` leaves it alone).

mod case_c;
mod codegen;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};

mod bench;
mod bench_case_urdf;

const USAGE: &str = "usage: cargo xtask schema [--check] | cargo xtask codegen [--check] | cargo xtask bench [--report-only] | cargo xtask bench-train [--report-only]";

fn main() -> ExitCode {
    match run(std::env::args().skip(1).collect()) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: Vec<String>) -> Result<ExitCode> {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    match args.as_slice() {
        ["schema"] => schema(false),
        ["schema", "--check"] => schema(true),
        ["codegen"] => codegen::run(&root(), false),
        ["codegen", "--check"] => codegen::run(&root(), true),
        ["bench"] => bench_all(false),
        ["bench", "--report-only"] => bench_all(true),
        ["bench-train"] => bench_train(false),
        ["bench-train", "--report-only"] => bench_train(true),
        ["help" | "--help" | "-h"] | [] => {
            println!("{USAGE}");
            Ok(ExitCode::SUCCESS)
        }
        _ => bail!("unknown arguments {args:?}\n{USAGE}"),
    }
}

/// The repository root: the parent of this crate's folder.
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the repository root")
        .to_path_buf()
}

fn schema(check: bool) -> Result<ExitCode> {
    let path = root().join(ferrovia_model::spec::SCHEMA_PATH);
    let fresh = ferrovia_model::spec::json_schema();
    if check {
        let committed = std::fs::read_to_string(&path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        if committed != fresh {
            eprintln!(
                "{} is stale: run `cargo xtask schema`",
                ferrovia_model::spec::SCHEMA_PATH
            );
            return Ok(ExitCode::FAILURE);
        }
        println!("{} is up to date", ferrovia_model::spec::SCHEMA_PATH);
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let unchanged = std::fs::read_to_string(&path).is_ok_and(|t| t == fresh);
    if !unchanged {
        std::fs::write(&path, &fresh)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    println!(
        "{} {}",
        if unchanged { "unchanged" } else { "wrote" },
        ferrovia_model::spec::SCHEMA_PATH
    );
    Ok(ExitCode::SUCCESS)
}

/// Markers of case d's section (below the notes marker, rewritten in place).
const CASE_D_BEGIN: &str = "<!-- case d: begin -->";
const CASE_D_END: &str = "<!-- case d: end -->";

/// Everything after this line in BENCHMARKS.md is kept as written by hand.
const NOTES_MARKER: &str = "<!-- notes: kept by `cargo xtask bench` -->";

/// The target directory cargo uses (`CARGO_TARGET_DIR` or `target/`).
fn target_dir(root: &Path) -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(dir) if !dir.is_empty() => {
            let dir = PathBuf::from(dir);
            if dir.is_absolute() {
                dir
            } else {
                root.join(dir)
            }
        }
        _ => root.join("target"),
    }
}

fn bench_train(report_only: bool) -> Result<ExitCode> {
    let root = root();
    let section = case_c::run(&root, &target_dir(&root), report_only)?;
    let path = root.join("BENCHMARKS.md");
    let text = std::fs::read_to_string(&path).unwrap_or_default();
    let text = if text.contains(NOTES_MARKER) {
        text
    } else {
        format!("{}\n{NOTES_MARKER}\n", text.trim_end())
    };
    std::fs::write(&path, case_c::write(&text, &section))
        .with_context(|| format!("cannot write {}", path.display()))?;
    println!("wrote case c into BENCHMARKS.md\n{section}");
    Ok(ExitCode::SUCCESS)
}

/// Every case: the criterion table (cases a, b), case d's robots, then
/// case c's scaling section; one command reproduces all of BENCHMARKS.md.
fn bench_all(report_only: bool) -> Result<ExitCode> {
    let root = root();
    let code = bench::bench(&root, !report_only)?;
    if code != ExitCode::SUCCESS {
        return Ok(code);
    }
    if !report_only {
        bench_case_urdf::run(&root)?;
    }
    let section = format!(
        "{CASE_D_BEGIN}\n{}\n{CASE_D_END}\n",
        bench_case_urdf::section(&root, &target_dir(&root))?.trim_end()
    );
    let path = root.join("BENCHMARKS.md");
    let text = std::fs::read_to_string(&path).unwrap_or_default();
    let text = match (text.find(CASE_D_BEGIN), text.find(CASE_D_END)) {
        (Some(a), Some(b)) if b > a => format!(
            "{}{}{}",
            &text[..a],
            section.trim_end(),
            &text[b + CASE_D_END.len()..]
        ),
        _ => format!("{}\n\n{section}", text.trim_end()),
    };
    std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
    bench_train(report_only)
}

/// The first line of a command's output, or "unknown".
pub(crate) fn command_line(program: &str, args: &[&str]) -> String {
    std::process::Command::new(program)
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| {
            String::from_utf8_lossy(&o.stdout)
                .lines()
                .next()
                .map(str::to_string)
        })
        .unwrap_or_else(|| "unknown".into())
}

/// Cores, CPU model and memory from the OS (Linux /proc; "unknown" elsewhere).
pub(crate) fn machine() -> String {
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    let field = |file: &str, key: &str| -> Option<String> {
        std::fs::read_to_string(file).ok().and_then(|t| {
            t.lines()
                .find(|l| l.starts_with(key))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
    };
    let cpu = field("/proc/cpuinfo", "model name").unwrap_or_else(|| "unknown CPU".into());
    let mem = field("/proc/meminfo", "MemTotal")
        .and_then(|v| v.split_whitespace().next()?.parse::<f64>().ok())
        .map_or_else(
            || "unknown memory".into(),
            |kib| format!("{:.1} GiB", kib / 1024.0 / 1024.0),
        );
    format!("{cores} cores (nproc), {cpu}, {mem}")
}
