//! Concept example sets for training, drawn with the benchmark generators' objects and placement.
//!
//! Each example is a positive scene: the concept holds for the marked roles, every footprint is in
//! the workspace and nothing overlaps (except the subject inside its container). Examples vary more
//! than the benchmark goals so a concept learned from ten of them is general: sizes come from every
//! noun of both splits, scaled by 0.8–1.3; relations place the subject anywhere the relation holds
//! with a footprint gap of at least 1 cm (any distance, any offset on the other axis); circles vary
//! member count (5–7), radius, centre and turn; lines vary member count (3–6), spacing, centre and
//! orientation (any angle), so a learned line is a line at any angle.

use rand::Rng as _;
use rand_chacha::ChaCha8Rng;

use crate::catalog::{Color, Kind, TRAIN_COLORS, UNSEEN_CONTAINERS, all_kinds, pick, random_yaw};
use crate::draft::{Draft, DraftTruth, Piece, finish};
use crate::episode::Scoring;
use crate::episode::{Truth, TruthRelation};
use crate::place::{CLEARANCE_M, Placer, footprint, overlaps};
use crate::truth::relation_holds;
use srem_plan::Aabb;
use srem_plan::ConceptKind;
use srem_plan::Workspace;
use srem_plan::{Error, Result};
use srem_plan::{Example, ExampleSet};

/// Smallest footprint gap, metres, between a relation example's subject and its reference.
const RELATION_GAP_M: f64 = 0.01;
const N_ATTEMPTS: usize = 1000;

/// The phrases an example set names its concept by when no card supplies them (the benchmark
/// templates' words); `srem bench examples` takes the shipped cards' words instead.
fn default_words(concept: &str) -> Option<Vec<String>> {
    let words: &[&str] = match concept {
        "left" => &["left of", "to the left of"],
        "right" => &["right of", "to the right of"],
        "behind" => &["behind", "above", "to the above of"],
        "front" => &["in front of", "below", "to the below of"],
        "inside" => &["in", "inside", "into"],
        "circle" => &["circle"],
        "line" => &["line"],
        _ => return None,
    };
    Some(words.iter().map(|w| w.to_string()).collect())
}

/// `n_examples` positive examples of a built-in concept (left, right, behind, front, inside,
/// circle, line), drawn from `rng`.
pub fn example_set(concept: &str, n_examples: usize, rng: &mut ChaCha8Rng) -> Result<ExampleSet> {
    let words = default_words(concept)
        .ok_or_else(|| Error::invalid(format!("no example generator for the concept {concept:?}")))?;
    if n_examples == 0 {
        return Err(Error::invalid("an example set needs at least one example"));
    }
    let kind = if matches!(concept, "circle" | "line") {
        ConceptKind::Shape
    } else {
        ConceptKind::Relation
    };
    let mut examples = Vec::with_capacity(n_examples);
    while examples.len() < n_examples {
        examples.push(one_example(concept, rng)?);
    }
    Ok(ExampleSet {
        version: 1,
        concept: concept.to_string(),
        kind,
        words,
        examples,
    })
}

fn one_example(concept: &str, rng: &mut ChaCha8Rng) -> Result<Example> {
    for _ in 0..N_ATTEMPTS {
        let draft = match concept {
            "left" => relation_draft("left", rng),
            "right" => relation_draft("right", rng),
            "behind" => relation_draft("behind", rng),
            "front" => relation_draft("front", rng),
            "inside" => inside_draft(rng),
            "circle" => circle_draft(rng),
            _ => line_draft(rng),
        };
        let Some(draft) = draft else { continue };
        let task = finish(draft, rng);
        let sound = task.scene.validate().is_ok()
            && crate::metrics::is_physical(&task.scene)
            && crate::metrics::reward(&task.truth, &task.scene).is_ok_and(|r| r >= 1.0);
        if !sound {
            continue;
        }
        let example = match task.truth {
            Truth::Relations { relations, .. } => {
                let TruthRelation { subject, reference, .. } = relations[0].clone();
                Example {
                    scene: task.scene,
                    subjects: vec![subject],
                    references: vec![reference],
                    members: vec![],
                }
            }
            Truth::Shape { members, .. } => Example {
                scene: task.scene,
                subjects: vec![],
                references: vec![],
                members,
            },
        };
        return Ok(example);
    }
    Err(Error::invalid(format!(
        "could not draw an example of {concept:?} in {N_ATTEMPTS} attempts"
    )))
}

/// A kind with its footprint scaled by `factor` (height kept).
fn scaled(kind: Kind, factor: f64) -> Kind {
    Kind {
        size: [kind.size[0] * factor, kind.size[1] * factor, kind.size[2]],
        ..kind
    }
}

/// A kind of either split that passes `filter`, its footprint scaled by 0.8–1.3.
pub(crate) fn random_kind(rng: &mut ChaCha8Rng, filter: impl Fn(&Kind) -> bool) -> Kind {
    let kinds: Vec<Kind> = all_kinds().copied().filter(|k| filter(k)).collect();
    scaled(pick(&kinds, rng), rng.random_range(0.8..1.3))
}

fn grown(aabb: &Aabb, gap: f64) -> Aabb {
    Aabb {
        mins: [aabb.mins[0] - gap, aabb.mins[1] - gap],
        maxs: [aabb.maxs[0] + gap, aabb.maxs[1] + gap],
    }
}

/// 0–`max` distractors of any kind but `other_than` (a shape's members' noun), placed clear of
/// everything.
fn add_distractors(
    pieces: &mut Vec<Piece>,
    placer: &mut Placer,
    max: usize,
    other_than: Option<&str>,
    rng: &mut ChaCha8Rng,
) -> Option<()> {
    for _ in 0..rng.random_range(0..=max) {
        let kind = random_kind(rng, |k| Some(k.noun) != other_than);
        let yaw = random_yaw(&kind, rng);
        let (center, _) = placer.place_anywhere(&kind, yaw, rng)?;
        pieces.push(Piece::fixed(kind, pick(TRAIN_COLORS, rng), yaw, center));
    }
    Some(())
}

/// The first draws of a generated relation example: a subject of any kind in a training colour,
/// still to be placed, and a reference of any kind placed anywhere on an empty table.
pub(crate) struct PairStart {
    pub(crate) placer: Placer,
    pub(crate) subject_kind: Kind,
    subject_color: Color,
    reference_kind: Kind,
    /// The training colours but the subject's, for the reference.
    reference_colors: Vec<Color>,
    reference_yaw: f64,
    reference_center: [f64; 2],
    pub(crate) reference_fp: Aabb,
}

impl PairStart {
    pub(crate) fn draw(rng: &mut ChaCha8Rng) -> Option<PairStart> {
        let reference_kind = random_kind(rng, |_| true);
        let subject_kind = random_kind(rng, |_| true);
        let subject_color = pick(TRAIN_COLORS, rng);
        let reference_colors = TRAIN_COLORS.iter().copied().filter(|c| *c != subject_color).collect();
        let mut placer = Placer::new(Workspace::default());
        let reference_yaw = random_yaw(&reference_kind, rng);
        let (reference_center, reference_fp) = placer.place_anywhere(&reference_kind, reference_yaw, rng)?;
        Some(PairStart {
            placer,
            subject_kind,
            subject_color,
            reference_kind,
            reference_colors,
            reference_yaw,
            reference_center,
            reference_fp,
        })
    }

    /// The subject at `subject_center` turned by `subject_yaw` and the reference (its colour drawn
    /// now), both fixed, and the placer that holds them.
    pub(crate) fn into_pieces(
        self,
        subject_yaw: f64,
        subject_center: [f64; 2],
        rng: &mut ChaCha8Rng,
    ) -> (Vec<Piece>, Placer) {
        let reference_color = pick(&self.reference_colors, rng);
        let pieces = vec![
            Piece::fixed(self.subject_kind, self.subject_color, subject_yaw, subject_center),
            Piece::fixed(
                self.reference_kind,
                reference_color,
                self.reference_yaw,
                self.reference_center,
            ),
        ];
        (pieces, self.placer)
    }
}

fn relation_draft(concept: &'static str, rng: &mut ChaCha8Rng) -> Option<Draft> {
    let mut start = PairStart::draw(rng)?;
    let subject_yaw = random_yaw(&start.subject_kind, rng);
    let reference_fp = start.reference_fp;
    let subject_center = start
        .placer
        .place(start.subject_kind.size_xy(), subject_yaw, rng, |_, fp| {
            relation_holds(concept, &grown(fp, RELATION_GAP_M), &reference_fp) == Some(true)
        })?;
    let (pieces, placer) = start.into_pieces(subject_yaw, subject_center, rng);
    pair_draft(concept, pieces, placer, rng)
}

/// The draft of `concept` between the first two `pieces` (the first moves), with distractors.
fn pair_draft(
    concept: &'static str,
    mut pieces: Vec<Piece>,
    mut placer: Placer,
    rng: &mut ChaCha8Rng,
) -> Option<Draft> {
    add_distractors(&mut pieces, &mut placer, 2, None, rng)?;
    Some(Draft {
        pieces,
        instruction: String::new(),
        truth: DraftTruth::Relations(vec![(concept, 0, 1)], Scoring::All),
        movable: vec![0],
    })
}

fn inside_draft(rng: &mut ChaCha8Rng) -> Option<Draft> {
    let containers: Vec<Kind> = all_kinds()
        .copied()
        .filter(|k| k.container)
        .chain(UNSEEN_CONTAINERS.iter().copied())
        .collect();
    let container_kind = scaled(pick(&containers, rng), rng.random_range(0.8..1.3));
    let item_kind = random_kind(rng, |k| !k.container && k.size[0].max(k.size[1]) < 0.08);
    let item_color = pick(TRAIN_COLORS, rng);
    let others: Vec<_> = TRAIN_COLORS.iter().copied().filter(|c| *c != item_color).collect();
    let mut placer = Placer::new(Workspace::default());
    let container_yaw = random_yaw(&container_kind, rng);
    let (container_center, container_fp) = placer.place_anywhere(&container_kind, container_yaw, rng)?;
    // The item stands wholly within the container's footprint, anywhere in it.
    let item_yaw = random_yaw(&item_kind, rng);
    let item_size = item_kind.size_xy();
    let half = footprint([0.0, 0.0], item_size, item_yaw).maxs;
    let (x0, x1) = (container_fp.mins[0] + half[0], container_fp.maxs[0] - half[0]);
    let (y0, y1) = (container_fp.mins[1] + half[1], container_fp.maxs[1] - half[1]);
    if x0 >= x1 || y0 >= y1 {
        return None;
    }
    let item_center = [rng.random_range(x0..x1), rng.random_range(y0..y1)];
    placer.occupied.push(footprint(item_center, item_size, item_yaw));
    let pieces = vec![
        Piece::fixed(item_kind, item_color, item_yaw, item_center),
        Piece::fixed(container_kind, pick(&others, rng), container_yaw, container_center),
    ];
    pair_draft("inside", pieces, placer, rng)
}

/// Members of one kind and colour at `goals`, if they fit the table apart, plus 0–1 distractor.
fn shape_draft(
    concept: &'static str,
    kind: Kind,
    yaws: &[f64],
    goals: &[[f64; 2]],
    rng: &mut ChaCha8Rng,
) -> Option<Draft> {
    let size = kind.size_xy();
    let fps: Vec<Aabb> = goals.iter().zip(yaws).map(|(g, y)| footprint(*g, size, *y)).collect();
    let workspace = Workspace::default();
    if !fps.iter().all(|f| workspace.contains_aabb(f))
        || fps
            .iter()
            .enumerate()
            .any(|(i, a)| fps[i + 1..].iter().any(|b| overlaps(a, b, CLEARANCE_M)))
    {
        return None;
    }
    let color = pick(TRAIN_COLORS, rng);
    let mut pieces: Vec<Piece> = goals
        .iter()
        .zip(yaws)
        .map(|(g, y)| Piece::fixed(kind, color, *y, *g))
        .collect();
    let mut placer = Placer::new(workspace);
    placer.occupied = fps;
    add_distractors(&mut pieces, &mut placer, 1, Some(kind.noun), rng)?;
    let n = goals.len();
    Some(Draft {
        pieces,
        instruction: String::new(),
        truth: DraftTruth::Shape(concept, (0..n).collect()),
        movable: (0..n).collect(),
    })
}

fn member_kind(rng: &mut ChaCha8Rng) -> (Kind, f64) {
    let kind = random_kind(rng, |k| !k.container);
    let diagonal = (kind.size[0].powi(2) + kind.size[1].powi(2)).sqrt();
    (kind, diagonal)
}

fn circle_draft(rng: &mut ChaCha8Rng) -> Option<Draft> {
    let n = rng.random_range(5..=7);
    let (kind, diagonal) = member_kind(rng);
    let yaws: Vec<f64> = (0..n).map(|_| random_yaw(&kind, rng)).collect();
    // Neighbours must stand apart: chord 2 r sin(π/n) ≥ diagonal + clearance.
    let r_min = ((diagonal + CLEARANCE_M) / (2.0 * (std::f64::consts::PI / n as f64).sin())).max(0.08);
    let r_max = 0.22f64.min(0.25 - 0.5 * diagonal - 0.005);
    if r_min >= r_max {
        return None;
    }
    let radius = rng.random_range(r_min..r_max);
    let workspace = Workspace::default();
    let margin = radius + 0.5 * diagonal;
    let center = [
        rng.random_range(workspace.x[0] + margin..workspace.x[1] - margin),
        rng.random_range(workspace.y[0] + margin..workspace.y[1] - margin),
    ];
    let phase = rng.random_range(0.0..std::f64::consts::TAU);
    let goals: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let angle = phase + std::f64::consts::TAU * i as f64 / n as f64;
            [center[0] + radius * angle.cos(), center[1] + radius * angle.sin()]
        })
        .collect();
    shape_draft("circle", kind, &yaws, &goals, rng)
}

fn line_draft(rng: &mut ChaCha8Rng) -> Option<Draft> {
    let n = rng.random_range(3..=6);
    let (kind, diagonal) = member_kind(rng);
    let yaws: Vec<f64> = (0..n).map(|_| random_yaw(&kind, rng)).collect();
    let s_min = diagonal + CLEARANCE_M;
    let s_max = 0.17f64.max(s_min + 0.01);
    let spacing = rng.random_range(s_min..s_max);
    let angle = rng.random_range(0.0..std::f64::consts::PI);
    let workspace = Workspace::default();
    let center = [
        rng.random_range(workspace.x[0]..workspace.x[1]),
        rng.random_range(workspace.y[0]..workspace.y[1]),
    ];
    let goals: Vec<[f64; 2]> = (0..n)
        .map(|i| {
            let t = spacing * (i as f64 - 0.5 * (n as f64 - 1.0));
            [center[0] + t * angle.cos(), center[1] + t * angle.sin()]
        })
        .collect();
    shape_draft("line", kind, &yaws, &goals, rng)
}
