//! The normalised frame the networks work in, and the relation features.
//!
//! Networks see lengths in units of half a metre: `normalised = world metres × UNITS_PER_METRE`.
//! The default table (0.5 m × 1 m) is then 1 × 2 units, the scale the reference's networks were
//! trained at, so layer widths and step sizes from the reference carry over. Only relative
//! quantities reach a network (corner differences for relations, centres minus their mean for
//! shapes), so the frame's origin does not matter and every energy is translation invariant.

/// Normalised units per world metre, the same on both axes (the reference mixes 2 and 1 units/m
/// for sizes; here sizes and centres share one scale).
pub const UNITS_PER_METRE: f32 = 2.0;

/// Number of relation features.
pub const N_RELATION_FEATURES: usize = 8;

/// The 8 corner differences of a (subject, reference) pair, in normalised units:
/// `[s_x1−o_x1, s_y1−o_y1, s_x2−o_x2, s_y2−o_y2, s_x1−o_x2, s_y1−o_y2, s_x2−o_x1, s_y2−o_y1]`.
/// Inputs are centres and full sizes in any one frame; `scale` converts them to normalised units.
/// Even-indexed features move with the x centres, odd ones with the y centres (each with
/// derivative `scale` for the subject and `−scale` for the reference).
pub fn relation_features(
    subject_center: [f32; 2],
    subject_size: [f32; 2],
    reference_center: [f32; 2],
    reference_size: [f32; 2],
    scale: f32,
) -> [f32; N_RELATION_FEATURES] {
    let d = [
        (subject_center[0] - reference_center[0]) * scale,
        (subject_center[1] - reference_center[1]) * scale,
    ];
    let hs = [0.5 * subject_size[0] * scale, 0.5 * subject_size[1] * scale];
    let ho = [0.5 * reference_size[0] * scale, 0.5 * reference_size[1] * scale];
    [
        d[0] - hs[0] + ho[0],
        d[1] - hs[1] + ho[1],
        d[0] + hs[0] - ho[0],
        d[1] + hs[1] - ho[1],
        d[0] - hs[0] - ho[0],
        d[1] - hs[1] - ho[1],
        d[0] + hs[0] + ho[0],
        d[1] + hs[1] + ho[1],
    ]
}
