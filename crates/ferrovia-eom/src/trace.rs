//! The builder's own evaluation recorded as one expression graph: the
//! input of code generation (`ferrovia-codegen`).
//!
//! [`System::trace`] runs the same generic code as [`System::evaluate`]
//! (kinematics tape, body kinematics, every element, the rigid-contact
//! reactions, the projection and assembly) once with recording scalars
//! ([`ferrovia_expr::Sym`]). Structural zeros, unit factors and parameter
//! arithmetic fold away while it is recorded, so the graph holds only the
//! arithmetic this model needs: what a hand-written closed form would do.

use ferrovia_elements::{Context, ForceElement, Functions, Untraceable, Wrenches};
use ferrovia_expr::{Graph, Scalar, Sym, Tape};

use crate::EomError;
use crate::system::{Buffers, RowMajorSink, System};

/// A scalar the builder evaluates with: numbers call the elements'
/// `apply`, recorded values their `trace`.
pub(crate) trait EvalScalar: Scalar {
    fn apply(
        e: &dyn ForceElement,
        cx: &Context<'_, Self>,
        w: &mut Wrenches<'_, Self>,
        out: &mut [Self],
    ) -> Result<(), Untraceable>;
    fn finish(e: &dyn ForceElement, normal: Self, out: &mut [Self]) -> Result<(), Untraceable>;
    fn eval_tape(tape: &Tape, vars: &[Self], functions: &Functions, buf: &mut [Self]);
}

impl EvalScalar for f64 {
    #[inline]
    fn apply(
        e: &dyn ForceElement,
        cx: &Context<'_>,
        w: &mut Wrenches<'_>,
        out: &mut [f64],
    ) -> Result<(), Untraceable> {
        e.apply(cx, w, out);
        Ok(())
    }
    #[inline]
    fn finish(e: &dyn ForceElement, normal: f64, out: &mut [f64]) -> Result<(), Untraceable> {
        e.finish(normal, out);
        Ok(())
    }
    #[inline]
    fn eval_tape(tape: &Tape, vars: &[f64], functions: &Functions, buf: &mut [f64]) {
        tape.eval(vars, functions, buf);
    }
}

impl EvalScalar for Sym {
    fn apply(
        e: &dyn ForceElement,
        cx: &Context<'_, Sym>,
        w: &mut Wrenches<'_, Sym>,
        out: &mut [Sym],
    ) -> Result<(), Untraceable> {
        e.trace(cx, w, out)
    }
    fn finish(e: &dyn ForceElement, normal: Sym, out: &mut [Sym]) -> Result<(), Untraceable> {
        e.trace_finish(normal, out)
    }
    fn eval_tape(tape: &Tape, vars: &[Sym], functions: &Functions, buf: &mut [Sym]) {
        tape.eval(vars, functions, buf);
    }
}

/// M, F and every element output of a model as one recorded graph.
#[derive(Debug, Clone)]
pub struct Trace {
    pub graph: Graph,
    pub n: usize,
    pub model_name: String,
    pub coordinates: Vec<String>,
    /// Variable slots: q[i] = i (i < n), t = n, q'[i] = n + 1 + i, q''[i] = 2n + 1 + i.
    /// M row-major (n * n entries), F (n), and every element output
    /// ([`System::forces`] order) completed with the rigid-contact normal
    /// forces, which need q''.
    pub m: Vec<Sym>,
    pub f: Vec<Sym>,
    pub outputs: Vec<Sym>,
    /// (element name, quantity name) of each output.
    pub output_names: Vec<(String, String)>,
}

impl Trace {
    /// Slot of q[i].
    pub fn q_slot(&self, i: usize) -> usize {
        i
    }
    /// Slot of t.
    pub fn t_slot(&self) -> usize {
        self.n
    }
    /// Slot of q'[i].
    pub fn qd_slot(&self, i: usize) -> usize {
        self.n + 1 + i
    }
    /// Slot of q''[i].
    pub fn qdd_slot(&self, i: usize) -> usize {
        2 * self.n + 1 + i
    }
}

impl System {
    /// Records M, F and the element outputs of this model (see [`Trace`]).
    /// Models of tree bodies (URDF) and elements that cannot be traced yet
    /// are refused with the element named.
    ///
    /// ```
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
    /// let trace = system.trace().unwrap();
    /// // M = [m]: a constant, recorded as one; F = -m g - k z.
    /// assert_eq!(trace.graph.constant(trace.m[0]), Some(2.0));
    /// let tape = trace.graph.tape(&trace.f);
    /// let mut buf = tape.buffer();
    /// let z = 0.01; // vars: q = [z], t, q' = [0], q'' = [0]
    /// tape.eval(&[z, 0.0, 0.0, 0.0], &ferrovia_expr::NoUserFunctions, &mut buf);
    /// assert!((buf[tape.root(0)] - (-2.0 * 9.81 - 800.0 * z)).abs() < 1e-12);
    /// ```
    pub fn trace(&self) -> Result<Trace, EomError> {
        if self.is_tree() {
            return Err(EomError::Model(
                "models of tree bodies (URDF joints) cannot be traced for code generation yet"
                    .into(),
            ));
        }
        let n = self.n();
        let (result, graph) = ferrovia_expr::trace(|| self.record());
        let (m, f, outputs) = result.map_err(|e| EomError::Model(e.to_string()))?;
        let output_names = self
            .elements()
            .iter()
            .flat_map(|e| {
                e.quantities()
                    .iter()
                    .map(move |q| (e.name().to_string(), q.to_string()))
            })
            .collect();
        Ok(Trace {
            graph,
            n,
            model_name: self.model().name.clone(),
            coordinates: self.coordinates().to_vec(),
            m,
            f,
            outputs,
            output_names,
        })
    }

    /// Inside the trace: the generic evaluation over variables.
    #[allow(clippy::type_complexity)]
    fn record(&self) -> Result<(Vec<Sym>, Vec<Sym>, Vec<Sym>), Untraceable> {
        let n = self.n();
        let q: Vec<Sym> = (0..n).map(Sym::var).collect();
        let t = Sym::var(n);
        let qd: Vec<Sym> = (0..n).map(|i| Sym::var(n + 1 + i)).collect();
        let qdd: Vec<Sym> = (0..n).map(|i| Sym::var(2 * n + 1 + i)).collect();
        let mut b = self.owned_buffers::<Sym>();
        let mut m: Vec<Sym> = self
            .constant_mass_row_major()
            .into_iter()
            .map(Sym::c)
            .collect();
        let sink = &mut RowMajorSink { m: &mut m, n };
        self.evaluate_into(&mut b.borrow(), t, &q, &qd, sink)?;
        let f = b.f.clone();
        self.finish_reaction_outputs(&b.n0, &b.g, &qdd, &mut b.outputs)?;
        Ok((m, f, b.outputs))
    }
}

/// Owned buffers of one evaluation (the trace allocates freely).
pub(crate) struct OwnedBuffers<S> {
    pub(crate) vars: Vec<S>,
    pub(crate) tape_buf: Vec<S>,
    pub(crate) u: Vec<[S; 6]>,
    pub(crate) v: Vec<[S; 6]>,
    pub(crate) bias: Vec<[S; 6]>,
    pub(crate) jac: Vec<[S; 6]>,
    pub(crate) wrench: Vec<[S; 6]>,
    pub(crate) unit: Vec<[S; 6]>,
    pub(crate) q_unit: Vec<S>,
    pub(crate) n0: Vec<S>,
    pub(crate) g: Vec<S>,
    pub(crate) outputs: Vec<S>,
    pub(crate) f: Vec<S>,
}

impl<S: Scalar> OwnedBuffers<S> {
    pub(crate) fn borrow(&mut self) -> Buffers<'_, S> {
        Buffers {
            vars: &mut self.vars,
            tape_buf: &mut self.tape_buf,
            u: &mut self.u,
            v: &mut self.v,
            bias: &mut self.bias,
            jac: &mut self.jac,
            wrench: &mut self.wrench,
            unit: &mut self.unit,
            q_unit: &mut self.q_unit,
            n0: &mut self.n0,
            g: &mut self.g,
            outputs: &mut self.outputs,
            f: &mut self.f,
        }
    }
}
