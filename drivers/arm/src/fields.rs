//! The range checks every arm config field goes through, each refusal naming the field.

use crate::error::{ArmError, Result};

/// Refuses a value outside `[lo, hi]`, naming the field.
pub fn in_range(field: &str, value: f64, lo: f64, hi: f64) -> Result<()> {
    if !(value.is_finite() && (lo..=hi).contains(&value)) {
        return Err(ArmError::config(field, format!("= {value} is outside [{lo}, {hi}]")));
    }
    Ok(())
}

/// Refuses a value outside `(0, cap]`, naming the field and the hard cap.
pub fn positive_capped(field: &str, value: f64, cap: f64) -> Result<()> {
    if !(value.is_finite() && value > 0.0 && value <= cap) {
        return Err(ArmError::config(
            field,
            format!("= {value} is outside (0, {cap}] (the hard cap in code)"),
        ));
    }
    Ok(())
}
