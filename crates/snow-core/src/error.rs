//! Typed errors for invalid input.
//!
//! Every error names the field that was wrong, the value given, its unit and
//! the valid range, so that a user can fix a scene without reading source.

use thiserror::Error;

/// An input value that snow-dem cannot work with.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamError {
    /// A value outside its physical range.
    #[error("{field} = {value} {unit} is out of range; valid range: {valid}")]
    OutOfRange {
        /// Name of the parameter, e.g. `"radius"`.
        field: &'static str,
        /// The value given.
        value: f64,
        /// SI unit of the parameter (`"1"` for dimensionless).
        unit: &'static str,
        /// The valid range, e.g. `"(0, inf)"`.
        valid: &'static str,
    },
    /// A value that is NaN or infinite.
    #[error("{field} is not finite (got {value}); it must be a finite number")]
    NotFinite {
        /// Name of the parameter.
        field: &'static str,
        /// The value given, formatted (vectors show all components).
        value: String,
    },
    /// An index that refers to nothing, e.g. a material not in the table.
    #[error("{field} = {value} refers to nothing; valid: {valid}")]
    BadIndex {
        /// Name of the parameter.
        field: &'static str,
        /// The index given.
        value: usize,
        /// The valid indices, e.g. `"0..3"`.
        valid: String,
    },
    /// Two parameters that cannot hold together.
    #[error("{0}")]
    Inconsistent(String),
}

/// Checks that `value` is finite.
pub fn check_finite(field: &'static str, value: f64) -> Result<f64, ParamError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(ParamError::NotFinite {
            field,
            value: value.to_string(),
        })
    }
}

/// Checks that a vector is finite in all components.
pub fn check_finite_vec(field: &'static str, v: glam::DVec3) -> Result<glam::DVec3, ParamError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ParamError::NotFinite {
            field,
            value: format!("{v}"),
        })
    }
}

/// `Ok(value)` if `ok`, else the error that `value` lies outside `valid`.
fn within(
    field: &'static str,
    value: f64,
    ok: bool,
    unit: &'static str,
    valid: &'static str,
) -> Result<f64, ParamError> {
    if ok {
        Ok(value)
    } else {
        Err(ParamError::OutOfRange {
            field,
            value,
            unit,
            valid,
        })
    }
}

/// Checks that `value` is finite and strictly positive.
pub fn check_positive(field: &'static str, value: f64, unit: &'static str) -> Result<f64, ParamError> {
    within(field, check_finite(field, value)?, value > 0.0, unit, "(0, inf)")
}

/// Checks that `value` is finite and not negative.
pub fn check_non_negative(field: &'static str, value: f64, unit: &'static str) -> Result<f64, ParamError> {
    within(field, check_finite(field, value)?, value >= 0.0, unit, "[0, inf)")
}

/// Checks that `lo < value < hi` (open interval); `valid` is the printed range.
pub fn check_open(
    field: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    unit: &'static str,
    valid: &'static str,
) -> Result<f64, ParamError> {
    within(
        field,
        check_finite(field, value)?,
        value > lo && value < hi,
        unit,
        valid,
    )
}

/// Checks that `lo <= value <= hi` (closed interval).
pub fn check_closed(
    field: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    unit: &'static str,
    valid: &'static str,
) -> Result<f64, ParamError> {
    within(
        field,
        check_finite(field, value)?,
        value >= lo && value <= hi,
        unit,
        valid,
    )
}

/// Checks that `lo < value <= hi` (half-open interval).
pub fn check_half_open(
    field: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    unit: &'static str,
    valid: &'static str,
) -> Result<f64, ParamError> {
    within(
        field,
        check_finite(field, value)?,
        value > lo && value <= hi,
        unit,
        valid,
    )
}
