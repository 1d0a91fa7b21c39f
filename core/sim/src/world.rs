//! A scene as a rapier world: the table, one dynamic body per object, the kinematic arm links and
//! suction cup, stepped at 240 Hz.
//!
//! # Invariant
//! After loading, nothing sets an object's pose or velocity: objects move only through contacts and
//! the suction joint. Only kinematic bodies (the arm and its cup) are driven, by their next pose.

use rapier3d::parry::query::{self, ShapeCastOptions};
use rapier3d::prelude::*;
use srem_plan::{Object, Scene, Workspace};

use crate::config::{DT_S, GRAVITY_M_PER_S2, SimConfig};
use crate::error::SimError;
use crate::shapes::{self, ShapeKind};

/// Collision groups: the table (and the floor under it), the objects, the arm links, the cup.
const G_TABLE: Group = Group::GROUP_1;
const G_OBJECT: Group = Group::GROUP_2;
const G_LINK: Group = Group::GROUP_3;
const G_CUP: Group = Group::GROUP_4;

/// Collider tags kept in `user_data`.
const TAG_TABLE: u128 = 1;
const TAG_CUP: u128 = 2;
const TAG_LINK: u128 = 1 << 32;
const TAG_OBJECT: u128 = 1 << 64;

/// Margin of table around the workspace, metres: objects pushed past the workspace edge may stay
/// on the table for a while; past this they fall.
const TABLE_MARGIN_M: f64 = 0.05;
/// Thickness of the table box under z = 0, metres.
const TABLE_THICKNESS_M: f64 = 0.05;
/// Height of the floor that catches objects that fell off the table, metres.
const FLOOR_Z_M: f64 = -0.75;
/// Distance below which two surfaces count as touching, metres.
pub(crate) const TOUCH_M: f32 = 1e-3;
/// Natural frequency of every contact constraint, hertz.
const CONTACT_NATURAL_FREQUENCY_HZ: f32 = 120.0;
/// The seal test's ray starts this far behind the cup's face, metres.
const SEAL_RAY_BACK_M: f32 = 0.02;
/// How far off the cup's centre the surface's facing is also read, metres.
const SEAL_PROBE_M: f32 = 1.5e-3;
/// A surface seals when it is at most this far in front of the cup's face, metres.
const SEAL_GAP_M: f32 = 3e-3;
/// Gap left under an object lowered onto a container floor at load, metres.
const LOAD_GAP_M: f64 = 2e-4;
/// Consecutive at-rest steps that end settling.
const REST_STEPS: u32 = 12;

/// What the table says about an object: which collider of which kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Tag {
    Table,
    Cup,
    Link(usize),
    Object(usize),
}

fn tag_of(user_data: u128) -> Option<Tag> {
    match user_data {
        TAG_TABLE => Some(Tag::Table),
        TAG_CUP => Some(Tag::Cup),
        d if d >= TAG_OBJECT => Some(Tag::Object((d - TAG_OBJECT) as usize)),
        d if d >= TAG_LINK => Some(Tag::Link((d - TAG_LINK) as usize)),
        _ => None,
    }
}

/// One object of the scene and its body.
#[derive(Debug, Clone)]
pub(crate) struct SimObject {
    /// The object as the scene gave it.
    pub(crate) object: Object,
    pub(crate) kind: ShapeKind,
    pub(crate) body: RigidBodyHandle,
    pub(crate) collider: ColliderHandle,
}

/// A kinematic body of the arm and its collider.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Kinematic {
    pub(crate) body: RigidBodyHandle,
    pub(crate) collider: ColliderHandle,
}

/// The suction joint holding an object.
#[derive(Debug, Clone, Copy)]
struct Grip {
    joint: ImpulseJointHandle,
    object_idx: usize,
    /// Steps in a row with the joint force above the limit.
    over_limit_steps: u32,
}

/// The pose of one object as the physics has it, in the `final` format of the execution contract.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ObjectState {
    /// The object's id.
    pub id: String,
    /// Centre, world metres.
    pub position: [f64; 3],
    /// Turn of its x axis about world z, radians in (−π, π].
    pub yaw: f64,
    /// Angle between its z axis and world z, degrees.
    pub tilt_deg: f64,
    /// Whether it still stands on the table inside the workspace.
    pub on_table: bool,
}

/// How the scene came to rest.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Settle {
    /// Physics steps taken.
    pub n_steps: u64,
    /// Whether every object came to rest within the time allowed.
    pub settled: bool,
    /// The largest distance any object's centre moved, metres.
    pub drift_m: f64,
}

/// What the cup found when suction was switched on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Seal {
    /// The cup holds this object.
    Held(usize),
    /// The cup touches no object.
    NoContact,
    /// The cup touches an object but cannot seal on it (slanted face, rim, hole, suction off).
    Refused,
}

/// A rapier world built from a scene.
pub(crate) struct World {
    physics: PhysicsWorld,
    config: SimConfig,
    workspace: Workspace,
    objects: Vec<SimObject>,
    cup: Kinematic,
    links: Vec<Kinematic>,
    grip: Option<Grip>,
    n_steps: u64,
}

pub(crate) fn v3(p: [f64; 3]) -> Vector {
    Vector::new(p[0] as f32, p[1] as f32, p[2] as f32)
}

pub(crate) fn f64x3(p: Vector) -> [f64; 3] {
    [p.x as f64, p.y as f64, p.z as f64]
}

/// The yaw and tilt (degrees) of a body rotation, modulo the object's symmetry: the tilt is that
/// of whichever face-down pose looks the same as standing upright (a box or prism upside down; a
/// cube on any face; a box on a face of the same height), and the yaw that of its footprint then.
pub(crate) fn yaw_tilt(rotation: Rotation, kind: ShapeKind, size: [f64; 3]) -> (f64, f64) {
    let axes = [rotation * Vector::X, rotation * Vector::Y, rotation * Vector::Z];
    let flips = kind.is_flip_symmetric();
    let mut best = (2usize, (axes[2].z as f64).clamp(-1.0, 1.0));
    for (i, axis) in axes.iter().enumerate() {
        let same_height = i == 2 || (kind == ShapeKind::Box && (size[i] - size[2]).abs() < 1e-3);
        if !same_height {
            continue;
        }
        let up = if flips { (axis.z as f64).abs() } else { axis.z as f64 };
        if up > best.1 + 1e-12 {
            best = (i, up.clamp(-1.0, 1.0));
        }
    }
    let (up_axis, cos_tilt) = best;
    // The footprint's x axis: x, unless x is up (then z, as long as x is).
    let x = axes[if up_axis == 0 { 2 } else { 0 }];
    let yaw = (x.y as f64).atan2(x.x as f64);
    (yaw, cos_tilt.acos().to_degrees())
}

fn object_pose(object: &Object) -> Pose {
    Pose::from_parts(v3(object.position), Rotation::from_rotation_z(object.yaw as f32))
}

impl World {
    /// Builds the world: table top at z = 0, each object at its scene pose (an object standing in a
    /// container is lowered onto the container's floor), the cup parked at `cup_pose`. Fails with
    /// [`SimError::Overlap`] naming the two objects when the start is unphysical.
    pub(crate) fn new(scene: &Scene, config: &SimConfig) -> Result<World, SimError> {
        config.validate()?;
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::new(0.0, 0.0, -GRAVITY_M_PER_S2 as f32);
        let params = &mut physics.integration_parameters;
        params.dt = DT_S as f32;
        // Objects are 2–15 cm: tolerances scaled to a 10 cm unit (2 mm speculative margin, 0.5 mm slop).
        params.length_unit = 0.1;
        params.num_solver_iterations = config.solver_iterations;
        // Stiffer contacts than rapier's (30 Hz between bodies, 60 Hz on fixed ones), the same for
        // both: with the defaults a stack of three 4 cm cubes sinks into itself by 0.7 mm in 10 s,
        // at 120 Hz by 0.05 mm (half a period is still 2 steps of 1/240 s).
        params.contact_softness.natural_frequency = CONTACT_NATURAL_FREQUENCY_HZ;
        params.static_contact_softness.natural_frequency = CONTACT_NATURAL_FREQUENCY_HZ;
        // A recycled contact pair skips the joint's contact filter until the pair moves, and a cup
        // and what it holds never move apart: recycling would keep the cup pushing its load away.
        params.contact_recycling = false;
        let friction = config.friction as f32;

        let ws = scene.workspace;
        let table_center = [0.5 * (ws.x[0] + ws.x[1]), 0.5 * (ws.y[0] + ws.y[1])];
        let table_half = [
            0.5 * (ws.x[1] - ws.x[0]) + TABLE_MARGIN_M,
            0.5 * (ws.y[1] - ws.y[0]) + TABLE_MARGIN_M,
        ];
        let fixed = physics.insert_body(RigidBodyBuilder::fixed());
        let table_groups = InteractionGroups::new(G_TABLE, G_OBJECT | G_LINK | G_CUP, InteractionTestMode::And);
        physics.insert_collider(
            ColliderBuilder::cuboid(
                table_half[0] as f32,
                table_half[1] as f32,
                (TABLE_THICKNESS_M / 2.0) as f32,
            )
            .translation(v3([table_center[0], table_center[1], -TABLE_THICKNESS_M / 2.0]))
            .friction(friction)
            .collision_groups(table_groups)
            .user_data(TAG_TABLE),
            Some(fixed),
        );
        physics.insert_collider(
            ColliderBuilder::cuboid(5.0, 5.0, 0.05)
                .translation(v3([0.0, 0.0, FLOOR_Z_M - 0.05]))
                .friction(friction)
                .collision_groups(InteractionGroups::new(G_TABLE, G_OBJECT, InteractionTestMode::And))
                .user_data(TAG_TABLE),
            Some(fixed),
        );

        let poses = load_poses(scene, config)?;
        let mut objects = Vec::with_capacity(scene.objects.len());
        for (i, (object, pose)) in scene.objects.iter().zip(poses).enumerate() {
            let kind = ShapeKind::of(&object.category);
            let body = physics.insert_body(RigidBodyBuilder::dynamic().pose(pose).can_sleep(true));
            let collider = physics.insert_collider(
                ColliderBuilder::new(shapes::shape(kind, object.size))
                    .density(config.density_kg_per_m3 as f32)
                    .friction(friction)
                    .user_data(TAG_OBJECT + i as u128),
                Some(body),
            );
            objects.push(SimObject {
                object: object.clone(),
                kind,
                body,
                collider,
            });
        }

        let s = config.suction;
        let cup_body = physics.insert_body(
            RigidBodyBuilder::kinematic_position_based().pose(Pose::from_translation(Vector::new(0.5, 0.0, 0.6))),
        );
        // The cup's face is the tool point; its body runs back along −z of the tool frame.
        let cup_collider = physics.insert_collider(
            ColliderBuilder::new(shapes::shape(
                ShapeKind::Cylinder,
                [2.0 * s.cup_radius_m, 2.0 * s.cup_radius_m, s.cup_length_m],
            ))
            .position(Pose::from_translation(v3([0.0, 0.0, -s.cup_length_m / 2.0])))
            .friction(friction)
            .collision_groups(InteractionGroups::new(
                G_CUP,
                G_OBJECT | G_TABLE,
                InteractionTestMode::And,
            ))
            .active_collision_types(ActiveCollisionTypes::default() | ActiveCollisionTypes::KINEMATIC_FIXED)
            .user_data(TAG_CUP),
            Some(cup_body),
        );
        Ok(World {
            physics,
            config: *config,
            workspace: ws,
            objects,
            cup: Kinematic {
                body: cup_body,
                collider: cup_collider,
            },
            links: Vec::new(),
            grip: None,
            n_steps: 0,
        })
    }

    /// Adds a kinematic arm link with this shape (in the link's frame) at `pose`; returns its index.
    pub(crate) fn add_link(&mut self, shape: SharedShape, pose: Pose) -> usize {
        let index = self.links.len();
        let body = self
            .physics
            .insert_body(RigidBodyBuilder::kinematic_position_based().pose(pose));
        let collider = self.physics.insert_collider(
            ColliderBuilder::new(shape)
                .friction(self.config.friction as f32)
                .collision_groups(InteractionGroups::new(
                    G_LINK,
                    G_OBJECT | G_TABLE,
                    InteractionTestMode::And,
                ))
                .active_collision_types(ActiveCollisionTypes::default() | ActiveCollisionTypes::KINEMATIC_FIXED)
                .user_data(TAG_LINK + index as u128),
            Some(body),
        );
        self.links.push(Kinematic { body, collider });
        index
    }

    /// Sets where the cup (its face, the tool point, with the tool axis along local +z) is at the
    /// end of the next step.
    pub(crate) fn drive_cup(&mut self, tool_pose: Pose) {
        if let Some(body) = self.physics.bodies.get_mut(self.cup.body) {
            body.set_next_kinematic_position(tool_pose);
        }
    }

    /// Sets where link `index` is at the end of the next step.
    pub(crate) fn drive_link(&mut self, index: usize, pose: Pose) {
        if let Some(link) = self.links.get(index)
            && let Some(body) = self.physics.bodies.get_mut(link.body)
        {
            body.set_next_kinematic_position(pose);
        }
    }

    /// Places the cup and links at once (before any step, or while parked), with no motion.
    pub(crate) fn teleport_arm(&mut self, tool_pose: Pose, link_poses: &[Pose]) {
        let handles: Vec<(RigidBodyHandle, Pose)> = std::iter::once((self.cup.body, tool_pose))
            .chain(self.links.iter().zip(link_poses).map(|(l, p)| (l.body, *p)))
            .collect();
        for (handle, pose) in handles {
            if let Some(body) = self.physics.bodies.get_mut(handle) {
                body.set_position(pose, false);
                body.set_next_kinematic_position(pose);
            }
        }
    }

    /// One physics step, then the suction force check. Returns the object the cup lost this step
    /// (its joint force stayed above the limit).
    pub(crate) fn step(&mut self) -> Option<usize> {
        self.physics.step();
        self.n_steps += 1;
        let grip = self.grip.as_mut()?;
        let force_n = self
            .physics
            .impulse_joints
            .get(grip.joint)
            .map(|j| joint_force_n(&j.impulses, self.config.solver_iterations))
            .unwrap_or(0.0);
        if force_n > self.config.suction.force_limit_n {
            grip.over_limit_steps += 1;
        } else {
            grip.over_limit_steps = 0;
        }
        if grip.over_limit_steps >= self.config.suction.break_steps {
            let lost = grip.object_idx;
            self.release();
            return Some(lost);
        }
        None
    }

    /// Steps until every object rests (or `config.max_settle_s` passes), keeping the arm still.
    pub(crate) fn settle(&mut self) -> Settle {
        let start: Vec<Vector> = self.objects.iter().map(|o| self.body(o.body).translation()).collect();
        let max_steps = (self.config.max_settle_s / DT_S).ceil() as u64;
        let mut rest = 0;
        let mut n_steps = 0;
        while n_steps < max_steps && rest < REST_STEPS {
            self.step();
            n_steps += 1;
            rest = if self.at_rest() { rest + 1 } else { 0 };
        }
        let drift_m = self
            .objects
            .iter()
            .zip(&start)
            .map(|(o, s)| (self.body(o.body).translation() - *s).length() as f64)
            .fold(0.0, f64::max);
        Settle {
            n_steps,
            settled: rest >= REST_STEPS,
            drift_m,
        }
    }

    /// Whether every free object is asleep or slower than the rest thresholds.
    pub(crate) fn at_rest(&self) -> bool {
        let held = self.held();
        self.objects.iter().enumerate().all(|(i, o)| {
            let b = self.body(o.body);
            Some(i) == held
                || b.is_sleeping()
                || ((b.linvel().length() as f64) < self.config.rest_speed_m_per_s
                    && (b.angvel().length() as f64) < self.config.rest_spin_rad_per_s)
        })
    }

    fn body(&self, handle: RigidBodyHandle) -> &RigidBody {
        // Handles come from this world's own inserts and bodies are never removed.
        &self.physics.bodies[handle]
    }

    /// The body of object `index`.
    pub(crate) fn object_body(&self, index: usize) -> &RigidBody {
        self.body(self.objects[index].body)
    }

    /// The objects as loaded.
    /// What a camera sees: the table and every object, each collider with what it is (the arm
    /// counts as parked out of view; the floor that catches what falls is not drawn, the room
    /// around the table being no part of the scene).
    pub(crate) fn visible_colliders(&self) -> Vec<(Tag, &Collider)> {
        self.physics
            .colliders
            .iter()
            .filter_map(|(_, c)| match tag_of(c.user_data) {
                Some(Tag::Table) if c.compute_aabb().maxs.z < FLOOR_Z_M as f32 / 2.0 => None,
                Some(tag @ (Tag::Table | Tag::Object(_))) => Some((tag, c)),
                _ => None,
            })
            .collect()
    }

    pub(crate) fn objects(&self) -> &[SimObject] {
        &self.objects
    }

    /// The index of the object with this id.
    pub(crate) fn index_of(&self, id: &str) -> Option<usize> {
        self.objects.iter().position(|o| o.object.id == id)
    }

    /// The cup's current pose (face centre, tool axis along local +z).
    pub(crate) fn cup_pose(&self) -> Pose {
        *self.body(self.cup.body).position()
    }

    /// The object the cup holds.
    pub(crate) fn held(&self) -> Option<usize> {
        self.grip.map(|g| g.object_idx)
    }

    /// The current suction joint force, newtons (0 when nothing is held).
    #[cfg(test)]
    pub(crate) fn suction_force_n(&self) -> f64 {
        self.grip
            .and_then(|g| self.physics.impulse_joints.get(g.joint))
            .map(|j| joint_force_n(&j.impulses, self.config.solver_iterations))
            .unwrap_or(0.0)
    }

    /// Simulated time so far, seconds.
    pub(crate) fn sim_s(&self) -> f64 {
        self.n_steps as f64 * DT_S
    }

    /// Physics steps so far.
    pub(crate) fn n_steps(&self) -> u64 {
        self.n_steps
    }

    /// The tags of everything a collider touches (manifold points closer than `TOUCH_M`), with the
    /// normal of the contact in world space pointing away from `collider`.
    fn touching(&self, collider: ColliderHandle) -> Vec<(Tag, Vector)> {
        let mut out = Vec::new();
        for pair in self.physics.contact_pairs_with(collider) {
            let (other, sign) = if pair.collider1 == collider {
                (pair.collider2, 1.0)
            } else {
                (pair.collider1, -1.0)
            };
            let Some(tag) = self.physics.colliders.get(other).and_then(|c| tag_of(c.user_data)) else {
                continue;
            };
            for manifold in pair.manifolds() {
                if manifold.points.iter().any(|p| p.dist < TOUCH_M) {
                    out.push((tag, manifold.data.normal * sign));
                    break;
                }
            }
        }
        out
    }

    /// The objects the cup touches.
    pub(crate) fn cup_touches(&self) -> Vec<usize> {
        let mut ids: Vec<usize> = self
            .touching(self.cup.collider)
            .into_iter()
            .filter_map(|(t, _)| if let Tag::Object(i) = t { Some(i) } else { None })
            .collect();
        ids.sort_unstable();
        ids.dedup();
        ids
    }

    /// Whether the cup touches the table.
    pub(crate) fn cup_touches_table(&self) -> bool {
        self.touching(self.cup.collider).iter().any(|(t, _)| *t == Tag::Table)
    }

    /// Whether the held object touches anything but the cup (the table or another object).
    pub(crate) fn held_touches_something(&self) -> bool {
        let Some(i) = self.held() else { return false };
        self.touching(self.objects[i].collider)
            .iter()
            .any(|(t, _)| matches!(t, Tag::Table) || matches!(t, Tag::Object(j) if *j != i))
    }

    /// The (link, object) pairs in contact, held object excluded.
    pub(crate) fn link_contacts(&self) -> Vec<(usize, usize)> {
        let held = self.held();
        let mut out = Vec::new();
        for (li, link) in self.links.iter().enumerate() {
            for (tag, _) in self.touching(link.collider) {
                if let Tag::Object(oi) = tag
                    && Some(oi) != held
                {
                    out.push((li, oi));
                }
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Switches suction on: seals on an object the cup touches when the contact normal is within
    /// the seal angle of the cup's axis and the object's surface lies under the cup's centre.
    pub(crate) fn suction_on(&mut self) -> Seal {
        if let Some(i) = self.held() {
            return Seal::Held(i);
        }
        let cup = self.cup_pose();
        let axis = cup.rotation * Vector::Z;
        let touches = self.touching(self.cup.collider);
        if !touches.iter().any(|(t, _)| matches!(t, Tag::Object(_))) {
            return Seal::NoContact;
        }
        if !self.config.suction.enabled {
            return Seal::Refused;
        }
        let cos_max = self.config.suction.seal_max_angle_deg.to_radians().cos() as f32;
        // Rays from inside the cup's body (no object can be there) down past its face: parry's ray
        // cast on a convex piece is unreliable when the ray starts within a few millimetres of it,
        // and its normal is ill-defined on the seam between two pieces of a compound, so the
        // surface's facing is also read a little way off the centre.
        let side = cup.rotation * Vector::X;
        let across = cup.rotation * Vector::Y;
        let origin = cup.translation - axis * SEAL_RAY_BACK_M;
        let rays = [
            Vector::ZERO,
            side * SEAL_PROBE_M,
            -side * SEAL_PROBE_M,
            across * SEAL_PROBE_M,
            -across * SEAL_PROBE_M,
        ]
        .map(|offset| Ray::new(origin + offset, axis));
        for (tag, _) in touches {
            let Tag::Object(i) = tag else { continue };
            let o = &self.objects[i];
            let Some(collider) = self.physics.colliders.get(o.collider) else {
                continue;
            };
            // The surface under the cup's centre must belong to this object, and face the cup.
            let hits = rays.map(|ray| {
                collider
                    .shape()
                    .cast_ray_and_get_normal(collider.position(), &ray, SEAL_RAY_BACK_M + SEAL_GAP_M, true)
            });
            let facing = |h: &Option<rapier3d::parry::query::RayIntersection>| {
                h.is_some_and(|h| h.normal.length() < 0.5 || (-h.normal).dot(axis) >= cos_max)
            };
            let faces_cup = hits[0].is_some() && hits.iter().any(facing);
            if !faces_cup {
                continue;
            }
            let obj_pose = *self.body(o.body).position();
            let joint = FixedJointBuilder::new()
                .local_frame1(cup.inverse() * obj_pose)
                .local_frame2(Pose::IDENTITY)
                .contacts_enabled(false);
            let body = o.body;
            let handle = self.physics.insert_impulse_joint(self.cup.body, body, joint);
            self.physics.wake_up(body, true);
            self.grip = Some(Grip {
                joint: handle,
                object_idx: i,
                over_limit_steps: 0,
            });
            return Seal::Held(i);
        }
        Seal::Refused
    }

    /// Switches suction off, letting go of whatever the cup holds.
    pub(crate) fn release(&mut self) {
        if let Some(grip) = self.grip.take() {
            self.physics.impulse_joints.remove(grip.joint, true);
        }
    }

    /// Every object's pose as the physics has it, in scene order.
    pub(crate) fn object_states(&self) -> Vec<ObjectState> {
        self.objects
            .iter()
            .map(|o| {
                let b = self.body(o.body);
                let (yaw, tilt_deg) = yaw_tilt(*b.rotation(), o.kind, o.object.size);
                let position = f64x3(b.translation());
                let bottom_ok = position[2] > -0.01;
                ObjectState {
                    id: o.object.id.clone(),
                    position,
                    yaw,
                    tilt_deg,
                    on_table: bottom_ok && self.workspace.contains([position[0], position[1]]),
                }
            })
            .collect()
    }

    /// A version-1 scene of the objects still on the table, at their current poses (size, colour
    /// and category as loaded).
    pub(crate) fn scene_now(&self) -> Scene {
        let objects = self
            .objects
            .iter()
            .zip(self.object_states())
            .filter(|(_, s)| s.on_table)
            .map(|(o, s)| Object {
                position: s.position,
                yaw: s.yaw,
                ..o.object.clone()
            })
            .collect();
        Scene {
            version: 1,
            workspace: self.workspace,
            objects,
        }
    }

    /// A 64-bit FNV-1a hash, as 16 hex digits, over the step count and every body's pose and
    /// velocity bit patterns (objects in scene order, then the cup and links). The same episode
    /// gives the same hash in any process of the same build (rapier's enhanced determinism).
    pub(crate) fn state_hash(&self) -> String {
        let mut h = Fnv::default();
        h.write(&self.n_steps.to_le_bytes());
        let bodies = self
            .objects
            .iter()
            .map(|o| o.body)
            .chain(std::iter::once(self.cup.body))
            .chain(self.links.iter().map(|l| l.body));
        for handle in bodies {
            let b = self.body(handle);
            let r = b.rotation();
            let t = b.translation();
            let lv = b.linvel();
            let av = b.angvel();
            for x in [t.x, t.y, t.z, r.x, r.y, r.z, r.w, lv.x, lv.y, lv.z, av.x, av.y, av.z] {
                h.write(&x.to_bits().to_le_bytes());
            }
        }
        format!("{:016x}", h.0)
    }
}

/// 64-bit FNV-1a.
struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

/// The force of a joint from its last impulses, newtons. Rapier writes back the impulse of the
/// last of its `solver_iterations` substeps, each `DT_S / solver_iterations` long.
fn joint_force_n(impulses: &SpatialVector, solver_iterations: usize) -> f64 {
    let lin = (impulses[0] as f64).hypot(impulses[1] as f64).hypot(impulses[2] as f64);
    lin * solver_iterations as f64 / DT_S
}

/// Checks the start for overlaps and returns each object's load pose: its scene pose, except that
/// an object whose footprint lies in a container's is lowered from above onto what it meets there.
fn load_poses(scene: &Scene, config: &SimConfig) -> Result<Vec<Pose>, SimError> {
    let kinds: Vec<ShapeKind> = scene.objects.iter().map(|o| ShapeKind::of(&o.category)).collect();
    let shapes: Vec<SharedShape> = scene
        .objects
        .iter()
        .zip(&kinds)
        .map(|(o, &k)| shapes::shape(k, o.size))
        .collect();
    let mut poses: Vec<Pose> = scene.objects.iter().map(object_pose).collect();
    for (i, object) in scene.objects.iter().enumerate() {
        for (f, field) in [(object.size, "size"), (object.position, "position")] {
            if f.iter().any(|x| !x.is_finite()) || (field == "size" && f.iter().any(|&x| x <= 0.0)) {
                return Err(SimError::invalid(
                    format!("objects[{i}].{field}"),
                    "must be finite (sizes positive)",
                ));
            }
        }
    }
    // Lower contained objects onto their container.
    for (i, object) in scene.objects.iter().enumerate() {
        if kinds[i].is_container() {
            continue;
        }
        let fp = object.footprint();
        let area = fp.area();
        let container = scene.objects.iter().enumerate().find(|(j, c)| {
            *j != i && kinds[*j].is_container() && area > 0.0 && fp.intersection_area(&c.footprint()) / area > 0.8
        });
        let Some((j, c)) = container else { continue };
        let top = c.position[2] + c.size[2] / 2.0 + object.size[2];
        let start = Pose::from_parts(v3([object.position[0], object.position[1], top]), poses[i].rotation);
        let hit = query::cast_shapes(
            &start,
            Vector::new(0.0, 0.0, -1.0),
            &*shapes[i],
            &poses[j],
            Vector::ZERO,
            &*shapes[j],
            ShapeCastOptions::with_max_time_of_impact(top as f32 + 1.0),
        );
        if let Ok(Some(hit)) = hit {
            let z = (top - hit.time_of_impact as f64 + LOAD_GAP_M).max(object.position[2]);
            poses[i].translation.z = z as f32;
        }
    }
    // Overlaps between objects and with the table top.
    let table_shape = SharedShape::cuboid(10.0, 10.0, 0.5);
    let table_pose = Pose::from_translation(Vector::new(0.0, 0.0, -0.5));
    let tol = config.overlap_tolerance_m;
    for i in 0..poses.len() {
        let depth = penetration_m(&poses[i], &shapes[i], &table_pose, &table_shape);
        if depth > tol {
            return Err(SimError::Overlap {
                a: scene.objects[i].id.clone(),
                b: "table".into(),
                depth_m: depth,
            });
        }
        for j in i + 1..poses.len() {
            let depth = penetration_m(&poses[i], &shapes[i], &poses[j], &shapes[j]);
            if depth > tol {
                return Err(SimError::Overlap {
                    a: scene.objects[i].id.clone(),
                    b: scene.objects[j].id.clone(),
                    depth_m: depth,
                });
            }
        }
    }
    Ok(poses)
}

/// How deep two posed shapes interpenetrate, metres (0 when apart or touching).
fn penetration_m(p1: &Pose, s1: &SharedShape, p2: &Pose, s2: &SharedShape) -> f64 {
    match query::contact(p1, &**s1, p2, &**s2, 0.0) {
        Ok(Some(c)) => (-c.dist as f64).max(0.0),
        _ => 0.0,
    }
}
