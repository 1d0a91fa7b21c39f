//! The benchmark's episode format: suites, splits, what the oracle scores (`Truth`), and the
//! seed mixing that makes every episode reproducible.
//!
//! Every episode is feasible: the generator keeps the goal layout it built (`Episode::witness`),
//! which satisfies the truth with every footprint in the workspace and no overlaps (except an
//! object inside its container). Planners never read the witness; tests score it.

use serde::{Deserialize, Serialize};

use srem_plan::{Error, Layout, Result, Scene};

/// A benchmark task family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Suite {
    /// "put the red cube to the left of the blue ring".
    Left,
    /// "... to the right of ...".
    Right,
    /// "... to the above of ..." (smaller world x: the concept `behind`).
    Behind,
    /// "... to the below of ..." (larger world x: the concept `front`).
    Front,
    /// 2–4 relations on one subject, joined by "and".
    CompOneStep,
    /// 3–5 objects, each the subject of one relation.
    CompGroup,
    /// 5–7 objects into a circle.
    Circle,
    /// 3–6 objects into a line.
    Line,
    /// CLIPort's "put the red blocks in a green bowl".
    PutBlockInBowl,
}

impl Suite {
    /// Every suite, in table order.
    pub const ALL: [Suite; 9] = [
        Suite::Left,
        Suite::Right,
        Suite::Behind,
        Suite::Front,
        Suite::CompOneStep,
        Suite::CompGroup,
        Suite::Circle,
        Suite::Line,
        Suite::PutBlockInBowl,
    ];

    /// The suite's name, as `--suite` takes it.
    pub fn name(self) -> &'static str {
        match self {
            Suite::Left => "left",
            Suite::Right => "right",
            Suite::Behind => "behind",
            Suite::Front => "front",
            Suite::CompOneStep => "comp-one-step",
            Suite::CompGroup => "comp-group",
            Suite::Circle => "circle",
            Suite::Line => "line",
            Suite::PutBlockInBowl => "put-block-in-bowl",
        }
    }

    /// The suite of a name; the benchmark words "above" and "below" name `behind` and `front`.
    pub fn from_name(name: &str) -> Result<Suite> {
        let name = name.trim().to_lowercase();
        let alias = match name.as_str() {
            "above" => "behind",
            "below" => "front",
            other => other,
        };
        Suite::ALL.into_iter().find(|s| s.name() == alias).ok_or_else(|| {
            let known: Vec<&str> = Suite::ALL.iter().map(|s| s.name()).collect();
            Error::invalid(format!(
                "unknown suite {name:?}; expected one of {} or all",
                known.join(", ")
            ))
        })
    }
}

/// Which colours and nouns a suite's episodes use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Split {
    /// TRAIN_COLORS, the reference's nouns.
    SeenColors,
    /// EVAL_COLORS (orange, purple, pink, white among them), the reference's nouns.
    UnseenColors,
    /// TRAIN_COLORS, nouns and sizes the reference never uses (star, pyramid, plate, box, mug, cone).
    UnseenObjects,
}

impl Split {
    /// Every split, in table order.
    pub const ALL: [Split; 3] = [Split::SeenColors, Split::UnseenColors, Split::UnseenObjects];

    /// The split's name, as `--split` takes it.
    pub fn name(self) -> &'static str {
        match self {
            Split::SeenColors => "seen-colors",
            Split::UnseenColors => "unseen-colors",
            Split::UnseenObjects => "unseen-objects",
        }
    }

    /// The split of a name.
    pub fn from_name(name: &str) -> Result<Split> {
        let name = name.trim().to_lowercase();
        Split::ALL.into_iter().find(|s| s.name() == name).ok_or_else(|| {
            Error::invalid(format!(
                "unknown split {name:?}; expected seen-colors, unseen-colors, unseen-objects or all"
            ))
        })
    }
}

/// One relation the episode asks for, by object ids.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TruthRelation {
    /// The concept ("left", "right", "behind", "front", "inside").
    pub concept: String,
    /// The object to be placed.
    pub subject: String,
    /// The object it is placed with respect to.
    pub reference: String,
}

/// How an episode's relations add up to its reward.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scoring {
    /// 1 when every relation holds, else 0 (single relations, comp-one-step, put-block-in-bowl).
    All,
    /// The fraction of relations that hold (comp-group).
    Fraction,
}

/// What an episode's goal is, for the oracle to score.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Truth {
    /// Relations between objects.
    Relations {
        /// In instruction order.
        relations: Vec<TruthRelation>,
        /// How they add up.
        scoring: Scoring,
    },
    /// A shape over a set of objects, scored by its spread.
    Shape {
        /// "circle" or "line".
        concept: String,
        /// The objects that form it.
        members: Vec<String>,
    },
}

impl Truth {
    /// Every object id the truth names.
    pub fn ids(&self) -> Vec<&str> {
        match self {
            Truth::Relations { relations, .. } => relations
                .iter()
                .flat_map(|r| [r.subject.as_str(), r.reference.as_str()])
                .collect(),
            Truth::Shape { members, .. } => members.iter().map(String::as_str).collect(),
        }
    }
}

/// One benchmark episode: a scene, an instruction, and what the oracle scores.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Episode {
    /// The task family.
    pub suite: Suite,
    /// Colours and nouns.
    pub split: Split,
    /// Position in the generated sequence.
    pub index: usize,
    /// The seed the episode was drawn from (already mixed with suite, split and index).
    pub seed: u64,
    /// The start layout.
    pub scene: Scene,
    /// What to do, in the reference's templates.
    pub instruction: String,
    /// What the oracle checks.
    pub truth: Truth,
    /// Ids of the objects the task lets move.
    pub movable: Vec<String>,
    /// A goal layout, built by the generator, that satisfies the truth and the physical
    /// constraints: the proof that the episode is feasible. Planners never read it.
    pub witness: Layout,
}

impl Episode {
    /// Reads an episode file and checks that its scene is valid and its ids are in it.
    pub fn from_json(text: &str) -> Result<Episode> {
        let episode: Episode = serde_json::from_str(text).map_err(|e| Error::json("episode", &e))?;
        episode.scene.validate()?;
        for id in episode
            .truth
            .ids()
            .into_iter()
            .chain(episode.movable.iter().map(String::as_str))
        {
            if episode.scene.index_of(id).is_none() {
                return Err(Error::field(
                    "episode",
                    "truth",
                    format!("no object with id {id:?} in the scene"),
                ));
            }
        }
        if episode.witness.centers.len() != episode.scene.objects.len() {
            return Err(Error::field(
                "episode",
                "witness.centers",
                "expected one centre per object of the scene",
            ));
        }
        Ok(episode)
    }

    /// The episode as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The scene with the witness layout applied.
    pub fn witness_scene(&self) -> Scene {
        self.scene.with_centers(&self.witness.centers)
    }
}

/// The seed of episode `index` of a suite and split under the run seed `seed` (splitmix64 mixing,
/// so neighbouring indices and seeds give unrelated episodes).
pub fn episode_seed(suite: Suite, split: Split, index: usize, seed: u64) -> u64 {
    let suite_idx = Suite::ALL.iter().position(|s| *s == suite).unwrap_or(0) as u64;
    let split_idx = Split::ALL.iter().position(|s| *s == split).unwrap_or(0) as u64;
    let mut z = seed ^ (suite_idx << 56) ^ (split_idx << 48) ^ (index as u64);
    for _ in 0..2 {
        z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
    }
    z
}
