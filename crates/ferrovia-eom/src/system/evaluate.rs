//! One evaluation of M and F, written once over [`Scalar`]: numbers for
//! [`System::evaluate`] / [`System::evaluate_sparse`], recorded values for
//! [`System::trace`] (`crate::trace`). The order is the schedule's, block
//! by block (`crate::schedule`).

use ferrovia_elements::{Context, ForceElement, Functions, Kinematics, Untraceable, Wrenches};
use ferrovia_expr::{Scalar, Sym, Tape};
use nalgebra::DMatrix;

use super::{Buffers, System, Workspace, mat3_vec};
use crate::EomError;
use crate::schedule::Block;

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

/// Where M goes: the dense matrix, the CSR values, or (tracing) a
/// row-major matrix of recorded values.
pub(crate) trait MatrixSink<S> {
    fn add(&mut self, slot: usize, i: usize, j: usize, v: S);
    /// Before a block adds to them: the CSR slot ranges that take their
    /// constant part now, each with where it starts in
    /// `System::m_const_rows` (see `System::m_init`). Sinks that hold the
    /// constant part from the start ignore it.
    fn init(&mut self, _slots: &[(std::ops::Range<usize>, usize)]) {}
}

pub(super) struct DenseSink<'a>(pub(super) &'a mut DMatrix<f64>);
impl MatrixSink<f64> for DenseSink<'_> {
    #[inline]
    fn add(&mut self, _slot: usize, i: usize, j: usize, v: f64) {
        self.0[(i, j)] += v;
    }
}

/// CSR values; with `init`, the constant part is copied in block by block
/// (rows just before they are added to, while they are in cache).
pub(super) struct SparseSink<'a> {
    pub(super) m: &'a mut [f64],
    pub(super) init: Option<&'a [f64]>,
}
impl MatrixSink<f64> for SparseSink<'_> {
    #[inline]
    fn add(&mut self, slot: usize, _i: usize, _j: usize, v: f64) {
        self.m[slot] += v;
    }
    fn init(&mut self, slots: &[(std::ops::Range<usize>, usize)]) {
        if let Some(c) = self.init {
            for (r, src) in slots {
                self.m[r.clone()].copy_from_slice(&c[*src..*src + r.len()]);
            }
        }
    }
}

/// Row-major n x n entries (the traced M).
pub(crate) struct RowMajorSink<'a, S> {
    pub(crate) m: &'a mut [S],
    pub(crate) n: usize,
}
impl<S: Scalar> MatrixSink<S> for RowMajorSink<'_, S> {
    #[inline]
    fn add(&mut self, _slot: usize, i: usize, j: usize, v: S) {
        self.m[i * self.n + j] += v;
    }
}

impl System {
    pub(super) fn check_len(&self, q: &[f64], qd: &[f64]) -> Result<(), EomError> {
        if q.len() != self.n || qd.len() != self.n {
            return Err(EomError::Dimension {
                expected: self.n,
                q: q.len(),
                qd: qd.len(),
            });
        }
        Ok(())
    }

    /// Evaluates dense M and F at (t, q, q') into `ws.m`, `ws.f`. Allocates nothing.
    pub fn evaluate(
        &self,
        ws: &mut Workspace,
        t: f64,
        q: &[f64],
        qd: &[f64],
    ) -> Result<(), EomError> {
        self.check_len(q, qd)?;
        if let Some(tree) = &self.tree {
            return self.evaluate_tree(tree, ws, t, q, qd);
        }
        if ws.m.nrows() != self.n {
            return Err(EomError::SparseWorkspace);
        }
        ws.t = t;
        let m = &mut ws.m;
        match &self.m_const {
            Some(c) => m.as_mut_slice().copy_from_slice(c.as_slice()),
            None => {
                m.fill(0.0);
                let (indptr, indices) = (self.pattern.indptr(), self.pattern.indices());
                for i in 0..self.n {
                    for k in indptr.outer_inds_sz(i) {
                        m[(i, indices[k])] = self.m_const_csr[k];
                    }
                }
            }
        }
        if !self.rails.is_empty() {
            ws.qd.copy_from_slice(qd);
        }
        let (b, f, m) = (&mut ws.eval, ws.f.as_mut_slice(), &mut ws.m);
        self.evaluate_into(b, f, t, q, qd, &mut DenseSink(m))
            .map_err(EomError::from)
    }

    /// Evaluates sparse M (CSR values in `ws.m_sparse`, pattern built once) and F.
    pub fn evaluate_sparse(
        &self,
        ws: &mut Workspace,
        t: f64,
        q: &[f64],
        qd: &[f64],
    ) -> Result<(), EomError> {
        self.check_len(q, qd)?;
        if let Some(tree) = &self.tree {
            self.evaluate_tree(tree, ws, t, q, qd)?;
            // The tree pattern is dense and row-major.
            let n = self.n;
            for (k, v) in ws.m_sparse.data_mut().iter_mut().enumerate() {
                *v = ws.m[(k / n, k % n)];
            }
            return Ok(());
        }
        ws.t = t;
        if !self.rails.is_empty() {
            ws.qd.copy_from_slice(qd);
        }
        let (b, f, m) = (&mut ws.eval, ws.f.as_mut_slice(), ws.m_sparse.data_mut());
        let init = Some(self.m_const_rows.as_slice());
        self.evaluate_into(b, f, t, q, qd, &mut SparseSink { m, init })
            .map_err(EomError::from)
    }

    /// Kinematics, element forces, F, the reaction terms N0, g, Q_e, and the
    /// varying part of M added into `sink` (which holds the constant part).
    /// Generic: numbers for [`System::evaluate`], recorded values for
    /// [`System::trace`]. Runs block by block ([`crate::schedule`]).
    pub(crate) fn evaluate_into<S: EvalScalar>(
        &self,
        ws: &mut Buffers<S>,
        f: &mut [S],
        t: S,
        q: &[S],
        qd: &[S],
        sink: &mut impl MatrixSink<S>,
    ) -> Result<(), Untraceable> {
        ws.vars[..self.n].copy_from_slice(q);
        ws.vars[self.n] = t;
        let functions = &self.functions;
        let zero = S::c(0.0);
        for w in ws.wrench.iter_mut() {
            *w = [zero; 6];
        }
        f.fill(zero);
        for &i in &self.schedule.global {
            let out = &mut ws.outputs[self.out(i)];
            let cx = Context {
                t,
                kin: Kinematics { u: &ws.u, v: &ws.v },
                functions,
                signals: &ws.tape_buf,
            };
            S::apply(
                self.elements[i].as_ref(),
                &cx,
                &mut Wrenches { w: &mut ws.wrench },
                out,
            )?;
        }
        let blocks = self
            .schedule
            .blocks
            .iter()
            .zip(&self.tapes)
            .zip(&self.m_init);
        for ((block, (tape, range)), m_init) in blocks {
            S::eval_tape(tape, &ws.vars, functions, &mut ws.tape_buf[range.clone()]);
            sink.init(m_init);
            self.evaluate_block(block, ws, f, t, qd, sink)?;
        }
        self.rails.internal_forces(q, f);
        Ok(())
    }

    /// One block of [`System::evaluate_into`], in the order of the passes
    /// it replaces: kinematics, elements, reaction terms, F, M.
    pub(super) fn evaluate_block<S: EvalScalar>(
        &self,
        block: &Block,
        ws: &mut Buffers<S>,
        f: &mut [S],
        t: S,
        qd: &[S],
        sink: &mut impl MatrixSink<S>,
    ) -> Result<(), Untraceable> {
        let functions = &self.functions;
        for b in block.bodies.clone() {
            self.bodies.eval(
                b,
                &ws.vars,
                &ws.tape_buf,
                qd,
                &mut ws.u[b],
                &mut ws.v[b],
                &mut ws.bias[b],
                &mut ws.jac[self.bodies.cols(b)],
            );
            if self.rails.is_point(b) {
                let q = &ws.vars[..self.n];
                self.rails
                    .eval_point(b, t, q, qd, &mut ws.u[b], &mut ws.v[b]);
            }
        }
        let zero = S::c(0.0);
        let kin = Kinematics { u: &ws.u, v: &ws.v };
        let cx = Context {
            t,
            kin,
            functions,
            signals: &ws.tape_buf,
        };
        let mut wr = Wrenches { w: &mut ws.wrench };
        for &i in &block.elements {
            let out = &mut ws.outputs[self.out(i)];
            S::apply(self.elements[i].as_ref(), &cx, &mut wr, out)?;
        }
        // Reaction elements: N0 from the support's Newton equation, unit forces.
        let index = &self.reaction_index;
        for &r in &block.reactions {
            let term = &self.reactions[r];
            let s = term.reaction.support;
            let nrm = term.reaction.normal;
            let (m_s, _) = self.mass[s];
            let w = &wr.w[s];
            let a0 = match self.bodies.has_bias(s) {
                true => ws.bias[s],
                false => [zero; 6],
            };
            ws.n0[r] = (0..3).map(|k| (w[k] - a0[k] * m_s) * nrm[k]).sum();
            let o0 = self.bodies.cols(s).start;
            for (c, g) in ws.g[term.g.r()].iter_mut().enumerate() {
                let col = &ws.jac[o0 + c];
                *g = (col[0] * nrm[0] + col[1] * nrm[1] + col[2] * nrm[2]) * (-m_s);
            }
            let bodies = &index[term.bodies.r()];
            for &b in bodies {
                ws.unit[b as usize] = [zero; 6];
            }
            let e = self.elements[term.element].as_ref();
            let out = &mut ws.outputs[self.out(term.element)];
            S::apply(e, &cx, &mut Wrenches { w: &mut ws.unit }, out)?;
            let qu = &mut ws.q_unit[term.q_unit.r()];
            qu.fill(zero);
            let mut row_of = &index[term.row_of.r()];
            for &b in bodies {
                let b = b as usize;
                let cols = self.bodies.cols(b);
                let (mine, rest) = row_of.split_at(cols.len());
                row_of = rest;
                let unit = &ws.unit[b];
                for (col, &pos) in ws.jac[cols].iter().zip(mine) {
                    qu[pos as usize] += (0..6).map(|k| col[k] * unit[k]).sum::<S>();
                }
            }
        }
        // F.
        for &b in &block.finished {
            let (m, inertia) = &self.mass[b];
            let a0 = match self.bodies.has_bias(b) {
                true => ws.bias[b],
                false => [zero; 6],
            };
            let om = [ws.v[b][3], ws.v[b][4], ws.v[b][5]];
            let iom = mat3_vec(inertia, om);
            let ia0 = mat3_vec(inertia, [a0[3], a0[4], a0[5]]);
            let gyro = ferrovia_elements::cross(om, iom);
            let w = &wr.w[b];
            let net = [
                w[0] - a0[0] * *m,
                w[1] - a0[1] * *m,
                w[2] - a0[2] * *m,
                w[3] - ia0[0] - gyro[0],
                w[4] - ia0[1] - gyro[1],
                w[5] - ia0[2] - gyro[2],
            ];
            let o0 = self.bodies.cols(b).start;
            for (j, &c) in self.bodies.coords(b).iter().enumerate() {
                let col = &ws.jac[o0 + j];
                f[c] += (0..6).map(|k| col[k] * net[k]).sum::<S>();
            }
            if self.rails.is_point(b) {
                self.rails.project_point(b, t, w, f);
            }
        }
        for &r in &block.reactions {
            let term = &self.reactions[r];
            let qu = &ws.q_unit[term.q_unit.r()];
            for (&c, &u) in index[term.rows.r()].iter().zip(qu) {
                f[c as usize] += u * ws.n0[r];
            }
        }
        // M += J^T M_b J of the varying bodies - Q_e g^T.
        for b in block.bodies.clone() {
            if self.varying[b] {
                self.assemble_body(b, &ws.jac, sink);
            }
        }
        for &r in &block.reactions {
            let term = &self.reactions[r];
            let (cols, slots) = (&index[term.cols.r()], &index[term.slots.r()]);
            let (qu, g) = (&ws.q_unit[term.q_unit.r()], &ws.g[term.g.r()]);
            for (ri, &i) in index[term.rows.r()].iter().enumerate() {
                for (ci, &j) in cols.iter().enumerate() {
                    let v = -(qu[ri] * g[ci]);
                    if v.value() != Some(0.0) {
                        let slot = slots[ri * cols.len() + ci] as usize;
                        sink.add(slot, i as usize, j as usize, v);
                    }
                }
            }
        }
        Ok(())
    }

    /// J_b^T M_b J_b of body b into the sink.
    pub(super) fn assemble_body<S: Scalar>(
        &self,
        b: usize,
        jac: &[[S; 6]],
        sink: &mut impl MatrixSink<S>,
    ) {
        let (m, inertia) = &self.mass[b];
        let coords = self.bodies.coords(b);
        let cols = &jac[self.bodies.cols(b)];
        let slots = &self.body_slots[self.body_slot_at[b]..self.body_slot_at[b + 1]];
        let mb = coords.len();
        for (l, cl) in cols.iter().enumerate() {
            // M_b J[:, l]
            let ir = mat3_vec(inertia, [cl[3], cl[4], cl[5]]);
            let mj = [cl[0] * *m, cl[1] * *m, cl[2] * *m, ir[0], ir[1], ir[2]];
            for (j, cj) in cols.iter().enumerate() {
                let v: S = (0..6).map(|k| cj[k] * mj[k]).sum();
                if v.value() != Some(0.0) {
                    sink.add(slots[j * mb + l], coords[j], coords[l], v);
                }
            }
        }
    }

    /// Solves M q'' = F for the last dense evaluation (LU with partial
    /// The tree path of [`System::evaluate`]: M by CRBA, F = -(C q' + g) + joint dynamics.
    pub(super) fn evaluate_tree(
        &self,
        tree: &crate::tree::TreeSystem,
        ws: &mut Workspace,
        t: f64,
        q: &[f64],
        qd: &[f64],
    ) -> Result<(), EomError> {
        let b = ws.tree.as_ref().ok_or(EomError::ForeignWorkspace)?;
        tree.evaluate(b, q, qd, &mut ws.m, &mut ws.f);
        ws.t = t;
        ws.eval.vars[..self.n].copy_from_slice(q);
        ws.eval.vars[self.n] = t;
        ws.qd.copy_from_slice(qd);
        Ok(())
    }
}
