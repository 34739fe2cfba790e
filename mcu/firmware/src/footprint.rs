//! The footprint images' loop: what a flight firmware's controller task does with the
//! controller, and nothing else. Inputs come through `black_box` (as if from the sensors), the
//! command leaves through it (as if to the motors), so the optimiser keeps every path of
//! `try_from`, `reset` and `step_into` and the images measure the controller's code and data.
use core::hint::black_box;
use core::mem::MaybeUninit;

use quad_controller::{Command, Controller, Real};
use quadflat_mcu_replay::config;

/// The runtime's own loop (the baseline image).
pub fn run_empty() -> ! {
    loop {
        black_box(0u32);
    }
}

/// Build the controller of the MCU check in `slot` (a static: its bytes appear in .bss), reset
/// it and step it forever on opaque inputs (f32, as the sensors give them).
pub fn run_controller<R: Real>(slot: &'static mut MaybeUninit<Controller<R>>) -> ! {
    let Ok(config) = config::config() else {
        run_empty()
    };
    let Ok(controller) = Controller::<R>::try_from(config) else {
        run_empty()
    };
    let controller = slot.write(controller);
    let mut command = Command::<R>::default();
    let r = |x: f32| R::from_f64(f64::from(x));
    let inputs = || {
        let raw: [f32; 31] = black_box([0.0; 31]);
        let t = r(raw[0]);
        let chi: [R; 12] = core::array::from_fn(|i| r(raw[1 + i]));
        let jet: [R; 18] = core::array::from_fn(|i| r(raw[13 + i]));
        (t, chi, jet)
    };
    let (t, chi, jet) = inputs();
    black_box(controller.reset(t, &chi, &jet)).ok();
    loop {
        let (t, chi, jet) = inputs();
        let result = controller.step_into(t, &chi, &jet, &mut command);
        black_box((&result, &command));
    }
}

/// The footprint images' panic handler: a trap, as a firmware's would (no formatting code in
/// the footprint).
#[macro_export]
macro_rules! trap_on_panic {
    () => {
        #[panic_handler]
        fn panic(_: &core::panic::PanicInfo) -> ! {
            cortex_m::asm::udf()
        }
    };
}

/// A footprint image of the controller in `$scalar`: the runtime of `footprint-empty` plus
/// `Controller::<$scalar>::try_from`, `reset` and `step_into` ([`run_controller`]), the
/// controller in a `static`.
#[macro_export]
macro_rules! controller_image {
    ($scalar:ty) => {
        static mut CONTROLLER: core::mem::MaybeUninit<quad_controller::Controller<$scalar>> =
            core::mem::MaybeUninit::uninit();

        #[cortex_m_rt::entry]
        fn main() -> ! {
            // SAFETY: the one reference to CONTROLLER, taken once.
            let slot = unsafe { &mut *core::ptr::addr_of_mut!(CONTROLLER) };
            $crate::footprint::run_controller(slot)
        }

        $crate::trap_on_panic!();
    };
}
