//! `host-tools inspect`.

use crate::table_file::{LoadedTable, read_table};
use hop_core::table::{Cell, Validity};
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
pub fn render(name: &str, t: &LoadedTable, info: &crate::table_file::FileInfo) -> String {
    let mut s = String::new();
    let p = &t.provenance;
    let _ = writeln!(s, "table      {name}");
    let _ = writeln!(s, "format     {}, {} bytes", info.format, info.size);
    let _ = writeln!(s, "CRC-32     {:08x} ok", info.crc);
    let _ = writeln!(s, "engine     {}", t.engine());
    let _ = writeln!(
        s,
        "scenario   hash {:016x}, {} seeds per cell",
        p.scenario_hash, p.seeds_per_cell
    );
    let _ = writeln!(
        s,
        "rover      side {} m, mass {} kg, corner radius {} m; torquer I_w {} kg m², spin-up {} s",
        p.rover_side_m, p.rover_mass_kg, p.corner_radius_m, p.wheel_inertia_kg_m2, p.spin_up_s
    );
    let _ = writeln!(
        s,
        "material   E {} Pa, ν {}, ρ {} kg/m³, e {}",
        p.youngs_modulus_pa, p.poisson_ratio, p.density_kg_m3, p.restitution
    );
    let _ = writeln!(
        s,
        "bed        {} spheres, width {} m, mean radius {} m ± {}, slab factor d/a {}",
        p.bed_spheres, p.bed_width_m, p.mean_radius_m, p.radius_spread, p.slab_factor
    );
    let _ = writeln!(s, "axes");
    let vals = t.axis_values();
    let kinds = crate::sweep::AxisKind::ALL;
    for (kind, v) in kinds.iter().zip(&vals) {
        let txt: Vec<String> = v.iter().map(|x| format!("{x}")).collect();
        let _ = writeln!(
            s,
            "  {:<6} {:>3} × {:<26} {}",
            kind.to_string(),
            v.len(),
            kind.label(),
            txt.join(", ")
        );
    }
    let mut counts: Vec<(String, usize)> = Vec::new();
    for c in &t.cells {
        let name = validity_name(c.validity);
        match counts.iter_mut().find(|(n, _)| *n == name) {
            Some((_, k)) => *k += 1,
            None => counts.push((name, 1)),
        }
    }
    let _ = writeln!(
        s,
        "cells      {} ({})",
        t.cells.len(),
        counts
            .iter()
            .map(|(n, k)| format!("{k} {n}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    if counts.iter().any(|(n, _)| n == NO_RESULT) {
        let _ = writeln!(
            s,
            "           {NO_RESULT}: numerical, capacity, side-wall or setup failures (the \
             table's `NumericalFailure`; provenance.json names each cell's reason)"
        );
    }
    let [_, nm, _, _] = t.dims();
    for (l, g) in vals[3].iter().enumerate() {
        for (k, mu_r) in vals[2].iter().enumerate() {
            let _ = writeln!(
                s,
                "\nμ_r = {}, g = {} m/s²: θ (deg) ± spread, v (m/s); rows ω (rad/s), columns μ",
                mu_r, g
            );
            let _ = write!(s, "{:>9} |", "ω \\ μ");
            for mu in &vals[1] {
                let _ = write!(s, " {mu:>18}");
            }
            s.push('\n');
            for (i, omega) in vals[0].iter().enumerate() {
                let _ = write!(s, "{omega:>9} |");
                for j in 0..nm {
                    let _ = write!(s, " {:>18}", cell_text(t.cell([i, j, k, l])));
                }
                s.push('\n');
            }
        }
    }
    s
}

/// `inspect`'s name of [`Validity::NumericalFailure`]: the simulation gave no answer
/// (numerical failure, capacity, side wall or a run not prepared).
pub const NO_RESULT: &str = "no result";

/// Lower-case name of a validity.
pub fn validity_name(v: Validity) -> String {
    match v {
        Validity::Hop => "hop",
        Validity::Mixed => "mixed",
        Validity::Stuck => "stuck",
        Validity::Timeout => "timeout",
        Validity::NumericalFailure => NO_RESULT,
        Validity::NotComputed => "not computed",
    }
    .to_string()
}

fn cell_text(c: &Cell) -> String {
    let v = format!(
        "{:.1}±{:.1} {:.3}",
        c.theta_deg, c.theta_spread_deg, c.speed_m_s
    );
    match c.validity {
        Validity::Hop => v,
        Validity::Mixed => format!("({v})"),
        other => format!("[{}]", validity_name(other)),
    }
}
