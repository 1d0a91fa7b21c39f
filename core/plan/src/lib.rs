//! `srem-plan`: the planning library of SREM Workbench.
//!
//! The one-way pipeline: instruction ─`parse`▶ `Program` ─`ground`(Scene)▶ `Goal` ─sample▶ `Layout`
//! ─plan▶ pick-and-place actions, gathered in one `Plan`. Every noun is plain serde data.
//! Callers go from text to plan through one door, [`plan_instruction`] (or its steps,
//! [`Instruction`] and [`Grounded`]), which grounds with the library as the relation judge.
//!
//! `core` never touches sockets, files or the terminal; every random draw comes from a seeded RNG
//! passed in, so the same inputs and seed give the same result.
#![warn(missing_docs)]

mod actions;
mod concept;
mod conflicts;
mod ebm_planner;
pub mod energy;
mod error;
mod examples;
mod geometry;
mod goal;
mod ground;
mod instruction;
mod landscape;
mod lexicon;
mod library;
mod parse;
mod plan;
mod planner;
mod program;
mod sample;
mod scene;
mod spelling;
mod term_models;
mod wordnet;

pub use actions::{MOVED_TOLERANCE_M, PickPlace, Place, moved_objects, plan_actions};
pub use concept::{Calibration, ConceptCard, TrainingFigures, weights_file_name};
pub use conflicts::{MAX_CHECKED_PAIRS, find_conflicts};
pub use ebm_planner::EbmPlanner;
pub use energy::{BoxPair, ConceptEnergy, RelationEnergy, ShapeEnergy};
pub use error::{Error, Result};
pub use examples::{Example, ExampleSet, is_concept_name};
pub use geometry::Aabb;
pub use goal::{Goal, Layout, Term, TermConflict};
pub use ground::{RelationJudge, ground, ground_phrase, ground_phrase_with, ground_with, singular};
pub use instruction::{Grounded, Instruction, Planned, plan_instruction};
pub use landscape::{Landscape, LandscapeQuery, landscape};
pub use lexicon::{ConceptKind, Lexicon, LexiconEntry, normalize_words};
pub use library::{Concept, Library};
pub use parse::{parse, parse_readings};
pub use plan::{GoalLayout, ObjectPose, Plan};
pub use planner::Planner;
pub use program::{Ignored, NounPhrase, PhraseRelation, Predicate, Program, Quantifier, SizeWord, Span};
pub use sample::{
    ChainEnd, ChainStart, Frame, FrameSink, LiveFrame, MAX_RELATION_PAIRS, MAX_SHAPE_MEMBERS, MAX_TERMS,
    MAX_TRAJECTORY_VALUES, NoFrames, SampleResult, SampleWork, SamplerSettings, TermModel, TermVerdict, judge_terms,
    sample, sample_until, sample_watched,
};
pub use scene::{Object, Scene, Workspace};
pub use term_models::term_models;
