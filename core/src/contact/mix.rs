//! The mixing rule: which constants a contact between two materials uses.
//!
//! A contact is always "a sphere touching a surface" (another sphere, a wall, the rover's
//! skin). The elastic moduli are mixed by the series rule of Hertz–Mindlin theory
//! (DESIGN §2.2):
//!
//! * 1/E* = (1−ν_i²)/E_i + (1−ν_j²)/E_j,
//! * 1/G* = 2(2−ν_i)(1+ν_i)/E_i + 2(2−ν_j)(1+ν_j)/E_j;
//!
//! the restitution e, the friction μ, the rolling friction μ_r and the law's choices (the
//! tangential spring's form, the rolling damping η_r) are the *surface's* (for sand on
//! sand both materials are the same; for a sphere on a wall, the wall's; for a sphere on
//! the rover, the rover skin's; for a rover corner on a wall, the wall's).

use super::damping::{DampingModel, damping_beta};
use super::normal::NormalParams;
use super::rolling::RollingParams;
use super::tangential::TangentialParams;
use crate::error::ParamError;
use crate::material::Material;
use crate::math::{Real, lit};

/// The constants of the contact law for one pair of materials: one parameter set per
/// sub-law, each derived once here (LAMMPS's `coeffs_to_local`).
#[derive(Debug, Clone, Copy, PartialEq, Default, bytemuck::Zeroable)]
pub struct PairLaw<R: Real> {
    /// Hertz normal force with damping.
    pub normal: NormalParams<R>,
    /// Mindlin tangential spring with Coulomb cap.
    pub tangential: TangentialParams<R>,
    /// EPSD rolling resistance.
    pub rolling: RollingParams<R>,
}

impl<R: Real> PairLaw<R> {
    /// All-zero constants (an unconfigured world).
    pub const ZERO: Self = PairLaw {
        normal: NormalParams::ZERO,
        tangential: TangentialParams::ZERO,
        rolling: RollingParams::ZERO,
    };

    /// Constants for `sphere` touching `surface` under the given damping model (the
    /// mixing rule of this module).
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
            normal: NormalParams {
                e_star: lit(e_star),
                damping: lit(-2.0 * libm::sqrt(5.0 / 6.0) * beta),
            },
            tangential: TangentialParams {
                g_star: lit(g_star),
                damping_ratio: lit(libm::sqrt(4.0 * g_star / e_star)),
                friction: lit(surface.friction),
                model: surface.tangential,
            },
            rolling: RollingParams {
                friction: lit(mu_r),
                stiffness_factor: lit(2.25 * mu_r * mu_r),
                damping_ratio: lit(surface.rolling_damping),
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_surface_sets_the_dimensionless_constants() {
        let sand = Material::sand(0.5, 0.2);
        let wall = Material {
            friction: 0.3,
            rolling_friction: 0.1,
            young: 1.0e9,
            ..sand
        };
        let l = PairLaw::<f64>::between(&sand, &wall, DampingModel::Seed).unwrap();
        assert_eq!(l.tangential.friction, 0.3);
        assert_eq!(l.rolling.friction, 0.1);
        let e = 1.0 / ((1.0 - 0.04) / 5.0e7 + (1.0 - 0.04) / 1.0e9);
        assert!((l.normal.e_star - e).abs() < 1e-6 * e);
    }
}
