//! The fake rosbridge's check of a request's `args` against the ROS message it becomes, as
//! rosbridge's `message_conversion.py` does it: a field the message lacks is refused
//! ("… does not have a field …"), an integer field refuses a float, a float field takes an
//! integer, a field left out keeps its default. The field lists are those Humble and Jazzy share,
//! so a field only one distro has is refused here as the other distro's bridge would.

use serde_json::Value;

/// A field's ROS type, as far as the check needs it.
#[derive(Debug)]
pub(super) enum Field {
    /// float32 / float64.
    Float,
    /// Any integer type.
    Int,
    /// bool.
    Bool,
    /// string.
    Str,
    /// builtin_interfaces Time or Duration.
    Time,
    /// A message: its fields.
    Msg(&'static [(&'static str, Field)]),
    /// An array of one type.
    List(&'static Field),
    /// A part the fake does not model (constraints, multi-DOF states): anything goes.
    Any,
}

use Field::{Any, Bool, Float, Int, List, Msg, Str, Time};

const HEADER: Field = Msg(&[("stamp", Time), ("frame_id", Str)]);
const POINT: Field = Msg(&[("x", Float), ("y", Float), ("z", Float)]);
const QUATERNION: Field = Msg(&[("x", Float), ("y", Float), ("z", Float), ("w", Float)]);
const POSE: Field = Msg(&[("position", POINT), ("orientation", QUATERNION)]);
const POSE_STAMPED: Field = Msg(&[("header", HEADER), ("pose", POSE)]);
const JOINT_STATE: Field = Msg(&[
    ("header", HEADER),
    ("name", List(&Str)),
    ("position", List(&Float)),
    ("velocity", List(&Float)),
    ("effort", List(&Float)),
]);
const ROBOT_STATE: Field = Msg(&[
    ("joint_state", JOINT_STATE),
    ("multi_dof_joint_state", Any),
    ("attached_collision_objects", Any),
    ("is_diff", Bool),
]);
const TRAJECTORY_POINT: Field = Msg(&[
    ("positions", List(&Float)),
    ("velocities", List(&Float)),
    ("accelerations", List(&Float)),
    ("effort", List(&Float)),
    ("time_from_start", Time),
]);
const JOINT_TRAJECTORY: Field = Msg(&[
    ("header", HEADER),
    ("joint_names", List(&Str)),
    ("points", List(&TRAJECTORY_POINT)),
]);

/// `moveit_msgs/srv/GetPositionIK` request.
pub(super) const GET_POSITION_IK: Field = Msg(&[(
    "ik_request",
    Msg(&[
        ("group_name", Str),
        ("robot_state", ROBOT_STATE),
        ("constraints", Any),
        ("avoid_collisions", Bool),
        ("ik_link_name", Str),
        ("pose_stamped", POSE_STAMPED),
        ("ik_link_names", List(&Str)),
        ("pose_stamped_vector", List(&POSE_STAMPED)),
        ("timeout", Time),
    ]),
)]);
/// `moveit_msgs/srv/GetPositionFK` request.
pub(super) const GET_POSITION_FK: Field = Msg(&[
    ("header", HEADER),
    ("fk_link_names", List(&Str)),
    ("robot_state", ROBOT_STATE),
]);
/// `moveit_msgs/srv/GetCartesianPath` request (no speed or scaling fields: Humble has none).
pub(super) const GET_CARTESIAN_PATH: Field = Msg(&[
    ("header", HEADER),
    ("start_state", ROBOT_STATE),
    ("group_name", Str),
    ("link_name", Str),
    ("waypoints", List(&POSE)),
    ("max_step", Float),
    ("jump_threshold", Float),
    ("prismatic_jump_threshold", Float),
    ("revolute_jump_threshold", Float),
    ("avoid_collisions", Bool),
    ("path_constraints", Any),
]);
/// `moveit_msgs/srv/ApplyPlanningScene` request.
pub(super) const APPLY_PLANNING_SCENE: Field = Msg(&[("scene", Any)]);
/// `moveit_msgs/action/ExecuteTrajectory` goal.
pub(super) const EXECUTE_TRAJECTORY: Field = Msg(&[(
    "trajectory",
    Msg(&[
        ("joint_trajectory", JOINT_TRAJECTORY),
        ("multi_dof_joint_trajectory", Any),
    ]),
)]);
/// `ur_msgs/srv/SetIO` request.
pub(super) const SET_IO: Field = Msg(&[("fun", Int), ("pin", Int), ("state", Float)]);
/// `xarm_msgs/srv/VacuumGripperCtrl` request (the fields of the versions seen; `sync` and
/// `hardware_version` are newer).
pub(super) const VACUUM_GRIPPER: Field = Msg(&[("on", Bool), ("wait", Bool), ("timeout", Float), ("delay_sec", Float)]);
/// `franka_msgs/action/Grasp` goal.
pub(super) const GRASP: Field = Msg(&[
    ("width", Float),
    ("epsilon", Msg(&[("inner", Float), ("outer", Float)])),
    ("speed", Float),
    ("force", Float),
]);
/// `franka_msgs/action/Move` goal.
pub(super) const MOVE: Field = Msg(&[("width", Float), ("speed", Float)]);
/// `control_msgs/action/GripperCommand` goal.
pub(super) const GRIPPER_COMMAND: Field = Msg(&[("command", Msg(&[("position", Float), ("max_effort", Float)]))]);

/// Checks `value` against `field`; the error reads like rosbridge's.
pub(super) fn check(root: &str, value: &Value, field: &Field) -> Result<(), String> {
    check_at(root, value, field, &mut Vec::new())
}

fn check_at<'a>(root: &str, value: &'a Value, field: &Field, path: &mut Vec<&'a str>) -> Result<(), String> {
    let mismatch = |wanted: &str| {
        Err(format!(
            "{root} message requires a {wanted} for field {}, but got a {}",
            path.join("."),
            kind_of(value)
        ))
    };
    match field {
        Any => Ok(()),
        Float if value.is_number() => Ok(()),
        Float => mismatch("float64"),
        Int if value.is_i64() || value.is_u64() => Ok(()),
        Int => mismatch("int"),
        Bool if value.is_boolean() => Ok(()),
        Bool => mismatch("bool"),
        Str if value.is_string() => Ok(()),
        Str => mismatch("string"),
        Time => match value.as_object() {
            Some(o)
                if o.iter()
                    .all(|(k, v)| matches!(k.as_str(), "sec" | "nanosec") && (v.is_i64() || v.is_u64())) =>
            {
                Ok(())
            }
            _ => mismatch("builtin_interfaces/Duration {sec, nanosec}"),
        },
        List(item) => match value.as_array() {
            Some(items) => items.iter().try_for_each(|v| check_at(root, v, item, path)),
            None => mismatch("list"),
        },
        Msg(fields) => {
            let Some(object) = value.as_object() else {
                return mismatch("message");
            };
            for (name, v) in object {
                path.push(name);
                let Some((_, f)) = fields.iter().find(|(n, _)| n == name) else {
                    return Err(format!("Message type {root} does not have a field {}", path.join(".")));
                };
                check_at(root, v, f, path)?;
                path.pop();
            }
            Ok(())
        }
    }
}

fn kind_of(value: &Value) -> &'static str {
    match value {
        Value::Null => "NoneType",
        Value::Bool(_) => "bool",
        Value::Number(n) if n.is_f64() => "float",
        Value::Number(_) => "int",
        Value::String(_) => "str",
        Value::Array(_) => "list",
        Value::Object(_) => "dict",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn refuses_unknown_fields_and_wrong_types_like_rosbridge() {
        let ok = json!({"fun": 1, "pin": 0, "state": 1});
        assert_eq!(check("ur_msgs/srv/SetIO_Request", &ok, &SET_IO), Ok(()));
        assert_eq!(
            check("ur_msgs/srv/SetIO_Request", &json!({"fun": 1.0}), &SET_IO),
            Err("ur_msgs/srv/SetIO_Request message requires a int for field fun, but got a float".into())
        );
        let jazzy_only = json!({"header": {"frame_id": "base_link"}, "max_cartesian_speed": 0.1});
        assert_eq!(
            check(
                "moveit_msgs/srv/GetCartesianPath_Request",
                &jazzy_only,
                &GET_CARTESIAN_PATH
            ),
            Err(
                "Message type moveit_msgs/srv/GetCartesianPath_Request does not have a field max_cartesian_speed"
                    .into()
            )
        );
        let nested = json!({"trajectory": {"joint_trajectory": {"points": [{"positions": [0.1], "time": 1}]}}});
        assert_eq!(
            check("X", &nested, &EXECUTE_TRAJECTORY),
            Err("Message type X does not have a field trajectory.joint_trajectory.points.time".into())
        );
        let bad_time = json!({"trajectory": {"joint_trajectory": {"points": [{"time_from_start": {"sec": 0.5}}]}}});
        assert!(check("X", &bad_time, &EXECUTE_TRAJECTORY).is_err());
        assert!(check("X", &json!([1]), &MOVE).is_err());
    }
}
