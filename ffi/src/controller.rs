//! The controller in caller-provided storage: [`QuadflatController`] is an opaque, 8-byte
//! aligned block of [`QUADFLAT_CONTROLLER_WORDS`] words (a `static` in firmware); nothing is
//! allocated, ever. Zeroed storage holds no controller ([`QuadflatStatus::NotInitialized`]);
//! [`quadflat_controller_init`] builds one in it, [`quadflat_controller_reset`] and
//! [`quadflat_controller_step`] run it in `f32` (`quad_controller::Controller<f32>`).
//!
//! Not thread-safe: one caller at a time per controller (a firmware's control task).
use core::ffi::c_char;
use core::mem::{align_of, size_of};

use quad_controller::{Command, ControlError, Controller};
use quadflat::maps::layout::{chi, jet};

use crate::config::QuadflatConfig;
use crate::layout::{QUADFLAT_REFERENCE_LEN, QUADFLAT_STATE_LEN};
use crate::message::{write_message, Error};
use crate::status::QuadflatStatus;

/// 64-bit words of a QuadflatController: room for the controller on every target (checked
/// when this crate compiles; 1,280 bytes on x86-64 once the derivative sources shared their
/// storage, issue 16's estimator included).
pub const QUADFLAT_CONTROLLER_WORDS: usize = 176;

/// Storage for one controller: declare one (`static QuadflatController controller;`, zeroed)
/// and pass its address. Its contents are private.
#[repr(C)]
pub struct QuadflatController {
    pub words: [u64; QUADFLAT_CONTROLLER_WORDS],
}

/// What the storage holds once initialized (`repr(C)`: the magic first).
#[repr(C)]
struct Slot {
    /// [`MAGIC`] while the slot holds a controller.
    magic: u64,
    controller: Controller<f32>,
    /// The error of the last failed reset or step, for [`quadflat_controller_error`].
    last_error: Option<ControlError>,
}

/// "quadflat" in ASCII.
const MAGIC: u64 = u64::from_le_bytes(*b"quadflat");

const _: () = assert!(
    size_of::<Slot>() <= size_of::<QuadflatController>(),
    "QUADFLAT_CONTROLLER_WORDS is too small for the controller: raise it (and regenerate the header)"
);
const _: () = assert!(align_of::<Slot>() <= align_of::<QuadflatController>());
const _: () = assert!(QUADFLAT_STATE_LEN == chi::LEN && QUADFLAT_REFERENCE_LEN == jet::LEN);

/// The command of one step (`quad_controller::Command<f32>` without its diagnostics).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct QuadflatCommand {
    /// Total thrust u1 \[N\].
    pub thrust: f32,
    /// Body torques u2 \[N m\] (body frame x, y, z of the measured state's attitude).
    pub torque: [f32; 3],
    /// F1..F4 \[N\] if the configuration has an allocation (`has_rotor_thrusts`), else 0.
    pub rotor_thrusts: [f32; 4],
    pub has_rotor_thrusts: bool,
    /// The allocation clipped the request.
    pub saturated: bool,
}

/// The slot behind `controller` if it holds one.
///
/// # Safety
/// `controller` is null or points to a `QuadflatController` (initialized or zeroed).
unsafe fn slot<'a>(controller: *mut QuadflatController) -> Result<&'a mut Slot, QuadflatStatus> {
    if controller.is_null() {
        return Err(QuadflatStatus::NullPointer);
    }
    if (controller as usize) % align_of::<Slot>() != 0 {
        return Err(QuadflatStatus::Misaligned);
    }
    let slot = controller.cast::<Slot>();
    // SAFETY: aligned and inside the storage (the size assertion above); the first field is a
    // u64 at offset 0 of every `Slot` (checked below), readable in any storage.
    let magic = unsafe { controller.cast::<u64>().read() };
    if magic != MAGIC {
        return Err(QuadflatStatus::NotInitialized);
    }
    // SAFETY: the magic says init wrote a `Slot` here.
    Ok(unsafe { &mut *slot })
}

/// The slot of `controller` and the `state` and `reference` arrays of a reset or a step, or the
/// first failure among them in that order.
///
/// # Safety
/// As for [`quadflat_controller_reset`].
unsafe fn slot_and_inputs<'a>(
    controller: *mut QuadflatController,
    state: *const f32,
    reference: *const f32,
) -> Result<
    (
        &'a mut Slot,
        [f32; QUADFLAT_STATE_LEN],
        [f32; QUADFLAT_REFERENCE_LEN],
    ),
    QuadflatStatus,
> {
    // SAFETY: the caller's contract.
    let (slot, state, reference) = unsafe { (slot(controller), floats(state), floats(reference)) };
    Ok((slot?, state?, reference?))
}

impl Slot {
    /// The status of a reset or a step; a failure kept for [`quadflat_controller_error`].
    fn record(&mut self, result: Result<(), ControlError>) -> QuadflatStatus {
        match result {
            Ok(()) => QuadflatStatus::Ok,
            Err(e) => {
                self.last_error = Some(e);
                QuadflatStatus::from_control(&e)
            }
        }
    }
}

const _: () = assert!(core::mem::offset_of!(Slot, magic) == 0);

/// `N` floats at `p`.
///
/// # Safety
/// `p` is null or points to `N` readable floats.
unsafe fn floats<const N: usize>(p: *const f32) -> Result<[f32; N], QuadflatStatus> {
    if p.is_null() {
        return Err(QuadflatStatus::NullPointer);
    }
    // SAFETY: the caller's contract; `read_unaligned` makes no assumption on alignment.
    Ok(unsafe { p.cast::<[f32; N]>().read_unaligned() })
}

/// Build the controller of `config` in `controller` (`Controller::<f32>::try_from`: validated,
/// what the step needs computed in f64 and rounded to f32 once); call
/// [`quadflat_controller_reset`] before stepping. On an error the storage holds no controller
/// and, if `message` is not null, the error's text (naming the field) is written there as by
/// `snprintf(message, size, …)`.
///
/// # Safety
/// `controller` is null or points to a `QuadflatController`; `config` is null or points to an
/// initialized `QuadflatConfig`; `message` is null or points to `size` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn quadflat_controller_init(
    controller: *mut QuadflatController,
    config: *const QuadflatConfig,
    message: *mut c_char,
    size: usize,
) -> QuadflatStatus {
    if controller.is_null() || config.is_null() {
        return QuadflatStatus::NullPointer;
    }
    if (controller as usize) % align_of::<Slot>() != 0 {
        return QuadflatStatus::Misaligned;
    }
    // SAFETY: aligned storage of the caller; forget any controller it held.
    unsafe { controller.cast::<u64>().write(0) };
    // SAFETY: non-null and initialized by the caller's contract.
    let built = unsafe { &*config }
        .to_config()
        .and_then(|c| Controller::<f32>::try_from(c).map_err(Error::Config));
    match built {
        Ok(built) => {
            // SAFETY: aligned, large enough (the assertions above), the caller's storage.
            unsafe {
                controller.cast::<Slot>().write(Slot {
                    magic: MAGIC,
                    controller: built,
                    last_error: None,
                })
            };
            QuadflatStatus::Ok
        }
        Err(e) => {
            // SAFETY: the caller's contract on `message`.
            unsafe { write_message(message, size, &e) };
            e.status()
        }
    }
}

/// Reset the controller at time `t` \[s\] on the measured state `state`
/// (`QUADFLAT_STATE_LEN` floats, layout `QUADFLAT_STATE_*`) and the reference `reference`
/// (`QUADFLAT_REFERENCE_LEN` floats, layout `QUADFLAT_REFERENCE_*`): the dynamic extension from
/// the reference's thrust, the differentiators from the state (`Controller::reset`).
///
/// # Safety
/// `controller` as for [`quadflat_controller_init`]; `state` and `reference` null or pointing to
/// that many floats.
#[no_mangle]
pub unsafe extern "C" fn quadflat_controller_reset(
    controller: *mut QuadflatController,
    t: f32,
    state: *const f32,
    reference: *const f32,
) -> QuadflatStatus {
    // SAFETY: the caller's contract.
    let (slot, state, reference) = match unsafe { slot_and_inputs(controller, state, reference) } {
        Ok(inputs) => inputs,
        Err(status) => return status,
    };
    let result = slot.controller.reset(t, &state, &reference);
    slot.record(result)
}

/// One sample at time `t` (the controller assumes a call every Ts): the command for the next
/// Ts into `command`. On an error `command` is not written and the controller is left as it
/// was; [`quadflat_controller_error`] gives the error's text.
///
/// # Safety
/// As for [`quadflat_controller_reset`]; `command` null or writable.
#[no_mangle]
pub unsafe extern "C" fn quadflat_controller_step(
    controller: *mut QuadflatController,
    t: f32,
    state: *const f32,
    reference: *const f32,
    command: *mut QuadflatCommand,
) -> QuadflatStatus {
    if command.is_null() {
        return QuadflatStatus::NullPointer;
    }
    // SAFETY: the caller's contract.
    let (slot, state, reference) = match unsafe { slot_and_inputs(controller, state, reference) } {
        Ok(inputs) => inputs,
        Err(status) => return status,
    };
    let mut out = Command::<f32>::default();
    let result = slot.controller.step_into(t, &state, &reference, &mut out);
    if result.is_ok() {
        let written = QuadflatCommand {
            thrust: out.u1,
            torque: out.u2,
            rotor_thrusts: out.rotor_thrusts.unwrap_or([0.0; 4]),
            has_rotor_thrusts: out.rotor_thrusts.is_some(),
            saturated: out.saturated,
        };
        // SAFETY: non-null, writable by the caller's contract.
        unsafe { command.write(written) };
    }
    slot.record(result)
}

/// An accelerometer sample `specific_force` (3 floats: the specific force \[m/s²\] in the body
/// frame, what an accelerometer reads: +g along z_B at hover) taken at the sample of the last step
/// (or of the reset, before the first step), for the estimator's next step
/// (`Controller::accelerometer`); a second call before that step replaces it. On an error the
/// controller is left as it was ([`QuadflatStatus::NoAccelerometer`] if its configuration has
/// no estimator with an accelerometer).
///
/// # Safety
/// `controller` as for [`quadflat_controller_init`]; `specific_force` null or pointing to 3
/// floats.
#[no_mangle]
pub unsafe extern "C" fn quadflat_controller_accelerometer(
    controller: *mut QuadflatController,
    specific_force: *const f32,
) -> QuadflatStatus {
    // SAFETY: the caller's contract.
    let (slot, f) = match unsafe { (slot(controller), floats::<3>(specific_force)) } {
        (Ok(slot), Ok(f)) => (slot, f),
        (Err(status), _) | (_, Err(status)) => return status,
    };
    let result = slot.controller.accelerometer(&f);
    slot.record(result)
}

/// The text of the last failed reset, step or accelerometer sample of `controller` (with its values, e.g. which
/// angle left the domain and by how much) into `message` as by `snprintf(message, size, …)`;
/// "no error" if none failed. Returns the text's length, or 0 if `controller` holds no
/// controller.
///
/// # Safety
/// As for [`quadflat_controller_reset`]; `message` null or pointing to `size` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn quadflat_controller_error(
    controller: *mut QuadflatController,
    message: *mut c_char,
    size: usize,
) -> usize {
    // SAFETY: the caller's contract.
    match unsafe { slot(controller) } {
        Ok(slot) => match slot.last_error {
            // SAFETY: the caller's contract on `message`.
            Some(e) => unsafe { write_message(message, size, &Error::Control(e)) },
            None => unsafe { write_message(message, size, &"no error") },
        },
        Err(_) => 0,
    }
}

/// The bytes a controller needs in its storage.
#[cfg(test)]
pub(crate) const SLOT_SIZE: usize = size_of::<Slot>();
