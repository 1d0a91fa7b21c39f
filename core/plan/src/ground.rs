//! Grounding: a program's noun phrases matched against a scene's objects, giving a `Goal`.
//!
//! Matching is symbolic: colour, category (singular or plural) and id. A phrase that matches no
//! object as written is tried in the scene's own words, by WordNet: "the crimson block" is the
//! red cube when the scene has no crimson object and no block (`in_scene_words`). A singular phrase must
//! match exactly one object; a plural or "all" phrase takes every match, at least one; a counted
//! phrase ("the two cylinders") exactly its count. A list ("the red cube and the blue cube") names
//! the objects of its parts. A size word picks the largest or smallest footprint among the matches,
//! and a phrase's relations ("the cube left of the bowl") keep the matches for which the concept
//! holds on the scene, as a [`RelationJudge`] (the library's own energies) says: grounding knows no
//! concept's meaning.

use crate::error::{Error, Result};
use crate::goal::{Goal, Term};
use crate::program::{NounPhrase, PhraseRelation, Predicate, Program, Quantifier, SizeWord};
use crate::scene::{Object, Scene};

/// Nouns that name any object ("the objects", "all things").
const ANY_NOUNS: &[&str] = &["object", "thing", "item", "everything"];

/// Says whether a relation concept holds between two objects of a scene (for referring
/// expressions such as "the cube left of the bowl").
pub trait RelationJudge {
    /// Whether `concept` holds for object `subject` with respect to object `reference` (indices
    /// into `scene.objects`) where they stand now.
    fn holds(&self, concept: &str, scene: &Scene, subject: usize, reference: usize) -> Result<bool>;
}

/// A judge for grounding without a concept library: it refuses every relation.
struct NoJudge;

impl RelationJudge for NoJudge {
    fn holds(&self, concept: &str, _: &Scene, _: usize, _: usize) -> Result<bool> {
        Err(Error::invalid(format!(
            "judging {concept:?} on the scene needs the concept library"
        )))
    }
}

/// Grounds every predicate of `program` in `scene`; a phrase narrowed by a relation ("the cube left
/// of the bowl") is refused, as that needs [`ground_with`] and a judge.
pub fn ground(program: &Program, scene: &Scene) -> Result<Goal> {
    ground_with(program, scene, &NoJudge)
}

/// The noun phrases of a predicate: its subject and reference, or its members.
fn phrases_of(predicate: &Predicate) -> Vec<&NounPhrase> {
    match predicate {
        Predicate::Relation { subject, reference, .. } => vec![subject, reference],
        Predicate::Shape { members, .. } => vec![members],
    }
}

/// Grounds every predicate of `program` in `scene`, judging the phrases' relations with `judge`.
/// Identical terms (the same concept over the same objects, [`Term::same_as`]) are merged into the
/// first, so a goal's terms can be fewer than the program's predicates.
pub fn ground_with(program: &Program, scene: &Scene, judge: &dyn RelationJudge) -> Result<Goal> {
    // "the other cubes": every object the phrases without "other" name is left out of them. Only an
    // instruction with such a phrase grounds its other phrases twice (a judged phrase costs energies).
    let mut named = Vec::new();
    if program
        .predicates
        .iter()
        .any(|p| phrases_of(p).iter().any(|ph| ph.others))
    {
        for predicate in &program.predicates {
            for phrase in phrases_of(predicate).into_iter().filter(|p| !p.others) {
                named.extend(ground_phrase_with(phrase, scene, judge)?);
            }
        }
    }
    let ground_phrase_with = |phrase: &NounPhrase, scene: &Scene, judge: &dyn RelationJudge| -> Result<Vec<usize>> {
        if !phrase.others {
            return ground_phrase_with(phrase, scene, judge);
        }
        if named.is_empty() {
            return Err(Error::Grounding {
                span: phrase.span,
                message: format!(
                    "{:?}: 'other' than what? The instruction names no other object; say which objects",
                    phrase.text
                ),
                candidates: Vec::new(),
                suggestions: Vec::new(),
            });
        }
        // Every match first, then the ones no other phrase names; then the phrase's number.
        let every = NounPhrase {
            quantifier: Quantifier::All,
            count: None,
            ..phrase.clone()
        };
        let found = ground_phrase_with(&every, scene, judge)?;
        let rest: Vec<usize> = found.into_iter().filter(|i| !named.contains(i)).collect();
        if phrase.quantifier == Quantifier::One && rest.len() > 1 {
            return Err(Error::Grounding {
                span: phrase.span,
                message: format!(
                    "{:?} matches {} objects; say which, or use a plural",
                    phrase.text,
                    rest.len()
                ),
                candidates: rest.iter().map(|&i| scene.objects[i].id.clone()).collect(),
                suggestions: Vec::new(),
            });
        }
        if rest.is_empty() {
            return Err(Error::Grounding {
                span: phrase.span,
                message: format!(
                    "{:?}: no object is left that the instruction does not name already",
                    phrase.text
                ),
                candidates: Vec::new(),
                suggestions: Vec::new(),
            });
        }
        check_count(phrase, rest, scene)
    };
    let mut terms = Vec::with_capacity(program.predicates.len());
    for predicate in &program.predicates {
        terms.push(match predicate {
            Predicate::Relation {
                concept,
                subject,
                reference,
                ..
            } => {
                let subjects = ground_phrase_with(subject, scene, judge)?;
                let references = ground_phrase_with(reference, scene, judge)?;
                if let Some(&shared) = subjects.iter().find(|s| references.contains(s)) {
                    return Err(Error::Grounding {
                        span: subject.span.cover(reference.span),
                        message: format!(
                            "{:?} and {:?} both pick out {:?}: an object cannot be placed relative to itself",
                            subject.text, reference.text, scene.objects[shared].id
                        ),
                        candidates: vec![scene.objects[shared].id.clone()],
                        suggestions: Vec::new(),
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
                members: ground_phrase_with(members, scene, judge)?,
            },
        });
    }
    // A clause said twice asks for nothing more: one term of each concept and arguments.
    let mut merged: Vec<Term> = Vec::with_capacity(terms.len());
    for term in terms {
        if !merged.iter().any(|t| t.same_as(&term)) {
            merged.push(term);
        }
    }
    Ok(Goal::new(merged))
}

/// The indices of the objects a phrase picks out, ascending; a phrase narrowed by a relation is
/// refused (see [`ground_phrase_with`]).
pub fn ground_phrase(phrase: &NounPhrase, scene: &Scene) -> Result<Vec<usize>> {
    ground_phrase_with(phrase, scene, &NoJudge)
}

/// The indices of the objects a phrase picks out, ascending, judging its relations with `judge`.
pub fn ground_phrase_with(phrase: &NounPhrase, scene: &Scene, judge: &dyn RelationJudge) -> Result<Vec<usize>> {
    let describe = |ids: &[usize]| {
        ids.iter()
            .map(|&i| describe_object(&scene.objects[i]))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let ids = |idx: &[usize]| idx.iter().map(|&i| scene.objects[i].id.clone()).collect::<Vec<_>>();
    if !phrase.parts.is_empty() {
        let mut all = Vec::new();
        for part in &phrase.parts {
            for i in ground_phrase_with(part, scene, judge)? {
                if all.contains(&i) {
                    return Err(Error::Grounding {
                        span: phrase.span,
                        message: format!("{:?} names {} twice; say each object once", phrase.text, describe(&[i])),
                        candidates: ids(&[i]),
                        suggestions: Vec::new(),
                    });
                }
                all.push(i);
            }
        }
        all.sort_unstable();
        return check_count(phrase, all, scene);
    }
    let category_matches: Vec<usize> = scene
        .objects
        .iter()
        .enumerate()
        .filter(|(_, o)| phrase_matches(phrase, o))
        .map(|(i, _)| i)
        .collect();
    if category_matches.is_empty()
        && let Some(reworded) = in_scene_words(phrase, scene)
    {
        return ground_phrase_with(&reworded, scene, judge);
    }
    if category_matches.is_empty() {
        let near = near_misses(phrase, scene);
        let respelt = respelt(phrase, scene);
        let hint = if let Some(fixed) = respelt.first() {
            format!("did you mean {fixed:?}?")
        } else if near.is_empty() {
            format!("the scene has {}", summarize(scene))
        } else {
            format!("did you mean {}?", describe(&near))
        };
        return Err(Error::Grounding {
            span: phrase.span,
            message: format!("{:?} matches no object in the scene; {hint}", phrase.text),
            candidates: ids(&near),
            suggestions: respelt,
        });
    }
    let mut matches = category_matches.clone();
    for relation in &phrase.relations {
        matches = narrow(phrase, relation, &matches, &category_matches, scene, judge)?;
        if matches.is_empty() {
            return Err(Error::Grounding {
                span: phrase.span,
                message: format!(
                    "{:?} matches no object in the scene: of {}, none is {:?} {}",
                    phrase.text,
                    describe(&category_matches),
                    relation.concept,
                    relation
                        .reference
                        .as_ref()
                        .map_or_else(|| "the others".to_string(), |r| format!("{:?}", r.text))
                ),
                candidates: ids(&category_matches),
                suggestions: Vec::new(),
            });
        }
    }
    if let Some(size) = phrase.size {
        let area = |i: usize| {
            let s = scene.objects[i].size;
            s[0] * s[1]
        };
        let mut by_area = matches.clone();
        by_area.sort_by(|&a, &b| area(a).total_cmp(&area(b)));
        if size == SizeWord::Largest {
            by_area.reverse();
        }
        let mut tied: Vec<usize> = by_area
            .iter()
            .copied()
            .filter(|&i| (area(i) - area(by_area[0])).abs() < 1e-9)
            .collect();
        tied.sort_unstable();
        if tied.len() > 1 && phrase.quantifier == Quantifier::One {
            return Err(Error::Grounding {
                span: phrase.span,
                message: format!("{:?}: {} are the same size; say which", phrase.text, describe(&tied)),
                candidates: ids(&tied),
                suggestions: Vec::new(),
            });
        }
        // A singular phrase takes the extreme one; a plural or counted one the extreme `count`.
        let keep = match (phrase.quantifier, phrase.count) {
            (Quantifier::One, _) => 1,
            (Quantifier::All, Some(n)) => n.min(by_area.len()),
            (Quantifier::All, None) => tied.len(),
        };
        matches = by_area[..keep].to_vec();
        matches.sort_unstable();
    }
    if phrase.quantifier == Quantifier::One && matches.len() > 1 {
        let n = matches.len();
        return Err(Error::Grounding {
            span: phrase.span,
            message: format!(
                "{:?} matches {n} objects ({}); say which, or use a plural",
                phrase.text,
                describe(&matches)
            ),
            candidates: ids(&matches),
            suggestions: Vec::new(),
        });
    }
    check_count(phrase, matches, scene)
}

/// The objects of `matches` for which `relation` holds: with respect to every object of its
/// reference, or, with no reference (the person), to every other object of `category_matches`.
fn narrow(
    phrase: &NounPhrase,
    relation: &PhraseRelation,
    matches: &[usize],
    category_matches: &[usize],
    scene: &Scene,
    judge: &dyn RelationJudge,
) -> Result<Vec<usize>> {
    let references = match &relation.reference {
        Some(reference) => Some(ground_phrase_with(reference, scene, judge)?),
        None => None,
    };
    let mut kept = Vec::new();
    for &candidate in matches {
        let others: Vec<usize> = references
            .as_deref()
            .unwrap_or(category_matches)
            .iter()
            .copied()
            .filter(|&r| r != candidate)
            .collect();
        let mut all_hold = references.is_none() || !others.is_empty();
        for &other in &others {
            if !all_hold {
                break;
            }
            all_hold = judge
                .holds(&relation.concept, scene, candidate, other)
                .map_err(|e| Error::Grounding {
                    span: relation.span,
                    message: format!("cannot tell which object {:?} means: {e}", phrase.text),
                    candidates: Vec::new(),
                    suggestions: Vec::new(),
                })?;
        }
        if all_hold {
            kept.push(candidate);
        }
    }
    Ok(kept)
}

/// `matches` when their number agrees with the phrase's count, if it has one.
fn check_count(phrase: &NounPhrase, matches: Vec<usize>, scene: &Scene) -> Result<Vec<usize>> {
    match phrase.count {
        Some(n) if n != matches.len() => Err(Error::Grounding {
            span: phrase.span,
            message: format!(
                "{:?} says {n}, but {} match: {}",
                phrase.text,
                matches.len(),
                matches
                    .iter()
                    .map(|&i| describe_object(&scene.objects[i]))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            candidates: matches.iter().map(|&i| scene.objects[i].id.clone()).collect(),
            suggestions: Vec::new(),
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

/// The phrase in the scene's own words, when it matches no object as written: a colour word
/// ("crimson", "navy") or a noun ("hoop", "block") that the scene does not use, replaced by the
/// one colour or category of the scene that WordNet says it names (`wordnet.rs`). `None` when
/// nothing was replaced, when a word could name several of the scene's, or when the reworded
/// phrase still matches nothing. The scene's own words always come first: a scene with a "block"
/// grounds "the block" to it, never to a cube.
fn in_scene_words(phrase: &NounPhrase, scene: &Scene) -> Option<NounPhrase> {
    let words = crate::wordnet::wordnet();
    let fold = |w: &str| w.to_lowercase().replace("grey", "gray");
    let scene_colours: Vec<String> = scene.objects.iter().map(|o| fold(&o.color)).collect();
    let scene_nouns: Vec<String> = scene
        .objects
        .iter()
        .map(|o| singular(&o.category.to_lowercase()))
        .collect();
    // The one base the word names among the scene's words.
    let one_of = |bases: Option<&Vec<String>>, known: &[String]| -> Option<String> {
        let mut found: Vec<&String> = bases?.iter().filter(|b| known.contains(b)).collect();
        found.dedup();
        (found.len() == 1).then(|| found[0].clone())
    };
    let mut changed = false;
    let color = match &phrase.color {
        Some(c) if !scene_colours.iter().any(|k| same_color(c, k)) => {
            let c = fold(c);
            let last = c.rsplit(' ').next().unwrap_or(&c).to_string();
            match one_of(words.colours.get(&c), &scene_colours)
                .or_else(|| one_of(words.colours.get(&last), &scene_colours))
            {
                Some(base) => {
                    changed = true;
                    Some(base)
                }
                None => Some(c),
            }
        }
        other => other.clone(),
    };
    let category = match &phrase.category {
        Some(n) => {
            let noun = singular(&n.to_lowercase());
            if scene_nouns.contains(&noun) || ANY_NOUNS.contains(&noun.as_str()) {
                Some(n.clone())
            } else {
                match one_of(words.nouns.get(&noun), &scene_nouns) {
                    Some(base) => {
                        changed = true;
                        Some(base)
                    }
                    None => Some(n.clone()),
                }
            }
        }
        None => None,
    };
    let reworded = NounPhrase {
        color,
        category,
        ..phrase.clone()
    };
    (changed && scene.objects.iter().any(|o| phrase_matches(&reworded, o))).then_some(reworded)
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

/// A phrase that matches no object, respelt: each of its colour words and its noun that the scene
/// does not use, replaced by the nearest word the scene does use (its objects' colours; their
/// categories, singular or plural, and ids; "object", "thing", "item"), by the parser's own
/// spelling rule (`spelling::nearest`). The phrase's text with the replacements, when the
/// respelt phrase then matches an object; else nothing.
fn respelt(phrase: &NounPhrase, scene: &Scene) -> Vec<String> {
    let fold = |w: &str| w.to_lowercase().replace("grey", "gray");
    let colours: Vec<String> = scene
        .objects
        .iter()
        .flat_map(|o| o.color.split_whitespace().map(fold).collect::<Vec<_>>())
        .collect();
    let nouns: Vec<String> = scene
        .objects
        .iter()
        .flat_map(|o| [o.category.to_lowercase(), o.id.to_lowercase()])
        .chain(ANY_NOUNS.iter().map(|n| n.to_string()))
        .flat_map(|n| [plural(&n), n])
        .collect();
    let fix = |word: &str, known: &[String]| -> Option<String> {
        let word = fold(word);
        if known.contains(&word) {
            return None;
        }
        crate::spelling::nearest(&word, known.iter().map(String::as_str))
            .into_iter()
            .next()
    };
    let mut replacements: Vec<(String, String)> = Vec::new();
    let color = phrase.color.as_ref().map(|c| {
        c.split_whitespace()
            .map(|w| match fix(w, &colours) {
                Some(fixed) => {
                    replacements.push((w.to_lowercase(), fixed.clone()));
                    fixed
                }
                None => w.to_string(),
            })
            .collect::<Vec<_>>()
            .join(" ")
    });
    let category = phrase.category.as_ref().map(|c| match fix(c, &nouns) {
        Some(fixed) => {
            replacements.push((c.to_lowercase(), fixed.clone()));
            fixed
        }
        None => c.clone(),
    });
    if replacements.is_empty() {
        return Vec::new();
    }
    let fixed = NounPhrase {
        color,
        category,
        ..phrase.clone()
    };
    if !scene.objects.iter().any(|o| phrase_matches(&fixed, o)) {
        return Vec::new();
    }
    let text = phrase
        .text
        .split(' ')
        .map(|w| {
            replacements
                .iter()
                .find(|(from, _)| *from == w.to_lowercase())
                .map_or(w, |(_, to)| to.as_str())
        })
        .collect::<Vec<_>>()
        .join(" ");
    vec![text]
}

/// English plural of a lowercase noun by the regular rules, the inverse of [`singular`] ("box" →
/// "boxes", "berry" → "berries").
fn plural(noun: &str) -> String {
    let consonant_y =
        noun.len() > 1 && noun.ends_with('y') && !noun[..noun.len() - 1].ends_with(['a', 'e', 'i', 'o', 'u']);
    if consonant_y {
        format!("{}ies", &noun[..noun.len() - 1])
    } else if ["s", "x", "z", "ch", "sh"].iter().any(|e| noun.ends_with(e)) {
        format!("{noun}es")
    } else {
        format!("{noun}s")
    }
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
