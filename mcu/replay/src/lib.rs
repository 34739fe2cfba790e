//! What the MCU check runs, shared by the firmware (Cortex-M4F, under QEMU) and the host tool
//! (x86-64), so that both execute the same Rust: the controller configuration ([`config`]), the
//! test-vector file ([`vectors`]) and the replay of a vector file through the controller with
//! the line every step prints ([`replay`]).
#![no_std]

pub mod config;
pub mod replay;
pub mod vectors;

#[cfg(test)]
mod tests;
