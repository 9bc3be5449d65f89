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
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `merge`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let table = crate::sweep::merge(&args.shards, &args.out, std::env::args().collect())?;
    eprintln!(
        "merged {} folders: {}",
        args.shards.len(),
        output::written(&table, &args.out)
    );
    Ok(ExitCode::SUCCESS)
}
