//! Ground learning: μ from an observed hop, and the fusion of repeated observations.
//!
//! **One observation.** At the commanded |ω| (and μ_r, g), θ and v are piecewise linear
//! in μ along the table's μ axis. The μ estimate minimises the misfit
//! J(μ) = ((θ(μ) − θ_obs)/σ_θ)² + ((v(μ) − v_obs)/σ_v)²; on each μ segment J is a
//! quadratic, minimised exactly, and the best segment wins. Its uncertainty is the
//! Gauss–Newton one, σ_μ = 1/√I with I = (θ′/σ_θ)² + (v′/σ_v)² (θ′, v′ the slopes on that
//! segment), inflated by √J_min when J_min > 1 (one degree of freedom: two observed
//! numbers, one unknown), so an observation the table cannot explain widens σ_μ.
//!
//! **Fusion** ([`GroundEstimator`]): inverse-variance weighting of the prior and the
//! last N observations, σ = 1/√Σw times the Birge ratio √(χ²/n) when it exceeds 1. So
//! consistent observations narrow σ roughly as 1/√n, and inconsistent ones (the ground
//! changed, or a bad observation) do not narrow it falsely.

use super::forward::{Bracket, interpolate, locate};
use super::types::{Input, MuEstimate, PlanError, Source, finite, non_negative, positive};
use crate::table::{HopValues, MAX_AXIS_LEN, TableView};

fn sq(x: f64) -> f64 {
    x * x
}

/// An observed hop, for ground learning.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct HopObservation {
    /// The ω that was commanded, rad/s (signed).
    pub omega_rad_s: f32,
    /// Observed hop angle from the vertical, degrees, positive toward +x.
    pub theta_deg: f32,
    /// Observed hop speed, m/s.
    pub speed_m_s: f32,
    /// Standard deviation of the observed θ (measurement and seed-to-seed chaos), deg.
    pub theta_sigma_deg: f32,
    /// Standard deviation of the observed speed, m/s.
    pub speed_sigma_m_s: f32,
    /// Rolling friction; may be `None` only if the table does not sweep μ_r.
    pub mu_r: Option<f32>,
    /// Local gravity, m/s².
    pub g_m_s2: f32,
}

/// The μ implied by one observed hop.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct MuObservation {
    /// Best-fitting μ.
    pub mu: f32,
    /// Its standard deviation.
    pub sigma: f32,
    /// Misfit J at the best μ (χ² with one degree of freedom).
    pub chi2: f32,
    /// True if the best μ is at the end of the table's μ axis (the true μ may lie beyond).
    pub at_bound: bool,
    /// Table or rigid-ground fallback.
    pub source: Source,
}

/// Estimates μ from one observed hop by inverting the table.
pub(crate) fn observe_table(
    view: &TableView<'_>,
    obs: &HopObservation,
) -> Result<MuObservation, PlanError> {
    let omega = finite(obs.omega_rad_s, Input::Omega)?;
    let theta = finite(obs.theta_deg, Input::Theta)?;
    let v_obs = non_negative(obs.speed_m_s, Input::Speed)?;
    let st = positive(obs.theta_sigma_deg, Input::ThetaSigma)?;
    let sv = positive(obs.speed_sigma_m_s, Input::SpeedSigma)?;
    let g = positive(obs.g_m_s2, Input::Gravity)?;
    if omega == 0.0 {
        return Err(PlanError::InvalidInput(Input::Omega));
    }
    // θ in the table's frame (ω > 0).
    let t_obs = if omega < 0.0 { -theta } else { theta };
    let mus = view.axes().mu();
    let n = mus.len();
    let Some(&mu_first) = mus.first() else {
        return Err(PlanError::Uninformative);
    };
    if n < 2 {
        return Err(PlanError::Uninformative);
    }
    let base = locate(view, libm::fabsf(omega), mu_first, obs.mu_r, g)?;
    let mut nodes: [Option<HopValues>; MAX_AXIS_LEN] = [None; MAX_AXIS_LEN];
    for (k, slot) in nodes.iter_mut().enumerate().take(n) {
        let mut at = base;
        at.b[1] = Bracket {
            lower: k,
            t: 0.0,
            swept: true,
        };
        match interpolate(view, &at) {
            Ok(h) => *slot = Some(h),
            Err(PlanError::InvalidCell { .. }) => {}
            Err(e) => return Err(e),
        }
    }
    let (wt, wv) = (
        1.0 / (f64::from(st) * f64::from(st)),
        1.0 / (f64::from(sv) * f64::from(sv)),
    );
    let (to, vo) = (f64::from(t_obs), f64::from(v_obs));
    // Best (J, μ, information, at_bound) over the segments.
    let mut best: Option<(f64, f64, f64, bool)> = None;
    for k in 0..n.saturating_sub(1) {
        let (Some(a), Some(b)) = (
            nodes.get(k).copied().flatten(),
            nodes.get(k + 1).copied().flatten(),
        ) else {
            continue;
        };
        let (Some(&ma), Some(&mb)) = (mus.get(k), mus.get(k + 1)) else {
            continue;
        };
        let (ta, dt) = (f64::from(a.theta_deg), f64::from(b.theta_deg - a.theta_deg));
        let (va, dv) = (f64::from(a.speed_m_s), f64::from(b.speed_m_s - a.speed_m_s));
        // J(s) = wt (ta + s dt − to)² + wv (va + s dv − vo)², s ∈ [0, 1].
        let curv = wt * dt * dt + wv * dv * dv;
        let slope0 = wt * (ta - to) * dt + wv * (va - vo) * dv;
        let s = if curv > 0.0 {
            (-slope0 / curv).clamp(0.0, 1.0)
        } else {
            0.5
        };
        let j = wt * sq(ta + s * dt - to) + wv * sq(va + s * dv - vo);
        let dmu = f64::from(mb - ma);
        let info = curv / (dmu * dmu);
        let at_bound = (k == 0 && s == 0.0) || (k + 2 == n && s == 1.0);
        let mu = f64::from(ma) + s * dmu;
        if best.is_none_or(|(bj, ..)| j < bj) {
            best = Some((j, mu, info, at_bound));
        }
    }
    let Some((j, mu, info, at_bound)) = best else {
        return Err(PlanError::Unreachable);
    };
    if !(info > 0.0 && info.is_finite()) {
        return Err(PlanError::Uninformative);
    }
    let birge = if j > 1.0 { libm::sqrt(j) } else { 1.0 };
    let sigma = birge / libm::sqrt(info);
    Ok(MuObservation {
        mu: mu as f32,
        sigma: sigma as f32,
        chi2: j as f32,
        at_bound,
        source: Source::Table,
    })
}

/// Fixed-size fusion of μ observations with a prior (see the module doc).
#[derive(Debug, Clone)]
pub struct GroundEstimator<const N: usize> {
    prior: MuEstimate,
    recent: Recent<N>,
}

/// The last N observations in a ring: slot `next % N` is written next, and `held` of the
/// slots are filled. (heapless's `HistoryBuf` stores them in the same slots, but indexes
/// with a counter the optimiser cannot bound, which leaves a panic path in the firmware;
/// `next % N` with N ≥ 1 known at compile time is provably in range.)
#[derive(Debug, Clone)]
struct Recent<const N: usize> {
    slots: [MuEstimate; N],
    held: usize,
    next: usize,
}

impl<const N: usize> Recent<N> {
    const fn new() -> Self {
        const { assert!(N >= 1, "a GroundEstimator holds at least one observation") };
        Recent {
            slots: [MuEstimate {
                mu: 0.0,
                sigma: 1.0,
            }; N],
            held: 0,
            next: 0,
        }
    }

    fn write(&mut self, e: MuEstimate) {
        let i = self.next % N;
        if let Some(slot) = self.slots.get_mut(i) {
            *slot = e;
        }
        self.next = (i + 1) % N;
        self.held = (self.held + 1).min(N);
    }

    /// The held observations in slot order.
    fn as_slice(&self) -> &[MuEstimate] {
        self.slots.get(..self.held).unwrap_or(&self.slots)
    }
}

impl<const N: usize> GroundEstimator<N> {
    /// A new estimator with a prior (for example the mission's μ = 0.5 ± 0.2).
    ///
    /// # Errors
    /// [`PlanError::InvalidInput`] unless μ is finite and ≥ 0 and σ finite and > 0.
    ///
    /// # Examples
    /// ```
    /// use hop_core::planner::{GroundEstimator, MuEstimate, MuObservation, Source};
    /// let mut est = GroundEstimator::<8>::new(MuEstimate { mu: 0.5, sigma: 0.2 }).unwrap();
    /// let obs = MuObservation { mu: 0.3, sigma: 0.05, chi2: 0.1, at_bound: false, source: Source::Table };
    /// let e1 = est.update(&obs).unwrap();
    /// let e2 = est.update(&obs).unwrap();
    /// assert!(e2.sigma < e1.sigma && e1.sigma < 0.2);
    /// assert!((e2.mu - 0.3).abs() < 0.02);
    /// ```
    pub fn new(prior: MuEstimate) -> Result<Self, PlanError> {
        non_negative(prior.mu, Input::Mu)?;
        positive(prior.sigma, Input::MuSigma)?;
        Ok(GroundEstimator {
            prior,
            recent: Recent::new(),
        })
    }

    /// The prior.
    pub fn prior(&self) -> MuEstimate {
        self.prior
    }

    /// Number of observations held (at most N; older ones are forgotten, since the
    /// ground changes as the rover moves).
    pub fn len(&self) -> usize {
        self.recent.held
    }

    /// True if no observation is held.
    pub fn is_empty(&self) -> bool {
        self.recent.held == 0
    }

    /// Forgets the observations, keeping the prior.
    pub fn clear(&mut self) {
        self.recent = Recent::new();
    }

    /// Adds an observation and returns the new estimate.
    ///
    /// # Errors
    /// [`PlanError::InvalidInput`] unless the observation's μ is finite and its σ finite
    /// and > 0; the estimator is then unchanged.
    pub fn update(&mut self, obs: &MuObservation) -> Result<MuEstimate, PlanError> {
        finite(obs.mu, Input::Mu)?;
        positive(obs.sigma, Input::MuSigma)?;
        self.recent.write(MuEstimate {
            mu: obs.mu,
            sigma: obs.sigma,
        });
        Ok(self.estimate())
    }

    /// The fused estimate of the prior and the held observations.
    pub fn estimate(&self) -> MuEstimate {
        let terms = || core::iter::once(&self.prior).chain(self.recent.as_slice().iter());
        let weight = |e: &MuEstimate| {
            let s = f64::from(e.sigma);
            1.0 / (s * s)
        };
        let (sw, swm) = terms().fold((0.0f64, 0.0f64), |(sw, swm), e| {
            let w = weight(e);
            (sw + w, swm + w * f64::from(e.mu))
        });
        let mean = swm / sw;
        let chi2: f64 = terms()
            .map(|e| weight(e) * sq(f64::from(e.mu) - mean))
            .sum();
        let dof = self.recent.held as f64;
        let birge = if dof > 0.0 && chi2 > dof {
            libm::sqrt(chi2 / dof)
        } else {
            1.0
        };
        MuEstimate {
            mu: mean as f32,
            sigma: (birge / libm::sqrt(sw)) as f32,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn obs(mu: f32, sigma: f32) -> MuObservation {
        MuObservation {
            mu,
            sigma,
            chi2: 0.0,
            at_bound: false,
            source: Source::Table,
        }
    }

    #[test]
    fn consistent_observations_narrow_sigma_inconsistent_ones_do_not() {
        let prior = MuEstimate {
            mu: 0.5,
            sigma: 0.2,
        };
        let mut est = GroundEstimator::<16>::new(prior).unwrap();
        let mut last = prior.sigma;
        for k in 0..8 {
            let e = est
                .update(&obs(0.30 + 0.005 * (k % 2) as f32, 0.05))
                .unwrap();
            assert!(e.sigma < last, "σ must narrow: {} !< {}", e.sigma, last);
            last = e.sigma;
        }
        let e = est.estimate();
        assert!((e.mu - 0.30).abs() < 0.02, "{e:?}");
        assert!(e.sigma < 0.05 / 2.0, "{e:?}");

        // Alternating 0.2 and 0.6 with σ = 0.01: the Birge ratio keeps σ honest.
        let mut bad = GroundEstimator::<16>::new(prior).unwrap();
        for k in 0..8 {
            bad.update(&obs(if k % 2 == 0 { 0.2 } else { 0.6 }, 0.01))
                .unwrap();
        }
        let e = bad.estimate();
        assert!(
            e.sigma > 0.05,
            "inconsistent data must not give a tight σ: {e:?}"
        );
        assert!(bad.update(&obs(f32::NAN, 0.1)).is_err());
        assert!(bad.update(&obs(0.3, 0.0)).is_err());
        assert_eq!(bad.len(), 8);
    }

    #[test]
    fn old_observations_are_forgotten() {
        let mut est = GroundEstimator::<4>::new(MuEstimate {
            mu: 0.5,
            sigma: 0.2,
        })
        .unwrap();
        for _ in 0..4 {
            est.update(&obs(0.2, 0.02)).unwrap();
        }
        for _ in 0..4 {
            est.update(&obs(0.6, 0.02)).unwrap();
        }
        assert_eq!(est.len(), 4);
        let e = est.estimate();
        assert!((e.mu - 0.6).abs() < 0.01, "{e:?}");
        est.clear();
        assert_eq!(
            est.estimate(),
            MuEstimate {
                mu: 0.5,
                sigma: 0.2
            }
        );
    }
}
