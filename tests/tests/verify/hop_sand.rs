//! The hop on sand, small test bed (issue 3): μ = 0.5, ω = 1000 rad/s on a 1400-sphere,
//! 0.14 m wide bed (the rover needs ≈ 2 × (a/√2 + r_c) + drift of room so that its swept
//! circle can clear the side walls; a 0.08 m box does not release before the rover hits a
//! wall). The outcome is a hop; every number is finite; energy: KE at release ≤ torquer
//! work + work of gravity (M g × rise ≈ 1e-4 × 0.05 J: negligible, allowed 1e-6 J) — the
//! sand only dissipates; 0 < sinkage < side; the spin ratio in (0, 1]. The lead measured
//! θ = 36.7°, v = 0.166 m/s, spin ratio 0.92 on a 2000-sphere, 0.12 m bed.

use hop_core::bed::{BedParams, build_bed};
use hop_core::hop::{HopParams, run_hop};
use hop_core::rover::RoverParams;
use hop_core::{Material, World};

type W = World<f64, 2048, 8, 16384>;

#[test]
fn the_rover_hops_on_a_small_bed() {
    let t0 = std::time::Instant::now();
    let mut p = BedParams::new(1400, 0.14, 0.5, 0.1, 1);
    p.headroom = 0.06;
    let mut w: Box<W> = bytemuck::zeroed_box();
    let bed = build_bed(&mut *w, &p).expect("bed settles");
    eprintln!("bed: {:?} in {:?}", bed.stats, t0.elapsed());
    let hop = HopParams::study(RoverParams::study(Material::sand(0.5, 0.1)), 1000.0);
    let t1 = std::time::Instant::now();
    let mut max_sink = 0.0f64;
    let r = run_hop(&mut *w, &hop, p.mean_radius, &mut |s, _| {
        max_sink = max_sink.max(s.sinkage)
    })
    .expect("valid hop");
    eprintln!("report {:?} in {:?}", r, t1.elapsed());
    let h = *r
        .outcome
        .hop()
        .unwrap_or_else(|| panic!("no hop: {}", r.outcome.name()));
    eprintln!(
        "sand mu=0.5 omega=1000: theta={:.2}° v={:.4} m/s (vx {:.4}, vy {:.4}) omega_body={:.1} \
         spin ratio {:.3} strikes {} release {:.4} s sinkage {:.2} mm KE {:.3} J work {:.3} J",
        h.theta_deg,
        h.speed,
        h.vx,
        h.vy,
        h.omega_body,
        h.spin_ratio,
        h.strikes,
        h.release_time,
        1e3 * h.sinkage,
        h.kinetic_energy,
        h.torquer_energy
    );
    for (name, x) in [
        ("vx", h.vx),
        ("vy", h.vy),
        ("speed", h.speed),
        ("theta", h.theta_deg),
        ("omega_body", h.omega_body),
        ("spin_ratio", h.spin_ratio),
        ("rotation", h.rotation_in_contact),
        ("release", h.release_time),
        ("sinkage", h.sinkage),
        ("impulse", h.contact_impulse),
        ("work", h.torquer_energy),
        ("ke", h.kinetic_energy),
        ("slab", h.slab_factor),
    ] {
        assert!(x.is_finite(), "{name} = {x}");
    }
    assert!(h.vy > 0.0, "it goes up");
    assert!(h.vx > 0.0, "ω > 0 hops to +x, as on rigid ground");
    assert!(h.theta_deg > 0.0 && h.theta_deg < 90.0);
    assert!((h.speed - h.vx.hypot(h.vy)).abs() < 1e-12);
    assert!((h.theta_deg - h.vx.atan2(h.vy).to_degrees()).abs() < 1e-9);
    // Energy.
    assert!(h.torquer_energy > 0.0);
    assert!(
        h.kinetic_energy <= h.torquer_energy + 1e-6,
        "KE {} > work {}",
        h.kinetic_energy,
        h.torquer_energy
    );
    // Torquer work on a free body spinning up with no contact: ½ I_w²ω²/I ≈ 3.0 J (full
    // rover). Contact can only reduce the body's spin-up, so the work is at most that.
    let free = 0.5 * (5e-5f64 * 1000.0).powi(2) / (1.0 * 0.05 * 0.05 / 6.0);
    assert!(
        h.torquer_energy <= free * 1.001,
        "work {} > free {free}",
        h.torquer_energy
    );
    // Sinkage.
    assert!(h.sinkage > 0.0 && h.sinkage < 0.05, "sinkage {}", h.sinkage);
    assert!(
        (h.sinkage - max_sink).abs() < 1e-12,
        "peak sinkage = max over samples"
    );
    // Spin ratio: on sand the rover mostly spins (DESIGN §2.5 item 5).
    assert!(
        h.spin_ratio > 0.0 && h.spin_ratio <= 1.0,
        "{}",
        h.spin_ratio
    );
    assert!(h.strikes >= 1);
    assert!(h.release_time > 0.0 && h.release_time < hop.max_time);
    assert_eq!(h.slab_factor, 2.0 * p.mean_radius / 0.05);
    eprintln!("total {:?}", t0.elapsed());
}

/// A box too narrow for the hop: on 300 coarse spheres (2 × the study's radius) in a
/// 0.08 m box the rover strikes a side wall before release. The outcome is `side_wall`
/// (`NoHop::SideWall`, reason `NoHopReason::SideWall`), not a hop and not a failed step.
#[test]
fn a_box_too_narrow_gives_side_wall() {
    use hop_core::hop::{NoHop, NoHopReason};
    let p = BedParams::new(300, 0.08, 0.5, 0.2, 0).with_coarse_grain(2.0);
    let mut w: Box<W> = bytemuck::zeroed_box();
    build_bed(&mut *w, &p).expect("bed settles");
    let hop = HopParams::study(RoverParams::study(Material::sand(0.5, 0.2)), 1000.0);
    let r = run_hop(&mut *w, &hop, p.mean_radius, &mut |_, _| {}).expect("valid hop");
    let hop_core::hop::HopOutcome::NoHop(n) = r.outcome else {
        panic!("released in a 0.08 m box: {r:?}")
    };
    assert_eq!(
        (n, n.reason(), n.name()),
        (NoHop::SideWall, NoHopReason::SideWall, "side_wall")
    );
}
