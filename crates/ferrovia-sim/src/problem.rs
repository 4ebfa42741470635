//! What an integrator needs from a model: q'' as a function of (t, q, q').

use ferrovia_eom::{System, Workspace};

use crate::{Pattern, SimError};

/// A second-order system q'' = Phi(t, q, q') with n coordinates.
///
/// The integrators see models only through this trait, so they are tested
/// on analytic problems and run unchanged on the builder's M and F
/// ([`EomProblem`]).
pub trait SecondOrder {
    /// Number of coordinates n.
    fn n(&self) -> usize;

    /// q'' at (t, q, q') into `qdd` (all of length n); no allocation.
    fn accelerations(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), SimError>;

    /// The mass-matrix form M q'' = F with its sparsity, for integrators
    /// that factor M - gamma h dF/dq' - (gamma h)^2 dF/dq themselves
    /// ([`crate::Ros2Sparse`]); None (the default) if the problem gives q'' only.
    fn mass_form(&mut self) -> Option<&mut dyn MassForm> {
        None
    }
}

/// A second-order system in mass-matrix form M(t, q, q') q'' = F(t, q, q').
pub trait MassForm {
    /// Every structural non-zero of M, dF/dq and dF/dq' (built once).
    fn pattern(&self) -> &Pattern;

    /// M (values on [`MassForm::pattern`], zero where M itself has no entry)
    /// into `m` and F into `f` at (t, q, q'); no allocation.
    fn mass_and_force(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        m: &mut [f64],
        f: &mut [f64],
    ) -> Result<(), SimError>;
}

/// A compiled model as a [`SecondOrder`] problem: q'' = M^-1 F through
/// [`System::accelerations`] (dense M, faer LU, no allocation).
///
/// The workspace holds the last *evaluation*, which is usually an
/// intermediate stage, not an output state: an observer that wants element
/// forces at an output re-evaluates there with its own workspace.
///
/// Its [`MassForm`] (sparse M from [`System::evaluate_sparse`], F) carries
/// the coupling pattern of the model: coordinates are coupled when they
/// move one body, or bodies loaded by one element; a rigid contact couples
/// everything that loads its support body.
#[derive(Debug)]
pub struct EomProblem<'a> {
    system: &'a System,
    ws: Workspace,
    pattern: Pattern,
    /// Slot in `pattern` of each stored entry of the system's CSR M.
    m_slots: Vec<usize>,
    /// Sparse M and LU ([`System::evaluate_sparse`], [`System::solve_sparse`]).
    sparse: bool,
}

impl<'a> EomProblem<'a> {
    /// Allocates the workspace and builds the coupling pattern once; dense M.
    pub fn new(system: &'a System) -> Self {
        EomProblem::with_workspace(system, system.workspace())
    }

    /// Sparse M (pattern built once), sparse LU reusing its symbolic
    /// factorization, and a workspace without dense n x n buffers: time and
    /// memory per evaluation grow with the non-zeros, for large models.
    pub fn sparse(system: &'a System) -> Self {
        let mut p = EomProblem::with_workspace(system, system.sparse_workspace());
        p.sparse = true;
        p
    }

    fn with_workspace(system: &'a System, ws: Workspace) -> Self {
        let pattern = coupling_pattern(system);
        let m_slots = ws
            .m_sparse
            .iter()
            .map(|(_, (i, j))| {
                pattern
                    .slot(i, j)
                    .expect("the coupling pattern contains every body's block of M")
            })
            .collect();
        EomProblem {
            system,
            ws,
            pattern,
            m_slots,
            sparse: false,
        }
    }

    pub fn system(&self) -> &'a System {
        self.system
    }

    /// Buffers of the last evaluation (M, F, q'', element outputs).
    pub fn workspace(&self) -> &Workspace {
        &self.ws
    }
}

impl SecondOrder for EomProblem<'_> {
    fn n(&self) -> usize {
        self.system.n()
    }

    fn accelerations(
        &mut self,
        t: f64,
        q: &[f64],
        qd: &[f64],
        qdd: &mut [f64],
    ) -> Result<(), SimError> {
        if self.sparse {
            self.system.evaluate_sparse(&mut self.ws, t, q, qd)?;
            self.system.solve_sparse(&mut self.ws)?;
        } else {
            self.system.accelerations(&mut self.ws, t, q, qd)?;
        }
        qdd.copy_from_slice(self.ws.qdd.as_slice());
        Ok(())
    }

    fn mass_form(&mut self) -> Option<&mut dyn MassForm> {
        Some(self)
    }
}

impl MassForm for EomProblem<'_> {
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
        self.system.evaluate_sparse(&mut self.ws, t, q, qd)?;
        m.fill(0.0);
        for (&slot, v) in self.m_slots.iter().zip(self.ws.m_sparse.data()) {
            m[slot] += v;
        }
        f.copy_from_slice(self.ws.f.as_slice());
        Ok(())
    }
}

/// Coordinates coupled through a body, an element's bodies, or the support
/// of a rigid contact (whose reaction N0 sums every wrench on the support):
/// every structural non-zero of M, dF/dq and dF/dq' ([`MassForm::pattern`]
/// of any problem over `system`).
pub fn coupling_pattern(system: &System) -> Pattern {
    if system.model().is_tree() {
        // A kinematic tree's M couples every joint with its ancestors (and the
        // tree System keeps M dense): one group of all coordinates.
        let all: Vec<usize> = (0..system.n()).collect();
        return Pattern::from_groups(system.n(), std::iter::once(all.as_slice()));
    }
    let nb = system.model().bodies.len();
    let coords_of = |bodies: &mut dyn Iterator<Item = usize>| -> Vec<usize> {
        let mut c: Vec<usize> = bodies
            .flat_map(|b| system.body_coordinates(b).iter().copied())
            .collect();
        c.sort_unstable();
        c.dedup();
        c
    };
    let mut groups: Vec<Vec<usize>> = (0..nb)
        .map(|b| system.body_coordinates(b).to_vec())
        .collect();
    let loads: Vec<Vec<usize>> = (system.elements().iter())
        .map(|e| e.bodies().into_iter().flatten().collect())
        .collect();
    // The body-coupling elements loading each body: a reaction's support
    // looks them up (scanning every element per reaction was quadratic,
    // about a second for a 1000-wagon train).
    let mut loading: Vec<Vec<usize>> = Vec::new();
    for (k, e) in system.elements().iter().enumerate() {
        if e.couples_bodies() {
            for &b in &loads[k] {
                if loading.len() <= b {
                    loading.resize(b + 1, Vec::new());
                }
                loading[b].push(k);
            }
        }
    }
    for (k, e) in system.elements().iter().enumerate() {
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
    Pattern::from_groups(system.n(), groups.iter().map(Vec::as_slice))
}
