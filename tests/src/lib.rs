//! Shared helpers for the hopdem verification tests: closed-form theory (Hertz impact,
//! effective moduli), and a generic impact recorder that drives a `World` through one
//! collision and measures what the tests compare with theory.

pub mod on_target;

use hop_core::world::{TimeStep, WorldConfig};
use hop_core::{Material, Real, StepError, Vec2, World};

/// Effective modulus E*: 1/E* = (1−ν_i²)/E_i + (1−ν_j²)/E_j (DESIGN §2.2).
pub fn e_star(a: &Material, b: &Material) -> f64 {
    1.0 / ((1.0 - a.poisson * a.poisson) / a.young + (1.0 - b.poisson * b.poisson) / b.young)
}

/// Effective shear modulus G*: 1/G* = 2(2−ν_i)(1+ν_i)/E_i + 2(2−ν_j)(1+ν_j)/E_j.
pub fn g_star(a: &Material, b: &Material) -> f64 {
    1.0 / (2.0 * (2.0 - a.poisson) * (1.0 + a.poisson) / a.young
        + 2.0 * (2.0 - b.poisson) * (1.0 + b.poisson) / b.young)
}

/// Mass of a sphere, m = 4/3 π r³ ρ.
pub fn sphere_mass(r: f64, rho: f64) -> f64 {
    4.0 / 3.0 * core::f64::consts::PI * r * r * r * rho
}

/// Moment of inertia of a sphere, I = 2/5 m r².
pub fn sphere_inertia(r: f64, rho: f64) -> f64 {
    0.4 * sphere_mass(r, rho) * r * r
}

/// ∫₀¹ (1 − x^{5/2})^{−1/2} dx = (2/5) B(2/5, 1/2) ≈ 1.4716, by Simpson's rule after the
/// substitution x = 1 − s², which removes the endpoint singularity.
pub fn hertz_time_integral() -> f64 {
    let f = |s: f64| {
        if s == 0.0 {
            // 1 − (1 − s²)^{5/2} ≈ (5/2) s²  ⇒  2s / √(5/2 s²) = 2/√(5/2)
            return 2.0 / (2.5f64).sqrt();
        }
        let x = 1.0 - s * s;
        2.0 * s / (1.0 - x.powf(2.5)).sqrt()
    };
    let n = 20_000;
    let h = 1.0 / n as f64;
    let mut sum = f(0.0) + f(1.0);
    for k in 1..n {
        let w = if k % 2 == 1 { 4.0 } else { 2.0 };
        sum += w * f(k as f64 * h);
    }
    sum * h / 3.0
}

/// The Hertz contact-time constant, derived:
///
/// m* δ'' = −k δ^{3/2}, k = 4/3 E* √R*. Energy: ½ m* v² = (2/5) k δ_max^{5/2}
/// ⇒ δ_max = (5 m* v² / (4k))^{2/5} = (15 m* v² / (16 E* √R*))^{2/5}.
/// Duration: t_c = 2 ∫₀^{δ_max} dδ / √(v² − (4k/5m*) δ^{5/2}) = (2 δ_max / v) · I,
/// I = ∫₀¹ (1 − x^{5/2})^{−1/2} dx ≈ 1.47164, so t_c ≈ 2.9433 δ_max / v
/// = 2.9433 (15/16)^{2/5} (m*² / (R* E*² v))^{1/5} = 2.8682 (m*²/(R* E*² v))^{1/5}.
pub fn hertz_time_constant() -> f64 {
    2.0 * hertz_time_integral() * (15.0f64 / 16.0).powf(0.4)
}

/// Hertz predictions for an elastic head-on impact at relative approach speed `v`.
#[derive(Debug, Clone, Copy)]
pub struct HertzPrediction {
    /// Contact duration t_c (s).
    pub contact_time: f64,
    /// Maximum overlap δ_max (m).
    pub max_overlap: f64,
    /// Maximum force F_max = 4/3 E* √R* δ_max^{3/2} (N).
    pub max_force: f64,
}

/// Hertz elastic impact (see [`hertz_time_constant`] for the derivation).
pub fn hertz_prediction(m_star: f64, r_star: f64, e_star: f64, v: f64) -> HertzPrediction {
    let max_overlap = (15.0 * m_star * v * v / (16.0 * e_star * r_star.sqrt())).powf(0.4);
    let contact_time =
        hertz_time_constant() * (m_star * m_star / (r_star * e_star * e_star * v)).powf(0.2);
    HertzPrediction {
        contact_time,
        max_overlap,
        max_force: 4.0 / 3.0 * e_star * r_star.sqrt() * max_overlap.powf(1.5),
    }
}

/// Relative error |a − b| / |b|.
pub fn rel_err(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// A box for impact tests: no gravity, walls far away (`size` × `size`), one radius.
pub fn impact_config(
    material: Material,
    radius: f64,
    size: f64,
    time_step: TimeStep,
    damping: hop_core::contact::damping::DampingModel,
) -> WorldConfig {
    WorldConfig {
        sand: material,
        wall: material,
        damping,
        width: size,
        height: size,
        gravity: 0.0,
        min_radius: radius,
        max_radius: radius,
        time_step,
        max_speed: 100.0,
        coarse_grain: 1.0,
    }
}

/// The body the recorded sphere collides with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// Another sphere (index).
    Sphere(usize),
    /// The floor y = 0.
    Floor,
}

/// What one recorded collision did.
#[derive(Debug, Clone, Copy, Default)]
pub struct Impact {
    /// Contact duration from linearly interpolated overlap zero crossings (s).
    pub contact_time: f64,
    /// Steps with positive overlap × Δt (s).
    pub contact_time_steps: f64,
    /// Maximum overlap (parabola through the three samples around the peak) (m).
    pub max_overlap: f64,
    /// Largest sampled overlap (m).
    pub max_overlap_sampled: f64,
    /// Largest force magnitude on sphere i while in contact (N).
    pub max_force: f64,
    /// Velocity of i before / after.
    pub v_i: [[f64; 2]; 2],
    /// Angular velocity of i before / after.
    pub w_i: [f64; 2],
    /// Velocity of j before / after (zero for the floor).
    pub v_j: [[f64; 2]; 2],
    /// Angular velocity of j before / after.
    pub w_j: [f64; 2],
    /// Steps in contact.
    pub steps: u64,
}

fn overlap_of<R: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    w: &World<R, N, K, C, M>,
    i: usize,
    target: Target,
) -> f64 {
    let g = &w.grains();
    let (pi, ri) = (g.pos[i], g.radius[i].to_f64());
    match target {
        Target::Sphere(j) => {
            let pj = g.pos[j];
            let dx = pi.x.to_f64() - pj.x.to_f64();
            let dy = pi.y.to_f64() - pj.y.to_f64();
            ri + g.radius[j].to_f64() - (dx * dx + dy * dy).sqrt()
        }
        Target::Floor => ri - pi.y.to_f64(),
    }
}

fn vel<R: Real>(v: &Vec2<R>) -> [f64; 2] {
    [v.x.to_f64(), v.y.to_f64()]
}

/// Step `w` until sphere `i` has touched `target` and separated again (at most
/// `max_steps`), recording the collision.
///
/// # Errors
/// A failed step, or no complete collision within `max_steps`.
pub fn record_impact<R: Real, const N: usize, const K: usize, const C: usize, const M: usize>(
    w: &mut World<R, N, K, C, M>,
    i: usize,
    target: Target,
    max_steps: u64,
) -> Result<Impact, ImpactError> {
    let dt = w.dt().to_f64();
    let j = match target {
        Target::Sphere(j) => Some(j),
        Target::Floor => None,
    };
    let mut out = Impact {
        v_i: [vel(&w.grains().vel[i]), [0.0; 2]],
        w_i: [w.grains().omega[i].to_f64(), 0.0],
        ..Impact::default()
    };
    if let Some(j) = j {
        out.v_j[0] = vel(&w.grains().vel[j]);
        out.w_j[0] = w.grains().omega[j].to_f64();
    }
    let mut prev = overlap_of(w, i, target);
    let mut start = None;
    let mut history: Vec<f64> = Vec::new();
    for _ in 0..max_steps {
        w.step()?;
        let d = overlap_of(w, i, target);
        let t = w.time().to_f64();
        if d > 0.0 {
            if start.is_none() {
                // crossing between t − dt (prev ≤ 0) and t (d > 0)
                start = Some(t - dt + dt * (-prev) / (d - prev));
            }
            out.steps += 1;
            history.push(d);
            let f = w.grains().force[i];
            let fm = (f.x.to_f64().powi(2) + f.y.to_f64().powi(2)).sqrt();
            out.max_force = out.max_force.max(fm);
        } else if let Some(t0) = start {
            let end = t - dt + dt * prev / (prev - d);
            out.contact_time = end - t0;
            out.contact_time_steps = out.steps as f64 * dt;
            // peak by a parabola through the samples around the largest one
            let (k, &m) = history
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .expect("in contact at least once");
            out.max_overlap_sampled = m;
            out.max_overlap = if k > 0 && k + 1 < history.len() {
                let (a, b, c) = (history[k - 1], m, history[k + 1]);
                let den = a - 2.0 * b + c;
                if den < 0.0 {
                    b - 0.125 * (a - c) * (a - c) / den
                } else {
                    b
                }
            } else {
                m
            };
            // one more step so the velocities are free-flight ones
            w.step()?;
            out.v_i[1] = vel(&w.grains().vel[i]);
            out.w_i[1] = w.grains().omega[i].to_f64();
            if let Some(j) = j {
                out.v_j[1] = vel(&w.grains().vel[j]);
                out.w_j[1] = w.grains().omega[j].to_f64();
            }
            return Ok(out);
        }
        prev = d;
    }
    Err(ImpactError::Incomplete { max_steps })
}

/// Why [`record_impact`] has no collision to report.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ImpactError {
    /// A step failed.
    Step(StepError),
    /// The sphere had not touched and separated again within this many steps.
    Incomplete {
        /// The step budget.
        max_steps: u64,
    },
}

impl From<StepError> for ImpactError {
    fn from(e: StepError) -> Self {
        ImpactError::Step(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn hertz_constant_matches_the_literature() {
        // (2/5) B(2/5, 1/2) = 0.4 Γ(0.4) Γ(0.5) / Γ(0.9) = 1.471636...
        assert!((hertz_time_integral() - 1.471_636).abs() < 2e-5);
        let c = hertz_time_constant();
        assert!((c - 2.868).abs() < 1e-3, "{c}");
    }
}

/// The deterministic generator of test configurations: `rand_xoshiro`'s SplitMix64 (the
/// PRNG crate hop-core's beds use), with uniform helpers.
#[derive(Debug, Clone)]
pub struct SplitMix(rand_xoshiro::SplitMix64);

impl SplitMix {
    /// The generator of `seed`.
    pub fn new(seed: u64) -> Self {
        use rand_core::SeedableRng;
        SplitMix(rand_xoshiro::SplitMix64::seed_from_u64(seed))
    }
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        rand_core::Rng::next_u64(&mut self.0)
    }
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// No-slip (μ → ∞) Hertz–Mindlin oblique impact of a sphere on a half-space, in the
/// total-spring form of DESIGN §2.2 (F_t = −k_t ξ, k_t = κ S_n, S_n = 2E*√(R*δ)):
/// the ratio of the contact point's tangential velocity after / before the impact.
///
/// Scaled (m = 1, v_n = 1, F_n = δ^{3/2}): δ'' = −δ^{3/2}, and the contact point, of
/// effective mass m_t = m / (1 + m R²/I), obeys ξ'' = −(1 + mR²/I) κ (3/2) √δ ξ; every
/// other parameter scales out. Integrated with RK4 (h = 10⁻⁴ of a contact ≈ 3.22).
pub fn no_slip_tangential_ratio(kappa: f64, inertia_factor: f64) -> f64 {
    let c = inertia_factor * kappa * 1.5;
    let der = |s: [f64; 4]| -> [f64; 4] {
        let [d, vn, xi, vc] = s;
        if d <= 0.0 {
            return [vn, 0.0, vc, 0.0];
        }
        [vn, -d * d.sqrt(), vc, -c * d.sqrt() * xi]
    };
    let h = 1e-4;
    let mut s = [0.0, 1.0, 0.0, 1.0];
    loop {
        let k1 = der(s);
        let a = |s: [f64; 4], k: [f64; 4], f: f64| -> [f64; 4] {
            [
                s[0] + f * k[0],
                s[1] + f * k[1],
                s[2] + f * k[2],
                s[3] + f * k[3],
            ]
        };
        let k2 = der(a(s, k1, 0.5 * h));
        let k3 = der(a(s, k2, 0.5 * h));
        let k4 = der(a(s, k3, h));
        for q in 0..4 {
            s[q] += h / 6.0 * (k1[q] + 2.0 * k2[q] + 2.0 * k3[q] + k4[q]);
        }
        if s[0] <= 0.0 && s[1] < 0.0 {
            return s[3];
        }
    }
}
