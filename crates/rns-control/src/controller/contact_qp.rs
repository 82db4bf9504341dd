//! The contact QP: the two foot wrenches closest to the paper's distribution (13)(14) that a
//! floor can exert.
//!
//! # The problem
//! Unknowns: the foot wrenches `y_k = [f'_k; n'_k]`, k = right, left, in the **sole frame** k
//! (moment about the sole frame origin, which lies in the sole plane). With `R_k` the sole
//! rotation and `r_k` the sole origin relative to the waist origin (world axes), the world wrench
//! is `[R_k f'_k; R_k n'_k]` and it acts on B as `B_k y_k = [R_k f'; [r_k]× R_k f' + R_k n']`.
//!
//! ```text
//! minimise   ½ Σ_k  w_f ‖f'_k − f'⁰_k‖² + w_m ‖n'_k − n'⁰_k‖²      (y⁰: the paper's (13)(14), in sole axes)
//! subject to Σ_k B_k y_k = 𝓕_feet          (𝓕_imp of (13) minus the hands' share of (14))
//!            f'_z ≥ f_min                                    (each sole: unilateral contact)
//!            ‖(f'_x, f'_y)‖ ≤ μ f'_z                         (Coulomb cone, exact second-order cone)
//!            a_i · p ≤ b_i − margin, p = (−n'_y, n'_x) / f'_z  (CoP in the sole polygon shrunk by the margin,
//!                                                             written a_i·(−n'_y, n'_x) ≤ (b_i − margin) f'_z)
//!            τ_min(y_k) ≤ τ'_z ≤ τ_max(y_k)                   (torsional friction, optional: see below)
//! ```
//! The torsional limit (`torsion_model`) is by default the yaw part of the contact wrench cone
//! of the sole's rectangle with point friction at its corners (Caron et al., ICRA 2015;
//! [`rectangle_torsion_rows`]: 8 linear rows, with the pyramid μ/√2 inscribed in the cone): the
//! yaw moment about the rectangle's centre a sole can take shrinks to zero as its CoP nears a
//! corner. The alternative `coefficient` model is `|n'_z| ≤ γ f'_z` about the sole origin. On
//! the edge scenario with contact feet, that fixed limit (γ = 1 cm) let the QP ask a sole whose
//! CoP sat 3 mm from its inner heel corner for a yaw moment it could not take: the sole pivoted
//! about the corner and the run stopped (docs/distribution.md).
//! The weights are the same for the three axes, so the objective does not depend on the sole
//! orientation: `w_f` (`force_weight`, 1/N²) and `w_m` (`moment_weight`, 1/(N·m)²; the default
//! `1/(0.05 m)²` prices a moment like the force that makes it at 5 cm). The objective is strictly
//! convex, so when the paper's wrenches already satisfy every constraint they are the unique
//! optimum: [`ContactQp::distribute`] then returns them unchanged without calling the solver.
//!
//! # Relaxation order
//! When the constraints cannot all hold, the least important one gives first, and the problem
//! is solved again:
//! 1. [`Relaxation::CopMargin`]: the margin is dropped (the CoP may reach the sole's edge);
//! 2. [`Relaxation::MomentumRate`]: the momentum-rate equality is softened to a weighted least
//!    squares term `½ ρ (w_f ‖e_f‖² + w_m ‖e_m‖²)` (`ρ` = `momentum_weight`) on the residual
//!    `e = Σ_k B_k y_k − 𝓕_feet` (margin still dropped). The contact constraints (unilateral
//!    contact, friction cone, CoP inside the sole, torsional friction when enabled) are never
//!    relaxed: a floor cannot violate them, while the controller can live with a momentum rate it
//!    does not get exactly (its feedback acts at the next step). This stage is always feasible
//!    (`f' = (0, 0, f_min)`, `n' = 0` satisfies every contact constraint).
//! 3. [`Relaxation::SolverFailed`]: the solver failed even then (numerical trouble); the paper's
//!    wrenches are returned. Never NaN.
//!
//! Dropping the torsional limit instead was tried and rejected: without it the QP puts large yaw
//! moments on a foot that carries almost nothing (|n_z| of tens of N·m at f_z = f_min), which no
//! floor gives.
//!
//! # Solver
//! Clarabel (pure Rust interior point, second-order cones, Apache-2.0), one solver object per
//! problem structure, built once with the nominal geometry and updated in place each step.
//! After a hard stage the equality residual (≈ the solver tolerance) is projected out in the
//! weighted norm, so that `Σ_k B_k y_k = 𝓕_feet` to rounding and the controller's references
//! satisfy eq. (1) exactly.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{Matrix3, Matrix6, SMatrix, Vector3, Vector6};

use super::{ControllerError, QpSettings, TorsionModel};
use crate::sole::{rectangle_torsion_rows, Edge, SolePolygon};

/// Iteration limit of one solve. The problems here converge in 8–20 iterations; the limit only
/// bounds the time of a pathological step (then the next stage is tried).
const MAX_ITERATIONS: u32 = 100;

/// Which constraint the step had to relax (each level includes the ones before it).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(u8)]
pub enum Relaxation {
    /// Every constraint holds.
    #[default]
    None,
    /// The CoP margin was dropped (the CoP stays inside the sole polygon).
    CopMargin,
    /// The momentum-rate equality was softened to least squares (the contacts still hold).
    MomentumRate,
    /// The solver failed; the paper's wrenches were kept.
    SolverFailed,
}

impl Relaxation {
    /// All levels, in the relaxation order.
    pub const ALL: [Relaxation; 4] =
        [Relaxation::None, Relaxation::CopMargin, Relaxation::MomentumRate, Relaxation::SolverFailed];

    /// The level as a number, 0 = `None` … 3 = `SolverFailed` in the relaxation order (the
    /// sandbox's `qp_relaxed` CSV column).
    pub fn code(self) -> u8 {
        self as u8
    }

    /// A short name for logs: `none`, `cop_margin`, `momentum_rate`, `solver_failed`.
    pub fn as_str(self) -> &'static str {
        match self {
            Relaxation::None => "none",
            Relaxation::CopMargin => "cop_margin",
            Relaxation::MomentumRate => "momentum_rate",
            Relaxation::SolverFailed => "solver_failed",
        }
    }
}

/// What the QP needs at one step. World axes, SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactQpInput {
    /// Rotation of each sole frame, world ← sole: right, left.
    pub sole_rotation: [Matrix3<f64>; 2],
    /// Each sole frame origin relative to the waist origin, `r_k`, m.
    pub sole_offset: [Vector3<f64>; 2],
    /// The wrench on B (about the waist origin) that the two feet must exert together:
    /// `𝓕_imp` minus the hands' `[f_h; r_h × f_h]`.
    pub feet_wrench: Vector6<f64>,
    /// The paper's foot wrenches of (13)(14), `[f; n]`, world axes, moment about the sole origin.
    pub target: [Vector6<f64>; 2],
}

/// What the QP returns.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactQpOutput {
    /// Foot wrenches `[f; n]` on the robot, world axes, moment about the sole origin.
    pub foot_wrench: [Vector6<f64>; 2],
    /// The relaxation the step needed.
    pub relaxed: Relaxation,
    /// False when the target already satisfied every constraint (no solve).
    pub solved: bool,
    /// Interior-point iterations, summed over the stages tried.
    pub iterations: u32,
    /// `Σ_k B_k y_k − 𝓕_feet`: zero unless the momentum rate was relaxed.
    pub wrench_residual: Vector6<f64>,
}

/// One problem structure: a Clarabel solver and its data buffers.
struct Structure {
    solver: DefaultSolver<f64>,
    data: ProblemData,
}

/// The data of one problem structure, refilled each step.
struct ProblemData {
    /// Variables: 12 (two sole wrenches), + 6 residuals when the equality is soft.
    n: usize,
    m: usize,
    torsion: bool,
    soft: bool,
    /// Row-major dense A (m × n), refilled each step; `mask` marks the structural entries.
    dense: Vec<f64>,
    mask: Vec<bool>,
    nz: Vec<f64>,
    b: Vec<f64>,
    q: Vec<f64>,
}

/// One stage of the relaxation chain.
#[derive(Clone, Copy, Debug)]
struct Stage {
    structure: usize,
    margin: f64,
    relaxed: Relaxation,
}

/// The contact QP with its solvers (see the module docs).
pub struct ContactQp {
    geometry: Geometry,
    polygons: [SolePolygon; 2],
    structures: Vec<Structure>,
    stages: Vec<Stage>,
}

/// What the constraint rows are made of.
struct Geometry {
    settings: QpSettings,
    edges: [Vec<Edge>; 2],
    /// Per sole, the torsion rows of [`TorsionModel::Rectangle`] (all `a · y ≤ 0`).
    torsion_rows: [[[f64; 6]; 8]; 2],
}

/// `B_k` of the module docs: sole-frame wrench → wrench on B about the waist origin.
fn wrench_map(rotation: &Matrix3<f64>, offset: &Vector3<f64>) -> SMatrix<f64, 6, 6> {
    let mut b = SMatrix::<f64, 6, 6>::zeros();
    b.fixed_view_mut::<3, 3>(0, 0).copy_from(rotation);
    b.fixed_view_mut::<3, 3>(3, 0).copy_from(&(offset.cross_matrix() * rotation));
    b.fixed_view_mut::<3, 3>(3, 3).copy_from(rotation);
    b
}

fn rotate(rotation: &Matrix3<f64>, w: &Vector6<f64>) -> Vector6<f64> {
    let f = rotation * w.fixed_rows::<3>(0);
    let n = rotation * w.fixed_rows::<3>(3);
    Vector6::new(f.x, f.y, f.z, n.x, n.y, n.z)
}

fn rotate_back(rotation: &Matrix3<f64>, w: &Vector6<f64>) -> Vector6<f64> {
    rotate(&rotation.transpose(), w)
}

impl Geometry {
    /// Rows of foot `k`'s linear inequalities (`row · y_k ≤ rhs`): f_min, the CoP edges, and
    /// the torsion pair when `torsion`.
    fn foot_rows(&self, k: usize, torsion: bool, margin: f64, mut put: impl FnMut([f64; 6], f64)) {
        let s = &self.settings;
        put([0.0, 0.0, -1.0, 0.0, 0.0, 0.0], -s.min_normal_force);
        for e in &self.edges[k] {
            // a · (−n_y, n_x) ≤ (b − margin) f_z
            put([0.0, 0.0, -(e.offset - margin), e.normal.y, -e.normal.x, 0.0], 0.0);
        }
        if torsion {
            match s.torsion_model {
                TorsionModel::Rectangle => self.torsion_rows[k].iter().for_each(|a| put(*a, 0.0)),
                TorsionModel::Coefficient => {
                    let g = s.torsion_coefficient;
                    put([0.0, 0.0, -g, 0.0, 0.0, 1.0], 0.0);
                    put([0.0, 0.0, -g, 0.0, 0.0, -1.0], 0.0);
                }
            }
        }
    }

    fn n_foot_rows(&self, k: usize, torsion: bool) -> usize {
        let torsion_rows = match (torsion, self.settings.torsion_model) {
            (false, _) => 0,
            (true, TorsionModel::Rectangle) => 8,
            (true, TorsionModel::Coefficient) => 2,
        };
        1 + self.edges[k].len() + torsion_rows
    }

    /// Writes A (dense), b and q of `st` for the given margin and input.
    fn fill(&self, st: &mut ProblemData, margin: f64, input: &ContactQpInput) {
        let n = st.n;
        st.dense.iter_mut().for_each(|v| *v = 0.0);
        st.b.iter_mut().for_each(|v| *v = 0.0);
        // Equality rows: Σ_k B_k y_k (− e) = 𝓕_feet.
        for k in 0..2 {
            let bk = wrench_map(&input.sole_rotation[k], &input.sole_offset[k]);
            for r in 0..6 {
                for c in 0..6 {
                    st.dense[r * n + 6 * k + c] = bk[(r, c)];
                }
            }
        }
        if st.soft {
            for r in 0..6 {
                st.dense[r * n + 12 + r] = -1.0;
            }
        }
        for r in 0..6 {
            st.b[r] = input.feet_wrench[r];
        }
        // Linear inequalities, then the two friction cones (s = (μ f_z, f_x, f_y) ∈ SOC).
        let mut row = 6;
        for k in 0..2 {
            self.foot_rows(k, st.torsion, margin, |a, rhs| {
                for (c, v) in a.iter().enumerate() {
                    st.dense[row * n + 6 * k + c] = *v;
                }
                st.b[row] = rhs;
                row += 1;
            });
        }
        let mu = self.settings.friction_coefficient;
        for k in 0..2 {
            st.dense[row * n + 6 * k + 2] = -mu;
            st.dense[(row + 1) * n + 6 * k] = -1.0;
            st.dense[(row + 2) * n + 6 * k + 1] = -1.0;
            row += 3;
        }
        debug_assert_eq!(row, st.m);
        // q = −W y⁰ (sole axes).
        let s = &self.settings;
        for k in 0..2 {
            let y0 = rotate_back(&input.sole_rotation[k], &input.target[k]);
            for c in 0..6 {
                let w = if c < 3 { s.force_weight } else { s.moment_weight };
                st.q[6 * k + c] = -w * y0[c];
            }
        }
        for c in 12..n {
            st.q[c] = 0.0;
        }
    }
}

impl ContactQp {
    /// Builds the solvers for `settings` (already validated) and the two sole polygons (right,
    /// left, each in its sole frame). `nominal` gives the geometry the solvers' scaling is
    /// computed from (the standing posture). Errors name the config key.
    pub fn new(
        settings: &QpSettings,
        polygons: [SolePolygon; 2],
        nominal: &ContactQpInput,
    ) -> Result<Self, ControllerError> {
        settings.validate()?;
        for (p, key) in polygons.iter().zip(["right_sole", "left_sole"]) {
            let r = p.inradius();
            if settings.cop_margin >= r {
                return Err(ControllerError::SolePolygon {
                    key: "controller.qp.cop_margin".into(),
                    message: format!(
                        "= {} m leaves nothing of the {key} polygon; allowed: 0 ≤ margin < its inradius {r} m",
                        settings.cop_margin
                    ),
                });
            }
        }
        let edges = [polygons[0].edges().collect(), polygons[1].edges().collect()];
        let mu_pyramid = settings.friction_coefficient / std::f64::consts::SQRT_2;
        let torsion_rows = [0, 1].map(|k| {
            let (centre, half) = polygons[k].bounding_rectangle();
            rectangle_torsion_rows(&centre, &half, mu_pyramid)
        });
        let geometry = Geometry { settings: settings.clone(), edges, torsion_rows };
        let mut qp = Self { geometry, polygons, structures: Vec::new(), stages: Vec::new() };
        let torsion = settings.torsional_friction;
        let margin = settings.cop_margin;
        qp.add_structure(torsion, false, nominal)?;
        qp.add_structure(torsion, true, nominal)?;
        qp.stages.push(Stage { structure: 0, margin, relaxed: Relaxation::None });
        if margin > 0.0 {
            qp.stages.push(Stage { structure: 0, margin: 0.0, relaxed: Relaxation::CopMargin });
        }
        qp.stages.push(Stage { structure: 1, margin: 0.0, relaxed: Relaxation::MomentumRate });
        Ok(qp)
    }

    /// The settings in use.
    pub fn settings(&self) -> &QpSettings {
        &self.geometry.settings
    }

    /// The sole polygons (right, left), sole frames.
    pub fn polygons(&self) -> &[SolePolygon; 2] {
        &self.polygons
    }

    fn add_structure(&mut self, torsion: bool, soft: bool, nominal: &ContactQpInput) -> Result<(), ControllerError> {
        let geo = &self.geometry;
        let n = if soft { 18 } else { 12 };
        let lin = geo.n_foot_rows(0, torsion) + geo.n_foot_rows(1, torsion);
        let m = 6 + lin + 6;
        let mut mask = vec![false; m * n];
        for r in 0..6 {
            for c in 0..12 {
                mask[r * n + c] = true;
            }
            if soft {
                mask[r * n + 12 + r] = true;
            }
        }
        let mut row = 6;
        for k in 0..2 {
            let mut rows = Vec::new();
            geo.foot_rows(k, torsion, 0.0, |a, _| rows.push(a));
            for a in rows {
                let cop_row = a[3] != 0.0 || a[4] != 0.0;
                for (c, &v) in a.iter().enumerate() {
                    // CoP rows keep n_x and n_y structural even where an edge normal is axis-aligned.
                    mask[row * n + 6 * k + c] = v != 0.0 || (cop_row && (c == 3 || c == 4));
                }
                row += 1;
            }
        }
        for k in 0..2 {
            for (i, c) in [2usize, 0, 1].iter().enumerate() {
                mask[(row + 3 * k + i) * n + 6 * k + c] = true;
            }
        }
        let (colptr, rowval) = pattern(&mask, m, n);
        let nnz = rowval.len();
        let mut data = ProblemData {
            n,
            m,
            torsion,
            soft,
            dense: vec![0.0; m * n],
            mask,
            nz: vec![0.0; nnz],
            b: vec![0.0; m],
            q: vec![0.0; n],
        };
        geo.fill(&mut data, geo.settings.cop_margin, nominal);
        gather(&data.dense, &data.mask, m, n, &mut data.nz);
        let a = CscMatrix::new(m, n, colptr, rowval, data.nz.clone());
        let s = &geo.settings;
        let (wf, wm) = (s.force_weight, s.moment_weight);
        let mut diag = vec![wf, wf, wf, wm, wm, wm, wf, wf, wf, wm, wm, wm];
        if soft {
            let rho = s.momentum_weight;
            diag.extend([rho * wf; 3]);
            diag.extend([rho * wm; 3]);
        }
        let p = CscMatrix::new(n, n, (0..=n).collect(), (0..n).collect(), diag);
        let cones = [
            SupportedConeT::ZeroConeT(6),
            SupportedConeT::NonnegativeConeT(lin),
            SupportedConeT::SecondOrderConeT(3),
            SupportedConeT::SecondOrderConeT(3),
        ];
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .max_iter(MAX_ITERATIONS)
            // At most 3 refinement steps per KKT solve instead of 10: about a third less time on
            // these small problems, and the tests still see the constraints to 1e-6 (with none,
            // friction was off by 1e-6 relative).
            .iterative_refinement_max_iter(3)
            .build()
            .map_err(|e| ControllerError::QpSetup(e.to_string()))?;
        let solver = DefaultSolver::new(&p, &data.q, &a, &data.b, &cones, settings)
            .map_err(|e| ControllerError::QpSetup(e.to_string()))?;
        self.structures.push(Structure { solver, data });
        Ok(())
    }

    /// Whether foot wrenches (world axes) satisfy every constraint of the first stage exactly
    /// (no tolerance).
    pub fn is_feasible(&self, input: &ContactQpInput, wrenches: &[Vector6<f64>; 2]) -> bool {
        let geo = &self.geometry;
        let s = &geo.settings;
        (0..2).all(|k| {
            let y = rotate_back(&input.sole_rotation[k], &wrenches[k]);
            let mut ok = y[2] >= s.min_normal_force;
            geo.foot_rows(k, s.torsional_friction, s.cop_margin, |a, rhs| {
                let lhs: f64 = a.iter().zip(y.iter()).map(|(a, y)| a * y).sum();
                ok &= lhs <= rhs;
            });
            ok && y[0].hypot(y[1]) <= s.friction_coefficient * y[2]
        })
    }

    /// The distribution stage: the target when it is feasible, else [`ContactQp::solve`].
    pub fn distribute(&mut self, input: &ContactQpInput) -> ContactQpOutput {
        if self.is_feasible(input, &input.target) {
            return ContactQpOutput {
                foot_wrench: input.target,
                relaxed: Relaxation::None,
                solved: false,
                iterations: 0,
                wrench_residual: Vector6::zeros(),
            };
        }
        self.solve(input)
    }

    /// `Σ_k [f_k; n_k + r_k × f_k] − 𝓕_feet` for world-axes foot wrenches.
    pub fn residual(&self, input: &ContactQpInput, wrenches: &[Vector6<f64>; 2]) -> Vector6<f64> {
        let mut w = -input.feet_wrench;
        for k in 0..2 {
            let f = wrenches[k].fixed_rows::<3>(0).into_owned();
            let n = wrenches[k].fixed_rows::<3>(3) + input.sole_offset[k].cross(&f);
            w += Vector6::new(f.x, f.y, f.z, n.x, n.y, n.z);
        }
        w
    }

    /// Runs the relaxation chain with the solver (even when the target is feasible).
    pub fn solve(&mut self, input: &ContactQpInput) -> ContactQpOutput {
        let mut iterations = 0;
        for i in 0..self.stages.len() {
            let stage = self.stages[i];
            let st = &mut self.structures[stage.structure];
            self.geometry.fill(&mut st.data, stage.margin, input);
            let (result, its) = run(st);
            iterations += its;
            let Some(y) = result else { continue };
            let mut w = [
                rotate(&input.sole_rotation[0], &Vector6::from_column_slice(&y[0..6])),
                rotate(&input.sole_rotation[1], &Vector6::from_column_slice(&y[6..12])),
            ];
            if stage.relaxed != Relaxation::MomentumRate {
                self.project_onto_equality(input, &mut w);
            }
            let wrench_residual =
                if stage.relaxed == Relaxation::MomentumRate { self.residual(input, &w) } else { Vector6::zeros() };
            if w.iter().all(|v| v.iter().all(|x| x.is_finite())) {
                return ContactQpOutput {
                    foot_wrench: w,
                    relaxed: stage.relaxed,
                    solved: true,
                    iterations,
                    wrench_residual,
                };
            }
        }
        ContactQpOutput {
            foot_wrench: input.target,
            relaxed: Relaxation::SolverFailed,
            solved: true,
            iterations,
            wrench_residual: Vector6::zeros(),
        }
    }

    /// Removes the equality residual left by the solver's tolerance: the smallest change in the
    /// weighted norm, `Δ = W⁻¹ Bᵀ (B W⁻¹ Bᵀ)⁻¹ (−residual)` (world axes; the weights are isotropic).
    fn project_onto_equality(&self, input: &ContactQpInput, w: &mut [Vector6<f64>; 2]) {
        let res = self.residual(input, w);
        let s = &self.geometry.settings;
        let winv = Vector6::new(
            1.0 / s.force_weight,
            1.0 / s.force_weight,
            1.0 / s.force_weight,
            1.0 / s.moment_weight,
            1.0 / s.moment_weight,
            1.0 / s.moment_weight,
        );
        let maps = [
            wrench_map(&Matrix3::identity(), &input.sole_offset[0]),
            wrench_map(&Matrix3::identity(), &input.sole_offset[1]),
        ];
        let mut g = Matrix6::zeros();
        for b in &maps {
            g += b * Matrix6::from_diagonal(&winv) * b.transpose();
        }
        let Some(chol) = g.cholesky() else { return };
        let lambda = chol.solve(&(-res));
        for k in 0..2 {
            let dk = (maps[k].transpose() * lambda).component_mul(&winv);
            w[k] += dk;
        }
    }
}

/// Solves one structure whose data are filled: the sole-frame solution when the solver reached
/// an (almost) optimal point, and the iterations it took.
fn run(st: &mut Structure) -> (Option<[f64; 18]>, u32) {
    let d = &mut st.data;
    gather(&d.dense, &d.mask, d.m, d.n, &mut d.nz);
    let updated =
        st.solver.update_A(&d.nz).and_then(|_| st.solver.update_b(&d.b)).and_then(|_| st.solver.update_q(&d.q));
    if updated.is_err() {
        return (None, 0);
    }
    st.solver.solve();
    let sol = &st.solver.solution;
    let y = match sol.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            let mut y = [0.0; 18];
            y[..d.n].copy_from_slice(&sol.x);
            y.iter().all(|v| v.is_finite()).then_some(y)
        }
        _ => None,
    };
    (y, sol.iterations)
}

/// CSC column pointers and row indices of the structural entries of a row-major mask.
fn pattern(mask: &[bool], m: usize, n: usize) -> (Vec<usize>, Vec<usize>) {
    let mut colptr = Vec::with_capacity(n + 1);
    let mut rowval = Vec::new();
    colptr.push(0);
    for c in 0..n {
        for r in 0..m {
            if mask[r * n + c] {
                rowval.push(r);
            }
        }
        colptr.push(rowval.len());
    }
    (colptr, rowval)
}

/// The structural entries of `dense`, in CSC order.
fn gather(dense: &[f64], mask: &[bool], m: usize, n: usize, out: &mut [f64]) {
    let mut i = 0;
    for c in 0..n {
        for r in 0..m {
            if mask[r * n + c] {
                out[i] = dense[r * n + c];
                i += 1;
            }
        }
    }
}
