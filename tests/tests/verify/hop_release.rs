//! Release look-ahead (DESIGN §2.5 item 3, issue 3).
//!
//! (a) A rover that leaves contact while spinning so that a corner must strike again is
//!     not released at that first separation: `clear_ahead` is false there, the run goes
//!     on, the corner strikes again (`strikes >= 2`) and the reported release (the last
//!     contact) is after the re-strike.
//! (b) A rover thrown clear is released at the moment its contact ended: the reported
//!     `release_time` is the first contact-free step (last contact + one step) seen by
//!     the observer, and the launch state is that step's state.
//! (c) `clear_ahead` itself: straight-line relative motion of spheres over the horizon.

use hop_core::hop::release::clear_ahead;
use hop_core::hop::run::run_placed_hop;
use hop_core::hop::{HopParams, HopReport, HopResult, HopSample, RigidGround, run_rigid_hop};
use hop_core::rover::{RoverParams, rover_slab};
use hop_core::{Material, Vec2, World};

type Small = World<f64, 128, 8, 512>;

const MU: f64 = 0.5;
const SIDE: f64 = 0.05;
const RC: f64 = 1.0e-3;
/// Swept radius a/√2 + r_c and horizon, as the engine uses them.
const SWEPT: f64 = SIDE * std::f64::consts::FRAC_1_SQRT_2 + RC;
const HORIZON: f64 = 0.01;

/// An empty rigid-ground world (0.6 m × 0.3 m, floor y = 0, g = 1e-4) with the rover at
/// `pos`, `angle`, given velocity and spin.
fn world_with_rover(pos: (f64, f64), vel: (f64, f64), omega: f64) -> (Box<Small>, HopParams) {
    let ground = RigidGround::study(MU, 1.0e-4);
    let cfg = ground.world_config();
    let mut w: Box<Small> = bytemuck::zeroed_box();
    w.configure(&cfg).expect("configure");
    // A torquer is required; 1e-6 rad/s makes its impulse negligible (5e-11 N m s).
    let mut hop = HopParams::study(RoverParams::study(Material::sand(MU, 0.1)), 1.0e-6);
    hop.rest_time = 0.0;
    hop.max_time = 1.0;
    let body = rover_slab::<f64>(
        &hop.rover,
        &cfg.sand,
        &cfg.sand,
        &cfg.wall,
        cfg.damping,
        ground.mean_radius,
    )
    .expect("slab");
    w.place_rover(body, Vec2::new(pos.0, pos.1), 0.0)
        .expect("place");
    w.rover.vel = Vec2::new(vel.0, vel.1);
    w.rover.omega = omega;
    (w, hop)
}

struct Trace {
    samples: Vec<HopSample>,
    /// Time of the first contact → no-contact transition and `clear_ahead` there.
    first_separation: Option<(f64, bool)>,
}

fn run_traced(w: &mut Small, hop: &HopParams, surface: f64) -> (HopReport, Trace) {
    let mut t = Trace {
        samples: Vec::new(),
        first_separation: None,
    };
    let r = run_placed_hop(w, hop, surface, &mut |s, world| {
        let was = t.samples.last().map(|p: &HopSample| p.contacts > 0);
        if was == Some(true) && s.contacts == 0 && t.first_separation.is_none() {
            t.first_separation = Some((s.time, clear_ahead(world, SWEPT, HORIZON)));
        }
        t.samples.push(*s);
    })
    .expect("valid run");
    (r, t)
}

fn hop_of(r: &HopReport) -> HopResult {
    *r.outcome
        .hop()
        .unwrap_or_else(|| panic!("no hop: {}", r.outcome.name()))
}

/// Times at which a new contact episode starts.
fn strike_times(samples: &[HopSample]) -> Vec<f64> {
    let mut prev = false;
    let mut out = Vec::new();
    for s in samples {
        let c = s.contacts > 0;
        if c && !prev {
            out.push(s.time);
        }
        prev = c;
    }
    out
}

/// Check (b) on a trace: release = first contact-free step after the last contact.
fn assert_released_when_contact_ended(h: &HopResult, samples: &[HopSample], dt: f64) {
    let last = samples
        .iter()
        .rposition(|s| s.contacts > 0)
        .expect("some contact");
    let after = &samples[last + 1];
    eprintln!(
        "last contact at {:.7} s, release_time {:.7} s (dt {dt:.3e}), launch v=({:.5}, {:.5}), \
         sample after last contact v=({:.5}, {:.5})",
        samples[last].time, h.release_time, h.vx, h.vy, after.vx, after.vy
    );
    assert!(
        (h.release_time - after.time).abs() < 1e-3 * dt,
        "release {} is not the first contact-free step {}",
        h.release_time,
        after.time
    );
    assert!((h.release_time - samples[last].time - dt).abs() < 1e-3 * dt);
    assert_eq!(
        (h.vx, h.vy),
        (after.vx, after.vy),
        "launch state is that step's"
    );
    assert_eq!(h.omega_body, after.omega);
}

#[test]
fn a_spinning_rover_that_must_strike_again_is_not_released_spheres() {
    // (A rigid floor does not give such a case: a corner striking the floor converts the
    // spin into a hop — at 80 rad/s the rover leaves at ≈1 m/s after one strike.)
    // Sphere look-ahead, with the floor far away (0.1 m down, so the floor and wall tests
    // pass): a row of free spheres at y = 0.1 m (g = 1e-4 barely moves them) and the rover
    // resting face-down on it, spinning clockwise at 60 rad/s, rising at 2 cm/s. Every
    // sphere is inside the swept circle at separation, and the next corner must strike.
    let (r_s, y_row) = (6.3e-4, 0.1);
    let half = SIDE / 2.0;
    let (mut w, hop) = world_with_rover((0.3, y_row + r_s + half - 1.0e-6), (0.0, 0.02), -60.0);
    // Hold the rover while adding spheres (place_rover clears rover contacts only).
    for k in 0..60 {
        let x = 0.3 - 0.045 + k as f64 * 1.5e-3;
        w.add_sphere(Vec2::new(x, y_row), r_s).expect("sphere");
    }
    let dt = w.dt();
    let (r, t) = run_traced(&mut w, &hop, y_row + r_s);
    let strikes = strike_times(&t.samples);
    eprintln!(
        "sphere row, spinning: outcome {} first separation {:?} strikes at {:?} report {:?}",
        r.outcome.name(),
        t.first_separation,
        &strikes[..strikes.len().min(8)],
        r.outcome
    );
    let (t_sep, clear) = t.first_separation.expect("the rover separates");
    assert!(!clear, "clear_ahead true at the first separation");
    assert!(strikes.len() >= 2 && strikes[1] > t_sep, "no re-strike");
    let h = hop_of(&r);
    assert!(h.strikes >= 2);
    assert!(h.release_time > strikes[1], "released before the re-strike");
    assert_released_when_contact_ended(&h, &t.samples, dt);
}

#[test]
fn a_rover_thrown_clear_is_released_when_contact_ended() {
    // No spin, 2 µm into the floor, thrown up at 0.5 m/s: the contact ends within a few
    // steps, and the rover is released (once the swept circle clears the floor, ≈ 22 ms
    // later) with the state of the first contact-free step.
    let half = SIDE / 2.0;
    let (mut w, hop) = world_with_rover((0.3, half - 2.0e-6), (0.1, 0.5), 0.0);
    let dt = w.dt();
    let (r, t) = run_traced(&mut w, &hop, 0.0);
    let h = hop_of(&r);
    eprintln!("thrown clear: {h:?} ended after {:.4} s", r.simulated_time);
    assert_eq!(h.strikes, 1);
    assert_released_when_contact_ended(&h, &t.samples, dt);
    // The contact barely changes the throw (2 µm of Hertz spring, e = 0.5).
    assert!(
        (h.vy - 0.5).abs() < 0.01 && (h.vx - 0.1).abs() < 0.01,
        "{h:?}"
    );
    // It is reported promptly: the check runs every 8 steps once the swept circle clears
    // the floor, (a/√2 + r_c − a/2) / v_y ≈ 22 ms after the throw.
    let expected = (SWEPT - half) / 0.5;
    assert!(
        r.simulated_time < expected + 20.0 * dt,
        "{} vs {expected}",
        r.simulated_time
    );
}

#[test]
fn a_rigid_ground_hop_is_released_when_contact_ended() {
    for omega in [300.0, 1000.0, -1000.0, 2500.0] {
        let mut w: Box<Small> = bytemuck::zeroed_box();
        let hop = HopParams::study(RoverParams::study(Material::sand(MU, 0.1)), omega);
        let mut samples = Vec::new();
        let r = run_rigid_hop(
            &mut *w,
            &RigidGround::study(MU, 1.0e-4),
            &hop,
            &mut |s, _| samples.push(*s),
        )
        .expect("valid");
        let h = hop_of(&r);
        eprintln!(
            "rigid omega={omega}: release {:.6} s strikes {}",
            h.release_time, h.strikes
        );
        assert_eq!(h.strikes, 1);
        assert_released_when_contact_ended(&h, &samples, w.dt());
    }
}

#[test]
fn clear_ahead_follows_relative_straight_lines() {
    // Rover high in the box (floor and walls far), moving up at 0.1 m/s; one sphere.
    // Relative to the rover it moves on a straight line over the horizon (10 ms).
    let r_s = 6.3e-4;
    let reach = SWEPT + r_s;
    let centre = (0.3, 0.15);
    let case = |dx: f64, u: (f64, f64)| {
        let (mut w, _) = world_with_rover(centre, (0.0, 0.1), -100.0);
        w.add_sphere(Vec2::new(centre.0 + dx, centre.1), r_s)
            .expect("sphere");
        w.grains_mut().vel[0] = Vec2::new(u.0, 0.1 + u.1);
        clear_ahead(&*w, SWEPT, HORIZON)
    };
    // Inside the swept circle now (even though the rover's face is 25 mm away): not clear.
    assert!(!case(0.9 * reach, (0.0, 0.0)));
    // Outside, at rest relative to the rover: clear.
    assert!(case(1.1 * reach, (0.0, 0.0)));
    // Outside by 5 mm, approaching at 1 m/s: enters within 5 ms < horizon: not clear.
    assert!(!case(reach + 5.0e-3, (-1.0, 0.0)));
    // Same, receding: clear.
    assert!(case(reach + 5.0e-3, (1.0, 0.0)));
    // Outside by 15 mm, approaching at 1 m/s: would enter after 15 ms > horizon: clear.
    assert!(case(reach + 15.0e-3, (-1.0, 0.0)));
    // Passing by: closest approach 1.2 reach, inside the horizon: clear; 0.8 reach: not.
    let d = reach + 3.0e-3;
    let pass = |miss: f64| {
        let (mut w, _) = world_with_rover(centre, (0.0, 0.1), 0.0);
        w.add_sphere(Vec2::new(centre.0 - d, centre.1 + miss), r_s)
            .expect("sphere");
        w.grains_mut().vel[0] = Vec2::new(2.0, 0.1);
        clear_ahead(&*w, SWEPT, HORIZON)
    };
    assert!(pass(1.2 * reach));
    assert!(!pass(0.8 * reach));
    // Floor: centre below a/√2 + r_c above the floor is never clear, even with nothing
    // else in the world.
    let (w, _) = world_with_rover((0.3, SWEPT * 0.99), (0.0, 1.0), 0.0);
    assert!(!clear_ahead(&*w, SWEPT, HORIZON));
    let (w, _) = world_with_rover((0.3, SWEPT * 1.01), (0.0, 1.0), 0.0);
    assert!(clear_ahead(&*w, SWEPT, HORIZON));
    // Wall: moving towards the right wall (x = 0.6) that it would reach within the horizon.
    let (w, _) = world_with_rover((0.6 - SWEPT - 2.0e-3, 0.15), (0.5, 0.0), 0.0);
    assert!(!clear_ahead(&*w, SWEPT, HORIZON));
}
