//! The compiled system: immutable after [`System::new`], evaluated into a
//! [`Workspace`] that holds every buffer, so evaluation allocates nothing.
//!
//! Equations (Kane / virtual power, in the model's generalized coordinates):
//! for each body b with Jacobian J_b (6 x n, twist = J_b q' + time terms),
//! generalized mass M_b = diag(m, m, m, I) and bias acceleration a0_b,
//!   M = sum_b J_b^T M_b J_b,
//!   F = sum_b J_b^T (W_b - M_b a0_b - (0, omega x I omega)),
//! W_b the wrench of all force elements on b. An element whose forces scale
//! with a constraint reaction N (rigid contact) adds Q_e N with
//! N = N0 + g^T q'' recovered from the support body's Newton equation; its
//! q''-dependent part moves into M: M -= Q_e g^T, F += Q_e N0.

mod build;
mod evaluate;
mod outputs;
mod solve;
#[cfg(test)]
mod tests;

pub(crate) use evaluate::{EvalScalar, MatrixSink, RowMajorSink};

use std::ops::Range;

use faer::sparse::linalg::lu::{NumericLu, SymbolicLu};
use ferrovia_elements::{ForceElement, Functions, Reaction};
use ferrovia_expr::{Scalar, Tape};
use ferrovia_model::Model;
use nalgebra::{DMatrix, DVector};
use sprs::CsMat;

use crate::dense::{Blocks, DenseLu};
use crate::kinematics::Bodies;
use crate::schedule::Schedule;

/// A reaction-coupled element for evaluation: its index lists (those of
/// `build::ReactionBuild` and the support's coordinates `cols`) are one
/// contiguous segment of `System::reaction_index`, and its Q_e and g
/// ranges of the flat workspace arrays, so that a rigid contact reads a
/// few cache lines instead of a dozen heap blocks.
/// Indices and bounds are u32: half the bytes to read per evaluation.
#[derive(Debug, Clone)]
struct ReactionTerm {
    element: usize,
    reaction: Reaction,
    rows: Seg,
    bodies: Seg,
    /// Concatenated over `bodies`, one entry per coordinate of each.
    row_of: Seg,
    cols: Seg,
    slots: Seg,
    /// Its unit generalized forces Q_e (one per row) in [`Buffers`]`::q_unit`.
    q_unit: Seg,
    /// Its g (one per support coordinate) in [`Buffers`]`::g`.
    g: Seg,
}

/// A segment of a flat array, with u32 bounds.
#[derive(Debug, Clone, Copy)]
struct Seg(u32, u32);

impl Seg {
    fn new(r: Range<usize>) -> Seg {
        Seg(r.start as u32, r.end as u32)
    }
    #[inline]
    fn r(self) -> Range<usize> {
        self.0 as usize..self.1 as usize
    }
}

/// A model compiled for evaluation of M(q, q', t) and F(q, q', t).
#[derive(Debug)]
pub struct System {
    model: Model,
    n: usize,
    bodies: Bodies,
    /// Every non-constant kinematic coefficient of the bodies of each block
    /// of the schedule: one tape per block, with its range of the buffer.
    tapes: Vec<(Tape, std::ops::Range<usize>)>,
    /// Generalized mass per body: mass and inertia (kg, kg m^2).
    mass: Vec<(f64, [[f64; 3]; 3])>,
    elements: Vec<Box<dyn ForceElement>>,
    functions: Functions,
    /// Offsets of each element's reported quantities in `Workspace::outputs`.
    out_offsets: Vec<u32>,
    reactions: Vec<ReactionTerm>,
    /// The index lists of every reaction term, one segment each.
    reaction_index: Vec<u32>,
    /// The order of an evaluation, block by block.
    schedule: Schedule,
    /// Per block, the CSR slots of the rows of M first written in it (every
    /// row exactly once) and where their constant part starts in
    /// `m_const_rows`: a sparse evaluation copies it there instead of
    /// copying all of M first.
    m_init: Vec<Vec<(std::ops::Range<usize>, usize)>>,
    /// The constant rows of M, equal rows once (the rows of one wagon serve
    /// a whole train, and stay in the cache).
    m_const_rows: Vec<f64>,
    /// Sparsity pattern of M (CSR, values unused).
    pattern: CsMat<f64>,
    /// The CSR slots of each body's block of M, m_b x m_b row-major, one
    /// segment each (`body_slot_at[b]..body_slot_at[b + 1]`).
    body_slots: Vec<usize>,
    body_slot_at: Vec<usize>,
    /// Per body: whether its Jacobian depends on the state; the others'
    /// J^T M_b J is summed once into `m_const_csr` (and, for small models, `m_const`).
    varying: Vec<bool>,
    /// Dense copy of the constant part (column-major), kept only up to
    /// [`DENSE_CONST_MAX`] coordinates so a large sparse model stays linear in memory.
    m_const: Option<DMatrix<f64>>,
    pub(crate) m_const_csr: Vec<f64>,
    /// Symbolic sparse LU (column ordering, elimination structure) of M^T:
    /// the CSR arrays of M read as CSC. Built once with the pattern, so a
    /// sparse solve only refactors numerically.
    sp_symbolic: SymbolicLu<usize>,
    /// M's independent diagonal blocks, when all are small: the sparse
    /// solve then runs block by block (a train: one block per wagon).
    blocks: Option<Blocks>,
    /// The CSR slot of each m_ii (n) when M is diagonal at every state
    /// (`System::diagonal_slots`): the sparse solve is then x_i = F_i / m_ii.
    diagonal: Option<Vec<u32>>,
    /// Models of tree bodies take the recursive path (`tree.rs`) in every public method.
    tree: Option<crate::tree::TreeSystem>,
    /// Flexible rails and their points (`crate::rail`): empty for most models.
    rails: crate::rail::Rails,
}

/// Every buffer an evaluation needs; create with [`System::workspace`].
///
/// The buffers the generic evaluation writes ([`Buffers`]: u, v, element
/// outputs, ...) are one embedded struct, the same one the trace records
/// into; they read as fields of the workspace (`ws.u`, `ws.outputs`).
pub struct Workspace {
    /// The scalar buffers of the generic evaluation.
    eval: Buffers<f64>,
    /// q' of the last evaluation of a tree (n); the other models read q' in place.
    qd: Vec<f64>,
    /// Mass matrix (n x n) and right-hand side (n) of the last evaluation.
    pub m: DMatrix<f64>,
    pub f: DVector<f64>,
    /// Accelerations of the last solve (n).
    pub qdd: DVector<f64>,
    /// Sparse M (CSR, the system's pattern) of the last sparse evaluation.
    pub m_sparse: CsMat<f64>,
    lu: DenseLu,
    /// Numeric sparse LU of M^T (faer keeps its buffers between solves).
    sp_numeric: NumericLu<usize, f64>,
    /// Scratch of the sparse numeric factorization and solve.
    sp_stack: faer::dyn_stack::MemBuffer,
    /// One diagonal block of M and its right-hand side ([`Blocks`]).
    block: (Vec<f64>, Vec<f64>),
    /// Time of the last evaluation.
    pub t: f64,
    tree: Option<crate::tree::TreeBuffers>,
}

/// The scalar-dependent buffers of one evaluation (everything but M and
/// F), in numbers inside a [`Workspace`] or in recorded values inside the
/// trace; sized once by the system ([`System::workspace`]).
#[derive(Debug, Clone)]
pub struct Buffers<S> {
    /// [q, t] for expression evaluation (n + 1).
    pub(crate) vars: Vec<S>,
    /// The block tapes' buffer: kinematic coefficients and time signals
    /// (constants written once).
    pub(crate) tape_buf: Vec<S>,
    /// Body displacements u_b, twists v_b (nbody each).
    pub u: Vec<[S; 6]>,
    pub v: Vec<[S; 6]>,
    /// Bias accelerations a0_b (nbody).
    pub(crate) bias: Vec<[S; 6]>,
    /// Jacobian columns of all bodies (sum of m_b, equal constant columns once).
    pub(crate) jac: Vec<[S; 6]>,
    /// Element wrenches per body (nbody).
    pub(crate) wrench: Vec<[S; 6]>,
    /// Unit wrenches of reaction elements (nbody).
    pub(crate) unit: Vec<[S; 6]>,
    /// Unit generalized forces of each reaction element (its rows).
    pub(crate) q_unit: Vec<S>,
    /// N0 (one per reaction element) and g (over each support's coordinates).
    pub(crate) n0: Vec<S>,
    pub(crate) g: Vec<S>,
    /// Reported element quantities, concatenated (see [`System::forces`]).
    pub outputs: Vec<S>,
}

impl std::ops::Deref for Workspace {
    type Target = Buffers<f64>;
    fn deref(&self) -> &Buffers<f64> {
        &self.eval
    }
}

impl std::ops::DerefMut for Workspace {
    fn deref_mut(&mut self) -> &mut Buffers<f64> {
        &mut self.eval
    }
}

impl System {
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The sparsity pattern of M (CSR, built once): the structure of
    /// [`Workspace::m_sparse`] and of [`System::trace_sparse`]'s M.
    pub fn pattern(&self) -> &CsMat<f64> {
        &self.pattern
    }

    /// The model's functions (profiles, tables, friction laws): what code
    /// generated from [`System::trace`] calls for its user-function nodes.
    pub fn functions(&self) -> &Functions {
        &self.functions
    }

    /// Number of generalized coordinates.
    pub fn n(&self) -> usize {
        self.n
    }

    pub fn coordinates(&self) -> &[String] {
        &self.model.coordinates
    }

    /// Coordinates body `b`'s kinematics depend on: with the
    /// elements' bodies, the coupling structure for sparse Jacobians.
    pub fn body_coordinates(&self, b: usize) -> &[usize] {
        self.rails
            .body_coordinates(b)
            .unwrap_or_else(|| self.bodies.coords(b))
    }

    /// Non-zeros of the sparsity pattern of M.
    pub fn nnz(&self) -> usize {
        self.pattern.nnz()
    }

    /// The elements, gravity first.
    pub fn elements(&self) -> &[Box<dyn ForceElement>] {
        &self.elements
    }

    /// A workspace sized for this system, for the dense and the sparse path.
    pub fn workspace(&self) -> Workspace {
        self.workspace_for(true)
    }

    /// A workspace for the sparse path only ([`System::evaluate_sparse`],
    /// [`System::solve_sparse`]): no dense n x n buffers, so its memory grows
    /// linearly with the model (a train of 1000 wagons: 7000 coordinates).
    /// The dense [`System::evaluate`] refuses it.
    pub fn sparse_workspace(&self) -> Workspace {
        self.workspace_for(false)
    }

    /// Element i's reported quantities in `Workspace::outputs`.
    #[inline]
    fn out(&self, i: usize) -> Range<usize> {
        self.out_offsets[i] as usize..self.out_offsets[i + 1] as usize
    }

    /// The constant part of M, row-major n x n (for the trace).
    pub(crate) fn constant_mass_row_major(&self) -> Vec<f64> {
        let n = self.n;
        let mut m = vec![0.0; n * n];
        let (indptr, indices) = (self.pattern.indptr(), self.pattern.indices());
        for i in 0..n {
            for k in indptr.outer_inds_sz(i) {
                m[i * n + indices[k]] = self.m_const_csr[k];
            }
        }
        m
    }

    /// Whether the model is a kinematic tree (URDF joints; `tree.rs`).
    pub fn is_tree(&self) -> bool {
        self.tree.is_some()
    }
}

impl std::fmt::Debug for Workspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Workspace")
            .field("t", &self.t)
            .field("m", &self.m)
            .field("f", &self.f)
            .field("qdd", &self.qdd)
            .finish_non_exhaustive()
    }
}

/// Largest model whose constant part of M is also kept dense (n^2 doubles);
/// above it the dense path scatters the CSR constant part instead.
const DENSE_CONST_MAX: usize = 512;

#[inline]
fn mat3_vec<S: Scalar>(a: &[[f64; 3]; 3], v: [S; 3]) -> [S; 3] {
    let row = |r: &[f64; 3]| v[0] * r[0] + v[1] * r[1] + v[2] * r[2];
    [row(&a[0]), row(&a[1]), row(&a[2])]
}
