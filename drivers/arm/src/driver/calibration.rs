//! What a calibration by touching the config's marked table points shows: what was touched and
//! its fit (the driver's `touch`, `calibration_session`, `apply_calibration` make it).

use serde::Serialize;

/// One marked table point of a calibration and where the tool was read when it touched it.
#[derive(Debug, Clone, Serialize)]
pub struct TouchedPoint {
    /// The marked point, table frame, metres.
    pub table_m: [f64; 3],
    /// The tool read when touching it, robot frame, metres (`None`: not touched yet).
    pub robot_m: Option<[f64; 3]>,
    /// Its residual under the fit, metres.
    pub residual_m: Option<f64>,
}

/// A calibration being touched from the page or the terminal.
#[derive(Debug, Clone, Serialize)]
pub struct CalibrationSession {
    /// The config's marked points, in order, with what was read.
    pub points: Vec<TouchedPoint>,
    /// The fit of the touched points (at least 3): its largest residual, metres.
    pub max_residual_m: Option<f64>,
    /// The fitted table's tilt against the base's z axis, degrees.
    pub tilt_deg: Option<f64>,
    /// Whether the fit is good enough to use (largest residual ≤ 5 mm, the marks spread, the
    /// table level within the config's tilt).
    pub valid: bool,
    /// Why it is not, in words (`None` when it is).
    pub problem: Option<String>,
}
