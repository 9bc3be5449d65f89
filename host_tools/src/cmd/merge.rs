//! `host-tools merge`.

use crate::output;
use std::path::PathBuf;
use std::process::ExitCode;

/// Join the folders of a sharded sweep (`build-table --shard K/N --out SHARD_DIR`) into
/// DIR/table.bin, table.csv and provenance.json — the same table a single run gives.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The shard folders (each holds a journal.jsonl).
    #[arg(required = true, value_name = "SHARD_DIR")]
    pub shards: Vec<PathBuf>,
    /// Output folder. Refused if it is (or contains) a shard folder or holds another
    /// sweep's table or journal, unless --force.
    #[arg(long)]
    pub out: PathBuf,
    /// Write into --out even if it is an input or holds another sweep's results (another
    /// sweep's journal there is moved to journal.jsonl.replaced).
    #[arg(long)]
    pub force: bool,
}

/// Runs `merge`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let table = crate::sweep::merge_with(
        &args.shards,
        &args.out,
        std::env::args().collect(),
        args.force,
    )?;
    eprintln!(
        "merged {} folders: {}",
        args.shards.len(),
        output::written(&table, &args.out)
    );
    Ok(ExitCode::SUCCESS)
}
