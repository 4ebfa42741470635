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

/// One Arnoldi run of dimension up to `m` from `start`; the Ritz pairs
/// sorted by |theta| descending with their convergence.
fn arnoldi(
    op: &mut ShiftInvert<'_>,
    start: &[f64],
    m: usize,
    tol: f64,
) -> Result<Vec<(Pair, bool)>, LinearError> {
    let dim = start.len();
    let mut basis: Vec<Vec<f64>> = Vec::with_capacity(m + 1);
    let norm = dot(start, start).sqrt();
    basis.push(start.iter().map(|x| x / norm).collect());
    let mut h = Mat::<f64>::zeros(m + 1, m);
    let mut w = vec![0.0; dim];
    let mut size = m;
    for j in 0..m {
        op.apply(&basis[j], &mut w);
        let scale = dot(&w, &w).sqrt();
        for _ in 0..2 {
            for (i, b) in basis.iter().enumerate() {
                let c = dot(&w, b);
                h[(i, j)] += c;
                for (wk, bk) in w.iter_mut().zip(b) {
                    *wk -= c * bk;
                }
            }
        }
        let beta = dot(&w, &w).sqrt();
        h[(j + 1, j)] = beta;
        if beta <= 1e-14 * scale.max(f64::MIN_POSITIVE) {
            // An invariant subspace: its Ritz pairs are exact.
            size = j + 1;
            h[(j + 1, j)] = 0.0;
            break;
        }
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
        let mut x = vec![c64::new(0.0, 0.0); dim];
        for (i, b) in basis.iter().take(size).enumerate() {
            let c = y[(i, k)];
            for (xk, bk) in x.iter_mut().zip(b) {
                *xk += c * *bk;
            }
        }
        let lambda = c64::new(op.sigma, 0.0) + c64::new(1.0, 0.0) / theta;
        out.push((theta.norm(), Pair { lambda, x }, converged));
    }
    out.sort_by(|a, b| b.0.total_cmp(&a.0));
    Ok(out.into_iter().map(|(_, p, c)| (p, c)).collect())
}

/// The `count` eigenpairs nearest the shift, converged.
fn nearest(
    op: &mut ShiftInvert<'_>,
    count: usize,
    opts: &SparseOptions,
) -> Result<Vec<Pair>, LinearError> {
    let dim = 2 * op.n;
    let count = count.min(dim);
    // A deterministic start vector with every component.
    let mut start: Vec<f64> = (0..dim)
        .map(|i| 1.0 + 0.5 * ((i as f64) * 0.618_033_988_75).fract())
        .collect();
    let mut m = (2 * count + 20).min(dim);
    for _ in 0..opts.restarts.max(1) {
        let pairs = arnoldi(op, &start, m, opts.tol)?;
        let wanted = &pairs[..count.min(pairs.len())];
        if wanted.len() == count && wanted.iter().all(|p| p.1) {
            return Ok(pairs.into_iter().take(count).map(|p| p.0).collect());
        }
        start.fill(0.0);
        for (p, _) in wanted {
            for (s, x) in start.iter_mut().zip(&p.x) {
                *s += x.re + x.im;
            }
        }
        m = (m + m / 2).min(dim);
    }
    Err(LinearError::Eigen(format!(
        "shift-invert Arnoldi: the {count} eigenvalues nearest {} 1/s did not converge in {} runs",
        op.sigma, opts.restarts
    )))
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
    let pairs = match opts.below_hz {
        None => nearest(&mut op, opts.count, opts)?,
        Some(f) => {
            let radius = 2.0 * std::f64::consts::PI * f;
            let mut count = opts.count.max(4);
            loop {
                let pairs = nearest(&mut op, count, opts)?;
                let far = pairs
                    .last()
                    .map_or(0.0, |p| (p.lambda - c64::new(opts.shift, 0.0)).norm());
                if far > radius + opts.shift.abs() || count >= 2 * n {
                    break pairs
                        .into_iter()
                        .filter(|p| p.lambda.norm() <= radius)
                        .collect();
                }
                count = (2 * count).min(2 * n);
            }
        }
    };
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
