//! The vector format under bad files, and the lines.
extern crate std;

use std::format;
use std::string::String;
use std::vec::Vec;

use crate::config::Setup;
use crate::replay::{write_line, Run};
use crate::vectors::{self, FormatError, Sample, Vectors, HEADER_LEN, SAMPLE_LEN};

fn sample(k: usize) -> Sample {
    let x = k as f32;
    Sample {
        t: 0.002 * x,
        chi: core::array::from_fn(|i| x + i as f32 / 16.0),
        jet: core::array::from_fn(|i| -x - i as f32 / 32.0),
    }
}

fn file(samples: usize) -> Vec<u8> {
    let mut bytes = vectors::header(samples as u32).to_vec();
    for k in 0..samples {
        bytes.extend_from_slice(&vectors::encode(&sample(k)));
    }
    bytes
}

#[test]
fn samples_round_trip() {
    let bytes = file(3);
    assert_eq!(bytes.len(), HEADER_LEN + 3 * SAMPLE_LEN);
    let v = Vectors::parse(&bytes).unwrap();
    assert_eq!(v.len(), 3);
    for k in 0..3 {
        assert_eq!(v.sample(k), sample(k));
    }
}

#[test]
fn bad_files_are_refused_by_kind() {
    let good = file(2);
    assert_eq!(
        Vectors::parse(&good[..10]).unwrap_err(),
        FormatError::Truncated
    );
    let mut magic = good.clone();
    magic[0] = b'X';
    assert_eq!(Vectors::parse(&magic).unwrap_err(), FormatError::Magic);
    let mut layout = good.clone();
    layout[12] = 30;
    assert_eq!(
        Vectors::parse(&layout).unwrap_err(),
        FormatError::Layout {
            floats_per_sample: 30
        }
    );
    let empty = vectors::header(0).to_vec();
    assert_eq!(
        Vectors::parse(&empty).unwrap_err(),
        FormatError::Count { samples: 0 }
    );
    let huge = vectors::header(u32::MAX).to_vec();
    assert_eq!(
        Vectors::parse(&huge).unwrap_err(),
        FormatError::Count { samples: u32::MAX }
    );
    for cut in [good.len() - 1, good.len() + 4] {
        let mut bytes = good.clone();
        bytes.resize(cut, 0);
        assert_eq!(
            Vectors::parse(&bytes).unwrap_err(),
            FormatError::Length {
                expected: good.len(),
                actual: cut
            }
        );
    }
    // A region longer than the file (the firmware's flash) declares the file's length.
    let mut region = good.clone();
    region.resize(4096, 0xff);
    assert_eq!(vectors::declared(&region), Ok((2, good.len())));
}

#[test]
fn lines_carry_the_bits_or_the_error() {
    let command = quad_controller::Command::<f32> {
        u1: 0.25,
        u2: [-1.0, 0.0, f32::MIN_POSITIVE],
        ..Default::default()
    };
    let mut out = String::new();
    write_line(
        &mut out,
        &Run::<f32>::new(Setup::Differentiators),
        7,
        Ok(&command),
    )
    .unwrap();
    let words: Vec<&str> = out.split_whitespace().collect();
    assert_eq!(&words[..3], ["f32", "7", "ok"]);
    assert_eq!(words[3], "3fd0000000000000");
    assert_eq!(words[4], "bff0000000000000");
    assert_eq!(
        words[6],
        format!("{:016x}", f64::from(f32::MIN_POSITIVE).to_bits())
    );
    assert_eq!(words.len(), 3 + 10);
    let mut out = String::new();
    let run = Run::<f64>::new(Setup::Estimator);
    write_line(
        &mut out,
        &run,
        3,
        Err(quad_controller::ControlError::NotReset),
    )
    .unwrap();
    assert_eq!(
        out,
        "f64-estimator 3 error controller stepped before reset\n"
    );
}

/// The written-out q is the one the estimator's (E10) derives for the setup (what the schema's
/// `derivative_source = "estimator"` would compute at the start).
#[test]
fn the_estimator_setup_uses_the_derived_disturbance_density() {
    use crate::config::{DISTURBANCE_DENSITY, SAMPLE_TIME};
    use quad_controller::estimator::disturbance_density;
    use quad_controller::{DesignRule, SensorNoise};
    let derived = disturbance_density(
        &SensorNoise::ROTORPY,
        DesignRule::DEFAULT.unmodelled_snap,
        SAMPLE_TIME,
        9.81,
    );
    assert_eq!(derived, Some(DISTURBANCE_DENSITY));
}
