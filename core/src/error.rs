//! Typed errors of the engine. Every invalid input, exhausted capacity and numerical
//! failure maps to one of these; nothing in `hop-core` panics on input.

use core::fmt;

pub use crate::bed::{BedParamError, LayoutError};
pub use crate::hop::HopParamError;
pub use crate::material::MaterialError;
use crate::range::RangeError;
pub use crate::rover::RoverError;
pub use crate::world::WorldParamError;

/// `ParamError`, one variant per rule enum, with `From` each enum into [`ParamError`] and,
/// through it, into [`SetupError`], so that `?` lifts a module's error to either.
macro_rules! param_error {
    ($(#[$doc:meta])* pub enum ParamError { $($(#[$vdoc:meta])* $variant:ident($inner:ty),)* }) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, PartialEq)]
        #[cfg_attr(feature = "defmt", derive(defmt::Format))]
        #[non_exhaustive]
        pub enum ParamError {
            $($(#[$vdoc])* $variant($inner),)*
        }

        $(
            impl From<$inner> for ParamError {
                fn from(e: $inner) -> Self {
                    ParamError::$variant(e)
                }
            }

            impl From<$inner> for SetupError {
                fn from(e: $inner) -> Self {
                    SetupError::Param(ParamError::$variant(e))
                }
            }
        )*
    };
}

param_error! {
    /// An invalid physical or numerical parameter: the rule broken, in the enum of the
    /// module whose rule it is, or a quantity outside its physical range.
    pub enum ParamError {
        /// The world's configuration, its spheres or a placement ([`crate::world`]).
        World(WorldParamError),
        /// A bed's parameters ([`crate::bed::BedParams`]).
        Bed(BedParamError),
        /// A bed's layout ([`crate::bed::BedLayout`]).
        Layout(LayoutError),
        /// A hop's run limits ([`crate::hop::HopParams`]).
        Hop(HopParamError),
        /// The rover, its torquer or its placement ([`crate::rover`]).
        Rover(RoverError),
        /// A material's constant ([`crate::material::Material::validate`]).
        Material(MaterialError),
        /// A value outside its quantity's physical range ([`crate::range`]): which
        /// quantity, its range and the value.
        OutOfRange(RangeError),
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamError::World(e) => e.fmt(f),
            ParamError::Bed(e) => e.fmt(f),
            ParamError::Layout(e) => e.fmt(f),
            ParamError::Hop(e) => e.fmt(f),
            ParamError::Rover(e) => e.fmt(f),
            ParamError::Material(e) => e.fmt(f),
            ParamError::OutOfRange(e) => e.fmt(f),
        }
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
