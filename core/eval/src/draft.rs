//! A task being drawn: objects with start and goal centres and roles by position, turned into a
//! scene with shuffled ids once every placement succeeded, and checked before it is handed out.

use rand::seq::SliceRandom as _;
use rand_chacha::ChaCha8Rng;

use crate::catalog::{Color, Kind};
use crate::episode::{Scoring, Truth, TruthRelation};
use srem_plan::Layout;
use srem_plan::{Object, Scene, Workspace};

/// One object of a draft.
#[derive(Debug, Clone)]
pub(crate) struct Piece {
    pub(crate) kind: Kind,
    pub(crate) color: Color,
    pub(crate) yaw: f64,
    pub(crate) start: [f64; 2],
    pub(crate) goal: [f64; 2],
}

impl Piece {
    /// An object that does not move: its goal is its start.
    pub(crate) fn fixed(kind: Kind, color: Color, yaw: f64, center: [f64; 2]) -> Self {
        Piece {
            kind,
            color,
            yaw,
            start: center,
            goal: center,
        }
    }

    /// An object that moves from `start` to `goal`.
    pub(crate) fn moving(kind: Kind, color: Color, yaw: f64, start: [f64; 2], goal: [f64; 2]) -> Self {
        Piece {
            kind,
            color,
            yaw,
            start,
            goal,
        }
    }

    pub(crate) fn size_xy(&self) -> [f64; 2] {
        self.kind.size_xy()
    }

    /// "red cube".
    pub(crate) fn phrase(&self) -> String {
        format!("{} {}", self.color.name, self.kind.noun)
    }
}

/// The truth by piece index.
#[derive(Debug, Clone)]
pub(crate) enum DraftTruth {
    Relations(Vec<(&'static str, usize, usize)>, Scoring),
    Shape(&'static str, Vec<usize>),
}

/// A complete draft: pieces, instruction, truth and movers by piece index.
#[derive(Debug, Clone)]
pub(crate) struct Draft {
    pub(crate) pieces: Vec<Piece>,
    pub(crate) instruction: String,
    pub(crate) truth: DraftTruth,
    pub(crate) movable: Vec<usize>,
}

/// A finished task, by object id.
#[derive(Debug, Clone)]
pub(crate) struct Task {
    pub(crate) scene: Scene,
    pub(crate) instruction: String,
    pub(crate) truth: Truth,
    pub(crate) movable: Vec<String>,
    pub(crate) witness: Layout,
}

/// Shuffles the pieces into scene order, names them `o1`, `o2`, … and builds the scene, the
/// witness layout and the truth by id.
pub(crate) fn finish(draft: Draft, rng: &mut ChaCha8Rng) -> Task {
    let mut order: Vec<usize> = (0..draft.pieces.len()).collect();
    order.shuffle(rng);
    let mut id_of = vec![String::new(); draft.pieces.len()];
    let mut objects = Vec::with_capacity(order.len());
    let mut witness = Vec::with_capacity(order.len());
    for (k, &piece_idx) in order.iter().enumerate() {
        let piece = &draft.pieces[piece_idx];
        let id = format!("o{}", k + 1);
        id_of[piece_idx] = id.clone();
        objects.push(Object {
            id,
            category: piece.kind.noun.to_string(),
            color: piece.color.name.to_string(),
            rgb: Some(piece.color.rgb),
            size: piece.kind.size,
            position: [piece.start[0], piece.start[1], 0.5 * piece.kind.size[2]],
            yaw: piece.yaw,
        });
        witness.push(piece.goal);
    }
    let truth = match draft.truth {
        DraftTruth::Relations(relations, scoring) => Truth::Relations {
            relations: relations
                .into_iter()
                .map(|(concept, s, r)| TruthRelation {
                    concept: concept.to_string(),
                    subject: id_of[s].clone(),
                    reference: id_of[r].clone(),
                })
                .collect(),
            scoring,
        },
        DraftTruth::Shape(concept, members) => {
            let mut ids: Vec<String> = members.iter().map(|&m| id_of[m].clone()).collect();
            ids.sort_by_key(|id| id[1..].parse::<usize>().unwrap_or(0));
            Truth::Shape {
                concept: concept.to_string(),
                members: ids,
            }
        }
    };
    let mut movable: Vec<String> = draft.movable.iter().map(|&m| id_of[m].clone()).collect();
    movable.sort_by_key(|id| id[1..].parse::<usize>().unwrap_or(0));
    movable.dedup();
    Task {
        scene: Scene {
            version: 1,
            workspace: Workspace::default(),
            objects,
        },
        instruction: draft.instruction,
        truth,
        movable,
        witness: Layout { centers: witness },
    }
}
