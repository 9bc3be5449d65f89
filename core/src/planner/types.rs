//! Queries, results and errors of the planner.

use crate::table::{Axis, TableError, Validity};
use core::fmt;

/// Hop direction: the sign of the commanded ω (+x for `Positive`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Direction {
    /// Toward +x (ω > 0).
    Positive,
    /// Toward −x (ω < 0).
    Negative,
}

impl Direction {
    /// +1.0 or −1.0.
    pub const fn sign(self) -> f32 {
        match self {
            Direction::Positive => 1.0,
            Direction::Negative => -1.0,
        }
    }

    /// The direction of a signed value: `None` for 0 or NaN.
    pub fn of(x: f32) -> Option<Direction> {
        if x > 0.0 {
            Some(Direction::Positive)
        } else if x < 0.0 {
            Some(Direction::Negative)
        } else {
            None
        }
    }
}

/// An estimate of the sand friction μ with its standard deviation.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct MuEstimate {
    /// Estimated μ.
    pub mu: f32,
    /// Standard deviation of the estimate (≥ 0).
    pub sigma: f32,
}

/// Forward query: predict the hop for a commanded torquer speed.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ForwardQuery {
    /// Commanded torquer speed, rad/s; its sign is the hop direction.
    pub omega_rad_s: f32,
    /// Sand friction.
    pub mu: f32,
    /// Rolling friction; may be `None` only if the table does not sweep μ_r.
    pub mu_r: Option<f32>,
    /// Local gravity, m/s² (used on the table's g axis if it is swept).
    pub g_m_s2: f32,
}

/// Predicted launch state of a hop.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Prediction {
    /// Commanded torquer speed, rad/s.
    pub omega_rad_s: f32,
    /// Hop angle from the vertical, degrees, positive toward +x.
    pub theta_deg: f32,
    /// Hop speed, m/s.
    pub speed_m_s: f32,
    /// Horizontal launch velocity, m/s (+x positive).
    pub vx_m_s: f32,
    /// Vertical launch velocity, m/s.
    pub vy_m_s: f32,
    /// Table or rigid-ground fallback.
    pub source: Source,
}

impl Prediction {
    /// Signed ballistic range 2 v_x v_y / g, m (+x positive).
    pub fn range_m(&self, g_m_s2: f32) -> f32 {
        2.0 * self.vx_m_s * self.vy_m_s / g_m_s2
    }
    /// Ballistic flight time 2 v_y / g, s.
    pub fn flight_time_s(&self, g_m_s2: f32) -> f32 {
        2.0 * self.vy_m_s / g_m_s2
    }
}

/// Inverse query: a hop of a given distance and direction.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct HopRequest {
    /// Current estimate of μ.
    pub mu: MuEstimate,
    /// Rolling friction; may be `None` only if the table does not sweep μ_r.
    pub mu_r: Option<f32>,
    /// Local gravity, m/s².
    pub g_m_s2: f32,
    /// Desired hop distance, m (> 0).
    pub distance_m: f32,
    /// Desired direction.
    pub direction: Direction,
}

/// A safety or coverage limit that bound a plan.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Limit {
    /// The torquer's |ω| limit.
    TorquerOmega,
    /// The hop-speed limit (a fraction of the local escape speed).
    EscapeSpeed,
    /// The end of the table's valid ω range (no extrapolation).
    TableCoverage,
}

impl Limit {
    /// Name used in text and JSON output.
    pub const fn name(self) -> &'static str {
        match self {
            Limit::TorquerOmega => "torquer-omega",
            Limit::EscapeSpeed => "escape-speed",
            Limit::TableCoverage => "table-coverage",
        }
    }
}

impl fmt::Display for Limit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Why the planner uses the rigid-ground model.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum FallbackReason {
    /// No table was given (or it is empty).
    NoTable,
    /// The table was rejected while decoding.
    Rejected(TableError),
}

/// Where an answer comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Source {
    /// Interpolated in the lookup table.
    Table,
    /// The rigid-ground model (DESIGN 2.6), because there is no valid table.
    RigidFallback {
        /// Why.
        reason: FallbackReason,
    },
}

impl Source {
    /// `"table"` or `"rigid-fallback"`, as in `host-tools plan --json`.
    pub const fn name(&self) -> &'static str {
        match self {
            Source::Table => "table",
            Source::RigidFallback { .. } => "rigid-fallback",
        }
    }
}

/// The range spread implied by the μ uncertainty at the planned ω.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct RangeSpread {
    /// Shortest range over μ − σ, μ, μ + σ, m.
    pub low_m: f32,
    /// Longest range over μ − σ, μ, μ + σ, m.
    pub high_m: f32,
    /// True if μ ± σ was clamped to the table's μ range (or to μ ≥ 0).
    pub mu_clamped: bool,
}

/// A planned hop.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct HopPlan {
    /// Torquer speed to command, rad/s (signed: its sign is the direction).
    pub omega_rad_s: f32,
    /// Predicted hop angle from the vertical, degrees, positive toward +x.
    pub theta_deg: f32,
    /// Predicted hop speed, m/s (never above the limit).
    pub speed_m_s: f32,
    /// Predicted horizontal launch velocity, m/s (+x positive).
    pub vx_m_s: f32,
    /// Predicted vertical launch velocity, m/s.
    pub vy_m_s: f32,
    /// Predicted ballistic range 2 |v_x| v_y / g along the direction, m.
    pub range_m: f32,
    /// Predicted flight time 2 v_y / g, s.
    pub flight_time_s: f32,
    /// Range spread implied by μ ± σ; `None` if a corner at μ ± σ holds no hop.
    pub range_spread: Option<RangeSpread>,
    /// The limit that shortened the hop, if any: the plan then falls short of the
    /// requested distance.
    pub limited_by: Option<Limit>,
    /// True if the predicted range grows strictly with ω over the table's valid ω range
    /// at this μ (always true for the rigid model). When false, the plan is the smallest
    /// ω that reaches the distance.
    pub monotone: bool,
    /// Table or rigid-ground fallback.
    pub source: Source,
}

/// An input that was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Input {
    /// Torquer speed ω (NaN, infinite or zero).
    Omega,
    /// Friction μ (NaN, infinite or negative).
    Mu,
    /// Uncertainty of μ (NaN, infinite or negative).
    MuSigma,
    /// Rolling friction μ_r.
    MuR,
    /// Gravity g (must be finite and > 0).
    Gravity,
    /// Hop distance (must be finite and > 0).
    Distance,
    /// Observed hop angle.
    Theta,
    /// Observed hop speed.
    Speed,
    /// Uncertainty of the observed angle (must be finite and > 0).
    ThetaSigma,
    /// Uncertainty of the observed speed (must be finite and > 0).
    SpeedSigma,
    /// Torquer ω limit (must be finite and > 0).
    OmegaLimit,
    /// Escape speed (must be finite and > 0).
    EscapeSpeed,
    /// Escape-speed fraction (must be in (0, 1]).
    EscapeFraction,
    /// Rigid-ground speed coefficient (must be finite and > 0).
    RigidCoefficient,
    /// Rover or torquer parameter of the rigid model (must be finite and > 0).
    RoverParameter,
}

/// Error of a planner query.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum PlanError {
    /// An input is NaN, infinite or outside its domain.
    InvalidInput(Input),
    /// The table sweeps this axis and the query left it `None`.
    MissingInput(Axis),
    /// The query lies outside the table on this axis (no extrapolation).
    OutOfRange {
        /// Which axis.
        axis: Axis,
        /// Queried value.
        value: f32,
        /// Lowest table value.
        min: f32,
        /// Highest table value.
        max: f32,
    },
    /// An interpolation corner holds no hop.
    InvalidCell {
        /// Flat index of the cell.
        index: u32,
        /// What the cell holds.
        validity: Validity,
    },
    /// The requested distance is shorter than the smallest hop the table predicts.
    TooShort {
        /// Range of the smallest valid hop, m.
        min_range_m: f32,
    },
    /// No hop within the limit exists (the smallest hop already exceeds it).
    Limit(Limit),
    /// No ω reaches any distance (no valid hop on the ω axis at this μ, or a rigid
    /// model with μ = 0, which hops straight up).
    Unreachable,
    /// The query cannot be inverted here: the axis is not swept or θ and v do not
    /// change along it.
    Uninformative,
}

impl fmt::Display for PlanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlanError::InvalidInput(i) => write!(f, "invalid input: {i:?}"),
            PlanError::MissingInput(a) => write!(f, "the table sweeps {a}; give a value"),
            PlanError::OutOfRange {
                axis,
                value,
                min,
                max,
            } => write!(f, "{axis} = {value} outside the table's [{min}, {max}]"),
            PlanError::InvalidCell { index, validity } => {
                write!(
                    f,
                    "interpolation corner {index} holds no hop ({validity:?})"
                )
            }
            PlanError::TooShort { min_range_m } => write!(
                f,
                "distance below the smallest predicted hop ({min_range_m} m)"
            ),
            PlanError::Limit(l) => write!(f, "no hop within the {l} limit"),
            PlanError::Unreachable => f.write_str("no torquer speed reaches the distance"),
            PlanError::Uninformative => {
                f.write_str("the table cannot be inverted here (flat or unswept axis)")
            }
        }
    }
}

impl core::error::Error for PlanError {}

/// Finite check for an input.
pub(crate) fn finite(x: f32, what: Input) -> Result<f32, PlanError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(PlanError::InvalidInput(what))
    }
}

/// Finite and strictly positive.
pub(crate) fn positive(x: f32, what: Input) -> Result<f32, PlanError> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(PlanError::InvalidInput(what))
    }
}

/// Finite and ≥ 0.
pub(crate) fn non_negative(x: f32, what: Input) -> Result<f32, PlanError> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(PlanError::InvalidInput(what))
    }
}
