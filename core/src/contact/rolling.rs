//! EPSD rolling resistance without rolling damping (seed Eq. 15–19, DESIGN §2.2):
//! k_r = 2.25 k_n μ_r² R*², ΔM_r = −k_r (ω_i − ω_j) Δt, |M_r| ≤ μ_r R* F_n.

use crate::math::Real;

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
