//! `host-tools plot`.

use crate::table_file::read_table;
use std::path::PathBuf;
use std::process::ExitCode;

/// Draw the study's figures from a table, as PNG and SVG: θ against μ for several ω
/// (with θ = atan μ for rigid ground), v and v_x, v_y against μ, θ against μ_r, θ against
/// g, and sand against rigid ground — each only if the table's axes support it.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The table file (`table.bin`).
    pub table: PathBuf,
    /// Output folder for the figures.
    #[arg(long, default_value = "out/plots")]
    pub out: PathBuf,
}

/// Runs `plot`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let (table, _) = read_table(&args.table)?;
    let (figs, skipped) = crate::plot::figures(&table);
    for f in &figs {
        for path in crate::plot::render(f, &args.out)? {
            println!("wrote {}", path.display());
        }
    }
    for s in skipped {
        println!("skipped {s}");
    }
    Ok(ExitCode::SUCCESS)
}
