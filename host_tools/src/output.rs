//! Writing a finished table's files: `table.bin`, `table.csv`, `provenance.json`.
//!
//! `table.bin` and `table.csv` depend only on the parameters and the results, so they are
//! bit-identical between a plain run, a resumed run, a merge of shards and any thread
//! count. Run-time facts (date, wall time, threads, command line) go to
//! `provenance.json` only.

use crate::sweep::aggregate::CellStats;
use crate::table_file::{self, SweepTable};
use anyhow::Context;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// File names inside an output folder.
pub const TABLE_BIN: &str = "table.bin";
/// CSV of every cell.
pub const TABLE_CSV: &str = "table.csv";
/// Provenance sidecar.
pub const PROVENANCE_JSON: &str = "provenance.json";

/// The CSV header line (the interface other scripts rely on).
pub const CSV_HEADER: &str = "omega_rad_s,mu,mu_r,g_m_s2,theta_deg,speed_m_s,vx_m_s,vy_m_s,theta_spread_deg,speed_spread_m_s,valid";

/// The aggregation rule, stated in every output.
pub const AGGREGATION_RULE: &str = "theta, speed, vx, vy are means over the seeds that hopped, spreads their sample standard deviations (0 for one seed); a cell is valid (hop) when every seed hopped, mixed when some did (values kept, not used by the planner), and otherwise failed with its most frequent reason";

/// Facts about how a table was made that do not change its content.
#[derive(Clone, Debug, Serialize)]
pub struct RunFacts {
    /// `host-tools` subcommand (`build-table`, `merge` or `pool-tables`).
    pub produced_by: String,
    /// The command line.
    pub command: Vec<String>,
    /// Worker threads used (build-table) or `None` (merge).
    pub threads: Option<usize>,
    /// Wall time of this invocation, seconds.
    pub wall_time_s: f64,
    /// Runs computed by this invocation.
    pub runs_computed: usize,
    /// Runs taken from journals.
    pub runs_from_journal: usize,
    /// Journal lines ignored (and their runs recomputed).
    pub journal_warnings: Vec<String>,
    /// Shard folders merged (`merge`), or the tables pooled (`pool-tables`).
    pub merged_from: Vec<PathBuf>,
}

/// Writes `table.bin`, `table.csv` and `provenance.json` into `dir`. Each file is written
/// through [`crate::outfile::write_file`] (an exclusive, uniquely named temporary file,
/// fsynced and renamed), so a reader never sees half a file and no link is followed.
pub fn write_outputs(dir: &Path, table: &SweepTable, facts: &RunFacts) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    write_atomic(&dir.join(TABLE_BIN), &table_file::encode(table)?)?;
    write_atomic(&dir.join(TABLE_CSV), csv(table).as_bytes())?;
    let prov = provenance(table, facts);
    let mut text = serde_json::to_string_pretty(&prov)?;
    text.push('\n');
    write_atomic(&dir.join(PROVENANCE_JSON), text.as_bytes())?;
    Ok(())
}

/// "N of M cells valid; wrote table.bin, table.csv, provenance.json in DIR": the end of
/// the line a command prints after [`write_outputs`].
pub fn written(table: &SweepTable, dir: &Path) -> String {
    format!(
        "{} of {} cells valid; wrote {TABLE_BIN}, {TABLE_CSV}, {PROVENANCE_JSON} in {}",
        table.valid_cells(),
        table.cells.len(),
        dir.display()
    )
}

fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    crate::outfile::write_file(path, bytes)
}

fn num(v: f64) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        String::new()
    }
}

/// The CSV text: a `#` comment line with the parameters, the header, one row per cell.
/// Rows are in table order (ω fastest, then μ, μ_r, g). Values are the shortest decimal
/// that reads back to the same f64 (`table.bin` holds them as f32); a cell where no seed
/// hopped has empty value fields. `valid` is `true` only when every seed hopped; mixed
/// and failed cells and their reasons are listed in `provenance.json`. Read it with e.g.
/// `pandas.read_csv(path, comment="#")`.
pub fn csv(table: &SweepTable) -> String {
    let mut s = String::new();
    s.push_str(&format!(
        "# hopdem table {} | {} | provenance: {} | evaluator: {} | {}\n",
        table.params_hash,
        table.params.summary(),
        serde_json::to_string(&table.provenance).unwrap_or_default(),
        table.evaluator,
        AGGREGATION_RULE
    ));
    s.push_str(CSV_HEADER);
    s.push('\n');
    let [no, nm, nr, ng] = table.dims();
    let p = &table.params;
    for l in 0..ng {
        for k in 0..nr {
            for j in 0..nm {
                for i in 0..no {
                    let c = table.cell([i, j, k, l]);
                    s.push_str(&format!(
                        "{},{},{},{},{},{},{},{},{},{},{}\n",
                        p.omega.values[i],
                        p.mu.values[j],
                        p.mu_r.values[k],
                        p.g.values[l],
                        num(c.theta_rad.to_degrees()),
                        num(c.speed_m_s),
                        num(c.vx_m_s),
                        num(c.vy_m_s),
                        num(c.theta_spread_rad.to_degrees()),
                        num(c.speed_spread_m_s),
                        c.is_valid()
                    ));
                }
            }
        }
    }
    s
}

#[derive(Serialize)]
struct InvalidCell {
    omega_rad_s: f64,
    mu: f64,
    mu_r: f64,
    g_m_s2: f64,
    validity: String,
    hops: u32,
    seeds: u32,
}

fn provenance(table: &SweepTable, facts: &RunFacts) -> serde_json::Value {
    let p = &table.params;
    let grid_cells: Vec<(usize, &CellStats)> = table.cells.iter().enumerate().collect();
    let grid = crate::sweep::run::Grid::new(p);
    let invalid: Vec<InvalidCell> = grid_cells
        .iter()
        .filter(|(_, c)| !c.is_valid())
        .map(|&(i, c)| {
            let idx = grid.cell_index(i);
            InvalidCell {
                omega_rad_s: p.omega.values[idx[0]],
                mu: p.mu.values[idx[1]],
                mu_r: p.mu_r.values[idx[2]],
                g_m_s2: p.g.values[idx[3]],
                validity: c.validity_name(),
                hops: c.hops,
                seeds: c.seeds,
            }
        })
        .collect();
    serde_json::json!({
        "table": TABLE_BIN,
        "table_format": format!(
            "hop-core table `{}` v{}",
            String::from_utf8_lossy(&hop_core::table::MAGIC),
            hop_core::table::FORMAT_VERSION
        ),
        "params_hash": table.params_hash,
        "params": table.params,
        "provenance": table.provenance,
        "evaluator": table.evaluator,
        "engine": table.provenance.engine_version.as_str(),
        "cells": table.cells.len(),
        "valid_cells": table.valid_cells(),
        "not_valid_cells": invalid,
        "aggregation_rule": AGGREGATION_RULE,
        "host_tools_version": env!("CARGO_PKG_VERSION"),
        "git_describe": crate::GIT_DESCRIBE,
        "date_utc": crate::util::utc_now_rfc3339(),
        "run": facts,
    })
}
