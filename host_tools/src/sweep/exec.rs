//! Running a sweep: journal, rayon, progress, and assembling the table.

use super::aggregate::{CellStats, aggregate};
use super::journal::{JOURNAL_FILE, JournalHeader, JournalWriter, read_journal};
use super::params::{Shard, SweepParams};
use super::run::{Evaluator, Grid, RunOutcome};
use super::table::SweepTable;
use crate::outfile::{OutLock, check_out_not_input, check_out_sweep};
use crate::output::{self, RunFacts};
use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// How to show progress.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Progress {
    /// A bar with ETA on a terminal; plain periodic lines when stderr is not a terminal
    /// (cluster logs).
    Auto,
    /// Nothing.
    Hidden,
}

/// How to run a sweep (none of this changes the table).
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Worker threads; `None` for rayon's default (one per core).
    pub threads: Option<usize>,
    /// Which share of the runs.
    pub shard: Shard,
    /// Stop after computing this many runs (the rest resume later).
    pub max_runs: Option<usize>,
    /// Progress display.
    pub progress: Progress,
    /// Set from outside (Ctrl-C) to stop after the runs in flight.
    pub stop: Arc<AtomicBool>,
    /// The command line, for provenance.
    pub command: Vec<String>,
    /// Replace the finished table of another sweep in the output folder (`--force`).
    pub force: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            threads: None,
            shard: Shard::ALL,
            max_runs: None,
            progress: Progress::Hidden,
            stop: Arc::new(AtomicBool::new(false)),
            command: Vec::new(),
            force: false,
        }
    }
}

/// How a sweep invocation ended.
#[derive(Debug, Clone, PartialEq)]
pub enum SweepStatus {
    /// All runs done; the table and its files are written.
    Complete,
    /// All runs of this shard done; merge the shard folders to get the table.
    ShardComplete,
    /// Stopped early (run limit or interruption); rerun the same command to resume.
    Incomplete {
        /// Runs of this shard still missing.
        remaining: usize,
    },
}

/// What a sweep invocation did.
#[derive(Debug, Clone)]
pub struct SweepReport {
    /// How it ended.
    pub status: SweepStatus,
    /// Runs in this shard.
    pub shard_runs: usize,
    /// Runs found in the journal.
    pub from_journal: usize,
    /// Runs computed now.
    pub computed: usize,
    /// Journal warnings (lines ignored and recomputed).
    pub warnings: Vec<String>,
    /// The table, when complete.
    pub table: Option<SweepTable>,
}

/// Runs (or resumes) a sweep into `dir`: `journal.jsonl` always, and for a complete,
/// unsharded sweep also `table.bin`, `table.csv` and `provenance.json`.
pub fn run_sweep(
    params: &SweepParams,
    evaluator: &dyn Evaluator,
    dir: &Path,
    opts: &RunOptions,
) -> anyhow::Result<SweepReport> {
    let started = Instant::now();
    params.validate()?;
    let header = JournalHeader::new(
        params,
        evaluator.provenance(),
        evaluator.describe(),
        opts.shard,
    )
    .context("cannot describe the sweep")?;
    // Held until the sweep returns: a second writer into this folder is refused.
    let _lock = OutLock::acquire(dir)?;
    // Another sweep's journal is refused by JournalWriter::open; its finished table here.
    check_out_sweep(dir, &header.params_hash, opts.force, false)?;
    let (journal, loaded) = JournalWriter::open(dir, &header)?;
    for w in &loaded.warnings {
        eprintln!("warning: {w}");
    }
    let grid = Grid::new(params);
    let shard_runs = grid.shard_runs(opts.shard.k, opts.shard.n);
    if shard_runs.is_empty() {
        eprintln!(
            "warning: shard {} has no runs (the sweep has {} bed groups for {} shards)",
            opts.shard,
            grid.bed_groups(),
            opts.shard.n
        );
    }
    let mut results: BTreeMap<usize, RunOutcome> = loaded
        .results
        .into_iter()
        .filter(|(r, _)| grid.bed_group(*r) % opts.shard.n as usize == (opts.shard.k - 1) as usize)
        .collect();
    let from_journal = results.len();
    let pending: Vec<usize> = shard_runs
        .iter()
        .copied()
        .filter(|r| !results.contains_key(r))
        .collect();

    let bar = progress_bar(opts.progress, shard_runs.len() as u64, from_journal as u64);
    let budget = AtomicUsize::new(0);
    let write_error: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    let stop = &opts.stop;
    let work = || {
        pending
            .par_iter()
            .map(|&run| {
                if stop.load(Ordering::Relaxed) {
                    return None;
                }
                if let Some(max) = opts.max_runs
                    && budget.fetch_add(1, Ordering::Relaxed) >= max
                {
                    return None;
                }
                let spec = grid.spec(run);
                let result = evaluator.evaluate(&spec).sanitized();
                if let Err(e) = journal.append(&spec, &result) {
                    stop.store(true, Ordering::Relaxed);
                    let mut slot = write_error.lock().unwrap_or_else(|p| p.into_inner());
                    slot.get_or_insert(e.into());
                    return None;
                }
                bar.inc(1);
                Some(result)
            })
            .collect::<Vec<Option<RunOutcome>>>()
    };
    let computed_now = match opts.threads {
        Some(t) => rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .context("cannot start the worker threads")?
            .install(work),
        None => work(),
    };
    bar.finish_and_clear();
    if let Some(e) = write_error.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    let mut computed = 0;
    for (&run, r) in pending.iter().zip(computed_now) {
        if let Some(r) = r {
            results.insert(run, r);
            computed += 1;
        }
    }
    let remaining = shard_runs.len() - results.len();
    let mut report = SweepReport {
        status: SweepStatus::Complete,
        shard_runs: shard_runs.len(),
        from_journal,
        computed,
        warnings: loaded.warnings,
        table: None,
    };
    if remaining > 0 {
        report.status = SweepStatus::Incomplete { remaining };
        return Ok(report);
    }
    if opts.shard.n > 1 {
        report.status = SweepStatus::ShardComplete;
        return Ok(report);
    }
    let table = assemble(&header, &results)?;
    let facts = RunFacts {
        produced_by: "build-table".into(),
        command: opts.command.clone(),
        threads: Some(opts.threads.unwrap_or_else(rayon::current_num_threads)),
        wall_time_s: started.elapsed().as_secs_f64(),
        runs_computed: computed,
        runs_from_journal: from_journal,
        journal_warnings: report.warnings.clone(),
        merged_from: Vec::new(),
    };
    output::write_outputs(dir, &table, &facts)?;
    report.table = Some(table);
    Ok(report)
}

/// Builds the table from a complete set of run results.
pub fn assemble(
    header: &JournalHeader,
    results: &BTreeMap<usize, RunOutcome>,
) -> anyhow::Result<SweepTable> {
    let params = &header.params;
    let grid = Grid::new(params);
    let seeds = params.seeds as usize;
    let mut cells: Vec<CellStats> = Vec::with_capacity(grid.cells());
    for cell in 0..grid.cells() {
        let mut rs = Vec::with_capacity(seeds);
        for s in 0..seeds {
            let run = cell * seeds + s;
            match results.get(&run) {
                Some(r) => rs.push(r),
                None => bail!("run {run} is missing"),
            }
        }
        cells.push(aggregate(&rs));
    }
    Ok(SweepTable {
        params_hash: header.params_hash.clone(),
        params: params.clone(),
        provenance: header.provenance.clone(),
        evaluator: header.evaluator.clone(),
        cells,
    })
}

/// Joins the journals of shard folders (or any folders of the same sweep) into the table
/// a single run gives, and writes it to `out`. Refused: a journal with a line that fails
/// its checksum, an `out` that is or contains a shard folder, or that holds another
/// sweep's table or journal (see [`merge_with`] for `--force`).
pub fn merge(dirs: &[PathBuf], out: &Path, command: Vec<String>) -> anyhow::Result<SweepTable> {
    merge_with(dirs, out, command, false)
}

/// [`merge`]; with `force`, an `out` that is an input or holds another sweep's results is
/// written anyway (another sweep's journal there is moved aside).
pub fn merge_with(
    dirs: &[PathBuf],
    out: &Path,
    command: Vec<String>,
    force: bool,
) -> anyhow::Result<SweepTable> {
    let started = Instant::now();
    if dirs.is_empty() {
        bail!("merge needs at least one shard folder");
    }
    let mut header: Option<JournalHeader> = None;
    let mut results: BTreeMap<usize, RunOutcome> = BTreeMap::new();
    let mut warnings = Vec::new();
    let mut shards_seen: BTreeMap<u32, PathBuf> = BTreeMap::new();
    let mut shard_n: Option<u32> = None;
    for dir in dirs {
        let path = dir.join(JOURNAL_FILE);
        let loaded = read_journal(&path)?.with_context(|| {
            format!(
                "{} has no {JOURNAL_FILE}: not a sweep folder",
                dir.display()
            )
        })?;
        let h = loaded
            .header
            .with_context(|| format!("{} is empty", path.display()))?;
        match &header {
            None => header = Some(h.clone()),
            Some(first) if first.params_hash != h.params_hash => bail!(
                "{} is from a different sweep ({}) than {} ({}); merge only shards of one sweep",
                dir.display(),
                h.params_hash,
                dirs[0].display(),
                first.params_hash
            ),
            Some(_) => {}
        }
        match shard_n {
            None => shard_n = Some(h.shard.n),
            Some(n) if n != h.shard.n => bail!(
                "{} is shard {} but earlier folders are shards of {n}",
                dir.display(),
                h.shard
            ),
            Some(_) => {}
        }
        if let Some(prev) = shards_seen.insert(h.shard.k, dir.clone()) {
            bail!(
                "shard {} given twice: {} and {}",
                h.shard,
                prev.display(),
                dir.display()
            );
        }
        if let Some(first) = loaded.bad_checksums.first() {
            bail!(
                "{} holds {} line(s) that fail their checksum (edited or damaged), the first: {}; \
                 refusing to merge it: rerun that shard's build-table command to recompute them",
                path.display(),
                loaded.bad_checksums.len(),
                first.trim_end_matches("; that run will be recomputed")
            );
        }
        for w in &loaded.warnings {
            eprintln!("warning: {w}");
        }
        warnings.extend(loaded.warnings);
        for (run, r) in loaded.results {
            results.entry(run).or_insert(r);
        }
    }
    let header = header.context("no journals")?;
    let grid = Grid::new(&header.params);
    let missing_shards: Vec<String> = (1..=shard_n.unwrap_or(1))
        .filter(|k| !shards_seen.contains_key(k))
        .map(|k| format!("{k}/{}", shard_n.unwrap_or(1)))
        .collect();
    let missing_runs = grid.runs() - results.len();
    if missing_runs > 0 {
        let mut msg = format!("{missing_runs} of {} runs are missing", grid.runs());
        if !missing_shards.is_empty() {
            msg.push_str(&format!(
                "; shards not given: {}",
                missing_shards.join(", ")
            ));
        } else {
            msg.push_str(
                "; some shards are unfinished: rerun their build-table commands to complete them",
            );
        }
        bail!(msg);
    }
    let table = assemble(
        &JournalHeader {
            shard: Shard::ALL,
            ..header
        },
        &results,
    )?;
    check_out_not_input(out, dirs, force)?;
    let _lock = OutLock::acquire(out)?;
    check_out_sweep(out, &table.params_hash, force, true)?;
    let facts = RunFacts {
        produced_by: "merge".into(),
        command,
        threads: None,
        wall_time_s: started.elapsed().as_secs_f64(),
        runs_computed: 0,
        runs_from_journal: results.len(),
        journal_warnings: warnings,
        merged_from: dirs.to_vec(),
    };
    output::write_outputs(out, &table, &facts)?;
    Ok(table)
}

fn progress_bar(mode: Progress, len: u64, done: u64) -> ProgressBar {
    match mode {
        Progress::Hidden => ProgressBar::hidden(),
        Progress::Auto if std::io::stderr().is_terminal() => {
            let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
            bar.set_style(
                ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:40.cyan/blue}] {pos}/{len} runs, {per_sec}, ETA {eta}",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            bar.set_position(done);
            bar.reset_eta();
            bar
        }
        Progress::Auto => {
            // Not a terminal (a cluster log): a plain line about once a minute.
            let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::hidden());
            bar.set_position(done);
            bar.reset_eta();
            let b = bar.clone();
            std::thread::spawn(move || {
                while !b.is_finished() {
                    for _ in 0..60 {
                        std::thread::sleep(std::time::Duration::from_secs(1));
                        if b.is_finished() {
                            return;
                        }
                    }
                    // Mean rate over this invocation (indicatif's decaying estimate is
                    // meaningless when runs finish minutes apart).
                    let (pos, elapsed) = (b.position(), b.elapsed().as_secs_f64());
                    let eta = if pos > done {
                        format!(
                            "{:.0} s",
                            elapsed * (len - pos) as f64 / (pos - done) as f64
                        )
                    } else {
                        "unknown".to_string()
                    };
                    eprintln!("progress: {pos}/{len} runs, elapsed {elapsed:.0} s, ETA {eta}");
                }
            });
            bar
        }
    }
}
