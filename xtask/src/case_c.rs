//! Benchmark case c: the freight train of N wagons, sparse, N = 1 .. 1000.
//!
//! [`run`] runs `cargo bench -p ferrovia-eom --bench train` (interpreted)
//! and `cargo bench -p ferrovia-codegen --bench train_compiled` (compiled)
//! [`RUNS`] times (unless `report_only`), reads criterion's medians after
//! each run and the
//! bench's `memory.json`, fits log-log exponents (time and memory against
//! N) and returns the BENCHMARKS.md section; [`write`] puts it between its
//! markers.
//!
//! Why several runs: on the shared 2-core machine one run's exponent moved
//! by +-0.07 from run to run (other guests' memory traffic changes the cost
//! of the model sizes that do not fit in L2, minute by minute). Each time is
//! the fastest of the runs' medians, the least disturbed estimate of what
//! the code costs, and the section lists every run's exponent as well.

use std::path::Path;

use anyhow::{Context, Result, bail};

const GROUP: &str = "train_case_c";
pub const COMMAND: &str = "cargo bench -p ferrovia-eom --bench train -- --noplot";
pub const COMMAND_COMPILED: &str =
    "cargo bench -p ferrovia-codegen --bench train_compiled -- --noplot";
const SIZES: [usize; 4] = [1, 10, 100, 1000];
/// Runs of the bench per report (see the module documentation).
pub const RUNS: usize = 3;
pub const BEGIN: &str = "<!-- case c: written by `cargo xtask bench-train` -->";
pub const END: &str = "<!-- end of case c -->";

/// Slope of the least-squares line through (ln x, ln y).
pub fn loglog_slope(x: &[f64], y: &[f64]) -> f64 {
    let (lx, ly): (Vec<f64>, Vec<f64>) = x.iter().zip(y).map(|(a, b)| (a.ln(), b.ln())).unzip();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx).powi(2)).sum();
    sxy / sxx
}

/// Runs (or reads) the bench and returns the BENCHMARKS.md section.
pub fn run(root: &Path, target: &Path, report_only: bool) -> Result<String> {
    let dir = target.join("criterion").join(GROUP);
    // Per run, the medians of evaluate_sparse and solve_sparse for each N.
    let mut runs: Vec<Run> = Vec::new();
    for k in 0..if report_only { 1 } else { RUNS } {
        if !report_only {
            for command in [COMMAND, COMMAND_COMPILED] {
                eprintln!("case c: run {} of {RUNS}: {command}", k + 1);
                let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
                let status = std::process::Command::new(cargo)
                    .current_dir(root)
                    .args(command.split_whitespace().skip(1))
                    .status()
                    .context("cannot run cargo bench")?;
                if !status.success() {
                    bail!("cargo bench failed: {status}");
                }
            }
        }
        let (mut ev, mut so, mut co) = (Vec::new(), Vec::new(), Vec::new());
        for nw in SIZES {
            ev.push(median(&dir, "evaluate_sparse", nw)?);
            so.push(median(&dir, "solve_sparse", nw)?);
            co.push(median(&dir, "evaluate_compiled", nw)?);
        }
        runs.push(Run {
            evaluate: ev,
            solve: so,
            compiled: co,
        });
    }
    let mem_path = dir.join("memory.json");
    let mem: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(&mem_path)
            .with_context(|| format!("cannot read {}", mem_path.display()))?,
    )
    .with_context(|| format!("cannot parse {}", mem_path.display()))?;
    let field = |nw: usize, key: &str| -> Result<f64> {
        mem.as_array()
            .and_then(|rows| {
                rows.iter()
                    .find(|r| r["n_wagons"].as_u64() == Some(nw as u64))
            })
            .and_then(|r| r[key].as_f64())
            .with_context(|| format!("no {key} for N = {nw} in {}", mem_path.display()))
    };
    let mut rows = Vec::new();
    let (mut ev, mut so, mut co, mut bytes, mut nnz) = (vec![], vec![], vec![], vec![], vec![]);
    let fastest = |k: usize, pick: fn(&Run) -> &Vec<f64>| {
        runs.iter()
            .map(|r| pick(r)[k])
            .fold(f64::INFINITY, f64::min)
    };
    for (k, nw) in SIZES.into_iter().enumerate() {
        let (e, s) = (fastest(k, |r| &r.evaluate), fastest(k, |r| &r.solve));
        let c = fastest(k, |r| &r.compiled);
        let b = field(nw, "system_bytes")? + field(nw, "workspace_bytes")?;
        let z = field(nw, "nnz")?;
        rows.push(format!(
            "| {nw} | {} | {z:.0} | {} | {} | {} | {} | {:.1} |",
            field(nw, "n")?,
            crate::bench::format_ns(e),
            crate::bench::format_ns(c),
            crate::bench::format_ns(s),
            format_bytes(b),
            b / nw as f64 / 1024.0
        ));
        ev.push(e);
        so.push(s);
        co.push(c);
        bytes.push(b);
        nnz.push(z);
    }
    let n: Vec<f64> = SIZES.iter().map(|&s| s as f64).collect();
    // Exponents over all four sizes, and over N >= 10 where fixed costs
    // (one model, one gravity element, workspace headers) no longer dominate.
    let fit = |y: &[f64]| (loglog_slope(&n, y), loglog_slope(&n[1..], &y[1..]));
    let (e_all, e_big) = fit(&ev);
    let (s_all, s_big) = fit(&so);
    let (c_all, c_big) = fit(&co);
    let (b_all, b_big) = fit(&bytes);
    let (z_all, z_big) = fit(&nnz);
    let per_run = |pick: fn(&Run) -> &Vec<f64>| {
        runs.iter()
            .map(|r| {
                let (a, b) = fit(pick(r));
                format!("{a:.3} / {b:.3}")
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let (per_run, per_run_compiled) = (per_run(|r| &r.evaluate), per_run(|r| &r.compiled));
    let linear = [e_big, c_big, s_big, b_big, z_big]
        .iter()
        .all(|k| (k - 1.0).abs() <= 0.1);
    Ok(format!(
        "{BEGIN}\n\
         ## Case c: freight train of N wagons, sparse (linear in N)\n\n\
         `models/freight-train.yaml --set n_wagons=N` (7 N coordinates, couplers \
         between wagons) at a braking state with engaged couplers \
         (`crates/ferrovia-eom/benches/train.rs`). `evaluate_sparse`: M in CSR on the \
         pattern built once in `System::new`, and F, by the interpreter; \
         `evaluate_compiled`: the same M and F from the trace compiled with \
         `jit::compile_sparse` (the default back end of `ferrovia simulate`; equal \
         wagons share one function; compilation not timed; \
         `crates/ferrovia-codegen/benches/train_compiled.rs`). `solve_sparse`: M is block diagonal \
         per wagon, so a pivoted LU per 7 x 7 block (blocks found once in \
         `System::new`; models with larger blocks take faer's sparse LU on the symbolic \
         factorisation built once), solve, residual check. \
         Memory: live bytes of `System` + `System::sparse_workspace()` after a \
         warm-up solve (counting allocator). Times: the fastest of {} runs' \
         criterion medians (see below).\n\n\
         | N | n | nnz(M) | evaluate_sparse | evaluate_compiled | solve_sparse | System + Workspace | KiB per wagon |\n\
         |---|---|---|---|---|---|---|---|\n\
         {}\n\n\
         Fitted log-log exponents (1 = linear), N = 1..1000 / N = 10..1000:\n\n\
         | quantity | exponent N = 1..1000 | exponent N = 10..1000 |\n\
         |---|---|---|\n\
         | time per evaluate_sparse | {e_all:.3} | {e_big:.3} |\n\
         | time per evaluate_compiled | {c_all:.3} | {c_big:.3} |\n\
         | time per solve_sparse | {s_all:.3} | {s_big:.3} |\n\
         | memory (System + Workspace) | {b_all:.3} | {b_big:.3} |\n\
         | nnz(M) | {z_all:.3} | {z_big:.3} |\n\n\
         Exponents in each run (N = 1..1000 / N = 10..1000): evaluate_sparse \
         {per_run}; evaluate_compiled {per_run_compiled}.\n\n\
         Linear scaling (every exponent for N >= 10 within 1 +- 0.1): {}. No allocation \
         per `evaluate_sparse` / `solve_sparse` after warm-up is asserted by \
         `crates/ferrovia-eom/tests/train_sparse.rs`.\n\n\
         How to reproduce: `cargo xtask bench-train` (runs `{COMMAND}` and \
         `{COMMAND_COMPILED}` {RUNS} times, honours \
         `CARGO_TARGET_DIR`, rewrites this section only).\n\
         {END}\n",
        runs.len(),
        rows.join("\n"),
        if linear { "met" } else { "not met" },
    ))
}

/// One run's criterion medians (ns), one per size of [`SIZES`].
struct Run {
    evaluate: Vec<f64>,
    solve: Vec<f64>,
    compiled: Vec<f64>,
}

/// Criterion's median (ns) of `id` at `nw` wagons in the last run.
fn median(dir: &Path, id: &str, nw: usize) -> Result<f64> {
    let path = dir
        .join(id)
        .join(nw.to_string())
        .join("new")
        .join("estimates.json");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    let json: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("cannot parse {}", path.display()))?;
    json["median"]["point_estimate"]
        .as_f64()
        .with_context(|| format!("no median in {}", path.display()))
}

fn format_bytes(b: f64) -> String {
    if b >= 1024.0 * 1024.0 {
        format!("{:.2} MiB", b / 1024.0 / 1024.0)
    } else {
        format!("{:.1} KiB", b / 1024.0)
    }
}

/// Replaces the section between [`BEGIN`] and [`END`] in `text`, or appends it.
pub fn write(text: &str, section: &str) -> String {
    match (text.find(BEGIN), text.find(END)) {
        (Some(a), Some(b)) if b > a => {
            format!(
                "{}{}{}",
                &text[..a],
                section.trim_end(),
                &text[b + END.len()..]
            )
        }
        _ => format!("{}\n{}", text.trim_end(), "\n".to_string() + section),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slope_of_a_power_law() {
        let x = [1.0, 10.0, 100.0, 1000.0];
        let y: Vec<f64> = x.iter().map(|v: &f64| 3.0 * v.powf(1.25)).collect();
        assert!((loglog_slope(&x, &y) - 1.25).abs() < 1e-12);
    }

    #[test]
    fn section_is_replaced_in_place() {
        let old = format!("head\n{BEGIN}\nold\n{END}\ntail\n");
        let new = write(&old, &format!("{BEGIN}\nnew\n{END}\n"));
        assert_eq!(new, format!("head\n{BEGIN}\nnew\n{END}\ntail\n"));
        let appended = write("head\n", &format!("{BEGIN}\nx\n{END}\n"));
        assert!(appended.starts_with("head\n\n") && appended.contains("x\n"));
    }
}
