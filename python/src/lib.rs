//! `quadflat._native`: the extension module behind the Python package `quadflat`.
//!
//! - `maps`: the four generated flat maps of `quadflat::maps` on one point or a batch of numpy
//!   arrays (the batch loop runs without the GIL);
//! - `controller`: `quad_controller::Controller` configured from a `[controller]` table
//!   (`quadsim::scenario::controller_from_tables`, the scenario files' own parser), its commands,
//!   and `ControlError`;
//! - `design`: the design rule of issue 8 (`quad_controller::design`) for `quadflat.design`;
//! - `actuators`: the motor-lag compensator and the rotor thrust curve's inverse
//!   (`quad_controller::lag`, `quad_controller::thrust_curve`) for `quadflat.rotorpy`;
//! - `campaign`: one shard of a `quadsim` campaign and the merge of shard streams (for
//!   `quadflat.campaign.run_ray`).
//!
//! Nothing below this crate knows Python: it only converts arrays and errors.

mod actuators;
mod arrays;
mod campaign;
mod controller;
mod design;
mod maps;

use pyo3::prelude::*;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    maps::register(m)?;
    controller::register(m)?;
    design::register(m)?;
    campaign::register(m)?;
    actuators::register(m)?;
    Ok(())
}
