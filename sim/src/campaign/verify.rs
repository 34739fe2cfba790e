//! Checks of a record read back from a stream (resume, merge): a stream is a file anyone can edit,
//! and a record is kept only if it is what its campaign would have written for its index.
//!
//! - **Draws.** Every drawn quantity is re-derived from (seed, index) ([`Draws::drawn`]) and
//!   must equal the record's bit for bit; a quantity the campaign does not draw is the base
//!   scenario's, the same in every run (on resume it is re-derived from the base itself, in a
//!   merge — which has the campaign's fingerprint, not its base — compared with the first run
//!   read).
//! - **The record itself.** `diverged` agrees with `divergence`; a diverged run has no indexes
//!   and a finite, non-negative divergence time with a cause; a run that did not diverge has
//!   every index, each finite and ≥ 0 (ISE = ∫e² dt, ISI, max |e|); the draws are finite, the
//!   factors > 0 and the amplitudes ≥ 0.

use super::{Draws, RunDraw, RunResult};

/// The first inconsistency of `r` with itself (module documentation).
fn check_itself(r: &RunResult) -> Result<(), String> {
    if r.diverged != r.divergence.is_some() {
        return Err(format!(
            "`diverged` = {} but {} `divergence`",
            r.diverged,
            if r.divergence.is_some() {
                "there is a"
            } else {
                "there is no"
            }
        ));
    }
    let indexes = [
        ("ise", r.ise.is_some()),
        ("isi", r.isi.is_some()),
        ("max_abs_error", r.max_abs_error.is_some()),
    ];
    for (key, given) in indexes {
        if given == r.diverged {
            return Err(if r.diverged {
                format!("`{key}` is given for a run that diverged (a diverged run has none)")
            } else {
                format!("`{key}` is missing for a run that did not diverge")
            });
        }
    }
    if let Some((time, cause)) = &r.divergence {
        if !(time.is_finite() && *time >= 0.0) {
            return Err(format!(
                "`divergence` time {time:?} is not a finite time >= 0"
            ));
        }
        if cause.trim().is_empty() {
            return Err("`divergence` has no cause".to_string());
        }
    }
    let non_negative = |key: &str, v: f64| {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(format!("`{key}` = {v:?}: expected a finite number >= 0"))
        }
    };
    let axes = ["x", "y", "z", "psi"];
    for (name, values) in [("ise", r.ise), ("max_abs_error", r.max_abs_error)] {
        if let Some(values) = values {
            for (axis, v) in axes.iter().zip(values.to_array()) {
                non_negative(&format!("{name}.{axis}"), v)?;
            }
        }
    }
    if let Some(isi) = r.isi {
        non_negative("isi", isi)?;
    }
    let values = r.draw.values();
    for (k, (key, v)) in RunDraw::KEYS.iter().zip(values).enumerate() {
        let ok = v.is_finite()
            && match k {
                0 | 1 => v > 0.0,
                2 | 3 => v >= 0.0,
                _ => true,
            };
        if !ok {
            return Err(format!(
                "`{key}` = {v:?} is not a value a campaign draws (finite{})",
                match k {
                    0 | 1 => ", > 0",
                    2 | 3 => ", >= 0",
                    _ => "",
                }
            ));
        }
    }
    Ok(())
}

/// What a record is checked against: the campaign's draws and seed, and what is known of its
/// base scenario.
pub(crate) struct Expected<'a> {
    /// The campaign's draws.
    pub draws: &'a Draws,
    /// The campaign's seed.
    pub seed: u64,
    /// The values of the quantities the campaign does not draw (the base's), if known (not for
    /// the first record of a merge).
    pub kept: Option<&'a RunDraw>,
    /// The base's end time \[s\], if known (on resume): no run diverges after it.
    pub end_time: Option<f64>,
}

/// Checks record `r` as run `r.index` of the campaign `expected` describes (module
/// documentation).
///
/// # Errors
/// What is wrong with the record, naming its key.
pub(crate) fn check_record(r: &RunResult, expected: &Expected<'_>) -> Result<(), String> {
    let Expected {
        draws,
        seed,
        kept,
        end_time,
    } = *expected;
    check_itself(r)?;
    if let (Some((time, _)), Some(end)) = (&r.divergence, end_time) {
        if *time > end {
            return Err(format!(
                "`divergence` time {time:?} is after the end of the run ({end:?} s)"
            ));
        }
    }
    let drawn = draws.drawn(seed, r.index);
    let values = r.draw.values();
    let kept = kept.map(RunDraw::values);
    for k in 0..RunDraw::LEN {
        let (want, why) = match (drawn[k], kept) {
            (Some(v), _) => (v, "the campaign draws"),
            (None, Some(kept)) => (kept[k], "the campaign does not draw it: every run has"),
            (None, None) => continue,
        };
        if values[k].to_bits() != want.to_bits() {
            return Err(format!(
                "`{}` = {:?}, but for run {} {why} {want:?} (seed {seed}): the record was not \
                 written by this campaign",
                RunDraw::KEYS[k],
                values[k],
                r.index
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::Axes;

    fn at<'a>(draws: &'a Draws, seed: u64, kept: Option<&'a RunDraw>) -> Expected<'a> {
        Expected {
            draws,
            seed,
            kept,
            end_time: None,
        }
    }

    fn record() -> RunResult {
        let draws = Draws::standard();
        let d = draws.drawn(7, 3).map(|v| v.unwrap());
        RunResult {
            index: 3,
            draw: RunDraw {
                mass_factor: d[0],
                inertia_factor: d[1],
                force_amplitude: d[2],
                moment_amplitude: d[3],
                phases: [d[4], d[5], d[6], d[7], d[8], d[9]],
            },
            diverged: false,
            divergence: None,
            ise: Some(Axes::from_array([1e-3, 2e-3, 0.0, 1e-9])),
            isi: Some(12.0),
            max_abs_error: Some(Axes::from_array([0.1, 0.1, 0.0, 0.01])),
        }
    }

    #[test]
    fn a_true_record_passes_and_every_edit_is_caught() {
        let draws = Draws::standard();
        let good = record();
        assert_eq!(check_record(&good, &at(&draws, 7, None)), Ok(()));
        type Edit = fn(&mut RunResult);
        let edits: [(&str, Edit); 10] = [
            ("`draw.mass_factor`", |r| r.draw.mass_factor = 5.0),
            ("`draw.phases[5]`", |r| {
                r.draw.phases[5] = f64::from_bits(r.draw.phases[5].to_bits() + 1)
            }),
            ("`ise.y` = -0.002", |r| {
                r.ise = r.ise.map(|a| Axes { y: -a.y, ..a })
            }),
            ("`isi` = -1", |r| r.isi = Some(-1.0)),
            ("`diverged` = true but there is no", |r| r.diverged = true),
            ("`ise` is given for a run that diverged", |r| {
                r.diverged = true;
                r.divergence = Some((0.3, "non-finite plant state".into()));
            }),
            ("`max_abs_error` is missing", |r| r.max_abs_error = None),
            ("`divergence` time -1.0", |r| {
                *r = RunResult {
                    diverged: true,
                    divergence: Some((-1.0, "x".into())),
                    ise: None,
                    isi: None,
                    max_abs_error: None,
                    ..r.clone()
                }
            }),
            ("`divergence` has no cause", |r| {
                *r = RunResult {
                    diverged: true,
                    divergence: Some((1.0, " ".into())),
                    ise: None,
                    isi: None,
                    max_abs_error: None,
                    ..r.clone()
                }
            }),
            ("for run 4 the campaign draws", |r| r.index = 4),
        ];
        for (says, edit) in edits {
            let mut r = good.clone();
            edit(&mut r);
            let e = check_record(&r, &at(&draws, 7, None)).unwrap_err();
            assert!(e.contains(says), "{says}: {e}");
        }
        // Another seed draws other values.
        assert!(check_record(&good, &at(&draws, 8, None)).is_err());
        // On resume the base's end time is known: no divergence after it.
        let mut late = good.clone();
        late.diverged = true;
        late.divergence = Some((12.5, "non-finite plant state".into()));
        (late.ise, late.isi, late.max_abs_error) = (None, None, None);
        let mut expected = at(&draws, 7, None);
        assert_eq!(check_record(&late, &expected), Ok(()));
        expected.end_time = Some(10.0);
        let e = check_record(&late, &expected).unwrap_err();
        assert!(e.contains("after the end of the run (10.0 s)"), "{e}");
    }

    /// A quantity the campaign does not draw must be the same as the known base value.
    #[test]
    fn undrawn_quantities_must_be_the_bases() {
        let mut draws = Draws::standard();
        draws.mass_factor = None;
        let good = record();
        let mut base = good.draw;
        assert_eq!(check_record(&good, &at(&draws, 7, Some(&base))), Ok(()));
        base.mass_factor = 1.1;
        let e = check_record(&good, &at(&draws, 7, Some(&base))).unwrap_err();
        assert!(e.contains("does not draw it: every run has 1.1"), "{e}");
    }
}
