//! A Rerun recording of a run (cargo feature `rerun`): the 3-D scene and every logged channel
//! on one simulation timeline, in an `.rrd` file that `rerun FILE.rrd` opens.
//!
//! Timeline `sim_time` (a duration, s). The recording samples the run at the CSV's rate: the
//! steps `0, log_every, 2·log_every, …` and the last one, so it holds exactly the rows of
//! `timeseries.csv`. Entities:
//!
//! * `world`: right-handed, z up (`docs/conventions.md`); `world/floor`, `world/wall` (static
//!   boxes); `world/robot/<body>` the world pose of every body over time, with its URDF visuals
//!   as static children `world/robot/<body>/visual_<k>` (boxes, cylinders, spheres, capsules at
//!   the visual's origin, in the URDF colours; a mesh visual is its STL file, scaled, at
//!   `visual_<k>/mesh`); `world/hand_force` the wall's reaction on the
//!   hand as an arrow (as in the frames, 2 cm per N, from the hand point); `world/stripe` the
//!   wiped path on the wall face so far; `world/com` and `world/com_floor` the CoM and its
//!   projection on the floor; `world/feet/{right,left}/cop` the centre of pressure of each sole
//!   where the feasibility report provides one.
//! * one scalar series per `timeseries.csv` column (the time column is the timeline), under the
//!   paths of [`channel_path`]: `errors/hand/x`, `errors/com/y`, `momentum/angular_about_com/z`,
//!   `joints/RARM1/velocity`, `joints/RARM1/torque`, `joints/RARM1/position`, `hand/position/x`,
//!   `feet/right/force/z`, `feet/right/cop/x`, `feasibility/torque_ratio_max`, `qp/iterations`,
//!   …; each series is named with its unit (`x [mm]`). The values are those of the CSV row,
//!   bit for bit: they are parsed back from the CSV's own row formatter.
//!
//! Per step: [`RerunRecording::record`] returns at once on steps that are not logged; on a
//! logged step it copies numbers into buffers reserved up front (no allocation of ours), and
//! every [`CHUNK_ROWS`] logged steps it hands the buffers to Rerun as columns (one chunk per
//! entity). Rerun allocates there: the Arrow arrays and chunks of each column, and the encoder's
//! buffers on its writer thread. The wiped stripe is logged whole at every logged step while it
//! grows (`LineStrips3D`, allocated by Rerun each time); it is the only per-step Rerun call.

use std::path::{Path, PathBuf};

use nalgebra::Isometry3;
use re_sdk::log::TimeColumn;
use re_sdk::{EntityPath, EntityPathPart, RecordingStream, RecordingStreamBuilder, SerializedComponentColumn};
use re_sdk_types::archetypes::{
    Arrows3D, Asset3D, Boxes3D, Capsules3D, Cylinders3D, Ellipsoids3D, LineStrips3D, Points3D, Scalars, SeriesLines,
    Transform3D, ViewCoordinates,
};
use re_sdk_types::components::FillMode;
use re_sdk_types::datatypes::Quaternion;
use rns_control::{Geometry, Model};

use super::record::row_values;
use super::units::split_unit;
use super::{Channels, Sample};
use crate::overlay::{stripe_point, WallGeometry, ARROW_M_PER_N, WIPING_FORCE_N};

/// Logged steps buffered before they are sent as one chunk per entity.
pub const CHUNK_ROWS: usize = 256;
/// The timeline of the recording.
pub const TIMELINE: &str = "sim_time";
/// The application id Rerun shows.
pub const APPLICATION_ID: &str = "hoap2_rns_sandbox";

/// The entity path of a `timeseries.csv` column, e.g. `hand_err_x_mm` → `errors/hand/x`,
/// `dq_RARM1_rad_s` → `joints/RARM1/velocity`, `foot_l_mz_nm` → `feet/left/moment/z`,
/// `foot_r_cop_x_mm` → `feet/right/cop/x` (sole frame), `qp_iterations` → `qp/iterations`.
/// Columns of no known group go to `timeseries/<column>`. `joints` are the joint names.
pub fn channel_path(column: &str, joints: &[String]) -> String {
    let (stem, _) = split_unit(column);
    let axis = |rest: &str| ["x", "y", "z"].contains(&rest);
    let groups: [(&str, &str); 13] = [
        ("hand_err_", "errors/hand"),
        ("com_err_", "errors/com"),
        ("lhand_err_", "errors/left_hand"),
        ("lc_", "momentum/angular_about_com"),
        ("hand_des_", "hand/position_desired"),
        ("com_des_", "com/position_desired"),
        ("force_des_", "hand/push_force_desired"),
        ("force_ref_", "hand/push_force_ref"),
        ("ldot_ref_f", "momentum/rate_ref/force"),
        ("ldot_ref_m", "momentum/rate_ref/moment"),
        ("hand_force_", "hand/push_force"),
        ("hand_", "hand/position"),
        ("com_", "com/position"),
    ];
    for (prefix, path) in groups {
        if let Some(a) = stem.strip_prefix(prefix).filter(|a| axis(a)) {
            return format!("{path}/{a}");
        }
    }
    // Per sole: the measured wrench, and the feasibility report (CoP in the sole frame, its
    // margin, normal force, friction and torsion use).
    for (prefix, side) in [("foot_r_", "right"), ("foot_l_", "left")] {
        if let Some(rest) = stem.strip_prefix(prefix) {
            for (quantity, name) in [("f", "force"), ("m", "moment"), ("cop_", "cop")] {
                if let Some(a) = rest.strip_prefix(quantity).filter(|a| axis(a)) {
                    return format!("feet/{side}/{name}/{a}");
                }
            }
            return format!("feet/{side}/{rest}");
        }
    }
    match column {
        "hand_force_err_n" => return "errors/hand_force/x".into(),
        "foot_drift_mm" => return "feet/drift".into(),
        "joint_limit_violations" => return "joints/limit_violations".into(),
        "torque_ratio_max" | "speed_ratio_max" | "torque_over_limit_joints" => return format!("feasibility/{column}"),
        "qp_relaxed" => return "qp/relaxed".into(),
        "qp_iterations" => return "qp/iterations".into(),
        "wall_sticking" => return "wall/sticking".into(),
        _ => {}
    }
    // The hand–wall contact (docs/friction.md).
    for (prefix, path) in [("wall_friction_", "wall/friction"), ("wall_slip_", "wall/slip_velocity")] {
        if let Some(a) = stem.strip_prefix(prefix).filter(|a| axis(a)) {
            return format!("{path}/{a}");
        }
    }
    for (prefix, quantity) in [("dq_", "velocity"), ("tau_", "torque"), ("q_", "position")] {
        if let Some(j) = stem.strip_prefix(prefix).filter(|j| joints.iter().any(|n| n == j)) {
            return format!("joints/{j}/{quantity}");
        }
    }
    format!("timeseries/{column}")
}

/// An entity path from `/`-separated parts, each taken literally (joint and link names may hold
/// characters the path parser would read as syntax).
fn path(parts: &[&str]) -> EntityPath {
    EntityPath::new(parts.iter().map(|p| EntityPathPart::from(*p)).collect())
}

fn split_path(p: &str) -> EntityPath {
    path(&p.split('/').collect::<Vec<_>>())
}

fn rgba(c: [f32; 4]) -> [u8; 4] {
    c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
}

fn quat(pose: &Isometry3<f64>) -> Quaternion {
    let q = pose.rotation.quaternion();
    Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32])
}

fn v3(v: &nalgebra::Vector3<f64>) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// What the recording needs to know about the run up front.
#[derive(Clone, Debug)]
pub struct RerunSettings {
    /// The `.rrd` file (its folder must exist).
    pub path: PathBuf,
    /// Log every this many control steps (`output.log_every`).
    pub log_every: usize,
    /// The index of the last step of the run (also logged).
    pub last_step: usize,
    /// Floor height, m.
    pub floor_z: f64,
    /// The wall as drawn.
    pub wall: WallGeometry,
}

/// One scalar series: its entity and the values of the buffered rows.
struct ScalarChannel {
    entity: EntityPath,
    values: Vec<f64>,
}

/// The buffered columns of the 3-D scene.
struct SceneColumns {
    body_translation: Vec<Vec<[f32; 3]>>,
    body_rotation: Vec<Vec<Quaternion>>,
    arrow_origin: Vec<[f32; 3]>,
    arrow_vector: Vec<[f32; 3]>,
    com: Vec<[f32; 3]>,
    com_floor: Vec<[f32; 3]>,
    /// Per sole: the CoP of each buffered row, when there is one.
    cop: [Vec<Option<[f32; 3]>>; 2],
}

/// A Rerun recording being written (see the module docs).
pub struct RerunRecording {
    rec: RecordingStream,
    settings: RerunSettings,
    body_entities: Vec<EntityPath>,
    scalars: Vec<ScalarChannel>,
    scene: SceneColumns,
    times: Vec<f64>,
    /// The wiped stripe so far (one point per logged step while pressing).
    stripe: Vec<[f32; 3]>,
    stripe_entity: EntityPath,
    /// Logged steps so far.
    rows: usize,
    /// Scratch space of [`row_values`].
    line: String,
    num: ryu::Buffer,
}

/// Errors name the file.
fn rerun_err(path: &Path, e: impl std::fmt::Display) -> String {
    format!("Rerun recording {}: {e}", path.display())
}

impl RerunRecording {
    /// Creates the file and logs the static scene (floor, wall, the visuals of `model`'s bodies)
    /// and the names and units of the scalar series. `channels` names the joints of the CSV.
    pub fn create(model: &Model, channels: &Channels, settings: RerunSettings) -> Result<Self, String> {
        let p = settings.path.clone();
        let err = |e: &dyn std::fmt::Display| rerun_err(&p, e);
        let rec = RecordingStreamBuilder::new(APPLICATION_ID)
            // Write whatever the RERUN environment variable says: the user asked for the file.
            .enabled(true)
            .save(&settings.path)
            .map_err(|e| err(&e))?;
        rec.set_log_time_enabled(false);
        rec.set_log_tick_enabled(false);

        rec.log_static("world", &ViewCoordinates::RIGHT_HAND_Z_UP()).map_err(|e| err(&e))?;
        let floor_half = [1.0f32, 1.0, 0.0005];
        rec.log_static(
            "world/floor",
            &Boxes3D::from_centers_and_half_sizes([[0.0, 0.0, settings.floor_z as f32 - floor_half[2]]], [floor_half])
                .with_colors([[205u8, 208, 212, 255]])
                .with_fill_mode(FillMode::Solid),
        )
        .map_err(|e| err(&e))?;
        let w = &settings.wall;
        rec.log_static(
            "world/wall",
            &Boxes3D::from_centers_and_half_sizes(
                [[(w.face_x + 0.5 * w.thickness) as f32, w.center_yz[0] as f32, w.center_yz[1] as f32]],
                [[0.5 * w.thickness as f32, 0.5 * w.size[0] as f32, 0.5 * w.size[1] as f32]],
            )
            .with_colors([rgba([0.78, 0.80, 0.86, 1.0])])
            .with_fill_mode(FillMode::Solid),
        )
        .map_err(|e| err(&e))?;

        let mut body_entities = Vec::with_capacity(model.bodies().len());
        let urdf_dir = std::path::Path::new(model.source()).parent().unwrap_or(std::path::Path::new("."));
        for body in model.bodies() {
            let entity = path(&["world", "robot", &body.name]);
            for (k, visual) in body.visuals.iter().enumerate() {
                let child = entity.join(&path(&[&format!("visual_{k}")]));
                let o = &visual.origin;
                rec.log_static(
                    child.clone(),
                    &Transform3D::from_translation(v3(&o.translation.vector)).with_quaternion(quat(o)),
                )
                .map_err(|e| err(&e))?;
                let color = [rgba(visual.rgba)];
                let logged = match &visual.geometry {
                    Geometry::Box { size } => rec.log_static(
                        child,
                        &Boxes3D::from_half_sizes([[0.5 * size.x as f32, 0.5 * size.y as f32, 0.5 * size.z as f32]])
                            .with_colors(color)
                            .with_fill_mode(FillMode::Solid),
                    ),
                    Geometry::Cylinder { radius, length } => rec.log_static(
                        child,
                        &Cylinders3D::from_lengths_and_radii([*length as f32], [*radius as f32])
                            .with_colors(color)
                            .with_fill_mode(FillMode::Solid),
                    ),
                    Geometry::Sphere { radius } => rec.log_static(
                        child,
                        &Ellipsoids3D::from_radii([*radius as f32]).with_colors(color).with_fill_mode(FillMode::Solid),
                    ),
                    // URDF capsules are centred; Rerun's start at the origin and extend along +z.
                    Geometry::Capsule { radius, length } => rec.log_static(
                        child,
                        &Capsules3D::from_lengths_and_radii([*length as f32], [*radius as f32])
                            .with_translations([[0.0, 0.0, -0.5 * *length as f32]])
                            .with_colors(color),
                    ),
                    // The STL file itself (Rerun reads STL), scaled (mirrored where the scale's
                    // determinant is negative) below the visual's origin. A mesh that cannot be
                    // found is left out: the session has warned about it once.
                    Geometry::Mesh { filename, scale } => match rns_render::resolve_mesh_uri(filename, urdf_dir) {
                        Some(file) => match Asset3D::from_file_path(&file) {
                            Ok(asset) => {
                                let mesh = child.join(&path(&["mesh"]));
                                rec.log_static(mesh.clone(), &Transform3D::default().with_scale(v3(scale)))
                                    .and_then(|()| rec.log_static(mesh, &asset.with_albedo_factor(color[0])))
                            }
                            Err(_) => Ok(()),
                        },
                        None => Ok(()),
                    },
                };
                logged.map_err(|e| err(&e))?;
            }
            body_entities.push(entity);
        }

        let header = super::Recorder::new(channels.clone(), None, 1).map_err(|e| err(&e))?.csv_header();
        let mut scalars = Vec::with_capacity(header.len());
        for column in header.iter().skip(1) {
            let p = channel_path(column, &channels.joint_names);
            let entity = split_path(&p);
            let leaf = p.rsplit('/').next().unwrap_or(&p);
            let name = match split_unit(column).1 {
                Some(u) => format!("{leaf} [{}]", u.symbol()),
                None => leaf.to_string(),
            };
            rec.log_static(entity.clone(), &SeriesLines::new().with_names([name])).map_err(|e| err(&e))?;
            scalars.push(ScalarChannel { entity, values: Vec::with_capacity(CHUNK_ROWS) });
        }

        let n_bodies = body_entities.len();
        let rows_total = settings.last_step / settings.log_every.max(1) + 2;
        Ok(Self {
            rec,
            scene: SceneColumns {
                body_translation: (0..n_bodies).map(|_| Vec::with_capacity(CHUNK_ROWS)).collect(),
                body_rotation: (0..n_bodies).map(|_| Vec::with_capacity(CHUNK_ROWS)).collect(),
                arrow_origin: Vec::with_capacity(CHUNK_ROWS),
                arrow_vector: Vec::with_capacity(CHUNK_ROWS),
                com: Vec::with_capacity(CHUNK_ROWS),
                com_floor: Vec::with_capacity(CHUNK_ROWS),
                cop: [Vec::with_capacity(CHUNK_ROWS), Vec::with_capacity(CHUNK_ROWS)],
            },
            settings,
            body_entities,
            scalars,
            times: Vec::with_capacity(CHUNK_ROWS),
            stripe: Vec::with_capacity(rows_total),
            stripe_entity: path(&["world", "stripe"]),
            rows: 0,
            // 25 bytes per number is the longest ryu output, plus a separator.
            line: String::with_capacity(26 * (header.len() + 1)),
            num: ryu::Buffer::new(),
        })
    }

    /// Whether control step `step` is logged (the CSV's rows).
    pub fn logs(&self, step: usize) -> bool {
        step.is_multiple_of(self.settings.log_every.max(1)) || step == self.settings.last_step
    }

    /// Number of steps logged so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Records control step `step`: its sample (the values of the CSV row), the world pose of
    /// every body, and the CoP of each sole `[right, left]` in the world where known (NaN
    /// otherwise). Returns at once when the step is not logged.
    pub fn record(
        &mut self,
        step: usize,
        sample: &Sample<'_>,
        body_poses: &[Isometry3<f64>],
        cop_world: [[f64; 3]; 2],
    ) -> Result<(), String> {
        if !self.logs(step) {
            return Ok(());
        }
        // The CSV row's values, time first: one per series after it.
        let (mut k, scalars) = (0usize, &mut self.scalars);
        row_values(&mut self.line, &mut self.num, sample, |v| {
            if let Some(c) = k.checked_sub(1).and_then(|i| scalars.get_mut(i)) {
                c.values.push(v);
            }
            k += 1;
        });
        if k != self.scalars.len() + 1 {
            return Err(rerun_err(
                &self.settings.path,
                format!("a CSV row holds {k} values for {} columns", self.scalars.len() + 1),
            ));
        }

        self.times.push(sample.t);
        for (b, pose) in body_poses.iter().take(self.body_entities.len()).enumerate() {
            self.scene.body_translation[b].push(v3(&pose.translation.vector));
            self.scene.body_rotation[b].push(quat(pose));
        }
        let hand = sample.hand_position;
        let push = sample.hand_push_force[0];
        self.scene.arrow_origin.push(hand.map(|v| v as f32));
        // The wall's reaction on the hand, along −x, as drawn in the frames.
        let len = if push > 1e-3 { push * ARROW_M_PER_N } else { 0.0 };
        self.scene.arrow_vector.push([-len as f32, 0.0, 0.0]);
        let c = sample.com;
        self.scene.com.push(c.map(|v| v as f32));
        self.scene.com_floor.push([c[0] as f32, c[1] as f32, self.settings.floor_z as f32]);
        for (side, p) in cop_world.iter().enumerate() {
            let known = p.iter().all(|v| v.is_finite());
            self.scene.cop[side].push(known.then(|| p.map(|v| v as f32)));
        }
        self.rows += 1;

        if push > WIPING_FORCE_N {
            let h = nalgebra::Vector3::from(hand);
            let q = stripe_point(&self.settings.wall, &h);
            self.stripe.push([q.x, q.y, q.z]);
            if self.stripe.len() >= 2 {
                self.rec.set_duration_secs(TIMELINE, sample.t);
                let strip = LineStrips3D::new([self.stripe.iter().copied()])
                    .with_radii([0.0025f32])
                    .with_colors([[26u8, 115, 230, 255]]);
                self.rec.log(self.stripe_entity.clone(), &strip).map_err(|e| rerun_err(&self.settings.path, e))?;
            }
        }

        if self.times.len() >= CHUNK_ROWS {
            self.send()?;
        }
        Ok(())
    }

    /// Sends the buffered rows as one chunk per entity and empties the buffers (keeping their
    /// capacity).
    fn send(&mut self) -> Result<(), String> {
        if self.times.is_empty() {
            return Ok(());
        }
        let file = self.settings.path.clone();
        let err = |e: &dyn std::fmt::Display| rerun_err(&file, e);
        let time = || [TimeColumn::new_duration_secs(TIMELINE, self.times.iter().copied())];
        let send = |entity: &EntityPath,
                    columns: re_sdk::SerializationResult<Vec<SerializedComponentColumn>>|
         -> Result<(), String> {
            let columns = columns.map_err(|e| err(&e))?;
            self.rec.send_columns(entity.clone(), time(), columns).map_err(|e| err(&e))
        };
        for c in &self.scalars {
            send(&c.entity, Scalars::new(c.values.iter().copied()).columns_of_unit_batches().map(Iterator::collect))?;
        }
        for (b, entity) in self.body_entities.iter().enumerate() {
            let t = Transform3D::update_fields()
                .with_many_translation(self.scene.body_translation[b].iter().copied())
                .with_many_quaternion(self.scene.body_rotation[b].iter().copied());
            send(entity, t.columns_of_unit_batches().map(Iterator::collect))?;
        }
        let s = &self.scene;
        let arrows = Arrows3D::update_fields()
            .with_vectors(s.arrow_vector.iter().copied())
            .with_origins(s.arrow_origin.iter().copied());
        send(&path_of("world/hand_force"), arrows.columns_of_unit_batches().map(Iterator::collect))?;
        send(
            &path_of("world/com"),
            Points3D::update_fields()
                .with_positions(s.com.iter().copied())
                .columns_of_unit_batches()
                .map(Iterator::collect),
        )?;
        send(
            &path_of("world/com_floor"),
            Points3D::update_fields()
                .with_positions(s.com_floor.iter().copied())
                .columns_of_unit_batches()
                .map(Iterator::collect),
        )?;
        for (side, name) in ["right", "left"].iter().enumerate() {
            let cops = &s.cop[side];
            if cops.iter().all(Option::is_none) {
                continue;
            }
            // Rows without a CoP hold no point (the marker disappears).
            let lengths: Vec<usize> = cops.iter().map(|c| usize::from(c.is_some())).collect();
            let points = Points3D::update_fields().with_positions(cops.iter().flatten().copied());
            send(&path(&["world", "feet", name, "cop"]), points.columns(lengths).map(Iterator::collect))?;
        }

        self.times.clear();
        for c in &mut self.scalars {
            c.values.clear();
        }
        let s = &mut self.scene;
        s.body_translation.iter_mut().for_each(Vec::clear);
        s.body_rotation.iter_mut().for_each(Vec::clear);
        for v in [&mut s.arrow_origin, &mut s.arrow_vector, &mut s.com, &mut s.com_floor] {
            v.clear();
        }
        s.cop.iter_mut().for_each(Vec::clear);
        Ok(())
    }

    /// Sends what is buffered, the static styles of the markers, flushes everything to the file
    /// and closes it. Call it also when a run stops early: the file then holds the run up to
    /// that instant. Returns the file.
    pub fn finish(mut self) -> Result<PathBuf, String> {
        self.send()?;
        let file = self.settings.path.clone();
        let err = |e: &dyn std::fmt::Display| rerun_err(&file, e);
        let styles: [(&str, [u8; 4], f32); 3] = [
            ("world/com", [242, 191, 26, 255], 0.012),
            ("world/com_floor", [242, 191, 26, 255], 0.008),
            ("world/hand_force", [217, 38, 26, 255], 0.004),
        ];
        for (entity, color, radius) in styles {
            let logged = if entity == "world/hand_force" {
                self.rec.log_static(entity, &Arrows3D::update_fields().with_colors([color]).with_radii([radius]))
            } else {
                self.rec.log_static(entity, &Points3D::update_fields().with_colors([color]).with_radii([radius]))
            };
            logged.map_err(|e| err(&e))?;
        }
        for name in ["right", "left"] {
            self.rec
                .log_static(
                    path(&["world", "feet", name, "cop"]),
                    &Points3D::update_fields().with_colors([[230u8, 60, 200, 255]]).with_radii([0.006f32]),
                )
                .map_err(|e| err(&e))?;
        }
        self.rec.flush_blocking().map_err(|e| err(&e))?;
        // Dropping the last handle runs the file writer to completion (footer included).
        self.rec.finalize_deferred_sinks();
        drop(self.rec);
        match std::fs::metadata(&file) {
            Ok(m) if m.len() > 0 => Ok(file),
            Ok(_) => Err(err(&"the file is empty after the recording was closed")),
            Err(e) => Err(err(&e)),
        }
    }
}

fn path_of(p: &str) -> EntityPath {
    split_path(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_csv_column_has_its_own_path() {
        let channels = Channels::shipped();
        let header = super::super::Recorder::new(channels.clone(), None, 1).unwrap().csv_header();
        let paths: Vec<String> = header.iter().skip(1).map(|c| channel_path(c, &channels.joint_names)).collect();
        let mut unique = paths.clone();
        unique.sort();
        unique.dedup();
        assert_eq!(unique.len(), paths.len(), "two columns share a path");
        assert!(paths.iter().all(|p| !p.starts_with("timeseries/")), "{paths:?}");
        let find = |c: &str| channel_path(c, &channels.joint_names);
        assert_eq!(find("hand_err_x_mm"), "errors/hand/x");
        assert_eq!(find("hand_force_err_n"), "errors/hand_force/x");
        assert_eq!(find("dq_RARM1_rad_s"), "joints/RARM1/velocity");
        assert_eq!(find("tau_LLEG3_nm"), "joints/LLEG3/torque");
        assert_eq!(find("q_RLEG6_rad"), "joints/RLEG6/position");
        assert_eq!(find("hand_force_y_n"), "hand/push_force/y");
        assert_eq!(find("wall_friction_z_n"), "wall/friction/z");
        assert_eq!(find("wall_slip_y_mm_s"), "wall/slip_velocity/y");
        assert_eq!(find("wall_sticking"), "wall/sticking");
        assert_eq!(find("hand_z_m"), "hand/position/z");
        assert_eq!(find("lc_z_kgm2s"), "momentum/angular_about_com/z");
        assert_eq!(find("ldot_ref_mx_nm"), "momentum/rate_ref/moment/x");
        assert_eq!(find("foot_l_fz_n"), "feet/left/force/z");
        assert_eq!(find("foot_r_my_nm"), "feet/right/moment/y");
        assert_eq!(find("foot_r_cop_y_mm"), "feet/right/cop/y");
        assert_eq!(find("foot_l_cop_margin_mm"), "feet/left/cop_margin");
        assert_eq!(find("foot_l_normal_force_n"), "feet/left/normal_force");
        assert_eq!(find("foot_r_torsion_use"), "feet/right/torsion_use");
        assert_eq!(find("foot_drift_mm"), "feet/drift");
        assert_eq!(find("speed_ratio_max"), "feasibility/speed_ratio_max");
        assert_eq!(find("qp_relaxed"), "qp/relaxed");
        assert_eq!(find("new_thing_m"), "timeseries/new_thing_m");
    }
}
