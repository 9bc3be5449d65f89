//! Bad input: each invalid parameter returns its own typed error (DESIGN §2.3, §3; issue 2).
//!
//! Each case changes exactly one field of a valid configuration and checks the exact
//! variant. The default time-step rule (`RayleighFraction`) is used unless stated, since
//! that is what every caller gets.

use hop_core::bed::{BedError, BedParams, build_bed};
use hop_core::contact::damping::DampingModel;
use hop_core::error::MaterialError;
use hop_core::error::RoverError;
use hop_core::error::WorldParamError;
use hop_core::material::Material;
use hop_core::world::{TimeStep, WorldConfig};
use hop_core::{Body, Capacity, CapacityError, ParamError, SetupError, StepError, Vec2, World};

type W = World<f64, 16, 4, 256>;

fn valid() -> WorldConfig {
    WorldConfig::sand_box(0.01, 0.01, 6.3e-4, 0.1, 0.5, 0.1)
}

fn configure(cfg: &WorldConfig) -> Result<(), SetupError> {
    let mut w: Box<W> = bytemuck::zeroed_box();
    w.configure(cfg)
}

fn expect(label: &str, cfg: WorldConfig, e: impl Into<ParamError>) {
    let e = e.into();
    let got = configure(&cfg);
    eprintln!("{label}: {got:?} (expected {e:?})");
    assert_eq!(got, Err(SetupError::Param(e)), "{label}");
}

fn sand(f: impl Fn(&mut Material)) -> WorldConfig {
    let mut c = valid();
    f(&mut c.sand);
    c
}

fn wall(f: impl Fn(&mut Material)) -> WorldConfig {
    let mut c = valid();
    f(&mut c.wall);
    c
}

#[test]
fn valid_configuration_is_accepted() {
    assert_eq!(configure(&valid()), Ok(()));
}

#[test]
fn non_positive_young_modulus_of_the_wall() {
    for e in [0.0, -5e7, f64::NAN] {
        expect(
            &format!("wall E={e}"),
            wall(|m| m.young = e),
            ParamError::Material(MaterialError::YoungModulus),
        );
    }
}

/// The sand's modulus enters the Rayleigh time; a non-positive value must still be
/// reported as YoungModulus, not as a time-step error.
#[test]
fn non_positive_young_modulus_of_the_sand() {
    for e in [0.0, -5e7, f64::NAN] {
        expect(
            &format!("sand E={e}"),
            sand(|m| m.young = e),
            ParamError::Material(MaterialError::YoungModulus),
        );
    }
}

#[test]
fn non_positive_young_modulus_of_the_sand_fixed_dt() {
    let mut c = sand(|m| m.young = 0.0);
    c.time_step = TimeStep::Fixed(1e-7);
    expect(
        "sand E=0, fixed dt",
        c,
        ParamError::Material(MaterialError::YoungModulus),
    );
}

#[test]
fn poisson_ratio_outside_range_wall() {
    for nu in [0.5, 0.7, -1.0, -1.5, f64::NAN] {
        expect(
            &format!("wall ν={nu}"),
            wall(|m| m.poisson = nu),
            ParamError::Material(MaterialError::PoissonRatio),
        );
    }
}

#[test]
fn poisson_ratio_outside_range_sand() {
    for nu in [0.5, 0.7, -1.0, -1.5, f64::NAN] {
        expect(
            &format!("sand ν={nu}"),
            sand(|m| m.poisson = nu),
            ParamError::Material(MaterialError::PoissonRatio),
        );
    }
}

#[test]
fn density_non_positive() {
    for rho in [0.0, -1.0] {
        expect(
            &format!("wall ρ={rho}"),
            wall(|m| m.density = rho),
            ParamError::Material(MaterialError::Density),
        );
        expect(
            &format!("sand ρ={rho}"),
            sand(|m| m.density = rho),
            ParamError::Material(MaterialError::Density),
        );
    }
}

#[test]
fn restitution_outside_range() {
    for e in [0.0, -0.1, 1.0001, 2.0, f64::NAN] {
        expect(
            &format!("sand e={e}"),
            sand(|m| m.restitution = e),
            ParamError::Material(MaterialError::Restitution),
        );
        expect(
            &format!("wall e={e}"),
            wall(|m| m.restitution = e),
            ParamError::Material(MaterialError::Restitution),
        );
    }
    for model in [DampingModel::Seed, DampingModel::Calibrated] {
        let mut c = sand(|m| m.restitution = 1.0);
        c.damping = model;
        assert_eq!(configure(&c), Ok(()), "e = 1 is valid");
    }
}

#[test]
fn friction_negative() {
    expect(
        "μ=-0.1",
        sand(|m| m.friction = -0.1),
        ParamError::Material(MaterialError::Friction),
    );
    expect(
        "μ_r=-0.1",
        sand(|m| m.rolling_friction = -0.1),
        ParamError::Material(MaterialError::RollingFriction),
    );
}

#[test]
fn non_positive_radius() {
    for r in [0.0, -1e-4, f64::NAN] {
        let mut c = valid();
        c.min_radius = r;
        expect(&format!("min radius {r}"), c, WorldParamError::Radius);
        let mut c = valid();
        c.max_radius = r;
        expect(&format!("max radius {r}"), c, WorldParamError::Radius);
    }
    let mut c = valid();
    c.max_radius = 0.5 * c.min_radius;
    expect("max < min radius", c, WorldParamError::Radius);
    // add_sphere: non-positive or out-of-range radius
    let mut w: Box<W> = bytemuck::zeroed_box();
    w.configure(&valid()).unwrap();
    for r in [0.0, -6e-4, 1e-3, 1e-4, f64::NAN] {
        assert_eq!(
            w.add_sphere(Vec2::new(0.005, 0.005), r),
            Err(WorldParamError::Radius.into()),
            "add_sphere radius {r}"
        );
    }
}

#[test]
fn time_step_above_the_stable_limit() {
    let c = valid();
    let t_r = c.sand.rayleigh_time(c.min_radius);
    for ts in [
        TimeStep::Fixed(1.01 * t_r),
        TimeStep::Fixed(10.0 * t_r),
        TimeStep::RayleighFraction(1.01),
    ] {
        let mut c = valid();
        c.time_step = ts;
        expect(&format!("{ts:?}"), c, WorldParamError::TimeStepUnstable);
    }
    let mut ok = valid();
    ok.time_step = TimeStep::Fixed(0.99 * t_r);
    assert_eq!(configure(&ok), Ok(()));
    for ts in [
        TimeStep::Fixed(0.0),
        TimeStep::Fixed(-1e-6),
        TimeStep::Fixed(f64::NAN),
        TimeStep::RayleighFraction(0.0),
    ] {
        let mut c = valid();
        c.time_step = ts;
        expect(&format!("{ts:?}"), c, WorldParamError::TimeStep);
    }
}

#[test]
fn other_world_parameters() {
    let mut c = valid();
    c.gravity = -1.0;
    expect("gravity < 0", c, WorldParamError::Gravity);
    let mut c = valid();
    c.width = 1e-3;
    expect("box too narrow", c, WorldParamError::BoxWidth);
    let mut c = valid();
    c.height = 1e-3;
    expect("domain too low", c, WorldParamError::DomainHeight);
    let mut c = valid();
    c.max_speed = 0.0;
    expect("max speed 0", c, WorldParamError::MaxSpeed);
}

#[test]
fn particle_capacity_exceeded() {
    let mut w: Box<World<f64, 4, 4, 256>> = bytemuck::zeroed_box();
    w.configure(&valid()).unwrap();
    for k in 0..4 {
        w.add_sphere(Vec2::new(0.001 + 0.002 * k as f64, 0.005), 6.3e-4)
            .unwrap();
    }
    assert_eq!(
        w.add_sphere(Vec2::new(0.009, 0.005), 6.3e-4),
        Err(SetupError::Capacity(CapacityError {
            what: Capacity::Particles,
            limit: 4
        }))
    );
    // a bed larger than N
    let mut w: Box<World<f64, 64, 8, 1024>> = bytemuck::zeroed_box();
    let p = BedParams::new(65, 0.02, 0.5, 0.1, 1);
    assert_eq!(
        build_bed(&mut *w, &p).unwrap_err(),
        BedError::Setup(SetupError::Capacity(CapacityError {
            what: Capacity::Particles,
            limit: 64
        }))
    );
}

#[test]
fn contact_capacity_exceeded() {
    // A pool of N · K = 2 entries: a sphere in the corner touching floor, left wall and
    // a neighbour needs 3
    let mut w: Box<World<f64, 2, 1, 256>> = bytemuck::zeroed_box();
    w.configure(&valid()).unwrap();
    let r = 6.3e-4;
    w.add_sphere(Vec2::new(0.99 * r, 0.99 * r), r).unwrap();
    w.add_sphere(Vec2::new(2.97 * r, 0.99 * r), r).unwrap();
    assert_eq!(
        w.step(),
        Err(StepError::Capacity(CapacityError {
            what: Capacity::Contacts,
            limit: 2
        }))
    );
}

#[test]
fn cell_capacity_exceeded() {
    // 0.01 / (2 · 6.93e-4) = 7 cells a side → 49 cells > C = 32
    let mut w: Box<World<f64, 4, 4, 32>> = bytemuck::zeroed_box();
    assert_eq!(
        w.configure(&valid()),
        Err(SetupError::Capacity(CapacityError {
            what: Capacity::Cells,
            limit: 32
        }))
    );
}

#[test]
fn a_step_before_configure_is_refused() {
    let mut w: Box<W> = bytemuck::zeroed_box();
    assert_eq!(w.step(), Err(StepError::NotConfigured));
    // A configuration that fails leaves the world unconfigured.
    let mut bad = valid();
    bad.sand.friction = f64::NAN;
    assert!(w.configure(&bad).is_err());
    assert_eq!(w.step(), Err(StepError::NotConfigured));
    w.configure(&valid()).unwrap();
    assert!(w.step().is_ok());
}

#[test]
fn blow_up_is_detected() {
    let mut w: Box<W> = bytemuck::zeroed_box();
    w.configure(&valid()).unwrap();
    w.add_sphere(Vec2::new(0.005, 0.005), 6.3e-4).unwrap();
    w.grains_mut().vel[0] = Vec2::new(100.0, 0.0); // above max_speed = 50
    assert_eq!(
        w.step(),
        Err(StepError::Runaway {
            body: Body::Sphere(0)
        })
    );
    w.configure(&valid()).unwrap();
    w.add_sphere(Vec2::new(0.005, 0.005), 6.3e-4).unwrap();
    w.grains_mut().vel[0] = Vec2::new(f64::NAN, 0.0);
    assert_eq!(
        w.step(),
        Err(StepError::NonFinite {
            body: Body::Sphere(0)
        })
    );
    // two spheres placed almost on top of each other
    w.configure(&valid()).unwrap();
    w.add_sphere(Vec2::new(0.005, 0.005), 6.3e-4).unwrap();
    w.add_sphere(Vec2::new(0.0052, 0.005), 6.3e-4).unwrap();
    assert_eq!(
        w.step(),
        Err(StepError::Penetration {
            body: Body::Sphere(0)
        })
    );
}

#[test]
fn misused_calls_have_their_own_errors() {
    let mut w: Box<W> = bytemuck::zeroed_box();
    w.configure(&valid()).expect("valid");
    // A sphere outside the 0.01 m box (not a box that is too narrow).
    for p in [(-1.0e-3, 5.0e-3), (0.011, 5.0e-3), (5.0e-3, -1.0e-3)] {
        assert_eq!(
            w.add_sphere(Vec2::new(p.0, p.1), 6.3e-4),
            Err(WorldParamError::OutsideBox.into()),
            "{p:?}"
        );
    }
    // The torquer needs a placed rover; a mirror needs none.
    let torquer = hop_core::rover::TorquerParams::study(1000.0);
    assert_eq!(
        w.start_torquer(&torquer),
        Err(ParamError::Rover(RoverError::NotPlaced))
    );
    assert_eq!(w.mirror_x(), Ok(()));
    let rover = hop_core::rover::RoverParams::study(Material::sand(0.5, 0.1));
    let mut small = rover;
    small.side = 4.0e-3;
    small.corner_radius = 5.0e-4;
    let body = hop_core::rover::rover_slab::<f64>(
        &small,
        &valid().sand,
        &valid().sand,
        &valid().wall,
        valid().damping,
        6.3e-4,
    )
    .expect("slab");
    w.place_rover(body, Vec2::new(5.0e-3, 5.0e-3), 0.0)
        .expect("place");
    assert_eq!(w.mirror_x(), Err(ParamError::Rover(RoverError::Placed)));
    // A world used before it is configured.
    let mut fresh: Box<W> = bytemuck::zeroed_box();
    assert_eq!(
        fresh.add_sphere(Vec2::new(5.0e-3, 5.0e-3), 6.3e-4),
        Err(WorldParamError::NotConfigured.into())
    );
    assert_eq!(
        fresh.set_time_step(TimeStep::RayleighFraction(0.15)),
        Err(WorldParamError::NotConfigured.into())
    );
    for e in [
        ParamError::World(WorldParamError::OutsideBox),
        ParamError::World(WorldParamError::NotConfigured),
        ParamError::Rover(RoverError::NotPlaced),
        ParamError::Rover(RoverError::Placed),
    ] {
        assert!(!e.to_string().is_empty());
    }
}
