//! The rigid-ground model (DESIGN 2.6), the planner's fallback without a valid table.
//!
//! With the contact corner slipping throughout, the ground's impulse P at the corner
//! has P_t = μ P_n, so v_x / v_y = μ and θ = atan μ (seed Eq. 22–23). The model's
//! assumption is that the hop speed grows linearly with ω: v = c ω. Without a measured
//! c (the engine's rigid-ground run provides one), [`RigidModel::from_rover`] takes the
//! first-order impulsive value:
//!
//! * body: mass M, side a, inertia about the centre I_b = M a² / 6 (uniform cube,
//!   wheel locked in); wheel of inertia I_w spun to ω relative to the body, so the
//!   angular momentum about the centre is I_b Ω + I_w ω;
//! * over the spin-up the corner (at r = (a/2, −a/2) from the centre for a hop to +x)
//!   stays on the ground and slides; gravity is negligible (micro-g), so
//!   M v = P, and I_b Ω + I_w ω = (r × P)_z = (a/2)(1 + μ) P_n;
//! * the corner does not sink: v_y + Ω a/2 = 0;
//!
//! hence v_y = 6 I_w ω / (M a (5 + 3 μ)) and v = √(1 + μ²) v_y, i.e.
//! c = 6 √(1 + μ²) I_w / ((5 + 3 μ) M a). For the DESIGN 2.7 rover (M = 1 kg,
//! a = 5 cm, I_w = 5×10⁻⁵ kg m²) and μ = 0.5, c = 1.03×10⁻³ m/s per rad/s: a 1 m/s hop
//! at ω ≈ 970 rad/s. c changes by less than ±6 % over μ ∈ [0.1, 0.9]; the model keeps
//! the value of the reference μ given to the constructor.

use super::learn::{HopObservation, MuObservation};
use super::limits::Limits;
use super::types::{
    FallbackReason, ForwardQuery, HopPlan, HopRequest, Input, Limit, PlanError, Prediction,
    RangeSpread, Source, finite, non_negative, positive,
};

/// Rigid-ground hop model: θ = atan μ, v = c |ω|.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct RigidModel {
    speed_per_omega: f32,
}

impl RigidModel {
    /// A model with a given coefficient c, m/s per rad/s (for example measured by the
    /// engine's rigid-ground run).
    ///
    /// # Errors
    /// [`PlanError::InvalidInput`] unless c is finite and > 0.
    pub fn new(speed_per_omega: f32) -> Result<RigidModel, PlanError> {
        positive(speed_per_omega, Input::RigidCoefficient)?;
        Ok(RigidModel { speed_per_omega })
    }

    /// The first-order impulsive coefficient of the module doc, at a reference μ.
    ///
    /// # Errors
    /// [`PlanError::InvalidInput`] for non-finite or non-positive rover parameters or a
    /// negative or non-finite μ.
    ///
    /// # Examples
    /// ```
    /// use hop_core::planner::RigidModel;
    /// let m = RigidModel::from_rover(1.0, 0.05, 5e-5, 0.5).unwrap();
    /// assert!((m.speed_per_omega() - 1.032e-3).abs() < 1e-6);
    /// ```
    pub fn from_rover(
        mass_kg: f32,
        side_m: f32,
        wheel_inertia_kg_m2: f32,
        mu_ref: f32,
    ) -> Result<RigidModel, PlanError> {
        let m = positive(mass_kg, Input::RoverParameter)?;
        let a = positive(side_m, Input::RoverParameter)?;
        let iw = positive(wheel_inertia_kg_m2, Input::RoverParameter)?;
        let mu = non_negative(mu_ref, Input::Mu)?;
        let c = 6.0 * libm::sqrtf(1.0 + mu * mu) * iw / ((5.0 + 3.0 * mu) * m * a);
        RigidModel::new(c)
    }

    /// The coefficient c, m/s per rad/s.
    pub fn speed_per_omega(&self) -> f32 {
        self.speed_per_omega
    }

    pub(crate) fn predict(
        &self,
        q: &ForwardQuery,
        reason: FallbackReason,
    ) -> Result<Prediction, PlanError> {
        let omega = finite(q.omega_rad_s, Input::Omega)?;
        let mu = non_negative(q.mu, Input::Mu)?;
        positive(q.g_m_s2, Input::Gravity)?;
        if let Some(r) = q.mu_r {
            non_negative(r, Input::MuR)?;
        }
        Ok(self.at(omega, mu, reason))
    }

    fn at(&self, omega: f32, mu: f32, reason: FallbackReason) -> Prediction {
        let sign = if omega < 0.0 { -1.0 } else { 1.0 };
        let speed = self.speed_per_omega * libm::fabsf(omega);
        let theta = libm::atanf(mu);
        Prediction {
            omega_rad_s: omega,
            theta_deg: sign * theta.to_degrees(),
            speed_m_s: speed,
            vx_m_s: sign * speed * libm::sinf(theta),
            vy_m_s: speed * libm::cosf(theta),
            source: Source::RigidFallback { reason },
        }
    }

    pub(crate) fn plan(
        &self,
        limits: &Limits,
        req: &HopRequest,
        reason: FallbackReason,
    ) -> Result<HopPlan, PlanError> {
        let mu = non_negative(req.mu.mu, Input::Mu)?;
        let sigma = non_negative(req.mu.sigma, Input::MuSigma)?;
        let g = positive(req.g_m_s2, Input::Gravity)?;
        let d = positive(req.distance_m, Input::Distance)?;
        if let Some(r) = req.mu_r {
            non_negative(r, Input::MuR)?;
        }
        // Range = v² sin 2θ / g with sin 2θ = 2μ / (1 + μ²).
        let sin2 = 2.0 * mu / (1.0 + mu * mu);
        if sin2 <= 0.0 {
            return Err(PlanError::Unreachable);
        }
        let c = self.speed_per_omega;
        let wanted = libm::sqrtf(d * g / sin2) / c;
        let speed_cap_omega = limits.max_speed_m_s() / c;
        let mut omega = wanted;
        let mut limited_by = None;
        // `wanted` is positive, possibly infinite, never NaN (d, g > 0, finite; sin 2θ > 0).
        if omega > limits.omega_max_rad_s() {
            omega = limits.omega_max_rad_s();
            limited_by = Some(Limit::TorquerOmega);
        }
        if omega > speed_cap_omega {
            omega = speed_cap_omega;
            limited_by = Some(Limit::EscapeSpeed);
        }
        // Rounding must never lift the speed above the cap: step down by ulps.
        let mut p = self.at(omega, mu, reason);
        let mut guard = 0;
        while !limits.speed_ok(p.speed_m_s, p.vx_m_s, p.vy_m_s) && guard < 64 && omega > 0.0 {
            omega = f32::from_bits(omega.to_bits() - 1);
            p = self.at(omega, mu, reason);
            guard += 1;
        }
        if !limits.speed_ok(p.speed_m_s, p.vx_m_s, p.vy_m_s) || !omega.is_finite() {
            return Err(PlanError::Limit(Limit::EscapeSpeed));
        }
        let signed = req.direction.sign() * omega;
        let p = self.at(signed, mu, reason);
        let range = |m: f32| p.speed_m_s * p.speed_m_s * 2.0 * m / (1.0 + m * m) / g;
        let lo_mu = mu - sigma;
        let (lo_mu, clamped) = if lo_mu < 0.0 {
            (0.0, true)
        } else {
            (lo_mu, false)
        };
        let hi_mu = mu + sigma;
        let r0 = range(mu);
        let (r_lo, r_hi) = (range(lo_mu), range(hi_mu));
        Ok(HopPlan {
            omega_rad_s: signed,
            theta_deg: p.theta_deg,
            speed_m_s: p.speed_m_s,
            vx_m_s: p.vx_m_s,
            vy_m_s: p.vy_m_s,
            range_m: 2.0 * libm::fabsf(p.vx_m_s) * p.vy_m_s / g,
            flight_time_s: 2.0 * p.vy_m_s / g,
            range_spread: Some(RangeSpread {
                low_m: r0.min(r_lo).min(r_hi),
                high_m: r0.max(r_lo).max(r_hi),
                mu_clamped: clamped,
            }),
            limited_by,
            monotone: true,
            source: Source::RigidFallback { reason },
        })
    }

    pub(crate) fn observe(
        &self,
        obs: &HopObservation,
        reason: FallbackReason,
    ) -> Result<MuObservation, PlanError> {
        let omega = finite(obs.omega_rad_s, Input::Omega)?;
        let theta = finite(obs.theta_deg, Input::Theta)?;
        let sig_t = positive(obs.theta_sigma_deg, Input::ThetaSigma)?;
        non_negative(obs.speed_m_s, Input::Speed)?;
        positive(obs.speed_sigma_m_s, Input::SpeedSigma)?;
        if omega == 0.0 {
            return Err(PlanError::InvalidInput(Input::Omega));
        }
        // θ in the hop's own frame (positive toward the commanded direction).
        let t = if omega < 0.0 { -theta } else { theta };
        if t >= 90.0 || t <= -90.0 {
            return Err(PlanError::InvalidInput(Input::Theta));
        }
        let (t, at_bound) = if t < 0.0 { (0.0, true) } else { (t, false) };
        let mu = libm::tanf(t.to_radians());
        // dμ/dθ = 1 + tan²θ = 1 + μ².
        let sigma = sig_t.to_radians() * (1.0 + mu * mu);
        Ok(MuObservation {
            mu,
            sigma,
            chi2: 0.0,
            at_bound,
            source: Source::RigidFallback { reason },
        })
    }
}
