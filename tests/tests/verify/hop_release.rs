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
//! (d) The `flight` rule's proof (`Flight`) against hand-made cases: the turning square,
//!     not its circle; the floor; the flight's span within the box.
//! (e) `Flight` against brute force (property test): whenever it proves a sphere or the
//!     floor clear, no instant of the sampled motion (free or held-up sphere) touches;
//!     whenever the sampled motion stays well clear, it proves it.
//! (f) On a settled bed, simulating on after a `flight` release: nothing touches.
//!
//! (a), (b) and the rigid-ground hop hold for both rules.

use hop_core::hop::ReleaseRule;
use hop_core::hop::release::{Flight, clear_ahead, clear_for_flight};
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
/// Half side of the inner square and circumscribed radius of the study's rover.
const H: f64 = SIDE / 2.0 - RC;
const BOUND: f64 = H * std::f64::consts::SQRT_2 + RC;
const RULES: [ReleaseRule; 2] = [ReleaseRule::Horizon, ReleaseRule::Flight];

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
    /// Time of the first contact → no-contact transition, and `clear_ahead` and
    /// `clear_for_flight` there.
    first_separation: Option<(f64, bool, bool)>,
}

fn run_traced(w: &mut Small, hop: &HopParams, surface: f64) -> (HopReport, Trace) {
    let mut t = Trace {
        samples: Vec::new(),
        first_separation: None,
    };
    let r = run_placed_hop(w, hop, surface, &mut |s, world| {
        let was = t.samples.last().map(|p: &HopSample| p.contacts > 0);
        if was == Some(true) && s.contacts == 0 && t.first_separation.is_none() {
            t.first_separation = Some((
                s.time,
                clear_ahead(world, SWEPT, HORIZON),
                clear_for_flight(world, 1.0),
            ));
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
    for rule in RULES {
        let (r_s, y_row) = (6.3e-4, 0.1);
        let half = SIDE / 2.0;
        let (mut w, mut hop) =
            world_with_rover((0.3, y_row + r_s + half - 1.0e-6), (0.0, 0.02), -60.0);
        hop.release = rule;
        // Hold the rover while adding spheres (place_rover clears rover contacts only).
        for k in 0..60 {
            let x = 0.3 - 0.045 + k as f64 * 1.5e-3;
            w.add_sphere(Vec2::new(x, y_row), r_s).expect("sphere");
        }
        let dt = w.dt();
        let (r, t) = run_traced(&mut w, &hop, y_row + r_s);
        let strikes = strike_times(&t.samples);
        eprintln!(
            "sphere row, spinning, {rule:?}: outcome {} first separation {:?} strikes at {:?} report {:?}",
            r.outcome.name(),
            t.first_separation,
            &strikes[..strikes.len().min(8)],
            r.outcome
        );
        let (t_sep, ahead, flight) = t.first_separation.expect("the rover separates");
        assert!(!ahead, "clear_ahead true at the first separation");
        assert!(!flight, "clear_for_flight true at the first separation");
        assert!(strikes.len() >= 2 && strikes[1] > t_sep, "no re-strike");
        let h = hop_of(&r);
        assert!(h.strikes >= 2);
        assert!(h.release_time > strikes[1], "released before the re-strike");
        assert_released_when_contact_ended(&h, &t.samples, dt);
    }
}

#[test]
fn a_rover_thrown_clear_is_released_when_contact_ended() {
    // No spin, 2 µm into the floor, thrown up at 0.5 m/s: the contact ends within a few
    // steps, and the rover is released (once the swept circle clears the floor, ≈ 22 ms
    // later) with the state of the first contact-free step.
    for rule in RULES {
        let half = SIDE / 2.0;
        let (mut w, mut hop) = world_with_rover((0.3, half - 2.0e-6), (0.1, 0.5), 0.0);
        hop.release = rule;
        let dt = w.dt();
        let (r, t) = run_traced(&mut w, &hop, 0.0);
        let h = hop_of(&r);
        eprintln!(
            "thrown clear, {rule:?}: {h:?} ended after {:.4} s",
            r.simulated_time
        );
        assert_eq!(h.strikes, 1);
        assert_released_when_contact_ended(&h, &t.samples, dt);
        // The contact barely changes the throw (2 µm of Hertz spring, e = 0.5).
        assert!(
            (h.vy - 0.5).abs() < 0.01 && (h.vx - 0.1).abs() < 0.01,
            "{h:?}"
        );
        // It is reported promptly: the check runs every 8 steps. `horizon`: once the swept
        // circle clears the floor, (a/√2 + r_c − a/2) / v_y ≈ 22 ms after the throw.
        // `flight`: once the face is the proof's margin (3.5 µm, 2 steps at 0.5 m/s) above
        // the floor and the torquer (10 ms of spin-up) has stopped.
        let expected = match rule {
            ReleaseRule::Horizon => (SWEPT - half) / 0.5,
            ReleaseRule::Flight => h.release_time.max(hop.torquer.spin_up_time),
        };
        assert!(
            r.simulated_time < expected + 20.0 * dt,
            "{} vs {expected}",
            r.simulated_time
        );
    }
}

#[test]
fn a_rigid_ground_hop_is_released_when_contact_ended() {
    for (omega, rule) in [300.0, 1000.0, -1000.0, 2500.0]
        .into_iter()
        .flat_map(|o| RULES.map(|r| (o, r)))
    {
        let mut w: Box<Small> = bytemuck::zeroed_box();
        let mut hop = HopParams::study(RoverParams::study(Material::sand(MU, 0.1)), omega);
        hop.release = rule;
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
            "rigid omega={omega} {rule:?}: release {:.6} s strikes {}, ended {:.6} s",
            h.release_time, h.strikes, r.simulated_time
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

/// The study's rover, still, at the origin, turning at `omega`, with velocity `vel`.
fn flight(vel: (f64, f64), angle: f64, omega: f64, gravity: f64) -> Flight<f64> {
    Flight {
        pos: Vec2::new(0.0, 0.0),
        vel: Vec2::new(vel.0, vel.1),
        angle,
        omega,
        half_inner: H,
        corner_radius: RC,
        bound_radius: BOUND,
        gravity,
    }
}

fn sphere_clear(f: &Flight<f64>, p: (f64, f64), u: (f64, f64), r: f64, span: f64) -> bool {
    let mut budget = hop_core::hop::release::STEPS_PER_PROOF;
    f.sphere_stays_clear(
        &Vec2::new(p.0, p.1),
        &Vec2::new(u.0, u.1),
        r,
        span,
        &mut budget,
    )
}

fn floor_clear(f: &Flight<f64>, span: f64) -> bool {
    let mut budget = hop_core::hop::release::STEPS_PER_PROOF;
    f.floor_stays_clear(span, &mut budget)
}

#[test]
fn the_proof_follows_the_turning_square_not_its_circle() {
    let r = 6.3e-4;
    // A sphere 0.5 mm below the face, inside the circumscribed circle.
    let below = (0.0, -(H + RC + r + 5.0e-4));
    assert!(below.1.abs() < BOUND + r);
    // Neither moving: clear for a whole second.
    assert!(sphere_clear(
        &flight((0.0, 0.0), 0.0, 0.0, 0.0),
        below,
        (0.0, 0.0),
        r,
        1.0
    ));
    // Turning at 100 rad/s, a corner reaches it within 45° (7.9 ms).
    let spin = flight((0.0, 0.0), 0.0, 100.0, 0.0);
    assert!(!sphere_clear(&spin, below, (0.0, 0.0), r, 0.02));
    assert!(sphere_clear(&spin, below, (0.0, 0.0), r, 1.0e-3));
    // Rising at 1 m/s the corner (9.9 mm below the face's level) still comes down on it;
    // at 5 m/s the rover rises faster than a corner can drop (Ω × 35 mm = 3.5 m/s).
    assert!(!sphere_clear(
        &flight((0.0, 1.0), 0.0, 100.0, 0.0),
        below,
        (0.0, 0.0),
        r,
        0.05
    ));
    assert!(sphere_clear(
        &flight((0.0, 5.0), 0.0, 100.0, 0.0),
        below,
        (0.0, 0.0),
        r,
        0.05
    ));
    // A sphere on a straight line towards the face, arriving after ≈ 0.5 s: touches over
    // a 1 s flight, not over 0.4 s.
    let far = (0.5 + H + RC + r, 0.0);
    assert!(!sphere_clear(
        &flight((0.0, 0.0), 0.0, 0.0, 1.0e-4),
        far,
        (-1.0, 0.0),
        r,
        1.0
    ));
    assert!(sphere_clear(
        &flight((0.0, 0.0), 0.0, 0.0, 1.0e-4),
        far,
        (-1.0, 0.0),
        r,
        0.4
    ));
    // Passing the face 0.3 mm clear without turning: clear; 0.3 mm into it: not.
    let pass = |miss: f64| {
        let y = H + RC + r + miss;
        sphere_clear(
            &flight((0.0, 0.0), 0.0, 0.0, 0.0),
            (-0.1, y),
            (1.0, 0.0),
            r,
            1.0,
        )
    };
    assert!(pass(3.0e-4));
    assert!(!pass(-3.0e-4));
    // A sphere touching now is never clear.
    assert!(!sphere_clear(
        &flight((0.0, 0.0), 0.0, 0.0, 0.0),
        (0.0, -(H + RC)),
        (0.0, 0.0),
        r,
        0.0
    ));
}

#[test]
fn the_floor_and_the_box_bound_the_proof() {
    // Face 0.5 mm above the floor: clear if still, not if turning (a corner digs in).
    let mut f = flight((0.0, 0.0), 0.0, 0.0, 0.0);
    f.pos = Vec2::new(0.3, H + RC + 5.0e-4);
    assert!(floor_clear(&f, 1.0));
    f.omega = 100.0;
    assert!(!floor_clear(&f, 0.02));
    // The circumscribed circle above the floor: clear whatever the spin.
    f.pos.y = BOUND + 1.0e-3;
    assert!(floor_clear(&f, 1.0));
    // Under 10 m/s² the centre comes down: 1 mm of room. A corner points down at 7.9 ms
    // (fallen 0.31 mm: clear) and at 23.6 ms (fallen 2.8 mm: touches).
    f.gravity = 10.0;
    assert!(floor_clear(&f, 0.02));
    assert!(!floor_clear(&f, 0.03));
    // The flight within a 0.6 m box: to the right wall's plane at 0.1 m/s, the apex, or
    // the time left, whichever comes first; none if the circle crosses a wall's plane.
    let mut f = flight((0.1, 0.1), 0.0, 0.0, 1.0e-4);
    f.pos = Vec2::new(0.3, 0.1);
    let to_wall = (0.6 - BOUND - 0.3) / 0.1;
    assert!((f.span(0.6, 10.0).unwrap() - to_wall).abs() < 1e-12);
    assert_eq!(f.span(0.6, 1.0), Some(1.0));
    f.gravity = 10.0;
    assert!((f.span(0.6, 10.0).unwrap() - 0.01).abs() < 1e-15);
    f.pos.x = 0.6 - BOUND;
    assert_eq!(f.span(0.6, 10.0), None);
}

/// Distance from `p` to the inner square of the rover at centre `c`, turned by `phi`.
fn to_square(p: Vec2<f64>, c: Vec2<f64>, phi: f64) -> f64 {
    let d = p - c;
    let (co, si) = (phi.cos(), phi.sin());
    let q = (co * d.x + si * d.y, -si * d.x + co * d.y);
    let e = (q.0 - q.0.clamp(-H, H), q.1 - q.1.clamp(-H, H));
    (e.0 * e.0 + e.1 * e.1).sqrt()
}

const SAMPLES: usize = 4000;

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 384, failure_persistence: None, ..proptest::prelude::ProptestConfig::default() })]

    #[test]
    fn a_proved_sphere_never_touches_and_a_clear_one_is_proved(
        vel in (-0.5f64..0.5, -0.5f64..0.5),
        angle in 0.0f64..6.3,
        omega in -200.0f64..200.0,
        g_index in 0usize..4,
        span in 0.001f64..0.05,
        at in (0.0f64..6.3, H..0.06),
        u in (-1.0f64..1.0, -1.0f64..1.0),
        r in 5.0e-4f64..2.0e-3,
    ) {
        let g = [0.0, 1.0e-4, 1.0, 9.81][g_index];
        let f = flight(vel, angle, omega, g);
        let p0 = Vec2::new(at.1 * at.0.cos(), at.1 * at.0.sin());
        let u = Vec2::new(u.0, u.1);
        let proved = sphere_clear(&f, (p0.x, p0.y), (u.x, u.y), r, span);
        // Sampled distance to the square: a free sphere and one held up against gravity.
        let (mut free_min, mut held_min) = (f64::MAX, f64::MAX);
        for k in 0..=SAMPLES {
            let t = span * k as f64 / SAMPLES as f64;
            let fall = Vec2::new(0.0, 0.5 * g * t * t);
            let c = f.pos + f.vel * t - fall;
            let phi = angle + omega * t;
            free_min = free_min.min(to_square(p0 + u * t - fall, c, phi));
            held_min = held_min.min(to_square(p0 + u * t, c, phi));
        }
        let reach = RC + r;
        if proved {
            proptest::prop_assert!(free_min > reach && held_min > reach,
                "proved clear, but sampled distances {free_min} / {held_min} < reach {reach}");
        }
        // Well clear everywhere (beyond the sampling error, the held-up allowance, the
        // margin, and room for the step budget): must be proved.
        let w = u - f.vel;
        let speed = w.dot(&w).sqrt();
        let rate = speed + omega.abs() * (0.07 + speed * span) + g * span;
        let slack = rate * span / SAMPLES as f64 + 0.5 * g * span * span + 1.0e-4 * BOUND
            + rate * span / 3000.0;
        if free_min - slack > reach {
            proptest::prop_assert!(proved, "sampled {free_min} clear of reach {reach} + {slack}, not proved");
        }
    }

    #[test]
    fn a_proved_floor_is_never_touched_and_a_clear_one_is_proved(
        vy in -0.5f64..0.5,
        height in H..0.06,
        angle in 0.0f64..6.3,
        omega in -200.0f64..200.0,
        g_index in 0usize..4,
        span in 0.001f64..0.05,
    ) {
        let g = [0.0, 1.0e-4, 1.0, 9.81][g_index];
        let mut f = flight((0.0, vy), angle, omega, g);
        f.pos = Vec2::new(0.3, height);
        let proved = floor_clear(&f, span);
        let mut lowest_min = f64::MAX;
        for k in 0..=SAMPLES {
            let t = span * k as f64 / SAMPLES as f64;
            let y = height + vy * t - 0.5 * g * t * t;
            let phi = angle + omega * t;
            lowest_min = lowest_min.min(y - H * (phi.cos().abs() + phi.sin().abs()) - RC);
        }
        if proved {
            proptest::prop_assert!(lowest_min > 0.0, "proved clear, but the lowest point reaches {lowest_min}");
        }
        let rate = vy.abs() + g * span + H * 2f64.sqrt() * omega.abs();
        let slack = rate * span / SAMPLES as f64 + 1.0e-4 * BOUND + rate * span / 3000.0;
        if lowest_min - slack > 0.0 {
            proptest::prop_assert!(proved, "sampled lowest point {lowest_min} > {slack}, not proved");
        }
    }
}

/// The firmware's settled graded patch (2 630 spheres, f32; the fixture of the on-target
/// tests).
static GRADED_BED: &[u8] = include_bytes!("../../firmware/fixtures/graded_bed.bin");

#[test]
fn nothing_touches_the_rover_after_a_flight_release_on_a_bed() {
    // The proof's claim, checked by simulating on: after a `flight` release on the graded
    // patch, no contact for the next 15 000 steps (50 ms, five times the `horizon` rule's
    // look-ahead, while the rover turns ≈ 0.9 times), and the rover flies ballistically.
    // (ω = −2000 passes as well; one direction keeps the test at ≈ 20 s.)
    use hop_core::onboard::{GradedPatchWorld, patch_hop};
    let omega = 1000.0;
    {
        let mut w: Box<GradedPatchWorld> = bytemuck::zeroed_box();
        *w = GradedPatchWorld::new();
        let cfg = hop_core::bed::load(&mut *w, GRADED_BED).expect("fixture bed");
        w.set_gravity(1.0e-4).expect("g");
        let (sand, _, _) = w.materials();
        let mut hop = patch_hop(sand, omega);
        hop.release = ReleaseRule::Flight;
        let mean = 0.5 * (cfg.min_radius + cfg.max_radius);
        let report = hop_core::hop::run_hop(&mut *w, &hop, mean, &mut |_, _| {}).expect("hop");
        let h = hop_of(&report);
        let (released, g, dt) = (w.rover, w.gravity(), w.dt());
        let span = Flight::of(&released, g)
            .span(w.width(), 1.0)
            .expect("released inside the box");
        let steps = ((span / dt) as u32).min(15_000);
        eprintln!(
            "graded ω {omega}: θ {:.2}°, v {:.4} m/s, strikes {}, released {:.4} s, run \
             ended {:.4} s; flight within the box {span:.3} s, simulated on {steps} steps",
            h.theta_deg, h.speed, h.strikes, h.release_time, report.simulated_time
        );
        assert!(steps > 3_000, "too little flight left to check");
        for k in 1..=steps {
            w.step().expect("step after release");
            assert_eq!(
                w.rover.contacts, 0,
                "ω {omega}: contact {k} steps after the release"
            );
            let t = k as f32 * dt;
            assert!((w.rover.vel.x - released.vel.x).abs() < 1e-6);
            assert!((w.rover.vel.y - (released.vel.y - g * t)).abs() < 1e-5);
        }
    }
}
