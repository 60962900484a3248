//! The one error type of the core. Every entry point returns [`Result`]; nothing
//! reachable from user input panics.

/// Everything that can go wrong in the core, with enough structure for the Python
/// binding to raise the matching `flexcraft.errors` class.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CoreError {
    /// A parameter value is out of its physical range (`path` as in the spacecraft file).
    #[error("{path}: {reason}")]
    InvalidParameter { path: String, reason: String },
    /// The flat description itself is malformed (kinds, offsets, lengths).
    #[error("invalid spacecraft description: {reason}")]
    InvalidDescription { reason: String },
    /// The model is degenerate in a way a user must fix (e.g. a massless mechanism).
    #[error("{path}: {reason}")]
    Degenerate { path: String, reason: String },
    /// A matrix that physics requires to be positive definite is not.
    #[error("{what} is not positive definite")]
    NotPositiveDefinite { what: String },
    /// An iterative solver hit its iteration limit.
    #[error("{what}: no convergence after {iterations} iterations")]
    NoConvergence { what: String, iterations: usize },
    /// The data do not determine the answer to a useful accuracy (e.g. the modes
    /// of a transfer function whose coefficients are too ill-conditioned).
    #[error("{what}: {reason}")]
    IllConditioned { what: String, reason: String },
    /// One point of a sweep failed: its error, and which point it was as data
    /// (the flat row-major grid index and each swept name with its value).
    #[error("{source} at grid point {index} ({})", describe(values))]
    AtPoint { source: Box<CoreError>, index: usize, values: Vec<(String, f64)> },
}

/// `name = value, ...` of a sweep point.
fn describe(values: &[(String, f64)]) -> String {
    values.iter().map(|(name, v)| format!("{name} = {v}")).collect::<Vec<_>>().join(", ")
}

/// Result alias used throughout the core.
pub type Result<T> = std::result::Result<T, CoreError>;

impl CoreError {
    pub(crate) fn invalid(path: impl Into<String>, reason: impl Into<String>) -> Self {
        CoreError::InvalidParameter { path: path.into(), reason: reason.into() }
    }
    pub(crate) fn description(reason: impl Into<String>) -> Self {
        CoreError::InvalidDescription { reason: reason.into() }
    }
}
