//! Hertz normal force with viscous damping (DESIGN §2.2):
//! k_n = 4/3 E* √(R* δ), S_n = 2 E* √(R* δ), γ_n = −2 √(5/6) β √(S_n m*),
//! F_n = k_n δ − γ_n v_n, clamped at F_n ≥ 0 (no cohesion).
//!
//! The normal sub-law has no per-contact state. It hands the later sub-laws what they
//! derive from (LAMMPS GRANULAR's call order): the contact radius a = √(R* δ) (tangential
//! stiffness), k_n (rolling stiffness), γ_n (tangential damping) and F_n (both caps).

use crate::math::Real;

/// Parameters of the normal sub-law for one pair of materials.
#[derive(Debug, Clone, Copy, PartialEq, Default, bytemuck::Zeroable)]
pub struct NormalParams<R: Real> {
    /// Effective Young's modulus E*: 1/E* = (1−ν_i²)/E_i + (1−ν_j²)/E_j.
    pub e_star: R,
    /// Damping prefactor −2 √(5/6) β ≥ 0 (β from the restitution by the damping model).
    pub damping: R,
}

/// What the normal sub-law computed for one contact this step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalForce<R> {
    /// Normal force magnitude F_n ≥ 0 (N).
    pub force: R,
    /// Contact radius √(R* δ) (m).
    pub contact_radius: R,
    /// Secant stiffness k_n = 4/3 E* √(R* δ) (N/m).
    pub stiffness: R,
    /// Damping coefficient γ_n = −2 √(5/6) β √(S_n m*) (N s/m).
    pub damping: R,
}

impl<R: Real> NormalParams<R> {
    /// All zero (an unconfigured world).
    pub const ZERO: Self = NormalParams {
        e_star: R::ZERO,
        damping: R::ZERO,
    };

    /// The normal force at `overlap` δ > 0 for effective radius `r_star`, effective mass
    /// `m_star` and normal relative velocity `v_n` (< 0 while approaching).
    #[inline]
    pub fn evaluate(&self, overlap: R, r_star: R, m_star: R, v_n: R) -> NormalForce<R> {
        let s = hertz_stiffness(self.e_star, r_star, overlap);
        let gamma_n = self.damping * (s.s_n * m_star).sqrt();
        NormalForce {
            force: normal_force(s.k_n, overlap, gamma_n, v_n),
            contact_radius: s.contact_radius,
            stiffness: s.k_n,
            damping: gamma_n,
        }
    }
}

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

    #[test]
    fn the_sub_law_is_its_kernels() {
        let p = NormalParams {
            e_star: 1.0e7f64,
            damping: 0.3,
        };
        let n = p.evaluate(1.0e-5, 1.0e-3, 2.0e-6, -0.01);
        let s = hertz_stiffness(1.0e7, 1.0e-3, 1.0e-5);
        let gamma = 0.3 * (s.s_n * 2.0e-6).sqrt();
        assert_eq!(n.force, normal_force(s.k_n, 1.0e-5, gamma, -0.01));
        assert_eq!((n.stiffness, n.damping), (s.k_n, gamma));
    }
}
