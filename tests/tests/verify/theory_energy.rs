//! Energy conservation with e = 1, μ = 0, μ_r = 0 (DESIGN §7, issue 2).
//!
//! Theory: without damping, friction or rolling resistance the contact forces are
//! conservative (Hertz potential U = 8/15 E* √R* δ^{5/2}), so kinetic + gravitational +
//! elastic energy is constant; velocity Verlet keeps it bounded (no secular drift) up to
//! O(Δt²) fluctuations during contacts.
//! Tolerance: |E(t) − E(0)| / E(0) < 0.1 % over 10⁵ steps (issue 2), E from `energy()`.
//! Also reported (and held to 1 %): the same drift over the initial kinetic energy, which
//! does not depend on where the potential's zero is.

use hop_core::World;
use hop_core::contact::damping::DampingModel;
use hop_core::material::Material;
use hop_core::world::{TimeStep, WorldConfig};
use hop_core::{Real, Vec2};
use hop_tests::SplitMix;

fn run<Rl: Real>(gravity: f64, steps: u64) -> (f64, f64, u64) {
    let r = 6.3e-4;
    let mut mat = Material::sand(0.0, 0.0);
    mat.restitution = 1.0;
    let width = 0.02;
    let cfg = WorldConfig {
        sand: mat,
        wall: mat,
        damping: DampingModel::Seed,
        width,
        height: 0.1,
        gravity,
        min_radius: 0.9 * r,
        max_radius: 1.1 * r,
        time_step: TimeStep::RayleighFraction(0.15),
        max_speed: 10.0,
        coarse_grain: 1.0,
    };
    let mut w: Box<World<Rl, 128, 8, 2048>> = bytemuck::zeroed_box();
    w.configure(&cfg).unwrap();
    let mut rng = SplitMix::new(7);
    let pitch = width / 10.0;
    for k in 0..100 {
        let (row, col) = (k / 10, k % 10);
        let x = (col as f64 + 0.5) * pitch;
        let y = (row as f64 + 0.5) * pitch + 0.002;
        let i = w
            .add_sphere(
                Vec2::new(Rl::from_f64(x), Rl::from_f64(y)),
                Rl::from_f64(r * rng.range(0.9, 1.1)),
            )
            .unwrap() as usize;
        w.grains_mut().vel[i] = Vec2::new(
            Rl::from_f64(rng.range(-0.2, 0.2)),
            Rl::from_f64(rng.range(-0.2, 0.2)),
        );
    }
    // one step to fill the forces (and the elastic energy) consistently
    w.step().unwrap();
    let e0 = w.energy();
    let total0 = e0.total().to_f64();
    let kin0 = e0.kinetic.to_f64();
    let mut worst = 0.0f64;
    let mut contacts = 0u64;
    for s in 0..steps {
        let rep = w.step().unwrap();
        contacts += rep.contacts as u64;
        if s % 50 == 0 {
            let e = w.energy().total().to_f64();
            worst = worst.max((e - total0).abs());
        }
    }
    assert_eq!(w.ejected(), 0, "no sphere may leave the box");
    eprintln!(
        "{} g={gravity}: E0={total0:.6e} J (kinetic {kin0:.6e}), max |ΔE|={worst:.3e} J = {:.4}% of E0 = {:.4}% of KE0; mean live contacts {:.1}",
        Rl::NAME,
        100.0 * worst / total0,
        100.0 * worst / kin0,
        contacts as f64 / steps as f64
    );
    (worst / total0, worst / kin0, contacts)
}

#[test]
fn elastic_frictionless_box_conserves_energy_f64() {
    let (rel_total, rel_kin, contacts) = run::<f64>(9.81, 100_000);
    assert!(contacts > 100_000, "too few collisions to test anything");
    assert!(rel_total < 1e-3, "drift {:.4}% of total", 100.0 * rel_total);
    assert!(rel_kin < 1e-2, "drift {:.4}% of kinetic", 100.0 * rel_kin);
}

#[test]
fn elastic_frictionless_box_conserves_energy_f32() {
    let (rel_total, _, _) = run::<f32>(9.81, 100_000);
    assert!(
        rel_total < 1e-3,
        "f32 drift {:.4}% of total",
        100.0 * rel_total
    );
}
