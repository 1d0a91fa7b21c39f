//! Grounding: a program's noun phrases matched against a scene's objects, giving a `Goal`.
//!
//! Matching is symbolic: colour, category (singular or plural) and id. A singular phrase must
//! match exactly one object; a plural or "all" phrase takes every match, at least one.

use crate::error::{Error, Result};
use crate::goal::{Goal, Term};
use crate::program::{NounPhrase, Predicate, Program, Quantifier};
use crate::scene::{Object, Scene};

/// Nouns that name any object ("the objects", "all things").
const ANY_NOUNS: &[&str] = &["object", "thing", "item"];

/// Grounds every predicate of `program` in `scene`.
pub fn ground(program: &Program, scene: &Scene) -> Result<Goal> {
    let mut terms = Vec::with_capacity(program.predicates.len());
    for predicate in &program.predicates {
        terms.push(match predicate {
            Predicate::Relation {
                concept,
                subject,
                reference,
                ..
            } => {
                let subjects = ground_phrase(subject, scene)?;
                let references = ground_phrase(reference, scene)?;
                if let Some(&shared) = subjects.iter().find(|s| references.contains(s)) {
                    return Err(Error::Grounding {
                        span: subject.span.cover(reference.span),
                        message: format!(
                            "{:?} and {:?} both pick out {:?}: an object cannot be placed relative to itself",
                            subject.text, reference.text, scene.objects[shared].id
                        ),
                        candidates: vec![scene.objects[shared].id.clone()],
                    });
                }
                Term::Relation {
                    concept: concept.clone(),
                    subjects,
                    references,
                }
            }
            Predicate::Shape { concept, members, .. } => Term::Shape {
                concept: concept.clone(),
                members: ground_phrase(members, scene)?,
            },
        });
    }
    Ok(Goal::new(terms))
}

/// The indices of the objects a phrase picks out, ascending.
pub fn ground_phrase(phrase: &NounPhrase, scene: &Scene) -> Result<Vec<usize>> {
    let matches: Vec<usize> = scene
        .objects
        .iter()
        .enumerate()
        .filter(|(_, o)| phrase_matches(phrase, o))
        .map(|(i, _)| i)
        .collect();
    let describe = |ids: &[usize]| {
        ids.iter()
            .map(|&i| describe_object(&scene.objects[i]))
            .collect::<Vec<_>>()
            .join(", ")
    };
    match (phrase.quantifier, matches.len()) {
        (_, 0) => {
            let near = near_misses(phrase, scene);
            let hint = if near.is_empty() {
                format!("the scene has {}", summarize(scene))
            } else {
                format!("did you mean {}?", describe(&near))
            };
            Err(Error::Grounding {
                span: phrase.span,
                message: format!("{:?} matches no object in the scene; {hint}", phrase.text),
                candidates: near.iter().map(|&i| scene.objects[i].id.clone()).collect(),
            })
        }
        (Quantifier::One, n) if n > 1 => Err(Error::Grounding {
            span: phrase.span,
            message: format!(
                "{:?} matches {n} objects ({}); say which, or use a plural",
                phrase.text,
                describe(&matches)
            ),
            candidates: matches.iter().map(|&i| scene.objects[i].id.clone()).collect(),
        }),
        _ => Ok(matches),
    }
}

fn phrase_matches(phrase: &NounPhrase, object: &Object) -> bool {
    let color_ok = phrase.color.as_deref().is_none_or(|c| same_color(c, &object.color));
    let category_ok = phrase.category.as_deref().is_none_or(|c| {
        let noun = singular(c);
        noun == singular(&object.category.to_lowercase())
            || noun == object.id.to_lowercase()
            || ANY_NOUNS.contains(&noun.as_str())
    });
    color_ok && category_ok
}

/// Whether the phrase's modifiers name the object's colour: all of them ("light blue"), or their
/// last words, so that other modifiers before the colour ("big red", "small dark-green") still match.
fn same_color(phrase_color: &str, object_color: &str) -> bool {
    let fold = |c: &str| c.to_lowercase().replace("grey", "gray");
    let (phrase, object) = (fold(phrase_color), fold(object_color));
    phrase == object || phrase.ends_with(&format!(" {object}"))
}

/// English singular of a lowercase noun, by the regular rules ("boxes" → "box", "berries" → "berry").
pub fn singular(noun: &str) -> String {
    let noun = noun.trim();
    if let Some(stem) = noun.strip_suffix("ies").filter(|s| s.len() > 1) {
        return format!("{stem}y");
    }
    for ending in ["ches", "shes", "sses", "xes", "zes"] {
        if noun.ends_with(ending) {
            return noun[..noun.len() - 2].to_string();
        }
    }
    if noun.ends_with('s') && !noun.ends_with("ss") && noun.len() > 2 {
        return noun[..noun.len() - 1].to_string();
    }
    noun.to_string()
}

/// Objects that match the phrase's category or its colour, but not both.
fn near_misses(phrase: &NounPhrase, scene: &Scene) -> Vec<usize> {
    let relaxed = |p: NounPhrase| -> Vec<usize> {
        scene
            .objects
            .iter()
            .enumerate()
            .filter(|(_, o)| phrase_matches(&p, o))
            .map(|(i, _)| i)
            .collect()
    };
    let mut near = Vec::new();
    if phrase.category.is_some() {
        near.extend(relaxed(NounPhrase {
            color: None,
            ..phrase.clone()
        }));
    }
    if phrase.color.is_some() {
        near.extend(relaxed(NounPhrase {
            category: None,
            ..phrase.clone()
        }));
    }
    near.sort_unstable();
    near.dedup();
    near
}

fn describe_object(object: &Object) -> String {
    format!("{} {} ({})", object.color, object.category, object.id)
}

fn summarize(scene: &Scene) -> String {
    if scene.objects.is_empty() {
        return "no objects".into();
    }
    scene.objects.iter().map(describe_object).collect::<Vec<_>>().join(", ")
}
