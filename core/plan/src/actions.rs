//! From a goal layout to ordered pick-and-place actions.
//!
//! One pick-and-place per moved object (moved: the goal centre is more than `MOVED_TOLERANCE_M` from
//! the start). The order is topological on "the target of A overlaps the start of B ⇒ B moves first",
//! so no place target is still occupied by an object that has yet to move; a cycle (two objects
//! swapping places, say) is broken by putting one of its objects down in free space first, reported
//! as an extra action with `temporary: true`.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::geometry::Aabb;
use crate::goal::Layout;
use crate::scene::Scene;

/// Goal centres closer than this to the start (metres) count as not moved.
pub const MOVED_TOLERANCE_M: f64 = 0.001;

/// Gap kept around a temporary put-down, metres.
const TEMPORARY_CLEARANCE_M: f64 = 0.01;

/// Spacing of the candidate spots for a temporary put-down, metres.
const TEMPORARY_GRID_M: f64 = 0.01;

/// Where an object is put down.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Place {
    /// Centre in world metres (z as the object stood).
    pub position: [f64; 3],
    /// Turn about z, radians.
    pub yaw: f64,
}

/// One pick-and-place.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PickPlace {
    /// Id of the object picked.
    pub pick: String,
    /// Where it goes.
    pub place: Place,
    /// A put-down in free space that breaks a cycle; the object moves again later.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub temporary: bool,
}

/// Indices of the objects whose goal centre differs from their start by more than the tolerance.
pub fn moved_objects(scene: &Scene, layout: &Layout) -> Vec<usize> {
    scene
        .objects
        .iter()
        .zip(&layout.centers)
        .enumerate()
        .filter(|(_, (o, c))| {
            let s = o.center_xy();
            (s[0] - c[0]).hypot(s[1] - c[1]) > MOVED_TOLERANCE_M
        })
        .map(|(i, _)| i)
        .collect()
}

/// The pick-and-place actions that take `scene` to `layout`, ordered so that no place target is still
/// occupied by an object that has yet to move. Fails only when a cycle must be broken and the table has
/// no free spot for the temporary put-down.
pub fn plan_actions(scene: &Scene, layout: &Layout) -> Result<Vec<PickPlace>> {
    if layout.centers.len() != scene.objects.len() {
        return Err(Error::invalid(format!(
            "the layout has {} centres for {} objects",
            layout.centers.len(),
            scene.objects.len()
        )));
    }
    let moved = moved_objects(scene, layout);
    let target: Vec<Aabb> = scene
        .objects
        .iter()
        .zip(&layout.centers)
        .map(|(o, &c)| o.footprint_at(c))
        .collect();
    // Where each object stands now, updated as actions are taken.
    let mut current: Vec<Aabb> = scene.objects.iter().map(|o| o.footprint()).collect();
    let mut at_start = vec![true; scene.objects.len()];
    let mut pending: Vec<usize> = moved.clone();
    let mut actions = Vec::with_capacity(moved.len());
    let action = |i: usize, c: [f64; 2], temporary: bool| {
        let o = &scene.objects[i];
        PickPlace {
            pick: o.id.clone(),
            place: Place {
                position: [c[0], c[1], o.position[2]],
                yaw: o.yaw,
            },
            temporary,
        }
    };
    // `a` waits for `b` while b is still on its start and a's target covers it.
    let blocks = |b: usize, a: usize, at_start: &[bool], current: &[Aabb]| {
        a != b && at_start[b] && target[a].intersection_area(&current[b]) > 0.0
    };
    while !pending.is_empty() {
        let ready = pending
            .iter()
            .position(|&a| !pending.iter().any(|&b| blocks(b, a, &at_start, &current)));
        if let Some(k) = ready {
            let a = pending.remove(k);
            actions.push(action(a, layout.centers[a], false));
            current[a] = target[a];
            at_start[a] = false;
            continue;
        }
        // Every pending object waits for another: set aside the one that blocks the most.
        let blocker = pending
            .iter()
            .copied()
            .filter(|&b| at_start[b])
            .max_by_key(|&b| {
                (
                    pending.iter().filter(|&&a| blocks(b, a, &at_start, &current)).count(),
                    usize::MAX - b,
                )
            })
            .ok_or_else(|| Error::invalid("action ordering found a cycle with no object left on its start"))?;
        let spot = free_spot(scene, blocker, &current, &target, &pending).ok_or_else(|| {
            Error::invalid(format!(
                "objects must swap places but the table has no free spot to set {:?} aside",
                scene.objects[blocker].id
            ))
        })?;
        actions.push(action(blocker, spot, true));
        current[blocker] = scene.objects[blocker].footprint_at(spot);
        at_start[blocker] = false;
    }
    Ok(actions)
}

/// The free spot nearest to the object's start where its footprint stays in the workspace and clear
/// of every object as it stands now and of every pending target.
fn free_spot(scene: &Scene, i: usize, current: &[Aabb], target: &[Aabb], pending: &[usize]) -> Option<[f64; 2]> {
    let object = &scene.objects[i];
    let ws = scene.workspace;
    let start = object.center_xy();
    let grown = |a: &Aabb| Aabb {
        mins: [a.mins[0] - TEMPORARY_CLEARANCE_M, a.mins[1] - TEMPORARY_CLEARANCE_M],
        maxs: [a.maxs[0] + TEMPORARY_CLEARANCE_M, a.maxs[1] + TEMPORARY_CLEARANCE_M],
    };
    let nx = ((ws.x[1] - ws.x[0]) / TEMPORARY_GRID_M).floor() as usize;
    let ny = ((ws.y[1] - ws.y[0]) / TEMPORARY_GRID_M).floor() as usize;
    let mut best: Option<([f64; 2], f64)> = None;
    for ix in 0..=nx {
        for iy in 0..=ny {
            let c = [
                ws.x[0] + ix as f64 * TEMPORARY_GRID_M,
                ws.y[0] + iy as f64 * TEMPORARY_GRID_M,
            ];
            let fp = object.footprint_at(c);
            if !ws.contains_aabb(&fp) {
                continue;
            }
            let d = (c[0] - start[0]).hypot(c[1] - start[1]);
            if best.is_some_and(|(_, bd)| bd <= d) {
                continue;
            }
            let g = grown(&fp);
            let clear_now = current
                .iter()
                .enumerate()
                .all(|(j, a)| j == i || g.intersection_area(a) == 0.0);
            let clear_later = pending
                .iter()
                .all(|&j| j == i || g.intersection_area(&target[j]) == 0.0);
            if clear_now && clear_later {
                best = Some((c, d));
            }
        }
    }
    best.map(|(c, _)| c)
}
