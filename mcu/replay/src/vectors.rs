//! The test-vector file: a recorded closed loop's controller inputs, sample by sample, in `f32`
//! (what the flight computer's controller receives). Little-endian throughout:
//!
//! ```text
//! offset  size        field
//! 0       8           MAGIC, b"QFMCUV01"
//! 8       4  u32      N, the number of samples
//! 12      4  u32      FLOATS_PER_SAMPLE (31), a check of the layout
//! 16      N × 124     N samples of 31 f32: t [s], χ (quadflat::maps::layout::chi, 12),
//!                     the reference jet (quadflat::maps::layout::jet, 18)
//! ```
//!
//! The replay resets the controller with sample 0 and steps it on samples 0..N, as the closed
//! loop did. Nothing in the file depends on the controller's outputs, so it stays a valid input
//! when the controller changes (the outputs are compared between two builds of the same code,
//! never against the file).
use quadflat::maps::layout::{chi, jet};

/// The file's first 8 bytes.
pub const MAGIC: [u8; 8] = *b"QFMCUV01";
/// Bytes before the first sample.
pub const HEADER_LEN: usize = 16;
/// `t`, χ and the jet.
pub const FLOATS_PER_SAMPLE: usize = 1 + chi::LEN + jet::LEN;
/// Bytes per sample.
pub const SAMPLE_LEN: usize = 4 * FLOATS_PER_SAMPLE;
/// The largest sample count a file may declare (what the firmware's flash region can hold is
/// checked separately, against the region).
pub const MAX_SAMPLES: usize = 1 << 16;

/// One sample: the controller's inputs at t.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub t: f32,
    pub chi: [f32; chi::LEN],
    pub jet: [f32; jet::LEN],
}

/// Why bytes are not a vector file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FormatError {
    /// Fewer bytes than the header.
    Truncated,
    /// The first 8 bytes are not [`MAGIC`].
    Magic,
    /// Floats per sample other than [`FLOATS_PER_SAMPLE`].
    Layout { floats_per_sample: u32 },
    /// No sample, or more than [`MAX_SAMPLES`].
    Count { samples: u32 },
    /// The byte length is not the header plus the declared samples.
    Length { expected: usize, actual: usize },
}

impl core::fmt::Display for FormatError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            FormatError::Truncated => write!(f, "shorter than the {HEADER_LEN}-byte header"),
            FormatError::Magic => write!(f, "not a quadflat MCU vector file (magic)"),
            FormatError::Layout { floats_per_sample } => write!(
                f,
                "{floats_per_sample} floats per sample, expected {FLOATS_PER_SAMPLE}"
            ),
            FormatError::Count { samples } => {
                write!(f, "{samples} samples, expected 1..={MAX_SAMPLES}")
            }
            FormatError::Length { expected, actual } => {
                write!(
                    f,
                    "{actual} bytes, expected {expected} for the declared samples"
                )
            }
        }
    }
}

fn u32_at(bytes: &[u8], offset: usize) -> u32 {
    let mut word = [0; 4];
    word.copy_from_slice(&bytes[offset..offset + 4]);
    u32::from_le_bytes(word)
}

/// The sample count and byte length a header declares (the bytes may run on: the firmware
/// reads the header from a flash region larger than the file).
pub fn declared(bytes: &[u8]) -> Result<(usize, usize), FormatError> {
    if bytes.len() < HEADER_LEN {
        return Err(FormatError::Truncated);
    }
    if bytes[..8] != MAGIC {
        return Err(FormatError::Magic);
    }
    let floats_per_sample = u32_at(bytes, 12);
    if floats_per_sample as usize != FLOATS_PER_SAMPLE {
        return Err(FormatError::Layout { floats_per_sample });
    }
    let samples = u32_at(bytes, 8);
    if samples == 0 || samples as usize > MAX_SAMPLES {
        return Err(FormatError::Count { samples });
    }
    let samples = samples as usize;
    Ok((samples, HEADER_LEN + samples * SAMPLE_LEN))
}

/// A parsed vector file.
#[derive(Clone, Copy, Debug)]
pub struct Vectors<'a> {
    samples: &'a [u8],
}

impl<'a> Vectors<'a> {
    /// The file `bytes`, exactly (no trailing bytes).
    pub fn parse(bytes: &'a [u8]) -> Result<Self, FormatError> {
        let (_, expected) = declared(bytes)?;
        if bytes.len() != expected {
            return Err(FormatError::Length {
                expected,
                actual: bytes.len(),
            });
        }
        Ok(Vectors {
            samples: &bytes[HEADER_LEN..],
        })
    }

    /// The number of samples (≥ 1).
    pub fn len(&self) -> usize {
        self.samples.len() / SAMPLE_LEN
    }

    /// Never: a file has at least one sample (for clippy's `len_without_is_empty`).
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Sample `k` (`k < len()`).
    pub fn sample(&self, k: usize) -> Sample {
        let bytes = &self.samples[k * SAMPLE_LEN..(k + 1) * SAMPLE_LEN];
        let float = |i: usize| f32::from_bits(u32_at(bytes, 4 * i));
        Sample {
            t: float(0),
            chi: core::array::from_fn(|i| float(1 + i)),
            jet: core::array::from_fn(|i| float(1 + chi::LEN + i)),
        }
    }
}

/// The header of a file of `samples` samples.
pub fn header(samples: u32) -> [u8; HEADER_LEN] {
    let mut out = [0; HEADER_LEN];
    out[..8].copy_from_slice(&MAGIC);
    out[8..12].copy_from_slice(&samples.to_le_bytes());
    out[12..16].copy_from_slice(&(FLOATS_PER_SAMPLE as u32).to_le_bytes());
    out
}

/// The bytes of one sample.
pub fn encode(sample: &Sample) -> [u8; SAMPLE_LEN] {
    let mut out = [0; SAMPLE_LEN];
    let floats = core::iter::once(&sample.t)
        .chain(&sample.chi)
        .chain(&sample.jet);
    for (slot, x) in out.chunks_exact_mut(4).zip(floats) {
        slot.copy_from_slice(&x.to_bits().to_le_bytes());
    }
    out
}
