//! The MCU check (scripts/mcu/check.sh runs it under QEMU): each controller of
//! `quadflat_mcu_replay::config::Setup` replays the test vectors QEMU loaded at
//! `_vectors_start`, in `f32` and in `f64`, and prints through semihosting, per run (`f32`,
//! `f64`, `f32-estimator`, `f64-estimator`):
//!
//! ```text
//! <run> <k> ok <u1 u2 v ξ̇ ξ̈ as f64 bits> | <run> <k> error <message>   one line per step
//! cost <run> steps=N min=… median=… max=… total=…    instructions per step
//! stack <run> start=… step=…                         bytes below the caller's stack pointer
//! size <run> controller=…                             bytes of Controller<scalar>
//! ```
//!
//! and first `calibration …` (the instruction counter's check: a block of 1,000 `nop`s must
//! count 1,000) and `function <name> min=… max=…`: the instructions of each scalar function
//! the f32 controller calls (`Real for f32`), and of one f32 and one f64 operation,
//! over eight arguments. Each run runs twice from the same start: once measured (instructions, stack;
//! nothing printed between the steps, so the stack mark is the controller's), once printed —
//! the same code on the same inputs, so the same results. Exit status 0 unless a vector file is
//! missing or malformed or the counter's check fails; the comparison with the host is the host
//! tool's (`quadflat-mcu-host compare`).
#![no_std]
#![no_main]

use core::fmt::Write;
use core::hint::black_box;
use core::mem::MaybeUninit;

use quad_controller::{Controller, Real};

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hio};
use quadflat_mcu_firmware::measure::{high_water, paint, stack_pointer, Counter};
use quadflat_mcu_replay::config::Setup;
use quadflat_mcu_replay::replay::{write_line, Named, Replay, Run};
use quadflat_mcu_replay::vectors::{self, Vectors};

/// A line of output, written to the host in one semihosting call.
struct Line {
    bytes: [u8; 512],
    len: usize,
}

impl Line {
    const fn new() -> Self {
        Line {
            bytes: [0; 512],
            len: 0,
        }
    }

    fn flush(&mut self) {
        if let Ok(mut out) = hio::hstdout() {
            let _ = out.write_all(&self.bytes[..self.len]);
        }
        self.len = 0;
    }
}

impl Write for Line {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        let end = self.len + s.len();
        if end > self.bytes.len() {
            return Err(core::fmt::Error);
        }
        self.bytes[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

macro_rules! say {
    ($line:expr, $($arg:tt)*) => {{
        let _ = writeln!($line, $($arg)*);
        $line.flush();
    }};
}

fn fail(line: &mut Line, what: core::fmt::Arguments<'_>) -> ! {
    say!(line, "error {what}");
    debug::exit(debug::EXIT_FAILURE);
    halt()
}

/// After the semihosting exit (QEMU has stopped): never returns.
fn halt() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}

extern "C" {
    static _vectors_start: u8;
    static _vectors_end: u8;
}

/// The vector file QEMU loaded at `_vectors_start` (memory.x), parsed.
fn loaded_vectors() -> Result<Vectors<'static>, vectors::FormatError> {
    // SAFETY: the linker script's region in flash, read-only for the program's whole life.
    let region = unsafe {
        let start = core::ptr::addr_of!(_vectors_start);
        let end = core::ptr::addr_of!(_vectors_end);
        core::slice::from_raw_parts(start, end as usize - start as usize)
    };
    let (_, len) = vectors::declared(region)?;
    if len > region.len() {
        return Err(vectors::FormatError::Length {
            expected: len,
            actual: region.len(),
        });
    }
    Vectors::parse(&region[..len])
}

/// The most steps a run measures (16 KiB of counts).
const MAX_STEPS: usize = 4096;

/// The controllers of the runs (built in place by `Replay::start`).
static mut CONTROLLER_F32: MaybeUninit<Controller<f32>> = MaybeUninit::uninit();
static mut CONTROLLER_F64: MaybeUninit<Controller<f64>> = MaybeUninit::uninit();

/// Instructions of every step of a measured run.
static mut COSTS: [u32; MAX_STEPS] = [0; MAX_STEPS];

fn run<R: Named>(
    line: &mut Line,
    counter: &Counter,
    slot: &mut MaybeUninit<Controller<R>>,
    setup: Setup,
    vectors: Vectors<'static>,
) {
    let name = Run::<R>::new(setup);
    let config = match setup.config() {
        Ok(c) => c,
        Err(e) => fail(line, format_args!("configuration of {name}: {e:?}")),
    };
    // Measured run: the start's and the steps' stack, every step's instructions.
    let base = stack_pointer();
    paint();
    let started = Replay::<R>::start(slot, config, vectors);
    let start_stack = base - high_water();
    let mut replay = match started {
        Ok(r) => r,
        // The printed run below reports the error.
        Err(_) => return print_run(line, &name, slot, config, vectors),
    };
    // SAFETY: the only reference to COSTS, in this single-threaded program.
    let costs = unsafe { &mut *core::ptr::addr_of_mut!(COSTS) };
    let steps = replay.len();
    let base = stack_pointer();
    paint();
    for (k, cost) in costs.iter_mut().enumerate().take(steps) {
        let inputs = replay.inputs(k);
        let a = counter.now();
        let result = replay.step(&inputs);
        let b = counter.now();
        black_box(&result);
        *cost = counter.instructions(counter.elapsed(a, b));
    }
    let step_stack = base - high_water();
    let size = core::mem::size_of_val(replay.controller());
    let costs = &mut costs[..steps];
    let total: u64 = costs.iter().map(|&c| u64::from(c)).sum();
    costs.sort_unstable();
    say!(
        line,
        "cost {name} steps={steps} min={} median={} max={} total={total}",
        costs[0],
        costs[steps / 2],
        costs[steps - 1]
    );
    say!(line, "stack {name} start={start_stack} step={step_stack}");
    say!(line, "size {name} controller={size}");
    print_run(line, &name, slot, config, vectors);
}

/// The printed run: one line per step, as the host prints it.
fn print_run<R: Named>(
    line: &mut Line,
    name: &Run<R>,
    slot: &mut MaybeUninit<Controller<R>>,
    config: quad_controller::ControllerConfig,
    vectors: Vectors<'static>,
) {
    match Replay::<R>::start(slot, config, vectors) {
        Ok(mut replay) => {
            for k in 0..replay.len() {
                let inputs = replay.inputs(k);
                let result = replay.step(&inputs);
                let _ = write_line(line, name, k, result);
                line.flush();
            }
        }
        Err(e) => say!(line, "{name} start error {e}"),
    }
}

/// Arguments of the function costs: angles and magnitudes the controller sees.
const ARGUMENTS: [f32; 8] = [
    0.0,
    1e-6,
    0.01,
    0.3,
    core::f32::consts::FRAC_PI_4,
    1.5,
    3.0,
    40.0,
];

/// `function <name> min=… max=…` over [`ARGUMENTS`].
fn function_cost<T>(line: &mut Line, counter: &Counter, name: &str, f: impl Fn(f32) -> T) {
    let (mut min, mut max) = (u32::MAX, 0);
    for x in ARGUMENTS {
        // Twice: the first run of the code is QEMU's translation (the count is the same).
        for _ in 0..2 {
            let x = black_box(x);
            let a = counter.now();
            let y = f(x);
            let b = counter.now();
            black_box(y);
            let n = counter.instructions(counter.elapsed(a, b));
            min = min.min(n);
            max = max.max(n);
        }
    }
    say!(line, "function {name} min={min} max={max}");
}

/// The scalar functions of the f32 controller (`quad_controller::Real for f32`, and through
/// `quadflat::maps::Scalar` the f32 maps): `quadflat::f32_math`'s cube root and sine–cosine,
/// libm's sqrtf, powf, atan2f.
fn function_costs(line: &mut Line, counter: &Counter) {
    function_cost(line, counter, "sqrtf", |x| x.sqrt());
    function_cost(line, counter, "f32_math::cbrt", |x| x.cbrt());
    function_cost(line, counter, "powf", |x| x.powf(black_box(0.2)));
    function_cost(line, counter, "f32_math::sincos", |x| x.sincos());
    function_cost(line, counter, "atan2f", |x| x.atan2(black_box(0.3)));
    function_cost(line, counter, "f32_mul", |x| x * black_box(1.3f32));
    function_cost(line, counter, "f64_mul", |x| {
        f64::from(x) * black_box(1.3f64)
    });
}

#[entry]
fn main() -> ! {
    let mut line = Line::new();
    let Some(p) = cortex_m::Peripherals::take() else {
        fail(&mut line, format_args!("peripherals taken twice"));
    };
    let counter = Counter::new(p.SYST);
    let c = counter.calibration();
    let check = counter.nop_block();
    say!(
        line,
        "calibration overhead={} per_thousand={} nop_block={check}",
        c.overhead,
        c.per_thousand
    );
    if check != 1000 {
        fail(
            &mut line,
            format_args!("the instruction counter counts 1,000 nops as {check}"),
        );
    }
    function_costs(&mut line, &counter);
    let vectors = match loaded_vectors() {
        Ok(v) => v,
        Err(e) => fail(
            &mut line,
            format_args!("test vectors at _vectors_start: {e}"),
        ),
    };
    if vectors.len() > MAX_STEPS {
        fail(
            &mut line,
            format_args!("{} samples, at most {MAX_STEPS} measured", vectors.len()),
        );
    }
    // The controllers in statics, as a flight firmware keeps its controller (and as the
    // footprint images measure it).
    // SAFETY: the only references to them, in this single-threaded program.
    let (single, double) = unsafe {
        (
            &mut *core::ptr::addr_of_mut!(CONTROLLER_F32),
            &mut *core::ptr::addr_of_mut!(CONTROLLER_F64),
        )
    };
    for setup in Setup::ALL {
        run::<f32>(&mut line, &counter, single, setup, vectors);
        run::<f64>(&mut line, &counter, double, setup, vectors);
    }
    debug::exit(debug::EXIT_SUCCESS);
    halt()
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    let mut line = Line::new();
    say!(line, "panic {info}");
    debug::exit(debug::EXIT_FAILURE);
    halt()
}
