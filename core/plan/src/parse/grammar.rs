//! The grammar: clauses, subjects, predicates and noun phrases read token by token, and the
//! messages for what does not fit.

mod matching;

use super::tokens::{Token, TokenKind, Words, parse_error};
use super::words::{
    DETERMINERS, EVERY_NOUNS, FUNCTION_WORDS, MODIFIER_LEADS, NUMBERS, OTHER_WORDS, PERSON_WORDS, PRONOUNS,
    SEPARATOR_PUNCT, SEPARATOR_WORDS, SHAPE_LINKERS, SIZE_WORDS, TRAILERS, VERB_PARTICLES, VERBS,
};
use crate::error::{Error, Result};
use crate::ground::singular;
use crate::lexicon::ConceptKind;
use crate::program::{NounPhrase, PhraseRelation, Predicate, Quantifier, Span};

/// A match of some construct: the concept it names, its end (token index) and byte span.
pub(super) struct Match {
    pub(super) concept: String,
    pub(super) end: usize,
    pub(super) span: Span,
    /// For a relation: whether it was read with a lead ("should be left of").
    pub(super) led: bool,
}

/// How a relation is read.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum RelationMode {
    /// A predicate: leads allowed, whole lexicon words.
    Predicate,
    /// Right after a modifier lead ("that is"): whole words, no lead.
    Core,
    /// A modifier with no reference ("on my left", "at the back"): truncated words and "my" too.
    Unreferenced,
}

/// A noun phrase with the spans of its words, for error messages.
#[derive(Clone)]
pub(super) struct Phrased {
    pub(super) phrase: NounPhrase,
    pub(super) word_spans: Vec<Span>,
    /// Whether it began with a determiner or number.
    pub(super) determined: bool,
}

/// "the red and the blue cube", "the red, green and blue cubes": a part that is only a colour
/// word (by WordNet) takes the noun of the next part that has one, and its number.
fn share_nouns(parts: &mut [Phrased]) {
    let is_colour = |w: &str| {
        let words = crate::wordnet::wordnet();
        words.colours.contains_key(w) || words.colours.values().flatten().any(|c| c == w)
    };
    for i in 0..parts.len() {
        let part = &parts[i].phrase;
        let bare_colour = part.color.is_none()
            && part.relations.is_empty()
            && part.parts.is_empty()
            && part.category.as_deref().is_some_and(&is_colour);
        if !bare_colour {
            continue;
        }
        let shared = parts[i + 1..]
            .iter()
            .find(|p| p.phrase.parts.is_empty() && p.phrase.category.as_deref().is_some_and(|c| !is_colour(c)));
        let Some(shared) = shared.map(|p| p.phrase.clone()) else {
            continue;
        };
        let part = &mut parts[i].phrase;
        part.color = part.category.take();
        part.category = shared.category;
        part.plural = shared.plural;
        part.quantifier = shared.quantifier;
    }
}

pub(super) struct Parser<'t> {
    pub(super) text: &'t str,
    pub(super) tokens: Vec<Token>,
    pub(super) pos: usize,
    pub(super) words: Words,
    pub(super) predicates: Vec<Predicate>,
    /// The noun phrase read last, for messages about what follows it.
    pub(super) last_phrase: Option<Phrased>,
    /// The second reading of "put the cube in front of the bowl into the box": the relation after
    /// a subject describes it whenever a predicate follows ("the cube that is in front of the
    /// bowl"), not only a predicate with a lead.
    pub(super) modifier_reading: bool,
    /// The object of a clause that only named it ("take the red cube and …"), for the pronoun
    /// of the next clause ("… put it in the bowl").
    pub(super) antecedent: Option<Phrased>,
}

impl<'t> Parser<'t> {
    pub(super) fn instruction(&mut self) -> Result<()> {
        while self.pos < self.tokens.len() {
            self.skip_frames();
            if self.pos == self.tokens.len() || self.rest_is_trailer(self.pos) {
                break;
            }
            self.clause()?;
        }
        Ok(())
    }

    /// One clause: its subject and every predicate on it. Returns at the end of the text or with
    /// the separators before the next clause consumed.
    pub(super) fn clause(&mut self) -> Result<()> {
        let clause_start = self.pos;
        if self.eat_one_of(VERBS).is_some() {
            self.eat_one_of(VERB_PARTICLES);
        }
        self.skip_frames();
        let subject = if let Some(head) = self.shape_head(self.pos) {
            let concept = head.concept;
            self.pos = head.end;
            if self.eat_seq_of(SHAPE_LINKERS).is_none() {
                return Err(self.expected(
                    head.span,
                    &format!(
                        "expected 'out of', 'with' or 'using' and the members after {}",
                        self.quote(head.span)
                    ),
                ));
            }
            let context = format!("after {}", self.quote(self.tokens[self.pos - 1].span));
            let members = self.subjects(&context, self.tokens[self.pos - 1].span)?;
            self.predicates.push(Predicate::Shape {
                concept,
                span: head.span,
                members: members.phrase.clone(),
            });
            members
        } else {
            let (context, context_span) = match self.pos.checked_sub(1).map(|i| self.tokens[i].span) {
                Some(span) => (format!("after {}", self.quote(span)), span),
                None => ("at the start".to_string(), Span::new(0, 0)),
            };
            let subject = self.subjects(&context, context_span)?;
            let comma = self.pos;
            if self.is_punct(",") {
                self.pos += 1;
            }
            if !self.predicate(&subject)? {
                self.pos = comma;
                // "take the red cube and put it in the bowl", "the red cube, put it …".
                if let Some(next_clause) = self.pronoun_clause_at(self.pos) {
                    self.pos = next_clause;
                    self.antecedent = Some(subject);
                    return Ok(());
                }
                return Err(self.leftover(&subject, true, clause_start));
            }
            subject
        };
        loop {
            if self.predicate(&subject)? {
                continue;
            }
            if self.pos == self.tokens.len() {
                return Ok(());
            }
            if self.rest_is_trailer(self.pos) {
                self.pos = self.tokens.len();
                return Ok(());
            }
            let seps_start = self.pos;
            let mut only_punct = true;
            while let Some(t) = self.tokens.get(self.pos) {
                let punct = t.kind == TokenKind::Punct && SEPARATOR_PUNCT.contains(&t.lower.as_str());
                let word = t.kind == TokenKind::Word && SEPARATOR_WORDS.contains(&t.lower.as_str());
                if !punct && !word {
                    break;
                }
                only_punct &= punct;
                self.pos += 1;
            }
            if self.pos == seps_start {
                return Err(self.leftover(self.last_phrase.as_ref().unwrap_or(&subject), false, clause_start));
            }
            let seps = self.tokens[seps_start].span.cover(self.tokens[self.pos - 1].span);
            if self.pos == self.tokens.len() || self.rest_is_trailer(self.pos) {
                if only_punct || self.pos < self.tokens.len() {
                    self.pos = self.tokens.len();
                    return Ok(());
                }
                return Err(parse_error(
                    seps,
                    format!("expected another instruction after {}", self.quote(seps)),
                ));
            }
            if self.shape_at(self.pos).is_none() && self.relation_at(self.pos, RelationMode::Predicate).is_none() {
                return Ok(());
            }
        }
    }

    /// Where the next clause starts when separators and a clause whose object is a pronoun
    /// ("and put it", ", then place them") follow at `pos`.
    pub(super) fn pronoun_clause_at(&self, pos: usize) -> Option<usize> {
        let mut i = pos;
        while self.tokens.get(i).is_some_and(|t| {
            (t.kind == TokenKind::Punct && SEPARATOR_PUNCT.contains(&t.lower.as_str()))
                || (t.kind == TokenKind::Word && SEPARATOR_WORDS.contains(&t.lower.as_str()))
        }) {
            i += 1;
        }
        let next_clause = i;
        if i == pos || next_clause == self.tokens.len() {
            return None;
        }
        if self.tokens.get(i).is_some_and(|t| VERBS.contains(&t.lower.as_str())) {
            i += 1;
            if self
                .tokens
                .get(i)
                .is_some_and(|t| VERB_PARTICLES.contains(&t.lower.as_str()))
            {
                i += 1;
            }
        }
        self.tokens
            .get(i)
            .is_some_and(|t| PRONOUNS.contains(&t.lower.as_str()))
            .then_some(next_clause)
    }

    /// Whether every token from `pos` on is a trailer ("please", "thank you") or punctuation, and
    /// there is at least one word among them.
    pub(super) fn rest_is_trailer(&self, pos: usize) -> bool {
        let rest = &self.tokens[pos.min(self.tokens.len())..];
        rest.iter().any(|t| t.kind == TokenKind::Word)
            && rest
                .iter()
                .all(|t| t.kind == TokenKind::Punct || TRAILERS.contains(&t.lower.as_str()))
    }

    /// A shape or a relation with its reference, on `subject`; false when none starts here.
    pub(super) fn predicate(&mut self, subject: &Phrased) -> Result<bool> {
        if let Some(m) = self.shape_at(self.pos) {
            self.pos = m.end;
            self.predicates.push(Predicate::Shape {
                concept: m.concept,
                span: m.span,
                members: subject.phrase.clone(),
            });
            return Ok(true);
        }
        if let Some(first) = self.relation_at(self.pos, RelationMode::Predicate) {
            self.pos = first.end;
            let mut relations = vec![first];
            // "behind and left of the ring": relations joined by "and" or "," share one reference.
            while let Some(m) = self.joined_relation() {
                self.pos = m.end;
                relations.push(m);
            }
            let last_span = relations.last().map_or(Span::new(0, 0), |m| m.span);
            // "behind, and to the left of, the bowl".
            if relations.len() > 1 && self.is_punct(",") && self.np_start(self.pos + 1) {
                self.pos += 1;
            }
            let reference = self.noun_phrase_after(last_span, false)?;
            for m in relations {
                self.predicates.push(Predicate::Relation {
                    concept: m.concept,
                    span: m.span,
                    subject: subject.phrase.clone(),
                    reference: reference.phrase.clone(),
                });
            }
            return Ok(true);
        }
        Ok(false)
    }

    /// Whether ", " / "and" and a relation follow at `pos` ("behind *and left of* the ring").
    pub(super) fn joined_relation_at(&self, pos: usize) -> bool {
        let mut after = pos;
        while self
            .tokens
            .get(after)
            .is_some_and(|t| t.lower == "," || (t.kind == TokenKind::Word && t.lower == "and"))
        {
            after += 1;
        }
        after > pos && self.relation_at(after, RelationMode::Predicate).is_some()
    }

    /// A relation right after ", " / "and" that follows a relation with no reference yet.
    pub(super) fn joined_relation(&self) -> Option<Match> {
        let mut pos = self.pos;
        while self
            .tokens
            .get(pos)
            .is_some_and(|t| t.lower == "," || (t.kind == TokenKind::Word && t.lower == "and"))
        {
            pos += 1;
        }
        if pos == self.pos {
            return None;
        }
        self.relation_at(pos, RelationMode::Predicate)
    }

    /// One noun phrase or a list of them ("the red cube, the blue cube and the green ring").
    pub(super) fn subjects(&mut self, context: &str, context_span: Span) -> Result<Phrased> {
        let first = self.noun_phrase(context, context_span, true)?;
        let mut parts = vec![first];
        loop {
            let before = self.pos;
            let mut joiner = None;
            while let Some(t) = self.tokens.get(self.pos) {
                if t.lower == "," || (t.kind == TokenKind::Word && t.lower == "and") {
                    joiner = Some(joiner.map_or(t.span, |j: Span| j.cover(t.span)));
                    self.pos += 1;
                } else {
                    break;
                }
            }
            let Some(joiner) = joiner else { break };
            let at_verb = self
                .tokens
                .get(self.pos)
                .is_some_and(|t| VERBS.contains(&t.lower.as_str()));
            let continues_list = self.pos == self.tokens.len()
                || (!at_verb
                    && self.np_start(self.pos)
                    && self.relation_at(self.pos, RelationMode::Predicate).is_none()
                    && self.shape_at(self.pos).is_none()
                    && self.shape_head(self.pos).is_none());
            // "put the red cube and": a list needs its next phrase.
            let joiner_is_and = self.slice(joiner).trim_start_matches(',').trim().ends_with("and");
            if !continues_list || (self.pos == self.tokens.len() && !joiner_is_and) {
                self.pos = before;
                break;
            }
            let context = format!("after {}", self.quote(joiner));
            parts.push(self.noun_phrase(&context, joiner, true)?);
        }
        share_nouns(&mut parts);
        if parts.len() == 1 {
            return Ok(parts.remove(0));
        }
        let span = parts[0].phrase.span.cover(parts[parts.len() - 1].phrase.span);
        let word_spans = parts.iter().flat_map(|p| p.word_spans.clone()).collect();
        let list = Phrased {
            phrase: NounPhrase {
                text: self.slice(span).to_string(),
                span,
                plural: true,
                quantifier: Quantifier::All,
                parts: parts.into_iter().map(|p| p.phrase).collect(),
                ..NounPhrase::default()
            },
            word_spans,
            determined: true,
        };
        self.last_phrase = Some(list.clone());
        Ok(list)
    }

    pub(super) fn noun_phrase_after(&mut self, before: Span, subject: bool) -> Result<Phrased> {
        let context = format!("after '{}'", self.slice(before));
        self.noun_phrase(&context, before, subject)
    }

    /// Whether a noun phrase can start at `pos`.
    pub(super) fn np_start(&self, pos: usize) -> bool {
        DETERMINERS.iter().any(|(d, _, _)| self.match_words(pos, d).is_some())
            || self.number_at(pos).is_some()
            || self.np_word(pos).is_some()
    }

    pub(super) fn number_at(&self, pos: usize) -> Option<usize> {
        let token = self.tokens.get(pos).filter(|t| t.kind == TokenKind::Word)?;
        if let Some(i) = NUMBERS.iter().position(|n| *n == token.lower) {
            return Some(i + 2);
        }
        token.lower.parse::<usize>().ok().filter(|n| (2..=99).contains(n))
    }

    /// A noun phrase, or an error saying one was expected `context` ("after 'left of'"), at the
    /// next token or, at the end of the text, at `context_span`. `subject`: a phrase whose relation
    /// modifier may be followed by a predicate with a lead ("the cube left of the bowl should be …").
    pub(super) fn noun_phrase(&mut self, context: &str, context_span: Span, subject: bool) -> Result<Phrased> {
        let start = self.pos;
        if let Some(t) = self.tokens.get(start)
            && PRONOUNS.contains(&t.lower.as_str())
            && let Some(antecedent) = self.antecedent.take()
        {
            self.pos += 1;
            self.last_phrase = Some(antecedent.clone());
            return Ok(antecedent);
        }
        let mut every = false;
        let mut count = None;
        let mut determiner = None;
        for &(words, all, n) in DETERMINERS {
            if let Some(end) = self.match_words(self.pos, words) {
                determiner = Some(self.tokens[self.pos].span.cover(self.tokens[end - 1].span));
                every = all;
                count = n;
                self.pos = end;
                break;
            }
        }
        if let Some(n) = self.number_at(self.pos) {
            let span = self.tokens[self.pos].span;
            self.pos += 1;
            determiner = Some(determiner.map_or(span, |d| d.cover(span)));
            every = true;
            count = Some(n);
        }
        let mut word_spans: Vec<Span> = Vec::new();
        while let Some(span) = self.np_word(self.pos) {
            // `np_word` has moved nothing; step over the word's tokens.
            while self.pos < self.tokens.len() && self.tokens[self.pos].span.start < span.end {
                self.pos += 1;
            }
            word_spans.push(span);
        }
        let Some((&noun_span, modifiers)) = word_spans.split_last() else {
            let (what, span) = match determiner {
                Some(d) => (format!("a noun after {}", self.quote(d)), d),
                None => (format!("a noun phrase {context}"), context_span),
            };
            return Err(self.expected(span, &format!("expected {what}")));
        };
        let category = self.slice(noun_span).to_lowercase();
        let plural = every || singular(&category) != category || EVERY_NOUNS.contains(&category.as_str());
        let mut size = None;
        let mut colors = Vec::new();
        let mut superlatives = Vec::new();
        let mut others = false;
        for s in modifiers {
            let word = self.slice(*s).to_lowercase();
            if OTHER_WORDS.contains(&word.as_str()) && colors.is_empty() && !others {
                others = true;
                continue;
            }
            // "the leftmost bowl": the relation "left" to the other bowls.
            if let Some(concept) = self.most_relation(&word) {
                superlatives.push(PhraseRelation {
                    concept,
                    span: *s,
                    reference: None,
                });
                continue;
            }
            match SIZE_WORDS.iter().find(|(w, _)| *w == word) {
                Some(&(_, sz)) if size.is_none() => size = Some(sz),
                _ => colors.push(word),
            }
        }
        let mut phrase = NounPhrase {
            text: String::new(),
            span: self.tokens[start].span.cover(noun_span),
            color: (!colors.is_empty()).then(|| colors.join(" ")),
            category: Some(category),
            plural,
            quantifier: if plural { Quantifier::All } else { Quantifier::One },
            count,
            size,
            others,
            relations: superlatives,
            parts: Vec::new(),
        };
        while let Some(relation) = self.phrase_relation(subject)? {
            phrase.span = phrase.span.cover(self.tokens[self.pos - 1].span);
            phrase.relations.push(relation);
        }
        phrase.text = self.slice(phrase.span).to_string();
        let phrased = Phrased {
            phrase,
            word_spans,
            determined: determiner.is_some(),
        };
        self.last_phrase = Some(phrased.clone());
        Ok(phrased)
    }

    /// A relation that narrows the phrase just read, if one starts here.
    pub(super) fn phrase_relation(&mut self, subject: bool) -> Result<Option<PhraseRelation>> {
        let start = self.pos;
        // "the ring that is behind the cylinder", "the bowl that is in front of me".
        if let Some(after_lead) = MODIFIER_LEADS.iter().filter_map(|l| self.match_words(start, l)).max()
            && let Some(m) = self.relation_at(after_lead, RelationMode::Core)
        {
            self.pos = m.end;
            if let Some(person) = self.eat_one_of(PERSON_WORDS) {
                return Ok(Some(self.person_relation(m, person)));
            }
            let reference = self.noun_phrase_after(m.span, false)?;
            return Ok(Some(PhraseRelation {
                concept: m.concept,
                span: m.span,
                reference: Some(Box::new(reference.phrase)),
            }));
        }
        // "the bowl in front of me".
        if let Some(m) = self.relation_at(start, RelationMode::Core)
            && self
                .tokens
                .get(m.end)
                .is_some_and(|t| PERSON_WORDS.contains(&t.lower.as_str()))
        {
            let person = self.tokens[m.end].span;
            self.pos = m.end + 1;
            return Ok(Some(self.person_relation(m, person)));
        }
        // "the cube on my left", "the ring at the back", "the bowl closer to the robot".
        if let Some(m) = self.relation_at(start, RelationMode::Unreferenced)
            && self.is_boundary(m.end)
            && !self.joined_relation_at(m.end)
        {
            self.pos = m.end;
            return Ok(Some(PhraseRelation {
                concept: m.concept,
                span: m.span,
                reference: None,
            }));
        }
        // "the cube left of the bowl should be behind the ring": a relation with its reference
        // that a predicate with a lead follows describes the subject.
        if subject && let Some(m) = self.relation_at(start, RelationMode::Core) {
            let saved_last = self.last_phrase.clone();
            self.pos = m.end;
            if let Ok(reference) = self.noun_phrase_after(m.span, false)
                && (self.led_predicate_at(self.pos)
                    || (self.modifier_reading
                        && (self.relation_at(self.pos, RelationMode::Predicate).is_some()
                            || self.shape_at(self.pos).is_some())))
            {
                return Ok(Some(PhraseRelation {
                    concept: m.concept,
                    span: m.span,
                    reference: Some(Box::new(reference.phrase)),
                }));
            }
            self.pos = start;
            self.last_phrase = saved_last;
        }
        Ok(None)
    }

    /// The concept of a superlative in "-most" of a one-word relation ("leftmost", "right-most",
    /// "frontmost"), if the lexicon has that word.
    pub(super) fn most_relation(&self, word: &str) -> Option<String> {
        let stem = word.strip_suffix("most")?.trim_end_matches('-');
        self.words
            .phrases
            .iter()
            .find(|p| p.kind == ConceptKind::Relation && p.tokens.len() == 1 && p.tokens[0] == stem)
            .map(|p| p.concept.clone())
    }

    pub(super) fn person_relation(&self, m: Match, person: Span) -> PhraseRelation {
        PhraseRelation {
            concept: m.concept,
            span: m.span.cover(person),
            reference: None,
        }
    }

    /// Whether a phrase may end before token `pos`: the end, a separator, a predicate or a trailer.
    pub(super) fn is_boundary(&self, pos: usize) -> bool {
        let Some(t) = self.tokens.get(pos) else {
            return true;
        };
        (t.kind == TokenKind::Punct && SEPARATOR_PUNCT.contains(&t.lower.as_str()))
            || (t.kind == TokenKind::Word && SEPARATOR_WORDS.contains(&t.lower.as_str()))
            || self.relation_at(pos, RelationMode::Predicate).is_some()
            || self.shape_at(pos).is_some()
            || self.rest_is_trailer(pos)
    }

    /// Whether a predicate read with a lead ("should be left of", "is in a circle") starts at `pos`.
    pub(super) fn led_predicate_at(&self, pos: usize) -> bool {
        self.relation_at(pos, RelationMode::Predicate).is_some_and(|m| m.led)
            || self
                .lead_ends(pos)
                .into_iter()
                .filter(|&end| end > pos)
                .any(|end| self.shape_at_core(end).is_some())
    }

    /// The span of the noun-phrase word (a word, or words joined by hyphens) at token `pos`, if
    /// one is there: not a function word and not the start of a relation, shape or separator.
    pub(super) fn np_word(&self, pos: usize) -> Option<Span> {
        let token = self.tokens.get(pos)?;
        // "the left-most bowl": a superlative, even when its stem is a relation word.
        if let (Some(dash), Some(most)) = (self.tokens.get(pos + 1), self.tokens.get(pos + 2))
            && dash.lower == "-"
            && dash.glued
            && most.glued
            && most.lower == "most"
        {
            return Some(token.span.cover(most.span));
        }
        if token.kind != TokenKind::Word
            || FUNCTION_WORDS.contains(&token.lower.as_str())
            || SEPARATOR_WORDS.contains(&token.lower.as_str())
            || self.relation_at(pos, RelationMode::Predicate).is_some()
            || self.relation_at(pos, RelationMode::Unreferenced).is_some()
            || self.shape_at(pos).is_some()
            || self.shape_head(pos).is_some()
            || MODIFIER_LEADS.iter().any(|l| self.match_words(pos, l).is_some())
        {
            return None;
        }
        let mut end = pos + 1;
        while let (Some(dash), Some(next)) = (self.tokens.get(end), self.tokens.get(end + 1)) {
            if dash.lower == "-" && dash.glued && next.glued && next.kind == TokenKind::Word {
                end += 2;
            } else {
                break;
            }
        }
        Some(token.span.cover(self.tokens[end - 1].span))
    }

    /// The error for text that follows `phrase` and is neither a predicate nor a separator. When a
    /// subject ran into a function word ("the cube near the bowl"), its last word was most likely
    /// an unknown relation, and the error names it.
    pub(super) fn leftover(&self, phrase: &Phrased, first_predicate: bool, clause_start: usize) -> Error {
        let expected = if first_predicate {
            format!(
                "expected a relation{} or a shape{}",
                self.words.relation_examples, self.words.shape_examples
            )
        } else {
            format!(
                "expected 'and', ',', 'then', a relation{}, a shape{} or the end of the instruction",
                self.words.relation_examples, self.words.shape_examples
            )
        };
        let next = self.tokens.get(self.pos);
        let is_determiner = |t: &Token| DETERMINERS.iter().any(|(d, _, _)| d[0] == t.lower);
        // "plce the cube left of the bowl": an unknown first word before a determiner is a verb.
        if first_predicate
            && phrase.phrase.span.start == self.tokens[clause_start].span.start
            && !phrase.determined
            && phrase.word_spans.len() == 1
            && next.is_some_and(|t| t.kind == TokenKind::Word && is_determiner(t))
        {
            let unknown = phrase.phrase.span;
            return parse_error(
                unknown,
                format!(
                    "unknown word {}: expected a verb (such as 'put', 'place' or 'move') or a noun phrase",
                    self.quote(unknown)
                ),
            );
        }
        // "the cube should be near the bowl": the unknown word comes after the lead.
        if first_predicate {
            let after_lead = self.lead_ends(self.pos).into_iter().max().unwrap_or(self.pos);
            if after_lead > self.pos
                && let Some(t) = self.tokens.get(after_lead)
                && t.kind == TokenKind::Word
                && !is_determiner(t)
            {
                let mut end = after_lead + 1;
                while self.tokens.get(end).is_some_and(|t| {
                    t.kind == TokenKind::Word && FUNCTION_WORDS.contains(&t.lower.as_str()) && !is_determiner(t)
                }) {
                    end += 1;
                }
                let unknown = t.span.cover(self.tokens[end - 1].span);
                return parse_error(
                    unknown,
                    format!(
                        "unknown word {} after {}: {expected}",
                        self.quote(unknown),
                        self.quote(self.tokens[self.pos].span.cover(self.tokens[after_lead - 1].span))
                    ),
                );
            }
        }
        let into_function_word = first_predicate
            && next.is_some_and(|t| {
                t.kind == TokenKind::Word
                    && FUNCTION_WORDS.contains(&t.lower.as_str())
                    && !SEPARATOR_WORDS.contains(&t.lower.as_str())
            });
        if let (true, [.., before_last, last]) = (into_function_word, phrase.word_spans.as_slice()) {
            let head = phrase.phrase.span.start;
            let mut end = self.pos;
            while self.tokens.get(end).is_some_and(|t| {
                t.kind == TokenKind::Word && FUNCTION_WORDS.contains(&t.lower.as_str()) && !is_determiner(t)
            }) {
                end += 1;
            }
            let unknown = if end > self.pos {
                last.cover(self.tokens[end - 1].span)
            } else {
                *last
            };
            return parse_error(
                unknown,
                format!(
                    "unknown word {} after \"{}\": {expected}",
                    self.quote(unknown),
                    &self.text[head..before_last.end]
                ),
            );
        }
        // "in frnt of the bowl": a bare one-word reference before a function word was most likely
        // an unknown relation.
        if !first_predicate
            && !phrase.determined
            && phrase.word_spans.len() == 1
            && phrase.phrase.parts.is_empty()
            && next.is_some_and(|t| {
                t.kind == TokenKind::Word
                    && FUNCTION_WORDS.contains(&t.lower.as_str())
                    && !is_determiner(t)
                    && !SEPARATOR_WORDS.contains(&t.lower.as_str())
            })
        {
            let mut end = self.pos;
            while self.tokens.get(end).is_some_and(|t| {
                t.kind == TokenKind::Word && FUNCTION_WORDS.contains(&t.lower.as_str()) && !is_determiner(t)
            }) {
                end += 1;
            }
            let unknown = phrase.phrase.span.cover(self.tokens[end - 1].span);
            return parse_error(unknown, format!("unknown word {}: {expected}", self.quote(unknown)));
        }
        let after = self.quote(phrase.phrase.span);
        match next {
            Some(t) => parse_error(
                t.span,
                format!("{expected} after {after}, found {}", self.quote(t.span)),
            ),
            None => parse_error(phrase.phrase.span, format!("{expected} after {after}")),
        }
    }

    /// An error at the next token (or, at the end of the text, at `at_end`): `message`, and what
    /// was found instead.
    pub(super) fn expected(&self, at_end: Span, message: &str) -> Error {
        match self.tokens.get(self.pos) {
            Some(t) => parse_error(t.span, format!("{message}, found {}", self.quote(t.span))),
            None => parse_error(at_end, format!("{message}, found the end of the instruction")),
        }
    }
}
