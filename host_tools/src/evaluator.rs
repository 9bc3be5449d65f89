//! The real evaluator: one DEM hop via hop-core per run, on a settled bed per
//! (bed preset, μ, μ_r, seed) cached on disk and reused across ω and g.

use crate::scenario::{
    BedCache, Ground, RunSetup, bed_params, engine_version, hop_params, simulate_hop,
};
use crate::sweep::{
    Evaluator, FailKind, LaunchVelocity, NoHopReason, RunOutcome, RunSpec, SweepParams,
};
use hop_core::hop::{HopOutcome, NoHop, ReleaseRule};
use hop_core::material::LawChoice;
use hop_core::rover::RoverShape;
use std::path::PathBuf;

/// Where an evaluator may keep files.
#[derive(Clone, Debug)]
pub struct EvalContext {
    /// Folder for settled beds, shared by all runs of the sweep (`DIR/beds`).
    pub bed_cache_dir: PathBuf,
}

/// One DEM hop per run (f64, the host reference precision).
#[derive(Debug)]
pub struct DemEvaluator {
    cache: BedCache,
    /// Bed preset of the sweep (for the table's provenance).
    bed: crate::sweep::BedPreset,
    /// Contact law choices of every run.
    law: LawChoice,
    /// The rover's contact surface in every run.
    rover: RoverShape,
    /// The release rule of every run.
    release: ReleaseRule,
    /// The hops' time step as a fraction of the Rayleigh time (`None`: the bed's).
    hop_time_step: Option<f64>,
}

impl DemEvaluator {
    /// An evaluator caching beds in `dir`, for sweeps on the patch bed.
    pub fn new(dir: PathBuf) -> Self {
        Self::with_bed(dir, crate::sweep::BedPreset::Patch)
    }

    /// An evaluator caching beds in `dir`, for sweeps on `bed`.
    pub fn with_bed(dir: PathBuf, bed: crate::sweep::BedPreset) -> Self {
        DemEvaluator {
            cache: BedCache::new(dir),
            bed,
            law: LawChoice::SEED,
            rover: RoverShape::Smooth,
            release: ReleaseRule::Horizon,
            hop_time_step: None,
        }
    }

    /// This evaluator with the release rule `release` for every run.
    #[must_use]
    pub fn with_release(self, release: ReleaseRule) -> Self {
        DemEvaluator { release, ..self }
    }

    /// The same evaluator with the hops run at `fraction` of the Rayleigh time (`None`:
    /// the bed's time step).
    #[must_use]
    pub fn with_hop_time_step(self, fraction: Option<f64>) -> Self {
        DemEvaluator {
            hop_time_step: fraction,
            ..self
        }
    }

    /// This evaluator with the rover's contact surface `rover` for every run.
    #[must_use]
    pub fn with_rover(self, rover: RoverShape) -> Self {
        DemEvaluator { rover, ..self }
    }

    /// This evaluator with the contact law's choices `law` for every run.
    #[must_use]
    pub fn with_law(self, law: LawChoice) -> Self {
        DemEvaluator { law, ..self }
    }
}

impl Evaluator for DemEvaluator {
    fn evaluate(&self, spec: &RunSpec) -> RunOutcome {
        let setup = RunSetup {
            law: self.law,
            rover: self.rover,
            release: self.release,
            hop_time_step: self.hop_time_step,
            ..RunSetup::study(spec.bed, spec.mu, spec.mu_r, spec.omega_rad_s, spec.seed)
        };
        let (bed, hop) = match setup.build() {
            Ok(run) => run,
            Err(e) => return RunOutcome::failed(FailKind::Other, format!("{e:#}")),
        };
        match simulate_hop(
            &self.cache,
            Ground::Sand,
            &bed,
            &hop,
            spec.g_m_s2,
            1,
            &mut |_| {},
            &mut |_, _| {},
        ) {
            Err(e) => RunOutcome::failed(FailKind::Other, format!("{e:#}")),
            // The host world's contact pool is larger than the bed's target world's (K
            // entries per sphere of the bed): a hop that needed more than the target holds
            // would have stopped there with a capacity error.
            Ok((_, _, world)) if pool_overflow(world.contact_pool_peak(), spec.bed).is_some() => {
                RunOutcome::failed(
                    NoHopReason::Capacity,
                    pool_overflow(world.contact_pool_peak(), spec.bed).unwrap_or_default(),
                )
            }
            Ok((report, _, _)) => run_outcome(&report.outcome, hop.max_time),
        }
    }

    fn provenance(&self) -> crate::sweep::run::Provenance {
        let bed = bed_params(self.bed, 0.0, 0.0, 0);
        let hop = hop_params(0.0, 0.0, 1.0);
        let mut engine = heapless::String::new();
        for ch in engine_version().chars() {
            if engine.push(ch).is_err() {
                break;
            }
        }
        crate::sweep::run::Provenance {
            rover_side_m: hop.rover.side as f32,
            rover_mass_kg: hop.rover.mass as f32,
            corner_radius_m: hop.rover.corner_radius as f32,
            wheel_inertia_kg_m2: hop.torquer.wheel_inertia as f32,
            spin_up_s: hop.torquer.spin_up_time as f32,
            youngs_modulus_pa: bed.sand.young as f32,
            poisson_ratio: bed.sand.poisson as f32,
            density_kg_m3: bed.sand.density as f32,
            restitution: bed.sand.restitution as f32,
            mean_radius_m: bed.mean_radius as f32,
            radius_spread: bed.radius_spread as f32,
            bed_spheres: bed.count,
            bed_width_m: bed.width as f32,
            slab_factor: (2.0 * bed.mean_radius / hop.rover.side) as f32,
            seeds_per_cell: 0,
            engine_version: engine,
            scenario_hash: 0,
        }
    }

    fn describe(&self) -> serde_json::Value {
        // The scenario fixed for every run; μ, μ_r, ω, g and the seed come from the run.
        let bed = bed_params(self.bed, 0.0, 0.0, 0);
        let hop = hop_params(0.0, 0.0, 1.0);
        let mut d = serde_json::json!({
            "engine": engine_version(),
            "rover": { "side_m": hop.rover.side, "mass_kg": hop.rover.mass, "corner_radius_m": hop.rover.corner_radius, "skin": "sand material" },
            "torquer": { "wheel_inertia_kg_m2": hop.torquer.wheel_inertia, "spin_up_time_s": hop.torquer.spin_up_time },
            "hop": { "rest_time_s": hop.rest_time, "max_time_s": hop.max_time, "horizon_s": hop.horizon, "stuck_speed_m_s": hop.stuck_speed },
            "sand": { "young_pa": bed.sand.young, "poisson": bed.sand.poisson, "density_kg_m3": bed.sand.density, "restitution": bed.sand.restitution,
                      "mean_radius_m": bed.mean_radius, "radius_spread": bed.radius_spread, "damping": format!("{:?}", bed.damping) },
            "bed": { "name": self.bed.to_string(), "spheres": bed.count, "width_m": bed.width, "coarse_grain": self.bed.spec().coarse_grain,
                     "headroom_m": bed.headroom, "prep_gravity_m_s2": bed.prep_gravity, "relax_gravity_m_s2": bed.gravity,
                     "relax_time_s": bed.relax_time, "time_step": format!("{:?}", bed.time_step) },
            "slab_factor": 2.0 * bed.mean_radius / hop.rover.side,
        });
        // The `flight` release rule is named (the study's `horizon` is not, so its sweeps
        // keep their parameter hash).
        if let Some(f) = self.hop_time_step {
            d["hop"]["time_step_rayleigh_fraction"] = serde_json::json!(f);
        }
        if !self.release.is_horizon() {
            d["hop"]["release"] = serde_json::json!(self.release.name());
        }
        // A clumped rover is named (the smooth one is not, so its sweeps keep their
        // parameter hash).
        if !self.rover.is_smooth() {
            let mut h = hop;
            d["rover"]["shape"] = serde_json::json!(crate::scenario::rover_name(&self.rover));
            d["rover"]["clump_spheres"] =
                match crate::scenario::apply_rover(&mut h, self.rover, bed.mean_radius) {
                    Ok(()) => match h.rover.shape {
                        hop_core::rover::RoverShape::Clump { spheres } => {
                            serde_json::json!(spheres)
                        }
                        hop_core::rover::RoverShape::Smooth => serde_json::Value::Null,
                    },
                    Err(e) => serde_json::json!(format!("{e:#}")),
                };
        }
        // Only a law other than the seed's is named, so the seed law's sweeps keep their
        // parameter hash (journal.rs).
        if !self.law.is_seed() {
            d["contact_law"] = serde_json::json!({
                "tangential": self.law.tangential.name(),
                "rolling_damping": self.law.rolling_damping,
            });
        }
        d
    }
}

/// Builds the evaluator for a sweep.
pub fn make_evaluator(
    params: &SweepParams,
    ctx: &EvalContext,
) -> anyhow::Result<Box<dyn Evaluator>> {
    Ok(Box::new(
        DemEvaluator::with_bed(ctx.bed_cache_dir.clone(), params.bed)
            .with_law(params.law)
            .with_rover(params.rover)
            .with_release(params.release)
            .with_hop_time_step(params.hop_time_step),
    ))
}

/// The sweep's outcome of a hop: its launch velocity, or its [`NoHop`]'s reason
/// ([`NoHop::reason`]) with a line of detail (the engine's error for a failed step).
/// `max_time` is the hop's time limit, for a timeout's detail.
pub fn run_outcome(outcome: &HopOutcome, max_time: f64) -> RunOutcome {
    match outcome {
        HopOutcome::Hop(h) => RunOutcome::Hop(LaunchVelocity::from_velocity(h.vx, h.vy)),
        HopOutcome::NoHop(n) => RunOutcome::failed(
            n.reason(),
            match n {
                NoHop::Stuck => String::new(),
                NoHop::Timeout => format!("not released within {max_time} s"),
                NoHop::SideWall => {
                    "the rover struck a side wall before release (bed too narrow)".into()
                }
                NoHop::Numerical(e) => e.to_string(),
            },
        ),
    }
}

/// Entries of the contact pool of the target world that would hold `bed`: its `slots=`
/// per sphere of the bed.
pub fn target_pool(bed: crate::bed_preset::BedPreset) -> usize {
    bed.target().pool_per_sphere * bed.spec().spheres as usize
}

/// Why a hop whose contacts needed `pool_peak` pool entries (`World::contact_pool_peak`)
/// would have stopped on the target world of `bed`, if it would.
pub fn pool_overflow(pool_peak: usize, bed: crate::bed_preset::BedPreset) -> Option<String> {
    let holds = target_pool(bed);
    (pool_peak > holds).then(|| {
        format!(
            "the contacts needed {pool_peak} pool entries; the target world holds {holds} ({} \
             per sphere)",
            bed.target().pool_per_sphere
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bed_preset::BedPreset;

    #[test]
    fn a_hop_fails_when_its_contacts_outgrow_the_target_pool() {
        let bed: BedPreset = "spheres=200,width=0.15,coarse=3,slots=1".parse().unwrap();
        assert_eq!(target_pool(bed), 200);
        assert_eq!(pool_overflow(200, bed), None);
        assert_eq!(
            pool_overflow(201, bed).as_deref(),
            Some("the contacts needed 201 pool entries; the target world holds 200 (1 per sphere)")
        );
        // The graded preset's world: 2 entries for each of its 2 630 spheres.
        assert_eq!(target_pool(BedPreset::Graded), 5260);
    }
}
