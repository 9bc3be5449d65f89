//! The DEM world: spheres in a box with a rigid floor and side walls, an open top,
//! and one time step as a fixed sequence of stages (DESIGN §2.3–2.4).
//!
//! Step: half kick and drift (velocity Verlet) → retire ejecta → rebuild the cell grid
//! and the neighbour list if a pair may have closed its skin ([`crate::neighbours`]) →
//! one force evaluation (gravity, sphere–sphere, sphere–wall, sphere–rover, rover–wall)
//! visiting pairs in canonical order → half kick → blow-up checks.

mod forces;
mod kick;
mod place;
pub mod sliced;
pub mod staged;

pub use forces::Found;
pub use place::SpherePlacer;
pub use sliced::{
    Contribution, FixedSlice, MAX_SLICES, RoverRecord, Slice, SliceBuffer, Sliced, close_last_owner,
};
pub use staged::{
    Chunk, ChunkBuffer, FixedChunk, InOrder, MAX_CHUNKS, Parallel, Serial, Staged, StagedContact,
    Stepper,
};

use forces::{ForceSums, OwnerContacts, Scene};
use kick::{Drift, SphereRun};

use crate::contact::damping::DampingModel;
use crate::contact::geometry::{Wall, corner_wall};
use crate::contact::store::ContactStore;
use crate::contact::{ContactHistory, PairLaw, Partner};
use core::fmt;

use crate::error::{Body, ParamError, SetupError, StepError};
use crate::grains::{Grains, MassProperties, check_radius};
use crate::grid::Grid;
use crate::material::Material;
use crate::math::{Digest, Real, Vec2, lit};
use crate::neighbours::{NeighbourList, SKIN_FRACTION};
use crate::range::{Range, RangeError};
use crate::rover::{RoverBody, TorquerParams};

/// A rule of the world's configuration, its spheres or a placement broken (one variant
/// per rule).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum WorldParamError {
    /// A sphere radius must be finite and > 0: the configured radii (the largest not below
    /// the smallest), and an added sphere's, which must also lie in a species' range.
    Radius,
    /// The time step must be finite and > 0.
    TimeStep,
    /// A time step above the Rayleigh time of the smallest sphere: it cannot be stable.
    TimeStepUnstable,
    /// Gravity must be finite and ≥ 0.
    Gravity,
    /// The box width must be finite and hold at least a few spheres.
    BoxWidth,
    /// The domain height must be finite and hold at least a few spheres.
    DomainHeight,
    /// The blow-up speed ([`WorldConfig::max_speed`]) must be finite and > 0.
    MaxSpeed,
    /// The coarse-grain factor must be 1, or finite with F · r_min > r_max (disjoint
    /// species).
    CoarseGrain,
    /// A sphere placed outside the box.
    OutsideBox,
    /// A sphere's or the rover's position, or the rover's angle, is NaN or infinite.
    PlacementNotFinite,
    /// The call needs a configured world ([`World::configure`]).
    NotConfigured,
}

impl fmt::Display for WorldParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            WorldParamError::Radius => "sphere radius must be finite and positive",
            WorldParamError::TimeStep => "time step must be finite and positive",
            WorldParamError::TimeStepUnstable => {
                "time step exceeds the Rayleigh time of the smallest sphere (unstable)"
            }
            WorldParamError::Gravity => "gravity must be finite and >= 0",
            WorldParamError::BoxWidth => "box width must be finite and hold several spheres",
            WorldParamError::DomainHeight => "domain height must be finite and above the bed",
            WorldParamError::MaxSpeed => {
                "thresholds, durations and factors must be finite and positive"
            }
            WorldParamError::CoarseGrain => {
                "coarse-grain factor must be 1 or separate the species (F r_min > r_max)"
            }
            WorldParamError::OutsideBox => "a sphere must be placed inside the box",
            WorldParamError::PlacementNotFinite => "a parameter is NaN or infinite",
            WorldParamError::NotConfigured => "the world is not configured",
        })
    }
}

impl core::error::Error for WorldParamError {}

/// Gravity g of a scenario, and of a bed's preparation: from a kilometre-sized asteroid
/// (10⁻⁶ m/s²) to the Earth (9.81) (DESIGN §2.8).
pub static GRAVITY: Range = Range::closed("gravity g", "m/s²", 1.0e-6, 10.0);
/// The fraction f of the Rayleigh time in [`TimeStep::RayleighFraction`]: above 1 the
/// step cannot be stable (the engine's rule); below 0.01 a hop costs a hundred times
/// the default's steps and gains nothing in accuracy (the law's errors do not move
/// between Δt = t_c/400 and t_c/1600, DESIGN §2.2).
pub static RAYLEIGH_FRACTION: Range = Range::closed(
    "time step as a fraction of the Rayleigh time",
    "",
    0.01,
    1.0,
);
/// A fixed time step Δt ([`TimeStep::Fixed`]); the engine further refuses one above the
/// Rayleigh time of the smallest sphere.
pub static FIXED_TIME_STEP: Range = Range::closed("time step Δt", "s", 1.0e-9, 1.0e-3);

impl TimeStep {
    /// Check the rule's number against its range.
    ///
    /// # Errors
    /// [`RAYLEIGH_FRACTION`] or [`FIXED_TIME_STEP`] refused.
    pub fn check_range(&self) -> Result<(), RangeError> {
        match *self {
            TimeStep::RayleighFraction(f) => RAYLEIGH_FRACTION.check(f).map(|_| ()),
            TimeStep::Fixed(dt) => FIXED_TIME_STEP.check(dt).map(|_| ()),
        }
    }
}

/// How the time step is chosen.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum TimeStep {
    /// Δt = fraction × Rayleigh time of the smallest sphere (default 0.15).
    RayleighFraction(f64),
    /// A fixed Δt (s); refused if above the Rayleigh time.
    Fixed(f64),
}

/// Everything that defines a world, in full precision; validated by [`World::configure`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct WorldConfig {
    /// Material of the spheres.
    pub sand: Material,
    /// Material of floor and side walls.
    pub wall: Material,
    /// Restitution-to-damping mapping.
    pub damping: DampingModel,
    /// Box width W (m): side walls at x = 0 and x = W, floor at y = 0.
    pub width: f64,
    /// Domain height (m): spheres above it are ejecta and are retired.
    pub height: f64,
    /// Gravity magnitude g (m/s², pointing −y).
    pub gravity: f64,
    /// Smallest sphere radius that will be added (sets the Rayleigh time).
    pub min_radius: f64,
    /// Largest sphere radius that will be added (sets the grid cell).
    pub max_radius: f64,
    /// Time step rule.
    pub time_step: TimeStep,
    /// Speed beyond which a body counts as a numerical blow-up (m/s).
    pub max_speed: f64,
    /// Radius factor F of a second, coarse species (1 = one species, the default). Coarse
    /// spheres have radii in F × [`min_radius`, `max_radius`] (a range disjoint from the
    /// fine one, so F > max/min) and the similarity-scaled sand of
    /// [`Material::coarse_grained`]: per unit slab depth they carry the fine sand's mass and
    /// stiffness (docs/NOTES.md, "graded beds"). Not part of the serialised form (a saved bed
    /// stores it in its own header record), so single-species configurations serialise as
    /// before.
    ///
    /// [`min_radius`]: Self::min_radius
    /// [`max_radius`]: Self::max_radius
    #[serde(skip, default = "one")]
    pub coarse_grain: f64,
}

fn one() -> f64 {
    1.0
}

/// Species of a sphere (one byte per sphere): which of the world's per-species
/// constants (density, laws) it uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, bytemuck::Zeroable)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[repr(u8)]
pub enum Species {
    /// The sand (the only species of a uniform world).
    #[default]
    Fine = 0,
    /// The coarse species of a graded world ([`WorldConfig::coarse_grain`] > 1).
    Coarse = 1,
}

impl Species {
    /// Index into per-species arrays: 0 fine, 1 coarse.
    #[inline]
    pub const fn index(self) -> usize {
        self as usize
    }
}

impl WorldConfig {
    /// A box of sand of the study's material (DESIGN §2.7) with walls of the same material.
    pub fn sand_box(
        width: f64,
        height: f64,
        mean_radius: f64,
        spread: f64,
        friction: f64,
        rolling_friction: f64,
    ) -> Self {
        let sand = Material::sand(friction, rolling_friction);
        WorldConfig {
            sand,
            wall: sand,
            damping: DampingModel::Seed,
            width,
            height,
            gravity: 9.81,
            min_radius: mean_radius * (1.0 - spread),
            max_radius: mean_radius * (1.0 + spread),
            time_step: TimeStep::RayleighFraction(0.15),
            max_speed: 50.0,
            coarse_grain: 1.0,
        }
    }

    /// True if the world has a coarse species.
    pub fn is_graded(&self) -> bool {
        self.coarse_grain != 1.0
    }

    /// Material of the coarse species (the sand itself in a single-species world).
    pub fn coarse_sand(&self) -> Material {
        if self.is_graded() {
            self.sand.coarse_grained(self.coarse_grain)
        } else {
            self.sand
        }
    }

    /// Largest radius of any species (sets the grid cell).
    pub fn largest_radius(&self) -> f64 {
        if self.is_graded() {
            self.coarse_grain * self.max_radius
        } else {
            self.max_radius
        }
    }

    /// Check the coarse-grain factor: 1, or finite with F · r_min > r_max.
    ///
    /// # Errors
    /// [`WorldParamError::CoarseGrain`].
    pub fn validate_coarse_grain(&self) -> Result<(), ParamError> {
        let f = self.coarse_grain;
        if f == 1.0 || (f.is_finite() && f * self.min_radius > self.max_radius) {
            Ok(())
        } else {
            Err(WorldParamError::CoarseGrain.into())
        }
    }

    /// Grid cells this domain needs: `⌊W / 2r_max⌋ × ⌊H / 2r_max⌋` (at least 1 × 1; r_max
    /// of the largest species), the count [`World::configure`] asks of the capacity C
    /// (computed here in f64; the world's own grid uses the same rule in its precision).
    /// NaN sizes give 0.
    pub fn grid_cells(&self) -> usize {
        let cell = 2.0 * self.largest_radius();
        let n = |len: f64| libm::floor(len / cell).max(1.0);
        let cells = n(self.width) * n(self.height);
        if cells.is_finite() { cells as usize } else { 0 }
    }

    /// The time step this configuration yields.
    ///
    /// # Errors
    /// Invalid radii or time step, or a step above the Rayleigh time.
    pub fn dt(&self) -> Result<f64, ParamError> {
        if !(self.min_radius.is_finite() && self.min_radius > 0.0) {
            return Err(WorldParamError::Radius.into());
        }
        self.validate_coarse_grain()?;
        let t_r = rayleigh_limit(
            &self.sand,
            &self.coarse_sand(),
            self.min_radius,
            self.coarse_grain,
        );
        self.time_step.dt(t_r)
    }
}

/// The Rayleigh time of the smallest sphere of each species, the shorter one (s): the
/// bound on a stable time step.
fn rayleigh_limit(sand: &Material, coarse: &Material, min_radius: f64, coarse_grain: f64) -> f64 {
    let t_r = sand.rayleigh_time(min_radius);
    if coarse_grain != 1.0 {
        t_r.min(coarse.rayleigh_time(coarse_grain * min_radius))
    } else {
        t_r
    }
}

impl TimeStep {
    /// The time step this rule gives for the Rayleigh time `t_r` (s).
    ///
    /// # Errors
    /// A non-positive or non-finite step, or one above `t_r`.
    pub fn dt(&self, t_r: f64) -> Result<f64, ParamError> {
        let dt = match *self {
            TimeStep::RayleighFraction(f) => {
                if !(f.is_finite() && f > 0.0) {
                    return Err(WorldParamError::TimeStep.into());
                }
                f * t_r
            }
            TimeStep::Fixed(dt) => dt,
        };
        if !(dt.is_finite() && dt > 0.0) {
            return Err(WorldParamError::TimeStep.into());
        }
        if dt > t_r {
            return Err(WorldParamError::TimeStepUnstable.into());
        }
        Ok(dt)
    }
}

/// Derived constants of a configured world, in the engine's precision.
#[derive(Debug, Clone, Copy, PartialEq, Default, bytemuck::Zeroable)]
pub(crate) struct Derived<R: Real> {
    /// Sphere–sphere laws by species sum: fine–fine, fine–coarse, coarse–coarse.
    pub sand_laws: [PairLaw<R>; 3],
    /// Sphere–wall laws by species.
    pub wall_laws: [PairLaw<R>; 2],
    pub width: R,
    pub height: R,
    pub gravity: R,
    pub dt: R,
    pub max_speed_sq: R,
    pub min_radius: R,
    pub max_radius: R,
    pub coarse_grain: R,
    /// Skin of the neighbour list (m).
    pub skin: R,
    /// Bound on the rounding of one position update (m), see [`crate::neighbours`].
    pub position_rounding: R,
    pub sand: Material,
    pub coarse_sand: Material,
    pub wall: Material,
    pub calibrated: bool,
}

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct StepReport {
    /// Live contacts (sphere–sphere and sphere–wall).
    pub contacts: u32,
    /// Spheres retired as ejecta during this step.
    pub ejected: u32,
}

/// Energy of the world (J).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Energy<R> {
    /// Translational + rotational kinetic energy of the spheres.
    pub kinetic: R,
    /// Gravitational potential energy m g y of the spheres.
    pub potential: R,
    /// Elastic energy of the normal springs at the last force evaluation.
    pub elastic: R,
}

impl<R: Real> Energy<R> {
    /// Sum of all parts.
    pub fn total(&self) -> R {
        self.kinetic + self.potential + self.elastic
    }
}

/// A DEM world with capacity for N spheres, K contacts per sphere and C grid cells.
///
/// `World::new()` is a `const fn` so that a world can live in a `static` (`.bss`); on a
/// host, `bytemuck::zeroed_box` gives one on the heap without touching the stack.
#[derive(Clone, Copy, bytemuck::Zeroable)]
pub struct World<R: Real, const N: usize, const K: usize, const C: usize, const M: usize = N> {
    /// The spheres ([`Self::grains`]; changed only through [`Self::grains_mut`], which
    /// invalidates the neighbour list).
    pub(crate) grains: Grains<R, N>,
    pub(crate) contacts: ContactStore<R, N, K>,
    pub(crate) grid: Grid<R, N, C>,
    pub(crate) neighbours: NeighbourList<R, N>,
    pub(crate) p: Derived<R>,
    pub(crate) configured: bool,
    pub(crate) step: u64,
    pub(crate) ejected: u32,
    pub(crate) elastic_energy: R,
    /// The mass table: m, 1/m and 1/I of spheres `0..M`, computed once from their radii
    /// and species when they change, so that the kicks and the contacts read them instead
    /// of computing them at every use (the same bits either way).
    pub(crate) mass_props: [MassProperties<R>; M],
    /// False when the spheres changed since the mass table was filled.
    pub(crate) mass_props_current: bool,
    /// Spheres `0..M` that an owner of an earlier slice of the sliced force evaluation
    /// lists as a neighbour ([`sliced`]), for the current neighbour list and `slice_key`
    /// slices (0: none). Every change of the spheres rebuilds the list, which zeroes it.
    pub(crate) slice_marks: [bool; M],
    pub(crate) slice_key: u8,
    /// The rover slab (absent unless placed).
    pub rover: RoverBody<R>,
}

impl<R: Real, const N: usize, const K: usize, const C: usize, const M: usize> World<R, N, K, C, M> {
    /// An empty, unconfigured world.
    pub const fn new() -> Self {
        World {
            grains: Grains::new(),
            contacts: ContactStore::new(),
            grid: Grid::new(),
            neighbours: NeighbourList::new(),
            p: Derived {
                sand_laws: [PairLaw::ZERO; 3],
                wall_laws: [PairLaw::ZERO; 2],
                width: R::ZERO,
                height: R::ZERO,
                gravity: R::ZERO,
                dt: R::ZERO,
                max_speed_sq: R::ZERO,
                min_radius: R::ZERO,
                max_radius: R::ZERO,
                coarse_grain: R::ZERO,
                skin: R::ZERO,
                position_rounding: R::ZERO,
                sand: Material::ZERO,
                coarse_sand: Material::ZERO,
                wall: Material::ZERO,
                calibrated: false,
            },
            configured: false,
            step: 0,
            ejected: 0,
            elastic_energy: R::ZERO,
            mass_props: [MassProperties::ZERO; M],
            mass_props_current: false,
            slice_marks: [false; M],
            slice_key: 0,
            rover: RoverBody::ABSENT,
        }
    }

    /// Validate `cfg`, derive the contact constants and the grid, and empty the world.
    ///
    /// # Errors
    /// An invalid parameter, or C too small for the domain.
    pub fn configure(&mut self, cfg: &WorldConfig) -> Result<(), SetupError> {
        cfg.sand.validate()?;
        cfg.wall.validate()?;
        let dt = cfg.dt()?;
        check_radius(cfg.max_radius)?;
        if cfg.max_radius < cfg.min_radius {
            return Err(WorldParamError::Radius.into());
        }
        if !(cfg.width.is_finite() && cfg.width >= 4.0 * cfg.max_radius) {
            return Err(WorldParamError::BoxWidth.into());
        }
        if !(cfg.height.is_finite() && cfg.height >= 4.0 * cfg.max_radius) {
            return Err(WorldParamError::DomainHeight.into());
        }
        if !(cfg.gravity.is_finite() && cfg.gravity >= 0.0) {
            return Err(WorldParamError::Gravity.into());
        }
        if !(cfg.max_speed.is_finite() && cfg.max_speed > 0.0) {
            return Err(WorldParamError::MaxSpeed.into());
        }
        let (fine, coarse) = (cfg.sand, cfg.coarse_sand());
        let sand_laws = [
            PairLaw::between(&fine, &fine, cfg.damping)?,
            PairLaw::between(&fine, &coarse, cfg.damping)?,
            PairLaw::between(&coarse, &coarse, cfg.damping)?,
        ];
        let wall_laws = [
            PairLaw::between(&fine, &cfg.wall, cfg.damping)?,
            PairLaw::between(&coarse, &cfg.wall, cfg.damping)?,
        ];
        let width = lit(cfg.width);
        let height = lit(cfg.height);
        self.grid
            .configure(width, height, lit(2.0 * cfg.largest_radius()))?;
        self.p = Derived {
            sand_laws,
            wall_laws,
            width,
            height,
            gravity: lit(cfg.gravity),
            dt: lit(dt),
            max_speed_sq: lit(cfg.max_speed * cfg.max_speed),
            min_radius: lit(cfg.min_radius),
            max_radius: lit(cfg.max_radius),
            coarse_grain: lit(cfg.coarse_grain),
            skin: lit(SKIN_FRACTION * cfg.min_radius),
            position_rounding: R::EPSILON * (width + height),
            sand: cfg.sand,
            coarse_sand: coarse,
            wall: cfg.wall,
            calibrated: cfg.damping == DampingModel::Calibrated,
        };
        self.grains.clear();
        self.grains.density = [lit(fine.density), lit(coarse.density)];
        self.contacts.clear();
        self.neighbours.reset();
        self.mass_props_current = false;
        self.configured = true;
        self.step = 0;
        self.ejected = 0;
        self.elastic_energy = R::ZERO;
        self.rover = RoverBody::ABSENT;
        Ok(())
    }

    /// Change the time step of a configured world to `rule` (from the next step on; the
    /// Rayleigh time is the configured world's). Its state is kept: a hop may run at
    /// another step than its bed was prepared at.
    ///
    /// # Errors
    /// The rule's step is invalid or above the Rayleigh time;
    /// [`WorldParamError::NotConfigured`] on an unconfigured world.
    pub fn set_time_step(&mut self, rule: TimeStep) -> Result<(), ParamError> {
        if !self.configured {
            return Err(WorldParamError::NotConfigured.into());
        }
        let min_radius = self.p.min_radius.to_f64();
        let t_r = rayleigh_limit(
            &self.p.sand,
            &self.p.coarse_sand,
            min_radius,
            self.p.coarse_grain.to_f64(),
        );
        self.p.dt = lit(rule.dt(t_r)?);
        Ok(())
    }

    /// Put the rover slab `body` (from [`crate::rover::rover_slab`]) at `pos`, at rest,
    /// rotated by `angle`.
    ///
    /// # Errors
    /// [`crate::rover::RoverError::WiderThanBed`] if it does not fit between the walls,
    /// [`WorldParamError::PlacementNotFinite`] for a NaN position or angle.
    pub fn place_rover(
        &mut self,
        body: RoverBody<R>,
        pos: Vec2<R>,
        angle: R,
    ) -> Result<(), ParamError> {
        if !(pos.x.is_finite() && pos.y.is_finite() && angle.is_finite()) {
            return Err(WorldParamError::PlacementNotFinite.into());
        }
        if pos.x - body.bound_radius < R::ZERO || pos.x + body.bound_radius > self.p.width {
            return Err(crate::rover::RoverError::WiderThanBed.into());
        }
        self.rover = RoverBody {
            enabled: true,
            pos,
            angle,
            rot: (angle.cos(), angle.sin()),
            ..body
        };
        let n = self.grains.len();
        for i in 0..n {
            self.contacts.drop_rover(i);
        }
        Ok(())
    }

    /// Start the torquer now: the body feels −I_w,slab ω / t_s for the next t_s / Δt
    /// evaluations (rounded; the torque is scaled so the angular impulse is exactly
    /// I_w,slab ω).
    ///
    /// # Errors
    /// Invalid torquer, or [`crate::rover::RoverError::NotPlaced`].
    pub fn start_torquer(&mut self, torquer: &TorquerParams) -> Result<(), ParamError> {
        torquer.validate()?;
        if !self.rover.enabled {
            return Err(ParamError::Rover(crate::rover::RoverError::NotPlaced));
        }
        let dt = self.p.dt.to_f64();
        let steps = libm::round(torquer.spin_up_time / dt).max(1.0);
        let impulse = torquer.angular_impulse() * self.rover.slab_factor.to_f64();
        self.rover.torquer_torque = lit(-impulse / (steps * dt));
        self.rover.torquer_start = self.step + 1;
        self.rover.torquer_steps = steps as u64;
        Ok(())
    }

    /// True if the next step's force evaluation carries the torquer's torque.
    pub fn torquer_running_next(&self) -> bool {
        let next = self.step + 1;
        self.rover.torquer_steps > 0
            && next >= self.rover.torquer_start
            && next < self.rover.torquer_start + self.rover.torquer_steps
    }

    /// Materials and damping model the world was configured with: (sand, wall, damping).
    pub fn materials(&self) -> (Material, Material, DampingModel) {
        let d = if self.p.calibrated {
            DampingModel::Calibrated
        } else {
            DampingModel::Seed
        };
        (self.p.sand, self.p.wall, d)
    }

    /// Material of the coarse species (the sand itself in a single-species world).
    pub fn coarse_sand(&self) -> Material {
        self.p.coarse_sand
    }

    /// The spheres.
    #[inline]
    pub fn grains(&self) -> &Grains<R, N> {
        &self.grains
    }

    /// The spheres, to change them outside a step (positions, velocities, …). The
    /// neighbour list is rebuilt at the next step.
    pub fn grains_mut(&mut self) -> &mut Grains<R, N> {
        self.neighbours.invalidate();
        self.mass_props_current = false;
        &mut self.grains
    }

    /// Neighbour-list builds since the world was configured.
    pub fn neighbour_builds(&self) -> u64 {
        self.neighbours.builds()
    }

    /// Entries of the neighbour list in use (pairs within reach + skin at its last build).
    pub fn neighbour_entries(&self) -> usize {
        self.neighbours.len()
    }

    /// Add a sphere at rest. Its species follows from its radius: fine in
    /// [r_min, r_max], coarse in F × [r_min, r_max] in a graded world.
    ///
    /// # Errors
    /// Not configured, a radius outside the configured ranges, a position outside the
    /// box, or N exceeded.
    pub fn add_sphere(&mut self, pos: Vec2<R>, radius: R) -> Result<u32, SetupError> {
        if !self.configured {
            return Err(WorldParamError::NotConfigured.into());
        }
        check_radius(radius)?;
        let in_range = |scale: R| {
            radius >= self.p.min_radius * scale * lit(0.999_999)
                && radius <= self.p.max_radius * scale * lit(1.000_001)
        };
        let species = if in_range(R::ONE) {
            Species::Fine
        } else if self.p.coarse_grain > R::ONE && in_range(self.p.coarse_grain) {
            Species::Coarse
        } else {
            return Err(WorldParamError::Radius.into());
        };
        if !(pos.x.is_finite() && pos.y.is_finite()) {
            return Err(WorldParamError::PlacementNotFinite.into());
        }
        if pos.x < R::ZERO || pos.x > self.p.width || pos.y < R::ZERO || pos.y > self.p.height {
            return Err(WorldParamError::OutsideBox.into());
        }
        let i = self.grains.push(pos, radius, species)?;
        self.contacts.clear_owner(i as usize);
        self.neighbours.invalidate();
        self.mass_props_current = false;
        Ok(i)
    }

    /// Switch gravity (e.g. from preparation to scenario gravity).
    ///
    /// # Errors
    /// [`WorldParamError::Gravity`] for a negative or non-finite value.
    pub fn set_gravity(&mut self, g: R) -> Result<(), ParamError> {
        if !(g.is_finite() && g >= R::ZERO) {
            return Err(WorldParamError::Gravity.into());
        }
        self.p.gravity = g;
        Ok(())
    }

    /// Gravity magnitude (m/s²).
    pub fn gravity(&self) -> R {
        self.p.gravity
    }

    /// Time step (s).
    pub fn dt(&self) -> R {
        self.p.dt
    }

    /// Box width (m).
    pub fn width(&self) -> R {
        self.p.width
    }

    /// Domain height (m).
    pub fn height(&self) -> R {
        self.p.height
    }

    /// Largest radius a sphere of this world can have, of any species (m).
    pub fn largest_radius(&self) -> R {
        if self.p.coarse_grain > R::ONE {
            self.p.max_radius * self.p.coarse_grain
        } else {
            self.p.max_radius
        }
    }

    /// Steps taken since configuration.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// Simulated time, derived from the integer step count (never accumulated).
    pub fn time(&self) -> R {
        R::from_f64(self.step as f64) * self.p.dt
    }

    /// Spheres retired as ejecta so far.
    pub fn ejected(&self) -> u32 {
        self.ejected
    }

    /// Live contacts.
    pub fn contact_count(&self) -> usize {
        self.contacts.live()
    }

    /// The most contacts any one sphere holds now (of
    /// [`crate::contact::store::MAX_PER_OWNER`]): how close it is to
    /// [`crate::error::Capacity::ContactsPerParticle`].
    pub fn most_contacts_of_one_sphere(&self) -> usize {
        (0..self.grains.len())
            .map(|i| self.contacts.entries(i).count())
            .max()
            .unwrap_or(0)
    }

    /// The most contacts one sphere has held since the last [`Self::reset_contact_peaks`] (or
    /// since it was configured or loaded).
    pub fn one_sphere_contact_peak(&self) -> usize {
        self.contacts.peak()
    }

    /// The most entries of the contact pool in use at once since the last
    /// [`Self::reset_contact_peaks`] (or since it was configured or loaded): the world would
    /// have run identically, bit for bit, with any pool of N · K ≥ this entries, and with a
    /// smaller one it would have stopped with [`crate::error::Capacity::Contacts`]. Divided
    /// by a target world's N, it is the least K that world needs.
    pub fn contact_pool_peak(&self) -> usize {
        self.contacts.pool_peak()
    }

    /// Restart [`Self::one_sphere_contact_peak`] and [`Self::contact_pool_peak`] from the contacts held
    /// now.
    pub fn reset_contact_peaks(&mut self) {
        self.contacts.reset_peak();
    }

    /// Live contacts of sphere `i`, in the order they were last visited.
    pub fn contacts_of(
        &self,
        i: usize,
    ) -> impl Iterator<Item = crate::contact::ContactEntry<R>> + '_ {
        self.contacts.entries(i)
    }

    /// Energy of the spheres (kinetic, gravitational, elastic at the last evaluation).
    pub fn energy(&self) -> Energy<R> {
        let n = self.grains.len();
        let mut potential = R::ZERO;
        for (i, (p, a)) in self
            .grains
            .pos
            .iter()
            .zip(&self.grains.active)
            .take(n)
            .enumerate()
        {
            if *a {
                potential += self.grains.mass(i) * self.p.gravity * p.y;
            }
        }
        Energy {
            kinetic: self.grains.kinetic_energy(),
            potential,
            elastic: self.elastic_energy,
        }
    }

    /// FNV-1a digest of the full dynamic state (bit-identity checks across targets).
    pub fn digest(&self) -> u64 {
        let mut d = Digest::default();
        let g = &self.grains;
        let n = g.len();
        d.push(n as u64);
        d.push(self.step);
        if self.rover.enabled {
            let r = &self.rover;
            for x in [r.pos.x, r.pos.y, r.vel.x, r.vel.y, r.angle, r.omega] {
                d.push_real(x);
            }
        }
        for i in 0..n {
            if let (Some(p), Some(v), Some(w)) = (g.pos.get(i), g.vel.get(i), g.omega.get(i)) {
                d.push_real(p.x);
                d.push_real(p.y);
                d.push_real(v.x);
                d.push_real(v.y);
                d.push_real(*w);
            }
            for s in self.contacts.entries(i) {
                d.push(s.partner as u64);
                d.push_real(s.history.tangential.spring);
                d.push_real(s.history.rolling.moment);
            }
        }
        d.0
    }

    /// Advance one time step.
    ///
    /// # Errors
    /// Non-finite state, runaway speed, excessive overlap or a full contact store. The
    /// world is left in the failed state (for inspection); reconfigure to reuse it.
    pub fn step(&mut self) -> Result<StepReport, StepError> {
        self.step_by(&InOrder, 1, |w, rebuild| {
            if rebuild {
                w.rebuild_neighbours()?;
            }
            w.evaluate_forces()
        })
    }

    /// One step with the force evaluation `forces` (the serial pass, the sliced or the
    /// staged one; told whether to rebuild the grid and the neighbour list first), the
    /// kicks done in `chunks` runs of spheres by `exec`.
    fn step_by<P: Parallel>(
        &mut self,
        exec: &P,
        chunks: usize,
        forces: impl FnOnce(&mut Self, bool) -> Result<(), StepError>,
    ) -> Result<StepReport, StepError> {
        if !self.configured {
            return Err(StepError::NotConfigured);
        }
        // The kicks' source of masses, chosen at compile time: M is a constant.
        if M == 0 {
            self.step_with::<P, false>(exec, chunks, forces)
        } else {
            if !self.mass_props_current {
                self.fill_mass_table();
            }
            self.step_with::<P, true>(exec, chunks, forces)
        }
    }

    /// [`Self::step_by`], the kicks reading the mass table if `STORED`.
    #[inline(always)]
    fn step_with<P: Parallel, const STORED: bool>(
        &mut self,
        exec: &P,
        chunks: usize,
        forces: impl FnOnce(&mut Self, bool) -> Result<(), StepError>,
    ) -> Result<StepReport, StepError> {
        let (ejected, moved) = self.kick_drift::<P, STORED>(exec, chunks);
        let rebuild = ejected > 0 || !self.neighbours.advance(moved, self.p.skin);
        forces(self, rebuild)?;
        self.kick_and_check::<P, STORED>(exec, chunks)?;
        self.step += 1;
        Ok(StepReport {
            contacts: self.contacts.live() as u32,
            ejected,
        })
    }

    /// m, 1/m and 1/I of the spheres `0..M` in use, into the mass table.
    fn fill_mass_table(&mut self) {
        let g = &self.grains;
        let spheres = g.radius.iter().zip(g.species.iter()).take(g.len());
        for (p, (r, s)) in self.mass_props.iter_mut().zip(spheres) {
            *p = MassProperties::of(*r, *s, g.density);
        }
        self.mass_props_current = true;
    }

    /// Sort the spheres into the grid and list every pair within reach + skin.
    pub(crate) fn rebuild_neighbours(&mut self) -> Result<(), StepError> {
        self.slice_key = 0;
        let g = &self.grains;
        let n = g.len();
        self.grid.rebuild(&g.pos, &g.active, n)?;
        let r_max = self.largest_radius();
        self.neighbours.build(
            &self.grid,
            &g.pos,
            &g.radius,
            &g.active,
            n,
            r_max,
            self.p.skin,
        )?;
        Ok(())
    }

    /// First half of velocity Verlet, v += a Δt/2 and x += v Δt, retiring spheres above
    /// the top; in the same pass each sphere's force starts again from its weight and its
    /// torque from zero (the first term of the coming force evaluation). The spheres are
    /// done in `chunks` runs by `exec`. Returns the spheres retired and a bound on how far
    /// any sphere moved (m).
    fn kick_drift<P: Parallel, const STORED: bool>(&mut self, exec: &P, chunks: usize) -> (u32, R) {
        let dt = self.p.dt;
        let h = R::HALF * dt;
        let (gravity, height) = (self.p.gravity, self.p.height);
        let n = self.grains.len();
        let none = Drift {
            ejected: 0,
            max_speed_sq: R::ZERO,
        };
        // A sum of counts and a maximum: the same for any split.
        let Drift {
            ejected,
            max_speed_sq: v_max_sq,
        } = over_runs(
            &mut self.grains,
            &self.mass_props,
            n,
            (exec, chunks),
            none,
            |run| run.kick_drift::<STORED>(dt, gravity, height),
            |a, d| Drift {
                ejected: a.ejected + d.ejected,
                max_speed_sq: a.max_speed_sq.max(d.max_speed_sq),
            },
        );
        if ejected > 0 {
            for i in 0..n {
                if !self.grains.active.get(i).copied().unwrap_or(true)
                    && self.contacts.has_contacts(i)
                {
                    self.contacts.forget(i);
                }
            }
            // A live sphere's slot may still name a retired one: those are cleared by
            // `forget` above, since it scans every row.
        }
        self.ejected += ejected;
        let r = &mut self.rover;
        if r.enabled {
            r.vel += r.force * (h / r.mass);
            r.omega += r.torque * h / r.inertia;
            r.pos += r.vel * dt;
            r.angle += r.omega * dt;
            r.rot = (r.angle.cos(), r.angle.sin());
        }
        (ejected, v_max_sq.sqrt() * dt + self.p.position_rounding)
    }

    /// Second half of velocity Verlet, v += a Δt/2 with the new forces, and the blow-up
    /// checks of each body right after its kick (the rover first, then the spheres in
    /// index order, in `chunks` runs by `exec`: the failure reported is the one of the
    /// lowest index): a non-finite state, a speed above the runaway bound, a sphere
    /// through the floor or a side wall.
    fn kick_and_check<P: Parallel, const STORED: bool>(
        &mut self,
        exec: &P,
        chunks: usize,
    ) -> Result<(), StepError> {
        let h = R::HALF * self.p.dt;
        let max_speed_sq = self.p.max_speed_sq;
        let r = &mut self.rover;
        if r.enabled {
            r.vel += r.force * (h / r.mass);
            r.omega += r.torque * h / r.inertia;
            let rover = Body::Rover;
            if !(r.pos.x.is_finite()
                && r.pos.y.is_finite()
                && r.vel.x.is_finite()
                && r.vel.y.is_finite()
                && r.omega.is_finite())
            {
                return Err(StepError::NonFinite { body: rover });
            }
            let rim = r.omega * r.bound_radius;
            if r.vel.dot(&r.vel) + rim * rim > max_speed_sq {
                return Err(StepError::Runaway { body: rover });
            }
        }
        let (dt, width) = (self.p.dt, self.p.width);
        let n = self.grains.len();
        // The first failure in index order.
        over_runs(
            &mut self.grains,
            &self.mass_props,
            n,
            (exec, chunks),
            Ok(()),
            |run| run.kick_and_check::<STORED>(dt, max_speed_sq, width),
            Result::and,
        )
    }

    /// Every contact on top of the weights set by [`Self::kick_drift`], in canonical
    /// order ([`forces::Scene::find_contacts`]): for each sphere i in index order its
    /// contacts, each entered in the contact pool, resolved and added to i (and to its
    /// partner sphere) in turn; last the rover's corners on the walls.
    fn evaluate_forces(&mut self) -> Result<(), StepError> {
        let n = self.grains.len();
        let (scene, force, torque, contacts) = self.split_for_forces();
        let mut sums = ForceSums::new();
        let mut list = OwnerContacts::new();
        let mut sweep = contacts.sweep();
        for i in 0..n {
            if !scene.active.get(i).copied().unwrap_or(false) {
                continue;
            }
            // This sphere's contacts of the last step become findable; those it does not
            // touch now end.
            let mut visit = sweep.visit(i)?;
            let failure = scene.find_contacts(i, &mut list);
            for f in &list {
                let (_, hist) = visit.find_or_insert(f.partner)?;
                let out = scene.resolve(i, f, hist)?;
                forces::apply(force, torque, 0, i, f.partner, &out);
                sums.add(f.partner, &out);
            }
            sums.end_owner();
            if let Some(e) = failure {
                return Err(e);
            }
        }
        sweep.finish(n);
        self.finish_forces(sums)
    }

    /// The parts a force evaluation reads ([`forces::Scene`]) beside those it writes: the
    /// spheres' forces and torques and the contact pool.
    #[allow(clippy::type_complexity)]
    fn split_for_forces(
        &mut self,
    ) -> (
        Scene<'_, R, N, C, M>,
        &mut [Vec2<R>; N],
        &mut [R; N],
        &mut ContactStore<R, N, K>,
    ) {
        let (scene, force, torque, contacts, _) = self.split_for_slices();
        (scene, force, torque, contacts)
    }

    /// [`Self::split_for_forces`] and the boundary marks of the sliced pass.
    #[allow(clippy::type_complexity)]
    pub(crate) fn split_for_slices(
        &mut self,
    ) -> (
        Scene<'_, R, N, C, M>,
        &mut [Vec2<R>; N],
        &mut [R; N],
        &mut ContactStore<R, N, K>,
        &[bool; M],
    ) {
        let g = &mut self.grains;
        let scene = Scene {
            pos: &g.pos,
            vel: &g.vel,
            omega: &g.omega,
            radius: &g.radius,
            active: &g.active,
            species: &g.species,
            density: g.density,
            props: &self.mass_props,
            grid: &self.grid,
            neighbours: &self.neighbours,
            rover: &self.rover,
            p: &self.p,
        };
        (
            scene,
            &mut g.force,
            &mut g.torque,
            &mut self.contacts,
            &self.slice_marks,
        )
    }

    /// Close a force evaluation: the rover's wall contacts, its force and torque (with its
    /// weight and the torquer's drive), and the elastic energy.
    fn finish_forces(&mut self, sums: ForceSums<R>) -> Result<(), StepError> {
        let ForceSums {
            mut elastic,
            mut rover_force,
            mut rover_torque,
            mut rover_contacts,
            ..
        } = sums;
        if self.rover.enabled {
            let gvec = Vec2::new(R::ZERO, -self.p.gravity);
            let (f, t, c, e) = self.rover_wall_contacts()?;
            rover_force += f;
            rover_torque += t;
            rover_contacts += c;
            elastic += e;
            let r = &mut self.rover;
            r.contacts = rover_contacts;
            r.contact_force = rover_force;
            r.contact_torque = rover_torque;
            let next = self.step + 1;
            let spinning = r.torquer_steps > 0
                && next >= r.torquer_start
                && next < r.torquer_start + r.torquer_steps;
            let drive = if spinning { r.torquer_torque } else { R::ZERO };
            r.force = rover_force + gvec * r.mass;
            r.torque = rover_torque + drive;
        }
        self.elastic_energy = elastic;
        Ok(())
    }

    /// Wall contacts of a clumped rover's spheres, each a sphere–wall contact with the
    /// lever about the rover's centre of mass (the geometry of [`corner_wall`] with the
    /// sphere as the corner), in the order sphere k, then floor, left, right: (force,
    /// torque, count, elastic energy). Histories live in the rover's
    /// [`crate::rover::ClumpWalls`] table; none is looked for while the rover's bound
    /// circle clears every wall.
    fn clump_wall_contacts(&mut self) -> Result<(Vec2<R>, R, u32, R), StepError> {
        let dt = self.p.dt;
        let width = self.p.width;
        let r = &self.rover;
        let mut force = Vec2::zeros();
        let mut torque = R::ZERO;
        let mut count = 0;
        let mut elastic = R::ZERO;
        let b = r.bound_radius;
        let near_wall = r.pos.y < b || r.pos.x < b || r.pos.x > width - b;
        let mut table = crate::rover::ClumpWalls::EMPTY;
        if near_wall {
            let old = &r.clump_walls;
            let mut next_old = 0usize;
            let cl = r.clump;
            for k in 0..cl.count {
                let c = r.clump_centre(k);
                for wall in Wall::ALL {
                    let Some(geom) = corner_wall(&c, cl.radius, &r.pos, wall, width) else {
                        continue;
                    };
                    if geom.overlap > cl.radius {
                        return Err(StepError::Penetration { body: Body::Rover });
                    }
                    let code = (k * 3 + u32::from(wall.index())) as u16;
                    // Both tables are in increasing code order.
                    while next_old < old.len as usize
                        && old.codes.get(next_old).is_some_and(|c| *c < code)
                    {
                        next_old += 1;
                    }
                    let prev = match (old.codes.get(next_old), old.history.get(next_old)) {
                        (Some(c), Some(h)) if *c == code && next_old < old.len as usize => *h,
                        _ => ContactHistory::NEW,
                    };
                    let hist = table.push(code, prev)?;
                    let out = r.wall_contact(&geom, hist, dt);
                    force += out.force_on_i;
                    torque += out.torque_on_i;
                    elastic += out.elastic_energy;
                    count += 1;
                }
            }
        }
        self.rover.clump_walls = table;
        Ok((force, torque, count, elastic))
    }

    /// Corner–wall contacts of the rover (a clumped rover's sphere–wall contacts):
    /// (force, torque, count, elastic energy).
    fn rover_wall_contacts(&mut self) -> Result<(Vec2<R>, R, u32, R), StepError> {
        if self.rover.clump.is_clump() {
            return self.clump_wall_contacts();
        }
        let dt = self.p.dt;
        let r = self.rover;
        let mut force = Vec2::zeros();
        let mut torque = R::ZERO;
        let mut count = 0;
        let mut elastic = R::ZERO;
        let mut live = 0u32;
        for (k, hists) in self.rover.wall_contacts.chunks_exact_mut(3).enumerate() {
            let c = r.corner(k);
            for (wall, hist) in Wall::ALL.into_iter().zip(hists) {
                let Some(geom) = corner_wall(&c, r.corner_radius, &r.pos, wall, self.p.width)
                else {
                    continue;
                };
                if geom.overlap > r.corner_radius {
                    return Err(StepError::Penetration { body: Body::Rover });
                }
                let bit = 1 << (k * 3 + wall.index() as usize);
                if r.wall_live & bit == 0 {
                    *hist = ContactHistory::NEW;
                }
                live |= bit;
                let out = r.wall_contact(&geom, hist, dt);
                force += out.force_on_i;
                torque += out.torque_on_i;
                elastic += out.elastic_energy;
                count += 1;
            }
        }
        self.rover.wall_live = live;
        Ok((force, torque, count, elastic))
    }

    /// Call `f(i, partner, overlap)` for every geometric overlap: sphere–sphere pairs
    /// with i < j (from the neighbour list when it is valid, by testing every pair when
    /// it is not, e.g. before the first step), then walls.
    pub fn for_each_overlap(&self, mut f: impl FnMut(usize, Partner, R)) {
        let g = &self.grains;
        let n = g.len();
        let active = |i: usize| g.active.get(i).copied().unwrap_or(false);
        for (i, (pi, ri)) in g.pos.iter().zip(&g.radius).take(n).enumerate() {
            if !active(i) {
                continue;
            }
            let mut pair = |j: usize| {
                if let (Some(pj), Some(rj)) = (g.pos.get(j), g.radius.get(j))
                    && active(j)
                {
                    let overlap = *ri + *rj - crate::math::norm(&(*pi - *pj));
                    if overlap > R::ZERO {
                        f(i, Partner::Sphere(j as u32), overlap);
                    }
                }
            };
            if self.neighbours.is_valid() {
                for &j in self.neighbours.partners(i) {
                    pair(j as usize);
                }
            } else {
                for j in i + 1..n {
                    pair(j);
                }
            }
            for wall in Wall::ALL {
                let gap = wall.gap(pi, self.p.width);
                if *ri - gap > R::ZERO {
                    f(i, Partner::Wall(wall.index()), *ri - gap);
                }
            }
        }
    }

    /// Mirror the sphere state about the box's centre line, x → W − x: v_x, the
    /// spin, F_x and the torque change sign, and so do each contact's tangential spring
    /// (t = ẑ × n maps to −t) and rolling moment; left and right wall contacts swap.
    /// Used to test mirror symmetry.
    ///
    /// # Errors
    /// [`crate::rover::RoverError::Placed`] if a rover is placed (mirror the bed before placing it).
    pub fn mirror_x(&mut self) -> Result<(), ParamError> {
        if self.rover.enabled {
            return Err(ParamError::Rover(crate::rover::RoverError::Placed));
        }
        let w = self.p.width;
        self.neighbours.invalidate();
        let g = &mut self.grains;
        let n = g.len();
        for ((((p, v), om), f), t) in g
            .pos
            .iter_mut()
            .zip(g.vel.iter_mut())
            .zip(g.omega.iter_mut())
            .zip(g.force.iter_mut())
            .zip(g.torque.iter_mut())
            .take(n)
        {
            p.x = w - p.x;
            v.x = -v.x;
            *om = -*om;
            f.x = -f.x;
            *t = -*t;
        }
        let (left, right) = (Partner::Wall(1).code(), Partner::Wall(2).code());
        self.contacts.for_each_entry_mut(|partner, history| {
            history.tangential.spring = -history.tangential.spring;
            history.rolling.moment = -history.rolling.moment;
            if partner == left {
                right
            } else if partner == right {
                left
            } else {
                partner
            }
        });
        Ok(())
    }

    /// Borrow the contact store's history for (owner, partner) if the contact is live.
    pub fn history(&self, owner: usize, partner: Partner) -> Option<ContactHistory<R>> {
        self.contacts
            .entries(owner)
            .find(|s| s.partner == partner.code())
            .map(|s| s.history)
    }
}

/// `job` over the first `n` spheres of `g`, split into `chunks` runs run by `exec`, the
/// runs' results folded in index order from `start` (one run: no split, nothing stored).
fn over_runs<R: Real, T: Copy + Send, P: Parallel, const N: usize>(
    g: &mut Grains<R, N>,
    props: &[MassProperties<R>],
    n: usize,
    (exec, chunks): (&P, usize),
    start: T,
    job: impl Fn(&mut SphereRun<'_, R>) -> T + Sync,
    fold: impl Fn(T, T) -> T,
) -> T {
    if chunks <= 1 {
        return fold(start, job(&mut SphereRun::of(g, props, n)));
    }
    let mut results = [start; MAX_CHUNKS];
    let used = {
        let mut runs = sphere_runs(g, props, n, chunks);
        let mut items = heapless::Vec::<_, MAX_CHUNKS>::new();
        for (run, res) in runs.iter_mut().zip(results.iter_mut()) {
            let _ = items.push((run, res));
        }
        exec.run(&mut items, |_, (run, res)| **res = job(run));
        items.len()
    };
    results.iter().take(used).fold(start, |a, r| fold(a, *r))
}

/// The first `n` spheres of `g` in `chunks` runs of (nearly) equal length (at least one,
/// at most [`MAX_CHUNKS`]).
fn sphere_runs<'a, R: Real, const N: usize>(
    g: &'a mut Grains<R, N>,
    props: &'a [MassProperties<R>],
    n: usize,
    chunks: usize,
) -> heapless::Vec<SphereRun<'a, R>, MAX_CHUNKS> {
    let t = chunks.clamp(1, MAX_CHUNKS);
    let mut runs = heapless::Vec::new();
    let mut rest = SphereRun::of(g, props, n);
    for c in 1..t {
        let len = c * n / t - rest.lo;
        let (run, later) = rest.split(len);
        let _ = runs.push(run);
        rest = later;
    }
    let _ = runs.push(rest);
    runs
}

impl<R: Real, const N: usize, const K: usize, const C: usize, const M: usize> Default
    for World<R, N, K, C, M>
{
    fn default() -> Self {
        Self::new()
    }
}
