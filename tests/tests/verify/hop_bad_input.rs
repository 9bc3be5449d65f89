//! Bad scenarios give clear, typed errors (issue 3), from `hop_core::error`:
//! rover wider than the bed → `ParamError::Rover(RoverError::WiderThanBed)`; ω = 0 or NaN →
//! `ParamError::Rover(RoverError::Torquer)`; negative mass → `ParamError::Rover(RoverError::Dimensions)`; NaN in friction → the
//! material's `ParamError::Material(MaterialError::Friction)`, in g → `ParamError::World(WorldParamError::Gravity)`, in the side →
//! `ParamError::Rover(RoverError::Dimensions)`. Every error must also have a non-empty message.

use hop_core::bed::{BedError, BedParamError, BedParams, build_bed};
use hop_core::error::MaterialError;
use hop_core::error::RoverError;
use hop_core::error::WorldParamError;
use hop_core::hop::{HopParamError, HopParams, RigidGround, run_hop, run_rigid_hop};
use hop_core::rover::RoverParams;
use hop_core::{Material, ParamError, SetupError, World};

type Small = World<f64, 64, 8, 4096>;
type Spoil = fn(&mut RoverParams);

fn study(mu: f64, omega: f64) -> HopParams {
    HopParams::study(RoverParams::study(Material::sand(mu, 0.1)), omega)
}

fn rigid(hop: &HopParams, ground: &RigidGround) -> Result<(), SetupError> {
    let mut w: Box<World<f64, 4, 4, 512>> = bytemuck::zeroed_box();
    run_rigid_hop(&mut *w, ground, hop, &mut |_, _| {}).map(|_| ())
}

fn param(e: Result<(), SetupError>) -> ParamError {
    match e {
        Err(SetupError::Param(p)) => {
            assert!(!p.to_string().is_empty());
            p
        }
        other => panic!("expected a ParamError, got {other:?}"),
    }
}

/// A tiny bed (40 spheres, 1 cm wide) — enough to ask whether a rover fits.
fn tiny_bed() -> (Box<Small>, BedParams) {
    let mut w: Box<Small> = bytemuck::zeroed_box();
    let mut p = BedParams::new(40, 0.01, 0.5, 0.1, 1);
    p.headroom = 0.005;
    build_bed(&mut *w, &p).expect("tiny bed settles");
    (w, p)
}

#[test]
fn a_rover_wider_than_the_bed_is_refused() {
    let (mut w, p) = tiny_bed();
    let e = run_hop(&mut *w, &study(0.5, 1000.0), p.mean_radius, &mut |_, _| {});
    let e = param(e.map(|_| ()));
    eprintln!("rover wider than bed: {e:?} — {e}");
    assert_eq!(e, ParamError::Rover(RoverError::WiderThanBed));
    // The world is untouched: no rover placed, no steps taken.
    assert!(!w.rover.enabled);
}

#[test]
fn zero_and_nan_omega_are_refused() {
    let g = RigidGround::study(0.5, 1.0e-4);
    for omega in [0.0, -0.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = param(rigid(&study(0.5, omega), &g));
        eprintln!("omega={omega}: {e:?} — {e}");
        assert_eq!(e, ParamError::Rover(RoverError::Torquer), "omega={omega}");
    }
    // Also on sand, before anything is placed.
    let (mut w, p) = tiny_bed();
    let e = run_hop(
        &mut *w,
        &study(0.5, f64::NAN),
        p.mean_radius,
        &mut |_, _| {},
    );
    assert_eq!(param(e.map(|_| ())), ParamError::Rover(RoverError::Torquer));
    // And the other torquer fields.
    let mut h = study(0.5, 1000.0);
    h.torquer.wheel_inertia = -1.0;
    assert_eq!(param(rigid(&h, &g)), ParamError::Rover(RoverError::Torquer));
    let mut h = study(0.5, 1000.0);
    h.torquer.spin_up_time = 0.0;
    assert_eq!(param(rigid(&h, &g)), ParamError::Rover(RoverError::Torquer));
}

#[test]
fn bad_rover_bodies_are_refused() {
    let g = RigidGround::study(0.5, 1.0e-4);
    let cases: [(&str, Spoil); 7] = [
        ("negative mass", |r| r.mass = -1.0),
        ("zero mass", |r| r.mass = 0.0),
        ("NaN mass", |r| r.mass = f64::NAN),
        ("NaN side", |r| r.side = f64::NAN),
        ("negative side", |r| r.side = -0.05),
        ("NaN corner", |r| r.corner_radius = f64::NAN),
        ("corner >= a/2", |r| r.corner_radius = 0.025),
    ];
    for (name, f) in cases {
        let mut h = study(0.5, 1000.0);
        f(&mut h.rover);
        let e = param(rigid(&h, &g));
        eprintln!("{name}: {e:?} — {e}");
        assert_eq!(e, ParamError::Rover(RoverError::Dimensions), "{name}");
    }
}

#[test]
fn nan_anywhere_is_refused() {
    let g = RigidGround::study(0.5, 1.0e-4);
    // Rover skin friction.
    let e = param(rigid(&study(f64::NAN, 1000.0), &g));
    assert_eq!(e, ParamError::Material(MaterialError::Friction));
    // Ground friction.
    let e = param(rigid(
        &study(0.5, 1000.0),
        &RigidGround::study(f64::NAN, 1.0e-4),
    ));
    assert_eq!(e, ParamError::Material(MaterialError::Friction));
    // Gravity.
    let e = param(rigid(
        &study(0.5, 1000.0),
        &RigidGround::study(0.5, f64::NAN),
    ));
    assert_eq!(e, ParamError::World(WorldParamError::Gravity));
    let e = param(rigid(&study(0.5, 1000.0), &RigidGround::study(0.5, -1.0)));
    assert_eq!(e, ParamError::World(WorldParamError::Gravity));
    // Rest of the rover's material.
    let mut h = study(0.5, 1000.0);
    h.rover.material.young = f64::NAN;
    assert_eq!(
        param(rigid(&h, &g)),
        ParamError::Material(MaterialError::YoungModulus)
    );
    let mut h = study(0.5, 1000.0);
    h.rover.material.restitution = f64::NAN;
    assert_eq!(
        param(rigid(&h, &g)),
        ParamError::Material(MaterialError::Restitution)
    );
    let mut h = study(0.5, 1000.0);
    h.rover.material.rolling_friction = f64::NAN;
    assert_eq!(
        param(rigid(&h, &g)),
        ParamError::Material(MaterialError::RollingFriction)
    );
    // Timings.
    for f in [
        |h: &mut HopParams| h.max_time = f64::NAN,
        |h: &mut HopParams| h.horizon = f64::NAN,
        |h: &mut HopParams| h.rest_time = f64::NAN,
        |h: &mut HopParams| h.stuck_speed = f64::NAN,
        |h: &mut HopParams| h.max_time = 0.0,
    ] {
        let mut h = study(0.5, 1000.0);
        f(&mut h);
        assert_eq!(
            param(rigid(&h, &g)),
            ParamError::Hop(HopParamError::RunLimits)
        );
    }
    // Mean radius of the sand (sets the slab): NaN.
    let mut gr = g;
    gr.mean_radius = f64::NAN;
    let e = rigid(&study(0.5, 1000.0), &gr);
    eprintln!("NaN mean radius: {e:?}");
    assert!(matches!(e, Err(SetupError::Param(_))), "{e:?}");
    // On sand: a NaN in the bed's friction or gravity is refused before any step.
    let mut w: Box<Small> = bytemuck::zeroed_box();
    let mut p = BedParams::new(40, 0.01, f64::NAN, 0.1, 1);
    p.headroom = 0.005;
    let e = build_bed(&mut *w, &p);
    eprintln!("bed with NaN friction: {e:?}");
    assert_eq!(
        e.map(|_| ()),
        Err(BedError::Setup(SetupError::Param(ParamError::Material(
            MaterialError::Friction
        ))))
    );
    let mut p = BedParams::new(40, 0.01, 0.5, 0.1, 1);
    p.gravity = f64::NAN;
    assert_eq!(
        build_bed(&mut *w, &p).map(|_| ()),
        Err(BedError::Setup(SetupError::Param(ParamError::Bed(
            BedParamError::Gravity
        ))))
    );
    // A NaN hop parameter on a settled bed: refused, and the bed is not stepped.
    let (mut w, p) = tiny_bed();
    let steps = w.steps();
    let e = run_hop(
        &mut *w,
        &study(f64::NAN, 1000.0),
        p.mean_radius,
        &mut |_, _| {},
    );
    assert_eq!(
        param(e.map(|_| ())),
        ParamError::Material(MaterialError::Friction)
    );
    assert_eq!(w.steps(), steps);
}
