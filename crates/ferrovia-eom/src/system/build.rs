//! Building a [`System`]: the schedule, the block tapes, the reaction
//! terms, the sparsity pattern and the constant part of M, once.

use faer::sparse::SymbolicSparseColMatRef;
use faer::sparse::linalg::lu::{NumericLu, factorize_symbolic_lu};
use ferrovia_elements::{Functions, Reaction};
use ferrovia_expr::{Scalar, Tape};
use ferrovia_model::Model;
use nalgebra::{DMatrix, DVector};
use sprs::{CsMat, TriMat};

use super::evaluate::{DenseSink, SparseSink};
use super::{Buffers, DENSE_CONST_MAX, ReactionTerm, Seg, System, Workspace};
use crate::EomError;
use crate::dense::{Blocks, DenseLu};
use crate::kinematics::{Bodies, BodyKinematics};
use crate::schedule::{BLOCK_BODIES, ElementInfo, Schedule};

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
        let functions = Functions::from_model(model)?;
        let tree = match model.is_tree() {
            true => Some(crate::tree::TreeSystem::new(model)?),
            false => None,
        };
        let mut elements = match tree {
            Some(_) => Vec::new(),
            None => ferrovia_elements::build(model)?,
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
                        return Err(EomError::SignalDependsOnState {
                            element: elements[i].name().to_string(),
                        });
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
                    return Err(EomError::SharedSupport {
                        element: elements[r.element].name().to_string(),
                        other: elements[other.element].name().to_string(),
                        support: model.bodies[r.reaction.support].name.clone(),
                    });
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
        let slot = |i, j| csr_slot(&pattern, i, j).ok_or(EomError::Pattern);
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
                .map_err(|e| EomError::SymbolicLu(format!("{e:?}")))?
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
            diagonal: None,
            tree,
            rails: crate::rail::Rails::new(model),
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
        // Unit modal mass: the identity on every rail coordinate.
        for c in system.rails.coordinates().collect::<Vec<_>>() {
            csr[csr_slot(&system.pattern, c, c).ok_or(EomError::Pattern)?] += 1.0;
            if let Some(m) = dense.as_mut() {
                m[(c, c)] += 1.0;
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
        system.diagonal = system.diagonal_slots();
        Ok(system)
    }

    /// The CSR slot of each m_ii when M is diagonal at every state, found
    /// once from the pattern and the constant part: no rigid contact adds
    /// its coupling term, no body whose Jacobian depends on the state has
    /// more than one coordinate, and every off-diagonal constant entry is
    /// exactly zero (bodies at their centres of mass, principal axes, small
    /// displacements: the trailer car). None otherwise.
    fn diagonal_slots(&self) -> Option<Vec<u32>> {
        if self.tree.is_some() || !self.reactions.is_empty() {
            return None;
        }
        let varying_coupled =
            (0..self.bodies.len()).any(|b| self.varying[b] && self.bodies.coords(b).len() > 1);
        if varying_coupled || self.pattern.nnz() > u32::MAX as usize {
            return None;
        }
        let indptr = self.pattern.indptr();
        let (indptr, indices) = (indptr.raw_storage(), self.pattern.indices());
        let mut slots = Vec::with_capacity(self.n);
        for (i, row) in indptr.windows(2).enumerate() {
            let mut diag = None;
            let entries = indices[row[0]..row[1]]
                .iter()
                .zip(&self.m_const_csr[row[0]..row[1]]);
            for (k, (&j, &m)) in (row[0]..).zip(entries) {
                if j == i {
                    diag = Some(k as u32);
                } else if m != 0.0 {
                    // NaN included: only an exact zero stays out of the solve.
                    return None;
                }
            }
            slots.push(diag?);
        }
        Some(slots)
    }

    /// The scalar-dependent buffers of an evaluation, sized for this system
    /// (numbers for a [`Workspace`], recorded values for the trace).
    pub(crate) fn owned_buffers<S: Scalar>(&self) -> Buffers<S> {
        let (n, nb, z) = (self.n, self.bodies.len(), S::c(0.0));
        Buffers {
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
        }
    }

    /// The buffer of all block tapes, constants in place.
    pub(super) fn tape_buffer<S: Scalar>(&self) -> Vec<S> {
        let len = self.tapes.last().map_or(0, |(_, r)| r.end);
        let mut buf = vec![S::c(0.0); len];
        for (tape, range) in &self.tapes {
            tape.init(&mut buf[range.clone()]);
        }
        buf
    }

    pub(super) fn workspace_for(&self, dense: bool) -> Workspace {
        let n = self.n;
        let nd = if dense { n } else { 0 };
        let par = faer::Par::Seq;
        let sp_req = self
            .sp_symbolic
            .factorize_numeric_lu_scratch::<f64>(par, Default::default())
            .or(self.sp_symbolic.solve_in_place_scratch::<f64>(1, par));
        Workspace {
            eval: self.owned_buffers(),
            qd: vec![0.0; n],
            f: DVector::zeros(n),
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

    /// Groups of coordinates coupled through one body, the bodies of one
    /// element, or the support of a rigid contact (whose reaction N0 sums
    /// every wrench on the support): every structural non-zero of M,
    /// dF/dq and dF/dq' lies in a block `group x group` or on the
    /// diagonal. An integrator's sparse Jacobian pattern is their union
    /// (`ferrovia_sim::Pattern::from_groups`). Built on request, once per
    /// problem; allocates.
    pub fn coupling_groups(&self) -> Vec<Vec<usize>> {
        if self.is_tree() {
            // A kinematic tree's M couples every joint with its ancestors (and the
            // tree System keeps M dense): one group of all coordinates.
            return vec![(0..self.n).collect()];
        }
        let nb = self.model.bodies.len();
        let coords_of = |bodies: &mut dyn Iterator<Item = usize>| -> Vec<usize> {
            let mut c: Vec<usize> = bodies
                .flat_map(|b| self.body_coordinates(b).iter().copied())
                .collect();
            c.sort_unstable();
            c.dedup();
            c
        };
        let mut groups: Vec<Vec<usize>> =
            (0..nb).map(|b| self.body_coordinates(b).to_vec()).collect();
        groups.extend(self.rails.internal_groups());
        let loads: Vec<Vec<usize>> = (self.elements.iter())
            .map(|e| e.bodies().into_iter().flatten().collect())
            .collect();
        // The body-coupling elements loading each body: a reaction's support
        // looks them up (scanning every element per reaction was quadratic,
        // about a second for a 1000-wagon train).
        let mut loading: Vec<Vec<usize>> = Vec::new();
        for (k, e) in self.elements.iter().enumerate() {
            if e.couples_bodies() {
                for &b in &loads[k] {
                    if loading.len() <= b {
                        loading.resize(b + 1, Vec::new());
                    }
                    loading[b].push(k);
                }
            }
        }
        for (k, e) in self.elements.iter().enumerate() {
            if !e.couples_bodies() {
                continue;
            }
            let mut all = loads[k].clone();
            if let Some(r) = e.reaction() {
                all.push(r.support);
                for &other in loading.get(r.support).map_or(&[][..], Vec::as_slice) {
                    all.extend_from_slice(&loads[other]);
                }
            }
            groups.push(coords_of(&mut all.into_iter()));
        }
        groups
    }
}
