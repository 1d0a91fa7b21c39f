//! One fuzz input cut into the pieces a target needs (a scene and a text, a camera file and two
//! images), at a separator line, so a seed is the files themselves joined by it.

/// Between two pieces of one input.
pub const SEPARATOR: &[u8] = b"\n--8<--\n";

/// `data` cut at every [`SEPARATOR`], always `n` pieces: missing ones are empty, and the last one
/// keeps any further separators.
pub fn split(data: &[u8], n: usize) -> Vec<&[u8]> {
    let mut pieces = Vec::with_capacity(n);
    let mut rest = data;
    while pieces.len() + 1 < n {
        match rest.windows(SEPARATOR.len()).position(|w| w == SEPARATOR) {
            Some(at) => {
                pieces.push(&rest[..at]);
                rest = &rest[at + SEPARATOR.len()..];
            }
            None => break,
        }
    }
    pieces.push(rest);
    pieces.resize(n, &[][..]);
    pieces
}

/// `pieces` joined as [`split`] cuts them.
pub fn join(pieces: &[&[u8]]) -> Vec<u8> {
    pieces.join(SEPARATOR)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn split_undoes_join_and_pads_missing_pieces() {
        let joined = join(&[b"scene", b"", b"text"]);
        assert_eq!(split(&joined, 3), vec![&b"scene"[..], b"", b"text"]);
        assert_eq!(split(b"only", 3), vec![&b"only"[..], b"", b""]);
        assert_eq!(split(&joined, 2), vec![&b"scene"[..], &join(&[b"", b"text"])[..]]);
    }
}
