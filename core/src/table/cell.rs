//! One table cell: the seed-averaged hop outcome at one grid point.

use crate::hop::NoHopReason;
use serde::{Deserialize, Serialize};

/// What the seeds of a cell produced. Encoded as its variant index (postcard varint);
/// new variants are appended only, with a format version bump.
///
/// A cell in which no seed hopped stores its reason ([`NoHopReason`]) through
/// [`Validity::of_no_hop`], the one mapping from reasons to validities: the physical
/// outcomes `stuck` and `timeout` have their own validity, and every way in which the
/// simulation gave no answer (numerical, capacity, side wall, a run the host could not
/// prepare) is [`Validity::NumericalFailure`]. The planner uses neither; the host's
/// `provenance.json` and sweep journal name each cell's exact reason.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Validity {
    /// Every seed hopped; θ and v are the means over `seeds_used` seeds.
    Hop,
    /// Some seeds hopped and some did not; θ and v are the means over the
    /// `seeds_used` seeds that hopped. The planner does not use such cells.
    Mixed,
    /// No seed hopped: the rover stayed in the sand (`stuck`).
    Stuck,
    /// No seed released within the run's time limit (`timeout`).
    Timeout,
    /// No seed hopped and the simulation gave no answer: it failed numerically (NaN,
    /// runaway speed, penetration), ran out of a fixed capacity, the rover touched a side
    /// wall (the bed is too narrow for the hop), or the host could not prepare the run.
    /// These are limits of the simulation, not outcomes of the ground.
    NumericalFailure,
    /// The cell was not computed (for example a partial sweep).
    NotComputed,
}

impl Validity {
    /// True for a cell whose θ and v values mean something ([`Validity::Hop`] or
    /// [`Validity::Mixed`]).
    pub const fn has_values(self) -> bool {
        matches!(self, Validity::Hop | Validity::Mixed)
    }

    /// The validity of a cell in which no seed hopped, for the prevailing reason; `None`
    /// for a run that did not reach the hop (the host could not prepare its bed or
    /// setup). `stuck` and `timeout` keep their name; `numerical`, `capacity`,
    /// `side_wall` and `None` are [`Validity::NumericalFailure`] (the format's set of
    /// validities is fixed by its version; the planner treats every no-hop cell alike).
    pub const fn of_no_hop(reason: Option<NoHopReason>) -> Validity {
        match reason {
            Some(NoHopReason::Stuck) => Validity::Stuck,
            Some(NoHopReason::Timeout) => Validity::Timeout,
            Some(NoHopReason::Numerical | NoHopReason::Capacity | NoHopReason::SideWall) | None => {
                Validity::NumericalFailure
            }
        }
    }

    /// The reason a no-hop validity reads back as: [`Validity::of_no_hop`]'s inverse,
    /// which takes [`Validity::NumericalFailure`] to [`NoHopReason::Numerical`] (the
    /// table does not say which of its reasons it was). `None` for a cell with values or
    /// not computed.
    pub const fn no_hop_reason(self) -> Option<NoHopReason> {
        match self {
            Validity::Stuck => Some(NoHopReason::Stuck),
            Validity::Timeout => Some(NoHopReason::Timeout),
            Validity::NumericalFailure => Some(NoHopReason::Numerical),
            Validity::Hop | Validity::Mixed | Validity::NotComputed => None,
        }
    }
}

/// One cell of a table. Angles in degrees, speeds in m/s.
///
/// θ is measured from the vertical, positive toward the hop direction (+x for ω > 0):
/// θ = atan(v_x / v_y) (DESIGN 2.5). For a cell whose [`Validity`] has no values
/// ([`Validity::has_values`] is false) the six numbers carry no meaning; build such cells
/// with [`Cell::no_hop`], which sets them to zero, and read values through [`Cell::hop`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Cell {
    /// Mean hop angle from the vertical, degrees.
    pub theta_deg: f32,
    /// Mean hop speed |v|, m/s.
    pub speed_m_s: f32,
    /// Mean horizontal launch velocity, m/s.
    pub vx_m_s: f32,
    /// Mean vertical launch velocity, m/s.
    pub vy_m_s: f32,
    /// Standard deviation of θ over the seeds, degrees.
    pub theta_spread_deg: f32,
    /// Standard deviation of v over the seeds, m/s.
    pub speed_spread_m_s: f32,
    /// Number of seeds averaged into the values.
    pub seeds_used: u8,
    /// What the seeds produced.
    pub validity: Validity,
}

/// The values of a cell that holds a hop (see [`Cell::hop`]).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct HopValues {
    /// Hop angle from the vertical, degrees.
    pub theta_deg: f32,
    /// Hop speed, m/s.
    pub speed_m_s: f32,
    /// Horizontal launch velocity, m/s.
    pub vx_m_s: f32,
    /// Vertical launch velocity, m/s.
    pub vy_m_s: f32,
}

impl Cell {
    /// A cell in which every seed hopped, with spreads.
    pub const fn hop(
        values: HopValues,
        theta_spread_deg: f32,
        speed_spread_m_s: f32,
        seeds_used: u8,
    ) -> Cell {
        Cell {
            theta_deg: values.theta_deg,
            speed_m_s: values.speed_m_s,
            vx_m_s: values.vx_m_s,
            vy_m_s: values.vy_m_s,
            theta_spread_deg,
            speed_spread_m_s,
            seeds_used,
            validity: Validity::Hop,
        }
    }

    /// A cell not computed, with no seed: what lent storage holds before a decode.
    pub const NOT_COMPUTED: Cell = Cell::no_hop(Validity::NotComputed, 0);

    /// A cell without a hop (`Stuck`, `Timeout`, ...): all values zero.
    pub const fn no_hop(validity: Validity, seeds_used: u8) -> Cell {
        Cell {
            theta_deg: 0.0,
            speed_m_s: 0.0,
            vx_m_s: 0.0,
            vy_m_s: 0.0,
            theta_spread_deg: 0.0,
            speed_spread_m_s: 0.0,
            seeds_used,
            validity,
        }
    }

    /// The hop values if this cell is a full [`Validity::Hop`], else `None`.
    pub const fn hop_values(&self) -> Option<HopValues> {
        match self.validity {
            Validity::Hop => Some(HopValues {
                theta_deg: self.theta_deg,
                speed_m_s: self.speed_m_s,
                vx_m_s: self.vx_m_s,
                vy_m_s: self.vy_m_s,
            }),
            _ => None,
        }
    }

    /// True if the cell is well-formed: a cell with values has finite numbers, a
    /// non-negative speed and spreads, and at least one seed.
    pub fn is_well_formed(&self) -> bool {
        if !self.validity.has_values() {
            return true;
        }
        let finite = [
            self.theta_deg,
            self.speed_m_s,
            self.vx_m_s,
            self.vy_m_s,
            self.theta_spread_deg,
            self.speed_spread_m_s,
        ]
        .iter()
        .all(|x| x.is_finite());
        finite
            && self.speed_m_s >= 0.0
            && self.theta_spread_deg >= 0.0
            && self.speed_spread_m_s >= 0.0
            && self.seeds_used > 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_full_hops_give_values() {
        let v = HopValues {
            theta_deg: 20.0,
            speed_m_s: 0.1,
            vx_m_s: 0.034,
            vy_m_s: 0.094,
        };
        assert_eq!(Cell::hop(v, 1.0, 0.01, 4).hop_values(), Some(v));
        let mut mixed = Cell::hop(v, 1.0, 0.01, 2);
        mixed.validity = Validity::Mixed;
        assert_eq!(mixed.hop_values(), None);
        assert!(mixed.is_well_formed());
        assert_eq!(Cell::no_hop(Validity::Stuck, 4).hop_values(), None);
        let mut bad = Cell::hop(v, 1.0, 0.01, 4);
        bad.speed_m_s = f32::NAN;
        assert!(!bad.is_well_formed());
        bad.validity = Validity::Timeout;
        assert!(bad.is_well_formed(), "values of a no-hop cell are not read");
        assert!(!Cell::hop(v, 1.0, 0.01, 0).is_well_formed());
    }

    #[test]
    fn every_no_hop_reason_has_one_validity_that_reads_back_as_its_class() {
        for (reason, validity) in [
            (Some(NoHopReason::Stuck), Validity::Stuck),
            (Some(NoHopReason::Timeout), Validity::Timeout),
            (Some(NoHopReason::Numerical), Validity::NumericalFailure),
            (Some(NoHopReason::Capacity), Validity::NumericalFailure),
            (Some(NoHopReason::SideWall), Validity::NumericalFailure),
            (None, Validity::NumericalFailure),
        ] {
            assert_eq!(Validity::of_no_hop(reason), validity, "{reason:?}");
            assert!(!validity.has_values());
            let back = validity.no_hop_reason().expect("a no-hop validity");
            assert_eq!(Validity::of_no_hop(Some(back)), validity);
        }
        for v in [Validity::Hop, Validity::Mixed, Validity::NotComputed] {
            assert_eq!(v.no_hop_reason(), None);
        }
    }
}
