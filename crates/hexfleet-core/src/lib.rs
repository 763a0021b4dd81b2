//! hexfleet-core: plans how a fleet of UAVs monitors an area: a rectangle,
//! or a polygon field with holes and no-fly zones.
//!
//! The area is cut into hexagonal cells the size of the sensing range; each
//! cell goes to exactly one UAV; each UAV flies closed tours from its base
//! (the paper's sink, or one of several launch sites), split into sorties where its endurance needs it; the plan records it all
//! with its metrics, and exports it for ground-control software.
//!
//! # Architecture, from the bottom up
//!
//! Every module imports only from the layers below it (no import circles):
//!
//! 1. **Foundations**: [`cells`] (cell ids and the tessellation layout),
//!    [`choices`] (the method and the tour setting), [`step`] (the [`step::StepMachine`] every algorithm is, so front ends
//!    run it in slices and show partial state), [`error`], [`limits`],
//!    [`io`] (atomic writes), [`spatial`] (bucket grids), [`palette`],
//!    [`depots`] (each UAV's depot and the cells the bases occupy: what
//!    every tour and sortie starts with).
//! 2. **Geometry**: [`geo`] and [`mission`] (the geo-reference and the
//!    flight settings), [`grid`] (the hexagonal tessellation and flown
//!    distances), [`area`] (polygon fields, no-fly zones and routes around
//!    them), [`fleet`] (UAV types, endurance, turnaround), [`base`] (the
//!    launch sites: a cell, a `LAT,LON` or local metres, inside the area or
//!    beside it), [`camera`] (the cell size from a camera, its footprints
//!    and photo counts), [`tiles`], [`points`] (a points mission's points:
//!    their files, their Gabriel neighbourhood and spanning bound, and the
//!    min-max multiple-TSP search over them).
//! 3. **Algorithms**: [`tour`] (nearest neighbour, 2-opt, Or-opt, iterated
//!    local search), [`assignment`] (which UAV holds which cell: what the
//!    assigners make and the sorties split), [`starts`] (each UAV's start cell), [`sortie`] (the
//!    optimal split of a tour within an endurance), [`scenario`] (the inputs,
//!    validated into a [`scenario::Prepared`]: the one value every planner
//!    takes, with the grid, the bases and each UAV's depot, start cell and
//!    type, and the turnaround), [`assign`] (the paper's cluster and coalition formation,
//!    and the balanced method with its route search; over points, the
//!    points' cluster formation and min-max search).
//! 4. **The result**: [`metrics`] (fairness, lengths, mission times and
//!    their lower bounds), [`plan`](mod@plan) (the plan as versioned JSON,
//!    read back with older schemas migrated, and checked against its
//!    scenario), [`assembly`] (a plan put together from a run's results),
//!    [`photos`] (a plan's photos: GSD, overlap, counts, storage),
//!    [`sizes`] (the search over fleet sizes where only the UAVs needed fly),
//!    [`fields`] (synthetic fields for benchmarks and tests).
//! 5. **The run and the files**: [`run`] sequences the pipeline once
//!    (assignment → reach → tours → sorties → assembly) as one step
//!    machine, stepped by the app or run to the end (in parallel natively),
//!    with an observer for timings; [`export`] writes the mission formats.
//!
//! The same inputs give the same plan, byte for byte. This crate has no GUI
//! or GPU dependency and builds for `wasm32`.

pub mod area;
pub mod assembly;
pub mod assign;
pub mod assignment;
pub mod base;
pub mod camera;
pub mod cells;
pub mod choices;
pub mod depots;
pub mod error;
pub mod events;
pub mod export;
pub mod fields;
pub mod fleet;
pub mod geo;
pub mod grid;
pub mod io;
pub mod limits;
pub mod metrics;
pub mod mission;
pub mod motion;
pub mod palette;
pub mod photos;
pub mod plan;
pub mod points;
pub mod replan;
pub mod rounds;
pub mod run;
pub mod scenario;
pub mod schedule;
pub mod sizes;
pub mod sortie;
pub mod spatial;
pub mod starts;
pub mod step;
pub mod terrain;
pub mod tiles;
pub mod tour;
pub mod wind;

pub use assign::Method;
pub use error::{LoadError, PlanError};
pub use grid::{CellId, Grid, GridSpec, Layout};
pub use plan::Plan;
pub use run::plan;
pub use scenario::Scenario;
pub use tour::Tours;
