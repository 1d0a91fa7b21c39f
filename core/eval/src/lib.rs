//! `srem-eval`: the benchmark of SREM Workbench, kept apart from the planner so that no oracle can
//! reach it: seeded episode generators following the reference's rules, the example sets the
//! shipped library is trained from, the oracle truth tests, Task Progress / Completion, and the
//! `initial` and `sequential` baselines (the latter an oracle controller by definition).
#![warn(missing_docs)]

mod baseline;
mod catalog;
mod draft;
mod episode;
mod evaluate;
mod example_sets;
mod generate;
mod metrics;
mod phrasing;
mod place;
mod relations;
mod shapes;
mod taught;
mod truth;

pub use baseline::{InitialPlanner, SequentialPlanner};
pub use episode::{Episode, Scoring, Split, Suite, Truth, TruthRelation, episode_seed};
pub use evaluate::{
    Episodes, Executed, ExecutedRow, Executor, GoalTerms, LoopCheck, Perceiver, Row, Seen, evaluate, evaluate_executed,
    evaluate_seen, read_episode,
};
pub use example_sets::example_set;
pub use generate::generate;
pub use metrics::{FailureDetection, Score, is_physical, relation_fraction, reward, reward_on_table};
pub use phrasing::{Phrasing, natural_instruction};
pub use taught::{
    NovelConcept, NovelEpisode, NovelVerdict, near_holds, novel_episode, novel_episode_holds, novel_example_set,
    novel_verdict, triangle_holds,
};
pub use truth::{
    INSIDE_AREA_RATIO, SPREAD_FULL_M, SPREAD_ZERO_M, has_oracle, relation_holds, shape_reward, shape_spread_m,
};
