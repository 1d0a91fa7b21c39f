//! `srem-core`: the planning library of SREM Workbench.
//!
//! The one-way pipeline: instruction ─`parse`▶ `Program` ─`ground`(Scene)▶ `Goal` ─sample▶ `Layout`
//! ─plan▶ pick-and-place actions. Every noun is plain serde data.
//!
//! `core` never touches sockets, files or the terminal; every random draw comes from a seeded RNG
//! passed in, so the same inputs and seed give the same result.
#![warn(missing_docs)]

mod actions;
mod baseline;
mod bench;
mod concept;
mod ebm_planner;
mod energy;
mod error;
mod examples;
mod geometry;
mod goal;
mod ground;
mod landscape;
mod lexicon;
mod library;
mod metrics;
mod parse;
mod planner;
mod program;
mod sample;
mod scene;
mod train;
mod truth;

pub use actions::{MOVED_TOLERANCE_M, PickPlace, Place, moved_objects, plan_actions};
pub use baseline::{InitialPlanner, SequentialPlanner};
pub use bench::{
    Episode, NovelConcept, NovelEpisode, NovelVerdict, Phrasing, Scoring, Split, Suite, Truth, TruthRelation,
    episode_seed, example_set, generate, natural_instruction, near_holds, novel_episode, novel_episode_holds,
    novel_example_set, novel_verdict, triangle_holds,
};
pub use concept::ConceptCard;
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
pub use metrics::{Score, is_physical, relation_fraction, reward};
pub use parse::parse;
pub use planner::Planner;
pub use program::{NounPhrase, PhraseRelation, Predicate, Program, Quantifier, SizeWord, Span};
pub use sample::{
    ChainEnd, ChainStart, Frame, SampleResult, SamplerSettings, TermModel, TermReport, sample, sample_until,
};
pub use scene::{Object, Scene, Workspace};
pub use train::{
    SAMPLES_EVERY_STEPS, SampleBox, SampleRole, TrainProgress, TrainSettings, TrainedConcept, train_concept,
    weights_file_name,
};
pub use truth::{
    INSIDE_AREA_RATIO, SPREAD_FULL_M, SPREAD_ZERO_M, has_oracle, relation_holds, shape_reward, shape_spread_m,
};
