//! Tables of disjoint seed ranges of one sweep, pooled into the table of all their seeds.
//!
//! A sweep's seeds can be computed in pieces (`build-table --seed-base K --seeds N`, e.g.
//! two more seeds of the full bed a day later). [`pool_tables`] joins such pieces cell by
//! cell with [`crate::sweep::aggregate::pool`] (weighted means, the pooled sample s.d.),
//! which is what one sweep of all the seeds would give, up to the f32 rounding of the
//! pieces' values. Used by `host-tools pool-tables` and by `patch-study --reference-table`.

use crate::sweep::SweepParams;
use crate::sweep::aggregate::{CellStats, CellValidity};
use crate::sweep::run::{FailKind, Grid};
use crate::table_file::{SweepTable, cell_stats, read_table};
use anyhow::Context;
use hop_core::table::Validity;
use std::path::Path;

/// A finished table back as a [`SweepTable`]: `table.bin` (cells, scenario) and the
/// `provenance.json` beside it (parameters, evaluator). Values are the file's f32 means and
/// spreads ([`cell_stats`]); a table whose provenance names no first seed (made before
/// `--seed-base` existed) starts at seed 0.
pub fn read_sweep_table(path: &Path) -> anyhow::Result<SweepTable> {
    let (t, _) = read_table(path)?;
    let side = path.with_file_name(crate::output::PROVENANCE_JSON);
    let text = std::fs::read_to_string(&side).with_context(|| {
        format!(
            "reading {} (the parameters and evaluator of the table)",
            side.display()
        )
    })?;
    let json: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", side.display()))?;
    let mut params = json
        .get("params")
        .cloned()
        .with_context(|| format!("{}: no `params`", side.display()))?;
    if let Some(p) = params.as_object_mut() {
        p.entry("seed_base").or_insert(serde_json::json!(0));
    }
    let params: SweepParams = serde_json::from_value(params)
        .with_context(|| format!("{}: reading `params`", side.display()))?;
    let seeds = u32::from(t.provenance.seeds_per_cell);
    if params.seeds != seeds {
        anyhow::bail!(
            "{}: {} seeds per cell, but the table holds {seeds}",
            side.display(),
            params.seeds
        );
    }
    let axes = crate::table_file::core_axes(&params)
        .map_err(|e| anyhow::anyhow!("{}: its axes: {e}", side.display()))?;
    if t.axes != axes {
        anyhow::bail!(
            "{}: its axes are not those of {}",
            side.display(),
            path.display()
        );
    }
    let mut cells = t
        .cells
        .iter()
        .enumerate()
        .map(|(i, c)| {
            cell_stats(c, seeds)
                .with_context(|| format!("{}: cell {i} was not computed", path.display()))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    restore_fail_reasons(&json, &params, &mut cells);
    Ok(SweepTable {
        params_hash: json
            .get("params_hash")
            .and_then(serde_json::Value::as_str)
            .unwrap_or_default()
            .to_string(),
        params,
        provenance: t.provenance,
        evaluator: json
            .get("evaluator")
            .cloned()
            .unwrap_or(serde_json::Value::Null),
        cells,
    })
}

/// `table.bin` files several no-hop reasons under one validity
/// ([`hop_core::table::Validity::of_no_hop`]); the `not_valid_cells` of `provenance.json`
/// name the exact one. A failed cell takes the reason listed there for its grid point when
/// that reason files under the cell's validity.
fn restore_fail_reasons(json: &serde_json::Value, params: &SweepParams, cells: &mut [CellStats]) {
    let Some(listed) = json
        .get("not_valid_cells")
        .and_then(serde_json::Value::as_array)
    else {
        return;
    };
    let grid = Grid::new(params);
    for (i, cell) in cells.iter_mut().enumerate() {
        let CellValidity::Failed(kind) = cell.validity else {
            continue;
        };
        let [o, m, r, g] = grid.cell_index(i);
        let point = [
            ("omega_rad_s", params.omega.values.get(o)),
            ("mu", params.mu.values.get(m)),
            ("mu_r", params.mu_r.values.get(r)),
            ("g_m_s2", params.g.values.get(g)),
        ];
        let exact = listed
            .iter()
            .find(|e| {
                point.iter().all(|(key, v)| {
                    v.is_some() && e.get(*key).and_then(serde_json::Value::as_f64) == v.copied()
                })
            })
            .and_then(|e| e.get("validity"))
            .and_then(serde_json::Value::as_str)
            .and_then(FailKind::from_name);
        if let Some(exact) = exact
            && Validity::of_no_hop(exact.reason()) == Validity::of_no_hop(kind.reason())
        {
            cell.validity = CellValidity::Failed(exact);
        }
    }
}

/// The last seed of a sweep's range, `seed_base + seeds - 1`; refused when that overflows
/// u64 (or there are no seeds).
pub fn last_seed(p: &SweepParams) -> anyhow::Result<u64> {
    u64::from(p.seeds)
        .checked_sub(1)
        .and_then(|n| p.seed_base.checked_add(n))
        .ok_or_else(|| {
            anyhow::anyhow!(
                "seeds {}.. + {}: the seed range overflows u64 (the last seed is {})",
                p.seed_base,
                p.seeds,
                u64::MAX
            )
        })
}

/// One table from tables of the same grid, bed and scenario whose seed ranges join
/// without overlap (e.g. seeds 0–1 and 2–3): each cell pooled over all their seeds, so
/// that the result is the table of seeds `first .. first + total`. The parts' order does
/// not matter. Refused: no parts, ranges that overlap or leave a gap, another grid, bed or
/// scenario.
pub fn pool_tables(mut parts: Vec<SweepTable>) -> anyhow::Result<SweepTable> {
    parts.sort_by_key(|t| t.params.seed_base);
    let mut pooled = parts
        .first()
        .cloned()
        .ok_or_else(|| anyhow::anyhow!("no table to pool"))?;
    for pair in parts.windows(2) {
        let [a, b] = pair else { continue };
        let next = a
            .params
            .seed_base
            .checked_add(u64::from(a.params.seeds))
            .ok_or_else(|| {
                anyhow::anyhow!(
                    "tables to pool: the seed range of one ({} seeds from {}) ends at the \
                     last u64 seed, so no range can follow it (the seed range overflows u64)",
                    a.params.seeds,
                    a.params.seed_base
                )
            })?;
        if b.params.seed_base != next {
            anyhow::bail!(
                "tables to pool must hold joining seed ranges: one ends before seed {next}, \
                 the next starts at seed {}",
                b.params.seed_base
            );
        }
        let same_sweep = crate::study::same_grid(&a.params, &b.params)
            && a.params.bed == b.params.bed
            && a.cells.len() == b.cells.len();
        if !same_sweep {
            anyhow::bail!(
                "tables of different sweeps: {} and {}",
                a.params.summary(),
                b.params.summary()
            );
        }
        // The scenario hash is the parameter hash, which includes the seeds.
        let mut scenario = b.provenance.clone();
        scenario.seeds_per_cell = a.provenance.seeds_per_cell;
        scenario.scenario_hash = a.provenance.scenario_hash;
        if scenario != a.provenance {
            anyhow::bail!("tables of different scenarios or engines");
        }
    }
    pooled.cells = (0..pooled.cells.len())
        .map(|i| {
            let cell: Vec<_> = parts
                .iter()
                .filter_map(|t| t.cells.get(i).cloned())
                .collect();
            crate::sweep::aggregate::pool(&cell).ok_or_else(|| anyhow::anyhow!("empty pool"))
        })
        .collect::<anyhow::Result<_>>()?;
    pooled.params.seeds = parts
        .iter()
        .try_fold(0u32, |n, t| n.checked_add(t.params.seeds))
        .ok_or_else(|| anyhow::anyhow!("too many seeds to pool"))?;
    pooled.provenance.seeds_per_cell = u8::try_from(pooled.params.seeds).map_err(|_| {
        anyhow::anyhow!(
            "{} seeds per cell: the table format holds at most 255",
            pooled.params.seeds
        )
    })?;
    // The hash one sweep of all the seeds would have (`JournalHeader::new`).
    pooled.params_hash = crate::sweep::journal::stamp_scenario_hash(
        &pooled.params,
        &mut pooled.provenance,
        &pooled.evaluator,
    )?;
    Ok(pooled)
}
