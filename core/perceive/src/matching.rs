//! Perceived objects matched to objects already known: one greedy assignment, cheapest pair first,
//! that the closed loop's tracker and the page's "Use perceived scene" share.
//!
//! Matching never looks at the truth: only at what is known (a scene the page had, or the first
//! look) and what is seen now, by colour word, category and where each stands.

use serde::Serialize;
use srem_plan::{Object, Scene};

/// The category word perception gives when an object's shape says nothing.
pub const UNKNOWN_CATEGORY: &str = "object";

/// Farthest a perceived object's centre may be from a known object's for the two to be one
/// object, metres: beyond what settling moves an object, and under the spacing of two objects
/// side by side (a 4 cm cube's centre is 4 cm from its neighbour's).
pub const MATCH_GATE_M: f64 = 0.035;

/// What a perceived object of another category than the known one adds to the pair's cost,
/// metres: a pair that agrees on the shape wins over one as near that does not.
pub const CATEGORY_MISMATCH_M: f64 = 0.02;

/// Pairs rows with columns, cheapest pair first (ties by row, then column), each row and each
/// column at most once; `cost(row, column)` is `None` for a pair that may not be made. Per row,
/// the column it was paired with.
pub fn assign_cheapest_first(
    n_rows: usize,
    n_columns: usize,
    cost: impl Fn(usize, usize) -> Option<f64>,
) -> Vec<Option<usize>> {
    let mut pairs: Vec<(f64, usize, usize)> = (0..n_rows)
        .flat_map(|r| (0..n_columns).map(move |c| (r, c)))
        .filter_map(|(r, c)| cost(r, c).map(|cost| (cost, r, c)))
        .collect();
    pairs.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut paired = vec![None; n_rows];
    let mut taken = vec![false; n_columns];
    for (_, r, c) in pairs {
        if paired[r].is_none() && !taken[c] {
            paired[r] = Some(c);
            taken[c] = true;
        }
    }
    paired
}

/// A perceived scene told in the known scene's terms: what "Use perceived scene" puts on the table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct KnownMatch {
    /// The perceived objects in perception's order, where perception saw them: a matched one under
    /// its known id (and the known category where perception's says nothing), a new one under a
    /// `p` id no known object has.
    pub scene: Scene,
    /// Each match, in the perceived scene's order.
    pub matched: Vec<MatchedObject>,
    /// Ids of the known objects no perceived object matched, in the known scene's order.
    pub not_seen: Vec<String>,
    /// Ids in `scene` of the perceived objects that matched no known object.
    pub added: Vec<String>,
}

/// One perceived object taken for a known one.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MatchedObject {
    /// The known object's id, which it keeps.
    pub id: String,
    /// The id perception gave it (`p1`, …).
    pub perceived_id: String,
    /// The category perception found (`object` when the shape said nothing).
    pub perceived_category: String,
    /// How far its perceived centre is from the known one, metres.
    pub distance_m: f64,
}

/// Matches the objects of `perceived` to those of `known`: a pair must agree on the colour word and
/// stand within [`MATCH_GATE_M`]; among those, pairs are taken nearest first, a pair that
/// disagrees on the category counting [`CATEGORY_MISMATCH_M`] farther.
pub fn match_known(known: &Scene, perceived: &Scene) -> KnownMatch {
    let distance = |k: &Object, p: &Object| {
        let ([kx, ky], [px, py]) = (k.center_xy(), p.center_xy());
        (kx - px).hypot(ky - py)
    };
    let by_known = assign_cheapest_first(known.objects.len(), perceived.objects.len(), |k, p| {
        let (k, p) = (&known.objects[k], &perceived.objects[p]);
        let d = distance(k, p);
        (k.color == p.color && d <= MATCH_GATE_M).then(|| {
            d + if k.category == p.category {
                0.0
            } else {
                CATEGORY_MISMATCH_M
            }
        })
    });
    let mut of_perceived = vec![None; perceived.objects.len()];
    for (k, p) in by_known.iter().enumerate() {
        if let Some(p) = p {
            of_perceived[*p] = Some(k);
        }
    }
    let mut fresh = FreshIds::new(known);
    let mut out = KnownMatch {
        scene: Scene {
            objects: Vec::with_capacity(perceived.objects.len()),
            ..perceived.clone()
        },
        matched: Vec::new(),
        not_seen: known
            .objects
            .iter()
            .zip(&by_known)
            .filter(|(_, p)| p.is_none())
            .map(|(k, _)| k.id.clone())
            .collect(),
        added: Vec::new(),
    };
    for (p, k) in perceived.objects.iter().zip(of_perceived) {
        let mut object = p.clone();
        match k.map(|k| &known.objects[k]) {
            Some(k) => {
                object.id.clone_from(&k.id);
                if p.category == UNKNOWN_CATEGORY {
                    object.category.clone_from(&k.category);
                }
                out.matched.push(MatchedObject {
                    id: k.id.clone(),
                    perceived_id: p.id.clone(),
                    perceived_category: p.category.clone(),
                    distance_m: distance(k, p),
                });
            }
            None => {
                object.id = fresh.next();
                out.added.push(object.id.clone());
            }
        }
        out.scene.objects.push(object);
    }
    out
}

/// `p1`, `p2`, … skipping every id the known scene has.
struct FreshIds<'a> {
    known: &'a Scene,
    next: usize,
}

impl<'a> FreshIds<'a> {
    fn new(known: &'a Scene) -> Self {
        FreshIds { known, next: 1 }
    }

    fn next(&mut self) -> String {
        loop {
            let id = format!("p{}", self.next);
            self.next += 1;
            if self.known.index_of(&id).is_none() {
                return id;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn object(id: &str, category: &str, color: &str, xy: [f64; 2]) -> Object {
        Object {
            id: id.into(),
            category: category.into(),
            color: color.into(),
            rgb: None,
            size: [0.04, 0.04, 0.04],
            position: [xy[0], xy[1], 0.02],
            yaw: 0.0,
        }
    }

    fn scene(objects: Vec<Object>) -> Scene {
        Scene {
            version: 1,
            workspace: srem_plan::Workspace::default(),
            objects,
        }
    }

    #[test]
    fn matched_objects_keep_their_ids_and_the_rest_is_named() {
        let known = scene(vec![
            object("o1", "cube", "red", [0.40, 0.00]),
            object("o2", "cylinder", "yellow", [0.50, 0.20]),
            object("o3", "cylinder", "yellow", [0.55, 0.20]),
            object("p2", "bowl", "blue", [0.60, -0.30]),
        ]);
        // Perception's own order; the cylinders said nothing of their shape; the bowl is gone; a
        // green ring is new; o1 settled 4 mm.
        let perceived = scene(vec![
            object("p1", "object", "yellow", [0.552, 0.201]),
            object("p2", "cube", "red", [0.404, 0.0]),
            object("p3", "ring", "green", [0.30, 0.30]),
            object("p4", "object", "yellow", [0.501, 0.199]),
        ]);
        let m = match_known(&known, &perceived);
        let ids: Vec<_> = m.scene.objects.iter().map(|o| o.id.as_str()).collect();
        assert_eq!(ids, ["o3", "o1", "p1", "o2"]);
        let categories: Vec<_> = m.scene.objects.iter().map(|o| o.category.as_str()).collect();
        assert_eq!(categories, ["cylinder", "cube", "ring", "cylinder"]);
        assert_eq!(m.not_seen, ["p2"]);
        assert_eq!(m.added, ["p1"]);
        assert_eq!(m.matched.len(), 3);
        assert_eq!(m.matched[0].perceived_id, "p1");
        assert_eq!(m.matched[0].perceived_category, "object");
        // Where it was seen, not where it was known.
        assert_eq!(m.scene.objects[1].position[0], 0.404);
        m.scene.validate().expect("a valid scene");
    }

    #[test]
    fn a_found_category_is_kept_and_a_far_or_other_coloured_object_is_new() {
        let known = scene(vec![
            object("o1", "block", "red", [0.40, 0.00]),
            object("o2", "cube", "blue", [0.60, 0.00]),
        ]);
        let perceived = scene(vec![
            object("p1", "cube", "red", [0.41, 0.0]),
            object("p2", "cube", "green", [0.60, 0.0]),
            object("p3", "cube", "blue", [0.70, 0.0]),
        ]);
        let m = match_known(&known, &perceived);
        assert_eq!(m.scene.objects[0].id, "o1");
        assert_eq!(m.scene.objects[0].category, "cube", "perception's shape is kept");
        assert_eq!(
            m.not_seen,
            ["o2"],
            "a green cube is not the blue one, nor one 10 cm away"
        );
        assert_eq!(m.added, ["p1", "p2"]);
    }

    #[test]
    fn a_pair_that_agrees_on_the_shape_wins_over_a_nearer_one_that_does_not() {
        let known = scene(vec![
            object("o1", "cube", "red", [0.40, 0.00]),
            object("o2", "bowl", "red", [0.40, 0.03]),
        ]);
        let perceived = scene(vec![
            object("p1", "bowl", "red", [0.40, 0.012]),
            object("p2", "object", "red", [0.40, 0.02]),
        ]);
        let m = match_known(&known, &perceived);
        let ids: Vec<_> = m.scene.objects.iter().map(|o| o.id.as_str()).collect();
        assert_eq!(ids, ["o2", "o1"]);
    }

    #[test]
    fn cheapest_first_takes_each_row_and_column_once() {
        let costs = [[Some(1.0), Some(0.5)], [Some(0.2), None], [None, Some(0.1)]];
        assert_eq!(
            assign_cheapest_first(3, 2, |r, c| costs[r][c]),
            [None, Some(0), Some(1)]
        );
    }
}
