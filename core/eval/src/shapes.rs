//! Shapes (facts §4.6: circle, line) and CLIPort's put-block-in-bowl.
//!
//! Shape goals follow the reference: a circle centred at (0.5, 0.0) m with radius 0.22, 0.17 or
//! 0.13 m, a line along world y at x = 0.5 m with spacing 0.17, 0.13 or 0.09 m, each keeping only
//! the sizes at which every member's footprint fits the table without overlapping its neighbours.

use rand::Rng as _;
use rand::seq::SliceRandom as _;
use rand_chacha::ChaCha8Rng;

use crate::catalog::{BLOCK, BOWL, Color, Kind, UNSEEN_CONTAINERS, UNSEEN_ITEMS, pick, plural, random_yaw};
use crate::draft::{Draft, DraftTruth, Piece};
use crate::episode::{Scoring, Split};
use crate::place::{CLEARANCE_M, Placer, footprint, overlaps};
use crate::relations::{split_colors, split_kinds};
use srem_plan::Workspace;

const CIRCLE_RADII_M: [f64; 3] = [0.22, 0.17, 0.13];
const LINE_SPACINGS_M: [f64; 3] = [0.17, 0.13, 0.09];
const SHAPE_CENTER: [f64; 2] = [0.5, 0.0];

/// Whether goal centres for members of `kind` (with these yaws) fit the table, apart.
fn fits(goals: &[[f64; 2]], kind: &Kind, yaws: &[f64]) -> bool {
    let fps: Vec<_> = goals
        .iter()
        .zip(yaws)
        .map(|(g, y)| footprint(*g, kind.size_xy(), *y))
        .collect();
    let workspace = Workspace::default();
    fps.iter().all(|f| workspace.contains_aabb(f))
        && fps
            .iter()
            .enumerate()
            .all(|(i, a)| fps[i + 1..].iter().all(|b| !overlaps(a, b, CLEARANCE_M)))
}

/// Members of one colour and kind with goal centres from `layouts` (the first that fits, in a
/// random order), a start layout and one distractor of another kind.
fn shape(
    concept: &'static str,
    split: Split,
    n_members: usize,
    layouts: &[Vec<[f64; 2]>],
    rng: &mut ChaCha8Rng,
) -> Option<Draft> {
    let colors = split_colors(split);
    let kinds: Vec<Kind> = split_kinds(split).iter().copied().filter(|k| !k.container).collect();
    let kind = pick(&kinds, rng);
    let color = pick(colors, rng);
    let yaws: Vec<f64> = (0..n_members).map(|_| random_yaw(&kind, rng)).collect();
    let mut order: Vec<usize> = (0..layouts.len()).collect();
    order.shuffle(rng);
    let goals = order
        .iter()
        .map(|&k| &layouts[k])
        .find(|g| fits(g, &kind, &yaws))?
        .clone();

    let mut goal_placer = Placer::new(Workspace::default());
    for (g, y) in goals.iter().zip(&yaws) {
        goal_placer.occupied.push(footprint(*g, kind.size_xy(), *y));
    }
    let others: Vec<Kind> = split_kinds(split)
        .iter()
        .copied()
        .filter(|k| k.noun != kind.noun)
        .collect();
    let distractor_kind = pick(&others, rng);
    let distractor_yaw = random_yaw(&distractor_kind, rng);
    let (distractor_center, distractor_fp) = goal_placer.place_anywhere(&distractor_kind, distractor_yaw, rng)?;

    let mut start_placer = Placer::new(Workspace::default());
    start_placer.occupied.push(distractor_fp);
    let mut pieces = Vec::with_capacity(n_members + 1);
    for (goal, yaw) in goals.iter().zip(&yaws) {
        let (start, _) = start_placer.place_anywhere(&kind, *yaw, rng)?;
        pieces.push(Piece::moving(kind, color, *yaw, start, *goal));
    }
    pieces.push(Piece::fixed(
        distractor_kind,
        pick(colors, rng),
        distractor_yaw,
        distractor_center,
    ));
    // The reference says "all" when the members have no colour; here one time in five the
    // members are named by their noun alone, which the distractor's other noun keeps unique.
    let named = if rng.random_bool(0.2) {
        "all".to_string()
    } else {
        color.name.to_string()
    };
    Some(Draft {
        instruction: format!("rearrange {named} {} into a {concept}", plural(kind.noun)),
        truth: DraftTruth::Shape(concept, (0..n_members).collect()),
        movable: (0..n_members).collect(),
        pieces,
    })
}

/// 5–7 members at angles 2πi/N (plus a random turn) on a circle about the table's centre.
pub(crate) fn circle(split: Split, rng: &mut ChaCha8Rng) -> Option<Draft> {
    let n = rng.random_range(5..=7);
    let phase = rng.random_range(0.0..std::f64::consts::TAU);
    let layouts: Vec<Vec<[f64; 2]>> = CIRCLE_RADII_M
        .iter()
        .map(|r| {
            (0..n)
                .map(|i| {
                    let angle = phase + std::f64::consts::TAU * i as f64 / n as f64;
                    [SHAPE_CENTER[0] + r * angle.cos(), SHAPE_CENTER[1] + r * angle.sin()]
                })
                .collect()
        })
        .collect();
    shape("circle", split, n, &layouts, rng)
}

/// 3–6 members evenly spaced along world y at x = 0.5 m, centred on the table.
pub(crate) fn line(split: Split, rng: &mut ChaCha8Rng) -> Option<Draft> {
    let n = rng.random_range(3..=6);
    let layouts: Vec<Vec<[f64; 2]>> = LINE_SPACINGS_M
        .iter()
        .map(|s| {
            (0..n)
                .map(|i| {
                    [
                        SHAPE_CENTER[0],
                        SHAPE_CENTER[1] + s * (i as f64 - 0.5 * (n as f64 - 1.0)),
                    ]
                })
                .collect()
        })
        .collect();
    shape("line", split, n, &layouts, rng)
}

/// 1–3 items of one colour into the one container of another colour, with 1–3 distractors
/// (items of other colours, containers of other colours). Seen splits use Ravens' blocks and
/// bowls; the unseen-object split stars or pyramids and plates or trays.
///
/// There is one container of the named colour, so "a green bowl" names exactly one object.
pub(crate) fn put_block_in_bowl(split: Split, rng: &mut ChaCha8Rng) -> Option<Draft> {
    let colors = split_colors(split);
    let (item_kind, container_kind) = match split {
        Split::UnseenObjects => (pick(UNSEEN_ITEMS, rng), pick(UNSEEN_CONTAINERS, rng)),
        Split::SeenColors | Split::UnseenColors => (BLOCK, BOWL),
    };
    let item_color = pick(colors, rng);
    let others: Vec<Color> = colors.iter().copied().filter(|c| *c != item_color).collect();
    let container_color = pick(&others, rng);
    let n_items = rng.random_range(1..=3);

    let mut goal_placer = Placer::new(Workspace::default());
    let container_yaw = random_yaw(&container_kind, rng);
    let (container_center, container_fp) = goal_placer.place_anywhere(&container_kind, container_yaw, rng)?;

    // Goals in the container: items side by side about its centre, as far apart as their
    // footprints need.
    let item_size = item_kind.size_xy();
    let yaws: Vec<f64> = (0..n_items).map(|_| random_yaw(&item_kind, rng)).collect();
    let widest = yaws
        .iter()
        .map(|y| footprint([0.0, 0.0], item_size, *y).size()[0].max(footprint([0.0, 0.0], item_size, *y).size()[1]))
        .fold(0.0, f64::max);
    let step = 0.5 * widest + 0.5 * CLEARANCE_M;
    let offsets: &[[f64; 2]] = match n_items {
        1 => &[[0.0, 0.0]],
        2 => &[[0.0, -1.0], [0.0, 1.0]],
        _ => &[[-1.0, -1.0], [-1.0, 1.0], [1.0, 0.0]],
    };
    let goals: Vec<[f64; 2]> = offsets
        .iter()
        .map(|o| [container_center[0] + step * o[0], container_center[1] + step * o[1]])
        .collect();
    let goal_fps: Vec<_> = goals
        .iter()
        .zip(&yaws)
        .map(|(g, y)| footprint(*g, item_size, *y))
        .collect();
    let inside = |fp: &srem_plan::Aabb| crate::truth::relation_holds("inside", fp, &container_fp) == Some(true);
    if !goal_fps.iter().all(inside) {
        return None;
    }

    // Items start outside every container; distractors keep clear of goals and starts.
    let mut start_placer = Placer::new(Workspace::default());
    start_placer.occupied.push(container_fp);
    let mut pieces = vec![Piece::fixed(
        container_kind,
        container_color,
        container_yaw,
        container_center,
    )];
    let mut starts = Vec::with_capacity(n_items);
    for yaw in &yaws {
        starts.push(start_placer.place(item_size, *yaw, rng, |_, _| true)?);
    }
    for ((start, goal), yaw) in starts.iter().zip(&goals).zip(&yaws) {
        pieces.push(Piece::moving(item_kind, item_color, *yaw, *start, *goal));
    }
    let mut all_placer = start_placer.clone();
    all_placer.occupied.extend(goal_fps);
    for _ in 0..rng.random_range(1..=3) {
        let (kind, color) = if rng.random_bool(0.5) {
            (item_kind, pick(&others, rng))
        } else {
            let other_containers: Vec<Color> = colors.iter().copied().filter(|c| *c != container_color).collect();
            (container_kind, pick(&other_containers, rng))
        };
        let yaw = random_yaw(&kind, rng);
        let (center, _) = all_placer.place_anywhere(&kind, yaw, rng)?;
        pieces.push(Piece::fixed(kind, color, yaw, center));
    }
    Some(Draft {
        instruction: format!(
            "put the {} {} in a {} {}",
            item_color.name,
            plural(item_kind.noun),
            container_color.name,
            container_kind.noun
        ),
        truth: DraftTruth::Relations((1..=n_items).map(|k| ("inside", k, 0)).collect(), Scoring::All),
        movable: (1..=n_items).collect(),
        pieces,
    })
}
