//! The one error type of `srem-plan`: every failure says what was wrong and where.

use crate::program::Span;

/// Everything in `srem-plan` that can fail on user input fails with this.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A scene, example-set, episode or card file is not valid JSON.
    #[error("{what}: invalid JSON at line {line}, column {column}: {message}")]
    Json {
        /// Which kind of file this was ("scene", "example set", ...).
        what: String,
        /// 1-based line of the fault.
        line: usize,
        /// 1-based column of the fault.
        column: usize,
        /// What the JSON reader said.
        message: String,
    },
    /// A file parsed as JSON but a field is wrong.
    #[error("{what}: field `{field}`: {message}")]
    Field {
        /// Which kind of file this was.
        what: String,
        /// Where the fault is, as a path such as `objects[2] (id "o3").size[0]`.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// The instruction has text the parser cannot read.
    #[error("cannot read the instruction at bytes {}..{}: {message}", span.start, span.end)]
    Parse {
        /// Byte span of the text that could not be read.
        span: Span,
        /// What was found and what was expected there.
        message: String,
        /// Replacements for the text at `span` that the parser would read ("did you mean"), nearest
        /// first: lexicon phrases (taught words included) and the parser's verbs, by edit distance.
        suggestions: Vec<String>,
    },
    /// A noun phrase grounds to no object, or a singular phrase to several.
    #[error("{message}")]
    Grounding {
        /// Byte span of the phrase in the instruction.
        span: Span,
        /// What went wrong, with the candidates.
        message: String,
        /// Ids of the objects that could have been meant.
        candidates: Vec<String>,
        /// Replacements for the phrase at `span` that match an object ("the red cube" for "the red
        /// cueb"): its misspelt colour words and noun respelt as the scene spells them.
        suggestions: Vec<String>,
    },
    /// The instruction names a concept that the library does not have.
    #[error("unknown concept {concept:?}")]
    UnknownConcept {
        /// The concept's name.
        concept: String,
    },
    /// A lexicon or library change clashes with what is there.
    #[error("{message}")]
    Clash {
        /// What clashes with what.
        message: String,
    },
    /// A request is larger than a limit that bounds the memory or the time of one step.
    #[error("{what}: {value} is over the limit of {limit} ({name})")]
    Limit {
        /// What was counted, as the request names it ("settings.steps × settings.chains × movable objects").
        what: String,
        /// Its value.
        value: usize,
        /// The largest value allowed.
        limit: usize,
        /// The limit's name (a constant of the code, so the message can be looked up).
        name: &'static str,
    },
    /// Something else about the input is invalid (an argument, a setting).
    #[error("{message}")]
    Invalid {
        /// What is wrong.
        message: String,
    },
}

impl Error {
    /// A short machine-readable kind, used as `error.kind` in JSON output.
    pub fn kind(&self) -> &'static str {
        match self {
            Error::Json { .. } => "json",
            Error::Field { .. } => "field",
            Error::Parse { .. } => "parse",
            Error::Grounding { .. } => "grounding",
            Error::UnknownConcept { .. } => "unknown_concept",
            Error::Clash { .. } => "clash",
            Error::Limit { .. } => "limit",
            Error::Invalid { .. } => "invalid",
        }
    }

    /// The "did you mean" replacements for the span, nearest first (parse and grounding errors).
    pub fn suggestions(&self) -> &[String] {
        match self {
            Error::Parse { suggestions, .. } | Error::Grounding { suggestions, .. } => suggestions,
            _ => &[],
        }
    }

    /// The byte span in the instruction, for errors about the instruction text.
    pub fn span(&self) -> Option<Span> {
        match self {
            Error::Parse { span, .. } | Error::Grounding { span, .. } => Some(*span),
            _ => None,
        }
    }

    /// A bad field `field` of `what` (a file or message kind).
    pub fn field(what: &str, field: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Field {
            what: what.to_string(),
            field: field.into(),
            message: message.into(),
        }
    }

    /// `what` is not valid JSON; the position comes from serde.
    pub fn json(what: &str, err: &serde_json::Error) -> Self {
        Error::Json {
            what: what.to_string(),
            line: err.line(),
            column: err.column(),
            message: err.to_string(),
        }
    }

    /// `Error::Limit` when `value` is over `limit`.
    pub fn check_limit(what: impl Into<String>, value: usize, limit: usize, name: &'static str) -> Result<()> {
        if value > limit {
            return Err(Error::Limit {
                what: what.into(),
                value,
                limit,
                name,
            });
        }
        Ok(())
    }

    /// Any other bad input, said in `message`.
    pub fn invalid(message: impl Into<String>) -> Self {
        Error::Invalid {
            message: message.into(),
        }
    }
}

/// Result with the core's error.
pub type Result<T, E = Error> = std::result::Result<T, E>;
