//! "Did you mean": the lexicon phrases and verbs nearest the text at a parse error's span.

use super::words::{FUNCTION_WORDS, VERBS};
use crate::error::Error;
use crate::lexicon::Lexicon;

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
    let n_chars = written.chars().count();
    let known_words: Vec<&str> = lexicon
        .entries()
        .iter()
        .flat_map(|e| e.words.iter().flat_map(|w| w.split_whitespace()))
        .chain(VERBS.iter().copied())
        .chain(FUNCTION_WORDS.iter().copied())
        .collect();
    // Text of known words only ("a circle" before a missing "with") is not misspelt.
    if n_chars < 3 || written.split_whitespace().all(|w| known_words.contains(&w)) {
        return Vec::new();
    }
    let budget = if n_chars <= 4 {
        1
    } else if n_chars <= 8 {
        2
    } else {
        3
    };
    let known = lexicon
        .entries()
        .iter()
        .flat_map(|e| e.words.iter().cloned())
        .chain(VERBS.iter().map(|v| v.to_string()));
    let mut scored: Vec<(usize, String)> = Vec::new();
    for phrase in known {
        if phrase == written {
            return Vec::new();
        }
        let d = edit_distance(&written, &phrase);
        if d <= budget && !scored.iter().any(|(_, p)| *p == phrase) {
            scored.push((d, phrase));
        }
    }
    scored.sort_by(|a, b| a.0.cmp(&b.0).then_with(|| a.1.len().cmp(&b.1.len())));
    scored.into_iter().take(3).map(|(_, p)| p).collect()
}

/// Optimal-string-alignment distance: insertions, deletions, substitutions and swaps of
/// neighbouring characters each cost one.
pub(super) fn edit_distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.chars().collect();
    let b: Vec<char> = b.chars().collect();
    let mut rows = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in rows.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in rows[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut d = (rows[i - 1][j] + 1)
                .min(rows[i][j - 1] + 1)
                .min(rows[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                d = d.min(rows[i - 2][j - 2] + 1);
            }
            rows[i][j] = d;
        }
    }
    rows[a.len()][b.len()]
}
