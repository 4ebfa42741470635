//! Runs a scenario of a ferrovia model: initial state (static equilibrium
//! plus the scenario's values), time integration, a CSV time series written
//! as it goes, a JSON summary and PNG plots.
//!
//! A run that stops midway (NaN, singular M, Ctrl-C, any error) keeps its
//! CSV flushed and writes a summary saying where and why it stopped.

pub mod lock;
pub mod plot;
mod problem;
pub mod record;
pub mod stat_plots;
pub mod statistics;
mod summary;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use ferrovia_eom::{EquilibriumOptions, System};
use ferrovia_model::Model;
use ferrovia_model::scenario::{IntegratorKind, Scenario};
use ferrovia_sim::{Dopri5, Dopri5Settings, Integrator, Rk4, Ros2, Ros2Sparse, Zhai};

pub use problem::{Backend, EomProblem};
pub use summary::{End, EndReason, Family, RunSummary};

use record::{Channels, Recorder};

/// Why a run could not start or write its outputs.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("CSV output: {0}")]
    Csv(String),
    #[error("plot: {0}")]
    Plot(String),
    #[error(transparent)]
    Eom(#[from] ferrovia_eom::EomError),
    #[error("{0}")]
    Setup(String),
    /// The output folder is used by another run (see [`lock`]).
    #[error("{0}")]
    Busy(String),
    /// The run would exceed a budget ([`MAX_OUTPUT_ROWS`], [`MAX_RECORDED_VALUES`],
    /// [`MAX_STEPS`]); refused before anything is computed or written.
    #[error("{0}")]
    Budget(String),
}

impl RunError {
    pub(crate) fn io(path: &Path, source: std::io::Error) -> RunError {
        RunError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// The scenario's `statistics:` block evaluated on the recorded rows.
fn window_statistics(
    st: &ferrovia_model::scenario::Statistics,
    rec: &Recorder,
) -> statistics::StatisticsReport {
    let request = statistics::StatisticsRequest {
        window: st.window,
        channels: st.channels.clone(),
        spectra: st.spectra.clone(),
        lines: st.lines.clone(),
        tolerance: st.tolerance,
        sums: st.sums.clone(),
    };
    let times: Vec<f64> = rec.rows.iter().map(|r| r[0]).collect();
    statistics::summarise(&request, &rec.channels.names, &times, |k| {
        rec.rows.iter().map(|r| r[k]).collect()
    })
}

/// Choices a user makes on the command line over the scenario's.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    pub out_dir: PathBuf,
    pub integrator: Option<IntegratorKind>,
    pub dt: Option<f64>,
    pub t_end: Option<f64>,
    /// Draw a progress bar (on a terminal).
    pub progress: bool,
    /// Write PNG plots.
    pub plots: bool,
    /// Set to true (e.g. by a Ctrl-C handler) to stop the run cleanly.
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Sparse M and LU (Some(true)), dense (Some(false)), or chosen by size
    /// (None: sparse above [`SPARSE_ABOVE`] coordinates).
    pub sparse: Option<bool>,
    /// Interpreted or compiled M and F (see [`Backend`]).
    pub backend: Backend,
}

/// Models with more coordinates than this run on the sparse path by default:
/// a dense LU costs n^3/3 per evaluation and n^2 memory, the sparse one (M
/// is block diagonal per vehicle) grows linearly.
pub const SPARSE_ABOVE: usize = 64;

/// Most output rows of one run: t_end / output_every + 1 (1 000 000). The
/// bundled scenarios plan 40 000 at most; `output_every: 1.0e-300` planned
/// without end. Every row is written to the CSV and kept in memory for the
/// summary and plots.
pub const MAX_OUTPUT_ROWS: usize = 1_000_000;

/// Most recorded values of one run, rows times channels (250 000 000, 2 GB
/// of f64 in memory). A long train records only what its scenario's
/// `record:` list names.
pub const MAX_RECORDED_VALUES: usize = 250_000_000;

/// Most steps of a fixed-step integrator in one run: t_end / dt
/// (1 000 000 000, hours of computing even for the wagon).
pub const MAX_STEPS: usize = 1_000_000_000;

/// Checks a run's numbers before it starts: positive finite times and the
/// budgets on output rows and steps (numbers shown short: `1e-300`, not 300 digits). Called by [`run`]; `ferrovia simulate`
/// reports its message.
pub fn check_budget(
    kind: IntegratorKind,
    dt: f64,
    t_end: f64,
    output_every: f64,
) -> Result<usize, RunError> {
    for (what, v) in [("dt", dt), ("t_end", t_end), ("output_every", output_every)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(RunError::Budget(format!(
                "the scenario's `{what}` is {v}: it must be a positive, finite number of seconds"
            )));
        }
    }
    let rows = t_end / output_every + 1.0;
    if rows > MAX_OUTPUT_ROWS as f64 {
        return Err(RunError::Budget(format!(
            "t_end = {t_end:?} s with output_every = {output_every:?} s asks for {rows:.3e} output rows, \
             more than the limit of {MAX_OUTPUT_ROWS} (MAX_OUTPUT_ROWS): \
             raise `output_every` or shorten the run (`--t-end`)"
        )));
    }
    let steps = t_end / dt;
    if kind != IntegratorKind::Dopri5 && steps > MAX_STEPS as f64 {
        return Err(RunError::Budget(format!(
            "t_end = {t_end:?} s with dt = {dt:?} s asks for {steps:.3e} steps, more than the limit of \
             {MAX_STEPS} (MAX_STEPS): raise `dt` (`--dt`) or shorten the run (`--t-end`)"
        )));
    }
    Ok(rows as usize)
}

/// Writes `text` to `path` through a temporary file in the same folder and a
/// rename, so that `path` holds either its old or its new content, never a
/// part (a second Ctrl-C while plots were drawn lost summary.json).
pub fn write_atomically(path: &Path, text: &str) -> Result<(), RunError> {
    let name = path
        .file_name()
        .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    std::fs::write(&tmp, text).map_err(|e| RunError::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        RunError::io(path, e)
    })
}

fn integrator_for(kind: IntegratorKind, n: usize, dt: f64, sc: &Scenario) -> Box<dyn Integrator> {
    match kind {
        IntegratorKind::Rk4 => Box::new(Rk4::new(n, dt)),
        IntegratorKind::Zhai => Box::new(Zhai::new(n, dt)),
        IntegratorKind::Dopri5 => {
            let settings = Dopri5Settings {
                rtol: vec![sc.rtol],
                atol: vec![sc.atol],
                h0: dt,
                ..Dopri5Settings::default()
            };
            Box::new(Dopri5::new(n, settings))
        }
        IntegratorKind::Implicit => Box::new(Ros2::new(n, dt)),
        IntegratorKind::ImplicitSparse => Box::new(Ros2Sparse::new(n, dt)),
    }
}

fn kind_name(k: IntegratorKind) -> &'static str {
    match k {
        IntegratorKind::Rk4 => "rk4",
        IntegratorKind::Dopri5 => "dopri5",
        IntegratorKind::Zhai => "zhai",
        IntegratorKind::Implicit => "implicit",
        IntegratorKind::ImplicitSparse => "implicit_sparse",
    }
}

/// Initial state: static equilibrium (if asked) at t = 0 with the scenario's
/// coordinates held at their values, then the scenario's velocities.
pub fn initial_state(system: &System, sc: &Scenario) -> Result<(Vec<f64>, Vec<f64>), RunError> {
    let n = system.n();
    let mut q = vec![0.0; n];
    for &(i, v) in &sc.q0 {
        q[i] = v;
    }
    if sc.equilibrium {
        // The coordinates the scenario gives are held (the wagon's x); the
        // method is chosen by the model: the QP if it has stops or slack
        // couplers, Newton otherwise.
        let held: Vec<usize> = sc.q0.iter().map(|&(i, _)| i).collect();
        q = system
            .equilibrium_holding(0.0, &q, &held, EquilibriumOptions::default())?
            .q;
    }
    let mut qd = vec![0.0; n];
    for &(i, v) in &sc.qd0 {
        qd[i] = v;
    }
    Ok((q, qd))
}

/// Runs `sc` on `model`; outputs go to `opts.out_dir`.
///
/// The run's numbers are checked first ([`check_budget`]); the output folder
/// is then locked for the run ([`lock`]): a folder in use by another run is
/// refused. The summary is written before the plots and again after them,
/// each time atomically ([`write_atomically`]).
pub fn run(model: &Model, sc: &Scenario, opts: &RunOptions) -> Result<RunSummary, RunError> {
    run_recorded(model, sc, opts).map(|(summary, _)| summary)
}

/// The time series of a run as recorded, at full precision (the CSV keeps
/// 11 significant digits): for callers that post-process in memory (the
/// Python package) instead of reading `timeseries.csv` back.
#[derive(Debug, Clone, Default)]
pub struct Timeseries {
    /// The channels, the CSV's header.
    pub names: Vec<String>,
    /// One row per output time, a value per channel.
    pub rows: Vec<Vec<f64>>,
}

/// [`run`], also returning the recorded time series.
pub fn run_recorded(
    model: &Model,
    sc: &Scenario,
    opts: &RunOptions,
) -> Result<(RunSummary, Timeseries), RunError> {
    let kind = opts.integrator.unwrap_or(sc.integrator);
    let dt = opts.dt.unwrap_or(sc.dt);
    let t_end = opts.t_end.unwrap_or(sc.t_end);
    let rows = check_budget(kind, dt, t_end, sc.output_every)?;
    std::fs::create_dir_all(&opts.out_dir).map_err(|e| RunError::io(&opts.out_dir, e))?;
    let lock = lock::OutputLock::acquire(&opts.out_dir)?;
    let system = System::new(model)?;
    let n = system.n();
    let sparse = opts.sparse.unwrap_or(n > SPARSE_ABOVE);
    let csv_path = opts.out_dir.join("timeseries.csv");
    // The standstill coordinate is always recorded: the stop distance needs it.
    let always: Vec<String> = sc
        .standstill
        .map(|(i, _)| {
            let c = &system.coordinates()[i];
            vec![c.clone(), format!("{c}'")]
        })
        .unwrap_or_default();
    // A statistics block's channels (and the summands of its sums) are
    // recorded even when `record` does not list them.
    let statistics_channels = || {
        sc.statistics.iter().flat_map(|st| {
            st.channels
                .iter()
                .chain(&st.spectra)
                .chain(st.sums.iter().flat_map(|s| &s.channels))
        })
    };
    let mut patterns = sc.record.clone();
    if !patterns.is_empty() {
        patterns.extend(statistics_channels().cloned());
    }
    let accelerations = patterns.iter().any(|p| p.ends_with("''"))
        || statistics_channels().any(|p| p.ends_with("''"));
    let channels = Channels::selected_with(&system, &patterns, &always, accelerations);
    let values = rows.saturating_mul(channels.names.len());
    if values > MAX_RECORDED_VALUES {
        return Err(RunError::Budget(format!(
            "{rows} output rows of {} channels are {values} values, more than the limit of \
             {MAX_RECORDED_VALUES} (MAX_RECORDED_VALUES): record fewer channels (the scenario's \
             `record:` list), raise `output_every` or shorten the run (`--t-end`)",
            channels.names.len()
        )));
    }
    let mut rec = Recorder::create(&csv_path, channels)?;
    let mut summary = RunSummary::new(model, sc, kind_name(kind), dt, &csv_path);
    summary.sparse = sparse;
    summary.notes.extend(lock.note.clone());
    let started = Instant::now();

    let (q0, qd0) = initial_state(&system, sc)?;
    let mut problem = match choose_backend(&system, sparse, opts.backend)? {
        Ok(compiled) => {
            summary.backend = "compiled";
            summary.compile_time_s = compiled.compile_time_s();
            compiled
        }
        Err(why) => {
            if let Some(why) = why {
                summary.notes.push(format!("interpreted back end: {why}"));
            }
            if sparse {
                EomProblem::sparse(&system)
            } else {
                EomProblem::new(&system)
            }
        }
    };
    let problem = &mut problem;
    let mut integ = integrator_for(kind, n, dt, sc);
    let mut out_ws = if sparse {
        system.sparse_workspace()
    } else {
        system.workspace()
    };
    let mut q = vec![0.0; n];
    let mut qd = vec![0.0; n];
    let bar = if opts.progress {
        let pb = indicatif::ProgressBar::new((t_end * 1000.0) as u64);
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} simulated {msg} [{bar:40}] {percent}% ({elapsed} elapsed)",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(pb)
    } else {
        None
    };

    let end = (|| -> End {
        if let Err(e) = integ.init(problem, 0.0, &q0, &qd0, t_end) {
            return End::error(0.0, e.to_string());
        }
        if let Err(e) = sample(&system, &mut out_ws, &mut rec, 0.0, &q0, &qd0, sparse) {
            return End::error(0.0, e);
        }
        let mut next_out = sc.output_every;
        let mut above = sc.standstill.is_some_and(|(i, v)| qd0[i].abs() > v);
        let mut prev_speed = sc.standstill.map_or(0.0, |(i, _)| qd0[i].abs());
        let mut prev_t = 0.0;
        loop {
            if opts
                .interrupt
                .as_ref()
                .is_some_and(|f| f.load(Ordering::Relaxed))
            {
                return End {
                    reason: EndReason::Interrupted,
                    t: integ.t(),
                    message: "interrupted (Ctrl-C or a termination signal)".into(),
                };
            }
            if integ.t() >= t_end - 1e-12 {
                return End {
                    reason: EndReason::EndTime,
                    t: integ.t(),
                    message: format!("reached t_end = {t_end} s"),
                };
            }
            if let Err(e) = integ.step(problem) {
                let msg = e.to_string();
                let reason = if msg.contains("singular") {
                    EndReason::Singular
                } else if msg.contains("not finite") {
                    EndReason::NonFinite
                } else {
                    EndReason::Error
                };
                return End {
                    reason,
                    t: integ.t(),
                    message: msg,
                };
            }
            while next_out <= integ.t() + 1e-12 {
                integ.interpolate(next_out, &mut q, &mut qd);
                if q.iter().chain(&qd).any(|x| !x.is_finite()) {
                    return End {
                        reason: EndReason::NonFinite,
                        t: next_out,
                        message: "the state is not finite".into(),
                    };
                }
                if let Err(e) = sample(&system, &mut out_ws, &mut rec, next_out, &q, &qd, sparse) {
                    let reason = if e.contains("singular") {
                        EndReason::Singular
                    } else {
                        EndReason::Error
                    };
                    return End {
                        reason,
                        t: next_out,
                        message: e,
                    };
                }
                if let Some(pb) = &bar {
                    pb.set_position((next_out * 1000.0) as u64);
                    pb.set_message(format!("{next_out:.2} s"));
                }
                if let Some((i, v)) = sc.standstill {
                    let speed = qd[i].abs();
                    if speed > v {
                        above = true;
                    } else if above {
                        // Interpolate the crossing of the threshold between samples.
                        let f = if prev_speed > speed {
                            (prev_speed - v) / (prev_speed - speed)
                        } else {
                            1.0
                        };
                        let t_stop = prev_t + f * (next_out - prev_t);
                        return End {
                            reason: EndReason::Standstill,
                            t: t_stop,
                            message: format!(
                                "standstill: |{}'| < {v} at t = {t_stop:.3} s",
                                system.coordinates()[i]
                            ),
                        };
                    }
                    prev_speed = speed;
                }
                prev_t = next_out;
                next_out += sc.output_every;
            }
        }
    })();
    if let Some(pb) = &bar {
        pb.finish_and_clear();
    }
    let flushed = rec.flush();
    let stats = integ.stats();
    summary.finish(
        &system,
        &rec,
        end,
        stats.steps,
        stats.evaluations,
        started.elapsed().as_secs_f64(),
    );
    if let Some(st) = &sc.statistics {
        summary.statistics = Some(window_statistics(st, &rec));
    }
    // The summary first: a second Ctrl-C while the plots are drawn ends the
    // process, and the summary must survive it.
    let summary_path = opts.out_dir.join("summary.json");
    summary.outputs.summary = summary_path.display().to_string();
    let write_summary = |summary: &RunSummary| -> Result<(), RunError> {
        let text =
            serde_json::to_string_pretty(summary).map_err(|e| RunError::Setup(e.to_string()))?;
        write_atomically(&summary_path, &(text + "\n"))
    };
    write_summary(&summary)?;
    if opts.plots {
        match summary::plots(&opts.out_dir, &rec) {
            Ok(files) => summary.outputs.plots = files,
            Err(e) => summary.notes.push(format!("plots not written: {e}")),
        }
        match summary::family_plots(&opts.out_dir, &rec, &summary.families) {
            Ok(files) => summary.outputs.plots.extend(files),
            Err(e) => summary.notes.push(format!("family plots not written: {e}")),
        }
        if let Some(st) = &sc.statistics {
            match stat_plots::plots(&opts.out_dir, &rec, st, &sc.plots) {
                Ok(files) => summary.outputs.plots.extend(files),
                Err(e) => summary
                    .notes
                    .push(format!("statistics plots not written: {e}")),
            }
        }
        write_summary(&summary)?;
    }
    flushed?;
    drop(lock);
    let series = Timeseries {
        names: rec.channels.names,
        rows: rec.rows,
    };
    Ok((summary, series))
}

/// The compiled problem (Ok(Ok)), or no problem and the reason when
/// `Auto` could not compile (Ok(Err(Some)): the caller takes the
/// interpreted one); an error when `Compiled` was asked for and cannot be had.
fn choose_backend<'a>(
    system: &'a System,
    sparse: bool,
    backend: Backend,
) -> Result<Result<EomProblem<'a>, Option<String>>, RunError> {
    let native = if backend == Backend::Interpreted {
        return Ok(Err(None));
    } else if sparse {
        EomProblem::compiled_sparse(system)
    } else {
        EomProblem::compiled(system)
    };
    match (native, backend) {
        (Ok(p), _) => Ok(Ok(p)),
        (Err(why), Backend::Compiled) => Err(RunError::Setup(format!("--backend compiled: {why}"))),
        (Err(why), _) => Ok(Err(Some(why))),
    }
}

/// Evaluates at an output state (element forces need the solved q'') and records it.
fn sample(
    system: &System,
    ws: &mut ferrovia_eom::Workspace,
    rec: &mut Recorder,
    t: f64,
    q: &[f64],
    qd: &[f64],
    sparse: bool,
) -> Result<(), String> {
    if sparse {
        system
            .evaluate_sparse(ws, t, q, qd)
            .and_then(|()| system.solve_sparse(ws))
    } else {
        system.accelerations(ws, t, q, qd)
    }
    .map_err(|e| e.to_string())?;
    rec.record(system, ws, t, q, qd).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::{Backend, RunError, choose_backend};

    /// A tree model (URDF) cannot be traced: `Auto` falls back to the
    /// interpreter and says why, `Compiled` is an error that says why,
    /// `Interpreted` asks nothing.
    #[test]
    fn the_back_end_choice_for_a_model_that_cannot_be_traced() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../tests/urdf/double_pendulum_simple.urdf");
        let (model, _) = ferrovia_urdf::load_model(&path, &[])
            .map_err(|r| r.render())
            .expect("URDF loads");
        let system = ferrovia_eom::System::new(&model).expect("system");
        for sparse in [false, true] {
            match choose_backend(&system, sparse, Backend::Auto) {
                Ok(Err(Some(why))) => assert!(why.contains("cannot be traced"), "{why}"),
                other => panic!("Auto: {other:?}"),
            }
            match choose_backend(&system, sparse, Backend::Compiled) {
                Err(RunError::Setup(why)) => {
                    assert!(
                        why.contains("--backend compiled") && why.contains("traced"),
                        "{why}"
                    )
                }
                other => panic!("Compiled: {other:?}"),
            }
            assert!(matches!(
                choose_backend(&system, sparse, Backend::Interpreted),
                Ok(Err(None))
            ));
        }
    }
}
