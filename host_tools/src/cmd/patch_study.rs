//! `host-tools patch-study`: the command line of the reduced-patch study. What it compares
//! is `study::plan`, how it runs `study::run`, the report `study::report` and its figure
//! `study::figure`.

use crate::study;
use crate::study::plan::{Flags, StudyPlan};
use crate::study::report::{Source, write_report};
use crate::study::run::{StudyRun, run_study};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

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

/// Runs `patch-study`.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let plan = StudyPlan::resolve(&Flags {
        study: a.study.clone(),
        candidates: a.candidates.clone(),
        reference: a.reference.clone(),
        reference_from: a.reference_from.clone(),
        reference_table: a.reference_table.clone(),
        candidate_from: a.candidate_from.clone(),
        seeds: a.seeds,
        reference_seeds: a.reference_seeds,
    })?;
    let reference_from_table = plan.check()?;
    let stop = Arc::new(AtomicBool::new(false));
    super::build_table::install_ctrl_c(stop.clone());
    let got = run_study(
        &plan,
        reference_from_table.as_ref(),
        &StudyRun {
            out: a.out.clone(),
            threads: a.threads,
            quiet: a.quiet,
            report_only: a.report_only,
            no_reference_runs: a.no_reference_runs,
            stop,
        },
    )?;
    let reference = plan.reference;
    let Some(ref_table) = &got.reference else {
        eprintln!(
            "the reference `{reference}` is not complete; nothing to compare (rerun to resume)"
        );
        return Ok(ExitCode::from(super::build_table::EXIT_INCOMPLETE));
    };
    let criteria = &plan.criteria;
    let mut rows = Vec::new();
    for bed in &plan.candidates {
        if let Some(t) = got.candidates.get(bed) {
            rows.push(study::compare(*bed, t, ref_table, criteria)?);
        }
    }
    let source = Source {
        reference,
        tables: &plan.reference_tables,
        candidate_seeds: plan.seeds,
        candidate_from: &plan.candidate_from,
    };
    write_report(&a.out, &source, ref_table, &rows, criteria, &got.missing)?;
    eprint!(
        "{}",
        study::markdown(&reference.to_string(), &rows, criteria)
    );
    match study::choose(&rows) {
        Some(c) => eprintln!("smallest agreeing patch that fits: {}", c.bed),
        None => eprintln!(
            "no candidate agrees within the tolerances and fits the budget; closest that fits: {}",
            study::closest(&rows, criteria).map_or("none", |c| c.bed.as_str())
        ),
    }
    eprintln!(
        "wrote study.md, study.csv, study.json, patch_study.png/.svg in {}",
        a.out.display()
    );
    if got.missing.is_empty() {
        Ok(ExitCode::SUCCESS)
    } else {
        eprintln!(
            "incomplete: {}; rerun the same command to resume",
            got.missing
                .iter()
                .map(|b| b.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
        Ok(ExitCode::from(super::build_table::EXIT_INCOMPLETE))
    }
}
