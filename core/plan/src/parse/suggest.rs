//! "Did you mean": the lexicon phrases and verbs nearest the text at a parse error's span.

use super::words::{FUNCTION_WORDS, VERBS};
use crate::error::Error;
use crate::lexicon::Lexicon;
#[cfg(test)]
pub(super) use crate::spelling::edit_distance;
use crate::spelling::nearest;

/// Adds the phrases nearest to the text at a parse error's span (lexicon words of every concept,
/// taught ones included, and verbs) as suggestions, and names the first in the message.
pub(super) fn with_suggestions(err: Error, text: &str, lexicon: &Lexicon) -> Error {
    let Error::Parse { span, message, .. } = err else {
        return err;
    };
    let suggestions = suggest(text.get(span.start..span.end).unwrap_or_default(), lexicon);
    let message = match suggestions.as_slice() {
        [] => message,
        [one] => format!("{message}; did you mean \"{one}\"?"),
        [first, second, ..] => format!("{message}; did you mean \"{first}\" or \"{second}\"?"),
    };
    Error::Parse {
        span,
        message,
        suggestions,
    }
}

/// Up to three known phrases within a small edit distance of `written`, nearest first; none when
/// `written` is itself known or too short to judge.
pub(super) fn suggest(written: &str, lexicon: &Lexicon) -> Vec<String> {
    let written = crate::lexicon::normalize_words(written);
    let known_words: Vec<&str> = lexicon
        .entries()
        .iter()
        .flat_map(|e| e.words.iter().flat_map(|w| w.split_whitespace()))
        .chain(VERBS.iter().copied())
        .chain(FUNCTION_WORDS.iter().copied())
        .collect();
    // Text of known words only ("a circle" before a missing "with") is not misspelt.
    if written.split_whitespace().all(|w| known_words.contains(&w)) {
        return Vec::new();
    }
    let known = lexicon
        .entries()
        .iter()
        .flat_map(|e| e.words.iter().map(String::as_str))
        .chain(VERBS.iter().copied());
    let mut near = nearest(&written, known);
    near.truncate(3);
    near
}
