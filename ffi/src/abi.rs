//! The ABI's version: a program compiled against one `quadflat.h` and linked with a library of
//! another would pass structs of the wrong size (a stale header's `QuadflatConfig` is shorter
//! than the library's). A firmware checks `quadflat_abi_version() == QUADFLAT_ABI_VERSION` once,
//! at start-up (the Crazyflie example does it in `controllerOutOfTreeTest`), before any other
//! call. `ffi/tests/abi_version.rs` fails when the header's declarations change and the version
//! does not.

/// The version of the declarations of `quadflat.h` (types, their fields, functions and
/// constants); raised whenever one of them changes.
pub const QUADFLAT_ABI_VERSION: u32 = 2;

/// [`QUADFLAT_ABI_VERSION`] of the library this program is linked with.
#[no_mangle]
pub extern "C" fn quadflat_abi_version() -> u32 {
    QUADFLAT_ABI_VERSION
}
