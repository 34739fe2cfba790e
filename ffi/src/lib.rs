//! The controller's C ABI (header `ffi/include/quadflat.h`, generated from this crate by
//! cbindgen): a static library for firmware and a shared library for host programs.
//!
//! ```c
//! static QuadflatController controller;            // storage: no allocation, ever
//! if (quadflat_abi_version() != QUADFLAT_ABI_VERSION) …                // a stale header
//! QuadflatConfig config;
//! quadflat_config_paper(QUADFLAT_LINEARIZATION_FEEDBACK, &config);   // or quadflat_config_design
//! quadflat_controller_init(&controller, &config, message, sizeof message);
//! quadflat_controller_reset(&controller, t, state, reference);       // float[12], float[18]
//! QuadflatCommand command;
//! if (quadflat_controller_step(&controller, t, state, reference, &command) == QUADFLAT_STATUS_OK) …
//! ```
//!
//! The controller computes in `f32` (`quad_controller::Controller<f32>`: a single-precision FPU
//! runs it natively); the configuration is `double`, as the Rust configuration is `f64`, so a C
//! configuration builds exactly the controller the Rust one does. Every call returns a
//! [`QuadflatStatus`] ([`status::quadflat_status_message`] gives its text; the calls that fail with
//! details write them as text). The state and reference layouts are `QUADFLAT_STATE_*` and
//! `QUADFLAT_REFERENCE_*` (generated from `quadflat::maps::layout` into [`layout`]): χ = [x y z
//! φ θ ψ ẋ ẏ ż p q r] in SI units, ZXY Euler angles (R = Rz(ψ) Rx(φ) Ry(θ)) and body rates, the
//! reference jet [x ẋ ẍ x⃛ x⁗ y … z … ψ ψ̇ ψ̈].
//!
//! On a bare-metal target (`target_os = "none"`) the crate is `no_std` and brings its panic
//! handler (a trap: no call here panics on any input); elsewhere it uses std's.
#![cfg_attr(target_os = "none", no_std)]

pub mod abi;
pub mod config;
pub mod controller;
pub mod layout;
mod message;
pub mod status;

pub use abi::QUADFLAT_ABI_VERSION;
pub use config::{
    QuadflatAccelerometer, QuadflatAllocation, QuadflatConfig, QuadflatDerivativeSource,
    QuadflatDesignRule, QuadflatDifferentiator, QuadflatEstimator, QuadflatFeedforward,
    QuadflatHosm, QuadflatLinearization, QuadflatModel, QuadflatParams, QuadflatPositionLaw,
    QuadflatRotorDrag, QuadflatVehicle,
};
pub use controller::{QuadflatCommand, QuadflatController, QUADFLAT_CONTROLLER_WORDS};
pub use status::QuadflatStatus;

/// A panic on a bare-metal target (none is reachable: every input is checked) executes an
/// undefined instruction on ARM, so the firmware's HardFault handler takes over, and spins
/// elsewhere.
#[cfg(all(target_os = "none", not(test)))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    #[cfg(target_arch = "arm")]
    // SAFETY: `udf` traps; it never returns.
    unsafe {
        core::arch::asm!("udf #0", options(noreturn))
    }
    #[cfg(not(target_arch = "arm"))]
    loop {
        core::hint::spin_loop();
    }
}

#[cfg(test)]
mod tests;
