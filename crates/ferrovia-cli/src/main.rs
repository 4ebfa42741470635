//! `ferrovia`: validate, inspect and assemble railway-vehicle models.
//!
//! Exit codes: 0 success, 1 failure (invalid model, state that does not fit
//! the model, singular mass matrix), 2 usage error (clap's default).
//! Results go to stdout, diagnostics to stderr.

/// The exit codes, for every command's `--help`.
macro_rules! exit_codes {
    () => {
        "Exit codes:
  0  success
  1  failure: an invalid model, a state that does not fit the model, a singular mass matrix
  2  usage error: a bad command line, e.g. `--set NAME=VALUE` without a number"
    };
}

mod args;
mod assemble;
mod codegen;
mod contact;
mod equilibrium;
mod format;
mod linear;
mod simulate;
mod style;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use ferrovia::Model;
use ferrovia::graph::Topology;

use crate::args::SetArgs;
use crate::style::Style;

const EXIT_CODES: &str = exit_codes!();

#[derive(Debug, Parser)]
#[command(
    name = "ferrovia",
    version,
    about = "Multibody dynamics of railway vehicles: validate, inspect, assemble and simulate models",
    after_help = format!("\
Examples:
  ferrovia validate models/two-axle-wagon.yaml
  ferrovia graph models/two-axle-wagon.yaml --format dot | dot -Tsvg > wagon.svg
  ferrovia assemble models/two-axle-wagon.yaml --t 5 --set zeta_amp=0.002 --format table
  ferrovia equilibrium models/two-axle-wagon.yaml --scenario stop-braking
  ferrovia simulate models/two-axle-wagon.yaml
  ferrovia codegen models/two-axle-wagon.yaml --set zeta_amp=0.002 -o wagon.rs

Results go to stdout, diagnostics to stderr (coloured on a terminal unless NO_COLOR is set).

{EXIT_CODES}")
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Check model files and report every problem with its location
    #[command(after_help = format!("\
Prints `MODEL: valid (N coordinates, B bodies, E elements, W warnings)` for each valid
file; warnings are shown but do not fail. A model is valid when it loads, its
parameters evaluate, it compiles into equations of motion, every body is
connected to ground by joints or force elements, and every scenario compiles
within the run budgets (a `record:` pattern that matches no channel is a
warning). Library users get the same checks from `ferrovia::validate`.

Examples:
  ferrovia validate models/*.yaml
  ferrovia validate models/two-axle-wagon.yaml --set zeta_amp=0.002

{EXIT_CODES}"))]
    Validate {
        /// Model files (YAML, or URDF by the `.urdf` extension)
        #[arg(required = true, value_name = "MODEL")]
        models: Vec<PathBuf>,
        #[command(flatten)]
        set: SetArgs,
    },
    /// Print the topology of a model: bodies, joints and force elements
    #[command(after_help = format!("\
Nodes are the ground and the bodies; edges are joints (a body -> the bodies owning
the coordinates its map uses, or ground) and force elements (between the bodies
they connect; gravity is no edge).

Examples:
  ferrovia graph models/two-axle-wagon.yaml
  ferrovia graph models/two-axle-wagon.yaml --format dot | dot -Tsvg > wagon.svg

{EXIT_CODES}"))]
    Graph {
        /// Model file (YAML, or URDF by the `.urdf` extension)
        model: PathBuf,
        /// Output format
        #[arg(long, value_enum, default_value_t = GraphFormat::Text)]
        format: GraphFormat,
        #[command(flatten)]
        set: SetArgs,
    },
    /// Assemble M(q, q', t) and F(q, q', t), solve M q'' = F, report element forces
    #[command(after_help = assemble::AFTER_HELP)]
    Assemble(assemble::AssembleArgs),
    /// Find the static equilibrium under gravity and preloads (Newton or QP)
    #[command(after_help = equilibrium::AFTER_HELP)]
    Equilibrium(equilibrium::EquilibriumArgs),
    /// Convert a URDF robot into an editable YAML model (the same M and F)
    #[command(after_help = format!("\
Bodies are the links, named after them; tree joints are the URDF joints, named
after them, with their coordinates in depth-first order from the root link
(children in file order). `cg` and `inertia` of tree bodies are in the link frame.
Visual and collision data are left out. Without -o the YAML goes to stdout.

Examples:
  ferrovia convert tests/urdf/ur5_robot.urdf -o ur5.yaml
  ferrovia assemble ur5.yaml --format table

{EXIT_CODES}"))]
    Convert {
        /// URDF file
        model: PathBuf,
        /// Where to write the YAML model (default: stdout)
        #[arg(short, long, value_name = "FILE")]
        output: Option<PathBuf>,
    },
    /// Write a model's M, F and element outputs as straight-line Rust
    #[command(after_help = codegen::AFTER_HELP)]
    Codegen(codegen::CodegenArgs),
    /// Run a scenario (e.g. stop braking): CSV time series, JSON summary, PNG plots
    #[command(after_help = simulate::AFTER_HELP)]
    Simulate(simulate::SimulateArgs),
    /// Rigid wheel-rail contact table of a wheelset from wheel and rail profiles
    #[command(after_help = contact::TABLE_AFTER_HELP)]
    ContactTable(contact::ContactTableArgs),
    /// Equivalent conicity (EN 15302) from profiles or a Delta_r table
    #[command(after_help = contact::CONICITY_AFTER_HELP)]
    Conicity(contact::ConicityArgs),
    /// Exact M, C, K and A = [[0, I], [-M^-1 K, -M^-1 C]] about a state
    Linearize(linear::LinearizeArgs),
    /// Eigenmodes about a state: frequencies, damping ratios, participation, plots
    Modes(linear::ModesArgs),
    /// Receptance between two coordinates of the linearised model
    Frf(linear::FrfArgs),
    /// Lowest parameter value (e.g. speed) where a mode becomes unstable: root locus and bisection
    CriticalSpeed(linear::CriticalArgs),
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum GraphFormat {
    /// A listing for a person
    Text,
    /// Graphviz DOT
    Dot,
}

/// An error whose diagnostics are already on stderr.
#[derive(Debug)]
struct Reported;

impl std::fmt::Display for Reported {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("reported")
    }
}

impl std::error::Error for Reported {}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let style = Style::for_stderr();
    let result = match cli.command {
        Command::Validate { models, set } => validate(&models, &set, style),
        Command::Graph { model, format, set } => graph(&model, format, &set, style),
        Command::Convert { model, output } => convert(&model, output.as_deref(), style),
        Command::Assemble(a) => assemble::run(&a, style),
        Command::Equilibrium(a) => equilibrium::run(&a, style),
        Command::Simulate(a) => simulate::run(&a, style),
        Command::Codegen(a) => codegen::run(&a, style),
        Command::ContactTable(a) => contact::run_table(&a),
        Command::Conicity(a) => contact::run_conicity(&a),
        Command::Linearize(a) => linear::run_linearize(&a, style),
        Command::Modes(a) => linear::run_modes(&a, style),
        Command::Frf(a) => linear::run_frf(&a, style),
        Command::CriticalSpeed(a) => linear::run_critical(&a, style),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            if e.downcast_ref::<Reported>().is_none() {
                eprintln!("{}: {e:#}", style.error("error"));
            }
            ExitCode::FAILURE
        }
    }
}

/// Writes to stdout; a closed pipe (`ferrovia graph MODEL | head`) is not an error.
pub(crate) fn emit(text: &str) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(anyhow::Error::new(e).context("cannot write to stdout"))
        }
        _ => Ok(()),
    }
}

/// Loads and compiles a model; prints its warnings, or all its diagnostics
/// and fails with [`Reported`].
pub(crate) fn load(path: &Path, set: &SetArgs, style: Style) -> Result<Model> {
    match ferrovia::load_model(path, &set.values) {
        Ok((mut model, warnings)) => {
            if !warnings.diagnostics.is_empty() {
                eprint!("{}", style.report(&warnings));
            }
            if let Some(g) = set.gravity {
                model.gravity = g;
            }
            Ok(model)
        }
        Err(report) => {
            eprint!("{}", style.report(&report));
            Err(Reported.into())
        }
    }
}

fn validate(models: &[PathBuf], set: &SetArgs, style: Style) -> Result<ExitCode> {
    let mut all_valid = true;
    for path in models {
        let name = path.display();
        let (model, warnings) = match ferrovia::validate(path, &set.values) {
            Ok(loaded) => loaded,
            Err(report) => {
                eprint!("{}", style.report(&report));
                all_valid = false;
                continue;
            }
        };
        let n_warnings = warnings.warnings().count();
        if n_warnings > 0 {
            eprint!("{}", style.report(&warnings));
        }
        emit(&format!(
            "{name}: valid ({} coordinates, {} bodies, {} elements, {n_warnings} warning{})\n",
            model.n_coordinates(),
            model.bodies.len(),
            model.elements.len(),
            if n_warnings == 1 { "" } else { "s" }
        ))?;
    }
    Ok(if all_valid {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

fn graph(path: &Path, format: GraphFormat, set: &SetArgs, style: Style) -> Result<ExitCode> {
    let model = load(path, set, style)?;
    let topology = Topology::new(&model);
    match format {
        GraphFormat::Text => emit(&topology.to_text())?,
        GraphFormat::Dot => emit(&topology.to_dot())?,
    }
    Ok(ExitCode::SUCCESS)
}

/// URDF -> editable YAML; the YAML is read back and compiled before it is written.
fn convert(path: &Path, output: Option<&Path>, style: Style) -> Result<ExitCode> {
    let (loaded, notes) = match ferrovia::urdf::load_file(path) {
        Ok(x) => x,
        Err(report) => {
            eprint!("{}", style.report(&report));
            return Err(Reported.into());
        }
    };
    if !notes.diagnostics.is_empty() {
        eprint!("{}", style.report(&notes));
    }
    let source = path.display().to_string();
    let yaml = ferrovia::urdf::to_yaml(&loaded.document, &source)
        .map_err(|e| anyhow::anyhow!("cannot write the model as YAML: {e}"))?;
    let out_name = output.map_or("<stdout>".to_string(), |p| p.display().to_string());
    let back = ferrovia::load_str(&out_name, &yaml)
        .and_then(|l| ferrovia::model::compile(&l, &[]).map(|_| ()));
    if let Err(report) = back {
        eprint!("{}", style.report(&report));
        anyhow::bail!("the converted YAML does not compile: this is a bug in `ferrovia convert`");
    }
    match output {
        Some(p) => {
            std::fs::write(p, &yaml).with_context(|| format!("cannot write `{}`", p.display()))?;
            eprintln!("{source}: converted to {}", p.display());
        }
        None => emit(&yaml)?,
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    use super::Cli;

    #[test]
    fn command_line_is_consistent() {
        Cli::command().debug_assert();
    }
}
