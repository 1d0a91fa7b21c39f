//! The arm in the world: the robot model's link capsules as kinematic bodies, each riding the DH
//! frame it is rigid in, and the suction cup riding the tool tip; all posed from joint angles
//! through the robot model's forward kinematics.

use nalgebra::{Isometry3, Point3};
use rapier3d::prelude::{Pose, Rotation, SharedShape, Vector};
use srem_robot::{Joints, forward_kinematics, link_capsules};

use crate::world::World;

/// Joint offsets used to find the frame each capsule is rigid in (any generic values do).
const PROBE_OFFSETS_RAD: Joints = [0.31, -0.47, 0.53, 0.61, -0.37, 0.71];

/// The capsule of the suction tool is cut back by the cup's length: the cup body takes its place.
const TOOL_CAPSULE: &str = "tool";

/// One link of the arm: the DH frame its capsule rides and its index among the world's links.
#[derive(Debug, Clone)]
pub(crate) struct Link {
    pub(crate) name: &'static str,
    frame: usize,
    world_index: usize,
}

/// The arm's links as placed in a world.
#[derive(Debug, Clone)]
pub(crate) struct Arm {
    links: Vec<Link>,
}

pub(crate) fn pose_of(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.quaternion();
    Pose::from_parts(
        Vector::new(t.x as f32, t.y as f32, t.z as f32),
        Rotation::from_xyzw(q.i as f32, q.j as f32, q.k as f32, q.w as f32).normalize(),
    )
}

fn local(frame: &Isometry3<f64>, p: &Point3<f64>) -> Point3<f64> {
    frame.inverse_transform_point(p)
}

impl Arm {
    /// Adds the arm's links to `world` at `joints` and parks the cup at the tool tip.
    pub(crate) fn new(world: &mut World, joints: &Joints, cup_length_m: f64) -> Arm {
        let capsules = link_capsules(joints);
        let frames = forward_kinematics(joints).frames_in_world;
        let probe: Joints = std::array::from_fn(|i| joints[i] + PROBE_OFFSETS_RAD[i]);
        let capsules_probe = link_capsules(&probe);
        let frames_probe = forward_kinematics(&probe).frames_in_world;
        let mut links = Vec::with_capacity(capsules.len());
        for (c, cp) in capsules.iter().zip(&capsules_probe) {
            let rigid_in = (0..frames.len()).find(|&f| {
                let same = |p: &Point3<f64>, q: &Point3<f64>| {
                    (local(&frames[f], p) - local(&frames_probe[f], q)).norm() < 1e-9
                };
                same(&c.a_m, &cp.a_m) && same(&c.b_m, &cp.b_m)
            });
            // Every capsule of a serial arm is rigid in some frame; one that is not is left out.
            let Some(frame) = rigid_in else { continue };
            let a = local(&frames[frame], &c.a_m);
            let mut b = local(&frames[frame], &c.b_m);
            if c.name == TOOL_CAPSULE {
                let axis = b - a;
                let length = axis.norm();
                if length > cup_length_m {
                    b = a + axis * ((length - cup_length_m) / length);
                }
            }
            let shape = SharedShape::capsule(
                Vector::new(a.x as f32, a.y as f32, a.z as f32),
                Vector::new(b.x as f32, b.y as f32, b.z as f32),
                c.radius_m as f32,
            );
            let world_index = world.add_link(shape, pose_of(&frames[frame]));
            links.push(Link {
                name: c.name,
                frame,
                world_index,
            });
        }
        let arm = Arm { links };
        let (tool, poses) = arm.poses(joints);
        world.teleport_arm(tool, &poses);
        arm
    }

    /// The tool tip pose and each link's pose at `joints`.
    fn poses(&self, joints: &Joints) -> (Pose, Vec<Pose>) {
        let fk = forward_kinematics(joints);
        let links = self
            .links
            .iter()
            .map(|l| pose_of(&fk.frames_in_world[l.frame]))
            .collect();
        (pose_of(&fk.tip_in_world), links)
    }

    /// Sets the arm's pose at the end of the next physics step.
    pub(crate) fn drive(&self, world: &mut World, joints: &Joints) {
        let (tool, poses) = self.poses(joints);
        world.drive_cup(tool);
        for (l, p) in self.links.iter().zip(poses) {
            world.drive_link(l.world_index, p);
        }
    }

    /// The name of the link at a world link index.
    pub(crate) fn link_name(&self, world_index: usize) -> &'static str {
        self.links
            .iter()
            .find(|l| l.world_index == world_index)
            .map_or("link", |l| l.name)
    }
}
