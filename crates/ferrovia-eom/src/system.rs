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

use std::ops::Range;

use faer::sparse::linalg::lu::{NumericLu, SymbolicLu, factorize_symbolic_lu};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use ferrovia_elements::{
    Context, ForceElement, Functions, Kinematics, Reaction, Untraceable, Wrenches,
};
use ferrovia_expr::{Scalar, Tape};
use ferrovia_model::Model;
use nalgebra::{DMatrix, DVector};
use sprs::{CsMat, TriMat};

use crate::EomError;
use crate::dense::{Blocks, DenseLu};
use crate::kinematics::{Bodies, BodyKinematics};
use crate::schedule::{BLOCK_BODIES, Block, ElementInfo, Schedule};
use crate::trace::{EvalScalar, OwnedBuffers};

/// A reaction-coupled element and where its terms go, while the system is built.
#[derive(Debug, Clone)]
struct ReactionBuild {
    element: usize,
    reaction: Reaction,
    /// Coordinates its unit forces act on (rows of Q_e), ascending.
    rows: Vec<usize>,
    /// Bodies whose unit wrenches it writes.
    bodies: Vec<usize>,
    /// CSR slots of (rows[r], support coords[c]), row-major.
    slots: Vec<usize>,
    /// For each of `bodies`, the position in `rows` of each of its coordinates.
    row_of: Vec<Vec<usize>>,
}

/// A reaction-coupled element for evaluation: its index lists (those of
/// [`ReactionBuild`] and the support's coordinates `cols`) are one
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
    /// Its unit generalized forces Q_e (one per row) in `Buffers::q_unit`.
    q_unit: Seg,
    /// Its g (one per support coordinate) in `Buffers::g`.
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

impl ReactionTerm {
    /// Appends `r`'s lists to `index`; `q_unit` and `g` are the lengths of
    /// the flat workspace arrays so far.
    fn pack(
        r: &ReactionBuild,
        cols: &[usize],
        index: &mut Vec<u32>,
        q_unit: &mut usize,
        g: &mut usize,
    ) -> ReactionTerm {
        let mut push = |xs: &[usize]| {
            let start = index.len();
            index.extend(xs.iter().map(|&x| x as u32));
            Seg::new(start..index.len())
        };
        let rows = push(&r.rows);
        let bodies = push(&r.bodies);
        let row_of = push(&r.row_of.concat());
        let cols = push(cols);
        let slots = push(&r.slots);
        let qu = *q_unit..*q_unit + r.rows.len();
        let gr = *g..*g + cols.r().len();
        (*q_unit, *g) = (qu.end, gr.end);
        ReactionTerm {
            element: r.element,
            reaction: r.reaction,
            rows,
            bodies,
            row_of,
            cols,
            slots,
            q_unit: Seg::new(qu),
            g: Seg::new(gr),
        }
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
    /// Models of tree bodies take the recursive path (`tree.rs`) in every public method.
    tree: Option<crate::tree::TreeSystem>,
}

/// Every buffer an evaluation needs; create with [`System::workspace`].
pub struct Workspace {
    /// [q, t] for expression evaluation (n + 1).
    vars: Vec<f64>,
    /// The kinematics tape's buffer (constants written once).
    tape_buf: Vec<f64>,
    /// q' of the last evaluation of a tree (n); the other models read q' in place.
    qd: Vec<f64>,
    /// Body displacements u_b, twists v_b, bias accelerations a0_b (nbody each).
    pub u: Vec<[f64; 6]>,
    pub v: Vec<[f64; 6]>,
    bias: Vec<[f64; 6]>,
    /// Jacobian columns of all bodies (sum of m_b).
    jac: Vec<[f64; 6]>,
    /// Element wrenches per body (nbody).
    wrench: Vec<[f64; 6]>,
    /// Unit wrenches of reaction elements (nbody).
    unit: Vec<[f64; 6]>,
    /// Unit generalized forces of each reaction element (its rows).
    q_unit: Vec<f64>,
    /// N0 and g (over the support's coordinates) of each reaction element.
    n0: Vec<f64>,
    g: Vec<f64>,
    /// Reported element quantities, concatenated (see `System::forces`).
    pub outputs: Vec<f64>,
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

struct DenseSink<'a>(&'a mut DMatrix<f64>);
impl MatrixSink<f64> for DenseSink<'_> {
    #[inline]
    fn add(&mut self, _slot: usize, i: usize, j: usize, v: f64) {
        self.0[(i, j)] += v;
    }
}

/// CSR values; with `init`, the constant part is copied in block by block
/// (rows just before they are added to, while they are in cache).
struct SparseSink<'a> {
    m: &'a mut [f64],
    init: Option<&'a [f64]>,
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

/// The scalar-dependent buffers of one evaluation, borrowed from a
/// [`Workspace`] (numbers) or from the trace (recorded values).
pub(crate) struct Buffers<'a, S> {
    pub(crate) vars: &'a mut [S],
    pub(crate) tape_buf: &'a mut [S],
    pub(crate) u: &'a mut [[S; 6]],
    pub(crate) v: &'a mut [[S; 6]],
    pub(crate) bias: &'a mut [[S; 6]],
    pub(crate) jac: &'a mut [[S; 6]],
    pub(crate) wrench: &'a mut [[S; 6]],
    pub(crate) unit: &'a mut [[S; 6]],
    pub(crate) q_unit: &'a mut [S],
    pub(crate) n0: &'a mut [S],
    pub(crate) g: &'a mut [S],
    pub(crate) outputs: &'a mut [S],
    pub(crate) f: &'a mut [S],
}

impl Workspace {
    /// The buffers of an evaluation, the dense M and the CSR values of the
    /// sparse M, borrowed together (field by field: swapping `m_sparse` out
    /// for a placeholder would allocate, `CsMat::zero` allocates its indptr).
    fn buffers(&mut self) -> (Buffers<'_, f64>, &mut DMatrix<f64>, &mut [f64]) {
        let b = Buffers {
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
            f: self.f.as_mut_slice(),
        };
        (b, &mut self.m, self.m_sparse.data_mut())
    }
}

/// Per block, the slots of the rows of M it writes first (`first_block`
/// per row) with where their constant values start in a pool that holds
/// equal rows once; consecutive rows merge into one copy.
#[allow(clippy::type_complexity)]
fn pooled_rows(
    pattern: &CsMat<f64>,
    csr: &[f64],
    first_block: &[usize],
    blocks: usize,
) -> (Vec<Vec<(std::ops::Range<usize>, usize)>>, Vec<f64>) {
    let mut init: Vec<Vec<(std::ops::Range<usize>, usize)>> = vec![Vec::new(); blocks];
    let mut pool = Vec::new();
    let mut seen: std::collections::HashMap<Vec<u64>, usize> = Default::default();
    let indptr = pattern.indptr();
    for (i, &k) in first_block.iter().enumerate() {
        let slots = indptr.outer_inds_sz(i);
        let row = &csr[slots.clone()];
        let key = row.iter().map(|x| x.to_bits()).collect();
        let src = *seen.entry(key).or_insert_with(|| {
            pool.extend_from_slice(row);
            pool.len() - row.len()
        });
        match init[k].last_mut() {
            Some((dst, at)) if dst.end == slots.start && *at + dst.len() == src => {
                dst.end = slots.end
            }
            _ => init[k].push((slots, src)),
        }
    }
    (init, pool)
}

fn csr_slot(p: &CsMat<f64>, i: usize, j: usize) -> Option<usize> {
    let indptr = p.indptr();
    let range = indptr.outer_inds_sz(i);
    let idx = &p.indices()[range.clone()];
    idx.binary_search(&j).ok().map(|k| range.start + k)
}

impl System {
    /// Compiles a validated model.
    pub fn new(model: &Model) -> Result<System, EomError> {
        System::with_block_bodies(model, BLOCK_BODIES)
    }

    /// [`System::new`] evaluating `block` bodies at a time (see [`crate::schedule`]).
    pub(crate) fn with_block_bodies(model: &Model, block: usize) -> Result<System, EomError> {
        let block = block.max(1);
        let n = model.n_coordinates();
        let functions = Functions::from_model(model).map_err(|e| EomError::Model(e.to_string()))?;
        let tree = match model.is_tree() {
            true => Some(crate::tree::TreeSystem::new(model)?),
            false => None,
        };
        let mut elements = match tree {
            Some(_) => Vec::new(),
            None => ferrovia_elements::build(model).map_err(|e| EomError::Model(e.to_string()))?,
        };
        let infos: Vec<ElementInfo> = elements
            .iter()
            .map(|e| ElementInfo {
                bodies: e.bodies().into_iter().flatten().collect(),
                couples: e.couples_bodies(),
                support: e.reaction().map(|r| r.support),
            })
            .collect();
        let schedule = Schedule::new(model.bodies.len(), &infos, block);
        let reaction_elements: Vec<usize> = (0..elements.len())
            .filter(|&i| infos[i].support.is_some())
            .collect();
        // One tape per block: its bodies' kinematic coefficients and the time
        // signals of its elements (equal ones once).
        let mut bodies = Vec::with_capacity(model.bodies.len());
        let mut tapes = Vec::with_capacity(schedule.blocks.len());
        let mut buf_len = 0;
        for blk in &schedule.blocks {
            let mut exprs = Vec::new();
            for b in &model.bodies[blk.bodies.clone()] {
                bodies.push(BodyKinematics::compile(&b.joint, &b.name, n, &mut exprs)?);
            }
            let users = blk
                .elements
                .iter()
                .copied()
                .chain(blk.reactions.iter().map(|&r| reaction_elements[r]));
            let mut signals = Vec::new();
            for i in users {
                let first = exprs.len();
                for e in elements[i].signals() {
                    if e.slots().iter().any(|&s| s != 0) {
                        return Err(EomError::Model(format!(
                            "element `{}`: a time signal may depend on t only",
                            elements[i].name()
                        )));
                    }
                    exprs.push(e.with_slots(|_| n));
                }
                signals.push((i, first..exprs.len()));
            }
            let tape = Tape::new(&exprs.iter().collect::<Vec<_>>());
            for b in &mut bodies[blk.bodies.clone()] {
                b.bind(&tape, buf_len);
            }
            for (i, range) in signals {
                if !range.is_empty() {
                    let at: Vec<usize> = range.map(|k| buf_len + tape.root(k)).collect();
                    elements[i].bind_signals(&at);
                }
            }
            let range = buf_len..buf_len + tape.len();
            buf_len = range.end;
            tapes.push((tape, range));
        }
        let mass = model.bodies.iter().map(|b| (b.mass, b.inertia)).collect();
        let mut out_offsets = Vec::with_capacity(elements.len() + 1);
        let mut off = 0;
        for e in &elements {
            out_offsets.push(off as u32);
            off += e.quantities().len();
        }
        out_offsets.push(off as u32);
        let bodies = Bodies::new(&bodies);

        // Reaction elements, in the numbering of the schedule.
        let mut reactions = Vec::new();
        for &ei in &reaction_elements {
            let Some(r) = elements[ei].reaction() else {
                continue;
            };
            let mut bs = infos[ei].bodies.clone();
            bs.sort_unstable();
            bs.dedup();
            let mut rows: Vec<usize> = bs
                .iter()
                .flat_map(|&b| bodies.coords(b).iter().copied())
                .collect();
            rows.sort_unstable();
            rows.dedup();
            let row_of = bs
                .iter()
                .map(|&b| {
                    bodies
                        .coords(b)
                        .iter()
                        .map(|c| rows.partition_point(|r| r < c))
                        .collect()
                })
                .collect();
            reactions.push(ReactionBuild {
                element: ei,
                reaction: r,
                rows,
                bodies: bs,
                slots: Vec::new(),
                row_of,
            });
        }
        // A reaction must not feed another: supports carry only ordinary forces.
        for r in &reactions {
            for other in &reactions {
                if other.element != r.element && other.bodies.contains(&r.reaction.support) {
                    return Err(EomError::Model(format!(
                        "elements `{}` and `{}` both load body `{}`, the support of `{}`: a support may carry only one rigid contact",
                        elements[r.element].name(),
                        elements[other.element].name(),
                        model.bodies[r.reaction.support].name,
                        elements[r.element].name()
                    )));
                }
            }
        }

        // Sparsity pattern, built once.
        let mut tri = TriMat::new((n, n));
        for b in 0..bodies.len() {
            for &i in bodies.coords(b) {
                for &j in bodies.coords(b) {
                    tri.add_triplet(i, j, 0.0);
                }
            }
        }
        for r in &reactions {
            for &i in &r.rows {
                for &j in bodies.coords(r.reaction.support) {
                    tri.add_triplet(i, j, 0.0);
                }
            }
        }
        for i in 0..n {
            tri.add_triplet(i, i, 0.0);
        }
        if tree.is_some() {
            // A tree's M couples every joint with its ancestors: kept dense.
            for i in 0..n {
                for j in 0..n {
                    tri.add_triplet(i, j, 0.0);
                }
            }
        }
        let pattern: CsMat<f64> = tri.to_csr();
        // The first block that writes each row (rows no one writes: block 0).
        let first_block = {
            let mut first = vec![usize::MAX; n];
            for (k, blk) in schedule.blocks.iter().enumerate() {
                let rows = blk.bodies.clone().flat_map(|b| bodies.coords(b).iter());
                let rows = rows.chain(blk.reactions.iter().flat_map(|&r| reactions[r].rows.iter()));
                for &i in rows {
                    first[i] = first[i].min(k);
                }
            }
            first
                .iter()
                .map(|&k| if k == usize::MAX { 0 } else { k })
                .collect::<Vec<_>>()
        };
        let slot = |i, j| {
            csr_slot(&pattern, i, j)
                .ok_or_else(|| EomError::Model("sparsity pattern is inconsistent".into()))
        };
        let (mut body_slots, mut body_slot_at) = (Vec::new(), vec![0]);
        for b in 0..bodies.len() {
            for &i in bodies.coords(b) {
                for &j in bodies.coords(b) {
                    body_slots.push(slot(i, j)?);
                }
            }
            body_slot_at.push(body_slots.len());
        }
        for r in &mut reactions {
            let cols = bodies.coords(r.reaction.support);
            let mut s = Vec::with_capacity(r.rows.len() * cols.len());
            for &i in &r.rows {
                for &j in cols {
                    s.push(slot(i, j)?);
                }
            }
            r.slots = s;
        }
        let varying = (0..bodies.len())
            .map(|b| !bodies.constant_jacobian(b))
            .collect();
        let mut reaction_index = Vec::new();
        let (mut n_q_unit, mut n_g) = (0, 0);
        let reactions = reactions
            .iter()
            .map(|r| {
                let cols = bodies.coords(r.reaction.support);
                ReactionTerm::pack(r, cols, &mut reaction_index, &mut n_q_unit, &mut n_g)
            })
            .collect();
        let sp_symbolic = {
            let (indptr, indices) = (pattern.indptr(), pattern.indices());
            let a = SymbolicSparseColMatRef::new_checked(n, n, indptr.raw_storage(), None, indices);
            factorize_symbolic_lu(a, Default::default())
                .map_err(|e| EomError::Model(format!("symbolic sparse LU: {e:?}")))?
        };
        let blocks = Blocks::of_pattern(n, pattern.indptr().raw_storage(), pattern.indices());
        let mut system = System {
            model: model.clone(),
            n,
            bodies,
            tapes,
            mass,
            elements,
            functions,
            out_offsets,
            reactions,
            reaction_index,
            schedule,
            m_init: Vec::new(),
            m_const_rows: Vec::new(),
            pattern,
            body_slots,
            body_slot_at,
            varying,
            m_const: None,
            m_const_csr: Vec::new(),
            sp_symbolic,
            blocks,
            tree,
        };
        // The constant part of M, from the constant Jacobians (no workspace:
        // a dense one would be n x n).
        let jac = system.bodies.initial_jacobian::<f64>();
        let mut csr = vec![0.0; system.pattern.nnz()];
        let mut dense = (n <= DENSE_CONST_MAX).then(|| DMatrix::zeros(n, n));
        for b in 0..system.bodies.len() {
            if system.bodies.constant_jacobian(b) {
                system.assemble_body(
                    b,
                    &jac,
                    &mut SparseSink {
                        m: &mut csr,
                        init: None,
                    },
                );
                if let Some(m) = dense.as_mut() {
                    system.assemble_body(b, &jac, &mut DenseSink(m));
                }
            }
        }
        (system.m_init, system.m_const_rows) = pooled_rows(
            &system.pattern,
            &csr,
            &first_block,
            system.schedule.blocks.len(),
        );
        system.m_const = dense;
        system.m_const_csr = csr;
        Ok(system)
    }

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
        self.bodies.coords(b)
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

    /// The scalar-dependent buffers of an evaluation, sized for this system.
    pub(crate) fn owned_buffers<S: Scalar>(&self) -> OwnedBuffers<S> {
        let (n, nb, z) = (self.n, self.bodies.len(), S::c(0.0));
        OwnedBuffers {
            vars: vec![z; n + 1],
            tape_buf: self.tape_buffer(),
            u: vec![[z; 6]; nb],
            v: vec![[z; 6]; nb],
            bias: vec![[z; 6]; nb],
            jac: self.bodies.initial_jacobian(),
            wrench: vec![[z; 6]; nb],
            unit: vec![[z; 6]; nb],
            q_unit: vec![z; self.reactions.last().map_or(0, |r| r.q_unit.r().end)],
            n0: vec![z; self.reactions.len()],
            g: vec![z; self.reactions.last().map_or(0, |r| r.g.r().end)],
            outputs: vec![z; self.out_offsets[self.elements.len()] as usize],
            f: vec![z; n],
        }
    }

    /// Element i's reported quantities in `Workspace::outputs`.
    #[inline]
    fn out(&self, i: usize) -> Range<usize> {
        self.out_offsets[i] as usize..self.out_offsets[i + 1] as usize
    }

    /// The buffer of all block tapes, constants in place.
    fn tape_buffer<S: Scalar>(&self) -> Vec<S> {
        let len = self.tapes.last().map_or(0, |(_, r)| r.end);
        let mut buf = vec![S::c(0.0); len];
        for (tape, range) in &self.tapes {
            tape.init(&mut buf[range.clone()]);
        }
        buf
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

    fn workspace_for(&self, dense: bool) -> Workspace {
        let n = self.n;
        let nd = if dense { n } else { 0 };
        let par = faer::Par::Seq;
        let b = self.owned_buffers::<f64>();
        let sp_req = self
            .sp_symbolic
            .factorize_numeric_lu_scratch::<f64>(par, Default::default())
            .or(self.sp_symbolic.solve_in_place_scratch::<f64>(1, par));
        Workspace {
            vars: b.vars,
            tape_buf: b.tape_buf,
            qd: vec![0.0; n],
            u: b.u,
            v: b.v,
            bias: b.bias,
            jac: b.jac,
            wrench: b.wrench,
            unit: b.unit,
            q_unit: b.q_unit,
            n0: b.n0,
            g: b.g,
            outputs: b.outputs,
            f: DVector::from_vec(b.f),
            m: DMatrix::zeros(nd, nd),
            qdd: DVector::zeros(n),
            m_sparse: self.pattern.clone(),
            lu: DenseLu::new(nd),
            sp_numeric: NumericLu::new(),
            sp_stack: faer::dyn_stack::MemBuffer::new(sp_req),
            block: self
                .blocks
                .as_ref()
                .map_or((Vec::new(), Vec::new()), Blocks::scratch),
            t: 0.0,
            tree: self.tree.as_ref().map(crate::tree::TreeSystem::buffers),
        }
    }

    fn check_len(&self, q: &[f64], qd: &[f64]) -> Result<(), EomError> {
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
        let (mut b, m, _) = ws.buffers();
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
        self.evaluate_into(&mut b, t, q, qd, &mut DenseSink(m))
            .map_err(|e| EomError::Model(e.to_string()))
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
        let (mut b, _, m) = ws.buffers();
        let init = Some(self.m_const_rows.as_slice());
        self.evaluate_into(&mut b, t, q, qd, &mut SparseSink { m, init })
            .map_err(|e| EomError::Model(e.to_string()))
    }

    /// Kinematics, element forces, F, the reaction terms N0, g, Q_e, and the
    /// varying part of M added into `sink` (which holds the constant part).
    /// Generic: numbers for [`System::evaluate`], recorded values for
    /// [`System::trace`]. Runs block by block ([`crate::schedule`]).
    pub(crate) fn evaluate_into<S: EvalScalar>(
        &self,
        ws: &mut Buffers<'_, S>,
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
        ws.f.fill(zero);
        for &i in &self.schedule.global {
            let out = &mut ws.outputs[self.out(i)];
            let cx = Context {
                t,
                kin: Kinematics { u: ws.u, v: ws.v },
                functions,
                signals: ws.tape_buf,
            };
            S::apply(
                self.elements[i].as_ref(),
                &cx,
                &mut Wrenches { w: ws.wrench },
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
            S::eval_tape(tape, ws.vars, functions, &mut ws.tape_buf[range.clone()]);
            sink.init(m_init);
            self.evaluate_block(block, ws, t, qd, sink)?;
        }
        Ok(())
    }

    /// One block of [`System::evaluate_into`], in the order of the passes
    /// it replaces: kinematics, elements, reaction terms, F, M.
    fn evaluate_block<S: EvalScalar>(
        &self,
        block: &Block,
        ws: &mut Buffers<'_, S>,
        t: S,
        qd: &[S],
        sink: &mut impl MatrixSink<S>,
    ) -> Result<(), Untraceable> {
        let functions = &self.functions;
        for b in block.bodies.clone() {
            self.bodies.eval(
                b,
                ws.vars,
                ws.tape_buf,
                qd,
                &mut ws.u[b],
                &mut ws.v[b],
                &mut ws.bias[b],
                &mut ws.jac[self.bodies.cols(b)],
            );
        }
        let zero = S::c(0.0);
        let kin = Kinematics { u: ws.u, v: ws.v };
        let cx = Context {
            t,
            kin,
            functions,
            signals: ws.tape_buf,
        };
        let mut wr = Wrenches { w: ws.wrench };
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
            S::apply(e, &cx, &mut Wrenches { w: ws.unit }, out)?;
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
                ws.f[c] += (0..6).map(|k| col[k] * net[k]).sum::<S>();
            }
        }
        for &r in &block.reactions {
            let term = &self.reactions[r];
            let qu = &ws.q_unit[term.q_unit.r()];
            for (&c, &u) in index[term.rows.r()].iter().zip(qu) {
                ws.f[c as usize] += u * ws.n0[r];
            }
        }
        // M += J^T M_b J of the varying bodies - Q_e g^T.
        for b in block.bodies.clone() {
            if self.varying[b] {
                self.assemble_body(b, ws.jac, sink);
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
    fn assemble_body<S: Scalar>(&self, b: usize, jac: &[[S; 6]], sink: &mut impl MatrixSink<S>) {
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
    /// pivoting, in place, no allocation) and completes reaction outputs.
    pub fn solve(&self, ws: &mut Workspace) -> Result<(), EomError> {
        let n = self.n;
        if ws.lu.n() != n {
            return Err(EomError::SparseWorkspace);
        }
        ws.qdd.as_mut_slice().copy_from_slice(ws.f.as_slice());
        if !ws.lu.solve(ws.m.as_slice(), ws.qdd.as_mut_slice()) {
            return Err(EomError::Singular { t: ws.t });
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
        ws.qdd.copy_from(&ws.f);
        if let Some(blocks) = &self.blocks {
            let (a, b) = (&mut ws.block.0, &mut ws.block.1);
            let x = ws.qdd.as_mut_slice();
            if !blocks.solve(ws.m_sparse.data(), ws.f.as_slice(), x, (a, b)) {
                return Err(singular);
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
            return Err(singular);
        }
        self.finish_reactions(ws);
        Ok(())
    }

    fn finish_reactions(&self, ws: &mut Workspace) {
        let qdd = ws.qdd.as_slice();
        self.finish_reaction_outputs(&ws.n0, &ws.g, qdd, &mut ws.outputs)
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

    /// Reported quantities of every element after the last solve:
    /// (element name, [(quantity, value)]).
    pub fn forces<'a>(
        &'a self,
        ws: &'a Workspace,
    ) -> impl Iterator<Item = (&'a str, Vec<(&'static str, f64)>)> + 'a {
        self.elements.iter().enumerate().map(move |(i, e)| {
            let vals = &ws.outputs[self.out(i)];
            (
                e.name(),
                e.quantities()
                    .iter()
                    .copied()
                    .zip(vals.iter().copied())
                    .collect(),
            )
        })
    }

    /// One reported quantity by element and quantity name.
    pub fn force(&self, ws: &Workspace, element: &str, quantity: &str) -> Option<f64> {
        let i = self.elements.iter().position(|e| e.name() == element)?;
        let k = self.elements[i]
            .quantities()
            .iter()
            .position(|q| *q == quantity)?;
        Some(ws.outputs[self.out(i).start + k])
    }

    /// The tree path of [`System::evaluate`]: M by CRBA, F = -(C q' + g) + joint dynamics.
    fn evaluate_tree(
        &self,
        tree: &crate::tree::TreeSystem,
        ws: &mut Workspace,
        t: f64,
        q: &[f64],
        qd: &[f64],
    ) -> Result<(), EomError> {
        let b = ws
            .tree
            .as_ref()
            .ok_or_else(|| EomError::Model("the workspace was made by another system".into()))?;
        tree.evaluate(b, q, qd, &mut ws.m, &mut ws.f);
        ws.t = t;
        ws.vars[..self.n].copy_from_slice(q);
        ws.vars[self.n] = t;
        ws.qd.copy_from_slice(qd);
        Ok(())
    }

    /// Kinetic energy sum_b (m v.v + omega.I omega)/2 of the last evaluation.
    pub fn kinetic_energy(&self, ws: &Workspace) -> f64 {
        if let (Some(tree), Some(b)) = (&self.tree, &ws.tree) {
            return tree.kinetic_energy(b, &ws.vars[..self.n], &ws.qd);
        }
        self.mass
            .iter()
            .zip(&ws.v)
            .map(|((m, i), v)| {
                let om = [v[3], v[4], v[5]];
                0.5 * m * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
                    + 0.5 * ferrovia_elements::dot(om, mat3_vec(i, om))
            })
            .sum()
    }

    /// Potential energy of all elements (gravity included) at the last evaluation.
    pub fn potential_energy(&self, ws: &Workspace) -> f64 {
        if let (Some(tree), Some(b)) = (&self.tree, &ws.tree) {
            return tree.potential_energy(b, &ws.vars[..self.n]);
        }
        let cx = Context {
            t: ws.t,
            kin: Kinematics { u: &ws.u, v: &ws.v },
            functions: &self.functions,
            signals: &ws.tape_buf,
        };
        self.elements.iter().map(|e| e.potential_energy(&cx)).sum()
    }

    /// Power of each element's forces on the bodies (W) at the last
    /// evaluation; for reaction elements, per unit reaction times its N.
    /// Allocates: a diagnostic, not for the hot path.
    pub fn element_powers(&self, ws: &Workspace) -> Vec<(String, f64)> {
        if let Some(tree) = &self.tree {
            return tree.powers(&ws.qd);
        }
        let cx = Context {
            t: ws.t,
            kin: Kinematics { u: &ws.u, v: &ws.v },
            functions: &self.functions,
            signals: &ws.tape_buf,
        };
        let mut out = Vec::with_capacity(self.elements.len());
        let mut w = vec![[0.0; 6]; self.bodies.len()];
        for (i, e) in self.elements.iter().enumerate() {
            for x in w.iter_mut() {
                *x = [0.0; 6];
            }
            let mut o = vec![0.0; e.quantities().len()];
            e.apply(&cx, &mut Wrenches { w: &mut w }, &mut o);
            let scale = if e.reaction().is_some() {
                ws.outputs[self.out(i).start]
            } else {
                1.0
            };
            let p: f64 = w
                .iter()
                .zip(&ws.v)
                .map(|(wb, vb)| (0..6).map(|k| wb[k] * vb[k]).sum::<f64>())
                .sum();
            out.push((e.name().to_string(), p * scale));
        }
        out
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

#[cfg(test)]
mod tests {
    use super::System;

    /// Wagons share the columns of their equal constant Jacobians (the
    /// body and the two wheelsets): a train of 12 has the one wagon's
    /// Jacobian array plus the varying columns of 11 more. (That the
    /// shared values are right: `tests/train_sparse.rs`, a train against
    /// its wagons one by one.)
    #[test]
    fn equal_constant_jacobians_and_rows_of_m_are_stored_once() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../models/freight-train.yaml"
        );
        let system = |n: f64| {
            let (model, _) =
                ferrovia_model::load_model(std::path::Path::new(path), &[("n_wagons".into(), n)])
                    .unwrap_or_else(|r| panic!("{}", r.render()));
            System::new(&model).expect("system")
        };
        let (one, twelve) = (system(1.0), system(12.0));
        let varying: usize = (0..one.bodies.len())
            .filter(|&b| one.varying[b])
            .map(|b| one.bodies.cols(b).len())
            .sum();
        assert!(varying > 0);
        let cols = |s: &System| s.owned_buffers::<f64>().jac.len();
        assert_eq!(cols(&twelve), cols(&one) + 11 * varying);
        let all: usize = (0..one.bodies.len())
            .map(|b| one.bodies.coords(b).len())
            .sum();
        assert!(cols(&one) < all, "the two wheelsets share theirs");
        // And the constant rows of M, copied into every evaluation from a
        // pool that holds equal rows once: the wagon's serve the train.
        assert_eq!(one.m_const_rows.len(), one.m_const_csr.len());
        assert_eq!(twelve.m_const_rows.len(), one.m_const_rows.len());
    }

    /// Any block size gives the pass-by-pass result (one block): a train of
    /// 12 wagons (60 bodies) with its couplers engaged in tension and
    /// compression, blocks of 1 to 30 bodies, so that links, rigid contacts
    /// and gravity cross block boundaries in every way.
    #[test]
    fn every_block_size_evaluates_as_one_block() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../models/freight-train.yaml"
        );
        let (model, _) =
            ferrovia_model::load_model(std::path::Path::new(path), &[("n_wagons".into(), 12.0)])
                .unwrap_or_else(|r| panic!("{}", r.render()));
        let n = model.n_coordinates();
        let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
        for (i, c) in model.coordinates.iter().enumerate() {
            let w = i as f64 / 7.0;
            if c.ends_with(".x") {
                q[i] = 0.03 * (w * 1.7).sin();
                qd[i] = 20.0 + 0.3 * w.cos();
            } else {
                q[i] = 1e-3 * (w + i as f64).sin();
                qd[i] = 1e-2 * (w - i as f64).cos() + if c.contains("phik") { 43.0 } else { 0.0 };
            }
        }
        let run = |block: usize| {
            let system = System::with_block_bodies(&model, block).expect("system");
            let mut ws = system.sparse_workspace();
            system
                .evaluate_sparse(&mut ws, 3.0, &q, &qd)
                .expect("evaluates");
            system.solve_sparse(&mut ws).expect("solves");
            (system, ws)
        };
        let (one, reference) = run(64);
        assert_eq!(one.schedule.blocks.len(), 1);
        let coupler = |i: usize| one.force(&reference, &format!("coupler{i}"), "force");
        let forces: Vec<f64> = (1..12).filter_map(coupler).collect();
        assert_eq!(forces.len(), 11);
        assert!(forces.iter().any(|&f| f > 1e3) && forces.iter().any(|&f| f < -1e3));
        let close = |a: &[f64], b: &[f64], what: &str, block: usize| {
            let scale = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (k, (x, y)) in a.iter().zip(b).enumerate() {
                assert!(
                    (x - y).abs() <= 1e-13 * scale,
                    "blocks of {block}: {what}[{k}] {x} vs {y}"
                );
            }
        };
        for block in [1, 2, 3, 5, 7, 13, 30] {
            let (system, ws) = run(block);
            assert_eq!(system.schedule.blocks.len(), 60usize.div_ceil(block));
            close(ws.m_sparse.data(), reference.m_sparse.data(), "M", block);
            close(ws.f.as_slice(), reference.f.as_slice(), "F", block);
            close(&ws.outputs, &reference.outputs, "outputs", block);
            close(ws.qdd.as_slice(), reference.qdd.as_slice(), "q''", block);
        }
    }
}
