//! `quadsim`: the simulator and case study of L. Bascetta and G. P. Incremona, "Design of Sliding
//! Mode Controllers for Quadrotor Vehicles via Flatness-based Feedback and Feedforward
//! Linearization Strategies", ECC 2021, Section V.
//!
//! - [`reference`](mod@reference): step + helix, hover, smooth blend, with analytic derivatives (the 18-jet);
//! - [`plant`]: model (1) with its own parameters, additive disturbances, RK4;
//! - [`attitude`]: the integrator's shortcuts for an RK4 stage's attitude trigonometry;
//! - [`disturbance`]: the paper's sinusoidal input disturbances, measurement noise;
//! - [`scenario`]: TOML scenario files (schema in `scenarios/README.md`), [`name`]: validated
//!   scenario names, [`bounds`]: the run bounds;
//! - [`run`]: the sampled-data loop and divergence detection;
//! - [`metrics`]: ISE, ISI, RMS and max errors;
//! - [`output`], [`figures`]: `results.json`, CSV, Tables II–III, Figures 4–6;
//! - [`output_dir`]: claimed output directories, atomic files, `results.json` last;
//! - [`campaign`]: seeded parallel Monte Carlo campaigns;
//! - [`reading`], [`reproduce`]: the readings of the paper's unstated choices, the distance to
//!   Tables II–III and the search for the closest reading;
//! - [`commands`]: the `quadsim` subcommands.

pub mod attitude;
pub mod bounds;
pub mod campaign;
pub mod commands;
pub mod disturbance;
pub mod figures;
pub mod metrics;
pub mod name;
pub mod output;
pub mod output_dir;
pub mod plant;
pub mod reading;
pub mod reference;
pub mod reproduce;
pub mod run;
pub mod scenario;
