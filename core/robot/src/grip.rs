//! Where the cup can seal on each kind of object, and the robot model's pick-and-place requests
//! for a scene's actions built from it.
//!
//! A solid is gripped at the centre of its top face. A ring's centre is its hole, so it is gripped
//! halfway across its annulus; a bowl, plate or tray at the middle of its floor.

use srem_plan::{Object, PickPlace, Scene};

use crate::planner::PickPlaceRequest;
use crate::shape_kind::{RING_SEGMENT_MIDDLE_RAD, ShapeKind};

/// Where the cup seals on an object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripPoint {
    /// Offset of the seal point from the object's centre in its own frame (turn it by the yaw),
    /// metres.
    pub offset_xy_m: [f64; 2],
    /// Height of the sealed surface above the object's bottom, metres.
    pub surface_above_bottom_m: f64,
}

/// The seal point of an object of this category and size.
pub fn grip_point(object: &Object) -> GripPoint {
    let kind = ShapeKind::of(&object.category);
    let size = object.size;
    match kind {
        ShapeKind::Ring => GripPoint {
            // Halfway between the inner radius (0.4 of the outer) and the rim, in the middle of a
            // segment of the collider.
            offset_xy_m: [
                0.7 * size[0] / 2.0 * RING_SEGMENT_MIDDLE_RAD.cos(),
                0.7 * size[1] / 2.0 * RING_SEGMENT_MIDDLE_RAD.sin(),
            ],
            surface_above_bottom_m: size[2],
        },
        k if k.is_container() => GripPoint {
            offset_xy_m: [0.0, 0.0],
            surface_above_bottom_m: k.floor_m(size),
        },
        _ => GripPoint {
            offset_xy_m: [0.0, 0.0],
            surface_above_bottom_m: size[2],
        },
    }
}

fn turned(offset: [f64; 2], yaw: f64) -> [f64; 2] {
    let (s, c) = yaw.sin_cos();
    [c * offset[0] - s * offset[1], s * offset[0] + c * offset[1]]
}

/// The robot model's requests for `actions` on `scene`, in order. Each object is taken from where
/// the earlier actions left it; the tool tip goes to the seal point at the pick and to the same
/// point of the object at its target (so `place_xyz_m` is where the object's bottom goes, and
/// `held_height_m` twice the seal height, keeping the model's "centre half the height below the
/// tip" true for the point that matters; the guarded descent at the place then starts a seal
/// height higher than it must). Objects the scene does not have are skipped.
pub fn pick_place_requests(scene: &Scene, actions: &[PickPlace]) -> Vec<PickPlaceRequest> {
    let mut poses: Vec<([f64; 3], f64)> = scene.objects.iter().map(|o| (o.position, o.yaw)).collect();
    let tallest_top_m = scene
        .objects
        .iter()
        .map(|o| o.position[2] + o.size[2] / 2.0)
        .fold(0.0, f64::max);
    let mut out = Vec::with_capacity(actions.len());
    for action in actions {
        let Some(i) = scene.index_of(&action.pick) else {
            continue;
        };
        let object = &scene.objects[i];
        let grip = grip_point(object);
        let (position, yaw) = poses[i];
        let bottom = position[2] - object.size[2] / 2.0;
        let pick_offset = turned(grip.offset_xy_m, yaw);
        let place = &action.place;
        let place_offset = turned(grip.offset_xy_m, place.yaw);
        let place_bottom = place.position[2] - object.size[2] / 2.0;
        let placed = Object {
            position: place.position,
            yaw: place.yaw,
            ..object.clone()
        };
        let footprint = placed.footprint();
        let place_clearance_z_m = scene
            .objects
            .iter()
            .zip(&poses)
            .enumerate()
            .filter(|(j, _)| *j != i)
            .filter_map(|(_, (other, &(position, yaw)))| {
                let there = Object {
                    position,
                    yaw,
                    ..other.clone()
                };
                (there.footprint().intersection_area(&footprint) > 0.0).then_some(position[2] + other.size[2] / 2.0)
            })
            .fold(0.0, f64::max);
        out.push(PickPlaceRequest {
            object_id: object.id.clone(),
            pick_xyz_m: [position[0] + pick_offset[0], position[1] + pick_offset[1], bottom],
            pick_top_z_m: bottom + grip.surface_above_bottom_m,
            pick_yaw_rad: yaw,
            place_xyz_m: [
                place.position[0] + place_offset[0],
                place.position[1] + place_offset[1],
                place_bottom,
            ],
            place_yaw_rad: place.yaw,
            held_height_m: 2.0 * grip.surface_above_bottom_m,
            obstacle_top_z_m: tallest_top_m,
            place_clearance_z_m,
        });
        poses[i] = (place.position, place.yaw);
    }
    out
}
