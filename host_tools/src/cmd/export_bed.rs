//! `host-tools export-bed`: a settled bed as a LAMMPS `read_data` file (atom style sphere,
//! 2-D) and a CSV, so the same spheres can be run in LAMMPS or LIGGGHTS (BENCHMARKS.md,
//! "Against LAMMPS").

use crate::scenario::{BedCache, bed_params, engine_version};
use crate::sweep::BedPreset;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `export-bed`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Bed: a preset (`patch`, `paper`, `onboard`, `graded`) or a custom `spheres=N,width=M,…` (host_tools/README.md).
    #[arg(long, default_value = "paper")]
    pub bed: BedPreset,
    /// Sand friction μ of the bed.
    #[arg(long, default_value_t = 0.5)]
    pub mu: f64,
    /// Rolling friction μ_r of the bed.
    #[arg(long = "mu-r", default_value_t = 0.2)]
    pub mu_r: f64,
    /// Bed seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The LAMMPS data file to write; the CSV goes beside it with the extension `.csv`.
    #[arg(long)]
    pub out: PathBuf,
    /// Folder for cached settled beds [default: $HOPDEM_CACHE or .hopdem-cache/beds].
    #[arg(long)]
    pub bed_cache: Option<PathBuf>,
}

/// Runs `export-bed`: builds (or loads) the bed and writes both files.
pub fn run(a: Args) -> anyhow::Result<ExitCode> {
    if let Some(dir) = &a.bed_cache {
        crate::scenario::check_cache_dir(dir)?;
    }
    let cache = BedCache::new(a.bed_cache.clone().unwrap_or_else(BedCache::default_dir));
    let params = bed_params(a.bed, a.mu, a.mu_r, a.seed);
    let (world, _) = cache.get(&params, &mut |_| {})?;
    let g = world.grains();
    let about = format!(
        "hopdem export-bed: bed {} mu {} mu_r {} seed {} ({}, git {}); SI units",
        a.bed,
        a.mu,
        a.mu_r,
        a.seed,
        engine_version(),
        env!("HOPDEM_GIT_DESCRIBE")
    );
    let active: Vec<usize> = (0..g.len()).filter(|&i| g.active[i]).collect();
    let types = if g.species.iter().take(g.len()).any(|s| *s != 0) {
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
        let rho = g.density[usize::from(s & 1)];
        writeln!(
            data,
            "{} {} {:e} {:e} {:e} {:e} 0",
            id + 1,
            s + 1,
            2.0 * r,
            rho,
            p.x,
            p.y
        )?;
        let (v, w) = (g.vel[i], g.omega[i]);
        writeln!(
            csv,
            "{},{s},{r:e},{rho:e},{:e},{:e},{:e},{:e},{w:e}",
            id + 1,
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
