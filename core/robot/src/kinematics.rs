//! The UR5e's forward kinematics: UR's DH table, every joint frame, the flange and the suction tip
//! in the world frame, and the tip's geometric Jacobian.
//!
//! The world frame is the DH base frame (frame 0), as in Ravens. Frame `i` (1..=6) is the frame after
//! joint `i`; joint `i` turns about the z axis of frame `i − 1`; frame 6 is the flange. The suction tip
//! lies [`TIP_OFFSET_M`] past the flange along the flange's z axis, with the flange's orientation.

use std::f64::consts::PI;

use nalgebra::{
    Isometry3, IsometryMatrix3, Matrix3, Matrix6, Point3, Rotation3, Translation3, UnitQuaternion, Vector3,
};

/// Joint angles in radians: shoulder pan, shoulder lift, elbow, wrist 1, wrist 2, wrist 3.
pub type Joints = [f64; 6];

/// Ravens' home joints `[−1, −0.5, 0.5, −0.5, −0.5, 0]·π`: the tool points down above the table centre.
pub const HOME_JOINTS: Joints = [-PI, -0.5 * PI, 0.5 * PI, -0.5 * PI, -0.5 * PI, 0.0];

/// Distance from the flange to the suction tip along the flange's z axis, metres.
pub const TIP_OFFSET_M: f64 = 0.12;

/// UR5e DH lengths (UR's published table, e-Series), metres.
pub(crate) const D1_M: f64 = 0.1625;
pub(crate) const A2_M: f64 = -0.425;
pub(crate) const A3_M: f64 = -0.3922;
pub(crate) const D4_M: f64 = 0.1333;
pub(crate) const D5_M: f64 = 0.0997;
pub(crate) const D6_M: f64 = 0.0996;

/// One row of the standard DH table: `A_i = Rz(θ_i)·Tz(d)·Tx(a)·Rx(α)`.
struct DhRow {
    a_m: f64,
    d_m: f64,
    alpha_rad: f64,
}

const DH: [DhRow; 6] = [
    DhRow {
        a_m: 0.0,
        d_m: D1_M,
        alpha_rad: PI / 2.0,
    },
    DhRow {
        a_m: A2_M,
        d_m: 0.0,
        alpha_rad: 0.0,
    },
    DhRow {
        a_m: A3_M,
        d_m: 0.0,
        alpha_rad: 0.0,
    },
    DhRow {
        a_m: 0.0,
        d_m: D4_M,
        alpha_rad: PI / 2.0,
    },
    DhRow {
        a_m: 0.0,
        d_m: D5_M,
        alpha_rad: -PI / 2.0,
    },
    DhRow {
        a_m: 0.0,
        d_m: D6_M,
        alpha_rad: 0.0,
    },
];

/// The transform of DH row `row` (0-based) at joint angle `theta_rad`, exact cos/sin of α.
pub(crate) fn dh_transform(row: usize, theta_rad: f64) -> IsometryMatrix3<f64> {
    let r = &DH[row];
    let (s, c) = theta_rad.sin_cos();
    // cos/sin of α ∈ {0, ±π/2} exactly, so frames stay orthonormal to the last bit.
    let (sa, ca) = if r.alpha_rad == 0.0 {
        (0.0, 1.0)
    } else {
        (r.alpha_rad.signum(), 0.0)
    };
    let m = Matrix3::new(c, -s * ca, s * sa, s, c * ca, -c * sa, 0.0, sa, ca);
    IsometryMatrix3::from_parts(
        Translation3::new(r.a_m * c, r.a_m * s, r.d_m),
        Rotation3::from_matrix_unchecked(m),
    )
}

/// The DH frames 0..=6 in the world, as rotation-matrix isometries (the exact form used inside).
pub(crate) fn dh_frames(joints: &Joints) -> [IsometryMatrix3<f64>; 7] {
    let mut frames = [IsometryMatrix3::identity(); 7];
    for i in 0..6 {
        frames[i + 1] = frames[i] * dh_transform(i, joints[i]);
    }
    frames
}

/// The flange pose in the world.
pub(crate) fn flange_matrix(joints: &Joints) -> IsometryMatrix3<f64> {
    dh_frames(joints)[6]
}

/// The suction tip pose in the world.
pub(crate) fn tip_matrix(joints: &Joints) -> IsometryMatrix3<f64> {
    flange_matrix(joints) * Translation3::new(0.0, 0.0, TIP_OFFSET_M)
}

/// The tip position in the world, metres.
pub(crate) fn tip_position(joints: &Joints) -> Point3<f64> {
    Point3::from(tip_matrix(joints).translation.vector)
}

/// World poses of the arm's frames for one set of joints.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkFrames {
    /// DH frames 0..=6 in the world: index 0 is the base (the identity), index `i` the frame after
    /// joint `i`, index 6 the flange. Joint `i` turns about the z axis of frame `i − 1`.
    pub frames_in_world: [Isometry3<f64>; 7],
    /// The suction tip: [`TIP_OFFSET_M`] past the flange along its z axis, same orientation.
    pub tip_in_world: Isometry3<f64>,
}

impl LinkFrames {
    /// The flange (DH frame 6) in the world.
    pub fn flange_in_world(&self) -> &Isometry3<f64> {
        &self.frames_in_world[6]
    }
}

fn to_quaternion_isometry(m: &IsometryMatrix3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(m.translation, UnitQuaternion::from_rotation_matrix(&m.rotation))
}

/// Forward kinematics: the world pose of every DH frame, the flange and the suction tip.
pub fn forward_kinematics(joints: &Joints) -> LinkFrames {
    let frames = dh_frames(joints);
    let tip = frames[6] * Translation3::new(0.0, 0.0, TIP_OFFSET_M);
    LinkFrames {
        frames_in_world: frames.map(|f| to_quaternion_isometry(&f)),
        tip_in_world: to_quaternion_isometry(&tip),
    }
}

/// The geometric Jacobian of the suction tip: rows 0..3 map joint speeds (rad/s) to the tip's linear
/// velocity (m/s), rows 3..6 to its angular velocity (rad/s), all in the world frame.
pub fn tip_jacobian(joints: &Joints) -> Matrix6<f64> {
    jacobian_of_frames(&dh_frames(joints))
}

/// The tip Jacobian from already computed DH frames.
pub(crate) fn jacobian_of_frames(frames: &[IsometryMatrix3<f64>; 7]) -> Matrix6<f64> {
    let tip = (frames[6] * Translation3::new(0.0, 0.0, TIP_OFFSET_M))
        .translation
        .vector;
    let mut jacobian = Matrix6::zeros();
    for i in 0..6 {
        let axis: Vector3<f64> = frames[i].rotation.matrix().column(2).into_owned();
        let linear = axis.cross(&(tip - frames[i].translation.vector));
        jacobian.fixed_view_mut::<3, 1>(0, i).copy_from(&linear);
        jacobian.fixed_view_mut::<3, 1>(3, i).copy_from(&axis);
    }
    jacobian
}

/// A tool pose with the tool pointing straight down: the tip position and a turn about world z.
///
/// The tip frame is `Rz(yaw)·Rx(π)`: its z axis points down (−z of the world) and its x axis lies
/// along (cos yaw, sin yaw, 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToolPose {
    /// Tip position in the world, metres.
    pub tip_m: Point3<f64>,
    /// Turn of the tool about world z, radians.
    pub yaw_rad: f64,
}

impl ToolPose {
    /// The tip frame in the world.
    pub fn to_isometry(self) -> Isometry3<f64> {
        to_quaternion_isometry(&self.to_matrix())
    }

    pub(crate) fn to_matrix(self) -> IsometryMatrix3<f64> {
        let (s, c) = self.yaw_rad.sin_cos();
        // Rz(yaw)·Rx(π), written out so that the z axis is exactly (0, 0, −1).
        let m = Matrix3::new(c, s, 0.0, s, -c, 0.0, 0.0, 0.0, -1.0);
        IsometryMatrix3::from_parts(
            Translation3::from(self.tip_m.coords),
            Rotation3::from_matrix_unchecked(m),
        )
    }

    /// The yaw of a tip frame's x axis about world z (meaningful when the tool points down).
    pub fn yaw_of(tip_in_world: &Isometry3<f64>) -> f64 {
        let x_axis = tip_in_world.rotation * Vector3::x();
        x_axis.y.atan2(x_axis.x)
    }
}
