//! The runtime alone (cortex-m-rt, its vector table and reset handler, the FPU enabled, a panic
//! handler) and a loop of volatile reads and writes: the baseline of the footprint images.
#![no_std]
#![no_main]

use cortex_m_rt::entry;

#[entry]
fn main() -> ! {
    quadflat_mcu_firmware::footprint::run_empty()
}

quadflat_mcu_firmware::trap_on_panic!();
