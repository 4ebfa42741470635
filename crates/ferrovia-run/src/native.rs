//! The model's traced M and F compiled to native code (Cranelift) as the
//! problem the integrators step: the interpreter's work done once at
//! start-up instead of at every evaluation.

use std::time::Instant;

use ferrovia_codegen::CodegenInput;
use ferrovia_codegen::jit::{self, Compiled};
use ferrovia_eom::{DenseLu, EomError, System, Workspace};
use ferrovia_sim::{MassForm, Pattern, SecondOrder, SimError, coupling_pattern};

/// How M and F are evaluated while integrating.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Backend {
    /// Compiled when the model can be traced, interpreted otherwise (the
    /// reason goes to the summary's notes).
    #[default]
    Auto,
    /// [`System::accelerations`] / the sparse path: every model.
    Interpreted,
    /// [`NativeProblem`]; refused for models that cannot be traced yet
    /// (kinematic trees from URDF).
    Compiled,
}

/// q'' = M^-1 F with M and F from the model's trace compiled to native
/// code and a dense LU ([`DenseLu`]); nothing is allocated per evaluation.
///
/// Gives the same q'' as [`ferrovia_sim::EomProblem`] over the same
/// [`System`] (to round-off: the same formulas, in another order), at
/// the cost of a one-off compilation (milliseconds for a wagon).
///
/// ```
/// use ferrovia_run::NativeProblem;
/// use ferrovia_sim::SecondOrder;
///
/// let yaml = r#"
/// version: 1
/// name: oscillator
/// coordinates: [z]
/// bodies:
///   - { name: mass, mass: 2.0, joint: { kind: map, z: z } }
/// elements:
///   - { name: spring, kind: spring_damper, first: mass, second: ground, stiffness: [0, 0, 800] }
/// "#;
/// let loaded = ferrovia_model::load_str("oscillator.yaml", yaml).map_err(|r| r.render()).unwrap();
/// let (model, _) = ferrovia_model::compile(&loaded, &[]).map_err(|r| r.render()).unwrap();
/// let system = ferrovia_eom::System::new(&model).unwrap();
/// let mut problem = NativeProblem::new(&system).unwrap();
/// let mut qdd = [0.0];
/// problem.accelerations(0.0, &[0.01], &[0.0], &mut qdd).unwrap();
/// // -k z / m - g with the model's default gravity along -z.
/// assert!((qdd[0] - (-800.0 * 0.01 / 2.0 - 9.81)).abs() < 1e-12);
/// ```
#[derive(Debug)]
pub struct NativeProblem<'a> {
    system: &'a System,
    code: Compiled,
    solver: Solver,
    /// The mass-matrix form ([`MassForm`], for `implicit_sparse`): the
    /// coupling pattern, and for each stored entry of M (the system's CSR
    /// order) where it is in the compiled code's M and in the pattern.
    pattern: Pattern,
    m_slots: Vec<(usize, usize)>,
    compile_s: f64,
}

#[derive(Debug)]
enum Solver {
    /// M column-major and F, solved by a dense LU.
    Dense {
        m: Vec<f64>,
        f: Vec<f64>,
        lu: DenseLu,
    },
    /// M's stored entries and F written into a sparse workspace, solved by
    /// [`System::solve_sparse`].
    Sparse(Box<Workspace>),
}

impl<'a> NativeProblem<'a> {
    /// Traces `system` and compiles its M and F.
    ///
    /// # Errors
    /// The reason the model cannot be traced (a tree model, an element
    /// without a trace) or compiled, as a sentence.
    pub fn new(system: &'a System) -> Result<Self, String> {
        let started = Instant::now();
        let trace = system.trace().map_err(untraceable)?;
        let code = jit::compile(&CodegenInput::from(&trace)).map_err(|e| e.to_string())?;
        let n = system.n();
        let solver = Solver::Dense {
            m: vec![0.0; n * n],
            f: vec![0.0; n],
            lu: DenseLu::new(n),
        };
        let (pattern, m_slots) = mass_form_slots(system, |i, j, _| j * n + i)?;
        Ok(NativeProblem {
            system,
            code,
            solver,
            pattern,
            m_slots,
            compile_s: started.elapsed().as_secs_f64(),
        })
    }

    /// As [`NativeProblem::new`] with M sparse: the model's stored entries
    /// compiled ([`System::trace_sparse`], [`jit::compile_sparse`]) and
    /// solved by the sparse LU, for large models (a train of wagons).
    ///
    /// # Errors
    /// As [`NativeProblem::new`].
    pub fn sparse(system: &'a System) -> Result<Self, String> {
        let started = Instant::now();
        let trace = system.trace_sparse().map_err(untraceable)?;
        let code = jit::compile_sparse(&trace).map_err(|e| e.to_string())?;
        let (pattern, m_slots) = mass_form_slots(system, |_, _, k| k)?;
        Ok(NativeProblem {
            system,
            code,
            solver: Solver::Sparse(Box::new(system.sparse_workspace())),
            pattern,
            m_slots,
            compile_s: started.elapsed().as_secs_f64(),
        })
    }

    /// Seconds the trace and its compilation took.
    pub fn compile_time_s(&self) -> f64 {
        self.compile_s
    }
}

impl SecondOrder for NativeProblem<'_> {
    fn n(&self) -> usize {
        self.code.n()
    }

    fn accelerations(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), SimError> {
        let n = self.code.n();
        if q.len() != n || qd.len() != n || qdd.len() != n {
            return Err(SimError::Dimension {
                expected: n,
                got: q.len().min(qd.len()).min(qdd.len()),
            });
        }
        let user = self.system.functions();
        match &mut self.solver {
            Solver::Dense { m, f, lu } => {
                self.code.evaluate(t, q, qd, m, f, user);
                qdd.copy_from_slice(f);
                if !lu.solve(m, qdd) {
                    return Err(EomError::Singular { t }.into());
                }
            }
            Solver::Sparse(ws) => {
                ws.t = t;
                let m = ws.m_sparse.data_mut();
                self.code.evaluate(t, q, qd, m, ws.f.as_mut_slice(), user);
                self.system.solve_sparse(ws)?;
                qdd.copy_from_slice(ws.qdd.as_slice());
            }
        }
        Ok(())
    }

    fn mass_form(&mut self) -> Option<&mut dyn MassForm> {
        Some(self)
    }
}

impl MassForm for NativeProblem<'_> {
    fn pattern(&self) -> &Pattern {
        &self.pattern
    }

    fn mass_and_force(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        m: &mut [f64],
        f: &mut [f64],
    ) -> Result<(), SimError> {
        let user = self.system.functions();
        let (mc, fc): (&[f64], &[f64]) = match &mut self.solver {
            Solver::Dense { m, f, .. } => {
                self.code.evaluate(t, q, qd, m, f, user);
                (m, f)
            }
            Solver::Sparse(ws) => {
                ws.t = t;
                let values = ws.m_sparse.data_mut();
                self.code
                    .evaluate(t, q, qd, values, ws.f.as_mut_slice(), user);
                (ws.m_sparse.data(), ws.f.as_slice())
            }
        };
        m.fill(0.0);
        for &(src, slot) in &self.m_slots {
            m[slot] += mc[src];
        }
        f.copy_from_slice(fc);
        Ok(())
    }
}

/// The coupling pattern and, for each stored entry (i, j) of M (k-th in
/// the system's CSR order), (`src(i, j, k)`, its slot in the pattern).
fn mass_form_slots(
    system: &System,
    src: impl Fn(usize, usize, usize) -> usize,
) -> Result<(Pattern, Vec<(usize, usize)>), String> {
    let pattern = coupling_pattern(system);
    let csr = system.pattern();
    let mut slots = Vec::with_capacity(csr.nnz());
    for (i, row) in csr.outer_iterator().enumerate() {
        for (j, _) in row.iter() {
            let slot = pattern
                .slot(i, j)
                .ok_or_else(|| format!("the coupling pattern lacks M's entry ({i}, {j})"))?;
            slots.push((src(i, j, slots.len()), slot));
        }
    }
    Ok((pattern, slots))
}

fn untraceable(e: EomError) -> String {
    format!("the model cannot be traced: {e}")
}
