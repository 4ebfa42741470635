//! Solving M q'' = F of the last evaluation (dense LU, or faer's sparse
//! LU with the system's symbolic factorization), and the reaction outputs
//! that need q''.

use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use ferrovia_elements::Untraceable;

use super::{EvalScalar, System, Workspace};
use crate::EomError;
impl System {
    /// pivoting, in place, no allocation) and completes reaction outputs.
    pub fn solve(&self, ws: &mut Workspace) -> Result<(), EomError> {
        let n = self.n;
        if ws.lu.n() != n {
            return Err(EomError::SparseWorkspace);
        }
        ws.qdd.as_mut_slice().copy_from_slice(ws.f.as_slice());
        if !ws.lu.solve(ws.m.as_slice(), ws.qdd.as_mut_slice()) {
            return Err(self.diagnose(ws).unwrap_or(EomError::Singular { t: ws.t }));
        }
        self.finish_reactions(ws);
        Ok(())
    }

    /// Solves the last sparse evaluation with faer's sparse LU (M may be
    /// non-symmetric). The symbolic factorization is the system's, built
    /// once; only the numeric factorization runs here, into buffers the
    /// workspace keeps (faer sizes them on the first call; later calls
    /// allocate nothing). The CSR arrays of M are read in place as the CSC
    /// matrix M^T, and M q'' = F is solved as (M^T)^T q'' = F. A factor that
    /// went through without error but leaves a residual is reported singular.
    pub fn solve_sparse(&self, ws: &mut Workspace) -> Result<(), EomError> {
        let n = self.n;
        let par = faer::Par::Seq;
        let singular = EomError::Singular { t: ws.t };
        if let Some(diagonal) = &self.diagonal {
            return self.solve_diagonal(diagonal, ws);
        }
        ws.qdd.copy_from(&ws.f);
        if let Some(blocks) = &self.blocks {
            let (a, b) = (&mut ws.block.0, &mut ws.block.1);
            let x = ws.qdd.as_mut_slice();
            if !blocks.solve(ws.m_sparse.data(), ws.f.as_slice(), x, (a, b)) {
                return Err(self.diagnose(ws).unwrap_or(singular));
            }
        } else {
            let (indptr, indices) = (ws.m_sparse.indptr(), ws.m_sparse.indices());
            let sym =
                SymbolicSparseColMatRef::new_checked(n, n, indptr.raw_storage(), None, indices);
            let mt = SparseColMatRef::new(sym, ws.m_sparse.data());
            let stack = faer::dyn_stack::MemStack::new(&mut ws.sp_stack);
            let lu = self
                .sp_symbolic
                .factorize_numeric_lu(&mut ws.sp_numeric, mt, par, stack, Default::default())
                .map_err(|_| EomError::Singular { t: ws.t })?;
            let rhs = faer::MatMut::from_column_major_slice_mut(ws.qdd.as_mut_slice(), n, 1);
            lu.solve_transpose_in_place_with_conj(faer::Conj::No, rhs, par, stack);
        }
        // Residual |M q'' - F| against the scale of the terms (CSR rows of M).
        let (mut res, mut scale) = (0.0f64, 0.0f64);
        let m = &ws.m_sparse;
        let indptr = m.indptr();
        let (indptr, indices, values) = (indptr.raw_storage(), m.indices(), m.data());
        let (f, x) = (ws.f.as_slice(), ws.qdd.as_slice());
        for (&fi, row) in f.iter().zip(indptr.windows(2)) {
            let (mut r, mut s) = (-fi, fi.abs());
            for (&j, &v) in indices[row[0]..row[1]].iter().zip(&values[row[0]..row[1]]) {
                let term = v * x.get(j).copied().unwrap_or(f64::NAN);
                r += term;
                s += term.abs();
            }
            res = res.max(r.abs());
            scale = scale.max(s);
        }
        if ws.qdd.iter().any(|x| !x.is_finite()) || res > 1e-8 * scale {
            return Err(self.diagnose(ws).unwrap_or(singular));
        }
        self.finish_reactions(ws);
        Ok(())
    }

    /// [`System::solve_sparse`] of a diagonal M: x_i = F_i / m_ii, the exact
    /// quotient (the bits the block LU gave for 1 x 1 blocks), with no
    /// residual pass: a division has none beyond its rounding. A zero or
    /// non-finite m_ii, or a non-finite x, is reported as the LU reported it.
    fn solve_diagonal(&self, diagonal: &[u32], ws: &mut Workspace) -> Result<(), EomError> {
        let m = ws.m_sparse.data();
        let (f, x) = (ws.f.as_slice(), ws.qdd.as_mut_slice());
        let mut ok = true;
        for ((xi, &fi), &k) in x.iter_mut().zip(f).zip(diagonal) {
            let mii = m[k as usize];
            *xi = fi / mii;
            ok &= mii != 0.0 && mii.is_finite() && xi.is_finite();
        }
        if !ok {
            return Err(self.diagnose(ws).unwrap_or(EomError::Singular { t: ws.t }));
        }
        self.finish_reactions(ws);
        Ok(())
    }

    /// Whether M is diagonal at every state, so that
    /// [`System::solve_sparse`] divides instead of factoring.
    pub fn has_diagonal_mass(&self) -> bool {
        self.diagonal.is_some()
    }

    /// The element that explains a non-finite F of the last evaluation, if
    /// one does (error path only).
    fn diagnose(&self, ws: &Workspace) -> Option<EomError> {
        if ws.f.iter().all(|x| x.is_finite()) {
            return None;
        }
        let cx = ferrovia_elements::Context {
            t: ws.t,
            kin: ferrovia_elements::Kinematics { u: &ws.u, v: &ws.v },
            functions: &self.functions,
            signals: &ws.tape_buf,
        };
        self.elements.iter().find_map(|e| {
            e.diagnose(&cx).map(|message| EomError::Element {
                element: e.name().to_string(),
                t: ws.t,
                message,
            })
        })
    }

    pub(super) fn finish_reactions(&self, ws: &mut Workspace) {
        let (qdd, b) = (ws.qdd.as_slice(), &mut ws.eval);
        self.finish_reaction_outputs(&b.n0, &b.g, qdd, &mut b.outputs)
            .unwrap_or_default();
    }

    /// N = N0 + g^T q'' of each rigid contact into its outputs.
    pub(crate) fn finish_reaction_outputs<S: EvalScalar>(
        &self,
        n0: &[S],
        g: &[S],
        qdd: &[S],
        outputs: &mut [S],
    ) -> Result<(), Untraceable> {
        for (r, term) in self.reactions.iter().enumerate() {
            let cols = &self.reaction_index[term.cols.r()];
            let g = &g[term.g.r()];
            let n = n0[r]
                + cols
                    .iter()
                    .zip(g)
                    .map(|(&c, g)| *g * qdd[c as usize])
                    .sum::<S>();
            let out = &mut outputs[self.out(term.element)];
            S::finish(self.elements[term.element].as_ref(), n, out)?;
        }
        Ok(())
    }

    /// Evaluates and solves: q'' at (t, q, q') in `ws.qdd`.
    pub fn accelerations(
        &self,
        ws: &mut Workspace,
        t: f64,
        q: &[f64],
        qd: &[f64],
    ) -> Result<(), EomError> {
        self.evaluate(ws, t, q, qd)?;
        self.solve(ws)
    }
}
