//! The patch study's finished runs: the folder of each bed, the journals of earlier
//! folders, and a finished table as the reference.

use crate::bed_preset::BedPreset;
use crate::evaluator::DemEvaluator;
use crate::sweep::SweepParams;
use crate::sweep::exec::assemble;
use crate::sweep::journal::{JOURNAL_FILE, read_journal};
use crate::table_file::SweepTable;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// File-name-safe folder of a bed (`spheres=1000,width=0.16,coarse=2.5` →
/// `spheres1000_width0.16_coarse2.5`).
pub fn folder_name(bed: BedPreset) -> String {
    bed.to_string().replace('=', "").replace(',', "_")
}

/// Each folder of `dirs` with the bed its journal's sweep ran on, which must be one of the
/// `candidates` (a folder of some other bed is a mistake worth stopping for).
pub(crate) fn beds_of_folders(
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
pub(crate) fn collect(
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
        if !(super::same_grid(p, params) && p.bed == params.bed) {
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
pub(crate) fn table_as_reference(
    path: &Path,
    params: &SweepParams,
    bed: BedPreset,
) -> anyhow::Result<SweepTable> {
    use crate::sweep::Evaluator;
    let t = crate::seed_pool::read_sweep_table(path)?;
    if !super::same_grid(&t.params, params) {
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
