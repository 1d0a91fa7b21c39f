//! What can go wrong carrying a plan out, each with what it is about.

/// Why an execution (or a perceived scene's matching) failed.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The plan picks an object the table does not have.
    #[error("the plan picks {id:?}, which is no object on the table")]
    UnknownPick {
        /// The id the plan names.
        id: String,
    },
    /// An action of a plan made on the perceived scene names an object the camera did not see.
    #[error("{id} was not perceived")]
    NotPerceived {
        /// The perceived id the action names.
        id: String,
    },
    /// An action of a plan made on the perceived scene moves an object that stands for no true one.
    #[error("the plan moves {id}, which matches no object on the table")]
    Unmatched {
        /// The perceived id the action names.
        id: String,
    },
    /// The closed loop was given a different number of concept models than terms.
    #[error("the closed loop got {n_models} concept models for {n_terms} terms")]
    TermModels {
        /// Models given.
        n_models: usize,
        /// Terms of the goal.
        n_terms: usize,
    },
    /// The planner could not judge the instruction's terms on a scene.
    #[error("while judging the terms on the {on}")]
    Judge {
        /// `plan` or `look`: the scene judged.
        on: &'static str,
        /// The planner's words.
        #[source]
        source: srem_plan::Error,
    },
    /// The simulator (its physics, its cameras, or the robot model's motion plan) failed; a
    /// cancelled run is [`Error::is_cancelled`].
    #[error(transparent)]
    Sim(#[from] srem_sim::SimError),
    /// The robot model found no validated motion for the actions.
    #[error("motion plan: {0}")]
    Motion(#[from] srem_robot::MotionError),
    /// Perceiving the rendered view failed.
    #[error(transparent)]
    Perceive(#[from] srem_perceive::Error),
    /// A loop or perception name is none of those there are.
    #[error("{name:?}: expected {expected}")]
    UnknownName {
        /// The name given.
        name: String,
        /// The names there are (`open or closed`).
        expected: String,
    },
}

impl Error {
    /// Whether the caller's cancel check stopped the arm (`Watch::cancel`).
    pub fn is_cancelled(&self) -> bool {
        matches!(self, Error::Sim(srem_sim::SimError::Cancelled { .. }))
    }

    /// The error and every error under it, `outer: inner`, as `anyhow` prints a chain with `{:#}`.
    pub fn with_causes(&self) -> String {
        let mut out = self.to_string();
        let mut cause = std::error::Error::source(self);
        while let Some(c) = cause {
            out.push_str(": ");
            out.push_str(&c.to_string());
            cause = c.source();
        }
        out
    }
}
