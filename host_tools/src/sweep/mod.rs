//! Parameter sweeps: axes, the run grid, evaluation in parallel, journal, aggregation.
//!
//! A sweep is a grid of cells (ω × μ × μ_r × g) times seeds. Each (cell, seed) run is a
//! pure function of its [`RunSpec`], computed by an [`Evaluator`]. Runs are evaluated in
//! parallel with rayon and collected by index, so the table is the same for any thread
//! count, any interruption and resume, and any split into shards.

pub mod aggregate;
pub mod axis;
pub mod exec;
pub mod journal;
pub mod params;
pub mod run;
pub mod table;

pub use axis::{Axis, AxisError, AxisKind};
pub use exec::{Progress, RunOptions, SweepReport, SweepStatus, merge, merge_with, run_sweep};
pub use params::{BedPreset, Preset, Shard, SweepParams};
pub use run::{Evaluator, FailKind, LaunchVelocity, NoHopReason, RunOutcome, RunSpec};
