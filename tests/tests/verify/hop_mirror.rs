//! Mirror symmetry of the hop (issue 3): with a mirrored bed, reversing ω mirrors the
//! result — v_x → −v_x, v_y equal — within 2° in θ and 3 % in v.
//!
//! The mirror x → W − x must carry the whole state, not only positions: v_x → −v_x,
//! ω → −ω, the last forces f_x → −f_x and torques → −torque (velocity
//! Verlet's first half-kick uses them), the left and right walls swap, and every contact
//! history changes sign: the tangential spring ξ is a scalar along t = ẑ × n, and under
//! the mirror M, t' = ẑ × (M n) = −M t, so ξ' = −ξ; the rolling moment is a z-moment, so
//! M_r' = −M_r. `World::mirror_x` does exactly this; the test checks that the mirrored bed
//! stays the mirror image of the original while both are stepped.
//!
//! Exactness: the engine visits pairs in grid order (cells in row order, x increasing), so
//! the sum of forces on a sphere is added in a different order in the mirrored world and
//! the two runs differ from the first step at the level of rounding; a DEM hop amplifies
//! that (DESIGN §2.5: ≈1° in θ and a few % in v), hence the tolerances.

use hop_core::bed::{BedParams, build_bed, load, save};
use hop_core::hop::{HopParams, HopResult, run_hop};
use hop_core::rover::RoverParams;
use hop_core::{Material, World};

type W = World<f64, 2048, 8, 16384>;

fn max_mirror_error(a: &W, b: &W) -> f64 {
    let wd = a.width();
    let (ga, gb) = (&a.grains(), &b.grains());
    assert_eq!(ga.len(), gb.len());
    let mut e = 0.0f64;
    for i in 0..ga.len() {
        if !ga.active[i] {
            continue;
        }
        e = e
            .max((ga.pos[i].x - (wd - gb.pos[i].x)).abs())
            .max((ga.pos[i].y - gb.pos[i].y).abs());
    }
    e
}

fn hop(w: &mut W, omega: f64, mean_radius: f64) -> HopResult {
    let h = HopParams::study(RoverParams::study(Material::sand(0.5, 0.1)), omega);
    let r = run_hop(w, &h, mean_radius, &mut |_, _| {}).expect("valid hop");
    eprintln!("omega={omega}: {:?}", r);
    *r.outcome
        .hop()
        .unwrap_or_else(|| panic!("omega={omega}: no hop ({})", r.outcome.name()))
}

#[test]
fn reversing_omega_on_a_mirrored_bed_mirrors_the_hop() {
    let t0 = std::time::Instant::now();
    let mut p = BedParams::new(1400, 0.14, 0.5, 0.1, 2);
    p.headroom = 0.06;
    let mut bed: Box<W> = bytemuck::zeroed_box();
    build_bed(&mut *bed, &p).expect("bed settles");
    let config = p.world_config().expect("config");
    eprintln!("bed settled in {:?}", t0.elapsed());

    // 1. Saving and loading the bed is exact (the mirror below works on the world itself).
    let mut buf = vec![0u8; 8 << 20];
    let n = save(&*bed, &config, &mut buf).expect("save");
    let mut same: Box<W> = bytemuck::zeroed_box();
    load(&mut *same, &buf[..n]).expect("load");
    assert_eq!(same.digest(), bed.digest(), "save/load is not exact");

    // 2. The mirror is a mirror: the mirrored bed, stepped, stays the mirror image of the
    // original to rounding (1e-12 m ≈ 1e-9 radii). A wrong sign on a history would
    // let contacts slip differently and show here.
    let mut a = bed.clone();
    let mut b = bed.clone();
    b.mirror_x().expect("no rover yet");
    assert!(max_mirror_error(&a, &b) < 1e-15);
    for _ in 0..2000 {
        a.step().expect("step");
        b.step().expect("step");
    }
    let e = max_mirror_error(&a, &b);
    eprintln!("after 2000 steps of the bed alone: max mirror error {e:.2e} m");
    assert!(e < 1e-12, "mirrored bed drifts from the mirror image: {e}");

    // 3. The hop: +ω on the bed, −ω on its mirror.
    let mut a = bed.clone();
    let mut b = bed.clone();
    b.mirror_x().expect("no rover yet");
    let ha = hop(&mut a, 1000.0, p.mean_radius);
    let hb = hop(&mut b, -1000.0, p.mean_radius);
    let dtheta = ha.theta_deg + hb.theta_deg;
    let dv = (ha.speed - hb.speed) / ha.speed;
    eprintln!(
        "mirror: theta {:.3}° / {:.3}° (sum {dtheta:.3}°), v {:.4} / {:.4} m/s ({:+.2} %), \
         vx {:.4} / {:.4}, vy {:.4} / {:.4}, strikes {} / {}, release {:.4} / {:.4} s, \
         total {:?}",
        ha.theta_deg,
        hb.theta_deg,
        ha.speed,
        hb.speed,
        100.0 * dv,
        ha.vx,
        hb.vx,
        ha.vy,
        hb.vy,
        ha.strikes,
        hb.strikes,
        ha.release_time,
        hb.release_time,
        t0.elapsed()
    );
    assert!(ha.vx * hb.vx < 0.0, "v_x must change sign");
    assert!(dtheta.abs() < 2.0, "θ not mirrored: {dtheta}°");
    assert!(dv.abs() < 0.03, "v differs by {dv}");
    assert!((ha.vy - hb.vy).abs() < 0.03 * ha.speed, "v_y differs");
    assert!((ha.omega_body + hb.omega_body).abs() < 0.03 * ha.omega_body.abs());
}
