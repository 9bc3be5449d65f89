//! The computations that run both on target and on the host.
//!
//! This file depends on `hop_core` and `core` only. The firmware compiles it as
//! `hop_firmware::scenario`; the host test `tests/tests/qemu.rs` compiles the very same file
//! with `#[path = "../firmware/src/scenario.rs"] mod scenario;`, so both sides run one
//! definition of the parameters, the step count and the digest.

use hop_core::World;
use hop_core::bed::{BedError, BedParams, BedReport, build_bed, place_lattice};
use hop_core::math::{Digest, Real};

/// The on-target patch: 256 spheres, 8 contact slots each, 512 grid cells (the patch's
/// domain needs 16 × 24 = 384 cells of one largest diameter).
pub type PatchWorld = World<f32, 256, 8, 512>;

/// Seed of the patch lattice.
pub const SEED: u64 = 1;
/// Sliding friction μ of the patch sand.
pub const FRICTION: f64 = 0.5;
/// Rolling friction μ_r of the patch sand.
pub const ROLLING_FRICTION: f64 = 0.1;

/// The bed parameters of the on-target settle: `BedParams::patch256` with the constants above.
pub fn patch_params() -> BedParams {
    BedParams::patch256(FRICTION, ROLLING_FRICTION, SEED)
}

/// The full bed preparation of the patch (lattice, settle under 9.81 m/s² until the kinetic
/// energy threshold, switch to the scenario gravity, relax), in f32.
///
/// # Errors
/// Whatever `build_bed` returns.
pub fn settle(world: &mut PatchWorld) -> Result<BedReport, BedError> {
    build_bed(world, &patch_params())
}

/// The first `steps` steps of the same preparation: the lattice, then `steps` steps under
/// the preparation gravity (no energy checks). A cheaper run for repeated boots.
///
/// # Errors
/// Whatever `place_lattice` or `World::step` returns.
pub fn settle_prefix(world: &mut PatchWorld, steps: u64) -> Result<(), BedError> {
    place_lattice(world, &patch_params())?;
    for _ in 0..steps {
        world.step()?;
    }
    Ok(())
}

/// Number of `u32` words per sphere in [`sphere_bits`].
pub const STATE_WORDS: usize = 6;

/// The raw f32 bits of sphere `i`'s dynamic state: x, y, vx, vy, angle, ω.
pub fn sphere_bits(world: &PatchWorld, i: usize) -> Option<[u32; STATE_WORDS]> {
    let g = &world.grains;
    let (p, v) = (g.pos.get(i)?, g.vel.get(i)?);
    let (a, w) = (g.angle.get(i)?, g.omega.get(i)?);
    Some([p.x, p.y, v.x, v.y, *a, *w].map(f32::to_bits))
}

/// Number of samples of the libm check.
pub const MATH_SAMPLES: u32 = 2000;

/// FNV-1a digest over the bits of f32 libm results and arithmetic (sqrt, sin, cos, atan2,
/// exp, ln, powf, division) on `MATH_SAMPLES` arguments.
///
/// It checks the premise of the settle comparison: the same f32 code gives the same bits on
/// x86-64 and on the Cortex-M4F (software libm on both, no fused multiply-add).
pub fn math_digest() -> u64 {
    let mut d = Digest::default();
    let mut acc = 0.0f32;
    for i in 0..MATH_SAMPLES {
        let x = i as f32 * 0.013_7 + 0.001;
        let y = 1.0f32 - i as f32 * 0.000_9;
        let s = Real::sqrt(x);
        let a = Real::atan2(y, x);
        let e = Real::exp(-x);
        let l = Real::ln(x);
        let p = Real::powf(x, 0.4f32);
        let c = Real::cos(x) * Real::sin(y);
        // Separate multiply and add: Rust never contracts these into an FMA.
        acc = acc * 0.999 + s / (1.0 + x * x);
        for v in [s, a, e, l, p, c, acc] {
            d.push_real(v);
        }
    }
    d.0
}
