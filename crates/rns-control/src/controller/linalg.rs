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
//!
//! When a cheap bound proves that no singular value would be cut (see
//! `inverse_if_nothing_truncated`), the Gram matrix is inverted by Cholesky instead, which equals
//! the eigen path up to rounding at a fraction of its cost; the controller's matrices take that
//! path in every step of the shipped scenario.

use nalgebra::{DMatrix, Dyn, Matrix6, OMatrix, SMatrix, SymmetricEigen, U6};

/// A 6 × n matrix.
pub type Mat6xN = OMatrix<f64, U6, Dyn>;
/// An n × 6 matrix.
pub type MatNx6 = OMatrix<f64, Dyn, U6>;

/// How a pseudo-inverse was computed (see [`pinv_6xn`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PinvPath {
    /// Nothing would be truncated: the inverse of the Gram matrix by Cholesky.
    Cholesky,
    /// The truncated eigen-decomposition.
    Eigen,
}

/// `out ← a⁺` for a 6 × n matrix `a` (truncated SVD through the Gram matrix, see module docs).
/// Returns the numerical rank. `out` must be n × 6.
///
/// Fast path: when no singular value would be truncated, the truncated-SVD pseudo-inverse is
/// `aᵀ G⁻¹` with `G = a aᵀ` (`Σ_k u_k u_kᵀ / λ_k` over all six eigenpairs is `G⁻¹`), computed by
/// Cholesky. Whether nothing would be truncated is decided by a bound, not by eigenvalues:
/// `inverse_if_nothing_truncated` takes the Cholesky path only when it proves
/// `λ_min(G) > rtol² λ_max(G)`, i.e. `σ_min > rtol σ_max`; otherwise (or when Cholesky fails) the
/// eigen path below runs and truncates as before.
pub fn pinv_6xn(a: &Mat6xN, rtol: f64, out: &mut MatNx6) -> usize {
    pinv_6xn_with_path(a, rtol, out).0
}

/// [`pinv_6xn`], also telling which path computed it.
pub fn pinv_6xn_with_path(a: &Mat6xN, rtol: f64, out: &mut MatNx6) -> (usize, PinvPath) {
    debug_assert_eq!(out.nrows(), a.ncols());
    let gram = gram_6xn(a);
    if let Some(inv) = inverse_if_nothing_truncated(&gram, rtol * rtol) {
        // out = aᵀ G⁻¹  (n × 6)
        out.gemm_tr(1.0, a, &inv, 0.0);
        return (6, PinvPath::Cholesky);
    }
    (pinv_from_gram_eigen(a, &gram, rtol, out), PinvPath::Eigen)
}

/// `a aᵀ`, written out to avoid a temporary.
fn gram_6xn(a: &Mat6xN) -> Matrix6<f64> {
    let mut gram = Matrix6::<f64>::zeros();
    for i in 0..6 {
        for j in i..6 {
            let s = a.row(i).dot(&a.row(j));
            gram[(i, j)] = s;
            gram[(j, i)] = s;
        }
    }
    gram
}

/// The eigen path of [`pinv_6xn`], from `gram = a aᵀ`.
fn pinv_from_gram_eigen(a: &Mat6xN, gram: &Matrix6<f64>, rtol: f64, out: &mut MatNx6) -> usize {
    let eig = SymmetricEigen::new(*gram);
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

/// `G⁻¹` for a symmetric 6×6 `g` whose eigenvalues provably all exceed `cut_ratio · λ_max(G)`,
/// by Cholesky; `None` when that is not proven (or `g` is not numerically positive definite),
/// and then a truncated eigen-decomposition with the cut `λ ≤ cut_ratio · λ_max` would keep every
/// eigenvalue only possibly, so the caller takes it.
///
/// The bound: with `G = L Lᵀ`, `tr(G⁻¹) = tr(L⁻ᵀ L⁻¹) = ‖L⁻¹‖_F²`. For positive eigenvalues
/// `λ_1 ≤ … ≤ λ_6`, `tr(G⁻¹) = Σ 1/λ_k ≥ 1/λ_1`, so `λ_min ≥ 1/tr(G⁻¹)`, and
/// `tr(G) = Σ λ_k ≥ λ_6 = λ_max`. Hence `1/tr(G⁻¹) > cut_ratio · tr(G)` implies
/// `λ_k ≥ λ_min > cut_ratio · λ_max` for every `k`: the truncated sum `Σ u_k u_kᵀ / λ_k` runs over
/// all six eigenpairs and is `G⁻¹`, which Cholesky computes (`G⁻¹ = L⁻ᵀ L⁻¹`) without the
/// eigen-decomposition. The bound is conservative by at most a factor 36 (`tr(G) ≤ 6 λ_max`,
/// `tr(G⁻¹) ≤ 6/λ_min`): the fast path is taken whenever `λ_min > 36 cut_ratio λ_max`. It is
/// decided on the exact eigenvalues of the `g` given; the eigen path decides on computed ones,
/// within rounding (`~ε λ_max`) of those, so the two can differ only for an eigenvalue within
/// rounding of the cut, where keeping or cutting it are equally valid answers.
///
/// Generic in the size `N` (6 for the Gram matrices, 6, 9 or 12 for `J_H M_l⁻¹ J_Hᵀ`); the
/// conservative factor of the bound is then `N²`.
fn inverse_if_nothing_truncated<const N: usize>(g: &SMatrix<f64, N, N>, cut_ratio: f64) -> Option<SMatrix<f64, N, N>> {
    // g = L Lᵀ (lower triangle of `l`).
    let mut l = SMatrix::<f64, N, N>::zeros();
    for j in 0..N {
        let mut d = g[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        if !(d > 0.0 && d.is_finite()) {
            return None;
        }
        let d = d.sqrt();
        l[(j, j)] = d;
        for i in (j + 1)..N {
            let mut s = g[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / d;
        }
    }
    // m = L⁻¹ (lower triangular), column by column from L m = I.
    let mut m = SMatrix::<f64, N, N>::zeros();
    for c in 0..N {
        m[(c, c)] = 1.0 / l[(c, c)];
        for i in (c + 1)..N {
            let mut s = 0.0;
            for k in c..i {
                s -= l[(i, k)] * m[(k, c)];
            }
            m[(i, c)] = s / l[(i, i)];
        }
    }
    let trace_inv = m.norm_squared();
    // 1/tr(G⁻¹) > cut_ratio · tr(G), written without the division; a NaN fails it.
    if trace_inv * cut_ratio * g.trace() < 1.0 {
        Some(m.tr_mul(&m))
    } else {
        None
    }
}

/// Pseudo-inverse of a symmetric positive semi-definite 6×6 matrix (truncated eigen-decomposition:
/// eigenvalues below `rtol · λ_max` count as zero). Used for `M_H = (J_H M_l⁻¹ J_Hᵀ)⁺`, which near
/// an arm singularity keeps the well-conditioned directions instead of blowing up or vanishing.
/// When no eigenvalue would be cut (proven by the bound of `inverse_if_nothing_truncated`),
/// it is the inverse, by Cholesky.
pub fn sym_pinv_6(a: &Matrix6<f64>, rtol: f64) -> Matrix6<f64> {
    sym_pinv_6_with_path(a, rtol).0
}

/// [`sym_pinv_6`], also telling which path computed it.
pub fn sym_pinv_6_with_path(a: &Matrix6<f64>, rtol: f64) -> (Matrix6<f64>, PinvPath) {
    a.sym_pinv_with_path(rtol)
}

/// [`sym_pinv_6`] for the symmetric fixed sizes the controller's hand block can have: 6 (two
/// `position` hands, 3 rows each), 9 (one `pose` hand) and 12 (two `pose` hands). One generic
/// implementation; the trait only names the sizes for which nalgebra's eigen-decomposition is
/// available without the dimension arithmetic in every caller's bounds.
pub trait SymPinv: Sized {
    /// The truncated pseudo-inverse (eigenvalues below `rtol · λ_max` cut) and its path.
    fn sym_pinv_with_path(&self, rtol: f64) -> (Self, PinvPath);
}

macro_rules! sym_pinv_sizes {
    ($($n:literal),*) => {$(
        impl SymPinv for SMatrix<f64, $n, $n> {
            fn sym_pinv_with_path(&self, rtol: f64) -> (Self, PinvPath) {
                if let Some(inv) = inverse_if_nothing_truncated(self, rtol) {
                    return (inv, PinvPath::Cholesky);
                }
                let eig = SymmetricEigen::new(*self);
                (sym_pinv_from_eigen(&eig.eigenvalues, &eig.eigenvectors, rtol), PinvPath::Eigen)
            }
        }
    )*};
}
sym_pinv_sizes!(6, 9, 12);

/// The eigen path of [`sym_pinv_6`].
#[cfg(test)]
fn sym_pinv_6_eigen(a: &Matrix6<f64>, rtol: f64) -> Matrix6<f64> {
    let eig = SymmetricEigen::new(*a);
    sym_pinv_from_eigen(&eig.eigenvalues, &eig.eigenvectors, rtol)
}

/// `Σ u_k u_kᵀ / λ_k` over the eigenpairs with `λ_k > rtol · λ_max` (and `λ_k > 0`).
fn sym_pinv_from_eigen<const N: usize>(
    eigenvalues: &nalgebra::SVector<f64, N>,
    eigenvectors: &SMatrix<f64, N, N>,
    rtol: f64,
) -> SMatrix<f64, N, N> {
    let lambda_max = eigenvalues.iter().cloned().fold(0.0_f64, f64::max);
    let mut inv = SMatrix::<f64, N, N>::zeros();
    for k in 0..N {
        let l = eigenvalues[k];
        if l > rtol * lambda_max && l > 0.0 {
            let u = eigenvectors.column(k);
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

    /// A deterministic pseudo-random matrix with entries in [-1, 1) (splitmix64).
    fn random_6xn(n: usize, seed: u64) -> Mat6xN {
        let mut state = seed;
        Mat6xN::from_fn(n, |_, _| {
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        })
    }

    fn rel_diff<R: nalgebra::Dim, C: nalgebra::Dim, S1, S2>(
        a: &nalgebra::Matrix<f64, R, C, S1>,
        b: &nalgebra::Matrix<f64, R, C, S2>,
    ) -> f64
    where
        S1: nalgebra::Storage<f64, R, C>,
        S2: nalgebra::Storage<f64, R, C>,
    {
        a.iter().zip(b.iter()).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs())) / b.amax()
    }

    #[test]
    fn cholesky_path_equals_eigen_path_when_well_conditioned() {
        for (seed, n) in (0..40u64).zip([6, 7, 10, 26, 32].into_iter().cycle()) {
            let a = random_6xn(n, seed);
            let mut fast = MatNx6::zeros(n);
            let (rank, path) = pinv_6xn_with_path(&a, 1e-6, &mut fast);
            assert_eq!((rank, path), (6, PinvPath::Cholesky), "seed {seed}, n = {n}");
            let mut slow = MatNx6::zeros(n);
            assert_eq!(pinv_from_gram_eigen(&a, &gram_6xn(&a), 1e-6, &mut slow), 6);
            let e = rel_diff(&fast, &slow);
            assert!(e < 1e-12, "seed {seed}, n = {n}: Cholesky and eigen pseudo-inverses differ by {e:.2e}");
            assert_eq!(pinv_6xn(&a, 1e-6, &mut slow), 6);
            assert_eq!(slow, fast);

            // Symmetric: a aᵀ + I/10 (condition number ≲ 1e3, below 1/(36 rtol) for rtol = 1e-6).
            let g = gram_6xn(&a) + Matrix6::identity() * 0.1;
            let (fast, path) = sym_pinv_6_with_path(&g, 1e-6);
            assert_eq!(path, PinvPath::Cholesky, "seed {seed}");
            let e = rel_diff(&fast, &sym_pinv_6_eigen(&g, 1e-6));
            assert!(e < 1e-12, "seed {seed}: symmetric pseudo-inverses differ by {e:.2e}");
            assert_eq!(sym_pinv_6(&g, 1e-6), fast);
        }
    }

    #[test]
    fn near_singular_matrices_take_the_eigen_path_and_truncate() {
        // Row 5 = row 0 + 1e-9 × noise: σ_min ≈ 1e-9 σ_max < rtol σ_max, so it must be cut.
        let mut a = random_6xn(12, 7);
        let noise = random_6xn(12, 8);
        let r = a.row(0) + noise.row(0) * 1e-9;
        a.row_mut(5).copy_from(&r);
        let mut p = MatNx6::zeros(12);
        assert_eq!(pinv_6xn_with_path(&a, 1e-6, &mut p), (5, PinvPath::Eigen));
        assert!((&a * &p * &a - &a).amax() < 1e-6);
        // Exactly rank deficient: Cholesky may even succeed on the rounded Gram matrix; the bound
        // still sends it to the eigen path.
        let r0 = a.row(0).clone_owned();
        a.row_mut(5).copy_from(&r0);
        assert_eq!(pinv_6xn_with_path(&a, 1e-6, &mut p), (5, PinvPath::Eigen));
        // σ_min / σ_max = 2e-6: kept by the eigen path (rank 6), but λ_min = 4e-12 is below the
        // bound's 1e-12 · tr(G) = 5e-12, so nothing is proven: the eigen path computes it.
        let b = Mat6xN::from_fn(6, |i, j| {
            if i != j {
                0.0
            } else if i == 5 {
                2e-6
            } else {
                1.0
            }
        });
        assert_eq!(pinv_6xn_with_path(&b, 1e-6, &mut MatNx6::zeros(6)), (6, PinvPath::Eigen));
        // Symmetric: rank 3; then one with an eigenvalue 1e-8 of the largest.
        let c = random_6xn(3, 9);
        let g = &c * c.transpose();
        let (p, path) = sym_pinv_6_with_path(&g, 1e-6);
        assert_eq!(path, PinvPath::Eigen);
        assert!((g * p * g - g).amax() < 1e-9 * g.amax());
        let d = Matrix6::from_diagonal(&nalgebra::Vector6::new(1.0, 1.0, 1.0, 1.0, 1.0, 1e-8));
        let (p, path) = sym_pinv_6_with_path(&d, 1e-6);
        assert_eq!(path, PinvPath::Eigen);
        assert_eq!(p[(5, 5)], 0.0);
    }

    /// The hand blocks of 9 and 12 rows (`pose` hands): the same two paths as for 6.
    #[test]
    fn symmetric_pinv_of_9_and_12_rows() {
        macro_rules! check {
            ($n:literal, $seed:literal) => {{
                type M = SMatrix<f64, $n, $n>;
                let b = random_6xn(2 * $n, $seed);
                // A well-conditioned SPD matrix from the random entries.
                let c = M::from_iterator(b.iter().take($n * $n).copied());
                let g = c * c.transpose() + M::identity() * 0.1;
                let (fast, path) = g.sym_pinv_with_path(1e-6);
                assert_eq!(path, PinvPath::Cholesky, "N = {}", $n);
                assert!((fast * g - M::identity()).amax() < 1e-10, "N = {}", $n);
                let eig = SymmetricEigen::new(g);
                let slow = sym_pinv_from_eigen(&eig.eigenvalues, &eig.eigenvectors, 1e-6);
                assert!(rel_diff(&fast, &slow) < 1e-12, "N = {}", $n);
                // Rank N − 3: the eigen path truncates, A A⁺ A = A.
                let low = c.columns(0, $n - 3) * c.columns(0, $n - 3).transpose();
                let (p, path) = low.sym_pinv_with_path(1e-6);
                assert_eq!(path, PinvPath::Eigen, "N = {}", $n);
                assert!((low * p * low - low).amax() < 1e-9 * low.amax(), "N = {}", $n);
                assert!(p.amax() < 1e6, "N = {}", $n);
            }};
        }
        check!(9, 31);
        check!(12, 32);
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
