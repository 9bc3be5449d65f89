//! EPSD rolling resistance without rolling damping (seed Eq. 15–19, DESIGN §2.2):
//! k_r = 2.25 k_n μ_r² R*², ΔM_r = −k_r (ω_i − ω_j) Δt, |M_r| ≤ μ_r R* F_n.

use super::normal::NormalForce;
use crate::math::Real;

/// Parameters of the rolling sub-law for one pair of materials.
#[derive(Debug, Clone, Copy, PartialEq, Default, bytemuck::Zeroable)]
pub struct RollingParams<R: Real> {
    /// Rolling friction μ_r.
    pub friction: R,
    /// 2.25 μ_r²: the rolling stiffness is k_r = 2.25 k_n μ_r² R*².
    pub stiffness_factor: R,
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
    };

    /// Advance `state` by the relative spin ω_i − ω_j over `dt` and return the moment on
    /// body i (body j gets −M_r), with the stiffness and the cap derived from `normal`.
    #[inline]
    pub fn evaluate(
        &self,
        state: &mut RollingState<R>,
        normal: &NormalForce<R>,
        r_star: R,
        relative_spin: R,
        dt: R,
    ) -> R {
        let k_r = self.stiffness_factor * normal.stiffness * r_star * r_star;
        rolling_torque(
            &mut state.moment,
            k_r,
            relative_spin,
            dt,
            self.friction * r_star * normal.force,
        )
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

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn moment_is_capped_at_full_mobilisation() {
        let mut m = 0.0f64;
        assert_eq!(rolling_torque(&mut m, 10.0, 1.0, 1.0, 2.0), -2.0);
        assert_eq!(rolling_torque(&mut m, 10.0, -0.1, 1.0, 2.0), -1.0);
    }
}
