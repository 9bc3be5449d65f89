//! Materials and the constants of a contact between two of them (DESIGN §2.2).

use crate::contact::damping::{DampingModel, damping_beta};
use crate::error::ParamError;
use crate::math::{Real, lit};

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
    };

    /// The sand of the study (DESIGN §2.7): E = 5e7 Pa, ν = 0.2, ρ = 2650 kg/m³, e = 0.5,
    /// with friction μ and rolling friction μ_r given.
    pub const fn sand(friction: f64, rolling_friction: f64) -> Self {
        Material {
            young: 5.0e7,
            poisson: 0.2,
            density: 2650.0,
            restitution: 0.5,
            friction,
            rolling_friction,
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

/// Constants of the contact law between a sphere and a surface, fixed per pair of
/// materials: effective moduli, damping ratio, friction coefficients.
///
/// The restitution, friction and rolling friction are those of `surface` (for sand on
/// sand both are the same; for a sphere on a wall, the wall's), the moduli are mixed.
#[derive(Debug, Clone, Copy, PartialEq, Default, bytemuck::Zeroable)]
pub struct PairLaw<R: Real> {
    /// Effective Young's modulus E*: 1/E* = (1−ν_i²)/E_i + (1−ν_j²)/E_j.
    pub e_star: R,
    /// Effective shear modulus G*: 1/G* = 2(2−ν_i)(1+ν_i)/E_i + 2(2−ν_j)(1+ν_j)/E_j.
    pub g_star: R,
    /// Damping prefactor −2 √(5/6) β ≥ 0 (β from the restitution by the damping model).
    pub damping: R,
    /// √(k_t/S_n) = √(4 G*/E*): turns √(S_n m*) into √(k_t m*).
    pub tangential_ratio: R,
    /// Coulomb friction μ.
    pub friction: R,
    /// Rolling friction μ_r.
    pub rolling_friction: R,
    /// 2.25 μ_r²: the EPSD rolling stiffness is k_r = 2.25 k_n μ_r² R*².
    pub rolling_stiffness_factor: R,
}

impl<R: Real> PairLaw<R> {
    /// Constants for `sphere` touching `surface` under the given damping model.
    ///
    /// # Errors
    /// An invalid material.
    pub fn between(
        sphere: &Material,
        surface: &Material,
        damping: DampingModel,
    ) -> Result<Self, ParamError> {
        sphere.validate()?;
        surface.validate()?;
        let inv_e = (1.0 - sphere.poisson * sphere.poisson) / sphere.young
            + (1.0 - surface.poisson * surface.poisson) / surface.young;
        let inv_g = 2.0 * (2.0 - sphere.poisson) * (1.0 + sphere.poisson) / sphere.young
            + 2.0 * (2.0 - surface.poisson) * (1.0 + surface.poisson) / surface.young;
        let e_star = 1.0 / inv_e;
        let g_star = 1.0 / inv_g;
        let beta = damping_beta(surface.restitution, damping)?;
        let mu_r = surface.rolling_friction;
        Ok(PairLaw {
            e_star: lit(e_star),
            g_star: lit(g_star),
            damping: lit(-2.0 * libm::sqrt(5.0 / 6.0) * beta),
            tangential_ratio: lit(libm::sqrt(4.0 * g_star / e_star)),
            friction: lit(surface.friction),
            rolling_friction: lit(mu_r),
            rolling_stiffness_factor: lit(2.25 * mu_r * mu_r),
        })
    }
}

impl<R: Real> PairLaw<R> {
    /// All-zero constants (an unconfigured world).
    pub const ZERO: Self = PairLaw {
        e_star: R::ZERO,
        g_star: R::ZERO,
        damping: R::ZERO,
        tangential_ratio: R::ZERO,
        friction: R::ZERO,
        rolling_friction: R::ZERO,
        rolling_stiffness_factor: R::ZERO,
    };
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
        ];
        for (m, e) in cases {
            assert_eq!(m.validate(), Err(e));
        }
        assert_eq!(ok.validate(), Ok(()));
    }
}
