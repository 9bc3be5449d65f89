//! The sand beds hops run on: named presets and custom patches (sphere count, box width,
//! coarse-graining factor), written and read as one short string everywhere — on the
//! command line (`--bed`), in sweep and scenario files (`bed = "…"`), in journals and in
//! provenance.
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
//!                                       600 spheres 3 × larger (BedParams::with_coarse_substrate)
//! …,pocket=0.1                          the fine layer 0.1 m wide, centred, as a plateau
//! …,pocket=0.1,inlay=1                  … inlaid between substrate shoulders
//!                                       (BedParams::surface_inlaid)
//! …,level=1                             the fine layer poured onto the settled
//!                                       substrate to a level top (BedParams::surface_level)
//! …,slots=6                             the target world's contact pool holds 6
//!                                       entries per sphere, not 8: a hop whose contacts
//!                                       need more fails
//! ```

use crate::scenario::BED_GRAVITY;
use hop_core::bed::BedParams;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::cmp::Ordering;
use std::fmt;
use std::hash::{Hash, Hasher};
use std::str::FromStr;

/// A custom bed: `spheres` spheres of the study's sand with mean radius `coarse` × 0.63 mm
/// in a box `width` metres wide (host headroom, relaxation scaled to its depth).
#[derive(Clone, Copy, Debug)]
pub struct BedSpec {
    /// Number of spheres.
    pub spheres: u32,
    /// Box width, m.
    pub width_m: f64,
    /// Coarse-graining factor: mean radius over the study's 0.63 mm (1 = the study's sand).
    pub coarse_grain: f64,
    /// Graded bed: radius factor of the coarse substrate under the surface layer (1 = a
    /// uniform bed).
    pub substrate_grain: f64,
    /// Graded bed: spheres of the fine surface layer (0 in a uniform bed).
    pub surface: u32,
    /// Graded bed: width of the fine surface layer, m, centred (0 = the whole box).
    pub pocket_m: f64,
    /// Graded bed with a pocket: the fine layer is inlaid between substrate shoulders
    /// rather than lying on the substrate as a plateau.
    pub inlaid: bool,
    /// Graded bed: the fine layer is poured to a level top (`BedParams::surface_level`).
    pub level: bool,
    /// Contact pool entries per sphere of the firmware world that would hold this bed
    /// (K of `World<f32, N, K, C>`, whose pool holds N · K contacts); the host runs with
    /// [`crate::scenario::HOST_CONTACT_SLOTS`] and fails a hop whose contacts needed more than
    /// K times the bed's spheres (`World::contact_pool_peak`).
    pub contact_slots: usize,
}

/// The `--bed` help of every command, stated once: the presets and the custom form with
/// every key [`BedSpec`]'s parser takes.
pub const BED_HELP: &str = "Sand bed: `patch` (2 400 spheres, 0.16 m), `paper` (the study's 16 081 \
spheres, 0.40 m), `onboard` (the firmware's patch), `graded` (the firmware's graded patch) or \
`spheres=N,width=M[,coarse=F][,substrate=F,surface=S[,pocket=W[,inlay=1]][,level=1]][,slots=K]` \
(host_tools/README.md, \"Beds\")";

/// Contact pool entries per sphere of a target world unless a bed says otherwise
/// (`slots=`).
pub const DEFAULT_TARGET_SLOTS: usize = 8;

impl BedSpec {
    fn key(&self) -> (u32, u64, u64, u64, u32, u64, bool, bool, usize) {
        (
            self.spheres,
            self.width_m.to_bits(),
            self.coarse_grain.to_bits(),
            self.substrate_grain.to_bits(),
            self.surface,
            self.pocket_m.to_bits(),
            self.inlaid,
            self.level,
            self.contact_slots,
        )
    }

    /// True for a graded bed.
    pub fn is_graded(&self) -> bool {
        self.substrate_grain != 1.0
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
    /// Any other patch.
    Custom(BedSpec),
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
            BedPreset::Custom(s) => {
                let p = BedParams::new(s.spheres, s.width_m, mu, mu_r, seed)
                    .with_coarse_grain(s.coarse_grain);
                if s.is_graded() {
                    let mut p = p.with_coarse_substrate(s.substrate_grain, s.surface);
                    p.surface_width = s.pocket_m;
                    p.surface_inlaid = s.inlaid;
                    p.surface_level = s.level;
                    p.relax_time = p.default_relax_time();
                    p
                } else {
                    p
                }
            }
        };
        p.gravity = BED_GRAVITY;
        p.headroom = 0.1;
        p
    }

    /// Sphere count, box width (m) and coarse-graining factor of the bed.
    pub fn spec(self) -> BedSpec {
        match self {
            BedPreset::Custom(s) => s,
            other => {
                let p = other.params(0.5, 0.2, 0);
                BedSpec {
                    spheres: p.count,
                    width_m: p.width,
                    coarse_grain: p.mean_radius / BedParams::paper(0.5, 0.2, 0).mean_radius,
                    substrate_grain: p.substrate_grain,
                    surface: p.surface_count,
                    pocket_m: p.surface_width,
                    inlaid: p.surface_inlaid,
                    level: p.surface_level,
                    contact_slots: match other {
                        BedPreset::Graded => hop_core::onboard::GRADED_CONTACT_SLOTS,
                        BedPreset::Onboard => hop_core::onboard::PATCH_CONTACT_SLOTS,
                        _ => DEFAULT_TARGET_SLOTS,
                    },
                }
            }
        }
    }
}

impl fmt::Display for BedPreset {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BedPreset::Patch => f.write_str("patch"),
            BedPreset::Paper => f.write_str("paper"),
            BedPreset::Onboard => f.write_str("onboard"),
            BedPreset::Graded => f.write_str("graded"),
            BedPreset::Custom(s) => {
                write!(
                    f,
                    "spheres={},width={},coarse={}",
                    s.spheres, s.width_m, s.coarse_grain
                )?;
                if s.is_graded() {
                    write!(f, ",substrate={},surface={}", s.substrate_grain, s.surface)?;
                }
                if s.pocket_m != 0.0 {
                    write!(f, ",pocket={}", s.pocket_m)?;
                }
                if s.inlaid {
                    f.write_str(",inlay=1")?;
                }
                if s.level {
                    f.write_str(",level=1")?;
                }
                if s.contact_slots != DEFAULT_TARGET_SLOTS {
                    write!(f, ",slots={}", s.contact_slots)?;
                }
                Ok(())
            }
        }
    }
}

impl FromStr for BedPreset {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim() {
            "patch" => return Ok(BedPreset::Patch),
            "paper" => return Ok(BedPreset::Paper),
            "onboard" => return Ok(BedPreset::Onboard),
            "graded" => return Ok(BedPreset::Graded),
            _ => {}
        }
        let usage = "known beds: patch, paper, onboard, graded, or \
                     `spheres=N,width=M[,coarse=F][,substrate=F,surface=S[,pocket=W[,inlay=1]][,level=1]][,slots=K]`";
        let mut spheres = None;
        let mut width = None;
        let mut coarse = 1.0;
        let mut substrate = None;
        let mut surface = None;
        let mut pocket = 0.0;
        let mut inlaid = false;
        let mut level = false;
        let mut contact_slots = DEFAULT_TARGET_SLOTS;
        for part in s.split(',') {
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| format!("unknown bed `{s}` ({usage})"))?;
            let bad = |what: &str| format!("bed `{s}`: {k} must be {what}");
            match k.trim() {
                "spheres" => {
                    let n: u32 = v.trim().parse().map_err(|_| bad("a whole number"))?;
                    if n == 0 {
                        return Err(bad("at least 1"));
                    }
                    spheres = Some(n);
                }
                "width" => {
                    let w: f64 = v.trim().parse().map_err(|_| bad("a number (m)"))?;
                    if !(w.is_finite() && w > 0.0) {
                        return Err(bad("positive (m)"));
                    }
                    width = Some(w);
                }
                "coarse" => {
                    let c: f64 = v.trim().parse().map_err(|_| bad("a number"))?;
                    if !(c.is_finite() && c > 0.0) {
                        return Err(bad("positive"));
                    }
                    coarse = c;
                }
                "substrate" => {
                    let c: f64 = v.trim().parse().map_err(|_| bad("a number"))?;
                    if !(c.is_finite() && c > 1.0) {
                        return Err(bad("above 1"));
                    }
                    substrate = Some(c);
                }
                "surface" => {
                    let n: u32 = v.trim().parse().map_err(|_| bad("a whole number"))?;
                    if n == 0 {
                        return Err(bad("at least 1"));
                    }
                    surface = Some(n);
                }
                "pocket" => {
                    let w: f64 = v.trim().parse().map_err(|_| bad("a number (m)"))?;
                    if !(w.is_finite() && w > 0.0) {
                        return Err(bad("positive (m)"));
                    }
                    pocket = w;
                }
                "inlay" => {
                    inlaid = match v.trim() {
                        "1" => true,
                        "0" => false,
                        _ => return Err(bad("0 or 1")),
                    };
                }
                "level" => {
                    level = match v.trim() {
                        "1" => true,
                        "0" => false,
                        _ => return Err(bad("0 or 1")),
                    };
                }
                "slots" => {
                    let k: usize = v.trim().parse().map_err(|_| bad("a whole number"))?;
                    if !(1..=crate::scenario::HOST_CONTACT_SLOTS).contains(&k) {
                        return Err(bad(&format!(
                            "1 to {} (the host world's slots)",
                            crate::scenario::HOST_CONTACT_SLOTS
                        )));
                    }
                    contact_slots = k;
                }
                other => return Err(format!("bed `{s}`: unknown key `{other}` ({usage})")),
            }
        }
        let (Some(spheres), Some(width_m)) = (spheres, width) else {
            return Err(format!(
                "bed `{s}`: a custom bed needs spheres= and width= ({usage})"
            ));
        };
        if inlaid && pocket == 0.0 {
            return Err(format!(
                "bed `{s}`: inlay=1 needs pocket= (a fine layer narrower than the box)"
            ));
        }
        if level && substrate.is_none() {
            return Err(format!(
                "bed `{s}`: level=1 needs a graded bed (substrate= and surface=)"
            ));
        }
        let (substrate_grain, surface) = match (substrate, surface) {
            (None, None) if pocket != 0.0 => {
                return Err(format!(
                    "bed `{s}`: pocket= needs a graded bed (substrate= and surface=)"
                ));
            }
            (None, None) => (1.0, 0),
            (Some(f), Some(n)) if n < spheres => (f, n),
            (Some(_), Some(_)) => {
                return Err(format!(
                    "bed `{s}`: surface= must be fewer than spheres= (the rest is the substrate)"
                ));
            }
            _ => {
                return Err(format!(
                    "bed `{s}`: a graded bed needs both substrate= and surface= ({usage})"
                ));
            }
        };
        Ok(BedPreset::Custom(BedSpec {
            spheres,
            width_m,
            coarse_grain: coarse,
            substrate_grain,
            surface,
            pocket_m: pocket,
            inlaid,
            level,
            contact_slots,
        }))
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
            ("spheres=10,width=0.1,substrate=3", "needs both"),
            ("spheres=10,width=0.1,surface=3", "needs both"),
            ("spheres=10,width=0.1,substrate=1,surface=3", "above 1"),
            ("spheres=10,width=0.1,substrate=3,surface=10", "fewer than"),
            ("spheres=10,width=0.1,pocket=0.05", "needs a graded bed"),
            (
                "spheres=10,width=0.1,substrate=3,surface=5,inlay=1",
                "needs pocket=",
            ),
            (
                "spheres=10,width=0.1,substrate=3,surface=5,pocket=0.05,inlay=yes",
                "0 or 1",
            ),
            ("spheres=10,width=0.1,level=1", "level=1 needs a graded bed"),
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
            (s.spheres, s.surface, s.substrate_grain, s.pocket_m),
            (2630, 1220, 3.0, 0.1)
        );
        assert!(s.level && !s.inlaid);
        assert_eq!(s.contact_slots, hop_core::onboard::GRADED_CONTACT_SLOTS);
        assert_eq!(
            BedPreset::Onboard.spec().contact_slots,
            hop_core::onboard::PATCH_CONTACT_SLOTS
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
}
