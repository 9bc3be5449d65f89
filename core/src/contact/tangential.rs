//! Mindlin tangential force with history and Coulomb cap (DESIGN §2.2):
//! k_t = 8 G* √(R* δ), γ_t = −2 √(5/6) β √(k_t m*), ξ += v_t Δt,
//! F_t = −k_t ξ − γ_t v_t, |F_t| ≤ μ F_n; when capped, ξ = −F_t/k_t (sliding).
//!
//! In the plane the tangent "plane" is the line t = ẑ × n; the spring is stored as its
//! signed length along t, so it turns with the contact and keeps its magnitude (the
//! 2-D form of rotate-and-rescale).

use super::normal::NormalForce;
use crate::math::Real;

/// Parameters of the tangential sub-law for one pair of materials.
#[derive(Debug, Clone, Copy, PartialEq, Default, bytemuck::Zeroable)]
pub struct TangentialParams<R: Real> {
    /// Effective shear modulus G*: 1/G* = 2(2−ν_i)(1+ν_i)/E_i + 2(2−ν_j)(1+ν_j)/E_j.
    pub g_star: R,
    /// √(k_t/S_n) = √(4 G*/E*): turns the normal damping γ_n ∝ √(S_n m*) into
    /// γ_t ∝ √(k_t m*).
    pub damping_ratio: R,
    /// Coulomb friction μ.
    pub friction: R,
}

/// Per-contact state of the tangential sub-law.
#[derive(
    Debug, Clone, Copy, PartialEq, Default, bytemuck::Zeroable, serde::Serialize, serde::Deserialize,
)]
#[serde(bound = "")]
pub struct TangentialState<R: Real> {
    /// Signed tangential spring length ξ along t = ẑ × n (m).
    pub spring: R,
}

/// Result of the tangential sub-law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TangentialForce<R> {
    /// Force along t on body i (N).
    pub force: R,
    /// Whether the Coulomb cap was hit (sliding).
    pub sliding: bool,
}

impl<R: Real> TangentialParams<R> {
    /// All zero (an unconfigured world).
    pub const ZERO: Self = TangentialParams {
        g_star: R::ZERO,
        damping_ratio: R::ZERO,
        friction: R::ZERO,
    };

    /// Advance `state` by the tangential relative velocity `v_t` over `dt` and return
    /// the capped force, with the stiffness, damping and cap derived from `normal`.
    #[inline]
    pub fn evaluate(
        &self,
        state: &mut TangentialState<R>,
        normal: &NormalForce<R>,
        v_t: R,
        dt: R,
    ) -> TangentialForce<R> {
        let k_t = R::from_f64(8.0) * self.g_star * normal.contact_radius;
        let gamma_t = normal.damping * self.damping_ratio;
        tangential_force(
            &mut state.spring,
            k_t,
            gamma_t,
            v_t,
            dt,
            self.friction * normal.force,
        )
    }
}

/// Advance the spring `xi` by `v_t dt` and return the capped force.
#[inline]
pub fn tangential_force<R: Real>(
    xi: &mut R,
    k_t: R,
    gamma_t: R,
    v_t: R,
    dt: R,
    friction_limit: R,
) -> TangentialForce<R> {
    *xi += v_t * dt;
    let trial = -k_t * *xi - gamma_t * v_t;
    if trial.abs() > friction_limit {
        let capped = friction_limit * trial.signum_or_one();
        *xi = if k_t > R::ZERO {
            -capped / k_t
        } else {
            R::ZERO
        };
        TangentialForce {
            force: capped,
            sliding: true,
        }
    } else {
        TangentialForce {
            force: trial,
            sliding: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn coulomb_cap_is_hit_exactly_and_spring_reset() {
        let mut xi = 0.0f64;
        let f = tangential_force(&mut xi, 1000.0, 0.0, 1.0, 1.0e-3, 0.5);
        assert!(f.sliding);
        assert_eq!(f.force, -0.5);
        assert_eq!(-1000.0 * xi, -0.5, "k_t ξ matches the capped force");
        let mut xi = 0.0f64;
        let f = tangential_force(&mut xi, 1000.0, 0.0, 1.0, 1.0e-4, 0.5);
        assert!(!f.sliding);
        assert!((f.force + 0.1).abs() < 1e-12);
    }
}
