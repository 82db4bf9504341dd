//! `M = LᵀL` with the sparsity of a kinematic tree (Featherstone, *Rigid Body Dynamics
//! Algorithms*, 2008, §6.5, "the LTL factorization").
//!
//! Number the DOFs so that the base's six form a chain (0 ← 1 ← … ← 5) and every joint DOF
//! hangs from its parent body's DOF. `M[i, j]` is then nonzero only when `i` is an ancestor of
//! `j` or the reverse (branch-induced sparsity), and factorising from the leaves to the root
//! produces no fill: row `k` of `L` has entries only at `k` and at its ancestors. Each row is
//! stored packed, `[k, parent(k), …, 0]`, rows in topological order; the ancestors of an
//! ancestor `i` of `k` are a tail of `k`'s row, so every update is a contiguous axpy.
//! For HOAP-2 (26 DOFs) `L` has 203 entries instead of 351.

use nalgebra::DMatrix;

/// No parent.
pub(super) const ROOT: usize = usize::MAX;

/// The packed factor `L` of `M = LᵀL` and its triangular solves. Allocation free after
/// [`TreeFactor::new`].
#[derive(Clone, Debug)]
pub(super) struct TreeFactor {
    /// DOFs, parents first.
    topo: Vec<usize>,
    /// Per DOF: first entry of its row in `col` / `val`.
    start: Vec<usize>,
    /// Per DOF: 1 + its number of ancestors.
    len: Vec<usize>,
    /// Column (DOF) of each entry: `[k, parent(k), …, root]` per row.
    col: Vec<usize>,
    val: Vec<f64>,
}

impl TreeFactor {
    /// The structure of the tree `parent` (`ROOT` for the root DOF), with `topo` its DOFs in an
    /// order where every DOF comes after its parent.
    pub fn new(parent: &[usize], topo: &[usize]) -> Self {
        let n = parent.len();
        let (mut start, mut len, mut col) = (vec![0; n], vec![0; n], Vec::new());
        for &k in topo {
            start[k] = col.len();
            let mut i = k;
            while i != ROOT {
                col.push(i);
                i = parent[i];
            }
            len[k] = col.len() - start[k];
        }
        let val = vec![0.0; col.len()];
        Self { topo: topo.to_vec(), start, len, col, val }
    }

    /// Number of stored entries of `L`.
    #[cfg(test)]
    pub fn nnz(&self) -> usize {
        self.val.len()
    }

    /// Row `k` of `L`: its columns (`k`, then its ancestors up to the root) and values.
    pub fn row(&self, k: usize) -> (&[usize], &[f64]) {
        let r = self.start[k]..self.start[k] + self.len[k];
        (&self.col[r.clone()], &self.val[r])
    }

    /// Factorises the symmetric positive definite `m` (its lower triangle is read). `false`
    /// on a pivot that is not positive and finite.
    pub fn factor(&mut self, m: &DMatrix<f64>) -> bool {
        let (nr, ms) = (m.nrows(), m.as_slice());
        for &k in &self.topo {
            let r = self.start[k]..self.start[k] + self.len[k];
            for (v, &c) in self.val[r.clone()].iter_mut().zip(&self.col[r]) {
                *v = ms[k + c * nr];
            }
        }
        for &k in self.topo.iter().rev() {
            let (s, n) = (self.start[k], self.len[k]);
            // Ancestors' rows come before row k.
            let (head, tail) = self.val.split_at_mut(s);
            let row = &mut tail[..n];
            let d = row[0];
            if !(d > 0.0 && d.is_finite()) {
                return false;
            }
            let a = d.sqrt();
            row[0] = a;
            for x in &mut row[1..] {
                *x /= a;
            }
            for m in 1..n {
                let si = self.start[self.col[s + m]];
                let lki = row[m];
                for (dst, x) in head[si..si + n - m].iter_mut().zip(&row[m..]) {
                    *dst -= lki * x;
                }
            }
        }
        true
    }

    /// Solves `Lᵀ y = b` in place (`b` becomes `y`), leaves first.
    pub fn solve_lt(&self, b: &mut [f64]) {
        for &i in self.topo.iter().rev() {
            let r = self.start[i]..self.start[i] + self.len[i];
            let (cols, vals) = (&self.col[r.clone()], &self.val[r]);
            let y = b[i] / vals[0];
            b[i] = y;
            if y != 0.0 {
                for (&c, &l) in cols[1..].iter().zip(&vals[1..]) {
                    b[c] -= l * y;
                }
            }
        }
    }

    /// Solves `L x = y` in place (`y` becomes `x`), root first.
    pub fn solve_l(&self, y: &mut [f64]) {
        for &i in &self.topo {
            let r = self.start[i]..self.start[i] + self.len[i];
            let (cols, vals) = (&self.col[r.clone()], &self.val[r]);
            let mut acc = y[i];
            for (&c, &l) in cols[1..].iter().zip(&vals[1..]) {
                acc -= l * y[c];
            }
            y[i] = acc / vals[0];
        }
    }

    /// Solves `Lᵀ y = b` for a `b` that is zero off the path from `leaf` to the root: `b` holds
    /// only the path's entries, in the order of `row(leaf).0`, and becomes `y` there (`y` is
    /// zero off the path too).
    pub fn solve_lt_path(&self, leaf: usize, b: &mut [f64]) {
        let n = self.len[leaf];
        debug_assert_eq!(b.len(), n);
        let path = &self.col[self.start[leaf]..self.start[leaf] + n];
        for t in 0..n {
            let s = self.start[path[t]];
            let y = b[t] / self.val[s];
            b[t] = y;
            // Row of path[t] = path[t..]: its ancestors are the rest of the path.
            for (dst, l) in b[t + 1..].iter_mut().zip(&self.val[s + 1..s + n - t]) {
                *dst -= l * y;
            }
        }
    }
}
