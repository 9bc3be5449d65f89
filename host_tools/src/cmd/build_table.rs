//! `host-tools build-table`.

use crate::evaluator::{EvalContext, make_evaluator};
use crate::output;
use crate::sweep::params::{ParamOverrides, SweepFile, resolve_params};
use crate::sweep::run::Grid;
use crate::sweep::{Progress, RunOptions, Shard, SweepStatus, run_sweep};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};

/// Exit code when the sweep stopped before all its runs were done (run limit or Ctrl-C):
/// rerun the same command to resume.
pub const EXIT_INCOMPLETE: u8 = 3;

/// Sweep hop simulations and write DIR/table.bin, DIR/table.csv, DIR/provenance.json.
///
/// Values are taken from the preset, then the sweep file, then these flags. Every finished
/// run is recorded in DIR/journal.jsonl: rerun the same command after an interruption and
/// the sweep resumes where it stopped, ending with the same table. With --shard K/N only
/// one share of the runs is computed; `host-tools merge` joins the shard folders.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Defaults for the whole sweep: `quick` (graded patch bed, a few ω and μ) or `paper`
    /// (the study's grid on the full bed).
    #[arg(long)]
    pub preset: Option<String>,
    /// Torquer speeds ω in rad/s: a list `500,1000,2000` or a range `A:B:N` (N points from
    /// A to B).
    #[arg(long, allow_hyphen_values = true)]
    pub omega: Option<String>,
    /// Sand friction μ: a list or a range `A:B:N`.
    #[arg(long, allow_hyphen_values = true)]
    pub mu: Option<String>,
    /// Rolling friction μ_r: a list or a range `A:B:N`.
    #[arg(long = "mu-r", allow_hyphen_values = true)]
    pub mu_r: Option<String>,
    /// Scenario gravity g in m/s²: a list or a range `A:B:N`.
    #[arg(long, allow_hyphen_values = true)]
    pub g: Option<String>,
    /// Seeds (independent beds) per cell; the cell values are averaged over them.
    #[arg(long)]
    pub seeds: Option<u32>,
    /// First seed; a cell's seeds are SEED_BASE .. SEED_BASE + SEEDS.
    #[arg(long)]
    pub seed_base: Option<u64>,
    #[arg(long, help = crate::bed_preset::BED_HELP)]
    pub bed: Option<String>,
    /// A TOML sweep file with any of: preset, omega, mu, mu_r, g, seeds, seed_base, bed, tangential, rolling_damping, rover, release.
    #[arg(long, value_name = "FILE.toml")]
    pub sweep: Option<PathBuf>,
    /// Worker threads (default: one per core). Does not change the table.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Compute only share K of N (1-based), e.g. for a cluster job array.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// Stop after computing this many runs in this invocation (resume later).
    #[arg(long, value_name = "N")]
    pub max_runs: Option<usize>,
    /// Print the resolved parameters and the number of runs, and exit.
    #[arg(long)]
    pub dry_run: bool,
    /// No progress display.
    #[arg(long, short)]
    pub quiet: bool,
    /// Output folder. A folder holding another sweep's finished table is refused unless
    /// --force; a folder another build-table or merge is writing to (its lock file
    /// `.hopdem.lock` is held) is refused.
    #[arg(long, default_value = "out/table")]
    pub out: PathBuf,
    /// Replace another sweep's finished table in --out.
    #[arg(long)]
    pub force: bool,
    /// Contact law choices (also `tangential`, `rolling_damping` in the sweep file).
    #[command(flatten)]
    pub law: super::LawArgs,
    /// Rover: `smooth`, `clump` (spheres of the sand's size on the outline, neighbours
    /// touching) or `clump:N` (also `rover` in the sweep file) [default: smooth].
    #[arg(long, value_name = "SHAPE")]
    pub rover: Option<String>,
    /// Release rule: `horizon` (the study's swept circle over 10 ms) or `flight` (a proof
    /// of no contact over the rest of the flight in the box; docs/DESIGN.md §2.5; also
    /// `release` in the sweep file) [default: horizon].
    #[arg(long, value_name = "RULE")]
    pub release: Option<String>,
    /// The hops' time step as a fraction of the Rayleigh time (the beds keep theirs; also
    /// `hop_time_step` in the sweep file; docs/study/time_step) [default: the bed's, 0.15].
    #[arg(long, value_name = "FRACTION")]
    pub hop_time_step: Option<f64>,
}

/// Runs `build-table`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let file = args.sweep.as_deref().map(SweepFile::load).transpose()?;
    let flags = ParamOverrides {
        preset: args.preset.clone(),
        omega: args.omega.clone(),
        mu: args.mu.clone(),
        mu_r: args.mu_r.clone(),
        g: args.g.clone(),
        seeds: args.seeds,
        seed_base: args.seed_base,
        bed: args.bed.clone(),
        tangential: args.law.tangential.clone(),
        rolling_damping: args.law.rolling_damping,
        rover: args.rover.clone(),
        release: args.release.clone(),
        hop_time_step: args.hop_time_step,
        axes_from: None,
    };
    let params = resolve_params(file.as_ref(), &flags)?;
    if args.threads == Some(0) {
        anyhow::bail!("--threads must be at least 1");
    }
    let shard = args.shard.unwrap_or(Shard::ALL);
    let grid = Grid::new(&params);
    let shard_runs = grid.shard_runs(shard.k, shard.n).len();
    eprintln!("sweep: {}", params.summary());
    eprintln!(
        "       {} cells × {} seeds = {} runs{}; output {}",
        grid.cells(),
        params.seeds,
        grid.runs(),
        if shard.n > 1 {
            format!(", shard {shard}: {shard_runs} runs")
        } else {
            String::new()
        },
        args.out.display()
    );
    // Every cell's scenario, before any run (and for --dry-run): a bed or hop the engine
    // would refuse, or a quantity outside its physical range, is refused now, not as a
    // table of failed cells.
    crate::scenario::check_sweep(&params)?;
    if args.dry_run {
        return Ok(ExitCode::SUCCESS);
    }
    let ctx = EvalContext {
        bed_cache_dir: args.out.join("beds"),
    };
    let evaluator = make_evaluator(&params, &ctx)?;

    let stop = Arc::new(AtomicBool::new(false));
    install_ctrl_c(stop.clone());
    let opts = RunOptions {
        threads: args.threads,
        shard,
        max_runs: args.max_runs,
        progress: if args.quiet {
            Progress::Hidden
        } else {
            Progress::Auto
        },
        stop: stop.clone(),
        command: std::env::args().collect(),
        force: args.force,
    };
    let report = run_sweep(&params, evaluator.as_ref(), &args.out, &opts)?;
    eprintln!(
        "{} runs from the journal, {} computed now",
        report.from_journal, report.computed
    );
    match report.status {
        SweepStatus::Complete => {
            if let Some(t) = &report.table {
                eprintln!("table complete: {}", output::written(t, &args.out));
            }
            Ok(ExitCode::SUCCESS)
        }
        SweepStatus::ShardComplete => {
            eprintln!(
                "shard {shard} complete ({} runs); when all shards are done: host-tools merge SHARD_DIR... --out DIR",
                report.shard_runs
            );
            Ok(ExitCode::SUCCESS)
        }
        SweepStatus::Incomplete { remaining } => {
            let why = if stop.load(Ordering::Relaxed) {
                "interrupted"
            } else {
                "run limit reached"
            };
            eprintln!(
                "{why}: {remaining} of {} runs still to do; rerun the same command to resume",
                report.shard_runs
            );
            Ok(ExitCode::from(EXIT_INCOMPLETE))
        }
    }
}

/// First Ctrl-C: finish the runs in flight, keep the journal, exit. Second: exit at once
/// (the journal still holds every finished run).
pub(crate) fn install_ctrl_c(stop: Arc<AtomicBool>) {
    let presses = AtomicU32::new(0);
    let _ = ctrlc::set_handler(move || {
        if presses.fetch_add(1, Ordering::SeqCst) == 0 {
            eprintln!("\ninterrupt: finishing the runs in flight (Ctrl-C again to quit now)");
            stop.store(true, Ordering::SeqCst);
        } else {
            std::process::exit(130);
        }
    });
}
