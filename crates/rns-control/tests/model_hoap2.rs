//! HOAP-2 specific checks on `assets/hoap2.urdf`: mass, the standing posture's CoM, and the
//! left/right mirror symmetry of the dynamics.

use crate::model_support;

use model_support::*;
use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};
use rns_control::{update_all, Configuration, Data, Model};

/// Σ of the 21 `mass` entries of the reference `HOAP-2withoutsensor.body`:
///
/// ```text
///   ROOT      2.1792978
/// + right leg 0.039388 + 0.172696 + 0.438575 + 0.285982 + 0.171128 + 0.136753 = 1.244522
/// + left leg  0.039388 + 0.172696 + 0.438537 + 0.285827 + 0.171128 + 0.136753 = 1.244329
/// + right arm 0.199031 + 0.201439 + 0.220645 + 0.167552 = 0.788667
/// + left arm  0.199031 + 0.201439 + 0.218287 + 0.167592 = 0.786349
/// = 6.2431648 kg
/// ```
const REFERENCE_TOTAL_MASS: f64 = 6.2431648;

#[test]
fn total_mass_is_the_reference_sum() {
    let m = hoap2();
    // The masses are copied digit for digit; only the summation rounds (~1e-15).
    assert!((m.total_mass() - REFERENCE_TOTAL_MASS).abs() < 1e-12, "{}", m.total_mass());
    let body_sum: f64 = m.bodies().iter().map(|b| b.mass).sum();
    assert!((body_sum - REFERENCE_TOTAL_MASS).abs() < 1e-12);
    // The end frames are massless links merged into the ankle/forearm bodies.
    assert!((m.bodies()[6].mass - 0.136753).abs() < 1e-15);
}

/// The reference standing posture (README): legs 0, 0, -0.523599, 1.047198, -0.523599, 0;
/// arms 1.745329, 0, 0, -0.523599; base identity.
fn standing(model: &Model) -> Configuration {
    let leg = [0.0, 0.0, -0.523599, 1.047198, -0.523599, 0.0];
    let arm = [1.745329, 0.0, 0.0, -0.523599];
    let mut q = Configuration::neutral(model);
    for (k, v) in leg.iter().chain(leg.iter()).chain(arm.iter()).chain(arm.iter()).enumerate() {
        q.joints[k] = *v;
    }
    q
}

#[test]
fn standing_posture_com_lies_over_the_feet() {
    let model = hoap2();
    let mut data = Data::new(&model);
    let q = standing(&model);
    update_all(&model, &mut data, &q, &DVector::zeros(model.nv()));
    let c = data.com;
    let rf = data.frame_pose[model.frame_id("RLEGEE").unwrap().index()].translation.vector;
    let lf = data.frame_pose[model.frame_id("LLEGEE").unwrap().index()].translation.vector;
    eprintln!("CoM {c:?}, right sole {rf:?}, left sole {lf:?}");
    // Soles 0.2102 m below the waist (the reference root height 0.21019 m), flat, side by side.
    assert!((rf.z + 0.21019).abs() < 1e-3 && (lf.z - rf.z).abs() < 1e-12);
    assert!((rf.x - lf.x).abs() < 1e-12 && (rf.y + lf.y).abs() < 1e-12);
    // Between the feet: the only left/right asymmetries are the slightly different reference
    // masses (≤ 2.4 g, at ≤ 0.2 m from the plane of symmetry: ≤ 0.1 mm) and the 0.09 mm CoM
    // offset of ROOT; 5 mm is a bound with margin that a sign error in a y offset (≥ 39 mm ·
    // 1.2 kg / 6.2 kg ≈ 7.5 mm) would still break.
    assert!(c.y.abs() < 5e-3, "CoM y = {}", c.y);
    // Over the foot in x: the sole plate spans [-0.040, +0.058] m about the ankle (box 0.098 m
    // long, centred 0.009 m in front of the sole frame).
    assert!(c.x > rf.x - 0.040 && c.x < rf.x + 0.058, "CoM x = {} vs ankle {}", c.x, rf.x);
    // Height: above the waist-to-sole midpoint (the 2.18 kg trunk sits above the waist) and
    // below the trunk's own CoM (0.126 m), since every other link hangs lower than that.
    assert!(c.z > 0.5 * rf.z && c.z < 0.12598499525362158, "CoM z = {}", c.z);
}

/// Mirror across the xz plane: Σ = diag(1, -1, 1). For the joints, right ↔ left, and the
/// angle keeps its sign for axes normal to the plane (y: pitch) and flips for axes in it (x, z),
/// i.e. sign = -(Σ a)·a' for the (pseudo-vector) axes a, a' of the two joints.
struct Mirror {
    perm: Vec<usize>,
    sign: Vec<f64>,
}

fn sigma() -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0))
}

impl Mirror {
    fn new(model: &Model) -> Self {
        let mut perm = Vec::new();
        let mut sign = Vec::new();
        for (k, name) in model.joint_names().iter().enumerate() {
            let other =
                if let Some(rest) = name.strip_prefix('R') { format!("L{rest}") } else { format!("R{}", &name[1..]) };
            let j = model.joint_index(&other).expect("mirror joint").index();
            let a = model.joint_axis(model.joint_index(name).unwrap());
            let b = model.joint_axis(model.joint_index(&other).unwrap());
            perm.push(j);
            sign.push(-(sigma() * a).dot(&b));
            assert!(sign[k].abs() == 1.0);
        }
        Self { perm, sign }
    }

    /// The signed permutation P acting on ν (and on generalized forces): v_B → Σ v_B,
    /// ω_B → -Σ ω_B (a pseudo-vector), θ̇_k → sign_k θ̇ at the mirror joint.
    fn matrix(&self) -> DMatrix<f64> {
        let n = self.perm.len();
        let mut p = DMatrix::zeros(n + 6, n + 6);
        let s = sigma();
        for i in 0..3 {
            p[(i, i)] = s[(i, i)];
            p[(3 + i, 3 + i)] = -s[(i, i)];
        }
        for k in 0..n {
            p[(6 + self.perm[k], 6 + k)] = self.sign[k];
        }
        p
    }

    fn configuration(&self, q: &Configuration) -> Configuration {
        let s = sigma();
        let r = q.base.rotation.to_rotation_matrix();
        let rm = nalgebra::Rotation3::from_matrix_unchecked(s * r.matrix() * s);
        let mut joints = DVector::zeros(q.joints.len());
        for k in 0..q.joints.len() {
            joints[self.perm[k]] = self.sign[k] * q.joints[k];
        }
        Configuration {
            base: Isometry3::from_parts(
                Translation3::from(s * q.base.translation.vector),
                UnitQuaternion::from_rotation_matrix(&rm),
            ),
            joints,
        }
    }
}

/// The mismatches `[M, C, G, CoM]` between the mirrored robot and the mirrored dynamics.
fn mirror_mismatch(model: &Model, seed: u64) -> [f64; 4] {
    let mirror = Mirror::new(model);
    let p = mirror.matrix();
    let mut r = rng(seed);
    let mut a = Data::new(model);
    let mut b = Data::new(model);
    let mut worst = [0.0f64; 4];
    for _ in 0..5 {
        let q = random_configuration(model, &mut r);
        let v = random_vector(model.nv(), 1.0, &mut r);
        update_all(model, &mut a, &q, &v);
        update_all(model, &mut b, &mirror.configuration(&q), &(&p * &v));
        worst[0] = worst[0].max(max_abs(&(&b.mass_matrix - &p * &a.mass_matrix * p.transpose())));
        worst[1] = worst[1].max((&b.bias_velocity - &p * &a.bias_velocity).abs().max());
        worst[2] = worst[2].max((&b.bias_gravity - &p * &a.bias_gravity).abs().max());
        worst[3] = worst[3].max((b.com - sigma() * a.com).abs().max());
    }
    worst
}

/// HOAP-2 with the left side's inertials replaced by the exact mirror images of the right
/// side's (origin y → -y, ixy → -ixy, iyz → -iyz) and the trunk's made symmetric (CoM y = 0,
/// ixy = iyz = 0).
fn exactly_symmetric_hoap2() -> Model {
    let text = std::fs::read_to_string(hoap2_path()).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let inertial = |link: &str| {
        doc.root_element()
            .children()
            .find(|n| n.has_tag_name("link") && n.attribute("name") == Some(link))
            .and_then(|l| l.children().find(|n| n.has_tag_name("inertial")))
            .unwrap_or_else(|| panic!("inertial of {link}"))
    };
    let num = |n: roxmltree::Node, tag: &str, attr: &str| -> Vec<f64> {
        let e = n.children().find(|c| c.has_tag_name(tag)).unwrap();
        e.attribute(attr).unwrap().split_whitespace().map(|x| x.parse().unwrap()).collect()
    };
    let write = |c: &[f64], mass: f64, i: &[f64; 6]| {
        format!(
            "<inertial><origin xyz=\"{:e} {:e} {:e}\" rpy=\"0 0 0\"/><mass value=\"{mass:e}\"/><inertia ixx=\"{:e}\" ixy=\"{:e}\" ixz=\"{:e}\" iyy=\"{:e}\" iyz=\"{:e}\" izz=\"{:e}\"/></inertial>",
            c[0], c[1], c[2], i[0], i[1], i[2], i[3], i[4], i[5]
        )
    };
    let tensor = |n: roxmltree::Node| -> [f64; 6] {
        let e = n.children().find(|c| c.has_tag_name("inertia")).unwrap();
        ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"].map(|a| e.attribute(a).unwrap().parse().unwrap())
    };
    let mut edits: Vec<(std::ops::Range<usize>, String)> = Vec::new();
    for side in ["LEG", "ARM"] {
        let count = if side == "LEG" { 6 } else { 4 };
        for k in 1..=count {
            let right = inertial(&format!("R{side}{k}"));
            let left = inertial(&format!("L{side}{k}"));
            let c = num(right, "origin", "xyz");
            let mass = num(right, "mass", "value")[0];
            let i = tensor(right);
            let mirrored = write(&[c[0], -c[1], c[2]], mass, &[i[0], -i[1], i[2], i[3], -i[4], i[5]]);
            edits.push((left.range(), mirrored));
        }
    }
    let root = inertial("ROOT");
    let c = num(root, "origin", "xyz");
    let i = tensor(root);
    edits.push((
        root.range(),
        write(&[c[0], 0.0, c[2]], num(root, "mass", "value")[0], &[i[0], 0.0, i[2], i[3], 0.0, i[5]]),
    ));
    edits.sort_by_key(|e| std::cmp::Reverse(e.0.start));
    let mut out = text.clone();
    for (range, s) in edits {
        out.replace_range(range, &s);
    }
    Model::from_urdf_str(&out, "hoap2-symmetrised").unwrap()
}

#[test]
fn mirror_symmetry_is_exact_for_a_symmetrised_hoap2() {
    // With exactly mirrored data the algorithms must commute with the mirror up to rounding:
    // M(q') = P M(q) Pᵀ, C(q', Pν) = P C(q, ν), G(q') = P G(q), r_c(q') = Σ r_c(q).
    let w = mirror_mismatch(&exactly_symmetric_hoap2(), 31);
    eprintln!("symmetrised: {w:?}");
    assert!(w.iter().all(|e| *e < 1e-12), "{w:?}");
}

#[test]
fn mirror_symmetry_of_hoap2_within_the_reference_asymmetry() {
    // The reference data is slightly asymmetric: LARM3 is 2.36 g lighter than RARM3 (1.1 %)
    // and its first moment m·c smaller by 2.2e-4 kg·m, the leg masses differ by ≤ 0.16 g, a few
    // CoM coordinates by ~0.1 mm, and ROOT has a CoM y of 0.09 mm and ixy, iyz ≈ 4.4e-5 kg·m².
    // The mismatch is bounded by the effect of those differences, with r ≤ 0.35 m the reach of
    // a hand from the waist:
    // - M: Δm·r² + Δ(m c)·2r + 2·|ROOT ixy| ≈ 2.9e-4 + 1.5e-4 + 0.9e-4 ≈ 5.3e-4 → 6e-4;
    // - G: (Δm·r + Δ(m c))·g + ROOT's 2.2 kg · 0.09 mm · g ≈ 1.0e-2 → 1.5e-2 N·m;
    // - C: M's bound times velocity products ≤ (1 rad/s · ~2.5)² ≈ 6 → 3e-3;
    // - CoM: (Δm·r + Δ(m c) + 2.2 kg · 0.09 mm) / 6.24 kg ≈ 2e-4 m.
    // A genuine symmetry bug (sign of a y offset, a swapped axis) is at least 10x larger
    // (39 mm hip offsets, 0.1 m arm offsets on ~0.2 kg links); the exactly symmetrised model
    // above checks the algorithms to rounding.
    let w = mirror_mismatch(&hoap2(), 32);
    eprintln!("reference: {w:?}");
    assert!(w[0] < 6e-4, "M: {:e}", w[0]);
    assert!(w[1] < 3e-3, "C: {:e}", w[1]);
    assert!(w[2] < 1.5e-2, "G: {:e}", w[2]);
    assert!(w[3] < 2e-4, "CoM: {:e}", w[3]);
}

#[test]
fn feet_are_exact_mirror_images() {
    // The leg kinematics (offsets, axes) are exactly symmetric in the reference: the mirrored
    // configuration puts the left sole where the mirror of the right sole was, to rounding.
    let model = hoap2();
    let mirror = Mirror::new(&model);
    let mut r = rng(33);
    let mut a = Data::new(&model);
    let mut b = Data::new(&model);
    for _ in 0..5 {
        let q = random_configuration(&model, &mut r);
        let zero = DVector::zeros(model.nv());
        update_all(&model, &mut a, &q, &zero);
        update_all(&model, &mut b, &mirror.configuration(&q), &zero);
        let rf = a.frame_pose[model.frame_id("RLEGEE").unwrap().index()];
        let lf = b.frame_pose[model.frame_id("LLEGEE").unwrap().index()];
        assert!((lf.translation.vector - sigma() * rf.translation.vector).norm() < 1e-14);
        let rr = rf.rotation.to_rotation_matrix();
        let lr = lf.rotation.to_rotation_matrix();
        assert!((lr.matrix() - sigma() * rr.matrix() * sigma()).abs().max() < 1e-14);
    }
}
