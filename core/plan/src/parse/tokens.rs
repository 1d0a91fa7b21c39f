//! Tokens: the instruction as lowercased words and punctuation with their byte spans, and the
//! lexicon's words as token sequences.

use crate::error::{Error, Result};
use crate::lexicon::{ConceptKind, Lexicon};
use crate::program::Span;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum TokenKind {
    Word,
    /// One of `, ; . ! ? : -`.
    Punct,
}

#[derive(Debug, Clone)]
pub(super) struct Token {
    /// Lowercased text.
    pub(super) lower: String,
    pub(super) span: Span,
    pub(super) kind: TokenKind,
    /// No white space between this token and the one before.
    pub(super) glued: bool,
}

pub(super) fn is_word_char(c: char) -> bool {
    c.is_alphanumeric() || c == '\'' || c == '’'
}

pub(super) fn tokenize(text: &str) -> Result<Vec<Token>> {
    let mut tokens: Vec<Token> = Vec::new();
    let mut chars = text.char_indices().peekable();
    let mut prev_end = None;
    while let Some((start, c)) = chars.next() {
        if c.is_whitespace() {
            continue;
        }
        let mut end = start + c.len_utf8();
        let kind = if is_word_char(c) {
            while let Some(&(i, d)) = chars.peek() {
                if !is_word_char(d) {
                    break;
                }
                end = i + d.len_utf8();
                chars.next();
            }
            TokenKind::Word
        } else if ",;.!?:-".contains(c) {
            TokenKind::Punct
        } else {
            return Err(parse_error(
                Span::new(start, end),
                format!("unexpected character {c:?}: an instruction is words, commas, semicolons and periods"),
            ));
        };
        tokens.push(Token {
            lower: text[start..end].to_lowercase().replace('’', "'"),
            span: Span::new(start, end),
            kind,
            glued: prev_end == Some(start),
        });
        prev_end = Some(end);
    }
    Ok(tokens)
}

// ---------------------------------------------------------------------------------------------
// The lexicon's words as token sequences.

pub(super) struct Phrase {
    pub(super) tokens: Vec<String>,
    pub(super) concept: String,
    pub(super) kind: ConceptKind,
    /// A relation word without its last "of" / "than", read only as a modifier with no reference
    /// ("the cube at the back", "the bowl closer to the robot": than the other bowls).
    pub(super) truncated: bool,
}

pub(super) struct Words {
    pub(super) phrases: Vec<Phrase>,
    /// " (such as 'left' or 'behind')", from the lexicon, for messages.
    pub(super) relation_examples: String,
    pub(super) shape_examples: String,
}

impl Words {
    pub(super) fn new(lexicon: &Lexicon) -> Self {
        let mut phrases = Vec::new();
        for entry in lexicon.entries() {
            for word in &entry.words {
                // A word the tokenizer cannot read could never match; it is left out.
                if let Ok(tokens) = tokenize(word)
                    && !tokens.is_empty()
                {
                    let tokens: Vec<String> = tokens.into_iter().map(|t| t.lower).collect();
                    if entry.kind == ConceptKind::Relation
                        && tokens.len() > 1
                        && tokens.last().is_some_and(|w| w == "of" || w == "than")
                    {
                        let truncated = tokens[..tokens.len() - 1].to_vec();
                        // The superlative of a comparative ("closest to me" of "closer to me than"),
                        // by the regular English rule.
                        if let Some(stem) = truncated[0].strip_suffix("er") {
                            let mut superlative = truncated.clone();
                            superlative[0] = format!("{stem}est");
                            phrases.push(Phrase {
                                tokens: superlative,
                                concept: entry.concept.clone(),
                                kind: entry.kind,
                                truncated: true,
                            });
                        }
                        phrases.push(Phrase {
                            tokens: truncated,
                            concept: entry.concept.clone(),
                            kind: entry.kind,
                            truncated: true,
                        });
                    }
                    phrases.push(Phrase {
                        tokens,
                        concept: entry.concept.clone(),
                        kind: entry.kind,
                        truncated: false,
                    });
                }
            }
        }
        let examples = |kind: ConceptKind, frame: &dyn Fn(&str) -> String| {
            let firsts: Vec<String> = lexicon
                .entries()
                .iter()
                .filter(|e| e.kind == kind)
                .filter_map(|e| e.words.first())
                .take(3)
                .map(|w| format!("'{}'", frame(w)))
                .collect();
            match firsts.as_slice() {
                [] => String::new(),
                [one] => format!(" (such as {one})"),
                [init @ .., last] => format!(" (such as {} or {last})", init.join(", ")),
            }
        };
        Words {
            relation_examples: examples(ConceptKind::Relation, &|w| w.to_string()),
            shape_examples: examples(ConceptKind::Shape, &|w| format!("in a {w}")),
            phrases,
        }
    }
}

/// A parse error at `span`, without suggestions (`suggest` adds them).
pub(super) fn parse_error(span: Span, message: impl Into<String>) -> Error {
    Error::Parse {
        span,
        message: message.into(),
        suggestions: Vec::new(),
    }
}
