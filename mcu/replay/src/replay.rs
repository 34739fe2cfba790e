//! The replay: the controller reset with a vector file's sample 0 and stepped on each sample,
//! as the recorded closed loop called it, and the line each step prints. The firmware and the
//! host tool print the same lines for the same file, so comparing them compares the two builds
//! bit for bit.
use core::fmt::{self, Write};
use core::mem::MaybeUninit;

use quad_controller::{Command, ConfigError, ControlError, Controller, ControllerConfig, Real};

use crate::config::Setup;
use crate::vectors::Vectors;

/// The name of a scalar in the lines (`f32`, `f64`).
pub trait Named: Real {
    const NAME: &'static str;
}

impl Named for f32 {
    const NAME: &'static str = "f32";
}

impl Named for f64 {
    const NAME: &'static str = "f64";
}

/// A run's name in the lines: the scalar's with the setup's suffix (`f32`, `f64-estimator`).
pub struct Run<R> {
    pub setup: Setup,
    scalar: core::marker::PhantomData<R>,
}

impl<R: Named> Run<R> {
    pub fn new(setup: Setup) -> Self {
        Run {
            setup,
            scalar: core::marker::PhantomData,
        }
    }
}

impl<R: Named> fmt::Display for Run<R> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}{}", <R as Named>::NAME, self.setup.suffix())
    }
}

/// Why a replay did not start.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StartError {
    Config(ConfigError),
    Reset(ControlError),
}

impl fmt::Display for StartError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StartError::Config(e) => write!(f, "{e}"),
            StartError::Reset(e) => write!(f, "reset: {e}"),
        }
    }
}

/// The controller of `config` written into `slot`. Not inlined into [`Replay::start`], so that
/// the construction's temporaries and the reset's share the stack instead of adding up in one
/// frame.
#[inline(never)]
fn build<R: Real>(
    slot: &mut MaybeUninit<Controller<R>>,
    config: ControllerConfig,
) -> Result<&mut Controller<R>, ConfigError> {
    Ok(slot.write(Controller::<R>::try_from(config)?))
}

/// A controller in `R` and the vectors it replays. The controller lives where the caller keeps
/// it (the firmware: a `static`, as a flight firmware keeps its controller), not in the replay.
pub struct Replay<'a, R: Real> {
    controller: &'a mut Controller<R>,
    vectors: Vectors<'a>,
    command: Command<R>,
}

impl<'a, R: Named> Replay<'a, R> {
    /// The controller of `config` in `R`, built in `slot` and reset with sample 0 of `vectors`.
    pub fn start(
        slot: &'a mut MaybeUninit<Controller<R>>,
        config: ControllerConfig,
        vectors: Vectors<'a>,
    ) -> Result<Self, StartError> {
        let controller = build(slot, config).map_err(StartError::Config)?;
        let s = vectors.sample(0);
        controller
            .reset(
                R::from_f64(f64::from(s.t)),
                &s.chi.map(|x| R::from_f64(f64::from(x))),
                &s.jet.map(|x| R::from_f64(f64::from(x))),
            )
            .map_err(StartError::Reset)?;
        Ok(Replay {
            controller,
            vectors,
            command: Command::default(),
        })
    }

    /// The number of steps, one per sample.
    pub fn len(&self) -> usize {
        self.vectors.len()
    }

    /// Never empty (a vector file has a sample).
    pub fn is_empty(&self) -> bool {
        self.vectors.is_empty()
    }

    /// The inputs of step `k` in `R` (exact: every f32 is an `R`), for [`Replay::step`].
    pub fn inputs(&self, k: usize) -> Inputs<R> {
        let s = self.vectors.sample(k);
        let r = |x: f32| R::from_f64(f64::from(x));
        Inputs {
            t: r(s.t),
            chi: s.chi.map(r),
            jet: s.jet.map(r),
        }
    }

    /// Step `k` on its inputs: the controller's command, or its error.
    #[inline(never)]
    pub fn step(&mut self, inputs: &Inputs<R>) -> Result<&Command<R>, ControlError> {
        self.controller
            .step_into(inputs.t, &inputs.chi, &inputs.jet, &mut self.command)?;
        Ok(&self.command)
    }

    /// The controller (for its size).
    pub fn controller(&self) -> &Controller<R> {
        self.controller
    }
}

/// One step's inputs in the controller's scalar.
#[derive(Clone, Copy, Debug)]
pub struct Inputs<R> {
    pub t: R,
    pub chi: [R; 12],
    pub jet: [R; 18],
}

/// The line of step `k` of `run`: `<run> <k> ok` and the command's u1, u2 and the sample's v,
/// ξ̇, ξ̈ as the hexadecimal bits of their `f64` value (exact for either scalar), or `<run> <k>
/// error <message>`.
pub fn write_line<R: Named>(
    out: &mut impl Write,
    run: &Run<R>,
    k: usize,
    result: Result<&Command<R>, ControlError>,
) -> fmt::Result {
    write!(out, "{run} {k}")?;
    match result {
        Ok(c) => {
            out.write_str(" ok")?;
            let d = &c.diagnostics;
            let values = core::iter::once(&c.u1)
                .chain(&c.u2)
                .chain(&d.v)
                .chain([&d.xi_dot, &d.xi_ddot]);
            for x in values {
                write!(out, " {:016x}", x.to_f64().to_bits())?;
            }
        }
        Err(e) => write!(out, " error {e}")?,
    }
    out.write_char('\n')
}

/// Every line of the replay of `vectors` by `run` with its setup's `config` (the host's side of
/// the comparison; the firmware interleaves its measurements between the steps).
pub fn replay_lines<R: Named>(
    out: &mut impl Write,
    run: &Run<R>,
    config: ControllerConfig,
    vectors: Vectors<'_>,
) -> fmt::Result {
    let mut slot = MaybeUninit::uninit();
    match Replay::<R>::start(&mut slot, config, vectors) {
        Ok(mut replay) => {
            for k in 0..replay.len() {
                let inputs = replay.inputs(k);
                let result = replay.step(&inputs);
                write_line(out, run, k, result)?;
            }
            Ok(())
        }
        Err(e) => writeln!(out, "{run} start error {e}"),
    }
}
