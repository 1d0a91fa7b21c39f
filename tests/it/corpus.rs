//! The hand-written instruction corpus (`tests/it/corpus/*.txt`): instructions as people type them,
//! each with the program it must give, parsed with the shipped lexicon.
//!
//! One entry per line: `instruction => program`. A program is its predicates joined by ` ; `, each
//! `concept(subject, reference)` or `concept(members)`; a noun phrase is written
//! `[every ][#N ][other ][largest |smallest ]colour noun` with its relations after it as
//! ` [concept: phrase]` (or ` [concept: others]` for one with no reference, "the bowl in front of
//! me"), and a list as `(phrase + phrase)`. `=> error "text"` says the instruction is refused with
//! the error's span on `text`. Blank lines and lines starting with `#` are skipped.

use std::path::Path;

use srem_plan::{Error, NounPhrase, Predicate, Program, Quantifier, SizeWord};

/// A noun phrase in the corpus's compact form.
pub(crate) fn compact_phrase(phrase: &NounPhrase) -> String {
    if !phrase.parts.is_empty() {
        let parts: Vec<String> = phrase.parts.iter().map(compact_phrase).collect();
        return format!("({})", parts.join(" + "));
    }
    let mut out = String::new();
    if phrase.quantifier == Quantifier::All {
        out.push_str("every ");
    }
    if let Some(n) = phrase.count {
        out.push_str(&format!("#{n} "));
    }
    if phrase.others {
        out.push_str("other ");
    }
    match phrase.size {
        Some(SizeWord::Largest) => out.push_str("largest "),
        Some(SizeWord::Smallest) => out.push_str("smallest "),
        None => {}
    }
    if let Some(color) = &phrase.color {
        out.push_str(color);
        out.push(' ');
    }
    out.push_str(phrase.category.as_deref().unwrap_or("?"));
    for relation in &phrase.relations {
        let reference = relation
            .reference
            .as_deref()
            .map_or_else(|| "others".to_string(), compact_phrase);
        out.push_str(&format!(" [{}: {reference}]", relation.concept));
    }
    out
}

/// A program in the corpus's compact form.
pub(crate) fn compact_program(program: &Program) -> String {
    program
        .predicates
        .iter()
        .map(|p| match p {
            Predicate::Relation {
                concept,
                subject,
                reference,
                ..
            } => format!("{concept}({}, {})", compact_phrase(subject), compact_phrase(reference)),
            Predicate::Shape { concept, members, .. } => format!("{concept}({})", compact_phrase(members)),
        })
        .collect::<Vec<_>>()
        .join(" ; ")
}

fn compact_result(text: &str, result: &Result<Program, Error>) -> String {
    match result {
        Ok(program) => compact_program(program),
        Err(err) => match err.span() {
            Some(span) => format!("error {:?}", text.get(span.start..span.end).unwrap_or("?")),
            None => format!("error without a span: {err}"),
        },
    }
}

#[test]
fn every_corpus_instruction_gives_its_program() {
    let library = srem::library_files::shipped_library().unwrap();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("it/corpus");
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "txt"))
        .collect();
    paths.sort();
    let mut n_entries = 0;
    let mut failures = Vec::new();
    for path in &paths {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        for (i, line) in std::fs::read_to_string(path).unwrap().lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let (text, expected) = line
                .rsplit_once(" => ")
                .unwrap_or_else(|| panic!("{name}:{}: no ' => ' in {line:?}", i + 1));
            n_entries += 1;
            let result = srem_plan::parse(text, library.lexicon());
            let got = compact_result(text, &result);
            if got != expected.trim() {
                let detail = match &result {
                    Err(e) => format!(" ({e})"),
                    Ok(_) => String::new(),
                };
                failures.push(format!(
                    "{name}:{}: {text}\n    want {expected}\n    got  {got}{detail}",
                    i + 1
                ));
            }
        }
    }
    assert!(n_entries >= 500, "the corpus has only {n_entries} entries");
    assert!(
        failures.is_empty(),
        "{} of {n_entries} corpus entries fail:\n{}",
        failures.len(),
        failures.join("\n")
    );
}
