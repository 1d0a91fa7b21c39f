//! How an execution runs: open or closed loop, the closed loop's done IoU and retry rounds (the
//! paper's written once, in [`ClosedLoop::PAPER`]), and how the arm knows where things are. Each
//! name is the same everywhere: the command line (`FromStr`), the page's messages and the JSON
//! output (serde), and the summaries (`Display`).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::Error;

/// Open loop, or the paper's closed loop: `open` or `closed`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Loop {
    /// The planned actions run once.
    #[default]
    Open,
    /// After the actions, look again and judge the round: with the instruction's terms
    /// ([`ExecuteRequest::terms`](crate::run::ExecuteRequest::terms)), it failed when a term the
    /// plan satisfies does not hold on what the look saw (the concepts' own energies and
    /// thresholds), an object a term names was not found, or an object of a term the look could
    /// not judge is off its goal box; without them, when an object's seen footprint overlaps its
    /// goal footprint by less than [`ClosedLoop::done_iou`] (IoU) or an object was not found. A
    /// failed round is followed by one that picks and places again every object off its goal box,
    /// for at most [`ClosedLoop::max_retry_rounds`] more rounds. A knocked object that was not to
    /// move counts too: its goal is where it was.
    Closed,
}

/// How the closed loop judges a look and how often it tries again; an open loop reads neither.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ClosedLoop {
    /// IoU of an object's seen footprint with its goal footprint at which it is done.
    pub done_iou: f64,
    /// Rounds of retries after the first.
    pub max_retry_rounds: u32,
}

impl ClosedLoop {
    /// The paper's loop: done at a footprint IoU of 0.5, at most two rounds of retries.
    pub const PAPER: ClosedLoop = ClosedLoop {
        done_iou: 0.5,
        max_retry_rounds: 2,
    };
}

impl Default for ClosedLoop {
    /// [`ClosedLoop::PAPER`].
    fn default() -> Self {
        ClosedLoop::PAPER
    }
}

/// How the arm knows where things are: `state` or `render`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Perception {
    /// The physics' own poses.
    #[default]
    State,
    /// What the rendered top-down heightmap shows, perceived.
    Render,
}

impl Loop {
    /// `open` or `closed`.
    pub fn name(self) -> &'static str {
        match self {
            Loop::Open => "open",
            Loop::Closed => "closed",
        }
    }
}

impl Perception {
    /// `state` or `render`.
    pub fn name(self) -> &'static str {
        match self {
            Perception::State => "state",
            Perception::Render => "render",
        }
    }
}

/// The one of `all` whose name is `name`; else an error naming what there is.
fn by_name<T: Copy>(all: [T; 2], name_of: fn(T) -> &'static str, name: &str) -> Result<T, Error> {
    all.into_iter()
        .find(|&v| name_of(v) == name)
        .ok_or_else(|| Error::UnknownName {
            name: name.to_string(),
            expected: format!("{} or {}", name_of(all[0]), name_of(all[1])),
        })
}

impl FromStr for Loop {
    type Err = Error;

    fn from_str(name: &str) -> Result<Loop, Error> {
        by_name([Loop::Open, Loop::Closed], Loop::name, name)
    }
}

impl FromStr for Perception {
    type Err = Error;

    fn from_str(name: &str) -> Result<Perception, Error> {
        by_name([Perception::State, Perception::Render], Perception::name, name)
    }
}

impl fmt::Display for Loop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl fmt::Display for Perception {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_spelling_of_a_name_is_the_same() {
        for l in [Loop::Open, Loop::Closed] {
            let json = serde_json::to_string(&l).expect("serialises");
            assert_eq!(json, format!("\"{l}\""));
            assert_eq!(l.to_string().parse::<Loop>().expect("parses"), l);
            assert_eq!(serde_json::from_str::<Loop>(&json).expect("deserialises"), l);
        }
        for p in [Perception::State, Perception::Render] {
            let json = serde_json::to_string(&p).expect("serialises");
            assert_eq!(json, format!("\"{p}\""));
            assert_eq!(p.to_string().parse::<Perception>().expect("parses"), p);
        }
        let err = "sometimes".parse::<Loop>().expect_err("no such loop");
        assert_eq!(err.to_string(), "\"sometimes\": expected open or closed");
        assert!("psychic".parse::<Perception>().is_err());
    }

    #[test]
    fn a_closed_loop_missing_a_field_takes_the_papers() {
        let l: ClosedLoop = serde_json::from_str(r#"{"done_iou": 0.7}"#).expect("deserialises");
        assert_eq!(
            l,
            ClosedLoop {
                done_iou: 0.7,
                ..ClosedLoop::PAPER
            }
        );
        assert_eq!(ClosedLoop::default(), ClosedLoop::PAPER);
    }
}
