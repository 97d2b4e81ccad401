//! The error type of the `traj` crate.
//!
//! Every variant names the offending argument or field and the value that was rejected, so a
//! message is actionable without a backtrace.

use thiserror::Error;

/// Errors from filtering, splines, interpolation, time parameterisation and generation.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum TrajError {
    /// A Savitzky–Golay window must be odd so the fit is centred on the output sample.
    #[error("savgol: window {window} must be odd and at least 1")]
    EvenWindow { window: usize },
    /// The polynomial order must be below the window length.
    #[error("savgol: polynomial order {order} must be below the window length {window}")]
    OrderTooHigh { order: usize, window: usize },
    /// A signal is shorter than the operation needs.
    #[error("{what}: {len} samples given, at least {min} needed")]
    TooShort {
        what: &'static str,
        len: usize,
        min: usize,
    },
    /// A trajectory sample is NaN or infinite.
    #[error("{what}: non-finite value {value} at sample {sample}, joint `{joint}`")]
    NonFiniteSample {
        what: &'static str,
        sample: usize,
        joint: String,
        value: f64,
    },
    /// A value is NaN or infinite.
    #[error("{what}: non-finite value {value} at index {index}")]
    NonFinite {
        what: &'static str,
        index: usize,
        value: f64,
    },
    /// Two lengths that must agree do not.
    #[error("{what}: expected length {expected}, got {got}")]
    Dimension {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    /// A quantity that must be strictly positive (and finite) is not.
    #[error("{what} must be positive and finite, got {value}")]
    NonPositive { what: &'static str, value: f64 },
    /// Abscissae must increase strictly.
    #[error("{what}: not strictly increasing at index {index} ({prev} then {next})")]
    NotIncreasing {
        what: &'static str,
        index: usize,
        prev: f64,
        next: f64,
    },
    /// A value lies outside its allowed range.
    #[error("{what}: value {value} outside [{lower}, {upper}]")]
    OutOfRange {
        what: &'static str,
        value: f64,
        lower: f64,
        upper: f64,
    },
    /// A trajectory sample is outside a joint limit.
    #[error(
        "{quantity} of joint {joint} at sample {sample} is {value}, outside [{lower}, {upper}]"
    )]
    Limit {
        quantity: &'static str,
        joint: String,
        sample: usize,
        value: f64,
        lower: f64,
        upper: f64,
    },
    /// The robot model rejected a call (message of its `RobotError`).
    #[error("robot model: {0}")]
    Robot(String),
    /// The generator found no acceptable motion within its attempt budget.
    #[error(
        "generator: no acceptable trajectory after {attempts} attempts at speed {speed} rad/s"
    )]
    GenerationFailed { attempts: usize, speed: f64 },
}

/// Check that every value is finite; `what` names the argument in the error.
pub(crate) fn check_finite(what: &'static str, x: &[f64]) -> Result<(), TrajError> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(TrajError::NonFinite {
            what,
            index,
            value: x[index],
        }),
        None => Ok(()),
    }
}

/// Check that `value` is strictly positive and finite.
pub(crate) fn check_positive(what: &'static str, value: f64) -> Result<(), TrajError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(TrajError::NonPositive { what, value })
    }
}

/// Check that each slice (e.g. the position, velocity and acceleration outputs of a state
/// query) has `dof` entries; `what` names them in the error, e.g. `["sample pos", ...]`.
pub(crate) fn check_state_len<const K: usize>(
    dof: usize,
    what: [&'static str; K],
    slices: [&[f64]; K],
) -> Result<(), TrajError> {
    for (what, s) in what.into_iter().zip(slices) {
        if s.len() != dof {
            return Err(TrajError::Dimension {
                what,
                expected: dof,
                got: s.len(),
            });
        }
    }
    Ok(())
}
