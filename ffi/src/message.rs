//! Errors and their text: what every fallible call can report ([`Error`], one
//! [`QuadflatStatus`] per kind) and the text written into a caller's buffer.
use core::ffi::c_char;
use core::fmt::{self, Write};

use quad_controller::{ConfigError, ControlError, DesignError, VehicleError};

use crate::status::QuadflatStatus;

/// Why a call failed, with its details (the text of [`write_message`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Error {
    /// An enumeration field holding no enumerator.
    InvalidEnum {
        field: &'static str,
        value: u32,
    },
    Config(ConfigError),
    Vehicle(VehicleError),
    Design(DesignError),
    Control(ControlError),
}

impl Error {
    pub fn status(&self) -> QuadflatStatus {
        match self {
            Error::InvalidEnum { .. } => QuadflatStatus::InvalidEnum,
            Error::Config(_) => QuadflatStatus::InvalidConfig,
            Error::Vehicle(_) => QuadflatStatus::InvalidVehicle,
            Error::Design(_) => QuadflatStatus::InvalidDesign,
            Error::Control(e) => QuadflatStatus::from_control(e),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::InvalidEnum { field, value } => {
                write!(f, "{field} = {value}: not one of its enumerators")
            }
            Error::Config(e) => write!(f, "{e}"),
            Error::Vehicle(e) => write!(f, "invalid vehicle: {e}"),
            Error::Design(e) => write!(f, "invalid design rule input: {e}"),
            Error::Control(e) => write!(f, "{e}"),
        }
    }
}

/// Text into `size` bytes at `buffer`, truncated and always NUL-terminated (if `size > 0`),
/// counting the whole text's length.
struct Buffer {
    buffer: *mut c_char,
    size: usize,
    written: usize,
    length: usize,
}

impl Write for Buffer {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        for &byte in s.as_bytes() {
            // Keep the last byte for the terminator.
            if self.written + 1 < self.size {
                // SAFETY: written + 1 < size: inside the caller's buffer.
                unsafe { self.buffer.add(self.written).write(byte as c_char) };
                self.written += 1;
            }
        }
        self.length += s.len();
        Ok(())
    }
}

/// Write `text` into `buffer` as `snprintf(buffer, size, "%s", text)` would: at most
/// `size − 1` bytes and a NUL; nothing if `buffer` is null or `size` is 0. Returns the text's
/// full length in bytes.
///
/// # Safety
/// `buffer` is null or points to `size` writable bytes.
pub unsafe fn write_message(buffer: *mut c_char, size: usize, text: &impl fmt::Display) -> usize {
    let size = if buffer.is_null() { 0 } else { size };
    let mut out = Buffer {
        buffer,
        size,
        written: 0,
        length: 0,
    };
    // Buffer never fails; a Display that does leaves what it wrote.
    let _ = write!(out, "{text}");
    if size > 0 {
        // SAFETY: written < size.
        unsafe { buffer.add(out.written).write(0) };
    }
    out.length
}
