//! Typed errors of the engine. Every invalid input, exhausted capacity and numerical
//! failure maps to one of these; nothing in `hop-core` panics on input.

use core::fmt;

pub use crate::bed::LayoutError;
pub use crate::material::MaterialError;
use crate::range::RangeError;
pub use crate::rover::RoverError;

/// An invalid physical or numerical parameter (one variant per rule).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum ParamError {
    /// A material's constant ([`crate::material::Material::validate`]).
    Material(MaterialError),
    /// The rover, its torquer or its placement ([`crate::rover`]).
    Rover(RoverError),
    /// A bed's layout ([`crate::bed::BedLayout`]).
    Layout(LayoutError),
    /// Sphere radius must be finite and > 0.
    Radius,
    /// Radius spread must lie in [0, 0.5).
    RadiusSpread,
    /// Time step must be finite and > 0.
    TimeStep,
    /// Time step above the Rayleigh time of the smallest sphere: cannot be stable.
    TimeStepUnstable,
    /// Gravity must be finite and ≥ 0.
    Gravity,
    /// Box width must be finite and > 0, and hold at least a few spheres.
    BoxWidth,
    /// A sphere placed outside the box.
    OutsideBox,
    /// Domain height must be finite and above the bed.
    DomainHeight,
    /// Sphere count must be ≥ 1 and fit the capacity.
    SphereCount,
    /// A threshold, duration or factor must be finite and > 0.
    Threshold,
    /// A NaN or infinite value where a finite one is required.
    NotFinite,
    /// A world's coarse-grain factor must be 1, or finite with F · r_min > r_max
    /// (disjoint species).
    CoarseGrain,
    /// A value outside its quantity's physical range ([`crate::range`]): which quantity,
    /// its range and the value.
    OutOfRange(RangeError),
}

impl From<MaterialError> for ParamError {
    fn from(e: MaterialError) -> Self {
        ParamError::Material(e)
    }
}

impl From<LayoutError> for ParamError {
    fn from(e: LayoutError) -> Self {
        ParamError::Layout(e)
    }
}

impl From<RoverError> for ParamError {
    fn from(e: RoverError) -> Self {
        ParamError::Rover(e)
    }
}

impl From<MaterialError> for SetupError {
    fn from(e: MaterialError) -> Self {
        SetupError::Param(ParamError::Material(e))
    }
}

impl From<RangeError> for ParamError {
    fn from(e: RangeError) -> Self {
        ParamError::OutOfRange(e)
    }
}

impl From<RangeError> for SetupError {
    fn from(e: RangeError) -> Self {
        SetupError::Param(ParamError::OutOfRange(e))
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            ParamError::OutOfRange(e) => return e.fmt(f),
            ParamError::Material(e) => return e.fmt(f),
            ParamError::Rover(e) => return e.fmt(f),
            ParamError::Layout(e) => return e.fmt(f),
            ParamError::Radius => "sphere radius must be finite and positive",
            ParamError::RadiusSpread => "radius spread must lie in [0, 0.5)",
            ParamError::TimeStep => "time step must be finite and positive",
            ParamError::TimeStepUnstable => {
                "time step exceeds the Rayleigh time of the smallest sphere (unstable)"
            }
            ParamError::Gravity => "gravity must be finite and >= 0",
            ParamError::BoxWidth => "box width must be finite and hold several spheres",
            ParamError::OutsideBox => "a sphere must be placed inside the box",
            ParamError::DomainHeight => "domain height must be finite and above the bed",
            ParamError::SphereCount => "sphere count must be >= 1 and fit the capacity",
            ParamError::Threshold => {
                "thresholds, durations and factors must be finite and positive"
            }
            ParamError::NotFinite => "a parameter is NaN or infinite",
            ParamError::CoarseGrain => {
                "coarse-grain factor must be 1 or separate the species (F r_min > r_max)"
            }
        };
        f.write_str(s)
    }
}

impl core::error::Error for ParamError {}

/// Which fixed capacity ran out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum Capacity {
    /// Particle storage (const generic N).
    Particles,
    /// Contacts one particle may hold at a time (`contact::store::MAX_PER_OWNER`).
    ContactsPerParticle,
    /// The contact pool (N · K entries, const generics N and K).
    Contacts,
    /// Grid cells (const generic C).
    Cells,
    /// The neighbour list (N · [`crate::neighbours::ENTRIES_PER_SPHERE`] entries).
    Neighbours,
    /// Wall contacts of a clumped rover's spheres
    /// ([`crate::rover::CLUMP_WALL_CONTACTS`] at a time).
    RoverContacts,
    /// A caller's byte buffer.
    Buffer,
}

/// A fixed capacity was exceeded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct CapacityError {
    /// What ran out.
    pub what: Capacity,
    /// The capacity.
    pub limit: u32,
}

impl fmt::Display for CapacityError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "capacity exceeded: {:?} (limit {})",
            self.what, self.limit
        )
    }
}

impl core::error::Error for CapacityError {}

/// Failure of one step of a contact sweep ([`crate::contact::store::Sweep`]): an owner
/// visited out of order, or a capacity that ran out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum SweepError {
    /// An owner visited out of order: not after the last one visited, or outside the
    /// owners of a parallel sweep's part.
    OwnerOrder {
        /// The owner asked for.
        owner: u32,
        /// The first owner the sweep (or part) could visit next.
        next: u32,
    },
    /// A fixed capacity ran out.
    Capacity(CapacityError),
}

impl From<CapacityError> for SweepError {
    fn from(e: CapacityError) -> Self {
        SweepError::Capacity(e)
    }
}

impl fmt::Display for SweepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SweepError::OwnerOrder { owner, next } => write!(
                f,
                "contact sweep visited owner {owner} out of order (next possible: {next})"
            ),
            SweepError::Capacity(c) => c.fmt(f),
        }
    }
}

impl core::error::Error for SweepError {}

/// The body a step failed on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Body {
    /// A sphere of the bed (its index).
    Sphere(u32),
    /// The rover.
    Rover,
}

impl fmt::Display for Body {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Body::Sphere(i) => write!(f, "sphere {i}"),
            Body::Rover => f.write_str("the rover"),
        }
    }
}

/// Failure of one time step.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum StepError {
    /// The world was stepped before [`crate::World::configure`] succeeded.
    NotConfigured,
    /// A position, velocity or force became NaN or infinite.
    NonFinite {
        /// The first offending body.
        body: Body,
    },
    /// A speed far beyond anything the scenario can produce (blow-up).
    Runaway {
        /// The first offending body.
        body: Body,
    },
    /// An overlap beyond the engine's validity (a sphere passed through another body, or
    /// a rover corner through a wall).
    Penetration {
        /// The sphere, or the rover for a corner in a wall.
        body: Body,
    },
    /// A fixed capacity ran out.
    Capacity(CapacityError),
    /// The contact sweep was entered out of order (never [`SweepError::Capacity`]: a
    /// capacity the sweep runs out of is [`StepError::Capacity`]).
    Sweep(SweepError),
}

impl From<CapacityError> for StepError {
    fn from(e: CapacityError) -> Self {
        StepError::Capacity(e)
    }
}

impl From<SweepError> for StepError {
    fn from(e: SweepError) -> Self {
        match e {
            SweepError::Capacity(c) => StepError::Capacity(c),
            e => StepError::Sweep(e),
        }
    }
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StepError::NotConfigured => f.write_str("the world is not configured"),
            StepError::NonFinite { body } => write!(f, "non-finite state ({body})"),
            StepError::Runaway { body } => {
                write!(f, "runaway speed, numerical blow-up ({body})")
            }
            StepError::Penetration { body } => write!(f, "excessive overlap ({body})"),
            StepError::Capacity(c) => c.fmt(f),
            StepError::Sweep(e) => e.fmt(f),
        }
    }
}

impl core::error::Error for StepError {}

/// Failure to set up a world: a bad parameter or a capacity too small for it.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum SetupError {
    /// An invalid parameter.
    Param(ParamError),
    /// A capacity too small for the requested set-up.
    Capacity(CapacityError),
}

impl From<ParamError> for SetupError {
    fn from(e: ParamError) -> Self {
        SetupError::Param(e)
    }
}

impl From<CapacityError> for SetupError {
    fn from(e: CapacityError) -> Self {
        SetupError::Capacity(e)
    }
}

impl fmt::Display for SetupError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SetupError::Param(e) => e.fmt(f),
            SetupError::Capacity(e) => e.fmt(f),
        }
    }
}

impl core::error::Error for SetupError {}
