//! The instruction parser: text → `Program`, by a deterministic grammar over the lexicon.
//!
//! The relation and shape words come only from the `Lexicon` (data, built from the concept
//! library's cards), so a concept taught later is understood with no code change. What is written
//! here is the English around those words: framing and politeness, verbs, determiners, numbers,
//! size words, conjunctions and generic frames. No phrase here names a concept.
//!
//! # Grammar
//!
//! Case-insensitive; tokens are words (letters, digits, apostrophes), `-`, and the punctuation
//! `, ; . ! ? :`. `RELATION` and `SHAPE` are token sequences of lexicon words of that kind.
//!
//! ```text
//! instruction = clause { separator+ clause } [ trailer ] ;
//! clause      = { frame } [ verb [ "up" | "out" ] ] { frame }
//!               ( shape-head linker subjects | subjects [ "," ] predicate ) { [ separator+ ] predicate } ;
//! subjects    = np { ( "," | "and" | ", and" ) np } ;          (* a list names all their objects *)
//! predicate   = lead ( shape | relation { ( "," | "and" )+ relation } np ) ;  (* relations share np *)
//! lead        = [ modal ] [ participle ] [ adverb ] ;     (* "should be", "so that it is", "arranged" *)
//! relation    = [ "to the" | "on the" | "at the" | "to" | "on" ] RELATION
//!               [ "of" | "side of" | "hand side of" | "-hand side of" | "side" ] ;
//! shape       = shape-intro shape-head ;
//! shape-head  = [ "a" | "an" | "the" | "one" ] SHAPE [ "shape" | "formation" | "pattern" | … ] ;
//! shape-intro = "so that they form" | … | "in the shape of" | "to form" | "form" | "into" | "in"
//!             | "around in" | "along" | "on" | "as" ;
//! linker      = "out of" | "with" | "using" | "from" | "of" | "up" ;     (* "line up the cubes" *)
//! np          = [ determiner ] [ number ] { size | colour } noun { modifier } ;
//! modifier    = ( "that is" | "which is" | "that are" | … ) relation np   (* "the ring that is behind the cube" *)
//!             | relation ( "me" | "us" )                                (* "the bowl in front of me" *)
//!             | [ "on my" | "to my" ] RELATION-without-"of"/"than"      (* "the cube on my left", "the cube at the back" *)
//!             | relation np   (only when a predicate with a lead follows: "the cube left of the bowl should be …") ;
//! number      = "two" | … | "twelve" | "2" | … ;       (* the count must match the scene *)
//! determiner  = "all of the" | "all the" | "all" | "every" | "each of the" | "each" | "both of the"
//!             | "both" | "the" | "a" | "an" | "any" | "these" | "those" | "this" ;
//! separator   = "," | ";" | "." | "!" | "?" | ":" | "and" | "then" | "also" | "finally" | "plus" | … ;
//! frame       = "please" | "could you" | "can you" | "would you mind" | "i want you to" | "i'd like"
//!             | "make sure" | "now" | "next" | "first" | "finally" | "after that" | "," | … ;
//! trailer     = { "please" | "thanks" | "thank you" | punctuation } ;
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
//! "to", …): its last word is the noun (`category`, as written, lowercased), size words before it
//! ("big", "smallest") are its `size` and the other words before it are the colour ("light
//! blue"), so unknown nouns and colours parse. A plural noun (by the regular English rules), a
//! number or "all" / "every" / "each" / "both" makes the phrase plural (`Quantifier::All`).
//!
//! # Errors
//! Text that does not fit is refused with `Error::Parse`: the span of what could not be read (or,
//! at the end of the text, of the phrase that needed a continuation), what was expected there,
//! and "did you mean" replacements for the span: the nearest lexicon phrases (taught words
//! included) and verbs by edit distance. Nothing is guessed or skipped.

use crate::error::{Error, Result};
use crate::ground::singular;
use crate::lexicon::{ConceptKind, Lexicon};
use crate::program::{NounPhrase, PhraseRelation, Predicate, Program, Quantifier, SizeWord, Span};

#[cfg(test)]
mod tests;

/// Parses an instruction. Text it cannot read is refused with its byte span, what was expected
/// and, when a known phrase is near the text at the span, suggestions.
pub fn parse(text: &str, lexicon: &Lexicon) -> Result<Program> {
    parse_words(text, lexicon).map_err(|err| with_suggestions(err, text, lexicon))
}

fn parse_words(text: &str, lexicon: &Lexicon) -> Result<Program> {
    let tokens = tokenize(text)?;
    if tokens.iter().all(|t| t.kind == TokenKind::Punct) {
        return Err(parse_error(Span::new(0, text.len()), "empty instruction"));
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
    if parser.predicates.is_empty() {
        return Err(parse_error(
            Span::new(0, text.len()),
            "the instruction asks for nothing: expected something such as 'put the red cube left of the blue bowl'",
        ));
    }
    Ok(Program {
        predicates: parser.predicates,
    })
}

fn parse_error(span: Span, message: impl Into<String>) -> Error {
    Error::Parse {
        span,
        message: message.into(),
        suggestions: Vec::new(),
    }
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
    "get",
    "align",
    "organize",
    "organise",
    "gather",
    "group",
    "cluster",
    "collect",
    "stack",
    "drop",
    "relocate",
    "transfer",
    "carry",
    "take",
    "have",
    "leave",
    "keep",
    "order",
    "sort",
    "spread",
    "nudge",
    "shove",
    "putting",
    "placing",
    "moving",
    "setting",
    "arranging",
    "positioning",
    "pushing",
    "sliding",
    "bringing",
    "getting",
    "making",
    "forming",
    "gathering",
    "grouping",
];
/// Particles after a verb: "set up the cubes in a row", "lay out the cylinders in a circle".
const VERB_PARTICLES: &[&str] = &["up", "out"];
/// Framing around a request, skipped at the start of a clause (longest first where they share a start).
const FRAMES: &[&[&str]] = &[
    &["could", "you", "please"],
    &["can", "you", "please"],
    &["would", "you", "please"],
    &["will", "you", "please"],
    &["would", "you", "mind"],
    &["could", "you"],
    &["can", "you"],
    &["would", "you"],
    &["will", "you"],
    &["i", "want", "you", "to"],
    &["i", "would", "like", "you", "to"],
    &["i'd", "like", "you", "to"],
    &["i", "need", "you", "to"],
    &["i", "want", "to"],
    &["i", "would", "like", "to"],
    &["i'd", "like", "to"],
    &["i", "need", "to"],
    &["i", "want"],
    &["i", "would", "like"],
    &["i'd", "like"],
    &["i", "need"],
    &["i", "wish"],
    &["make", "sure", "that"],
    &["make", "sure"],
    &["ensure", "that"],
    &["ensure"],
    &["see", "to", "it", "that"],
    &["go", "ahead", "and"],
    &["try", "to"],
    &["let's"],
    &["let", "us"],
    &["after", "that"],
    &["after", "this"],
    &["and", "then"],
    &["please"],
    &["kindly"],
    &["now"],
    &["next"],
    &["first"],
    &["firstly"],
    &["second"],
    &["secondly"],
    &["then"],
    &["finally"],
    &["lastly"],
    &["also"],
    &["afterwards"],
    &["ok"],
    &["okay"],
    &["hey"],
    &["hi"],
    &["hello"],
    &["just"],
    &["and"],
];
/// Words that may end an instruction after its last predicate.
const TRAILERS: &[&str] = &["please", "thanks", "thank", "you", "now", "too", "for", "me"];
const SEPARATOR_WORDS: &[&str] = &["and", "then", "also", "finally", "afterwards", "lastly", "plus"];
const SEPARATOR_PUNCT: &[&str] = &[",", ";", ".", "!", "?", ":"];
/// Determiners, longest first: the words, whether the determiner means "every match", and the
/// count it says.
const DETERMINERS: &[(&[&str], bool, Option<usize>)] = &[
    (&["all", "of", "the"], true, None),
    (&["all", "the"], true, None),
    (&["all"], true, None),
    (&["every", "one", "of", "the"], true, None),
    (&["every", "single"], true, None),
    (&["every"], true, None),
    (&["each", "of", "the"], true, None),
    (&["each"], true, None),
    (&["both", "of", "the"], true, Some(2)),
    (&["both", "the"], true, Some(2)),
    (&["both"], true, Some(2)),
    (&["these"], true, None),
    (&["those"], true, None),
    (&["this"], false, None),
    (&["the"], false, None),
    (&["a"], false, None),
    (&["an"], false, None),
    (&["any"], false, None),
];
/// Number words: "the three cubes" means every matching cube, and there must be three.
const NUMBERS: &[&str] = &[
    "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten", "eleven", "twelve",
];
/// Size words: the largest or smallest footprint among the objects the rest of the phrase matches.
const SIZE_WORDS: &[(&str, SizeWord)] = &[
    ("big", SizeWord::Largest),
    ("bigger", SizeWord::Largest),
    ("biggest", SizeWord::Largest),
    ("large", SizeWord::Largest),
    ("larger", SizeWord::Largest),
    ("largest", SizeWord::Largest),
    ("huge", SizeWord::Largest),
    ("small", SizeWord::Smallest),
    ("smaller", SizeWord::Smallest),
    ("smallest", SizeWord::Smallest),
    ("little", SizeWord::Smallest),
    ("tiny", SizeWord::Smallest),
    ("tiniest", SizeWord::Smallest),
];
/// The person giving the instruction, as a reference: "the bowl in front of me".
const PERSON_WORDS: &[&str] = &["me", "us", "myself"];
/// Function words: never part of a noun phrase.
const FUNCTION_WORDS: &[&str] = &[
    "the",
    "a",
    "an",
    "all",
    "every",
    "each",
    "both",
    "any",
    "these",
    "those",
    "this",
    "of",
    "to",
    "at",
    "with",
    "from",
    "by",
    "for",
    "than",
    "as",
    "using",
    "out",
    "in",
    "into",
    "on",
    "onto",
    "and",
    "then",
    "is",
    "are",
    "be",
    "that",
    "which",
    "it",
    "them",
    "they",
    "so",
    "please",
    "should",
    "must",
    "needs",
    "need",
    "has",
    "have",
    "will",
    "would",
    "ought",
    "was",
    "were",
    "me",
    "us",
    "my",
    "placed",
    "positioned",
    "arranged",
    "located",
    "sitting",
    "goes",
    "go",
    "up",
    "thanks",
    "thank",
    "you",
    "too",
    "belongs",
    "belong",
    "now",
    "that's",
    "it's",
    "they're",
];
/// Modals and copulas before a predicate: "the cube should be left of the bowl", "put the cube so
/// that it is left of the bowl", "I want the cylinders to form a circle".
const LEAD_MODALS: &[&[&str]] = &[
    &[],
    &["so", "that", "it", "is"],
    &["so", "it", "is"],
    &["so", "that", "it's"],
    &["so", "it's"],
    &["such", "that", "it", "is"],
    &["so", "that", "they", "are"],
    &["so", "they", "are"],
    &["so", "that", "they're"],
    &["so", "they're"],
    &["such", "that", "they", "are"],
    &["so", "that", "they"],
    &["so", "they"],
    &["is"],
    &["are"],
    &["was"],
    &["were"],
    &["should", "be"],
    &["must", "be"],
    &["needs", "to", "be"],
    &["need", "to", "be"],
    &["has", "to", "be"],
    &["have", "to", "be"],
    &["ought", "to", "be"],
    &["will", "be"],
    &["would", "be"],
    &["to", "be"],
    &["be"],
    &["should", "go"],
    &["must", "go"],
    &["to", "go"],
    &["goes"],
    &["go"],
    &["should", "end", "up"],
    &["to", "end", "up"],
    &["end", "up"],
    &["ends", "up"],
    &["should", "sit"],
    &["to", "sit"],
    &["sits"],
    &["belongs"],
    &["belong"],
    &["should"],
    &["must"],
    &["to"],
];
/// Participles after a modal or alone: "I want the cylinders arranged as a circle".
const LEAD_PARTICIPLES: &[&[&str]] = &[
    &[],
    &["placed"],
    &["put"],
    &["set"],
    &["positioned"],
    &["moved"],
    &["arranged"],
    &["located"],
    &["sitting"],
    &["standing"],
    &["lying"],
    &["lined", "up"],
    &["grouped"],
    &["gathered"],
    &["organized"],
    &["organised"],
    &["laid", "out"],
    &["spread", "out"],
];
const LEAD_ADVERBS: &[&[&str]] = &[
    &[],
    &["directly"],
    &["just"],
    &["somewhere"],
    &["anywhere"],
    &["exactly"],
];
const RELATION_PREFIXES: &[&[&str]] = &[&[], &["to", "the"], &["on", "the"], &["at", "the"], &["to"], &["on"]];
/// Prefixes of a relation to the person: "the cube on my left".
const PERSON_PREFIXES: &[&[&str]] = &[&["on", "my"], &["to", "my"], &["at", "my"]];
const RELATION_SUFFIXES: &[&[&str]] = &[
    &[],
    &["of"],
    &["side", "of"],
    &["hand", "side", "of"],
    &["-", "hand", "side", "of"],
    &["side"],
];
/// Suffixes of a relation with no reference: "the cube on the left side".
const UNREFERENCED_SUFFIXES: &[&[&str]] = &[&[], &["side"]];
/// What turns a relation into a noun phrase's modifier: "the ring that is behind the cylinder".
const MODIFIER_LEADS: &[&[&str]] = &[
    &["that", "is"],
    &["which", "is"],
    &["that's"],
    &["that", "are"],
    &["which", "are"],
    &["that", "sits"],
    &["which", "sits"],
    &["that", "sit"],
    &["that", "stands"],
    &["that", "lies"],
    &["that", "is", "placed"],
    &["which", "is", "placed"],
];
const SHAPE_INTROS: &[&[&str]] = &[
    &["so", "that", "they", "form"],
    &["so", "they", "form"],
    &["so", "that", "they", "make"],
    &["so", "they", "make"],
    &["in", "the", "shape", "of"],
    &["in", "the", "form", "of"],
    &["into", "the", "shape", "of"],
    &["into", "the", "form", "of"],
    &["to", "form"],
    &["to", "make"],
    &["forming"],
    &["form"],
    &["around", "in"],
    &["round", "in"],
    &["into"],
    &["in"],
    &["along"],
    &["on"],
    &["as"],
];
const SHAPE_ARTICLES: &[&[&str]] = &[&[], &["a"], &["an"], &["the"], &["one"], &["a", "nice"], &["a", "neat"]];
const SHAPE_NOUNS: &[&[&str]] = &[
    &[],
    &["shape"],
    &["formation"],
    &["pattern"],
    &["arrangement"],
    &["layout"],
    &["configuration"],
];
const SHAPE_LINKERS: &[&[&str]] = &[&["out", "of"], &["with"], &["using"], &["from"], &["of"], &["up"]];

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

struct Phrase {
    tokens: Vec<String>,
    concept: String,
    kind: ConceptKind,
    /// A relation word without its last "of" / "than", read only as a modifier with no reference
    /// ("the cube at the back", "the bowl closer to the robot": than the other bowls).
    truncated: bool,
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

// ---------------------------------------------------------------------------------------------
// The parser.

/// A match of some construct: the concept it names, its end (token index) and byte span.
struct Match {
    concept: String,
    end: usize,
    span: Span,
    /// For a relation: whether it was read with a lead ("should be left of").
    led: bool,
}

/// How a relation is read.
#[derive(Clone, Copy, PartialEq, Eq)]
enum RelationMode {
    /// A predicate: leads allowed, whole lexicon words.
    Predicate,
    /// Right after a modifier lead ("that is"): whole words, no lead.
    Core,
    /// A modifier with no reference ("on my left", "at the back"): truncated words and "my" too.
    Unreferenced,
}

/// A noun phrase with the spans of its words, for error messages.
#[derive(Clone)]
struct Phrased {
    phrase: NounPhrase,
    word_spans: Vec<Span>,
    /// Whether it began with a determiner or number.
    determined: bool,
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
    fn clause(&mut self) -> Result<()> {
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

    /// Whether every token from `pos` on is a trailer ("please", "thank you") or punctuation, and
    /// there is at least one word among them.
    fn rest_is_trailer(&self, pos: usize) -> bool {
        let rest = &self.tokens[pos.min(self.tokens.len())..];
        rest.iter().any(|t| t.kind == TokenKind::Word)
            && rest
                .iter()
                .all(|t| t.kind == TokenKind::Punct || TRAILERS.contains(&t.lower.as_str()))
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
    fn joined_relation_at(&self, pos: usize) -> bool {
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
        self.relation_at(pos, RelationMode::Predicate)
    }

    /// One noun phrase or a list of them ("the red cube, the blue cube and the green ring").
    fn subjects(&mut self, context: &str, context_span: Span) -> Result<Phrased> {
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

    fn noun_phrase_after(&mut self, before: Span, subject: bool) -> Result<Phrased> {
        let context = format!("after '{}'", self.slice(before));
        self.noun_phrase(&context, before, subject)
    }

    /// Whether a noun phrase can start at `pos`.
    fn np_start(&self, pos: usize) -> bool {
        DETERMINERS.iter().any(|(d, _, _)| self.match_words(pos, d).is_some())
            || self.number_at(pos).is_some()
            || self.np_word(pos).is_some()
    }

    fn number_at(&self, pos: usize) -> Option<usize> {
        let token = self.tokens.get(pos).filter(|t| t.kind == TokenKind::Word)?;
        if let Some(i) = NUMBERS.iter().position(|n| *n == token.lower) {
            return Some(i + 2);
        }
        token.lower.parse::<usize>().ok().filter(|n| (2..=99).contains(n))
    }

    /// A noun phrase, or an error saying one was expected `context` ("after 'left of'"), at the
    /// next token or, at the end of the text, at `context_span`. `subject`: a phrase whose relation
    /// modifier may be followed by a predicate with a lead ("the cube left of the bowl should be …").
    fn noun_phrase(&mut self, context: &str, context_span: Span, subject: bool) -> Result<Phrased> {
        let start = self.pos;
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
        let plural = every || singular(&category) != category;
        let mut size = None;
        let mut colors = Vec::new();
        for s in modifiers {
            let word = self.slice(*s).to_lowercase();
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
            relations: Vec::new(),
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
    fn phrase_relation(&mut self, subject: bool) -> Result<Option<PhraseRelation>> {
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
                && self.led_predicate_at(self.pos)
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

    fn person_relation(&self, m: Match, person: Span) -> PhraseRelation {
        PhraseRelation {
            concept: m.concept,
            span: m.span.cover(person),
            reference: None,
        }
    }

    /// Whether a phrase may end before token `pos`: the end, a separator, a predicate or a trailer.
    fn is_boundary(&self, pos: usize) -> bool {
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
    fn led_predicate_at(&self, pos: usize) -> bool {
        self.relation_at(pos, RelationMode::Predicate).is_some_and(|m| m.led)
            || self
                .lead_ends(pos)
                .into_iter()
                .filter(|&end| end > pos)
                .any(|end| self.shape_at_core(end).is_some())
    }

    /// The span of the noun-phrase word (a word, or words joined by hyphens) at token `pos`, if
    /// one is there: not a function word and not the start of a relation, shape or separator.
    fn np_word(&self, pos: usize) -> Option<Span> {
        let token = self.tokens.get(pos)?;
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
    fn leftover(&self, phrase: &Phrased, first_predicate: bool, clause_start: usize) -> Error {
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
    fn expected(&self, at_end: Span, message: &str) -> Error {
        match self.tokens.get(self.pos) {
            Some(t) => parse_error(t.span, format!("{message}, found {}", self.quote(t.span))),
            None => parse_error(at_end, format!("{message}, found the end of the instruction")),
        }
    }

    // -----------------------------------------------------------------------------------------
    // Matching.

    /// The token indices right after each lead (modal, participle, adverb) that matches at `pos`,
    /// `pos` itself included (the empty lead).
    fn lead_ends(&self, pos: usize) -> Vec<usize> {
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
    fn relation_at(&self, pos: usize, mode: RelationMode) -> Option<Match> {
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
    fn shape_at(&self, pos: usize) -> Option<Match> {
        let found = self
            .lead_ends(pos)
            .into_iter()
            .filter_map(|after_lead| self.shape_at_core(after_lead));
        self.longest_from(pos, found)
    }

    /// The longest of `found` (the last of the longest), its span widened back to token `pos`.
    fn longest_from(&self, pos: usize, found: impl Iterator<Item = Match>) -> Option<Match> {
        found.max_by_key(|m| m.end).map(|m| Match {
            span: self.tokens[pos].span.cover(m.span),
            ..m
        })
    }

    /// A shape predicate with no lead ("in a circle", "to form a line") at `pos`.
    fn shape_at_core(&self, pos: usize) -> Option<Match> {
        let found = SHAPE_INTROS
            .iter()
            .filter_map(|intro| self.match_words(pos, intro))
            .filter_map(|after_intro| self.shape_head(after_intro));
        self.longest_from(pos, found)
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
            led: false,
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

    /// Skips framing ("could you please", "now", "I'd like", …) and the commas between frames.
    fn skip_frames(&mut self) {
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

// ---------------------------------------------------------------------------------------------
// "Did you mean".

/// Adds the phrases nearest to the text at a parse error's span (lexicon words of every concept,
/// taught ones included, and verbs) as suggestions, and names the first in the message.
fn with_suggestions(err: Error, text: &str, lexicon: &Lexicon) -> Error {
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
fn suggest(written: &str, lexicon: &Lexicon) -> Vec<String> {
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
fn edit_distance(a: &str, b: &str) -> usize {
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
