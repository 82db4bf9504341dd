//! rns-control against Pinocchio on the two shipped humanoids, Unitree G1
//! (`assets/robots/g1/g1_29dof_rev_1_0.urdf`, 29 joints) and PAL Talos
//! (`assets/robots/talos/talos_reduced.urdf`, 32 joints): `M`, `C + G`, `C`, `G`, the CoM, the
//! CoM Jacobian, and the poses and 6 × nv Jacobians of the sole and hand frames, at seeded random
//! states, must equal Pinocchio's to [`TOL`] relative.
//!
//! The reference is `tests/data/pinocchio_reference.json`, written by
//! `tests/data/record_pinocchio_reference.py` (its header says how to run it and with which
//! versions: Pinocchio 3.4.0 from the `pin` wheel). Per robot it holds the URDF path (relative to
//! the repository root), Pinocchio's version, the joint names in rns-control's DOF order, and per
//! state `q`, `ν` and the quantities, all already in rns-control's conventions
//! (`docs/conventions.md`). The script converts Pinocchio's as follows:
//!
//! * `q`: Pinocchio's free-flyer `q = [r_B; x, y, z, w; Πθ]` is the same base pose (Hamilton
//!   quaternion, base → world, stored `[i, j, k, w]` here too); `Π` permutes the joints from
//!   URDF order of appearance (ours) to Pinocchio's depth-first order, by joint name.
//! * Velocity: Pinocchio's base velocity is the base twist in the base (local) frame, linear
//!   first; ours is `ν = [v_B; ω_B; θ̇]` in world axes (`v_B` the velocity of the base origin).
//!   So `v_pin = T ν`, `T = diag(Rᵀ, Rᵀ, Π)` with `R = R_B`.
//! * Forces are dual to velocities (`τ_pin · v_pin = τ · ν`): `τ = Tᵀ τ_pin`, `M = Tᵀ M_pin T`,
//!   `G = Tᵀ g_pin`.
//! * Accelerations: `a_pin = T ν̇ + Ṫ ν`, `Ṫ ν = [Rᵀ (v_B × ω_B); 0; 0]`. Our `C` is RNEA at
//!   `ν̇ = 0` (zero classical acceleration of the base origin), i.e. at `a_pin = Ṫ ν`, not at
//!   `a_pin = 0`: `C + G = Tᵀ rnea_pin(q, v_pin, Ṫ ν) = Tᵀ (nle_pin + M_pin Ṫ ν)`; `C` is the
//!   same with gravity zero. (Taking `Tᵀ nle_pin` instead would be off by `Tᵀ M_pin Ṫ ν`, of the
//!   order of the velocities squared: about 8 % of `C + G`'s largest entry on G1 at ±1 velocities.)
//! * Jacobians: [`frame_jacobian`] is `[v_o; ω]` of the frame origin in world axes, which is
//!   Pinocchio's `LOCAL_WORLD_ALIGNED` Jacobian per `v_pin`: `J = J_lwa T`; the CoM Jacobian
//!   likewise `J_c = J_c,pin T`. Frame poses are Pinocchio's `oMf` (world).
//! * Gravity `(0, 0, -9.81)` in both (rns-control's default, set on Pinocchio's model by the
//!   script; checked here), armature 0 in both (Pinocchio reads none from a URDF and neither URDF
//!   has `rns:armature`).
//!
//! "Relative" means: for a quantity `A` (a matrix or vector) at one state, the largest absolute
//! entry difference over the largest absolute entry of Pinocchio's `A`,
//! `max_ij |A_ij − A_pin,ij| / max_ij |A_pin,ij|`; the worst over the states (and frames) is printed
//! and must be below [`TOL`] = 1e-9. The scale is the whole matrix's, not each entry's, because
//! each entry is a sum of O(bodies) rounded products of the size of the largest entry, so both
//! libraries carry an absolute rounding error of about (bodies × ε) × max|A| ≈ 40 × 2.2e-16 ×
//! max|A| ≈ 1e-14 max|A| on every entry, and a small entry (a near-zero coupling) has no
//! relative precision of its own to demand. 1e-9 is five orders above that noise and far below
//! any modelling difference: a 1e-6 relative change of one link's mass already fails
//! (`a_perturbed_mass_fails_the_comparison`). `C` alone is normalized by its own largest entry
//! (not by `C + G`'s), which is the stricter check of the velocity terms.

use std::path::PathBuf;

use nalgebra::{DMatrix, DVector, Isometry3, Matrix6xX, Quaternion, Translation3, UnitQuaternion, Vector3};
use rns_control::{frame_jacobian, update_all, Configuration, Data, Model};

/// Largest accepted relative error (see the module doc).
const TOL: f64 = 1e-9;

const REFERENCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/pinocchio_reference.json");

fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

// ---------------------------------------------------------------------------------------------
// A minimal JSON reader (rns-control has no JSON dependency) for what the script writes: objects,
// arrays, strings and numbers (no `true`, `false` or `null`). Numbers go through `f64::from_str`,
// which rounds correctly, so Python's repr round-trips exactly.

#[derive(Debug)]
enum Json {
    Num(f64),
    Str(String),
    Arr(Vec<Json>),
    Obj(Vec<(String, Json)>),
}

impl Json {
    fn parse(text: &str) -> Json {
        let mut p = Parser { s: text.as_bytes(), i: 0 };
        let v = p.value();
        p.ws();
        assert_eq!(p.i, p.s.len(), "trailing characters after the JSON value at byte {}", p.i);
        v
    }

    fn get(&self, key: &str) -> &Json {
        match self {
            Json::Obj(fields) => {
                fields.iter().find(|(k, _)| k == key).map(|(_, v)| v).unwrap_or_else(|| panic!("no key {key:?}"))
            }
            other => panic!("expected an object with key {key:?}, got {other:?}"),
        }
    }

    fn str(&self) -> &str {
        match self {
            Json::Str(s) => s,
            other => panic!("expected a string, got {other:?}"),
        }
    }

    fn num(&self) -> f64 {
        match self {
            Json::Num(x) => *x,
            other => panic!("expected a number, got {other:?}"),
        }
    }

    fn arr(&self) -> &[Json] {
        match self {
            Json::Arr(a) => a,
            other => panic!("expected an array, got {other:?}"),
        }
    }

    fn nums(&self) -> Vec<f64> {
        self.arr().iter().map(Json::num).collect()
    }
}

struct Parser<'a> {
    s: &'a [u8],
    i: usize,
}

impl Parser<'_> {
    fn ws(&mut self) {
        while self.i < self.s.len() && matches!(self.s[self.i], b' ' | b'\n' | b'\r' | b'\t') {
            self.i += 1;
        }
    }

    fn expect(&mut self, c: u8) {
        self.ws();
        assert_eq!(self.s.get(self.i), Some(&c), "expected {:?} at byte {}", c as char, self.i);
        self.i += 1;
    }

    fn value(&mut self) -> Json {
        self.ws();
        match self.s.get(self.i) {
            Some(b'{') => {
                self.i += 1;
                let mut fields = Vec::new();
                self.ws();
                if self.s.get(self.i) == Some(&b'}') {
                    self.i += 1;
                    return Json::Obj(fields);
                }
                loop {
                    self.ws();
                    let key = self.string();
                    self.expect(b':');
                    fields.push((key, self.value()));
                    self.ws();
                    match self.s.get(self.i) {
                        Some(b',') => self.i += 1,
                        Some(b'}') => {
                            self.i += 1;
                            return Json::Obj(fields);
                        }
                        _ => panic!("expected ',' or '}}' at byte {}", self.i),
                    }
                }
            }
            Some(b'[') => {
                self.i += 1;
                let mut items = Vec::new();
                self.ws();
                if self.s.get(self.i) == Some(&b']') {
                    self.i += 1;
                    return Json::Arr(items);
                }
                loop {
                    items.push(self.value());
                    self.ws();
                    match self.s.get(self.i) {
                        Some(b',') => self.i += 1,
                        Some(b']') => {
                            self.i += 1;
                            return Json::Arr(items);
                        }
                        _ => panic!("expected ',' or ']' at byte {}", self.i),
                    }
                }
            }
            Some(b'"') => Json::Str(self.string()),
            Some(_) => {
                let start = self.i;
                while self.i < self.s.len() && matches!(self.s[self.i], b'0'..=b'9' | b'-' | b'+' | b'.' | b'e' | b'E')
                {
                    self.i += 1;
                }
                let text = std::str::from_utf8(&self.s[start..self.i]).expect("ASCII number");
                Json::Num(text.parse().unwrap_or_else(|e| panic!("bad number {text:?} at byte {start}: {e}")))
            }
            None => panic!("unexpected end of JSON"),
        }
    }

    fn string(&mut self) -> String {
        self.expect(b'"');
        let mut out = String::new();
        loop {
            let c = *self.s.get(self.i).expect("unterminated string");
            self.i += 1;
            match c {
                b'"' => return out,
                b'\\' => {
                    let e = self.s[self.i];
                    self.i += 1;
                    out.push(match e {
                        b'"' => '"',
                        b'\\' => '\\',
                        b'/' => '/',
                        b'n' => '\n',
                        b't' => '\t',
                        b'r' => '\r',
                        b'b' => '\u{8}',
                        b'f' => '\u{c}',
                        b'u' => {
                            let hex = std::str::from_utf8(&self.s[self.i..self.i + 4]).expect("ASCII escape");
                            self.i += 4;
                            char::from_u32(u32::from_str_radix(hex, 16).expect("hex escape")).expect("BMP escape")
                        }
                        _ => panic!("bad escape at byte {}", self.i),
                    });
                }
                _ => {
                    // Multi-byte UTF-8 passes through byte by byte.
                    let start = self.i - 1;
                    let mut end = self.i;
                    while end < self.s.len() && (self.s[end] & 0xC0) == 0x80 {
                        end += 1;
                    }
                    out.push_str(std::str::from_utf8(&self.s[start..end]).expect("UTF-8 string"));
                    self.i = end;
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------

/// `max |got − want| / max |want|` (see the module doc).
fn rel_err(got: &DMatrix<f64>, want: &DMatrix<f64>) -> f64 {
    assert_eq!(got.shape(), want.shape(), "shapes differ");
    let scale = want.amax();
    assert!(scale > 0.0, "a reference quantity is all zeros");
    (got - want).amax() / scale
}

fn row_major(rows: usize, cols: usize, v: &[f64]) -> DMatrix<f64> {
    assert_eq!(v.len(), rows * cols, "expected {rows} × {cols} entries");
    DMatrix::from_row_slice(rows, cols, v)
}

fn column(v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_column_slice(v.len(), 1, v)
}

/// The quantities compared, in print order.
const QUANTITIES: [&str; 9] =
    ["M", "C+G", "C", "G", "CoM", "CoM Jacobian", "frame position", "frame rotation", "frame Jacobian"];

/// Worst relative error per quantity (same order as [`QUANTITIES`]) of `model` against the
/// reference `robot` over all its states and frames.
fn worst_errors(model: &Model, robot: &Json) -> [f64; 9] {
    let nv = robot.get("nv").num() as usize;
    assert_eq!(model.nv(), nv, "nv");
    let frames: Vec<_> = robot
        .get("frame_names")
        .arr()
        .iter()
        .map(|f| (f.str(), model.frame_id(f.str()).unwrap_or_else(|| panic!("rns-control has no frame {}", f.str()))))
        .collect();
    let mut data = Data::new(model);
    let mut jac = Matrix6xX::zeros(nv);
    let mut worst = [0.0f64; 9];
    for state in robot.get("states").arr() {
        let p = state.get("base_position").nums();
        let quat = state.get("base_quaternion_ijkw").nums();
        // Unchecked: the recorded quaternion is unit to rounding, and Pinocchio used exactly it.
        let rot = UnitQuaternion::new_unchecked(Quaternion::new(quat[3], quat[0], quat[1], quat[2]));
        let q = Configuration {
            base: Isometry3::from_parts(Translation3::new(p[0], p[1], p[2]), rot),
            joints: DVector::from_vec(state.get("joints").nums()),
        };
        let v = DVector::from_vec(state.get("velocity").nums());
        update_all(model, &mut data, &q, &v);

        let upper = state.get("mass_matrix_upper").nums();
        assert_eq!(upper.len(), nv * (nv + 1) / 2, "upper triangle of M");
        let mut m_ref = DMatrix::zeros(nv, nv);
        let mut k = 0;
        for i in 0..nv {
            for j in i..nv {
                m_ref[(i, j)] = upper[k];
                m_ref[(j, i)] = upper[k];
                k += 1;
            }
        }
        let nle = &data.bias_velocity + &data.bias_gravity;
        let com_jac = DMatrix::from_iterator(3, nv, data.com_jacobian.iter().copied());
        let errs = [
            rel_err(&data.mass_matrix, &m_ref),
            rel_err(&column(nle.as_slice()), &column(&state.get("nle").nums())),
            rel_err(&column(data.bias_velocity.as_slice()), &column(&state.get("c").nums())),
            rel_err(&column(data.bias_gravity.as_slice()), &column(&state.get("g").nums())),
            rel_err(&column(data.com.as_slice()), &column(&state.get("com").nums())),
            rel_err(&com_jac, &row_major(3, nv, &state.get("com_jacobian").nums())),
        ];
        for (w, e) in worst.iter_mut().zip(errs) {
            *w = w.max(e);
        }
        for &(name, id) in &frames {
            let f = state.get("frames").get(name);
            let pose = &data.frame_pose[id.index()];
            let pos = pose.translation.vector;
            let r = pose.rotation.to_rotation_matrix();
            frame_jacobian(model, &data, id, &mut jac);
            let jac_dyn = DMatrix::from_iterator(6, nv, jac.iter().copied());
            worst[6] = worst[6].max(rel_err(&column(pos.as_slice()), &column(&f.get("position").nums())));
            worst[7] = worst[7].max(rel_err(
                &DMatrix::from_iterator(3, 3, r.matrix().iter().copied()),
                &row_major(3, 3, &f.get("rotation").nums()),
            ));
            worst[8] = worst[8].max(rel_err(&jac_dyn, &row_major(6, nv, &f.get("jacobian").nums())));
        }
    }
    worst
}

fn reference() -> Json {
    let text = std::fs::read_to_string(REFERENCE).unwrap_or_else(|e| panic!("{REFERENCE}: {e}"));
    Json::parse(&text)
}

fn robot<'a>(reference: &'a Json, name: &str) -> &'a Json {
    reference.get("robots").arr().iter().find(|r| r.get("name").str() == name).unwrap_or_else(|| panic!("no {name}"))
}

/// Loads the robot's URDF with rns-control and checks what the comparison takes for granted:
/// the DOF order (by joint name), gravity and armature, and the total mass.
fn load(robot: &Json) -> Model {
    let urdf = robot.get("urdf").str();
    let model = Model::from_urdf_file(repo_root().join(urdf)).unwrap_or_else(|e| panic!("{urdf}: {e}"));
    let names: Vec<&str> = robot.get("joint_names").arr().iter().map(Json::str).collect();
    assert_eq!(model.joint_names(), names.as_slice(), "{urdf}: DOF order");
    let g = reference().get("gravity").nums();
    assert_eq!(model.gravity(), Vector3::new(g[0], g[1], g[2]), "{urdf}: gravity");
    assert!(model.armature().iter().all(|&a| a == 0.0), "{urdf}: armature is not zero");
    let mass = robot.get("total_mass").num();
    assert!((model.total_mass() - mass).abs() <= 1e-12 * mass, "{urdf}: total mass {} vs {mass}", model.total_mass());
    model
}

fn check(name: &str) {
    let reference = reference();
    let robot = robot(&reference, name);
    let model = load(robot);
    let worst = worst_errors(&model, robot);
    println!(
        "{name} ({}, Pinocchio {}, {} states): worst relative error",
        robot.get("urdf").str(),
        robot.get("pinocchio_version").str(),
        robot.get("states").arr().len()
    );
    for (q, e) in QUANTITIES.iter().zip(worst) {
        println!("  {q:<15} {e:.2e}");
    }
    let bad: Vec<String> = QUANTITIES
        .iter()
        .zip(worst)
        .filter(|(_, e)| e.is_nan() || *e > TOL)
        .map(|(q, e)| format!("{q} {e:.2e}"))
        .collect();
    assert!(
        bad.is_empty(),
        "{name}: rns-control differs from Pinocchio by more than {TOL:e} relative: {}",
        bad.join(", ")
    );
}

#[test]
fn g1_matches_pinocchio() {
    check("g1");
}

#[test]
fn talos_matches_pinocchio() {
    check("talos");
}

/// The comparison can fail: G1 with its pelvis 1e-6 heavier (and its rotational inertia 1e-6
/// larger) is rejected on `M`, `C + G`, `C`, `G`, the CoM and the CoM Jacobian (by about 1e-7,
/// two orders above [`TOL`]); the kinematic quantities do not see it.
#[test]
fn a_perturbed_mass_fails_the_comparison() {
    let reference = reference();
    let robot = robot(&reference, "g1");
    let model = load(robot);
    let mut scales = vec![1.0; model.bodies().len()];
    scales[0] = 1.0 + 1e-6;
    let perturbed = model.with_inertia_scales(&scales).expect("valid scales");
    let worst = worst_errors(&perturbed, robot);
    for (q, e) in QUANTITIES.iter().zip(worst) {
        println!("perturbed g1: {q:<15} {e:.2e}");
    }
    for (i, q) in QUANTITIES.iter().enumerate().take(6) {
        assert!(worst[i] > TOL, "a 1e-6 pelvis mass change went unnoticed in {q}: {:.2e}", worst[i]);
    }
}
