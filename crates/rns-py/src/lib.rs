//! # rns-py
//!
//! Python bindings of `rns-control`, the module `rns_control` (built by maturin:
//! `pip install ./crates/rns-py`). The model from URDF, its kinematics and dynamics, and the RNS
//! controller, with NumPy arrays in the conventions of `docs/conventions.md`:
//!
//! - `q = [r_B (3), quaternion of R_B as (x, y, z, w) (4), θ (n)]`, length `nq = 7 + n`;
//! - `v = ν = [v_B (3), ω_B (3), θ̇ (n)]`, world axes, length `nv = 6 + n`;
//! - matrices are `float64` arrays in C order, Jacobians `6 × nv` with the linear rows first.
//!
//! Every error is a Python exception carrying the Rust message: `ValueError` for a bad URDF, a bad
//! gain or config key, or an array of the wrong shape (naming the argument and the expected
//! shape), `OSError` for a file that cannot be read. The user guide is `docs/python.md`.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;

use nalgebra::{DVector, Isometry3, Matrix6xX, Quaternion, Translation3, UnitQuaternion, Vector3};
use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLikeDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

use ::rns_control as rc;
use rc::controller::{ControllerSections, Gains, MeasuredState, StepReport as RustStepReport};
use rc::task::TaskSpec;
use rc::{Configuration, Data as RustData, FrameId, LoadOptions, Model as RustModel, ModelError};

// ------------------------------------------------------------------------------------------------
// Arrays in and out.

type Array<'py> = PyArrayLikeDyn<'py, f64, AllowTypeChange>;
type Vector<'py> = Bound<'py, PyArray1<f64>>;

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        s => format!("({})", s.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ")),
    }
}

/// Copies a 1-D array of length `len` into `out` (a `ValueError` naming `arg` otherwise).
fn read_vector(arg: &str, a: &Array<'_>, len: usize, out: &mut [f64]) -> PyResult<()> {
    if a.shape() != [len] {
        return Err(PyValueError::new_err(format!(
            "{arg}: expected an array of shape ({len},), got shape {}",
            shape_text(a.shape())
        )));
    }
    let view = a.as_array();
    for (o, x) in out.iter_mut().zip(view.iter()) {
        *o = *x;
    }
    Ok(())
}

fn vector3(arg: &str, a: &Array<'_>) -> PyResult<Vector3<f64>> {
    let mut v = [0.0; 3];
    read_vector(arg, a, 3, &mut v)?;
    Ok(Vector3::from(v))
}

fn vec_out<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

fn matrix_out<'py, R: nalgebra::Dim, C: nalgebra::Dim, S: nalgebra::RawStorage<f64, R, C>>(
    py: Python<'py>,
    m: &nalgebra::Matrix<f64, R, C, S>,
) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

fn rows3_out<'py>(py: Python<'py>, rows: &[Vector3<f64>]) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((rows.len(), 3), |(i, j)| rows[i][j]).into_pyarray(py)
}

fn pose_out<'py>(py: Python<'py>, pose: &Isometry3<f64>) -> Bound<'py, PyArray2<f64>> {
    matrix_out(py, &pose.to_homogeneous())
}

fn model_error(e: ModelError) -> PyErr {
    match e {
        ModelError::Io { .. } => PyOSError::new_err(e.to_string()),
        e => PyValueError::new_err(e.to_string()),
    }
}

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The state arrays `q` (nq) and `v` (nv) copied into `q_out` and `v_out`.
fn read_state(
    model: &RustModel,
    q: &Array<'_>,
    v: &Array<'_>,
    q_out: &mut Configuration,
    v_out: &mut DVector<f64>,
) -> PyResult<()> {
    read_q(model, q, q_out)?;
    read_vector("v", v, model.nv(), v_out.as_mut_slice())
}

/// The configuration array `q` (nq) copied into `q_out`.
fn read_q(model: &RustModel, q: &Array<'_>, q_out: &mut Configuration) -> PyResult<()> {
    let n = model.n_joints();
    let mut base = [0.0; 7];
    if q.shape() != [7 + n] {
        return Err(PyValueError::new_err(format!(
            "q: expected an array of shape ({},) (base position 3, quaternion x y z w 4, {n} joint angles), got shape {}",
            7 + n,
            shape_text(q.shape())
        )));
    }
    let view = q.as_array();
    for (k, x) in view.iter().enumerate() {
        if k < 7 {
            base[k] = *x;
        } else {
            q_out.joints[k - 7] = *x;
        }
    }
    let quat = Quaternion::new(base[6], base[3], base[4], base[5]);
    let norm = quat.norm();
    if (norm - 1.0).abs() > 1e-9 || norm.is_nan() {
        return Err(PyValueError::new_err(format!(
            "q[3:7]: the base quaternion (x, y, z, w) must have unit norm, got norm {norm}"
        )));
    }
    // As given (already unit): renormalising would change the last bits of a state a Rust run used.
    q_out.base =
        Isometry3::from_parts(Translation3::new(base[0], base[1], base[2]), UnitQuaternion::new_unchecked(quat));
    Ok(())
}

// ------------------------------------------------------------------------------------------------
// Model.

/// The floating-base robot model, built from a URDF (`Model.from_urdf`). Joint order: the URDF's
/// movable joints in order of appearance.
#[pyclass(name = "Model", module = "rns_control")]
struct Model {
    inner: Arc<RustModel>,
}

impl Model {
    fn frame(&self, name: &str) -> PyResult<FrameId> {
        self.inner.frame_id(name).ok_or_else(|| {
            let known: Vec<&str> = self.inner.frames().iter().map(|f| f.name.as_str()).collect();
            PyValueError::new_err(format!(
                "frame \"{name}\": the model has no frame of that name (frames: {})",
                known.join(", ")
            ))
        })
    }

    fn check_data(&self, data: &Data) -> PyResult<()> {
        if data.bodies != self.inner.bodies().len()
            || data.frames != self.inner.frames().len()
            || data.inner.tau.len() != self.inner.nv()
        {
            return Err(PyValueError::new_err(
                "data: made for another model (or before Model.add_frame): build it with Data(model)",
            ));
        }
        Ok(())
    }
}

#[pymethods]
impl Model {
    /// Loads a URDF file. `locked_joints` are held at `reference_angles` (rad; 0 when not named)
    /// and merged into their parent body; `<mimic>` joints are locked. Raises `OSError` when the
    /// file cannot be read, `ValueError` with the loader's message when the URDF is refused.
    #[staticmethod]
    #[pyo3(signature = (path, locked_joints = None, reference_angles = None))]
    fn from_urdf(
        path: PathBuf,
        locked_joints: Option<Vec<String>>,
        reference_angles: Option<BTreeMap<String, f64>>,
    ) -> PyResult<Self> {
        let options = LoadOptions {
            locked_joints: locked_joints.unwrap_or_default(),
            reference_angles: reference_angles.unwrap_or_default(),
            ..LoadOptions::default()
        };
        let model = RustModel::from_urdf_file_with(&path, &options).map_err(model_error)?;
        Ok(Self { inner: Arc::new(model) })
    }

    /// Length of `q`: 7 + number of joints.
    #[getter]
    fn nq(&self) -> usize {
        7 + self.inner.n_joints()
    }

    /// Length of `v`: 6 + number of joints.
    #[getter]
    fn nv(&self) -> usize {
        self.inner.nv()
    }

    /// Number of movable joints `n`.
    #[getter]
    fn n_joints(&self) -> usize {
        self.inner.n_joints()
    }

    /// The movable joints, in the order of `θ`.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.joint_names().to_vec()
    }

    /// Every frame (the URDF's links and added frames).
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.inner.frames().iter().map(|f| f.name.clone()).collect()
    }

    /// Joint position limits, `(n, 2)`: lower, upper (rad or m; ±inf where the URDF has none).
    #[getter]
    fn joint_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let l = self.inner.joint_limits();
        Array2::from_shape_fn((l.len(), 2), |(i, j)| if j == 0 { l[i].0 } else { l[i].1 }).into_pyarray(py)
    }

    /// Effort limits `τ_max` per joint, `(n,)` (inf where the URDF gives none).
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.inner.effort_limits())
    }

    /// Speed limits per joint, `(n,)` (inf where the URDF gives none).
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.inner.velocity_limits())
    }

    /// Joint armature (reflected rotor inertia) per joint, `(n,)`, kg·m²: added to the diagonal
    /// of `M_l`.
    #[getter]
    fn armature<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.inner.armature())
    }

    /// Replaces the armature, `(n,)`, each finite and ≥ 0.
    fn set_armature(&mut self, armature: Array<'_>) -> PyResult<()> {
        let mut a = vec![0.0; self.inner.n_joints()];
        read_vector("armature", &armature, a.len(), &mut a)?;
        Arc::make_mut(&mut self.inner).set_armature(&a).map_err(model_error)
    }

    /// Total mass, kg.
    #[getter]
    fn total_mass(&self) -> f64 {
        self.inner.total_mass()
    }

    /// Gravity, `(3,)`, m/s² (default `(0, 0, -9.81)`).
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.inner.gravity().as_slice())
    }

    /// Sets gravity, `(3,)`, m/s².
    fn set_gravity(&mut self, gravity: Array<'_>) -> PyResult<()> {
        let g = vector3("gravity", &gravity)?;
        Arc::make_mut(&mut self.inner).set_gravity(g);
        Ok(())
    }

    /// The URDF the model was read from.
    #[getter]
    fn source(&self) -> String {
        self.inner.source().to_string()
    }

    /// What the loader changed or assumed (locked joints, missing inertias, ...).
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.inner.notes().to_vec()
    }

    /// The name of the URDF link that starts the body `frame` is attached to.
    fn frame_body(&self, frame: &str) -> PyResult<String> {
        let id = self.frame(frame)?;
        Ok(self.inner.bodies()[self.inner.frame(id).body.index()].name.clone())
    }

    /// The placement of `frame` in its body's frame, a 4 × 4 homogeneous matrix.
    fn frame_placement<'py>(&self, py: Python<'py>, frame: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let id = self.frame(frame)?;
        Ok(pose_out(py, &self.inner.frame(id).placement))
    }

    /// The support polygon of a sole frame (the footprint of its collision boxes), `(k, 2)`:
    /// `x, y` vertices in the sole frame, counter-clockwise seen from +z.
    fn sole_polygon<'py>(&self, py: Python<'py>, frame: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let id = self.frame(frame)?;
        let p = self.inner.sole_polygon(id).map_err(model_error)?;
        let v = p.vertices();
        Ok(Array2::from_shape_fn((v.len(), 2), |(i, j)| v[i][j]).into_pyarray(py))
    }

    /// Adds a frame `name` fixed to the body of frame `parent` at `translation` (m) and
    /// `rpy` (rad, URDF roll-pitch-yaw) from `parent`. A `Data` made before is refused afterwards.
    #[pyo3(signature = (name, parent, translation, rpy = None))]
    fn add_frame(&mut self, name: &str, parent: &str, translation: Array<'_>, rpy: Option<Array<'_>>) -> PyResult<()> {
        let id = self.frame(parent)?;
        let t = vector3("translation", &translation)?;
        let r = match rpy {
            Some(r) => vector3("rpy", &r)?,
            None => Vector3::zeros(),
        };
        let placement = Isometry3::from_parts(Translation3::from(t), UnitQuaternion::from_euler_angles(r.x, r.y, r.z));
        Arc::make_mut(&mut self.inner).add_frame(name, id, placement).map_err(model_error)?;
        Ok(())
    }

    /// The neutral configuration `q`, `(nq,)`: base at the origin, identity rotation, every joint
    /// at 0 (clamped into its limits).
    fn neutral<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let c = Configuration::neutral(&self.inner);
        let mut q = vec![0.0; 7 + self.inner.n_joints()];
        q[6] = 1.0;
        q[7..].copy_from_slice(c.joints.as_slice());
        vec_out(py, &q)
    }

    fn __repr__(&self) -> String {
        format!(
            "Model(source={:?}, n_joints={}, frames={}, total_mass={} kg)",
            self.inner.source(),
            self.inner.n_joints(),
            self.inner.frames().len(),
            self.inner.total_mass()
        )
    }
}

// ------------------------------------------------------------------------------------------------
// Data.

/// The workspace of the algorithms for one model (`Data(model)`): the results of the last
/// `update_all` (or of the single algorithms) are its attributes.
#[pyclass(name = "Data", module = "rns_control")]
struct Data {
    inner: RustData,
    bodies: usize,
    frames: usize,
    q: Configuration,
    v: DVector<f64>,
}

#[pymethods]
impl Data {
    /// Allocates the workspace for `model`.
    #[new]
    fn new(model: &Model) -> Self {
        let m = &model.inner;
        Self {
            inner: RustData::new(m),
            bodies: m.bodies().len(),
            frames: m.frames().len(),
            q: Configuration::neutral(m),
            v: DVector::zeros(m.nv()),
        }
    }

    /// `M(q)`, `(nv, nv)`, armature included (`mass_matrix`, `update_all`).
    #[getter]
    fn mass_matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix_out(py, &self.inner.mass_matrix)
    }

    /// `C(q, ν)`, the velocity-product terms, `(nv,)` (`bias_terms`, `update_all`).
    #[getter]
    fn bias_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.inner.bias_velocity.as_slice())
    }

    /// `G(q)`, the gravity terms, `(nv,)` (`bias_terms`, `update_all`).
    #[getter]
    fn bias_gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.inner.bias_gravity.as_slice())
    }

    /// `M ν̇ + C + G` of the last `rnea`, `(nv,)`.
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.inner.tau.as_slice())
    }

    /// Centre of mass `r_c`, `(3,)`, m (`center_of_mass`, `update_all`).
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.inner.com.as_slice())
    }

    /// `ṙ_c`, `(3,)`, m/s.
    #[getter]
    fn com_velocity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.inner.com_velocity.as_slice())
    }

    /// `J_c`, `(3, nv)`, with `ṙ_c = J_c ν`.
    #[getter]
    fn com_jacobian<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        matrix_out(py, &self.inner.com_jacobian)
    }

    /// `𝓛 = [p; l_b]`, the spatial momentum about the waist origin, `(6,)` (`momentum`,
    /// `update_all`).
    #[getter]
    fn momentum<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.inner.momentum.as_slice())
    }

    /// `l_c`, the angular momentum about the CoM, `(3,)`.
    #[getter]
    fn angular_momentum_com<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.inner.angular_momentum_com.as_slice())
    }
}

// ------------------------------------------------------------------------------------------------
// Algorithms.

/// Forward kinematics, `M`, `C`, `G`, CoM and momentum of the state `(q, v)` into `data`
/// (Pinocchio's `computeAllTerms`).
#[pyfunction]
fn update_all(model: &Model, data: &mut Data, q: Array<'_>, v: Array<'_>) -> PyResult<()> {
    model.check_data(data)?;
    let d = &mut *data;
    read_state(&model.inner, &q, &v, &mut d.q, &mut d.v)?;
    rc::update_all(&model.inner, &mut d.inner, &d.q, &d.v);
    Ok(())
}

/// Body and frame poses and velocities of `(q, v)` into `data`; the other algorithms start
/// from it.
#[pyfunction]
fn forward_kinematics(model: &Model, data: &mut Data, q: Array<'_>, v: Array<'_>) -> PyResult<()> {
    model.check_data(data)?;
    let d = &mut *data;
    read_state(&model.inner, &q, &v, &mut d.q, &mut d.v)?;
    rc::forward_kinematics(&model.inner, &mut d.inner, &d.q, &d.v);
    Ok(())
}

/// `M(q)` (CRBA) after `forward_kinematics`; returns `data.mass_matrix`.
#[pyfunction]
fn mass_matrix<'py>(py: Python<'py>, model: &Model, data: &mut Data) -> PyResult<Bound<'py, PyArray2<f64>>> {
    model.check_data(data)?;
    rc::mass_matrix(&model.inner, &mut data.inner);
    Ok(matrix_out(py, &data.inner.mass_matrix))
}

/// `C(q, ν)` and `G(q)` after `forward_kinematics`; returns `(data.bias_velocity,
/// data.bias_gravity)`.
#[pyfunction]
fn bias_terms<'py>(py: Python<'py>, model: &Model, data: &mut Data) -> PyResult<(Vector<'py>, Vector<'py>)> {
    model.check_data(data)?;
    rc::bias_terms(&model.inner, &mut data.inner);
    Ok((vec_out(py, data.inner.bias_velocity.as_slice()), vec_out(py, data.inner.bias_gravity.as_slice())))
}

/// The gravity terms `G(q)` after `forward_kinematics` (computed with `bias_terms`).
#[pyfunction]
fn gravity_terms<'py>(py: Python<'py>, model: &Model, data: &mut Data) -> PyResult<Bound<'py, PyArray1<f64>>> {
    model.check_data(data)?;
    rc::bias_terms(&model.inner, &mut data.inner);
    Ok(vec_out(py, data.inner.bias_gravity.as_slice()))
}

/// CoM, its velocity and `J_c` after `forward_kinematics`; returns `data.com`.
#[pyfunction]
fn center_of_mass<'py>(py: Python<'py>, model: &Model, data: &mut Data) -> PyResult<Bound<'py, PyArray1<f64>>> {
    model.check_data(data)?;
    rc::center_of_mass(&model.inner, &mut data.inner);
    Ok(vec_out(py, data.inner.com.as_slice()))
}

/// `𝓛 = [p; l_b]` and `l_c` after `forward_kinematics` and `center_of_mass`; returns
/// `data.momentum`.
#[pyfunction]
fn momentum<'py>(py: Python<'py>, model: &Model, data: &mut Data) -> PyResult<Bound<'py, PyArray1<f64>>> {
    model.check_data(data)?;
    rc::momentum(&model.inner, &mut data.inner);
    Ok(vec_out(py, data.inner.momentum.as_slice()))
}

/// The Jacobian of `frame`, `(6, nv)`, `[v_o; ω] = J ν` (world axes, linear rows first), after
/// `forward_kinematics`.
#[pyfunction]
fn frame_jacobian<'py>(
    py: Python<'py>,
    model: &Model,
    data: &Data,
    frame: &str,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    model.check_data(data)?;
    let id = model.frame(frame)?;
    let mut j = Matrix6xX::zeros(model.inner.nv());
    rc::frame_jacobian(&model.inner, &data.inner, id, &mut j);
    Ok(matrix_out(py, &j))
}

/// The world pose of `frame`, a 4 × 4 homogeneous matrix, after `forward_kinematics`.
#[pyfunction]
fn frame_pose<'py>(py: Python<'py>, model: &Model, data: &Data, frame: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
    model.check_data(data)?;
    let id = model.frame(frame)?;
    Ok(pose_out(py, &data.inner.frame_pose[id.index()]))
}

/// The world twist `[v_o; ω]` of `frame`'s origin, `(6,)`, after `forward_kinematics`.
#[pyfunction]
fn frame_velocity<'py>(
    py: Python<'py>,
    model: &Model,
    data: &Data,
    frame: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    model.check_data(data)?;
    let id = model.frame(frame)?;
    Ok(vec_out(py, rc::frame_velocity(&model.inner, &data.inner, id).as_slice()))
}

// ------------------------------------------------------------------------------------------------
// The controller's sections from a path or a dict.

fn toml_value(key: &str, obj: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if obj.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(obj.extract()?));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(obj.extract()?));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(obj.extract()?));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, v) in d.iter() {
            let k: String =
                k.extract().map_err(|_| PyValueError::new_err(format!("config: {key}: keys must be strings")))?;
            let path = if key.is_empty() { k.clone() } else { format!("{key}.{k}") };
            t.insert(k, toml_value(&path, &v)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() || obj.hasattr("tolist")? {
        let list = if obj.hasattr("tolist")? { obj.call_method0("tolist")? } else { obj.clone() };
        let mut out = Vec::new();
        for (i, v) in list.try_iter()?.enumerate() {
            out.push(toml_value(&format!("{key}[{i}]"), &v?)?);
        }
        return Ok(toml::Value::Array(out));
    }
    Err(PyValueError::new_err(format!(
        "config: {key}: a {} cannot be a config value (allowed: bool, int, float, str, list, dict)",
        obj.get_type().name()?
    )))
}

/// The sections of `config` and the name of its origin for error messages.
fn controller_sections(config: Option<&Bound<'_, PyAny>>) -> PyResult<(ControllerSections, String)> {
    let Some(config) = config else {
        return Ok((ControllerSections { gains: Gains::default(), task: TaskSpec::default() }, "<defaults>".into()));
    };
    if config.is_instance_of::<PyDict>() {
        let toml::Value::Table(t) = toml_value("", config)? else { unreachable!("a dict is a table") };
        return Ok((ControllerSections::from_toml_table(t, "<dict>").map_err(value_error)?, "<dict>".into()));
    }
    let path: PathBuf = config.extract().map_err(|_| {
        PyValueError::new_err("config: expected the path of a TOML file (str or os.PathLike), a dict or None")
    })?;
    let text = std::fs::read_to_string(&path)
        .map_err(|e| PyOSError::new_err(format!("config: cannot read {}: {e}", path.display())))?;
    let origin = path.display().to_string();
    Ok((ControllerSections::from_toml_str(&text, &origin).map_err(value_error)?, origin))
}

// ------------------------------------------------------------------------------------------------
// The controller.

/// What one `RnsController.step` computed (paper eqs. 5–15). Index 0 of a per-hand or per-foot
/// array is the right side, 1 the left one; world axes, SI units. Each attribute is a new array
/// copied from the step's report when read.
#[pyclass(name = "StepReport", module = "rns_control", frozen)]
struct StepReport {
    r: RustStepReport,
}

#[pymethods]
impl StepReport {
    /// Time of the step, s.
    #[getter]
    fn t(&self) -> f64 {
        self.r.t
    }
    /// `τ^ref` of eq. (15), `(n,)`, N·m.
    #[getter]
    fn tau_ref<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.r.tau_ref.as_slice())
    }
    /// `𝓛̇^ref = [ṗ^ref; l̇_b^ref]` of eqs. (8)(9), `(6,)`.
    #[getter]
    fn momentum_rate_ref<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.r.momentum_rate_ref.as_slice())
    }
    /// `[V̇_B^ref; θ̈^ref]` of eq. (5), `(nv,)`.
    #[getter]
    fn acceleration_ref<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.r.acceleration_ref.as_slice())
    }
    /// `[V̇_Bn^ref; θ̈_n^ref]` of eq. (12), `(nv,)`.
    #[getter]
    fn null_space_acceleration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.r.null_space_acceleration.as_slice())
    }
    /// `V̇_H^ref` of eq. (11), translational rows, `(2, 3)`.
    #[getter]
    fn hand_acceleration_ref<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows3_out(py, &self.r.hand_acceleration_ref)
    }
    /// `𝓕_imp = 𝓛̇^ref + G_B`, the resultant end-link wrench on the base, `(6,)`.
    #[getter]
    fn impressed_wrench<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.r.impressed_wrench.as_slice())
    }
    /// Foot reference wrenches `𝓕_F^ref` (on the robot, `[f; n]` at the sole frames) used by
    /// (15), `(2, 6)`.
    #[getter]
    fn foot_wrench_ref<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let w = &self.r.foot_wrench_ref;
        Array2::from_shape_fn((2, 6), |(i, j)| w[i][j]).into_pyarray(py)
    }
    /// The paper's foot wrenches of (13)(14), before any QP, `(2, 6)`.
    #[getter]
    fn foot_wrench_paper<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let w = &self.r.foot_wrench_paper;
        Array2::from_shape_fn((2, 6), |(i, j)| w[i][j]).into_pyarray(py)
    }
    /// Hand reference forces after distribution (on the robot), `(2, 3)`.
    #[getter]
    fn hand_force_ref<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows3_out(py, &self.r.hand_force_ref)
    }
    /// Internal forces `f_I` of eq. (14), `(6,)`, N.
    #[getter]
    fn internal_forces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.r.internal_forces.as_slice())
    }
    /// What the contact QP did: `{"solved": bool, "relaxed": str, "iterations": int,
    /// "wrench_residual": (6,)}` (not solved, `"none"` with the pseudo-inverse distribution).
    #[getter]
    fn qp<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let q = &self.r.qp;
        d.set_item("solved", q.solved)?;
        d.set_item("relaxed", format!("{:?}", q.relaxed).to_lowercase())?;
        d.set_item("iterations", q.iterations)?;
        d.set_item("wrench_residual", vec_out(py, q.wrench_residual.as_slice()))?;
        Ok(d)
    }
    /// Desired CoM, `(3,)`, m.
    #[getter]
    fn com_desired<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.r.com_desired.as_slice())
    }
    /// CoM, `(3,)`, m.
    #[getter]
    fn com<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.r.com.as_slice())
    }
    /// `r_c^des − r_c`, `(3,)`, m.
    #[getter]
    fn com_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.r.com_error.as_slice())
    }
    /// Angular momentum about the CoM `l_c`, `(3,)`, kg·m²/s.
    #[getter]
    fn angular_momentum_com<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_out(py, self.r.angular_momentum_com.as_slice())
    }
    /// Desired hand positions, `(2, 3)`, m.
    #[getter]
    fn hand_position_desired<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows3_out(py, &self.r.hand_position_desired)
    }
    /// Hand positions, `(2, 3)`, m.
    #[getter]
    fn hand_position<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows3_out(py, &self.r.hand_position)
    }
    /// `X_H^err` per hand, `(2, 3)`, m.
    #[getter]
    fn hand_position_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows3_out(py, &self.r.hand_position_error)
    }
    /// Desired push force of each hand on the environment, `(2, 3)`, N.
    #[getter]
    fn hand_push_force_desired<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows3_out(py, &self.r.hand_push_force_desired)
    }
    /// Measured push force of each hand, `(2, 3)`, N.
    #[getter]
    fn hand_push_force<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows3_out(py, &self.r.hand_push_force)
    }
    /// Push-force error, desired − measured, `(2, 3)`, N.
    #[getter]
    fn hand_force_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        rows3_out(py, &self.r.hand_force_error)
    }
}

/// The RNS motion/force controller for `model`, built from a config's `[controller]` and `[task]`
/// sections (`config`: the path of a TOML file such as a sandbox config, a dict
/// `{"controller": {...}, "task": {...}}`, or None for the shipped defaults; other tables are
/// ignored, unknown keys in these two refused) and the state at t = 0 (`q0`, `v0`: zeros when
/// None). `feet = (right, left)` and `hands = (right, left)` name the end-link frames where the
/// task leaves them empty (as the sandbox takes them from the robot profile).
#[pyclass(name = "RnsController", module = "rns_control", unsendable)]
struct RnsController {
    model: Arc<RustModel>,
    data: RustData,
    ctl: rc::controller::RnsController,
    q: Configuration,
    v: DVector<f64>,
}

#[pymethods]
impl RnsController {
    /// Builds the controller; raises `ValueError` with the Rust message for a bad gain, a bad
    /// task, an unknown frame or a state of the wrong shape.
    #[new]
    #[pyo3(signature = (model, q0, v0 = None, config = None, feet = None, hands = None))]
    fn new(
        model: &Model,
        q0: Array<'_>,
        v0: Option<Array<'_>>,
        config: Option<&Bound<'_, PyAny>>,
        feet: Option<(String, String)>,
        hands: Option<(String, String)>,
    ) -> PyResult<Self> {
        let m = model.inner.clone();
        let (mut sections, origin) = controller_sections(config)?;
        let (feet, hands) = (feet.unwrap_or_default(), hands.unwrap_or_default());
        sections.fill_frames([&feet.0, &feet.1], [&hands.0, &hands.1]);
        let ControllerSections { gains, task } = sections;
        let mut q = Configuration::neutral(&m);
        let mut v = DVector::zeros(m.nv());
        match v0 {
            Some(v0) => read_state(&m, &q0, &v0, &mut q, &mut v)?,
            None => read_q(&m, &q0, &mut q)?,
        }
        let mut data = RustData::new(&m);
        let ctl = rc::controller::RnsController::new(&m, &mut data, gains, &task, &q, &v)
            .map_err(|e| PyValueError::new_err(format!("{origin}: {e}")))?;
        Ok(Self { model: m, data, ctl, q, v })
    }

    /// One control step at time `t` (s) of the measured state `q` `(nq,)`, `v` `(nv,)` and the
    /// push force of the hands on the environment (`(3,)` for the right hand, or `(2, 3)`: right,
    /// left), N, world axes. Returns the step's `StepReport` (`report.tau_ref`, `(n,)`).
    #[pyo3(signature = (t, q, v, hand_push_force = None))]
    fn step(&mut self, t: f64, q: Array<'_>, v: Array<'_>, hand_push_force: Option<Array<'_>>) -> PyResult<StepReport> {
        read_state(&self.model, &q, &v, &mut self.q, &mut self.v)?;
        let mut push = [Vector3::zeros(); 2];
        if let Some(f) = hand_push_force {
            match f.shape() {
                [3] => push[0] = vector3("hand_push_force", &f)?,
                [2, 3] => {
                    let a = f.as_array();
                    for (k, x) in a.iter().enumerate() {
                        push[k / 3][k % 3] = *x;
                    }
                }
                s => {
                    return Err(PyValueError::new_err(format!(
                        "hand_push_force: expected an array of shape (3,) (right hand) or (2, 3) (right, left), got shape {}",
                        shape_text(s)
                    )))
                }
            }
        }
        let state = MeasuredState { q: &self.q, v: &self.v, hand_push_force: push };
        let r = self.ctl.step(&self.model, &mut self.data, t, &state).map_err(value_error)?;
        Ok(StepReport { r: r.clone() })
    }

    /// End-link frames: right foot, left foot, right hand, left hand.
    #[getter]
    fn frames(&self) -> Vec<String> {
        self.ctl.frames().iter().map(|f| self.model.frame(*f).name.clone()).collect()
    }

    /// The gains in use, as the `[controller]` table (a dict).
    #[getter]
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let value = toml::Value::try_from(self.ctl.gains()).map_err(value_error)?;
        to_python(py, &value)
    }
}

fn to_python<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => s.into_pyobject(py)?.into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => f.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        toml::Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        toml::Value::Array(a) => {
            let l = PyList::empty(py);
            for x in a {
                l.append(to_python(py, x)?)?;
            }
            l.into_any()
        }
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, x) in t {
                d.set_item(k, to_python(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// rns-control from Python: the model from URDF, its dynamics and the RNS controller
/// (docs/python.md).
#[pymodule(name = "rns_control")]
fn rns_py(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Model>()?;
    m.add_class::<Data>()?;
    m.add_class::<RnsController>()?;
    m.add_class::<StepReport>()?;
    m.add_function(wrap_pyfunction!(update_all, m)?)?;
    m.add_function(wrap_pyfunction!(forward_kinematics, m)?)?;
    m.add_function(wrap_pyfunction!(mass_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(bias_terms, m)?)?;
    m.add_function(wrap_pyfunction!(gravity_terms, m)?)?;
    m.add_function(wrap_pyfunction!(center_of_mass, m)?)?;
    m.add_function(wrap_pyfunction!(momentum, m)?)?;
    m.add_function(wrap_pyfunction!(frame_jacobian, m)?)?;
    m.add_function(wrap_pyfunction!(frame_pose, m)?)?;
    m.add_function(wrap_pyfunction!(frame_velocity, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
