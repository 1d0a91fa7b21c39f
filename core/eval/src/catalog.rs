//! The objects and colours the benchmark generators draw from (facts §4.2), and the nouns and
//! sizes of the unseen-object split.
//!
//! Sizes are full extents (x, y, z) in metres. Seen objects follow the reference's declarations:
//! ring 0.04 × 0.04 × 0.02, cube 0.04 × 0.04 × 0.02, cylinder of radius 0.04 (Ø 0.08) and length
//! 0.04; the bowl is Ravens' declared 0.12 m bowl with SREM's 1.25 mesh scale, 0.15 m across.

use rand::Rng as _;
use rand::seq::IndexedRandom as _;
use rand_chacha::ChaCha8Rng;

/// One kind of object: its noun, size and whether it looks the same at any yaw.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Kind {
    pub(crate) noun: &'static str,
    pub(crate) size: [f64; 3],
    /// Round objects keep yaw 0: their footprint is their disc's bounds at any turn.
    pub(crate) round: bool,
    /// Things other objects are put into (bowl, plate, tray).
    pub(crate) container: bool,
}

impl Kind {
    /// Extents of its footprint at yaw 0 along x and y, metres.
    pub(crate) fn size_xy(&self) -> [f64; 2] {
        [self.size[0], self.size[1]]
    }
}

const fn kind(noun: &'static str, size: [f64; 3], round: bool, container: bool) -> Kind {
    Kind {
        noun,
        size,
        round,
        container,
    }
}

/// The four object types of the relation, composition and shape benchmarks.
pub(crate) const SEEN_KINDS: &[Kind] = &[
    kind("ring", [0.04, 0.04, 0.02], true, false),
    kind("cube", [0.04, 0.04, 0.02], false, false),
    kind("cylinder", [0.08, 0.08, 0.04], true, false),
    kind("bowl", [0.15, 0.15, 0.05], true, true),
];

/// Nouns the seen splits never use, with their own sizes.
pub(crate) const UNSEEN_KINDS: &[Kind] = &[
    kind("star", [0.05, 0.05, 0.02], false, false),
    kind("pyramid", [0.05, 0.05, 0.04], false, false),
    kind("plate", [0.16, 0.16, 0.01], true, true),
    kind("box", [0.07, 0.05, 0.05], false, false),
    kind("mug", [0.06, 0.06, 0.08], true, false),
    kind("cone", [0.05, 0.05, 0.06], true, false),
];

/// The CLIPort put-block-in-bowl objects (Ravens: 0.04 m blocks).
pub(crate) const BLOCK: Kind = kind("block", [0.04, 0.04, 0.04], false, false);
/// The bowl of put-block-in-bowl.
pub(crate) const BOWL: Kind = SEEN_KINDS[3];
/// Containers of the unseen-object split of put-block-in-bowl.
pub(crate) const UNSEEN_CONTAINERS: &[Kind] = &[
    kind("plate", [0.16, 0.16, 0.01], true, true),
    kind("tray", [0.18, 0.12, 0.02], false, true),
];
/// Small things of the unseen-object split of put-block-in-bowl.
pub(crate) const UNSEEN_ITEMS: &[Kind] = &[
    kind("star", [0.05, 0.05, 0.02], false, false),
    kind("pyramid", [0.05, 0.05, 0.04], false, false),
];

/// A colour word and its display colour (`utils/transporter_utils.py::COLORS`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Color {
    pub(crate) name: &'static str,
    pub(crate) rgb: [u8; 3],
}

const fn color(name: &'static str, rgb: [u8; 3]) -> Color {
    Color { name, rgb }
}

/// TRAIN_COLORS.
pub(crate) const TRAIN_COLORS: &[Color] = &[
    color("blue", [78, 121, 167]),
    color("red", [255, 87, 89]),
    color("green", [89, 169, 79]),
    color("yellow", [237, 201, 72]),
    color("brown", [156, 117, 95]),
    color("gray", [186, 176, 172]),
    color("cyan", [118, 183, 178]),
];

/// EVAL_COLORS.
pub(crate) const EVAL_COLORS: &[Color] = &[
    color("blue", [78, 121, 167]),
    color("red", [255, 87, 89]),
    color("green", [89, 169, 79]),
    color("orange", [242, 142, 43]),
    color("purple", [176, 122, 161]),
    color("pink", [255, 157, 167]),
    color("white", [255, 255, 255]),
];

/// Every kind either split uses, for example sets that should cover all sizes.
pub(crate) fn all_kinds() -> impl Iterator<Item = &'static Kind> {
    SEEN_KINDS.iter().chain(UNSEEN_KINDS.iter())
}

/// The English plural of a noun, by the regular rules ("box" → "boxes", "cube" → "cubes").
pub(crate) fn plural(noun: &str) -> String {
    if ["s", "x", "z", "ch", "sh"].iter().any(|e| noun.ends_with(e)) {
        format!("{noun}es")
    } else if noun.ends_with('y') && !noun.ends_with("ay") && !noun.ends_with("ey") && !noun.ends_with("oy") {
        format!("{}ies", &noun[..noun.len() - 1])
    } else {
        format!("{noun}s")
    }
}

/// A yaw for an object of this kind: 0 for round ones, uniform in [0, 2π) otherwise (as the
/// reference's `get_random_pose`).
pub(crate) fn random_yaw(kind: &Kind, rng: &mut ChaCha8Rng) -> f64 {
    if kind.round {
        0.0
    } else {
        rng.random_range(0.0..std::f64::consts::TAU)
    }
}

/// A uniformly chosen element; the lists here are never empty.
pub(crate) fn pick<T: Copy>(items: &[T], rng: &mut ChaCha8Rng) -> T {
    *items.choose(rng).unwrap_or(&items[0])
}
