//! Mirror symmetry of the hop (issue 3): with a mirrored bed, reversing ω mirrors the
//! result — v_x → −v_x, v_y equal — within 2° in θ and 3 % in v.
//!
//! The mirror x → W − x must carry the whole state, not only positions: v_x → −v_x,
//! ω → −ω, angle → −angle, the last forces f_x → −f_x and torques → −torque (velocity
//! Verlet's first half-kick uses them), the left and right walls swap, and every contact
//! history changes sign: the tangential spring ξ is a scalar along t = ẑ × n, and under
//! the mirror M, t' = ẑ × (M n) = −M t, so ξ' = −ξ; the rolling moment is a z-moment, so
//! M_r' = −M_r. The contact store is `pub(crate)` with no setter, but `bed::save`/`load`
//! carry it exactly: the test decodes the saved bytes (postcard records of the same shape
//! as core's private ones), mirrors them and loads them back. The round trip without the
//! mirror is checked to be bit-exact first.
//!
//! Exactness: the engine visits pairs in grid order (cells in row order, x increasing), so
//! the sum of forces on a sphere is added in a different order in the mirrored world and
//! the two runs differ from the first step at the level of rounding; a DEM hop amplifies
//! that (DESIGN §2.5: ≈1° in θ and a few % in v), hence the tolerances.

use hop_core::bed::{BedParams, build_bed, load, save};
use hop_core::contact::ContactSlot;
use hop_core::hop::{HopParams, HopResult, run_hop};
use hop_core::rover::RoverParams;
use hop_core::{Material, World, WorldConfig};

type W = World<f64, 2048, 8, 16384>;

#[derive(serde::Serialize, serde::Deserialize, Clone, Copy)]
struct Header {
    magic: [u8; 4],
    version: u16,
    precision: u8,
    count: u32,
    step: u64,
    ejected: u32,
    gravity: f64,
    config: WorldConfig,
}

#[derive(serde::Serialize, serde::Deserialize, Clone, Copy)]
struct Sphere {
    pos: [f64; 2],
    vel: [f64; 2],
    angle: f64,
    omega: f64,
    force: [f64; 2],
    torque: f64,
    radius: f64,
    active: bool,
    contacts: u8,
}

#[derive(serde::Serialize, serde::Deserialize, Clone, Copy)]
struct Slot {
    slot: u8,
    slot_data: ContactSlot<f64>,
}

const LEFT: u32 = u32::MAX - 4 + 1;
const RIGHT: u32 = u32::MAX - 4 + 2;

/// Re-encode the saved state of `w`, optionally mirrored, into a fresh world.
fn transcode(w: &W, config: &WorldConfig, mirror: bool) -> Box<W> {
    let mut buf = vec![0u8; 8 << 20];
    let n = save(w, config, &mut buf).expect("save");
    let mut rest = &buf[..n];
    let mut out = vec![0u8; 8 << 20];
    let mut at = 0usize;
    let mut put = |bytes: &[u8]| {
        out[at..at + bytes.len()].copy_from_slice(bytes);
        at += bytes.len();
    };
    let mut scratch = [0u8; 256];
    let (h, r): (Header, _) = postcard::take_from_bytes(rest).expect("header");
    rest = r;
    let width = h.config.width;
    put(postcard::to_slice(&h, &mut scratch).expect("enc"));
    for _ in 0..h.count {
        let (mut s, r): (Sphere, _) = postcard::take_from_bytes(rest).expect("sphere");
        rest = r;
        if mirror {
            s.pos[0] = width - s.pos[0];
            s.vel[0] = -s.vel[0];
            s.angle = -s.angle;
            s.omega = -s.omega;
            s.force[0] = -s.force[0];
            s.torque = -s.torque;
        }
        put(postcard::to_slice(&s, &mut scratch).expect("enc"));
        for _ in 0..s.contacts {
            let (mut c, r): (Slot, _) = postcard::take_from_bytes(rest).expect("slot");
            rest = r;
            if mirror {
                let d = &mut c.slot_data;
                d.partner = match d.partner {
                    LEFT => RIGHT,
                    RIGHT => LEFT,
                    p => p,
                };
                d.history.tangential_spring = -d.history.tangential_spring;
                d.history.rolling_moment = -d.history.rolling_moment;
            }
            put(postcard::to_slice(&c, &mut scratch).expect("enc"));
        }
    }
    assert!(
        rest.is_empty(),
        "decoder out of step with core's save format"
    );
    let mut m: Box<W> = bytemuck::zeroed_box();
    load(&mut *m, &out[..at]).expect("load");
    m
}

fn max_mirror_error(a: &W, b: &W) -> f64 {
    let wd = a.width();
    let (ga, gb) = (&a.grains, &b.grains);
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

    // 1. The codec is exact: identity round trip gives the same state bit for bit.
    let same = transcode(&bed, &config, false);
    assert_eq!(
        same.digest(),
        bed.digest(),
        "save/decode/encode/load is not exact"
    );

    // 2. The mirror is a mirror: the mirrored bed, stepped, stays the mirror image of the
    // original to rounding (1e-12 m ≈ 1e-9 radii). A wrong sign on a history would
    // let contacts slip differently and show here.
    let mut a = bed.clone();
    let mut b = transcode(&bed, &config, true);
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
    let mut b = transcode(&bed, &config, true);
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
