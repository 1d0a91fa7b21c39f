//! What the UR driver reads, on any bytes: the RTDE stream cut into packages at any chunking, its
//! data packages decoded to telemetry, and the Dashboard's reply lines. A package the reader
//! gives is exactly the bytes it consumed; a decoded telemetry holds only finite readings; a
//! reply that is not one the driver knows is a protocol fault, never a value.

use srem_arm::ArmError;
use srem_arm::dashboard::{Query, read_program_state, read_remote_control, read_stop, read_word};
use srem_arm::rtde::{DATA_PACKAGE, FrameReader, decode_telemetry, encode};

use crate::pieces::split;

/// Our recipe's id, as the driver's setup asks for it.
const RECIPE_ID: u8 = 1;

/// Input: the first byte sets the chunk size the stream arrives in; then the RTDE stream, and
/// after a separator the Dashboard's reply lines.
pub fn check(data: &[u8]) {
    let Some((&chunk, rest)) = data.split_first() else {
        return;
    };
    let pieces = split(rest, 2);
    rtde_stream(pieces[0], usize::from(chunk % 64) + 1);
    dashboard_replies(&String::from_utf8_lossy(pieces[1]));
}

/// Reads `stream` as it arrives in pieces of `chunk` bytes, until its end or a fault.
pub fn rtde_stream(stream: &[u8], chunk: usize) {
    let mut reader = FrameReader::default();
    let mut consumed = Vec::new();
    for piece in stream.chunks(chunk) {
        reader.push(piece);
        loop {
            match reader.next_frame() {
                Ok(Some((kind, payload))) => {
                    consumed.extend_from_slice(&encode(kind, &payload));
                    assert_eq!(
                        consumed[..],
                        stream[..consumed.len()],
                        "a package is not the bytes read"
                    );
                    if kind == DATA_PACKAGE {
                        telemetry(&payload);
                    }
                }
                Ok(None) => break,
                Err(err) => return is_fault(&err),
            }
        }
    }
}

fn telemetry(payload: &[u8]) {
    match decode_telemetry(payload, RECIPE_ID) {
        Ok(t) => {
            let reals = [t.timestamp_s, t.speed_scaling]
                .into_iter()
                .chain(t.tcp_pose_base)
                .chain(t.q_rad);
            assert!(
                reals.into_iter().all(f64::is_finite),
                "telemetry with a reading that is not finite: {t:?}"
            );
        }
        Err(err) => is_fault(&err),
    }
}

/// Each line answered to each query the driver asks.
pub fn dashboard_replies(text: &str) {
    for reply in text.lines() {
        match read_remote_control(reply) {
            Ok(remote) => assert_eq!(reply, if remote { "true" } else { "false" }),
            Err(err) => is_fault(&err),
        }
        for (q, prefix) in [
            (Query::RobotMode, "Robotmode: "),
            (Query::SafetyStatus, "Safetystatus: "),
        ] {
            match read_word(q, prefix, reply) {
                Ok(word) => assert_eq!(format!("{prefix}{word}"), reply),
                Err(err) => is_fault(&err),
            }
        }
        match read_program_state(reply) {
            Ok((state, _)) => assert!(["STOPPED", "PLAYING", "PAUSED"].contains(&state.as_str()), "{reply:?}"),
            Err(err) => is_fault(&err),
        }
        match read_stop(reply) {
            Ok(()) => assert_eq!(reply, "Stopped"),
            Err(err) => is_fault(&err),
        }
    }
}

/// A refusal is the controller's protocol broken, which the driver takes as a fault.
fn is_fault(err: &ArmError) {
    assert!(
        matches!(err, ArmError::Protocol { .. }),
        "not a protocol fault: {err:?}"
    );
    assert!(!err.to_string().trim().is_empty());
}
