//! Calibration by touching the config's marked table points: what was touched, its fit, and
//! putting exactly the saved pairs in force.

use anyhow::bail;
use serde::Serialize;
use serde_json::json;

use super::{Backend, Driver};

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

impl<B: Backend> Driver<B> {
    /// The calibration being touched.
    pub fn calibration_session(&self) -> CalibrationSession {
        let table = self.backend.calibration_table_points();
        let touched: Vec<Option<[f64; 3]>> = (0..table.len())
            .map(|i| self.touched.get(i).copied().flatten())
            .collect();
        let pairs: Vec<([f64; 3], [f64; 3])> = table
            .iter()
            .zip(&touched)
            .filter_map(|(t, r)| r.map(|r| (*t, r)))
            .collect();
        let fitted = (pairs.len() >= 3).then(|| crate::arm::frames::fit_rigid(&pairs));
        let problem = match (&fitted, self.backend.envelope()) {
            (None, _) => Some(format!("touch at least 3 marked points ({} touched)", pairs.len())),
            (Some(Err(e)), _) => Some(format!("{e:#}")),
            (Some(Ok(_)), Err(e)) => Some(e),
            (Some(Ok(f)), Ok(envelope)) => f.problem(envelope.max_table_tilt_rad),
        };
        let fit = fitted.and_then(Result::ok);
        let points = table
            .iter()
            .zip(&touched)
            .map(|(t, r)| TouchedPoint {
                table_m: *t,
                robot_m: *r,
                residual_m: match (&fit, r) {
                    (Some(f), Some(r)) => {
                        let p = f.to_base(&nalgebra::Point3::from(*t));
                        Some((p - nalgebra::Point3::from(*r)).norm())
                    }
                    _ => None,
                },
            })
            .collect();
        CalibrationSession {
            points,
            max_residual_m: fit.as_ref().map(|f| f.max_residual_m),
            tilt_deg: fit.as_ref().map(|f| f.tilt_rad.to_degrees()),
            valid: problem.is_none(),
            problem,
        }
    }

    /// Records where the tool is now as touching marked point `index`. The arm is moved by hand
    /// for this: any token is dropped first.
    pub fn touch(&mut self, index: usize) -> anyhow::Result<CalibrationSession> {
        let n = self.backend.calibration_table_points().len();
        if index >= n {
            bail!("there is no marked point {index}: the config marks {n}");
        }
        self.disarm("a calibration point was touched");
        let at = self.backend.tool_in_robot_m().map_err(anyhow::Error::msg)?;
        self.touched.resize(n, None);
        self.touched[index] = Some(at);
        Ok(self.calibration_session())
    }

    /// Puts exactly `pairs` in force — the pairs [`Self::touched_pairs`] gave and the caller wrote
    /// to the config file, not the touches as they are now — after checking them as a touched
    /// calibration is checked: any preview and token are void.
    pub fn apply_calibration(&mut self, pairs: &[([f64; 3], [f64; 3])]) -> anyhow::Result<()> {
        let fit = crate::arm::frames::fit_rigid(pairs)?;
        let envelope = self.backend.envelope().map_err(anyhow::Error::msg)?;
        if let Some(why) = fit.problem(envelope.max_table_tilt_rad) {
            bail!("{why}");
        }
        self.backend.set_calibration(pairs)?;
        self.invalidate("the calibration changed");
        self.touched.clear();
        self.audit.write(json!({
            "event": "calibration", "pairs": pairs, "max_residual_m": fit.max_residual_m,
            "tilt_deg": fit.tilt_rad.to_degrees(),
        }))?;
        Ok(())
    }

    /// The touched (table, robot) pairs, when they make a calibration good enough to use (at least
    /// 3 points spanning the table, largest residual ≤ 5 mm, the table level within the config's
    /// tilt).
    pub fn touched_pairs(&self) -> anyhow::Result<Vec<([f64; 3], [f64; 3])>> {
        let session = self.calibration_session();
        if let Some(why) = session.problem {
            bail!("{why}");
        }
        Ok(session
            .points
            .iter()
            .filter_map(|p| p.robot_m.map(|r| (p.table_m, r)))
            .collect())
    }
}
