//! One run of a sweep — one hop at one cell and seed — and the evaluator that computes it.

use super::params::{BedPreset, SweepParams};
pub use hop_core::table::Provenance;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Everything one hop run depends on. A run's result must be a pure function of this
/// value (and of the evaluator's fixed scenario): same spec, bit-identical result, on any
/// thread, in any order, in any process.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunSpec {
    /// Index of the run in the whole sweep (`cell * seeds + seed_index`).
    pub run: usize,
    /// Linear cell index in table order (hop-core's: ω fastest, then μ, μ_r, g).
    pub cell: usize,
    /// Axis indices `[ω, μ, μ_r, g]` of the cell.
    pub index: [usize; 4],
    /// Index of the seed within the cell, `0 .. seeds`.
    pub seed_index: u32,
    /// Torquer speed ω, rad/s (positive; the table is for the +x direction).
    pub omega_rad_s: f64,
    /// Sand friction μ.
    pub mu: f64,
    /// Rolling friction μ_r.
    pub mu_r: f64,
    /// Scenario gravity g, m/s².
    pub g_m_s2: f64,
    /// The seed of the bed (and of anything else random in the run).
    pub seed: u64,
    /// The sand bed preset.
    pub bed: BedPreset,
}

impl RunSpec {
    /// The key of the settled bed this run starts from: runs that share it differ only in
    /// ω and g, so an evaluator can settle the bed once and reuse it.
    pub fn bed_key(&self) -> BedKey {
        BedKey {
            bed: self.bed,
            mu_bits: self.mu.to_bits(),
            mu_r_bits: self.mu_r.to_bits(),
            seed: self.seed,
        }
    }
}

/// Identifies a settled bed: bed preset, μ, μ_r and seed (values compared bit for bit).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct BedKey {
    /// Bed preset.
    pub bed: BedPreset,
    /// `mu.to_bits()`.
    pub mu_bits: u64,
    /// `mu_r.to_bits()`.
    pub mu_r_bits: u64,
    /// Bed seed.
    pub seed: u64,
}

impl BedKey {
    /// A file-name-safe name, e.g. for an on-disk bed cache.
    pub fn file_stem(&self) -> String {
        format!(
            "bed-{}-mu{:016x}-mur{:016x}-s{}",
            self.bed, self.mu_bits, self.mu_r_bits, self.seed
        )
    }
}

/// The measured launch velocity of a hop, as a sweep run records it (DESIGN §2.5).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LaunchVelocity {
    /// Hop angle θ from the vertical, radians (`atan(v_x / v_y)`).
    pub theta_rad: f64,
    /// Hop speed `|v|`, m/s.
    pub speed_m_s: f64,
    /// Horizontal launch velocity, m/s.
    pub vx_m_s: f64,
    /// Vertical launch velocity, m/s.
    pub vy_m_s: f64,
}

impl LaunchVelocity {
    /// From the launch velocity.
    pub fn from_velocity(vx: f64, vy: f64) -> Self {
        LaunchVelocity {
            theta_rad: vx.atan2(vy),
            speed_m_s: vx.hypot(vy),
            vx_m_s: vx,
            vy_m_s: vy,
        }
    }

    fn is_finite(&self) -> bool {
        self.theta_rad.is_finite()
            && self.speed_m_s.is_finite()
            && self.vx_m_s.is_finite()
            && self.vy_m_s.is_finite()
    }
}

/// Why a run gave no hop. The order of the variants breaks ties when a cell's seeds
/// failed for different reasons in equal numbers (earlier wins).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailKind {
    /// The rover did not leave the ground (it spun or sank in place).
    Stuck,
    /// No release within the run's time limit.
    Timeout,
    /// The engine refused the parameters or detected a blow-up.
    Numerical,
    /// A fixed capacity of the engine was exceeded.
    Capacity,
    /// Anything else the evaluator reports.
    Other,
}

impl FailKind {
    /// All kinds, in tie-break order.
    pub const ALL: [FailKind; 5] = [
        FailKind::Stuck,
        FailKind::Timeout,
        FailKind::Numerical,
        FailKind::Capacity,
        FailKind::Other,
    ];
}

impl fmt::Display for FailKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            FailKind::Stuck => "stuck",
            FailKind::Timeout => "timeout",
            FailKind::Numerical => "numerical",
            FailKind::Capacity => "capacity",
            FailKind::Other => "other",
        })
    }
}

/// The result of one run: a hop, or the reason there was none.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
// Externally tagged on purpose: an internally tagged enum buffers its fields, and with
// serde_json's `arbitrary_precision` (enabled in the workspace by defmt-decoder) buffered
// numbers no longer read back as f64 — every journal line would look corrupted.
#[serde(rename_all = "snake_case")]
pub enum RunResult {
    /// The rover was released.
    Hop(LaunchVelocity),
    /// No hop.
    Failed {
        /// The reason's class.
        kind: FailKind,
        /// Human-readable detail (engine error text), may be empty.
        detail: String,
    },
}

impl RunResult {
    /// A failure with detail text.
    pub fn failed(kind: FailKind, detail: impl Into<String>) -> Self {
        RunResult::Failed {
            kind,
            detail: detail.into(),
        }
    }

    /// Turns a hop with non-finite numbers into a numerical failure, so that nothing
    /// non-finite reaches the journal or the table.
    pub fn sanitized(self) -> Self {
        match self {
            RunResult::Hop(h) if !h.is_finite() => {
                RunResult::failed(FailKind::Numerical, "evaluator returned non-finite values")
            }
            r => r,
        }
    }
}

/// Computes one run. Implementations must be deterministic (see [`RunSpec`]) and safe to
/// call from several threads at once.
pub trait Evaluator: Sync {
    /// Runs one hop.
    fn evaluate(&self, spec: &RunSpec) -> RunResult;

    /// The scenario for the table header: rover, torquer, materials, bed size, slab
    /// factor, engine version. `seeds_per_cell` and `scenario_hash` are filled in by the
    /// sweep.
    fn provenance(&self) -> Provenance;

    /// Anything else that determines the results and is not in [`Provenance`] (time-step
    /// fraction, release horizon, timeout, patch dimensions, …), as JSON. Recorded in
    /// `provenance.json`; like the provenance it is part of the parameter hash, so a
    /// journal from a different engine or scenario is refused rather than mixed in.
    fn describe(&self) -> serde_json::Value;
}

/// The run grid of a sweep: cells (ω × μ × μ_r × g) times seeds.
#[derive(Clone, Debug)]
pub struct Grid<'a> {
    params: &'a SweepParams,
    dims: [usize; 4],
}

impl<'a> Grid<'a> {
    /// The grid of these parameters.
    pub fn new(params: &'a SweepParams) -> Self {
        let dims = params.axes().map(|a| a.len());
        Grid { params, dims }
    }

    /// Axis lengths `[ω, μ, μ_r, g]`.
    pub fn dims(&self) -> [usize; 4] {
        self.dims
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.dims.iter().product()
    }

    /// Number of runs (cells × seeds).
    pub fn runs(&self) -> usize {
        self.cells() * self.params.seeds as usize
    }

    /// Axis indices `[ω, μ, μ_r, g]` of a linear cell index. The order is hop-core's
    /// table order: `cell = i_ω + n_ω (i_μ + n_μ (i_μr + n_μr i_g))`.
    pub fn cell_index(&self, cell: usize) -> [usize; 4] {
        let [no, nm, nr, _] = self.dims;
        [
            cell % no,
            (cell / no) % nm,
            (cell / (no * nm)) % nr,
            cell / (no * nm * nr),
        ]
    }

    /// Linear cell index of axis indices `[ω, μ, μ_r, g]`.
    pub fn linear(&self, [i, j, k, l]: [usize; 4]) -> usize {
        let [no, nm, nr, _] = self.dims;
        i + no * (j + nm * (k + nr * l))
    }

    /// The spec of run `run`.
    pub fn spec(&self, run: usize) -> RunSpec {
        let seeds = self.params.seeds as usize;
        let cell = run / seeds;
        let seed_index = (run % seeds) as u32;
        let index = self.cell_index(cell);
        let p = self.params;
        RunSpec {
            run,
            cell,
            index,
            seed_index,
            omega_rad_s: p.omega.values[index[0]],
            mu: p.mu.values[index[1]],
            mu_r: p.mu_r.values[index[2]],
            g_m_s2: p.g.values[index[3]],
            // `SweepParams::validate` refuses a seed range past u64::MAX.
            seed: p.seed_base.saturating_add(u64::from(seed_index)),
            bed: p.bed,
        }
    }

    /// Index of the bed group of a run: runs in one group share a settled bed
    /// (same μ, μ_r, seed). Groups are numbered μ-major, then μ_r, then seed.
    pub fn bed_group(&self, run: usize) -> usize {
        let s = self.spec(run);
        let nr = self.dims[2];
        (s.index[1] * nr + s.index[2]) * self.params.seeds as usize + s.seed_index as usize
    }

    /// Number of bed groups.
    pub fn bed_groups(&self) -> usize {
        self.dims[1] * self.dims[2] * self.params.seeds as usize
    }

    /// The runs of one shard, in execution order. Whole bed groups are dealt round-robin
    /// to the shards (so a bed is settled in one shard only); within the list, runs of one
    /// bed group are adjacent, which keeps a bed on one worker thread most of the time.
    pub fn shard_runs(&self, k: u32, n: u32) -> Vec<usize> {
        let mut runs: Vec<usize> = (0..self.runs())
            .filter(|&r| self.bed_group(r) % n as usize == (k - 1) as usize)
            .collect();
        runs.sort_by_key(|&r| (self.bed_group(r), r));
        runs
    }
}
