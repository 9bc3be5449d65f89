//! libm/arith bit-identity check: logs the digest of `scenario::math_digest` and its cost.
#![no_std]
#![no_main]

use hop_firmware::{icount, scenario};

#[cortex_m_rt::entry]
fn main() -> ! {
    let cp = cortex_m::Peripherals::take()
        .unwrap_or_else(|| hop_firmware::exit(hop_firmware::EXIT_PANIC));
    let counter = icount::Counter::start(cp.SYST);
    let digest = scenario::math_digest();
    let insns = counter.insns();
    defmt::println!(
        "RESULT name=mathcheck digest={=u64} samples={=u32} insns={=u64} stack={=usize}",
        digest,
        scenario::MATH_SAMPLES,
        insns,
        hop_firmware::stack::high_water()
    );
    hop_firmware::exit(0)
}
