//! A goal's terms looked up in the concept library: per term the concept's energy, its calibrated
//! threshold, its floor and whether its pairs may overlap. The planner, the landscape and the
//! conflict check all resolve terms here.
//!
//! Whether a relation lets its subjects overlap its references comes from the concept's card
//! (`allows_overlap`, set by training from its examples) or, for a card that does not say, from the
//! concept's own verdict on each pair set concentrically.

use crate::concept::TrainingFigures;
use crate::energy::{BoxPair, ConceptEnergy};
use crate::error::{Error, Result};
use crate::goal::{Goal, Term};
use crate::library::Library;
use crate::sample::TermModel;
use crate::scene::Scene;

/// One model per term of `goal`, from the library: the concept's energy, its calibrated threshold,
/// its floor (the median energy of its augmented examples) and whether its pairs may overlap.
/// The sampler and the landscape both resolve terms this way.
pub fn term_models(library: &Library, scene: &Scene, goal: &Goal) -> Result<Vec<TermModel>> {
    goal.terms.iter().map(|term| model(library, scene, term)).collect()
}

fn model(library: &Library, scene: &Scene, term: &Term) -> Result<TermModel> {
    let name = term.concept();
    let energy = library.energy(name)?.clone();
    let card = &library
        .get(name)
        .ok_or_else(|| Error::UnknownConcept {
            concept: name.to_string(),
        })?
        .card;
    let threshold = card.threshold.ok_or_else(|| {
        Error::invalid(format!(
            "concept {name:?} has no calibrated threshold in its card; retrain it with `srem train`"
        ))
    })?;
    let allows_overlap = match (term, &energy, card.allows_overlap) {
        (_, _, Some(flag)) => flag,
        (
            Term::Relation {
                subjects, references, ..
            },
            ConceptEnergy::Relation(relation),
            None,
        ) => concentric_pairs_hold(scene, subjects, references, relation.as_ref(), threshold),
        _ => false,
    };
    // The median energy of the concept's augmented examples: a layout that typical holds.
    let floor = card.training.as_ref().and_then(TrainingFigures::positive_p50);
    Ok(TermModel {
        energy,
        threshold,
        allows_overlap,
        floor,
    })
}

/// Whether the concept holds for every pair with the subject's centre on the reference's centre.
fn concentric_pairs_hold(
    scene: &Scene,
    subjects: &[usize],
    references: &[usize],
    relation: &dyn crate::energy::RelationEnergy,
    threshold: f32,
) -> bool {
    let size = |i: usize| {
        let s = scene.objects[i].footprint().size();
        [s[0] as f32, s[1] as f32]
    };
    let pairs: Vec<BoxPair> = subjects
        .iter()
        .flat_map(|&s| {
            references.iter().map(move |&r| {
                let c = scene.objects[r].center_xy();
                let c = [c[0] as f32, c[1] as f32];
                BoxPair {
                    subject_center: c,
                    subject_size: size(s),
                    reference_center: c,
                    reference_size: size(r),
                }
            })
        })
        .collect();
    let mut energy = vec![0.0; pairs.len()];
    relation.energy(&pairs, &mut energy);
    !pairs.is_empty() && energy.iter().all(|&e| e < threshold)
}
