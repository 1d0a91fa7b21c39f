//! What the ROS 2 driver reads from rosbridge, on any text: each line read as a frame, and the
//! values of answers and topics decoded as the messages the driver takes from them (MoveIt's IK,
//! FK and Cartesian path answers, joint states, I/O answers, action results). A frame or a value
//! either reads to something whose numbers are finite or is refused with a bridge or JSON fault.

use serde::de::DeserializeOwned;
use serde_json::Value;
use srem_arm::ArmError;
use srem_arm::ros::msgs::{
    GetCartesianPathResponse, GetPositionFKResponse, GetPositionIKResponse, JointState, SetIoResponse,
};
use srem_arm::ros::wire::{Incoming, parse_incoming};

/// The joints the driver asks for (an FR3's names: any list works).
fn joint_names() -> Vec<String> {
    (1..=7).map(|i| format!("fr3_joint{i}")).collect()
}

/// Input: rosbridge frames, one a line.
pub fn check(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    for line in text.lines() {
        match parse_incoming(line) {
            Ok(Incoming::ServiceResponse {
                values, result: true, ..
            }) => answers(&values),
            Ok(Incoming::Publish { msg, .. }) => joint_state(&msg),
            Ok(Incoming::ActionResult { result, .. }) => {
                assert!(!result.status_name().is_empty());
            }
            Ok(_) => {}
            Err(err) => is_fault(&err),
        }
    }
}

fn decoded<T: DeserializeOwned>(values: &Value) -> Option<T> {
    serde_json::from_value(values.clone()).ok()
}

/// `values` as each answer the driver reads.
fn answers(values: &Value) {
    let names = joint_names();
    if let Some(ik) = decoded::<GetPositionIKResponse>(values)
        && let Ok(q) = ik.solution.joint_state.positions_for(&names)
    {
        assert!(
            q.len() == names.len() && q.iter().all(|v| v.is_finite()),
            "an IK answer read as {q:?}"
        );
    }
    if let Some(fk) = decoded::<GetPositionFKResponse>(values) {
        for pose in &fk.pose_stamped {
            if let Ok(iso) = pose.pose.to_isometry() {
                let m = iso.to_homogeneous();
                assert!(m.iter().all(|v| v.is_finite()), "an FK pose read as {m}");
            }
        }
    }
    if let Some(path) = decoded::<GetCartesianPathResponse>(values) {
        assert!(path.fraction.is_finite());
        for point in &path.solution.joint_trajectory.points {
            assert!(point.positions.iter().all(|v| v.is_finite()));
        }
    }
    let _ = decoded::<SetIoResponse>(values);
    joint_state(values);
}

fn joint_state(msg: &Value) {
    let names = joint_names();
    if let Some(state) = decoded::<JointState>(msg)
        && let Ok(q) = state.positions_for(&names)
    {
        assert!(
            q.len() == names.len() && q.iter().all(|v| v.is_finite()),
            "a joint state read as {q:?}"
        );
    }
}

fn is_fault(err: &ArmError) {
    assert!(
        matches!(err, ArmError::Bridge { .. } | ArmError::Json { .. }),
        "not a bridge fault: {err:?}"
    );
    assert!(!err.to_string().trim().is_empty());
}
