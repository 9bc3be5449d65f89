//! The computations that run both on target and on the host.
//!
//! This file depends on `hop_core` and `core` only. The firmware compiles it as
//! `hop_firmware::scenario`; the host test `tests/tests/qemu.rs` compiles the very same file
//! with `#[path = "../firmware/src/scenario.rs"] mod scenario;`, so both sides run one
//! definition of the parameters, the step count and the digest.

use hop_core::math::{Digest, Real};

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
