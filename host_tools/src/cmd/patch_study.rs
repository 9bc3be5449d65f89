//! `host-tools patch-study`: the reduced-patch study (issue 5, item 2).

use crate::bed_preset::BedPreset;
use crate::evaluator::DemEvaluator;
use crate::plot::{DATA_COLORS, Figure, Panel, REF_COLOR, Series, XScale, render};
use crate::study::{self, Comparison, Criteria};
use crate::sweep::exec::assemble;
use crate::sweep::journal::{JOURNAL_FILE, read_journal};
use crate::sweep::params::{ParamOverrides, resolve_params};
use crate::sweep::{Progress, RunOptions, SweepParams, SweepStatus, run_sweep};
use crate::table_file::SweepTable;
use anyhow::Context;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Run the table grid on candidate patches and on a reference bed, and compare them.
///
/// Each bed is one sweep in OUT/<bed>/ (its journal makes it resumable: rerun the same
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
    /// Candidate beds (repeat): `patch`, `onboard`, `graded` or
    /// `spheres=N,width=M[,coarse=F][,substrate=F,surface=S[,pocket=W[,inlay=1]]]` (see
    /// host_tools/README.md).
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

/// File-name-safe folder of a bed (`spheres=1000,width=0.16,coarse=2.5` →
/// `spheres1000_width0.16_coarse2.5`).
pub fn folder_name(bed: BedPreset) -> String {
    bed.to_string().replace('=', "").replace(',', "_")
}

/// Each folder of `dirs` with the bed its journal's sweep ran on, which must be one of the
/// `candidates` (a folder of some other bed is a mistake worth stopping for).
fn beds_of_folders(
    dirs: &[PathBuf],
    candidates: &[BedPreset],
) -> anyhow::Result<Vec<(PathBuf, BedPreset)>> {
    dirs.iter()
        .map(|d| {
            let header = read_journal(&d.join(JOURNAL_FILE))?.and_then(|j| j.header);
            let Some(h) = header else {
                anyhow::bail!("{}: no sweep journal with a header", d.display());
            };
            let bed = h.params.bed;
            if !candidates.contains(&bed) {
                anyhow::bail!(
                    "{} holds runs of the bed `{bed}`, which is not a candidate",
                    d.display()
                );
            }
            Ok((d.clone(), bed))
        })
        .collect()
}

/// The table of `params` from the journals in `dir` and `extra`, if they hold every run.
///
/// A journal may be of any sweep of the same grid and bed (other seed counts, a shard):
/// its runs are matched to this sweep's by (cell, seed), so e.g. a 2-seed reference sweep
/// also serves a 1-seed study.
fn collect(
    params: &SweepParams,
    dir: &Path,
    extra: &[PathBuf],
) -> anyhow::Result<Option<SweepTable>> {
    let mut header = None;
    let mut results = BTreeMap::new();
    let seeds = u64::from(params.seeds);
    for d in std::iter::once(dir).chain(extra.iter().map(PathBuf::as_path)) {
        let Some(j) = read_journal(&d.join(JOURNAL_FILE))? else {
            continue;
        };
        let Some(h) = j.header else { continue };
        let p = &h.params;
        if !(study::same_grid(p, params) && p.bed == params.bed) {
            anyhow::bail!(
                "{} holds a different sweep ({}) than this study's ({})",
                d.display(),
                p.summary(),
                params.summary()
            );
        }
        let their_seeds = p.seeds as usize;
        for (run, r) in j.results {
            // Both headers passed `SweepParams::validate`: their seed ranges fit in u64.
            let (cell, seed) = (
                run / their_seeds,
                p.seed_base.saturating_add((run % their_seeds) as u64),
            );
            if (params.seed_base..params.seed_base.saturating_add(seeds)).contains(&seed) {
                let ours = cell * seeds as usize + (seed - params.seed_base) as usize;
                results.entry(ours).or_insert(r);
            }
        }
        header.get_or_insert(h);
    }
    let Some(mut h) = header else { return Ok(None) };
    if results.len() < crate::sweep::run::Grid::new(params).runs() {
        return Ok(None);
    }
    h.shard = crate::sweep::Shard::ALL;
    h.params = params.clone();
    h.provenance.seeds_per_cell = u8::try_from(params.seeds).unwrap_or(u8::MAX);
    Ok(Some(assemble(&h, &results)?))
}

/// The reference's [`SweepTable`] from a finished table file (`--reference-table`).
///
/// The table must cover the study's grid, and its scenario (the provenance in the file and
/// the evaluator description in the `provenance.json` beside it) must be the one this
/// engine would compute for `bed`: a table from another scenario or engine is refused.
/// The values are the file's f32 means and spreads ([`crate::table_file::cell_stats`]).
fn table_as_reference(
    path: &Path,
    params: &SweepParams,
    bed: BedPreset,
) -> anyhow::Result<SweepTable> {
    use crate::sweep::Evaluator;
    let t = crate::seed_pool::read_sweep_table(path)?;
    if !study::same_grid(&t.params, params) {
        anyhow::bail!(
            "{}: its grid is not the study's ({})",
            path.display(),
            params.summary()
        );
    }
    let eval = DemEvaluator::with_bed(PathBuf::new(), bed);
    let mut want = eval.provenance();
    want.seeds_per_cell = t.provenance.seeds_per_cell;
    want.scenario_hash = t.provenance.scenario_hash;
    if want != t.provenance {
        anyhow::bail!(
            "{}: made for another scenario or engine than the bed `{bed}` here\n  table: \
             {:?}\n  here:  {want:?}",
            path.display(),
            t.provenance
        );
    }
    let evaluator = eval.describe();
    // The description has grown keys since the first tables (the bed's name, coarse-grain,
    // headroom, relax time): compare what both name.
    let same = |path: &[&str]| {
        let pick =
            |v: &serde_json::Value| path.iter().try_fold(v.clone(), |v, k| v.get(k).cloned());
        pick(&t.evaluator).is_some() && pick(&t.evaluator) == pick(&evaluator)
    };
    let shared: [&[&str]; 9] = [
        &["engine"],
        &["rover"],
        &["torquer"],
        &["hop"],
        &["sand"],
        &["slab_factor"],
        &["bed", "prep_gravity_m_s2"],
        &["bed", "relax_gravity_m_s2"],
        &["bed", "time_step"],
    ];
    if let Some(diff) = shared.iter().find(|p| !same(p)) {
        anyhow::bail!(
            "{}: the table was made with another evaluator than this engine's for `{bed}` \
             (`{}` differs)",
            path.with_file_name(crate::output::PROVENANCE_JSON)
                .display(),
            diff.join(".")
        );
    }
    let mut params = params.clone();
    params.seeds = t.params.seeds;
    params.seed_base = t.params.seed_base;
    Ok(SweepTable {
        params_hash: format!("fnv1a64:{:016x}", t.provenance.scenario_hash),
        params,
        provenance: t.provenance,
        evaluator,
        cells: t.cells,
    })
}

/// `items` in Markdown code spans, joined by `sep`.
fn backticked<T: std::fmt::Display>(items: &[T], sep: &str) -> String {
    items
        .iter()
        .map(|t| format!("`{t}`"))
        .collect::<Vec<_>>()
        .join(sep)
}

/// Where the reference came from: its bed, and the finished tables it was read from
/// (none when it was computed from runs).
struct Source<'a> {
    reference: BedPreset,
    tables: &'a [PathBuf],
    /// The study's seeds per cell (seeds 0 .. candidate_seeds), which a candidate of the
    /// study file may override (each row states its own).
    candidate_seeds: u32,
    /// The further folders candidate runs were read from, with their beds.
    candidate_from: &'a [(PathBuf, BedPreset)],
}

fn write_report(
    out: &Path,
    source: &Source,
    ref_table: &SweepTable,
    rows: &[Comparison],
    criteria: &Criteria,
    missing: &[BedPreset],
) -> anyhow::Result<()> {
    let reference = source.reference;
    let tables: Vec<String> = source
        .tables
        .iter()
        .map(|p| p.display().to_string())
        .collect();
    std::fs::create_dir_all(out)?;
    let chosen = study::choose(rows).map(|c| c.bed.clone());
    let ref_fp = study::footprint(reference)?;
    let spread: Vec<f64> = ref_table
        .cells
        .iter()
        .map(|c| c.theta_spread_rad.to_degrees())
        .collect();
    let mean_spread = spread.iter().sum::<f64>() / spread.len().max(1) as f64;
    let speed_spread = ref_table
        .cells
        .iter()
        .map(|c| c.speed_spread_m_s / c.speed_m_s)
        .sum::<f64>()
        / ref_table.cells.len().max(1) as f64;
    let mut md = format!(
        "# Reduced-patch study\n\nMade by `host-tools patch-study` ({} {}) on {}. Grid: {}.\n\
         Reference seed scatter (mean over cells of the sample s.d.): θ {mean_spread:.2}°, v \
         {:.1} %.\n\n",
        crate::scenario::engine_version(),
        crate::GIT_DESCRIBE,
        crate::util::utc_now_rfc3339(),
        ref_table.params.summary(),
        100.0 * speed_spread
    );
    if !tables.is_empty() {
        md.push_str(&format!(
            "Reference values read from {} (f32 values{}).\n\n",
            backticked(&tables, " and "),
            if tables.len() > 1 {
                ", each cell pooled over the tables' seeds"
            } else {
                ""
            }
        ));
    }
    match rows.first().map(|r| r.seeds) {
        Some(n) if rows.iter().any(|r| r.seeds != n) => md.push_str(
            "Candidates: seeds per cell as in the `seeds` column (seeds 0 to seeds − 1 of \
             each).",
        ),
        n => {
            let n = n.unwrap_or(source.candidate_seeds);
            md.push_str(&format!(
                "Candidates: {n} seeds per cell (seeds 0–{}).",
                n.saturating_sub(1)
            ));
        }
    }
    let from: Vec<String> = source
        .candidate_from
        .iter()
        .map(|(d, b)| format!("`{}` (`{b}`)", d.display()))
        .collect();
    if !from.is_empty() {
        md.push_str(&format!(
            " Candidate runs also read from {}.",
            from.join(", ")
        ));
    }
    md.push_str("\n\n");
    md.push_str(&study::markdown(&reference.to_string(), rows, criteria));
    let closest = study::closest(rows, criteria).map(|c| c.bed.clone());
    let name = |b: &Option<String>| {
        b.as_deref()
            .map_or("none".to_string(), |c| format!("`{c}`"))
    };
    md.push_str(&format!(
        "\nChosen (smallest world that agrees and fits): {}\n\nClosest that fits (smallest \
         worst-cell error in units of the tolerances, every cell valid): {}\n",
        name(&chosen),
        name(&closest)
    ));
    let shown = chosen.as_ref().or(closest.as_ref());
    if let Some(c) = rows.iter().find(|r| Some(&r.bed) == shown) {
        md.push('\n');
        md.push_str(&study::cells_markdown(c, criteria));
    }
    if !missing.is_empty() {
        md.push_str(&format!(
            "\nNot complete yet: {}\n",
            backticked(missing, ", ")
        ));
    }
    crate::outfile::write_file(&out.join("study.md"), md.as_bytes())?;
    crate::outfile::write_file(&out.join("study.csv"), study::csv(rows).as_bytes())?;
    let json = serde_json::json!({
        "engine": crate::scenario::engine_version(),
        "git": crate::GIT_DESCRIBE,
        "date_utc": crate::util::utc_now_rfc3339(),
        "grid": ref_table.params.summary(),
        "reference": { "bed": reference.to_string(), "footprint": ref_fp, "theta_seed_spread_deg_mean": mean_spread, "speed_seed_spread_rel_mean": speed_spread, "tables": tables },
        "criteria": criteria,
        "candidate_seeds": source.candidate_seeds,
        "candidate_from": source.candidate_from.iter().map(|(d, b)| serde_json::json!({ "folder": d.display().to_string(), "bed": b.to_string() })).collect::<Vec<_>>(),
        "candidates": rows,
        "chosen": chosen,
        "closest_fitting": closest,
        "incomplete": missing.iter().map(|b| b.to_string()).collect::<Vec<_>>(),
    });
    crate::outfile::write_file(
        &out.join("study.json"),
        (serde_json::to_string_pretty(&json)? + "\n").as_bytes(),
    )?;
    render(&figure(rows, criteria, &reference.to_string()), out)?;
    Ok(())
}

fn figure(rows: &[Comparison], c: &Criteria, reference: &str) -> Figure {
    // One series per (coarse-graining, substrate, width, inlay, level fill): along it, more
    // spheres = a deeper bed.
    type SeriesKey = (u64, u64, u64, bool, bool);
    let mut groups: BTreeMap<SeriesKey, Vec<&Comparison>> = BTreeMap::new();
    for r in rows {
        let f = &r.footprint;
        groups
            .entry((
                f.coarse_grain.to_bits(),
                f.substrate_grain.to_bits(),
                f.width_m.to_bits(),
                f.surface_inlaid,
                f.surface_level,
            ))
            .or_default()
            .push(r);
    }
    // x: log10 of the world's KiB (the candidates span 60 KiB to over 1 MiB).
    let x = |r: &Comparison| (r.footprint.target_world_bytes as f64 / 1024.0).log10();
    let mut theta = Vec::new();
    let mut speed = Vec::new();
    for (i, (_, mut g)) in groups.into_iter().enumerate() {
        g.sort_by(|a, b| x(a).total_cmp(&x(b)));
        // A candidate of one seed has no seed mean: drawn hollow.
        let one_seed: Vec<usize> = (0..g.len()).filter(|&k| g[k].seeds < 2).collect();
        let f = &g[0].footprint;
        // A curve only where the beds differ in depth alone (the same fine layer, or none):
        // graded beds of different fine layers are separate designs, not a curve.
        let joined = g
            .iter()
            .all(|r| r.footprint.surface_spheres == f.surface_spheres);
        let color = DATA_COLORS[i % DATA_COLORS.len()];
        // Each point says which bed it is: spheres (fine ones) and seeds.
        let notes: Vec<(usize, String)> = g
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let fine = match r.footprint.surface_spheres {
                    0 => String::new(),
                    s => format!("/{s}"),
                };
                (k, format!("{}{fine}, {}s", r.footprint.spheres, r.seeds))
            })
            .collect();
        let label = if f.substrate_grain > 1.0 {
            format!(
                "{}× sand {} {}× substrate, {} m box",
                f.coarse_grain,
                match (f.surface_inlaid, f.surface_level) {
                    (true, true) => "poured level, inlaid in",
                    (true, false) => "inlaid in",
                    (false, true) => "poured level on",
                    (false, false) => "on",
                },
                f.substrate_grain,
                f.width_m
            )
        } else {
            format!("{}× sand, {} m box", f.coarse_grain, f.width_m)
        };
        theta.push(Series {
            label: label.clone(),
            color,
            dashed: false,
            points: g
                .iter()
                .map(|r| (x(r), r.max_abs_dtheta_deg, f64::NAN))
                .collect(),
            hollow: one_seed.clone(),
            joined,
            notes: notes.clone(),
        });
        speed.push(Series {
            label,
            color,
            dashed: false,
            points: g
                .iter()
                .map(|r| (x(r), 100.0 * r.max_abs_dspeed_rel, f64::NAN))
                .collect(),
            hollow: one_seed,
            joined,
            notes,
        });
    }
    let budget_x = (c.world_budget_bytes as f64 / 1024.0).log10();
    let (x_lo, x_hi) = rows
        .iter()
        .map(x)
        .fold((budget_x, budget_x), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let line = |label: &str, y: f64| Series {
        label: label.into(),
        color: REF_COLOR,
        dashed: true,
        points: vec![(x_lo, y, f64::NAN), (x_hi, y, f64::NAN)],
        hollow: vec![],
        joined: true,
        notes: vec![],
    };
    let budget = |top: f64| Series {
        label: format!("RAM budget {:.0} KiB", c.world_budget_bytes as f64 / 1024.0),
        color: 6,
        dashed: true,
        points: vec![(budget_x, 0.0, f64::NAN), (budget_x, top, f64::NAN)],
        hollow: vec![],
        joined: true,
        notes: vec![],
    };
    let top_t = rows
        .iter()
        .map(|r| r.max_abs_dtheta_deg)
        .fold(c.theta_tol_deg, f64::max);
    let top_v = rows
        .iter()
        .map(|r| 100.0 * r.max_abs_dspeed_rel)
        .fold(100.0 * c.speed_tol, f64::max);
    theta.push(line(
        &format!("tolerance {}°", c.theta_tol_deg),
        c.theta_tol_deg,
    ));
    theta.push(budget(top_t));
    speed.push(line(
        &format!("tolerance {:.0} %", 100.0 * c.speed_tol),
        100.0 * c.speed_tol,
    ));
    speed.push(budget(top_v));
    Figure {
        stem: "patch_study".into(),
        panels: vec![
            Panel {
                title: format!("hop angle: worst cell vs the {reference} bed"),
                x_label: "patch world on target (f32), KiB (log)".into(),
                y_label: "max |θ − θ_ref| (°)".into(),
                x_scale: XScale::Log10,
                series: theta,
            },
            Panel {
                title: format!("hop speed: worst cell vs the {reference} bed"),
                x_label: "patch world on target (f32), KiB (log)".into(),
                y_label: "max |v − v_ref| / v_ref (%)".into(),
                x_scale: XScale::Log10,
                series: speed,
            },
        ],
        caption: format!(
            "host-tools patch-study, {} {}: seed means per cell over the quick grid; {} candidate{}, {}",
            crate::scenario::engine_version(),
            crate::GIT_DESCRIBE,
            rows.len(),
            if rows.len() == 1 { "" } else { "s" },
            seeds_caption(rows)
        ),
    }
}

/// The figure caption's seed counts: "2 seeds each", or the range and the hollow marker.
fn seeds_caption(rows: &[Comparison]) -> String {
    let lo = rows.iter().map(|r| r.seeds).min().unwrap_or(0);
    let hi = rows.iter().map(|r| r.seeds).max().unwrap_or(0);
    let range = if lo == hi {
        format!("{lo} seeds each")
    } else {
        format!("{lo}–{hi} seeds per candidate")
    };
    if lo < 2 {
        format!("{range} (hollow: one seed)")
    } else {
        range
    }
}
