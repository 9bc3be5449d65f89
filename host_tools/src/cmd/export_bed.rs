//! `host-tools export-bed`: a settled bed as a LAMMPS `read_data` file (atom style sphere,
//! 2-D) and a CSV, so the same spheres can be run in LAMMPS or LIGGGHTS (BENCHMARKS.md,
//! "Against LAMMPS").

use crate::scenario::engine_version;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `export-bed`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The bed to export.
    #[command(flatten)]
    pub settled: super::SettledBed,
    /// The LAMMPS data file to write; the CSV goes beside it with the extension `.csv`.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `export-bed`: builds (or loads) the bed and writes both files.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    let (world, _) = a.settled.world()?;
    let b = &a.settled;
    let g = world.grains();
    let about = format!(
        "hopdem export-bed: bed {} mu {} mu_r {} seed {} ({}, git {}); SI units",
        b.bed,
        b.mu,
        b.mu_r,
        b.seed,
        engine_version(),
        env!("HOPDEM_GIT_DESCRIBE")
    );
    let active: Vec<usize> = (0..g.len()).filter(|&i| g.active[i]).collect();
    let types = if g
        .species
        .iter()
        .take(g.len())
        .any(|s| *s != hop_core::world::Species::Fine)
    {
        2
    } else {
        1
    };
    let mut data = String::new();
    let mut csv =
        format!("# {about}\nid,species,radius_m,density_kg_m3,x_m,y_m,vx_m_s,vy_m_s,omega_rad_s\n");
    // A read_data file: the first line is a comment; types are species + 1.
    writeln!(data, "{about}\n")?;
    writeln!(data, "{} atoms", active.len())?;
    writeln!(data, "{types} atom types\n")?;
    writeln!(data, "0 {:e} xlo xhi", world.width())?;
    writeln!(data, "0 {:e} ylo yhi", world.height())?;
    writeln!(data, "-0.005 0.005 zlo zhi\n")?;
    writeln!(data, "Atoms # sphere\n")?;
    for (id, &i) in active.iter().enumerate() {
        let (p, r, s) = (g.pos[i], g.radius[i], g.species[i]);
        let rho = g.density[s.index()];
        writeln!(
            data,
            "{} {} {:e} {:e} {:e} {:e} 0",
            id + 1,
            s.index() + 1,
            2.0 * r,
            rho,
            p.x,
            p.y
        )?;
        let (v, w) = (g.vel[i], g.omega[i]);
        writeln!(
            csv,
            "{},{},{r:e},{rho:e},{:e},{:e},{:e},{:e},{w:e}",
            id + 1,
            s.index(),
            p.x,
            p.y,
            v.x,
            v.y
        )?;
    }
    writeln!(data, "\nVelocities\n")?;
    for (id, &i) in active.iter().enumerate() {
        let (v, w) = (g.vel[i], g.omega[i]);
        writeln!(data, "{} {:e} {:e} 0 0 0 {:e}", id + 1, v.x, v.y, w)?;
    }
    crate::outfile::write_file(&a.out, data.as_bytes())?;
    let csv_path = a.out.with_extension("csv");
    crate::outfile::write_file(&csv_path, csv.as_bytes())?;
    println!(
        "wrote {} ({} spheres, {} atom type(s), box {:.4} × {:.4} m) and {}",
        a.out.display(),
        active.len(),
        types,
        world.width(),
        world.height(),
        csv_path.display()
    );
    Ok(ExitCode::SUCCESS)
}
