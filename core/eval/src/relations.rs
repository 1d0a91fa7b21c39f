//! Single relations (facts §4.3), comp-one-step (§4.4) and comp-group (§4.5).
//!
//! Each function draws one attempt and returns `None` when a placement fails; the caller restarts.

use rand::Rng as _;
use rand::seq::SliceRandom as _;
use rand_chacha::ChaCha8Rng;

use crate::catalog::{Color, EVAL_COLORS, Kind, SEEN_KINDS, TRAIN_COLORS, UNSEEN_KINDS, pick, random_yaw};
use crate::draft::{Draft, DraftTruth, Piece};
use crate::episode::Scoring;
use crate::episode::Split;
use crate::place::{Placer, footprint, in_conjugate_region, in_goal_region};
use crate::truth::relation_holds;
use srem_plan::Workspace;

/// The four benchmark relations.
pub(crate) const RELATIONS: [&str; 4] = ["left", "right", "behind", "front"];

/// The colours of a split.
pub(crate) fn split_colors(split: Split) -> &'static [Color] {
    match split {
        Split::UnseenColors => EVAL_COLORS,
        Split::SeenColors | Split::UnseenObjects => TRAIN_COLORS,
    }
}

/// The object kinds of a split.
pub(crate) fn split_kinds(split: Split) -> &'static [Kind] {
    match split {
        Split::UnseenObjects => UNSEEN_KINDS,
        Split::SeenColors | Split::UnseenColors => SEEN_KINDS,
    }
}

/// The word the benchmark templates use for a relation ("to the above of").
pub(crate) fn benchmark_word(concept: &str) -> &'static str {
    match concept {
        "left" => "left",
        "right" => "right",
        "behind" => "above",
        _ => "below",
    }
}

/// "put the red cube to the left of the blue ring".
pub(crate) fn clause(concept: &str, subject: &Piece, reference: &Piece) -> String {
    format!(
        "put the {} to the {} of the {}",
        subject.phrase(),
        benchmark_word(concept),
        reference.phrase()
    )
}

fn holds(concept: &str, subject: &srem_plan::Aabb, reference: &srem_plan::Aabb) -> bool {
    relation_holds(concept, subject, reference) == Some(true)
}

/// One relation between a subject and a reference, 2–4 distractors of other types.
pub(crate) fn single(concept: &'static str, split: Split, rng: &mut ChaCha8Rng) -> Option<Draft> {
    let (colors, kinds) = (split_colors(split), split_kinds(split));
    let subject_color = pick(colors, rng);
    let others: Vec<Color> = colors.iter().copied().filter(|c| *c != subject_color).collect();
    let reference_color = pick(&others, rng);
    let (subject_kind, reference_kind) = (pick(kinds, rng), pick(kinds, rng));
    let mut placer = Placer::new(Workspace::default());

    let reference_yaw = random_yaw(&reference_kind, rng);
    let (reference_center, reference_fp) = placer.place_anywhere(&reference_kind, reference_yaw, rng)?;

    // The dummy goal reserves the subject's footprint inside the goal region.
    let subject_yaw = random_yaw(&subject_kind, rng);
    let subject_size = subject_kind.size_xy();
    let goal = placer.place(subject_size, subject_yaw, rng, |c, fp| {
        in_goal_region(concept, c, &reference_fp) && holds(concept, fp, &reference_fp)
    })?;
    let start = placer.place(subject_size, subject_yaw, rng, |c, fp| {
        !in_goal_region(concept, c, &reference_fp) && !holds(concept, fp, &reference_fp)
    })?;

    let mut pieces = vec![
        Piece::moving(subject_kind, subject_color, subject_yaw, start, goal),
        Piece::fixed(reference_kind, reference_color, reference_yaw, reference_center),
    ];
    let distractor_kinds: Vec<Kind> = kinds
        .iter()
        .copied()
        .filter(|k| k.noun != subject_kind.noun && k.noun != reference_kind.noun)
        .collect();
    for _ in 0..rng.random_range(2..=4) {
        let kind = pick(&distractor_kinds, rng);
        let yaw = random_yaw(&kind, rng);
        let (center, _) = placer.place_anywhere(&kind, yaw, rng)?;
        pieces.push(Piece::fixed(kind, pick(colors, rng), yaw, center));
    }
    Some(Draft {
        instruction: clause(concept, &pieces[0], &pieces[1]),
        truth: DraftTruth::Relations(vec![(concept, 0, 1)], Scoring::All),
        movable: vec![0],
        pieces,
    })
}

/// Every (colour, kind) pair of a split, shuffled.
pub(crate) fn shuffled_pool(split: Split, rng: &mut ChaCha8Rng) -> Vec<(Color, Kind)> {
    let mut pool: Vec<(Color, Kind)> = split_colors(split)
        .iter()
        .flat_map(|c| split_kinds(split).iter().map(move |k| (*c, *k)))
        .collect();
    pool.shuffle(rng);
    pool
}

/// One subject, 2–4 relations to distinct references, 1–2 distractors.
pub(crate) fn comp_one_step(split: Split, rng: &mut ChaCha8Rng) -> Option<Draft> {
    let pool = shuffled_pool(split, rng);
    let n_relations = rng.random_range(2..=4);
    let n_distractors = rng.random_range(1..=2);
    let concepts: Vec<&'static str> = (0..n_relations).map(|_| pick(&RELATIONS, rng)).collect();
    let mut placer = Placer::new(Workspace::default());

    let (subject_color, subject_kind) = pool[0];
    let subject_yaw = random_yaw(&subject_kind, rng);
    let subject_size = subject_kind.size_xy();
    let goal = placer.place(subject_size, subject_yaw, rng, |_, _| true)?;
    let goal_fp = footprint(goal, subject_size, subject_yaw);

    let mut references = Vec::with_capacity(n_relations);
    for (k, concept) in concepts.iter().enumerate() {
        let (color, kind) = pool[1 + k];
        let yaw = random_yaw(&kind, rng);
        let size = kind.size_xy();
        let center = placer.place(size, yaw, rng, |c, fp| {
            in_conjugate_region(concept, c, &goal_fp) && holds(concept, &goal_fp, fp)
        })?;
        references.push(Piece::fixed(kind, color, yaw, center));
    }
    let reference_fps: Vec<_> = references
        .iter()
        .map(|r| footprint(r.start, r.size_xy(), r.yaw))
        .collect();
    let start = placer.place(subject_size, subject_yaw, rng, |c, fp| {
        let in_region = concepts
            .iter()
            .zip(&reference_fps)
            .all(|(concept, r)| in_goal_region(concept, c, r));
        let satisfied = concepts
            .iter()
            .zip(&reference_fps)
            .all(|(concept, r)| holds(concept, fp, r));
        !in_region && !satisfied
    })?;

    let mut pieces = vec![Piece::moving(subject_kind, subject_color, subject_yaw, start, goal)];
    pieces.extend(references);
    for k in 0..n_distractors {
        let (color, kind) = pool[1 + n_relations + k];
        let yaw = random_yaw(&kind, rng);
        let (center, _) = placer.place_anywhere(&kind, yaw, rng)?;
        pieces.push(Piece::fixed(kind, color, yaw, center));
    }
    let instruction = concepts
        .iter()
        .enumerate()
        .map(|(k, c)| clause(c, &pieces[0], &pieces[1 + k]))
        .collect::<Vec<_>>()
        .join(" and ");
    Some(Draft {
        instruction,
        truth: DraftTruth::Relations(
            concepts.iter().enumerate().map(|(k, c)| (*c, 0, 1 + k)).collect(),
            Scoring::All,
        ),
        movable: vec![0],
        pieces,
    })
}

/// 3–5 objects, each the subject of one relation that holds in a random goal layout; 1 distractor.
pub(crate) fn comp_group(split: Split, rng: &mut ChaCha8Rng) -> Option<Draft> {
    let pool = shuffled_pool(split, rng);
    let n_objects = rng.random_range(3..=5);
    let mut goal_placer = Placer::new(Workspace::default());
    let mut pieces = Vec::with_capacity(n_objects + 1);
    for &(color, kind) in &pool[..n_objects] {
        let yaw = random_yaw(&kind, rng);
        let (goal, _) = goal_placer.place_anywhere(&kind, yaw, rng)?;
        pieces.push(Piece::moving(kind, color, yaw, goal, goal));
    }
    let goal_fps: Vec<_> = pieces.iter().map(|p| footprint(p.goal, p.size_xy(), p.yaw)).collect();

    // Each object gets one reference; a pair used one way is forbidden the other way.
    let mut relations: Vec<(&'static str, usize, usize)> = Vec::with_capacity(n_objects);
    for i in 0..n_objects {
        let mut candidates: Vec<usize> = (0..n_objects)
            .filter(|&j| j != i && !relations.iter().any(|&(_, s, r)| s == j && r == i))
            .collect();
        candidates.shuffle(rng);
        let mut chosen = None;
        for j in candidates {
            let holding: Vec<&'static str> = RELATIONS
                .iter()
                .copied()
                .filter(|c| holds(c, &goal_fps[i], &goal_fps[j]))
                .collect();
            if !holding.is_empty() {
                chosen = Some((pick(&holding, rng), i, j));
                break;
            }
        }
        relations.push(chosen?);
    }

    // The distractor stays clear of the goal layout; the start layout is drawn around it.
    let (distractor_color, distractor_kind) = pool[n_objects];
    let distractor_yaw = random_yaw(&distractor_kind, rng);
    let (distractor_center, distractor_fp) = goal_placer.place_anywhere(&distractor_kind, distractor_yaw, rng)?;
    let mut start_placer = Placer::new(Workspace::default());
    start_placer.occupied.push(distractor_fp);
    for piece in &mut pieces {
        piece.start = start_placer.place(piece.size_xy(), piece.yaw, rng, |_, _| true)?;
    }
    let instruction = relations
        .iter()
        .map(|&(c, s, r)| clause(c, &pieces[s], &pieces[r]))
        .collect::<Vec<_>>()
        .join(" and ");
    pieces.push(Piece::fixed(
        distractor_kind,
        distractor_color,
        distractor_yaw,
        distractor_center,
    ));
    Some(Draft {
        instruction,
        truth: DraftTruth::Relations(relations, Scoring::Fraction),
        movable: (0..n_objects).collect(),
        pieces,
    })
}
