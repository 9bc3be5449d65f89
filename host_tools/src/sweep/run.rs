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

pub use hop_core::hop::NoHopReason;

/// Why a run gave no hop: the hop's own [`NoHopReason`], or [`FailKind::Other`] for a run
/// that did not reach the hop. Stored in the journal by name ([`FailKind::name`]):
/// `stuck`, `timeout`, `numerical`, `capacity`, `side_wall` or `other`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FailKind {
    /// The hop ran and gave no hop, for this reason.
    NoHop(NoHopReason),
    /// The run did not reach the hop: the host could not prepare its setup or bed (the
    /// parameters refused, the bed not built or not read from the cache).
    Other,
}

impl FailKind {
    /// All kinds, in tie-break order: the hop's reasons in [`NoHopReason::ALL`]'s order,
    /// then [`FailKind::Other`].
    pub const ALL: [FailKind; NoHopReason::ALL.len() + 1] = {
        let mut all = [FailKind::Other; NoHopReason::ALL.len() + 1];
        let mut i = 0;
        while i < NoHopReason::ALL.len() {
            all[i] = FailKind::NoHop(NoHopReason::ALL[i]);
            i += 1;
        }
        all
    };

    /// The name the journal stores: the hop's reason's ([`NoHopReason::name`]) or
    /// `"other"`.
    pub const fn name(self) -> &'static str {
        match self {
            FailKind::NoHop(r) => r.name(),
            FailKind::Other => "other",
        }
    }

    /// The kind of a [`FailKind::name`], if it is one.
    pub fn from_name(name: &str) -> Option<FailKind> {
        FailKind::ALL.iter().copied().find(|k| k.name() == name)
    }

    /// The hop's reason; `None` for [`FailKind::Other`].
    pub const fn reason(self) -> Option<NoHopReason> {
        match self {
            FailKind::NoHop(r) => Some(r),
            FailKind::Other => None,
        }
    }
}

impl From<NoHopReason> for FailKind {
    fn from(r: NoHopReason) -> Self {
        FailKind::NoHop(r)
    }
}

impl fmt::Display for FailKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for FailKind {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for FailKind {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        const NAMES: [&str; FailKind::ALL.len()] = {
            let mut names = [""; FailKind::ALL.len()];
            let mut i = 0;
            while i < names.len() {
                names[i] = FailKind::ALL[i].name();
                i += 1;
            }
            names
        };
        let name = String::deserialize(d)?;
        FailKind::from_name(&name).ok_or_else(|| serde::de::Error::unknown_variant(&name, &NAMES))
    }
}

/// The outcome of one run of a sweep: the launch velocity, or why there was none (the
/// sweep's counterpart of [`hop_core::hop::HopOutcome`], as the journal stores it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
// Externally tagged on purpose: an internally tagged enum buffers its fields, and with
// serde_json's `arbitrary_precision` (enabled in the workspace by defmt-decoder) buffered
// numbers no longer read back as f64 — every journal line would look corrupted.
#[serde(rename_all = "snake_case")]
pub enum RunOutcome {
    /// The rover was released.
    Hop(LaunchVelocity),
    /// No hop.
    Failed {
        /// Why.
        kind: FailKind,
        /// Human-readable detail (engine error text), may be empty.
        detail: String,
    },
}

impl RunOutcome {
    /// A failure with detail text.
    pub fn failed(kind: impl Into<FailKind>, detail: impl Into<String>) -> Self {
        RunOutcome::Failed {
            kind: kind.into(),
            detail: detail.into(),
        }
    }

    /// Turns a hop with non-finite numbers into a numerical failure, so that nothing
    /// non-finite reaches the journal or the table.
    pub fn sanitized(self) -> Self {
        match self {
            RunOutcome::Hop(h) if !h.is_finite() => RunOutcome::failed(
                NoHopReason::Numerical,
                "evaluator returned non-finite values",
            ),
            r => r,
        }
    }
}

/// Computes one run. Implementations must be deterministic (see [`RunSpec`]) and safe to
/// call from several threads at once.
pub trait Evaluator: Sync {
    /// Runs one hop.
    fn evaluate(&self, spec: &RunSpec) -> RunOutcome;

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_kind_is_stored_by_its_name_and_read_back() {
        let names: Vec<&str> = FailKind::ALL.iter().map(|k| k.name()).collect();
        assert_eq!(
            names,
            [
                "stuck",
                "timeout",
                "numerical",
                "capacity",
                "side_wall",
                "other"
            ]
        );
        for kind in FailKind::ALL {
            let json = serde_json::to_string(&kind).unwrap();
            assert_eq!(json, format!("\"{kind}\""));
            assert_eq!(serde_json::from_str::<FailKind>(&json).unwrap(), kind);
            assert_eq!(FailKind::from_name(kind.name()), Some(kind));
        }
        for r in NoHopReason::ALL {
            assert_eq!(FailKind::from(r).reason(), Some(r));
            assert_eq!(FailKind::from(r).name(), r.name());
        }
        assert_eq!(FailKind::Other.reason(), None);
        let e = serde_json::from_str::<FailKind>("\"sidewall\"").unwrap_err();
        assert!(e.to_string().contains("side_wall"), "{e}");
    }

    #[test]
    fn the_journals_results_read_as_they_were_written() {
        // Results as journals in docs/study hold them.
        for (line, kind) in [
            (
                r#"{"failed":{"kind":"other","detail":"the rover struck a side wall before release (bed too narrow)"}}"#,
                FailKind::Other,
            ),
            (
                r#"{"failed":{"kind":"numerical","detail":"excessive overlap (sphere 552)"}}"#,
                FailKind::NoHop(NoHopReason::Numerical),
            ),
            (
                r#"{"failed":{"kind":"stuck","detail":""}}"#,
                FailKind::NoHop(NoHopReason::Stuck),
            ),
            (
                r#"{"failed":{"kind":"side_wall","detail":""}}"#,
                FailKind::NoHop(NoHopReason::SideWall),
            ),
            (
                r#"{"failed":{"kind":"capacity","detail":""}}"#,
                FailKind::NoHop(NoHopReason::Capacity),
            ),
        ] {
            let r: RunOutcome = serde_json::from_str(line).unwrap();
            let RunOutcome::Failed { kind: k, .. } = &r else {
                panic!("{line}")
            };
            assert_eq!(*k, kind);
            assert_eq!(serde_json::to_string(&r).unwrap(), line);
        }
    }
}
