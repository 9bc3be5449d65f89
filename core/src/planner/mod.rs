//! The onboard hop planner (DESIGN 5): forward and inverse table queries, safety
//! limits, ground learning, and the rigid-ground fallback.
//!
//! Conventions: SI units, angles in degrees. The hop direction is the sign of the
//! commanded torquer speed ω (+ω hops toward +x). Tables cover ω > 0; a query with
//! ω < 0 is answered by mirror symmetry (θ and v_x change sign). θ is measured from the
//! vertical, positive toward +x. A predicted range is 2 v_x v_y / g and a flight time
//! 2 v_y / g (flat ground, no rotation of the asteroid).
//!
//! * [`Planner::forward`]: (ω, μ, μ_r, g) → (θ, v, v_x, v_y) by multilinear
//!   interpolation; out of the table's range is an error, never an extrapolation.
//! * [`Planner::plan`]: (μ ± σ, g, distance, direction) → ω, saturating at the
//!   [`Limits`] and saying which one bound ([`HopPlan::limited_by`]).
//! * [`Planner::observe`] and [`GroundEstimator`]: an observed hop becomes a μ estimate
//!   with an uncertainty; repeated consistent observations narrow it.
//! * Without a valid table, every query is answered by the [`RigidModel`] and says so
//!   ([`Source::RigidFallback`]). A valid table never silently hands over to the rigid
//!   model: a query it does not cover is an error.

mod fallback;
mod forward;
mod inverse;
mod learn;
mod limits;
mod types;

pub use fallback::RigidModel;
pub use learn::{GroundEstimator, HopObservation, MuObservation};
pub use limits::{Limits, escape_speed};
pub use types::{
    Direction, FallbackReason, ForwardQuery, HopPlan, HopRequest, Input, Limit, MuEstimate,
    PlanError, Prediction, RangeSpread, Source,
};

use crate::table::{Table, TableError, TableView};

/// The planner: a table (or the reason there is none), the rigid-ground model and the
/// safety limits. Holds only a borrow of the table; `Copy`.
#[derive(Debug, Clone, Copy)]
pub struct Planner<'t> {
    table: Result<TableView<'t>, FallbackReason>,
    rigid: RigidModel,
    limits: Limits,
}

impl<'t> Planner<'t> {
    /// A planner over a valid table view.
    pub fn new(table: TableView<'t>, rigid: RigidModel, limits: Limits) -> Self {
        Planner {
            table: Ok(table),
            rigid,
            limits,
        }
    }

    /// A planner over a table; an empty table gives the rigid fallback
    /// ([`FallbackReason::NoTable`]).
    pub fn from_table<const C: usize>(
        table: &'t Table<C>,
        rigid: RigidModel,
        limits: Limits,
    ) -> Self {
        Planner {
            table: table.view().ok_or(FallbackReason::NoTable),
            rigid,
            limits,
        }
    }

    /// A planner over the result of decoding a table: a decode error gives the rigid
    /// fallback with the error as the reason ([`FallbackReason::Rejected`]).
    ///
    /// # Examples
    /// ```
    /// use hop_core::planner::{Planner, RigidModel, Limits, Source, FallbackReason};
    /// use hop_core::table::{Table, TableError};
    /// let decoded = Table::<64>::decode(b"not a table");
    /// let rigid = RigidModel::new(1.06e-3).unwrap();
    /// let limits = Limits::new(2000.0, 0.5, 0.5).unwrap();
    /// let p = Planner::from_decoded(decoded.as_ref(), rigid, limits);
    /// assert_eq!(
    ///     p.source(),
    ///     Source::RigidFallback { reason: FallbackReason::Rejected(TableError::BadMagic) }
    /// );
    /// ```
    pub fn from_decoded<const C: usize>(
        decoded: Result<&'t Table<C>, &TableError>,
        rigid: RigidModel,
        limits: Limits,
    ) -> Self {
        let table = match decoded {
            Ok(t) => t.view().ok_or(FallbackReason::NoTable),
            Err(e) => Err(FallbackReason::Rejected(*e)),
        };
        Planner {
            table,
            rigid,
            limits,
        }
    }

    /// A planner without a table: the rigid-ground model answers, with `reason`.
    pub fn rigid_only(rigid: RigidModel, limits: Limits, reason: FallbackReason) -> Self {
        Planner {
            table: Err(reason),
            rigid,
            limits,
        }
    }

    /// Where this planner's answers come from.
    pub fn source(&self) -> Source {
        match self.table {
            Ok(_) => Source::Table,
            Err(reason) => Source::RigidFallback { reason },
        }
    }

    /// The safety limits.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// The rigid-ground model.
    pub fn rigid(&self) -> &RigidModel {
        &self.rigid
    }

    /// The table view, if the planner has a valid table.
    pub fn table(&self) -> Option<TableView<'t>> {
        self.table.ok()
    }

    /// Forward query: the predicted hop for a commanded ω (no limits applied).
    ///
    /// # Errors
    /// [`PlanError::InvalidInput`] for NaN/infinite or negative inputs,
    /// [`PlanError::OutOfRange`] outside the table, [`PlanError::MissingInput`] for a
    /// swept μ_r left `None`, [`PlanError::InvalidCell`] when an interpolation corner
    /// holds no hop.
    pub fn forward(&self, q: &ForwardQuery) -> Result<Prediction, PlanError> {
        match self.table {
            Ok(view) => forward::predict(&view, q),
            Err(reason) => self.rigid.predict(q, reason),
        }
    }

    /// Inverse query: the ω for a hop of the requested distance and direction.
    ///
    /// # Errors
    /// See [`HopPlan`] and [`PlanError`]; never a plan beyond the limits.
    pub fn plan(&self, req: &HopRequest) -> Result<HopPlan, PlanError> {
        match self.table {
            Ok(view) => inverse::plan_table(&view, &self.limits, req),
            Err(reason) => self.rigid.plan(&self.limits, req, reason),
        }
    }

    /// Ground learning: the μ implied by an observed hop, with its uncertainty.
    ///
    /// # Errors
    /// [`PlanError::InvalidInput`], [`PlanError::OutOfRange`] (ω, μ_r or g outside the
    /// table), [`PlanError::Uninformative`] when θ and v do not depend on μ there.
    pub fn observe(&self, obs: &HopObservation) -> Result<MuObservation, PlanError> {
        match self.table {
            Ok(view) => learn::observe_table(&view, obs),
            Err(reason) => self.rigid.observe(obs, reason),
        }
    }
}

#[cfg(test)]
mod tests;
