//! Pairs of a goal's terms that cannot hold together, found before the goal is sampled, by the
//! library's own energies: no table of opposite words.
//!
//! Two relation terms that relate the same two objects ("the cube left of the bowl" and "the cube
//! right of the bowl", or "the cube left of the bowl" and "the bowl left of the cube") are sampled
//! on those two objects alone, both free, first together and then, when no chain satisfies both,
//! each alone: they conflict when neither alone is hard and together no chain satisfies both by the
//! concepts' own thresholds. The check is small (two objects, a few chains, a fixed seed), so it
//! costs little beside the plan it warns.

use crate::error::Result;
use crate::goal::{Goal, Term, TermConflict};
use crate::library::Library;
use crate::sample::{SamplerSettings, sample_until};
use crate::scene::Scene;
use crate::term_models::term_models;

/// Most pairs of terms one goal's check samples; the rest go unchecked.
pub const MAX_CHECKED_PAIRS: usize = 16;

/// The sampler's settings for a check: a few chains on two objects, seeded, no frames kept.
fn check_settings() -> SamplerSettings {
    SamplerSettings {
        n_steps: 100,
        n_chains: 8,
        max_rounds: 2,
        seed: 7,
        record_frames: false,
        ..SamplerSettings::default()
    }
}

/// The pairs of `goal`'s relation terms that relate the same two objects of `scene` and cannot
/// hold together (see the module's comment), in goal order; at most [`MAX_CHECKED_PAIRS`] pairs
/// are sampled. `Ok(None)` once `should_stop` answers true (the sampler asks it every step).
pub fn find_conflicts(
    library: &Library,
    scene: &Scene,
    goal: &Goal,
    should_stop: &dyn Fn() -> bool,
) -> Result<Option<Vec<TermConflict>>> {
    let mut conflicts = Vec::new();
    let mut checked = 0;
    for (i, a) in goal.terms.iter().enumerate() {
        for (j, b) in goal.terms.iter().enumerate().skip(i + 1) {
            let Some((objects, a2, b2)) = shared_pair(a, b) else {
                continue;
            };
            if checked == MAX_CHECKED_PAIRS {
                return Ok(Some(conflicts));
            }
            checked += 1;
            let pair = Scene {
                objects: objects.iter().map(|&k| scene.objects[k].clone()).collect(),
                ..scene.clone()
            };
            let holds = |terms: &[Term]| holds(library, &pair, terms, should_stop);
            let together = holds(&[a2.clone(), b2.clone()])?;
            let conflict = match together {
                None => return Ok(None),
                Some(true) => false,
                Some(false) => match (holds(&[a2])?, holds(&[b2])?) {
                    (Some(alone_a), Some(alone_b)) => alone_a && alone_b,
                    _ => return Ok(None),
                },
            };
            if !conflict {
                continue;
            }
            let [s, r] = objects.map(|k| scene.objects[k].id.clone());
            let (ca, cb) = (a.concept().to_string(), b.concept().to_string());
            conflicts.push(TermConflict {
                terms: [i, j],
                message: format!(
                    "{ca} and {cb} cannot both hold for {s} and {r}: on the two alone, each is easy to satisfy, \
                     and no layout tried satisfies both"
                ),
                concepts: [ca, cb],
                objects: [s, r],
            });
        }
    }
    Ok(Some(conflicts))
}

/// Whether sampling `terms` over the two objects of `pair` (both free) ends with every term
/// holding; `None` once `should_stop` answers true.
fn holds(library: &Library, pair: &Scene, terms: &[Term], should_stop: &dyn Fn() -> bool) -> Result<Option<bool>> {
    let goal = Goal {
        terms: terms.to_vec(),
        movable: vec![0, 1],
    };
    let models = term_models(library, pair, &goal)?;
    let settings = check_settings();
    let result = sample_until(pair, &goal, &models, &settings, &mut settings.rng(), should_stop)?;
    Ok(result.map(|r| r.terms.iter().all(|t| t.satisfied)))
}

/// When relation terms `a` and `b` both relate one pair of objects (either way round): that pair
/// as scene indices `[s, r]` (a subject of `a` and one of its references), and the two terms on it,
/// over indices 0 (`s`) and 1 (`r`).
fn shared_pair(a: &Term, b: &Term) -> Option<([usize; 2], Term, Term)> {
    let (
        Term::Relation {
            concept: ca,
            subjects: sa,
            references: ra,
        },
        Term::Relation {
            concept: cb,
            subjects: sb,
            references: rb,
        },
    ) = (a, b)
    else {
        return None;
    };
    let on = |concept: &str, s: usize, r: usize| Term::Relation {
        concept: concept.to_string(),
        subjects: vec![s],
        references: vec![r],
    };
    for &s in sa {
        for &r in ra {
            if sb.contains(&s) && rb.contains(&r) {
                return Some(([s, r], on(ca, 0, 1), on(cb, 0, 1)));
            }
            if sb.contains(&r) && rb.contains(&s) {
                return Some(([s, r], on(ca, 0, 1), on(cb, 1, 0)));
            }
        }
    }
    None
}
