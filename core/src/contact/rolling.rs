//! EPSD rolling resistance (seed Eq. 15–19, Ai et al. 2011; DESIGN §2.2):
//! k_r = 2.25 k_n μ_r² R*², the spring moment ΔM_k = −k_r ω_r Δt with |M_k| ≤ μ_r R* F_n,
//! ω_r = ω_i − ω_j, plus a viscous moment M_d = −C_r ω_r while the spring is below full
//! mobilisation (0 at it), C_r = η_r · 2 √(I_r k_r), I_r the pair's rolling inertia
//! ([`pair_rolling_inertia`]). η_r = 0 (the seed's, the default) leaves the spring alone:
//! a sphere stopped by it rocks at the spring's frequency without decay.

use super::normal::NormalForce;
use crate::math::Real;

/// Parameters of the rolling sub-law for one pair of materials.
#[derive(Debug, Clone, Copy, PartialEq, Default, bytemuck::Zeroable)]
pub struct RollingParams<R: Real> {
    /// Rolling friction μ_r.
    pub friction: R,
    /// 2.25 μ_r²: the rolling stiffness is k_r = 2.25 k_n μ_r² R*².
    pub stiffness_factor: R,
    /// Viscous rolling damping ratio η_r (0: none).
    pub damping_ratio: R,
}

/// Per-contact state of the rolling sub-law.
#[derive(
    Debug, Clone, Copy, PartialEq, Default, bytemuck::Zeroable, serde::Serialize, serde::Deserialize,
)]
#[serde(bound = "")]
pub struct RollingState<R: Real> {
    /// Accumulated rolling moment M_r on the owner (N m).
    pub moment: R,
}

impl<R: Real> RollingParams<R> {
    /// All zero (an unconfigured world).
    pub const ZERO: Self = RollingParams {
        friction: R::ZERO,
        stiffness_factor: R::ZERO,
        damping_ratio: R::ZERO,
    };

    /// True if the law has viscous rolling damping (η_r > 0): only then does it need the
    /// pair's rolling inertia.
    #[inline]
    pub fn is_damped(&self) -> bool {
        self.damping_ratio > R::ZERO
    }

    /// Advance `state` by the relative spin ω_i − ω_j over `dt` and return the moment on
    /// body i (body j gets −M_r), with the stiffness and the cap derived from `normal`;
    /// `rolling_inertia` is the pair's I_r (read only when [`Self::is_damped`]).
    #[inline]
    pub fn evaluate(
        &self,
        state: &mut RollingState<R>,
        normal: &NormalForce<R>,
        r_star: R,
        relative_spin: R,
        rolling_inertia: R,
        dt: R,
    ) -> R {
        let k_r = self.stiffness_factor * normal.stiffness * r_star * r_star;
        let limit = self.friction * r_star * normal.force;
        let spring = rolling_torque(&mut state.moment, k_r, relative_spin, dt, limit);
        if self.is_damped() && spring.abs() < limit {
            let c_r = self.damping_ratio * R::from_f64(2.0) * (rolling_inertia * k_r).sqrt();
            spring - c_r * relative_spin
        } else {
            spring
        }
    }
}

/// Advance the accumulated rolling moment `m_r` by the relative rotation of this step and
/// cap it at full mobilisation. Returns the moment on body i (body j gets −M_r).
#[inline]
pub fn rolling_torque<R: Real>(m_r: &mut R, k_r: R, relative_spin: R, dt: R, limit: R) -> R {
    *m_r -= k_r * relative_spin * dt;
    *m_r = m_r.clamp_to(-limit, limit);
    *m_r
}

/// One body's rolling inertia about the contact: I + m r², r its distance from its centre
/// to the contact (Ai et al. 2011: the sphere's radius).
#[inline]
pub fn body_rolling_inertia<R: Real>(inertia: R, mass: R, distance: R) -> R {
    inertia + mass * distance * distance
}

/// The pair's rolling inertia I_r = 1/(1/I_i + 1/I_j) of the bodies' rolling inertias
/// ([`body_rolling_inertia`]); `None` for j is an immovable wall (I_r = I_i).
#[inline]
pub fn pair_rolling_inertia<R: Real>(i: R, j: Option<R>) -> R {
    match j {
        Some(j) => i * j / (i + j),
        None => i,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn moment_is_capped_at_full_mobilisation() {
        let mut m = 0.0f64;
        assert_eq!(rolling_torque(&mut m, 10.0, 1.0, 1.0, 2.0), -2.0);
        assert_eq!(rolling_torque(&mut m, 10.0, -0.1, 1.0, 2.0), -1.0);
    }

    #[test]
    fn damping_acts_below_full_mobilisation_only() {
        let normal = NormalForce {
            force: 1.0,
            contact_radius: 1.0e-5,
            stiffness: 1.0e4,
            damping: 0.0,
        };
        let p = RollingParams {
            friction: 0.1,
            stiffness_factor: 2.25 * 0.01,
            damping_ratio: 0.3,
        };
        let k_r = 2.25 * 0.01 * 1.0e4;
        let c_r = 0.3 * 2.0 * (2.0f64 * k_r).sqrt();
        // Below the cap: spring plus −C_r ω_r.
        let mut s = RollingState { moment: 0.0 };
        let m = p.evaluate(&mut s, &normal, 1.0, 0.5, 2.0, 1.0e-4);
        assert_eq!(s.moment, -k_r * 0.5 * 1.0e-4);
        assert!((m - (s.moment - c_r * 0.5)).abs() < 1e-15);
        // At the cap: the spring alone.
        let mut s = RollingState { moment: 0.0 };
        let m = p.evaluate(&mut s, &normal, 1.0, 500.0, 2.0, 1.0);
        assert_eq!(m, -0.1);
        assert!((pair_rolling_inertia(2.0, Some(2.0)) - 1.0).abs() < 1e-15);
        assert_eq!(pair_rolling_inertia(2.0f64, None), 2.0);
    }
}
