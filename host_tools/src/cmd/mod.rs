//! The command line: one file per subcommand.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

pub mod bench;
pub mod build_table;
pub mod compare_tables;
pub mod export_bed;
pub mod inspect;
pub mod law_check;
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
    #[command(allow_negative_numbers = true)]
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
    #[command(allow_negative_numbers = true)]
    Bench(bench::Args),
    /// Write a settled bed as a LAMMPS `read_data` file (atom style sphere, 2-D) and a CSV.
    #[command(allow_negative_numbers = true)]
    ExportBed(export_bed::Args),
    /// Simulate one hop on sand or rigid ground: summary, trajectory, plots, snapshots.
    #[command(allow_negative_numbers = true)]
    Simulate(simulate::Args),
    /// Plan a hop with the onboard planner: pick ω for a desired distance.
    #[command(allow_negative_numbers = true)]
    Plan(plan::Args),
    /// Compare candidate reduced patches with the full bed over a table grid
    /// (resumable; writes a table and a figure).
    #[command(allow_negative_numbers = true)]
    PatchStudy(patch_study::Args),
    /// Check the contact law's tangential forms against Chung & Ooi's tests 5 (FEM
    /// reference) and 6 (a spinning sphere on a plane): summed errors, CSVs and figures.
    LawCheck(law_check::Args),
    /// Compare two tables of one grid cell by cell (θ, v, standard errors, differences
    /// beyond one standard error): a Markdown table, a CSV and a figure.
    CompareTables(compare_tables::Args),
}

/// The contact law's choices on the command line (DESIGN §2.2); unset ones come from a
/// scenario or sweep file, else are the seed's.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct LawArgs {
    /// Form of the tangential spring: `history` (the seed's), `rescale`, `force` or
    /// `rescale_force` (docs/DESIGN.md §2.2) [default: history].
    #[arg(long, value_name = "FORM")]
    pub tangential: Option<String>,
    /// Viscous rolling damping ratio η_r in [0, 1] (EPSD) [default: 0].
    #[arg(
        long = "rolling-damping",
        value_name = "ETA_R",
        allow_hyphen_values = true
    )]
    pub rolling_damping: Option<f64>,
}

/// The settled bed a command runs on (`bench`, `export-bed`): built once, then taken
/// from the bed cache.
#[derive(Debug, clap::Args)]
pub struct SettledBed {
    #[arg(long, default_value = "paper", help = crate::bed_preset::BED_HELP)]
    pub bed: crate::sweep::BedPreset,
    /// Sand friction μ of the bed.
    #[arg(long, default_value_t = 0.5)]
    pub mu: f64,
    /// Rolling friction μ_r of the bed.
    #[arg(long = "mu-r", default_value_t = 0.2)]
    pub mu_r: f64,
    /// Bed seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Folder for cached settled beds [default: $HOPDEM_CACHE or .hopdem-cache/beds].
    #[arg(long)]
    pub bed_cache: Option<std::path::PathBuf>,
}

impl SettledBed {
    /// The bed, built or loaded from the cache (a cache path that is a file is refused
    /// before any bed is built), and the report of the build if it was built now.
    pub fn world(
        &self,
    ) -> anyhow::Result<(
        Box<crate::scenario::HostWorld>,
        Option<hop_core::bed::BedReport>,
    )> {
        if let Some(dir) = &self.bed_cache {
            crate::scenario::check_cache_dir(dir)?;
        }
        let dir = self
            .bed_cache
            .clone()
            .unwrap_or_else(crate::scenario::BedCache::default_dir);
        // Checked against core's physical ranges before minutes of settling.
        crate::scenario::check_range("--mu", &hop_core::material::FRICTION, self.mu)?;
        crate::scenario::check_range("--mu-r", &hop_core::material::ROLLING_FRICTION, self.mu_r)?;
        let params = crate::scenario::bed_params(self.bed, self.mu, self.mu_r, self.seed);
        params
            .check_ranges()
            .map_err(|e| anyhow::anyhow!("--bed {}: invalid bed: {e}", self.bed))?;
        crate::scenario::BedCache::new(dir).get(&params, &mut |_| {})
    }
}

/// An error and its causes on one line, `outer: cause: …`. A cause whose text the line
/// already holds is left out: errors that print their source themselves (`cannot read
/// X: No such file or directory (os error 2)`) would otherwise show it twice.
pub fn error_line(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if line.contains(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    // One line: a multi-line message would look like several errors.
    line.replace('\n', " ")
}

/// Checks of `bench`'s arguments made before it builds a bed (the bed cache is checked
/// by [`SettledBed::world`]).
fn check_bench(a: &bench::Args) -> anyhow::Result<()> {
    if a.steps == 0 {
        anyhow::bail!("--steps must be at least 1 (the steps to time), got 0");
    }
    Ok(())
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
        Command::Bench(a) => {
            check_bench(&a)?;
            bench::run(a)
        }
        Command::PatchStudy(a) => patch_study::run(a),
        Command::ExportBed(a) => export_bed::run(a),
        Command::LawCheck(a) => law_check::run(a),
        Command::CompareTables(a) => compare_tables::run(a),
    }
}
