//! hexfleet-core: plans how a fleet of UAVs monitors a rectangular area.
//!
//! The area is cut into hexagonal cells ([`grid`]); each cell goes to one UAV
//! ([`assign`]: the paper's cluster and coalition formation); each UAV flies a
//! closed tour from the sink ([`tour`]); [`metrics`] measures fairness and
//! length; [`plan`](mod@plan) holds the result as versioned JSON. Every algorithm is a
//! [`step::StepMachine`], so front ends can run it in slices and show its
//! partial state.
//!
//! This crate has no GUI or GPU dependency and builds for `wasm32`.

pub mod area;
pub mod assembly;
pub mod assign;
pub mod cells;
pub mod error;
pub mod export;
pub mod fleet;
pub mod geo;
pub mod grid;
pub mod io;
pub mod limits;
pub mod metrics;
pub mod mission;
pub mod palette;
pub mod plan;
pub mod run;
pub mod scenario;
pub mod sizes;
pub mod sortie;
pub mod spatial;
pub mod starts;
pub mod step;
pub mod tiles;
pub mod tour;

pub use assign::Method;
pub use error::{LoadError, PlanError};
pub use grid::{CellId, Grid, GridSpec, Layout};
pub use plan::Plan;
pub use run::plan;
pub use scenario::Scenario;
pub use tour::Tours;
