//! The footprint image of the controller in `f64`: the runtime of `footprint-empty` plus
//! `Controller::<f64>::try_from`, `reset` and `step_into` (`footprint::run_controller`).
#![no_std]
#![no_main]

use core::mem::MaybeUninit;

use quad_controller::Controller;

static mut CONTROLLER: MaybeUninit<Controller<f64>> = MaybeUninit::uninit();

#[cortex_m_rt::entry]
fn main() -> ! {
    // SAFETY: the one reference to CONTROLLER, taken once.
    let slot = unsafe { &mut *core::ptr::addr_of_mut!(CONTROLLER) };
    quadflat_mcu_firmware::footprint::run_controller(slot)
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // A trap, as a firmware's would: no formatting code in the footprint.
    cortex_m::asm::udf()
}
