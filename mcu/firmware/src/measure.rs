//! Measurements on the emulated MCU: instructions executed, stack high-water mark.
//!
//! **Instructions.** Under QEMU's `-icount shift=S` the virtual clock advances by exactly 2^S ns
//! per executed instruction, and SysTick, clocked by the core clock (168 MHz), counts that
//! virtual time: an instruction is 2^S × 0.168 ticks (21.504 at S = 7). [`Counter::calibrate`]
//! measures that constant on a straight-line block of 1,000 `nop`s and the cost of the timer
//! reads themselves, and [`Counter::instructions`] converts a region's ticks back to its
//! instruction count. This is the number of instructions the emulated Cortex-M4 executed — not
//! its cycles: on the real core most instructions take one cycle, loads, branches, divisions
//! and flash wait states more, so instructions / 168 MHz is a lower bound of the time.
//!
//! **Stack.** [`paint`] fills the free stack below the caller with a pattern; [`high_water`]
//! finds the lowest word that no longer holds it.
use core::arch::asm;
use cortex_m::peripheral::{syst::SystClkSource, SYST};

/// SysTick's 24-bit reload.
const RELOAD: u32 = 0x00ff_ffff;

/// SysTick as a free-running down-counter of the core clock.
pub struct Counter {
    _syst: SYST,
    calibration: Calibration,
}

/// What [`Counter::calibrate`] measured.
#[derive(Clone, Copy, Debug)]
pub struct Calibration {
    /// Ticks between two consecutive reads (the reads' own cost).
    pub overhead: u32,
    /// Ticks of 1,000 `nop`s, reads excluded.
    pub per_thousand: u32,
}

impl Counter {
    /// SysTick from the core clock with the largest reload, running, calibrated.
    pub fn new(mut syst: SYST) -> Self {
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(RELOAD);
        syst.clear_current();
        syst.enable_counter();
        let mut counter = Counter {
            _syst: syst,
            calibration: Calibration {
                overhead: 0,
                per_thousand: 0,
            },
        };
        counter.calibration = counter.calibrate();
        counter
    }

    /// The counter now (it counts down).
    #[inline(always)]
    pub fn now(&self) -> u32 {
        SYST::get_current()
    }

    /// Ticks from `start` to `end` (modulo the reload: regions shorter than 2^24 ticks).
    #[inline(always)]
    pub fn elapsed(&self, start: u32, end: u32) -> u32 {
        start.wrapping_sub(end) & RELOAD
    }

    /// The smallest of three measurements of the reads alone and of the `nop` block (the first
    /// run of a block may differ: QEMU translates it then).
    fn calibrate(&self) -> Calibration {
        let mut overhead = u32::MAX;
        let mut block = u32::MAX;
        for _ in 0..3 {
            overhead = overhead.min(self.reads());
            block = block.min(self.nops());
        }
        Calibration {
            overhead,
            per_thousand: block.saturating_sub(overhead),
        }
    }

    /// Ticks between two consecutive reads.
    #[inline(never)]
    fn reads(&self) -> u32 {
        let a = self.now();
        let b = self.now();
        self.elapsed(a, b)
    }

    /// Ticks of the reads around 1,000 `nop`s (the one copy of the block in the program).
    #[inline(never)]
    fn nops(&self) -> u32 {
        let a = self.now();
        // SAFETY: `nop` has no effect.
        unsafe {
            asm!(
                ".rept 1000",
                "nop",
                ".endr",
                options(nomem, nostack, preserves_flags)
            );
        }
        let b = self.now();
        self.elapsed(a, b)
    }

    pub fn calibration(&self) -> Calibration {
        self.calibration
    }

    /// Instructions executed in a region of `ticks` (measured as `elapsed(now(), now())`
    /// around it), the reads excluded, to the nearest instruction.
    pub fn instructions(&self, ticks: u32) -> u32 {
        let c = self.calibration;
        let net = u64::from(ticks.saturating_sub(c.overhead));
        let per = u64::from(c.per_thousand.max(1));
        ((net * 1000 + per / 2) / per) as u32
    }

    /// The calibration's own check: the `nop` block measured again, in instructions (1,000 if
    /// the method is exact).
    pub fn nop_block(&self) -> u32 {
        self.instructions(self.nops())
    }
}

/// The pattern of unused stack.
const PAINT: u32 = 0x5eed_cafe;

extern "C" {
    /// cortex-m-rt: the first address after .bss and .uninit, the lowest the stack may reach.
    static mut __sheap: u32;
}

/// The lowest address the stack may reach.
fn stack_floor() -> *mut u32 {
    core::ptr::addr_of_mut!(__sheap)
}

/// The current stack pointer.
#[inline(always)]
pub fn stack_pointer() -> usize {
    cortex_m::register::msp::read() as usize
}

/// Fill the stack from its floor up to 64 bytes below this function's own stack pointer with
/// [`PAINT`].
#[inline(never)]
pub fn paint() {
    let top = stack_pointer() - 64;
    let mut p = stack_floor();
    while (p as usize) < top {
        // SAFETY: between the end of .bss and below the live stack: memory no one uses.
        unsafe {
            p.write_volatile(PAINT);
            p = p.add(1);
        }
    }
}

/// The lowest address written since [`paint`] (the stack's high-water mark).
#[inline(never)]
pub fn high_water() -> usize {
    let mut p = stack_floor();
    // SAFETY: reads of the painted region, which ends below the live stack.
    unsafe {
        while p.read_volatile() == PAINT {
            p = p.add(1);
        }
    }
    p as usize
}
