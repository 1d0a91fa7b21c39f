//! The shipped library's planning quality, guarded: a fixed set of generated episodes per suite and
//! split, planned with the shipped concepts and scored by the oracle, must stay above floors a few
//! points under the figures the library reaches today. A change that breaks a concept, the
//! sampler or the grounding fails here, not in a benchmark nobody ran.

use srem_eval::{Split, Suite, evaluate};
use srem_plan::{EbmPlanner, SamplerSettings};

/// Episodes per suite and split: a single episode moves a figure by 3.3 points.
const EPISODES: usize = 30;

/// The lowest Task Progress (and Task Completion) accepted per suite, in %. Today's figures at
/// 100 episodes are 99–100 for the relations and comp-one-step, 99.5–99.8 / 98–99 for
/// comp-group, 98.7–100 for the shapes and 94–100 for put-block-in-bowl (docs/training.md).
fn floors(suite: Suite) -> (f64, f64) {
    match suite {
        Suite::CompGroup => (93.0, 85.0),
        Suite::PutBlockInBowl => (85.0, 85.0),
        Suite::Circle | Suite::Line => (90.0, 80.0),
        _ => (90.0, 90.0),
    }
}

#[test]
fn the_shipped_library_plans_every_suite_above_its_floor() {
    let library = srem::library_files::shipped_library().expect("the shipped library loads");
    let planner = EbmPlanner::new(library.clone(), SamplerSettings::default());
    let mut failures = Vec::new();
    let mut table = String::new();
    for suite in Suite::ALL {
        let (tp_floor, tc_floor) = floors(suite);
        for split in Split::ALL {
            let row = evaluate(
                suite,
                split,
                EPISODES,
                0,
                &planner,
                &library,
                srem_eval::Phrasing::Canonical,
            )
            .expect("the suite evaluates");
            table.push_str(&format!(
                "{:>18} {:>15}  TP {:5.1}  TC {:5.1}\n",
                row.suite, row.split, row.tp, row.tc
            ));
            if row.tp < tp_floor || row.tc < tc_floor {
                failures.push(format!(
                    "{} {}: TP {:.1} (floor {tp_floor}), TC {:.1} (floor {tc_floor})",
                    row.suite, row.split, row.tp, row.tc
                ));
            }
        }
    }
    println!("{table}");
    assert!(
        failures.is_empty(),
        "below the floor:\n{}\n\n{table}",
        failures.join("\n")
    );
}
