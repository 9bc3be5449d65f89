//! A finished sweep: its cells' statistics with everything that produced them.

use super::aggregate::CellStats;
use super::params::SweepParams;
use super::run::Grid;
use hop_core::table::Provenance;

/// A finished sweep: one [`CellStats`] per cell in table order (ω fastest, then μ, μ_r,
/// g), with everything that produced it.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepTable {
    /// Hash of the parameters, scenario and evaluator.
    pub params_hash: String,
    /// The sweep's parameters (axes, seeds, bed).
    pub params: SweepParams,
    /// The scenario, as written into the table header.
    pub provenance: Provenance,
    /// The evaluator's further description.
    pub evaluator: serde_json::Value,
    /// The cells.
    pub cells: Vec<CellStats>,
}

impl SweepTable {
    /// Axis lengths `[ω, μ, μ_r, g]`.
    pub fn dims(&self) -> [usize; 4] {
        self.params.axes().map(|a| a.len())
    }

    /// The cell at axis indices `[ω, μ, μ_r, g]`.
    pub fn cell(&self, idx: [usize; 4]) -> &CellStats {
        &self.cells[Grid::new(&self.params).linear(idx)]
    }

    /// Number of cells the planner may use.
    pub fn valid_cells(&self) -> usize {
        self.cells.iter().filter(|c| c.is_valid()).count()
    }
}
