//! A settled bed (DESIGN §2.4, issue 2).
//!
//! Checks (issue 2): the 2-D area fraction (sphere cross-sections over bed area, in the
//! bulk window of `bed_stats`) lies in 0.76–0.86 and does not rise with μ; the largest
//! overlap is < 1 % of the mean radius; the kinetic energy per sphere is below the settle
//! threshold (and stays small after the switch to scenario gravity).
//! Source of the range: random packings of polydisperse discs lie between random loose
//! (≈0.77–0.80 with high friction) and random close (≈0.82–0.84) 2-D packing; a one-sphere-
//! thick slab's cross-sections are discs. "Not rising with μ": friction stabilises looser
//! packings, so φ(μ=0.9) ≤ φ(μ=0.5) ≤ φ(μ=0.1), each step allowing +0.003 for sampling noise
//! of one seed, and φ(0.9) < φ(0.1) strictly.

use hop_core::World;
use hop_core::bed::{BedParams, build_bed};

type W = World<f64, 1024, 8, 4096>;

fn bed(mu: f64) -> hop_core::bed::BedReport {
    let mut p = BedParams::new(500, 0.035, mu, 0.1, 42);
    p.headroom = 0.01;
    let mut w: Box<W> = bytemuck::zeroed_box();
    let t = std::time::Instant::now();
    let rep = build_bed(&mut *w, &p).expect("bed settles");
    eprintln!(
        "μ={mu}: settle {} + relax {} steps ({:.3} s simulated) in {:.2} s wall; φ={:.4}, max overlap/r={:.5}, \
         settle KE/sphere={:.3e} J (threshold {:.3e}), final KE/sphere={:.3e} J, surface {:.4} m, {} spheres",
        rep.settle_steps,
        rep.relax_steps,
        (rep.settle_steps + rep.relax_steps) as f64 * w.dt(),
        t.elapsed().as_secs_f64(),
        rep.stats.area_fraction,
        rep.stats.max_overlap_ratio,
        rep.settle_energy,
        rep.energy_threshold,
        rep.stats.energy_per_sphere,
        rep.stats.surface,
        rep.stats.spheres
    );
    assert_eq!(rep.stats.spheres, 500, "no sphere lost");
    rep
}

#[test]
fn settled_beds_across_friction() {
    let reps: Vec<_> = [0.1, 0.5, 0.9].iter().map(|&mu| (mu, bed(mu))).collect();
    for (mu, r) in &reps {
        let s = &r.stats;
        assert!(
            (0.76..=0.86).contains(&s.area_fraction),
            "μ={mu}: area fraction {}",
            s.area_fraction
        );
        assert!(
            s.max_overlap_ratio < 0.01,
            "μ={mu}: max overlap {} r",
            s.max_overlap_ratio
        );
        assert!(r.settle_energy < r.energy_threshold, "μ={mu}: not settled");
    }
    for pair in reps.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        assert!(
            b.1.stats.area_fraction <= a.1.stats.area_fraction + 0.003,
            "area fraction rises from μ={} ({}) to μ={} ({})",
            a.0,
            a.1.stats.area_fraction,
            b.0,
            b.1.stats.area_fraction
        );
    }
    assert!(reps[2].1.stats.area_fraction < reps[0].1.stats.area_fraction);
}

/// After the switch from the preparation gravity (9.81 m/s²) to the scenario gravity
/// (10⁻⁴ m/s²) and the relaxation, the bed should still be at rest: kinetic energy per
/// sphere below the same settle threshold (issue 2: "kinetic energy below the threshold").
/// A one-step switch would release the elastic energy stored under 9.81 m/s² and leave the
/// bed moving at ≈ 1 cm/s per sphere, ~100× the threshold; the preparation ramps gravity
/// down geometrically and relaxes for 8 s per metre of lattice depth
/// (`BedParams::default_relax_time`, docs/NOTES.md "Bed preparation").
#[test]
fn bed_is_at_rest_after_switch_to_scenario_gravity() {
    let mut p = BedParams::new(500, 0.035, 0.5, 0.1, 42);
    p.headroom = 0.01;
    let mut w: Box<W> = bytemuck::zeroed_box();
    let rep = build_bed(&mut *w, &p).expect("bed settles");
    let m = 4.0 / 3.0 * std::f64::consts::PI * 6.3e-4f64.powi(3) * 2650.0;
    let ke = |w: &W| w.grains().kinetic_energy() / w.grains().active_count().max(1) as f64;
    eprintln!(
        "after settle: {:.3e} J/sphere (threshold {:.3e}); after relax ({} steps): {:.3e} J/sphere, rms speed {:.3e} m/s",
        rep.settle_energy,
        rep.energy_threshold,
        rep.relax_steps,
        ke(&w),
        (2.0 * ke(&w) / m).sqrt()
    );
    let dt = w.dt();
    for k in 1..=4 {
        for _ in 0..(0.005 / dt) as u64 {
            w.step().unwrap();
        }
        let st = hop_core::bed::bed_stats(&*w, 6.3e-4);
        eprintln!(
            "  +{:.3} s more at g=1e-4: {:.3e} J/sphere, surface {:.5} m, φ={:.4}, ejected {}",
            0.005 * k as f64,
            ke(&w),
            st.surface,
            st.area_fraction,
            w.ejected()
        );
    }
    assert!(
        rep.stats.energy_per_sphere < rep.energy_threshold,
        "KE after relaxing {:.3e} J/sphere ≥ threshold {:.3e}",
        rep.stats.energy_per_sphere,
        rep.energy_threshold
    );
}
