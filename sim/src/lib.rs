//! `quadsim`: the simulator of the flatness-based HOSM quadrotor controller of L. Bascetta and
//! G. P. Incremona, "Design of Sliding Mode Controllers for Quadrotor Vehicles via Flatness-based
//! Feedback and Feedforward Linearization Strategies", ECC 2021, Section V — as a library: no
//! command line, figures or progress bars (those are `quadsim-cli`'s; the paper's readings and
//! tables are `quadsim-paper`'s).
//!
//! - [`reference`](mod@reference): step + helix, hover, smooth blend, with analytic derivatives (the 18-jet);
//! - [`plant`]: model (1) with its own parameters, additive disturbances, RK4;
//! - [`attitude`]: the integrator's shortcuts for an RK4 stage's attitude trigonometry;
//! - [`disturbance`]: the paper's sinusoidal input disturbances, measurement noise;
//! - [`scenario`]: TOML scenario files (schema in `scenarios/README.md`) and the paper's six,
//!   [`name`]: validated scenario names, [`bounds`]: the run bounds;
//! - [`run`]: the sampled-data loop and divergence detection;
//! - [`metrics`]: ISE, ISI, RMS and max errors;
//! - [`results`]: a run's `results.json` entry and CSV time series;
//! - [`campaign`]: seeded parallel Monte Carlo campaigns, shard streams, their merge;
//! - [`files`]: opening only regular files (never a FIFO, a device or a directory), inside an
//!   output directory without following links.
#![forbid(unsafe_code)]

pub mod attitude;
pub mod bounds;
pub mod campaign;
pub mod disturbance;
pub mod files;
pub mod metrics;
pub mod name;
pub mod plant;
pub mod reference;
pub mod results;
pub mod run;
pub mod scenario;
pub mod sensors;
