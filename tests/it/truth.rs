//! Properties of the oracle truth tests: translation invariance, left/right and behind/front
//! symmetry and antisymmetry, inside implies overlap, shape rewards in [0, 1] and invariant under
//! rigid motions.
//!
//! Box coordinates are multiples of 1/1024 m so that translations are exact in floating point and
//! the strict comparisons cannot flip by rounding.

use proptest::prelude::*;
use srem_eval::{relation_holds, shape_reward, shape_spread_m};
use srem_plan::Aabb;

const CONCEPTS: [&str; 5] = ["left", "right", "behind", "front", "inside"];

fn grid(i: i32) -> f64 {
    f64::from(i) / 1024.0
}

fn aabb() -> impl Strategy<Value = Aabb> {
    (-600i32..600, -600i32..600, 4i32..200, 4i32..200).prop_map(|(x, y, w, h)| Aabb {
        mins: [grid(x), grid(y)],
        maxs: [grid(x + w), grid(y + h)],
    })
}

fn moved(a: &Aabb, t: [f64; 2]) -> Aabb {
    Aabb {
        mins: [a.mins[0] + t[0], a.mins[1] + t[1]],
        maxs: [a.maxs[0] + t[0], a.maxs[1] + t[1]],
    }
}

fn holds(concept: &str, s: &Aabb, r: &Aabb) -> bool {
    relation_holds(concept, s, r).unwrap()
}

proptest! {
    #[test]
    fn relations_are_translation_invariant(s in aabb(), r in aabb(), tx in -300i32..300, ty in -300i32..300) {
        let t = [grid(tx), grid(ty)];
        for concept in CONCEPTS {
            prop_assert_eq!(holds(concept, &s, &r), holds(concept, &moved(&s, t), &moved(&r, t)), "{}", concept);
        }
    }

    #[test]
    fn left_and_right_mirror_each_other(s in aabb(), r in aabb()) {
        prop_assert_eq!(holds("left", &s, &r), holds("right", &r, &s));
        prop_assert_eq!(holds("behind", &s, &r), holds("front", &r, &s));
    }

    #[test]
    fn directions_are_antisymmetric(s in aabb(), r in aabb()) {
        for concept in ["left", "right", "behind", "front"] {
            prop_assert!(!(holds(concept, &s, &r) && holds(concept, &r, &s)), "{}", concept);
        }
        prop_assert!(!(holds("left", &s, &r) && holds("right", &s, &r)));
        prop_assert!(!(holds("behind", &s, &r) && holds("front", &s, &r)));
    }

    #[test]
    fn inside_implies_overlap(s in aabb(), r in aabb()) {
        if holds("inside", &s, &r) {
            prop_assert!(s.intersection_area(&r) > 0.0);
            // Nothing directional holds between an object and its container.
            for concept in ["left", "right", "behind", "front"] {
                prop_assert!(!holds(concept, &s, &r), "{}", concept);
            }
        }
    }

    #[test]
    fn shape_rewards_are_in_range_and_rigid_motion_invariant(
        points in proptest::collection::vec((-0.3f64..0.3, -0.3f64..0.3), 2..8),
        tx in -0.2f64..0.2, ty in -0.2f64..0.2, turn in 0.0f64..6.3,
    ) {
        let centers: Vec<[f64; 2]> = points.iter().map(|&(x, y)| [x, y]).collect();
        let (s, c) = turn.sin_cos();
        let moved: Vec<[f64; 2]> = centers.iter().map(|p| [c * p[0] - s * p[1] + tx, s * p[0] + c * p[1] + ty]).collect();
        for concept in ["circle", "line"] {
            let reward = shape_reward(concept, &centers).unwrap();
            prop_assert!((0.0..=1.0).contains(&reward));
            let (a, b) = (shape_spread_m(concept, &centers).unwrap(), shape_spread_m(concept, &moved).unwrap());
            prop_assert!((a - b).abs() < 1e-6, "{} {} {}", concept, a, b);
        }
    }
}

#[test]
fn concepts_without_an_oracle_say_so() {
    let a = Aabb {
        mins: [0.0, 0.0],
        maxs: [0.1, 0.1],
    };
    assert_eq!(relation_holds("near", &a, &a), None);
    assert_eq!(shape_reward("triangle", &[[0.0, 0.0], [1.0, 0.0]]), None);
}
