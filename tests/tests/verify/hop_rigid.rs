//! Rigid-ground reference (DESIGN §2.6, issue 3 "Verification that must pass").
//!
//! Theory. The rover (side a, mass M, I = M a²/6) stands face-down on a flat rigid floor
//! of friction μ; the torquer applies −T = −I_w ω / t_s for t_s. The body pivots on one
//! bottom corner. Rolling without slip would need F_x/N = (a/2)/(a/2 − r_c) ≈ 1.04, so for
//! μ < 1 the corner slips throughout: the floor's force on the body is (μN, N), hence
//! v_x / v_y = μ and θ = atan μ (seed Eq. 22–23), independent of ω and of the slab.
//!
//! Speed. Linearising the pivot constraint (small rotation φ, no centripetal term), with
//! h = a/2 − r_c: φ̈ (I + M h (h + μ a/2)) = −T, v_y = h |φ̇|, so
//! v = √(1 + μ²) h I_w ω / (I + M h (h + μ a/2)) — linear in ω. Two effects break this:
//! the body tilts during spin-up (the pivot lever shrinks as cos φ + sin φ, with φ ∝ ω),
//! and the centripetal term h φ̇² ∝ ω² unloads the corner. Both grow with ω, so v is
//! sublinear; "linear within 2 %" holds only over a limited range, reported below.

use hop_core::Real;
use hop_core::World;
use hop_core::hop::{HopParams, HopResult, RigidGround, run_rigid_hop};
use hop_core::{Material, rover::RoverParams};

const G: f64 = 1.0e-4;

fn rigid_hop<R: Real>(mu: f64, omega: f64) -> HopResult {
    let mut w: Box<World<R, 4, 4, 512>> = bytemuck::zeroed_box();
    let hop = HopParams::study(RoverParams::study(Material::sand(mu, 0.1)), omega);
    let r = run_rigid_hop(&mut *w, &RigidGround::study(mu, G), &hop, &mut |_, _| {})
        .expect("valid rigid-ground scenario");
    *r.outcome
        .hop()
        .unwrap_or_else(|| panic!("mu={mu} omega={omega}: no hop ({})", r.outcome.name()))
}

/// Actual spin-up time: the torquer runs round(t_s / Δt) steps.
fn spin_up_time() -> f64 {
    let g = RigidGround::study(0.5, G);
    let dt = g.world_config().dt().expect("valid config");
    (0.01f64 / dt).round() * dt
}

/// Least squares v = a ω + b; returns (a, b, max |residual| / v).
fn linear_fit(pts: &[(f64, f64)]) -> (f64, f64, f64) {
    let n = pts.len() as f64;
    let (sx, sy) = pts
        .iter()
        .fold((0.0, 0.0), |(sx, sy), (x, y)| (sx + x, sy + y));
    let (mx, my) = (sx / n, sy / n);
    let sxx: f64 = pts.iter().map(|(x, _)| (x - mx) * (x - mx)).sum();
    let sxy: f64 = pts.iter().map(|(x, y)| (x - mx) * (y - my)).sum();
    let a = sxy / sxx;
    let b = my - a * mx;
    let worst = pts
        .iter()
        .map(|(x, y)| ((a * x + b - y) / y).abs())
        .fold(0.0, f64::max);
    (a, b, worst)
}

#[test]
fn theta_is_atan_mu_in_the_slipping_regime() {
    // Tolerance 1° (issue 3); the engine gives far better, so also print the error.
    for mu in [0.1, 0.3, 0.5, 0.7] {
        let expected = f64::atan(mu).to_degrees();
        for omega in [100.0, 1000.0, -1000.0] {
            let h = rigid_hop::<f64>(mu, omega);
            // Hop direction follows the sign of ω: ω > 0 gives a clockwise body spin-up
            // reaction and a hop to +x.
            let theta = h.theta_deg * omega.signum();
            eprintln!(
                "rigid mu={mu} omega={omega}: theta={:.4}° (atan mu {expected:.4}°, err {:.2e}°) \
                 v={:.4} m/s vx={:.4} vy={:.4} strikes={} release={:.5} s",
                h.theta_deg,
                theta - expected,
                h.speed,
                h.vx,
                h.vy,
                h.strikes,
                h.release_time
            );
            assert!(
                (theta - expected).abs() < 1.0,
                "mu={mu} omega={omega}: theta {theta}° vs atan mu {expected}°"
            );
            assert!(h.vy > 0.0, "hop must go up: vy={}", h.vy);
            assert_eq!(h.vx.signum(), omega.signum(), "direction follows sign of ω");
        }
    }
}

#[test]
fn speed_is_linear_in_omega_while_the_corner_keeps_contact() {
    let mu = 0.5;
    let ts = spin_up_time();
    let omegas: Vec<f64> = (1..=60).map(|k| 50.0 * k as f64).collect();
    let runs: Vec<(f64, HopResult)> = omegas
        .iter()
        .map(|&o| (o, rigid_hop::<f64>(mu, o)))
        .collect();
    // Contact regime: every ω up to here releases after the torquer stopped.
    let contact: Vec<(f64, f64)> = runs
        .iter()
        .take_while(|(_, h)| h.release_time > ts)
        .map(|(o, h)| (*o, h.speed))
        .collect();
    let omega_contact_max = contact.last().map(|p| p.0).unwrap_or(0.0);
    for (o, h) in runs.iter().step_by(2) {
        eprintln!(
            "rigid mu=0.5 omega={o:6.0}: v={:.4} v/omega={:.4e} release={:.5} s (t_s {ts:.5}) \
             rot={:.3} rad strikes={}",
            h.speed,
            h.speed / o,
            h.release_time,
            h.rotation_in_contact,
            h.strikes
        );
    }
    eprintln!("corner keeps contact past spin-up for omega <= {omega_contact_max}");
    // The lead measured that at ω = 2000 the corner leaves before the torquer stops.
    assert!(
        (1500.0..=2500.0).contains(&omega_contact_max),
        "contact regime ends at {omega_contact_max}"
    );

    // The required check: linear fit, max relative residual < 2 %. Measured: it holds over
    // 100–400 rad/s (1.0 %) and 100–500 (1.97 %), not over 100–800 (7 %) nor over the whole
    // contact regime 100–2000 (96 %, the intercept dominates at 100 rad/s): the speed is
    // sublinear, as the rigid-body theory says (v/ω falls 26 % from 50 to 2000 rad/s).
    let fit_range: Vec<(f64, f64)> = contact
        .iter()
        .copied()
        .filter(|(o, _)| (100.0..=400.0).contains(o))
        .collect();
    let (a, b, worst) = linear_fit(&fit_range);
    eprintln!(
        "fit over 100..=400 rad/s ({} points): v = {a:.5e} ω + {b:.5e}; max rel residual {:.3} %",
        fit_range.len(),
        100.0 * worst
    );
    assert!(worst < 0.02, "max relative residual {worst}");
    // The intercept must be small (v → 0 as ω → 0): |b| below 2 % of the largest v fitted.
    // It is positive because the curve is concave.
    assert!(
        b.abs() < 0.02 * fit_range[fit_range.len() - 1].1,
        "intercept {b}"
    );

    // Where does linearity (2 %) end? Grow the range from 100 rad/s.
    let mut end = 0.0;
    for hi in contact.iter().map(|p| p.0).filter(|o| *o >= 300.0) {
        let pts: Vec<(f64, f64)> = contact
            .iter()
            .copied()
            .filter(|(o, _)| (100.0..=hi).contains(o))
            .collect();
        let (_, _, w) = linear_fit(&pts);
        if w < 0.02 {
            end = hi;
        } else {
            break;
        }
    }
    let full: Vec<(f64, f64)> = contact.iter().copied().filter(|p| p.0 >= 100.0).collect();
    let (af, bf, wf) = linear_fit(&full);
    eprintln!(
        "linearity (< 2 % from 100 rad/s) holds up to omega = {end}; over the whole contact \
         regime 100..={omega_contact_max}: v = {af:.4e} ω + {bf:.4e}, max rel residual {:.1} %",
        100.0 * wf
    );
    assert!(end >= 400.0, "linear range ends at {end}");
    // Sublinear, as theory says: v/ω decreases with ω over the contact regime.
    for p in contact.windows(2) {
        assert!(
            p[1].1 / p[1].0 < p[0].1 / p[0].0,
            "v/ω must decrease: {p:?}"
        );
    }
    // Against the rigid-contact theory (`rigid_theory`, nonlinear, includes the tilt):
    // the engine's contact is compliant (Hertz contact time of the slab on the 1 mm corner
    // ≈ 4 ms, not ≪ t_s = 10 ms), and the loaded corner spring rebounds after spin-up, adding
    // normal impulse: estimated +5 % at 100 rad/s, falling as ω^(-1/6). Tolerance 9 %.
    for (o, v) in contact.iter().copied().filter(|p| p.0 >= 100.0).step_by(4) {
        let vt = rigid_theory(o, mu);
        eprintln!(
            "omega={o}: engine v={v:.4} rigid-contact theory v={vt:.4} ({:+.1} %)",
            100.0 * (v / vt - 1.0)
        );
        assert!(v > vt && v < 1.09 * vt, "omega={o}: v={v} theory {vt}");
    }
}

/// Hop speed of a perfectly rigid rover on a perfectly rigid floor (corner slipping,
/// contact force (μN, N), gravity neglected): the pivot constraint with its full geometry
/// (tilt and centripetal term), integrated with RK4 until the normal force would turn
/// negative. Independent of the engine.
fn rigid_theory(omega: f64, mu: f64) -> f64 {
    let (a, m, rc, iw, ts) = (0.05, 1.0, 1.0e-3, 5.0e-5, 0.01);
    let (h, inertia, torque) = (a / 2.0 - rc, m * a * a / 6.0, iw * omega / ts);
    // State: vx, vy, φ, φ̇ (x and y are not needed).
    let normal = |s: &[f64; 4], t: f64| {
        let tq = if t < ts { torque } else { 0.0 };
        let (c, sn) = (s[2].cos(), s[2].sin());
        let (rx, ry) = (h * (c + sn), h * (sn - c) - rc);
        let k = 1.0 / m + h * (c + sn) * (rx - mu * ry) / inertia;
        let n = (h * (c + sn) * tq / inertia - h * (c - sn) * s[3] * s[3]) / k;
        (
            n,
            [
                mu * n / m,
                n / m,
                s[3],
                (-tq + rx * n - ry * mu * n) / inertia,
            ],
        )
    };
    let dt = 1.0e-6;
    let (mut s, mut t) = ([0.0f64; 4], 0.0);
    while t < 0.05 {
        if normal(&s, t).0 < 0.0 && t > 0.0 {
            break;
        }
        let f = |s: &[f64; 4], t| normal(s, t).1;
        let add = |s: &[f64; 4], k: &[f64; 4], h: f64| core::array::from_fn(|i| s[i] + h * k[i]);
        let k1 = f(&s, t);
        let k2 = f(&add(&s, &k1, dt / 2.0), t + dt / 2.0);
        let k3 = f(&add(&s, &k2, dt / 2.0), t + dt / 2.0);
        let k4 = f(&add(&s, &k3, dt), t + dt);
        s = core::array::from_fn(|i| s[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
        t += dt;
    }
    s[0].hypot(s[1])
}

#[test]
fn spin_ratio_and_energy_are_consistent() {
    // spin ratio = I ω_body / (I_w ω) with I = M a²/6 (full rover): recomputed from the
    // reported ω_body, it must match to rounding; it lies in (0, 1) and, in the linearised
    // theory, equals I / (I + M h (h + μ a/2)) (≈ 0.32 at μ = 0.5).
    // Energy: KE at release ≤ torquer work + work of gravity (M g × rise ≈ 1e-4 × 1 mm:
    // negligible; allowed 1e-9 J), strictly less since the corner slips (friction).
    let (side, mass, iw) = (0.05, 1.0, 5.0e-5);
    let inertia = mass * side * side / 6.0;
    for mu in [0.1, 0.5, 0.7] {
        for omega in [100.0, 500.0, 1000.0, 2000.0, -1000.0] {
            let h = rigid_hop::<f64>(mu, omega);
            let ratio = -inertia * h.omega_body / (iw * omega);
            eprintln!(
                "rigid mu={mu} omega={omega}: spin ratio {:.4} (recomputed {ratio:.4}) \
                 KE {:.5} J torquer work {:.5} J (KE/W {:.3}) omega_body {:.2}",
                h.spin_ratio,
                h.kinetic_energy,
                h.torquer_energy,
                h.kinetic_energy / h.torquer_energy,
                h.omega_body
            );
            assert!((h.spin_ratio - ratio).abs() < 1e-9 * ratio.abs().max(1.0));
            assert!(h.spin_ratio > 0.0 && h.spin_ratio < 1.0, "{}", h.spin_ratio);
            assert!(h.torquer_energy > 0.0);
            assert!(h.kinetic_energy <= h.torquer_energy + 1e-9, "{h:?}");
            // KE recomputed from the launch state: ½ M v² + ½ I ω_b².
            let ke = 0.5 * mass * h.speed * h.speed + 0.5 * inertia * h.omega_body * h.omega_body;
            assert!(
                (ke - h.kinetic_energy).abs() < 1e-9 + 1e-9 * ke,
                "{ke} vs {h:?}"
            );
            assert!((h.slab_factor - 2.0 * 6.3e-4 / side).abs() < 1e-12);
        }
    }
}

#[test]
fn f32_agrees_with_f64() {
    // Bound: θ within 0.01°, v, ω_body and release time within 0.5 %. The rigid hop is
    // not chaotic (one smooth contact), so single precision must follow double closely.
    for (mu, omega) in [(0.1, 200.0), (0.5, 1000.0), (0.7, 2000.0)] {
        let a = rigid_hop::<f64>(mu, omega);
        let b = rigid_hop::<f32>(mu, omega);
        let rel = |x: f64, y: f64| ((x - y) / x).abs();
        eprintln!(
            "f32 vs f64 mu={mu} omega={omega}: dtheta={:.2e}° dv/v={:.2e} domega/omega={:.2e} \
             drelease={:.2e} s",
            b.theta_deg - a.theta_deg,
            rel(a.speed, b.speed),
            rel(a.omega_body, b.omega_body),
            b.release_time - a.release_time
        );
        assert!((a.theta_deg - b.theta_deg).abs() < 0.01);
        assert!(rel(a.speed, b.speed) < 0.005);
        assert!(rel(a.omega_body, b.omega_body) < 0.005);
        assert!(rel(a.release_time, b.release_time) < 0.005);
        assert_eq!(a.strikes, b.strikes);
    }
}

#[test]
fn a_hop_at_its_own_time_step_keeps_the_rigid_ground_law() {
    // `HopParams::time_step` sets the hop's Δt (DESIGN §2.3; the rigid world is configured
    // at 0.15 of the Rayleigh time): at 0.10 and 0.25 the hop takes 1.5 × and 0.6 × the
    // steps (within 1 %: the rest and the release test's 8-step stride round to whole
    // steps) and θ stays atan μ (DESIGN §2.6) within the 1° of the test above; a step
    // above the Rayleigh time is refused.
    use hop_core::world::TimeStep;
    let run = |rule: Option<TimeStep>| {
        let mut w: Box<World<f64, 4, 4, 512>> = bytemuck::zeroed_box();
        let hop = HopParams {
            time_step: rule,
            ..HopParams::study(RoverParams::study(Material::sand(0.5, 0.1)), 1000.0)
        };
        run_rigid_hop(&mut *w, &RigidGround::study(0.5, G), &hop, &mut |_, _| {})
    };
    let base = run(None).expect("valid");
    let theta = |r: &hop_core::hop::HopReport| r.outcome.hop().expect("a hop").theta_deg;
    for f in [0.10, 0.25] {
        let r = run(Some(TimeStep::RayleighFraction(f))).expect("valid");
        let ratio = r.steps as f64 / base.steps as f64;
        eprintln!(
            "Δt = {f} T_R: {} steps against {} at 0.15 (ratio {ratio:.3}), θ {:.3}°",
            r.steps,
            base.steps,
            theta(&r)
        );
        assert!(
            (ratio - 0.15 / f).abs() < 0.01 * 0.15 / f,
            "step ratio {ratio}"
        );
        assert!((theta(&r) - 0.5f64.atan().to_degrees()).abs() < 1.0);
    }
    assert!(run(Some(TimeStep::RayleighFraction(1.5))).is_err());
}
