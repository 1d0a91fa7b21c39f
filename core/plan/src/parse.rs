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
//! # Refused by name
//! Before the grammar, a pass (`robust`) refuses words that would otherwise be misread, wherever
//! they stand outside a lexicon phrase: negations ("not", "isn't", "except", "anywhere but"), as
//! grounding has no "not"; relations and actions no concept plans ("between", "next to", "close
//! to", "rotate"); and shapes with no concept where a shape stands ("in a triangle").
//!
//! # Left out and reported
//! Then it leaves out the words that cannot change what moves or where, and lists them in
//! `Program::ignored` with their spans and why: a word said twice ("the the"); a word or phrase
//! WordNet lists only as an adverb ("slightly", "a little", not before a noun); a clause of time or
//! condition with no lexicon word ("when you are finished", "if you could,"); an opening before
//! the command's verb that names nothing and that the frames do not read ("would it be possible
//! to"); a sentence or an end fragment with nothing to read ("hi there!", ", whatever works").
//!
//! # Structure beyond the grammar above
//! "as well as" is read as "and", and "but" separates predicates ("left of the bowl but behind
//! the ring"; "anything but" is a negation). A list's parts that are only a colour word share the
//! noun of the next part ("the red and the blue cube", "the red, green and blue cubes"). A clause
//! that only names its object ("pick up the red cube and", "the red cube,") gives the pronoun of
//! the next clause ("… put it in the bowl", "them"). "everything" names every object; "the other
//! cubes" (`NounPhrase::others`) every cube no other phrase names; "the leftmost bowl" (a
//! one-word relation and "most") is the bowl to the left of the other bowls.
//!
//! # Errors
//! Text that does not fit is refused with `Error::Parse`: the span of what could not be read (or,
//! at the end of the text, of the phrase that needed a continuation), what was expected there,
//! and "did you mean" replacements for the span: the nearest lexicon phrases (taught words
//! included) and verbs by edit distance. Nothing is guessed, and nothing is skipped unreported.

mod grammar;
mod robust;
mod suggest;
#[cfg(test)]
mod tests;
mod tokens;
mod words;

use crate::error::Result;
use crate::lexicon::Lexicon;
use crate::program::{Program, Span};
use grammar::Parser;
#[cfg(test)]
use suggest::edit_distance;
use suggest::with_suggestions;
use tokens::{TokenKind, Words, parse_error, tokenize};

/// Parses an instruction. Text it cannot read is refused with its byte span, what was expected
/// and, when a known phrase is near the text at the span, suggestions.
pub fn parse(text: &str, lexicon: &Lexicon) -> Result<Program> {
    parse_words(text, lexicon, false).map_err(|err| with_suggestions(err, text, lexicon))
}

/// Every reading of an instruction, the one [`parse`] gives first. The second, when there is
/// one, reads a relation right after a subject as describing it ("put the cube in front of the
/// bowl into the box": the cube that is in front of the bowl goes into the box), where the first
/// reads two predicates on the cube. Grounding decides between them (`Instruction::ground`).
pub fn parse_readings(text: &str, lexicon: &Lexicon) -> Result<Vec<Program>> {
    let first = parse(text, lexicon)?;
    let mut readings = vec![first];
    if let Ok(second) = parse_words(text, lexicon, true)
        && second != readings[0]
    {
        readings.push(second);
    }
    Ok(readings)
}

fn parse_words(text: &str, lexicon: &Lexicon, modifier_reading: bool) -> Result<Program> {
    let tokens = tokenize(text)?;
    if tokens.iter().all(|t| t.kind == TokenKind::Punct) {
        return Err(parse_error(Span::new(0, text.len()), "empty instruction"));
    }
    let words = Words::new(lexicon);
    robust::refuse_unreadable(&tokens, &words, text)?;
    let tokens = robust::join_conjunctions(tokens);
    let (tokens, ignored) = robust::leave_out(tokens, &words, text);
    let mut parser = Parser {
        text,
        tokens,
        pos: 0,
        words,
        predicates: Vec::new(),
        last_phrase: None,
        antecedent: None,
        modifier_reading,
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
        ignored,
    })
}
