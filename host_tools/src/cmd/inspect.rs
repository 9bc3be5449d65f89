//! `host-tools inspect`.

use crate::sweep::aggregate::CellStats;
use crate::table_file::{HostTable, read_table};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// Show a table's header, axes, provenance, CRC status and a compact view of θ and v.
/// Exits non-zero with a one-line reason if the table is truncated, corrupted or of an
/// unknown format.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The table file (`table.bin`).
    pub table: PathBuf,
}

/// Runs `inspect`.
pub fn run(args: Args) -> anyhow::Result<ExitCode> {
    let (table, info) = read_table(&args.table)?;
    print!(
        "{}",
        render(&args.table.display().to_string(), &table, &info)
    );
    Ok(ExitCode::SUCCESS)
}

/// The text `inspect` prints.
pub fn render(name: &str, t: &HostTable, info: &crate::table_file::FileInfo) -> String {
    let mut s = String::new();
    let p = &t.params;
    let _ = writeln!(s, "table      {name}");
    let _ = writeln!(s, "format     {}, {} bytes", info.format, info.size);
    let _ = writeln!(s, "CRC-32     {:08x} ok", info.crc);
    let _ = writeln!(s, "params     {}", t.params_hash);
    let _ = writeln!(s, "engine     {}", t.engine());
    let _ = writeln!(s, "evaluator  {}", t.evaluator);
    let _ = writeln!(
        s,
        "sweep      bed {}, {} seeds per cell from seed {}{}",
        p.bed,
        p.seeds,
        p.seed_base,
        p.preset.map_or(String::new(), |x| format!(", preset {x}"))
    );
    let _ = writeln!(s, "axes");
    for a in p.axes() {
        let vals: Vec<String> = a.values.iter().map(|v| format!("{v}")).collect();
        let _ = writeln!(
            s,
            "  {:<6} {:>3} × {:<26} {}",
            a.kind.to_string(),
            a.len(),
            a.kind.label(),
            vals.join(", ")
        );
    }
    let _ = writeln!(
        s,
        "cells      {} ({} valid, {} invalid)",
        t.cells.len(),
        t.valid_cells(),
        t.cells.len() - t.valid_cells()
    );
    let [no, nm, nr, ng] = t.dims();
    for k in 0..nr {
        for l in 0..ng {
            let _ = writeln!(
                s,
                "\nμ_r = {}, g = {} m/s²: θ (deg) ± spread, v (m/s); rows ω (rad/s), columns μ",
                p.mu_r.values[k], p.g.values[l]
            );
            let _ = write!(s, "{:>9} |", "ω \\ μ");
            for j in 0..nm {
                let _ = write!(s, " {:>17}", p.mu.values[j]);
            }
            s.push('\n');
            for i in 0..no {
                let _ = write!(s, "{:>9} |", p.omega.values[i]);
                for j in 0..nm {
                    let _ = write!(s, " {:>17}", cell_text(t.cell([i, j, k, l])));
                }
                s.push('\n');
            }
        }
    }
    s
}

fn cell_text(c: &CellStats) -> String {
    match c.invalid {
        Some(r) => format!("[{r} {}/{}]", c.hops, c.seeds),
        None => format!(
            "{:.1}±{:.1} {:.3}",
            c.theta_rad.to_degrees(),
            c.theta_spread_rad.to_degrees(),
            c.speed_m_s
        ),
    }
}
