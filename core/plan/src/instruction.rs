//! The one door from text to plan: an instruction read with a library's words and grounded with
//! the same library as the judge of its referring expressions, then planned by the energy planner.
//!
//! Every caller (the page, `srem plan`, `srem parse`, the benchmark and the benches) goes through
//! here, so they all read and ground an instruction alike: "the cube left of the bowl" is judged
//! by the library's own `left`, never refused for want of a judge.

use crate::ebm_planner::EbmPlanner;
use crate::error::Error;
use crate::error::Result;
use crate::goal::Goal;
use crate::ground::{ground_phrase_with, ground_with};
use crate::library::Library;
use crate::parse::parse_readings;
use crate::plan::Plan;
use crate::program::{NounPhrase, Program};
use crate::program::{Predicate, Span};
use crate::sample::{FrameSink, SamplerSettings};
use crate::scene::Scene;

/// An instruction read with a library's lexicon; it grounds with that library as the judge.
#[derive(Debug, Clone)]
pub struct Instruction<'l> {
    text: String,
    program: Program,
    /// The other reading, if the text has two ([`parse_readings`]).
    other: Option<Program>,
    library: &'l Library,
}

impl<'l> Instruction<'l> {
    /// Reads `text` with the library's lexicon (`Error::Parse` with span and suggestions).
    pub fn read(text: &str, library: &'l Library) -> Result<Self> {
        let mut readings = parse_readings(text, library.lexicon())?.into_iter();
        let program = readings
            .next()
            .ok_or_else(|| Error::invalid("the instruction has no reading"))?;
        Ok(Instruction {
            text: text.to_string(),
            program,
            other: readings.next(),
            library,
        })
    }

    /// The text as read.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// What the instruction asks for.
    pub fn program(&self) -> &Program {
        &self.program
    }

    /// The program, without the library.
    pub fn into_program(self) -> Program {
        self.program
    }

    /// The goal in `scene`: noun phrases to object indices, relations of phrases judged by the library.
    pub fn ground(&self, scene: &Scene) -> Result<Goal> {
        self.reading(scene).map(|(_, goal)| goal)
    }

    /// The reading that grounds in `scene`, with its goal. When the text has two readings
    /// ("put the cube in front of the bowl into the box"), the one that grounds is taken; when both
    /// ground to different goals the instruction is refused with both, each as a rewording that
    /// has only that reading (the "did you mean" suggestions); when neither does, the first's error.
    pub fn reading(&self, scene: &Scene) -> Result<(&Program, Goal)> {
        let first = ground_with(&self.program, scene, self.library);
        let Some(other) = &self.other else {
            return first.map(|goal| (&self.program, goal));
        };
        match (first, ground_with(other, scene, self.library)) {
            (Ok(a), Ok(b)) if a != b => Err(self.two_readings(other)),
            (Ok(a), _) => Ok((&self.program, a)),
            (Err(_), Ok(b)) => Ok((other, b)),
            (Err(e), Err(_)) => Err(e),
        }
    }

    /// The refusal of a text whose two readings ground to different goals.
    fn two_readings(&self, other: &Program) -> Error {
        // The relation the second reading puts in its subject, and the predicate after it.
        let described = other.predicates.iter().find_map(|p| match p {
            Predicate::Relation { subject, span, .. } => subject.relations.last().map(|r| (r.span, *span)),
            Predicate::Shape { members, span, .. } => members.relations.last().map(|r| (r.span, *span)),
        });
        let Some((relation, predicate)) = described else {
            return Error::invalid(format!("{:?} has two readings; say it another way", self.text));
        };
        let insert = |at: usize, words: &str| format!("{}{words}{}", &self.text[..at], &self.text[at..]);
        let both = insert(predicate.start, "and ");
        let described_text = insert(relation.start, "that is ");
        Error::Parse {
            span: Span::new(0, self.text.len()),
            message: format!(
                "two readings move differently: {:?} (both relations) or {:?} (the first describes the object); say which",
                both, described_text
            ),
            suggestions: vec![both, described_text],
        }
    }

    /// One of the program's noun phrases grounded in `scene`, as [`Instruction::ground`] grounds it.
    pub fn ground_phrase(&self, phrase: &NounPhrase, scene: &Scene) -> Result<Vec<usize>> {
        ground_phrase_with(phrase, scene, self.library)
    }

    /// Read and grounded in `scene`: what [`Grounded::plan`] plans.
    pub fn grounded(self, scene: &Scene) -> Result<Grounded> {
        let (program, goal) = self.reading(scene)?;
        let program = program.clone();
        Ok(Grounded {
            instruction: self.text,
            program,
            goal,
        })
    }
}

/// An instruction read and grounded in a scene, not yet planned.
#[derive(Debug, Clone, PartialEq)]
pub struct Grounded {
    /// The instruction's text.
    pub instruction: String,
    /// What it asks for.
    pub program: Program,
    /// Its terms over the scene's object indices.
    pub goal: Goal,
}

impl Grounded {
    /// Plans the goal in `scene` (the scene it was grounded in) with the energy planner over
    /// `library` and `settings`, its random draws from `settings.rng()`. `Ok(None)` once
    /// `should_stop` answers true; `sink` gets the leading chain's frames while the sampler runs.
    pub fn plan(
        self,
        scene: &Scene,
        library: &Library,
        settings: &SamplerSettings,
        should_stop: &dyn Fn() -> bool,
        sink: &mut dyn FrameSink,
    ) -> Result<Option<Planned>> {
        let planner = EbmPlanner::new(library.clone(), *settings);
        let Some(plan) = planner.plan_goal(scene, &self.program, &self.goal, &mut settings.rng(), should_stop, sink)?
        else {
            return Ok(None);
        };
        Ok(Some(Planned {
            instruction: self.instruction,
            goal: self.goal,
            plan,
        }))
    }
}

/// A planned instruction: the plan, and the grounded goal it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Planned {
    /// The instruction's text.
    pub instruction: String,
    /// The grounded goal (object indices), for landscapes, recordings and judging an execution.
    pub goal: Goal,
    /// The plan (its `program` is the instruction's); its JSON is docs/formats.md's `srem plan --json` contract.
    pub plan: Plan,
}

/// Reads, grounds and plans `text` in `scene` with `library` and `settings`: the one door from
/// text to plan. `Ok(None)` once `should_stop` answers true.
pub fn plan_instruction(
    scene: &Scene,
    text: &str,
    library: &Library,
    settings: &SamplerSettings,
    should_stop: &dyn Fn() -> bool,
    sink: &mut dyn FrameSink,
) -> Result<Option<Planned>> {
    Instruction::read(text, library)?
        .grounded(scene)?
        .plan(scene, library, settings, should_stop, sink)
}
