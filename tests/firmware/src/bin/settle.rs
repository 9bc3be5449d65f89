//! Placeholder until the engine lands: same as mathcheck.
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
        "RESULT name=settle digest={=u64} insns={=u64}",
        digest,
        insns
    );
    hop_firmware::exit(0)
}
