//! What the firmware images share: the cycle-free instruction count (SysTick under QEMU's
//! `-icount`), the stack paint, the footprint images' loop.
#![no_std]

pub mod footprint;
pub mod measure;
