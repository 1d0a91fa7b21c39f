//! The instruction parser: text → `Program`, by a deterministic grammar over the lexicon.

use crate::error::{Error, Result};
use crate::lexicon::Lexicon;
use crate::program::{Program, Span};

/// Parses an instruction. Text it cannot read is refused with its byte span and what was expected.
pub fn parse(text: &str, _lexicon: &Lexicon) -> Result<Program> {
    Err(Error::Parse {
        span: Span::new(0, text.len()),
        message: "the parser is not written yet".into(),
    })
}
