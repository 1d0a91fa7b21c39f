//! `srem-core`: the planning library of SREM Workbench.
//!
//! The one-way pipeline: instruction ─`parse`▶ `Program` ─`ground`(Scene)▶ `Goal` ─sample▶ `Layout`
//! ─plan▶ pick-and-place actions. Every noun is plain serde data.
//!
//! `core` never touches sockets, files or the terminal; every random draw comes from a seeded RNG
//! passed in, so the same inputs and seed give the same result.
#![warn(missing_docs)]

mod actions;
mod concept;
mod ebm_planner;
pub mod energy;
mod error;
mod examples;
mod geometry;
mod goal;
mod ground;
mod landscape;
mod lexicon;
mod library;
mod parse;
mod planner;
mod program;
mod sample;
mod scene;

pub use actions::{MOVED_TOLERANCE_M, PickPlace, Place, moved_objects, plan_actions};
pub use concept::{ConceptCard, weights_file_name};
pub use ebm_planner::EbmPlanner;
pub use energy::{BoxPair, ConceptEnergy, RelationEnergy, ShapeEnergy};
pub use error::{Error, Result};
pub use examples::{Example, ExampleSet, is_concept_name};
pub use geometry::Aabb;
pub use goal::{Goal, Layout, Term};
pub use ground::{RelationJudge, ground, ground_phrase, ground_phrase_with, ground_with, singular};
pub use landscape::{Landscape, LandscapeQuery, landscape};
pub use lexicon::{ConceptKind, Lexicon, LexiconEntry, normalize_words};
pub use library::{Concept, Library};
pub use parse::parse;
pub use planner::Planner;
pub use program::{NounPhrase, PhraseRelation, Predicate, Program, Quantifier, SizeWord, Span};
pub use sample::{
    ChainEnd, ChainStart, Frame, SampleResult, SamplerSettings, TermModel, TermReport, sample, sample_until,
};
pub use scene::{Object, Scene, Workspace};
