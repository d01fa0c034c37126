//! Errors of the simulator.

/// Everything that can go wrong when building or querying a simulated world.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A physical parameter is outside its allowed range (negative concentration, NaN, ...).
    #[error("{field} = {value}: {reason}")]
    InvalidParameter {
        /// Where the parameter lives, e.g. `objects[3].shape.radius_m`.
        field: String,
        /// The offending value, as text.
        value: String,
        /// Why it is not allowed.
        reason: String,
    },
    /// A data file (timeline, smoke grid) is malformed.
    #[error("{source_name}:{line}: {message}")]
    DataFile {
        /// The file's name or path.
        source_name: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong on that line.
        message: String,
    },
    /// A reference names something that does not exist (a material, a camera, ...).
    #[error("{field}: unknown {kind} '{name}'")]
    UnknownName {
        /// Where the reference lives.
        field: String,
        /// What kind of thing was referenced.
        kind: &'static str,
        /// The name that was not found.
        name: String,
    },
    /// Building the geometry failed.
    #[error("geometry: {0}")]
    Geometry(String),
    /// A sensor-data operation of the pipeline failed.
    #[error(transparent)]
    Pipeline(#[from] pipeline::PipelineError),
}

impl SimError {
    /// Shorthand for [`SimError::InvalidParameter`].
    pub fn invalid(field: impl Into<String>, value: impl std::fmt::Display, reason: &str) -> Self {
        Self::InvalidParameter {
            field: field.into(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }
}

/// Checks that a value is finite and `>= 0`.
pub fn check_non_negative(field: &str, value: f64) -> Result<f64, SimError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(SimError::invalid(field, value, "must be a finite number >= 0"))
    }
}

/// Checks that a value is finite and `> 0`.
pub fn check_positive(field: &str, value: f64) -> Result<f64, SimError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(SimError::invalid(field, value, "must be a finite number > 0"))
    }
}

/// Checks that a value is finite.
pub fn check_finite(field: &str, value: f64) -> Result<f64, SimError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(SimError::invalid(field, value, "must be a finite number"))
    }
}

/// Checks that a value lies in `[0, 1]`.
pub fn check_unit_interval(field: &str, value: f64) -> Result<f64, SimError> {
    if value.is_finite() && (0.0..=1.0).contains(&value) {
        Ok(value)
    } else {
        Err(SimError::invalid(field, value, "must lie in [0, 1]"))
    }
}
