//! Matching at a token: leads, relations and shapes (the longest match wins), and the small
//! readers the grammar is built from.

use super::{Match, Parser, RelationMode};
use crate::lexicon::ConceptKind;
use crate::parse::tokens::{Phrase, TokenKind};
use crate::parse::words::{
    FRAMES, LEAD_ADVERBS, LEAD_MODALS, LEAD_PARTICIPLES, PERSON_PREFIXES, RELATION_PREFIXES, RELATION_SUFFIXES,
    SHAPE_ARTICLES, SHAPE_INTROS, SHAPE_NOUNS, UNREFERENCED_SUFFIXES,
};
use crate::program::Span;

impl<'t> Parser<'t> {
    /// The token indices right after each lead (modal, participle, adverb) that matches at `pos`,
    /// `pos` itself included (the empty lead).
    pub(super) fn lead_ends(&self, pos: usize) -> Vec<usize> {
        let mut ends = Vec::new();
        for modal in LEAD_MODALS {
            let Some(a) = self.match_words(pos, modal) else {
                continue;
            };
            for participle in LEAD_PARTICIPLES {
                let Some(b) = self.match_words(a, participle) else {
                    continue;
                };
                for adverb in LEAD_ADVERBS {
                    if let Some(c) = self.match_words(b, adverb)
                        && !ends.contains(&c)
                    {
                        ends.push(c);
                    }
                }
            }
        }
        ends
    }

    /// The longest relation (lead, prefix, lexicon word, suffix) starting at token `pos`.
    pub(super) fn relation_at(&self, pos: usize, mode: RelationMode) -> Option<Match> {
        let starts = match mode {
            RelationMode::Predicate => self.lead_ends(pos),
            RelationMode::Core | RelationMode::Unreferenced => vec![pos],
        };
        let mut best: Option<(usize, usize, &Phrase, bool)> = None;
        for &after_lead in &starts {
            let mut after_prefixes: Vec<usize> = RELATION_PREFIXES
                .iter()
                .filter_map(|prefix| self.match_words(after_lead, prefix))
                .collect();
            if mode == RelationMode::Unreferenced {
                after_prefixes.extend(PERSON_PREFIXES.iter().filter_map(|p| self.match_words(after_lead, p)));
            }
            for phrase in self.words.phrases.iter().filter(|p| p.kind == ConceptKind::Relation) {
                if phrase.truncated && mode != RelationMode::Unreferenced {
                    continue;
                }
                // With no reference, "left of" cannot stand alone ("left" or "on the left" can).
                if mode == RelationMode::Unreferenced
                    && !phrase.truncated
                    && phrase.tokens.last().is_some_and(|w| w == "of" || w == "than")
                {
                    continue;
                }
                for &after_prefix in &after_prefixes {
                    let Some(after_word) = self.match_words(after_prefix, &phrase.tokens) else {
                        continue;
                    };
                    let suffixes = if mode == RelationMode::Unreferenced {
                        UNREFERENCED_SUFFIXES
                    } else {
                        RELATION_SUFFIXES
                    };
                    for suffix in suffixes {
                        let Some(end) = self.match_words(after_word, suffix) else {
                            continue;
                        };
                        // Longest in all; then the longest lexicon word; then the lexicon's order.
                        let better = match best {
                            None => true,
                            Some((best_end, best_word, _, _)) => {
                                end > best_end || (end == best_end && phrase.tokens.len() > best_word)
                            }
                        };
                        if better {
                            best = Some((end, phrase.tokens.len(), phrase, after_lead > pos));
                        }
                    }
                }
            }
        }
        best.map(|(end, _, phrase, led)| Match {
            led,
            ..self.matched(pos, end, &phrase.concept)
        })
    }

    /// A shape predicate ("in a circle", "should form a line") starting at token `pos`.
    pub(super) fn shape_at(&self, pos: usize) -> Option<Match> {
        let found = self
            .lead_ends(pos)
            .into_iter()
            .filter_map(|after_lead| self.shape_at_core(after_lead));
        self.longest_from(pos, found)
    }

    /// The longest of `found` (the last of the longest), its span widened back to token `pos`.
    pub(super) fn longest_from(&self, pos: usize, found: impl Iterator<Item = Match>) -> Option<Match> {
        found.max_by_key(|m| m.end).map(|m| Match {
            span: self.tokens[pos].span.cover(m.span),
            ..m
        })
    }

    /// A shape predicate with no lead ("in a circle", "to form a line") at `pos`.
    pub(super) fn shape_at_core(&self, pos: usize) -> Option<Match> {
        let found = SHAPE_INTROS
            .iter()
            .filter_map(|intro| self.match_words(pos, intro))
            .filter_map(|after_intro| self.shape_head(after_intro));
        self.longest_from(pos, found)
    }

    /// A shape word with its optional article and noun ("a circle", "a line formation") at `pos`.
    pub(super) fn shape_head(&self, pos: usize) -> Option<Match> {
        let mut best: Option<(usize, &Phrase)> = None;
        for article in SHAPE_ARTICLES {
            let Some(after_article) = self.match_words(pos, article) else {
                continue;
            };
            for phrase in self.words.phrases.iter().filter(|p| p.kind == ConceptKind::Shape) {
                let Some(after_word) = self.match_words(after_article, &phrase.tokens) else {
                    continue;
                };
                for noun in SHAPE_NOUNS {
                    let Some(end) = self.match_words(after_word, noun) else {
                        continue;
                    };
                    if best.is_none_or(|(best_end, _)| end > best_end) {
                        best = Some((end, phrase));
                    }
                }
            }
        }
        best.map(|(end, phrase)| self.matched(pos, end, &phrase.concept))
    }

    pub(super) fn matched(&self, pos: usize, end: usize, concept: &str) -> Match {
        Match {
            concept: concept.to_string(),
            end,
            span: self.tokens[pos].span.cover(self.tokens[end - 1].span),
            led: false,
        }
    }

    /// The token index after `words` when they are the tokens at `pos`.
    pub(super) fn match_words<S: AsRef<str>>(&self, pos: usize, words: &[S]) -> Option<usize> {
        let tokens = self.tokens.get(pos..pos + words.len())?;
        tokens
            .iter()
            .zip(words)
            .all(|(t, w)| t.lower == w.as_ref())
            .then_some(pos + words.len())
    }

    pub(super) fn eat_seq_of(&mut self, seqs: &[&[&str]]) -> Option<Span> {
        let end = seqs.iter().find_map(|seq| self.match_words(self.pos, seq))?;
        let span = self.tokens[self.pos].span.cover(self.tokens[end - 1].span);
        self.pos = end;
        Some(span)
    }

    pub(super) fn eat_one_of(&mut self, words: &[&str]) -> Option<Span> {
        let token = self
            .tokens
            .get(self.pos)
            .filter(|t| t.kind == TokenKind::Word && words.contains(&t.lower.as_str()))?;
        let span = token.span;
        self.pos += 1;
        Some(span)
    }

    /// Skips framing ("could you please", "now", "I'd like", …) and the commas between frames.
    pub(super) fn skip_frames(&mut self) {
        loop {
            let before = self.pos;
            if self.eat_seq_of(FRAMES).is_none() && !(self.pos > 0 && self.is_punct(",")) {
                break;
            }
            if self.pos == before {
                self.pos += 1;
            }
        }
    }

    pub(super) fn is_punct(&self, p: &str) -> bool {
        self.tokens
            .get(self.pos)
            .is_some_and(|t| t.kind == TokenKind::Punct && t.lower == p)
    }

    pub(super) fn slice(&self, span: Span) -> &'t str {
        &self.text[span.start..span.end]
    }

    /// The text of `span` in double quotes.
    pub(super) fn quote(&self, span: Span) -> String {
        format!("\"{}\"", self.slice(span))
    }
}
