//! From the restitution coefficient e to the damping ratio β of the Hertz contact.
//!
//! The normal damping is γ_n = −2 √(5/6) β √(S_n m*) with S_n = 2 E* √(R* δ)
//! (DESIGN §2.2). Written in the units δ₀ = impact-scaled overlap and t₀ = Hertz time,
//! a head-on impact obeys the universal equation
//!
//! x'' = −max(0, x^{3/2} + √5 (−β) x^{1/4} x'),  x(0) = 0, x'(0) = 1,
//!
//! so the rebound ratio depends on β alone, not on the impact speed, the radius or
//! the modulus. Two mappings e → β are offered:
//!
//! * [`DampingModel::Seed`]: β = ln e / √(ln² e + π²), the seed study's formula (the
//!   standard one of LIGGGHTS and others). Because the force is clamped at zero, the
//!   rebound ratio it achieves is not exactly e (see [`achieved_restitution`]).
//! * [`DampingModel::Calibrated`]: β chosen so that the universal equation above
//!   rebounds at exactly e (bisection on the integrated equation, done once in f64 when
//!   the pair constants are built; the same bits on every target).

use crate::error::ParamError;

/// How the restitution coefficient maps to the damping ratio.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[derive(serde::Serialize, serde::Deserialize)]
pub enum DampingModel {
    /// β = ln e / √(ln² e + π²) (seed study, DESIGN §2.2). Default.
    #[default]
    Seed,
    /// β calibrated so that a clamped Hertz impact rebounds at exactly e.
    Calibrated,
}

/// The seed's damping ratio β(e) = ln e / √(ln² e + π²) (≤ 0).
pub fn seed_beta(e: f64) -> f64 {
    let l = libm::log(e);
    l / libm::sqrt(l * l + core::f64::consts::PI * core::f64::consts::PI)
}

/// Damping ratio β for restitution `e` under `model`.
///
/// # Errors
/// [`crate::material::MaterialError::Restitution`] unless 0 < e ≤ 1.
pub fn damping_beta(e: f64, model: DampingModel) -> Result<f64, ParamError> {
    if !(e.is_finite() && e > 0.0 && e <= 1.0) {
        return Err(crate::material::MaterialError::Restitution.into());
    }
    if e == 1.0 {
        return Ok(0.0);
    }
    Ok(match model {
        DampingModel::Seed => seed_beta(e),
        DampingModel::Calibrated => {
            // achieved_restitution decreases monotonically as β goes from 0 down; β < −1 is
            // allowed here (it is only a damping coefficient), since the clamped law needs
            // it for e below ≈ 0.2.
            let (mut lo, mut hi) = (-20.0, 0.0);
            for _ in 0..48 {
                let mid = 0.5 * (lo + hi);
                if achieved_restitution(mid) > e {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            0.5 * (lo + hi)
        }
    })
}

/// Rebound ratio of a clamped Hertz impact with damping ratio `beta`, by integrating the
/// universal impact equation (module docs) with RK4 to the separation.
pub fn achieved_restitution(beta: f64) -> f64 {
    let c = libm::sqrt(5.0) * (-beta);
    let accel = |x: f64, v: f64| -> f64 {
        if x <= 0.0 {
            return 0.0;
        }
        let q = libm::sqrt(libm::sqrt(x));
        let f = x * libm::sqrt(x) + c * q * v;
        if f > 0.0 { -f } else { 0.0 }
    };
    let h = 2.0e-3;
    let (mut x, mut v) = (0.0f64, 1.0f64);
    // The elastic contact lasts τ ≈ 3.2; damping shortens it. 10⁴ steps is far beyond.
    for _ in 0..10_000 {
        let (k1x, k1v) = (v, accel(x, v));
        let (k2x, k2v) = (
            v + 0.5 * h * k1v,
            accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v),
        );
        let (k3x, k3v) = (
            v + 0.5 * h * k2v,
            accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v),
        );
        let (k4x, k4v) = (v + h * k3v, accel(x + h * k3x, v + h * k3v));
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if x <= 0.0 && v < 0.0 {
            return -v;
        }
    }
    -v
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    #[test]
    fn elastic_impact_rebounds_at_one() {
        assert!((achieved_restitution(0.0) - 1.0).abs() < 1e-6);
    }
    /// The seed's e → β formula (derived for a linear spring) under-damps the Hertz
    /// contact: every e rebounds higher than asked (0.253 for 0.1, 0.550 for 0.5,
    /// 0.902 for 0.9), the mapping stays increasing, and the excess shrinks towards
    /// e = 1.
    #[test]
    fn seed_mapping_over_rebounds_less_towards_elastic() {
        let es = [0.1, 0.3, 0.5, 0.7, 0.9];
        let achieved = es.map(|e| achieved_restitution(seed_beta(e)));
        for (e, a) in es.iter().zip(achieved) {
            assert!(a > *e && a <= 1.0, "e={e}: achieved {a}");
        }
        for w in achieved.windows(2) {
            assert!(w[1] > w[0], "not increasing: {achieved:?}");
        }
        let excess = es.iter().zip(achieved).map(|(e, a)| a - e);
        let excess: std::vec::Vec<f64> = excess.collect();
        for w in excess.windows(2) {
            assert!(w[1] < w[0], "excess not shrinking: {excess:?}");
        }
        assert!((achieved[2] - 0.550).abs() < 1e-3, "e=0.5: {}", achieved[2]);
    }
    #[test]
    fn calibrated_mapping_hits_e() {
        for e in [0.1, 0.3, 0.5, 0.7, 0.9, 0.99] {
            let b = damping_beta(e, DampingModel::Calibrated).unwrap();
            assert!((achieved_restitution(b) - e).abs() < 1e-6, "e={e}");
        }
    }
}
