//! The patch study's report: `study.md`, `study.csv`, `study.json` and the figure.

use super::figure::figure;
use super::{Comparison, Criteria};
use crate::bed_preset::BedPreset;
use crate::plot::render;
use crate::table_file::SweepTable;
use std::path::{Path, PathBuf};

/// `items` in Markdown code spans, joined by `sep`.
pub(crate) fn backticked<T: std::fmt::Display>(items: &[T], sep: &str) -> String {
    items
        .iter()
        .map(|t| format!("`{t}`"))
        .collect::<Vec<_>>()
        .join(sep)
}

/// Where the reference came from: its bed, and the finished tables it was read from
/// (none when it was computed from runs).
pub(crate) struct Source<'a> {
    pub(crate) reference: BedPreset,
    pub(crate) tables: &'a [PathBuf],
    /// The study's seeds per cell (seeds 0 .. candidate_seeds), which a candidate of the
    /// study file may override (each row states its own).
    pub(crate) candidate_seeds: u32,
    /// The further folders candidate runs were read from, with their beds.
    pub(crate) candidate_from: &'a [(PathBuf, BedPreset)],
}

pub(crate) fn write_report(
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
    let chosen = super::choose(rows).map(|c| c.bed.clone());
    let ref_fp = super::footprint(reference)?;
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
    md.push_str(&super::markdown(&reference.to_string(), rows, criteria));
    let closest = super::closest(rows, criteria).map(|c| c.bed.clone());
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
        md.push_str(&super::cells_markdown(c, criteria));
    }
    if !missing.is_empty() {
        md.push_str(&format!(
            "\nNot complete yet: {}\n",
            backticked(missing, ", ")
        ));
    }
    crate::outfile::write_file(&out.join("study.md"), md.as_bytes())?;
    crate::outfile::write_file(&out.join("study.csv"), super::csv(rows).as_bytes())?;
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
