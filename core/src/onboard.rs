//! Onboard use of hop-core by rover flight software (issue 5, items 2–4): the reduced
//! DEM patch preset, the traits an integrator implements for the torquer and the hop
//! observation, and [`HopCycle`], the plan → command → observe → learn → plan loop.
//!
//! # In flight software
//!
//! The integrator implements [`Torquer`] (spin the wheel up to ω and return when the hop
//! is made) and [`HopObserver`] (the launch angle and speed measured), and runs a
//! [`HopCycle`] on a table from `host-tools build-table`. In firmware the table and the
//! cycle live in statics (`Table::empty()` and `World::new()` are `const fn`, all zero, so
//! they land in `.bss`; `tests/firmware/src/bin/rover_cycle.rs` is such a program, run
//! under QEMU by the tests). This example is compiled and run by the test command:
//!
//! ```
//! use hop_core::onboard::{CycleConfig, CycleError, HopCycle, HopObserver, ObservedHop, Torquer};
//! use hop_core::planner::{Direction, Limits, MuEstimate, Planner, RigidModel};
//! use hop_core::table::Table;
//!
//! // A table from `host-tools build-table` (here the firmware tests' fixture).
//! static TABLE_BYTES: &[u8] = include_bytes!("../../tests/firmware/fixtures/table.bin");
//!
//! /// The torquer driver and the hop measurement (IMU, camera). This stand-in reports a
//! /// hop at 41° from the vertical, 0.14 mm/s per rad/s.
//! struct Wheel {
//!     omega: f32,
//! }
//! impl Torquer for Wheel {
//!     type Error = ();
//!     fn command(&mut self, omega_rad_s: f32) -> Result<(), ()> {
//!         self.omega = omega_rad_s; // spin up, wait for the hop
//!         Ok(())
//!     }
//! }
//! impl HopObserver for Wheel {
//!     type Error = ();
//!     fn observe(&mut self) -> Result<ObservedHop, ()> {
//!         Ok(ObservedHop { theta_deg: 41.0, speed_m_s: 1.4e-4 * self.omega.abs() })
//!     }
//! }
//!
//! # fn main() -> Result<(), hop_core::planner::PlanError> {
//! let mut table = Table::<64>::empty(); // firmware: a static
//! // A corrupted or missing table is refused with a typed error; the planner then plans
//! // with the rigid-ground model alone.
//! let decoded = table.decode_into(TABLE_BYTES).map(|()| &table);
//! let rigid = RigidModel::from_rover(1.0, 0.05, 5e-5, 0.5)?; // mass, side, wheel I, spin-up
//! let limits = Limits::new(2000.0, 0.6, 0.9)?; // |ω| max, escape speed, fraction of it
//! let planner = Planner::from_decoded(decoded.as_ref().map(|t| *t), rigid, limits);
//! let config = CycleConfig { mu_r: Some(0.2), g_m_s2: 1e-4, theta_sigma_deg: 2.0, speed_sigma_m_s: 0.02 };
//! let mut cycle = HopCycle::<8>::new(planner, MuEstimate { mu: 0.3, sigma: 0.2 }, config)?;
//! let mut wheel = Wheel { omega: 0.0 };
//! for distance_m in [150.0, 150.0] {
//!     // plan → command the torquer → observe → learn μ
//!     match cycle.hop(distance_m, Direction::Positive, &mut wheel) {
//!         Ok(r) => assert!(r.plan.omega_rad_s > 0.0 && r.estimate.sigma <= r.estimate_before.sigma),
//!         Err(CycleError::Plan(e)) => return Err(e), // e.g. no hop reaches that far
//!         Err(_) => break,                            // the torquer or the observation failed
//!     }
//! }
//! # Ok(())
//! # }
//! ```
//!
//! # The reduced patch preset
//!
//! [`patch_bed`] is the patch the firmware's rover cycle runs (QEMU, Cortex-M4F):
//! **1 030 spheres of mean radius 2.5 × the study's 0.63 mm (1.575 mm, same material and
//! ±10 % spread) in a 0.16 m wide box** (3.2 rover widths), 23 lattice rows (8.5 cm of
//! lattice, ≈ 6.4 cm settled: the depth of the study's 16 081-sphere bed), 0.1 m of
//! headroom as on the host. It is the cheapest candidate of the patch study
//! (`host-tools patch-study`, docs/PATCH_STUDY.md) whose hops are valid in every cell of
//! the quick grid, and it does not agree with the full bed within 2° and 10 %: it is
//! unbiased in θ on average but hops ≈ 17 % too fast, and one bed differs from the next by
//! ≈ 3° and 21 %. Depth matters most (shallow patches over the rigid floor hop too fast),
//! and coarse grains scatter from bed to bed (a 5 cm rover rests on ≈ 15 of them).
//!
//! [`graded_patch_bed`] is the patch that agrees with the full bed in every cell of the
//! quick grid (at the edge of the tolerance) and fits the target: 17 rows of fine sand
//! poured level on a 3 × substrate in the full bed's 0.40 m box, at ≈ 25 × the
//! instructions per hop. The sizes of [`PatchWorld`] and [`GradedPatchWorld`] and the
//! instruction counts are in BENCHMARKS.md.

use crate::bed::{self, BedError, BedParams, Graded};
use crate::error::SetupError;
use crate::hop::{HopParams, HopReport, NoHop, run_hop};
use crate::planner::{
    Direction, GroundEstimator, HopObservation, HopPlan, HopRequest, MuEstimate, MuObservation,
    PlanError, Planner,
};
use crate::rover::RoverParams;
use crate::world::World;
use crate::{Material, Real};

/// Sphere-size coarse-graining factor of the patch (mean radius over the study's 0.63 mm).
pub const PATCH_COARSE_GRAIN: f64 = 2.5;
/// Spheres in the patch.
pub const PATCH_SPHERES: u32 = 1030;
/// Width of the patch box, m.
pub const PATCH_WIDTH_M: f64 = 0.16;
/// Space above the initial lattice before a sphere counts as ejecta, m (the host beds').
pub const PATCH_HEADROOM_M: f64 = 0.1;
/// Scenario gravity the patch is relaxed under (the table's), m/s².
pub const PATCH_GRAVITY_M_S2: f64 = 1.0e-4;
/// Sphere capacity of [`PatchWorld`].
pub const PATCH_CAPACITY: usize = PATCH_SPHERES as usize;
/// Cell capacity of [`PatchWorld`] (the patch domain uses 46 × 53 = 2 438).
pub const PATCH_CELLS: usize = 2440;

/// Contact pool entries per sphere of [`PatchWorld`] (its pool holds 2 × 1 030 contacts):
/// the patch's hops hold ≈ 1 contact per sphere at most (985 pool entries in use at ω 1000,
/// μ 0.5, seed 0; docs/NOTES.md "Memory"). More would stop a hop with
/// `Capacity::Contacts`; the host fails such a hop as the target would.
pub const PATCH_POOL_PER_SPHERE: usize = 2;

/// The world type of the onboard patch, in the target's precision, without a mass table
/// (its spheres' masses are computed where they are used: [`World`]'s `M` is 0).
pub type PatchWorld = World<f32, PATCH_CAPACITY, PATCH_POOL_PER_SPHERE, PATCH_CELLS, 0>;

/// The reduced patch preset (see the module doc) for sand of friction `mu`, rolling
/// friction `mu_r`, lattice seed `seed`.
///
/// # Examples
/// ```
/// let p = hop_core::onboard::patch_bed(0.5, 0.2, 1);
/// assert_eq!(p.count, 1030);
/// assert!((p.mean_radius - 2.5 * 6.3e-4).abs() < 1e-12);
/// ```
pub fn patch_bed(mu: f64, mu_r: f64, seed: u64) -> BedParams {
    let mut p = BedParams::new(PATCH_SPHERES, PATCH_WIDTH_M, mu, mu_r, seed)
        .with_coarse_grain(PATCH_COARSE_GRAIN);
    p.headroom = PATCH_HEADROOM_M;
    p.gravity = PATCH_GRAVITY_M_S2;
    p
}

/// Spheres in the graded patch ([`graded_patch_bed`]).
pub const GRADED_SPHERES: u32 = 2630;
/// Fine (study-sand) spheres in its surface layer.
pub const GRADED_SURFACE_SPHERES: u32 = 1220;
/// Radius factor of its substrate.
pub const GRADED_SUBSTRATE_GRAIN: f64 = 3.0;
/// Width of its box, m.
pub const GRADED_WIDTH_M: f64 = 0.40;
/// Width of its fine surface layer, m (centred).
pub const GRADED_SURFACE_WIDTH_M: f64 = 0.1;
/// The layout of the graded patch: [`GRADED_SURFACE_SPHERES`] fine spheres
/// [`GRADED_SURFACE_WIDTH_M`] wide, poured level, on a substrate [`GRADED_SUBSTRATE_GRAIN`]
/// times coarser.
pub const GRADED_LAYOUT: Graded = Graded::new(GRADED_SUBSTRATE_GRAIN, GRADED_SURFACE_SPHERES)
    .plateau(GRADED_SURFACE_WIDTH_M)
    .poured_level();
/// Contact pool entries per sphere of [`GradedPatchWorld`] (its pool holds 2 × 2 630
/// contacts): the graded hops hold ≈ 1 live contact per sphere at most (2 705 at ω 1000,
/// μ 0.5, seed 1; on the 4 × substrate predecessor 2 029 of 1 990 spheres), though one
/// sphere may hold 5 or 6 (docs/NOTES.md "Memory"). A hop that needs more stops with
/// `Capacity::Contacts`; the host fails it as the target would
/// (`World::contact_pool_peak`).
pub const GRADED_POOL_PER_SPHERE: usize = 2;

/// Static RAM a firmware world may take: 224 KiB of the target's 256 KiB, leaving 32 KiB
/// for the stack and the rest of the flight software. Both onboard worlds are checked
/// against it when this crate compiles.
pub const TARGET_WORLD_BUDGET: usize = 224 * 1024;

const _: () = assert!(core::mem::size_of::<PatchWorld>() <= TARGET_WORLD_BUDGET);
const _: () = assert!(core::mem::size_of::<GradedPatchWorld>() <= TARGET_WORLD_BUDGET);
/// Cell capacity of [`GradedPatchWorld`] (the grid of its domain, 4 320 cells).
pub const GRADED_CELLS: usize = 4320;
/// The world type of the graded patch, in the target's precision, without a mass table
/// (it would cost 12 B per sphere, 31 KB, that the budget has no room for).
pub type GradedPatchWorld =
    World<f32, { GRADED_SPHERES as usize }, GRADED_POOL_PER_SPHERE, GRADED_CELLS, 0>;

/// The graded patch, the patch of the study that agrees with the full bed and fits the
/// target (docs/PATCH_STUDY.md, "Eight seeds of a 3 × substrate"): **1 220 spheres of the
/// study's sand in a 0.10 m layer poured level ([`GRADED_LAYOUT`]), 17.4 rows
/// deep, onto 1 410 spheres 3 × larger of similarity-scaled sand (15 full rows of 94), in
/// the full bed's 0.40 m box**, 9.0 cm of lattice in all, headroom 0.1 m. It fits with
/// the contact pool of 2 entries per sphere. Its time step is the fine sand's (2.5 ×
/// shorter than [`patch_bed`]'s) and the rover stays in contact longer, so a hop costs
/// ≈ 25 × [`patch_bed`]'s instructions (sizes and counts: BENCHMARKS.md). Its bed is
/// settled in f64 and rounded into the f32 world ([`bed::load_converted`]): settled in
/// f32 a graded bed can stay above the settle threshold. The firmware's rover cycle runs
/// [`patch_bed`]; `tests/tests/qemu_onboard/graded.rs` runs a segment of a graded hop on
/// target, bit-identical with the host.
///
/// # Examples
/// ```
/// let p = hop_core::onboard::graded_patch_bed(0.5, 0.2, 1);
/// assert_eq!((p.count, p.layout.surface_count(), p.layout.substrate_grain()), (2630, 1220, 3.0));
/// assert!(p.layout.is_level());
/// ```
pub fn graded_patch_bed(mu: f64, mu_r: f64, seed: u64) -> BedParams {
    let mut p = BedParams::new(GRADED_SPHERES, GRADED_WIDTH_M, mu, mu_r, seed)
        .with_layout(GRADED_LAYOUT.into());
    p.headroom = PATCH_HEADROOM_M;
    p.gravity = PATCH_GRAVITY_M_S2;
    p.relax_time = p.default_relax_time();
    p
}

/// The study's hop (rover, torquer, timings) at ω on sand `sand` (the rover's skin is the
/// sand's material, as in the host's tables).
pub fn patch_hop(sand: Material, omega_rad_s: f64) -> HopParams {
    HopParams::study(RoverParams::study(sand), omega_rad_s)
}

/// Why a patch hop prediction gave no launch state.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum PatchError {
    /// The saved bed did not load.
    Bed(BedError),
    /// Invalid hop parameters or gravity.
    Setup(SetupError),
    /// The DEM ran but the rover did not hop.
    NoHop(NoHop),
    /// [`HopObserver::observe`] before any [`Torquer::command`].
    NotCommanded,
}

impl From<BedError> for PatchError {
    fn from(e: BedError) -> Self {
        PatchError::Bed(e)
    }
}
impl From<SetupError> for PatchError {
    fn from(e: SetupError) -> Self {
        PatchError::Setup(e)
    }
}

/// One reduced-patch hop prediction: load the settled bed `bed_bytes` (from
/// [`bed::save`]) into `world`, switch to gravity `g_m_s2`, place the rover and run the
/// study's hop at `omega_rad_s` on the bed's own sand ([`crate::hop::run_hop`]).
///
/// The mean sphere radius is taken from the loaded configuration (the midpoint of its
/// radius range, exact for the symmetric spread of [`BedParams`]).
///
/// # Errors
/// [`PatchError::Bed`] for bytes that are not a bed of this precision and capacity,
/// [`PatchError::Setup`] for invalid parameters.
pub fn predict_hop<R: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    world: &mut World<R, N, K, C, M>,
    bed_bytes: &[u8],
    omega_rad_s: f64,
    g_m_s2: f64,
) -> Result<HopReport, PatchError> {
    predict_hop_within(world, bed_bytes, omega_rad_s, g_m_s2, None)
}

/// [`predict_hop`], giving up (outcome `timeout`) `max_time_s` after the torquer starts
/// instead of the study's 2 s: a bounded segment of a hop, for tests and timing.
///
/// # Errors
/// As [`predict_hop`].
pub fn predict_hop_within<
    R: Real,
    const N: usize,
    const K: usize,
    const C: usize,
    const M: usize,
>(
    world: &mut World<R, N, K, C, M>,
    bed_bytes: &[u8],
    omega_rad_s: f64,
    g_m_s2: f64,
    max_time_s: Option<f64>,
) -> Result<HopReport, PatchError> {
    let cfg = bed::load(world, bed_bytes)?;
    world
        .set_gravity(crate::math::lit(g_m_s2))
        .map_err(SetupError::from)?;
    let (sand, _, _) = world.materials();
    let mut hop = patch_hop(sand, omega_rad_s);
    if let Some(t) = max_time_s {
        hop.max_time = t;
    }
    let mean_radius = 0.5 * (cfg.min_radius + cfg.max_radius);
    Ok(run_hop(world, &hop, mean_radius, &mut |_, _| {})?)
}

/// The rover's torquer, implemented by the integrator.
pub trait Torquer {
    /// Error of the hardware (or simulation) behind it.
    type Error;
    /// Spin the wheel up to `omega_rad_s` (signed: the sign is the hop direction) and
    /// return when the hop has been made.
    ///
    /// # Errors
    /// Whatever the torquer reports.
    fn command(&mut self, omega_rad_s: f32) -> Result<(), Self::Error>;
}

/// A measured hop: launch angle and speed (from the IMU, a camera, or the landing point).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ObservedHop {
    /// Hop angle from the vertical, degrees, positive toward +x.
    pub theta_deg: f32,
    /// Hop speed, m/s.
    pub speed_m_s: f32,
}

/// The observation of the last hop, implemented by the integrator.
pub trait HopObserver {
    /// Error of the measurement.
    type Error;
    /// The launch angle and speed of the hop just made.
    ///
    /// # Errors
    /// Whatever the measurement reports (no hop seen, …).
    fn observe(&mut self) -> Result<ObservedHop, Self::Error>;
}

/// Fixed settings of a [`HopCycle`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct CycleConfig {
    /// Rolling friction used in the table queries (`None` if the table does not sweep it).
    pub mu_r: Option<f32>,
    /// Local gravity, m/s².
    pub g_m_s2: f32,
    /// Standard deviation of an observed θ, degrees.
    pub theta_sigma_deg: f32,
    /// Standard deviation of an observed speed, m/s.
    pub speed_sigma_m_s: f32,
}

/// What one hop of the cycle did.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct CycleReport {
    /// The μ estimate the plan used.
    pub estimate_before: MuEstimate,
    /// The plan (its ω was commanded).
    pub plan: HopPlan,
    /// What was observed.
    pub observed: ObservedHop,
    /// The μ this hop implies.
    pub learned: MuObservation,
    /// The fused estimate after the hop.
    pub estimate: MuEstimate,
}

/// Failure of one hop of the cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum CycleError<T, O> {
    /// No plan (nothing was commanded).
    Plan(PlanError),
    /// The torquer failed.
    Torquer(T),
    /// The observation failed (the estimate is unchanged).
    Observer(O),
    /// The observation could not be turned into a μ (the estimate is unchanged).
    Learn(PlanError),
}

/// The hop cycle of a rover: plan with the current μ estimate → command the torquer →
/// observe the hop → update the estimate → (next call) plan again. Holds the planner (a
/// borrow of the table) and a [`GroundEstimator`] of the last `H` observations; no
/// allocation, so it can live in a `static`.
///
/// # Examples
/// ```
/// use hop_core::onboard::{CycleConfig, HopCycle, HopObserver, ObservedHop, Torquer};
/// use hop_core::planner::{Direction, FallbackReason, Limits, MuEstimate, Planner, RigidModel};
/// // A rover on rigid ground with μ = 0.6: θ = atan μ, v = c ω.
/// struct Rigid { c: f32, mu: f32, omega: f32 }
/// impl Torquer for Rigid {
///     type Error = ();
///     fn command(&mut self, w: f32) -> Result<(), ()> { self.omega = w; Ok(()) }
/// }
/// impl HopObserver for Rigid {
///     type Error = ();
///     fn observe(&mut self) -> Result<ObservedHop, ()> {
///         Ok(ObservedHop { theta_deg: libm::atanf(self.mu).to_degrees(), speed_m_s: self.c * self.omega.abs() })
///     }
/// }
/// let rigid = RigidModel::new(1.0e-3).unwrap();
/// let planner = Planner::rigid_only(rigid, Limits::new(2000.0, 1.0, 0.9).unwrap(), FallbackReason::NoTable);
/// let cfg = CycleConfig { mu_r: None, g_m_s2: 1e-4, theta_sigma_deg: 1.0, speed_sigma_m_s: 0.01 };
/// let mut cycle = HopCycle::<4>::new(planner, MuEstimate { mu: 0.3, sigma: 0.2 }, cfg).unwrap();
/// let mut rover = Rigid { c: 1.0e-3, mu: 0.6, omega: 0.0 };
/// for _ in 0..3 {
///     cycle.hop(100.0, Direction::Positive, &mut rover).unwrap();
/// }
/// assert!((cycle.estimate().mu - 0.6).abs() < 0.05);
/// ```
#[derive(Debug, Clone)]
pub struct HopCycle<'t, const H: usize> {
    planner: Planner<'t>,
    ground: GroundEstimator<H>,
    config: CycleConfig,
}

impl<'t, const H: usize> HopCycle<'t, H> {
    /// A cycle with a planner, a prior μ estimate and its settings.
    ///
    /// # Errors
    /// [`PlanError::InvalidInput`] for an invalid prior.
    pub fn new(
        planner: Planner<'t>,
        prior: MuEstimate,
        config: CycleConfig,
    ) -> Result<Self, PlanError> {
        Ok(HopCycle {
            planner,
            ground: GroundEstimator::new(prior)?,
            config,
        })
    }

    /// The planner.
    pub fn planner(&self) -> &Planner<'t> {
        &self.planner
    }

    /// The current μ estimate.
    pub fn estimate(&self) -> MuEstimate {
        self.ground.estimate()
    }

    /// The settings.
    pub fn config(&self) -> &CycleConfig {
        &self.config
    }

    /// The plan for a hop of `distance_m` toward `direction` with the current estimate.
    ///
    /// # Errors
    /// As [`Planner::plan`].
    pub fn plan(&self, distance_m: f32, direction: Direction) -> Result<HopPlan, PlanError> {
        self.planner.plan(&HopRequest {
            mu: self.estimate(),
            mu_r: self.config.mu_r,
            g_m_s2: self.config.g_m_s2,
            distance_m,
            direction,
        })
    }

    /// One hop: plan, command `rover`'s torquer with the planned ω, observe the hop,
    /// learn μ from it and update the estimate.
    ///
    /// # Errors
    /// [`CycleError`]; on any error the estimate is unchanged.
    pub fn hop<V: Torquer + HopObserver>(
        &mut self,
        distance_m: f32,
        direction: Direction,
        rover: &mut V,
    ) -> Result<CycleReport, CycleError<<V as Torquer>::Error, <V as HopObserver>::Error>> {
        let estimate_before = self.estimate();
        let plan = self.plan(distance_m, direction).map_err(CycleError::Plan)?;
        rover
            .command(plan.omega_rad_s)
            .map_err(CycleError::Torquer)?;
        let observed = rover.observe().map_err(CycleError::Observer)?;
        let learned = self
            .planner
            .observe(&HopObservation {
                omega_rad_s: plan.omega_rad_s,
                theta_deg: observed.theta_deg,
                speed_m_s: observed.speed_m_s,
                theta_sigma_deg: self.config.theta_sigma_deg,
                speed_sigma_m_s: self.config.speed_sigma_m_s,
                mu_r: self.config.mu_r,
                g_m_s2: self.config.g_m_s2,
            })
            .map_err(CycleError::Learn)?;
        let estimate = self.ground.update(&learned).map_err(CycleError::Learn)?;
        Ok(CycleReport {
            estimate_before,
            plan,
            observed,
            learned,
            estimate,
        })
    }
}

/// A [`Torquer`] and [`HopObserver`] backed by the reduced DEM patch: commanding ω runs
/// [`predict_hop`] on a saved bed (whose sand μ is the "true" ground, unknown to the
/// planner) and the observation is that hop's launch θ and v. For simulation and tests
/// of the flight software; on a rover the integrator implements the traits on hardware.
pub struct PatchRover<
    'w,
    'b,
    R: Real,
    const N: usize,
    const K: usize,
    const C: usize,
    const M: usize,
> {
    world: &'w mut World<R, N, K, C, M>,
    bed_bytes: &'b [u8],
    g_m_s2: f64,
    last: Option<HopReport>,
}

impl<'w, 'b, R: Real, const N: usize, const K: usize, const C: usize, const M: usize>
    PatchRover<'w, 'b, R, N, K, C, M>
{
    /// A patch rover on the saved bed `bed_bytes` under gravity `g_m_s2`, simulating in
    /// `world` (overwritten at every command).
    pub fn new(world: &'w mut World<R, N, K, C, M>, bed_bytes: &'b [u8], g_m_s2: f64) -> Self {
        PatchRover {
            world,
            bed_bytes,
            g_m_s2,
            last: None,
        }
    }

    /// The report of the last simulated hop.
    pub fn last(&self) -> Option<&HopReport> {
        self.last.as_ref()
    }

    /// The world after the last simulated hop.
    pub fn world(&self) -> &World<R, N, K, C, M> {
        self.world
    }
}

impl<R: Real, const N: usize, const K: usize, const C: usize, const M: usize> Torquer
    for PatchRover<'_, '_, R, N, K, C, M>
{
    type Error = PatchError;
    fn command(&mut self, omega_rad_s: f32) -> Result<(), PatchError> {
        self.last = None;
        let report = predict_hop(
            self.world,
            self.bed_bytes,
            f64::from(omega_rad_s),
            self.g_m_s2,
        )?;
        self.last = Some(report);
        Ok(())
    }
}

impl<R: Real, const N: usize, const K: usize, const C: usize, const M: usize> HopObserver
    for PatchRover<'_, '_, R, N, K, C, M>
{
    type Error = PatchError;
    fn observe(&mut self) -> Result<ObservedHop, PatchError> {
        let report = self.last.as_ref().ok_or(PatchError::NotCommanded)?;
        match report.outcome {
            crate::hop::HopOutcome::Hop(h) => Ok(ObservedHop {
                theta_deg: h.theta_deg as f32,
                speed_m_s: h.speed as f32,
            }),
            crate::hop::HopOutcome::NoHop(n) => Err(PatchError::NoHop(n)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_patch_preset_fits_its_world() {
        // The preset's domain and lattice fit PATCH_CELLS and PATCH_CAPACITY (configure and
        // place the lattice in a PatchWorld), with little to spare.
        let p = patch_bed(0.5, 0.2, 0);
        let cfg = p.world_config().unwrap();
        let mut world = PatchWorld::new();
        world.configure(&cfg).unwrap();
        assert_eq!(world.grid.cells(), cfg.grid_cells());
        bed::place_lattice(&mut world, &p).unwrap();
        assert_eq!(world.grains().len(), PATCH_CAPACITY);
        let cells = cfg.grid_cells();
        assert!(
            cells > PATCH_CELLS * 99 / 100,
            "{cells} cells: PATCH_CELLS is loose"
        );
        assert_eq!(p.relax_time, p.default_relax_time());
    }

    #[test]
    fn the_graded_preset_fits_its_world_and_the_target() {
        let p = graded_patch_bed(0.5, 0.2, 0);
        let cfg = p.world_config().unwrap();
        assert_eq!(cfg.grid_cells(), GRADED_CELLS);
        let mut world = GradedPatchWorld::new();
        world.configure(&cfg).unwrap();
        bed::place_lattice(&mut world, &p).unwrap();
        assert_eq!(world.grains().len(), GRADED_SPHERES as usize);
        let fine = world.grains().species.iter().take(world.grains().len());
        assert_eq!(
            fine.filter(|&&s| s == crate::world::Species::Fine).count(),
            GRADED_SURFACE_SPHERES as usize
        );
        // 15 whole rows of 94 coarse spheres under 17 rows of 70 fine ones and 30 more (the
        // level fill takes the lowest sites).
        assert_eq!(p.count - p.layout.surface_count(), 15 * 94);
        assert_eq!(p.layout.surface_count(), 17 * 70 + 30);
        // Static RAM: 78 B per sphere (66 B with its 2 contact-pool entries, 12 B of
        // neighbour list), 4 B per cell, 2 004 B of the rest (992 B of it the clumped
        // rover's layout and wall-contact table, 96 entries): within the study's 224 KiB
        // budget ([`TARGET_WORLD_BUDGET`], asserted at compile time).
        let size = core::mem::size_of::<GradedPatchWorld>();
        assert_eq!(size, 2630 * 78 + 4320 * 4 + 2004);
    }
}
