//! Dense M q'' = F solved in place, with no allocation per solve: the
//! solver of [`crate::System::solve`], public for callers that assemble M
//! and F themselves (code generated or compiled from a trace).

use faer::linalg::lu::partial_pivoting::{factor, solve};

/// LU with partial pivoting of an n x n column-major matrix, with its
/// buffers (the copy of M, the permutations, faer's scratch) allocated
/// once.
///
/// ```
/// use ferrovia_eom::DenseLu;
///
/// // Column-major [[0, 2], [1, 1]]: needs a row exchange.
/// let m = [0.0, 1.0, 2.0, 1.0];
/// let mut x = [4.0, 3.0];
/// let mut lu = DenseLu::new(2);
/// assert!(lu.solve(&m, &mut x));
/// assert_eq!(x, [1.0, 2.0]);
/// assert!(!lu.solve(&[1.0, 2.0, 2.0, 4.0], &mut [1.0, 1.0]), "singular");
/// ```
pub struct DenseLu {
    n: usize,
    lu: Vec<f64>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    stack: faer::dyn_stack::MemBuffer,
}

impl std::fmt::Debug for DenseLu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("DenseLu")
            .field("n", &self.n)
            .finish_non_exhaustive()
    }
}

impl DenseLu {
    pub fn new(n: usize) -> DenseLu {
        let par = faer::Par::Seq;
        let req = factor::lu_in_place_scratch::<usize, f64>(n, n, par, Default::default())
            .or(solve::solve_in_place_scratch::<usize, f64>(n, 1, par));
        DenseLu {
            n,
            lu: vec![0.0; n * n],
            perm: vec![0; n],
            perm_inv: vec![0; n],
            stack: faer::dyn_stack::MemBuffer::new(req),
        }
    }

    /// Size n.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Solves M x = b: `m` is M column-major (n * n), `x` holds b on entry
    /// and x on return. False if M is singular (a pivot below 1e-14 of the
    /// largest, or NaN) or x is not finite; `m` is not modified.
    ///
    /// # Panics
    /// If `m` does not have n * n entries or `x` n.
    pub fn solve(&mut self, m: &[f64], x: &mut [f64]) -> bool {
        let n = self.n;
        assert!(
            m.len() == n * n && x.len() == n,
            "DenseLu::solve: M needs {} entries and x {n}",
            n * n
        );
        self.lu.copy_from_slice(m);
        if n <= SMALL_LU {
            lu_solve_small(&mut self.lu, n, x);
        } else {
            let par = faer::Par::Seq;
            let stack = faer::dyn_stack::MemStack::new(&mut self.stack);
            let a = faer::MatMut::from_column_major_slice_mut(&mut self.lu, n, n);
            let (_, perm) = factor::lu_in_place(
                a,
                &mut self.perm,
                &mut self.perm_inv,
                par,
                stack,
                Default::default(),
            );
            let lu = faer::MatRef::from_column_major_slice(&self.lu, n, n);
            let rhs = faer::MatMut::from_column_major_slice_mut(x, n, 1);
            solve::solve_in_place(lu, lu, perm, rhs, par, stack);
        }
        let diag = |i: usize| self.lu[i * n + i].abs();
        let max_piv = (0..n).map(diag).fold(0.0, f64::max);
        let min_piv = (0..n).map(diag).fold(f64::INFINITY, f64::min);
        // A NaN pivot counts as singular too.
        let well_conditioned = min_piv > 1e-14 * max_piv;
        (n == 0 || well_conditioned) && x.iter().all(|v| v.is_finite())
    }
}

/// Up to this n, [`DenseLu`] uses [`lu_solve_small`]: for a handful
/// of coordinates faer's blocked, SIMD-dispatched LU costs more than the
/// arithmetic (7 coordinates: about 7000 instructions against 700).
const SMALL_LU: usize = 16;

/// Solves A x = b in place: LU with partial pivoting of the column-major
/// n x n `a` (U on and above the diagonal, unit L below), then `b` becomes
/// x. A zero pivot is skipped, leaving a non-finite x and a zero diagonal
/// entry for the caller's checks.
fn lu_solve_small(a: &mut [f64], n: usize, b: &mut [f64]) {
    // One copy per size over fixed-size columns: the compiler knows n,
    // unrolls the short loops and drops the bounds checks (3x fewer
    // instructions for 7 x 7). The same operations in the same order as
    // the general loop: the same bits.
    macro_rules! by_size {
        ($($k:literal)*) => {
            match n {
                $($k => lu_fixed::<$k>(a, b),)*
                _ => lu_solve(a, n, b),
            }
        };
    }
    by_size!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16)
}

/// [`lu_solve`] for n = N, on the columns of `a` as arrays.
fn lu_fixed<const N: usize>(a: &mut [f64], b: &mut [f64]) {
    if a.len() < N * N || b.len() < N {
        // Too short for n = N: the general loop fails on the first index
        // out of bounds, as before, instead of returning b unsolved.
        return lu_solve(a, N, b);
    }
    let (cols, _) = a.as_chunks_mut::<N>();
    let (Some(cols), Some(b)) = (cols.get_mut(..N), b.get_mut(..N)) else {
        unreachable!("lengths checked above");
    };
    for k in 0..N {
        let mut p = k;
        let mut best = cols[k][k].abs();
        for (i, v) in cols[k].iter().enumerate().skip(k + 1) {
            if v.abs() > best {
                best = v.abs();
                p = i;
            }
        }
        if p != k {
            for col in cols.iter_mut() {
                col.swap(k, p);
            }
            b.swap(k, p);
        }
        let pivot = cols[k][k];
        if pivot == 0.0 {
            continue;
        }
        let inv = 1.0 / pivot;
        for l in &mut cols[k][k + 1..] {
            *l *= inv;
        }
        let lk = cols[k];
        for col in cols[k + 1..].iter_mut() {
            let u = col[k];
            if u != 0.0 {
                for i in k + 1..N {
                    col[i] -= lk[i] * u;
                }
            }
        }
        let bk = b[k];
        if bk != 0.0 {
            for i in k + 1..N {
                b[i] -= lk[i] * bk;
            }
        }
    }
    for k in (0..N).rev() {
        b[k] /= cols[k][k];
        let bk = b[k];
        for i in 0..k {
            b[i] -= cols[k][i] * bk;
        }
    }
}

/// The general loop of [`lu_solve_small`], any n.
fn lu_solve(a: &mut [f64], n: usize, b: &mut [f64]) {
    for k in 0..n {
        let mut p = k;
        let mut best = a[k * n + k].abs();
        for i in k + 1..n {
            let v = a[k * n + i].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if p != k {
            for j in 0..n {
                a.swap(j * n + k, j * n + p);
            }
            b.swap(k, p);
        }
        let pivot = a[k * n + k];
        if pivot == 0.0 {
            continue;
        }
        let inv = 1.0 / pivot;
        for i in k + 1..n {
            a[k * n + i] *= inv;
        }
        // Columns after k, against column k (split so that the slices'
        // lengths are known and the inner loops carry no bounds checks).
        let (head, tail) = a.split_at_mut((k + 1) * n);
        let lk = &head[k * n + k + 1..(k + 1) * n];
        for colj in tail.chunks_exact_mut(n) {
            let u = colj[k];
            if u != 0.0 {
                for (x, l) in colj[k + 1..].iter_mut().zip(lk) {
                    *x -= l * u;
                }
            }
        }
        let (bh, bt) = b.split_at_mut(k + 1);
        let bk = bh[k];
        if bk != 0.0 {
            for (x, l) in bt.iter_mut().zip(lk) {
                *x -= l * bk;
            }
        }
    }
    for k in (0..n).rev() {
        b[k] /= a[k * n + k];
        let bk = b[k];
        let (bh, _) = b.split_at_mut(k);
        for (x, u) in bh.iter_mut().zip(&a[k * n..k * n + k]) {
            *x -= u * bk;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Blocks, DenseLu, lu_solve, lu_solve_small};

    /// A matrix too short for its n panics (index out of bounds) instead
    /// of leaving b unsolved.
    #[test]
    #[should_panic(expected = "out of bounds")]
    fn a_short_matrix_is_refused() {
        lu_solve_small(&mut [2.0, 0.0, 0.0], 2, &mut [1.0, 1.0]);
    }

    /// The per-size copies give the general loop's bits, with and without
    /// row exchanges, on every size they serve.
    #[test]
    fn fixed_size_lu_equals_the_general_loop() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for n in 1..=16 {
            for dominant in [true, false] {
                let mut a: Vec<f64> = (0..n * n).map(|_| next()).collect();
                if dominant {
                    for i in 0..n {
                        a[i * n + i] += n as f64;
                    }
                }
                let b: Vec<f64> = (0..n).map(|_| next()).collect();
                let (mut a1, mut b1, mut a2, mut b2) = (a.clone(), b.clone(), a, b);
                lu_solve_small(&mut a1, n, &mut b1);
                lu_solve(&mut a2, n, &mut b2);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&b1), bits(&b2), "x, n = {n}");
                assert_eq!(bits(&a1), bits(&a2), "LU, n = {n}");
            }
        }
    }

    /// Against x known in advance, on matrices that need row exchanges
    /// (zero and tiny leading entries) and on a non-symmetric one.
    #[test]
    fn small_lu_solves_with_pivoting() {
        let cases: [(usize, Vec<f64>); 3] = [
            // Rows: [0 1; 1 0] (a permutation).
            (2, vec![0.0, 1.0, 1.0, 0.0]),
            // Column-major 3x3 with a tiny leading pivot.
            (3, vec![1e-12, 4.0, 7.0, 2.0, 5.0, 8.0, 3.0, 6.0, 10.0]),
            // 5x5 non-symmetric, diagonally weak.
            (
                5,
                (0..25)
                    .map(|k| ((k * 7 % 11) as f64 - 5.0) / 3.0 + if k % 6 == 0 { 0.1 } else { 0.0 })
                    .collect(),
            ),
        ];
        for (n, a) in cases {
            let x: Vec<f64> = (0..n).map(|i| 1.0 + i as f64 * 0.5).collect();
            let b: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| a[j * n + i] * x[j]).sum())
                .collect();
            let (mut lu, mut sol) = (a.clone(), b.clone());
            lu_solve_small(&mut lu, n, &mut sol);
            for i in 0..n {
                assert!(
                    (sol[i] - x[i]).abs() < 1e-9 * (1.0 + x[i].abs()),
                    "n = {n}: x[{i}] = {} expected {}",
                    sol[i],
                    x[i]
                );
            }
        }
    }

    #[test]
    fn a_singular_matrix_leaves_a_zero_pivot_and_a_non_finite_solution() {
        let (mut a, mut b) = (vec![1.0, 2.0, 2.0, 4.0], vec![1.0, 1.0]);
        lu_solve_small(&mut a, 2, &mut b);
        assert_eq!(a[3], 0.0);
        assert!(b.iter().any(|v| !v.is_finite()));
    }

    /// CSR arrays of a dense row-major matrix's non-zeros.
    fn csr(n: usize, a: &[f64]) -> (Vec<usize>, Vec<usize>, Vec<f64>) {
        let (mut indptr, mut indices, mut values) = (vec![0], Vec::new(), Vec::new());
        for i in 0..n {
            for j in 0..n {
                if a[i * n + j] != 0.0 {
                    indices.push(j);
                    values.push(a[i * n + j]);
                }
            }
            indptr.push(indices.len());
        }
        (indptr, indices, values)
    }

    /// Three interleaved blocks (coordinates {0, 3, 5}, {1, 4}, {2}), one
    /// non-symmetric with a structural zero and a zero leading pivot:
    /// found, and solved to x known in advance.
    #[test]
    fn interleaved_blocks_are_found_and_solved() {
        let n = 6;
        let mut a = vec![0.0; n * n];
        let mut set = |i: usize, j: usize, v: f64| a[i * n + j] = v;
        // Block {0, 3, 5}: a[0][0] = 0 needs a row exchange.
        set(0, 3, 2.0);
        set(0, 5, 1.0);
        set(3, 0, 1.0);
        set(3, 3, 4.0);
        set(5, 0, -1.0);
        set(5, 3, 0.5);
        set(5, 5, 3.0);
        // Block {1, 4}, non-symmetric.
        set(1, 1, 2.0);
        set(1, 4, 1.0);
        set(4, 1, -3.0);
        set(4, 4, 5.0);
        set(2, 2, 7.0);
        let x: Vec<f64> = (0..n).map(|i| 1.0 + 0.5 * i as f64).collect();
        let f: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| a[i * n + j] * x[j]).sum())
            .collect();
        let (indptr, indices, values) = csr(n, &a);
        let blocks = Blocks::of_pattern(n, &indptr, &indices).expect("small blocks");
        assert_eq!(blocks.len(), 3);
        let (mut sa, mut sb) = blocks.scratch();
        let mut sol = vec![0.0; n];
        assert!(blocks.solve(&values, &f, &mut sol, (&mut sa, &mut sb)));
        for i in 0..n {
            assert!(
                (sol[i] - x[i]).abs() < 1e-12,
                "x[{i}] = {} expected {}",
                sol[i],
                x[i]
            );
        }
        // A singular block is reported.
        let mut singular = values.clone();
        let k = indices[indptr[4]..]
            .iter()
            .position(|&j| j == 1)
            .expect("entry (4, 1)");
        singular[indptr[4] + k] = 10.0; // row 4 = [10, 5] = 5 x row 1 within the block
        assert!(!blocks.solve(&singular, &f, &mut sol, (&mut sa, &mut sb)));
    }

    #[test]
    fn a_block_larger_than_the_small_lu_takes_the_general_path() {
        // A tridiagonal 20 x 20 matrix: one connected block of 20.
        let n = 20;
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            a[i * n + i] = 4.0;
            if i + 1 < n {
                a[i * n + i + 1] = 1.0;
                a[(i + 1) * n + i] = 1.0;
            }
        }
        let (indptr, indices, _) = csr(n, &a);
        assert!(Blocks::of_pattern(n, &indptr, &indices).is_none());
    }

    /// The faer path (n > 16) against x known in advance, and its
    /// singular check.
    #[test]
    fn large_systems_solve_through_faer() {
        let n = 24;
        let a: Vec<f64> = (0..n * n)
            .map(|k| {
                let (i, j) = (k % n, k / n);
                if i == j {
                    4.0
                } else {
                    ((k * 7 % 13) as f64 - 6.0) / 20.0
                }
            })
            .collect();
        let x: Vec<f64> = (0..n).map(|i| 1.0 - i as f64 * 0.1).collect();
        let mut b: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| a[j * n + i] * x[j]).sum())
            .collect();
        let mut lu = DenseLu::new(n);
        assert!(lu.solve(&a, &mut b));
        for i in 0..n {
            assert!(
                (b[i] - x[i]).abs() < 1e-12,
                "x[{i}] = {} expected {}",
                b[i],
                x[i]
            );
        }
        let mut singular = a.clone();
        singular[n..2 * n].copy_from_slice(&a[..n]);
        assert!(!lu.solve(&singular, &mut vec![1.0; n]));
    }
}

/// A sparse M that is block diagonal after a symmetric permutation: the
/// connected components of the graph of its stored entries (a train's
/// wagons, which only force elements couple). When every block is small,
/// M q'' = F is solved block by block with [`lu_solve_small`], instead of
/// a general sparse LU whose bookkeeping costs more than the arithmetic of
/// 7 x 7 blocks.
#[derive(Debug, Clone)]
pub(crate) struct Blocks {
    /// Coordinates of each block, concatenated; block k is
    /// `coords[starts[k]..starts[k + 1]]`.
    coords: Vec<u32>,
    starts: Vec<u32>,
    /// For each block, its s x s entries column-major, concatenated: the
    /// CSR slot of each, or `NONE` for a structural zero.
    gather: Vec<u32>,
    /// Largest block size.
    largest: usize,
}

const NONE: u32 = u32::MAX;

impl Blocks {
    /// The blocks of the CSR pattern (`indptr`, `indices`), or None when
    /// one of them has more than [`SMALL_LU`] coordinates.
    pub(crate) fn of_pattern(n: usize, indptr: &[usize], indices: &[usize]) -> Option<Blocks> {
        // Union-find over the entries (i, j).
        let mut parent: Vec<usize> = (0..n).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        for i in 0..n {
            for &j in &indices[indptr[i]..indptr[i + 1]] {
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                if a != b {
                    parent[a.max(b)] = a.min(b);
                }
            }
        }
        let mut members: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
        for i in 0..n {
            let r = root(&mut parent, i);
            members.entry(r).or_default().push(i);
        }
        let largest = members.values().map(Vec::len).max().unwrap_or(0);
        if largest > SMALL_LU {
            return None;
        }
        let (mut coords, mut starts, mut gather) = (Vec::new(), vec![0u32], Vec::new());
        for block in members.values() {
            for &j in block {
                for &i in block {
                    let row = &indices[indptr[i]..indptr[i + 1]];
                    let slot = row.binary_search(&j).ok().map(|k| (indptr[i] + k) as u32);
                    gather.push(slot.unwrap_or(NONE));
                }
            }
            coords.extend(block.iter().map(|&i| i as u32));
            starts.push(coords.len() as u32);
        }
        Some(Blocks {
            coords,
            starts,
            gather,
            largest,
        })
    }

    /// Scratch a solve needs: (largest^2, largest).
    pub(crate) fn scratch(&self) -> (Vec<f64>, Vec<f64>) {
        (
            vec![0.0; self.largest * self.largest],
            vec![0.0; self.largest],
        )
    }

    /// Solves M x = f block by block: `values` are M's CSR values, `x`
    /// receives the solution. False if a block is singular (as
    /// [`DenseLu::solve`] judges) or x is not finite.
    pub(crate) fn solve(
        &self,
        values: &[f64],
        f: &[f64],
        x: &mut [f64],
        (a, b): (&mut [f64], &mut [f64]),
    ) -> bool {
        let mut g = 0;
        for k in 0..self.starts.len() - 1 {
            let cs = &self.coords[self.starts[k] as usize..self.starts[k + 1] as usize];
            let s = cs.len();
            let (a, b) = (&mut a[..s * s], &mut b[..s]);
            for (e, &slot) in a.iter_mut().zip(&self.gather[g..g + s * s]) {
                // NONE is never an index: a structural zero.
                *e = values.get(slot as usize).copied().unwrap_or(0.0);
            }
            g += s * s;
            for (bi, &c) in b.iter_mut().zip(cs) {
                *bi = f[c as usize];
            }
            lu_solve_small(a, s, b);
            let diag = |i: usize| a[i * s + i].abs();
            let max_piv = (0..s).map(diag).fold(0.0, f64::max);
            let min_piv = (0..s).map(diag).fold(f64::INFINITY, f64::min);
            // A NaN pivot counts as singular too.
            let well_conditioned = min_piv > 1e-14 * max_piv;
            if !well_conditioned {
                return false;
            }
            for (&bi, &c) in b.iter().zip(cs) {
                x[c as usize] = bi;
            }
        }
        x.iter().all(|v| v.is_finite())
    }

    /// Number of blocks.
    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.starts.len() - 1
    }
}
