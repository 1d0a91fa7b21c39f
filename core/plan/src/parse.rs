//! The instruction parser: text → `Program`, by a deterministic grammar over the lexicon.
//!
//! The relation and shape words come only from the `Lexicon` (data, built from the concept
//! library's cards), so a concept taught later is understood with no code change. What is written
//! here is the English around those words: verbs, determiners, conjunctions and generic frames.
//!
//! # Grammar
//!
//! Case-insensitive; tokens are words (letters, digits, apostrophes), `-`, and the punctuation
//! `, ; . ! ? :`. `RELATION` and `SHAPE` are token sequences of lexicon words of that kind.
//!
//! ```text
//! instruction = clause { separator+ clause } [ "." | "!" | "?" | "," ]* ;
//! clause      = { filler } [ verb ] { filler }
//!               ( shape-head linker np | np [ "," ] predicate ) { [ separator+ ] predicate } ;
//! predicate   = shape | relation { ( "," | "and" )+ relation } np ;   (* relations share np *)
//! relation    = [ "so that it is" | "so they are" | "is" | "are" | … ]
//!               [ "to the" | "on the" | "at the" | "to" | "on" ] RELATION
//!               [ "of" | "side of" | "hand side of" | "-hand side of" | "side" ] ;
//! shape       = shape-intro shape-head ;
//! shape-head  = [ "a" | "an" | "the" | "one" ] SHAPE [ "shape" | "formation" | "pattern" ] ;
//! shape-intro = "so that they form" | "so they make" | … | "in the shape of" | "in the form of"
//!             | "into the shape of" | "to form" | "to make" | "forming" | "form" | "into" | "in" | "as" ;
//! linker      = "out of" | "with" | "using" | "from" | "of" ;
//! np          = [ determiner ] [ number ] { modifier } noun ;   (* modifiers are the colour *)
//! number      = "two" | "three" | … | "twelve" ;   (* plural; the count is not checked *)
//! determiner  = "all of the" | "all the" | "all" | "every" | "each" | "both of the" | "both the"
//!             | "both" | "the" | "a" | "an" | "any" ;
//! separator   = "," | ";" | "." | "!" | "?" | "and" | "then" | "also" | "finally" | "afterwards" ;
//! verb        = "put" | "place" | "move" | "set" | "arrange" | "rearrange" | "make" | "position" | … ;
//! filler      = "please" | "first" | "now" ;
//! ```
//!
//! Every alternative takes its longest match: a relation is the longest (prefix, lexicon word,
//! suffix) that matches, so "on the left side of" is one relation and a taught word containing
//! "and" ("diagonally behind and left of") is read before "and" could be a conjunction. After a
//! separator, a relation or shape continues the current subject's list; anything else starts a new
//! clause (its verb may be left out). "in a circle" is a shape because a shape word follows "in";
//! "in the green bowl" is the relation of the word "in", because none does.
//!
//! A noun phrase runs up to the next relation, shape, separator or function word ("the", "of",
//! "to", …): its last word is the noun (`category`, as written, lowercased) and the words before it
//! are the colour ("light blue"), so unknown nouns and colours parse. A plural noun (by the regular
//! English rules) or "all" / "every" / "each" / "both" makes the phrase plural (`Quantifier::All`).
//!
//! # Errors
//! Text that does not fit is refused with `Error::Parse`: the span of what could not be read (or,
//! at the end of the text, of the phrase that needed a continuation) and what was expected there.
//! Nothing is guessed or skipped.

use crate::error::{Error, Result};
use crate::ground::singular;
use crate::lexicon::{ConceptKind, Lexicon};
use crate::program::{NounPhrase, Predicate, Program, Quantifier, Span};

#[cfg(test)]
mod tests;

/// Parses an instruction. Text it cannot read is refused with its byte span and what was expected.
pub fn parse(text: &str, lexicon: &Lexicon) -> Result<Program> {
    let tokens = tokenize(text)?;
    if tokens.iter().all(|t| t.kind == TokenKind::Punct) {
        return Err(Error::Parse {
            span: Span::new(0, text.len()),
            message: "empty instruction".into(),
        });
    }
    let mut parser = Parser {
        text,
        tokens,
        pos: 0,
        words: Words::new(lexicon),
        predicates: Vec::new(),
        last_phrase: None,
    };
    parser.instruction()?;
    Ok(Program {
        predicates: parser.predicates,
    })
}

// ---------------------------------------------------------------------------------------------
// The English around the lexicon's words. None of these names a concept.

const VERBS: &[&str] = &[
    "put",
    "place",
    "move",
    "set",
    "arrange",
    "rearrange",
    "make",
    "position",
    "reposition",
    "push",
    "pack",
    "form",
    "use",
    "create",
    "build",
    "lay",
    "shift",
    "slide",
    "drag",
    "bring",
    "align",
    "organize",
    "organise",
    "gather",
    "stack",
    "drop",
];
const FILLERS: &[&str] = &["please", "first", "now"];
const SEPARATOR_WORDS: &[&str] = &["and", "then", "also", "finally", "afterwards"];
const SEPARATOR_PUNCT: &[&str] = &[",", ";", ".", "!", "?"];
/// Determiners, longest first; the flag says whether the determiner means "every match".
const DETERMINERS: &[(&[&str], bool)] = &[
    (&["all", "of", "the"], true),
    (&["all", "the"], true),
    (&["all"], true),
    (&["every"], true),
    (&["each"], true),
    (&["both", "of", "the"], true),
    (&["both", "the"], true),
    (&["both"], true),
    (&["the"], false),
    (&["a"], false),
    (&["an"], false),
    (&["any"], false),
];
/// Number words: "the three cubes" means every matching cube (the count is not checked).
const NUMBERS: &[&str] = &[
    "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten", "eleven", "twelve",
];
/// Function words: never part of a noun phrase.
const FUNCTION_WORDS: &[&str] = &[
    "the", "a", "an", "all", "every", "each", "both", "any", "of", "to", "at", "with", "from", "by", "for", "than",
    "as", "using", "out", "in", "into", "on", "onto", "and", "then", "is", "are", "that", "which", "it", "them", "so",
    "please",
];
/// What may come before a relation's frame: "put the cube so that it is left of the bowl", "the cube
/// is left of the bowl". Not "that is" / "which is": "the bowl that is left of the ring" describes
/// the bowl, which a program cannot say, so it is refused rather than misread.
const RELATION_LEADS: &[&[&str]] = &[
    &[],
    &["so", "that", "it", "is"],
    &["so", "it", "is"],
    &["such", "that", "it", "is"],
    &["so", "that", "they", "are"],
    &["so", "they", "are"],
    &["such", "that", "they", "are"],
    &["is"],
    &["are"],
];
const RELATION_PREFIXES: &[&[&str]] = &[&[], &["to", "the"], &["on", "the"], &["at", "the"], &["to"], &["on"]];
const RELATION_SUFFIXES: &[&[&str]] = &[
    &[],
    &["of"],
    &["side", "of"],
    &["hand", "side", "of"],
    &["-", "hand", "side", "of"],
    &["side"],
];
const SHAPE_INTROS: &[&[&str]] = &[
    &["so", "that", "they", "form"],
    &["so", "they", "form"],
    &["so", "that", "they", "make"],
    &["so", "they", "make"],
    &["in", "the", "shape", "of"],
    &["in", "the", "form", "of"],
    &["into", "the", "shape", "of"],
    &["to", "form"],
    &["to", "make"],
    &["forming"],
    &["form"],
    &["into"],
    &["in"],
    &["as"],
];
const SHAPE_ARTICLES: &[&[&str]] = &[&[], &["a"], &["an"], &["the"], &["one"]];
const SHAPE_NOUNS: &[&[&str]] = &[&[], &["shape"], &["formation"], &["pattern"]];
const SHAPE_LINKERS: &[&[&str]] = &[&["out", "of"], &["with"], &["using"], &["from"], &["of"]];

// ---------------------------------------------------------------------------------------------
// Tokens.

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum TokenKind {
    Word,
    /// One of `, ; . ! ? : -`.
    Punct,
}

#[derive(Debug, Clone)]
struct Token {
    /// Lowercased text.
    lower: String,
    span: Span,
    kind: TokenKind,
    /// No white space between this token and the one before.
    glued: bool,
}

fn is_word_char(c: char) -> bool {
    c.is_alphanumeric() || c == '\'' || c == '’'
}

fn tokenize(text: &str) -> Result<Vec<Token>> {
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
            return Err(Error::Parse {
                span: Span::new(start, end),
                message: format!("unexpected character {c:?}: an instruction is words, commas, semicolons and periods"),
            });
        };
        tokens.push(Token {
            lower: text[start..end].to_lowercase(),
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

struct Phrase {
    tokens: Vec<String>,
    concept: String,
    kind: ConceptKind,
}

struct Words {
    phrases: Vec<Phrase>,
    /// " (such as 'left' or 'behind')", from the lexicon, for messages.
    relation_examples: String,
    shape_examples: String,
}

impl Words {
    fn new(lexicon: &Lexicon) -> Self {
        let mut phrases = Vec::new();
        for entry in lexicon.entries() {
            for word in &entry.words {
                // A word the tokenizer cannot read could never match; it is left out.
                if let Ok(tokens) = tokenize(word)
                    && !tokens.is_empty()
                {
                    phrases.push(Phrase {
                        tokens: tokens.into_iter().map(|t| t.lower).collect(),
                        concept: entry.concept.clone(),
                        kind: entry.kind,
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

// ---------------------------------------------------------------------------------------------
// The parser.

/// A match of some construct: the concept it names, its end (token index) and byte span.
struct Match {
    concept: String,
    end: usize,
    span: Span,
}

/// A noun phrase with the spans of its words, for error messages.
#[derive(Clone)]
struct Phrased {
    phrase: NounPhrase,
    word_spans: Vec<Span>,
}

struct Parser<'t> {
    text: &'t str,
    tokens: Vec<Token>,
    pos: usize,
    words: Words,
    predicates: Vec<Predicate>,
    /// The noun phrase read last, for messages about what follows it.
    last_phrase: Option<Phrased>,
}

impl<'t> Parser<'t> {
    fn instruction(&mut self) -> Result<()> {
        while self.pos < self.tokens.len() {
            self.clause()?;
        }
        Ok(())
    }

    /// One clause: its subject and every predicate on it. Returns at the end of the text or with
    /// the separators before the next clause consumed.
    fn clause(&mut self) -> Result<()> {
        self.skip_fillers();
        self.eat_one_of(VERBS);
        self.skip_fillers();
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
            let members = self.noun_phrase_after(head.span)?;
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
            let subject = self.noun_phrase(&context, context_span)?;
            let comma = self.pos;
            if self.is_punct(",") {
                self.pos += 1;
            }
            if !self.predicate(&subject)? {
                self.pos = comma;
                return Err(self.leftover(&subject, true));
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
                return Err(self.leftover(self.last_phrase.as_ref().unwrap_or(&subject), false));
            }
            let seps = self.tokens[seps_start].span.cover(self.tokens[self.pos - 1].span);
            if self.pos == self.tokens.len() {
                if only_punct {
                    return Ok(());
                }
                return Err(Error::Parse {
                    span: seps,
                    message: format!("expected another instruction after {}", self.quote(seps)),
                });
            }
            if self.shape_at(self.pos).is_none() && self.relation_at(self.pos).is_none() {
                return Ok(());
            }
        }
    }

    /// A shape or a relation with its reference, on `subject`; false when none starts here.
    fn predicate(&mut self, subject: &Phrased) -> Result<bool> {
        if let Some(m) = self.shape_at(self.pos) {
            self.pos = m.end;
            self.predicates.push(Predicate::Shape {
                concept: m.concept,
                span: m.span,
                members: subject.phrase.clone(),
            });
            return Ok(true);
        }
        if let Some(first) = self.relation_at(self.pos) {
            self.pos = first.end;
            let mut relations = vec![first];
            // "behind and left of the ring": relations joined by "and" or "," share one reference.
            while let Some(m) = self.joined_relation() {
                self.pos = m.end;
                relations.push(m);
            }
            let last_span = relations.last().map_or(Span::new(0, 0), |m| m.span);
            let reference = self.noun_phrase_after(last_span)?;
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

    /// A relation right after ", " / "and" that follows a relation with no reference yet.
    fn joined_relation(&self) -> Option<Match> {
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
        self.relation_at(pos)
    }

    fn noun_phrase_after(&mut self, before: Span) -> Result<Phrased> {
        let context = format!("after '{}'", self.slice(before));
        self.noun_phrase(&context, before)
    }

    /// A noun phrase, or an error saying one was expected `context` ("after 'left of'"), at the
    /// next token or, at the end of the text, at `context_span`.
    fn noun_phrase(&mut self, context: &str, context_span: Span) -> Result<Phrased> {
        let start = self.pos;
        let mut every = false;
        let mut determiner = None;
        for &(words, all) in DETERMINERS {
            if let Some(end) = self.match_words(self.pos, words) {
                determiner = Some(self.tokens[self.pos].span.cover(self.tokens[end - 1].span));
                every = all;
                self.pos = end;
                break;
            }
        }
        if let Some(number) = self.eat_one_of(NUMBERS) {
            determiner = Some(determiner.map_or(number, |d| d.cover(number)));
            every = true;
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
        let span = self.tokens[start].span.cover(noun_span);
        let category = self.slice(noun_span).to_lowercase();
        let plural = every || singular(&category) != category;
        let color = (!modifiers.is_empty()).then(|| {
            modifiers
                .iter()
                .map(|s| self.slice(*s).to_lowercase())
                .collect::<Vec<_>>()
                .join(" ")
        });
        let phrased = Phrased {
            phrase: NounPhrase {
                text: self.slice(span).to_string(),
                span,
                color,
                category: Some(category),
                plural,
                quantifier: if plural { Quantifier::All } else { Quantifier::One },
            },
            word_spans,
        };
        self.last_phrase = Some(phrased.clone());
        Ok(phrased)
    }

    /// The span of the noun-phrase word (a word, or words joined by hyphens) at token `pos`, if
    /// one is there: not a function word and not the start of a relation, shape or separator.
    fn np_word(&self, pos: usize) -> Option<Span> {
        let token = self.tokens.get(pos)?;
        if token.kind != TokenKind::Word
            || FUNCTION_WORDS.contains(&token.lower.as_str())
            || SEPARATOR_WORDS.contains(&token.lower.as_str())
            || self.relation_at(pos).is_some()
            || self.shape_at(pos).is_some()
            || self.shape_head(pos).is_some()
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
    fn leftover(&self, phrase: &Phrased, first_predicate: bool) -> Error {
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
                t.kind == TokenKind::Word
                    && FUNCTION_WORDS.contains(&t.lower.as_str())
                    && !DETERMINERS.iter().any(|(d, _)| d[0] == t.lower)
            }) {
                end += 1;
            }
            let unknown = if end > self.pos {
                last.cover(self.tokens[end - 1].span)
            } else {
                *last
            };
            return Error::Parse {
                span: unknown,
                message: format!(
                    "unknown word {} after \"{}\": {expected}",
                    self.quote(unknown),
                    &self.text[head..before_last.end]
                ),
            };
        }
        let after = self.quote(phrase.phrase.span);
        match next {
            Some(t) => Error::Parse {
                span: t.span,
                message: format!("{expected} after {after}, found {}", self.quote(t.span)),
            },
            None => Error::Parse {
                span: phrase.phrase.span,
                message: format!("{expected} after {after}"),
            },
        }
    }

    /// An error at the next token (or, at the end of the text, at `at_end`): `message`, and what
    /// was found instead.
    fn expected(&self, at_end: Span, message: &str) -> Error {
        match self.tokens.get(self.pos) {
            Some(t) => Error::Parse {
                span: t.span,
                message: format!("{message}, found {}", self.quote(t.span)),
            },
            None => Error::Parse {
                span: at_end,
                message: format!("{message}, found the end of the instruction"),
            },
        }
    }

    // -----------------------------------------------------------------------------------------
    // Matching.

    /// The longest relation (prefix, lexicon word, suffix) starting at token `pos`.
    fn relation_at(&self, pos: usize) -> Option<Match> {
        let mut best: Option<(usize, usize, &Phrase)> = None;
        let after_leads = RELATION_LEADS.iter().filter_map(|lead| self.match_words(pos, lead));
        let after_prefixes: Vec<usize> = after_leads
            .flat_map(|after_lead| {
                RELATION_PREFIXES
                    .iter()
                    .filter_map(move |prefix| self.match_words(after_lead, prefix))
            })
            .collect();
        for phrase in self.words.phrases.iter().filter(|p| p.kind == ConceptKind::Relation) {
            for &after_prefix in &after_prefixes {
                let Some(after_word) = self.match_words(after_prefix, &phrase.tokens) else {
                    continue;
                };
                for suffix in RELATION_SUFFIXES {
                    let Some(end) = self.match_words(after_word, suffix) else {
                        continue;
                    };
                    // Longest in all; then the longest lexicon word; then the lexicon's order.
                    let better = match best {
                        None => true,
                        Some((best_end, best_word, _)) => {
                            end > best_end || (end == best_end && phrase.tokens.len() > best_word)
                        }
                    };
                    if better {
                        best = Some((end, phrase.tokens.len(), phrase));
                    }
                }
            }
        }
        best.map(|(end, _, phrase)| self.matched(pos, end, &phrase.concept))
    }

    /// A shape predicate ("in a circle", "to form a line") starting at token `pos`.
    fn shape_at(&self, pos: usize) -> Option<Match> {
        SHAPE_INTROS
            .iter()
            .filter_map(|intro| self.match_words(pos, intro))
            .filter_map(|after_intro| self.shape_head(after_intro))
            .max_by_key(|m| m.end)
            .map(|m| Match {
                span: self.tokens[pos].span.cover(m.span),
                ..m
            })
    }

    /// A shape word with its optional article and noun ("a circle", "a line formation") at `pos`.
    fn shape_head(&self, pos: usize) -> Option<Match> {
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

    fn matched(&self, pos: usize, end: usize, concept: &str) -> Match {
        Match {
            concept: concept.to_string(),
            end,
            span: self.tokens[pos].span.cover(self.tokens[end - 1].span),
        }
    }

    /// The token index after `words` when they are the tokens at `pos`.
    fn match_words<S: AsRef<str>>(&self, pos: usize, words: &[S]) -> Option<usize> {
        let tokens = self.tokens.get(pos..pos + words.len())?;
        tokens
            .iter()
            .zip(words)
            .all(|(t, w)| t.lower == w.as_ref())
            .then_some(pos + words.len())
    }

    fn eat_seq_of(&mut self, seqs: &[&[&str]]) -> Option<Span> {
        let end = seqs.iter().find_map(|seq| self.match_words(self.pos, seq))?;
        let span = self.tokens[self.pos].span.cover(self.tokens[end - 1].span);
        self.pos = end;
        Some(span)
    }

    fn eat_one_of(&mut self, words: &[&str]) -> Option<Span> {
        let token = self
            .tokens
            .get(self.pos)
            .filter(|t| t.kind == TokenKind::Word && words.contains(&t.lower.as_str()))?;
        let span = token.span;
        self.pos += 1;
        Some(span)
    }

    fn skip_fillers(&mut self) {
        while self.eat_one_of(FILLERS).is_some() {}
    }

    fn is_punct(&self, p: &str) -> bool {
        self.tokens
            .get(self.pos)
            .is_some_and(|t| t.kind == TokenKind::Punct && t.lower == p)
    }

    fn slice(&self, span: Span) -> &'t str {
        &self.text[span.start..span.end]
    }

    /// The text of `span` in double quotes.
    fn quote(&self, span: Span) -> String {
        format!("\"{}\"", self.slice(span))
    }
}
