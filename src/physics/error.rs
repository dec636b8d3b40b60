//! Typed errors of the physics core. Each names the offending parameter by
//! its public (FMU variable) name, the value given and the valid range, so
//! the FMI layer can pass the text on unchanged.

use std::fmt;

/// A parameter or input that is not acceptable.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    /// Public name of the parameter, e.g. `gait.step_length`.
    pub name: String,
    /// The value that was refused.
    pub value: f64,
    /// The valid range, in words, e.g. `finite and > 0 m`.
    pub valid: String,
}

impl ParamError {
    pub fn new(name: impl Into<String>, value: f64, valid: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            value,
            valid: valid.into(),
        }
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} = {} is out of range: valid is {}",
            self.name, self.value, self.valid
        )
    }
}

impl std::error::Error for ParamError {}

/// A failure while integrating.
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// The target time is before the current time or not finite.
    BadTarget { current: f64, target: f64 },
    /// A start state was asked for after the run had begun.
    AlreadyStarted { time: f64 },
    /// The step size fell below what the time resolution allows.
    StepSizeUnderflow { time: f64, step: f64 },
    /// The added-mass matrix `I + m B_i Phi(x_s)` of eq. (14) is singular.
    SingularAddedMass { time: f64 },
    /// The state stopped being finite.
    NonFinite { time: f64 },
    /// A sample instant is no longer covered by the integrator's last step.
    SampleOutOfReach { time: f64, node: f64 },
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::BadTarget { current, target } => write!(
                f,
                "cannot advance from t = {current} s to t = {target} s: the target must be finite and not earlier"
            ),
            SimError::AlreadyStarted { time } => write!(
                f,
                "the deck's start state can be set only at t = 0 before the first step, not at t = {time} s"
            ),
            SimError::StepSizeUnderflow { time, step } => write!(
                f,
                "integrator step size {step:e} s too small at t = {time} s"
            ),
            SimError::SingularAddedMass { time } => write!(
                f,
                "the matrix I + m B Phi of eq. (14) is singular at t = {time} s"
            ),
            SimError::NonFinite { time } => {
                write!(f, "the modal state is no longer finite at t = {time} s")
            }
            SimError::SampleOutOfReach { time, node } => write!(
                f,
                "the response sample at t = {time} s is outside the integrator's last step (its node is at t = {node} s)"
            ),
        }
    }
}

impl std::error::Error for SimError {}

/// A serialized state that cannot be read back.
#[derive(Clone, Debug, PartialEq)]
pub enum StateError {
    /// The byte string ended early.
    Truncated { needed: usize, available: usize },
    /// The byte string does not start with this model's tag and version.
    WrongFormat,
    /// The state was saved for a deck with another number of modes.
    ModeCountMismatch { expected: usize, found: usize },
    /// A field holds a value no valid state can have.
    Invalid(&'static str),
    /// Bytes are left over after a complete state.
    TrailingBytes(usize),
}

impl fmt::Display for StateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StateError::Truncated { needed, available } => write!(
                f,
                "serialized state is truncated: {needed} more bytes needed, {available} left"
            ),
            StateError::WrongFormat => {
                write!(
                    f,
                    "the bytes are not a state of this model (tag or version mismatch)"
                )
            }
            StateError::ModeCountMismatch { expected, found } => write!(
                f,
                "serialized state has {found} modes, this deck has {expected}"
            ),
            StateError::Invalid(what) => write!(f, "serialized state has an invalid {what}"),
            StateError::TrailingBytes(n) => {
                write!(f, "serialized state has {n} unexpected trailing bytes")
            }
        }
    }
}

impl std::error::Error for StateError {}

impl From<crate::codec::CodecError> for StateError {
    fn from(error: crate::codec::CodecError) -> Self {
        use crate::codec::CodecError;
        match error {
            CodecError::Truncated {
                needed, available, ..
            } => StateError::Truncated { needed, available },
            CodecError::BadLength { available, .. } => StateError::Truncated {
                needed: available + 1,
                available,
            },
            CodecError::InvalidFlag { .. } => StateError::Invalid("flag"),
            CodecError::NonFinite { .. } => StateError::Invalid("value"),
            CodecError::TrailingBytes(n) => StateError::TrailingBytes(n),
        }
    }
}
