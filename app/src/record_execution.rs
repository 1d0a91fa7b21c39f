//! The executed half of a Rerun recording: the simulated UR5e's links as capsules, the objects as
//! 3D boxes and cylinders, the plan's goal as ghosts, on a `sim_time` timeline, with the suction
//! state and each action's errors as scalars. Positions are world metres (z up), unlike the plan's
//! overhead 2D view.

use re_sdk_types::archetypes::{Boxes3D, Capsules3D, Cylinders3D, Scalars, TextLog};
use re_sdk_types::components::{Color, FillMode};
use re_sdk_types::datatypes::Quaternion;
use srem_execute::ExecutionOutput;
use srem_plan::{Object, Plan, Scene};
use srem_sim::Frame;

use crate::record_stream::Recording;

/// The timeline of the execution, simulated seconds.
pub const SIM_TIMELINE: &str = "sim_time";

/// What an execution left to record: its frames and its report.
pub struct ExecutionRecord<'a> {
    /// Snapshots taken while it ran, in time order.
    pub frames: &'a [Frame],
    /// Its report.
    pub output: &'a ExecutionOutput,
}

/// The rotation taking +z onto the direction `a → b` (a quaternion), and the distance `a` to `b`.
fn quaternion_z_onto(a: [f64; 3], b: [f64; 3]) -> (Quaternion, f32) {
    let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let length = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    if length < 1e-12 {
        return (Quaternion::from_xyzw([0.0, 0.0, 0.0, 1.0]), 0.0);
    }
    let u = d.map(|v| v / length);
    // q = (z × u, 1 + z·u), normalised; straight down turns half about x.
    let q = [-u[1], u[0], 0.0, 1.0 + u[2]];
    let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    let xyzw = if norm < 1e-9 {
        [1.0, 0.0, 0.0, 0.0]
    } else {
        q.map(|v| (v / norm) as f32)
    };
    (Quaternion::from_xyzw(xyzw), length as f32)
}

fn f32x3(p: [f64; 3]) -> [f32; 3] {
    p.map(|v| v as f32)
}

/// Logs the objects of `scene` at `poses` (centre, rotation `[x, y, z, w]`) under `path`: round
/// ones as cylinders, the rest as boxes.
fn log_objects(
    rec: &mut Recording,
    path: &str,
    objects: &[Object],
    poses: &[([f64; 3], [f64; 4])],
    alpha: u8,
    static_: bool,
) -> anyhow::Result<()> {
    let (mut boxes, mut cylinders): (Vec<usize>, Vec<usize>) = (Vec::new(), Vec::new());
    for (i, o) in objects.iter().enumerate() {
        if srem_robot::is_round(&o.category) {
            cylinders.push(i);
        } else {
            boxes.push(i);
        }
    }
    let color = |i: usize| {
        let [r, g, b, _] = crate::colors::color_of(&objects[i]).to_array();
        Color::from_unmultiplied_rgba(r, g, b, alpha)
    };
    let rotation = |i: usize| Quaternion::from_xyzw(poses[i].1.map(|v| v as f32));
    let label = |i: usize| objects[i].id.clone();
    let boxes_3d = Boxes3D::from_centers_and_half_sizes(
        boxes.iter().map(|&i| f32x3(poses[i].0)),
        boxes.iter().map(|&i| f32x3(objects[i].size.map(|s| s / 2.0))),
    )
    .with_quaternions(boxes.iter().map(|&i| rotation(i)))
    .with_colors(boxes.iter().map(|&i| color(i)))
    .with_labels(boxes.iter().map(|&i| label(i)))
    .with_fill_mode(FillMode::Solid);
    let cylinders_3d = Cylinders3D::from_lengths_and_radii(
        cylinders.iter().map(|&i| objects[i].size[2] as f32),
        cylinders
            .iter()
            .map(|&i| (objects[i].size[0].max(objects[i].size[1]) / 2.0) as f32),
    )
    .with_centers(cylinders.iter().map(|&i| f32x3(poses[i].0)))
    .with_quaternions(cylinders.iter().map(|&i| rotation(i)))
    .with_colors(cylinders.iter().map(|&i| color(i)))
    .with_labels(cylinders.iter().map(|&i| label(i)))
    .with_fill_mode(FillMode::Solid);
    if static_ {
        rec.log_static(format!("{path}/boxes"), &boxes_3d)?;
        rec.log_static(format!("{path}/cylinders"), &cylinders_3d)?;
    } else {
        rec.log(format!("{path}/boxes"), &boxes_3d)?;
        rec.log(format!("{path}/cylinders"), &cylinders_3d)?;
    }
    Ok(())
}

/// A turn about z as a quaternion `[x, y, z, w]`.
fn yaw_quaternion(yaw_rad: f64) -> [f64; 4] {
    let (s, c) = (yaw_rad / 2.0).sin_cos();
    [0.0, 0.0, s, c]
}

/// Logs the execution: the goal ghosts once, then every frame on `sim_time`, then each action's
/// errors at the time it ended.
pub(crate) fn log_execution(
    rec: &mut Recording,
    scene: &Scene,
    plan: &Plan,
    record: &ExecutionRecord<'_>,
) -> anyhow::Result<()> {
    let goal_centers = plan.layout().centers;
    let goal: Vec<([f64; 3], [f64; 4])> = scene
        .objects
        .iter()
        .zip(&goal_centers)
        .map(|(o, c)| ([c[0], c[1], o.position[2]], yaw_quaternion(o.yaw)))
        .collect();
    log_objects(rec, "sim/goal", &scene.objects, &goal, 70, true)?;
    rec.log_static(
        "sim/table",
        &Boxes3D::from_centers_and_half_sizes(
            [[
                ((scene.workspace.x[0] + scene.workspace.x[1]) / 2.0) as f32,
                ((scene.workspace.y[0] + scene.workspace.y[1]) / 2.0) as f32,
                -0.001,
            ]],
            [[
                ((scene.workspace.x[1] - scene.workspace.x[0]) / 2.0) as f32,
                ((scene.workspace.y[1] - scene.workspace.y[0]) / 2.0) as f32,
                0.001,
            ]],
        )
        .with_colors([Color::from_unmultiplied_rgba(160, 160, 160, 120)])
        .with_labels(["workspace"]),
    )?;
    for frame in record.frames {
        rec.set_duration_secs(SIM_TIMELINE, frame.sim_s)?;
        let capsules = srem_robot::link_capsules(&frame.joints);
        let ends: Vec<([f64; 3], [f64; 3])> = capsules
            .iter()
            .map(|c| ([c.a_m.x, c.a_m.y, c.a_m.z], [c.b_m.x, c.b_m.y, c.b_m.z]))
            .collect();
        let (rotations, lengths): (Vec<Quaternion>, Vec<f32>) =
            ends.iter().map(|(a, b)| quaternion_z_onto(*a, *b)).unzip();
        rec.log(
            "sim/arm",
            &Capsules3D::from_lengths_and_radii(lengths, capsules.iter().map(|c| c.radius_m as f32))
                .with_translations(ends.iter().map(|(a, _)| f32x3(*a)))
                .with_quaternions(rotations)
                .with_labels(capsules.iter().map(|c| c.name))
                .with_colors(capsules.iter().map(|_| Color::from_rgb(90, 110, 140))),
        )?;
        let poses: Vec<([f64; 3], [f64; 4])> = scene
            .objects
            .iter()
            .map(|o| {
                frame
                    .objects
                    .iter()
                    .find(|f| f.id == o.id)
                    .map_or((o.position, yaw_quaternion(o.yaw)), |f| (f.position, f.rotation_xyzw))
            })
            .collect();
        log_objects(rec, "sim/objects", &scene.objects, &poses, 255, false)?;
        rec.log(
            "execution/suction",
            &Scalars::single(if frame.suction_on { 1.0 } else { 0.0 }),
        )?;
    }
    let execution = &record.output.execution;
    let mut ended_s = execution.settle.n_steps as f64 * srem_sim::DT_S;
    for action in &execution.actions {
        ended_s += action.sim_s;
        rec.set_duration_secs(SIM_TIMELINE, ended_s)?;
        rec.log("execution/error_xy_mm", &Scalars::single(1000.0 * action.error_xy_m))?;
        rec.log("execution/error_yaw_deg", &Scalars::single(action.error_yaw_deg))?;
        rec.log("execution/tilt_deg", &Scalars::single(action.tilt_deg))?;
        let outcome = serde_json::to_value(action.outcome)?;
        rec.log(
            "execution/actions",
            &TextLog::new(format!(
                "{}. {} {}{}: {:.1} mm off",
                action.index + 1,
                action.pick,
                outcome.as_str().unwrap_or("?"),
                action.reason.as_deref().map(|r| format!(" ({r})")).unwrap_or_default(),
                1000.0 * action.error_xy_m
            )),
        )?;
    }
    Ok(())
}
