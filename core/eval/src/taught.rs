//! Concepts the shipped library lacks, for checking that teaching generalises: generators of their
//! example sets (what a person would annotate) and of episodes that compose them with built-in
//! relations, and the rules that score those episodes.
//!
//! The rules here are written for this check only. The planner never reads them: it sees only the
//! example sets, through training, as it would see any taught concept.
//!
//! - `near` (relation): the subject's footprint within 6 cm of the reference's (examples draw the
//!   gap from 1–5 cm, in any direction), not overlapping it.
//! - `triangle` (shape): three members at the corners of a triangle whose sides are each within
//!   20 % of their mean, the mean between 8 and 35 cm (examples are equilateral, 12–24 cm a side).

use rand::Rng as _;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng as _;
use serde::{Deserialize, Serialize};

use crate::catalog::{Color, Kind, TRAIN_COLORS, all_kinds, pick, plural, random_yaw};
use crate::draft::Piece;
use crate::episode::{Split, TruthRelation};
use crate::example_sets::{PairStart, random_kind};
use crate::place::{Placer, footprint, in_conjugate_region, overlaps};
use crate::relations::{RELATIONS, clause, shuffled_pool, split_colors, split_kinds};
use crate::truth::relation_holds;
use srem_plan::Aabb;
use srem_plan::ConceptKind;
use srem_plan::Layout;
use srem_plan::{Error, Result};
use srem_plan::{Example, ExampleSet};
use srem_plan::{Object, Scene, Workspace};

/// The largest footprint gap, metres, at which `near` holds.
pub(crate) const NEAR_MAX_GAP_M: f64 = 0.06;
const NEAR_EXAMPLE_GAP_M: (f64, f64) = (0.01, 0.05);
/// How far a triangle's sides may differ from their mean, as a share of it.
pub(crate) const TRIANGLE_SIDE_TOLERANCE: f64 = 0.2;
const TRIANGLE_MEAN_SIDE_M: (f64, f64) = (0.08, 0.35);
const TRIANGLE_EXAMPLE_SIDE_M: (f64, f64) = (0.12, 0.24);
const N_ATTEMPTS: usize = 2000;

/// A concept outside the shipped library.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NovelConcept {
    /// A relation: the subject close beside the reference.
    Near,
    /// A shape: three members at the corners of a roughly equilateral triangle.
    Triangle,
}

impl NovelConcept {
    /// Every novel concept.
    pub const ALL: [NovelConcept; 2] = [NovelConcept::Near, NovelConcept::Triangle];

    /// The concept's name in a library.
    pub fn name(self) -> &'static str {
        match self {
            NovelConcept::Near => "near",
            NovelConcept::Triangle => "triangle",
        }
    }

    /// By name.
    pub fn from_name(name: &str) -> Result<NovelConcept> {
        NovelConcept::ALL
            .into_iter()
            .find(|c| c.name() == name)
            .ok_or_else(|| Error::invalid(format!("no novel concept {name:?}; expected near or triangle")))
    }

    /// Relation or shape.
    pub fn kind(self) -> ConceptKind {
        match self {
            NovelConcept::Near => ConceptKind::Relation,
            NovelConcept::Triangle => ConceptKind::Shape,
        }
    }

    /// The words a person would give it.
    pub fn words(self) -> Vec<String> {
        let words: &[&str] = match self {
            NovelConcept::Near => &["near", "close to", "next to", "beside"],
            NovelConcept::Triangle => &["triangle"],
        };
        words.iter().map(|w| w.to_string()).collect()
    }
}

/// The footprint gap between two boxes, metres (0 when they touch or overlap).
fn gap_m(a: &Aabb, b: &Aabb) -> f64 {
    let dx = (a.mins[0] - b.maxs[0]).max(b.mins[0] - a.maxs[0]).max(0.0);
    let dy = (a.mins[1] - b.maxs[1]).max(b.mins[1] - a.maxs[1]).max(0.0);
    dx.hypot(dy)
}

/// The check's rule for `near`.
pub fn near_holds(subject: &Aabb, reference: &Aabb) -> bool {
    !overlaps(subject, reference, 0.0) && gap_m(subject, reference) <= NEAR_MAX_GAP_M
}

/// The check's rule for `triangle`, on three centres.
pub fn triangle_holds(centers: &[[f64; 2]]) -> bool {
    let [a, b, c] = centers else { return false };
    let d = |p: &[f64; 2], q: &[f64; 2]| (p[0] - q[0]).hypot(p[1] - q[1]);
    let sides = [d(a, b), d(b, c), d(c, a)];
    let mean = sides.iter().sum::<f64>() / 3.0;
    (TRIANGLE_MEAN_SIDE_M.0..=TRIANGLE_MEAN_SIDE_M.1).contains(&mean)
        && sides.iter().all(|s| (s - mean).abs() <= TRIANGLE_SIDE_TOLERANCE * mean)
}

/// Scene objects from pieces in order, ids `o1`, `o2`, … (at their start centres).
fn objects(pieces: &[Piece]) -> Vec<Object> {
    pieces
        .iter()
        .enumerate()
        .map(|(k, p)| Object {
            id: format!("o{}", k + 1),
            category: p.kind.noun.to_string(),
            color: p.color.name.to_string(),
            rgb: Some(p.color.rgb),
            size: p.kind.size,
            position: [p.start[0], p.start[1], 0.5 * p.kind.size[2]],
            yaw: p.yaw,
        })
        .collect()
}

fn scene_of(pieces: &[Piece]) -> Scene {
    Scene {
        version: 1,
        workspace: Workspace::default(),
        objects: objects(pieces),
    }
}

/// Up to `max` distractors of kinds other than `other_than`, clear of everything.
fn add_distractors(
    pieces: &mut Vec<Piece>,
    placer: &mut Placer,
    max: usize,
    colors: &[Color],
    kinds: &[Kind],
    other_than: &[&str],
    rng: &mut ChaCha8Rng,
) -> Option<()> {
    for _ in 0..rng.random_range(1..=max) {
        let candidates: Vec<Kind> = kinds
            .iter()
            .copied()
            .filter(|k| !other_than.contains(&k.noun))
            .collect();
        let kind = pick(if candidates.is_empty() { kinds } else { &candidates }, rng);
        let yaw = random_yaw(&kind, rng);
        let (center, _) = placer.place_anywhere(&kind, yaw, rng)?;
        pieces.push(Piece::fixed(kind, pick(colors, rng), yaw, center));
    }
    Some(())
}

/// `n_examples` positive examples of a novel concept, drawn from `rng` as the built-in concepts'
/// example sets are: every noun of both splits, scaled 0.8–1.3, a few distractors.
pub fn novel_example_set(concept: NovelConcept, n_examples: usize, rng: &mut ChaCha8Rng) -> Result<ExampleSet> {
    if n_examples == 0 {
        return Err(Error::invalid("an example set needs at least one example"));
    }
    let mut examples = Vec::with_capacity(n_examples);
    while examples.len() < n_examples {
        let example = (0..N_ATTEMPTS)
            .find_map(|_| match concept {
                NovelConcept::Near => near_example(rng),
                NovelConcept::Triangle => triangle_example(rng),
            })
            .ok_or_else(|| Error::invalid(format!("could not draw an example of {:?}", concept.name())))?;
        examples.push(example);
    }
    Ok(ExampleSet {
        version: 1,
        concept: concept.name().to_string(),
        kind: concept.kind(),
        words: concept.words(),
        examples,
    })
}

fn near_example(rng: &mut ChaCha8Rng) -> Option<Example> {
    let mut start = PairStart::draw(rng)?;
    let wanted_gap = rng.random_range(NEAR_EXAMPLE_GAP_M.0..NEAR_EXAMPLE_GAP_M.1);
    let subject_yaw = random_yaw(&start.subject_kind, rng);
    let reference_fp = start.reference_fp;
    let subject_center = start
        .placer
        .place(start.subject_kind.size_xy(), subject_yaw, rng, |_, fp| {
            let gap = gap_m(fp, &reference_fp);
            gap >= NEAR_EXAMPLE_GAP_M.0 && gap <= wanted_gap.max(NEAR_EXAMPLE_GAP_M.0 + 0.005)
        })?;
    let (mut pieces, mut placer) = start.into_pieces(subject_yaw, subject_center, rng);
    let kinds: Vec<Kind> = all_kinds().copied().collect();
    add_distractors(&mut pieces, &mut placer, 2, TRAIN_COLORS, &kinds, &[], rng)?;
    Some(Example {
        scene: scene_of(&pieces),
        subjects: vec!["o1".into()],
        references: vec!["o2".into()],
        members: Vec::new(),
    })
}

/// Three corners of an equilateral triangle of side `side_m` about `center`, turned by `turn_rad`.
fn triangle_corners(center: [f64; 2], side_m: f64, turn_rad: f64) -> [[f64; 2]; 3] {
    let radius = side_m / 3f64.sqrt();
    std::array::from_fn(|k| {
        let angle = turn_rad + k as f64 * std::f64::consts::TAU / 3.0;
        [center[0] + radius * angle.cos(), center[1] + radius * angle.sin()]
    })
}

/// Places the three corners of a random triangle clear of `placer`'s footprints.
fn place_triangle(placer: &mut Placer, kind: &Kind, yaws: &[f64; 3], rng: &mut ChaCha8Rng) -> Option<[[f64; 2]; 3]> {
    let ws = placer.workspace;
    for _ in 0..200 {
        let side = rng.random_range(TRIANGLE_EXAMPLE_SIDE_M.0..TRIANGLE_EXAMPLE_SIDE_M.1);
        let center = [rng.random_range(ws.x[0]..ws.x[1]), rng.random_range(ws.y[0]..ws.y[1])];
        let corners = triangle_corners(center, side, rng.random_range(0.0..std::f64::consts::TAU));
        let fps: Vec<Aabb> = corners
            .iter()
            .zip(yaws)
            .map(|(c, &yaw)| footprint(*c, kind.size_xy(), yaw))
            .collect();
        let apart = (0..3).all(|i| (i + 1..3).all(|j| !overlaps(&fps[i], &fps[j], 0.01)));
        if apart && fps.iter().all(|fp| placer.is_free(fp)) {
            placer.occupied.extend(fps);
            return Some(corners);
        }
    }
    None
}

fn member_kind(rng: &mut ChaCha8Rng) -> Kind {
    random_kind(rng, |k| !k.container && k.size[0] <= 0.08)
}

fn triangle_example(rng: &mut ChaCha8Rng) -> Option<Example> {
    let kind = member_kind(rng);
    let color = pick(TRAIN_COLORS, rng);
    let yaws = [random_yaw(&kind, rng), random_yaw(&kind, rng), random_yaw(&kind, rng)];
    let mut placer = Placer::new(Workspace::default());
    let corners = place_triangle(&mut placer, &kind, &yaws, rng)?;
    let mut pieces: Vec<Piece> = corners
        .iter()
        .zip(yaws)
        .map(|(c, yaw)| Piece::fixed(kind, color, yaw, *c))
        .collect();
    let kinds: Vec<Kind> = all_kinds().copied().collect();
    add_distractors(&mut pieces, &mut placer, 2, TRAIN_COLORS, &kinds, &[kind.noun], rng)?;
    Some(Example {
        scene: scene_of(&pieces),
        subjects: Vec::new(),
        references: Vec::new(),
        members: vec!["o1".into(), "o2".into(), "o3".into()],
    })
}

/// One episode that composes a novel concept with a built-in relation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NovelEpisode {
    /// The concept it tests.
    pub concept: NovelConcept,
    /// The start layout.
    pub scene: Scene,
    /// What to do.
    pub instruction: String,
    /// For `near`: the subject and the reference; for `triangle`: the three members.
    pub novel_ids: Vec<String>,
    /// The built-in relations that must hold too.
    pub relations: Vec<TruthRelation>,
    /// A goal layout that satisfies everything: the proof the episode is feasible.
    pub witness: Layout,
}

/// How a layout meets an episode, part by part.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct NovelVerdict {
    /// The novel concept, by its rule.
    pub novel: bool,
    /// Every built-in relation, by its truth test.
    pub relations: bool,
    /// Nothing overlapping or off the table.
    pub physical: bool,
}

impl NovelVerdict {
    /// Every part holds.
    pub fn all(self) -> bool {
        self.novel && self.relations && self.physical
    }
}

/// Whether a layout meets an episode: the novel concept by its rule, every built-in relation by its
/// truth test, and nothing overlapping or off the table.
pub fn novel_episode_holds(episode: &NovelEpisode, layout: &Scene) -> Result<bool> {
    novel_verdict(episode, layout).map(NovelVerdict::all)
}

/// The parts of [`novel_episode_holds`].
pub fn novel_verdict(episode: &NovelEpisode, layout: &Scene) -> Result<NovelVerdict> {
    let fp = |id: &str| {
        layout
            .objects
            .iter()
            .find(|o| o.id == id)
            .map(Object::footprint)
            .ok_or_else(|| Error::invalid(format!("no object {id:?} in the layout")))
    };
    let novel = match episode.concept {
        NovelConcept::Near => near_holds(&fp(&episode.novel_ids[0])?, &fp(&episode.novel_ids[1])?),
        NovelConcept::Triangle => {
            let centers: Vec<[f64; 2]> = episode
                .novel_ids
                .iter()
                .map(|id| fp(id).map(|f| f.center()))
                .collect::<Result<_>>()?;
            triangle_holds(&centers)
        }
    };
    let mut relations = true;
    for r in &episode.relations {
        relations &= relation_holds(&r.concept, &fp(&r.subject)?, &fp(&r.reference)?) == Some(true);
    }
    Ok(NovelVerdict {
        novel,
        relations,
        physical: crate::metrics::is_physical(layout),
    })
}

/// Episode `index` of a novel concept under `seed`, with the colours and nouns of `split`.
pub fn novel_episode(concept: NovelConcept, split: Split, index: usize, seed: u64) -> Result<NovelEpisode> {
    let mixed =
        seed ^ ((index as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)) ^ ((concept as u64) << 60) ^ ((split as u64) << 56);
    let mut rng = ChaCha8Rng::seed_from_u64(mixed);
    for _ in 0..N_ATTEMPTS {
        let drawn = match concept {
            NovelConcept::Near => near_episode(split, &mut rng),
            NovelConcept::Triangle => triangle_episode(split, &mut rng),
        };
        if let Some(episode) = drawn
            && episode.scene.validate().is_ok()
            && novel_episode_holds(&episode, &episode.scene.with_centers(&episode.witness.centers)) == Ok(true)
            && novel_episode_holds(&episode, &episode.scene) == Ok(false)
        {
            return Ok(episode);
        }
    }
    Err(Error::invalid(format!(
        "could not draw a feasible {} episode in {N_ATTEMPTS} attempts",
        concept.name()
    )))
}

/// "put the S near the A and to the left of the B": the subject moves, A and B stay.
fn near_episode(split: Split, rng: &mut ChaCha8Rng) -> Option<NovelEpisode> {
    let pool = shuffled_pool(split, rng);
    let concept = pick(&RELATIONS, rng);
    let mut placer = Placer::new(Workspace::default());
    let (subject_color, subject_kind) = pool[0];
    let subject_yaw = random_yaw(&subject_kind, rng);
    let (goal, goal_fp) = placer.place_anywhere(&subject_kind, subject_yaw, rng)?;

    let (near_color, near_kind) = pool[1];
    let near_yaw = random_yaw(&near_kind, rng);
    let near_center = placer.place(near_kind.size_xy(), near_yaw, rng, |_, fp| {
        let gap = gap_m(fp, &goal_fp);
        (0.015..0.045).contains(&gap)
    })?;
    let (rel_color, rel_kind) = pool[2];
    let rel_yaw = random_yaw(&rel_kind, rng);
    let rel_center = placer.place(rel_kind.size_xy(), rel_yaw, rng, |c, fp| {
        in_conjugate_region(concept, c, &goal_fp) && relation_holds(concept, &goal_fp, fp) == Some(true)
    })?;
    let start = placer.place(subject_kind.size_xy(), subject_yaw, rng, |_, fp| {
        gap_m(fp, &footprint(near_center, near_kind.size_xy(), near_yaw)) > 0.12
    })?;
    let mut pieces = vec![
        Piece::moving(subject_kind, subject_color, subject_yaw, start, goal),
        Piece::fixed(near_kind, near_color, near_yaw, near_center),
        Piece::fixed(rel_kind, rel_color, rel_yaw, rel_center),
    ];
    let nouns = [subject_kind.noun, near_kind.noun, rel_kind.noun];
    add_distractors(
        &mut pieces,
        &mut placer,
        2,
        split_colors(split),
        split_kinds(split),
        &nouns,
        rng,
    )?;
    let word = pick(&["near", "close to", "next to"], rng);
    let relation_clause = clause(concept, &pieces[0], &pieces[2]);
    let relation_tail = relation_clause
        .strip_prefix(&format!("put the {} ", pieces[0].phrase()))
        .unwrap_or(&relation_clause)
        .to_string();
    let instruction = format!(
        "put the {} {word} the {} and {relation_tail}",
        pieces[0].phrase(),
        pieces[1].phrase()
    );
    Some(NovelEpisode {
        concept: NovelConcept::Near,
        scene: scene_of(&pieces),
        instruction,
        novel_ids: vec!["o1".into(), "o2".into()],
        relations: vec![TruthRelation {
            concept: concept.to_string(),
            subject: "o1".into(),
            reference: "o3".into(),
        }],
        witness: Layout {
            centers: pieces.iter().map(|p| p.goal).collect(),
        },
    })
}

/// "arrange the green cubes in a triangle and put the S to the left of the R": three members and
/// the subject move, R stays.
fn triangle_episode(split: Split, rng: &mut ChaCha8Rng) -> Option<NovelEpisode> {
    let pool = shuffled_pool(split, rng);
    let concept = pick(&RELATIONS, rng);
    let (member_color, member) = pool.iter().copied().find(|(_, k)| !k.container && k.size[0] <= 0.08)?;
    let rest: Vec<(Color, Kind)> = pool
        .iter()
        .copied()
        .filter(|(c, k)| k.noun != member.noun && *c != member_color)
        .collect();
    let (subject_color, subject_kind) = *rest.first()?;
    let (rel_color, rel_kind) = *rest
        .iter()
        .find(|(c, k)| *c != subject_color && k.noun != subject_kind.noun)?;

    // The goal: the triangle and the pair, placed together.
    let mut goal_placer = Placer::new(Workspace::default());
    let yaws = [
        random_yaw(&member, rng),
        random_yaw(&member, rng),
        random_yaw(&member, rng),
    ];
    let corners = place_triangle(&mut goal_placer, &member, &yaws, rng)?;
    let subject_yaw = random_yaw(&subject_kind, rng);
    let (subject_goal, subject_goal_fp) = goal_placer.place_anywhere(&subject_kind, subject_yaw, rng)?;
    let rel_yaw = random_yaw(&rel_kind, rng);
    let rel_center = goal_placer.place(rel_kind.size_xy(), rel_yaw, rng, |c, fp| {
        in_conjugate_region(concept, c, &subject_goal_fp) && relation_holds(concept, &subject_goal_fp, fp) == Some(true)
    })?;

    // The start: the reference where it is in the goal, the movers anywhere else.
    let mut start_placer = Placer::new(Workspace::default());
    start_placer
        .occupied
        .push(footprint(rel_center, rel_kind.size_xy(), rel_yaw));
    let mut pieces = Vec::with_capacity(7);
    for (corner, yaw) in corners.iter().zip(yaws) {
        let (start, _) = start_placer.place_anywhere(&member, yaw, rng)?;
        pieces.push(Piece::moving(member, member_color, yaw, start, *corner));
    }
    let (subject_start, _) = start_placer.place_anywhere(&subject_kind, subject_yaw, rng)?;
    pieces.push(Piece::moving(
        subject_kind,
        subject_color,
        subject_yaw,
        subject_start,
        subject_goal,
    ));
    pieces.push(Piece::fixed(rel_kind, rel_color, rel_yaw, rel_center));
    let members_phrase = format!("{} {}", member_color.name, plural(member.noun));
    let verb = pick(
        &[
            "arrange the {} in a triangle",
            "make a triangle out of the {}",
            "put the {} in a triangle",
        ],
        rng,
    );
    let shape_clause = verb.replace("{}", &members_phrase);
    let instruction = format!("{shape_clause} and {}", clause(concept, &pieces[3], &pieces[4]));
    Some(NovelEpisode {
        concept: NovelConcept::Triangle,
        scene: scene_of(&pieces),
        instruction,
        novel_ids: vec!["o1".into(), "o2".into(), "o3".into()],
        relations: vec![TruthRelation {
            concept: concept.to_string(),
            subject: "o4".into(),
            reference: "o5".into(),
        }],
        witness: Layout {
            centers: pieces.iter().map(|p| p.goal).collect(),
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_accept_their_examples_and_refuse_the_opposite() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for concept in NovelConcept::ALL {
            let set = novel_example_set(concept, 10, &mut rng).unwrap();
            for example in &set.examples {
                let fp = |id: &str| example.scene.objects[example.scene.index_of(id).unwrap()].footprint();
                match concept {
                    NovelConcept::Near => assert!(near_holds(&fp("o1"), &fp("o2"))),
                    NovelConcept::Triangle => {
                        let c: Vec<_> = example.members.iter().map(|m| fp(m).center()).collect();
                        assert!(triangle_holds(&c));
                    }
                }
            }
        }
        assert!(!triangle_holds(&[[0.4, 0.0], [0.5, 0.0], [0.6, 0.0]]));
        assert!(triangle_holds(&[[0.4, 0.0], [0.5, 0.0], [0.45, 0.0866]]));
        let a = Aabb {
            mins: [0.4, 0.0],
            maxs: [0.45, 0.05],
        };
        assert!(near_holds(
            &Aabb {
                mins: [0.4, 0.08],
                maxs: [0.45, 0.13]
            },
            &a
        ));
        assert!(!near_holds(
            &Aabb {
                mins: [0.4, 0.2],
                maxs: [0.45, 0.25]
            },
            &a
        ));
    }

    #[test]
    fn episodes_are_feasible_and_start_unsolved() {
        for concept in NovelConcept::ALL {
            for split in Split::ALL {
                for index in 0..5 {
                    let episode = novel_episode(concept, split, index, 0).unwrap();
                    let goal = episode.scene.with_centers(&episode.witness.centers);
                    assert!(novel_episode_holds(&episode, &goal).unwrap());
                    assert!(!novel_episode_holds(&episode, &episode.scene).unwrap());
                }
            }
        }
    }
}
