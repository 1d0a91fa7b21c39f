//! The pass before the grammar: words that must never be read as something else are refused by
//! name (negation, relations and shapes the library has no concept for, actions that cannot be
//! planned), and words that cannot change what moves or where are left out and reported
//! (doubled words, adverbs, openings before the verb, trailing clauses of time and condition).
//!
//! Only words outside the lexicon's own phrases are judged: "further away from me than" is a
//! relation of the lexicon, so its "away" is not the unplannable "away from".

use super::tokens::{Token, TokenKind, Words, parse_error};
use super::words::{
    NEGATION_AFTER, NEGATION_WORDS, SHAPE_INTROS, SHAPE_NOUNS, SHAPE_POSITION_WORDS, UNPLANNED_FOLLOWERS,
    UNPLANNED_PHRASES, UNPLANNED_SHAPES, UNPLANNED_WORDS,
};
use crate::error::Result;

/// The tokens of the instruction, each marked with whether a lexicon phrase covers it.
pub(super) fn covered_by_lexicon(tokens: &[Token], words: &Words) -> Vec<bool> {
    let mut covered = vec![false; tokens.len()];
    for start in 0..tokens.len() {
        for phrase in &words.phrases {
            let n = phrase.tokens.len();
            if start + n <= tokens.len()
                && tokens[start..start + n]
                    .iter()
                    .zip(&phrase.tokens)
                    .all(|(t, w)| t.lower == *w)
            {
                covered[start..start + n].iter_mut().for_each(|c| *c = true);
            }
        }
    }
    covered
}

fn matches_at(tokens: &[Token], pos: usize, words: &[&str]) -> bool {
    pos + words.len() <= tokens.len()
        && tokens[pos..pos + words.len()]
            .iter()
            .zip(words)
            .all(|(t, w)| t.lower == *w)
}

/// Refuses, by name, a word that would otherwise be misread: a negation ("not", "isn't",
/// "except", "anything but"), or a relation, shape or action that no concept of the library plans
/// ("between", "next to", "in a triangle", "rotate"). `examples` says what can be read instead.
pub(super) fn refuse_unreadable(tokens: &[Token], words: &Words, text: &str) -> Result<()> {
    let covered = covered_by_lexicon(tokens, words);
    for (i, token) in tokens.iter().enumerate() {
        if token.kind != TokenKind::Word || covered[i] {
            continue;
        }
        let word = token.lower.as_str();
        let negation = NEGATION_WORDS.contains(&word)
            || word.ends_with("n't")
            || (word == "but" && i > 0 && NEGATION_AFTER.contains(&tokens[i - 1].lower.as_str()));
        if negation {
            let span = if word == "but" {
                tokens[i - 1].span.cover(token.span)
            } else {
                token.span
            };
            return Err(parse_error(
                span,
                format!(
                    "'{}' is a negation, which the planner cannot read: name what is meant instead \
                     (\"the blue cube\", not \"the cube that is not red\")",
                    &text[span.start..span.end]
                ),
            ));
        }
        // "around in a circle" is a shape's frame, not the relation "around".
        let shape_frame = SHAPE_INTROS
            .iter()
            .any(|intro| intro.len() > 1 && matches_at(tokens, i, intro));
        let phrase_end = UNPLANNED_PHRASES
            .iter()
            .filter(|p| matches_at(tokens, i, p))
            .map(|p| i + p.len())
            .max();
        let word_at = |k: usize| tokens.get(k).map_or("", |t| t.lower.as_str());
        let shape_position =
            (i >= 2 && ["a", "an", "one"].contains(&word_at(i - 1)) && SHAPE_POSITION_WORDS.contains(&word_at(i - 2)))
                || SHAPE_NOUNS.iter().any(|n| n.len() == 1 && n[0] == word_at(i + 1));
        let unplanned_shape = UNPLANNED_SHAPES.contains(&word) && shape_position;
        if phrase_end.is_some() || unplanned_shape || (UNPLANNED_WORDS.contains(&word) && !shape_frame) {
            let mut end = phrase_end.unwrap_or(i + 1);
            while tokens
                .get(end)
                .is_some_and(|t| t.kind == TokenKind::Word && UNPLANNED_FOLLOWERS.contains(&t.lower.as_str()))
            {
                end += 1;
            }
            let span = token.span.cover(tokens[end - 1].span);
            return Err(parse_error(
                span,
                format!(
                    "'{}' is not something the concept library can plan: it knows the relations{} and the shapes{}",
                    &text[span.start..span.end],
                    words.relation_examples,
                    words.shape_examples
                ),
            ));
        }
    }
    Ok(())
}
