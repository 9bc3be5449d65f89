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

fn roll<Rl: Real>(mu_r: f64, v0: f64) -> (f64, f64, f64, f64) {
    let r = 6.3e-4;
    let g = 9.81;
    let mat = Material::sand(0.5, mu_r);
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
    // rest at the static Hertz overlap m g = 4/3 E* √R δ^{3/2}
    let m = sphere_mass(r, mat.density);
    let delta = (m * g / (4.0 / 3.0 * e_star(&mat, &mat) * r.sqrt())).powf(2.0 / 3.0);
    let x0 = 0.005;
    w.add_sphere(
        Vec2::new(Rl::from_f64(x0), Rl::from_f64(r - delta)),
        Rl::from_f64(r),
    )
    .unwrap();
    w.grains_mut().vel[0] = Vec2::new(Rl::from_f64(v0), Rl::ZERO);
    w.grains_mut().omega[0] = Rl::from_f64(-v0 / r);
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
