//! Tests of `srem-robot`: kinematics, inverse kinematics, planning and validation.

mod ik;
mod kinematics;
mod planner;
mod scenes;
mod validator;
