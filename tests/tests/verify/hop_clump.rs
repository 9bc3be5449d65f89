//! The clumped rover (DESIGN §2.1, issue 21 item 3): N spheres of the sand's mean radius
//! on the cube's outline, with the smooth rover's mass, inertia and torquer.
//!
//! 1. Rigid ground: θ = atan μ in the slipping regime (DESIGN §2.6), as for the smooth
//!    rover (hop_rigid.rs): while the contacts at the pivoting corner slip, the ground's
//!    force is (μN, N) whatever the contact surface.
//! 2. Geometry: the centres lie on the outline moved inwards by r, neighbours are one
//!    spacing Δ = P/N apart along it, and the spheres' envelope is the cube's outline.
//! 3. A grain touching two clump spheres has two contacts, each with its own history.
//! 4. A bad sphere count is a typed error.
//! 5. Determinism: a short clump hop on a tiny graded bed gives the same digest twice.

use hop_core::bed::{BedParams, place_lattice};
use hop_core::contact::{MAX_SPHERES, Partner};
use hop_core::error::RoverError;
use hop_core::hop::{HopParams, HopResult, RigidGround, place_rover_on_bed, run_rigid_hop};
use hop_core::rover::{ClumpLayout, RoverParams, RoverShape, TorquerParams, rover_slab};
use hop_core::world::WorldConfig;
use hop_core::{Material, ParamError, Real, SetupError, Vec2, World};

const G: f64 = 1.0e-4;
const R_MEAN: f64 = 6.3e-4;

fn clump(spheres: Option<u32>, mu: f64) -> RoverParams {
    RoverParams::study(Material::sand(mu, 0.1)).with_shape(RoverShape::Clump { spheres })
}

fn rigid_hop<R: Real>(rover: RoverParams, omega: f64) -> HopResult {
    let mu = rover.material.friction;
    let mut w: Box<World<R, 4, 4, 512>> = bytemuck::zeroed_box();
    let hop = HopParams::study(rover, omega);
    let r = run_rigid_hop(&mut *w, &RigidGround::study(mu, G), &hop, &mut |_, _| {})
        .expect("valid rigid-ground scenario");
    *r.outcome
        .hop()
        .unwrap_or_else(|| panic!("mu={mu} omega={omega}: no hop ({})", r.outcome.name()))
}

#[test]
fn theta_is_atan_mu_on_rigid_ground_for_the_clump() {
    // Tolerance 1° (as hop_rigid.rs for the smooth rover); the errors are printed.
    for mu in [0.1, 0.3, 0.5, 0.7] {
        let expected = f64::atan(mu).to_degrees();
        for omega in [300.0, 1000.0, -1000.0] {
            let h = rigid_hop::<f64>(clump(None, mu), omega);
            let s = rigid_hop::<f64>(RoverParams::study(Material::sand(mu, 0.1)), omega);
            let theta = h.theta_deg * omega.signum();
            eprintln!(
                "rigid clump mu={mu} omega={omega}: theta={:.4}° (atan mu {expected:.4}°, err \
                 {:+.2e}°) v={:.4} m/s (smooth {:.4}, {:+.1} %) spin ratio {:.3} (smooth {:.3}) \
                 strikes={} release={:.4} s",
                h.theta_deg,
                theta - expected,
                h.speed,
                s.speed,
                100.0 * (h.speed / s.speed - 1.0),
                h.spin_ratio,
                s.spin_ratio,
                h.strikes,
                h.release_time
            );
            assert!(
                (theta - expected).abs() < 1.0,
                "mu={mu} omega={omega}: theta {theta}° vs atan mu {expected}°"
            );
            assert!(h.vy > 0.0);
            assert_eq!(h.vx.signum(), omega.signum(), "direction follows sign of ω");
            assert!(h.kinetic_energy <= h.torquer_energy + 1e-9, "{h:?}");
        }
    }
}

/// Distance from `p` to the square of half side `h` (0 inside).
fn to_square(p: Vec2<f64>, h: f64) -> f64 {
    let e = Vec2::new(p.x - p.x.clamp(-h, h), p.y - p.y.clamp(-h, h));
    e.x.hypot(e.y)
}

#[test]
fn the_clump_lies_on_the_inset_outline_and_its_envelope_is_the_cube() {
    let rover = clump(None, 0.5);
    let (a, rc) = (rover.side, rover.corner_radius);
    let h = 0.5 * a - rc;
    for n in [None, Some(104), Some(200), Some(308)] {
        let l = ClumpLayout::new(&clump(n, 0.5), R_MEAN).unwrap().unwrap();
        let r = l.radius;
        assert_eq!(r, R_MEAN, "spheres of the sand's mean radius");
        let c: Vec<Vec2<f64>> = (0..l.count).map(|k| l.centre(k)).collect();
        // Centres at r inside the cube's outline (the rounded square of half inner side
        // h and corner radius r_c): at r_c − r from the inner square.
        for (k, p) in c.iter().enumerate() {
            let d = to_square(*p, h);
            assert!((d - (rc - r)).abs() < 1e-12, "n={n:?} k={k}: {d}");
        }
        // The square's symmetry: the mirror x → −x and the quarter turn map the clump onto
        // itself (so a hop at −ω mirrors one at ω).
        for p in &c {
            for img in [Vec2::new(-p.x, p.y), Vec2::new(-p.y, p.x)] {
                let d = c
                    .iter()
                    .map(|q| (q.x - img.x).hypot(q.y - img.y))
                    .fold(f64::MAX, f64::min);
                assert!(d < 1e-12, "n={n:?}: no sphere at the image {img:?} ({d})");
            }
        }
        // Neighbours one spacing apart along the path: the chord is Δ on a side, and a
        // little shorter where the path turns at a corner (measured ≥ 0.969 Δ).
        let mut worst: f64 = 1.0;
        for k in 0..c.len() {
            let d = c[(k + 1) % c.len()] - c[k];
            let chord = d.x.hypot(d.y);
            assert!(chord <= l.spacing * (1.0 + 1e-12), "n={n:?} k={k}");
            worst = worst.min(chord / l.spacing);
        }
        assert!(worst > 0.96, "n={n:?}: chord/Δ down to {worst}");
        // Envelope: along every direction the clump reaches exactly as far as the cube
        // (support functions; equal on the faces' normals and the diagonals, never beyond,
        // and short by at most the scallop the corner arc leaves between spheres).
        let mut short: f64 = 0.0;
        for i in 0..=3600 {
            let t = i as f64 * std::f64::consts::TAU / 3600.0;
            let u = Vec2::new(t.cos(), t.sin());
            let cube = h * (u.x.abs() + u.y.abs()) + rc;
            let clump = c.iter().map(|p| p.dot(&u)).fold(f64::MIN, f64::max) + r;
            assert!(clump <= cube + 1e-12, "n={n:?} beyond the cube at {t}");
            short = short.max(cube - clump);
            if i % 450 == 0 {
                assert!((clump - cube).abs() < 1e-12, "n={n:?} at {t}");
            }
        }
        eprintln!(
            "clump N={}: spacing {:.4} mm ({:.3} r), chord/Δ ≥ {worst:.5}, envelope short of \
             the cube by at most {:.2} µm",
            l.count,
            l.spacing * 1e3,
            l.spacing / r,
            short * 1e6
        );
        assert!(short < 0.25 * r, "n={n:?}: {short}");
    }
    // The default: neighbours touch (spacing one diameter or a few µm less), 39 a quarter.
    let l = ClumpLayout::new(&rover, R_MEAN).unwrap().unwrap();
    assert_eq!(l.count, 156);
    assert!(l.spacing <= 2.0 * R_MEAN && l.spacing > 0.98 * 2.0 * R_MEAN);
    // The slab: the smooth rover's mass, inertia, outline and bound radius.
    let sand = Material::sand(0.5, 0.1);
    let body = |p: &RoverParams| {
        rover_slab::<f64>(p, &sand, &sand, &sand, Default::default(), R_MEAN).unwrap()
    };
    let (s, k) = (body(&RoverParams::study(sand)), body(&rover));
    assert_eq!((s.mass, s.inertia), (k.mass, k.inertia));
    assert_eq!(
        (s.half_inner, s.corner_radius),
        (k.half_inner, k.corner_radius)
    );
    assert!((s.bound_radius - k.bound_radius).abs() < 1e-15);
    assert_eq!(k.clump.count, 156);
    assert_eq!(s.clump.count, 0);
}

#[test]
fn a_grain_touching_two_clump_spheres_has_two_contacts_with_their_own_histories() {
    let mut cfg = WorldConfig::sand_box(0.2, 0.2, R_MEAN, 0.1, 0.5, 0.2);
    cfg.gravity = 0.0;
    let mut w: Box<World<f64, 8, 8, 32768>> = bytemuck::zeroed_box();
    w.configure(&cfg).unwrap();
    let sand = cfg.sand;
    let rover = RoverParams::study(sand).with_shape(RoverShape::Clump { spheres: None });
    let body = rover_slab::<f64>(&rover, &sand, &sand, &sand, Default::default(), R_MEAN).unwrap();
    let centre = Vec2::new(0.1, 0.1);
    w.place_rover(body, centre, 0.0).unwrap();
    // In the notch under clump spheres 10 and 11 on the bottom side, 1 µm into both.
    let l = ClumpLayout::new(&rover, R_MEAN).unwrap().unwrap();
    let (b0, b1) = (l.centre(10), l.centre(11));
    assert_eq!(b0.y, b1.y);
    let rg = R_MEAN;
    let reach = l.radius + rg - 1.0e-6;
    let half = 0.5 * (b1.x - b0.x);
    let grain = centre
        + Vec2::new(
            0.5 * (b0.x + b1.x),
            b0.y - (reach * reach - half * half).sqrt(),
        );
    w.add_sphere(grain, rg).unwrap();
    // Moving sideways and up: each contact's spring grows by its own v_t Δt, t = ẑ × n
    // (the two normals are mirror images, so the sideways part adds the same to both and
    // the vertical part opposite amounts).
    let v = Vec2::new(1.0e-3, 0.4e-3);
    w.grains_mut().vel[0] = v;
    w.step().unwrap();
    let slots: Vec<_> = w.contacts_of(0).collect();
    let codes: Vec<_> = slots
        .iter()
        .map(|s| Partner::from_code(s.partner))
        .collect();
    assert_eq!(
        codes,
        vec![
            Some(Partner::RoverSphere(10)),
            Some(Partner::RoverSphere(11))
        ],
        "two contacts, one per clump sphere"
    );
    assert_eq!(w.rover.contacts, 2);
    let (x0, x1) = (
        slots[0].history.tangential.spring,
        slots[1].history.tangential.spring,
    );
    eprintln!("springs after one step: {x0:.3e} m, {x1:.3e} m");
    assert!(
        x0 > 0.0 && x1 > 0.0 && (x0 - x1).abs() > 0.3 * x0,
        "separate histories: {x0} {x1}"
    );
    // Each spring is v_t Δt of its own contact (v_t = v·t with the normals from the
    // clump spheres to the grain; the grain's first half kick changed v by O(F Δt/m)).
    let dt = w.dt();
    for (b, x) in [(b0, x0), (b1, x1)] {
        let d = grain - (centre + b);
        let n = d / d.x.hypot(d.y);
        let t = Vec2::new(-n.y, n.x);
        let expect = v.dot(&t) * dt;
        assert!((x - expect).abs() < 0.05 * expect.abs(), "{x} vs {expect}");
    }
    // Move the grain under sphere 11 alone: sphere 10's contact ends, 11's keeps going.
    w.grains_mut().pos[0] = centre + Vec2::new(b1.x, b1.y - (l.radius + rg - 1.0e-6));
    w.grains_mut().vel[0] = Vec2::zeros();
    w.step().unwrap();
    let codes: Vec<_> = w
        .contacts_of(0)
        .map(|s| Partner::from_code(s.partner))
        .collect();
    assert_eq!(codes, vec![Some(Partner::RoverSphere(11))]);
    let x1b = w
        .history(0, Partner::RoverSphere(11))
        .unwrap()
        .tangential
        .spring;
    assert!(
        (x1b - x1).abs() < 0.5 * x1.abs(),
        "the history went on: {x1} → {x1b}"
    );
    // The partner codes leave room for large worlds.
    const { assert!(MAX_SPHERES > 60_000) };
}

#[test]
fn a_bad_sphere_count_is_a_typed_error() {
    for n in [0, 2, 3, 102, 100, 312, 4096] {
        let hop = HopParams::study(clump(Some(n), 0.5), 1000.0);
        let mut w: Box<World<f64, 4, 4, 512>> = bytemuck::zeroed_box();
        let e =
            run_rigid_hop(&mut *w, &RigidGround::study(0.5, G), &hop, &mut |_, _| {}).unwrap_err();
        assert_eq!(
            e,
            SetupError::Param(ParamError::Rover(RoverError::ClumpSpheres)),
            "N = {n}"
        );
        assert!(!e.to_string().is_empty());
    }
    // A sphere radius the rover cannot hold.
    let sand = Material::sand(0.5, 0.1);
    assert_eq!(
        rover_slab::<f32>(
            &clump(None, 0.5),
            &sand,
            &sand,
            &sand,
            Default::default(),
            0.03
        )
        .unwrap_err(),
        ParamError::Rover(RoverError::ClumpSpheres)
    );
    // The bounds are 4 | N and one to three radii of spacing: 104 and 308 are the extremes
    // for the study's rover on the study's sand.
    for n in [104, 308] {
        assert!(ClumpLayout::new(&clump(Some(n), 0.5), R_MEAN).is_ok());
    }
}

type Tiny<Rl> = World<Rl, 400, 4, 4096>;

/// Digest after a short clump hop on the 300-sphere graded bed of golden_digest.rs, and
/// the most clump contacts a grain held.
fn clump_hop_digest<Rl: Real>() -> (u64, usize, u32) {
    let mut p = BedParams::new(300, 0.07, 0.5, 0.2, 7).with_coarse_substrate(2.0, 180);
    p.headroom = 0.01;
    let mut w: Box<Tiny<Rl>> = bytemuck::zeroed_box();
    place_lattice(&mut *w, &p).expect("lattice");
    for _ in 0..1500 {
        w.step().expect("fall step");
    }
    let sand = Material::sand(0.5, 0.2);
    let rover = RoverParams::study(sand).with_shape(RoverShape::Clump { spheres: None });
    let body = rover_slab::<Rl>(
        &rover,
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
    let mut most = 0;
    let mut contacts = 0;
    for _ in 0..1500 {
        w.step().expect("hop step");
        contacts = contacts.max(w.rover.contacts);
        for i in 0..w.grains().len() {
            let k = w
                .contacts_of(i)
                .filter(|s| matches!(Partner::from_code(s.partner), Some(Partner::RoverSphere(_))))
                .count();
            most = most.max(k);
        }
    }
    (w.digest(), most, contacts)
}

#[test]
fn a_clump_hop_is_deterministic() {
    let a = clump_hop_digest::<f64>();
    let b = clump_hop_digest::<f64>();
    let c = clump_hop_digest::<f32>();
    let d = clump_hop_digest::<f32>();
    eprintln!(
        "clump hop: f64 digest 0x{:016x}, f32 0x{:016x}; at most {} clump contacts on one \
         grain, {} rover contacts",
        a.0, c.0, a.1, a.2
    );
    assert_eq!(a, b, "f64 twice");
    assert_eq!(c, d, "f32 twice");
    assert!(a.2 > 0, "the clump touches the sand");
    assert!(a.1 >= 1);
}

/// A clump face-down on a rigid floor rests on one side's spheres (38 of the default 156,
/// 76 of 308: the wall-contact table of 96 holds them), and f32 follows f64 on rigid ground
/// as closely as for the smooth rover (hop_rigid.rs: θ 0.01°, v 0.5 %).
#[test]
fn a_clump_rests_on_one_side_and_f32_follows_f64() {
    for (n, expect) in [(None, 38), (Some(308), 76)] {
        let ground = RigidGround::study(0.5, 1.0);
        let cfg = ground.world_config();
        let mut w: Box<World<f64, 4, 4, 512>> = bytemuck::zeroed_box();
        w.configure(&cfg).unwrap();
        let rover = clump(n, 0.5);
        let body = rover_slab::<f64>(&rover, &cfg.sand, &cfg.sand, &cfg.wall, cfg.damping, R_MEAN)
            .unwrap();
        w.place_rover(body, Vec2::new(0.3, 0.025), 0.0).unwrap();
        for _ in 0..2000 {
            w.step().unwrap();
        }
        eprintln!(
            "clump {n:?} at rest on the floor: {} contacts",
            w.rover.contacts
        );
        assert_eq!(w.rover.contacts, expect, "{n:?}");
        assert_eq!(w.rover.clump_walls.len, expect);
    }
    for (mu, omega) in [(0.1, 200.0), (0.5, 1000.0), (0.7, 2000.0)] {
        let a = rigid_hop::<f64>(clump(None, mu), omega);
        let b = rigid_hop::<f32>(clump(None, mu), omega);
        let rel = |x: f64, y: f64| ((x - y) / x).abs();
        eprintln!(
            "clump f32 vs f64 mu={mu} omega={omega}: dtheta={:.2e}° dv/v={:.2e}",
            b.theta_deg - a.theta_deg,
            rel(a.speed, b.speed)
        );
        assert!((a.theta_deg - b.theta_deg).abs() < 0.01);
        assert!(rel(a.speed, b.speed) < 0.005);
        assert!(rel(a.omega_body, b.omega_body) < 0.005);
    }
}

/// Mirror symmetry on sand (as hop_mirror.rs for the smooth rover): with a mirrored bed,
/// reversing ω mirrors the clump's hop within 2° in θ and 3 % in v (the runs differ by the
/// summation order, amplified by the hop's chaos).
#[test]
fn reversing_omega_on_a_mirrored_bed_mirrors_the_clump_hop() {
    use hop_core::bed::build_bed;
    use hop_core::hop::run_hop;
    type W = World<f64, 2048, 8, 16384>;
    let mut p = BedParams::new(1400, 0.14, 0.5, 0.1, 2);
    p.headroom = 0.06;
    let mut bed: Box<W> = bytemuck::zeroed_box();
    build_bed(&mut *bed, &p).expect("bed settles");
    let hop = |w: &mut W, omega: f64| {
        let h = HopParams::study(clump(None, 0.5), omega);
        let r = run_hop(w, &h, p.mean_radius, &mut |_, _| {}).expect("valid hop");
        *r.outcome
            .hop()
            .unwrap_or_else(|| panic!("omega={omega}: no hop ({})", r.outcome.name()))
    };
    let mut a = bed.clone();
    let mut b = bed.clone();
    b.mirror_x().expect("no rover yet");
    let (ha, hb) = (hop(&mut a, 1000.0), hop(&mut b, -1000.0));
    let dtheta = ha.theta_deg + hb.theta_deg;
    let dv = (ha.speed - hb.speed) / ha.speed;
    eprintln!(
        "clump mirror: theta {:.3}° / {:.3}°, v {:.4} / {:.4} m/s ({:+.2} %), strikes {} / {}",
        ha.theta_deg,
        hb.theta_deg,
        ha.speed,
        hb.speed,
        100.0 * dv,
        ha.strikes,
        hb.strikes
    );
    assert!(ha.vx * hb.vx < 0.0, "v_x must change sign");
    assert!(dtheta.abs() < 2.0, "θ not mirrored: {dtheta}°");
    assert!(dv.abs() < 0.03, "v differs by {dv}");
}
