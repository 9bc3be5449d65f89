//! `host-tools pool-tables`.

use crate::output::{self, RunFacts};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Pool finished tables of one sweep's joining seed ranges (`build-table --seed-base`)
/// into DIR/table.bin, table.csv and provenance.json: the table of all their seeds, each
/// cell's means weighted by its seeds and its spreads the pooled sample s.d., up to the
/// f32 rounding of the parts' values. The tables must be of the same grid, bed and
/// scenario, each with its provenance.json beside it, and their seed ranges must join
/// without overlap (0–1 and 2–3); the order given does not matter.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The tables (`table.bin`, each with its `provenance.json`).
    #[arg(required = true, value_name = "TABLE.bin")]
    pub tables: Vec<PathBuf>,
    /// Output folder. Refused if it is (or contains) one of the tables or holds another
    /// sweep's table or journal, unless --force.
    #[arg(long)]
    pub out: PathBuf,
    /// Write into --out even if it holds an input or another sweep's results (another
    /// sweep's journal there is moved to journal.jsonl.replaced).
    #[arg(long)]
    pub force: bool,
}

/// Runs `pool-tables`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let started = Instant::now();
    let parts = args
        .tables
        .iter()
        .map(|p| crate::seed_pool::read_sweep_table(p))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let table = crate::seed_pool::pool_tables(parts)?;
    let last_seed = crate::seed_pool::last_seed(&table.params)?;
    crate::outfile::check_out_not_input(&args.out, &args.tables, args.force)?;
    let _lock = crate::outfile::OutLock::acquire(&args.out)?;
    crate::outfile::check_out_sweep(&args.out, &table.params_hash, args.force, true)?;
    let facts = RunFacts {
        produced_by: "pool-tables".into(),
        command: std::env::args().collect(),
        threads: None,
        wall_time_s: started.elapsed().as_secs_f64(),
        runs_computed: 0,
        runs_from_journal: 0,
        journal_warnings: Vec::new(),
        merged_from: args.tables.clone(),
    };
    output::write_outputs(&args.out, &table, &facts)?;
    eprintln!(
        "pooled {} tables into seeds {}–{} ({} per cell): {}",
        args.tables.len(),
        table.params.seed_base,
        last_seed,
        table.params.seeds,
        output::written(&table, &args.out)
    );
    Ok(ExitCode::SUCCESS)
}
