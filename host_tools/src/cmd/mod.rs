//! The command line: one file per subcommand.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

pub mod bench;
pub mod build_table;
pub mod inspect;
pub mod merge;
pub mod patch_study;
pub mod plan;
pub mod plot;
pub mod pool_tables;
pub mod simulate;

/// hopdem ground tools: build lookup tables of hop angle and speed by DEM sweeps,
/// inspect and plot them, and run the rover's hop planner on the host.
#[derive(Debug, Parser)]
#[command(name = "host-tools", version, about, long_about = None)]
pub struct Cli {
    /// The job to run.
    #[command(subcommand)]
    pub command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Sweep hop simulations over ω, μ, μ_r and g and write a lookup table
    /// (resumable, shardable).
    BuildTable(build_table::Args),
    /// Join the folders of a sharded sweep into the table a single run gives.
    Merge(merge::Args),
    /// Pool tables of one sweep's joining seed ranges into the table of all their seeds.
    PoolTables(pool_tables::Args),
    /// Show a table's header, axes, provenance, CRC status and values.
    Inspect(inspect::Args),
    /// Draw the study's figures (PNG and SVG) from a table.
    Plot(plot::Args),
    /// Time the engine on a settled bed, one thread (particle-steps per second).
    Bench(bench::Args),
    /// Simulate one hop on sand or rigid ground: summary, trajectory, plots, snapshots.
    Simulate(simulate::Args),
    /// Plan a hop with the onboard planner: pick ω for a desired distance.
    Plan(plan::Args),
    /// Compare candidate reduced patches with the full bed over a table grid
    /// (resumable; writes a table and a figure).
    PatchStudy(patch_study::Args),
}

/// Runs a parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::BuildTable(a) => build_table::run(a),
        Command::Merge(a) => merge::run(a),
        Command::PoolTables(a) => pool_tables::run(a),
        Command::Inspect(a) => inspect::run(a),
        Command::Plot(a) => plot::run(a),
        Command::Plan(a) => plan::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Bench(a) => bench::run(a),
        Command::PatchStudy(a) => patch_study::run(a),
    }
}
