//! Unit tests of the truth tests on hand-made layouts.

use super::*;

fn square(center: [f64; 2], side: f64) -> Aabb {
    Aabb::from_center_size_yaw(center, [side, side], 0.0)
}

#[test]
fn relations_are_strict_without_margin() {
    let reference = square([0.5, 0.0], 0.04);
    // Touching edges do not count: the order is strict.
    let cases = [
        ("left", [0.5, -0.04], false),
        ("left", [0.5, -0.0401], true),
        ("right", [0.5, 0.05], true),
        ("behind", [0.44, 0.0], true),
        ("front", [0.56, 0.0], true),
        ("front", [0.44, 0.0], false),
    ];
    for (concept, center, holds) in cases {
        assert_eq!(
            relation_holds(concept, &square(center, 0.04), &reference),
            Some(holds),
            "{concept} at {center:?}"
        );
    }
    assert_eq!(relation_holds("near", &square([0.44, 0.0], 0.04), &reference), None);
}

#[test]
fn inside_needs_more_than_eighty_percent() {
    let bowl = square([0.5, 0.0], 0.15);
    assert_eq!(relation_holds("inside", &square([0.5, 0.0], 0.04), &bowl), Some(true));
    // 87.5 % of the cube in the bowl is enough, 62.5 % is not.
    assert_eq!(relation_holds("inside", &square([0.5, 0.06], 0.04), &bowl), Some(true));
    assert_eq!(relation_holds("inside", &square([0.5, 0.07], 0.04), &bowl), Some(false));
}

#[test]
fn a_line_at_any_angle_has_no_spread() {
    for angle in [0.0_f64, 0.3, 1.2, 2.5] {
        let points: Vec<[f64; 2]> = (0..5)
            .map(|i| [0.5 + 0.1 * f64::from(i) * angle.cos(), 0.1 * f64::from(i) * angle.sin()])
            .collect();
        assert!(shape_spread_m("line", &points).unwrap() < 1e-9);
        assert_eq!(shape_reward("line", &points), Some(1.0));
    }
}

#[test]
fn a_zigzag_is_not_a_line() {
    let points = [[0.4, -0.2], [0.6, -0.1], [0.4, 0.0], [0.6, 0.1], [0.4, 0.2], [0.6, 0.3]];
    assert!(shape_spread_m("line", &points).unwrap() > 0.06);
    assert_eq!(shape_reward("line", &points), Some(0.0));
}

#[test]
fn circle_reward_falls_linearly() {
    let ring: Vec<[f64; 2]> = (0..6)
        .map(|i| {
            let a = f64::from(i) * std::f64::consts::TAU / 6.0;
            [0.5 + 0.15 * a.cos(), 0.15 * a.sin()]
        })
        .collect();
    assert_eq!(shape_reward("circle", &ring), Some(1.0));
    assert!((spread_reward(0.045) - 0.5).abs() < 1e-12);
    assert_eq!(spread_reward(0.06), 0.0);
}
