//! `ferrovia codegen`: a model's M(q, q', t), F(q, q', t) and element
//! outputs as one self-contained Rust module of straight-line code
//! (`ferrovia-codegen`), for hot loops that cannot afford the interpreter.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result};
use ferrovia::System;
use ferrovia_codegen::{CodegenInput, Options, emit_rust};

use crate::args::SetArgs;
use crate::style::Style;

pub const AFTER_HELP: &str = concat!(
    "\
The module has `N`, `COORDINATES`, `K`, `OUTPUTS` and
  evaluate(t, q, qd, m, f)       M (rows) and F of M q'' = F
  outputs(t, q, qd, qdd, out)    every element output, in `OUTPUTS` order
Models with tables or sampled track profiles also take
`user: &impl ferrovia_expr::UserFunctions`; others depend on nothing but std.
Parameters are folded into the code: regenerate after changing them.

Examples:
  ferrovia codegen models/two-axle-wagon.yaml --set zeta_amp=0.002 -o wagon.rs

",
    exit_codes!()
);

#[derive(Debug, clap::Args)]
pub struct CodegenArgs {
    /// Model file (YAML, or URDF by the `.urdf` extension)
    pub model: PathBuf,
    #[command(flatten)]
    pub set: SetArgs,
    /// Where to write the Rust module
    #[arg(short, long, value_name = "FILE.rs")]
    pub output: PathBuf,
}

pub fn run(a: &CodegenArgs, style: Style) -> Result<ExitCode> {
    let model = crate::load(&a.model, &a.set, style)?;
    let system = System::new(&model).with_context(|| {
        format!(
            "cannot build the equations of motion of `{}`",
            a.model.display()
        )
    })?;
    let trace = system.trace().with_context(|| {
        format!(
            "cannot trace the equations of motion of `{}`",
            a.model.display()
        )
    })?;
    let code = emit_rust(
        &CodegenInput::from(&trace),
        &Options {
            regenerate: regenerate_command(a),
        },
    )
    .context("cannot generate code from the trace: this is a bug in ferrovia")?;
    std::fs::write(&a.output, &code)
        .with_context(|| format!("cannot write `{}`", a.output.display()))?;
    eprintln!(
        "{}: wrote {} ({} coordinates, {} outputs, {} lines)",
        a.model.display(),
        a.output.display(),
        trace.n,
        trace.outputs.len(),
        code.lines().count()
    );
    Ok(ExitCode::SUCCESS)
}

/// The command line that regenerates the file, for its header.
fn regenerate_command(a: &CodegenArgs) -> String {
    let mut s = format!("ferrovia codegen {}", a.model.display());
    for (name, value) in &a.set.values {
        s.push_str(&format!(" --set {name}={value:?}"));
    }
    if let Some([x, y, z]) = a.set.gravity {
        s.push_str(&format!(" --gravity {x:?},{y:?},{z:?}"));
    }
    s.push_str(&format!(" -o {}", a.output.display()));
    s
}
