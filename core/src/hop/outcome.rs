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

/// Why there is no hop.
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
    /// The simulation failed numerically.
    Numerical(StepError),
}

impl NoHop {
    /// Short name (`"stuck"`, `"timeout"`, `"numerical"`).
    pub fn name(&self) -> &'static str {
        match self {
            NoHop::Stuck => "stuck",
            NoHop::Timeout => "timeout",
            NoHop::SideWall => "side_wall",
            NoHop::Numerical(_) => "numerical",
        }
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
    /// `"hop"` or the reason's name.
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
