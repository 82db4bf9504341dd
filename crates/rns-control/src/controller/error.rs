use thiserror::Error;

/// Errors of the controller: bad gains, a task that does not fit the model, a bad state.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ControllerError {
    /// A gain is negative or not finite.
    #[error("{key} = {value} is invalid: gains must be finite and ≥ 0")]
    BadGain { key: String, value: f64 },
    /// A selection entry is not 0 or 1.
    #[error("{key} = {value} is invalid: a selection entry must be 0 (motion) or 1 (force)")]
    BadSelection { key: String, value: u8 },
    /// The pseudo-inverse threshold is out of range.
    #[error("controller.pinv_rtol = {value} is invalid: allowed 1e-7 ≤ pinv_rtol < 1")]
    BadTolerance { value: f64 },
    /// A `[controller.qp]` setting is out of range.
    #[error("{key} = {value} is invalid: allowed {allowed}")]
    BadQpSetting { key: String, value: f64, allowed: &'static str },
    /// A sole polygon (from the URDF or the config) cannot be used by the contact QP.
    #[error("{key} {message}")]
    SolePolygon { key: String, message: String },
    /// The QP solver refused the problem when it was built (a bug, not a user error).
    #[error("the contact QP could not be set up: {0}")]
    QpSetup(String),
    /// The task names a frame the model lacks.
    #[error("{key} = \"{frame}\": the model has no frame of that name (frames: {known})")]
    UnknownFrame { key: String, frame: String, known: String },
    /// A hand task with `axes = "pose"` on a chain of fewer than six joints: its six rows cannot
    /// all be controlled.
    #[error(
        "{key} = \"pose\" controls 6 rows of frame `{frame}` (3 position + 3 orientation), but only \
         {joints} joint(s) move it from the base ({names}): \"pose\" needs at least 6 arm joints; \
         use \"position\" (3 rows) for this hand"
    )]
    PoseNeedsSixJoints {
        /// `task.right_hand.axes` or `task.left_hand.axes`.
        key: String,
        /// The hand frame.
        frame: String,
        /// Movable joints between the base and the frame.
        joints: usize,
        /// Their names, base first.
        names: String,
    },
    /// A `[controller]` or `[task]` section could not be read (syntax, unknown key, wrong type).
    #[error("{origin}: {message}")]
    Config {
        /// The document (a file path, `<dict>`).
        origin: String,
        /// What is wrong, with the key.
        message: String,
    },
    /// The task timeline is invalid.
    #[error("{0}")]
    Task(String),
    /// The measured state has the wrong size.
    #[error("state has {what} = {got}, the model needs {expected}")]
    StateSize { what: &'static str, got: usize, expected: usize },
    /// The measured state contains NaN or infinity.
    #[error("measured state is not finite at t = {t} s: {what}")]
    NonFiniteState { t: f64, what: &'static str },
    /// The joint-space inertia is not positive definite (bad model or diverged state).
    #[error("joint-space inertia M_l is not positive definite at t = {t} s")]
    SingularInertia { t: f64 },
}
