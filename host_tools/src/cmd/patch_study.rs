//! `host-tools patch-study`: the reduced-patch study (issue 5, item 2).

use crate::bed_preset::BedPreset;
use crate::evaluator::DemEvaluator;
use crate::study::report::{Source, write_report};
use crate::study::runs::{beds_of_folders, collect, folder_name, table_as_reference};
use crate::study::{self, Criteria};
use crate::sweep::params::{ParamOverrides, resolve_params};
use crate::sweep::{Progress, RunOptions, SweepParams, SweepStatus, run_sweep};
use crate::table_file::SweepTable;
use anyhow::Context;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Run the table grid on candidate patches and on a reference bed, and compare them.
///
/// Each bed is one sweep in `OUT/<bed>/` (its journal makes it resumable: rerun the same
/// command after an interruption), sharing the settled beds in OUT/beds/. The comparison
/// is written to OUT/study.md, OUT/study.csv (every cell), OUT/study.json and the figure
/// OUT/patch_study.png/.svg.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Study file (TOML): reference, candidates, seeds, axes (as in sweep files),
    /// theta_tol_deg, speed_tol, world_budget_kib, reference_from, candidate_from. Flags
    /// override it.
    #[arg(long, value_name = "FILE.toml")]
    pub study: Option<PathBuf>,
    /// Candidate beds (repeat), each a bed as `--bed` takes it: a preset or a custom patch
    /// (host_tools/README.md, "Beds").
    #[arg(long = "candidate", value_name = "BED")]
    pub candidates: Vec<String>,
    /// Reference bed [default: paper].
    #[arg(long)]
    pub reference: Option<String>,
    /// More sweep folders holding reference runs (e.g. the shards of a cluster job); runs
    /// found there are not recomputed.
    #[arg(long = "reference-from", value_name = "DIR")]
    pub reference_from: Vec<PathBuf>,
    /// The reference as a finished table instead of runs: the `table.bin` of a
    /// `build-table` run on the reference bed over the study's grid, with its
    /// `provenance.json` beside it (checked against this engine's scenario). Nothing of
    /// the reference is computed; its values are the table's f32 values. Repeat for
    /// tables of other seeds of the same grid (`build-table --seed-base`): their cells
    /// are pooled over all the seeds (the seed ranges must not overlap and must join).
    #[arg(long = "reference-table", value_name = "TABLE.bin")]
    pub reference_table: Vec<PathBuf>,
    /// More sweep folders holding candidate runs (repeat): another study's bed folder, or
    /// a `build-table --bed <candidate> --seed-base K` folder with more seeds. Each serves
    /// the candidate of its journal's bed, runs matched by (cell, seed), so that e.g.
    /// `--seeds 8` pools seeds 0–3 of one folder with seeds 4–7 of another.
    #[arg(long = "candidate-from", value_name = "DIR")]
    pub candidate_from: Vec<PathBuf>,
    /// Seeds per cell [default: 2].
    #[arg(long)]
    pub seeds: Option<u32>,
    /// Seeds per cell on the reference bed [default: --seeds].
    #[arg(long)]
    pub reference_seeds: Option<u32>,
    /// Compute nothing; compare the runs already in the folders.
    #[arg(long)]
    pub report_only: bool,
    /// Compute the candidates only; the reference's runs come from its folder and
    /// --reference-from (e.g. shards still running elsewhere).
    #[arg(long)]
    pub no_reference_runs: bool,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// No progress display.
    #[arg(long, short)]
    pub quiet: bool,
    /// Output folder.
    #[arg(long, default_value = "out/patch-study")]
    pub out: PathBuf,
}

/// The study file.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// Reference bed.
    pub reference: Option<String>,
    /// Candidate beds: a bed's name, or `{ bed = "…", seeds = N }` for a candidate with
    /// its own number of seeds per cell (e.g. one run with more seeds than the others).
    pub candidates: Option<Vec<CandidateEntry>>,
    /// Folders with reference runs.
    pub reference_from: Option<Vec<PathBuf>>,
    /// Folders with candidate runs (see `--candidate-from`).
    pub candidate_from: Option<Vec<PathBuf>>,
    /// The reference's finished table, or a list of tables of disjoint seeds (see
    /// `--reference-table`).
    pub reference_table: Option<OneOrMany>,
    /// Seeds per cell.
    pub seeds: Option<u32>,
    /// Seeds per cell on the reference bed (default: `seeds`).
    pub reference_seeds: Option<u32>,
    /// ω axis (list or range, as in sweep files).
    pub omega: Option<String>,
    /// μ axis.
    pub mu: Option<String>,
    /// μ_r axis.
    pub mu_r: Option<String>,
    /// g axis.
    pub g: Option<String>,
    /// |Δθ| tolerance, degrees.
    pub theta_tol_deg: Option<f64>,
    /// |Δv|/v tolerance.
    pub speed_tol: Option<f64>,
    /// RAM the patch world may take on target, KiB.
    pub world_budget_kib: Option<f64>,
}

/// A candidate of the study file: its bed, with or without its own seed count.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(untagged)]
pub enum CandidateEntry {
    /// A bed, run with the study's `seeds`.
    Bed(String),
    /// A bed with its own seeds per cell.
    WithSeeds(CandidateWithSeeds),
}

/// `{ bed = "…", seeds = N }` in a study file's `candidates`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CandidateWithSeeds {
    /// The bed.
    pub bed: String,
    /// Seeds per cell of this candidate (seeds 0 .. N).
    pub seeds: u32,
}

impl CandidateEntry {
    /// The bed's name and its own seed count, if it has one.
    pub fn parts(&self) -> (&str, Option<u32>) {
        match self {
            CandidateEntry::Bed(b) => (b, None),
            CandidateEntry::WithSeeds(c) => (&c.bed, Some(c.seeds)),
        }
    }
}

/// A study-file value that is one path or a list of paths.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(untagged)]
pub enum OneOrMany {
    /// One path.
    One(PathBuf),
    /// A list of paths.
    Many(Vec<PathBuf>),
}

impl OneOrMany {
    /// The paths.
    pub fn paths(&self) -> Vec<PathBuf> {
        match self {
            OneOrMany::One(p) => vec![p.clone()],
            OneOrMany::Many(v) => v.clone(),
        }
    }
}

/// The candidates when neither the file nor the flags name any.
pub const DEFAULT_CANDIDATES: [&str; 3] =
    ["onboard", "patch", "spheres=1000,width=0.16,coarse=2.5"];

/// Default RAM budget for the patch world, KiB: the firmware's
/// [`hop_core::onboard::TARGET_WORLD_BUDGET`] (256 KiB less 32 KiB for the stack, decoded
/// table and planner state; the rover_cycle firmware uses ≈ 20 KiB besides its world).
pub const DEFAULT_WORLD_BUDGET_KIB: f64 = (hop_core::onboard::TARGET_WORLD_BUDGET / 1024) as f64;

/// The largest `world_budget_kib` taken (1 GiB: far above any target's RAM).
pub const MAX_WORLD_BUDGET_KIB: f64 = 1_048_576.0;

/// A study-file number that must be finite, > 0 and ≤ `max`.
fn check_tolerance(key: &str, v: Option<f64>, max: f64, range: &str) -> anyhow::Result<()> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0 && x <= max) => {
            anyhow::bail!("{key} = {x} (study file) is out of range: it must be {range}")
        }
        _ => Ok(()),
    }
}

/// Runs `patch-study`.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let file: StudyFile = match &a.study {
        Some(p) => {
            let text =
                std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            toml::from_str(&text).with_context(|| format!("parsing {}", p.display()))?
        }
        None => StudyFile::default(),
    };
    let reference: BedPreset = a
        .reference
        .clone()
        .or(file.reference.clone())
        .unwrap_or_else(|| "paper".into())
        .parse()
        .map_err(anyhow::Error::msg)?;
    let seeds = a.seeds.or(file.seeds).unwrap_or(2);
    // Counts and tolerances are checked before anything is computed, naming where each
    // came from.
    let seeds_from = if a.seeds.is_some() {
        "--seeds"
    } else {
        "seeds"
    };
    if seeds == 0 {
        anyhow::bail!("{seeds_from} must be at least 1, got 0");
    }
    if let Some(n) = a.reference_seeds.or(file.reference_seeds)
        && n == 0
    {
        let from = if a.reference_seeds.is_some() {
            "--reference-seeds"
        } else {
            "reference_seeds (study file)"
        };
        anyhow::bail!("{from} must be at least 1, got 0");
    }
    check_tolerance(
        "theta_tol_deg",
        file.theta_tol_deg,
        90.0,
        "degrees, in (0, 90]",
    )?;
    check_tolerance("speed_tol", file.speed_tol, 10.0, "relative, in (0, 10]")?;
    check_tolerance(
        "world_budget_kib",
        file.world_budget_kib,
        MAX_WORLD_BUDGET_KIB,
        "KiB, in (0, 1048576]",
    )?;
    let names: Vec<(String, Option<u32>)> = if !a.candidates.is_empty() {
        a.candidates.iter().map(|s| (s.clone(), None)).collect()
    } else {
        match &file.candidates {
            Some(v) => v
                .iter()
                .map(|c| {
                    let (bed, n) = c.parts();
                    (bed.to_string(), n)
                })
                .collect(),
            None => DEFAULT_CANDIDATES
                .iter()
                .map(|s| (s.to_string(), None))
                .collect(),
        }
    };
    let mut candidates: Vec<BedPreset> = Vec::with_capacity(names.len());
    // Seeds per cell of each candidate: its own, or the study's.
    let mut seeds_of: BTreeMap<BedPreset, u32> = BTreeMap::new();
    for (name, own) in &names {
        let bed: BedPreset = name.parse().map_err(anyhow::Error::msg)?;
        if own == &Some(0) {
            anyhow::bail!("candidate {bed}: seeds must be at least 1");
        }
        if seeds_of.insert(bed, own.unwrap_or(seeds)).is_some() {
            anyhow::bail!("candidate {bed} is named twice");
        }
        candidates.push(bed);
    }
    let mut reference_from = file.reference_from.clone().unwrap_or_default();
    let reference_tables: Vec<PathBuf> = if a.reference_table.is_empty() {
        file.reference_table
            .as_ref()
            .map(OneOrMany::paths)
            .unwrap_or_default()
    } else {
        a.reference_table.clone()
    };
    reference_from.extend(a.reference_from.iter().cloned());
    let mut candidate_from = file.candidate_from.clone().unwrap_or_default();
    candidate_from.extend(a.candidate_from.iter().cloned());
    let candidate_from = beds_of_folders(&candidate_from, &candidates)?;
    let criteria = Criteria {
        theta_tol_deg: file.theta_tol_deg.unwrap_or(2.0),
        speed_tol: file.speed_tol.unwrap_or(0.10),
        world_budget_bytes: (file.world_budget_kib.unwrap_or(DEFAULT_WORLD_BUDGET_KIB) * 1024.0)
            as usize,
    };
    let reference_seeds = a.reference_seeds.or(file.reference_seeds).unwrap_or(seeds);
    let sweep_for = |bed: BedPreset, seeds: u32| -> anyhow::Result<SweepParams> {
        resolve_params(
            None,
            &ParamOverrides {
                preset: Some("quick".into()),
                omega: file.omega.clone(),
                mu: file.mu.clone(),
                mu_r: file.mu_r.clone(),
                g: file.g.clone(),
                seeds: Some(seeds),
                seed_base: None,
                bed: Some(bed.to_string()),
                tangential: None,
                rolling_damping: None,
                rover: None,
                release: None,
                hop_time_step: None,
                axes_from: Some("study file".into()),
            },
        )
    };
    for bed in std::iter::once(reference).chain(candidates.iter().copied()) {
        // Fail on a bad bed before hours of computing.
        study::footprint(bed)?;
    }
    // Every sweep's parameters (axes, seeds) and every cell's scenario (physical ranges
    // included) are checked before the first run.
    sweep_for(reference, reference_seeds)
        .and_then(|p| crate::scenario::check_sweep(&p))
        .map_err(|e| anyhow::anyhow!("the reference ({reference_seeds} seeds): {e:#}"))?;
    for bed in &candidates {
        sweep_for(*bed, seeds_of.get(bed).copied().unwrap_or(seeds))
            .and_then(|p| crate::scenario::check_sweep(&p))
            .map_err(|e| anyhow::anyhow!("candidate {bed}: {e:#}"))?;
    }

    // Finished reference tables are checked before anything is computed.
    let reference_from_table = if reference_tables.is_empty() {
        None
    } else {
        let grid = sweep_for(reference, reference_seeds)?;
        let parts = reference_tables
            .iter()
            .map(|path| table_as_reference(path, &grid, reference))
            .collect::<anyhow::Result<Vec<_>>>()?;
        Some(crate::seed_pool::pool_tables(parts)?)
    };

    let stop = Arc::new(AtomicBool::new(false));
    super::build_table::install_ctrl_c(stop.clone());
    let beds_dir = a.out.join("beds");
    // The candidates' tables, and the reference's apart: a candidate of the reference's
    // bed keeps its own runs when the reference comes from tables or other folders.
    let mut tables: BTreeMap<BedPreset, SweepTable> = BTreeMap::new();
    let mut reference_table = None;
    let mut missing = Vec::new();
    // Candidates first (cheap), the reference (the full bed) last.
    let n = candidates.len();
    for (i, bed) in candidates
        .iter()
        .copied()
        .chain(std::iter::once(reference))
        .enumerate()
    {
        let is_reference = i == n;
        let bed_seeds = if is_reference {
            reference_seeds
        } else {
            seeds_of.get(&bed).copied().unwrap_or(seeds)
        };
        let params = sweep_for(bed, bed_seeds)?;
        let dir = a.out.join(folder_name(bed));
        let extra: Vec<PathBuf> = if is_reference {
            reference_from.clone()
        } else {
            candidate_from
                .iter()
                .filter(|(_, b)| *b == bed)
                .map(|(d, _)| d.clone())
                .collect()
        };
        let mut table = match (&reference_from_table, is_reference) {
            (Some(t), true) => Some(t.clone()),
            _ => collect(&params, &dir, &extra)?,
        };
        let skip_reference = is_reference && a.no_reference_runs;
        let compute = !(a.report_only || skip_reference);
        if table.is_none() && compute && !stop.load(Ordering::Relaxed) {
            eprintln!("bed {bed}: {} → {}", params.summary(), dir.display());
            let eval = DemEvaluator::with_bed(beds_dir.clone(), bed);
            let opts = RunOptions {
                threads: a.threads,
                progress: if a.quiet {
                    Progress::Hidden
                } else {
                    Progress::Auto
                },
                stop: stop.clone(),
                command: std::env::args().collect(),
                ..RunOptions::default()
            };
            let report = run_sweep(&params, &eval, &dir, &opts)?;
            if report.status == SweepStatus::Complete {
                table = report.table;
            }
        }
        match table {
            Some(t) if is_reference => reference_table = Some(t),
            Some(t) => {
                tables.insert(bed, t);
            }
            None => missing.push(bed),
        }
    }

    let Some(ref_table) = &reference_table else {
        eprintln!(
            "the reference `{reference}` is not complete; nothing to compare (rerun to resume)"
        );
        return Ok(ExitCode::from(super::build_table::EXIT_INCOMPLETE));
    };
    let mut rows = Vec::new();
    for bed in &candidates {
        if let Some(t) = tables.get(bed) {
            rows.push(study::compare(*bed, t, ref_table, &criteria)?);
        }
    }
    let source = Source {
        reference,
        tables: &reference_tables,
        candidate_seeds: seeds,
        candidate_from: &candidate_from,
    };
    write_report(&a.out, &source, ref_table, &rows, &criteria, &missing)?;
    eprint!(
        "{}",
        study::markdown(&reference.to_string(), &rows, &criteria)
    );
    match study::choose(&rows) {
        Some(c) => eprintln!("smallest agreeing patch that fits: {}", c.bed),
        None => eprintln!(
            "no candidate agrees within the tolerances and fits the budget; closest that fits: {}",
            study::closest(&rows, &criteria).map_or("none", |c| c.bed.as_str())
        ),
    }
    eprintln!(
        "wrote study.md, study.csv, study.json, patch_study.png/.svg in {}",
        a.out.display()
    );
    if missing.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        eprintln!(
            "incomplete: {}; rerun the same command to resume",
            missing
                .iter()
                .map(|b| b.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
        Ok(ExitCode::from(super::build_table::EXIT_INCOMPLETE))
    }
}
