//! Bed preparation (DESIGN §2.4): a seeded jittered lattice of polydisperse spheres,
//! settled under a preparation gravity until the kinetic energy per sphere falls below
//! a threshold, then switched to the scenario gravity and relaxed briefly.
//!
//! A bed is described by its [`BedParams`], whose [`BedLayout`] says how it is laid out
//! (uniform, or a coarse substrate under a fine surface layer; its rules are
//! [`LayoutError`]'s). Its life: the spheres are placed on the starting lattice
//! ([`place_lattice`]), settled and relaxed ([`build_bed`]), measured ([`bed_stats`],
//! [`surface_relief`]), and saved to bytes and loaded back ([`save`], [`load`];
//! [`file`](mod@file): postcard records, no allocator).
//!
//! Generation is a pure function of the parameters and the seed.

use core::fmt;

use crate::contact::damping::DampingModel;
use crate::error::ParamError;
use crate::material::Material;
use crate::range::{Range, RangeError};
use crate::world::{GRAVITY, TimeStep, WorldConfig};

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
mod lattice;
mod layout;
mod settle;
mod stats;

pub use file::{
    BED_FORMAT_VERSION, GRADED_BED_FORMAT_VERSION, LAW_BED_FORMAT_VERSION, load, load_converted,
    save,
};
pub use lattice::place_lattice;
pub use layout::{BedLayout, Graded, LayoutError, LayoutFields, SurfaceSpan};
pub use settle::{BedError, BedReport, build_bed, build_bed_with_progress};
pub use stats::{BedStats, SURFACE_COLUMNS, SurfaceRelief, bed_stats, surface_relief};

/// A rule of a bed's parameters ([`BedParams`]) broken (one variant per rule; the
/// layout's are [`LayoutError`]'s).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum BedParamError {
    /// The mean sphere radius must be finite and > 0.
    MeanRadius,
    /// The radius spread must lie in [0, 0.5).
    RadiusSpread,
    /// The bed must hold at least one sphere.
    SphereCount,
    /// The box must be finite and at least two lattice columns wide, for the fine spheres
    /// and for a substrate's.
    Width,
    /// The headroom must be finite and ≥ 0, and the domain must stand above a level-filled
    /// layer's top.
    Headroom,
    /// The preparation and scenario gravities must be finite and ≥ 0.
    Gravity,
    /// The settling's energy ratio, times and relaxation time must be finite and ≥ 0, the
    /// energy ratio and the preparation gravity > 0.
    Settling,
}

impl fmt::Display for BedParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            BedParamError::MeanRadius => "sphere radius must be finite and positive",
            BedParamError::RadiusSpread => "radius spread must lie in [0, 0.5)",
            BedParamError::SphereCount => "sphere count must be >= 1 and fit the capacity",
            BedParamError::Width => "box width must be finite and hold several spheres",
            BedParamError::Headroom => "domain height must be finite and above the bed",
            BedParamError::Gravity => "gravity must be finite and >= 0",
            BedParamError::Settling => {
                "thresholds, durations and factors must be finite and positive"
            }
        })
    }
}

impl core::error::Error for BedParamError {}

/// Parameters of a bed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(into = "BedRecord", try_from = "BedRecord")]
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
    /// How the bed is laid out: uniform, or a coarse substrate under a fine surface layer
    /// ([`BedLayout`]; serialized as its flat [`LayoutFields`], each left out at its
    /// default).
    pub layout: BedLayout,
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
            layout: BedLayout::Uniform,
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

    /// The same bed laid out as `layout`, the relaxation time recomputed for the
    /// lattice's depth ([`Self::default_relax_time`]).
    ///
    /// # Examples
    /// ```
    /// use hop_core::bed::{BedParams, Graded};
    /// let p = BedParams::new(1800, 0.4, 0.5, 0.2, 0).with_layout(Graded::new(4.0, 770).plateau(0.1).into());
    /// assert_eq!(p.layout.substrate_grain(), 4.0);
    /// assert_eq!(p.relax_time, p.default_relax_time());
    /// ```
    #[must_use]
    pub fn with_layout(mut self, layout: BedLayout) -> Self {
        self.layout = layout;
        self.relax_time = self.default_relax_time();
        self
    }

    /// A graded bed: the same bed with its lowest `count − surface_count` spheres replaced
    /// by a substrate of spheres `factor` times larger (similarity-scaled sand,
    /// [`Material::coarse_grained`]), under a wall-to-wall surface layer of
    /// `surface_count` spheres of the fine sand ([`Graded::new`]; see
    /// [`Self::with_layout`]).
    ///
    /// # Examples
    /// ```
    /// let p = hop_core::bed::BedParams::new(1400, 0.16, 0.5, 0.2, 0).with_coarse_substrate(3.0, 800);
    /// assert_eq!((p.layout.substrate_grain(), p.layout.surface_count()), (3.0, 800));
    /// assert_eq!(p.world_config().unwrap().coarse_grain, 3.0);
    /// ```
    #[must_use]
    pub fn with_coarse_substrate(self, factor: f64, surface_count: u32) -> Self {
        self.with_layout(Graded::new(factor, surface_count).into())
    }

    /// True for a graded bed (coarse substrate under a fine surface layer).
    pub fn is_graded(&self) -> bool {
        self.layout.is_graded()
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
        if let Some(g) = self.layout.graded() {
            SUBSTRATE_GRAIN.check(g.substrate_grain)?;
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
            coarse_grain: self.layout.substrate_grain(),
        })
    }
}

/// The serialized form of [`BedParams`]: its fields with the layout flat
/// ([`LayoutFields`]), each layout field left out at its default. Saved parameters, and
/// the cache names and hashes made from them, keep this form.
#[derive(serde::Serialize, serde::Deserialize)]
struct BedRecord {
    count: u32,
    width: f64,
    mean_radius: f64,
    radius_spread: f64,
    sand: Material,
    wall: Material,
    damping: DampingModel,
    time_step: TimeStep,
    headroom: f64,
    seed: u64,
    prep_gravity: f64,
    gravity: f64,
    settle_energy_ratio: f64,
    min_settle_time: f64,
    max_settle_time: f64,
    relax_time: f64,
    #[serde(default = "unit", skip_serializing_if = "is_unit")]
    substrate_grain: f64,
    #[serde(default, skip_serializing_if = "is_zero")]
    surface_count: u32,
    #[serde(default, skip_serializing_if = "is_zero_f64")]
    surface_width: f64,
    #[serde(default, skip_serializing_if = "is_false")]
    surface_inlaid: bool,
    #[serde(default, skip_serializing_if = "is_false")]
    surface_level: bool,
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

impl From<BedParams> for BedRecord {
    fn from(p: BedParams) -> Self {
        let f = LayoutFields::from(p.layout);
        BedRecord {
            count: p.count,
            width: p.width,
            mean_radius: p.mean_radius,
            radius_spread: p.radius_spread,
            sand: p.sand,
            wall: p.wall,
            damping: p.damping,
            time_step: p.time_step,
            headroom: p.headroom,
            seed: p.seed,
            prep_gravity: p.prep_gravity,
            gravity: p.gravity,
            settle_energy_ratio: p.settle_energy_ratio,
            min_settle_time: p.min_settle_time,
            max_settle_time: p.max_settle_time,
            relax_time: p.relax_time,
            substrate_grain: f.substrate_grain,
            surface_count: f.surface_count,
            surface_width: f.surface_width,
            surface_inlaid: f.surface_inlaid,
            surface_level: f.surface_level,
        }
    }
}

impl TryFrom<BedRecord> for BedParams {
    type Error = LayoutError;
    fn try_from(r: BedRecord) -> Result<Self, LayoutError> {
        let layout = BedLayout::from_fields(LayoutFields {
            substrate_grain: r.substrate_grain,
            surface_count: r.surface_count,
            surface_width: r.surface_width,
            surface_inlaid: r.surface_inlaid,
            surface_level: r.surface_level,
        })?;
        Ok(BedParams {
            count: r.count,
            width: r.width,
            mean_radius: r.mean_radius,
            radius_spread: r.radius_spread,
            sand: r.sand,
            wall: r.wall,
            damping: r.damping,
            time_step: r.time_step,
            headroom: r.headroom,
            seed: r.seed,
            prep_gravity: r.prep_gravity,
            gravity: r.gravity,
            settle_energy_ratio: r.settle_energy_ratio,
            min_settle_time: r.min_settle_time,
            max_settle_time: r.max_settle_time,
            relax_time: r.relax_time,
            layout,
        })
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) type W = crate::world::World<f64, 400, 8, 4096>;

    /// A graded bed of 140 substrate spheres 3 × coarser under a 30 mm layer of 126 fine
    /// ones in a 60 mm box.
    pub(crate) fn graded() -> BedParams {
        let mut p = BedParams::new(266, 0.06, 0.5, 0.2, 7).with_coarse_substrate(3.0, 126);
        p.layout = Graded::new(3.0, 126).plateau(0.03).into();
        p.headroom = 0.01;
        p
    }

    #[test]
    fn each_layout_rule_is_its_own_error() {
        let base = BedParams::new(100, 0.04, 0.5, 0.2, 0);
        let spread = (1.0 + base.radius_spread) / (1.0 - base.radius_spread);
        for (layout, e) in [
            (Graded::new(1.2 * spread, 50).into(), None),
            (
                Graded::new(0.99 * spread, 50).into(),
                Some(LayoutError::SubstrateGrain),
            ),
            (
                Graded::new(f64::NAN, 50).into(),
                Some(LayoutError::SubstrateGrain),
            ),
            (Graded::new(3.0, 0).into(), Some(LayoutError::SurfaceCount)),
            (
                Graded::new(3.0, 100).into(),
                Some(LayoutError::SurfaceCount),
            ),
            (
                Graded::new(3.0, 50).plateau(0.04).into(),
                Some(LayoutError::SurfaceWidth),
            ),
            (
                Graded::new(3.0, 50).inlaid(-0.01).into(),
                Some(LayoutError::SurfaceWidth),
            ),
            (BedLayout::Uniform, None),
        ] {
            let p = base.with_layout(layout);
            assert_eq!(p.layout.check(p.count, p.width, p.radius_spread).err(), e);
            assert_eq!(
                p.world_config().err(),
                e.map(ParamError::Layout),
                "{layout:?}"
            );
        }
        // The flat form's own rules.
        let d = LayoutFields::default();
        for f in [
            LayoutFields {
                surface_count: 10,
                ..d
            },
            LayoutFields {
                surface_width: 0.02,
                ..d
            },
            LayoutFields {
                surface_inlaid: true,
                ..d
            },
            LayoutFields {
                surface_level: true,
                ..d
            },
        ] {
            assert_eq!(BedLayout::from_fields(f), Err(LayoutError::UniformSurface));
        }
        let graded = LayoutFields {
            substrate_grain: 3.0,
            surface_count: 10,
            ..d
        };
        let inlaid = LayoutFields {
            surface_inlaid: true,
            ..graded
        };
        assert_eq!(
            BedLayout::from_fields(inlaid),
            Err(LayoutError::InlaidWallToWall)
        );
        // Each layout and its flat form convert both ways.
        for l in [
            BedLayout::Uniform,
            Graded::new(3.0, 10).into(),
            Graded::new(3.0, 10).plateau(0.02).poured_level().into(),
            Graded::new(3.0, 10).inlaid(0.02).into(),
            Graded::new(3.0, 10).inlaid(0.02).poured_level().into(),
        ] {
            assert_eq!(BedLayout::from_fields(LayoutFields::from(l)), Ok(l));
        }
    }
}
