//! Construction of the Rapier world from the `rns_control` model.

use nalgebra::{DVector, Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rapier3d_f64::glamx::DVec3;
use rapier3d_f64::prelude::*;
use rns_control::{Configuration, Data, JointKind, Model};

use super::convert::{pose_from_r, pose_to_r, rot_to_r, vec_to_r};
use super::{RapierPlant, Sole, Wall};
use crate::{FootModel, PlantError, PlantSettings, TorqueLimiter, WallModel};

/// Rapier's link poses must reproduce `rns_control`'s forward kinematics at t = 0 to this
/// distance (m) / angle (rad): both compose the same f64 isometries, so only rounding differs.
const BUILD_POSE_TOL: f64 = 1e-9;

/// Rapier's own settings on top of [`PlantSettings::check_shared`].
fn check_settings(s: &PlantSettings) -> Result<(), PlantError> {
    s.check_shared()?;
    let bad = |key, value: f64, allowed| Err(PlantError::Setting { key, value, allowed });
    if s.solver_iterations == 0 {
        return bad("simulation.solver_iterations", 0.0, "an integer ≥ 1");
    }
    if !(s.joint_friction.is_empty() || s.joint_friction.iter().all(|f| f.is_valid())) {
        let bad = s.joint_friction.iter().find(|f| !f.is_valid()).expect("an invalid entry");
        let value = if bad.coulomb.is_finite() && bad.coulomb >= 0.0 { bad.viscous } else { bad.coulomb };
        return Err(PlantError::Setting {
            key: "perturbation.friction",
            value,
            allowed: "finite Coulomb and viscous coefficients ≥ 0",
        });
    }
    let f = &s.feet;
    if !(f.friction.is_finite() && f.friction >= 0.0) {
        return bad("feet.friction", f.friction, "a finite friction coefficient ≥ 0");
    }
    if !(f.tilt_limit.is_finite() && f.tilt_limit > 0.0) {
        return bad("feet.tilt_limit", f.tilt_limit, "a finite angle > 0 rad");
    }
    if !(f.contact_frequency.is_finite() && f.contact_frequency > 0.0) {
        return bad("feet.contact_frequency", f.contact_frequency, "a finite frequency > 0 Hz");
    }
    if !(f.contact_damping_ratio.is_finite() && f.contact_damping_ratio >= 0.0) {
        return bad("feet.contact_damping_ratio", f.contact_damping_ratio, "a finite damping ratio ≥ 0");
    }
    Ok(())
}

/// Rapier mass properties from a CoM, a mass and the inertia about the CoM (body axes).
///
/// Rapier stores an inertia as principal moments and a principal frame.
/// `MassProperties::with_inertia_matrix` finds them with glamx's closed-form 3×3 eigen
/// solver, which loses ~1e-7 of relative precision on the nearly axisymmetric leg links
/// (measured: the rebuilt M then differs from the model by 3e-7). nalgebra's iterative
/// symmetric eigen decomposition is exact to rounding, so the plant uses it instead.
fn mass_properties(com: &Vector3<f64>, mass: f64, inertia: &Matrix3<f64>) -> MassProperties {
    let sym = (inertia + inertia.transpose()) * 0.5;
    let eig = sym.symmetric_eigen();
    let mut vecs = eig.eigenvectors;
    let mut vals = eig.eigenvalues;
    if vecs.determinant() < 0.0 {
        vecs.swap_columns(1, 2);
        vals.swap_rows(1, 2);
    }
    let rot = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(vecs));
    let principal = DVec3::new(vals[0].max(0.0), vals[1].max(0.0), vals[2].max(0.0));
    MassProperties::with_principal_inertia_frame(vec_to_r(com), mass, principal, rot_to_r(&rot))
}

fn frame_of(model: &Model, name: &str, why: &'static str) -> Result<rns_control::FrameId, PlantError> {
    model.frame_id(name).ok_or_else(|| PlantError::MissingFrame {
        model: model.source().to_string(),
        name: name.to_string(),
        why,
    })
}

pub(super) fn build(model: &Model, q0: &Configuration, settings: &PlantSettings) -> Result<RapierPlant, PlantError> {
    check_settings(settings)?;
    let n = model.n_joints();
    let nb = model.bodies().len();
    if !(settings.joint_friction.is_empty() || settings.joint_friction.len() == n) {
        return Err(PlantError::Configuration(format!(
            "{} joint frictions given, model {} has {n} joints",
            settings.joint_friction.len(),
            model.source()
        )));
    }
    crate::check_initial_configuration(model, q0)?;
    for b in model.bodies().iter().skip(1) {
        if b.kind != JointKind::Revolute {
            return Err(PlantError::UnsupportedJoint {
                model: model.source().to_string(),
                joint: b.dof.map_or_else(|| b.name.clone(), |j| model.joint_names()[j.index()].clone()),
                kind: "prismatic",
            });
        }
    }
    let f = &settings.frames;
    let hand_frame = frame_of(model, &f.hand, "the right hand the wall acts on")?;
    let sole_frames = [
        frame_of(model, &f.soles[0], "the right sole welded to the ground")?,
        frame_of(model, &f.soles[1], "the left sole welded to the ground")?,
    ];

    // The model's own kinematics at t = 0: initial poses and the damper margin.
    let mut data = Data::new(model);
    let zero_v = DVector::zeros(model.nv());
    rns_control::forward_kinematics(model, &mut data, q0, &zero_v);
    rns_control::mass_matrix(model, &mut data);

    let mut bodies = RigidBodySet::new();
    let mut colliders = ColliderSet::new();
    let mut impulse_joints = ImpulseJointSet::new();
    let mut multibody_joints = MultibodyJointSet::new();

    // Bodies. The root's rigid-body frame sits at the waist CoM (see the module docs).
    let root_com = model.bodies()[0].com;
    let mut handles = Vec::with_capacity(nb);
    let mut body_com = Vec::with_capacity(nb);
    for (b, body) in model.bodies().iter().enumerate() {
        let (pose, local_com) = if b == 0 {
            (data.body_pose[0] * Translation3::from(root_com), Vector3::zeros())
        } else {
            (data.body_pose[b], body.com)
        };
        let mprops = mass_properties(&local_com, body.mass, &body.inertia);
        let rb = RigidBodyBuilder::dynamic().pose(pose_to_r(&pose)).additional_mass_properties(mprops).can_sleep(false);
        handles.push(bodies.insert(rb));
        body_com.push(body.com);
    }

    // Multibody joints, parents first (the model's body order is topological).
    for (b, body) in model.bodies().iter().enumerate().skip(1) {
        let p = body.parent.expect("non-root body has a parent").index();
        let axis = vec_to_r(&body.axis);
        let mut joint: GenericJoint = RevoluteJointBuilder::new(axis).contacts_enabled(false).into();
        // Rapier's revolute joint turns about the x axis of its joint frames; keep the rotation
        // that takes x onto the axis and put it after the URDF joint placement.
        let c = Pose::from_rotation(joint.local_frame1.rotation);
        let parent_shift = if p == 0 { Isometry3::from(Translation3::from(-root_com)) } else { Isometry3::identity() };
        joint.local_frame1 = pose_to_r(&(parent_shift * body.joint_placement)) * c;
        joint.local_frame2 = c;
        multibody_joints.insert(handles[p], handles[b], joint, true).ok_or_else(|| {
            PlantError::Rapier(format!(
                "the multibody joint of body `{}` (parent `{}`)",
                body.name,
                model.bodies()[p].name
            ))
        })?;
    }
    let root_link = *multibody_joints.rigid_body_link(handles[0]).expect("root is a multibody link");
    let mb_index = root_link.multibody;
    let links: Vec<usize> =
        handles.iter().map(|h| multibody_joints.rigid_body_link(*h).expect("every body is a link").id).collect();

    let mut dof_child = vec![0; n];
    let mut dof_parent = vec![0; n];
    let mut dof_axis = vec![DVec3::ZERO; n];
    for (b, body) in model.bodies().iter().enumerate().skip(1) {
        let k = body.dof.expect("non-root body has a DOF").index();
        dof_child[k] = b;
        dof_parent[k] = body.parent.expect("parent").index();
        // The child frame is the joint frame turned about the axis, so the axis has the same
        // coordinates in both.
        dof_axis[k] = vec_to_r(&body.axis);
    }

    {
        let mb = multibody_joints.get_multibody_mut(mb_index).expect("multibody");
        mb.set_self_contacts_enabled(false);
        mb.damping_mut().fill(0.0);
        // Gyroscopic and Coriolis forces explicit, as in MuJoCo's Euler integrator (joint springs
        // and damping, none here, would stay implicit): Rapier's default semi-implicit treatment
        // costs a third of the step and changes this slow scenario by ~1e-3 of its final errors
        // (patches/README.md).
        #[cfg(not(feature = "pristine-rapier"))]
        mb.set_implicit_coriolis(false);
        mb.forward_kinematics(&bodies, true);
        let ndofs = mb.ndofs();
        if ndofs != 6 + n {
            return Err(PlantError::Rapier(format!("a multibody with {ndofs} DOFs; expected {}", 6 + n)));
        }
        let mut disp = vec![0.0; ndofs];
        let cols: Vec<usize> = dof_child.iter().map(|&b| mb.link(links[b]).expect("link").assembly_id()).collect();
        for k in 0..n {
            mb.armature_mut()[cols[k]] = model.armature()[k];
            disp[cols[k]] = q0.joints[k];
        }
        // Joint friction (plant/friction.rs): Rapier's own implicit viscous damping and dry
        // friction constraint per DOF.
        for (k, f) in settings.joint_friction.iter().enumerate() {
            mb.damping_mut()[cols[k]] = f.viscous;
            mb.frictions_mut()[cols[k]] = f.coulomb;
        }
        mb.apply_displacements(&disp);
        mb.forward_kinematics(&bodies, false);
        mb.update_rigid_bodies(&mut bodies, true);
        mb.generalized_velocity_mut().fill(0.0);
    }
    let dof_col: Vec<usize> = {
        let mb = multibody_joints.get_multibody(mb_index).expect("multibody");
        dof_child.iter().map(|&b| mb.link(links[b]).expect("link").assembly_id()).collect()
    };

    // Rapier's articulation must reproduce the model's kinematics.
    {
        let mb = multibody_joints.get_multibody(mb_index).expect("multibody");
        for b in 0..nb {
            let mut pose = pose_from_r(mb.link(links[b]).expect("link").local_to_world());
            if b == 0 {
                pose *= Translation3::from(-root_com);
            }
            let d = pose.inverse() * data.body_pose[b];
            if d.translation.vector.norm() > BUILD_POSE_TOL || d.rotation.angle() > BUILD_POSE_TOL {
                return Err(PlantError::Rapier(format!(
                    "to place body `{}` where the model puts it (off by {:.3e} m, {:.3e} rad)",
                    model.bodies()[b].name,
                    d.translation.vector.norm(),
                    d.rotation.angle()
                )));
            }
        }
    }

    // Ground and floor. With welded feet the floor is cosmetic (nothing collides with it); with
    // contact feet it is the static floor the sole boxes stand on, its top face the sole plane.
    let contact_feet = settings.feet_fixed && settings.feet.model == FootModel::Contact;
    let mu = settings.feet.friction;
    let ground = bodies.insert(RigidBodyBuilder::fixed());
    let sole_pose0 = [data.frame_pose[sole_frames[0].index()], data.frame_pose[sole_frames[1].index()]];
    let floor_z = sole_pose0[0].translation.z.min(sole_pose0[1].translation.z);
    let floor = colliders.insert_with_parent(
        ColliderBuilder::cuboid(FLOOR_HALF_SIZE, FLOOR_HALF_SIZE, FLOOR_HALF_THICKNESS)
            .translation(DVec3::new(0.0, 0.0, floor_z - FLOOR_HALF_THICKNESS))
            .friction(if contact_feet { mu } else { 0.0 })
            .friction_combine_rule(CoefficientCombineRule::Min)
            .restitution(0.0)
            .restitution_combine_rule(CoefficientCombineRule::Min),
        ground,
        &mut bodies,
    );
    let polygons = if contact_feet { Some(sole_polygons(model, settings, &sole_frames)?) } else { None };
    let mut soles = Vec::with_capacity(2);
    for (i, f) in sole_frames.iter().enumerate() {
        let frame = model.frame(*f);
        let body = frame.body.index();
        let joint = if settings.feet_fixed && !contact_feet {
            let j = FixedJointBuilder::new()
                .local_frame1(pose_to_r(&sole_pose0[i]))
                .local_frame2(pose_to_r(&frame.placement))
                .contacts_enabled(false);
            Some(impulse_joints.insert(ground, handles[body], j, true))
        } else {
            None
        };
        let collider = match &polygons {
            Some(p) => {
                let c = sole_collider(&p[i], &frame.placement)?.friction(mu);
                Some(colliders.insert_with_parent(c, handles[body], &mut bodies))
            }
            None => None,
        };
        soles.push(Sole {
            body,
            placement: frame.placement,
            pose0: sole_pose0[i],
            anchor: sole_pose0[i],
            joint,
            collider,
        });
    }
    let soles: [Sole; 2] = soles.try_into().expect("two soles");

    // The wall.
    let hand = model.frame(hand_frame);
    let hand_pose0 = data.frame_pose[hand_frame.index()];
    let wall = if settings.wall.enabled {
        let w = &settings.wall;
        let face_x = hand_pose0.translation.x + w.offset;
        let [hx, hy, hz] = w.half_extents;
        let centre = DVec3::new(face_x + hx, hand_pose0.translation.y, hand_pose0.translation.z);
        let body = bodies.insert(RigidBodyBuilder::kinematic_position_based().translation(centre).can_sleep(false));
        let collider =
            colliders.insert_with_parent(ColliderBuilder::cuboid(hx, hy, hz).friction(w.friction), body, &mut bodies);
        let hand_collider = match w.model {
            WallModel::Spring => None,
            WallModel::RapierContact => {
                // The hand ball: its centre one radius behind the hand frame along its x.
                let radius = settings.frames.hand_radius.ok_or(PlantError::NoHandRadius)?;
                if !(radius.is_finite() && radius > 0.0) {
                    return Err(PlantError::Setting {
                        key: "hands.right.contact_radius",
                        value: radius,
                        allowed: "a radius > 0 m",
                    });
                }
                let centre = hand.placement * nalgebra::Point3::new(-radius, 0.0, 0.0);
                let c = ColliderBuilder::ball(radius)
                    .translation(vec_to_r(&centre.coords))
                    .density(0.0)
                    .friction(w.friction)
                    .friction_combine_rule(CoefficientCombineRule::Min);
                Some(colliders.insert_with_parent(c, handles[hand.body.index()], &mut bodies))
            }
        };
        Some(Wall { face_x, collider, hand_collider })
    } else {
        None
    };

    // Rapier only folds `additional_mass_properties` into a body's mass properties during a
    // step; do it now so that M (and `RapierPlant::generalized_mass_matrix`) is right from t = 0.
    for &h in &handles {
        bodies[h].recompute_mass_properties_from_colliders(&colliders);
    }
    {
        let mb = multibody_joints.get_multibody_mut(mb_index).expect("multibody");
        mb.forward_kinematics(&bodies, false);
        mb.update_rigid_bodies(&mut bodies, true);
    }

    let mut params = IntegrationParameters {
        dt: settings.dt,
        num_solver_iterations: settings.substeps,
        num_internal_pgs_iterations: settings.solver_iterations,
        ..IntegrationParameters::default()
    };
    if contact_feet {
        contact_parameters(&mut params, settings);
    }
    let limiter = TorqueLimiter::for_model(model, settings)?;

    let damper_limits = crate::joint_damper_limits(model, &data, settings, &sole_frames);
    crate::stability::check_joint_damper(model, settings, &damper_limits)?;

    let joint_ids = model.joint_names().iter().map(|nm| model.joint_index(nm).expect("own joint name")).collect();
    let mut plant = RapierPlant {
        settings: settings.clone(),
        model_name: model.source().to_string(),
        joint_names: model.joint_names().to_vec(),
        joint_ids,
        joint_limits: model.joint_limits().to_vec(),
        t: 0.0,
        pipeline: PhysicsPipeline::new(),
        params,
        gravity: DVec3::new(0.0, 0.0, -settings.gravity),
        islands: IslandManager::new(),
        broad_phase: BroadPhaseBvh::new(),
        narrow_phase: NarrowPhase::new(),
        bodies,
        colliders,
        impulse_joints,
        multibody_joints,
        soft_bodies: SoftBodySet::new(),
        ccd: CCDSolver::new(),
        mb: mb_index,
        handles,
        links,
        dof_child,
        dof_parent,
        dof_axis,
        dof_col,
        root_com,
        body_com,
        hand_body: hand.body.index(),
        hand_placement: hand.placement,
        soles,
        floor,
        wall,
        push: Vector3::zeros(),
        anchor: crate::FrictionAnchor::default(),
        contact: crate::WallContact::default(),
        damper_limits,
        limiter,
    };
    if plant.settings.wall.model == WallModel::Spring {
        plant.update_spring_wall();
    }
    Ok(plant)
}

/// Half size of the floor's top face, m (the robot stands at its centre).
const FLOOR_HALF_SIZE: f64 = 2.0;
/// Half thickness of the floor slab, m.
const FLOOR_HALF_THICKNESS: f64 = 0.05;
/// Thickness of a sole collider above the sole plane, m (the reference foot box).
const SOLE_THICKNESS: f64 = 0.01;

/// The sole polygons of the contact feet: the configured ones, else the model's.
fn sole_polygons(
    model: &Model,
    settings: &PlantSettings,
    frames: &[rns_control::FrameId; 2],
) -> Result<[rns_control::SolePolygon; 2], PlantError> {
    if let Some(p) = &settings.feet.polygons {
        return Ok(p.clone());
    }
    let get = |f: rns_control::FrameId| model.sole_polygon(f).map_err(|e| PlantError::SolePolygon(e.to_string()));
    Ok([get(frames[0])?, get(frames[1])?])
}

/// The collider of a contact sole, in its body frame: the polygon's prism from the sole plane up
/// [`SOLE_THICKNESS`], a cuboid when the polygon is an axis-aligned rectangle (box-box manifolds
/// are exact and cheap), else a convex hull. Massless (the model carries the masses),
/// restitution 0, friction combined with the floor's by `Min` (both are μ).
fn sole_collider(
    polygon: &rns_control::SolePolygon,
    placement: &Isometry3<f64>,
) -> Result<ColliderBuilder, PlantError> {
    let v = polygon.vertices();
    let (mut lo, mut hi) = (v[0], v[0]);
    for p in v {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let rectangle = v.len() == 4 && v.iter().all(|p| (p.x == lo.x || p.x == hi.x) && (p.y == lo.y || p.y == hi.y));
    let builder = if rectangle {
        let c = (lo + hi) * 0.5;
        let h = (hi - lo) * 0.5;
        let at = placement * Translation3::new(c.x, c.y, 0.5 * SOLE_THICKNESS);
        ColliderBuilder::cuboid(h.x, h.y, 0.5 * SOLE_THICKNESS).position(pose_to_r(&at))
    } else {
        let points: Vec<DVec3> =
            v.iter().flat_map(|p| [DVec3::new(p.x, p.y, 0.0), DVec3::new(p.x, p.y, SOLE_THICKNESS)]).collect();
        ColliderBuilder::convex_hull(&points)
            .ok_or_else(|| PlantError::SolePolygon("the sole polygon gives no convex hull".into()))?
            .position(pose_to_r(placement))
    };
    Ok(builder
        .density(0.0)
        .friction_combine_rule(CoefficientCombineRule::Min)
        .restitution(0.0)
        .restitution_combine_rule(CoefficientCombineRule::Min))
}

/// Rapier's contact settings for the feet on the floor (see the plant's module docs, "Contact
/// feet").
fn contact_parameters(params: &mut IntegrationParameters, settings: &PlantSettings) {
    params.static_contact_softness =
        SpringCoefficients::new(settings.feet.contact_frequency, settings.feet.contact_damping_ratio);
    params.normalized_contact_recycle_distance = CONTACT_RECYCLE_DISTANCE / params.length_unit;
}

/// Contact feet: a sole's contact points are recomputed once it has moved this far (m, rotation
/// arc included) since they were; until then Rapier keeps them and their lever arms (its default,
/// 5 cm, would let a tipping foot push through arms a millimetre off).
const CONTACT_RECYCLE_DISTANCE: f64 = 1e-4;
