//! The sand beds hops run on: named presets and custom patches (sphere count, box width,
//! coarse-graining factor, layout), written and read as one short string everywhere — on
//! the command line (`--bed`), in sweep and scenario files (`bed = "…"`), in journals and
//! in provenance.
//!
//! ```text
//! patch                                 2 400 spheres, 0.16 m (simulate's default)
//! paper                                 16 081 spheres, 0.40 m (the study's bed)
//! onboard                               the firmware's reduced patch (hop_core::onboard)
//! graded                                the graded patch (hop_core::onboard::graded_patch_bed;
//!                                       the quick tables)
//! spheres=1000,width=0.16,coarse=2.5    a custom patch
//! spheres=1400,width=0.16,substrate=3,surface=800
//!                                       a graded patch: 800 fine spheres on top of
//!                                       600 spheres 3 × larger (hop_core::bed::Graded)
//! …,pocket=0.1                          the fine layer 0.1 m wide, centred, as a plateau
//!                                       (SurfaceSpan::Plateau)
//! …,pocket=0.1,inlay=1                  … inlaid between substrate shoulders
//!                                       (SurfaceSpan::Inlaid)
//! …,level=1                             the fine layer poured onto the settled
//!                                       substrate to a level top (Graded::level)
//! …,slots=6                             the target world's contact pool holds 6
//!                                       entries per sphere, not 8: a hop whose contacts
//!                                       need more fails (TargetWorld)
//! ```
//!
//! The layout keys (`substrate`, `surface`, `pocket`, `inlay`, `level`) are the flat
//! fields of [`hop_core::bed::LayoutFields`]; the layout's rules are hop-core's
//! ([`hop_core::bed::LayoutError`]), applied to the bed the spec makes.

use crate::scenario::BED_GRAVITY;
use hop_core::bed::{BedLayout, BedParams, LayoutFields};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::cmp::Ordering;
use std::fmt;
use std::hash::{Hash, Hasher};
use std::str::FromStr;

/// A custom bed: `spheres` spheres of the study's sand with mean radius `coarse` × 0.63 mm
/// in a box `width` metres wide (host headroom, relaxation scaled to its depth), laid out
/// as `layout`.
///
/// Two specs are the same bed when their string forms (`Display`) are the same: the form
/// names every field, each number in its shortest exact decimal.
#[derive(Clone, Copy, Debug)]
pub struct BedSpec {
    /// Number of spheres.
    pub spheres: u32,
    /// Box width, m.
    pub width_m: f64,
    /// Coarse-graining factor: mean radius over the study's 0.63 mm (1 = the study's sand).
    pub coarse_grain: f64,
    /// Uniform, or a coarse substrate under a fine surface layer.
    pub layout: BedLayout,
}

/// The firmware world that would hold a bed (not the bed itself).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TargetWorld {
    /// Contact pool entries per sphere (K of `World<f32, N, K, C>`, whose pool holds N · K
    /// contacts); the host runs with [`crate::scenario::HOST_POOL_PER_SPHERE`] and fails a hop
    /// whose contacts needed more than K times the bed's spheres
    /// (`World::contact_pool_peak`).
    pub pool_per_sphere: usize,
}

/// Contact pool entries per sphere of a target world unless a bed says otherwise
/// (`slots=`).
pub const DEFAULT_TARGET_POOL_PER_SPHERE: usize = 8;

impl TargetWorld {
    /// A target world of [`DEFAULT_TARGET_POOL_PER_SPHERE`].
    pub const DEFAULT: TargetWorld = TargetWorld {
        pool_per_sphere: DEFAULT_TARGET_POOL_PER_SPHERE,
    };
}

/// The custom form of `--bed`, stated once for the help and the parser's messages.
macro_rules! custom_form {
    () => {
        "spheres=N,width=M[,coarse=F][,substrate=F,surface=S[,pocket=W[,inlay=1]][,level=1]][,slots=K]"
    };
}

/// The custom form of a bed: every key [`BedSpec`]'s parser takes.
pub const CUSTOM_FORM: &str = custom_form!();

/// The `--bed` help of every command, stated once: the presets ([`PRESETS`]) and the
/// custom form ([`CUSTOM_FORM`]).
pub const BED_HELP: &str = concat!(
    "Sand bed: `patch` (2 400 spheres, 0.16 m), `paper` (the study's 16 081 spheres, 0.40 m), \
     `onboard` (the firmware's patch), `graded` (the firmware's graded patch) or `",
    custom_form!(),
    "` (host_tools/README.md, \"Beds\")"
);

/// The named beds, each with its name in the string form.
pub const PRESETS: [(&str, BedPreset); 4] = [
    ("patch", BedPreset::Patch),
    ("paper", BedPreset::Paper),
    ("onboard", BedPreset::Onboard),
    ("graded", BedPreset::Graded),
];

impl BedSpec {
    /// True for a graded bed.
    pub fn is_graded(&self) -> bool {
        self.layout.is_graded()
    }

    /// The bed's parameters for sand of friction `mu`, rolling friction `mu_r`, lattice
    /// seed `seed` (the host's headroom and gravity not yet set).
    fn params(&self, mu: f64, mu_r: f64, seed: u64) -> BedParams {
        BedParams::new(self.spheres, self.width_m, mu, mu_r, seed)
            .with_coarse_grain(self.coarse_grain)
            .with_layout(self.layout)
    }

    fn key(&self) -> String {
        self.to_string()
    }
}

impl PartialEq for BedSpec {
    fn eq(&self, other: &Self) -> bool {
        self.key() == other.key()
    }
}
impl Eq for BedSpec {}
impl Hash for BedSpec {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.key().hash(state);
    }
}
impl PartialOrd for BedSpec {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for BedSpec {
    fn cmp(&self, other: &Self) -> Ordering {
        self.key().cmp(&other.key())
    }
}

/// The sand bed a hop runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum BedPreset {
    /// The reduced patch of `simulate`'s default: 2 400 spheres in 0.16 m (≈2.4 cm deep).
    Patch,
    /// The study's full bed (16 081 spheres, 0.40 m wide, ≈6.4 cm deep).
    Paper,
    /// The firmware's reduced patch, exactly as `hop_core::onboard::patch_bed` defines it.
    Onboard,
    /// The graded patch, exactly as `hop_core::onboard::graded_patch_bed` defines it (the
    /// quick tables' bed).
    Graded,
    /// Any other patch, and the target world that would hold it.
    Custom(BedSpec, TargetWorld),
}

impl BedPreset {
    /// The bed's parameters for sand of friction `mu`, rolling friction `mu_r`, lattice
    /// seed `seed`, relaxed under the tables' gravity.
    pub fn params(self, mu: f64, mu_r: f64, seed: u64) -> BedParams {
        let mut p = match self {
            BedPreset::Patch => BedParams::new(2400, 0.16, mu, mu_r, seed),
            BedPreset::Paper => BedParams::paper(mu, mu_r, seed),
            BedPreset::Onboard => return hop_core::onboard::patch_bed(mu, mu_r, seed),
            BedPreset::Graded => return hop_core::onboard::graded_patch_bed(mu, mu_r, seed),
            BedPreset::Custom(s, _) => s.params(mu, mu_r, seed),
        };
        p.gravity = BED_GRAVITY;
        p.headroom = 0.1;
        p
    }

    /// Sphere count, box width (m), coarse-graining factor and layout of the bed.
    pub fn spec(self) -> BedSpec {
        match self {
            BedPreset::Custom(s, _) => s,
            other => {
                let p = other.params(0.5, 0.2, 0);
                BedSpec {
                    spheres: p.count,
                    width_m: p.width,
                    coarse_grain: p.mean_radius / BedParams::paper(0.5, 0.2, 0).mean_radius,
                    layout: p.layout,
                }
            }
        }
    }

    /// The target world that would hold the bed.
    pub fn target(self) -> TargetWorld {
        let pool_per_sphere = match self {
            BedPreset::Custom(_, t) => return t,
            BedPreset::Graded => hop_core::onboard::GRADED_POOL_PER_SPHERE,
            BedPreset::Onboard => hop_core::onboard::PATCH_POOL_PER_SPHERE,
            BedPreset::Patch | BedPreset::Paper => DEFAULT_TARGET_POOL_PER_SPHERE,
        };
        TargetWorld { pool_per_sphere }
    }
}

impl fmt::Display for BedSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "spheres={},width={},coarse={}",
            self.spheres, self.width_m, self.coarse_grain
        )?;
        let l = LayoutFields::from(self.layout);
        let d = LayoutFields::default();
        if l.substrate_grain != d.substrate_grain {
            write!(
                f,
                ",substrate={},surface={}",
                l.substrate_grain, l.surface_count
            )?;
        }
        if l.surface_width != d.surface_width {
            write!(f, ",pocket={}", l.surface_width)?;
        }
        if l.surface_inlaid {
            f.write_str(",inlay=1")?;
        }
        if l.surface_level {
            f.write_str(",level=1")?;
        }
        Ok(())
    }
}

impl fmt::Display for BedPreset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let BedPreset::Custom(s, t) = self else {
            let (name, _) = PRESETS.iter().find(|(_, b)| b == self).ok_or(fmt::Error)?;
            return f.write_str(name);
        };
        s.fmt(f)?;
        if *t != TargetWorld::DEFAULT {
            write!(f, ",slots={}", t.pool_per_sphere)?;
        }
        Ok(())
    }
}

impl FromStr for BedPreset {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if let Some((_, b)) = PRESETS.iter().find(|(name, _)| *name == s.trim()) {
            return Ok(*b);
        }
        let names: Vec<&str> = PRESETS.iter().map(|(name, _)| *name).collect();
        let usage = format!("known beds: {}, or `{CUSTOM_FORM}`", names.join(", "));
        let mut spheres = None;
        let mut width = None;
        let mut coarse = 1.0;
        let mut layout = LayoutFields::default();
        let mut target = TargetWorld::DEFAULT;
        for part in s.split(',') {
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| format!("unknown bed `{s}` ({usage})"))?;
            let v = v.trim();
            let bad = |what: &str| format!("bed `{s}`: {k} must be {what}");
            let whole = || v.parse::<u32>().map_err(|_| bad("a whole number"));
            let number = || v.parse::<f64>().map_err(|_| bad("a number"));
            let positive = || match number()? {
                x if x.is_finite() && x > 0.0 => Ok(x),
                _ => Err(bad("positive")),
            };
            let flag = || match v {
                "1" => Ok(true),
                "0" => Ok(false),
                _ => Err(bad("0 or 1")),
            };
            match k.trim() {
                "spheres" => match whole()? {
                    0 => return Err(bad("at least 1")),
                    n => spheres = Some(n),
                },
                "width" => width = Some(positive()?),
                "coarse" => coarse = positive()?,
                "substrate" => layout.substrate_grain = number()?,
                "surface" => layout.surface_count = whole()?,
                "pocket" => layout.surface_width = number()?,
                "inlay" => layout.surface_inlaid = flag()?,
                "level" => layout.surface_level = flag()?,
                "slots" => {
                    let host = crate::scenario::HOST_POOL_PER_SPHERE;
                    target.pool_per_sphere = match v.parse::<usize>() {
                        Ok(k) if (1..=host).contains(&k) => k,
                        _ => {
                            return Err(bad(&format!(
                                "1 to {host} (the host world's pool entries per sphere)"
                            )));
                        }
                    };
                }
                other => return Err(format!("bed `{s}`: unknown key `{other}` ({usage})")),
            }
        }
        let (Some(spheres), Some(width_m)) = (spheres, width) else {
            return Err(format!(
                "bed `{s}`: a custom bed needs spheres= and width= ({usage})"
            ));
        };
        let layout_error = |e| format!("bed `{s}`: {e} ({usage})");
        let spec = BedSpec {
            spheres,
            width_m,
            coarse_grain: coarse,
            layout: BedLayout::from_fields(layout).map_err(layout_error)?,
        };
        let p = spec.params(0.5, 0.2, 0);
        p.layout
            .check(p.count, p.width, p.radius_spread)
            .map_err(layout_error)?;
        Ok(BedPreset::Custom(spec, target))
    }
}

impl Serialize for BedPreset {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for BedPreset {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_custom_specs_round_trip() {
        for s in [
            "patch",
            "paper",
            "onboard",
            "graded",
            "spheres=1000,width=0.16,coarse=2.5",
            "spheres=6400,width=0.16,coarse=1",
            "spheres=1400,width=0.16,coarse=1,substrate=3,surface=800",
            "spheres=1800,width=0.4,coarse=1,substrate=4,surface=770,pocket=0.1",
            "spheres=1461,width=0.26,coarse=1,substrate=4,surface=840,pocket=0.1,inlay=1",
            "spheres=1680,width=0.4,coarse=1,substrate=4,surface=840,pocket=0.1,level=1,slots=6",
            "spheres=1000,width=0.16,coarse=2.5,slots=7",
        ] {
            let b: BedPreset = s.parse().unwrap();
            assert_eq!(b.to_string(), s);
            let json = serde_json::to_string(&b).unwrap();
            assert_eq!(json, format!("\"{s}\""));
            assert_eq!(serde_json::from_str::<BedPreset>(&json).unwrap(), b);
        }
        let b: BedPreset = "spheres=10, width=0.1".parse().unwrap();
        assert_eq!(b.spec().coarse_grain, 1.0);
    }

    #[test]
    fn bad_specs_are_refused_with_the_reason() {
        for (s, why) in [
            ("sand", "known beds"),
            ("spheres=0,width=0.1", "at least 1"),
            ("spheres=10", "needs spheres= and width="),
            ("spheres=10,width=-1", "positive"),
            ("spheres=10,width=0.1,coarse=nan", "positive"),
            ("spheres=10,width=0.1,depth=3", "unknown key"),
            (
                "spheres=10,width=0.1,substrate=3",
                "surface layer must hold at least 1 sphere",
            ),
            ("spheres=10,width=0.1,surface=3", "needs a graded bed"),
            (
                "spheres=10,width=0.1,substrate=1,surface=3",
                "needs a graded bed",
            ),
            (
                "spheres=10,width=0.1,substrate=1.1,surface=3",
                "separate the species",
            ),
            (
                "spheres=10,width=0.1,substrate=3,surface=10",
                "fewer than the bed",
            ),
            ("spheres=10,width=0.1,pocket=0.05", "needs a graded bed"),
            (
                "spheres=10,width=0.1,substrate=3,surface=5,pocket=0.1",
                "below the box's",
            ),
            (
                "spheres=10,width=0.1,substrate=3,surface=5,inlay=1",
                "needs a width below the box's (a pocket)",
            ),
            (
                "spheres=10,width=0.1,substrate=3,surface=5,pocket=0.05,inlay=yes",
                "0 or 1",
            ),
            ("spheres=10,width=0.1,level=1", "needs a graded bed"),
            ("spheres=10,width=0.1,slots=0", "1 to 8"),
            ("spheres=10,width=0.1,slots=9", "1 to 8"),
        ] {
            let e = s.parse::<BedPreset>().unwrap_err();
            assert!(e.contains(why), "{s}: {e}");
        }
    }

    #[test]
    fn the_graded_preset_is_its_custom_spec() {
        let custom: BedPreset =
            "spheres=2630,width=0.4,substrate=3,surface=1220,pocket=0.1,level=1,slots=2"
                .parse()
                .unwrap();
        for (mu, seed) in [(0.1, 0), (0.7, 3)] {
            assert_eq!(
                BedPreset::Graded.params(mu, 0.2, seed),
                custom.params(mu, 0.2, seed)
            );
        }
        let s = BedPreset::Graded.spec();
        assert_eq!(
            (s.spheres, s.layout),
            (2630, hop_core::onboard::GRADED_LAYOUT.into())
        );
        assert_eq!(custom.spec(), s);
        assert_eq!(
            BedPreset::Graded.target().pool_per_sphere,
            hop_core::onboard::GRADED_POOL_PER_SPHERE
        );
        assert_eq!(
            BedPreset::Onboard.target().pool_per_sphere,
            hop_core::onboard::PATCH_POOL_PER_SPHERE
        );
    }

    #[test]
    fn custom_bed_scales_radius_and_relaxation() {
        let b: BedPreset = "spheres=1000,width=0.16,coarse=2.5".parse().unwrap();
        let p = b.params(0.5, 0.2, 3);
        let base = BedParams::new(1000, 0.16, 0.5, 0.2, 3);
        assert_eq!(p.count, 1000);
        assert!((p.mean_radius / base.mean_radius - 2.5).abs() < 1e-12);
        assert!(p.relax_time > base.relax_time);
        assert_eq!(p.gravity, BED_GRAVITY);
        let s = BedPreset::Paper.spec();
        assert_eq!((s.spheres, s.width_m, s.coarse_grain), (16081, 0.40, 1.0));
        assert_eq!(
            BedPreset::Onboard.spec().spheres,
            hop_core::onboard::PATCH_SPHERES
        );
    }

    /// The serialized parameters of the presets and of custom beds of each layout, as
    /// the bed cache's file names and the sweeps' hashes were made from them.
    #[test]
    fn the_serialized_parameters_keep_their_form() {
        for (bed, json) in [
            (
                "patch",
                r#"{"count":2400,"width":0.16,"mean_radius":0.00063,"radius_spread":0.1,"sand":{"young":50000000.0,"poisson":0.2,"density":2650.0,"restitution":0.5,"friction":0.5,"rolling_friction":0.2},"wall":{"young":50000000.0,"poisson":0.2,"density":2650.0,"restitution":0.5,"friction":0.5,"rolling_friction":0.2},"damping":"Seed","time_step":{"RayleighFraction":0.15},"headroom":0.1,"seed":0,"prep_gravity":9.81,"gravity":0.0001,"settle_energy_ratio":0.0001,"min_settle_time":0.02,"max_settle_time":2.0,"relax_time":0.26012448}"#,
            ),
            (
                "paper",
                r#"{"count":16081,"width":0.4,"mean_radius":0.00063,"radius_spread":0.1,"sand":{"young":50000000.0,"poisson":0.2,"density":2650.0,"restitution":0.5,"friction":0.5,"rolling_friction":0.2},"wall":{"young":50000000.0,"poisson":0.2,"density":2650.0,"restitution":0.5,"friction":0.5,"rolling_friction":0.2},"damping":"Seed","time_step":{"RayleighFraction":0.15},"headroom":0.1,"seed":0,"prep_gravity":9.81,"gravity":0.0001,"settle_energy_ratio":0.0001,"min_settle_time":0.02,"max_settle_time":2.0,"relax_time":0.66727584}"#,
            ),
            (
                "onboard",
                r#"{"count":1030,"width":0.16,"mean_radius":0.001575,"radius_spread":0.1,"sand":{"young":50000000.0,"poisson":0.2,"density":2650.0,"restitution":0.5,"friction":0.5,"rolling_friction":0.2},"wall":{"young":50000000.0,"poisson":0.2,"density":2650.0,"restitution":0.5,"friction":0.5,"rolling_friction":0.2},"damping":"Seed","time_step":{"RayleighFraction":0.15},"headroom":0.1,"seed":0,"prep_gravity":9.81,"gravity":0.0001,"settle_energy_ratio":0.0001,"min_settle_time":0.02,"max_settle_time":2.0,"relax_time":0.6785856000000001}"#,
            ),
            (
                "graded",
                r#"{"count":2630,"width":0.4,"mean_radius":0.00063,"radius_spread":0.1,"sand":{"young":50000000.0,"poisson":0.2,"density":2650.0,"restitution":0.5,"friction":0.5,"rolling_friction":0.2},"wall":{"young":50000000.0,"poisson":0.2,"density":2650.0,"restitution":0.5,"friction":0.5,"rolling_friction":0.2},"damping":"Seed","time_step":{"RayleighFraction":0.15},"headroom":0.1,"seed":0,"prep_gravity":9.81,"gravity":0.0001,"settle_energy_ratio":0.0001,"min_settle_time":0.02,"max_settle_time":2.0,"relax_time":0.7238246400000001,"substrate_grain":3.0,"surface_count":1220,"surface_width":0.1,"surface_level":true}"#,
            ),
            (
                "spheres=1000,width=0.16,coarse=2.5",
                r#"{"count":1000,"width":0.16,"mean_radius":0.001575,"radius_spread":0.1,"sand":{"young":50000000.0,"poisson":0.2,"density":2650.0,"restitution":0.5,"friction":0.5,"rolling_friction":0.2},"wall":{"young":50000000.0,"poisson":0.2,"density":2650.0,"restitution":0.5,"friction":0.5,"rolling_friction":0.2},"damping":"Seed","time_step":{"RayleighFraction":0.15},"headroom":0.1,"seed":0,"prep_gravity":9.81,"gravity":0.0001,"settle_energy_ratio":0.0001,"min_settle_time":0.02,"max_settle_time":2.0,"relax_time":0.6785856000000001}"#,
            ),
            (
                "spheres=1461,width=0.26,coarse=1,substrate=4,surface=840,pocket=0.1,inlay=1",
                r#"{"count":1461,"width":0.26,"mean_radius":0.00063,"radius_spread":0.1,"sand":{"young":50000000.0,"poisson":0.2,"density":2650.0,"restitution":0.5,"friction":0.5,"rolling_friction":0.2},"wall":{"young":50000000.0,"poisson":0.2,"density":2650.0,"restitution":0.5,"friction":0.5,"rolling_friction":0.2},"damping":"Seed","time_step":{"RayleighFraction":0.15},"headroom":0.1,"seed":0,"prep_gravity":9.81,"gravity":0.0001,"settle_energy_ratio":0.0001,"min_settle_time":0.02,"max_settle_time":2.0,"relax_time":0.7351344,"substrate_grain":4.0,"surface_count":840,"surface_width":0.1,"surface_inlaid":true}"#,
            ),
            (
                "spheres=1680,width=0.4,coarse=1,substrate=4,surface=840,pocket=0.1,inlay=1,level=1,slots=6",
                r#"{"count":1680,"width":0.4,"mean_radius":0.00063,"radius_spread":0.1,"sand":{"young":50000000.0,"poisson":0.2,"density":2650.0,"restitution":0.5,"friction":0.5,"rolling_friction":0.2},"wall":{"young":50000000.0,"poisson":0.2,"density":2650.0,"restitution":0.5,"friction":0.5,"rolling_friction":0.2},"damping":"Seed","time_step":{"RayleighFraction":0.15},"headroom":0.1,"seed":0,"prep_gravity":9.81,"gravity":0.0001,"settle_energy_ratio":0.0001,"min_settle_time":0.02,"max_settle_time":2.0,"relax_time":0.5994172799999999,"substrate_grain":4.0,"surface_count":840,"surface_width":0.1,"surface_inlaid":true,"surface_level":true}"#,
            ),
        ] {
            let p = bed.parse::<BedPreset>().unwrap().params(0.5, 0.2, 0);
            assert_eq!(serde_json::to_string(&p).unwrap(), json, "{bed}");
            assert_eq!(serde_json::from_str::<BedParams>(json).unwrap(), p, "{bed}");
        }
    }

    #[test]
    fn the_help_names_every_preset_and_the_custom_form() {
        for (name, _) in PRESETS {
            assert!(BED_HELP.contains(&format!("`{name}` (")), "{name}");
        }
        assert!(BED_HELP.contains(&format!("`{CUSTOM_FORM}`")));
        // Every key of the custom form is parsed.
        let all = "spheres=1680,width=0.4,coarse=1,substrate=4,surface=840,pocket=0.1,inlay=1,level=1,slots=6";
        for part in all.split(',') {
            let (key, _) = part.split_once('=').unwrap();
            assert!(CUSTOM_FORM.contains(&format!("{key}=")), "{key}");
        }
        assert_eq!(all.parse::<BedPreset>().unwrap().to_string(), all);
    }
}
