//! What a hop reports (DESIGN §2.5 item 4). Full-rover values; the slab factor is given.

use crate::error::StepError;

/// State of the rover at one step, for trajectories.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct HopSample {
    /// Time since the torquer started (s).
    pub time: f64,
    /// Centre of mass (m).
    pub x: f64,
    /// Centre of mass height (m).
    pub y: f64,
    /// Body angle (rad).
    pub angle: f64,
    /// Velocity (m/s).
    pub vx: f64,
    /// Velocity (m/s).
    pub vy: f64,
    /// Body angular velocity (rad/s).
    pub omega: f64,
    /// Contacts (spheres and walls).
    pub contacts: u32,
    /// Magnitude of the total contact force, scaled to the full rover (N).
    pub contact_force: f64,
    /// Sinkage of the lowest point below the initial surface (m).
    pub sinkage: f64,
}

/// A hop's launch state and history.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct HopResult {
    /// Horizontal launch velocity (m/s).
    pub vx: f64,
    /// Vertical launch velocity (m/s).
    pub vy: f64,
    /// Hop speed |v| (m/s).
    pub speed: f64,
    /// Hop angle from the vertical, atan(v_x / v_y) (degrees; seed Eq. 20).
    pub theta_deg: f64,
    /// Body angular velocity at release (rad/s).
    pub omega_body: f64,
    /// Body angular momentum at release over the torquer's angular impulse
    /// (≈ 1: the rover mostly spun instead of pushing).
    pub spin_ratio: f64,
    /// Separate episodes of contact with the sand or ground after the torquer started.
    pub strikes: u32,
    /// Body rotation between torquer start and the last contact (rad).
    pub rotation_in_contact: f64,
    /// Time from torquer start to the last contact (s).
    pub release_time: f64,
    /// Peak sinkage of the lowest point below the initial surface (m).
    pub sinkage: f64,
    /// Magnitude of the total contact impulse on the rover, full rover (N s).
    pub contact_impulse: f64,
    /// Work of the torquer's reaction torque on the body, full rover (J).
    pub torquer_energy: f64,
    /// Kinetic energy at release, full rover (J).
    pub kinetic_energy: f64,
    /// Slab factor d / a of the simulation.
    pub slab_factor: f64,
}

/// Why a run gave no hop: the one vocabulary of no-hop reasons (DESIGN §2.5). The hop
/// reports its reason as a [`NoHop`] ([`NoHop::reason`]); the host's sweep journal and
/// cell aggregate record it by [`NoHopReason::name`]; a table cell stores it as its
/// [`crate::table::Validity`] ([`crate::table::Validity::of_no_hop`]).
///
/// The variants are in [`NoHopReason::ALL`]'s order, the order in which the host's cell
/// aggregate breaks ties between reasons (earlier wins).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum NoHopReason {
    /// The torquer finished and the rover came to rest in contact (`stuck`).
    Stuck,
    /// Not released within the maximum time (`timeout`).
    Timeout,
    /// The simulation failed numerically: a non-finite value, a runaway speed, an
    /// overlap beyond the engine's validity (`numerical`).
    Numerical,
    /// A fixed capacity of the engine ran out (`capacity`): the world is too small for
    /// this hop.
    Capacity,
    /// The rover touched a side wall of the box before release (`side_wall`): the bed is
    /// too narrow for this hop, and what follows is not a hop on open sand.
    SideWall,
}

impl NoHopReason {
    /// Every reason, in tie-break order.
    pub const ALL: [NoHopReason; 5] = [
        NoHopReason::Stuck,
        NoHopReason::Timeout,
        NoHopReason::Numerical,
        NoHopReason::Capacity,
        NoHopReason::SideWall,
    ];

    /// Short name: `"stuck"`, `"timeout"`, `"numerical"`, `"capacity"`, `"side_wall"`.
    /// The host's journal stores a reason by this name.
    pub const fn name(self) -> &'static str {
        match self {
            NoHopReason::Stuck => "stuck",
            NoHopReason::Timeout => "timeout",
            NoHopReason::Numerical => "numerical",
            NoHopReason::Capacity => "capacity",
            NoHopReason::SideWall => "side_wall",
        }
    }

    /// The reason of a [`NoHopReason::name`], if it is one.
    pub fn from_name(name: &str) -> Option<NoHopReason> {
        NoHopReason::ALL.iter().copied().find(|r| r.name() == name)
    }
}

/// Why there is no hop: the [`NoHopReason`], with the engine's error for a failed step.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum NoHop {
    /// The torquer finished and the rover came to rest in contact.
    Stuck,
    /// Not released within the maximum time.
    Timeout,
    /// The rover touched a side wall of the box before release: the bed is too narrow
    /// for this hop, and what follows is not a hop on open sand.
    SideWall,
    /// A step failed: numerically, or because a fixed capacity ran out
    /// ([`StepError::Capacity`], reason [`NoHopReason::Capacity`]).
    Numerical(StepError),
}

impl NoHop {
    /// The reason: a step that ran out of a capacity is [`NoHopReason::Capacity`], any
    /// other failed step [`NoHopReason::Numerical`].
    pub const fn reason(&self) -> NoHopReason {
        match self {
            NoHop::Stuck => NoHopReason::Stuck,
            NoHop::Timeout => NoHopReason::Timeout,
            NoHop::SideWall => NoHopReason::SideWall,
            NoHop::Numerical(StepError::Capacity(_)) => NoHopReason::Capacity,
            NoHop::Numerical(_) => NoHopReason::Numerical,
        }
    }

    /// The reason's short name ([`NoHopReason::name`]).
    pub const fn name(&self) -> &'static str {
        self.reason().name()
    }
}

/// Result of a hop: the launch state, or why there was none.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum HopOutcome {
    /// Released.
    Hop(HopResult),
    /// No hop.
    NoHop(NoHop),
}

impl HopOutcome {
    /// `"hop"` or the reason's name ([`NoHopReason::name`]).
    pub fn name(&self) -> &'static str {
        match self {
            HopOutcome::Hop(_) => "hop",
            HopOutcome::NoHop(r) => r.name(),
        }
    }
    /// The launch state, if released.
    pub fn hop(&self) -> Option<&HopResult> {
        match self {
            HopOutcome::Hop(h) => Some(h),
            HopOutcome::NoHop(_) => None,
        }
    }
}

/// Outcome plus run bookkeeping.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct HopReport {
    /// The outcome.
    pub outcome: HopOutcome,
    /// Steps simulated from placement to the end.
    pub steps: u64,
    /// Physical time simulated from placement (s).
    pub simulated_time: f64,
    /// Height of the initial surface under the rover (m).
    pub surface: f64,
    /// Spheres retired as ejecta during the hop.
    pub ejected: u32,
    /// Slab factor d / a.
    pub slab_factor: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::{Body, Capacity, CapacityError};

    #[test]
    fn every_no_hop_has_its_reason_and_name() {
        let capacity = StepError::Capacity(CapacityError {
            what: Capacity::Contacts,
            limit: 8,
        });
        let overlap = StepError::Penetration { body: Body::Rover };
        for (no_hop, reason, name) in [
            (NoHop::Stuck, NoHopReason::Stuck, "stuck"),
            (NoHop::Timeout, NoHopReason::Timeout, "timeout"),
            (NoHop::SideWall, NoHopReason::SideWall, "side_wall"),
            (
                NoHop::Numerical(overlap),
                NoHopReason::Numerical,
                "numerical",
            ),
            (
                NoHop::Numerical(capacity),
                NoHopReason::Capacity,
                "capacity",
            ),
        ] {
            assert_eq!(no_hop.reason(), reason, "{no_hop:?}");
            assert_eq!(no_hop.name(), name);
            assert_eq!(HopOutcome::NoHop(no_hop).name(), name);
            assert_eq!(NoHopReason::from_name(name), Some(reason));
        }
    }

    #[test]
    fn the_names_are_distinct_and_read_back() {
        for (i, r) in NoHopReason::ALL.iter().enumerate() {
            assert_eq!(NoHopReason::from_name(r.name()), Some(*r));
            assert!(NoHopReason::ALL[..i].iter().all(|o| o.name() != r.name()));
        }
        for other in ["hop", "other", "Stuck", "side wall", ""] {
            assert_eq!(NoHopReason::from_name(other), None, "{other}");
        }
    }
}
