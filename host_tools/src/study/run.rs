//! Running a study: each bed's sweep in its own folder (resumable through its journal),
//! the settled beds shared, the candidates first and the reference last.

use super::plan::StudyPlan;
use super::runs::{collect, folder_name};
use crate::bed_preset::BedPreset;
use crate::evaluator::DemEvaluator;
use crate::sweep::{Progress, RunOptions, SweepStatus, run_sweep};
use crate::table_file::SweepTable;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// How a study runs.
#[derive(Clone, Debug)]
pub struct StudyRun {
    /// Output folder: `OUT/<bed>/` per sweep, `OUT/beds/` for the settled beds.
    pub out: PathBuf,
    /// Worker threads (`None`: one per core).
    pub threads: Option<usize>,
    /// No progress display.
    pub quiet: bool,
    /// Compute nothing; collect the runs already in the folders.
    pub report_only: bool,
    /// Compute the candidates only.
    pub no_reference_runs: bool,
    /// Set to stop between runs (Ctrl-C).
    pub stop: Arc<AtomicBool>,
}

/// What a study's runs gave.
#[derive(Debug, Default)]
pub struct StudyTables {
    /// The reference's table, when complete.
    pub reference: Option<SweepTable>,
    /// The complete candidates' tables.
    pub candidates: BTreeMap<BedPreset, SweepTable>,
    /// The beds whose table is not complete.
    pub missing: Vec<BedPreset>,
}

/// Collects each bed's finished runs and computes the missing ones (unless told not to).
/// A candidate of the reference's bed keeps its own runs when the reference comes from
/// tables or other folders.
///
/// # Errors
/// A sweep that fails to start or write, or runs that do not match the plan's grid.
pub fn run_study(
    plan: &StudyPlan,
    reference_from_table: Option<&SweepTable>,
    how: &StudyRun,
) -> anyhow::Result<StudyTables> {
    let beds_dir = how.out.join("beds");
    let mut got = StudyTables::default();
    let n = plan.candidates.len();
    // Candidates first (cheap), the reference (the full bed) last.
    for (i, bed) in plan
        .candidates
        .iter()
        .copied()
        .chain(std::iter::once(plan.reference))
        .enumerate()
    {
        let is_reference = i == n;
        let params = plan.sweep_for(bed, plan.seeds_for(bed, is_reference))?;
        let dir = how.out.join(folder_name(bed));
        let extra: Vec<PathBuf> = if is_reference {
            plan.reference_from.clone()
        } else {
            plan.candidate_from
                .iter()
                .filter(|(_, b)| *b == bed)
                .map(|(d, _)| d.clone())
                .collect()
        };
        let mut table = match (reference_from_table, is_reference) {
            (Some(t), true) => Some(t.clone()),
            _ => collect(&params, &dir, &extra)?,
        };
        let skip_reference = is_reference && how.no_reference_runs;
        let compute = !(how.report_only || skip_reference);
        if table.is_none() && compute && !how.stop.load(Ordering::Relaxed) {
            eprintln!("bed {bed}: {} → {}", params.summary(), dir.display());
            let eval = DemEvaluator::with_bed(beds_dir.clone(), bed);
            let opts = RunOptions {
                threads: how.threads,
                progress: if how.quiet {
                    Progress::Hidden
                } else {
                    Progress::Auto
                },
                stop: how.stop.clone(),
                command: std::env::args().collect(),
                ..RunOptions::default()
            };
            let report = run_sweep(&params, &eval, &dir, &opts)?;
            if report.status == SweepStatus::Complete {
                table = report.table;
            }
        }
        match table {
            Some(t) if is_reference => got.reference = Some(t),
            Some(t) => {
                got.candidates.insert(bed, t);
            }
            None => got.missing.push(bed),
        }
    }
    Ok(got)
}
