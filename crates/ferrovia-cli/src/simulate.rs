//! `ferrovia simulate`: runs a scenario of a model and writes its outputs.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result};
use clap::{Args, ValueEnum};
use ferrovia::model::scenario::{IntegratorKind, ScenarioSpec};
use ferrovia::run::{Backend, EndReason, RunOptions};

use crate::args::SetArgs;
use crate::style::Style;

pub const AFTER_HELP: &str = concat!(
    "\
Without --scenario the model's default scenario runs (the one marked
`default: true`, or its only one). A model that declares no scenarios (a
converted URDF) runs its free motion from the zero state under gravity with
dopri5 when --t-end is given. Outputs in DIR (default out/MODEL-SCENARIO):
  timeseries.csv  time, every coordinate and velocity, every element's forces
  summary.json    end reason and time, stop distance and time, extremes, ...
  *.png           plots (brake forces with the block force, speed, normal forces,
                  slip; per element family such as coupler{i}: a few members
                  over time and the extremes along the family)
A scenario's `record:` list limits the recorded channels (long trains).
The CSV is flushed as the run goes: Ctrl-C, SIGTERM or an error midway leaves
a valid file and a summary saying where and why the run stopped. One run at a
time per output folder: DIR/.ferrovia.lock holds it (a stale lock of a process
that no longer runs is replaced).

Examples:
  ferrovia simulate models/two-axle-wagon.yaml
  ferrovia simulate models/two-axle-wagon.yaml --set unevenness_scale=0 --out out/even
  ferrovia simulate models/two-axle-wagon.yaml --scenario stop-braking-dip --integrator dopri5
  ferrovia simulate models/freight-train.yaml --set n_wagons=1000 --t-end 2

",
    exit_codes!()
);

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Method {
    /// Classic Runge-Kutta, 4th order, fixed step (seed eqs. 20-21)
    Rk4,
    /// Dormand-Prince 5(4), adaptive, dense output
    Dopri5,
    /// Zhai's explicit two-step method (psi = phi = 0.5)
    Zhai,
    /// Linearly implicit Rosenbrock ROS2 (L-stable), for stiff models
    Implicit,
    /// ROS2 on M q'' = F with sparse coloured Jacobians and sparse LU, for large stiff models
    #[value(name = "implicit-sparse", alias = "implicit_sparse")]
    ImplicitSparse,
}

#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Model file (YAML)
    model: PathBuf,
    /// Scenario name (default: the model's default scenario)
    #[arg(long)]
    scenario: Option<String>,
    #[command(flatten)]
    set: SetArgs,
    /// Output directory
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Integrator (default: the scenario's)
    #[arg(long, value_enum)]
    integrator: Option<Method>,
    /// Step, s (initial step for dopri5; default: the scenario's)
    #[arg(long, value_name = "SECONDS")]
    dt: Option<f64>,
    /// End time, s (default: the scenario's)
    #[arg(long = "t-end", value_name = "SECONDS")]
    t_end: Option<f64>,
    /// Do not draw plots
    #[arg(long)]
    no_plots: bool,
    /// Linear algebra of M: sparse above 64 coordinates unless given
    #[arg(long, value_enum, value_name = "KIND")]
    matrix: Option<Matrix>,
    /// How M and F are evaluated while integrating
    #[arg(long, value_enum, default_value = "auto")]
    backend: BackendArg,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BackendArg {
    /// Compiled when the model can be traced (every model but URDF trees), interpreted otherwise
    Auto,
    /// The generic builder's interpreter: every model, dense or sparse
    Interpreted,
    /// The model's traced M and F compiled to native code at start-up (Cranelift)
    Compiled,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Matrix {
    /// Dense M, dense LU
    Dense,
    /// Sparse M (pattern built once), sparse LU reusing its symbolic factorization
    Sparse,
}

pub fn run(a: &SimulateArgs, style: Style) -> Result<ExitCode> {
    let interrupt = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupt.clone();
        // Ctrl-C, SIGTERM and SIGHUP (ctrlc's `termination` feature) stop
        // the run cleanly: CSV flushed, summary written. A second signal
        // while the first is handled ends the process; the summary is
        // written before the plots, so only plots can be lost then.
        let _ = ctrlc::set_handler(move || {
            if flag.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
        });
    }
    // Set-up (sampling an unevenness of many bands) honours it too.
    ferrovia::track::set_interrupt(interrupt.clone());
    let loaded = match ferrovia::load_file(&a.model) {
        Ok(l) => l,
        Err(report) => {
            eprint!("{}", style.report(&report));
            return Err(crate::Reported.into());
        }
    };
    // A model without scenarios (a converted URDF, a model under
    // development) runs its free motion from the zero state when given an
    // end time (issue 21.3); without one, the located error below says so.
    let mut loaded = loaded;
    if loaded.document.scenarios.is_empty()
        && a.scenario.is_none()
        && let Some(t_end) = a.t_end
    {
        loaded.document.scenarios.insert(
            ScenarioSpec::FREE_MOTION.to_string(),
            ScenarioSpec::free_motion(t_end),
        );
    }
    let (model, scenario, warnings) =
        match ferrovia::model::compile_scenario(&loaded, &a.set.values, a.scenario.as_deref()) {
            Ok(x) => x,
            Err(report) => {
                eprint!("{}", style.report(&report));
                return Err(crate::Reported.into());
            }
        };
    if !warnings.diagnostics.is_empty() {
        eprint!("{}", style.report(&warnings));
    }
    let mut model = model;
    if let Some(g) = a.set.gravity {
        model.gravity = g;
    }
    for (what, v) in [("--dt", a.dt), ("--t-end", a.t_end)] {
        if let Some(v) = v
            && !(v.is_finite() && v > 0.0)
        {
            anyhow::bail!("{what} must be a positive number of seconds, found {v}");
        }
    }
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(format!("{}-{}", model.name, scenario.name)));
    let opts = RunOptions {
        out_dir: out.clone(),
        integrator: a.integrator.map(|m| match m {
            Method::Rk4 => IntegratorKind::Rk4,
            Method::Dopri5 => IntegratorKind::Dopri5,
            Method::Zhai => IntegratorKind::Zhai,
            Method::Implicit => IntegratorKind::Implicit,
            Method::ImplicitSparse => IntegratorKind::ImplicitSparse,
        }),
        dt: a.dt,
        t_end: a.t_end,
        progress: std::io::IsTerminal::is_terminal(&std::io::stderr()),
        plots: !a.no_plots,
        interrupt: Some(interrupt),
        sparse: a.matrix.map(|m| m == Matrix::Sparse),
        backend: match a.backend {
            BackendArg::Auto => Backend::Auto,
            BackendArg::Interpreted => Backend::Interpreted,
            BackendArg::Compiled => Backend::Compiled,
        },
    };
    eprintln!(
        "simulating {} / {} -> {}",
        model.name,
        scenario.name,
        out.display()
    );
    let s = ferrovia::run::run(&model, &scenario, &opts)
        .with_context(|| format!("running scenario `{}`", scenario.name))?;
    let mut text = format!(
        "{}: {} at t = {:.3} s ({})\n",
        scenario.name,
        end_word(s.end.reason),
        s.end.t,
        s.end.message
    );
    if let (Some(d), Some(t)) = (s.stop_distance_m, s.stop_time_s) {
        text.push_str(&format!("  stop distance {d:.2} m, stop time {t:.2} s\n"));
    }
    if !s.max_abs_V.is_empty() {
        let max = s.max_abs_V.values().copied().fold(0.0, f64::max);
        text.push_str(&format!(
            "  max |V_ij| {:.3} kN; V_ij reverse sign: {}\n",
            max / 1e3,
            if s.V_reversed { "yes" } else { "no" }
        ));
    }
    if !s.min_N.is_empty() {
        let min = s.min_N.values().copied().fold(f64::INFINITY, f64::min);
        text.push_str(&format!(
            "  min N_i {:.2} kN{}\n",
            min / 1e3,
            if s.lift_off { " (lift-off)" } else { "" }
        ));
    }
    // Three significant digits: a 7000-coordinate train runs well below 0.1.
    let rtf = s.realtime_factor;
    let rtf = match rtf {
        r if r >= 100.0 => format!("{r:.0}"),
        r if r >= 10.0 => format!("{r:.1}"),
        r if r >= 1.0 => format!("{r:.2}"),
        r => format!("{r:.3}"),
    };
    text.push_str(&format!(
        "  {} steps ({} M and F), {rtf} simulated s per wall s\n  time series: {}\n  summary:     {}\n",
        s.steps, s.backend, s.outputs.timeseries, s.outputs.summary
    ));
    for (key, f) in &s.families {
        text.push_str(&format!(
            "  max |{key}| {:.4e} at i = {}, t = {:.2} s\n",
            f.max_abs, f.max_abs_member, f.max_abs_t
        ));
    }
    for p in &s.outputs.plots {
        text.push_str(&format!("  plot:        {p}\n"));
    }
    crate::emit(&text)?;
    Ok(match s.end.reason {
        EndReason::EndTime | EndReason::Standstill => ExitCode::SUCCESS,
        _ => ExitCode::FAILURE,
    })
}

fn end_word(r: EndReason) -> &'static str {
    match r {
        EndReason::EndTime => "reached the end time",
        EndReason::Standstill => "standstill",
        EndReason::Interrupted => "interrupted",
        EndReason::NonFinite => "stopped: state not finite",
        EndReason::Singular => "stopped: singular mass matrix",
        EndReason::Error => "stopped by an error",
    }
}
