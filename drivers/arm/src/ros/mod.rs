//! Dispatch to any ROS 2 arm through a user's rosbridge_suite (≥ 2.0) and MoveIt 2's move_group
//! (issue 18): the rosbridge client ([`bridge`]) and its wire ([`wire`]) and the messages it carries ([`msgs`]), MoveIt's
//! services ([`moveit`]), the robot presets ([`adapter`]: UR, Franka FR3, xArm, any
//! `GripperCommand` gripper), the steps a preview plans ([`steps`]) and their re-timing
//! ([`retime`]), the config ([`config`]) and the backend of the driver ([`backend`]). The safety
//! rules are the driver's, as for UR.

pub mod adapter;
pub mod backend;
pub mod bridge;
pub mod config;
pub mod moveit;
pub mod msgs;
pub mod retime;
pub mod steps;
pub mod wire;

#[cfg(test)]
mod fake_tests;
#[cfg(test)]
mod path_tests;
#[cfg(test)]
mod tests;
