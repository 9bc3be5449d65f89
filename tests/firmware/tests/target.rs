//! On-target tests of hop-core (custom harness; see `hop_firmware::harness`).
#![no_std]
#![no_main]

use hop_core::math::{Digest, Real, Vec2, cross, norm};
use hop_firmware::harness::{Test, check, run};

fn sqrt_is_correctly_rounded() -> Result<(), &'static str> {
    check(Real::sqrt(2.0f32).to_bits() == 0x3fb5_04f3, "sqrt(2) bits")?;
    check(Real::sqrt(4.0f32) == 2.0, "sqrt(4)")
}

fn vector_ops() -> Result<(), &'static str> {
    let a = Vec2::new(3.0f32, 4.0);
    check(norm(&a) == 5.0, "norm(3,4)")?;
    check(cross(&a, &Vec2::new(1.0, 0.0)) == -4.0, "cross")
}

fn digest_known_value() -> Result<(), &'static str> {
    // FNV-1a 64 of the 8 little-endian bytes of 0u64.
    let mut d = Digest::default();
    d.push(0);
    check(d.0 == 0xa8c7_f832_281a_39c5, "FNV-1a of eight zero bytes")
}

static TESTS: &[Test] = &[
    Test {
        name: "sqrt_is_correctly_rounded",
        run: sqrt_is_correctly_rounded,
    },
    Test {
        name: "vector_ops",
        run: vector_ops,
    },
    Test {
        name: "digest_known_value",
        run: digest_known_value,
    },
];

#[cortex_m_rt::entry]
fn main() -> ! {
    run(TESTS)
}
