//! EPSD rolling resistance: a sphere launched rolling on the floor stops as the model
//! predicts (DESIGN §2.2, §7; issue 2).
//!
//! Theory: on the floor R* = R, F_n = m g. Once mobilised (after a rotation of
//! δ/(2.25 μ_r R), negligible) the rolling moment is M = μ_r R m g, opposing the rolling.
//! Rolling without slip (v = −ωR; engine: contact point velocity v + ωR, friction torque
//! R F_t): m a = F_t, I ω' = R F_t + M ⇒ a = −M R/(m R² + I) = −μ_r g/(1 + I/(mR²))
//! = −μ_r g/1.4. Hence stopping time t = v₀/|a| and distance s = v₀²/(2|a|).
//! No slip needs |F_t| = m|a| < μ m g, i.e. μ > μ_r/1.4 (μ = 0.5 here).
//! Tolerance: 5 % on distance and time (issue 2).

use hop_core::World;
use hop_core::contact::damping::DampingModel;
use hop_core::material::Material;
use hop_core::world::{TimeStep, WorldConfig};
use hop_core::{Real, Vec2};
use hop_tests::{e_star, rel_err, sphere_mass};

type W<Rl> = World<Rl, 4, 4, 4096>;

const R: f64 = 6.3e-4;
const G: f64 = 9.81;

/// A world with one sphere of `mat` resting on the floor at its static Hertz overlap
/// (m g = 4/3 E* √R δ^{3/2}) at x = 5 mm, launched rolling at `v0` (ω = −v0/R).
fn rolling_sphere<Rl: Real>(mat: Material, v0: f64) -> Box<W<Rl>> {
    let (r, g) = (R, G);
    let cfg = WorldConfig {
        sand: mat,
        wall: mat,
        damping: DampingModel::Calibrated,
        width: 0.06,
        height: 0.004,
        gravity: g,
        min_radius: r,
        max_radius: r,
        time_step: TimeStep::RayleighFraction(0.15),
        max_speed: 10.0,
        coarse_grain: 1.0,
    };
    let mut w: Box<W<Rl>> = bytemuck::zeroed_box();
    w.configure(&cfg).unwrap();
    let m = sphere_mass(r, mat.density);
    let delta = (m * g / (4.0 / 3.0 * e_star(&mat, &mat) * r.sqrt())).powf(2.0 / 3.0);
    w.add_sphere(
        Vec2::new(Rl::from_f64(X0), Rl::from_f64(r - delta)),
        Rl::from_f64(r),
    )
    .unwrap();
    w.grains_mut().vel[0] = Vec2::new(Rl::from_f64(v0), Rl::ZERO);
    w.grains_mut().omega[0] = Rl::from_f64(-v0 / r);
    w
}

/// Where [`rolling_sphere`] starts (m).
const X0: f64 = 0.005;

fn roll<Rl: Real>(mu_r: f64, v0: f64) -> (f64, f64, f64, f64) {
    let (g, x0) = (G, X0);
    let mut w = rolling_sphere::<Rl>(Material::sand(0.5, mu_r), v0);
    let a = mu_r * g / 1.4;
    let t_pred = v0 / a;
    let s_pred = v0 * v0 / (2.0 * a);
    let dt = w.dt().to_f64();
    let max_steps = (3.0 * t_pred / dt) as u64;
    for _ in 0..max_steps {
        w.step().unwrap();
        let v = w.grains().vel[0].x.to_f64();
        if v <= 0.0 {
            // first stop: the velocity has reached zero
            let t = w.time().to_f64();
            let x = w.grains().pos[0].x.to_f64();
            return (t, x - x0, t_pred, s_pred);
        }
    }
    panic!("sphere did not stop within 3× the predicted time (μ_r={mu_r}, v0={v0})");
}

fn check<Rl: Real>(mu_r: f64, v0: f64) {
    let (t, s, tp, sp) = roll::<Rl>(mu_r, v0);
    let (et, es) = (rel_err(t, tp), rel_err(s, sp));
    eprintln!(
        "{} μ_r={mu_r} v0={v0}: stop time {t:.5e} s (EPSD {tp:.5e}, err {:.2}%), distance {s:.5e} m (EPSD {sp:.5e}, err {:.2}%)",
        Rl::NAME,
        100.0 * et,
        100.0 * es
    );
    assert!(et < 0.05, "stopping time off by {:.2}%", 100.0 * et);
    assert!(es < 0.05, "stopping distance off by {:.2}%", 100.0 * es);
}

#[test]
fn rolling_sphere_stops_as_epsd_predicts() {
    for (mu_r, v0) in [(0.1, 0.02), (0.3, 0.05), (0.2, 0.01)] {
        check::<f64>(mu_r, v0);
    }
}

#[test]
fn rolling_stop_f32() {
    check::<f32>(0.1, 0.02);
}

/// A sphere rolling on the floor until the EPSD moment stops it, then rocking on the
/// rolling spring: the spin amplitude over the last `window` of `duration` (s), as a
/// fraction of the initial spin.
fn residual_rocking(eta_r: f64, duration: f64, window: f64) -> f64 {
    let mut mat = Material::sand(0.5, 0.2);
    mat.rolling_damping = eta_r;
    let v0 = 0.01;
    let mut w = rolling_sphere::<f64>(mat, v0);
    let steps = (duration / w.dt()) as u64;
    let tail = (window / w.dt()) as u64;
    let mut amplitude = 0.0f64;
    for k in 0..steps {
        w.step().unwrap();
        if k + tail >= steps {
            amplitude = amplitude.max(w.grains().omega[0].abs());
        }
    }
    amplitude / (v0 / R)
}

/// Without rolling damping (the seed's) a sphere stopped by rolling resistance keeps
/// rocking on the rolling spring; with η_r = 0.3 the rocking decays at the spring's
/// damping ratio: the amplitude falls by e^{−2πη/√(1−η²)} ≈ 0.13 per period.
///
/// Theory (Ai et al. 2011): rocking angular frequency ω₀ = √(k_r/I_r), k_r = 2.25 k_n μ_r²
/// R², I_r = I + m R² = 1.4 m R² on a wall: 2π/ω₀ = 2.49 ms for this sphere at rest
/// (δ = m g / k_n). The stop comes at t = v₀/(μ_r g/1.4) = 7.1 ms, leaving 9 periods
/// until 30 ms: the damped amplitude should be 0.139⁹ ≈ 10⁻⁸ of its start (≈ 5 % of the
/// initial spin), so the damped sphere's spin over the last 1 ms must be below 10⁻⁶ of
/// the initial spin (measured 4.9 × 10⁻⁹), and the undamped one's above 1 % (measured
/// 5.0 %): the rocking the damping exists to remove.
#[test]
fn rolling_damping_brings_a_rocking_sphere_to_rest() {
    let undamped = residual_rocking(0.0, 0.03, 0.001);
    let damped = residual_rocking(0.3, 0.03, 0.001);
    eprintln!("residual spin / initial spin: η_r = 0: {undamped:.3e}, η_r = 0.3: {damped:.3e}");
    assert!(undamped > 0.01, "undamped rocking {undamped:.3e}");
    assert!(damped < 1e-6, "damped rocking {damped:.3e}");
}
