//! The simulator's errors: bad scenes, unphysical starts, plans it cannot run, cancellation.

/// What can go wrong building or running a simulation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// Two objects (or an object and the table) interpenetrate at the start.
    #[error("unphysical start: {a} and {b} overlap by {depth_m:.4} m")]
    Overlap {
        /// The first object's id.
        a: String,
        /// The second object's id, or `table`.
        b: String,
        /// Penetration depth, metres.
        depth_m: f64,
    },
    /// A number in the scene or the configuration is unusable.
    #[error("invalid {field}: {message}")]
    Invalid {
        /// The field at fault, e.g. `objects[2].size` or `config.suction.force_limit_n`.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// The motion plan names an object the scene does not have.
    #[error("the plan picks {id:?}, which the scene does not have")]
    UnknownObject {
        /// The id the plan names.
        id: String,
    },
    /// The robot model could not plan or validate the motion.
    #[error("motion plan: {message}")]
    Plan {
        /// The robot model's words.
        message: String,
    },
    /// The caller's cancel check asked to stop.
    #[error("cancelled after {n_steps} physics steps")]
    Cancelled {
        /// Steps taken before stopping.
        n_steps: u64,
    },
    /// The physics produced a non-finite state (a bug or an extreme input).
    #[error("the physics diverged: {what}")]
    Diverged {
        /// The body or quantity that went non-finite.
        what: String,
    },
}

impl SimError {
    pub(crate) fn invalid(field: impl Into<String>, message: impl Into<String>) -> SimError {
        SimError::Invalid {
            field: field.into(),
            message: message.into(),
        }
    }
}
