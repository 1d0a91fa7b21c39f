//! The ROS 2 backend (issue 18): the arm through a user's rosbridge_suite (≥ 2.0) and MoveIt 2's
//! move_group — the rosbridge client ([`bridge`]), the messages it carries ([`msgs`]) and the
//! robot presets ([`adapter`]).

pub mod adapter;
pub mod bridge;
pub mod msgs;

#[cfg(test)]
mod fake_tests;
