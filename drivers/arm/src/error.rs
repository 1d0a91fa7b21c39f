//! What can go wrong driving an arm, by where it went wrong: a config field, a controller's or
//! bridge's reply, a safety rule's refusal, a fault the arm reported, a timeout, I/O with what it
//! was doing, the path a preview would send.
//!
//! Each error's text is whole (the words of what caused it included, as `outer: inner`), so `{}`
//! shows what the person needs and the server and the CLI print it as they are.

use std::time::Duration;

use srem_robot::MotionError;
use thiserror::Error;

use crate::refusal::Refusal;

/// The package's result.
pub type Result<T, E = ArmError> = std::result::Result<T, E>;

/// The peer a protocol reply or a timeout came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Peer {
    /// UR's Dashboard server (port 29999).
    Dashboard,
    /// UR's RTDE interface (port 30004).
    Rtde,
    /// UR's secondary interface that takes URScript programs (port 30002).
    Script,
}

impl std::fmt::Display for Peer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Peer::Dashboard => "Dashboard",
            Peer::Rtde => "RTDE",
            Peer::Script => "script",
        })
    }
}

/// Why the arm driver, a backend or a fake could not do what was asked.
#[derive(Debug, Error)]
pub enum ArmError {
    /// A field of an arm config is out of range, empty or inconsistent with another.
    #[error("{field} {problem}")]
    Config {
        /// The field's path in the file, e.g. `robot.host` or `limits.speed_m_s`.
        field: String,
        /// What is wrong with it, as a sentence that follows the field's name.
        problem: String,
    },
    /// A config file is not TOML of the expected shape.
    #[error("{what}: {error}")]
    ConfigSyntax {
        /// Which config (`arm config`, `ROS arm config`).
        what: &'static str,
        /// The TOML reader's words (with the line and column).
        error: toml::de::Error,
    },
    /// An arm config without the `[calibration]` table a new calibration replaces.
    #[error("the config has no [calibration] table to replace")]
    NoCalibrationTable,
    /// A calibration fit from fewer than 3 touched points.
    #[error("calibration needs at least 3 touched points, got {got}")]
    TooFewCalibrationPoints {
        /// How many were given.
        got: usize,
    },
    /// A calibration that cannot be fitted or applied.
    #[error("calibration: {problem}")]
    Calibration {
        /// What is wrong with the touched points or the fit.
        problem: String,
    },
    /// A UR controller's server answered something we cannot use.
    #[error("{peer}: {problem}")]
    Protocol {
        /// Which of the controller's servers.
        peer: Peer,
        /// What it answered, and what we expected.
        problem: String,
    },
    /// A UR controller's server did not answer in time.
    #[error("{peer}: {what}")]
    Timeout {
        /// Which of the controller's servers.
        peer: Peer,
        /// What did not happen in time.
        what: String,
    },
    /// The rosbridge connection or one of its frames.
    #[error("{problem}")]
    Bridge {
        /// What went wrong, naming the operation and the service, action or topic.
        problem: String,
    },
    /// Rosbridge sent nothing for a request within its timeout.
    #[error(
        "no answer from rosbridge within {} s to {op} {name}: rosbridge < 2.0, a missing server, or a bad \
         request (see the bridge's log)",
        seconds_of(.timeout)
    )]
    NoAnswer {
        /// The rosbridge operation (`call_service`, `send_action_goal`, …).
        op: String,
        /// The service, action or topic.
        name: String,
        /// How long it waited.
        timeout: Duration,
    },
    /// A MoveIt service (or the message it answered) refused or could not be read.
    #[error("{service}: {problem}")]
    MoveIt {
        /// The service (`/compute_ik`, …) or the message read.
        service: String,
        /// What it answered.
        problem: String,
    },
    /// A ROS message field out of its range, or a message we cannot use.
    #[error("{problem}")]
    Message {
        /// What is wrong with it.
        problem: String,
    },
    /// A trajectory the re-timing refuses (too few points, a jump, unusable caps).
    #[error("{problem}")]
    Trajectory {
        /// What is wrong with it.
        problem: String,
    },
    /// A robot adapter name that is none of the presets.
    #[error("unknown robot adapter {name:?}: one of ur, fr3, xarm, generic")]
    UnknownAdapter {
        /// The name given.
        name: String,
    },
    /// An object the gripper cannot take as planned.
    #[error("{problem}")]
    Grasp {
        /// Which object, and why.
        problem: String,
    },
    /// A path or timing a preview would send that the backend's checks refuse.
    #[error("{what}: {problem}")]
    Path {
        /// The segment or waypoint (`action 0 approach`, …).
        what: String,
        /// Which check refused it.
        problem: String,
    },
    /// A safety rule of the driver refused the request.
    #[error(transparent)]
    Refused(#[from] Refusal),
    /// The arm, its controller or its gripper reported a fault, or ended elsewhere than planned.
    #[error("{what}")]
    Fault {
        /// What the arm did or reported.
        what: String,
    },
    /// A Stop that the controller did not confirm: the arm may still be moving.
    #[error("{what}")]
    StopNotConfirmed {
        /// Why it is not confirmed (each attempt's words).
        what: String,
    },
    /// A fake controller asked to bind an address other than loopback.
    #[error("{what} binds loopback only; {host} is not a loopback address")]
    NotLoopback {
        /// Which fake.
        what: &'static str,
        /// The address asked for.
        host: std::net::IpAddr,
    },
    /// Reading, writing, binding or connecting failed.
    #[error("{context}: {error}")]
    Io {
        /// What was being done (`reading arm.toml`, `binding 127.0.0.1:30004`).
        context: String,
        /// The operating system's words.
        error: std::io::Error,
    },
    /// A JSON value could not be read or written.
    #[error("{context}: {error}")]
    Json {
        /// What was being read or written.
        context: String,
        /// serde_json's words.
        error: serde_json::Error,
    },
    /// The robot model could not give a validated motion.
    #[error(transparent)]
    Motion(#[from] MotionError),
    /// The robot model could not give a validated way home.
    #[error("the way home: {0}")]
    Home(#[from] srem_robot::HomeError),
    /// A URScript program that could not be written, or that the fake controller's interpreter
    /// refuses.
    #[error("{problem}")]
    Script {
        /// The line and what is wrong with it.
        problem: String,
    },
    /// An error with where it happened (a config file, a step, an operation) in front.
    #[error("{context}: {error}")]
    Context {
        /// Where it happened.
        context: String,
        /// What happened there.
        error: Box<ArmError>,
    },
}

impl ArmError {
    /// A config field's problem.
    pub fn config(field: impl Into<String>, problem: impl Into<String>) -> ArmError {
        ArmError::Config {
            field: field.into(),
            problem: problem.into(),
        }
    }

    /// A fault the arm reported.
    pub fn fault(what: impl Into<String>) -> ArmError {
        ArmError::Fault { what: what.into() }
    }

    /// A UR server's unusable reply.
    pub fn protocol(peer: Peer, problem: impl Into<String>) -> ArmError {
        ArmError::Protocol {
            peer,
            problem: problem.into(),
        }
    }

    /// A UR server's missing reply.
    pub fn timeout(peer: Peer, what: impl Into<String>) -> ArmError {
        ArmError::Timeout {
            peer,
            what: what.into(),
        }
    }

    /// A rosbridge problem.
    pub fn bridge(problem: impl Into<String>) -> ArmError {
        ArmError::Bridge {
            problem: problem.into(),
        }
    }

    /// A ROS message problem.
    pub fn message(problem: impl Into<String>) -> ArmError {
        ArmError::Message {
            problem: problem.into(),
        }
    }

    /// A refused path of a preview.
    pub fn path(what: impl Into<String>, problem: impl Into<String>) -> ArmError {
        ArmError::Path {
            what: what.into(),
            problem: problem.into(),
        }
    }

    /// An I/O failure while doing `context`.
    pub fn io(context: impl Into<String>, error: std::io::Error) -> ArmError {
        ArmError::Io {
            context: context.into(),
            error,
        }
    }

    /// Refuses a fake (`what`) asked to bind `host` unless it is a loopback address.
    pub fn require_loopback(what: &'static str, host: std::net::IpAddr) -> Result<()> {
        if host.is_loopback() {
            Ok(())
        } else {
            Err(ArmError::NotLoopback { what, host })
        }
    }

    /// This error with where it happened in front.
    pub fn context(self, context: impl Into<String>) -> ArmError {
        ArmError::Context {
            context: context.into(),
            error: Box::new(self),
        }
    }
}

/// Where an error happened, for any result whose error is (or becomes) an [`ArmError`].
pub trait Context<T> {
    /// The error with `context` in front.
    fn context(self, context: impl Into<String>) -> Result<T>;
    /// The error with the context `f` makes in front (made only on an error).
    fn with_context<S: Into<String>>(self, f: impl FnOnce() -> S) -> Result<T>;
}

impl<T, E: Into<ArmError>> Context<T> for std::result::Result<T, E> {
    fn context(self, context: impl Into<String>) -> Result<T> {
        self.map_err(|e| e.into().context(context))
    }

    fn with_context<S: Into<String>>(self, f: impl FnOnce() -> S) -> Result<T> {
        self.map_err(|e| e.into().context(f()))
    }
}

/// A duration in seconds as people write it: `5`, `0.25`.
pub fn seconds_text(d: Duration) -> String {
    let s = format!("{:.3}", d.as_secs_f64());
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

fn seconds_of(d: &Duration) -> String {
    seconds_text(*d)
}
