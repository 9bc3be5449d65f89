//! The parameters of a sweep: axes, seeds, bed preset; presets, sweep files and shards.
//!
//! Precedence when building [`SweepParams`]: the preset's values, then the sweep file's,
//! then the command-line flags.

use super::axis::{Axis, AxisError, AxisKind, AxisSpec};
use hop_core::hop::ReleaseRule;
use hop_core::material::LawChoice;
use hop_core::rover::RoverShape;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::path::Path;
use std::str::FromStr;

pub use crate::bed_preset::BedPreset;

/// A named set of defaults for the whole sweep.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Preset {
    /// The default: the graded patch (the firmware's accurate bed, 2 630 spheres), a
    /// handful of ω and μ values, two seeds.
    Quick,
    /// The study's grid on the full bed: ω 500–2000 rad/s, μ 0.1–0.7, μ_r 0.1–0.3,
    /// g 10⁻⁵ and 10⁻³ m/s².
    Paper,
}

impl Preset {
    /// The preset's parameters.
    pub fn params(self) -> SweepParams {
        let ax = |k, v: &[f64]| Axis {
            kind: k,
            values: v.to_vec(),
        };
        match self {
            Preset::Quick => SweepParams {
                preset: Some(self),
                omega: ax(AxisKind::Omega, &[500.0, 1000.0, 2000.0]),
                mu: ax(AxisKind::Mu, &[0.1, 0.3, 0.5, 0.7]),
                mu_r: ax(AxisKind::MuR, &[0.2]),
                g: ax(AxisKind::G, &[1e-4]),
                seeds: 2,
                seed_base: 0,
                bed: BedPreset::Graded,
                law: LawChoice::SEED,
                rover: RoverShape::Smooth,
                release: ReleaseRule::Horizon,
                hop_time_step: None,
            },
            Preset::Paper => SweepParams {
                preset: Some(self),
                omega: ax(AxisKind::Omega, &[500.0, 1000.0, 1500.0, 2000.0]),
                mu: ax(AxisKind::Mu, &[0.1, 0.3, 0.5, 0.7]),
                mu_r: ax(AxisKind::MuR, &[0.1, 0.2, 0.3]),
                g: ax(AxisKind::G, &[1e-5, 1e-3]),
                seeds: 3,
                seed_base: 0,
                bed: BedPreset::Paper,
                law: LawChoice::SEED,
                rover: RoverShape::Smooth,
                release: ReleaseRule::Horizon,
                hop_time_step: None,
            },
        }
    }
}

impl fmt::Display for Preset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Preset::Quick => "quick",
            Preset::Paper => "paper",
        })
    }
}

impl FromStr for Preset {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "quick" => Ok(Preset::Quick),
            "paper" => Ok(Preset::Paper),
            other => Err(format!("unknown preset `{other}` (known: quick, paper)")),
        }
    }
}

/// Everything that determines a sweep's table. Thread count, shard and output folder are
/// deliberately not in here: they do not change the result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepParams {
    /// The preset the values started from, if any (recorded, not used after resolution).
    pub preset: Option<Preset>,
    /// Torquer speeds ω, rad/s.
    pub omega: Axis,
    /// Sand friction μ.
    pub mu: Axis,
    /// Rolling friction μ_r.
    pub mu_r: Axis,
    /// Scenario gravity g, m/s².
    pub g: Axis,
    /// Seeds per cell.
    pub seeds: u32,
    /// The first seed; the seeds of a cell are `seed_base .. seed_base + seeds`.
    pub seed_base: u64,
    /// The sand bed.
    pub bed: BedPreset,
    /// The contact law's choices for every contact (left out when the seed's, so the
    /// seed law's sweeps keep their parameter hash).
    #[serde(default, skip_serializing_if = "LawChoice::is_seed")]
    pub law: LawChoice,
    /// The rover's contact surface (left out when smooth, so the smooth rover's sweeps
    /// keep their parameter hash).
    #[serde(default, skip_serializing_if = "RoverShape::is_smooth")]
    pub rover: RoverShape,
    /// The release rule (left out when the study's `horizon`, so its sweeps keep their
    /// parameter hash).
    #[serde(default, skip_serializing_if = "ReleaseRule::is_horizon")]
    pub release: ReleaseRule,
    /// The hops' own time step as a fraction of the Rayleigh time (left out when the bed's,
    /// so those sweeps keep their parameter hash).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hop_time_step: Option<f64>,
}

impl SweepParams {
    /// The axes in table order.
    pub fn axes(&self) -> [&Axis; 4] {
        [&self.omega, &self.mu, &self.mu_r, &self.g]
    }

    /// Replaces one axis.
    pub fn set_axis(&mut self, axis: Axis) {
        match axis.kind {
            AxisKind::Omega => self.omega = axis,
            AxisKind::Mu => self.mu = axis,
            AxisKind::MuR => self.mu_r = axis,
            AxisKind::G => self.g = axis,
        }
    }

    /// A one-line summary for logs and CSV comments.
    pub fn summary(&self) -> String {
        let list = |a: &Axis| {
            a.values
                .iter()
                .map(|v| format!("{v}"))
                .collect::<Vec<_>>()
                .join(",")
        };
        let law = if self.law.is_seed() {
            String::new()
        } else {
            format!(
                " tangential={} rolling_damping={}",
                self.law.tangential.name(),
                self.law.rolling_damping
            )
        };
        let law = if self.rover.is_smooth() {
            law
        } else {
            format!("{law} rover={}", crate::scenario::rover_name(&self.rover))
        };
        let law = if self.release.is_horizon() {
            law
        } else {
            format!("{law} release={}", self.release.name())
        };
        let law = match self.hop_time_step {
            None => law,
            Some(f) => format!("{law} hop_time_step={f}"),
        };
        format!(
            "preset={} bed={} omega_rad_s=[{}] mu=[{}] mu_r=[{}] g_m_s2=[{}] seeds={} seed_base={}{law}",
            self.preset.map_or("none".to_string(), |p| p.to_string()),
            self.bed,
            list(&self.omega),
            list(&self.mu),
            list(&self.mu_r),
            list(&self.g),
            self.seeds,
            self.seed_base
        )
    }

    /// Checks the values that axes do not check themselves.
    pub fn validate(&self) -> Result<(), ParamError> {
        if self.seeds == 0 {
            return Err(ParamError::NoSeeds);
        }
        if self.seeds > u32::from(u8::MAX) {
            return Err(ParamError::TooManySeeds(self.seeds));
        }
        if self
            .seed_base
            .checked_add(u64::from(self.seeds) - 1)
            .is_none()
        {
            return Err(ParamError::SeedOverflow {
                base: self.seed_base,
                seeds: self.seeds,
            });
        }
        for a in self.axes() {
            Axis::new(a.kind, a.values.clone())?;
        }
        core_axes(self).map_err(|e| ParamError::Table(e.to_string()))?;
        let cells: usize = self.axes().iter().map(|a| a.len()).product();
        if cells > HOST_TABLE_CELLS {
            return Err(ParamError::Table(format!(
                "{cells} cells, more than the {} a table may hold",
                HOST_TABLE_CELLS
            )));
        }
        Ok(())
    }
}

/// The largest table the host tools read or write, in cells: the codec writes into a
/// `Vec` of at most this many (each axis is limited to
/// [`hop_core::table::MAX_AXIS_LEN`] values anyway).
pub const HOST_TABLE_CELLS: usize = 1 << 16;

/// The table's axes in hop-core's (f32) form; fails if f32 merges two values.
pub fn core_axes(
    params: &SweepParams,
) -> Result<hop_core::table::Axes, hop_core::table::TableError> {
    let f = |a: &Axis| a.values.iter().map(|&v| v as f32).collect::<Vec<f32>>();
    hop_core::table::Axes::new(
        &f(&params.omega),
        &f(&params.mu),
        &f(&params.mu_r),
        &f(&params.g),
    )
}

/// Why sweep parameters were refused.
#[derive(Debug, thiserror::Error)]
pub enum ParamError {
    /// A bad axis.
    #[error(transparent)]
    Axis(#[from] AxisError),
    /// `--seeds 0`.
    #[error("--seeds must be at least 1")]
    NoSeeds,
    /// `--seed-base` + `--seeds` past the last u64.
    #[error(
        "--seed-base {base} with --seeds {seeds}: the seed range overflows u64 (the last seed would be past {max}); use a smaller --seed-base",
        max = u64::MAX
    )]
    SeedOverflow {
        /// The first seed.
        base: u64,
        /// Seeds per cell.
        seeds: u32,
    },
    /// More seeds than the table format records.
    #[error("--seeds {0} is too many (at most 255)")]
    TooManySeeds(u32),
    /// Axes the table format cannot hold (too long, or values equal in f32).
    #[error("the axes do not fit the table format: {0}")]
    Table(String),
    /// The sweep file could not be read.
    #[error("cannot read sweep file {path}: {source}")]
    ReadFile {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The sweep file is not valid TOML for a sweep.
    #[error("sweep file {path} is not a valid sweep: {message}")]
    ParseFile {
        /// The file.
        path: String,
        /// The parser's message.
        message: String,
    },
}

/// A sweep file (TOML). Every key is optional; keys set here override the preset, and
/// command-line flags override the file.
///
/// ```toml
/// preset = "quick"          # or "paper"
/// omega = "500:2000:4"      # or [500, 1000, 2000]
/// mu = [0.1, 0.3, 0.5, 0.7]
/// mu_r = [0.2]
/// g = [1e-4]
/// seeds = 3
/// seed_base = 0
/// bed = "patch"             # or "paper", "onboard", "spheres=1000,width=0.16,coarse=2.5"
/// hop_time_step = 0.2       # the hops' Δt / Rayleigh time (default: the bed's, 0.15)
/// ```
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Preset to start from.
    pub preset: Option<String>,
    /// ω axis.
    pub omega: Option<AxisSpec>,
    /// μ axis.
    pub mu: Option<AxisSpec>,
    /// μ_r axis.
    pub mu_r: Option<AxisSpec>,
    /// g axis.
    pub g: Option<AxisSpec>,
    /// Seeds per cell.
    pub seeds: Option<u32>,
    /// First seed.
    pub seed_base: Option<u64>,
    /// Bed preset.
    pub bed: Option<String>,
    /// Form of the tangential spring (`history`, `rescale`, `force`, `rescale_force`).
    pub tangential: Option<String>,
    /// Viscous rolling damping ratio η_r.
    pub rolling_damping: Option<f64>,
    /// Rover shape (`smooth`, `clump`, `clump:N`).
    pub rover: Option<String>,
    /// Release rule (`horizon`, `flight`).
    pub release: Option<String>,
    /// The hops' time step, a fraction of the Rayleigh time (default: the bed's).
    pub hop_time_step: Option<f64>,
}

impl SweepFile {
    /// Reads and parses a sweep file.
    pub fn load(path: &Path) -> Result<Self, ParamError> {
        let text = std::fs::read_to_string(path).map_err(|source| ParamError::ReadFile {
            path: path.display().to_string(),
            source,
        })?;
        toml::from_str(&text).map_err(|e| ParamError::ParseFile {
            path: path.display().to_string(),
            message: e.message().to_string(),
        })
    }
}

/// The command line's share of the parameters (all optional), as raw text.
#[derive(Clone, Debug, Default)]
pub struct ParamOverrides {
    /// `--preset`.
    pub preset: Option<String>,
    /// `--omega`.
    pub omega: Option<String>,
    /// `--mu`.
    pub mu: Option<String>,
    /// `--mu-r`.
    pub mu_r: Option<String>,
    /// `--g`.
    pub g: Option<String>,
    /// `--seeds`.
    pub seeds: Option<u32>,
    /// `--seed-base`.
    pub seed_base: Option<u64>,
    /// `--bed`.
    pub bed: Option<String>,
    /// `--tangential`.
    pub tangential: Option<String>,
    /// `--rolling-damping`.
    pub rolling_damping: Option<f64>,
    /// `--rover`.
    pub rover: Option<String>,
    /// `--release`.
    pub release: Option<String>,
    /// `--hop-time-step`.
    pub hop_time_step: Option<f64>,
    /// Where the axes came from, for messages: `None` for the command line (an error
    /// names the flag, `--mu: …`), else e.g. `"study file"` (`mu (study file): …`).
    pub axes_from: Option<String>,
}

/// Resolves preset → sweep file → flags into checked parameters.
pub fn resolve_params(
    file: Option<&SweepFile>,
    flags: &ParamOverrides,
) -> Result<SweepParams, anyhow::Error> {
    let preset_name = flags
        .preset
        .as_deref()
        .or(file.and_then(|f| f.preset.as_deref()))
        .unwrap_or("quick");
    let preset: Preset = preset_name.parse().map_err(anyhow::Error::msg)?;
    let mut p = preset.params();
    if let Some(f) = file {
        for (kind, spec) in [
            (AxisKind::Omega, &f.omega),
            (AxisKind::Mu, &f.mu),
            (AxisKind::MuR, &f.mu_r),
            (AxisKind::G, &f.g),
        ] {
            if let Some(spec) = spec {
                p.set_axis(
                    spec.resolve(kind)
                        .map_err(|e| anyhow::anyhow!("{kind} (sweep file): {e}"))?,
                );
            }
        }
        if let Some(s) = f.seeds {
            p.seeds = s;
        }
        if let Some(s) = f.seed_base {
            p.seed_base = s;
        }
        if let Some(b) = &f.bed {
            p.bed = b.parse().map_err(anyhow::Error::msg)?;
        }
    }
    for (kind, text) in [
        (AxisKind::Omega, &flags.omega),
        (AxisKind::Mu, &flags.mu),
        (AxisKind::MuR, &flags.mu_r),
        (AxisKind::G, &flags.g),
    ] {
        if let Some(t) = text {
            let axis = Axis::parse(kind, t).map_err(|e| match &flags.axes_from {
                None => anyhow::anyhow!("{}: {e}", kind.flag()),
                Some(from) => anyhow::anyhow!("{kind} ({from}): {e}"),
            })?;
            p.set_axis(axis);
        }
    }
    if let Some(s) = flags.seeds {
        p.seeds = s;
    }
    if let Some(s) = flags.seed_base {
        p.seed_base = s;
    }
    if let Some(b) = &flags.bed {
        p.bed = b.parse().map_err(anyhow::Error::msg)?;
    }
    p.law = crate::scenario::law_choice(
        flags
            .tangential
            .as_deref()
            .or(file.and_then(|f| f.tangential.as_deref())),
        flags
            .rolling_damping
            .or(file.and_then(|f| f.rolling_damping)),
        if flags.rolling_damping.is_some() {
            "--rolling-damping"
        } else {
            "rolling_damping (sweep file)"
        },
    )?;
    if let Some(r) = flags
        .rover
        .as_deref()
        .or(file.and_then(|f| f.rover.as_deref()))
    {
        p.rover = crate::scenario::parse_rover(r)?;
        // Checked now, not in the first run: a count the layout refuses on this bed's sand.
        let mut hop = crate::scenario::hop_params(0.5, 0.2, 1000.0);
        let radius = crate::scenario::bed_params(p.bed, 0.5, 0.2, 0).mean_radius;
        crate::scenario::apply_rover(&mut hop, p.rover, radius)?;
    }
    if let Some(r) = flags
        .release
        .as_deref()
        .or(file.and_then(|f| f.release.as_deref()))
    {
        p.release = crate::scenario::parse_release(r)?;
    }
    if let Some(f) = flags.hop_time_step.or(file.and_then(|f| f.hop_time_step)) {
        hop_core::world::RAYLEIGH_FRACTION
            .check(f)
            .map_err(|e| anyhow::anyhow!("hop time step: {e}"))?;
        p.hop_time_step = Some(f);
    }
    p.validate()?;
    Ok(p)
}

/// One share of a sweep: shard `k` of `n`, 1-based (`--shard 2/4`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, 1 ..= n.
    pub k: u32,
    /// Number of shards.
    pub n: u32,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { k: 1, n: 1 };
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

impl FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || format!("bad shard `{s}`: the form is K/N with 1 ≤ K ≤ N, e.g. 2/4");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let k: u32 = k.trim().parse().map_err(|_| bad())?;
        let n: u32 = n.trim().parse().map_err(|_| bad())?;
        if n == 0 || k == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn precedence() {
        let file: SweepFile =
            toml::from_str("preset = 'paper'\nmu = '0.2:0.4:3'\nseeds = 5").unwrap();
        let flags = ParamOverrides {
            seeds: Some(1),
            ..Default::default()
        };
        let p = resolve_params(Some(&file), &flags).unwrap();
        assert_eq!(p.bed, BedPreset::Paper);
        assert_eq!(p.mu.values.len(), 3);
        assert_eq!(p.seeds, 1);
        assert_eq!(p.omega, Preset::Paper.params().omega);
    }

    #[test]
    fn the_contact_law_comes_from_the_file_then_the_flags_and_the_seed_law_is_not_written() {
        use hop_core::contact::tangential::TangentialModel;
        let file: SweepFile =
            toml::from_str("tangential = 'force'\nrolling_damping = 0.3").unwrap();
        let p = resolve_params(Some(&file), &ParamOverrides::default()).unwrap();
        assert_eq!(p.law.tangential, TangentialModel::Force);
        assert_eq!(p.law.rolling_damping, 0.3);
        assert!(
            p.summary()
                .ends_with(" tangential=force rolling_damping=0.3")
        );
        let flags = ParamOverrides {
            tangential: Some("rescale_force".into()),
            ..Default::default()
        };
        let p = resolve_params(Some(&file), &flags).unwrap();
        assert_eq!(p.law.tangential, TangentialModel::RescaleForce);
        // The seed's law leaves the JSON form (and the parameter hash made of it) as it was.
        let seed = resolve_params(None, &ParamOverrides::default()).unwrap();
        assert!(seed.law.is_seed());
        assert!(!serde_json::to_string(&seed).unwrap().contains("law"));
        for (t, eta, msg) in [
            (Some("spring"), None, "unknown tangential spring `spring`"),
            (
                None,
                Some(1.5),
                "--rolling-damping: rolling damping ratio η_r must lie in [0, 1], got 1.5",
            ),
            (
                None,
                Some(f64::NAN),
                "--rolling-damping: rolling damping ratio η_r must lie in [0, 1], got NaN",
            ),
        ] {
            let flags = ParamOverrides {
                tangential: t.map(String::from),
                rolling_damping: eta,
                ..Default::default()
            };
            let e = resolve_params(None, &flags).unwrap_err().to_string();
            assert!(e.contains(msg), "{e}");
        }
    }

    #[test]
    fn shard_parse() {
        assert_eq!("2/4".parse::<Shard>().unwrap(), Shard { k: 2, n: 4 });
        assert!("0/4".parse::<Shard>().is_err());
        assert!("5/4".parse::<Shard>().is_err());
        assert!("x".parse::<Shard>().is_err());
    }

    #[test]
    fn unknown_preset() {
        let flags = ParamOverrides {
            preset: Some("fast".into()),
            ..Default::default()
        };
        let e = resolve_params(None, &flags).unwrap_err().to_string();
        assert!(e.contains("unknown preset `fast`"), "{e}");
    }

    #[test]
    fn the_rover_comes_from_the_file_then_the_flags_and_the_smooth_one_is_not_written() {
        use hop_core::rover::RoverShape;
        let file: SweepFile = toml::from_str("rover = 'clump'").unwrap();
        let p = resolve_params(Some(&file), &ParamOverrides::default()).unwrap();
        assert_eq!(p.rover, RoverShape::Clump { spheres: None });
        assert!(p.summary().ends_with(" rover=clump"), "{}", p.summary());
        let flags = ParamOverrides {
            rover: Some("clump:200".into()),
            ..Default::default()
        };
        let p = resolve_params(Some(&file), &flags).unwrap();
        assert_eq!(p.rover, RoverShape::Clump { spheres: Some(200) });
        assert!(serde_json::to_string(&p).unwrap().contains("\"rover\""));
        // The smooth rover leaves the JSON form (and the parameter hash) as it was.
        let smooth = resolve_params(None, &ParamOverrides::default()).unwrap();
        assert!(smooth.rover.is_smooth());
        assert!(!serde_json::to_string(&smooth).unwrap().contains("rover"));
        for (r, msg) in [
            ("clump:102", "multiple of 4"),
            ("clump:100", "multiple of 4"),
            ("round", "unknown rover `round`"),
        ] {
            let flags = ParamOverrides {
                rover: Some(r.into()),
                ..Default::default()
            };
            let e = resolve_params(None, &flags).unwrap_err();
            assert!(format!("{e:#}").contains(msg), "{r}: {e:#}");
        }
    }

    #[test]
    fn the_hop_time_step_comes_from_the_file_then_the_flags_and_is_checked() {
        let file: SweepFile = toml::from_str("hop_time_step = 0.2").unwrap();
        let p = resolve_params(Some(&file), &ParamOverrides::default()).unwrap();
        assert_eq!(p.hop_time_step, Some(0.2));
        assert!(
            p.summary().ends_with(" hop_time_step=0.2"),
            "{}",
            p.summary()
        );
        assert!(
            serde_json::to_string(&p)
                .unwrap()
                .contains("\"hop_time_step\":0.2")
        );
        let flags = ParamOverrides {
            hop_time_step: Some(0.25),
            ..Default::default()
        };
        let p = resolve_params(Some(&file), &flags).unwrap();
        assert_eq!(p.hop_time_step, Some(0.25));
        // The bed's step leaves the JSON form (and the parameter hash) as it was.
        let p = resolve_params(None, &ParamOverrides::default()).unwrap();
        assert!(!serde_json::to_string(&p).unwrap().contains("time_step"));
        for bad in [0.0, -0.1, 1.5, f64::NAN] {
            let flags = ParamOverrides {
                hop_time_step: Some(bad),
                ..Default::default()
            };
            let e = resolve_params(None, &flags).unwrap_err();
            assert!(format!("{e:#}").contains("hop time step"), "{bad}: {e:#}");
        }
    }

    #[test]
    fn the_release_rule_comes_from_the_file_then_the_flags_and_the_horizon_is_not_written() {
        use hop_core::hop::ReleaseRule;
        let file: SweepFile = toml::from_str("release = 'flight'").unwrap();
        let p = resolve_params(Some(&file), &ParamOverrides::default()).unwrap();
        assert_eq!(p.release, ReleaseRule::Flight);
        assert!(p.summary().ends_with(" release=flight"), "{}", p.summary());
        assert!(
            serde_json::to_string(&p)
                .unwrap()
                .contains("\"release\":\"flight\"")
        );
        let flags = ParamOverrides {
            release: Some("horizon".into()),
            ..Default::default()
        };
        let p = resolve_params(Some(&file), &flags).unwrap();
        assert_eq!(p.release, ReleaseRule::Horizon);
        // The study's rule leaves the JSON form (and the parameter hash) as it was.
        assert!(!serde_json::to_string(&p).unwrap().contains("release"));
        let flags = ParamOverrides {
            release: Some("late".into()),
            ..Default::default()
        };
        let e = resolve_params(None, &flags).unwrap_err();
        assert!(
            format!("{e:#}").contains("unknown release rule `late`"),
            "{e:#}"
        );
    }
}
