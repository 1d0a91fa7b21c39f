//! The object a fake arm holds, the same for the fake UR controller and the fake rosbridge: taken
//! where the tool is, it keeps its offset from the tool and turns with it until it is put down.

use nalgebra::{Isometry3, Vector3};
use srem_plan::{Object, Scene};
use srem_robot::ToolPose;

/// An object held by the tool, and how it sat under the tool when it was taken (table frame).
#[derive(Debug, Clone, Copy)]
pub(super) struct Held {
    /// Its index in the fake's scene.
    pub(super) object: usize,
    offset_table_m: Vector3<f64>,
    tool_yaw_at_pick_rad: f64,
    object_yaw_at_pick_rad: f64,
}

impl Held {
    /// Takes the highest object of `scene` that `at_tip` accepts, the tool at `tool_table`; `None`
    /// when there is none.
    pub(super) fn take_highest(
        scene: &Scene,
        tool_table: &Isometry3<f64>,
        at_tip: impl Fn(&Object) -> bool,
    ) -> Option<Held> {
        let (object, o) = scene
            .objects
            .iter()
            .enumerate()
            .filter(|(_, o)| at_tip(o))
            .max_by(|a, b| a.1.position[2].total_cmp(&b.1.position[2]))?;
        Some(Held {
            object,
            offset_table_m: Vector3::from(o.position) - tool_table.translation.vector,
            tool_yaw_at_pick_rad: ToolPose::yaw_of(tool_table),
            object_yaw_at_pick_rad: o.yaw,
        })
    }

    /// Moves the held object of `scene` with the tool, now at `tool_table`.
    pub(super) fn follow(&self, scene: &mut Scene, tool_table: &Isometry3<f64>) {
        if let Some(o) = scene.objects.get_mut(self.object) {
            let p = tool_table.translation.vector + self.offset_table_m;
            o.position = [p.x, p.y, p.z];
            o.yaw = self.object_yaw_at_pick_rad + ToolPose::yaw_of(tool_table) - self.tool_yaw_at_pick_rad;
        }
    }
}
