//! Mindlin tangential force with history and Coulomb cap (DESIGN §2.2):
//! k_t = 8 G* √(R* δ), γ_t = −2 √(5/6) β √(k_t m*), ξ += v_t Δt,
//! F_t = −k_t ξ − γ_t v_t, |F_t| ≤ μ F_n; when capped, ξ = −F_t/k_t (sliding).
//!
//! In the plane the tangent "plane" is the line t = ẑ × n; the spring is stored as its
//! signed length along t, so it turns with the contact and keeps its magnitude (the
//! 2-D form of rotate-and-rescale).

use crate::math::Real;

/// Result of the tangential sub-law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TangentialForce<R> {
    /// Force along t on body i (N).
    pub force: R,
    /// Whether the Coulomb cap was hit (sliding).
    pub sliding: bool,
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
