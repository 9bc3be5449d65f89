//! Onboard use of hop-core by rover flight software (issue 5, items 2–4): the reduced
//! DEM patch preset, the traits an integrator implements for the torquer and the hop
//! observation, and [`HopCycle`], the plan → command → observe → learn → plan loop.
//!
//! # The reduced patch preset
//!
//! [`patch_bed`] is the patch the firmware runs (QEMU, Cortex-M4F): **1 030 spheres of
//! mean radius 2.5 × the study's 0.63 mm (1.575 mm, same material and ±10 % spread) in a
//! 0.16 m wide box** (3.2 rover widths), 23 lattice rows (8.5 cm of lattice, ≈ 6.4 cm
//! settled: the depth of the study's 16 081-sphere bed), 0.1 m of headroom as on the host.
//! A [`PatchWorld`] (1 030 spheres, 8 contacts each, 2 440 cells) is 132.9 KiB of static
//! RAM on the target (122 B per sphere, 4 B per cell); the firmware adds ≈ 2.4 KiB of
//! statics (table, planner) and its stack (5 KiB peak).
//!
//! It was chosen by the patch study (`host-tools patch-study`, docs/PATCH_STUDY.md): the
//! quick table grid on candidate patches against the 16 081-sphere bed. **No candidate
//! whose world fits the 224 KiB budget agrees with the full bed within 2° and 10 %**;
//! this preset is the closest that fits (smallest worst-cell error in units of the
//! tolerances, every cell valid). What the study found:
//! * **depth** matters most: shallow patches over the rigid floor hop too fast (the
//!   previous 300-sphere preset, ≈ 2 cm deep: v up to +200 %, θ −20°);
//! * **coarse-graining** changes the hop: at the bed's depth, 2.5 × spheres give θ within
//!   a few degrees but v off by tens of percent, with a large seed-to-seed scatter (a
//!   5 cm rover rests on ≈ 15 grains);
//! * **width** matters less: the full-resolution sand at the bed's depth in the same
//!   0.16 m box agrees with the 0.40 m bed within 1.6° and 4.1 % in the 6 cells with
//!   ω ≤ 1000 rad/s and μ ≤ 0.5 (at 2000 the rover strikes its side walls), but needs
//!   6 441 spheres (1.1 MiB).
//!
//! Against the full bed this preset is unbiased in θ on average (worst cell 4.3°) but hops
//! 17 % too fast on average (worst cell +50 %), and one bed differs from the next by ≈ 3°
//! and 21 %. The rover's tables should come from the full bed; this patch refines only
//! where the table has no cell, with those errors (docs/PATCH_STUDY.md).
//!
//! [`graded_patch_bed`] is the patch of the study that agrees with the full bed and fits
//! (17 rows of fine sand poured level on a 3 × substrate in the full bed's 0.40 m box,
//! [`GradedPatchWorld`] 187.2 KiB with a contact pool of 2 entries per sphere): against the
//! full bed's four seeds per cell, with eight of its own, all 12 cells of the quick grid
//! within 2° and 10 %, the worst at the bound (ω 500, μ 0.7: −1.98° ± 0.77°), mean −0.52°
//! and −1.1 %, at ≈ 30 × the instructions per hop.

use crate::bed::{self, BedError, BedParams};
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
pub const PATCH_CONTACT_SLOTS: usize = 2;

/// The world type of the onboard patch, in the target's precision.
pub type PatchWorld = World<f32, PATCH_CAPACITY, PATCH_CONTACT_SLOTS, PATCH_CELLS>;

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
/// Contact pool entries per sphere of [`GradedPatchWorld`] (its pool holds 2 × 2 630
/// contacts): the graded hops hold ≈ 1 live contact per sphere at most (2 705 at ω 1000,
/// μ 0.5, seed 1; on the 4 × substrate predecessor 2 029 of 1 990 spheres), though one
/// sphere may hold 5 or 6 (docs/NOTES.md "Memory"). A hop that needs more stops with
/// `Capacity::Contacts`; the host fails it as the target would
/// (`World::contact_pool_peak`). Before the contact pool every sphere had 6 fixed slots.
pub const GRADED_CONTACT_SLOTS: usize = 2;
/// Cell capacity of [`GradedPatchWorld`] (the grid of its domain, 4 320 cells).
pub const GRADED_CELLS: usize = 4320;
/// The world type of the graded patch, in the target's precision (191 736 B, 187.2 KiB).
pub type GradedPatchWorld =
    World<f32, { GRADED_SPHERES as usize }, GRADED_CONTACT_SLOTS, GRADED_CELLS>;

/// The graded patch, the patch of the study that agrees with the full bed and fits the
/// target (docs/PATCH_STUDY.md, "Eight seeds of a 3 × substrate"): **1 220 spheres of the
/// study's sand in a 0.10 m layer poured level (`BedParams::surface_level`), 17.4 rows
/// deep, onto 1 410 spheres 3 × larger of similarity-scaled sand (15 full rows of 94), in
/// the full bed's 0.40 m box**, 9.0 cm of lattice in all, headroom 0.1 m. Against the
/// 16 081-sphere bed over the quick grid (8 seeds of this bed, 4 of the full bed): every
/// cell within 2° and 10 %, the worst at 0.99 of the tolerance (ω 500, μ 0.7:
/// −1.98° ± 0.77°, one standard error of the difference), mean −0.52° and −1.1 %, seed
/// scatter 1.40° and 6.5 % (the reference's own 1.06° and 6.0 %); with its first four
/// seeds 10 of 12 (worst 2.35°). Its predecessor, the same fine layer on 770 spheres of a
/// 4 × substrate (1 990 spheres), agreed in 11 of 12 cells with 8 seeds (−3.28° ± 1.13° at
/// ω 500, μ 0.7) and was steeper in every cell (mean −1.13°): a finer substrate under the
/// same fine sand halves the bias. It fits since the contact pool (2 entries per sphere
/// instead of 6 fixed slots; 66 B per sphere): [`GradedPatchWorld`] is 191 736 B
/// (187.2 KiB), 37 KiB inside the study's 224 KiB budget. Its time step is the fine
/// sand's (2.5 × shorter than [`patch_bed`]'s), a particle-step costs ≈ 1.3 × as many
/// instructions on the Cortex-M4F (2 161 against 1 666, QEMU), and the rover stays in
/// contact longer: ≈ 2.1·10¹¹ instructions per hop (37 445 steps at ω 1000, μ 0.5,
/// seed 1), ≈ 30 × [`patch_bed`]'s. Its bed is settled in f64 and rounded into the f32
/// world ([`bed::load_converted`]): settled in f32 the predecessor's bed did not reach
/// the settle threshold. The firmware's rover cycle still runs [`patch_bed`];
/// `tests/tests/qemu_onboard/graded.rs` runs a segment of a graded hop on target,
/// bit-identical with the host.
///
/// # Examples
/// ```
/// let p = hop_core::onboard::graded_patch_bed(0.5, 0.2, 1);
/// assert_eq!((p.count, p.surface_count, p.substrate_grain), (2630, 1220, 3.0));
/// assert!(p.surface_level);
/// ```
pub fn graded_patch_bed(mu: f64, mu_r: f64, seed: u64) -> BedParams {
    let mut p = BedParams::new(GRADED_SPHERES, GRADED_WIDTH_M, mu, mu_r, seed)
        .with_coarse_substrate(GRADED_SUBSTRATE_GRAIN, GRADED_SURFACE_SPHERES);
    p.surface_width = GRADED_SURFACE_WIDTH_M;
    p.surface_level = true;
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
pub fn predict_hop<R: Real, const N: usize, const K: usize, const C: usize>(
    world: &mut World<R, N, K, C>,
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
pub fn predict_hop_within<R: Real, const N: usize, const K: usize, const C: usize>(
    world: &mut World<R, N, K, C>,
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
pub struct PatchRover<'w, 'b, R: Real, const N: usize, const K: usize, const C: usize> {
    world: &'w mut World<R, N, K, C>,
    bed_bytes: &'b [u8],
    g_m_s2: f64,
    last: Option<HopReport>,
}

impl<'w, 'b, R: Real, const N: usize, const K: usize, const C: usize>
    PatchRover<'w, 'b, R, N, K, C>
{
    /// A patch rover on the saved bed `bed_bytes` under gravity `g_m_s2`, simulating in
    /// `world` (overwritten at every command).
    pub fn new(world: &'w mut World<R, N, K, C>, bed_bytes: &'b [u8], g_m_s2: f64) -> Self {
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
    pub fn world(&self) -> &World<R, N, K, C> {
        self.world
    }
}

impl<R: Real, const N: usize, const K: usize, const C: usize> Torquer
    for PatchRover<'_, '_, R, N, K, C>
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

impl<R: Real, const N: usize, const K: usize, const C: usize> HopObserver
    for PatchRover<'_, '_, R, N, K, C>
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
            fine.filter(|&&s| s == crate::world::FINE).count(),
            GRADED_SURFACE_SPHERES as usize
        );
        // 15 whole rows of 94 coarse spheres under 17 rows of 70 fine ones and 30 more (the
        // level fill takes the lowest sites).
        assert_eq!(p.count - p.surface_count, 15 * 94);
        assert_eq!(p.surface_count, 17 * 70 + 30);
        // Static RAM: 78 B per sphere (66 B with its 2 contact-pool entries, 12 B of
        // neighbour list), 4 B per cell, 2 012 B of the rest (992 B of it the clumped
        // rover's layout and wall-contact table, 96 entries): within the study's 224 KiB
        // budget (229 376 B), which leaves 32 KiB of 256 KiB for the stack (5 KiB peak)
        // and the rest of the flight software.
        let size = core::mem::size_of::<GradedPatchWorld>();
        assert!(size <= 224 * 1024, "{size} B");
        assert_eq!(size, 2630 * 78 + 4320 * 4 + 2012);
    }
}
