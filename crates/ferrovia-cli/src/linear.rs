//! Linear analysis from the command line: `ferrovia linearize`, `modes`,
//! `frf` and `critical-speed`, all about one state given the same way.
//!
//! `linearize --format json` is a stable contract, keys in this order:
//! `model`, `coordinates`, `t`, `q`, `qd`, `M`, `C`, `K` (n rows of n),
//! `A` (2n rows of 2n over [q, q']), then `kinks` (non-smooth laws at
//! their switch: `{element, operation, argument}`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use ferrovia::{Model, System};
use ferrovia_linear::Linearization;
use ferrovia_linear::{CriticalOptions, Mode, ModeKind};
use serde::Serialize;

use crate::args::{SetArgs, Values, parse_number, parse_values};
use crate::assemble::{Format, State, StateFlags};
use crate::format::{eng, eng_column, table};
use crate::style::Style;

const STATE_HELP: &str = "\
The state is all zeros at t = 0 unless given: --state reads a JSON file
{\"t\": T, \"q\": [...], \"qd\": [...]} (each key optional), and --t, --q, --qd
override it. With --scenario NAME (and no --state, --q) the state is that
scenario's static equilibrium with its initial velocities, as `simulate` starts
from; the model's own functions are linearised, not the scenario's replacements
(a random unevenness is an excitation, not part of the linear system).
Non-smooth laws are linearised on the branch the state is on; those at their
switch are listed (`kinks`).";

/// Where to linearise: the model and its state.
#[derive(Debug, clap::Args)]
pub struct StateArgs {
    /// Model file (YAML)
    pub model: PathBuf,
    /// State file: {"t": T, "q": [...], "qd": [...]}
    #[arg(long, value_name = "STATE.json")]
    pub state: Option<PathBuf>,
    /// Linearise about this scenario's static equilibrium and initial velocities
    #[arg(long, value_name = "NAME")]
    pub scenario: Option<String>,
    /// Time t, s [default: 0, or the state file's]
    #[arg(long, value_name = "T", allow_negative_numbers = true, value_parser = parse_number)]
    pub t: Option<f64>,
    /// Coordinates q, comma-separated in the model's order
    #[arg(long, value_name = "a,b,...", allow_hyphen_values = true, value_parser = parse_values)]
    pub q: Option<Values>,
    /// Velocities q', comma-separated in the model's order
    #[arg(long, value_name = "a,b,...", allow_hyphen_values = true, value_parser = parse_values)]
    pub qd: Option<Values>,
    #[command(flatten)]
    pub set: SetArgs,
}

/// A model, its system and the state to linearise about.
struct Setup {
    model: Model,
    system: System,
    t: f64,
    q: Vec<f64>,
    qd: Vec<f64>,
}

impl StateArgs {
    /// Loads the model with `--set` and `extra` overrides and resolves the state.
    fn setup(&self, extra: &[(String, f64)], style: Style) -> Result<Setup> {
        let mut set = self.set.clone();
        set.values.extend_from_slice(extra);
        let model = crate::load(&self.model, &set, style)?;
        let system = System::new(&model).with_context(|| {
            format!(
                "cannot build the equations of motion of `{}`",
                self.model.display()
            )
        })?;
        let n = system.n();
        let names = system.coordinates().to_vec();
        let (t, mut q, mut qd) = (0.0, vec![0.0; n], vec![0.0; n]);
        if let Some(name) = &self.scenario {
            let loaded = ferrovia::load_file(&self.model).map_err(|report| {
                eprint!("{}", style.report(&report));
                anyhow::Error::from(crate::Reported)
            })?;
            let (_, sc, _) = ferrovia::model::compile_scenario(&loaded, &set.values, Some(name))
                .map_err(|report| {
                    eprint!("{}", style.report(&report));
                    anyhow::Error::from(crate::Reported)
                })?;
            (q, qd) = ferrovia::run::initial_state(&system, &sc)
                .with_context(|| format!("no initial state for scenario `{name}`"))?;
        }
        let State { t, q, qd } = State { t, q, qd }.overridden(
            &StateFlags {
                file: self.state.as_deref(),
                t: self.t,
                q: self.q.as_ref(),
                qd: self.qd.as_ref(),
            },
            &names,
        )?;
        Ok(Setup {
            model,
            system,
            t,
            q,
            qd,
        })
    }
}

/// The dense linearisation of a setup, with a readable error.
fn linearize(s: &Setup, path: &Path) -> Result<Linearization> {
    let mut lw = s
        .system
        .linear_workspace()
        .with_context(|| format!("cannot linearise `{}`", path.display()))?;
    let lin = s
        .system
        .linearize(&mut lw, s.t, &s.q, &s.qd)
        .with_context(|| format!("cannot linearise `{}`", path.display()))?;
    Ok(lin.clone())
}

fn rows(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

#[derive(Debug, Serialize)]
struct KinkJson<'a> {
    element: Option<&'a str>,
    operation: &'a str,
    argument: f64,
}

fn kinks_json(kinks: &[ferrovia_linear::Kink]) -> Vec<KinkJson<'_>> {
    kinks
        .iter()
        .map(|k| KinkJson {
            element: k.element.as_deref(),
            operation: k.operation,
            argument: k.argument,
        })
        .collect()
}

/// One line per kink on stderr, so a reader of the table or of the modes knows.
fn note_kinks(lin: &Linearization, style: Style) {
    for k in &lin.kinks {
        note_kink(k, style);
    }
}

fn note_kink(k: &ferrovia_linear::Kink, style: Style) {
    eprintln!(
        "{}: {} `{}` is at its switch (argument {:e}): linearised on the side the state is on",
        style.error("note"),
        k.element
            .as_deref()
            .map_or("a kinematic map".to_string(), |e| format!("element `{e}`:")),
        k.operation,
        k.argument
    );
}

// ---------------------------------------------------------------- linearize

pub const LINEARIZE_HELP: &str = concat!(
    "\
M, C and K of M dq'' + C dq' + K dq = 0 about the state, exact (dual numbers
through the model's recorded evaluation), and A = [[0, I], [-M^-1 K, -M^-1 C]].

JSON output (a stable contract), keys in this order:
  {\"model\", \"coordinates\", \"t\", \"q\", \"qd\", \"M\", \"C\", \"K\", \"A\", \"kinks\"}

Examples:
  ferrovia linearize models/two-axle-wagon.yaml --scenario stop-braking --format table
  ferrovia linearize models/two-axle-wagon.yaml --state models/states/wagon-S1.json

",
    exit_codes!()
);

#[derive(Debug, clap::Args)]
#[command(after_help = format!("{STATE_HELP}\n\n{LINEARIZE_HELP}"))]
pub struct LinearizeArgs {
    #[command(flatten)]
    pub at: StateArgs,
    /// Output format
    #[arg(long, value_enum, default_value_t = Format::Json)]
    pub format: Format,
}

#[derive(Debug, Serialize)]
struct Linearized<'a> {
    model: &'a str,
    coordinates: &'a [String],
    t: f64,
    q: &'a [f64],
    qd: &'a [f64],
    #[serde(rename = "M")]
    m: Vec<Vec<f64>>,
    #[serde(rename = "C")]
    c: Vec<Vec<f64>>,
    #[serde(rename = "K")]
    k: Vec<Vec<f64>>,
    #[serde(rename = "A")]
    a: Vec<Vec<f64>>,
    kinks: Vec<KinkJson<'a>>,
}

pub fn run_linearize(a: &LinearizeArgs, style: Style) -> Result<ExitCode> {
    let s = a.at.setup(&[], style)?;
    let lin = linearize(&s, &a.at.model)?;
    let am = lin
        .state_matrix()
        .with_context(|| format!("cannot form A of `{}`", a.at.model.display()))?;
    note_kinks(&lin, style);
    let out = Linearized {
        model: &s.model.name,
        coordinates: s.system.coordinates(),
        t: s.t,
        q: &s.q,
        qd: &s.qd,
        m: rows(&lin.m),
        c: rows(&lin.c),
        k: rows(&lin.k),
        a: rows(&am),
        kinks: kinks_json(&lin.kinks),
    };
    match a.format {
        Format::Json => {
            crate::emit(&(serde_json::to_string_pretty(&out).context("cannot write JSON")? + "\n"))?
        }
        Format::Table => {
            let names = s.system.coordinates();
            let mut text = format!(
                "{} linearised at t = {} s ({} coordinates)\n",
                s.model.name,
                eng(s.t),
                names.len()
            );
            for (label, m) in [("M", &lin.m), ("C", &lin.c), ("K", &lin.k)] {
                text.push_str(&format!("\n{label}\n"));
                text.push_str(&matrix_table(names, m));
            }
            crate::emit(&text)?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn matrix_table(names: &[String], m: &nalgebra::DMatrix<f64>) -> String {
    let columns: Vec<Vec<String>> = (0..names.len())
        .map(|j| eng_column(&(0..names.len()).map(|i| m[(i, j)]).collect::<Vec<_>>()))
        .collect();
    let rows: Vec<(String, Vec<String>)> = names
        .iter()
        .enumerate()
        .map(|(i, c)| {
            (
                c.clone(),
                columns.iter().map(|col| col[i].clone()).collect(),
            )
        })
        .collect();
    table(names, &rows)
}

// -------------------------------------------------------------------- modes

pub const MODES_HELP: &str = concat!(
    "\
Eigenvalues lambda of A, one mode per complex pair: frequency |Im lambda|/2pi,
damping ratio -Re lambda/|lambda|, kind (oscillatory, real, rigid), the bodies
with most of the mode's kinetic energy. Sorted by frequency (rigid and real
modes first).

--json FILE: {\"model\", \"coordinates\", \"modes\": [{\"eigenvalue\": [re, im],
  \"frequency_hz\", \"damping_ratio\", \"kind\", \"participation\": {BODY: share},
  \"coordinate_participation\", \"shape\": [[re, im] per coordinate]}], \"kinks\"}
--plots DIR: mode_shapes.png (bars per coordinate), frequency_damping.png

--sparse (automatic above 400 coordinates, or with --below): shift-invert
Arnoldi on the sparse linearisation, one sparse LU of K + sigma C + sigma^2 M,
never the dense A: the --count eigenvalues nearest --shift sigma (default -1
1/s, next to the rigid modes), or with --below HZ every mode whose undamped
natural frequency |lambda|/2pi is below HZ.

Examples:
  ferrovia modes models/two-axle-wagon.yaml --scenario stop-braking --plots out/modes
  ferrovia modes models/freight-train.yaml --set n_wagons=100 --below 5

",
    exit_codes!()
);

#[derive(Debug, clap::Args)]
#[command(after_help = format!("{STATE_HELP}\n\n{MODES_HELP}"))]
pub struct ModesArgs {
    #[command(flatten)]
    pub at: StateArgs,
    /// Write the modes as JSON to FILE
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    /// Write PNG plots into DIR
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
    /// Sparse shift-invert Arnoldi instead of the dense eigensolver
    /// (automatic above SPARSE_ABOVE coordinates): the modes nearest --shift
    #[arg(long)]
    pub sparse: bool,
    /// With the sparse solver: every mode with |lambda|/2pi below HZ
    #[arg(long, value_name = "HZ", value_parser = parse_number)]
    pub below: Option<f64>,
    /// With the sparse solver: the eigenvalues of A to find, nearest --shift first
    #[arg(long, default_value_t = 20)]
    pub count: usize,
    /// With the sparse solver: the real shift sigma, 1/s
    #[arg(long, default_value_t = -1.0, allow_negative_numbers = true, value_parser = parse_number)]
    pub shift: f64,
}

/// Above this many coordinates `modes` uses the sparse solver by itself.
pub const SPARSE_ABOVE: usize = 400;

fn kind_name(k: ModeKind) -> &'static str {
    match k {
        ModeKind::Oscillatory => "oscillatory",
        ModeKind::Real => "real",
        ModeKind::Rigid => "rigid",
    }
}

fn modes_table(modes: &[Mode]) -> String {
    let header: Vec<String> = ["kind", "f [Hz]", "zeta", "Re lambda", "Im lambda", "bodies"]
        .map(String::from)
        .to_vec();
    let rows: Vec<(String, Vec<String>)> = modes
        .iter()
        .enumerate()
        .map(|(k, m)| {
            let bodies: Vec<String> = m
                .dominant_bodies(0.8)
                .iter()
                .map(|b| {
                    let share = m
                        .participation
                        .iter()
                        .find(|p| p.0 == *b)
                        .map_or(0.0, |p| p.1);
                    format!("{b} {:.0}%", 100.0 * share)
                })
                .collect();
            (
                format!("{}", k + 1),
                vec![
                    kind_name(m.kind).to_string(),
                    format!("{:.4}", m.frequency_hz),
                    format!("{:.4}", m.damping_ratio),
                    format!("{:.5e}", m.eigenvalue[0]),
                    format!("{:.5e}", m.eigenvalue[1]),
                    bodies.join(", "),
                ],
            )
        })
        .collect();
    table(&header, &rows)
}

pub fn run_modes(a: &ModesArgs, style: Style) -> Result<ExitCode> {
    if let Some(f) = a.below
        && !(f > 0.0 && f.is_finite())
    {
        bail!("--below {f} must be a positive frequency in Hz");
    }
    if a.count == 0 {
        bail!("--count must be at least 1");
    }
    let s = a.at.setup(&[], style)?;
    let sparse = a.sparse || a.below.is_some() || s.system.n() > SPARSE_ABOVE;
    let (modes, kinks, how) = if sparse {
        let mut lw = s
            .system
            .sparse_linear_workspace()
            .with_context(|| format!("cannot linearise `{}`", a.at.model.display()))?;
        let lin = s
            .system
            .linearize_sparse(&mut lw, s.t, &s.q, &s.qd)
            .with_context(|| format!("cannot linearise `{}`", a.at.model.display()))?;
        let opts = ferrovia_linear::SparseOptions {
            shift: a.shift,
            count: a.count,
            below_hz: a.below,
            ..Default::default()
        };
        let modes = ferrovia_linear::sparse_modes(&s.system, lin, &opts)
            .with_context(|| format!("no modes of `{}`", a.at.model.display()))?;
        let how = match a.below {
            Some(f) => format!("sparse shift-invert, |lambda|/2pi below {} Hz", eng(f)),
            None => format!(
                "sparse shift-invert, the {} eigenvalues nearest {} 1/s",
                a.count,
                eng(a.shift)
            ),
        };
        (modes, lin.kinks.clone(), how)
    } else {
        let lin = linearize(&s, &a.at.model)?;
        let modes = ferrovia_linear::modes(&s.system, &lin)
            .with_context(|| format!("no modes of `{}`", a.at.model.display()))?;
        (modes, lin.kinks, "dense".to_string())
    };
    for k in &kinks {
        note_kink(k, style);
    }
    crate::emit(&format!(
        "{}: {} modes at t = {} s ({how})\n{}",
        s.model.name,
        modes.len(),
        eng(s.t),
        modes_table(&modes)
    ))?;
    if let Some(path) = &a.json {
        let json = serde_json::json!({
            "model": s.model.name,
            "coordinates": s.system.coordinates(),
            "modes": modes,
            "kinks": kinks_json(&kinks),
        });
        let body = serde_json::to_string_pretty(&json)? + "\n";
        std::fs::write(path, body).with_context(|| format!("cannot write {}", path.display()))?;
    }
    if let Some(dir) = &a.plots {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        ferrovia_linear::plot::mode_shapes(
            &dir.join("mode_shapes.png"),
            s.system.coordinates(),
            &modes,
            12,
        )?;
        ferrovia_linear::plot::frequency_damping(&dir.join("frequency_damping.png"), &modes)?;
    }
    Ok(ExitCode::SUCCESS)
}

// ---------------------------------------------------------- critical-speed

pub const CRITICAL_HELP: &str = concat!(
    "\
A root locus over the parameter (the modes at --steps values from --from to
--to, the model recompiled with --set PARAM=VALUE each time, the state resolved
again, so a scenario's velocities follow it), then bisection to 0.1 % between
the last stable and the first unstable value: the lowest value where a mode
that is not rigid gets Re lambda > 0, and that mode named by its bodies.

--json FILE: {\"parameter\", \"critical\": value or null, \"mode\": {as in modes},
  \"locus\": [{\"value\", \"modes\": [...]}]}
--csv FILE: value, mode, frequency_hz, damping_ratio, re, im (oscillatory modes)
--plots DIR: root_locus.png

Examples:
  ferrovia critical-speed models/two-axle-wagon.yaml --scenario stop-braking \\
      --param v0 --from 5 --to 60 --steps 12

",
    exit_codes!()
);

#[derive(Debug, clap::Args)]
#[command(after_help = format!("{STATE_HELP}\n\n{CRITICAL_HELP}"))]
pub struct CriticalArgs {
    #[command(flatten)]
    pub at: StateArgs,
    /// The model parameter to vary (e.g. the running speed)
    #[arg(long, value_name = "NAME")]
    pub param: String,
    /// Lowest value
    #[arg(long, allow_negative_numbers = true, value_parser = parse_number)]
    pub from: f64,
    /// Highest value (greater than --from)
    #[arg(long, allow_negative_numbers = true, value_parser = parse_number)]
    pub to: f64,
    /// Values of the locus, ends included
    #[arg(long, default_value_t = 20)]
    pub steps: usize,
    #[arg(long, value_name = "FILE")]
    pub json: Option<PathBuf>,
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    #[arg(long, value_name = "DIR")]
    pub plots: Option<PathBuf>,
}

pub fn run_critical(a: &CriticalArgs, style: Style) -> Result<ExitCode> {
    if a.from >= a.to {
        bail!(
            "--from {} must be below --to {}; hint: give the range in increasing order",
            a.from,
            a.to
        );
    }
    if a.steps < 2 {
        bail!("--steps {} must be at least 2 (both ends)", a.steps);
    }
    // Refuse an unknown parameter before the locus runs.
    let base = a.at.setup(&[], style)?;
    if !base.model.parameters.contains_key(&a.param) {
        let mut known: Vec<&String> = base.model.parameters.keys().collect();
        known.sort();
        bail!(
            "`{}` is not a parameter of `{}`; hint: its parameters are {}",
            a.param,
            a.at.model.display(),
            known
                .iter()
                .map(|s| s.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let opts = CriticalOptions {
        from: a.from,
        to: a.to,
        steps: a.steps,
        rel_tol: 1e-3,
    };
    let result = ferrovia_linear::critical_value(&a.param, opts, |value| {
        let s =
            a.at.setup(&[(a.param.clone(), value)], style)
                .map_err(|e| ferrovia_linear::LinearError::Input(format!("{e:#}")))?;
        let mut lw = s.system.linear_workspace()?;
        let lin = s.system.linearize(&mut lw, s.t, &s.q, &s.qd)?.clone();
        ferrovia_linear::modes(&s.system, &lin)
    })?;
    let text = match (&result.critical, &result.mode) {
        (Some(v), Some(m)) => format!(
            "{}: critical {} = {} ({}): mode at {:.4} Hz, {} ({})\n",
            base.model.name,
            a.param,
            eng(*v),
            if result.unstable_at_start {
                "already unstable at --from"
            } else {
                "bisection to 0.1 %"
            },
            m.frequency_hz,
            kind_name(m.kind),
            m.dominant_bodies(0.8).join(", ")
        ),
        _ => format!(
            "{}: stable over {} = {} .. {} (no mode with Re lambda > 0)\n",
            base.model.name,
            a.param,
            eng(a.from),
            eng(a.to)
        ),
    };
    crate::emit(&text)?;
    if let Some(path) = &a.json {
        let body = serde_json::to_string_pretty(&result)? + "\n";
        std::fs::write(path, body).with_context(|| format!("cannot write {}", path.display()))?;
    }
    if let Some(path) = &a.csv {
        let mut body = String::from("value,mode,frequency_hz,damping_ratio,re,im\n");
        for p in &result.locus {
            for (k, m) in p.modes.iter().enumerate() {
                body += &format!(
                    "{},{},{},{},{},{}\n",
                    p.value,
                    k + 1,
                    m.frequency_hz,
                    m.damping_ratio,
                    m.eigenvalue[0],
                    m.eigenvalue[1]
                );
            }
        }
        std::fs::write(path, body).with_context(|| format!("cannot write {}", path.display()))?;
    }
    if let Some(dir) = &a.plots {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        ferrovia_linear::plot::root_locus(&dir.join("root_locus.png"), &a.param, &result.locus)?;
    }
    Ok(ExitCode::SUCCESS)
}

// ---------------------------------------------------------------------- frf

pub const FRF_HELP: &str = concat!(
    "\
The transfer function H(f) = c^T (K + i 2 pi f C - (2 pi f)^2 M)^-1 b of the
linearised model at --points frequencies from --f-min to --f-max (logarithmic
when f-min > 0), from a unit harmonic input to an output:

--input COORDINATE: a unit generalized force on it; --input ELEMENT: a unit
  force along the element's axis on its first point and the opposite force on
  its second (as the element's own force acts; spring_damper with one active
  axis, bilinear_damper, coupler, unilateral, hertz, friction, clamp);
  ELEMENT.x, .y or .z names the axis.
--output COORDINATE: its complex amplitude (the receptance, m/N for
  translations); --output ELEMENT.QUANTITY: an element's output (as
  `assemble` lists them), linearised exactly through the same evaluation.

--csv FILE: f_hz, re, im, magnitude, phase_deg; --plot FILE: magnitude and phase PNG

Examples:
  ferrovia frf models/two-axle-wagon.yaml --scenario stop-braking --input z1 --output z1 \\
      --f-min 0.1 --f-max 50 --csv frf.csv --plot frf.png
  ferrovia frf models/two-axle-wagon.yaml --input primary1 --output contact1.N \\
      --f-min 0.5 --f-max 100

",
    exit_codes!()
);

#[derive(Debug, clap::Args)]
#[command(after_help = format!("{STATE_HELP}\n\n{FRF_HELP}"))]
pub struct FrfArgs {
    #[command(flatten)]
    pub at: StateArgs,
    /// Coordinate or element (ELEMENT, ELEMENT.x|y|z) loaded by the unit harmonic force
    #[arg(long, value_name = "COORDINATE|ELEMENT")]
    pub input: String,
    /// Coordinate or element quantity (ELEMENT.QUANTITY) whose amplitude is reported
    #[arg(long, value_name = "COORDINATE|ELEMENT.QUANTITY")]
    pub output: String,
    #[arg(long, value_parser = parse_number)]
    pub f_min: f64,
    #[arg(long, value_parser = parse_number)]
    pub f_max: f64,
    #[arg(long, default_value_t = 200)]
    pub points: usize,
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
}

pub fn run_frf(a: &FrfArgs, style: Style) -> Result<ExitCode> {
    if a.f_min < 0.0 || a.f_min >= a.f_max {
        bail!(
            "the range --f-min {} .. --f-max {} must have 0 <= f-min < f-max",
            a.f_min,
            a.f_max
        );
    }
    let s = a.at.setup(&[], style)?;
    let names = s.system.coordinates();
    let coordinate = |name: &str| names.iter().position(|c| c == name);
    let elements: Vec<&str> = s
        .system
        .model()
        .elements
        .iter()
        .map(|e| e.name.as_str())
        .collect();
    let lin = linearize(&s, &a.at.model)?;
    let n = names.len();
    let model = a.at.model.display();
    // --input: a coordinate, an element, or ELEMENT.x|y|z.
    let input = if let Some(i) = coordinate(&a.input) {
        let mut b = vec![0.0; n];
        b[i] = 1.0;
        b
    } else {
        let axis_of = |s: &str| ["x", "y", "z"].iter().position(|a| *a == s);
        let (element, axis) = match a.input.rsplit_once('.') {
            Some((e, ax)) if !elements.contains(&a.input.as_str()) && axis_of(ax).is_some() => {
                (e, axis_of(ax))
            }
            _ => (a.input.as_str(), None),
        };
        if !elements.contains(&element) {
            bail!(
                "--input `{}` is neither a coordinate nor an element of `{model}`; hint: its coordinates are {}; its elements are {}",
                a.input,
                names.join(", "),
                elements.join(", ")
            );
        }
        ferrovia_linear::element_input(&s.system, &lin, element, axis)
            .with_context(|| format!("--input `{}`", a.input))?
    };
    // --output: a coordinate or ELEMENT.QUANTITY.
    let output = if let Some(o) = coordinate(&a.output) {
        ferrovia_linear::OutputRow::coordinate(n, o)
    } else {
        let Some((element, quantity)) = a.output.rsplit_once('.') else {
            bail!(
                "--output `{}` is neither a coordinate of `{model}` nor ELEMENT.QUANTITY; hint: its coordinates are {}",
                a.output,
                names.join(", ")
            );
        };
        ferrovia_linear::element_output(&s.system, &lin, element, quantity)
            .with_context(|| format!("--output `{}`", a.output))?
    };
    note_kinks(&lin, style);
    let f = ferrovia_linear::frf::frequencies(a.f_min, a.f_max, a.points);
    let h = ferrovia_linear::transfer(&lin, &input, &output, &f)?;
    let peak = h
        .iter()
        .max_by(|x, y| x.magnitude().total_cmp(&y.magnitude()));
    if let Some(p) = peak {
        crate::emit(&format!(
            "{}: transfer {} / {}: {} points, largest |H| = {} at {:.4} Hz\n",
            s.model.name,
            a.output,
            a.input,
            h.len(),
            eng(p.magnitude()),
            p.f_hz
        ))?;
    }
    if let Some(path) = &a.csv {
        let mut body = String::from("f_hz,re,im,magnitude,phase_deg\n");
        for p in &h {
            body += &format!(
                "{},{},{},{},{}\n",
                p.f_hz,
                p.re,
                p.im,
                p.magnitude(),
                p.phase_deg()
            );
        }
        std::fs::write(path, body).with_context(|| format!("cannot write {}", path.display()))?;
    }
    if let Some(path) = &a.plot {
        ferrovia_linear::plot::frf(path, &format!("{} / {}", a.output, a.input), &h)?;
    }
    Ok(ExitCode::SUCCESS)
}
