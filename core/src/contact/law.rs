//! One contact, resolved: relative kinematics, then normal, tangential and rolling
//! sub-laws, in that order (DESIGN §2.2).

use super::normal::{hertz_energy, hertz_stiffness, normal_force};
use super::rolling::rolling_torque;
use super::store::ContactHistory;
use super::tangential::tangential_force;
use crate::material::PairLaw;
use crate::math::{Real, Vec2, cross, perp, spin_velocity};

/// Where and how deep two bodies touch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactGeometry<R: Real> {
    /// Unit normal from body j to body i.
    pub normal: Vec2<R>,
    /// Overlap δ > 0 (m).
    pub overlap: R,
    /// Effective radius R* (1/R* = 1/R_i + 1/R_j; a flat face has R = ∞).
    pub r_star: R,
    /// Effective mass m* (1/m* = 1/m_i + 1/m_j; a wall has m = ∞).
    pub m_star: R,
    /// Contact point relative to body i's centre of mass.
    pub lever_i: Vec2<R>,
    /// Contact point relative to body j's centre of mass (zero for a wall).
    pub lever_j: Vec2<R>,
}

/// Velocities of the two bodies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics<R: Real> {
    /// Velocity of i's centre of mass.
    pub v_i: Vec2<R>,
    /// Angular velocity of i (about z).
    pub omega_i: R,
    /// Velocity of j's centre of mass.
    pub v_j: Vec2<R>,
    /// Angular velocity of j.
    pub omega_j: R,
}

/// Force and moments of one contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactOutput<R: Real> {
    /// Force on body i (body j gets the opposite).
    pub force_on_i: Vec2<R>,
    /// Torque on body i about its centre.
    pub torque_on_i: R,
    /// Torque on body j about its centre.
    pub torque_on_j: R,
    /// Normal force magnitude F_n ≥ 0.
    pub normal_force: R,
    /// Elastic energy in the normal spring (J, for energy accounting).
    pub elastic_energy: R,
    /// The Coulomb cap was hit this step.
    pub sliding: bool,
}

/// Resolve one contact for a step of length `dt`, updating its history.
#[inline]
pub fn resolve<R: Real>(
    g: &ContactGeometry<R>,
    k: &Kinematics<R>,
    law: &PairLaw<R>,
    history: &mut ContactHistory<R>,
    dt: R,
) -> ContactOutput<R> {
    let n = g.normal;
    let t = perp(&n);
    // Relative velocity of i's contact point with respect to j's.
    let v_rel = (k.v_i + spin_velocity(k.omega_i, &g.lever_i))
        - (k.v_j + spin_velocity(k.omega_j, &g.lever_j));
    let v_n = v_rel.dot(&n);
    let v_t = v_rel.dot(&t);

    let s = hertz_stiffness(law.e_star, g.r_star, g.overlap);
    let root_sm = (s.s_n * g.m_star).sqrt();
    let gamma_n = law.damping * root_sm;
    let f_n = normal_force(s.k_n, g.overlap, gamma_n, v_n);

    let k_t = R::from_f64(8.0) * law.g_star * s.contact_radius;
    let gamma_t = law.damping * root_sm * law.tangential_ratio;
    let ft = tangential_force(
        &mut history.tangential_spring,
        k_t,
        gamma_t,
        v_t,
        dt,
        law.friction * f_n,
    );

    let k_r = law.rolling_stiffness_factor * s.k_n * g.r_star * g.r_star;
    let m_r = rolling_torque(
        &mut history.rolling_moment,
        k_r,
        k.omega_i - k.omega_j,
        dt,
        law.rolling_friction * g.r_star * f_n,
    );

    let force = n * f_n + t * ft.force;
    ContactOutput {
        force_on_i: force,
        torque_on_i: cross(&g.lever_i, &force) + m_r,
        torque_on_j: -cross(&g.lever_j, &force) - m_r,
        normal_force: f_n,
        elastic_energy: hertz_energy(s.k_n, g.overlap),
        sliding: ft.sliding,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::damping::DampingModel;
    use crate::material::Material;

    fn geometry(n: Vec2<f64>) -> ContactGeometry<f64> {
        ContactGeometry {
            normal: n,
            overlap: 1e-6,
            r_star: 5e-4,
            m_star: 1e-6,
            lever_i: -n * 1e-3,
            lever_j: n * 1e-3,
        }
    }

    #[test]
    fn swapping_bodies_negates_the_force() {
        let law = PairLaw::<f64>::between(
            &Material::sand(0.5, 0.2),
            &Material::sand(0.5, 0.2),
            DampingModel::Seed,
        )
        .unwrap();
        let n = Vec2::new(0.6, 0.8);
        let k = Kinematics {
            v_i: Vec2::new(0.01, -0.02),
            omega_i: 3.0,
            v_j: Vec2::new(-0.01, 0.0),
            omega_j: -1.0,
        };
        let swapped = Kinematics {
            v_i: k.v_j,
            omega_i: k.omega_j,
            v_j: k.v_i,
            omega_j: k.omega_i,
        };
        let g = geometry(n);
        let gs = ContactGeometry {
            normal: -n,
            lever_i: g.lever_j,
            lever_j: g.lever_i,
            ..g
        };
        let a = resolve(&g, &k, &law, &mut ContactHistory::default(), 1e-6);
        let b = resolve(&gs, &swapped, &law, &mut ContactHistory::default(), 1e-6);
        assert!(
            crate::math::norm(&(a.force_on_i + b.force_on_i))
                < 1e-15 * crate::math::norm(&a.force_on_i).max(1.0)
        );
        assert!((a.torque_on_i - b.torque_on_j).abs() < 1e-18);
    }
}
