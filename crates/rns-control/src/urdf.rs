//! URDF → [`Model`]: the XML pre-pass and element check (roxmltree, [`xml`]), parsing
//! (urdf-rs), the `rns:armature` extension, validation, locking, tree ordering, fixed-joint
//! merging and the check that every joint moves mass.
//!
//! The armature (reflected rotor inertia) of a movable joint is written inside its `<joint>` as
//! `<rns:armature value="0.0187"/>`, with `xmlns:rns="urn:rns-control:urdf"` declared on
//! `<robot>`; a missing element means 0. urdf-rs ignores unknown elements, so a second, small
//! pass over the XML reads it.

mod lock;
mod xml;

use std::collections::{HashMap, HashSet};

use nalgebra::{DVector, Isometry3, Matrix3, SymmetricEigen, Translation3, Unit, UnitQuaternion, Vector3};

use crate::error::ModelError;
use crate::model::{
    Body, CollisionBox, Frame, FrameId, Geometry, JointIndex, JointKind, LinkId, LoadOptions, Model, Visual,
};

/// XML namespace of the project's URDF extension elements.
pub const RNS_NAMESPACE: &str = "urn:rns-control:urdf";

/// Default visual colour when a visual names no material.
const DEFAULT_RGBA: [f32; 4] = [0.7, 0.7, 0.7, 1.0];

/// What the second XML pass learns about one `<joint>`.
#[derive(Default)]
struct JointExtras {
    has_limit: bool,
    armature: Option<f64>,
}

fn read_extras(doc: &roxmltree::Document, file: &str) -> Result<HashMap<String, JointExtras>, ModelError> {
    let mut out = HashMap::new();
    for joint in doc.root_element().children().filter(|n| n.is_element() && n.has_tag_name("joint")) {
        let name = joint.attribute("name").unwrap_or_default().to_string();
        let mut extras = JointExtras::default();
        for child in joint.children().filter(|n| n.is_element()) {
            let tag = child.tag_name();
            if tag.namespace().is_none() && tag.name() == "limit" {
                extras.has_limit = true;
            }
            if tag.namespace() == Some(RNS_NAMESPACE) && tag.name() == "armature" {
                let text = child.attribute("value").unwrap_or_default();
                let value = text.trim().parse::<f64>().ok().filter(|v| v.is_finite() && *v >= 0.0);
                match value {
                    Some(v) => extras.armature = Some(v),
                    None => {
                        return Err(ModelError::InvalidArmature {
                            file: file.to_string(),
                            line: xml::line_of(doc, child),
                            joint: name,
                            value: text.to_string(),
                        })
                    }
                }
            }
        }
        out.insert(name, extras);
    }
    Ok(out)
}

fn pose_to_isometry(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    // URDF rpy is R = Rz(yaw) Ry(pitch) Rx(roll), which is nalgebra's from_euler_angles.
    Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_euler_angles(r, pi, ya))
}

fn pose_finite(p: &urdf_rs::Pose) -> bool {
    p.xyz.0.iter().chain(p.rpy.0.iter()).all(|v| v.is_finite())
}

/// Checks a link's mass and inertia and returns its tensor. `size` is the link's length scale
/// ℓ (m): the longest of its CoM offset and the offsets of the joints that place it and its
/// children (a URDF gives no extent of a mesh).
fn check_inertial(link: &urdf_rs::Link, size: f64, file: &str) -> Result<Matrix3<f64>, ModelError> {
    let nf = |what| ModelError::NonFinite { file: file.to_string(), item: "link", name: link.name.clone(), what };
    let inertial = &link.inertial;
    let m = inertial.mass.value;
    if !m.is_finite() {
        return Err(nf("inertial mass"));
    }
    if m < 0.0 {
        return Err(ModelError::NegativeMass { file: file.to_string(), link: link.name.clone(), mass: m });
    }
    if !pose_finite(&inertial.origin) {
        return Err(nf("inertial origin"));
    }
    let i = &inertial.inertia;
    let tensor = Matrix3::new(i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz);
    if tensor.iter().any(|v| !v.is_finite()) {
        return Err(nf("inertia"));
    }
    let eig = SymmetricEigen::new(tensor).eigenvalues;
    let largest = eig.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    // Positive semi-definite up to rounding (docs/model.md, "Inertias"): a tensor printed with
    // six significant digits moves its eigenvalues by ~1e-6 of the largest; a generator's
    // floating-point noise on a point mass's zero tensor is ~1e-16 m ℓ² (iCub's ±2.4e-35 on
    // 1.34 kg). A singular tensor (a point mass, a rod) is accepted here: what matters is that
    // every joint moves mass, which the loader checks on M at the end.
    let tolerance = 1e-6 * largest + 1e-9 * m * size * size;
    if eig.min() < -tolerance {
        return Err(ModelError::InertiaNotPositiveDefinite {
            file: file.to_string(),
            link: link.name.clone(),
            eigenvalues: [eig[0], eig[1], eig[2]],
        });
    }
    Ok(tensor)
}

/// A visual in its body's frame. A material name defined nowhere (no colour of its own, no
/// `<robot>`-level material) gives the default grey and is pushed to `undefined` as
/// `(material, link)` for a note (urdfdom takes such a name as a new, colourless material).
fn visual_of(
    v: &urdf_rs::Visual,
    place: &Isometry3<f64>,
    link: &str,
    robot: &urdf_rs::Robot,
    file: &str,
    undefined: &mut Vec<(String, String)>,
) -> Result<Visual, ModelError> {
    if !pose_finite(&v.origin) {
        return Err(ModelError::NonFinite {
            file: file.to_string(),
            item: "link",
            name: link.to_string(),
            what: "visual origin",
        });
    }
    let geometry = match &v.geometry {
        urdf_rs::Geometry::Box { size } => Geometry::Box { size: Vector3::from(size.0) },
        urdf_rs::Geometry::Cylinder { radius, length } => Geometry::Cylinder { radius: *radius, length: *length },
        urdf_rs::Geometry::Capsule { radius, length } => Geometry::Capsule { radius: *radius, length: *length },
        urdf_rs::Geometry::Sphere { radius } => Geometry::Sphere { radius: *radius },
        urdf_rs::Geometry::Mesh { filename, scale } => Geometry::Mesh {
            filename: filename.clone(),
            scale: scale.map(|s| Vector3::from(s.0)).unwrap_or_else(|| Vector3::new(1.0, 1.0, 1.0)),
        },
    };
    let dims: Vec<f64> = match &geometry {
        Geometry::Box { size } => size.iter().copied().collect(),
        Geometry::Cylinder { radius, length } | Geometry::Capsule { radius, length } => vec![*radius, *length],
        Geometry::Sphere { radius } => vec![*radius],
        Geometry::Mesh { scale, .. } => scale.iter().copied().collect(),
    };
    // A negative mesh scale mirrors the mesh (see `Geometry::Mesh`); zero flattens it.
    let allowed = |d: &f64| match geometry {
        Geometry::Mesh { .. } => d.is_finite() && *d != 0.0,
        _ => d.is_finite() && *d > 0.0,
    };
    if !dims.iter().all(allowed) {
        return Err(ModelError::InvalidGeometry { file: file.to_string(), link: link.to_string(), dims });
    }
    let to_rgba = |c: &urdf_rs::Color| c.rgba.0.map(|x| x as f32);
    let rgba = match &v.material {
        None => DEFAULT_RGBA,
        Some(mat) => match &mat.color {
            Some(c) => to_rgba(c),
            None if mat.name.is_empty() => DEFAULT_RGBA,
            None => match robot.materials.iter().find(|m| m.name == mat.name) {
                Some(global) => global.color.as_ref().map(to_rgba).unwrap_or(DEFAULT_RGBA),
                None => {
                    undefined.push((mat.name.clone(), link.to_string()));
                    DEFAULT_RGBA
                }
            },
        },
    };
    Ok(Visual { origin: place * pose_to_isometry(&v.origin), geometry, rgba })
}

/// The `<collision>` boxes of `link` (frame index `frame`); other shapes are skipped. Sizes must
/// be finite and > 0, origins finite.
fn collision_boxes_of(link: &urdf_rs::Link, frame: usize, file: &str) -> Result<Vec<CollisionBox>, ModelError> {
    let mut out = Vec::new();
    for c in &link.collision {
        if !pose_finite(&c.origin) {
            return Err(ModelError::NonFinite {
                file: file.to_string(),
                item: "link",
                name: link.name.clone(),
                what: "collision origin",
            });
        }
        if let urdf_rs::Geometry::Box { size } = &c.geometry {
            let dims = size.0;
            if dims.iter().any(|d| !(d.is_finite() && *d > 0.0)) {
                return Err(ModelError::InvalidCollisionBox {
                    file: file.to_string(),
                    link: link.name.clone(),
                    size: dims,
                });
            }
            out.push(CollisionBox {
                link: link.name.clone(),
                frame: FrameId(frame),
                origin: pose_to_isometry(&c.origin),
                size: Vector3::from(dims),
            });
        }
    }
    Ok(out)
}

/// The transform a locked joint `j` puts between its parent and child link frames: its origin,
/// then the joint's motion by `angle` (rotation about the unit axis, or translation along it).
fn locked_transform(j: &urdf_rs::Joint, angle: f64) -> Isometry3<f64> {
    let axis = Unit::new_normalize(Vector3::from(j.axis.xyz.0));
    let motion = if j.joint_type == urdf_rs::JointType::Prismatic {
        Isometry3::from_parts(Translation3::from(axis.into_inner() * angle), UnitQuaternion::identity())
    } else {
        Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&axis, angle))
    };
    pose_to_isometry(&j.origin) * motion
}

/// Builds the model (see the module docs of [`crate::model`] for the rules).
pub(crate) fn build_model(text: &str, file: &str, options: &LoadOptions) -> Result<Model, ModelError> {
    let prepared = xml::prepare(text, file)?;
    let robot = urdf_rs::read_from_string(&prepared.cleaned)
        .map_err(|e| xml::locate_urdf_rs_error(&prepared, text, file, &e.to_string()))?;
    let extras = read_extras(&prepared.doc, file)?;
    let mut notes = prepared.notes.clone();
    let f = || file.to_string();

    if robot.links.is_empty() {
        return Err(ModelError::NoLinks { file: f() });
    }
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (k, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), k).is_some() {
            return Err(ModelError::DuplicateLink { file: f(), link: l.name.clone() });
        }
    }
    let mut joint_names_seen = HashSet::new();
    let n_links = robot.links.len();
    let mut parent_joint: Vec<Option<usize>> = vec![None; n_links];
    let mut joint_parent_link = Vec::with_capacity(robot.joints.len());
    let mut joint_child_link = Vec::with_capacity(robot.joints.len());
    for (k, j) in robot.joints.iter().enumerate() {
        if !joint_names_seen.insert(j.name.as_str()) {
            return Err(ModelError::DuplicateJoint { file: f(), joint: j.name.clone() });
        }
        let unsupported =
            |kind: &str| ModelError::UnsupportedJoint { file: f(), joint: j.name.clone(), kind: kind.into() };
        match j.joint_type {
            urdf_rs::JointType::Revolute
            | urdf_rs::JointType::Continuous
            | urdf_rs::JointType::Prismatic
            | urdf_rs::JointType::Fixed => {}
            urdf_rs::JointType::Floating => return Err(unsupported("floating")),
            urdf_rs::JointType::Planar => return Err(unsupported("planar")),
            urdf_rs::JointType::Spherical => return Err(unsupported("spherical")),
        }
        let find = |name: &str, role: &'static str| {
            link_index.get(name).copied().ok_or_else(|| ModelError::UnknownLink {
                file: f(),
                joint: j.name.clone(),
                role,
                link: name.to_string(),
            })
        };
        let p = find(&j.parent.link, "parent")?;
        let c = find(&j.child.link, "child")?;
        if let Some(first) = parent_joint[c] {
            return Err(ModelError::MultipleParents {
                file: f(),
                link: j.child.link.clone(),
                first: robot.joints[first].name.clone(),
                second: j.name.clone(),
            });
        }
        parent_joint[c] = Some(k);
        joint_parent_link.push(p);
        joint_child_link.push(c);
    }

    // The root, and reachability: every other link has exactly one parent joint, so a link not
    // reachable from the root hangs off (or lies on) a cycle.
    let roots: Vec<usize> = (0..n_links).filter(|&l| parent_joint[l].is_none()).collect();
    let cycle_error = |start: usize| {
        // Walk up the parents from `start` until a link repeats: that link is on the cycle.
        let mut seen = vec![false; n_links];
        let mut l = start;
        while !seen[l] {
            seen[l] = true;
            l = joint_parent_link[parent_joint[l].expect("non-root link has a parent joint")];
        }
        ModelError::Cycle {
            file: f(),
            link: robot.links[l].name.clone(),
            joint: robot.joints[parent_joint[l].expect("link on a cycle has a parent")].name.clone(),
        }
    };
    let root = match roots.as_slice() {
        [] => return Err(cycle_error(0)),
        [r] => *r,
        many => {
            let names: Vec<&str> = many.iter().map(|&l| robot.links[l].name.as_str()).collect();
            return Err(ModelError::MultipleRoots { file: f(), roots: names.join(", ") });
        }
    };
    let mut child_joints: Vec<Vec<usize>> = vec![Vec::new(); n_links];
    for (k, &p) in joint_parent_link.iter().enumerate() {
        child_joints[p].push(k);
    }
    let mut bfs = Vec::with_capacity(n_links);
    bfs.push(root);
    let mut head = 0;
    while head < bfs.len() {
        let l = bfs[head];
        head += 1;
        for &k in &child_joints[l] {
            bfs.push(joint_child_link[k]);
        }
    }
    if bfs.len() < n_links {
        let mut reached = vec![false; n_links];
        for &l in &bfs {
            reached[l] = true;
        }
        let first = (0..n_links).find(|&l| !reached[l]).expect("some link unreached");
        return Err(cycle_error(first));
    }

    // Locked joints (fixed for the tree below, at their angle), then the movable ones: DOF
    // index = file order.
    let has_limit: HashSet<&str> = extras.iter().filter(|(_, e)| e.has_limit).map(|(name, _)| name.as_str()).collect();
    let lock = lock::resolve(&robot, &has_limit, options, file, &mut notes)?;
    let is_movable = |k: usize| robot.joints[k].joint_type != urdf_rs::JointType::Fixed && lock[k].is_none();
    let movable: Vec<usize> = (0..robot.joints.len()).filter(|&k| is_movable(k)).collect();
    let mut dof_of_joint = vec![usize::MAX; robot.joints.len()];
    for (d, &k) in movable.iter().enumerate() {
        dof_of_joint[k] = d;
    }
    // Nearest movable ancestor joint (as DOF) of each movable joint.
    let parent_dof: Vec<Option<usize>> = movable
        .iter()
        .map(|&k| {
            let mut l = joint_parent_link[k];
            loop {
                match parent_joint[l] {
                    None => return None,
                    Some(pj) if is_movable(pj) => return Some(dof_of_joint[pj]),
                    Some(pj) => l = joint_parent_link[pj],
                }
            }
        })
        .collect();
    // Body order: topological, taking the smallest ready DOF first so that a file that is
    // already topological gives body k + 1 = DOF k.
    let n = movable.len();
    let mut body_of_dof = vec![usize::MAX; n];
    let mut body_dofs = Vec::with_capacity(n);
    for _ in 0..n {
        let next = (0..n)
            .find(|&d| body_of_dof[d] == usize::MAX && parent_dof[d].is_none_or(|p| body_of_dof[p] != usize::MAX))
            .expect("a tree always has a ready joint");
        body_of_dof[next] = body_dofs.len() + 1;
        body_dofs.push(next);
    }

    // Link → (body, placement in body), parents first.
    let mut link_body = vec![0usize; n_links];
    let mut link_place = vec![Isometry3::identity(); n_links];
    for &l in bfs.iter().skip(1) {
        let k = parent_joint[l].expect("non-root link");
        if is_movable(k) {
            link_body[l] = body_of_dof[dof_of_joint[k]];
        } else {
            let p = joint_parent_link[k];
            if !pose_finite(&robot.joints[k].origin) {
                return Err(ModelError::NonFinite {
                    file: f(),
                    item: "joint",
                    name: robot.joints[k].name.clone(),
                    what: "origin",
                });
            }
            let j = &robot.joints[k];
            let transform = match lock[k] {
                None => pose_to_isometry(&j.origin),
                Some(angle) => {
                    let axis = Vector3::from(j.axis.xyz.0);
                    if axis.iter().any(|v| !v.is_finite()) {
                        return Err(ModelError::NonFinite {
                            file: f(),
                            item: "joint",
                            name: j.name.clone(),
                            what: "axis",
                        });
                    }
                    if axis.norm() < 1e-12 {
                        return Err(ModelError::ZeroAxis { file: f(), joint: j.name.clone(), axis: j.axis.xyz.0 });
                    }
                    locked_transform(j, angle)
                }
            };
            link_body[l] = link_body[p];
            link_place[l] = link_place[p] * transform;
        }
    }

    // Bodies.
    let n_bodies = n + 1;
    let mut bodies: Vec<Body> = Vec::with_capacity(n_bodies);
    bodies.push(Body {
        name: robot.links[root].name.clone(),
        parent: None,
        dof: None,
        kind: JointKind::Floating,
        joint_placement: Isometry3::identity(),
        axis: Vector3::zeros(),
        mass: 0.0,
        com: Vector3::zeros(),
        inertia: Matrix3::zeros(),
        visuals: Vec::new(),
    });
    let mut joint_names = Vec::with_capacity(n);
    let mut limits = Vec::with_capacity(n);
    let mut effort_limits = Vec::with_capacity(n);
    let mut velocity_limits = Vec::with_capacity(n);
    let mut armature = Vec::with_capacity(n);
    for (d, &k) in movable.iter().enumerate() {
        let j = &robot.joints[k];
        let nf = |what| ModelError::NonFinite { file: f(), item: "joint", name: j.name.clone(), what };
        if !pose_finite(&j.origin) {
            return Err(nf("origin"));
        }
        let axis = Vector3::from(j.axis.xyz.0);
        if axis.iter().any(|v| !v.is_finite()) {
            return Err(nf("axis"));
        }
        if axis.norm() < 1e-12 {
            return Err(ModelError::ZeroAxis { file: f(), joint: j.name.clone(), axis: j.axis.xyz.0 });
        }
        let ex = extras.get(&j.name);
        let (kind, lim) = match j.joint_type {
            urdf_rs::JointType::Continuous => (JointKind::Revolute, (f64::NEG_INFINITY, f64::INFINITY)),
            ref t => {
                let (kind, word) = if *t == urdf_rs::JointType::Prismatic {
                    (JointKind::Prismatic, "prismatic")
                } else {
                    (JointKind::Revolute, "revolute")
                };
                if !ex.is_some_and(|e| e.has_limit) {
                    return Err(ModelError::MissingLimit { file: f(), joint: j.name.clone(), kind: word });
                }
                let (lo, hi) = (j.limit.lower, j.limit.upper);
                if lo.is_nan() || hi.is_nan() {
                    return Err(nf("limit"));
                }
                if lo > hi {
                    return Err(ModelError::InvalidLimits { file: f(), joint: j.name.clone(), lower: lo, upper: hi });
                }
                (kind, (lo, hi))
            }
        };
        let pl = joint_parent_link[k];
        let body = Body {
            name: j.child.link.clone(),
            parent: Some(LinkId(link_body[pl])),
            dof: Some(JointIndex(d)),
            kind,
            joint_placement: link_place[pl] * pose_to_isometry(&j.origin),
            axis: axis.normalize(),
            mass: 0.0,
            com: Vector3::zeros(),
            inertia: Matrix3::zeros(),
            visuals: Vec::new(),
        };
        // urdf-rs reads a missing `effort` (and a `<limit>`-less joint) as 0: no limit given.
        let has_limit = ex.is_some_and(|e| e.has_limit);
        let actuator = |v: f64, what: &'static str| {
            if v.is_nan() {
                Err(nf(if what == "effort" { "limit effort" } else { "limit velocity" }))
            } else if v < 0.0 {
                Err(ModelError::InvalidActuatorLimit { file: f(), joint: j.name.clone(), what, value: v })
            } else if !has_limit || v == 0.0 {
                Ok(f64::INFINITY)
            } else {
                Ok(v)
            }
        };
        effort_limits.push(actuator(j.limit.effort, "effort")?);
        velocity_limits.push(actuator(j.limit.velocity, "velocity")?);
        joint_names.push(j.name.clone());
        limits.push(lim);
        armature.push(ex.and_then(|e| e.armature).unwrap_or(0.0));
        bodies.push(body);
    }
    // `bodies[1..]` is in DOF order so far; put it in body order.
    let mut ordered: Vec<Body> = Vec::with_capacity(n_bodies);
    ordered.push(bodies[0].clone());
    for &d in &body_dofs {
        ordered.push(bodies[d + 1].clone());
    }
    let mut bodies = ordered;

    // Lumped inertia and visuals: accumulate mass, first moment and second moment about the body
    // origin (body axes), then shift the rotational inertia to the merged CoM.
    let mut mass = vec![0.0; n_bodies];
    let mut first = vec![Vector3::zeros(); n_bodies];
    let mut second = vec![Matrix3::zeros(); n_bodies];
    let mut total_mass = 0.0;
    // Each link's length scale for the inertia check: its CoM offset and the offsets of the
    // joints that place it and its children.
    let mut size: Vec<f64> = robot.links.iter().map(|l| Vector3::from(l.inertial.origin.xyz.0).norm()).collect();
    for (k, j) in robot.joints.iter().enumerate() {
        let offset = Vector3::from(j.origin.xyz.0).norm();
        for l in [joint_parent_link[k], joint_child_link[k]] {
            size[l] = size[l].max(offset);
        }
    }
    let mut undefined_materials = Vec::new();
    for (l, link) in robot.links.iter().enumerate() {
        let tensor = check_inertial(link, size[l], file)?;
        let b = link_body[l];
        let m = link.inertial.mass.value;
        let o = link_place[l] * pose_to_isometry(&link.inertial.origin);
        let c = o.translation.vector;
        let r = o.rotation.to_rotation_matrix();
        let i_c = r.matrix() * tensor * r.matrix().transpose();
        mass[b] += m;
        first[b] += c * m;
        second[b] += i_c + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m;
        total_mass += m;
        for v in &link.visual {
            let vis = visual_of(v, &link_place[l], &link.name, &robot, file, &mut undefined_materials)?;
            bodies[b].visuals.push(vis);
        }
    }
    if let Some((material, link)) = undefined_materials.first() {
        let n = undefined_materials.len();
        notes.push(format!(
            "{n} visual{} a material defined nowhere (no colour of its own and no <robot>-level material of \
             that name), drawn in the default grey; the first: `{material}` on link `{link}`",
            if n == 1 { " uses" } else { "s use" }
        ));
    }
    for (b, body) in bodies.iter_mut().enumerate() {
        body.mass = mass[b];
        if mass[b] > 0.0 {
            let c = first[b] / mass[b];
            body.com = c;
            let i = second[b] - (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * mass[b];
            body.inertia = (i + i.transpose()) * 0.5;
        } else {
            body.inertia = second[b];
        }
    }

    let frames = robot
        .links
        .iter()
        .enumerate()
        .map(|(l, link)| Frame { name: link.name.clone(), body: LinkId(link_body[l]), placement: link_place[l] })
        .collect();

    let mut collision_boxes = Vec::new();
    for (l, link) in robot.links.iter().enumerate() {
        collision_boxes.extend(collision_boxes_of(link, l, file)?);
    }

    let place_rot = bodies.iter().map(|b| b.joint_placement.rotation).collect();
    let place_trans = bodies.iter().map(|b| b.joint_placement.translation.vector).collect();
    let body_col = bodies.iter().map(|b| b.dof.map_or(0, |d| 6 + d.0)).collect();
    let body_armature = bodies.iter().map(|b| b.dof.map_or(0.0, |d| armature[d.0])).collect();
    let parent_idx = bodies.iter().map(|b| b.parent.map_or(usize::MAX, |p| p.0)).collect();
    let locked = (0..robot.joints.len()).filter_map(|k| lock[k].map(|a| (robot.joints[k].name.clone(), a))).collect();
    let model = Model {
        source: file.to_string(),
        bodies,
        frames,
        collision_boxes,
        joint_names,
        limits,
        effort_limits,
        velocity_limits,
        armature,
        dof_body: (0..n).map(|d| body_of_dof[d]).collect(),
        gravity: Vector3::new(0.0, 0.0, -9.81),
        total_mass,
        place_rot,
        place_trans,
        body_col,
        body_armature,
        parent_idx,
        notes,
        locked,
    };
    check_joints_move_mass(&model)?;
    Ok(model)
}

/// Refuses a model without mass, or with a joint that moves no mass: a diagonal entry of `M`
/// (armature included) at the neutral configuration (`Configuration::neutral`, the locked joints
/// at their angles) at or below `1e-11 m_total L²`, `L` the largest distance of a frame from the
/// base (docs/model.md, "Joints that move no mass").
fn check_joints_move_mass(model: &Model) -> Result<(), ModelError> {
    if model.total_mass <= 0.0 {
        return Err(ModelError::NoMass { file: model.source.clone() });
    }
    if model.n_joints() == 0 {
        return Ok(());
    }
    let mut data = crate::Data::new(model);
    let q = crate::Configuration::neutral(model);
    crate::forward_kinematics(model, &mut data, &q, &DVector::zeros(model.nv()));
    crate::mass_matrix(model, &mut data);
    let reach = data.frame_pose.iter().map(|p| p.translation.vector.norm()).fold(0.0f64, f64::max);
    let tolerance = 1e-11 * model.total_mass * reach * reach;
    let zero: Vec<&str> = (0..model.n_joints())
        .filter(|&d| data.mass_matrix[(6 + d, 6 + d)] <= tolerance)
        .map(|d| model.joint_names[d].as_str())
        .collect();
    if zero.is_empty() {
        return Ok(());
    }
    Err(ModelError::MasslessJoints {
        file: model.source.clone(),
        count: zero.len(),
        joints: zero.join(", "),
        tolerance,
    })
}
