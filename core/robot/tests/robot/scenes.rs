//! Generated pick-and-place requests on the Ravens table (x 0.25..0.75, y −0.5..0.5 m).

use proptest::prelude::*;
use srem_robot::PickPlaceRequest;

/// One object to move: where it stands, how tall it is, where it goes.
pub(crate) fn request() -> impl Strategy<Value = PickPlaceRequest> {
    (
        (0.25..0.75_f64, -0.5..0.5_f64, 0.01..0.12_f64, -3.2..3.2_f64),
        (0.25..0.75_f64, -0.5..0.5_f64, 0.0..0.06_f64, -3.2..3.2_f64),
        0.0..0.15_f64,
    )
        .prop_map(
            |((px, py, height, pick_yaw), (tx, ty, support, place_yaw), extra)| PickPlaceRequest {
                object_id: "o1".into(),
                pick_xyz_m: [px, py, height / 2.0],
                pick_top_z_m: height,
                pick_yaw_rad: pick_yaw,
                place_xyz_m: [tx, ty, support + height / 2.0],
                place_yaw_rad: place_yaw,
                held_height_m: height,
                obstacle_top_z_m: height.max(support) + extra,
                place_clearance_z_m: support,
            },
        )
}

/// A few requests in a row.
pub(crate) fn requests() -> impl Strategy<Value = Vec<PickPlaceRequest>> {
    prop::collection::vec(request(), 1..5)
}
