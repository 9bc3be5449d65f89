//! Materials: the elastic and frictional properties of a solid and the contact law's
//! choices on its surface (DESIGN §2.2, §2.7). How two materials combine in a contact is
//! [`crate::contact::mix`].
//!
//! A material is serialised as JSON only (self-describing, so fields left out read back
//! as their defaults); the saved-bed format stores it field by field
//! ([`crate::bed::file`]).

use crate::contact::tangential::TangentialModel;
use crate::range::{Range, RangeError};

/// Young's modulus E of a grain, wall or skin: from the study's softened sand (5 × 10⁷ Pa,
/// the DEM's usual stand-in for quartz) down to loose aggregates and up to stiffer than
/// any rock or metal the rover meets (DESIGN §2.8).
pub static YOUNG_MODULUS: Range = Range::closed("Young's modulus E", "Pa", 1.0e6, 1.0e12);
/// Poisson's ratio ν: solids of the mission are not auxetic, and ν = 0.5 (incompressible)
/// has no shear stiffness left in the mixing rule.
pub static POISSON_RATIO: Range = Range::open_high("Poisson's ratio ν", "", 0.0, 0.5);
/// Density ρ: porous aggregates (500 kg/m³) to iron-rich grains (10 000 kg/m³).
pub static DENSITY: Range = Range::closed("density ρ", "kg/m³", 500.0, 1.0e4);
/// Normal restitution e: below 0.05 the damping is critical many times over and the
/// calibrated mapping leaves its bracket; 1 is elastic.
pub static RESTITUTION: Range = Range::closed("restitution e", "", 0.05, 1.0);
/// Coulomb friction μ of sand on sand and on the rover: from polished, almost
/// frictionless grains (0.01) to interlocking angular regolith (2, a 63° friction angle).
/// μ = 0 has no hop on sand to compute: the rover's edge would slip without end.
pub static FRICTION: Range = Range::closed("sand friction μ", "", 0.01, 2.0);
/// Rolling friction μ_r (EPSD, a lever in units of R*): 0 for smooth spheres, at most 1
/// (a resisting moment as large as the contact force times the contact's radius).
pub static ROLLING_FRICTION: Range = Range::closed("rolling friction μ_r", "", 0.0, 1.0);
/// Viscous rolling damping ratio η_r: none to critical.
pub static ROLLING_DAMPING: Range = Range::closed("rolling damping ratio η_r", "", 0.0, 1.0);

/// An invalid material constant (one variant per rule of [`Material::validate`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum MaterialError {
    /// Young's modulus must be finite and > 0.
    YoungModulus,
    /// Poisson's ratio must lie in (−1, 0.5).
    PoissonRatio,
    /// Density must be finite and > 0.
    Density,
    /// Restitution coefficient must lie in (0, 1].
    Restitution,
    /// Friction coefficient must be finite and ≥ 0.
    Friction,
    /// Rolling-friction coefficient must be finite and ≥ 0.
    RollingFriction,
    /// Rolling damping ratio η_r not in [0, 1].
    RollingDamping,
}

impl core::fmt::Display for MaterialError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            MaterialError::YoungModulus => "Young's modulus must be finite and positive",
            MaterialError::PoissonRatio => "Poisson's ratio must lie in (-1, 0.5)",
            MaterialError::Density => "density must be finite and positive",
            MaterialError::Restitution => "restitution coefficient must lie in (0, 1]",
            MaterialError::Friction => "friction coefficient must be finite and >= 0",
            MaterialError::RollingFriction => {
                "rolling friction coefficient must be finite and >= 0"
            }
            MaterialError::RollingDamping => "rolling damping ratio must be in [0, 1]",
        })
    }
}

impl core::error::Error for MaterialError {}

/// Elastic and frictional properties of a solid (a sand grain, a wall, the rover's skin).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[derive(serde::Serialize, serde::Deserialize, Default, bytemuck::Zeroable)]
pub struct Material {
    /// Young's modulus E (Pa).
    pub young: f64,
    /// Poisson's ratio ν.
    pub poisson: f64,
    /// Density ρ (kg/m³).
    pub density: f64,
    /// Normal restitution coefficient e ∈ (0, 1].
    pub restitution: f64,
    /// Coulomb friction coefficient μ.
    pub friction: f64,
    /// Rolling friction coefficient μ_r (EPSD model).
    pub rolling_friction: f64,
    /// Viscous rolling damping ratio η_r ∈ [0, 1] (EPSD model; 0, the seed's: none).
    /// Left out of the JSON form when 0, so that the seed's materials keep their form (and
    /// the cache keys and parameter hashes made of it).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub rolling_damping: f64,
    /// Form of the tangential spring of contacts on this surface (left out of the JSON
    /// form when the seed's).
    #[serde(default, skip_serializing_if = "is_history")]
    pub tangential: TangentialModel,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

fn is_history(m: &TangentialModel) -> bool {
    *m == TangentialModel::History
}

impl Material {
    /// All zeros (not a valid material; the unconfigured state).
    pub const ZERO: Self = Material {
        young: 0.0,
        poisson: 0.0,
        density: 0.0,
        restitution: 0.0,
        friction: 0.0,
        rolling_friction: 0.0,
        rolling_damping: 0.0,
        tangential: TangentialModel::History,
    };

    /// The sand of the study (DESIGN §2.7): E = 5e7 Pa, ν = 0.2, ρ = 2650 kg/m³, e = 0.5,
    /// with friction μ and rolling friction μ_r given, no rolling damping and the seed's
    /// tangential spring.
    pub const fn sand(friction: f64, rolling_friction: f64) -> Self {
        Material {
            young: 5.0e7,
            poisson: 0.2,
            density: 2650.0,
            restitution: 0.5,
            friction,
            rolling_friction,
            rolling_damping: 0.0,
            tangential: TangentialModel::History,
        }
    }

    /// This material with the contact law's choices of `law`.
    #[must_use]
    pub const fn with_law(self, law: LawChoice) -> Self {
        Material {
            rolling_damping: law.rolling_damping,
            tangential: law.tangential,
            ..self
        }
    }

    /// The contact law's choices this material carries.
    pub const fn law(&self) -> LawChoice {
        LawChoice {
            tangential: self.tangential,
            rolling_damping: self.rolling_damping,
        }
    }

    /// Check every field; one error variant per rule.
    ///
    /// # Errors
    /// The first invalid field's [`MaterialError`].
    pub fn validate(&self) -> Result<(), MaterialError> {
        if !(self.young.is_finite() && self.young > 0.0) {
            return Err(MaterialError::YoungModulus);
        }
        if !(self.poisson.is_finite() && self.poisson > -1.0 && self.poisson < 0.5) {
            return Err(MaterialError::PoissonRatio);
        }
        if !(self.density.is_finite() && self.density > 0.0) {
            return Err(MaterialError::Density);
        }
        if !(self.restitution.is_finite() && self.restitution > 0.0 && self.restitution <= 1.0) {
            return Err(MaterialError::Restitution);
        }
        if !(self.friction.is_finite() && self.friction >= 0.0) {
            return Err(MaterialError::Friction);
        }
        if !(self.rolling_friction.is_finite() && self.rolling_friction >= 0.0) {
            return Err(MaterialError::RollingFriction);
        }
        if !(self.rolling_damping >= 0.0 && self.rolling_damping <= 1.0) {
            return Err(MaterialError::RollingDamping);
        }
        Ok(())
    }

    /// Check every field against its physical range (DESIGN §2.8): stricter than
    /// [`Self::validate`], which states what the engine can integrate.
    ///
    /// # Errors
    /// The first field outside its range.
    pub fn check_ranges(&self) -> Result<(), RangeError> {
        YOUNG_MODULUS.check(self.young)?;
        POISSON_RATIO.check(self.poisson)?;
        DENSITY.check(self.density)?;
        RESTITUTION.check(self.restitution)?;
        FRICTION.check(self.friction)?;
        ROLLING_FRICTION.check(self.rolling_friction)?;
        ROLLING_DAMPING.check(self.rolling_damping)?;
        Ok(())
    }

    /// The similarity-scaled material of spheres `factor` times larger that stand in a slab
    /// one *fine* diameter thick (graded beds): E / F and ρ / F, everything else kept. A
    /// sphere of radius F r then carries, per unit slab depth, the mass and the Hertz
    /// force at a given strain of the fine sand (mass ∝ ρ R³ / d, force ∝ E R² ε^{3/2} / d
    /// per contact, so per unit bed length ∝ ρ R and E R), its Rayleigh time is F times the
    /// fine one, and friction, rolling friction and restitution are dimensionless.
    ///
    /// # Examples
    /// ```
    /// let m = hop_core::material::Material::sand(0.5, 0.2).coarse_grained(3.0);
    /// assert!((m.young - 5.0e7 / 3.0).abs() < 1e-6 && (m.density - 2650.0 / 3.0).abs() < 1e-9);
    /// ```
    #[must_use]
    pub fn coarse_grained(&self, factor: f64) -> Self {
        Material {
            young: self.young / factor,
            density: self.density / factor,
            ..*self
        }
    }

    /// Shear modulus G = E / (2(1+ν)).
    pub fn shear_modulus(&self) -> f64 {
        self.young / (2.0 * (1.0 + self.poisson))
    }

    /// Rayleigh time of a sphere of radius `r`: T_R = π r √(ρ/G) / (0.1631 ν + 0.8766).
    pub fn rayleigh_time(&self, r: f64) -> f64 {
        core::f64::consts::PI * r * libm::sqrt(self.density / self.shear_modulus())
            / (0.1631 * self.poisson + 0.8766)
    }
}

/// The contact law's choices beyond the elastic and frictional constants: the form of the
/// tangential spring and the rolling damping. Defaults are the seed's.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[derive(serde::Serialize, serde::Deserialize)]
pub struct LawChoice {
    /// Form of the tangential spring.
    pub tangential: TangentialModel,
    /// Viscous rolling damping ratio η_r.
    pub rolling_damping: f64,
}

impl LawChoice {
    /// The seed's law: `history` spring, no rolling damping.
    pub const SEED: Self = LawChoice {
        tangential: TangentialModel::History,
        rolling_damping: 0.0,
    };

    /// True for the seed's law.
    pub fn is_seed(&self) -> bool {
        *self == Self::SEED
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn rayleigh_time_of_default_sand() {
        // T_R for r = 0.9 × 0.63 mm: π r √(ρ/G)/(0.1631ν+0.8766), G = E/2.4.
        let t = Material::sand(0.5, 0.1).rayleigh_time(0.9 * 6.3e-4);
        assert!((t - 2.2097e-5).abs() < 1e-8, "{t}");
    }
    #[test]
    fn each_invalid_field_has_its_error() {
        let ok = Material::sand(0.5, 0.1);
        let cases = [
            (Material { young: 0.0, ..ok }, MaterialError::YoungModulus),
            (
                Material {
                    young: f64::NAN,
                    ..ok
                },
                MaterialError::YoungModulus,
            ),
            (Material { poisson: 0.5, ..ok }, MaterialError::PoissonRatio),
            (
                Material {
                    poisson: -1.0,
                    ..ok
                },
                MaterialError::PoissonRatio,
            ),
            (
                Material {
                    density: -1.0,
                    ..ok
                },
                MaterialError::Density,
            ),
            (
                Material {
                    restitution: 0.0,
                    ..ok
                },
                MaterialError::Restitution,
            ),
            (
                Material {
                    restitution: 1.01,
                    ..ok
                },
                MaterialError::Restitution,
            ),
            (
                Material {
                    friction: -0.1,
                    ..ok
                },
                MaterialError::Friction,
            ),
            (
                Material {
                    rolling_friction: f64::INFINITY,
                    ..ok
                },
                MaterialError::RollingFriction,
            ),
            (
                Material {
                    rolling_damping: 1.5,
                    ..ok
                },
                MaterialError::RollingDamping,
            ),
            (
                Material {
                    rolling_damping: f64::NAN,
                    ..ok
                },
                MaterialError::RollingDamping,
            ),
        ];
        for (m, e) in cases {
            assert_eq!(m.validate(), Err(e));
        }
        assert_eq!(ok.validate(), Ok(()));
    }
    #[test]
    fn the_study_sand_lies_in_every_range_and_each_field_is_checked() {
        for (mu, mu_r) in [(0.1, 0.1), (0.5, 0.2), (0.7, 0.3), (0.5, 0.0)] {
            assert_eq!(Material::sand(mu, mu_r).check_ranges(), Ok(()));
        }
        let ok = Material::sand(0.5, 0.2);
        let cases: [(Material, &'static Range); 9] = [
            (Material { young: 1.0e5, ..ok }, &YOUNG_MODULUS),
            (
                Material {
                    poisson: -0.1,
                    ..ok
                },
                &POISSON_RATIO,
            ),
            (
                Material {
                    density: 1.0e5,
                    ..ok
                },
                &DENSITY,
            ),
            (
                Material {
                    restitution: 0.01,
                    ..ok
                },
                &RESTITUTION,
            ),
            (
                Material {
                    friction: 0.0,
                    ..ok
                },
                &FRICTION,
            ),
            (
                Material {
                    friction: 1.0e308,
                    ..ok
                },
                &FRICTION,
            ),
            (
                Material {
                    friction: 4.9e-324,
                    ..ok
                },
                &FRICTION,
            ),
            (
                Material {
                    rolling_friction: 1.5,
                    ..ok
                },
                &ROLLING_FRICTION,
            ),
            (
                Material {
                    rolling_damping: f64::NAN,
                    ..ok
                },
                &ROLLING_DAMPING,
            ),
        ];
        for (m, r) in cases {
            let e = m.check_ranges().unwrap_err();
            assert_eq!(e.range, r, "{e}");
        }
        // The engine still integrates what the theory tests use (μ = 0, e = 1).
        assert_eq!(Material::sand(0.0, 0.0).validate(), Ok(()));
    }
}
