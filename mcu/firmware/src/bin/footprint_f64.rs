//! The footprint image of the controller in `f64` (`quadflat_mcu_firmware::controller_image`).
#![no_std]
#![no_main]

quadflat_mcu_firmware::controller_image!(f64);
