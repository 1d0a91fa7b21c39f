//! `srem bench teach`: does teaching generalise? Two concepts the shipped library lacks (`near`, a
//! relation, and `triangle`, a shape) are taught from ten generated examples each, then planned in
//! episodes that compose them with built-in relations, scored by rules written for this check only.
//!
//! The taught concepts live in their own folder (`--taught`, e.g. `scenes/taught`), beside their
//! example sets; the library planned with is the shipped library plus that folder. A concept the
//! folder lacks is trained into it first, and its training wall time reported.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context as _;
use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use srem_eval::{NovelConcept, Split, novel_episode, novel_example_set, novel_verdict};
use srem_plan::{EbmPlanner, ExampleSet, Library, Planner as _, SamplerSettings};
use srem_train::TrainSettings;

use crate::library_files::{read_cards, shipped_library};

/// Examples per taught concept, as for the built-in ones.
pub const N_EXAMPLES: usize = 10;

/// Arguments of `srem bench teach`.
#[derive(Debug, clap::Args)]
pub(crate) struct TeachArgs {
    /// The folder of taught concepts and their example sets (created when missing; a temporary
    /// folder when absent, so everything is trained afresh).
    #[arg(long)]
    taught: Option<PathBuf>,
    /// Concepts, comma-separated.
    #[arg(long, default_value = "near,triangle")]
    concepts: String,
    /// Splits, comma-separated, or `all`.
    #[arg(long, default_value = "all")]
    split: String,
    /// Episodes per concept and split.
    #[arg(long, default_value_t = 50)]
    episodes: usize,
    /// Seed of the examples, the training and the episodes.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The library the taught concepts join (default: the shipped library).
    #[arg(long)]
    library: Option<PathBuf>,
    /// Train again even when the folder has the concept.
    #[arg(long)]
    retrain: bool,
    #[command(flatten)]
    sampler: crate::sampler_args::SamplerArgs,
}

/// The example set of a novel concept, as the generator draws it for `seed`.
pub fn novel_examples(concept: NovelConcept, seed: u64) -> anyhow::Result<ExampleSet> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x07a1_15e7);
    Ok(novel_example_set(concept, N_EXAMPLES, &mut rng)?)
}

/// The library in `base` (the shipped library when `None`) plus the concepts of `taught`.
pub fn library_with_taught(base: Option<&Path>, taught: &Path) -> anyhow::Result<Library> {
    let base = match base {
        Some(dir) => crate::library_files::load_library(Some(dir))?,
        None => shipped_library()?,
    };
    let mut concepts = base.concepts().to_vec();
    let extra = crate::library_files::load_library(Some(taught))?;
    for concept in extra.concepts() {
        concepts.retain(|c| c.card.name != concept.card.name);
        concepts.push(concept.clone());
    }
    Library::new(concepts).with_context(|| format!("the shipped library with {}", taught.display()))
}

/// How one concept and split did.
#[derive(Debug, Clone, Serialize)]
pub struct NovelScore {
    /// Episodes run.
    pub episodes: usize,
    /// Episodes where the novel concept, every built-in relation and the physical checks held.
    pub held: usize,
    /// Episodes where the novel concept held, by its rule.
    pub novel_held: usize,
    /// Episodes where every built-in relation held.
    pub relations_held: usize,
    /// Episodes with nothing overlapping or off the table.
    pub physical: usize,
}

/// Plans `n` episodes of `concept` in `split` with the energy planner and scores them.
pub fn score_novel(
    library: &Library,
    concept: NovelConcept,
    split: Split,
    n: usize,
    seed: u64,
    settings: SamplerSettings,
) -> anyhow::Result<NovelScore> {
    let planner = EbmPlanner::new(library.clone(), settings);
    let mut score = NovelScore {
        episodes: n,
        held: 0,
        novel_held: 0,
        relations_held: 0,
        physical: 0,
    };
    for index in 0..n {
        let episode = novel_episode(concept, split, index, seed)?;
        let goal = srem_plan::Instruction::read(&episode.instruction, library)
            .and_then(|instruction| instruction.ground(&episode.scene))
            .with_context(|| format!("episode {index}: {:?}", episode.instruction))?;
        let mut rng = ChaCha8Rng::seed_from_u64(settings.seed ^ index as u64);
        let layout = planner.plan(&episode.scene, &goal, &mut rng)?;
        let verdict = novel_verdict(&episode, &episode.scene.with_centers(&layout.centers))?;
        score.held += usize::from(verdict.all());
        score.novel_held += usize::from(verdict.novel);
        score.relations_held += usize::from(verdict.relations);
        score.physical += usize::from(verdict.physical);
    }
    Ok(score)
}

/// Trains a novel concept from its generated examples into `dir`, with the example set beside it;
/// returns the wall time in seconds.
pub fn teach_novel(dir: &Path, concept: NovelConcept, seed: u64) -> anyhow::Result<f64> {
    let set = novel_examples(concept, seed)?;
    let settings = TrainSettings {
        seed,
        threads: crate::training::train_threads(),
        ..TrainSettings::default()
    };
    let (mut trained, wall_s) = crate::training::train_with_bar(&set, &settings)?;
    crate::training::stamp_wall_time(&mut trained, wall_s);
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    crate::library_files::write_example_set(dir, &set)?;
    crate::library_files::write_concept_only(dir, &trained)?;
    Ok(wall_s)
}

pub(crate) fn run(args: &TeachArgs) -> anyhow::Result<()> {
    let concepts = args
        .concepts
        .split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| NovelConcept::from_name(s.trim()))
        .collect::<srem_plan::Result<Vec<_>>>()
        .context("in --concepts")?;
    let splits = crate::suite_args::parse_splits(&args.split)?;
    let temp;
    let dir = match &args.taught {
        Some(dir) => dir.clone(),
        None => {
            temp = TempDir::new()?;
            temp.0.clone()
        }
    };
    let have: Vec<String> = if dir.is_dir() {
        read_cards(&dir)?.into_iter().map(|c| c.name).collect()
    } else {
        Vec::new()
    };
    let mut training = Vec::new();
    for &concept in &concepts {
        if args.retrain || !have.iter().any(|n| n == concept.name()) {
            let wall_s = teach_novel(&dir, concept, args.seed)?;
            training.push((concept, wall_s));
        }
    }
    let library = library_with_taught(args.library.as_deref(), &dir)?;
    let settings = args.sampler.settings();
    let mut rows = Vec::new();
    for &concept in &concepts {
        for &split in &splits {
            let start = Instant::now();
            let score = score_novel(&library, concept, split, args.episodes, args.seed, settings)?;
            rows.push((concept, split, score, start.elapsed().as_secs_f64()));
        }
    }
    for (concept, wall_s) in &training {
        crate::outln!("trained {:<9} in {wall_s:>6.1} s", concept.name());
    }
    crate::outln!(
        "{:<9} {:<15} {:>8} {:>7} {:>9} {:>9} {:>9} {:>7}",
        "concept",
        "split",
        "episodes",
        "all %",
        "concept %",
        "built-in %",
        "physical %",
        "wall s"
    );
    for (concept, split, score, wall_s) in rows {
        let pct = |k: usize| 100.0 * k as f64 / score.episodes.max(1) as f64;
        crate::outln!(
            "{:<9} {:<15} {:>8} {:>7.1} {:>9.1} {:>9.1} {:>9.1} {:>7.1}",
            concept.name(),
            split.name(),
            score.episodes,
            pct(score.held),
            pct(score.novel_held),
            pct(score.relations_held),
            pct(score.physical),
            wall_s
        );
    }
    Ok(())
}

/// A folder removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new() -> anyhow::Result<Self> {
        let dir = std::env::temp_dir().join(format!("srem-teach-{}", std::process::id()));
        std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
        Ok(TempDir(dir))
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        std::fs::remove_dir_all(&self.0).ok();
    }
}
