//! Hop scenarios on the host: bed presets, the host world type, and the on-disk cache of
//! settled beds shared by `simulate` and `build-table`.

use crate::sweep::BedPreset;
use anyhow::{Context, anyhow};
use hop_core::Material;
use hop_core::World;
use hop_core::bed::{self, BedParams, BedReport};
use hop_core::contact::tangential::TangentialModel;
use hop_core::hop::{
    HopParams, HopReport, HopSample, ReleaseRule, RigidGround, run_hop_with, run_rigid_hop,
};
use hop_core::material::LawChoice;
use hop_core::range::Range;
use hop_core::rover::{ClumpLayout, RoverParams, RoverShape};
use hop_core::world::TimeStep;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// The host's world: room for the study's 16 081-sphere bed (f64 reference precision).
pub type HostWorld = World<f64, HOST_SPHERES, HOST_POOL_PER_SPHERE, HOST_CELLS>;
/// Spheres the host's world holds.
pub const HOST_SPHERES: usize = 16384;
/// Grid cells the host's world holds.
pub const HOST_CELLS: usize = 65536;
/// Contact pool entries per sphere of the host's worlds.
pub const HOST_POOL_PER_SPHERE: usize = 8;

/// A zeroed host world on the heap (never built on the stack: it is ≈5 MB).
pub fn new_world() -> Box<HostWorld> {
    bytemuck::zeroed_box()
}

/// Scenario gravity the cached beds are relaxed under; each run then switches to its own
/// g before placing the rover (beds are shared across g, DESIGN §2.4).
pub const BED_GRAVITY: f64 = 1.0e-4;

/// Bed parameters of `preset` for sand of friction `mu`, rolling friction `mu_r`
/// ([`BedPreset::params`]).
pub fn bed_params(preset: BedPreset, mu: f64, mu_r: f64, seed: u64) -> BedParams {
    preset.params(mu, mu_r, seed)
}

/// The hop parameters of the study at (μ, μ_r, ω): the rover's skin is the sand's material.
pub fn hop_params(mu: f64, mu_r: f64, omega: f64) -> HopParams {
    HopParams::study(RoverParams::study(Material::sand(mu, mu_r)), omega)
}

/// One run's choices, from which its bed and hop are built once ([`Self::build`]): μ and
/// μ_r reach the sand, the walls and the rover's skin from here only.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunSetup {
    /// The bed.
    pub bed: BedPreset,
    /// Sand friction μ.
    pub mu: f64,
    /// Rolling friction μ_r.
    pub mu_r: f64,
    /// Torquer speed ω (rad/s).
    pub omega: f64,
    /// The bed's seed.
    pub seed: u64,
    /// Contact law choices of every contact.
    pub law: LawChoice,
    /// The rover's contact surface.
    pub rover: RoverShape,
    /// The release rule.
    pub release: ReleaseRule,
    /// The hop's own time step (a fraction of the Rayleigh time; `None`: the bed's).
    pub hop_time_step: Option<f64>,
}

impl RunSetup {
    /// The study's run at (μ, μ_r, ω) on `bed` with `seed`: the seed's law, the smooth
    /// rover, the `horizon` rule, the bed's time step.
    pub fn study(bed: BedPreset, mu: f64, mu_r: f64, omega: f64, seed: u64) -> Self {
        RunSetup {
            bed,
            mu,
            mu_r,
            omega,
            seed,
            law: LawChoice::SEED,
            rover: RoverShape::Smooth,
            release: ReleaseRule::Horizon,
            hop_time_step: None,
        }
    }

    /// The bed and the hop.
    ///
    /// # Errors
    /// A rover shape the bed's sphere size refuses.
    pub fn build(&self) -> anyhow::Result<(BedParams, HopParams)> {
        let mut bed = bed_params(self.bed, self.mu, self.mu_r, self.seed);
        let mut hop = hop_params(self.mu, self.mu_r, self.omega);
        apply_law(&mut bed, &mut hop, self.law);
        apply_rover(&mut hop, self.rover, bed.mean_radius)?;
        hop.release = self.release;
        hop.time_step = self.hop_time_step.map(TimeStep::RayleighFraction);
        Ok((bed, hop))
    }
}

/// Parse a release rule: `horizon` (the study's) or `flight` (DESIGN §2.5).
pub fn parse_release(text: &str) -> anyhow::Result<ReleaseRule> {
    match text.trim() {
        "horizon" => Ok(ReleaseRule::Horizon),
        "flight" => Ok(ReleaseRule::Flight),
        _ => Err(anyhow!(
            "unknown release rule `{text}` (known: horizon, flight)"
        )),
    }
}

/// Parse a rover shape: `smooth`, `clump` (the default sphere count, neighbours
/// touching) or `clump:N` (N spheres, a multiple of 4; DESIGN §2.1).
pub fn parse_rover(text: &str) -> anyhow::Result<RoverShape> {
    match text.trim() {
        "smooth" => Ok(RoverShape::Smooth),
        "clump" => Ok(RoverShape::Clump { spheres: None }),
        t => match t.strip_prefix("clump:") {
            Some(n) => {
                let n: u32 = n.trim().parse().map_err(|_| {
                    anyhow!("rover `{text}`: the sphere count of `clump:N` must be a whole number")
                })?;
                Ok(RoverShape::Clump { spheres: Some(n) })
            }
            None => Err(anyhow!(
                "unknown rover `{text}` (known: smooth, clump, clump:N)"
            )),
        },
    }
}

/// The name [`parse_rover`] reads back: `smooth`, `clump`, `clump:N`.
pub fn rover_name(shape: &RoverShape) -> String {
    match shape {
        RoverShape::Smooth => "smooth".into(),
        RoverShape::Clump { spheres: None } => "clump".into(),
        RoverShape::Clump { spheres: Some(n) } => format!("clump:{n}"),
    }
}

/// Give the rover the contact surface `shape` for sand of mean radius `mean_radius`: a
/// clump's default sphere count is resolved to its number (so the run records it), and a
/// count the layout refuses is an error here, before any bed is built.
pub fn apply_rover(hop: &mut HopParams, shape: RoverShape, mean_radius: f64) -> anyhow::Result<()> {
    hop.rover.shape = shape;
    if let Some(layout) = ClumpLayout::new(&hop.rover, mean_radius).map_err(|e| {
        anyhow!(
            "invalid rover `{}` for spheres of radius {mean_radius} m: {e}",
            rover_name(&shape)
        )
    })? {
        hop.rover.shape = RoverShape::Clump {
            spheres: Some(layout.count),
        };
    }
    Ok(())
}

/// Check a sand scenario before any work, as the engine would refuse it minutes later:
/// the bed's parameters, its fit in the host's world (spheres, grid cells of one
/// largest diameter over the domain), the hop's parameters, the rover's swept circle
/// within the bed's width (core's `World::place_rover` rule), and then every quantity
/// against its physical range in core (`hop_core::hop::check_scenario`: materials,
/// radii, bed depth, gravity `g`, rover, torquer, run limits and step counts).
/// `simulate` and every cell of `build-table` (and its `--dry-run`) call it.
///
/// # Errors
/// The first refusal, naming the quantity and its limit or range.
pub fn check_sand_scenario(bed: &BedParams, hop: &HopParams, g: f64) -> anyhow::Result<()> {
    let cfg = bed
        .world_config()
        .map_err(|e| anyhow!("invalid bed: {e}"))?;
    if bed.count as usize > HOST_SPHERES {
        anyhow::bail!(
            "invalid bed: {} spheres, more than the {HOST_SPHERES} the host's world holds",
            bed.count
        );
    }
    let cell = 2.0 * cfg.largest_radius();
    let cells = (cfg.width / cell).floor().max(1.0) * (cfg.height / cell).floor().max(1.0);
    if cells.is_nan() || cells > HOST_CELLS as f64 {
        anyhow::bail!(
            "invalid bed: its {} m × {:.3} m domain needs {cells:.0} grid cells of {cell:.2e} m, \
             more than the {HOST_CELLS} the host's world holds",
            cfg.width,
            cfg.height
        );
    }
    hop.validate()
        .map_err(|e| anyhow!("invalid scenario: {e}"))?;
    if 2.0 * hop.rover.bound_radius() > bed.width {
        anyhow::bail!(
            "invalid scenario: the rover, turning, sweeps a circle {:.4} m across (side {} m), \
             wider than the bed ({} m)",
            2.0 * hop.rover.bound_radius(),
            hop.rover.side,
            bed.width
        );
    }
    bed.check_ranges()
        .map_err(|e| anyhow!("invalid bed: {e}"))?;
    hop_core::hop::check_scenario(bed, hop, g).map_err(|e| anyhow!("invalid scenario: {e}"))?;
    Ok(())
}

/// [`check_sand_scenario`] for the rigid-ground reference of `bed`'s sand at `g`
/// (`hop_core::hop::check_rigid_scenario`).
///
/// # Errors
/// The first refusal.
pub fn check_rigid_scenario(bed: &BedParams, hop: &HopParams, g: f64) -> anyhow::Result<()> {
    hop_core::hop::check_rigid_scenario(&rigid_ground(bed, g), hop)
        .map_err(|e| anyhow!("invalid scenario: {e}"))
}

/// The rigid ground standing in for `bed`'s sand at gravity `g`.
pub fn rigid_ground(bed: &BedParams, g: f64) -> RigidGround {
    RigidGround {
        ground: Material::sand(bed.sand.friction, bed.sand.rolling_friction),
        gravity: g,
        mean_radius: bed.mean_radius,
    }
}

/// Check every cell of a sweep before its first run (and for `--dry-run`): each cell's bed
/// and hop as [`check_sand_scenario`] refuses them, at each of the sweep's gravities.
///
/// # Errors
/// The first cell refused, named by its bed, μ, μ_r and ω.
pub fn check_sweep(params: &crate::sweep::SweepParams) -> anyhow::Result<()> {
    for &mu in &params.mu.values {
        for &mu_r in &params.mu_r.values {
            for &omega in &params.omega.values {
                let (bed, hop) = RunSetup {
                    law: params.law,
                    rover: params.rover,
                    release: params.release,
                    hop_time_step: params.hop_time_step,
                    ..RunSetup::study(params.bed, mu, mu_r, omega, params.seed_base)
                }
                .build()?;
                for &g in &params.g.values {
                    check_sand_scenario(&bed, &hop, g).map_err(|e| {
                        anyhow!(
                            "bed {} at mu {mu}, mu_r {mu_r}, omega {omega}, g {g}: {e:#}",
                            params.bed
                        )
                    })?;
                }
            }
        }
    }
    Ok(())
}

/// Check a value given on the command line or in a file against its physical range in
/// core, naming where it came from: `--mu: sand friction μ must lie in [0.01, 2], got 0`.
///
/// # Errors
/// The value is outside the range.
pub fn check_range(from: &str, range: &'static Range, v: f64) -> anyhow::Result<f64> {
    range.check(v).map_err(|e| anyhow!("{from}: {e}"))
}

/// [`check_range`] for a torquer speed ω, whose sign is the direction: its magnitude is
/// checked against `hop_core::rover::TORQUER_SPEED`.
///
/// # Errors
/// |ω| outside the range.
pub fn check_omega(from: &str, omega: f64) -> anyhow::Result<f64> {
    hop_core::rover::TorquerParams::study(omega)
        .check_ranges()
        .map_err(|e| anyhow!("{from}: {e}"))?;
    Ok(omega)
}

/// Give the sand, the walls and the rover's skin the contact law's choices `law` (the
/// tangential spring's form, the rolling damping): every contact of the scenario uses it.
pub fn apply_law(bed: &mut BedParams, hop: &mut HopParams, law: LawChoice) {
    bed.sand = bed.sand.with_law(law);
    bed.wall = bed.wall.with_law(law);
    hop.rover.material = hop.rover.material.with_law(law);
}

/// Parse a tangential spring's name (`history`, `rescale`, `force`, `rescale_force`).
pub fn parse_tangential(name: &str) -> anyhow::Result<TangentialModel> {
    TangentialModel::from_name(name).ok_or_else(|| {
        let known: Vec<&str> = TangentialModel::ALL.iter().map(|m| m.name()).collect();
        anyhow!(
            "unknown tangential spring `{name}` (known: {})",
            known.join(", ")
        )
    })
}

/// The contact law's choices from an optional spring name and rolling damping ratio
/// (missing ones are the seed's), checked; `damping_from` names where the ratio came from
/// in a refusal.
pub fn law_choice(
    tangential: Option<&str>,
    rolling_damping: Option<f64>,
    damping_from: &str,
) -> anyhow::Result<LawChoice> {
    let law = LawChoice {
        tangential: tangential
            .map(parse_tangential)
            .transpose()?
            .unwrap_or_default(),
        rolling_damping: rolling_damping.unwrap_or(0.0),
    };
    check_range(
        damping_from,
        &hop_core::material::ROLLING_DAMPING,
        law.rolling_damping,
    )?;
    Ok(law)
}

/// Version tag of the engine, part of every cache key and output.
pub fn engine_version() -> String {
    format!(
        "hop-core {} f64 bed-v{}",
        env!("CARGO_PKG_VERSION"),
        bed::BED_FORMAT_VERSION
    )
}

/// FNV-1a of a string (stable across runs and machines, unlike `std::hash`).
pub fn stable_hash(s: &str) -> u64 {
    let mut d = hop_core::math::Digest::default();
    for b in s.as_bytes() {
        d.push(*b as u64);
    }
    d.0
}

/// Settled beds on disk, keyed by the hash of their parameters and the engine version.
#[derive(Debug)]
pub struct BedCache {
    dir: PathBuf,
    locks: Mutex<HashMap<u64, Arc<Mutex<()>>>>,
}

/// Checks a bed cache folder before any bed is built: it must be a folder, or not exist
/// yet under a folder (it is created when the first bed is saved).
pub fn check_cache_dir(dir: &Path) -> anyhow::Result<()> {
    for p in dir.ancestors().filter(|p| !p.as_os_str().is_empty()) {
        match std::fs::metadata(p) {
            Ok(m) if m.is_dir() => return Ok(()),
            Ok(_) if p == dir => anyhow::bail!(
                "--bed-cache {} is a file, not a folder (it holds the settled beds)",
                dir.display()
            ),
            Ok(_) => anyhow::bail!(
                "--bed-cache {}: {} is a file, not a folder",
                dir.display(),
                p.display()
            ),
            // Missing, or under a file (`NotADirectory`): look further up.
            Err(e)
                if e.kind() == std::io::ErrorKind::NotFound
                    || e.kind() == std::io::ErrorKind::NotADirectory =>
            {
                continue;
            }
            Err(e) => {
                return Err(e).with_context(|| format!("--bed-cache {}", dir.display()));
            }
        }
    }
    Ok(())
}

impl BedCache {
    /// A cache in `dir` (created on first use).
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        BedCache {
            dir: dir.into(),
            locks: Mutex::new(HashMap::new()),
        }
    }

    /// The default cache folder: `$HOPDEM_CACHE`, else `.hopdem-cache/beds` in the
    /// working directory.
    pub fn default_dir() -> PathBuf {
        std::env::var_os("HOPDEM_CACHE")
            .map(PathBuf::from)
            .unwrap_or_else(|| PathBuf::from(".hopdem-cache/beds"))
    }

    /// Folder of the cache.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn key(params: &BedParams) -> anyhow::Result<(u64, String)> {
        let json = serde_json::to_string(params)?;
        Ok((stable_hash(&format!("{}|{json}", engine_version())), json))
    }

    /// A world holding the settled bed for `params`: loaded from the cache, or built (with
    /// `progress(simulated_time)`) and stored. Concurrent callers for one bed wait for a
    /// single build.
    pub fn get(
        &self,
        params: &BedParams,
        progress: &mut dyn FnMut(f64),
    ) -> anyhow::Result<(Box<HostWorld>, Option<BedReport>)> {
        let (key, json) = Self::key(params)?;
        let lock = {
            let mut map = self
                .locks
                .lock()
                .map_err(|_| anyhow!("bed cache lock poisoned"))?;
            map.entry(key).or_default().clone()
        };
        let _guard = lock
            .lock()
            .map_err(|_| anyhow!("bed cache lock poisoned"))?;
        let file = self.dir.join(format!("bed-{key:016x}.bin"));
        let mut world = new_world();
        if let Ok(bytes) = std::fs::read(&file) {
            match bed::load(&mut *world, &bytes) {
                Ok(_) => return Ok((world, None)),
                Err(e) => eprintln!(
                    "warning: cached bed {} unreadable ({e}); rebuilding",
                    file.display()
                ),
            }
        }
        let report = bed::build_bed_with_progress(&mut *world, params, &mut |t, _| progress(t))
            .map_err(|e| anyhow!("preparing the bed: {e}"))?;
        let cfg = params.world_config().map_err(|e| anyhow!("{e}"))?;
        let mut buf = vec![0u8; 1024 + world.grains().len() * 400];
        let n = bed::save(&*world, &cfg, &mut buf).map_err(|e| anyhow!("saving the bed: {e}"))?;
        std::fs::create_dir_all(&self.dir)
            .with_context(|| format!("creating {}", self.dir.display()))?;
        crate::outfile::write_file(&file, buf.get(..n).unwrap_or(&[]))?;
        let meta = serde_json::json!({ "engine": engine_version(), "params": serde_json::from_str::<serde_json::Value>(&json)?, "report": report });
        crate::outfile::write_file(
            &file.with_extension("json"),
            serde_json::to_string_pretty(&meta)?.as_bytes(),
        )?;
        Ok((world, Some(report)))
    }
}

/// Where a hop is run.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, clap::ValueEnum,
)]
#[serde(rename_all = "snake_case")]
pub enum Ground {
    /// A settled DEM bed.
    Sand,
    /// The rigid-ground reference (DESIGN §2.6).
    Rigid,
}

/// Run one hop at (μ, μ_r, ω, g) on a cached bed or on rigid ground, its force
/// evaluation on `threads` threads ([`crate::threads`]; the same hop, bit for bit, for
/// any number).
#[allow(clippy::too_many_arguments)]
pub fn simulate_hop(
    cache: &BedCache,
    ground: Ground,
    bed: &BedParams,
    hop: &HopParams,
    g: f64,
    threads: usize,
    bed_progress: &mut dyn FnMut(f64),
    observe: &mut dyn FnMut(&HopSample, &HostWorld),
) -> anyhow::Result<(HopReport, Option<BedReport>, Box<HostWorld>)> {
    match ground {
        Ground::Sand => {
            let (mut world, report) = cache.get(bed, bed_progress)?;
            world.set_gravity(g).map_err(|e| anyhow!("{e}"))?;
            // Count the contact pool entries the hop needs from the bed as it is now, not those
            // its settling needed (a firmware loads the settled bed).
            world.reset_contact_peaks();
            let mut stepper = crate::threads::Threaded::new(threads)?;
            let r = run_hop_with(&mut *world, hop, bed.mean_radius, observe, &mut stepper)
                .map_err(|e| anyhow!("{e}"))?;
            Ok((r, report, world))
        }
        Ground::Rigid => {
            let mut world = new_world();
            let rg = rigid_ground(bed, g);
            let r = run_rigid_hop(&mut *world, &rg, hop, observe).map_err(|e| anyhow!("{e}"))?;
            Ok((r, None, world))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every sweep preset, on every bed preset and the patch study's default candidates,
    /// lies inside core's physical ranges (DESIGN §2.8), as does simulate's default.
    #[test]
    fn every_preset_lies_inside_the_physical_ranges() {
        use crate::sweep::params::Preset;
        let mut beds = vec![
            BedPreset::Patch,
            BedPreset::Paper,
            BedPreset::Onboard,
            BedPreset::Graded,
        ];
        for name in crate::study::plan::DEFAULT_CANDIDATES {
            beds.push(name.parse().unwrap());
        }
        for preset in [Preset::Quick, Preset::Paper] {
            for &bed in &beds {
                let mut p = preset.params();
                p.bed = bed;
                check_sweep(&p).unwrap_or_else(|e| panic!("{preset} on {bed}: {e:#}"));
            }
            check_sweep(&preset.params()).unwrap();
        }
        let bed = bed_params(BedPreset::Patch, 0.5, 0.2, 0);
        let hop = hop_params(0.5, 0.2, 1000.0);
        check_sand_scenario(&bed, &hop, 1.0e-4).unwrap();
        check_rigid_scenario(&bed, &hop, 1.0e-4).unwrap();
    }

    /// A host world is megabytes; configuring it must work in place, with no temporary
    /// copy of a part of it on the stack: sweep workers run on threads whose stack is
    /// smaller than the world. (On 2026-12-13 `configure` built a fresh contact store and
    /// moved it in; the release binary overflowed its rayon workers' stacks, though this
    /// test's build elided the copy and passed. `ContactStore::clear` now empties it in
    /// place; this test guards builds that do not elide.)
    #[test]
    fn a_host_world_is_configured_and_built_on_a_small_stack() {
        let worker = std::thread::Builder::new()
            .stack_size(256 * 1024)
            .spawn(|| {
                let p = bed_params(BedPreset::Onboard, 0.5, 0.2, 0);
                let mut w = new_world();
                w.configure(&p.world_config().unwrap()).unwrap();
                bed::place_lattice(&mut *w, &p).unwrap();
                w.configure(&p.world_config().unwrap()).unwrap();
                (w.grains().len(), w.contact_count())
            })
            .unwrap();
        assert_eq!(worker.join().unwrap(), (0, 0));
    }
}
