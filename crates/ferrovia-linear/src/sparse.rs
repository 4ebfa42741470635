//! Eigenmodes of large models without a dense A: shift-invert Arnoldi on
//! the sparse linearisation.
//!
//! For a real shift sigma, (A - sigma I)^-1 [u; v] = [a; b] with
//!
//! ```text
//! (K + sigma C + sigma^2 M) a = -(M v + (C + sigma M) u),   b = u + sigma a
//! ```
//!
//! so one sparse LU of the n x n matrix P(sigma) = K + sigma C + sigma^2 M
//! (faer, fill-reducing ordering, partial pivoting) applies the operator;
//! the 2n x 2n A is never formed. Its eigenvalues theta = 1/(lambda - sigma)
//! are largest for the lambda nearest sigma, which Arnoldi finds first.
//! Arnoldi (modified Gram-Schmidt, twice, so the basis stays orthonormal)
//! builds an m-dimensional Krylov basis V and Hessenberg H; the Ritz pairs
//! come from faer's dense eigensolver on H, and a pair counts as converged
//! when its residual |h_{m+1,m}| |y_m| is below `tol` |theta|. While
//! fewer than the wanted pairs converge, the run restarts (explicitly) from
//! the sum of the wanted Ritz vectors with a larger basis.

use faer::prelude::*;
use faer::sparse::{SparseColMat, Triplet};
use ferrovia_eom::{SparseLinearization, System};
use sprs::CsMat;

use crate::LinearError;
use crate::modes::{Mode, ShapeMetrics, sort_modes};

/// What [`sparse_modes`] computes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SparseOptions {
    /// The real shift sigma (1/s): eigenvalues nearest it are found. Not an
    /// eigenvalue itself (then P(sigma) is singular); the default, -1 1/s,
    /// sits next to the rigid modes without hitting them.
    pub shift: f64,
    /// Eigenvalues of A to find (conjugates counted apart), nearest first.
    pub count: usize,
    /// If set, every eigenvalue with |lambda| / 2 pi below this (Hz, the
    /// undamped natural frequency) instead: `count` is the first guess,
    /// doubled until the farthest converged eigenvalue is outside.
    pub below_hz: Option<f64>,
    /// Relative residual of a converged Ritz pair.
    pub tol: f64,
    /// Arnoldi runs per attempt before giving up.
    pub restarts: usize,
}

impl Default for SparseOptions {
    fn default() -> Self {
        SparseOptions {
            shift: -1.0,
            count: 20,
            below_hz: None,
            tol: 1e-10,
            restarts: 8,
        }
    }
}

/// M, C, K as faer triplets summed into one CSC matrix.
fn combine(
    n: usize,
    parts: &[(&CsMat<f64>, f64)],
) -> Result<SparseColMat<usize, f64>, LinearError> {
    let mut entries = std::collections::BTreeMap::<(usize, usize), f64>::new();
    for (m, w) in parts {
        if *w == 0.0 {
            continue;
        }
        for (v, (i, j)) in m.iter() {
            *entries.entry((i, j)).or_insert(0.0) += w * v;
        }
    }
    let triplets: Vec<Triplet<usize, usize, f64>> = entries
        .into_iter()
        .map(|((i, j), v)| Triplet::new(i, j, v))
        .collect();
    SparseColMat::try_new_from_triplets(n, n, &triplets)
        .map_err(|e| LinearError::Eigen(format!("sparse matrix: {e:?}")))
}

/// y = M x for a CSR matrix.
fn mul(m: &CsMat<f64>, x: &[f64], y: &mut [f64]) {
    y.fill(0.0);
    for (v, (i, j)) in m.iter() {
        y[i] += v * x[j];
    }
}

/// The shift-inverted operator (A - sigma I)^-1 on [q, q'].
struct ShiftInvert<'a> {
    n: usize,
    sigma: f64,
    lin: &'a SparseLinearization,
    lu: faer::sparse::linalg::solvers::Lu<usize, f64>,
    /// C + sigma M.
    c_sigma: CsMat<f64>,
    rhs: Mat<f64>,
    tmp: Vec<f64>,
}

impl<'a> ShiftInvert<'a> {
    fn new(lin: &'a SparseLinearization, sigma: f64) -> Result<Self, LinearError> {
        let n = lin.m.rows();
        let p = combine(
            n,
            &[(&lin.k, 1.0), (&lin.c, sigma), (&lin.m, sigma * sigma)],
        )?;
        let lu = p.sp_lu().map_err(|e| {
            LinearError::Eigen(format!(
                "K + sigma C + sigma^2 M is singular at the shift {sigma} 1/s ({e:?}); hint: choose another --shift"
            ))
        })?;
        let c_sigma = &lin.c + &lin.m.map(|v| sigma * v);
        Ok(ShiftInvert {
            n,
            sigma,
            lin,
            lu,
            c_sigma,
            rhs: Mat::zeros(n, 1),
            tmp: vec![0.0; n],
        })
    }

    fn apply(&mut self, x: &[f64], y: &mut [f64]) {
        let n = self.n;
        let (u, v) = x.split_at(n);
        mul(&self.lin.m, v, &mut self.tmp);
        for i in 0..n {
            self.rhs[(i, 0)] = -self.tmp[i];
        }
        mul(&self.c_sigma, u, &mut self.tmp);
        for i in 0..n {
            self.rhs[(i, 0)] -= self.tmp[i];
        }
        self.lu.solve_in_place(self.rhs.as_mut());
        for i in 0..n {
            let a = self.rhs[(i, 0)];
            y[i] = a;
            y[n + i] = u[i] + self.sigma * a;
        }
    }
}

/// A converged eigenpair of A: lambda and x = [phi, lambda phi].
struct Pair {
    lambda: c64,
    x: Vec<c64>,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Removes from `w` its components along the orthonormal `basis` (twice,
/// modified Gram-Schmidt); the coefficients are added to `coef` if given.
fn orthogonalise(w: &mut [f64], basis: &[Vec<f64>], mut coef: Option<&mut [f64]>) {
    for _ in 0..2 {
        for (i, b) in basis.iter().enumerate() {
            let c = dot(w, b);
            if let Some(h) = coef.as_deref_mut() {
                h[i] += c;
            }
            for (wk, bk) in w.iter_mut().zip(b) {
                *wk -= c * bk;
            }
        }
    }
}

/// The operator restricted to the state components that are not free and
/// projected off the locked invariant subspace `locked`.
fn apply_projected(
    op: &mut ShiftInvert<'_>,
    free: &[bool],
    locked: &[Vec<f64>],
    x: &[f64],
    y: &mut [f64],
) {
    op.apply(x, y);
    for (v, &f) in y.iter_mut().zip(free) {
        if f {
            *v = 0.0;
        }
    }
    orthogonalise(y, locked, None);
}

/// One Arnoldi run of dimension up to `m` from `start` (orthogonal to
/// `locked`): the Ritz values theta with their Ritz vectors (real and
/// imaginary part) and convergence, by |theta| descending.
#[allow(clippy::type_complexity)]
fn arnoldi(
    op: &mut ShiftInvert<'_>,
    free: &[bool],
    locked: &[Vec<f64>],
    start: &[f64],
    m: usize,
    tol: f64,
) -> Result<Vec<(c64, Vec<f64>, Vec<f64>, bool)>, LinearError> {
    let dim = start.len();
    let mut basis: Vec<Vec<f64>> = Vec::with_capacity(m + 1);
    let norm = dot(start, start).sqrt();
    basis.push(start.iter().map(|x| x / norm).collect());
    let mut h = Mat::<f64>::zeros(m + 1, m);
    let mut w = vec![0.0; dim];
    let mut col = vec![0.0; m + 1];
    let mut size = m;
    for j in 0..m {
        apply_projected(op, free, locked, &basis[j], &mut w);
        let scale = dot(&w, &w).sqrt();
        col.fill(0.0);
        orthogonalise(&mut w, &basis, Some(&mut col));
        for (i, c) in col.iter().take(basis.len()).enumerate() {
            h[(i, j)] = *c;
        }
        let beta = dot(&w, &w).sqrt();
        if beta <= 1e-12 * scale.max(f64::MIN_POSITIVE) {
            // An invariant subspace, up to beta: the residuals below keep
            // beta (not 0), so that a Ritz value much smaller than the
            // operator's norm (a fast mode's theta) is not taken as
            // converged on a subspace that is invariant only to rounding.
            h[(j + 1, j)] = beta;
            size = j + 1;
            break;
        }
        h[(j + 1, j)] = beta;
        basis.push(w.iter().map(|x| x / beta).collect());
    }
    let hm = h.submatrix(0, 0, size, size).to_owned();
    let evd = hm
        .eigen()
        .map_err(|e| LinearError::Eigen(format!("Hessenberg eigensolver: {e:?}")))?;
    let s = evd.S().column_vector();
    let y = evd.U();
    let tail = h[(size, size - 1)];
    let mut out = Vec::with_capacity(size);
    for k in 0..size {
        let theta = s[k];
        let ynorm = (0..size).map(|i| y[(i, k)].norm_sqr()).sum::<f64>().sqrt();
        let residual = tail.abs() * y[(size - 1, k)].norm() / ynorm;
        let converged = residual <= tol * theta.norm();
        let (mut re, mut im) = (vec![0.0; dim], vec![0.0; dim]);
        for (i, b) in basis.iter().take(size).enumerate() {
            let c = y[(i, k)];
            for ((r, m), bk) in re.iter_mut().zip(im.iter_mut()).zip(b) {
                *r += c.re * bk;
                *m += c.im * bk;
            }
        }
        out.push((theta, re, im, converged));
    }
    out.sort_by(|a, b| b.0.norm().total_cmp(&a.0.norm()));
    Ok(out)
}

/// Locks a converged Ritz pair: its real and imaginary parts, orthogonalised
/// against `locked`, if they extend it to an invariant subspace of the
/// operator to `INVARIANT_TOL` |theta|. A single Krylov space sees one copy
/// of a repeated eigenvalue; the further "copies" it reports lie almost in
/// the span of the first, and what is left after orthogonalisation is
/// rounding noise (1e-6 of the vector, say) that would put a spurious
/// eigenvalue into T = Q^T Op Q. Such a pair is not locked: the next run,
/// projected off the locked subspace, finds the true next copy.
fn lock_pair(
    op: &mut ShiftInvert<'_>,
    free: &[bool],
    locked: &mut Vec<Vec<f64>>,
    theta: c64,
    parts: [&Vec<f64>; 2],
) {
    let before = locked.len();
    for v in parts {
        let mut v = v.clone();
        let n0 = dot(&v, &v).sqrt();
        orthogonalise(&mut v, locked, None);
        let n1 = dot(&v, &v).sqrt();
        if n1 > 1e-8 * n0 && n1 > 0.0 {
            locked.push(v.iter().map(|x| x / n1).collect());
        }
    }
    let mut w = vec![0.0; 2 * op.n];
    for j in before..locked.len() {
        apply_projected(op, free, locked, &locked[j], &mut w);
        if dot(&w, &w).sqrt() > INVARIANT_TOL * theta.norm() {
            locked.truncate(before);
            return;
        }
    }
}

/// Relative residual |(I - Q Q^T) Op q| / |theta| of a locked vector q.
const INVARIANT_TOL: f64 = 1e-7;

/// When to stop locking eigenvalues.
#[derive(Clone, Copy)]
enum Wanted {
    /// This many eigenvalues (conjugates counted apart).
    Count(usize),
    /// Every eigenvalue with |theta| at least this.
    Above(f64),
}

/// Locks converged Ritz vectors (an orthonormal basis of an invariant
/// subspace of the operator) run after run, each run on the operator
/// projected off the locked subspace, so that repeated eigenvalues (the
/// identical wagons of a train) are found as often as they occur; then the
/// eigenpairs from the small matrix T = Q^T Op Q.
fn locked_pairs(
    op: &mut ShiftInvert<'_>,
    free: &[bool],
    wanted: Wanted,
    opts: &SparseOptions,
) -> Result<Vec<Pair>, LinearError> {
    let dim = 2 * op.n;
    let active = free.iter().filter(|f| !**f).count();
    let mut locked: Vec<Vec<f64>> = Vec::new();
    let target = |locked: usize| match wanted {
        Wanted::Count(c) => c.min(active).saturating_sub(locked),
        Wanted::Above(_) => 8,
    };
    let mut m = (2 * target(0) + 20).min(active);
    let mut fails = 0;
    let mut quiet = 0;
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    while locked.len() < active {
        let need = target(locked.len());
        if need == 0 {
            break;
        }
        // A pseudo-random start vector (xorshift, reproducible) on the
        // active components: a smooth one would barely see the
        // antisymmetric combinations of identical wagons.
        let mut start: Vec<f64> = (0..dim)
            .map(|i| {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                if free[i] {
                    0.0
                } else {
                    (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
                }
            })
            .collect();
        orthogonalise(&mut start, &locked, None);
        let room = active - locked.len();
        let pairs = arnoldi(op, free, &locked, &start, m.min(room), opts.tol)?;
        let before = locked.len();
        let mut done = false;
        for (k, (theta, re, im, converged)) in pairs.iter().enumerate() {
            if let Wanted::Above(limit) = wanted
                && theta.norm() < limit
            {
                // Largest remaining below the limit: done once it is converged.
                done = *converged;
                break;
            }
            if !converged || k >= need.max(1) * 2 {
                break;
            }
            if theta.im < 0.0 {
                continue; // locked with its conjugate
            }
            lock_pair(op, free, &mut locked, *theta, [re, im]);
        }
        if pairs.is_empty() {
            break;
        }
        // Done when two runs from different start vectors in a row find
        // nothing more above the limit (one start vector can be nearly
        // blind to a copy of a repeated eigenvalue).
        // A run that broke down early spanned an invariant subspace of its
        // start vector only: it proves nothing about the rest.
        let full = pairs.len() == m.min(room);
        if done && locked.len() == before {
            if full {
                quiet += 1;
            } else {
                fails += 1;
            }
            if quiet >= 2 || fails > 4 * opts.restarts {
                break;
            }
            continue;
        }
        quiet = 0;
        if locked.len() == before {
            fails += 1;
            if fails > opts.restarts || m >= room {
                return Err(LinearError::Eigen(format!(
                    "shift-invert Arnoldi: no further eigenvalue near {} 1/s converged ({} locked)",
                    op.sigma,
                    locked.len()
                )));
            }
            m = (m + m / 2).min(room);
        } else {
            fails = 0;
        }
    }
    // T = Q^T Op Q and its eigenpairs.
    let k = locked.len();
    let mut t = Mat::<f64>::zeros(k, k);
    let mut w = vec![0.0; dim];
    for (j, qj) in locked.iter().enumerate() {
        apply_projected(op, free, &[], qj, &mut w);
        for (i, qi) in locked.iter().enumerate() {
            t[(i, j)] = dot(qi, &w);
        }
    }
    let mut out: Vec<(f64, Pair)> = Vec::with_capacity(k);
    if k == 0 {
        return Ok(Vec::new());
    }
    let evd = t
        .eigen()
        .map_err(|e| LinearError::Eigen(format!("locked eigenvalues: {e:?}")))?;
    let (s, y) = (evd.S().column_vector(), evd.U());
    let (mut xr, mut xi) = (vec![0.0; dim], vec![0.0; dim]);
    let (mut yr, mut yi) = (vec![0.0; dim], vec![0.0; dim]);
    for j in 0..k {
        let theta = s[j];
        xr.fill(0.0);
        xi.fill(0.0);
        for (i, qi) in locked.iter().enumerate() {
            let c = y[(i, j)];
            for ((r, m), q) in xr.iter_mut().zip(xi.iter_mut()).zip(qi) {
                *r += c.re * q;
                *m += c.im * q;
            }
        }
        // The free components of the eigenvector of A: with x_R the rest,
        // Op [0; x_R] has x_F (theta + 1/sigma) there (A is block triangular).
        op.apply(&xr, &mut yr);
        op.apply(&xi, &mut yi);
        let d = theta + c64::new(1.0 / op.sigma, 0.0);
        let mut x: Vec<c64> = xr.iter().zip(&xi).map(|(r, i)| c64::new(*r, *i)).collect();
        if d.norm() > 0.0 {
            for (i, xv) in x.iter_mut().enumerate() {
                if free[i] {
                    *xv = c64::new(yr[i], yi[i]) / d;
                }
            }
        }
        let lambda = c64::new(op.sigma, 0.0) + c64::new(1.0, 0.0) / theta;
        out.push((theta.norm(), Pair { lambda, x }));
    }
    out.sort_by(|a, b| b.0.total_cmp(&a.0));
    Ok(out.into_iter().map(|p| p.1).collect())
}

/// The state components of x = [q, q'] that nothing depends on: q_j whose
/// column of K is exactly zero (no force depends on it), and then q'_j of
/// such a coordinate whose column of C is exactly zero too. A is block
/// triangular in them, each one a zero eigenvalue (a rigid mode) that the
/// Arnoldi iteration leaves out (a large cluster of defective zeros, as a
/// train at rest has, stalls the Hessenberg eigensolver).
fn free_components(lin: &SparseLinearization) -> Vec<bool> {
    let n = lin.m.rows();
    let mut k_used = vec![false; n];
    let mut c_used = vec![false; n];
    for (v, (_, j)) in lin.k.iter() {
        if *v != 0.0 {
            k_used[j] = true;
        }
    }
    for (v, (_, j)) in lin.c.iter() {
        if *v != 0.0 {
            c_used[j] = true;
        }
    }
    let mut free = vec![false; 2 * n];
    for j in 0..n {
        free[j] = !k_used[j];
        free[n + j] = !k_used[j] && !c_used[j];
    }
    free
}

/// The modes of a sparse linearisation of `system` nearest `opts.shift`
/// (or below `opts.below_hz`), sorted as [`crate::modes`] sorts them.
/// Rigid modes are those with |lambda| below 1e-7 of a bound on the largest
/// (max over i of sqrt(|K_ii| / M_ii) and |C_ii| / M_ii, at least 1 1/s).
pub fn sparse_modes(
    system: &System,
    lin: &SparseLinearization,
    opts: &SparseOptions,
) -> Result<Vec<Mode>, LinearError> {
    let n = lin.m.rows();
    if n == 0 {
        return Ok(Vec::new());
    }
    let mut op = ShiftInvert::new(lin, opts.shift)?;
    let free = free_components(lin);
    let wanted = match opts.below_hz {
        None => Wanted::Count(opts.count),
        // |lambda| <= r implies |lambda - sigma| <= r + |sigma|.
        Some(f) => Wanted::Above(1.0 / (2.0 * std::f64::consts::PI * f + opts.shift.abs())),
    };
    let mut pairs = locked_pairs(&mut op, &free, wanted, opts)?;
    if let Some(f) = opts.below_hz {
        let radius = 2.0 * std::f64::consts::PI * f;
        pairs.retain(|p| p.lambda.norm() <= radius);
    }
    // The free components' rigid modes: one per component, the shape of
    // the coordinate alone.
    let mut rigid = Vec::new();
    for (i, &f) in free.iter().enumerate() {
        if f {
            let mut x = vec![c64::new(0.0, 0.0); 2 * n];
            x[i % n] = c64::new(1.0, 0.0);
            rigid.push(Pair {
                lambda: c64::new(0.0, 0.0),
                x,
            });
        }
    }
    if let Wanted::Count(c) = wanted {
        rigid.truncate(c);
        // The rigid ones are the nearest when the shift is small; keep
        // `count` eigenvalues in all.
        let keep = c.saturating_sub(rigid.len());
        pairs.truncate(keep);
    }
    pairs.extend(rigid);
    let diag = |m: &CsMat<f64>, i: usize| m.get(i, i).copied().unwrap_or(0.0);
    let lmax = (0..n)
        .map(|i| {
            let mi = diag(&lin.m, i).abs().max(f64::MIN_POSITIVE);
            (diag(&lin.k, i).abs() / mi)
                .sqrt()
                .max(diag(&lin.c, i).abs() / mi)
        })
        .fold(1.0, f64::max);
    let mt = lin.m.transpose_view().to_csr();
    let mut shapes = ShapeMetrics::new(system, lin.t, &lin.q, &lin.qd, 1e-7 * lmax)?;
    let mut out = Vec::new();
    let mut re_buf = vec![0.0; n];
    let mut im_buf = vec![0.0; n];
    for p in pairs {
        if p.lambda.im < 0.0 {
            continue;
        }
        let phi: Vec<(f64, f64)> = p.x[..n].iter().map(|z| (z.re, z.im)).collect();
        // (M_s phi) once per mode, then read by row.
        let (re, im): (Vec<f64>, Vec<f64>) = phi.iter().copied().unzip();
        let mut ms_phi = vec![(0.0, 0.0); n];
        for (mat, w) in [(&lin.m, 0.5), (&mt, 0.5)] {
            mul(mat, &re, &mut re_buf);
            mul(mat, &im, &mut im_buf);
            for i in 0..n {
                ms_phi[i].0 += w * re_buf[i];
                ms_phi[i].1 += w * im_buf[i];
            }
        }
        // The shape metrics scale phi by its largest entry first: scale
        // M_s phi the same way.
        let big = phi
            .iter()
            .copied()
            .max_by(|a, b| a.0.hypot(a.1).total_cmp(&b.0.hypot(b.1)))
            .unwrap_or((1.0, 0.0));
        let d = (big.0 * big.0 + big.1 * big.1).max(f64::MIN_POSITIVE);
        let scaled: Vec<(f64, f64)> = ms_phi
            .iter()
            .map(|p| {
                (
                    (p.0 * big.0 + p.1 * big.1) / d,
                    (p.1 * big.0 - p.0 * big.1) / d,
                )
            })
            .collect();
        out.push(shapes.mode([p.lambda.re, p.lambda.im], phi, |_, i| scaled[i])?);
    }
    sort_modes(&mut out);
    Ok(out)
}
