//! Parameter sweeps: stability maps over grids, critical boundaries, gain selection, sharding.
//!
//! A sweep is the Cartesian product of its axes (first axis slowest) for each controller
//! (controller slowest of all); row `i` of the table is always the same point, whatever the
//! number of threads or shards. Rows are computed in chunks; with an output directory each
//! finished chunk is written at once as a part of a Parquet dataset
//! (`chunks/part-NNNNNN.parquet`, atomically renamed; [`dataset`]), so an interrupted sweep keeps
//! its rows and `resume` completes it without recomputing them. The table is the concatenation of
//! the parts in order: sharded runs merged give the same bytes.
//!
//! Rooms: [`point`] (parameters and base values), [`spec`] (axes, TOML specs), [`engine`]
//! (parallel chunked runs; a row's caches and cells in `row`), [`points`] (rows at scattered
//! points), [`store`] (the output directory, merge), [`table`] (the table as
//! data), [`boundary`](mod@boundary) (critical values), [`tune`](mod@tune) (gain selection by sector margin),
//! [`design`](mod@design) (gain selection for performance under robustness limits).

pub mod boundary;
pub mod certify;
pub mod dataset;
pub mod design;
pub mod engine;
pub mod point;
pub mod points;
mod row;
pub mod spec;
pub mod store;
pub mod table;
pub mod tune;

pub use boundary::{
    boundaries, boundary, figure_boundary, Boundary, Crossing, Figure, FigureBoundary,
    FigureCrossing, BOUNDARY_RTOL,
};
pub use certify::{certified_design, certified_design_with};
pub use design::{design, design_with, Design, DesignSpec, Limits, Objective, Sampling, Stage};
pub use engine::{run, RunOptions, Shard};
pub use point::{Base, Param};
pub use points::{evaluate_points, evaluate_points_over};
pub use spec::{
    Axis, Spacing, SweepSpec, DEFAULT_OUTPUTS, MARGIN_OUTPUTS, OUTPUTS, ROBUST_MAX_CELLS,
    ROBUST_OUTPUTS,
};
pub use store::RunSummary;
pub use store::{compact, merge, read_spec, read_table, TableFormats, MAX_JSON_ROWS};
pub use table::{csv_to_json, intern, Column, SweepTable, Text};
pub use tune::{tune, TuneResult, UncertaintyBox, WorstCase};
