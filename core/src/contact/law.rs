//! One contact, resolved (DESIGN §2.2): the relative kinematics once, then the normal,
//! tangential and rolling sub-laws in that order, each with its own parameters
//! ([`PairLaw`]) and its own per-contact state ([`ContactHistory`]).

use super::geometry::ContactGeometry;
use super::mix::PairLaw;
use super::normal::hertz_energy;
use super::rolling::RollingState;
use super::tangential::TangentialState;
use crate::math::{Real, Vec2, cross, perp, spin_velocity};

/// The per-contact state of the law: one part per sub-law with state (the normal sub-law
/// has none), kept from first touch until separation.
#[derive(
    Debug, Clone, Copy, PartialEq, Default, bytemuck::Zeroable, serde::Serialize, serde::Deserialize,
)]
#[serde(bound = "")]
pub struct ContactHistory<R: Real> {
    /// Tangential spring.
    pub tangential: TangentialState<R>,
    /// Rolling moment.
    pub rolling: RollingState<R>,
}

impl<R: Real> ContactHistory<R> {
    /// The state of a new contact.
    pub const NEW: Self = ContactHistory {
        tangential: TangentialState { spring: R::ZERO },
        rolling: RollingState { moment: R::ZERO },
    };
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

/// Resolve one contact of geometry `g` between bodies of effective mass `m_star`
/// (1/m* = 1/m_i + 1/m_j; a wall has m = ∞) and rolling inertia `rolling_inertia`
/// ([`super::rolling::pair_rolling_inertia`]; read only if the law has rolling damping)
/// for a step of length `dt`, updating its history.
#[cfg_attr(target_arch = "arm", inline)]
#[cfg_attr(not(target_arch = "arm"), inline(always))]
pub fn resolve<R: Real>(
    g: &ContactGeometry<R>,
    m_star: R,
    rolling_inertia: R,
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

    let normal = law.normal.evaluate(g.overlap, g.r_star, m_star, v_n);
    let ft = law
        .tangential
        .evaluate(&mut history.tangential, &normal, v_t, v_n, g.overlap, dt);
    let m_r = law.rolling.evaluate(
        &mut history.rolling,
        &normal,
        g.r_star,
        k.omega_i - k.omega_j,
        rolling_inertia,
        dt,
    );

    let force = n * normal.force + t * ft.force;
    ContactOutput {
        force_on_i: force,
        torque_on_i: cross(&g.lever_i, &force) + m_r,
        torque_on_j: -cross(&g.lever_j, &force) - m_r,
        normal_force: normal.force,
        elastic_energy: hertz_energy(normal.stiffness, g.overlap),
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
        let a = resolve(
            &g,
            1e-6,
            0.0,
            &k,
            &law,
            &mut ContactHistory::default(),
            1e-6,
        );
        let b = resolve(
            &gs,
            1e-6,
            0.0,
            &swapped,
            &law,
            &mut ContactHistory::default(),
            1e-6,
        );
        assert!(
            crate::math::norm(&(a.force_on_i + b.force_on_i))
                < 1e-15 * crate::math::norm(&a.force_on_i).max(1.0)
        );
        assert!((a.torque_on_i - b.torque_on_j).abs() < 1e-18);
    }
}
