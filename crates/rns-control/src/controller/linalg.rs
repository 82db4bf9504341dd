//! Allocation-free linear algebra used by the controller step.
//!
//! Pseudo-inverses of wide matrices with six rows are computed through the eigen-decomposition of
//! the 6×6 Gram matrix `A Aᵀ = U Σ² Uᵀ`: `A⁺ = Aᵀ U Σ⁻² Uᵀ`, where singular values
//! `σ_i < rtol · σ_max` are treated as zero (truncated SVD). For the matrices of this controller
//! (M_BBl, P_f, the hand rows of the internal-force map) the Gram matrices are well conditioned
//! in f64 (condition numbers ≤ 1e3), so squaring the condition number costs nothing
//! measurable, and the decomposition of a fixed-size 6×6 matrix needs no heap. The price: the
//! Gram matrix resolves singular values only down to `√ε · σ_max ≈ 1.5e-8 σ_max`, so `rtol`
//! must be larger than that (the controller requires ≥ 1e-7, default 1e-6).

use nalgebra::{DMatrix, Dyn, Matrix6, OMatrix, SymmetricEigen, U6};

/// A 6 × n matrix.
pub type Mat6xN = OMatrix<f64, U6, Dyn>;
/// An n × 6 matrix.
pub type MatNx6 = OMatrix<f64, Dyn, U6>;

/// `out ← a⁺` for a 6 × n matrix `a` (truncated SVD through the Gram matrix, see module docs).
/// Returns the numerical rank. `out` must be n × 6.
pub fn pinv_6xn(a: &Mat6xN, rtol: f64, out: &mut MatNx6) -> usize {
    debug_assert_eq!(out.nrows(), a.ncols());
    let mut gram = Matrix6::<f64>::zeros();
    // gram = a aᵀ, written out to avoid a temporary.
    for i in 0..6 {
        for j in i..6 {
            let s = a.row(i).dot(&a.row(j));
            gram[(i, j)] = s;
            gram[(j, i)] = s;
        }
    }
    let eig = SymmetricEigen::new(gram);
    let lambda_max = eig.eigenvalues.iter().cloned().fold(0.0_f64, f64::max);
    // σ < rtol σ_max  ⇔  λ < rtol² λ_max.
    let cut = rtol * rtol * lambda_max;
    let mut inv = Matrix6::<f64>::zeros();
    let mut rank = 0;
    for k in 0..6 {
        let l = eig.eigenvalues[k];
        if l > cut && l > 0.0 {
            rank += 1;
            let u = eig.eigenvectors.column(k);
            inv += (u * u.transpose()) / l;
        }
    }
    // out = aᵀ inv  (n × 6)
    out.gemm_tr(1.0, a, &inv, 0.0);
    rank
}

/// Pseudo-inverse of a symmetric positive semi-definite 6×6 matrix (truncated eigen-decomposition:
/// eigenvalues below `rtol · λ_max` count as zero). Used for `M_H = (J_H M_l⁻¹ J_Hᵀ)⁺`, which near
/// an arm singularity keeps the well-conditioned directions instead of blowing up or vanishing.
pub fn sym_pinv_6(a: &Matrix6<f64>, rtol: f64) -> Matrix6<f64> {
    let eig = SymmetricEigen::new(*a);
    let lambda_max = eig.eigenvalues.iter().cloned().fold(0.0_f64, f64::max);
    let mut inv = Matrix6::<f64>::zeros();
    for k in 0..6 {
        let l = eig.eigenvalues[k];
        if l > rtol * lambda_max && l > 0.0 {
            let u = eig.eigenvectors.column(k);
            inv += (u * u.transpose()) / l;
        }
    }
    inv
}

/// In-place Cholesky factorisation `a = L Lᵀ` of a symmetric positive-definite matrix; the lower
/// triangle of `a` is overwritten with `L` (the upper triangle is left untouched). Returns false
/// if `a` is not positive definite.
pub fn cholesky_in_place(a: &mut DMatrix<f64>) -> bool {
    let n = a.nrows();
    for j in 0..n {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if d.is_nan() || d <= 0.0 || !d.is_finite() {
            return false;
        }
        let d = d.sqrt();
        a[(j, j)] = d;
        for i in (j + 1)..n {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / d;
        }
    }
    true
}

/// Solves `L Lᵀ x = b` in place for every column of `b`, with `L` the lower triangle written by
/// [`cholesky_in_place`].
pub fn cholesky_solve_in_place<C: nalgebra::Dim, S>(l: &DMatrix<f64>, b: &mut nalgebra::Matrix<f64, Dyn, C, S>)
where
    S: nalgebra::StorageMut<f64, Dyn, C>,
{
    let n = l.nrows();
    for c in 0..b.ncols() {
        // forward: L y = b
        for i in 0..n {
            let mut s = b[(i, c)];
            for k in 0..i {
                s -= l[(i, k)] * b[(k, c)];
            }
            b[(i, c)] = s / l[(i, i)];
        }
        // backward: Lᵀ x = y
        for i in (0..n).rev() {
            let mut s = b[(i, c)];
            for k in (i + 1)..n {
                s -= l[(k, i)] * b[(k, c)];
            }
            b[(i, c)] = s / l[(i, i)];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;

    #[test]
    fn pinv_satisfies_penrose_conditions() {
        // A deterministic full-rank 6×10 matrix.
        let a = Mat6xN::from_fn(10, |i, j| ((i * 7 + j * 3) % 11) as f64 - 5.0 + (i == j) as u8 as f64 * 3.0);
        let mut p = MatNx6::zeros(10);
        let rank = pinv_6xn(&a, 1e-12, &mut p);
        assert_eq!(rank, 6);
        // A A⁺ = I (full row rank) and A⁺ A symmetric: exact up to rounding, 1e-10 on O(10) entries.
        let aap = &a * &p;
        assert!((aap - Matrix6::identity()).amax() < 1e-10);
        let pa = &p * &a;
        assert!((&pa - pa.transpose()).amax() < 1e-10);
        assert!((&a * &pa - &a).amax() < 1e-10);
    }

    #[test]
    fn pinv_truncates_rank_deficient_rows() {
        // Row 5 = row 0: rank 5; A A⁺ A = A still holds for the truncated SVD.
        let mut a = Mat6xN::from_fn(8, |i, j| ((i * 7 + j * 3) % 11) as f64 - 5.0 + (i == j) as u8 as f64 * 3.0);
        let r0 = a.row(0).clone_owned();
        a.row_mut(5).copy_from(&r0);
        let mut p = MatNx6::zeros(8);
        assert_eq!(pinv_6xn(&a, 1e-6, &mut p), 5);
        assert!((&a * &p * &a - &a).amax() < 1e-9);
    }

    #[test]
    fn symmetric_pinv_inverts_regular_and_truncates_singular() {
        let b = Matrix6::from_fn(|i, j| ((i * 5 + j * 7) % 9) as f64 - 4.0);
        let a = b * b.transpose() + Matrix6::identity();
        assert!((sym_pinv_6(&a, 1e-9) * a - Matrix6::identity()).amax() < 1e-10);
        // Rank 3: the pseudo-inverse satisfies A A⁺ A = A and stays bounded.
        let c = b.columns(0, 3) * b.columns(0, 3).transpose();
        let p = sym_pinv_6(&c, 1e-9);
        assert!((c * p * c - c).amax() < 1e-9 * c.amax());
        assert!(p.amax() < 1e6);
    }

    #[test]
    fn cholesky_solves_spd_system() {
        let n = 7;
        let b = DMatrix::from_fn(n, n, |i, j| ((i + 2 * j) % 5) as f64 - 2.0);
        let a = &b * b.transpose() + DMatrix::identity(n, n);
        let mut l = a.clone();
        assert!(cholesky_in_place(&mut l));
        let x_true = DVector::from_fn(n, |i, _| i as f64 - 3.0);
        let mut x = &a * &x_true;
        cholesky_solve_in_place(&l, &mut x);
        assert!((x - x_true).amax() < 1e-12);
        let mut not_pd = -DMatrix::<f64>::identity(3, 3);
        assert!(!cholesky_in_place(&mut not_pd));
    }
}
