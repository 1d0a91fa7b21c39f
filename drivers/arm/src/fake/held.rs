//! The object a fake arm holds, the same for the fake UR controller and the fake rosbridge: taken
//! where the tool is, it keeps its offset from the tool and turns with it until it is put down;
//! put down, it rests where a real one would: on the highest top under its centre, or the table.

use nalgebra::{Isometry3, Vector3};
use srem_plan::{Object, Scene};
use srem_robot::ToolPose;

/// A support this far above an object's bottom still counts as under it (what it was pressed
/// onto), metres.
const SUPPORT_TOLERANCE_M: f64 = 0.01;

/// An object held by the tool, and how it sat under the tool when it was taken (table frame).
#[derive(Debug, Clone, Copy)]
pub(super) struct Held {
    /// Its index in the fake's scene.
    pub(super) object: usize,
    offset_table_m: Vector3<f64>,
    tool_yaw_at_pick_rad: f64,
    object_yaw_at_pick_rad: f64,
}

/// Whether table point `p` is inside an object's footprint (its yaw-turned box).
pub(super) fn in_footprint(o: &Object, p: &Vector3<f64>) -> bool {
    let (s, c) = o.yaw.sin_cos();
    let (dx, dy) = (p.x - o.position[0], p.y - o.position[1]);
    let (u, v) = (c * dx + s * dy, -s * dx + c * dy);
    u.abs() <= o.size[0] / 2.0 && v.abs() <= o.size[1] / 2.0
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

    /// Lets the held object go: it comes to rest on the highest top under its centre that is not
    /// above its bottom (what it was put on), or on the table; never in the air, never below.
    pub(super) fn put_down(self, scene: &mut Scene) {
        let Some(o) = scene.objects.get(self.object) else {
            return;
        };
        let centre = Vector3::from(o.position);
        let bottom = o.position[2] - o.size[2] / 2.0;
        let support = scene
            .objects
            .iter()
            .enumerate()
            .filter(|(i, p)| *i != self.object && in_footprint(p, &centre))
            .map(|(_, p)| p.position[2] + p.size[2] / 2.0)
            .filter(|top| *top <= bottom + SUPPORT_TOLERANCE_M)
            .fold(0.0, f64::max);
        if let Some(o) = scene.objects.get_mut(self.object) {
            o.position[2] = support + o.size[2] / 2.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fake::rig::cube_at;
    use nalgebra::Point3;

    fn tool_at(x: f64, y: f64, z: f64) -> Isometry3<f64> {
        ToolPose {
            tip_m: Point3::new(x, y, z),
            yaw_rad: 0.0,
        }
        .to_isometry()
    }

    fn scene(objects: Vec<Object>) -> Scene {
        Scene {
            version: 1,
            workspace: Default::default(),
            objects,
        }
    }

    #[test]
    fn an_object_let_go_over_the_table_rests_on_it_at_half_its_height() {
        let mut s = scene(vec![cube_at("o1", [0.45, -0.1], 0.05, 0.0)]);
        let held = Held::take_highest(&s, &tool_at(0.45, -0.1, 0.05), |_| true).expect("taken");
        held.follow(&mut s, &tool_at(0.55, 0.1, 0.10));
        assert!((s.objects[0].position[2] - 0.075).abs() < 1e-9, "held 5 cm up");
        held.put_down(&mut s);
        assert!(
            (s.objects[0].position[2] - 0.025).abs() < 1e-12,
            "{:?}",
            s.objects[0].position
        );
        assert!((s.objects[0].position[0] - 0.55).abs() < 1e-12);
    }

    #[test]
    fn an_object_let_go_over_another_rests_on_its_top() {
        let mut s = scene(vec![
            cube_at("o1", [0.45, -0.1], 0.04, 0.0),
            cube_at("o2", [0.55, 0.1], 0.06, 0.3),
        ]);
        let held = Held::take_highest(&s, &tool_at(0.45, -0.1, 0.04), |o| o.id == "o1").expect("taken");
        held.follow(&mut s, &tool_at(0.55, 0.1, 0.2));
        held.put_down(&mut s);
        assert!(
            (s.objects[0].position[2] - (0.06 + 0.02)).abs() < 1e-12,
            "{:?}",
            s.objects[0].position
        );
        // Pressed 5 mm into the one under it (a descent's press): still on its top.
        held.follow(&mut s, &tool_at(0.55, 0.1, 0.06 + 0.04 - 0.005));
        held.put_down(&mut s);
        assert!((s.objects[0].position[2] - 0.08).abs() < 1e-12);
    }
}
