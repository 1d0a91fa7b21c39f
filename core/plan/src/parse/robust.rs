//! The pass before the grammar: words that must never be read as something else are refused by
//! name (negation, relations and shapes the library has no concept for, actions that cannot be
//! planned), and words that cannot change what moves or where are left out and reported
//! (doubled words, adverbs, openings before the verb, trailing clauses of time and condition).
//!
//! Only words outside the lexicon's own phrases are judged: "further away from me than" is a
//! relation of the lexicon, so its "away" is not the unplannable "away from".

use super::tokens::{Token, TokenKind, Words, parse_error};
use super::words::{
    DETERMINERS, FRAMES, FUNCTION_WORDS, LEAD_ADVERBS, LEAD_MODALS, LEAD_PARTICIPLES, MODIFIER_LEADS, NEGATION_AFTER,
    NEGATION_WORDS, NUMBERS, PERSON_WORDS, SEPARATOR_WORDS, SHAPE_ARTICLES, SHAPE_INTROS, SHAPE_NOUNS,
    SHAPE_POSITION_WORDS, SIZE_WORDS, SUBORDINATORS, TRAILERS, UNPLANNED_FOLLOWERS, UNPLANNED_PHRASES,
    UNPLANNED_SHAPES, UNPLANNED_WORDS, VERB_PARTICLES, VERBS,
};
use crate::error::Result;
use crate::program::{Ignored, Span};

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

/// Whether a word is one the grammar reads itself (so never left out as an adverb).
fn grammar_word(word: &str) -> bool {
    let in_seqs = |seqs: &[&[&str]]| seqs.iter().any(|s| s.contains(&word));
    FUNCTION_WORDS.contains(&word)
        || SEPARATOR_WORDS.contains(&word)
        || TRAILERS.contains(&word)
        || VERBS.contains(&word)
        || VERB_PARTICLES.contains(&word)
        || PERSON_WORDS.contains(&word)
        || NUMBERS.contains(&word)
        || SIZE_WORDS.iter().any(|(w, _)| *w == word)
        || DETERMINERS.iter().any(|(d, _, _)| d.contains(&word))
        || in_seqs(FRAMES)
        || in_seqs(LEAD_MODALS)
        || in_seqs(LEAD_PARTICIPLES)
        || in_seqs(LEAD_ADVERBS)
        || in_seqs(MODIFIER_LEADS)
        || in_seqs(SHAPE_INTROS)
        || in_seqs(SHAPE_ARTICLES)
        || in_seqs(SHAPE_NOUNS)
}

/// Whether a noun phrase could not go on at `pos`: the end, punctuation, a function word or a
/// lexicon phrase. A phrase-adverb ("a little") is left out only there, so "a little cube" keeps
/// its size word.
fn phrase_cannot_go_on(tokens: &[Token], covered: &[bool], pos: usize) -> bool {
    match tokens.get(pos) {
        None => true,
        Some(t) => t.kind == TokenKind::Punct || covered[pos] || FUNCTION_WORDS.contains(&t.lower.as_str()),
    }
}

/// The first token index of each sentence: the start and after `.`, `!`, `?`, `;`, `:`.
fn sentence_starts(tokens: &[Token]) -> Vec<usize> {
    let mut starts = vec![0];
    for (i, t) in tokens.iter().enumerate() {
        if t.kind == TokenKind::Punct && [".", "!", "?", ";", ":"].contains(&t.lower.as_str()) && i + 1 < tokens.len() {
            starts.push(i + 1);
        }
    }
    starts
}

/// Whether tokens `range` hold something that can name an object, a relation or a shape: a
/// determiner, a number, a lexicon word, or a verb.
fn holds_content(tokens: &[Token], covered: &[bool], range: std::ops::Range<usize>) -> bool {
    range.into_iter().any(|i| {
        let w = tokens[i].lower.as_str();
        covered[i]
            || VERBS.contains(&w)
            || DETERMINERS.iter().any(|(d, _, _)| d[0] == w)
            || NUMBERS.contains(&w)
            || w.parse::<usize>().is_ok()
    })
}

/// Whether the word names a colour or an object category of the domain, by WordNet.
fn names_colour_or_object(word: &str) -> bool {
    let wordnet = crate::wordnet::wordnet();
    let base = crate::ground::singular(word);
    wordnet.colours.contains_key(word)
        || wordnet.colours.values().flatten().any(|c| c == word)
        || wordnet.nouns.contains_key(&base)
        || wordnet.nouns.values().flatten().any(|c| *c == base)
}

/// Whether the grammar's frames ("could you", "please") and punctuation read tokens `s..e` whole,
/// words already left out aside.
fn frames_read(tokens: &[Token], drop: &[Option<&str>], s: usize, e: usize) -> bool {
    let mut i = s;
    while i < e {
        if drop[i].is_some() || tokens[i].kind == TokenKind::Punct {
            i += 1;
            continue;
        }
        let Some(len) = FRAMES
            .iter()
            .filter(|f| i + f.len() <= e && matches_at(tokens, i, f))
            .map(|f| f.len())
            .max()
        else {
            return false;
        };
        i += len;
    }
    true
}

/// Leaves out the words that cannot change what moves or where, and says which:
/// - a word said twice in a row ("the the");
/// - a word or phrase that WordNet lists only as an adverb ("slightly", "a little"), when the
///   grammar does not read it itself;
/// - a clause of time or condition ("when you are finished", "if you could,") with no lexicon word;
/// - an opening before the command's verb ("would it be possible to put …") with no object,
///   relation or shape in it, unless the frames of the grammar read it already;
/// - a sentence or a comma-separated fragment with no object, relation, shape or verb ("hi there!",
///   ", whatever works").
pub(super) fn leave_out(tokens: Vec<Token>, words: &Words, text: &str) -> (Vec<Token>, Vec<Ignored>) {
    let covered = covered_by_lexicon(&tokens, words);
    let mut drop = vec![None::<&'static str>; tokens.len()];
    let wordnet = crate::wordnet::wordnet();
    let n = tokens.len();
    // Clauses of time or condition: from the subordinator to a comma or the end of the sentence.
    for i in 0..n {
        if drop[i].is_some() || !SUBORDINATORS.contains(&tokens[i].lower.as_str()) || covered[i] {
            continue;
        }
        let starts_sentence = i == 0 || tokens[i - 1].kind == TokenKind::Punct;
        let mut end = i + 1;
        while end < n && tokens[end].kind != TokenKind::Punct {
            end += 1;
        }
        let at_end = end == n || tokens[end].lower != ",";
        let free = !(i..end).any(|k| covered[k]);
        if free && end > i + 1 && (starts_sentence || at_end) {
            let stop = if end < n && tokens[end].lower == "," {
                end + 1
            } else {
                end
            };
            drop[i..stop].iter_mut().for_each(|d| *d = d.or(Some("clause")));
        }
    }
    for i in 0..tokens.len() {
        let t = &tokens[i];
        if t.kind != TokenKind::Word || covered[i] || drop[i].is_some() {
            continue;
        }
        if i > 0 && tokens[i - 1].kind == TokenKind::Word && tokens[i - 1].lower == t.lower && drop[i - 1].is_none() {
            drop[i] = Some("doubled");
            continue;
        }
        if !grammar_word(&t.lower) && wordnet.adverbs.contains(std::slice::from_ref(&t.lower)) {
            drop[i] = Some("adverb");
            continue;
        }
        // Phrase adverbs of two or three words ("a little", "kind of").
        for n in [3, 2] {
            let Some(seq) = tokens.get(i..i + n) else { continue };
            if seq.iter().any(|s| s.kind != TokenKind::Word)
                || (i..i + n).any(|k| covered[k] || drop[k].is_some())
                // "out of", "to it": the grammar's own words.
                || seq.iter().all(|s| FUNCTION_WORDS.contains(&s.lower.as_str()))
                || !phrase_cannot_go_on(&tokens, &covered, i + n)
            {
                continue;
            }
            let key: Vec<String> = seq.iter().map(|s| s.lower.clone()).collect();
            if wordnet.adverbs.contains(&key) {
                drop[i..i + n].iter_mut().for_each(|d| *d = Some("adverb"));
                break;
            }
        }
    }
    // Asides: a sentence, or a fragment after a comma at the end, with nothing to read.
    let starts = sentence_starts(&tokens);
    for (k, &s) in starts.iter().enumerate() {
        let e = starts.get(k + 1).copied().unwrap_or(n);
        let words_in = (s..e)
            .filter(|&i| tokens[i].kind == TokenKind::Word && drop[i].is_none())
            .count();
        if words_in > 0 && !holds_content(&tokens, &covered, s..e) && starts.len() > 1 {
            let all_frames = (s..e).all(|i| tokens[i].kind == TokenKind::Punct || grammar_word(&tokens[i].lower));
            if !all_frames {
                drop[s..e].iter_mut().for_each(|d| *d = d.or(Some("aside")));
            }
        }
    }
    if let Some(comma) = (0..n).rev().find(|&i| tokens[i].lower == ",") {
        let tail = comma + 1..n;
        let has_words = tail
            .clone()
            .any(|i| tokens[i].kind == TokenKind::Word && drop[i].is_none());
        let only_grammar = tail
            .clone()
            .all(|i| tokens[i].kind == TokenKind::Punct || grammar_word(&tokens[i].lower));
        if has_words && !only_grammar && !holds_content(&tokens, &covered, tail.clone()) && comma > 0 {
            drop[comma..n].iter_mut().for_each(|d| *d = d.or(Some("aside")));
        }
    }
    // Openings: the words before the command's verb, at the start of a sentence, when they name
    // nothing (no determiner, number, verb, lexicon word, colour or object noun) and the grammar's
    // frames do not read them ("would it be possible to", "okay so basically").
    for &s in &starts {
        let verb = (s..n).find(|&i| {
            drop[i].is_none()
                && VERBS.contains(&tokens[i].lower.as_str())
                && tokens
                    .get(i + 1)
                    .is_some_and(|t| DETERMINERS.iter().any(|(d, _, _)| d[0] == t.lower))
        });
        let Some(v) = verb else { continue };
        let names_something =
            holds_content(&tokens, &covered, s..v) || (s..v).any(|i| names_colour_or_object(&tokens[i].lower));
        if v == s || names_something || frames_read(&tokens, &drop, s, v) {
            continue;
        }
        drop[s..v].iter_mut().for_each(|d| *d = d.or(Some("opening")));
    }
    // A leading fragment before a comma with nothing to read ("um,", "so yeah,").
    for &s in &starts {
        let Some(comma) = (s..n).find(|&i| tokens[i].kind == TokenKind::Punct) else {
            continue;
        };
        if tokens[comma].lower == ","
            && comma > s
            && !holds_content(&tokens, &covered, s..comma)
            && !frames_read(&tokens, &drop, s, comma)
            && !(s..comma).any(|i| names_colour_or_object(&tokens[i].lower))
        {
            drop[s..=comma].iter_mut().for_each(|d| *d = d.or(Some("aside")));
        }
    }
    let mut ignored: Vec<Ignored> = Vec::new();
    let mut kept = Vec::with_capacity(n);
    let mut last: Option<(usize, &str)> = None;
    for (i, token) in tokens.into_iter().enumerate() {
        match drop[i] {
            None => kept.push(token),
            Some(reason) => {
                let joins = last.is_some_and(|(j, r)| j + 1 == i && r == reason && reason != "doubled");
                match ignored.last_mut() {
                    Some(previous) if joins => {
                        previous.span = previous.span.cover(token.span);
                        previous.text = text[previous.span.start..previous.span.end].to_string();
                    }
                    _ => ignored.push(Ignored {
                        text: text[token.span.start..token.span.end].to_string(),
                        span: token.span,
                        reason: reason.to_string(),
                    }),
                }
                last = Some((i, reason));
            }
        }
    }
    // Punctuation alone is not worth reporting.
    ignored.retain(|g| g.text.chars().any(char::is_alphanumeric));
    let punct: &[char] = &[',', ' ', '.', '!', '?', ':', ';'];
    for g in &mut ignored {
        let start = g.span.start + (g.text.len() - g.text.trim_start_matches(punct).len());
        let end = g.span.start + g.text.trim_end_matches(punct).len();
        g.span = Span::new(start, end);
        g.text = text[start..end].to_string();
    }
    (kept, ignored)
}

/// Joins the conjunctions of several words into the one the grammar reads: "as well as" is "and".
pub(super) fn join_conjunctions(tokens: Vec<Token>) -> Vec<Token> {
    let mut out: Vec<Token> = Vec::with_capacity(tokens.len());
    let mut i = 0;
    while i < tokens.len() {
        if matches_at(&tokens, i, &["as", "well", "as"]) {
            out.push(Token {
                lower: "and".to_string(),
                span: tokens[i].span.cover(tokens[i + 2].span),
                kind: TokenKind::Word,
                glued: tokens[i].glued,
            });
            i += 3;
        } else {
            out.push(tokens[i].clone());
            i += 1;
        }
    }
    out
}
