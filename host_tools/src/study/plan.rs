//! What a study compares, resolved once from its study file and the command's flags and
//! checked before anything is computed: the reference and the candidates with their seeds,
//! the grid, the tolerances and where finished runs or tables come from.

use super::Criteria;
use super::runs::{beds_of_folders, table_as_reference};
use crate::bed_preset::BedPreset;
use crate::sweep::SweepParams;
use crate::sweep::params::{ParamOverrides, resolve_params};
use crate::table_file::SweepTable;
use anyhow::Context;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The study file.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// Reference bed.
    pub reference: Option<String>,
    /// Candidate beds: a bed's name, or `{ bed = "…", seeds = N }` for a candidate with
    /// its own number of seeds per cell (e.g. one run with more seeds than the others).
    pub candidates: Option<Vec<CandidateEntry>>,
    /// Folders with reference runs.
    pub reference_from: Option<Vec<PathBuf>>,
    /// Folders with candidate runs (see `--candidate-from`).
    pub candidate_from: Option<Vec<PathBuf>>,
    /// The reference's finished table, or a list of tables of disjoint seeds (see
    /// `--reference-table`).
    pub reference_table: Option<OneOrMany>,
    /// Seeds per cell.
    pub seeds: Option<u32>,
    /// Seeds per cell on the reference bed (default: `seeds`).
    pub reference_seeds: Option<u32>,
    /// ω axis (list or range, as in sweep files).
    pub omega: Option<String>,
    /// μ axis.
    pub mu: Option<String>,
    /// μ_r axis.
    pub mu_r: Option<String>,
    /// g axis.
    pub g: Option<String>,
    /// |Δθ| tolerance, degrees.
    pub theta_tol_deg: Option<f64>,
    /// |Δv|/v tolerance.
    pub speed_tol: Option<f64>,
    /// RAM the patch world may take on target, KiB.
    pub world_budget_kib: Option<f64>,
}

/// A candidate of the study file: its bed, with or without its own seed count.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(untagged)]
pub enum CandidateEntry {
    /// A bed, run with the study's `seeds`.
    Bed(String),
    /// A bed with its own seeds per cell.
    WithSeeds(CandidateWithSeeds),
}

/// `{ bed = "…", seeds = N }` in a study file's `candidates`.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct CandidateWithSeeds {
    /// The bed.
    pub bed: String,
    /// Seeds per cell of this candidate (seeds 0 .. N).
    pub seeds: u32,
}

impl CandidateEntry {
    /// The bed's name and its own seed count, if it has one.
    pub fn parts(&self) -> (&str, Option<u32>) {
        match self {
            CandidateEntry::Bed(b) => (b, None),
            CandidateEntry::WithSeeds(c) => (&c.bed, Some(c.seeds)),
        }
    }
}

/// A study-file value that is one path or a list of paths.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(untagged)]
pub enum OneOrMany {
    /// One path.
    One(PathBuf),
    /// A list of paths.
    Many(Vec<PathBuf>),
}

impl OneOrMany {
    /// The paths.
    pub fn paths(&self) -> Vec<PathBuf> {
        match self {
            OneOrMany::One(p) => vec![p.clone()],
            OneOrMany::Many(v) => v.clone(),
        }
    }
}

/// The candidates when neither the file nor the flags name any.
pub const DEFAULT_CANDIDATES: [&str; 3] =
    ["onboard", "patch", "spheres=1000,width=0.16,coarse=2.5"];

/// Default RAM budget for the patch world, KiB: the firmware's
/// [`hop_core::onboard::TARGET_WORLD_BUDGET`] (256 KiB less 32 KiB for the stack, decoded
/// table and planner state; the rover_cycle firmware uses ≈ 20 KiB besides its world).
pub const DEFAULT_WORLD_BUDGET_KIB: f64 = (hop_core::onboard::TARGET_WORLD_BUDGET / 1024) as f64;

/// The largest `world_budget_kib` taken (1 GiB: far above any target's RAM).
pub const MAX_WORLD_BUDGET_KIB: f64 = 1_048_576.0;

/// A study-file number that must be finite, > 0 and ≤ `max`.
fn check_tolerance(key: &str, v: Option<f64>, max: f64, range: &str) -> anyhow::Result<()> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0 && x <= max) => {
            anyhow::bail!("{key} = {x} (study file) is out of range: it must be {range}")
        }
        _ => Ok(()),
    }
}

/// The command line's part of a study: each field overrides the study file's.
#[derive(Clone, Debug, Default)]
pub struct Flags {
    /// Study file (TOML).
    pub study: Option<PathBuf>,
    /// Candidate beds.
    pub candidates: Vec<String>,
    /// Reference bed.
    pub reference: Option<String>,
    /// More folders with reference runs.
    pub reference_from: Vec<PathBuf>,
    /// The reference as finished tables.
    pub reference_table: Vec<PathBuf>,
    /// More folders with candidate runs.
    pub candidate_from: Vec<PathBuf>,
    /// Seeds per cell.
    pub seeds: Option<u32>,
    /// Seeds per cell on the reference bed.
    pub reference_seeds: Option<u32>,
}

/// A study, resolved and checked.
#[derive(Clone, Debug)]
pub struct StudyPlan {
    /// The study file as read (axes and tolerances).
    pub file: StudyFile,
    /// The reference bed.
    pub reference: BedPreset,
    /// Seeds per cell on the reference.
    pub reference_seeds: u32,
    /// The candidates, in the order given.
    pub candidates: Vec<BedPreset>,
    /// Seeds per cell of each candidate: its own, or the study's.
    pub seeds_of: BTreeMap<BedPreset, u32>,
    /// The study's seeds per cell.
    pub seeds: u32,
    /// Folders with reference runs.
    pub reference_from: Vec<PathBuf>,
    /// The reference's finished tables (empty: the reference is run).
    pub reference_tables: Vec<PathBuf>,
    /// Folders with candidate runs, each with the candidate of its journal's bed.
    pub candidate_from: Vec<(PathBuf, BedPreset)>,
    /// The tolerances and the RAM budget.
    pub criteria: Criteria,
}

impl StudyPlan {
    /// Reads the study file (if any) and resolves it with `flags`: counts and tolerances
    /// are checked, naming where each came from.
    ///
    /// # Errors
    /// An unreadable study file, a zero seed count, a tolerance out of range, a bad or
    /// repeated candidate, a folder of candidate runs that matches no candidate.
    pub fn resolve(flags: &Flags) -> anyhow::Result<StudyPlan> {
        let file: StudyFile = match &flags.study {
            Some(p) => read_study_file(p)?,
            None => StudyFile::default(),
        };
        let reference: BedPreset = flags
            .reference
            .clone()
            .or(file.reference.clone())
            .unwrap_or_else(|| "paper".into())
            .parse()
            .map_err(anyhow::Error::msg)?;
        let seeds = flags.seeds.or(file.seeds).unwrap_or(2);
        if seeds == 0 {
            let from = if flags.seeds.is_some() {
                "--seeds"
            } else {
                "seeds"
            };
            anyhow::bail!("{from} must be at least 1, got 0");
        }
        if let Some(n) = flags.reference_seeds.or(file.reference_seeds)
            && n == 0
        {
            let from = if flags.reference_seeds.is_some() {
                "--reference-seeds"
            } else {
                "reference_seeds (study file)"
            };
            anyhow::bail!("{from} must be at least 1, got 0");
        }
        check_tolerance(
            "theta_tol_deg",
            file.theta_tol_deg,
            90.0,
            "degrees, in (0, 90]",
        )?;
        check_tolerance("speed_tol", file.speed_tol, 10.0, "relative, in (0, 10]")?;
        check_tolerance(
            "world_budget_kib",
            file.world_budget_kib,
            MAX_WORLD_BUDGET_KIB,
            "KiB, in (0, 1048576]",
        )?;
        let names: Vec<(String, Option<u32>)> = if !flags.candidates.is_empty() {
            flags.candidates.iter().map(|s| (s.clone(), None)).collect()
        } else {
            match &file.candidates {
                Some(v) => v
                    .iter()
                    .map(|c| {
                        let (bed, n) = c.parts();
                        (bed.to_string(), n)
                    })
                    .collect(),
                None => DEFAULT_CANDIDATES
                    .iter()
                    .map(|s| (s.to_string(), None))
                    .collect(),
            }
        };
        let mut candidates: Vec<BedPreset> = Vec::with_capacity(names.len());
        let mut seeds_of: BTreeMap<BedPreset, u32> = BTreeMap::new();
        for (name, own) in &names {
            let bed: BedPreset = name.parse().map_err(anyhow::Error::msg)?;
            if own == &Some(0) {
                anyhow::bail!("candidate {bed}: seeds must be at least 1");
            }
            if seeds_of.insert(bed, own.unwrap_or(seeds)).is_some() {
                anyhow::bail!("candidate {bed} is named twice");
            }
            candidates.push(bed);
        }
        let mut reference_from = file.reference_from.clone().unwrap_or_default();
        reference_from.extend(flags.reference_from.iter().cloned());
        let reference_tables: Vec<PathBuf> = if flags.reference_table.is_empty() {
            file.reference_table
                .as_ref()
                .map(OneOrMany::paths)
                .unwrap_or_default()
        } else {
            flags.reference_table.clone()
        };
        let mut candidate_from = file.candidate_from.clone().unwrap_or_default();
        candidate_from.extend(flags.candidate_from.iter().cloned());
        let candidate_from = beds_of_folders(&candidate_from, &candidates)?;
        let criteria = Criteria {
            theta_tol_deg: file.theta_tol_deg.unwrap_or(2.0),
            speed_tol: file.speed_tol.unwrap_or(0.10),
            world_budget_bytes: (file.world_budget_kib.unwrap_or(DEFAULT_WORLD_BUDGET_KIB) * 1024.0)
                as usize,
        };
        let reference_seeds = flags
            .reference_seeds
            .or(file.reference_seeds)
            .unwrap_or(seeds);
        Ok(StudyPlan {
            file,
            reference,
            reference_seeds,
            candidates,
            seeds_of,
            seeds,
            reference_from,
            reference_tables,
            candidate_from,
            criteria,
        })
    }

    /// Seeds per cell of `bed` (the reference's, or a candidate's own or the study's).
    pub fn seeds_for(&self, bed: BedPreset, is_reference: bool) -> u32 {
        if is_reference {
            self.reference_seeds
        } else {
            self.seeds_of.get(&bed).copied().unwrap_or(self.seeds)
        }
    }

    /// The sweep of the study's grid on `bed` with `seeds` seeds per cell.
    ///
    /// # Errors
    /// An axis of the study file that does not parse or is out of range.
    pub fn sweep_for(&self, bed: BedPreset, seeds: u32) -> anyhow::Result<SweepParams> {
        resolve_params(
            None,
            &ParamOverrides {
                preset: Some("quick".into()),
                omega: self.file.omega.clone(),
                mu: self.file.mu.clone(),
                mu_r: self.file.mu_r.clone(),
                g: self.file.g.clone(),
                seeds: Some(seeds),
                seed_base: None,
                bed: Some(bed.to_string()),
                tangential: None,
                rolling_damping: None,
                rover: None,
                release: None,
                hop_time_step: None,
                axes_from: Some("study file".into()),
            },
        )
    }

    /// Checks every bed's footprint, every sweep's parameters and every cell's scenario
    /// (physical ranges included), and reads the reference's finished tables: all before
    /// the first run. Returns the reference pooled from its tables, if it comes from
    /// tables.
    ///
    /// # Errors
    /// The first bed, sweep or table that is not right, naming it.
    pub fn check(&self) -> anyhow::Result<Option<SweepTable>> {
        for bed in std::iter::once(self.reference).chain(self.candidates.iter().copied()) {
            // Fail on a bad bed before hours of computing.
            super::footprint(bed)?;
        }
        self.sweep_for(self.reference, self.reference_seeds)
            .and_then(|p| crate::scenario::check_sweep(&p))
            .map_err(|e| {
                anyhow::anyhow!("the reference ({} seeds): {e:#}", self.reference_seeds)
            })?;
        for &bed in &self.candidates {
            self.sweep_for(bed, self.seeds_for(bed, false))
                .and_then(|p| crate::scenario::check_sweep(&p))
                .map_err(|e| anyhow::anyhow!("candidate {bed}: {e:#}"))?;
        }
        if self.reference_tables.is_empty() {
            return Ok(None);
        }
        let grid = self.sweep_for(self.reference, self.reference_seeds)?;
        let parts = self
            .reference_tables
            .iter()
            .map(|path| table_as_reference(path, &grid, self.reference))
            .collect::<anyhow::Result<Vec<_>>>()?;
        Ok(Some(crate::seed_pool::pool_tables(parts)?))
    }
}

fn read_study_file(p: &Path) -> anyhow::Result<StudyFile> {
    let text = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
    toml::from_str(&text).with_context(|| format!("parsing {}", p.display()))
}
