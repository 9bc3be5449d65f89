//! On-target tests of hop-core in f32 on the Cortex-M4F, run by `defmt-test`: `cargo test`
//! in tests/firmware (through the runner) and the host test `tests/tests/qemu.rs` boot it.
//! Tolerances are written next to each check. A test returns `Err(why)` on failure;
//! defmt-test then panics with the reason, and the panic handler ends the run with exit
//! code 101.
#![no_std]
#![no_main]

use hop_core::bed::{self, BedParams};
use hop_core::math::{Digest, Real, Vec2, cross, norm};
use hop_core::world::TimeStep;
use hop_core::world::WorldParamError;
use hop_core::{Capacity, CapacityError, ParamError, SetupError, World, WorldConfig};
use hop_firmware as _;

/// A small world: 32 spheres, 8 contact pool entries each, 128 cells (≈ 6 KiB, on the stack).
type Small = World<f32, 32, 8, 128, 0>;

/// A 2 cm box of 1 mm spheres (no spread) of the study's sand.
fn box_config(gravity: f64) -> WorldConfig {
    let mut cfg = WorldConfig::sand_box(0.02, 0.02, 1.0e-3, 0.0, 0.5, 0.1);
    cfg.gravity = gravity;
    cfg
}

/// A 32-sphere bed, 8 columns wide.
fn small_bed(seed: u64) -> BedParams {
    let mut p = BedParams::new(32, 0.0, 0.5, 0.1, seed);
    p.width = 8.0 * 2.0 * p.mean_radius * (1.0 + p.radius_spread) * 1.03;
    p.headroom = 0.01;
    p
}

/// `Err(msg)` unless `cond`: a test body's `assert!` that reports instead of panicking.
fn check(cond: bool, msg: &'static str) -> Result<(), &'static str> {
    if cond { Ok(()) } else { Err(msg) }
}

#[defmt_test::tests]
mod tests {
    use super::*;
    use hop_firmware::icount::Counter;

    /// Starts the instruction counter: the budget of the semihosting command line
    /// (`insns_max=N`) bounds the whole run while the counter lives.
    #[init]
    fn init() -> Option<Counter> {
        cortex_m::Peripherals::take().map(|cp| Counter::start(cp.SYST))
    }

    #[test]
    fn sqrt_is_correctly_rounded() -> Result<(), &'static str> {
        check(Real::sqrt(2.0f32).to_bits() == 0x3fb5_04f3, "sqrt(2) bits")?;
        check(Real::sqrt(4.0f32) == 2.0, "sqrt(4)")
    }

    #[test]
    fn vector_ops() -> Result<(), &'static str> {
        let a = Vec2::new(3.0f32, 4.0);
        check(norm(&a) == 5.0, "norm(3,4)")?;
        check(cross(&a, &Vec2::new(1.0, 0.0)) == -4.0, "cross")
    }

    #[test]
    fn digest_known_value() -> Result<(), &'static str> {
        let mut d = Digest::default();
        d.push(0);
        check(d.0 == 0xa8c7_f832_281a_39c5, "FNV-1a of eight zero bytes")
    }

    #[test]
    fn particle_capacity_is_a_typed_error() -> Result<(), &'static str> {
        let mut w: World<f32, 4, 8, 256, 0> = World::new();
        w.configure(&box_config(9.81)).map_err(|_| "configure")?;
        for k in 0..4 {
            let x = 0.003 + 0.004 * k as f32;
            w.add_sphere(Vec2::new(x, 0.01), 1.0e-3)
                .map_err(|_| "add within capacity")?;
        }
        let err = w.add_sphere(Vec2::new(0.01, 0.015), 1.0e-3);
        let want = SetupError::Capacity(CapacityError {
            what: Capacity::Particles,
            limit: 4,
        });
        check(
            err == Err(want),
            "5th sphere in a world of 4 must be Capacity(Particles, 4)",
        )
    }

    #[test]
    fn cell_capacity_is_a_typed_error() -> Result<(), &'static str> {
        // A 2 cm × 2 cm box of 2 mm cells needs 100 cells; give it 64.
        let mut w: World<f32, 4, 8, 64, 0> = World::new();
        let err = w.configure(&box_config(9.81));
        let want = SetupError::Capacity(CapacityError {
            what: Capacity::Cells,
            limit: 64,
        });
        check(
            err == Err(want),
            "100 cells in a world of 64 must be Capacity(Cells, 64)",
        )
    }

    #[test]
    fn unstable_time_step_is_refused() -> Result<(), &'static str> {
        let mut cfg = box_config(9.81);
        cfg.time_step = TimeStep::Fixed(1.0e-3);
        let mut w: Small = World::new();
        let err = w.configure(&cfg);
        check(
            err == Err(SetupError::Param(ParamError::World(
                WorldParamError::TimeStepUnstable,
            ))),
            "Δt above the Rayleigh time",
        )
    }

    #[test]
    fn free_fall_matches_kinematics() -> Result<(), &'static str> {
        let mut w: Small = World::new();
        w.configure(&box_config(9.81)).map_err(|_| "configure")?;
        let y0 = 0.018f32;
        w.add_sphere(Vec2::new(0.01, y0), 1.0e-3)
            .map_err(|_| "add")?;
        let n = 10_000u32;
        for _ in 0..n {
            w.step().map_err(|_| "step")?;
        }
        let t = (n as f64) * f64::from(w.dt());
        let drop = 0.5 * 9.81 * t * t;
        let (y, vy) = (
            f64::from(w.grains().pos[0].y),
            f64::from(w.grains().vel[0].y),
        );
        // Velocity Verlet is exact for constant acceleration; allow f32 rounding: 0.1 % of the drop.
        check(
            libm::fabs((f64::from(y0) - y) - drop) < 1.0e-3 * drop,
            "fall distance within 0.1 %",
        )?;
        check(
            libm::fabs(-vy - 9.81 * t) < 1.0e-3 * 9.81 * t,
            "fall speed within 0.1 %",
        )?;
        check(
            w.grains().vel[0].x == 0.0 && w.grains().omega[0] == 0.0,
            "no sideways motion or spin",
        )
    }

    #[test]
    fn head_on_collision_rebounds_and_separates() -> Result<(), &'static str> {
        let mut w: Small = World::new();
        w.configure(&box_config(0.0)).map_err(|_| "configure")?;
        w.add_sphere(Vec2::new(0.008, 0.01), 1.0e-3)
            .map_err(|_| "add")?;
        w.add_sphere(Vec2::new(0.012, 0.01), 1.0e-3)
            .map_err(|_| "add")?;
        let v = 0.1f32;
        w.grains_mut().vel[0].x = v;
        w.grains_mut().vel[1].x = -v;
        let mut touched = false;
        for _ in 0..20_000 {
            w.step().map_err(|_| "step")?;
            touched |= w.contact_count() > 0;
        }
        let (v0, v1) = (w.grains().vel[0].x, w.grains().vel[1].x);
        check(touched, "the spheres met")?;
        check(
            w.contact_count() == 0,
            "contact history removed after separation",
        )?;
        // Momentum: equal masses, so the sum stays 0 up to f32 rounding (1e-6 of |v|).
        check(libm::fabsf(v0 + v1) < 1.0e-6 * v, "momentum conserved")?;
        // Rebound ratio: the seed damping gives ≈ e = 0.5 (issue 2: within 10 % of e).
        let ratio = -v0 / v;
        check(
            ratio > 0.45 && ratio < 0.55,
            "rebound ratio within 10 % of e = 0.5",
        )
    }

    #[test]
    fn bed_is_deterministic() -> Result<(), &'static str> {
        let (mut a, mut b): (Small, Small) = (World::new(), World::new());
        for w in [&mut a, &mut b] {
            bed::place_lattice(w, &small_bed(7)).map_err(|_| "lattice")?;
            for _ in 0..500 {
                w.step().map_err(|_| "step")?;
            }
        }
        check(a.digest() == b.digest(), "same seed, same digest")?;
        let mut c: Small = World::new();
        bed::place_lattice(&mut c, &small_bed(8)).map_err(|_| "lattice")?;
        for _ in 0..500 {
            c.step().map_err(|_| "step")?;
        }
        check(c.digest() != a.digest(), "another seed, another digest")
    }

    #[test]
    fn saved_bed_continues_bit_identically() -> Result<(), &'static str> {
        let params = small_bed(3);
        let cfg = params.world_config().map_err(|_| "config")?;
        let mut a: Small = World::new();
        bed::place_lattice(&mut a, &params).map_err(|_| "lattice")?;
        for _ in 0..800 {
            a.step().map_err(|_| "step")?;
        }
        let mut buf = [0u8; 8192];
        let len = bed::save(&a, &cfg, &mut buf).map_err(|_| "save")?;
        let mut b: Small = World::new();
        let loaded = bed::load(&mut b, buf.get(..len).ok_or("len")?).map_err(|_| "load")?;
        check(loaded == cfg, "configuration round-trips")?;
        check(a.digest() == b.digest(), "loaded state has the same digest")?;
        for _ in 0..300 {
            a.step().map_err(|_| "step a")?;
            b.step().map_err(|_| "step b")?;
        }
        check(a.digest() == b.digest(), "and continues bit-identically")?;
        check(
            bed::load(&mut b, buf.get(..len / 2).ok_or("len")?).is_err(),
            "truncated bytes refused",
        )
    }
}
