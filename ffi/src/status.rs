//! The status every call returns, and its text.
use core::ffi::c_char;

use quad_controller::ControlError;

/// The outcome of a call: `QUADFLAT_STATUS_OK` or why it failed. The call that failed wrote
/// nothing to its outputs; a failed reset or step leaves the controller as it was.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QuadflatStatus {
    Ok = 0,
    /// A pointer argument that must not be null was null.
    NullPointer = 1,
    /// The controller storage is not aligned to 8 bytes.
    Misaligned = 2,
    /// The controller storage holds no controller: never initialized (zeroed storage reads as
    /// this), or its initialization failed.
    NotInitialized = 3,
    /// An enumeration field of a configuration holds no enumerator.
    InvalidEnum = 4,
    /// The configuration is invalid (a field outside its range; the message names it).
    InvalidConfig = 5,
    /// The vehicle description is invalid.
    InvalidVehicle = 6,
    /// The design rule refused its inputs.
    InvalidDesign = 7,
    /// Stepped before a successful reset.
    NotReset = 8,
    /// A non-finite input or result.
    NonFinite = 9,
    /// The reference's or the extension's thrust is not above the minimum.
    ThrustNotPositive = 10,
    /// The reference's or the state's roll or pitch is outside the domain.
    TiltOutOfDomain = 11,
    /// A measured position or velocity error, or a body rate, beyond its bound (guards).
    MeasurementOutOfRange = 12,
    /// The reference is beyond the design's bounds (issue 20; not returned by reset or step).
    ReferenceBeyondBounds = 13,
    /// An accelerometer sample for a controller without an estimator that has an accelerometer.
    NoAccelerometer = 14,
}

impl QuadflatStatus {
    pub fn from_control(e: &ControlError) -> Self {
        match e {
            ControlError::NotReset => QuadflatStatus::NotReset,
            ControlError::NoAccelerometer => QuadflatStatus::NoAccelerometer,
            ControlError::NonFinite { .. } => QuadflatStatus::NonFinite,
            ControlError::ThrustNotPositive { .. } => QuadflatStatus::ThrustNotPositive,
            ControlError::TiltOutOfDomain { .. } => QuadflatStatus::TiltOutOfDomain,
            ControlError::MeasurementOutOfRange { .. } => QuadflatStatus::MeasurementOutOfRange,
            ControlError::ReferenceBeyondBounds(_) => QuadflatStatus::ReferenceBeyondBounds,
        }
    }
}

/// Every status with its text (the text of any other value: "unknown status").
pub(crate) const MESSAGES: [(QuadflatStatus, &core::ffi::CStr); 15] = [
    (QuadflatStatus::Ok, c"ok"),
    (QuadflatStatus::NullPointer, c"a required pointer argument is null"),
    (QuadflatStatus::Misaligned, c"the controller storage is not aligned to 8 bytes"),
    (QuadflatStatus::NotInitialized, c"the controller storage holds no controller (not initialized, or its initialization failed)"),
    (QuadflatStatus::InvalidEnum, c"an enumeration field holds no enumerator"),
    (QuadflatStatus::InvalidConfig, c"invalid controller configuration"),
    (QuadflatStatus::InvalidVehicle, c"invalid vehicle description"),
    (QuadflatStatus::InvalidDesign, c"the design rule refused its inputs"),
    (QuadflatStatus::NotReset, c"controller stepped before reset"),
    (QuadflatStatus::NonFinite, c"non-finite input or result"),
    (QuadflatStatus::ThrustNotPositive, c"thrust not above the minimum"),
    (QuadflatStatus::TiltOutOfDomain, c"roll or pitch outside the domain"),
    (QuadflatStatus::MeasurementOutOfRange, c"measured position error, velocity error or body rate beyond its bound"),
    (QuadflatStatus::ReferenceBeyondBounds, c"reference beyond the design's bounds"),
    (QuadflatStatus::NoAccelerometer, c"the controller's configuration has no estimator with an accelerometer"),
];

/// The text of `status` (a `QuadflatStatus` value): a static, NUL-terminated string; "unknown
/// status" for a value that is no status.
#[no_mangle]
pub extern "C" fn quadflat_status_message(status: i32) -> *const c_char {
    MESSAGES
        .iter()
        .find(|(s, _)| *s as i32 == status)
        .map_or(c"unknown status", |(_, text)| text)
        .as_ptr()
}
