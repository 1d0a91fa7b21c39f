//! The benchmark's natural phrasing (`srem bench run --phrasing natural`) says what the canonical
//! wording says: every paraphrase parses to the same program and grounds to the same goal.

use proptest::prelude::*;
use srem_eval::{Split, Suite, generate, natural_instruction};
use srem_plan::{Lexicon, ground, parse};

use crate::bench::every_suite_and_split;
use crate::corpus::compact_program;

fn lexicon() -> Lexicon {
    srem::library_files::shipped_library().unwrap().lexicon().clone()
}

/// Panics unless the natural wording of the episode, with `phrasing_seed`, parses and grounds as
/// the canonical one does.
fn check(lexicon: &Lexicon, suite: Suite, split: Split, index: usize, phrasing_seed: u64) {
    let episode = generate(suite, split, index, 0).unwrap();
    let natural = natural_instruction(&episode.instruction, phrasing_seed);
    let canonical = parse(&episode.instruction, lexicon).unwrap();
    let reworded = parse(&natural, lexicon).unwrap_or_else(|e| panic!("{natural:?}: {e}"));
    assert_eq!(
        compact_program(&reworded),
        compact_program(&canonical),
        "{natural:?} vs {:?}",
        episode.instruction
    );
    assert_eq!(
        ground(&reworded, &episode.scene).unwrap(),
        ground(&canonical, &episode.scene).unwrap(),
        "{natural:?}"
    );
}

#[test]
fn every_suite_reworded_gives_the_canonical_program() {
    let lexicon = lexicon();
    for (suite, split, index) in every_suite_and_split(0..8) {
        check(&lexicon, suite, split, index, index as u64);
    }
}

#[test]
fn the_rewording_is_seeded_and_varies() {
    let episode = generate(Suite::CompOneStep, Split::ALL[0], 3, 0).unwrap();
    let a = natural_instruction(&episode.instruction, 7);
    assert_eq!(a, natural_instruction(&episode.instruction, 7));
    let distinct: std::collections::BTreeSet<String> =
        (0..20).map(|s| natural_instruction(&episode.instruction, s)).collect();
    assert!(distinct.len() > 10, "{distinct:?}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]
    #[test]
    fn paraphrases_parse_to_the_canonical_program(
        suite in proptest::sample::select(Suite::ALL.to_vec()),
        split in proptest::sample::select(Split::ALL.to_vec()),
        index in 0usize..400,
        phrasing_seed in any::<u64>(),
    ) {
        check(&lexicon(), suite, split, index, phrasing_seed);
    }
}

/// How many natural phrasings read as their canonical wording over many episodes of every suite
/// and split (three phrasings each), printed: parsing is where the two wordings could differ.
#[test]
fn natural_phrasings_of_every_suite_agree_with_the_canonical_wording() {
    let lexicon = lexicon();
    let (mut n, mut same) = (0, 0);
    for (suite, split, index) in every_suite_and_split(0..40) {
        let episode = generate(suite, split, index, 0).unwrap();
        let canonical = compact_program(&parse(&episode.instruction, &lexicon).unwrap());
        for seed in 0..3 {
            let natural = natural_instruction(&episode.instruction, seed * 1000 + index as u64);
            n += 1;
            if parse(&natural, &lexicon).is_ok_and(|p| compact_program(&p) == canonical) {
                same += 1;
            }
        }
    }
    println!("natural phrasings reading as the canonical wording: {same} of {n}");
    assert_eq!(same, n);
}
