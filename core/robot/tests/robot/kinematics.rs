//! Forward kinematics against UR's published figures, the Jacobian against finite differences, and
//! the link capsules' shape.

use proptest::prelude::*;
use srem_robot::{
    HOME_JOINTS, HOME_TOOL_YAW_RAD, Joints, TIP_OFFSET_M, ToolPose, forward_kinematics, link_capsules, tip_jacobian,
};

fn assert_close(got: &[f64], want: &[f64], tolerance: f64) {
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() < tolerance, "got {got:?}, want {want:?}");
    }
}

#[test]
fn zero_joints_put_the_flange_where_the_dh_table_says() {
    let frames = forward_kinematics(&[0.0; 6]);
    // Stretched along −x: a2 + a3 = −0.8172; y = −(d4 + d6) = −0.2329; z = d1 − d5 = 0.0628.
    assert_close(
        frames.flange_in_world().translation.vector.as_slice(),
        &[-0.8172, -0.2329, 0.0628],
        1e-12,
    );
}

#[test]
fn home_puts_the_flange_above_the_table_centre_with_the_tool_down() {
    let frames = forward_kinematics(&HOME_JOINTS);
    assert_close(
        frames.flange_in_world().translation.vector.as_slice(),
        &[0.4919, 0.1333, 0.4879],
        1e-12,
    );
    let tool_axis = frames.tip_in_world.rotation * nalgebra::Vector3::z();
    assert_close(tool_axis.as_slice(), &[0.0, 0.0, -1.0], 1e-12);
    assert_close(
        frames.tip_in_world.translation.vector.as_slice(),
        &[0.4919, 0.1333, 0.4879 - TIP_OFFSET_M],
        1e-12,
    );
    assert!((ToolPose::yaw_of(&frames.tip_in_world) - HOME_TOOL_YAW_RAD).abs() < 1e-12);
}

#[test]
fn frames_chain_from_the_base_to_the_flange() {
    let frames = forward_kinematics(&HOME_JOINTS);
    assert_eq!(frames.frames_in_world[0], nalgebra::Isometry3::identity());
    // Frame 1 sits d1 above the base whatever the joints.
    assert_close(
        frames.frames_in_world[1].translation.vector.as_slice(),
        &[0.0, 0.0, 0.1625],
        1e-12,
    );
    let tip_from_flange = frames.flange_in_world().inverse() * frames.tip_in_world;
    assert_close(
        tip_from_flange.translation.vector.as_slice(),
        &[0.0, 0.0, TIP_OFFSET_M],
        1e-12,
    );
}

fn joints() -> impl Strategy<Value = Joints> {
    prop::array::uniform6(-3.1..3.1_f64)
}

proptest! {
    #[test]
    fn the_jacobian_matches_finite_differences(q in joints()) {
        let jacobian = tip_jacobian(&q);
        let h = 1e-6;
        for i in 0..6 {
            let mut plus = q;
            let mut minus = q;
            plus[i] += h;
            minus[i] -= h;
            let (a, b) = (forward_kinematics(&plus).tip_in_world, forward_kinematics(&minus).tip_in_world);
            let linear = (a.translation.vector - b.translation.vector) / (2.0 * h);
            let angular = (a.rotation * b.rotation.inverse()).scaled_axis() / (2.0 * h);
            for k in 0..3 {
                prop_assert!((jacobian[(k, i)] - linear[k]).abs() < 1e-6);
                prop_assert!((jacobian[(k + 3, i)] - angular[k]).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn capsules_join_end_to_end_and_the_tool_touches_the_tip(q in joints()) {
        let capsules = link_capsules(&q);
        prop_assert_eq!(capsules.len(), 9);
        for pair in capsules.windows(2) {
            prop_assert!((pair[0].b_m - pair[1].a_m).norm() < 1e-12, "{} and {} do not join", pair[0].name, pair[1].name);
        }
        let tool = capsules[8];
        let tip = forward_kinematics(&q).tip_in_world.translation.vector;
        let axis = (tool.b_m - tool.a_m).normalize();
        prop_assert!(((tool.b_m.coords + axis * tool.radius_m) - tip).norm() < 1e-12);
        prop_assert!(capsules.iter().all(|c| c.radius_m > 0.0 && c.radius_m <= 0.06));
    }
}
