//! The one error type of the emitter: every way an IR file can be rejected.

use core::fmt;

/// Why an IR file could not be turned into Rust.
///
/// Every variant that concerns one function names it, so that the build failure the build
/// script turns this into points at the offending map.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum EmitError {
    /// The text is not JSON of the IR's shape (includes unknown keys and wrong types).
    Json(String),
    /// The `format` field is not `quadflat-ir`.
    Format(String),
    /// The `version` field is not the supported one.
    Version(u64),
    /// An op name the emitter does not know.
    UnknownOp {
        function: String,
        position: usize,
        op: String,
    },
    /// An instruction whose fields do not fit its op (arity, missing or extra fields).
    Instruction {
        function: String,
        position: usize,
        message: String,
    },
    /// A work slot index `>= n_work`.
    SlotOutOfRange {
        function: String,
        position: usize,
        slot: usize,
        n_work: usize,
    },
    /// A read of a work slot no earlier instruction wrote.
    UnwrittenSlot {
        function: String,
        position: usize,
        slot: usize,
    },
    /// An `INPUT`/`OUTPUT` that names a port or nonzero that does not exist.
    PortOutOfRange {
        function: String,
        position: usize,
        message: String,
    },
    /// An output component that no `OUTPUT` instruction writes.
    OutputNotWritten {
        function: String,
        output: String,
        nz: usize,
    },
    /// An output component written by more than one `OUTPUT` instruction.
    OutputWrittenTwice {
        function: String,
        output: String,
        nz: usize,
    },
    /// A constant that is NaN or infinite.
    NonFiniteConstant { function: String, position: usize },
    /// A constant that has no normal value in the emitted floating-point type (it overflows, or
    /// underflows into the subnormals or to zero, e.g. 1e-300 in `f32`).
    ConstantOutOfRange {
        function: String,
        position: usize,
        /// The constant, as written in the IR.
        value: String,
        float: &'static str,
    },
    /// A bad name, size or component list of a function or port.
    Signature { function: String, message: String },
    /// The emitted tokens did not parse as Rust: a bug of the emitter, never of the IR.
    Internal(String),
}

impl fmt::Display for EmitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Json(message) => write!(f, "IR is not valid: {message}"),
            Self::Format(found) => {
                write!(f, "IR format is `{found}`, expected `quadflat-ir`")
            }
            Self::Version(found) => write!(f, "IR version {found} is not supported (expected 1)"),
            Self::UnknownOp {
                function,
                position,
                op,
            } => write!(
                f,
                "function `{function}`, instruction {position}: unknown CasADi op `{op}`"
            ),
            Self::Instruction {
                function,
                position,
                message,
            }
            | Self::PortOutOfRange {
                function,
                position,
                message,
            } => write!(f, "function `{function}`, instruction {position}: {message}"),
            Self::SlotOutOfRange {
                function,
                position,
                slot,
                n_work,
            } => write!(
                f,
                "function `{function}`, instruction {position}: work slot {slot} out of range (n_work = {n_work})"
            ),
            Self::UnwrittenSlot {
                function,
                position,
                slot,
            } => write!(
                f,
                "function `{function}`, instruction {position}: reads work slot {slot} before any instruction writes it"
            ),
            Self::OutputNotWritten {
                function,
                output,
                nz,
            } => write!(
                f,
                "function `{function}`: output `{output}`[{nz}] is never written"
            ),
            Self::OutputWrittenTwice {
                function,
                output,
                nz,
            } => write!(
                f,
                "function `{function}`: output `{output}`[{nz}] is written more than once"
            ),
            Self::NonFiniteConstant { function, position } => write!(
                f,
                "function `{function}`, instruction {position}: constant is not finite"
            ),
            Self::ConstantOutOfRange {
                function,
                position,
                value,
                float,
            } => write!(
                f,
                "function `{function}`, instruction {position}: constant {value} has no normal {float} value"
            ),
            Self::Signature { function, message } => {
                write!(f, "function `{function}`: {message}")
            }
            Self::Internal(message) => {
                write!(f, "emitter bug: generated code does not parse: {message}")
            }
        }
    }
}

impl std::error::Error for EmitError {}
