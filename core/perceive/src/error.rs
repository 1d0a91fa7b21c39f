//! The one error type of `srem-perceive`: each says which input and which field is at fault.

/// Everything in `srem-perceive` that can fail on its input fails with this.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A camera description is not valid JSON or a field of it is wrong.
    #[error("camera: field `{field}`: {message}")]
    Camera {
        /// The field at fault, such as `camera_to_world[2][1]`.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// An image buffer does not match its declared shape.
    #[error("{image}: {message}")]
    Image {
        /// Which image: `rgb`, `depth` or `heightmap`.
        image: String,
        /// What is wrong with it.
        message: String,
    },
    /// A detector setting is out of range.
    #[error("perception option `{field}`: {message}")]
    Option {
        /// The option at fault.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// The image holds too few valid points to find the table in.
    #[error("no table plane found: {reason}")]
    NoTable {
        /// Why the fit failed.
        reason: String,
    },
    /// A detection could not become a valid scene object.
    #[error("the perceived scene is invalid: {0}")]
    Scene(#[from] srem_plan::Error),
}

/// Shorthand for results of this package.
pub type Result<T> = std::result::Result<T, Error>;
