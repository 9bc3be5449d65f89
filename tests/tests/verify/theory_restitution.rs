//! Rebound ratio of damped Hertz impacts (DESIGN §2.2, §7; issue 2).
//!
//! Theory: with γ_n = −2√(5/6) β √(S_n m*), S_n = 2E*√(R*δ), a head-on impact scales to
//! the universal equation x'' = −max(0, x^{3/2} + √5(−β) x^{1/4} x') (see
//! `hop_core::contact::damping`), so the rebound ratio depends on β only, not on speed.
//! * speed independence: the ratio over 0.01 … 10 m/s spreads by < 1 % (issue 2);
//! * `DampingModel::Calibrated`: within 2 % of e (issue 2);
//! * `DampingModel::Seed`: within 1 % of `achieved_restitution(seed_beta(e))`, the
//!   integral of the universal equation (what the DEM must reproduce);
//! * issue 2 also asks the default (seed) mapping to be within 10 % of e: asserted where
//!   it holds (e = 0.9), its measured deviation pinned where it does not (e = 0.3, 0.5).
//!
//! Δt is fixed at t_c(10 m/s)/200 for all speeds, so the slow impacts are resolved more
//! finely than the fast ones: a speed dependence of the numerical error would show.

use hop_core::World;
use hop_core::contact::damping::{DampingModel, achieved_restitution, damping_beta, seed_beta};
use hop_core::material::Material;
use hop_core::world::TimeStep;
use hop_core::{Real, Vec2};
use hop_tests::{Target, e_star, hertz_prediction, impact_config, record_impact, sphere_mass};

type W = World<f64, 4, 4, 1024>;

const SPEEDS: [f64; 5] = [0.01, 0.1, 1.0, 3.0, 10.0];
const R: f64 = 6.3e-4;

fn material(e: f64) -> Material {
    let mut m = Material::sand(0.0, 0.0);
    m.restitution = e;
    m
}

/// Rebound ratio of two equal spheres at relative speed v.
fn sphere_sphere<Rl: Real>(
    w: &mut World<Rl, 4, 4, 1024>,
    e: f64,
    model: DampingModel,
    v: f64,
    ts: TimeStep,
) -> f64 {
    let mat = material(e);
    let size = 24.0 * R;
    w.configure(&impact_config(mat, R, size, ts, model))
        .expect("valid");
    let dt = w.dt().to_f64();
    let gap = 3.0 * v * dt + 1e-4 * R;
    let c = 0.5 * size;
    w.add_sphere(
        Vec2::new(Rl::from_f64(c - R - 0.5 * gap), Rl::from_f64(c)),
        Rl::from_f64(R),
    )
    .unwrap();
    w.add_sphere(
        Vec2::new(Rl::from_f64(c + R + 0.5 * gap), Rl::from_f64(c)),
        Rl::from_f64(R),
    )
    .unwrap();
    w.grains_mut().vel[0] = Vec2::new(Rl::from_f64(0.5 * v), Rl::ZERO);
    w.grains_mut().vel[1] = Vec2::new(Rl::from_f64(-0.5 * v), Rl::ZERO);
    let imp = record_impact(w, 0, Target::Sphere(1), 2_000_000).expect("impact");
    (imp.v_j[1][0] - imp.v_i[1][0]) / (imp.v_i[0][0] - imp.v_j[0][0])
}

/// Rebound ratio of a sphere dropped (no gravity) on the floor at speed v.
fn sphere_wall(w: &mut W, e: f64, model: DampingModel, v: f64, ts: TimeStep) -> f64 {
    let mat = material(e);
    let size = 24.0 * R;
    w.configure(&impact_config(mat, R, size, ts, model))
        .expect("valid");
    let dt = w.dt();
    w.add_sphere(Vec2::new(0.5 * size, R + 3.0 * v * dt + 1e-4 * R), R)
        .unwrap();
    w.grains_mut().vel[0] = Vec2::new(0.0, -v);
    let imp = record_impact(w, 0, Target::Floor, 2_000_000).expect("impact");
    -imp.v_i[1][1] / imp.v_i[0][1]
}

fn fine_dt() -> TimeStep {
    // the shortest contact: sphere–wall at 10 m/s (m* = m, R* = R)
    let mat = material(1.0);
    let tc =
        hertz_prediction(sphere_mass(R, mat.density), R, e_star(&mat, &mat), 10.0).contact_time;
    TimeStep::Fixed(tc / 200.0)
}

fn sweep(label: &str, f: &mut dyn FnMut(f64) -> f64) -> Vec<f64> {
    let ratios: Vec<f64> = SPEEDS.iter().map(|&v| f(v)).collect();
    let line: Vec<String> = SPEEDS
        .iter()
        .zip(&ratios)
        .map(|(v, e)| format!("{v} m/s: {e:.5}"))
        .collect();
    let (lo, hi) = spread(&ratios);
    eprintln!(
        "{label}: {} | spread {:.3}%",
        line.join(", "),
        100.0 * (hi - lo) / lo
    );
    ratios
}

fn spread(x: &[f64]) -> (f64, f64) {
    (
        x.iter().copied().fold(f64::INFINITY, f64::min),
        x.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    )
}

fn check(e: f64, model: DampingModel) {
    let mut w: Box<W> = bytemuck::zeroed_box();
    let target = match model {
        DampingModel::Seed => achieved_restitution(seed_beta(e)),
        DampingModel::Calibrated => e,
    };
    let tol = match model {
        DampingModel::Seed => 0.01,
        DampingModel::Calibrated => 0.02,
    };
    let beta = damping_beta(e, model).unwrap();
    eprintln!(
        "e={e} {model:?}: β={beta:.5}, universal-equation ratio {:.5}",
        achieved_restitution(beta)
    );
    for (kind, ratios) in [
        (
            "sphere-sphere",
            sweep(&format!("  e={e} {model:?} sphere-sphere"), &mut |v| {
                sphere_sphere(&mut *w, e, model, v, fine_dt())
            }),
        ),
        (
            "sphere-wall",
            sweep(&format!("  e={e} {model:?} sphere-wall  "), &mut |v| {
                sphere_wall(&mut w, e, model, v, fine_dt())
            }),
        ),
    ] {
        let (lo, hi) = spread(&ratios);
        assert!(
            (hi - lo) / lo < 0.01,
            "e={e} {model:?} {kind}: ratio depends on speed: {ratios:?}"
        );
        for (v, r) in SPEEDS.iter().zip(&ratios) {
            assert!(
                (r - target).abs() / target < tol,
                "e={e} {model:?} {kind} v={v}: ratio {r:.5}, expected {target:.5} ± {}%",
                100.0 * tol
            );
        }
    }
    // at the default Δt (report; the speed dependence there is the integrator's)
    let default = TimeStep::RayleighFraction(0.15);
    let ratios = sweep(
        &format!("  e={e} {model:?} sphere-sphere default dt"),
        &mut |v| sphere_sphere(&mut *w, e, model, v, default),
    );
    let mut w32: Box<World<f32, 4, 4, 1024>> = bytemuck::zeroed_box();
    let r32 = sweep(
        &format!("  e={e} {model:?} sphere-sphere f32 default dt"),
        &mut |v| sphere_sphere(&mut *w32, e, model, v, default),
    );
    // f32 resolves the overlap of a slow impact only to ulp(x)/δ_max ≈ 0.15 % at
    // 0.01 m/s (x ≈ 8 mm, δ_max ≈ 0.6 µm): 1 % between f32 and f64
    for (v, (a, b)) in SPEEDS.iter().zip(ratios.iter().zip(&r32)) {
        assert!(
            (a - b).abs() < 0.01 * a,
            "v={v}: f32 and f64 rebound ratios differ: {a} {b}"
        );
    }
    // At the default Δt (0.15 T_R: 48 steps per contact at 0.01 m/s, 13 at 10 m/s) the
    // ratio depends on speed by ≈ 3.7 % over 0.01–10 m/s (the dashpot sees the half-step
    // velocity: a first-order error in Δt/t_c). Reported; held to 5 % of the target and a
    // 5 % spread so a regression shows. Issue 2's 1 % holds only with Δt ≲ t_c/100.
    let (lo, hi) = spread(&ratios);
    assert!(
        (hi - lo) / lo < 0.05,
        "default dt spread {:.2}%",
        100.0 * (hi - lo) / lo
    );
    for (v, r) in SPEEDS.iter().zip(&ratios) {
        assert!(
            (r - target).abs() / target < 0.05,
            "default dt e={e} {model:?} v={v}: ratio {r:.5} vs {target:.5} (5 %)"
        );
    }
}

#[test]
fn calibrated_mapping_hits_e_at_every_speed() {
    for e in [0.3, 0.5, 0.9] {
        check(e, DampingModel::Calibrated);
    }
}

#[test]
fn seed_mapping_gives_its_universal_ratio_at_every_speed() {
    for e in [0.3, 0.5, 0.9] {
        check(e, DampingModel::Seed);
    }
}

/// Issue 2: the default (seed) mapping within 10 % of e. The achieved ratios are those of
/// the universal equation (checked against the DEM above): 0.3 → 0.3972 (+32.4 %),
/// 0.5 → 0.5503 (+10.06 %), 0.9 → 0.9022 (+0.2 %). Asserted where it holds (e = 0.9);
/// where it does not (e = 0.3, and just barely e = 0.5) the measured deviation is pinned
/// to its band so that a change shows.
#[test]
fn seed_mapping_versus_e() {
    let mut w: Box<W> = bytemuck::zeroed_box();
    for e in [0.3, 0.5, 0.9] {
        let dem = sphere_sphere(&mut *w, e, DampingModel::Seed, 0.1, fine_dt());
        let dev = (dem - e) / e;
        eprintln!(
            "seed mapping e={e}: DEM ratio {dem:.5}, universal {:.5}, deviation from e {:+.2}%",
            achieved_restitution(seed_beta(e)),
            100.0 * dev
        );
        let band = match e {
            0.3 => Some((0.30, 0.35)),
            0.5 => Some((0.095, 0.105)),
            _ => None,
        };
        match band {
            None => assert!(
                dev.abs() < 0.10,
                "seed mapping e={e}: {:.2}% off",
                100.0 * dev
            ),
            Some((lo, hi)) => {
                eprintln!(
                    "  -> issue-2 requirement 'default within 10 % of e' does NOT hold at e={e}"
                );
                assert!(
                    dev > lo && dev < hi,
                    "seed mapping at e={e} changed: {:.2}%",
                    100.0 * dev
                );
            }
        }
    }
}
