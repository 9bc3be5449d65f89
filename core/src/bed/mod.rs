//! Bed preparation (DESIGN §2.4): a seeded jittered lattice of polydisperse spheres,
//! settled under a preparation gravity until the kinetic energy per sphere falls below
//! a threshold, then switched to the scenario gravity and relaxed briefly.
//!
//! Generation is a pure function of the parameters and the seed. A settled bed is saved
//! to bytes and loaded back with [`save`] and [`load`] ([`file`](mod@file): postcard records, no
//! allocator).

use core::fmt;
use core::num::NonZeroU32;

use rand_core::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

use crate::contact::damping::DampingModel;
use crate::error::{Capacity, CapacityError, ParamError, SetupError, StepError};
use crate::material::Material;
use crate::math::{Real, Vec2, lit};
use crate::range::{Range, RangeError};
use crate::world::{GRAVITY, TimeStep, World, WorldConfig};

/// Mean sphere radius r̄ of a bed's (fine) sand: the study's 0.63 mm and coarse-grained
/// stand-ins for it, from 0.05 mm (fine sand) to 5 mm (pebbles a centimetre across, a
/// fifth of the rover's side) (DESIGN §2.8).
pub static MEAN_RADIUS: Range = Range::closed("mean sphere radius r̄", "m", 5.0e-5, 5.0e-3);
/// Relative spread of the radii, uniform in r̄(1 ± spread): the study's ±10 %, at most
/// ±30 % (the engine's own rule stops below ±50 %).
pub static RADIUS_SPREAD: Range = Range::closed("radius spread", "", 0.0, 0.3);
/// Width W of the bed's box: a few rover sides up to 2 m; the rover's swept circle
/// must also fit.
pub static BED_WIDTH: Range = Range::closed("bed width W", "m", 0.02, 2.0);
/// Depth of a bed in spheres per lattice column (its spheres over the columns of each
/// layer's lattice, the fine layer and the substrate added): a bed under three spheres
/// deep leaves the rover on the box's floor, a rigid-ground hop reported as one on sand.
pub static BED_DEPTH: Range = Range::closed(
    "bed depth (spheres per lattice column)",
    "",
    3.0,
    f64::INFINITY,
);
/// Radius factor F of a graded bed's coarse substrate (the study's 3 and 4): up to 10,
/// and above (1 + spread)/(1 − spread) so that the species stay apart (the engine's rule).
pub static SUBSTRATE_GRAIN: Range = Range::open_low("substrate grain factor F", "", 1.0, 10.0);
/// Settling time limits of a bed (minimum and maximum): up to 10 s (the study's 20 ms
/// and 2 s).
pub static SETTLE_TIME: Range = Range::closed("bed settling time", "s", 0.0, 10.0);
/// Relaxation of a bed under the ramp to the scenario gravity: up to 10 s (8 s per metre
/// of lattice depth; 0.64 s for the study's bed).
pub static RELAX_TIME: Range = Range::closed("bed relaxation time", "s", 0.0, 10.0);
/// Steps of a bed's preparation: its settling phases (two for a graded bed) at their
/// maximum time and its relaxation, over Δt. The bound keeps every preparation finite.
pub static BED_STEPS: Range = Range::closed(
    "bed preparation steps ((settling phases × maximum settling time + relaxation time) / Δt)",
    "",
    1.0,
    2.0e7,
);

pub mod file;
pub use file::{
    BED_FORMAT_VERSION, GRADED_BED_FORMAT_VERSION, LAW_BED_FORMAT_VERSION, load, load_converted,
    save,
};

/// Parameters of a bed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct BedParams {
    /// Number of spheres.
    pub count: u32,
    /// Box width W (m).
    pub width: f64,
    /// Mean sphere radius r (m).
    pub mean_radius: f64,
    /// Relative radius spread: radii uniform in r (1 ± spread).
    pub radius_spread: f64,
    /// Sand material.
    pub sand: Material,
    /// Wall material.
    pub wall: Material,
    /// Restitution-to-damping mapping.
    pub damping: DampingModel,
    /// Time step rule.
    pub time_step: TimeStep,
    /// Space above the initial lattice before spheres count as ejecta (m).
    pub headroom: f64,
    /// Seed of the generator.
    pub seed: u64,
    /// Gravity while settling (m/s²).
    pub prep_gravity: f64,
    /// Scenario gravity after settling (m/s²).
    pub gravity: f64,
    /// Settled when the mean kinetic energy per sphere < this × m̄ g_prep r̄.
    pub settle_energy_ratio: f64,
    /// Minimum settling time (s).
    pub min_settle_time: f64,
    /// Give up settling after this time (s).
    pub max_settle_time: f64,
    /// Relaxation time under the scenario gravity (s).
    pub relax_time: f64,
    /// Graded bed: radius factor F of the coarse substrate under a fine surface layer
    /// (1 = a uniform bed, the default). Substrate spheres have radius F × the fine radius
    /// and the similarity-scaled sand [`Material::coarse_grained`]; see
    /// [`Self::with_coarse_substrate`].
    #[serde(default = "unit", skip_serializing_if = "is_unit")]
    pub substrate_grain: f64,
    /// Graded bed: number of fine spheres in the surface layer; the other `count −
    /// surface_count` are the substrate. Ignored (must be 0) in a uniform bed.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub surface_count: u32,
    /// Graded bed: width of the fine surface layer (m), centred in the box; the substrate
    /// fills the box around and below it. 0 (the default) spans the whole width.
    #[serde(default, skip_serializing_if = "is_zero_f64")]
    pub surface_width: f64,
    /// Graded bed with a narrower surface layer (`surface_width` > 0): inlay the fine layer
    /// in a pocket of the substrate, whose top rows rise beside it as shoulders to its
    /// height, instead of laying it on the substrate as a plateau with free edges. The
    /// shoulder spheres come out of the `count − surface_count` substrate spheres.
    #[serde(default, skip_serializing_if = "is_false")]
    pub surface_inlaid: bool,
    /// Graded bed: pour the fine layer onto the settled substrate to a level top instead of
    /// lowering it as a block of equal rows. Each column of the layer's lattice is filled
    /// from the substrate under it up to one common height, so deeper where the substrate
    /// is low: the layer's top does not copy the substrate's waves (a coarse diameter high
    /// in a loose coarse lattice).
    #[serde(default, skip_serializing_if = "is_false")]
    pub surface_level: bool,
}

fn unit() -> f64 {
    1.0
}
fn is_unit(x: &f64) -> bool {
    *x == 1.0
}
fn is_zero(x: &u32) -> bool {
    *x == 0
}
fn is_zero_f64(x: &f64) -> bool {
    *x == 0.0
}
fn is_false(x: &bool) -> bool {
    !*x
}

impl BedParams {
    /// A bed of `count` spheres of the study's sand (DESIGN §2.7) in a box `width` wide.
    pub fn new(count: u32, width: f64, friction: f64, rolling_friction: f64, seed: u64) -> Self {
        let sand = Material::sand(friction, rolling_friction);
        let mut p = BedParams {
            count,
            width,
            mean_radius: 6.3e-4,
            radius_spread: 0.1,
            sand,
            wall: sand,
            damping: DampingModel::Seed,
            time_step: TimeStep::RayleighFraction(0.15),
            headroom: 0.12,
            seed,
            prep_gravity: 9.81,
            gravity: 1.0e-4,
            settle_energy_ratio: 1.0e-4,
            min_settle_time: 0.02,
            max_settle_time: 2.0,
            relax_time: 0.05,
            substrate_grain: 1.0,
            surface_count: 0,
            surface_width: 0.0,
            surface_inlaid: false,
            surface_level: false,
        };
        p.relax_time = p.default_relax_time();
        p
    }

    /// Relaxation time long enough for the gravity ramp to unload the bed quasi-statically:
    /// 8 s per metre of lattice depth, at least 50 ms (0.27 s for 2 000 spheres in 0.12 m,
    /// 0.64 s for the study's bed). The bed's slowest (acoustic) mode has a period that grows
    /// with its depth; a ramp much faster than it launches the whole bed upward (measured
    /// with 2 000 spheres: 50 ms leaves 3·10⁻¹¹ J per sphere and 1 cm/s at the top, 200 ms
    /// leaves 7·10⁻¹⁴ J and 0.3 mm/s).
    pub fn default_relax_time(&self) -> f64 {
        match self.lattice() {
            Ok(l) => (8.0 * l.top).max(0.05),
            Err(_) => 0.05,
        }
    }

    /// The same bed with spheres `factor` times larger (coarse-graining): the mean radius
    /// is scaled, everything else (material, spread, count, width) kept, and the relaxation
    /// time recomputed for the deeper lattice ([`Self::default_relax_time`]).
    ///
    /// # Examples
    /// ```
    /// let p = hop_core::bed::BedParams::new(1000, 0.16, 0.5, 0.2, 0).with_coarse_grain(2.5);
    /// assert!((p.mean_radius - 2.5 * 6.3e-4).abs() < 1e-12);
    /// assert_eq!(p.relax_time, p.default_relax_time());
    /// ```
    #[must_use]
    pub fn with_coarse_grain(mut self, factor: f64) -> Self {
        self.mean_radius *= factor;
        self.relax_time = self.default_relax_time();
        self
    }

    /// A graded bed: the same bed with its lowest `count − surface_count` spheres replaced
    /// by a substrate of spheres `factor` times larger (similarity-scaled sand,
    /// [`Material::coarse_grained`]), under a surface layer of `surface_count` spheres of
    /// the fine sand; the rover meets fine sand, the depth below costs fewer spheres. The
    /// relaxation time is recomputed for the lattice's depth.
    ///
    /// # Examples
    /// ```
    /// let p = hop_core::bed::BedParams::new(1400, 0.16, 0.5, 0.2, 0).with_coarse_substrate(3.0, 800);
    /// assert_eq!((p.substrate_grain, p.surface_count), (3.0, 800));
    /// assert_eq!(p.world_config().unwrap().coarse_grain, 3.0);
    /// ```
    #[must_use]
    pub fn with_coarse_substrate(mut self, factor: f64, surface_count: u32) -> Self {
        self.substrate_grain = factor;
        self.surface_count = surface_count;
        self.relax_time = self.default_relax_time();
        self
    }

    /// True for a graded bed (coarse substrate under a fine surface layer).
    pub fn is_graded(&self) -> bool {
        self.substrate_grain != 1.0
    }

    /// The study's full bed: 16 081 spheres, 0.40 m wide (DESIGN §2.7).
    pub fn paper(friction: f64, rolling_friction: f64, seed: u64) -> Self {
        Self::new(16_081, 0.40, friction, rolling_friction, seed)
    }

    /// A 256-sphere patch (the on-target settle), 16 sphere diameters wide.
    pub fn patch256(friction: f64, rolling_friction: f64, seed: u64) -> Self {
        let mut p = Self::new(256, 0.0, friction, rolling_friction, seed);
        p.width = 16.0 * 2.0 * p.mean_radius * (1.0 + p.radius_spread) * 1.02;
        p.headroom = 0.01;
        // A short relaxation keeps the on-target run bounded; this bed checks bit-identity
        // between host and target, it is not a production bed.
        p.relax_time = 0.005;
        p
    }

    /// Check every quantity of the bed against its physical range (DESIGN §2.8): the sand
    /// and wall materials, mean radius, spread, width, depth, substrate factor, gravities,
    /// time step, settling and relaxation times, and the preparation's step count. Stricter
    /// than the rules [`build_bed`] applies, which state what the engine can build.
    ///
    /// # Errors
    /// [`ParamError::OutOfRange`] for the first quantity outside its range, or the
    /// engine's own [`ParamError`] for an inconsistent bed.
    pub fn check_ranges(&self) -> Result<(), ParamError> {
        self.sand.check_ranges()?;
        self.wall.check_ranges()?;
        MEAN_RADIUS.check(self.mean_radius)?;
        RADIUS_SPREAD.check(self.radius_spread)?;
        BED_WIDTH.check(self.width)?;
        if self.is_graded() {
            SUBSTRATE_GRAIN.check(self.substrate_grain)?;
        }
        GRAVITY.check(self.prep_gravity)?;
        GRAVITY.check(self.gravity)?;
        self.time_step.check_range()?;
        SETTLE_TIME.check(self.min_settle_time)?;
        SETTLE_TIME.check(self.max_settle_time)?;
        RELAX_TIME.check(self.relax_time)?;
        let l = self.lattice()?;
        BED_DEPTH.check(l.depth())?;
        self.preparation_steps(self.world_config()?.dt()?)?;
        Ok(())
    }

    /// Steps of the preparation at time step `dt`, checked against [`BED_STEPS`].
    fn preparation_steps(&self, dt: f64) -> Result<f64, RangeError> {
        let phases = if self.is_graded() { 2.0 } else { 1.0 };
        BED_STEPS.check(libm::ceil(
            (phases * self.max_settle_time + self.relax_time) / dt,
        ))
    }

    /// The world configuration of this bed (domain height from the lattice plus headroom).
    ///
    /// # Errors
    /// Invalid sizes.
    pub fn world_config(&self) -> Result<WorldConfig, ParamError> {
        let l = self.lattice()?;
        Ok(WorldConfig {
            sand: self.sand,
            wall: self.wall,
            damping: self.damping,
            width: self.width,
            height: l.top + self.headroom,
            gravity: self.prep_gravity,
            min_radius: self.mean_radius * (1.0 - self.radius_spread),
            max_radius: self.mean_radius * (1.0 + self.radius_spread),
            time_step: self.time_step,
            max_speed: 50.0,
            coarse_grain: self.substrate_grain,
        })
    }

    fn lattice(&self) -> Result<Lattice, ParamError> {
        if !(self.mean_radius.is_finite() && self.mean_radius > 0.0) {
            return Err(ParamError::Radius);
        }
        if !(self.radius_spread.is_finite() && (0.0..0.5).contains(&self.radius_spread)) {
            return Err(ParamError::RadiusSpread);
        }
        if self.count == 0 {
            return Err(ParamError::SphereCount);
        }
        if !(self.headroom.is_finite() && self.headroom >= 0.0) {
            return Err(ParamError::DomainHeight);
        }
        for t in [self.prep_gravity, self.gravity] {
            if !(t.is_finite() && t >= 0.0) {
                return Err(ParamError::Gravity);
            }
        }
        for t in [
            self.settle_energy_ratio,
            self.min_settle_time,
            self.max_settle_time,
            self.relax_time,
        ] {
            if !(t.is_finite() && t >= 0.0) {
                return Err(ParamError::Threshold);
            }
        }
        if !(self.prep_gravity > 0.0 && self.settle_energy_ratio > 0.0) {
            return Err(ParamError::Threshold);
        }
        let (substrate_count, surface_count) = if self.is_graded() {
            let f = self.substrate_grain;
            let spread = (1.0 + self.radius_spread) / (1.0 - self.radius_spread);
            if !(f.is_finite()
                && f > spread
                && self.surface_count >= 1
                && self.surface_count < self.count)
            {
                return Err(ParamError::CoarseGrain);
            }
            (self.count - self.surface_count, self.surface_count)
        } else {
            if self.surface_count != 0 || self.surface_width != 0.0 {
                return Err(ParamError::CoarseGrain);
            }
            (0, self.count)
        };
        let full_width = self.surface_width == 0.0;
        if !(full_width
            || (self.surface_width.is_finite()
                && self.surface_width > 0.0
                && self.surface_width < self.width))
        {
            return Err(ParamError::CoarseGrain);
        }
        if self.surface_inlaid && full_width {
            // Nothing to inlay into: a wall-to-wall layer has no shoulders.
            return Err(ParamError::CoarseGrain);
        }
        if self.surface_level && !self.is_graded() {
            // A uniform bed has no substrate to pour onto.
            return Err(ParamError::CoarseGrain);
        }
        if substrate_count == 0 {
            let fine = Layer::new(0.0, self.width, self.mean_radius, self.radius_spread)?;
            let surface = fine.with_rows(surface_count, 0.0);
            let top = surface.top() + surface.pitch_y;
            return Ok(Lattice {
                surface,
                substrate: None,
                shoulders: None,
                top,
            });
        }
        let coarse = Layer::new(
            0.0,
            self.width,
            self.substrate_grain * self.mean_radius,
            self.radius_spread,
        )?;
        // The substrate fills whole rows from the floor; the fine layer lies on top of it,
        // centred, `surface_width` wide (or the whole width). It is placed on the lattice's
        // top and lowered onto the settled substrate before it settles itself
        // (`build_bed`).
        let (x0, w) = if full_width {
            (0.0, self.width)
        } else {
            (0.5 * (self.width - self.surface_width), self.surface_width)
        };
        let fine = Layer::new(x0, w, self.mean_radius, self.radius_spread)?;
        let fine_rows = surface_count.div_ceil(fine.columns.get());
        // An inlaid layer: the substrate's columns clear of the pocket (whole lattice
        // cells outside it) carry shoulder rows, as many as make the layer's height.
        let shoulders = if self.surface_inlaid {
            let per_side = NonZeroU32::new(libm::floor(x0 / coarse.pitch_x) as u32);
            let height = fine_rows as f64 * fine.pitch_y;
            let rows = (libm::round(height / coarse.pitch_y) as u32).max(1);
            let count = per_side.and_then(|p| p.get().checked_mul(rows)?.checked_mul(2));
            let needed = count.and_then(|n| n.checked_add(coarse.columns.get()));
            match (per_side, count, needed) {
                (Some(per_side), Some(count), Some(needed)) if substrate_count >= needed => {
                    Some((per_side, rows, count))
                }
                // No room beside the pocket, or not a full substrate row under it.
                _ => return Err(ParamError::CoarseGrain),
            }
        } else {
            None
        };
        let shoulder_count = shoulders.map_or(0, |(_, _, n)| n);
        let mut substrate = coarse.with_rows(substrate_count - shoulder_count, 0.0);
        substrate.balanced = true;
        let floor = substrate.top();
        let shoulders = shoulders.map(|(per_side, rows, count)| {
            let side = Layer {
                count: count / 2,
                columns: per_side,
                rows,
                y0: floor,
                ..substrate
            };
            let right_x0 = substrate.x0
                + f64::from(substrate.columns.get().saturating_sub(per_side.get()))
                    * substrate.pitch_x;
            [
                side,
                Layer {
                    x0: right_x0,
                    ..side
                },
            ]
        });
        let mut surface = fine.with_rows(surface_count, floor);
        surface.balanced = true;
        let shoulder_top = shoulders.as_ref().map_or(0.0, |[l, _]| l.top());
        let top = surface.top().max(shoulder_top) + surface.pitch_y;
        Ok(Lattice {
            surface,
            substrate: Some(substrate),
            shoulders,
            top,
        })
    }
}

/// The spheres' starting positions: a fine layer on top of an optional coarse one, and,
/// for an inlaid fine layer, the substrate's shoulders left and right of it.
struct Lattice {
    surface: Layer,
    substrate: Option<Layer>,
    shoulders: Option<[Layer; 2]>,
    top: f64,
}

impl Lattice {
    /// Spheres per lattice column, the surface layer's and the substrate's added
    /// ([`BED_DEPTH`]).
    fn depth(&self) -> f64 {
        let per_column = |l: &Layer| f64::from(l.count) / f64::from(l.columns.get());
        per_column(&self.surface) + self.substrate.as_ref().map_or(0.0, per_column)
    }
}

/// `count` spheres of mean radius `mean_radius` on lattice sites in rows from `y0` up,
/// in columns from `x0`.
#[derive(Clone, Copy)]
struct Layer {
    count: u32,
    mean_radius: f64,
    x0: f64,
    columns: NonZeroU32,
    pitch_x: f64,
    pitch_y: f64,
    rows: u32,
    y0: f64,
    /// Fill a partial last row from the walls inwards (graded beds) instead of from the
    /// left (uniform beds, as they always were).
    balanced: bool,
}

impl Layer {
    fn new(x0: f64, width: f64, mean_radius: f64, spread: f64) -> Result<Self, ParamError> {
        let r_max = mean_radius * (1.0 + spread);
        let pitch = 2.0 * r_max * 1.02;
        if !(width.is_finite() && width >= 2.0 * pitch) {
            return Err(ParamError::BoxWidth);
        }
        let columns =
            NonZeroU32::new(libm::floor(width / pitch) as u32).ok_or(ParamError::BoxWidth)?;
        Ok(Layer {
            count: 0,
            mean_radius,
            x0,
            columns,
            pitch_x: width / f64::from(columns.get()),
            pitch_y: pitch,
            rows: 0,
            y0: 0.0,
            balanced: false,
        })
    }

    fn with_rows(&self, count: u32, y0: f64) -> Self {
        Layer {
            count,
            rows: count.div_ceil(self.columns.get()),
            y0,
            ..*self
        }
    }

    fn top(&self) -> f64 {
        self.y0 + self.rows as f64 * self.pitch_y
    }

    fn site(&self, row: u32, col: u32) -> (f64, f64) {
        (
            self.x0 + (col as f64 + 0.5) * self.pitch_x,
            self.y0 + 0.5 * self.pitch_y + row as f64 * self.pitch_y,
        )
    }

    /// Sites in placement order: row by row; a partial last row from the left, or, if
    /// `balanced`, from the walls inwards alternately so that it stays left–right balanced.
    fn for_each_site(
        &self,
        mut f: impl FnMut(f64, f64) -> Result<(), BedError>,
    ) -> Result<(), BedError> {
        let columns = self.columns.get();
        let full_rows = self.count / self.columns;
        for row in 0..full_rows {
            for col in 0..columns {
                let (x, y) = self.site(row, col);
                f(x, y)?;
            }
        }
        let left = self.count % self.columns;
        for k in 0..left {
            let col = if !self.balanced {
                k
            } else if k % 2 == 0 {
                k / 2
            } else {
                columns - 1 - k / 2
            };
            let (x, y) = self.site(full_rows, col);
            f(x, y)?;
        }
        Ok(())
    }
}

/// What preparing a bed did and what it gave.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct BedReport {
    /// Steps spent settling under the preparation gravity.
    pub settle_steps: u64,
    /// Steps spent relaxing under the scenario gravity.
    pub relax_steps: u64,
    /// Mean kinetic energy per sphere at the end of settling (J).
    pub settle_energy: f64,
    /// The threshold it had to fall below (J).
    pub energy_threshold: f64,
    /// Statistics of the final bed.
    pub stats: BedStats,
}

/// Geometry of a bed.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct BedStats {
    /// Mean height of the free surface (m): the average over columns one mean diameter
    /// wide of the highest sphere top.
    pub surface: f64,
    /// 2-D area fraction of sphere cross-sections in the bulk window (away from floor,
    /// walls and surface by 3 mean radii), counting spheres by centre.
    pub area_fraction: f64,
    /// Largest overlap over the mean radius.
    pub max_overlap_ratio: f64,
    /// Mean kinetic energy per active sphere (J).
    pub energy_per_sphere: f64,
    /// Active spheres.
    pub spheres: u32,
}

/// Failure to prepare, save or load a bed.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum BedError {
    /// Bad parameters or a capacity too small for the bed.
    Setup(SetupError),
    /// The simulation failed.
    Step(StepError),
    /// The kinetic energy did not fall below the threshold within the maximum time.
    NotSettled {
        /// Mean kinetic energy per sphere when giving up (J).
        energy: f64,
    },
    /// The bytes are not a saved bed of this precision and capacity (bad magic/version,
    /// truncated, or inconsistent records).
    Decode,
    /// The output buffer is too small.
    BufferTooSmall,
}

impl From<SetupError> for BedError {
    fn from(e: SetupError) -> Self {
        BedError::Setup(e)
    }
}
impl From<ParamError> for BedError {
    fn from(e: ParamError) -> Self {
        BedError::Setup(SetupError::Param(e))
    }
}
impl From<StepError> for BedError {
    fn from(e: StepError) -> Self {
        BedError::Step(e)
    }
}

impl fmt::Display for BedError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BedError::Setup(e) => write!(f, "bed set-up: {e}"),
            BedError::Step(e) => write!(f, "bed simulation: {e}"),
            BedError::NotSettled { energy } => write!(
                f,
                "bed did not settle (kinetic energy per sphere {energy:e} J)"
            ),
            BedError::Decode => {
                f.write_str("not a valid saved bed for this precision and capacity")
            }
            BedError::BufferTooSmall => f.write_str("buffer too small for the bed"),
        }
    }
}

impl core::error::Error for BedError {}

/// Uniform deviate in [0, 1) from the top 53 bits.
fn uniform(rng: &mut Xoshiro256PlusPlus) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Configure `world` and fill it with the bed's lattice of spheres (not yet settled).
///
/// # Errors
/// Invalid parameters or capacities.
pub fn place_lattice<R: Real, const N: usize, const K: usize, const C: usize>(
    world: &mut World<R, N, K, C>,
    params: &BedParams,
) -> Result<(), BedError> {
    let cfg = params.world_config()?;
    let l = params.lattice()?;
    if params.count as usize > N {
        return Err(SetupError::Capacity(CapacityError {
            what: Capacity::Particles,
            limit: N as u32,
        })
        .into());
    }
    world.configure(&cfg)?;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(params.seed);
    // The fine surface layer first: contact histories live with the lower index, so the
    // fine spheres keep those of their (few) coarse neighbours, and a coarse sphere, which
    // can touch a dozen fine ones, keeps only its coarse neighbours'.
    place_layer(world, &l.surface, params.radius_spread, &mut rng)?;
    if let Some(substrate) = &l.substrate {
        place_layer(world, substrate, params.radius_spread, &mut rng)?;
    }
    for side in l.shoulders.iter().flatten() {
        place_layer(world, side, params.radius_spread, &mut rng)?;
    }
    Ok(())
}

fn place_layer<R: Real, const N: usize, const K: usize, const C: usize>(
    world: &mut World<R, N, K, C>,
    l: &Layer,
    spread: f64,
    rng: &mut Xoshiro256PlusPlus,
) -> Result<(), BedError> {
    let r_max = l.mean_radius * (1.0 + spread);
    let slack_x = 0.5 * (l.pitch_x - 2.0 * r_max);
    l.for_each_site(|x, y| {
        let radius = l.mean_radius * (1.0 + spread * (2.0 * uniform(rng) - 1.0));
        let jitter = slack_x * (2.0 * uniform(rng) - 1.0);
        world.add_sphere(Vec2::new(lit(x + jitter), lit(y)), lit(radius))?;
        Ok(())
    })
}

/// Steps between kinetic-energy checks while settling.
const CHECK_EVERY: u64 = 200;

/// Put the surface layer's spheres (the first ones) back on their lattice sites, at rest:
/// the sites are replayed from the seed, so nothing is stored.
fn hold_surface<R: Real, const N: usize, const K: usize, const C: usize>(
    world: &mut World<R, N, K, C>,
    l: &Layer,
    params: &BedParams,
) -> Result<(), BedError> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(params.seed);
    let spread = params.radius_spread;
    let r_max = l.mean_radius * (1.0 + spread);
    let slack_x = 0.5 * (l.pitch_x - 2.0 * r_max);
    let mut k = 0usize;
    let g = world.grains_mut();
    l.for_each_site(|x, y| {
        let _radius = uniform(&mut rng);
        let jitter = slack_x * (2.0 * uniform(&mut rng) - 1.0);
        if let (Some(p), Some(v), Some(w)) =
            (g.pos.get_mut(k), g.vel.get_mut(k), g.omega.get_mut(k))
        {
            *p = Vec2::new(lit(x + jitter), lit(y));
            *v = Vec2::zeros();
            *w = R::ZERO;
        }
        k += 1;
        Ok(())
    })
}

/// Prepare a bed in `world`: lattice, settle under the preparation gravity, switch to
/// the scenario gravity and relax.
///
/// # Errors
/// Invalid parameters, a simulation failure, or no settling within the maximum time.
pub fn build_bed<R: Real, const N: usize, const K: usize, const C: usize>(
    world: &mut World<R, N, K, C>,
    params: &BedParams,
) -> Result<BedReport, BedError> {
    build_bed_with_progress(world, params, &mut |_, _| {})
}

/// [`build_bed`], calling `progress(simulated_time, energy_per_sphere)` at every check.
///
/// # Errors
/// As [`build_bed`].
pub fn build_bed_with_progress<R: Real, const N: usize, const K: usize, const C: usize>(
    world: &mut World<R, N, K, C>,
    params: &BedParams,
    progress: &mut dyn FnMut(f64, f64),
) -> Result<BedReport, BedError> {
    place_lattice(world, params)?;
    let dt = world.dt().to_f64();
    params
        .preparation_steps(dt)
        .map_err(|e| BedError::Setup(e.into()))?;
    let species_threshold = |scale: f64| {
        let r = scale * params.mean_radius;
        let mass = 4.0 / 3.0 * core::f64::consts::PI * r * r * r * params.sand.density / scale;
        params.settle_energy_ratio * mass * params.prep_gravity * r
    };
    let threshold = species_threshold(1.0);
    let min_steps = libm::ceil(params.min_settle_time / dt) as u64;
    let max_steps = libm::ceil(params.max_settle_time / dt) as u64;
    if params.is_graded() {
        // A graded bed settles in two phases. First the substrate, with the fine layer
        // held at its lattice sites above it: in the loose initial lattice the
        // substrate's pores are wider than a fine sphere, and a free fine layer would rain
        // into them. Then the fine layer, still a lattice at rest, is lowered until its
        // bottom row touches the highest substrate sphere under it (dropped from its
        // initial height it would splash into a bumpy surface), let go, and the whole bed
        // settles as a uniform one does. Settled, the substrate's pores are too small to
        // let fine spheres through (checked in tests/graded_bed.rs). With
        // `surface_level`, the fine layer is poured to a level top instead of lowered as
        // a block (`fill_to_level`).
        let l = params.lattice()?;
        let fine = params.surface_count as usize;
        let coarse = (params.count as usize).saturating_sub(fine).max(1);
        let coarse_threshold = species_threshold(params.substrate_grain);
        let start = world.steps();
        // An inlaid layer is held as a block that follows the substrate down as it
        // compacts (lowered onto it at every check): held where it was placed, it would
        // leave a gap beneath it that the shoulders beside it would fall into.
        let mut block = l.surface;
        loop {
            for _ in 0..CHECK_EVERY {
                world.step()?;
                hold_surface(world, &block, params)?;
            }
            if params.surface_inlaid {
                block.y0 = block.y0.min(floor_under(world, &block, fine));
                hold_surface(world, &block, params)?;
            }
            let energy = world.grains().kinetic_energy().to_f64() / coarse as f64;
            progress(world.time().to_f64(), energy);
            if world.steps() - start >= min_steps && energy < coarse_threshold {
                break;
            }
            if world.steps() - start >= max_steps {
                return Err(BedError::NotSettled { energy });
            }
        }
        let s = &l.surface;
        if params.surface_level {
            fill_to_level(world, s, params)?;
            return finish_settling(world, params, progress, threshold, min_steps, max_steps);
        }
        if params.surface_inlaid {
            // Already resting on the substrate, confined by the shoulders.
            return finish_settling(world, params, progress, threshold, min_steps, max_steps);
        }
        let reach = params.substrate_grain * params.mean_radius * (1.0 + params.radius_spread);
        let (x_lo, x_hi) = (
            s.x0 - reach,
            s.x0 + f64::from(s.columns.get()) * s.pitch_x + reach,
        );
        let g = &world.grains();
        let mut floor = 0.0f64;
        for i in fine..g.len() {
            if let (Some(p), Some(r)) = (g.pos.get(i), g.radius.get(i)) {
                let (x, y) = (p.x.to_f64(), p.y.to_f64());
                if (x_lo..=x_hi).contains(&x) {
                    floor = floor.max(y + r.to_f64());
                }
            }
        }
        let lowered = Layer { y0: floor, ..*s };
        hold_surface(world, &lowered, params)?;
    }
    finish_settling(world, params, progress, threshold, min_steps, max_steps)
}

/// Stream of the generator that jitters a level-filled layer (independent of the lattice's).
const LEVEL_FILL_STREAM: u64 = 0x6c65_7665_6c5f_6669;

/// The lowest centre height a sphere of radius ≤ `r_max` may take in the column centred at
/// `x` (jittered by up to ±`slack`) without overlapping a substrate sphere (index ≥ `fine`)
/// or the floor.
fn column_base<R: Real, const N: usize, const K: usize, const C: usize>(
    world: &World<R, N, K, C>,
    fine: usize,
    x: f64,
    slack: f64,
    r_max: f64,
) -> f64 {
    let g = &world.grains();
    let mut base = r_max;
    for (p, r) in g.pos.iter().zip(&g.radius).take(g.len()).skip(fine) {
        let (xs, ys, reach) = (p.x.to_f64(), p.y.to_f64(), r.to_f64() + r_max);
        let dx = ((x - xs).abs() - slack).max(0.0);
        if dx < reach {
            base = base.max(ys + libm::sqrt(reach * reach - dx * dx));
        }
    }
    base
}

/// Lattice sites of a column from `base` up with pitch `pitch`, at heights ≤ `level`.
fn sites_below(base: f64, pitch: f64, level: f64) -> u64 {
    if level < base {
        0
    } else {
        libm::floor((level - base) / pitch) as u64 + 1
    }
}

/// Pour the fine layer (`layer`, the first `layer.count` spheres, still held on its lattice
/// above the settled substrate) to a level top: each of the layer's lattice columns is
/// stacked at the lattice's vertical pitch from the substrate under it (its
/// [`column_base`]), and the layer takes the `layer.count` lowest of these sites, so that
/// every column ends at the same height to within one pitch (ties at that height go to
/// the columns from the left). The spheres keep their radii, are placed at rest with a
/// seeded horizontal jitter within their column, and touch neither each other nor the
/// substrate.
///
/// # Errors
/// [`ParamError::DomainHeight`] if the level would reach the domain's top.
fn fill_to_level<R: Real, const N: usize, const K: usize, const C: usize>(
    world: &mut World<R, N, K, C>,
    layer: &Layer,
    params: &BedParams,
) -> Result<(), BedError> {
    let fine = (layer.count as usize).min(world.grains().len());
    let r_max = layer.mean_radius * (1.0 + params.radius_spread);
    let slack = 0.5 * (layer.pitch_x - 2.0 * r_max);
    let pitch = layer.pitch_y;
    let column_x = |c: u32| layer.x0 + (c as f64 + 0.5) * layer.pitch_x;
    let count_at = |world: &World<R, N, K, C>, level: f64| -> u64 {
        (0..layer.columns.get())
            .map(|c| {
                sites_below(
                    column_base(world, fine, column_x(c), slack, r_max),
                    pitch,
                    level,
                )
            })
            .sum()
    };
    // Bisect for the level at which the site count reaches `fine`:
    // count(lo) < fine ≤ count(hi).
    let mut lo = -pitch;
    let mut hi = world.height().to_f64();
    if count_at(world, hi) < fine as u64 {
        return Err(ParamError::DomainHeight.into());
    }
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if !(mid > lo && mid < hi) {
            break;
        }
        if count_at(world, mid) >= fine as u64 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    if hi + r_max >= world.height().to_f64() {
        return Err(ParamError::DomainHeight.into());
    }
    let mut at_level = (fine as u64).saturating_sub(count_at(world, lo));
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(params.seed ^ LEVEL_FILL_STREAM);
    let mut i = 0usize;
    for c in 0..layer.columns.get() {
        let x = column_x(c);
        let mut y = column_base(world, fine, x, slack, r_max);
        while y <= hi && i < fine {
            if y > lo {
                if at_level == 0 {
                    break;
                }
                at_level -= 1;
            }
            let jitter = slack * (2.0 * uniform(&mut rng) - 1.0);
            let g = world.grains_mut();
            if let (Some(p), Some(v), Some(w)) =
                (g.pos.get_mut(i), g.vel.get_mut(i), g.omega.get_mut(i))
            {
                *p = Vec2::new(lit(x + jitter), lit(y));
                *v = Vec2::zeros();
                *w = R::ZERO;
            }
            i += 1;
            y += pitch;
        }
    }
    Ok(())
}

/// The height to which a held block of fine spheres (`block`, the first `fine` spheres)
/// can come down: the highest point of the substrate spheres below its bottom (centres
/// below it) that reach under its span.
fn floor_under<R: Real, const N: usize, const K: usize, const C: usize>(
    world: &World<R, N, K, C>,
    block: &Layer,
    fine: usize,
) -> f64 {
    let (x_lo, x_hi) = (
        block.x0,
        block.x0 + f64::from(block.columns.get()) * block.pitch_x,
    );
    let g = &world.grains();
    let mut floor = 0.0f64;
    for (p, r) in g.pos.iter().zip(&g.radius).take(g.len()).skip(fine) {
        let (x, y, r) = (p.x.to_f64(), p.y.to_f64(), r.to_f64());
        let dx = (x_lo - x).max(x - x_hi).max(0.0);
        if y < block.y0 && dx < r {
            floor = floor.max(y + libm::sqrt(r * r - dx * dx));
        }
    }
    floor
}

/// The common end of [`build_bed_with_progress`]: every sphere free, settle until the
/// kinetic energy per sphere falls below `threshold`, then unload the gravity gently.
fn finish_settling<R: Real, const N: usize, const K: usize, const C: usize>(
    world: &mut World<R, N, K, C>,
    params: &BedParams,
    progress: &mut dyn FnMut(f64, f64),
    threshold: f64,
    min_steps: u64,
    max_steps: u64,
) -> Result<BedReport, BedError> {
    let dt = world.dt().to_f64();
    let start = world.steps();
    let mut settle_energy;
    loop {
        for _ in 0..CHECK_EVERY {
            world.step()?;
        }
        let n = world.grains().active_count().max(1);
        settle_energy = world.grains().kinetic_energy().to_f64() / n as f64;
        progress(world.time().to_f64(), settle_energy);
        if world.steps() - start >= min_steps && settle_energy < threshold {
            break;
        }
        if world.steps() - start >= max_steps {
            return Err(BedError::NotSettled {
                energy: settle_energy,
            });
        }
    }
    let settle_steps = world.steps();
    // Unload gently: gravity falls geometrically from the preparation value to the
    // scenario value over the first half of the relaxation (a sudden switch releases the
    // contacts' elastic energy at once and launches the surface layer), then holds.
    let relax_steps = libm::ceil(params.relax_time / dt) as u64;
    let ramp_steps = (relax_steps / 2).max(1);
    let (g0, g1) = (params.prep_gravity, params.gravity.max(0.0));
    for k in 0..relax_steps {
        let g = if k < ramp_steps && g1 > 0.0 {
            g0 * libm::pow(g1 / g0, (k + 1) as f64 / ramp_steps as f64)
        } else if k < ramp_steps {
            g0 * (1.0 - (k + 1) as f64 / ramp_steps as f64)
        } else {
            g1
        };
        world.set_gravity(lit(g))?;
        world.step()?;
    }
    world.set_gravity(lit(g1))?;
    Ok(BedReport {
        settle_steps,
        relax_steps,
        settle_energy,
        energy_threshold: threshold,
        stats: bed_stats(world, params.mean_radius),
    })
}

/// Most columns over which [`bed_stats`] and [`surface_relief`] take the surface's tops
/// (a fixed array on the stack, 4 KiB): the study's 0.40 m bed has 317 columns of one
/// mean diameter.
pub const SURFACE_COLUMNS: usize = 512;

/// Surface height, bulk area fraction, largest overlap and kinetic energy of a bed.
pub fn bed_stats<R: Real, const N: usize, const K: usize, const C: usize>(
    world: &World<R, N, K, C>,
    mean_radius: f64,
) -> BedStats {
    let g = &world.grains();
    let n = g.len();
    let width = world.width().to_f64();
    let bin = 2.0 * mean_radius;
    let bins = (libm::floor(width / bin) as usize).clamp(1, SURFACE_COLUMNS);
    let mut tops = [0.0f64; SURFACE_COLUMNS];
    let mut spheres = 0u32;
    for ((p, r), a) in g.pos.iter().zip(&g.radius).zip(&g.active).take(n) {
        if !*a {
            continue;
        }
        spheres += 1;
        let b = ((p.x.to_f64() / width * bins as f64) as usize).min(bins - 1);
        if let Some(t) = tops.get_mut(b) {
            *t = t.max(p.y.to_f64() + r.to_f64());
        }
    }
    let surface = tops.iter().take(bins).sum::<f64>() / bins as f64;
    let margin = 3.0 * mean_radius;
    let (x0, x1, y0, y1) = (margin, width - margin, margin, surface - margin);
    let mut area = 0.0;
    for ((p, r), a) in g.pos.iter().zip(&g.radius).zip(&g.active).take(n) {
        let (x, y) = (p.x.to_f64(), p.y.to_f64());
        if *a && x >= x0 && x < x1 && y >= y0 && y < y1 {
            area += core::f64::consts::PI * r.to_f64() * r.to_f64();
        }
    }
    let window = (x1 - x0).max(0.0) * (y1 - y0).max(0.0);
    let mut max_overlap = 0.0f64;
    world.for_each_overlap(|_, _, overlap| max_overlap = max_overlap.max(overlap.to_f64()));
    BedStats {
        surface,
        area_fraction: if window > 0.0 { area / window } else { 0.0 },
        max_overlap_ratio: max_overlap / mean_radius,
        energy_per_sphere: g.kinetic_energy().to_f64() / spheres.max(1) as f64,
        spheres,
    }
}

/// The free surface of a bed over a strip of its width (see [`surface_relief`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceRelief {
    /// Lowest column top in the strip (m; 0 for a column without spheres: the floor).
    pub lowest: f64,
    /// Highest column top in the strip (m).
    pub highest: f64,
    /// Mean column top (m).
    pub mean: f64,
    /// Columns in the strip.
    pub columns: u32,
}

impl SurfaceRelief {
    /// Highest minus lowest column top (m).
    pub fn relief(&self) -> f64 {
        self.highest - self.lowest
    }
}

/// The free surface of `world` over `x0 ≤ x < x1`: the top of the highest active sphere in
/// each of the columns `column` wide that tile the strip (at most 512; a last, narrower
/// column included), as `bed_stats` measures the whole width. Under the rover's footprint
/// this tells how flat the ground it is set on is. A column that holds no sphere centre
/// reads as the floor, so make `column` at least the spheres' spacing (a mean diameter
/// in a settled bed).
///
/// Returns `None` for an empty or non-finite strip or a column width ≤ 0.
pub fn surface_relief<R: Real, const N: usize, const K: usize, const C: usize>(
    world: &World<R, N, K, C>,
    x0: f64,
    x1: f64,
    column: f64,
) -> Option<SurfaceRelief> {
    if !(x0.is_finite() && x1.is_finite() && column.is_finite() && x1 > x0 && column > 0.0) {
        return None;
    }
    let columns = (libm::ceil((x1 - x0) / column) as usize).clamp(1, SURFACE_COLUMNS);
    let mut tops = [0.0f64; SURFACE_COLUMNS];
    let g = &world.grains();
    for ((p, r), a) in g.pos.iter().zip(&g.radius).zip(&g.active).take(g.len()) {
        let x = p.x.to_f64();
        if !*a || x < x0 || x >= x1 {
            continue;
        }
        let c = (((x - x0) / (x1 - x0) * columns as f64) as usize).min(columns - 1);
        if let Some(t) = tops.get_mut(c) {
            *t = t.max(p.y.to_f64() + r.to_f64());
        }
    }
    let tops = tops.get(..columns)?;
    Some(SurfaceRelief {
        lowest: tops.iter().copied().fold(f64::INFINITY, f64::min),
        highest: tops.iter().copied().fold(0.0, f64::max),
        mean: tops.iter().sum::<f64>() / columns as f64,
        columns: columns as u32,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    type W = World<f64, 400, 8, 4096>;

    fn graded() -> BedParams {
        let mut p = BedParams::new(266, 0.06, 0.5, 0.2, 7).with_coarse_substrate(3.0, 126);
        p.surface_width = 0.03;
        p.headroom = 0.01;
        p
    }

    /// The x of a layer's first `M` sites in placement order, and how many sites it has.
    fn site_xs<const M: usize>(l: &Layer) -> ([f64; M], usize) {
        let mut xs = [0.0f64; M];
        let mut k = 0;
        l.for_each_site(|x, _| {
            if let Some(v) = xs.get_mut(k) {
                *v = x;
            }
            k += 1;
            Ok(())
        })
        .unwrap();
        (xs, k)
    }

    #[test]
    fn a_graded_lattice_stacks_the_layers() {
        let l = graded().lattice().unwrap();
        let sub = l.substrate.as_ref().unwrap();
        // 140 substrate spheres: 10 full rows of 14 columns (4.24 mm pitch) from the floor.
        assert_eq!(
            (sub.columns.get(), sub.rows, sub.count, sub.y0),
            (14, 10, 140, 0.0)
        );
        // 126 fine spheres: 6 rows of 21 columns in the middle 30 mm, on the substrate's top.
        let s = &l.surface;
        assert_eq!((s.columns.get(), s.rows, s.count), (21, 6, 126));
        assert!((s.x0 - 0.015).abs() < 1e-15 && (s.y0 - sub.top()).abs() < 1e-15);
        assert!((l.top - (s.top() + s.pitch_y)).abs() < 1e-15);
        let (xs, k) = site_xs::<126>(s);
        assert_eq!(k, 126);
        assert!(xs.iter().all(|x| (0.015..0.045).contains(x)));
    }

    #[test]
    fn an_inlaid_layer_sits_between_shoulders_of_its_height() {
        // 14 substrate columns of 4.29 mm; the 30 mm pocket leaves 3 whole columns on
        // each side, and its 6 fine rows (8.48 mm) match 2 coarse rows (8.48 mm).
        let mut p = graded();
        p.count += 12;
        p.surface_inlaid = true;
        let l = p.lattice().unwrap();
        let sub = l.substrate.as_ref().unwrap();
        let [left, right] = l.shoulders.as_ref().unwrap();
        assert_eq!((sub.count, sub.rows), (140, 10));
        let s = &l.surface;
        assert!(
            (s.y0 - sub.top()).abs() < 1e-15,
            "the layer lies in the pocket"
        );
        for side in [left, right] {
            assert_eq!((side.count, side.columns.get(), side.rows), (6, 3, 2));
            assert!((side.y0 - sub.top()).abs() < 1e-15);
            assert!((side.top() - s.top()).abs() < 0.5 * side.pitch_y, "level");
        }
        // Whole lattice cells clear of the pocket: a shoulder sphere cannot reach into it.
        let r_max = 3.0 * p.mean_radius * 1.1;
        let (xl, _) = site_xs::<6>(left);
        let (xr, _) = site_xs::<6>(right);
        let slack = 0.5 * (sub.pitch_x - 2.0 * r_max);
        assert!(
            xl.iter().all(|x| x + slack + r_max <= 0.015 + 1e-12),
            "{xl:?}"
        );
        assert!(
            xr.iter().all(|x| x - slack - r_max >= 0.045 - 1e-12),
            "{xr:?}"
        );
        let mut w = W::new();
        place_lattice(&mut w, &p).unwrap();
        assert_eq!(w.grains().len(), 278);
        let mut overlaps = 0;
        w.for_each_overlap(|_, _, _| overlaps += 1);
        assert_eq!(overlaps, 0);
        // Refused: nothing to inlay into, no room beside the pocket, no full row under it.
        let mut wall_to_wall = p;
        wall_to_wall.surface_width = 0.0;
        let mut no_room = p;
        no_room.surface_width = 0.055;
        let mut no_floor = p;
        no_floor.count = 126 + 12 + 13;
        // Absurd sizes are refused, not overflowed.
        let mut huge = p;
        huge.width = 1e12;
        huge.surface_width = 0.5e12;
        for q in [wall_to_wall, no_room, no_floor, huge] {
            assert_eq!(
                q.world_config().err(),
                Some(ParamError::CoarseGrain),
                "{q:?}"
            );
        }
    }

    #[test]
    fn a_level_fill_tops_every_column_at_one_height() {
        let mut p = graded();
        p.surface_level = true;
        let l = p.lattice().unwrap();
        let s = &l.surface;
        let mut w = W::new();
        place_lattice(&mut w, &p).unwrap();
        // A substrate with a 3 mm step: its columns left of the box's middle raised.
        let fine = s.count as usize;
        for i in fine..w.grains().len() {
            if w.grains().pos[i].x < 0.03 {
                w.grains_mut().pos[i].y += 3.0e-3;
            }
        }
        let before = w.grains().pos;
        fill_to_level(&mut w, s, &p).unwrap();
        let g = &w.grains();
        assert_eq!(
            &g.pos[fine..g.len()],
            &before[fine..g.len()],
            "substrate untouched"
        );
        // Every fine sphere in one of the layer's columns; per column its count and top.
        let mut count = [0u32; 21];
        let mut top = [f64::NEG_INFINITY; 21];
        for i in 0..fine {
            let c = libm::floor((g.pos[i].x - s.x0) / s.pitch_x);
            assert!((0.0..21.0).contains(&c), "sphere {i} outside the layer");
            count[c as usize] += 1;
            top[c as usize] = top[c as usize].max(g.pos[i].y);
            assert_eq!((g.vel[i], g.omega[i]), (Vec2::zeros(), 0.0), "at rest");
        }
        assert_eq!(count.iter().sum::<u32>(), 126);
        let (lo, hi) = top
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), t| {
                (a.min(*t), b.max(*t))
            });
        assert!(
            hi - lo <= s.pitch_y + 1e-12,
            "level within one pitch: {lo}..{hi}"
        );
        // The raised half takes fewer spheres: 3 mm is 2.1 lattice pitches of 1.41 mm.
        let left: u32 = count[..10].iter().sum();
        let right: u32 = count[11..].iter().sum();
        let per_column = (right as f64 - left as f64) / 10.0;
        assert!((1.2..3.2).contains(&per_column), "{count:?}");
        // Nothing overlaps.
        let mut overlaps = 0;
        w.for_each_overlap(|_, _, _| overlaps += 1);
        assert_eq!(overlaps, 0);
        // A level fill needs a substrate to pour onto.
        let mut uniform = BedParams::new(100, 0.04, 0.5, 0.2, 0);
        uniform.surface_level = true;
        assert_eq!(uniform.world_config().err(), Some(ParamError::CoarseGrain));
    }

    #[test]
    fn a_bed_saved_in_f64_loads_into_an_f32_world_rounded() {
        let p = graded();
        let mut w = W::new();
        place_lattice(&mut w, &p).unwrap();
        for _ in 0..40_000 {
            w.step().unwrap();
        }
        assert!(w.contact_count() > 100, "{} contacts", w.contact_count());
        let cfg = p.world_config().unwrap();
        let mut buf = [0u8; 64 * 1024];
        let n = save(&w, &cfg, &mut buf).unwrap();
        let mut v = World::<f32, 400, 6, 4096>::new();
        assert_eq!(
            load_converted::<f64, _, 400, 6, 4096>(&mut v, &buf[..n]),
            Ok(cfg)
        );
        let (a, b) = (&w.grains(), &v.grains());
        assert_eq!((a.len(), v.steps()), (b.len(), w.steps()));
        for i in 0..a.len() {
            assert_eq!(b.pos[i].x, a.pos[i].x as f32);
            assert_eq!(b.vel[i].y, a.vel[i].y as f32);
            assert_eq!(b.radius[i], a.radius[i] as f32);
            for (s, t) in w.contacts_of(i).zip(v.contacts_of(i)) {
                assert_eq!(s.partner, t.partner);
                let h = s.history.tangential.spring as f32;
                assert_eq!(t.history.tangential.spring, h);
            }
        }
        assert_eq!(v.contact_count(), w.contact_count());
        // The bytes of one precision are refused as the other's.
        let mut u = World::<f32, 400, 6, 4096>::new();
        assert_eq!(load(&mut u, &buf[..n]), Err(BedError::Decode));
        // The loaded contacts fill the pool's first entries, one sphere after another
        // (a pool too small for them is refused: contact::store's tests).
        assert_eq!(v.contact_pool_peak(), v.contact_count());
        assert!(v.one_sphere_contact_peak() > 1);
    }

    #[test]
    fn a_partial_row_is_balanced_only_in_graded_layers() {
        let mut l = Layer::new(0.0, 0.1, 1e-3, 0.1).unwrap().with_rows(5, 0.0);
        let cols = |l: &Layer| {
            let (v, k) = site_xs::<5>(l);
            assert_eq!(k, 5);
            v
        };
        let uniform = cols(&l);
        assert!(uniform.windows(2).all(|w| w[1] > w[0]), "left to right");
        l.balanced = true;
        let graded = cols(&l);
        assert!(graded[0] < 0.01 && graded[1] > 0.09 && graded[2] < 0.01 && graded[3] > 0.09);
    }

    #[test]
    fn surface_relief_measures_the_column_tops() {
        let p = graded();
        let mut w = W::new();
        place_lattice(&mut w, &p).unwrap();
        let l = p.lattice().unwrap();
        let s = &l.surface;
        let r = p.mean_radius;
        // Over the fine layer: every column's top is the top row's height plus one radius
        // (r̄ ± 10 %).
        let top = s.top() - 0.5 * s.pitch_y;
        let f = surface_relief(&w, s.x0, s.x0 + 20.0 * s.pitch_x, s.pitch_x).unwrap();
        assert_eq!(f.columns, 20);
        assert!(f.lowest >= top + 0.9 * r - 1e-12 && f.highest <= top + 1.1 * r + 1e-12);
        assert!(f.relief() <= 0.2 * r + 1e-12 && f.lowest <= f.mean && f.mean <= f.highest);
        // Across the layer's edge the step down to the bare substrate shows.
        let sub_top = l.substrate.as_ref().unwrap().top();
        let e = surface_relief(&w, 0.0, 0.03, 2.0 * r).unwrap();
        assert!(e.lowest < sub_top && e.highest > top, "{e:?}");
        // An empty strip is the floor; bad strips are refused.
        let empty = surface_relief(&W::new(), 0.0, 0.01, 1e-3).unwrap();
        assert_eq!((empty.lowest, empty.highest, empty.columns), (0.0, 0.0, 10));
        for (x0, x1, c) in [(0.02, 0.01, 1e-3), (0.0, 0.01, 0.0), (0.0, f64::NAN, 1e-3)] {
            assert_eq!(surface_relief(&w, x0, x1, c), None);
        }
    }

    #[test]
    fn the_initial_lattice_has_no_overlap() {
        for p in [graded(), {
            // A full-width fine layer over a partial substrate row.
            let mut p = graded();
            p.surface_width = 0.0;
            p.count = 140 + 2 * 85 + 5;
            p.surface_count = 2 * 85;
            p
        }] {
            let mut w = W::new();
            place_lattice(&mut w, &p).unwrap();
            assert_eq!(w.grains().len(), p.count as usize);
            let mut overlaps = 0;
            w.for_each_overlap(|_, _, _| overlaps += 1);
            assert_eq!(overlaps, 0, "{p:?}");
        }
    }
}
