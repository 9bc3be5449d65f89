//! Materials: the elastic and frictional properties of a solid and the contact law's
//! choices on its surface (DESIGN §2.2, §2.7). How two materials combine in a contact is
//! [`crate::contact::mix`].
//!
//! A material is serialised as JSON only (self-describing, so fields left out read back
//! as their defaults); the saved-bed format stores it field by field
//! ([`crate::bed::file`]).

use crate::contact::tangential::TangentialModel;
use crate::error::ParamError;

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
    /// The first invalid field's [`ParamError`].
    pub fn validate(&self) -> Result<(), ParamError> {
        if !(self.young.is_finite() && self.young > 0.0) {
            return Err(ParamError::YoungModulus);
        }
        if !(self.poisson.is_finite() && self.poisson > -1.0 && self.poisson < 0.5) {
            return Err(ParamError::PoissonRatio);
        }
        if !(self.density.is_finite() && self.density > 0.0) {
            return Err(ParamError::Density);
        }
        if !(self.restitution.is_finite() && self.restitution > 0.0 && self.restitution <= 1.0) {
            return Err(ParamError::Restitution);
        }
        if !(self.friction.is_finite() && self.friction >= 0.0) {
            return Err(ParamError::Friction);
        }
        if !(self.rolling_friction.is_finite() && self.rolling_friction >= 0.0) {
            return Err(ParamError::RollingFriction);
        }
        if !(self.rolling_damping >= 0.0 && self.rolling_damping <= 1.0) {
            return Err(ParamError::RollingDamping);
        }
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
            (Material { young: 0.0, ..ok }, ParamError::YoungModulus),
            (
                Material {
                    young: f64::NAN,
                    ..ok
                },
                ParamError::YoungModulus,
            ),
            (Material { poisson: 0.5, ..ok }, ParamError::PoissonRatio),
            (
                Material {
                    poisson: -1.0,
                    ..ok
                },
                ParamError::PoissonRatio,
            ),
            (
                Material {
                    density: -1.0,
                    ..ok
                },
                ParamError::Density,
            ),
            (
                Material {
                    restitution: 0.0,
                    ..ok
                },
                ParamError::Restitution,
            ),
            (
                Material {
                    restitution: 1.01,
                    ..ok
                },
                ParamError::Restitution,
            ),
            (
                Material {
                    friction: -0.1,
                    ..ok
                },
                ParamError::Friction,
            ),
            (
                Material {
                    rolling_friction: f64::INFINITY,
                    ..ok
                },
                ParamError::RollingFriction,
            ),
            (
                Material {
                    rolling_damping: 1.5,
                    ..ok
                },
                ParamError::RollingDamping,
            ),
            (
                Material {
                    rolling_damping: f64::NAN,
                    ..ok
                },
                ParamError::RollingDamping,
            ),
        ];
        for (m, e) in cases {
            assert_eq!(m.validate(), Err(e));
        }
        assert_eq!(ok.validate(), Ok(()));
    }
}
