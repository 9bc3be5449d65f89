//! Mindlin tangential force with history and Coulomb cap (DESIGN §2.2):
//! k_t = 8 G* a with the contact radius a = √(R* δ), γ_t = −2 √(5/6) β √(k_t m*),
//! |F_t| ≤ μ F_n, in one of four forms ([`TangentialModel`]):
//!
//! * `history` (the seed's; LIGGGHTS `tangential history`, LAMMPS `mindlin`): the state is
//!   the spring ξ, ξ += v_t Δt, F_t = −k_t ξ − γ_t v_t; k_t follows the current overlap, so
//!   the stored energy ½ k_t ξ² changes with δ while nothing slides.
//! * `rescale` (LAMMPS `mindlin_rescale`): as `history`, and when the contact radius shrinks
//!   the spring is scaled by a_new/a_old first (Mindlin–Deresiewicz unloading). The old
//!   radius is the one of the overlap a step earlier along the current normal,
//!   a_old = √(R* (δ + v_n Δt)) (v_n > 0 while separating): the bodies drifted by the
//!   velocities the law sees, so for a wall this is the last step's a to rounding, and for
//!   a pair to O((v_t Δt)²/d). Nothing is stored for it, so every law keeps the contact
//!   pool's 10 B per entry (f32) that the onboard patch is sized by.
//! * `force` (LAMMPS `mindlin/force`): the state is the elastic force F_e,
//!   F_e += −k_t v_t Δt (incremental), F_t = F_e − γ_t v_t.
//! * `rescale_force`: `force` with the unloading rescale of `rescale`.
//!
//! At the cap (sliding) the elastic part is set to the capped force (ξ = −F_t/k_t or
//! F_e = F_t).
//!
//! In the plane the tangent "plane" is the line t = ẑ × n; the state is stored as its
//! signed length along t, so it turns with the contact and keeps its magnitude (the
//! 2-D form of rotate-and-rescale).

use super::normal::NormalForce;
use crate::math::Real;

/// The form of the tangential spring (module docs). Chosen per material pair: the
/// surface's [`crate::material::Material::tangential`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, bytemuck::Zeroable)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[repr(u8)]
pub enum TangentialModel {
    /// Total spring ξ with the current stiffness (the seed's). Default.
    #[default]
    History = 0,
    /// Total spring, rescaled by a_new/a_old when the contact radius shrinks.
    Rescale = 1,
    /// Incremental elastic force, ΔF_e = −k_t v_t Δt.
    Force = 2,
    /// Incremental elastic force, rescaled by a_new/a_old when the contact radius shrinks.
    RescaleForce = 3,
}

impl TangentialModel {
    /// Every model, in the order of their names.
    pub const ALL: [Self; 4] = [
        Self::History,
        Self::Rescale,
        Self::Force,
        Self::RescaleForce,
    ];

    /// The name in scenario files, provenance and table headers.
    pub const fn name(self) -> &'static str {
        match self {
            Self::History => "history",
            Self::Rescale => "rescale",
            Self::Force => "force",
            Self::RescaleForce => "rescale_force",
        }
    }

    /// The model of `name` ([`Self::name`]).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }

    /// True if the state is the elastic force (else the spring length).
    pub const fn stores_force(self) -> bool {
        matches!(self, Self::Force | Self::RescaleForce)
    }

    /// True if the state is scaled by a_new/a_old when the contact radius shrinks.
    pub const fn rescales(self) -> bool {
        matches!(self, Self::Rescale | Self::RescaleForce)
    }
}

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
    /// Form of the spring.
    pub model: TangentialModel,
}

/// Per-contact state of the tangential sub-law.
#[derive(
    Debug, Clone, Copy, PartialEq, Default, bytemuck::Zeroable, serde::Serialize, serde::Deserialize,
)]
#[serde(bound = "")]
pub struct TangentialState<R: Real> {
    /// Along t = ẑ × n: the spring length ξ (m) for the total-spring models, the elastic
    /// force F_e (N) for the incremental ones ([`TangentialModel::stores_force`]).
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
        model: TangentialModel::History,
    };

    /// Advance `state` by the tangential relative velocity `v_t` over `dt` and return
    /// the capped force, with the stiffness, damping and cap derived from `normal`;
    /// `overlap` δ and the normal relative velocity `v_n` give the unloading rescale.
    #[inline]
    pub fn evaluate(
        &self,
        state: &mut TangentialState<R>,
        normal: &NormalForce<R>,
        v_t: R,
        v_n: R,
        overlap: R,
        dt: R,
    ) -> TangentialForce<R> {
        let k_t = R::from_f64(8.0) * self.g_star * normal.contact_radius;
        let gamma_t = normal.damping * self.damping_ratio;
        let limit = self.friction * normal.force;
        let model = self.model;
        if model.rescales() && v_n > R::ZERO {
            // a_new / a_old = √(δ / (δ + v_n Δt)).
            state.spring *= (overlap / (overlap + v_n * dt)).sqrt();
        }
        if model.stores_force() {
            incremental_tangential_force(&mut state.spring, k_t, gamma_t, v_t, dt, limit)
        } else {
            tangential_force(&mut state.spring, k_t, gamma_t, v_t, dt, limit)
        }
    }
}

/// Advance the spring `xi` by `v_t dt` and return the capped force (total-spring form).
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
    let f = coulomb_cap(-k_t * *xi - gamma_t * v_t, friction_limit);
    if f.sliding {
        *xi = if k_t > R::ZERO {
            -f.force / k_t
        } else {
            R::ZERO
        };
    }
    f
}

/// The trial force, or the Coulomb cap ±`friction_limit` in its direction if it exceeds it
/// (sliding).
#[inline]
fn coulomb_cap<R: Real>(trial: R, friction_limit: R) -> TangentialForce<R> {
    if trial.abs() > friction_limit {
        TangentialForce {
            force: friction_limit * trial.signum_or_one(),
            sliding: true,
        }
    } else {
        TangentialForce {
            force: trial,
            sliding: false,
        }
    }
}

/// Advance the elastic force `f_e` by −k_t v_t dt and return the capped force
/// (incremental form).
#[inline]
pub fn incremental_tangential_force<R: Real>(
    f_e: &mut R,
    k_t: R,
    gamma_t: R,
    v_t: R,
    dt: R,
    friction_limit: R,
) -> TangentialForce<R> {
    *f_e -= k_t * v_t * dt;
    let f = coulomb_cap(*f_e - gamma_t * v_t, friction_limit);
    if f.sliding {
        *f_e = f.force;
    }
    f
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

    #[test]
    fn incremental_form_keeps_its_force_when_the_stiffness_changes() {
        let mut f_e = 0.0f64;
        let a = incremental_tangential_force(&mut f_e, 1000.0, 0.0, 1.0, 1.0e-4, 0.5);
        assert!(!a.sliding && (a.force + 0.1).abs() < 1e-12);
        // No tangential motion: the force stays whatever k_t is now.
        let b = incremental_tangential_force(&mut f_e, 10.0, 0.0, 0.0, 1.0e-4, 0.5);
        assert_eq!(b.force, a.force);
        let c = incremental_tangential_force(&mut f_e, 1000.0, 0.0, 1.0, 1.0e-2, 0.5);
        assert!(c.sliding && c.force == -0.5 && f_e == -0.5);
    }

    #[test]
    fn unloading_rescales_and_loading_does_not() {
        use crate::contact::normal::NormalForce;
        let normal = |a: f64| NormalForce {
            force: 1.0,
            contact_radius: a,
            stiffness: 1.0,
            damping: 0.0,
        };
        for model in TangentialModel::ALL {
            let p = TangentialParams {
                g_star: 1.0e6,
                damping_ratio: 0.0,
                friction: 10.0,
                model,
            };
            let mut s = TangentialState::default();
            p.evaluate(&mut s, &normal(1.0e-4), 1.0e-3, -1.0, 1.0e-6, 1.0e-3);
            let before = s.spring;
            // Approaching (v_n < 0): the state is kept.
            p.evaluate(&mut s, &normal(2.0e-4), 0.0, -1.0e-3, 2.0e-6, 1.0e-3);
            assert_eq!(s.spring, before, "{model:?}: loading keeps the state");
            // Separating from δ = 4e-6 to 1e-6 in one step: a halves.
            p.evaluate(&mut s, &normal(1.0e-4), 0.0, 3.0e-3, 1.0e-6, 1.0e-3);
            let expect = if model.rescales() {
                0.5 * before
            } else {
                before
            };
            assert!(
                (s.spring - expect).abs() <= 1e-15 * before.abs(),
                "{model:?}: unloading"
            );
            assert_eq!(TangentialModel::from_name(model.name()), Some(model));
        }
    }
}
