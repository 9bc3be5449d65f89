//! Committed world digests: a physics or summation-order change is caught here in
//! seconds, before the minutes-long fixture and on-target checks.
//!
//! A 300-sphere bed (graded: a 2 × substrate under a fine layer, so both species, every
//! pair law, walls and the floor take part) is laid on its lattice and stepped 1 500 times
//! under the preparation gravity (spheres fall, collide and start to pile); then the rover
//! is placed on it, rests, and its torquer runs for 1 500 more steps (sphere–rover
//! contacts, rover–wall corner contacts if any, the torquer). The FNV-1a digest of the
//! whole state (positions, velocities, spins, every contact history, the rover) is
//! compared with a committed constant after each phase, in f32 and in f64.
//!
//! To re-bless after an intended change: `HOP_BLESS=1 cargo test -p hop-tests --test
//! golden_digest -- --nocapture` prints the new constants; say why in the commit.

use hop_core::bed::{BedParams, place_lattice};
use hop_core::hop::place_rover_on_bed;
use hop_core::rover::{RoverParams, TorquerParams, rover_slab};
use hop_core::{Material, Real, World};

type W<Rl> = World<Rl, 400, 4, 4096>;

const STEPS: u64 = 1500;

fn bed() -> BedParams {
    let mut p = BedParams::new(300, 0.07, 0.5, 0.2, 7).with_coarse_substrate(2.0, 180);
    p.headroom = 0.01;
    p
}

/// (digest after the fall, digest after the torquer phase).
fn digests<Rl: Real>() -> (u64, u64) {
    let p = bed();
    let mut w: Box<W<Rl>> = bytemuck::zeroed_box();
    place_lattice(&mut *w, &p).expect("lattice");
    for _ in 0..STEPS {
        w.step().expect("fall step");
    }
    let fall = w.digest();
    let sand = Material::sand(0.5, 0.2);
    let body = rover_slab::<Rl>(
        &RoverParams::study(sand),
        &sand,
        &w.coarse_sand(),
        &sand,
        Default::default(),
        p.mean_radius,
    )
    .expect("rover");
    place_rover_on_bed(&mut *w, body).expect("rover fits");
    for _ in 0..200 {
        w.step().expect("rest step");
    }
    w.start_torquer(&TorquerParams::study(1000.0))
        .expect("torquer");
    for _ in 0..STEPS {
        w.step().expect("hop step");
    }
    assert!(w.rover.contacts > 0, "the rover touches the sand");
    (fall, w.digest())
}

fn check<Rl: Real>(expected: (u64, u64)) {
    let got = digests::<Rl>();
    if std::env::var_os("HOP_BLESS").is_some() {
        println!("{}: fall 0x{:016x}, hop 0x{:016x}", Rl::NAME, got.0, got.1);
        return;
    }
    assert_eq!(
        got,
        expected,
        "{}: digests (fall, hop) changed: got (0x{:016x}, 0x{:016x})",
        Rl::NAME,
        got.0,
        got.1
    );
}

#[test]
fn golden_digest_f32() {
    check::<f32>((0x8cfd_21c4_f71f_a594, 0x8666_0188_b8a5_1962));
}

#[test]
fn golden_digest_f64() {
    check::<f64>((0x6f3d_93b9_9b82_dd28, 0x259c_9f8c_b5ce_bc2e));
}
