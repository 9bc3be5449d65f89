//! Hertz normal force with viscous damping (DESIGN §2.2):
//! k_n = 4/3 E* √(R* δ), S_n = 2 E* √(R* δ), γ_n = −2 √(5/6) β √(S_n m*),
//! F_n = k_n δ − γ_n v_n, clamped at F_n ≥ 0 (no cohesion).

use crate::math::Real;

/// Stiffnesses of a Hertz contact at overlap δ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HertzStiffness<R> {
    /// √(R* δ) (m).
    pub contact_radius: R,
    /// Secant stiffness k_n = 4/3 E* √(R* δ) (N/m).
    pub k_n: R,
    /// Tangent stiffness S_n = 2 E* √(R* δ) (N/m).
    pub s_n: R,
}

/// Hertz stiffnesses at overlap `overlap` for effective radius `r_star` and modulus `e_star`.
#[inline]
pub fn hertz_stiffness<R: Real>(e_star: R, r_star: R, overlap: R) -> HertzStiffness<R> {
    let a = (r_star * overlap).sqrt();
    HertzStiffness {
        contact_radius: a,
        k_n: R::FOUR_THIRDS * e_star * a,
        s_n: R::TWO * e_star * a,
    }
}

/// Normal force F_n = k_n δ − γ_n v_n, clamped non-negative (v_n < 0 while approaching).
#[inline]
pub fn normal_force<R: Real>(k_n: R, overlap: R, gamma_n: R, v_n: R) -> R {
    (k_n * overlap - gamma_n * v_n).max(R::ZERO)
}

/// Elastic energy stored in a Hertz contact: U = 2/5 k_n δ² = 8/15 E* √R* δ^{5/2}.
#[inline]
pub fn hertz_energy<R: Real>(k_n: R, overlap: R) -> R {
    R::TWO_FIFTHS * k_n * overlap * overlap
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn known_overlap_gives_known_force() {
        // E* = 1e7, R* = 1e-3, δ = 1e-5: F = 4/3 E* √R* δ^{3/2} = 4/3·1e7·0.0316228·3.16228e-8.
        let s = hertz_stiffness(1.0e7f64, 1.0e-3, 1.0e-5);
        let f = normal_force(s.k_n, 1.0e-5, 0.0, 0.0);
        assert!((f - 4.0 / 3.0 * 1.0e7 * 1.0e-3f64.sqrt() * 1.0e-5f64.powf(1.5)).abs() < 1e-12);
        assert_eq!(
            normal_force(s.k_n, 1.0e-5, 1.0e9, 1.0),
            0.0,
            "clamped when pulling apart"
        );
    }
}
